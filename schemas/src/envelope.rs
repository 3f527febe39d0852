//! The recorded form of a message: JSON `{"header": {…}, "items": […]}` with a JSON Schema.
//!
//! JSON with a JSON Schema is decoded by Foxglove without plugins and by any MCAP reader. Numbers
//! are written in the shortest form that parses back to the same `f64` (and parsed with
//! `serde_json`'s `float_roundtrip`), so values round-trip bit-exactly. Non-finite values have no
//! JSON form and are refused with an error naming the field.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::{Message, MessageHeader, MessageType};

/// Owned form of one message: header and items.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Envelope<T> {
    /// The message header.
    pub header: MessageHeader,
    /// The elements of the message.
    pub items: Vec<T>,
}

/// Errors of encoding and decoding recorded messages.
#[derive(Debug, thiserror::Error)]
pub enum EnvelopeError {
    /// A value is NaN or infinite.
    #[error(
        "non-finite value at {path} (JSON has no NaN or infinity; the producer must not send it)"
    )]
    NonFinite {
        /// JSON path of the value, e.g. `items[3].force_n[1]`.
        path: String,
    },
    /// The JSON does not match the schema.
    #[error("cannot decode {schema} message: {source}")]
    Decode {
        /// The schema name expected.
        schema: &'static str,
        /// What serde said.
        #[source]
        source: serde_json::Error,
    },
}

/// Encodes one message as JSON bytes.
pub fn encode<T: Message>(header: &MessageHeader, items: &[T]) -> Result<Vec<u8>, EnvelopeError> {
    #[derive(Serialize)]
    struct EnvelopeRef<'a, T> {
        header: &'a MessageHeader,
        items: &'a [T],
    }
    check_finite_header(header)?;
    let bytes = serde_json::to_vec(&EnvelopeRef { header, items }).expect("plain data serializes");
    // serde_json writes NaN and infinity as `null`; none of our fields is nullable, so a `null`
    // can only come from a non-finite number. Find it to name it.
    if bytes.windows(4).any(|w| w == b"null") {
        let value: serde_json::Value = serde_json::from_slice(&bytes).expect("just written");
        if let Some(path) = find_null(&value, String::new()) {
            return Err(EnvelopeError::NonFinite { path });
        }
    }
    Ok(bytes)
}

/// Decodes one message from JSON bytes.
pub fn decode<T: Message>(bytes: &[u8]) -> Result<Envelope<T>, EnvelopeError> {
    serde_json::from_slice(bytes).map_err(|source| EnvelopeError::Decode {
        schema: T::TYPE.schema_name(),
        source,
    })
}

/// The JSON Schema (draft 2020-12, sub-schemas inlined) of the envelope of a message type.
pub fn json_schema(message: MessageType) -> String {
    crate::with_message_type!(message, T => json_schema_of::<T>())
}

fn json_schema_of<T: Message>() -> String {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let mut schema = generator.into_root_schema_for::<Envelope<T>>();
    schema.insert("title".into(), T::TYPE.schema_name().into());
    serde_json::to_string_pretty(&schema).expect("schema serializes")
}

fn check_finite_header(header: &MessageHeader) -> Result<(), EnvelopeError> {
    if header.sim_time_s.is_finite() {
        Ok(())
    } else {
        Err(EnvelopeError::NonFinite {
            path: "header.sim_time_s".into(),
        })
    }
}

fn find_null(value: &serde_json::Value, path: String) -> Option<String> {
    match value {
        serde_json::Value::Null => Some(path),
        serde_json::Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, v)| find_null(v, format!("{path}[{i}]"))),
        serde_json::Value::Object(map) => map.iter().find_map(|(k, v)| {
            let p = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            find_null(v, p)
        }),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::messages::{HotSpotStress, IceLoad};

    fn header(step: u64) -> MessageHeader {
        MessageHeader {
            run_id: u64::MAX - 3,
            step,
            sim_time_s: 0.1 * step as f64,
            end_of_stream: false,
        }
    }

    #[test]
    fn f64_values_round_trip_bit_exact() {
        let awkward = [
            0.1,
            -0.0,
            1e-310,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
            -2.5e300,
            5e-324,
        ];
        let items: Vec<IceLoad> = awkward
            .iter()
            .map(|&v| IceLoad {
                bow_force_n: [v, -v, v * 0.5],
                bow_resultant_n: v,
                ..Default::default()
            })
            .collect();
        let bytes = encode(&header(7), &items).unwrap();
        let back: Envelope<IceLoad> = decode(&bytes).unwrap();
        assert_eq!(back.header.run_id, u64::MAX - 3);
        for (a, b) in items.iter().zip(&back.items) {
            for (x, y) in a.bow_force_n.iter().zip(&b.bow_force_n) {
                assert_eq!(x.to_bits(), y.to_bits(), "{x} came back as {y}");
            }
        }
    }

    #[test]
    fn non_finite_value_is_named() {
        let items = [
            HotSpotStress {
                hot_spot_id: 1,
                flags: 0,
                stress_pa: 1.0,
            },
            HotSpotStress {
                hot_spot_id: 2,
                flags: 0,
                stress_pa: f64::NAN,
            },
        ];
        let err = encode(&header(0), &items).unwrap_err();
        assert_eq!(
            err.to_string().split(' ').nth(3),
            Some("items[1].stress_pa"),
            "{err}"
        );
    }

    #[test]
    fn every_type_has_a_schema_naming_it() {
        for &t in MessageType::ALL {
            let schema: serde_json::Value = serde_json::from_str(&json_schema(t)).unwrap();
            assert_eq!(schema["title"], t.schema_name());
            assert!(schema["properties"]["items"].is_object(), "{t}: {schema}");
        }
    }

    #[cfg(feature = "zero-copy")]
    #[test]
    fn iceoryx_type_names_match_schema_names_and_versions() {
        use iceoryx2::prelude::ZeroCopySend;
        fn check<T: Message>() {
            let expected = format!("{}.v{}", T::TYPE.schema_name(), T::TYPE.version());
            assert_eq!(unsafe { <T as ZeroCopySend>::type_name() }, expected);
        }
        for &t in MessageType::ALL {
            crate::with_message_type!(t, T => check::<T>());
        }
    }

    #[test]
    fn catalogue_names_are_unique_and_known() {
        let mut names: Vec<_> = crate::CATALOGUE.iter().map(|c| c.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), crate::CATALOGUE.len());
        assert_eq!(
            MessageType::from_name("IceLoad").unwrap(),
            MessageType::IceLoad
        );
        assert_eq!(
            MessageType::from_name("brash.IceLoad").unwrap(),
            MessageType::IceLoad
        );
        assert!(MessageType::from_name("IceLoads").is_err());
    }
}
