//! # brash-runtime — what every node process runs on
//!
//! A node is an ordinary process. It is started as `PROGRAM --plan PLAN.json --node NAME
//! --session TOKEN` (the launcher does that), opens its inputs and outputs by channel name, tells
//! the launcher it is ready, waits for the start, and then runs a short loop:
//!
//! ```no_run
//! use brash_runtime::{NodeContext, Wake};
//! use brash_schemas::messages::HotSpotStress;
//!
//! fn run(ctx: &mut NodeContext) -> Result<(), brash_runtime::RuntimeError> {
//!     let mut input = ctx.input::<HotSpotStress>("hot_spot_stress")?;
//!     let mut output = ctx.output::<HotSpotStress>("stress_envelope")?;
//!     ctx.start()?;
//!     while !input.is_finished() {
//!         if ctx.wait()? == Wake::Stop { break; }
//!         while let Some(msg) = input.try_recv()? {
//!             if msg.is_end_of_stream() { continue; }
//!             output.send(msg.header().step, msg.header().sim_time_s, msg.items())?;
//!         }
//!     }
//!     output.end_of_stream()?;
//!     ctx.finish()
//! }
//! ```
//!
//! What the runtime guarantees:
//! * **Typed channels** over iceoryx2 0.10 shared memory: a message is a
//!   [`MessageHeader`](brash_schemas::MessageHeader) (the iceoryx2 user header) and a slice of one
//!   [`Message`](brash_schemas::Message) type; opening a channel checks the type against the plan.
//! * **Lossless by default**: safe overflow is off and publishers retry until delivered, so a slow
//!   consumer slows its producer instead of losing messages (`overflow = "discard"` opts out).
//!   Producers start only after every node is ready, so no consumer misses the first messages.
//! * **No busy polling**: a node sleeps on its own wake-up event, which every producer feeding it
//!   notifies after each message.
//! * **Isolation**: every run has its own session token, used both as the service-name prefix and
//!   as the iceoryx2 file prefix and root directory, so two runs on one machine never cross-talk and
//!   a run's shared memory can be found and removed ([`Session::remove_leftovers`]).
//! * **Clean shutdown** on SIGINT/SIGTERM/SIGHUP and on the launcher's stop command: [`NodeContext::wait`]
//!   returns [`Wake::Stop`] and a producer blocked on a full consumer gives up.

#![warn(missing_docs)]

mod args;
mod context;
mod error;
mod launcher_link;
mod ports;
mod session;

mod report;

pub use args::NodeArgs;
pub use context::{NodeContext, Wake, run_node};
pub use error::RuntimeError;
pub use launcher_link::{LauncherLink, StatusEvent};
pub use ports::{CloseOutput, Input, Output, Received, close_all};
pub use report::write_report;
pub use session::Session;
