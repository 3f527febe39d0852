//! The launcher's side of run control: start and stop the nodes, hear their status.

use brash_launch::Plan;
use brash_schemas::MessageHeader;
use brash_schemas::messages::{NodeStatus, RunControl};
use iceoryx2::node::Node;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;

use crate::ports::{PubSubService, Qos, Svc, WakeListener, WakeNotifier, create_node, open_pubsub};
use crate::{RuntimeError, Session};

/// Name of the launcher's wake-up event (not a valid node name, so it cannot collide).
pub(crate) const LAUNCHER_WAKE: &str = "_launcher";

pub(crate) fn control_qos(plan: &Plan) -> Qos {
    Qos {
        buffer: 8,
        history: 0,
        safe_overflow: false,
        max_publishers: 1,
        max_subscribers: plan.nodes.len(),
    }
}

pub(crate) fn status_qos(plan: &Plan) -> Qos {
    Qos {
        buffer: 1024,
        history: 0,
        safe_overflow: false,
        max_publishers: plan.nodes.len(),
        max_subscribers: 1,
    }
}

/// A status message from a node.
#[derive(Debug, Clone, Copy)]
pub struct StatusEvent {
    /// Node index in the plan.
    pub node_index: usize,
    /// One of the [`NodeStatus`] states.
    pub state: u32,
    /// The node's step.
    pub step: u64,
    /// The node's simulated time, s.
    pub sim_time_s: f64,
}

/// The launcher's run-control ports. Open it before starting any node process.
pub struct LauncherLink {
    _node: Node<Svc>,
    wake: WakeListener,
    _control_service: PubSubService<RunControl>,
    control: Publisher<Svc, [RunControl], MessageHeader>,
    _status_service: PubSubService<NodeStatus>,
    status: Subscriber<Svc, [NodeStatus], MessageHeader>,
    node_wakes: Vec<WakeNotifier>,
    run_id: u64,
}

impl LauncherLink {
    /// Opens run control for `plan` in `session`.
    pub fn open(plan: &Plan, session: &Session) -> Result<LauncherLink, RuntimeError> {
        let node = create_node(session)?;
        let wake = WakeListener::open(&node, session, LAUNCHER_WAKE)?;
        let control_service =
            open_pubsub::<RunControl>(&node, &session.control_service("run")?, control_qos(plan))?;
        let control = control_service
            .publisher_builder()
            .create()
            .map_err(|e| RuntimeError::transport("run-control publisher", e))?;
        let status_service = open_pubsub::<NodeStatus>(
            &node,
            &session.control_service("status")?,
            status_qos(plan),
        )?;
        let status = status_service
            .subscriber_builder()
            .buffer_size(1024)
            .create()
            .map_err(|e| RuntimeError::transport("status subscriber", e))?;
        let node_wakes = plan
            .nodes
            .iter()
            .map(|n| WakeNotifier::open(&node, session, &n.name))
            .collect::<Result<_, _>>()?;
        Ok(LauncherLink {
            _node: node,
            wake,
            _control_service: control_service,
            control,
            _status_service: status_service,
            status,
            node_wakes,
            run_id: plan.run_id,
        })
    }

    /// Sleeps until a node reports something, at most `timeout`.
    pub fn wait(&self, timeout: std::time::Duration) {
        self.wake.wait(timeout);
    }

    /// Every status message received since the last call.
    pub fn drain_status(&self) -> Result<Vec<StatusEvent>, RuntimeError> {
        let mut out = Vec::new();
        while let Some(s) = self
            .status
            .receive()
            .map_err(|e| RuntimeError::transport("status", e))?
        {
            for st in s.payload() {
                out.push(StatusEvent {
                    node_index: st.node_index as usize,
                    state: st.state,
                    step: st.step,
                    sim_time_s: st.sim_time_s,
                });
            }
        }
        Ok(out)
    }

    /// Tells every node to connect its ports.
    pub fn connect(&self) -> Result<(), RuntimeError> {
        self.command(RunControl::CONNECT)
    }

    /// Tells every node to start.
    pub fn start(&self) -> Result<(), RuntimeError> {
        self.command(RunControl::START)
    }

    /// Tells every node that the run is over: they may exit.
    pub fn exit(&self) -> Result<(), RuntimeError> {
        self.command(RunControl::EXIT)
    }

    /// Tells every node to stop.
    pub fn stop(&self) -> Result<(), RuntimeError> {
        self.command(RunControl::STOP)
    }

    fn command(&self, command: u32) -> Result<(), RuntimeError> {
        let mut sample = self
            .control
            .loan_slice_uninit(1)
            .map_err(|e| RuntimeError::transport("run control", e))?;
        *sample.user_header_mut() = MessageHeader {
            run_id: self.run_id,
            ..Default::default()
        };
        sample
            .write_from_fn(|_| RunControl {
                command,
                reserved: 0,
            })
            .send()
            .map_err(|e| RuntimeError::transport("run control", e))?;
        for w in &self.node_wakes {
            w.notify()?;
        }
        Ok(())
    }
}
