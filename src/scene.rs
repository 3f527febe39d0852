//! The scene the nodes share ([`brash_hull::ShipScene`]), resolved by the launcher from the node
//! that owns it — the run's DEM node — and put in the plan every node receives (and the
//! recorder records). A run without a DEM node has none.

use brash_launch::{NodeLaunch, Plan};

/// The scene of `plan`'s DEM node, or `None` without one; an error names the node and the key.
pub fn resolve(plan: &Plan) -> Result<Option<brash_hull::ShipScene>, String> {
    let Some(dem) = plan
        .nodes
        .iter()
        .find(|n| matches!(&n.launch, NodeLaunch::Builtin(k) if k == "dem"))
    else {
        return Ok(None);
    };
    let params: brash_dem::node::DemParams = serde_json::from_value(dem.params.clone())
        .map_err(|e| format!("nodes.{}.params: {e}", dem.name))?;
    params
        .scene
        .ship_scene(
            &dem.name,
            params.load_interval_s,
            params.coupling_interval_s,
        )
        .map(Some)
        .map_err(|e| format!("nodes.{}.params: scene: {e}", dem.name))
}

/// `plan` with its scene resolved (unchanged when it has one already, e.g. a recorded plan).
pub fn with_scene(plan: &Plan) -> Result<std::borrow::Cow<'_, Plan>, String> {
    if plan.scene.is_some() {
        return Ok(std::borrow::Cow::Borrowed(plan));
    }
    let scene = resolve(plan)?;
    if scene.is_none() {
        return Ok(std::borrow::Cow::Borrowed(plan));
    }
    let mut owned = plan.clone();
    owned.scene = scene;
    Ok(std::borrow::Cow::Owned(owned))
}
