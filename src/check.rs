//! The built-in nodes' parameters checked before any process starts: a misspelt key, a value
//! out of range or a sub-condition not in Table 1 is refused with exit code 2 naming the file,
//! the node's key and what is allowed — instead of a node exiting after the run has begun.
//!
//! Each node kind's own parameter type and its checks are used (the same code the node runs),
//! so what passes here is what the node accepts.

use brash_launch::{NodeLaunch, NodePlan, Plan};

use crate::error::CliError;

fn decode<P: serde::de::DeserializeOwned>(node: &NodePlan) -> Result<P, String> {
    serde_json::from_value(node.params.clone()).map_err(|e| e.to_string())
}

/// One node's parameters.
fn check_node(plan: &Plan, node: &NodePlan, kind: &str) -> Result<(), String> {
    match kind {
        "dem" => {
            let p: brash_dem::node::DemParams = decode(node)?;
            p.check()
        }
        "fem" => {
            let p: brash_fem::params::FemParams = decode(node)?;
            let scene = crate::scene::resolve(plan).ok().flatten();
            let own = p.own_hull().map_err(|e| e.to_string())?;
            if let (Some(own), Some(scene)) = (&own, &scene)
                && *own != scene.hull
            {
                return Err(format!(
                    "hull: the FEM node's hull differs from the DEM scene's ({}): give the same hull to both, or none to the FEM node",
                    scene.owner
                ));
            }
            let hull = match own {
                Some(h) => h,
                None => scene.as_ref().map(|s| s.hull).ok_or_else(|| {
                    "no hull: give hull or hull_params (no DEM node in this run)".to_string()
                })?,
            };
            let dt = scene.map_or(1.0, |s| s.load_interval_s);
            p.settings(&hull, dt).map_err(|e| e.to_string())?;
            Ok(())
        }
        "fatigue" => {
            let p: brash_fatigue::params::FatigueParams = decode(node)?;
            p.check().map_err(|e| e.to_string())
        }
        "coupler" => {
            let p: brash_coupler::params::CouplerParams = decode(node)?;
            p.check()?;
            p.fluid_model(node.inputs.iter().any(|i| i == "flow_field"))?;
            Ok(())
        }
        "fluid" => {
            let p: brash_fluid::params::FluidParams = decode(node)?;
            p.check()?;
            let scene = crate::scene::resolve(plan).ok().flatten();
            let hull = p.hull(scene.as_ref())?;
            p.speed_kn(scene.as_ref())?;
            brash_fluid::params::grid_box(&hull, &p.grid)?;
            Ok(())
        }
        _ => Ok(()),
    }
}

/// Checks every built-in node's parameters in `plan` (from `file`).
pub fn check_plan(plan: &Plan, file: &str) -> Result<(), CliError> {
    for node in &plan.nodes {
        if let NodeLaunch::Builtin(kind) = &node.launch {
            check_node(plan, node, kind).map_err(|why| {
                CliError::Input(format!("{file}: nodes.{}.params: {why}", node.name))
            })?;
        }
    }
    Ok(())
}
