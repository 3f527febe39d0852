//! Editing a launch file's TOML before it is resolved: derived runs (`brash converge`'s ice
//! runs, `brash study`'s sub-conditions) are the user's launch file with a few keys set.

use crate::error::CliError;

/// Sets `nodes.NODE.params.KEY = value` in a launch file's table, `KEY` dotted
/// (`scene.ice.concentration`); tables on the way are created. `file` names the file in errors.
pub fn set_node_param(
    doc: &mut toml::Table,
    file: &str,
    node: &str,
    key: &str,
    value: toml::Value,
) -> Result<(), CliError> {
    let input = CliError::Input;
    let params = doc
        .get_mut("nodes")
        .and_then(|n| n.as_table_mut())
        .and_then(|n| n.get_mut(node))
        .and_then(|n| n.as_table_mut())
        .ok_or_else(|| input(format!("{file}: no node '{node}' to set {key} on")))?
        .entry("params")
        .or_insert_with(|| toml::Value::Table(Default::default()));
    let mut slot = params;
    let parts: Vec<&str> = key.split('.').collect();
    for part in &parts[..parts.len() - 1] {
        slot = slot
            .as_table_mut()
            .ok_or_else(|| {
                input(format!(
                    "{file}: nodes.{node}.params.{key}: {part} is not a table"
                ))
            })?
            .entry(*part)
            .or_insert_with(|| toml::Value::Table(Default::default()));
    }
    slot.as_table_mut()
        .ok_or_else(|| {
            input(format!(
                "{file}: nodes.{node}.params.{key} is not under a table"
            ))
        })?
        .insert(parts[parts.len() - 1].into(), value);
    Ok(())
}

/// `nodes.NODE.params.KEY` of a launch file's table, `KEY` dotted, if present.
pub fn node_param<'a>(doc: &'a toml::Table, node: &str, key: &str) -> Option<&'a toml::Value> {
    let mut v = doc.get("nodes")?.get(node)?.get("params")?;
    for part in key.split('.') {
        v = v.get(part)?;
    }
    Some(v)
}

/// The launch file `text` with `brash run --set` changes applied: `NODE.KEY=VALUE` sets
/// `nodes.NODE.params.KEY`, `run.KEY=VALUE` a key of `[run]`; the value TOML or else a string.
/// `file` names the file in errors.
pub fn apply_sets(text: &str, file: &str, sets: &[String]) -> Result<String, CliError> {
    let input = CliError::Input;
    let mut doc: toml::Table =
        toml::from_str(text).map_err(|e| input(format!("{file}: {}", e.message())))?;
    for arg in sets {
        let (key, json) = crate::replay::params::parse_set(arg)?;
        let value = toml::Value::try_from(json).map_err(|e| input(format!("--set {arg}: {e}")))?;
        let (head, rest) = key.split_once('.').ok_or_else(|| {
            input(format!(
                "--set {arg}: give NODE.KEY=VALUE (e.g. fem.method=direct) or run.KEY=VALUE (e.g. run.duration_s=6)"
            ))
        })?;
        if head == "run" {
            if rest.contains('.') {
                return Err(input(format!("--set {arg}: [run] has no tables ({rest})")));
            }
            doc.entry("run")
                .or_insert_with(|| toml::Value::Table(Default::default()))
                .as_table_mut()
                .ok_or_else(|| input(format!("{file}: run is not a table")))?
                .insert(rest.to_string(), value);
        } else {
            set_node_param(&mut doc, file, head, rest, value)?;
        }
    }
    toml::to_string(&doc).map_err(|e| input(format!("{file}: {e}")))
}

#[cfg(test)]
mod set_tests {
    use super::*;

    #[test]
    fn run_sets_change_node_params_and_run_keys_and_refuse_what_is_not_there() {
        let text = "[run]\nduration_s = 300.0\n\n[nodes.fem]\nkind = \"fem\"\nparams = { method = \"impulse\" }\n";
        let changed = apply_sets(
            text,
            "t.toml",
            &[
                "fem.method=direct".into(),
                "run.duration_s=6".into(),
                "fem.structure.added_mass.model=none".into(),
            ],
        )
        .unwrap();
        let doc: toml::Table = toml::from_str(&changed).unwrap();
        assert_eq!(doc["run"]["duration_s"].as_integer(), Some(6));
        let params = &doc["nodes"]["fem"]["params"];
        assert_eq!(params["method"].as_str(), Some("direct"));
        assert_eq!(
            params["structure"]["added_mass"]["model"].as_str(),
            Some("none")
        );
        for bad in ["dem.speed_kn=3", "method=direct", "run.a.b=1"] {
            let e = apply_sets(text, "t.toml", &[bad.into()]).unwrap_err();
            assert!(
                e.to_string()
                    .contains(bad.split('=').next().unwrap().split('.').next().unwrap())
                    || e.to_string().contains("NODE.KEY"),
                "{bad}: {e}"
            );
        }
    }
}
