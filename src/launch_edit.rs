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
