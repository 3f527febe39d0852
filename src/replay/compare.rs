//! Comparing a node's replayed outputs with its recorded ones, bit for bit.

use std::collections::BTreeMap;

use brash_recording::Recording;
use serde_json::Value;

use crate::error::CliError;

/// Result of a comparison.
pub enum Report {
    /// Every compared message is identical.
    Identical {
        /// Channels compared.
        channels: usize,
        /// Messages compared.
        messages: u64,
    },
    /// The first divergence, described for the user.
    Diverged(String),
}

/// Compares `channels` of `fresh` against `recorded`. Without a window every recorded message must
/// be reproduced, in order; with one, each fresh message is compared with the recorded message of
/// the same step.
pub fn compare(
    recorded: &Recording,
    fresh: &Recording,
    channels: &[String],
    window: bool,
) -> Result<Report, CliError> {
    let mut total = 0;
    let mut compared_channels = 0;
    for channel in channels {
        if recorded
            .channel(channel)
            .and_then(|c| brash_schemas::MessageType::from_name(&c.schema_name).ok())
            .is_some_and(|t| t.is_wall_clock())
        {
            eprintln!(
                "brash: replay check: output '{channel}' holds wall-clock timings, which differ from run to run; not compared"
            );
            continue;
        }
        let Some(rec_info) = recorded.channel(channel).filter(|c| c.is_complete()) else {
            eprintln!(
                "brash: replay check: output '{channel}' was not recorded exactly in the original run; not compared"
            );
            continue;
        };
        let old = messages_by_step(recorded, rec_info.id)?;
        let new = match fresh.channel(channel) {
            Some(c) => messages_by_step(fresh, c.id)?,
            None => Vec::new(),
        };
        compared_channels += 1;
        if !window && old.len() != new.len() {
            let first_missing = old
                .get(new.len())
                .map(|(s, _)| format!(" (first missing: step {s})"))
                .unwrap_or_default();
            return Ok(Report::Diverged(format!(
                "channel '{channel}': recorded {} messages, replay produced {}{first_missing}",
                old.len(),
                new.len()
            )));
        }
        let by_step: BTreeMap<u64, &Vec<u8>> = old.iter().map(|(s, d)| (*s, d)).collect();
        for (i, (step, data)) in new.iter().enumerate() {
            let original = if window {
                by_step.get(step).copied()
            } else {
                Some(&old[i].1)
            };
            let Some(original) = original else {
                return Ok(Report::Diverged(format!(
                    "channel '{channel}', step {step}: not in the recording"
                )));
            };
            total += 1;
            if original != data {
                let a: Value = serde_json::from_slice(original)
                    .map_err(|e| CliError::Failed(e.to_string()))?;
                let b: Value =
                    serde_json::from_slice(data).map_err(|e| CliError::Failed(e.to_string()))?;
                let (field, va, vb) =
                    first_difference(&a, &b, String::new()).unwrap_or_else(|| {
                        (
                            "(encoding)".into(),
                            String::from_utf8_lossy(original).into(),
                            String::from_utf8_lossy(data).into(),
                        )
                    });
                return Ok(Report::Diverged(format!(
                    "channel '{channel}', step {step}, field {field}: recorded {va}, replayed {vb}"
                )));
            }
        }
    }
    Ok(Report::Identical {
        channels: compared_channels,
        messages: total,
    })
}

fn messages_by_step(rec: &Recording, channel_id: u16) -> Result<Vec<(u64, Vec<u8>)>, CliError> {
    rec.messages()
        .filter(|m| m.channel_id == channel_id)
        .map(|m| {
            let v: Value = serde_json::from_slice(&m.data)
                .map_err(|e| CliError::Failed(format!("{}: {e}", rec.path().display())))?;
            Ok((
                v["header"]["step"].as_u64().unwrap_or(0),
                m.data.into_owned(),
            ))
        })
        .collect()
}

/// The first leaf where `a` and `b` differ: (path, a, b). Numbers are compared as written, which
/// for `f64` is bit-exact (shortest round-trip form; `-0.0` and `0.0` differ).
fn first_difference(a: &Value, b: &Value, path: String) -> Option<(String, String, String)> {
    let show = |v: &Value| match v {
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{n} (bits {:#018x})", f.to_bits()),
            _ => n.to_string(),
        },
        other => other.to_string(),
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = first_difference(va, vb, p) {
                            return Some(d);
                        }
                    }
                    None => return Some((p, show(va), "(missing)".into())),
                }
            }
            y.keys()
                .find(|k| !x.contains_key(*k))
                .map(|k| (format!("{path}.{k}"), "(missing)".into(), show(&y[k])))
        }
        (Value::Array(x), Value::Array(y)) => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                if let Some(d) = first_difference(va, vb, format!("{path}[{i}]")) {
                    return Some(d);
                }
            }
            (x.len() != y.len()).then(|| {
                (
                    format!("{path}.length"),
                    x.len().to_string(),
                    y.len().to_string(),
                )
            })
        }
        (Value::Number(x), Value::Number(y)) => {
            (x.to_string() != y.to_string()).then(|| (path, show(a), show(b)))
        }
        _ => (a != b).then(|| (path, show(a), show(b))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_zero_differs_from_zero() {
        let a: Value = serde_json::from_str(r#"{"items":[{"x":0.0}]}"#).unwrap();
        let b: Value = serde_json::from_str(r#"{"items":[{"x":-0.0}]}"#).unwrap();
        let (path, _, _) = first_difference(&a, &b, String::new()).unwrap();
        assert_eq!(path, "items[0].x");
    }

    #[test]
    fn last_bit_difference_is_found() {
        let x = 0.1f64;
        let y = f64::from_bits(x.to_bits() + 1);
        let a: Value = serde_json::from_str(&format!(r#"{{"h":1,"v":[1.0,{x}]}}"#)).unwrap();
        let b: Value = serde_json::from_str(&format!(r#"{{"h":1,"v":[1.0,{y}]}}"#)).unwrap();
        assert_eq!(first_difference(&a, &b, String::new()).unwrap().0, "v[1]");
        assert!(first_difference(&a, &a, String::new()).is_none());
    }
}
