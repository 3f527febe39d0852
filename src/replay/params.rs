//! `brash replay --set KEY=VALUE` and `--params FILE`: the replayed node's parameters changed
//! before it starts — e.g. the fatigue node fed an imported measurement with its sub-condition
//! and S–N curve. The changed node is checked like a launch file's (unknown keys and values out
//! of range refused, exit 2) and recorded with the replay's plan.

use std::path::Path;

use crate::error::CliError;

/// A `--set` argument: `KEY=VALUE`, the key dotted (`mean_stress.rule`), the value TOML
/// (`5`, `2.5e8`, `"D-air"`, `[1, 2]`, `{ rule = "goodman" }`) or else taken as a string
/// (`curve=D-air`).
pub fn parse_set(arg: &str) -> Result<(String, serde_json::Value), CliError> {
    let bad = |m: String| CliError::Input(format!("--set {arg}: {m}"));
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| bad("give KEY=VALUE, e.g. --set sub_condition=5".into()))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
        return Err(bad(format!("'{key}' is not a key (dotted names: a.b.c)")));
    }
    let value = value.trim();
    let parsed = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let json = serde_json::to_value(parsed).map_err(|e| bad(e.to_string()))?;
    Ok((key.to_string(), json))
}

/// Sets `key` (dotted) in `params` (a JSON object; tables on the way are created).
fn set(
    params: &mut serde_json::Value,
    key: &str,
    value: serde_json::Value,
    shown: &str,
) -> Result<(), CliError> {
    let mut slot = params;
    let parts: Vec<&str> = key.split('.').map(str::trim).collect();
    for part in &parts[..parts.len() - 1] {
        if slot.is_null() {
            *slot = serde_json::json!({});
        }
        slot = slot
            .as_object_mut()
            .ok_or_else(|| CliError::Input(format!("{shown}: {key}: {part} is not a table")))?
            .entry(part.to_string())
            .or_insert(serde_json::Value::Null);
    }
    if slot.is_null() {
        *slot = serde_json::json!({});
    }
    slot.as_object_mut()
        .ok_or_else(|| CliError::Input(format!("{shown}: {key} is not under a table")))?
        .insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// Every leaf of a TOML table as (dotted key, value).
fn leaves(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => leaves(&key, t, out),
            v => out.push((key, v.clone())),
        }
    }
}

/// `params` with the keys of `params_file` (a TOML table of the node's parameters, as under
/// `[nodes.NAME.params]` in a launch file) and then every `--set` applied, in that order.
pub fn apply(
    params: &mut serde_json::Value,
    params_file: Option<&Path>,
    sets: &[String],
) -> Result<(), CliError> {
    if let Some(path) = params_file {
        let shown = path.display().to_string();
        let size = std::fs::metadata(path)
            .map_err(|e| CliError::Input(format!("--params {shown}: {e}")))?
            .len();
        if size > brash_launch::MAX_LAUNCH_FILE_BYTES {
            return Err(CliError::Input(format!(
                "--params {shown}: {size} bytes; a parameter file is limited to {} bytes",
                brash_launch::MAX_LAUNCH_FILE_BYTES
            )));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::Input(format!("--params {shown}: {e}")))?;
        let table: toml::Table =
            toml::from_str(&text).map_err(|e| CliError::Input(format!("--params {shown}: {e}")))?;
        let mut all = Vec::new();
        leaves("", &table, &mut all);
        for (key, v) in all {
            let json = serde_json::to_value(v)
                .map_err(|e| CliError::Input(format!("--params {shown}: {key}: {e}")))?;
            set(params, &key, json, &format!("--params {shown}"))?;
        }
    }
    for arg in sets {
        let (key, value) = parse_set(arg)?;
        set(params, &key, value, &format!("--set {arg}"))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_or_else_strings_and_keys_are_dotted() {
        let mut p = serde_json::json!({ "curve": "D-air", "mean_stress": { "rule": "none" } });
        apply(
            &mut p,
            None,
            &[
                "sub_condition=5".into(),
                "curve=F-seawater-cp".into(),
                "mean_stress.ultimate_pa = 4.9e8".into(),
                "mean_stress.rule=\"goodman\"".into(),
            ],
        )
        .unwrap();
        assert_eq!(
            p,
            serde_json::json!({ "curve": "F-seawater-cp", "sub_condition": 5,
                "mean_stress": { "rule": "goodman", "ultimate_pa": 4.9e8 } })
        );
        assert!(parse_set("sub_condition").is_err());
        assert!(parse_set("a..b=1").is_err());
        let mut q = serde_json::json!({ "curve": "D-air" });
        let e = apply(&mut q, None, &["curve.x=1".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("curve.x is not under a table"), "{e}");
    }
}
