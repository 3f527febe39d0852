//! # brash-schemas — the one wire contract
//!
//! Every message that crosses a process boundary in brash is defined here, once:
//!
//! * [`MessageHeader`] — carried by every message as the iceoryx2 *user header*: run id, step and
//!   simulated time, and the end-of-stream marker.
//! * The element types of the channels ([`messages`]): a message on a channel is a header plus a
//!   slice of elements of one `#[repr(C)]`, `ZeroCopySend` type (iceoryx2's derive, with the `zero-copy` feature) —
//!   no heap pointers, so it can live in shared memory.
//! * [`MessageType`] — the closed list of element types, each with a stable type name and a version.
//! * [`CATALOGUE`] — every channel of the pipeline: name, type, producer, consumers, record policy.
//! * [`envelope`] — the single JSON encoding used in recordings (`{"header": …, "items": […]}`) and
//!   its JSON Schema, decoded in one place.
//!
//! Units are SI throughout; every field name carries its unit (`_m`, `_n`, `_pa`, `_s` …).

#![warn(missing_docs)]

mod catalogue;
pub mod envelope;
mod header;
mod message_type;
pub mod messages;
mod param_error;
pub mod validity;

pub use catalogue::{CATALOGUE, ChannelSpec, DefaultRecord, catalogue_entry};
pub use header::MessageHeader;
pub use message_type::{Message, MessageType, UnknownMessageType};
pub use param_error::ParamError;
