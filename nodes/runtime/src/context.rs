//! The node context: one node process's view of its run.

use std::cell::RefCell;
use std::process::ExitCode;
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use brash_launch::{NodePlan, Plan};
use brash_schemas::messages::{NodeStatus, RunControl};
use brash_schemas::{Message, MessageHeader};
use iceoryx2::node::Node;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use serde::de::DeserializeOwned;

use crate::launcher_link::{LAUNCHER_WAKE, control_qos, status_qos};
use crate::ports::{PubSubService, Qos, Svc, WakeListener, WakeNotifier, create_node, open_pubsub};
use crate::{Input, NodeArgs, Output, RuntimeError, Session};

/// Why [`NodeContext::wait`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// Something may be waiting on an input (or the wait timed out): drain the inputs.
    Woken,
    /// The run is stopping (signal or launcher command): close the outputs and return.
    Stop,
}

/// How long [`NodeContext::wait`] sleeps at most before looking at the stop flag again.
const WAIT_SLICE: Duration = Duration::from_millis(100);
/// Minimum wall time between two progress reports of a node.
const STATUS_INTERVAL: Duration = Duration::from_millis(100);

/// One node process's handle on its run: the plan, its ports and run control.
pub struct NodeContext {
    plan: Plan,
    index: usize,
    session: Session,
    node: Node<Svc>,
    wake: WakeListener,
    _control_service: PubSubService<RunControl>,
    control: Subscriber<Svc, [RunControl], MessageHeader>,
    _status_service: PubSubService<NodeStatus>,
    status: Publisher<Svc, [NodeStatus], MessageHeader>,
    launcher_wake: WakeNotifier,
    stop: Arc<AtomicBool>,
    last_status: Option<Instant>,
    progress: (u64, f64),
    ports: RefCell<Vec<Rc<dyn UpdateConnections>>>,
    finished: bool,
}

impl NodeContext {
    /// Opens the node named in `args`: reads the plan, registers the stop signals (SIGINT,
    /// SIGTERM, SIGHUP: a closed terminal stops the node as Ctrl-C does), opens the wake-up
    /// event and run control.
    pub fn open(args: &NodeArgs) -> Result<NodeContext, RuntimeError> {
        let text = std::fs::read_to_string(&args.plan).map_err(|e| RuntimeError::Plan {
            path: args.plan.display().to_string(),
            message: e.to_string(),
        })?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| RuntimeError::Plan {
            path: args.plan.display().to_string(),
            message: e.to_string(),
        })?;
        let session = Session::from_token(&args.session)?;
        NodeContext::with_plan(plan, &args.node, session)
    }

    /// Opens the node `name` of `plan` in `session`.
    pub fn with_plan(
        plan: Plan,
        name: &str,
        session: Session,
    ) -> Result<NodeContext, RuntimeError> {
        let index = plan.node_index(name).ok_or_else(|| RuntimeError::Wiring {
            node: name.to_string(),
            message: format!("no such node in the plan (nodes: {})", node_names(&plan)),
        })?;
        let stop = Arc::new(AtomicBool::new(false));
        for sig in [
            signal_hook::consts::SIGINT,
            signal_hook::consts::SIGTERM,
            signal_hook::consts::SIGHUP,
        ] {
            signal_hook::flag::register(sig, Arc::clone(&stop)).map_err(|e| {
                RuntimeError::Transport(format!("cannot register signal handler: {e}"))
            })?;
        }
        let node = create_node(&session)?;
        let wake = WakeListener::open(&node, &session, name)?;
        let control_service =
            open_pubsub::<RunControl>(&node, &session.control_service("run")?, control_qos(&plan))?;
        let control = control_service
            .subscriber_builder()
            .create()
            .map_err(|e| RuntimeError::transport("run-control subscriber", e))?;
        let status_service = open_pubsub::<NodeStatus>(
            &node,
            &session.control_service("status")?,
            status_qos(&plan),
        )?;
        let status = status_service
            .publisher_builder()
            .create()
            .map_err(|e| RuntimeError::transport("status publisher", e))?;
        let launcher_wake = WakeNotifier::open(&node, &session, LAUNCHER_WAKE)?;
        Ok(NodeContext {
            plan,
            index,
            session,
            node,
            wake,
            _control_service: control_service,
            control,
            _status_service: status_service,
            status,
            launcher_wake,
            stop,
            last_status: None,
            progress: (0, 0.0),
            ports: RefCell::new(Vec::new()),
            finished: false,
        })
    }

    /// The run plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// This node's entry in the plan.
    pub fn node_plan(&self) -> &NodePlan {
        &self.plan.nodes[self.index]
    }

    /// This node's name.
    pub fn name(&self) -> &str {
        &self.plan.nodes[self.index].name
    }

    /// The run's seed.
    pub fn seed(&self) -> u64 {
        self.plan.seed
    }

    /// This node's parameters, decoded into `P` (use `#[serde(deny_unknown_fields)]` on `P` so
    /// that typos are refused).
    pub fn params<P: DeserializeOwned>(&self) -> Result<P, RuntimeError> {
        serde_json::from_value(self.node_plan().params.clone()).map_err(|e| RuntimeError::Params {
            node: self.name().to_string(),
            message: e.to_string(),
        })
    }

    /// Opens the input port of `channel`; the plan must route it to this node with type `T`.
    pub fn input<T: Message>(&self, channel: &str) -> Result<Input<T>, RuntimeError> {
        let plan = self.channel_plan::<T>(channel)?;
        if !plan.consumers.iter().any(|c| c == self.name()) {
            return Err(self.wiring(format!(
                "channel '{channel}' is not routed to this node (consumers: {})",
                plan.consumers.join(", ")
            )));
        }
        let input = Input::open(&self.node, &self.session, plan, Qos::of_channel(plan))?;
        self.ports.borrow_mut().push(input.connector());
        Ok(input)
    }

    /// Where a node writes its report: `given` relative to the launch file, or else beside the
    /// run's recording with the extension `extension` (e.g. `"fatigue.json"`); `None` when the
    /// run records nothing and no path is given.
    pub fn report_path(
        &self,
        given: Option<&std::path::Path>,
        extension: &str,
    ) -> Option<std::path::PathBuf> {
        given.map(|r| self.plan.base_dir().join(r)).or_else(|| {
            self.plan
                .output
                .as_ref()
                .map(|o| o.with_extension(extension))
        })
    }

    /// Opens the input port of `channel` if the plan routes it to this node (an optional port).
    pub fn input_if_wired<T: Message>(
        &self,
        channel: &str,
    ) -> Result<Option<Input<T>>, RuntimeError> {
        if self.node_plan().inputs.iter().any(|i| i == channel) {
            self.input(channel).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Opens the output port of `channel` if the plan names this node its producer (an optional
    /// port).
    pub fn output_if_wired<T: Message>(
        &self,
        channel: &str,
    ) -> Result<Option<Output<T>>, RuntimeError> {
        if self.node_plan().outputs.iter().any(|o| o == channel) {
            self.output(channel).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Opens the output port of `channel`; the plan must name this node its producer, type `T`.
    pub fn output<T: Message>(&self, channel: &str) -> Result<Output<T>, RuntimeError> {
        let plan = self.channel_plan::<T>(channel)?;
        if plan.producer != self.name() {
            return Err(self.wiring(format!(
                "channel '{channel}' is produced by '{}', not this node",
                plan.producer
            )));
        }
        let output = Output::open(
            &self.node,
            &self.session,
            plan,
            Qos::of_channel(plan),
            self.plan.run_id,
            Arc::clone(&self.stop),
        )?;
        self.ports.borrow_mut().push(output.connector());
        Ok(output)
    }

    fn channel_plan<T: Message>(
        &self,
        channel: &str,
    ) -> Result<&brash_launch::ChannelPlan, RuntimeError> {
        let plan = self
            .plan
            .channel(channel)
            .ok_or_else(|| self.wiring(format!("the plan has no channel '{channel}'")))?;
        if plan.message != T::TYPE {
            return Err(self.wiring(format!(
                "channel '{channel}' carries {} but the node opened it as {}",
                plan.message,
                T::TYPE
            )));
        }
        Ok(plan)
    }

    fn wiring(&self, message: String) -> RuntimeError {
        RuntimeError::Wiring {
            node: self.name().to_string(),
            message,
        }
    }

    /// Reports ready and waits for the launcher's start. Call it once every port is open.
    /// Returns [`Wake::Stop`] if the run was stopped before it started.
    ///
    /// Start-up has two phases: every node reports ready (ports open), then on the launcher's
    /// connect command connects every port to its peers and reports connected; only then does the
    /// launcher send start. So no producer can send before its consumers are connected.
    pub fn start(&mut self) -> Result<Wake, RuntimeError> {
        self.send_status(NodeStatus::READY)?;
        if self.wait_command(RunControl::CONNECT)? == Wake::Stop {
            return Ok(Wake::Stop);
        }
        for port in self.ports.borrow().iter() {
            port.update_connections()
                .map_err(|e| RuntimeError::transport("connect", e))?;
        }
        self.send_status(NodeStatus::CONNECTED)?;
        self.wait_command(RunControl::START)
    }

    fn wait_command(&mut self, wanted: u32) -> Result<Wake, RuntimeError> {
        loop {
            self.wake.wait(WAIT_SLICE);
            while let Some(cmd) = self
                .control
                .receive()
                .map_err(|e| RuntimeError::transport("run control", e))?
            {
                match cmd.payload().first().map(|c| c.command) {
                    Some(c) if c == wanted => return Ok(Wake::Woken),
                    Some(RunControl::STOP) => self.stop.store(true, Ordering::Relaxed),
                    _ => {}
                }
            }
            if self.stop_requested() {
                return Ok(Wake::Stop);
            }
        }
    }

    /// Sleeps until a producer feeding this node sends something, a command arrives, or a short
    /// time slice has passed.
    pub fn wait(&mut self) -> Result<Wake, RuntimeError> {
        if !self.stop_requested() {
            self.wake.wait(WAIT_SLICE);
        }
        self.poll_control()?;
        Ok(if self.stop_requested() {
            Wake::Stop
        } else {
            Wake::Woken
        })
    }

    fn poll_control(&mut self) -> Result<(), RuntimeError> {
        while let Some(cmd) = self
            .control
            .receive()
            .map_err(|e| RuntimeError::transport("run control", e))?
        {
            if cmd.payload().first().map(|c| c.command) == Some(RunControl::STOP) {
                self.stop.store(true, Ordering::Relaxed);
            }
        }
        Ok(())
    }

    /// Runs `each` on every data message of `input`, sleeping between arrivals, until the input's
    /// stream ends (returns [`Wake::Woken`]) or the run is stopped ([`Wake::Stop`]). The loop of
    /// a node with one input:
    ///
    /// ```text
    /// if ctx.consume(&mut input, |ctx, msg| { /* … */ Ok::<_, RuntimeError>(()) })? == Wake::Stop {
    ///     return Ok(());
    /// }
    /// ```
    pub fn consume<T: Message, E: From<RuntimeError>>(
        &mut self,
        input: &mut Input<T>,
        mut each: impl FnMut(&mut NodeContext, &crate::Received<T>) -> Result<(), E>,
    ) -> Result<Wake, E> {
        while !input.is_finished() {
            if self.wait()? == Wake::Stop {
                return Ok(Wake::Stop);
            }
            while let Some(msg) = input.try_recv()? {
                if msg.is_end_of_stream() {
                    break;
                }
                each(self, &msg)?;
            }
        }
        Ok(Wake::Woken)
    }

    /// True once a stop was requested (signal or launcher).
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Reports progress (at most every 100 ms of wall time; cheap to call every step).
    pub fn progress(&mut self, step: u64, sim_time_s: f64) -> Result<(), RuntimeError> {
        self.progress = (step, sim_time_s);
        if self
            .last_status
            .is_some_and(|t| t.elapsed() < STATUS_INTERVAL)
        {
            return Ok(());
        }
        self.send_status(NodeStatus::RUNNING)
    }

    /// Reports that this node is done and waits until every node of the run is done (or the run
    /// is stopped). Call it after closing every output; [`run_node`] calls it if the node did not.
    ///
    /// The wait keeps this node's ports, and so its shared memory, alive until every consumer has
    /// read everything it sent.
    pub fn finish(&mut self) -> Result<(), RuntimeError> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        self.send_status(NodeStatus::FINISHED)?;
        self.wait_command(RunControl::EXIT).map(|_| ())
    }

    fn send_status(&mut self, state: u32) -> Result<(), RuntimeError> {
        self.last_status = Some(Instant::now());
        let status = NodeStatus {
            node_index: self.index as u32,
            state,
            step: self.progress.0,
            sim_time_s: self.progress.1,
        };
        let mut sample = self
            .status
            .loan_slice_uninit(1)
            .map_err(|e| RuntimeError::transport("status", e))?;
        *sample.user_header_mut() = MessageHeader {
            run_id: self.plan.run_id,
            step: self.progress.0,
            sim_time_s: self.progress.1,
            end_of_stream: false,
        };
        sample
            .write_from_fn(|_| status)
            .send()
            .map_err(|e| RuntimeError::transport("status", e))?;
        self.launcher_wake.notify()
    }
}

fn node_names(plan: &Plan) -> String {
    plan.nodes
        .iter()
        .map(|n| n.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The `main` of a node process: parses `--plan/--node/--session` from `args`, opens the
/// context, runs `body`, and maps the outcome to an exit code. Errors are printed as one line,
/// `brash node 'NAME': …`, and exit with code 1; a run stopped on request exits with 0.
pub fn run_node<E: std::fmt::Display>(
    args: impl IntoIterator<Item = String>,
    body: impl FnOnce(&mut NodeContext) -> Result<(), E>,
) -> ExitCode {
    let args = match NodeArgs::parse(args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("brash node: {e}");
            return ExitCode::from(2);
        }
    };
    let mut ctx = match NodeContext::open(&args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("brash node '{}': {e}", args.node);
            return ExitCode::FAILURE;
        }
    };
    match body(&mut ctx).map(|()| {
        if ctx.stop_requested() {
            Ok(())
        } else {
            ctx.finish()
        }
    }) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(_)) if ctx.stop_requested() => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("brash node '{}': {e}", args.node);
            ExitCode::FAILURE
        }
        Err(_) if ctx.stop_requested() => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("brash node '{}': {e}", args.node);
            ExitCode::FAILURE
        }
    }
}
