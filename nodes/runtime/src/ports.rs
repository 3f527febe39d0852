//! Typed input and output ports over iceoryx2 publish–subscribe, and the services behind them.

use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use brash_launch::{ChannelPlan, Overflow};
use brash_schemas::{Message, MessageHeader};
use iceoryx2::node::Node;
use iceoryx2::port::BackpressureAction;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::port_factory::{
    event as event_factory, publish_subscribe as pubsub_factory,
};

use crate::{RuntimeError, Session};

pub(crate) type Svc = ipc::Service;
pub(crate) type PubSubService<T> = pubsub_factory::PortFactory<Svc, [T], MessageHeader>;
pub(crate) type EventService = event_factory::PortFactory<Svc>;

/// Quality of service of a publish–subscribe service; every process opening it uses the same.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Qos {
    pub buffer: usize,
    pub history: usize,
    pub safe_overflow: bool,
    pub max_publishers: usize,
    pub max_subscribers: usize,
}

impl Qos {
    pub(crate) fn of_channel(c: &ChannelPlan) -> Qos {
        Qos {
            buffer: c.buffer as usize,
            history: c.history as usize,
            safe_overflow: c.overflow == Overflow::Discard,
            max_publishers: 1,
            max_subscribers: c.consumers.len().max(1),
        }
    }
}

pub(crate) fn open_pubsub<T: Message>(
    node: &Node<Svc>,
    name: &ServiceName,
    qos: Qos,
) -> Result<PubSubService<T>, RuntimeError> {
    node.service_builder(name)
        .publish_subscribe::<[T]>()
        .user_header::<MessageHeader>()
        .enable_safe_overflow(qos.safe_overflow)
        .subscriber_max_buffer_size(qos.buffer)
        .history_size(qos.history)
        .subscriber_max_borrowed_samples(2)
        .max_publishers(qos.max_publishers)
        .max_subscribers(qos.max_subscribers)
        .max_nodes(qos.max_publishers + qos.max_subscribers + 1)
        .open_or_create()
        .map_err(|e| RuntimeError::transport(&format!("open service {name}"), e))
}

pub(crate) fn open_wake_event(
    node: &Node<Svc>,
    name: &ServiceName,
) -> Result<EventService, RuntimeError> {
    node.service_builder(name)
        .event()
        .max_notifiers(256)
        .max_listeners(2)
        .max_nodes(260)
        .open_or_create()
        .map_err(|e| RuntimeError::transport(&format!("open event {name}"), e))
}

/// Creates this process's iceoryx2 node in `session` (signals are handled by brash, not iceoryx2).
pub(crate) fn create_node(session: &Session) -> Result<Node<Svc>, RuntimeError> {
    NodeBuilder::new()
        .config(&session.iceoryx_config()?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| RuntimeError::transport("create iceoryx2 node", e))
}

/// The wake-up event a node (or the launcher) sleeps on, with its service.
pub(crate) struct WakeListener {
    listener: iceoryx2::port::listener::Listener<Svc>,
    _service: EventService,
}

impl WakeListener {
    pub(crate) fn open(
        node: &Node<Svc>,
        session: &Session,
        name: &str,
    ) -> Result<WakeListener, RuntimeError> {
        let service = open_wake_event(node, &session.wake_service(name)?)?;
        let listener = service
            .listener_builder()
            .create()
            .map_err(|e| RuntimeError::transport("wake listener", e))?;
        Ok(WakeListener {
            listener,
            _service: service,
        })
    }

    /// Sleeps until notified or `timeout` has passed.
    pub(crate) fn wait(&self, timeout: std::time::Duration) {
        let _ = self.listener.timed_wait(|_| {}, timeout);
    }
}

/// A notifier that wakes one node, with the service it belongs to.
pub(crate) struct WakeNotifier {
    notifier: Notifier<Svc>,
    _service: EventService,
}

impl WakeNotifier {
    pub(crate) fn open(
        node: &Node<Svc>,
        session: &Session,
        target: &str,
    ) -> Result<WakeNotifier, RuntimeError> {
        let service = open_wake_event(node, &session.wake_service(target)?)?;
        let notifier = service
            .notifier_builder()
            .create()
            .map_err(|e| RuntimeError::transport(&format!("wake notifier for '{target}'"), e))?;
        Ok(WakeNotifier {
            notifier,
            _service: service,
        })
    }

    pub(crate) fn notify(&self) -> Result<(), RuntimeError> {
        self.notifier
            .notify()
            .map(|_| ())
            .map_err(|e| RuntimeError::transport("notify", e))
    }
}

/// A received message: header and items, read in place from shared memory.
pub struct Received<T: Message> {
    sample: Sample<Svc, [T], MessageHeader>,
}

impl<T: Message> Received<T> {
    /// The message header.
    pub fn header(&self) -> &MessageHeader {
        self.sample.user_header()
    }

    /// The items.
    pub fn items(&self) -> &[T] {
        self.sample.payload()
    }

    /// True for the end-of-stream marker.
    pub fn is_end_of_stream(&self) -> bool {
        self.header().end_of_stream
    }
}

/// An input port: receives the messages of one channel.
pub struct Input<T: Message> {
    channel: String,
    subscriber: Rc<Subscriber<Svc, [T], MessageHeader>>,
    _service: PubSubService<T>,
    finished: bool,
    received: u64,
}

impl<T: Message> Input<T> {
    pub(crate) fn open(
        node: &Node<Svc>,
        session: &Session,
        plan: &ChannelPlan,
        qos: Qos,
    ) -> Result<Input<T>, RuntimeError> {
        let service = open_pubsub::<T>(node, &session.channel_service(&plan.name)?, qos)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(qos.buffer)
            .create()
            .map_err(|e| RuntimeError::transport(&format!("subscriber of '{}'", plan.name), e))?;
        Ok(Input {
            channel: plan.name.clone(),
            subscriber: Rc::new(subscriber),
            _service: service,
            finished: false,
            received: 0,
        })
    }

    /// The port, for connecting it during start-up.
    pub(crate) fn connector(&self) -> Rc<dyn UpdateConnections> {
        self.subscriber.clone()
    }

    /// The next message, if one is waiting. The end-of-stream marker is returned too (and marks the
    /// input finished); after it, `None`.
    pub fn try_recv(&mut self) -> Result<Option<Received<T>>, RuntimeError> {
        if self.finished {
            return Ok(None);
        }
        let sample = self
            .subscriber
            .receive()
            .map_err(|e| RuntimeError::transport(&format!("receive on '{}'", self.channel), e))?;
        Ok(sample.map(|sample| {
            let msg = Received { sample };
            if msg.is_end_of_stream() {
                self.finished = true;
            } else {
                self.received += 1;
            }
            msg
        }))
    }

    /// True once the end-of-stream marker was received.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Number of data messages received so far.
    pub fn received(&self) -> u64 {
        self.received
    }

    /// The channel name.
    pub fn channel(&self) -> &str {
        &self.channel
    }
}

/// An output port: publishes the messages of one channel and wakes its consumers.
pub struct Output<T: Message> {
    channel: String,
    publisher: Rc<Publisher<Svc, [T], MessageHeader>>,
    _service: PubSubService<T>,
    wake: Vec<WakeNotifier>,
    run_id: u64,
    last: MessageHeader,
    sent: u64,
    closed: bool,
}

impl<T: Message> Output<T> {
    pub(crate) fn open(
        node: &Node<Svc>,
        session: &Session,
        plan: &ChannelPlan,
        qos: Qos,
        run_id: u64,
        stop: Arc<AtomicBool>,
    ) -> Result<Output<T>, RuntimeError> {
        let service = open_pubsub::<T>(node, &session.channel_service(&plan.name)?, qos)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(plan.max_items as usize)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .set_backpressure_handler(move |_info: &iceoryx2::port::BackpressureInfo| {
                if stop.load(Ordering::Relaxed) {
                    BackpressureAction::DiscardDataAndFail
                } else {
                    BackpressureAction::Retry
                }
            })
            .create()
            .map_err(|e| RuntimeError::transport(&format!("publisher of '{}'", plan.name), e))?;
        let wake = plan
            .consumers
            .iter()
            .map(|c| WakeNotifier::open(node, session, c))
            .collect::<Result<_, _>>()?;
        Ok(Output {
            channel: plan.name.clone(),
            publisher: Rc::new(publisher),
            _service: service,
            wake,
            run_id,
            last: MessageHeader {
                run_id,
                ..Default::default()
            },
            sent: 0,
            closed: false,
        })
    }

    /// The port, for connecting it during start-up.
    pub(crate) fn connector(&self) -> Rc<dyn UpdateConnections> {
        self.publisher.clone()
    }

    /// Publishes one message of `items` for `step` at simulated time `sim_time_s`.
    pub fn send(&mut self, step: u64, sim_time_s: f64, items: &[T]) -> Result<(), RuntimeError> {
        self.send_from_fn(step, sim_time_s, items.len(), |i| items[i])
    }

    /// Publishes one message of `len` items, item `i` written in place by `item(i)`.
    pub fn send_from_fn(
        &mut self,
        step: u64,
        sim_time_s: f64,
        len: usize,
        item: impl FnMut(usize) -> T,
    ) -> Result<(), RuntimeError> {
        if self.closed {
            return Err(RuntimeError::Transport(format!(
                "'{}' was already closed",
                self.channel
            )));
        }
        let header = MessageHeader {
            run_id: self.run_id,
            step,
            sim_time_s,
            end_of_stream: false,
        };
        self.publish(header, len, item)?;
        self.sent += 1;
        self.last = header;
        Ok(())
    }

    /// Publishes a message with a header given whole — run id included — as a player forwarding
    /// recorded messages does, so that they arrive exactly as they were recorded.
    pub fn forward(&mut self, header: &MessageHeader, items: &[T]) -> Result<(), RuntimeError> {
        if self.closed {
            return Err(RuntimeError::Transport(format!(
                "'{}' was already closed",
                self.channel
            )));
        }
        let header = MessageHeader {
            end_of_stream: false,
            ..*header
        };
        self.publish(header, items.len(), |i| items[i])?;
        self.sent += 1;
        self.last = header;
        Ok(())
    }

    /// Sends the end-of-stream marker (no items; step and time of the last message) and closes.
    pub fn end_of_stream(&mut self) -> Result<(), RuntimeError> {
        if self.closed {
            return Ok(());
        }
        let header = MessageHeader {
            end_of_stream: true,
            ..self.last
        };
        self.publish(header, 0, |_| {
            unreachable!("no items in an end-of-stream marker")
        })?;
        self.closed = true;
        Ok(())
    }

    fn publish(
        &mut self,
        header: MessageHeader,
        len: usize,
        item: impl FnMut(usize) -> T,
    ) -> Result<(), RuntimeError> {
        let mut sample = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| RuntimeError::transport(&format!("loan on '{}'", self.channel), e))?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_fn(item);
        match sample.send() {
            Ok(_) => {}
            Err(iceoryx2::port::SendError::UnableToDeliver) => return Err(RuntimeError::Stopping),
            Err(e) => {
                return Err(RuntimeError::transport(
                    &format!("send on '{}'", self.channel),
                    e,
                ));
            }
        }
        for w in &self.wake {
            w.notify()?;
        }
        Ok(())
    }

    /// Number of data messages sent.
    pub fn sent(&self) -> u64 {
        self.sent
    }

    /// The channel name.
    pub fn channel(&self) -> &str {
        &self.channel
    }
}

/// An output of any message type, to close a node's outputs together.
pub trait CloseOutput {
    /// Sends the end-of-stream marker and closes (see [`Output::end_of_stream`]).
    fn close(&mut self) -> Result<(), RuntimeError>;
}

impl<T: Message> CloseOutput for Output<T> {
    fn close(&mut self) -> Result<(), RuntimeError> {
        self.end_of_stream()
    }
}

/// Closes every output given (the `None`s are unwired optional outputs).
pub fn close_all(outputs: &mut [Option<&mut dyn CloseOutput>]) -> Result<(), RuntimeError> {
    for o in outputs.iter_mut().flatten() {
        o.close()?;
    }
    Ok(())
}
