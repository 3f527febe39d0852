//! The FEM node: the ship structure's hot-spot stresses under the ice load (paper §5.2), a short
//! loop around the transport-free [`FemStage`].
//!
//! Ports:
//!
//! | port | type | what |
//! |---|---|---|
//! | in `hull_mesh` | `HullTriangle` | once: the hull panels (where each panel's load acts) |
//! | in `ice_load_panels` | `PanelIceLoad` | every bow panel's force and moment, every load step |
//! | out `hot_spot_stress` | `HotSpotStress` | every hot spot's stress (HS1 = 1 …), one message per load step |
//! | out `hot_spots` (optional) | `HotSpotSite` | once, after the set-up: where each hot spot is (hull frame) |
//!
//! Parameters: [`crate::params`]. The model is built, assembled and its modes found (or read
//! from the cache, [`crate::dynamics::mode_cache`]) after the start (the launcher waits a
//! limited time for every node to be ready, while the coupler simply blocks on this node's
//! input until it reads); each bow panel's six load patterns are mapped onto the shell the
//! first time the panel appears. Once running, the node takes every load off its channel as
//! it comes and computes one sample between takes, so that a slow stretch (the validation
//! window's direct Newmark) queues here instead of stalling the DEM–coupler loop.

use std::collections::VecDeque;

use brash_hull::HullParams;
use brash_runtime::{CloseOutput, Input, NodeContext, RuntimeError, Wake, close_all};
use brash_schemas::messages::{HotSpotSite, HotSpotStress, HullTriangle, PanelIceLoad};

use crate::params::{FemParams, ParamError};
use crate::ship::ShipStructure;
use crate::stage::{FemError, FemModel, FemStage};

/// Errors of the FEM node.
#[derive(Debug, thiserror::Error)]
pub enum FemNodeError {
    /// Transport.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// A parameter.
    #[error("params: {0}")]
    Params(#[from] ParamError),
    /// The stage.
    #[error(transparent)]
    Stage(#[from] FemError),
}

/// The hull: the node's own `hull_params` or `hull`, which must then match the run's scene's;
/// else the scene's (resolved from the DEM node by the launcher, recorded with the plan, so a
/// replay of this node sees it too).
fn hull_of(ctx: &NodeContext, params: &FemParams) -> Result<HullParams, FemNodeError> {
    let own = params.own_hull()?;
    let dem = ctx.plan().scene.as_ref().map(|s| s.hull);
    match (own, dem) {
        (Some(own), Some(dem)) if own != dem => Err(FemNodeError::Params(ParamError::new(
            "hull",
            format!(
                "the FEM node's hull {own:?} differs from the DEM scene's {dem:?}: give the same hull to both"
            ),
        ))),
        (Some(own), _) => Ok(own),
        (None, Some(dem)) => Ok(dem),
        (None, None) => Err(FemNodeError::Params(ParamError::new(
            "hull",
            "none given: give hull or hull_params (the run has no scene: no DEM node)",
        ))),
    }
}

/// A user's model (Nastran bulk data or a Gmsh mesh, relative to the launch file) with its hot
/// spots.
fn user_model(
    ctx: &NodeContext,
    params: &FemParams,
) -> Result<Option<ShipStructure>, FemNodeError> {
    let Some(file) = &params.model else {
        return Ok(None);
    };
    let path = ctx.plan().base_dir().join(file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ParamError::new("model", format!("{}: {e}", path.display())))?;
    let shown = path.display().to_string();
    let structure = if path.extension().is_some_and(|e| e == "msh") {
        let roles = crate::gmsh::GroupRoles {
            sections: params.gmsh_sections.clone().unwrap_or_default(),
            fixed: params.gmsh_fixed.clone().unwrap_or_default(),
        };
        crate::gmsh::read(&shown, &text, &roles)
            .map_err(|e| ParamError::new("model", e.to_string()))?
    } else {
        crate::nastran::read(&shown, &text)
            .map_err(|e| ParamError::new("model", e.to_string()))?
            .0
    };
    Ok(Some(ShipStructure {
        structure,
        hot_spots: params.hot_spots.clone().unwrap_or_default(),
    }))
}

/// Where each hot spot is: its weld toe and the unit direction its stress is read along.
fn hot_spot_sites(setup: &FemModel) -> Vec<HotSpotSite> {
    setup
        .hot_spots
        .iter()
        .enumerate()
        .map(|(k, (hs, _))| {
            let d = hs.direction;
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            HotSpotSite {
                hot_spot_id: k as u32 + 1,
                reserved: 0,
                position_m: hs.toe_m,
                direction: [d[0] / n, d[1] / n, d[2] / n],
            }
        })
        .collect()
}

/// Runs the FEM node.
pub fn run(ctx: &mut NodeContext) -> Result<(), FemNodeError> {
    let params: FemParams = ctx.params()?;
    let hull = hull_of(ctx, &params)?;
    // The load step: the node's own dt_s, else the scene's load interval (the DEM's, whose
    // panel loads the coupler sums), else — loads of a run without a scene, e.g. imported — the
    // spacing of the first two samples (every later one is checked against it).
    let scene_dt = ctx.plan().scene.as_ref().map(|s| s.load_interval_s);
    let known_dt = params.dt_s.or(scene_dt);
    // Checked now with a stand-in step where it is still unknown.
    let mut settings = params.settings(&hull, known_dt.unwrap_or(1.0))?;
    // A relative kernel cache is the launch file's, like the model.
    settings.kernel_cache_dir = settings
        .kernel_cache_dir
        .map(|d| ctx.plan().base_dir().join(d));
    let ship = user_model(ctx, &params)?;
    let mut mesh: Input<HullTriangle> = ctx.input("hull_mesh")?;
    let mut loads: Input<PanelIceLoad> = ctx.input("ice_load_panels")?;
    let mut out = ctx.output::<HotSpotStress>("hot_spot_stress")?;
    let mut sites_out = ctx.output_if_wired::<HotSpotSite>("hot_spots")?;
    if ctx.start()? == Wake::Stop {
        return Ok(());
    }
    let mut setup = FemModel::new(settings, &hull, ship)?;
    if let Some(sites) = sites_out.as_mut() {
        sites.send(0, 0.0, &hot_spot_sites(&setup))?;
        sites.end_of_stream()?;
    }
    eprintln!(
        "fem: {} free dofs, {} hot spots, method {:?}{}; set up in {:.2} s",
        setup.model.free_dofs,
        setup.hot_spots.len(),
        setup.settings.method,
        setup
            .mode_range_hz()
            .map(|[a, b]| format!(
                " ({} modes, {a:.2}–{b:.2} Hz{})",
                setup.settings.modes,
                if setup.modes_from_cache {
                    ", from the cache"
                } else {
                    ""
                }
            ))
            .unwrap_or_default(),
        setup.setup_s
    );
    let mut triangles: Vec<HullTriangle> = Vec::new();
    let mut pending: Vec<(u64, f64, Vec<PanelIceLoad>)> = Vec::new();
    if known_dt.is_none() {
        while pending.len() < 2 && !loads.is_finished() {
            if ctx.wait()? == Wake::Stop {
                return Ok(());
            }
            while let Some(msg) = loads.try_recv()? {
                if !msg.is_end_of_stream() {
                    let h = msg.header();
                    pending.push((h.step, h.sim_time_s, msg.items().to_vec()));
                }
            }
        }
        if let [a, b, ..] = pending.as_slice() {
            setup.settings.dt_s = b.1 - a.1;
        }
    }
    let setup = setup;
    let mut stage = FemStage::new(&setup)?;
    // The loads are taken off the channel as they come, one sample computed between takes: a
    // slow sample (direct Newmark's over the validation window, about 0.1 s on the paper's
    // ship) must not hold the coupler, and with it the DEM, at the channel's buffer.
    let mut pending: VecDeque<_> = pending.into();
    while !(loads.is_finished() && pending.is_empty()) {
        let ready = stage.has_hull_mesh() && !pending.is_empty();
        if !ready && ctx.wait()? == Wake::Stop {
            return Ok(());
        }
        if ready && ctx.stop_requested() {
            return Ok(());
        }
        while let Some(msg) = mesh.try_recv()? {
            if !msg.is_end_of_stream() {
                triangles.extend_from_slice(msg.items());
            }
        }
        if mesh.is_finished() && !stage.has_hull_mesh() {
            stage.set_hull_mesh(&triangles);
        }
        while let Some(msg) = loads.try_recv()? {
            if !msg.is_end_of_stream() {
                let h = msg.header();
                pending.push_back((h.step, h.sim_time_s, msg.items().to_vec()));
            }
        }
        if !stage.has_hull_mesh() {
            continue;
        }
        if let Some((step, t, items)) = pending.pop_front() {
            out.send(step, t, stage.on_loads(t, &items)?)?;
            ctx.progress(step, t)?;
        }
    }
    close_all(&mut [Some(&mut out as &mut dyn CloseOutput)])?;
    let report = stage.report();
    eprintln!(
        "fem: {} samples, {:.3} ms each; peak hot-spot stress {} MPa{}{}",
        report.samples,
        1e3 * report.seconds_per_sample,
        report
            .peak_stress_pa
            .iter()
            .map(|p| format!("{:.2}", p / 1e6))
            .collect::<Vec<_>>()
            .join(", "),
        report
            .error_against_direct
            .as_ref()
            .map(|e| format!(
                "; against direct Newmark over {} samples from the first load (t = {} s): {} % of the peak",
                report.validation_samples,
                report.validation_start_s.map_or("-".into(), |t| format!("{t:.3}")),
                e.iter()
                    .map(|v| format!("{:.3}", 100.0 * v))
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .unwrap_or_default(),
        if report.is_valid() {
            String::new()
        } else {
            format!(
                "; OUTSIDE THE MODEL'S VALIDITY: {}",
                brash_schemas::validity::describe(report.flags)
            )
        }
    );
    if let Some(path) = ctx.report_path(params.report.as_deref(), "fem.json") {
        brash_runtime::write_report(&path, &report)?;
    }
    Ok(())
}
