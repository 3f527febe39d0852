//! The built-in nodes' parameters checked before any process starts: a misspelt key, a value
//! out of range or a sub-condition not in Table 1 is refused with exit code 2 naming the file,
//! the node's key and what is allowed — instead of a node exiting after the run has begun.
//!
//! Each node kind's own parameter type and its checks are used (the same code the node runs),
//! so what passes here is what the node accepts.

use brash_launch::{NodeLaunch, NodePlan, Plan};

use crate::error::CliError;

/// Why a node's parameters are refused.
#[derive(Debug, thiserror::Error)]
enum NodeCheckError {
    /// Not the node's parameter type (a misspelt key, a wrong type).
    #[error("{0}")]
    Decode(#[from] serde_json::Error),
    /// A value not allowed.
    #[error(transparent)]
    Param(#[from] brash_schemas::ParamError),
    /// The fatigue node's settings.
    #[error(transparent)]
    Fatigue(#[from] brash_fatigue::FatigueError),
}

fn decode<P: serde::de::DeserializeOwned>(node: &NodePlan) -> Result<P, NodeCheckError> {
    Ok(serde_json::from_value(node.params.clone())?)
}

/// One node's parameters.
fn check_node(plan: &Plan, node: &NodePlan, kind: &str) -> Result<(), NodeCheckError> {
    use brash_schemas::ParamError;
    match kind {
        "dem" => {
            let p: brash_dem::node::DemParams = decode(node)?;
            p.check()?;
        }
        "fem" => {
            let p: brash_fem::params::FemParams = decode(node)?;
            let scene = crate::scene::resolve(plan).ok().flatten();
            let own = p.own_hull()?;
            if let (Some(own), Some(scene)) = (&own, &scene)
                && *own != scene.hull
            {
                return Err(ParamError::new(
                    "hull",
                    format!(
                        "the FEM node's hull differs from the DEM scene's ({}): give the same hull to both, or none to the FEM node",
                        scene.owner
                    ),
                )
                .into());
            }
            let hull = match own {
                Some(h) => h,
                None => scene.as_ref().map(|s| s.hull).ok_or_else(|| {
                    ParamError::new(
                        "hull",
                        "none given: give hull or hull_params (no DEM node in this run)",
                    )
                })?,
            };
            let dt = scene.map_or(1.0, |s| s.load_interval_s);
            let settings = p.settings(&hull, dt)?;
            // The first sample comes one load step in, so a window is complete only if it
            // ends at least one step before the run does.
            let last = plan.duration_s - settings.dt_s;
            if settings.method != brash_fem::dynamics::stream::Method::Direct
                && settings.validation_s > 0.0
                && settings.validation_s > last + 1e-9 * plan.duration_s.max(1.0)
            {
                return Err(ParamError::new(
                    "validation_s",
                    format!(
                        "{} s does not end before the run's last sample ({last} s): the verdict on the reduced method would come after all its stresses were published, and the damage could not be flagged; give a window of at most {last} s (or method = \"direct\")",
                        settings.validation_s
                    ),
                )
                .into());
            }
        }
        "fatigue" => {
            let p: brash_fatigue::params::FatigueParams = decode(node)?;
            p.check()?;
        }
        "coupler" => {
            let p: brash_coupler::params::CouplerParams = decode(node)?;
            p.check()?;
            p.fluid_model(node.inputs.iter().any(|i| i == "flow_field"))?;
        }
        "fluid" => {
            let p: brash_fluid::params::FluidParams = decode(node)?;
            p.check()?;
            let scene = crate::scene::resolve(plan).ok().flatten();
            let hull = p.hull(scene.as_ref())?;
            p.speed_kn(scene.as_ref())?;
            brash_fluid::params::grid_box(&hull, &p.grid)?;
        }
        _ => {}
    }
    Ok(())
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
