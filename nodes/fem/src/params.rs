//! The FEM node's parameters (`[nodes.NAME.params]`) and their resolution into the stage's
//! [`FemSettings`]: every value checked, every default in one place.
//!
//! | key | meaning | default |
//! |---|---|---|
//! | `hull`, `hull_params` | preset name or full hull parameters (must match the run's scene's) | the run's scene (the DEM node's hull) |
//! | `structure` | keys of [`ShipStructureParams`] to change (e.g. `added_mass = { model = "none" }`) | its defaults scaled to the hull ([`ShipStructureParams::for_hull`]) |
//! | `model` | a user's model instead: Nastran bulk data (see [`crate::nastran`]), or a Gmsh mesh (`.msh`, [`crate::gmsh`]), in the hull frame, SI units | — |
//! | `hot_spots` | with `model`: `[{ name, toe_m, direction, surface = "top" \| "bottom" }, …]` | — |
//! | `gmsh_sections` | with a Gmsh `model` (`.msh`, 4.1 ASCII; see [`crate::gmsh`]): each physical group's shell section, `{ "NAME" = { thickness_m, young_pa = 206e9, poisson = 0.3, density_kg_m3 = 7850 } }` | — |
//! | `gmsh_fixed` | with a Gmsh `model`: the physical groups whose nodes are clamped | `[]` |
//! | `method` | `"quasi_static"`, `"modal"`, `"ritz"` (load-dependent Ritz vectors, [`crate::dynamics::ritz`]), `"impulse"` (direct Newmark as a convolution with its own impulse response: the `modes` by the scheme, the rest by a kernel, [`crate::dynamics::impulse`]) or `"direct"` | `"modal"` |
//! | `impulse_tolerance` | the impulse method's kernel ends where every significant entry has fallen below this fraction of its peak | 1e-3 |
//! | `kernel_cache` | where the FEM keeps what it computes once per structure between runs — the impulse method's kernels and the lowest modes (a directory, relative to the launch file), `true` for the user's cache (`$BRASH_CACHE_DIR`, else `$XDG_CACHE_HOME/brash`, else `~/.cache/brash`, then `fem-kernels/`), `false` to compute every time | `true` |
//! | `impulse_max_s` | the impulse method's kernel is at most this long, s (the report says whether the tolerance was met) | 10 |
//! | `ritz_blocks` | Krylov blocks per load pattern of the Ritz method (1: each pattern's static response only) | 2 |
//! | `ritz_modes` | the lowest eigenmodes put into the Ritz basis before the load patterns' blocks (at most `modes`) | 0 |
//! | `integrator` | `{ scheme = "average_acceleration" }` or `{ scheme = "generalized_alpha", spectral_radius = ρ∞ }` | average acceleration |
//! | `load_mapping` | `"traction"` (each panel's force and moment as a traction over its area) or `"point"` (at its centroid) | `"traction"` |
//! | `modes` | modes kept by the modal method (and bounding the damping band) | 100 |
//! | `damping_ratio` | Rayleigh damping ratio at the first and the last kept mode (or at the two frequencies of `damping_band_hz`) | 0.02 |
//! | `damping_band_hz` | `[f1, f2]`: the two frequencies of the Rayleigh damping ratio, Hz, so that the damping does not move with `modes` | the first and the last kept mode |
//! | `lumped_mass` | lumped (true) or consistent mass | true |
//! | `dt_s` | load step, s | the run's scene (the DEM node's `load_interval_s`), else the spacing of the first two samples |
//! | `validation_s` | direct Newmark runs alongside a reduced method for … s from the first sample that carries a load (before it both are at rest); must end before the run's last sample (the launcher refuses a longer window: the verdict would come after the stresses were published; a load that first comes later is compared for what is left of the run) | 1.0 |
//! | `validation_budget` | a reduced method's largest error there (relative to the direct peak) before its stresses are flagged | 0.10 |
//! | `yield_pa` | the material's yield stress: a hot-spot stress above it is flagged (linear elasticity no longer holds) | 355 MPa (AH36) |
//! | `max_panel_distance_m` | how far a panel may lie from the shell | 5 % of the depth |
//! | `report` | report path (relative to the launch file) | beside the recording, `NAME.fem.json` |

use brash_hull::HullParams;
use serde::{Deserialize, Serialize};

use crate::dynamics::stream::Method;
use crate::hotspot::HotSpot;
use crate::ship::ShipStructureParams;
use crate::stage::{FemSettings, Integrator, LoadMapping};

/// Parameters of the FEM node, as a launch file gives them.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FemParams {
    /// Hull preset.
    pub hull: Option<String>,
    /// Full hull parameters.
    pub hull_params: Option<HullParams>,
    /// Changes to the structure's parameters.
    pub structure: Option<serde_json::Value>,
    /// A user's model instead of the generated one: a Nastran bulk data file (relative to the
    /// launch file), in the hull frame and SI units.
    pub model: Option<std::path::PathBuf>,
    /// The hot spots of a user's model (required with `model`).
    pub hot_spots: Option<Vec<HotSpot>>,
    /// With a Gmsh model: the shell section of each physical group.
    pub gmsh_sections: Option<std::collections::BTreeMap<String, crate::gmsh::GroupSection>>,
    /// With a Gmsh model: the physical groups whose nodes are clamped.
    pub gmsh_fixed: Option<Vec<String>>,
    /// The method.
    pub method: Method,
    /// The direct integrator.
    pub integrator: Integrator,
    /// How panel loads are put on the shell.
    pub load_mapping: LoadMapping,
    /// Modes kept.
    pub modes: usize,
    /// Krylov blocks per load pattern of the Ritz method.
    pub ritz_blocks: usize,
    /// Eigenmodes put into the Ritz basis first.
    pub ritz_modes: usize,
    /// The impulse method's kernel tail.
    pub impulse_tolerance: f64,
    /// The impulse method's longest kernel, s.
    pub impulse_max_s: f64,
    /// Where the impulse method's kernels and the lowest modes are kept between runs.
    pub kernel_cache: KernelCache,
    /// Rayleigh damping ratio.
    pub damping_ratio: f64,
    /// The two frequencies of the damping ratio, Hz (default: the first and last kept mode).
    pub damping_band_hz: Option<[f64; 2]>,
    /// Lumped or consistent mass.
    pub lumped_mass: bool,
    /// Load step, s.
    pub dt_s: Option<f64>,
    /// Validation window from the first loaded sample, s.
    pub validation_s: f64,
    /// A reduced method's error budget over the validation window.
    pub validation_budget: f64,
    /// Yield stress, Pa.
    pub yield_pa: f64,
    /// Largest distance of a panel from the shell, m.
    pub max_panel_distance_m: Option<f64>,
    /// Report path.
    pub report: Option<std::path::PathBuf>,
}

impl Default for FemParams {
    fn default() -> Self {
        FemParams {
            hull: None,
            hull_params: None,
            structure: None,
            model: None,
            hot_spots: None,
            gmsh_sections: None,
            gmsh_fixed: None,
            method: Method::Modal,
            integrator: Integrator::AverageAcceleration,
            load_mapping: LoadMapping::Traction,
            modes: 100,
            ritz_blocks: 2,
            ritz_modes: 0,
            impulse_tolerance: 1e-3,
            impulse_max_s: 10.0,
            kernel_cache: KernelCache::Default(true),
            damping_ratio: 0.02,
            damping_band_hz: None,
            lumped_mass: true,
            dt_s: None,
            validation_s: 1.0,
            validation_budget: 0.10,
            yield_pa: 355e6,
            max_panel_distance_m: None,
            report: None,
        }
    }
}

/// Where the impulse method keeps its kernels: `true` (the user's cache), `false` (nowhere),
/// or a directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum KernelCache {
    /// `true`: the user's cache directory; `false`: none.
    Default(bool),
    /// A directory (relative to the launch file).
    Dir(std::path::PathBuf),
}

impl KernelCache {
    /// The directory, if any (the user's cache resolved from the environment).
    pub fn dir(&self) -> Option<std::path::PathBuf> {
        match self {
            KernelCache::Default(false) => None,
            KernelCache::Default(true) => user_cache_dir().map(|d| d.join("fem-kernels")),
            KernelCache::Dir(d) => Some(d.clone()),
        }
    }
}

/// `$BRASH_CACHE_DIR`, else `$XDG_CACHE_HOME/brash`, else `$HOME/.cache/brash`.
fn user_cache_dir() -> Option<std::path::PathBuf> {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty());
    var("BRASH_CACHE_DIR")
        .map(Into::into)
        .or_else(|| var("XDG_CACHE_HOME").map(|d| std::path::PathBuf::from(d).join("brash")))
        .or_else(|| var("HOME").map(|d| std::path::PathBuf::from(d).join(".cache/brash")))
}

pub use brash_schemas::ParamError;

fn bad(key: &str, why: String) -> ParamError {
    ParamError::new(key, why)
}

/// Merges the JSON object `changes` into `base`, key by key (objects recursively).
pub fn merge(base: &mut serde_json::Value, changes: &serde_json::Value) {
    match (base, changes) {
        (serde_json::Value::Object(b), serde_json::Value::Object(c)) => {
            for (k, v) in c {
                match b.get_mut(k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, c) => *b = c.clone(),
    }
}

impl FemParams {
    /// The node's own hull, if it names one.
    pub fn own_hull(&self) -> Result<Option<HullParams>, ParamError> {
        match (&self.hull_params, &self.hull) {
            (Some(p), _) => {
                p.validate()
                    .map_err(|e| bad("hull_params", e.to_string()))?;
                Ok(Some(*p))
            }
            (None, Some(name)) => HullParams::preset(name)
                .map(Some)
                .map_err(|e| bad("hull", e.0)),
            (None, None) => Ok(None),
        }
    }

    /// Checks every value and resolves the settings for `hull` and the load step `dt_s` (the
    /// node's own `dt_s` wins).
    pub fn settings(&self, hull: &HullParams, dt_s: f64) -> Result<FemSettings, ParamError> {
        let mut structure_value =
            serde_json::to_value(ShipStructureParams::for_hull(hull)).expect("serializes");
        if let Some(changes) = &self.structure {
            merge(&mut structure_value, changes);
        }
        let structure: ShipStructureParams =
            serde_json::from_value(structure_value).map_err(|e| bad("structure", e.to_string()))?;
        if !(self.damping_ratio >= 0.0 && self.damping_ratio < 1.0) {
            return Err(bad(
                "damping_ratio",
                format!("{} must lie in [0, 1)", self.damping_ratio),
            ));
        }
        if let Some([f1, f2]) = self.damping_band_hz
            && !(f1 > 0.0 && f2 > f1 && f2.is_finite())
        {
            return Err(bad(
                "damping_band_hz",
                format!("[{f1}, {f2}] must be two frequencies 0 < f1 < f2, Hz"),
            ));
        }
        if self.modes == 0 {
            return Err(bad("modes", "must be at least 1".into()));
        }
        if !(1..=20).contains(&self.ritz_blocks) {
            return Err(bad(
                "ritz_blocks",
                format!("{} must lie in 1 ..= 20", self.ritz_blocks),
            ));
        }
        if self.ritz_modes > self.modes {
            return Err(bad(
                "ritz_modes",
                format!(
                    "{} must be at most modes = {} (the modes found)",
                    self.ritz_modes, self.modes
                ),
            ));
        }
        if let Integrator::GeneralizedAlpha { spectral_radius } = self.integrator
            && !(0.0..=1.0).contains(&spectral_radius)
        {
            return Err(bad(
                "integrator.spectral_radius",
                format!("{spectral_radius} must lie in [0, 1] (1: average acceleration)"),
            ));
        }
        let dt_s = self.dt_s.unwrap_or(dt_s);
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(bad("dt_s", format!("{dt_s} must be > 0")));
        }
        if !(self.impulse_tolerance > 0.0 && self.impulse_tolerance < 1.0) {
            return Err(bad(
                "impulse_tolerance",
                format!(
                    "{} must lie in (0, 1) (a fraction of each kernel entry's peak)",
                    self.impulse_tolerance
                ),
            ));
        }
        // The kernel is held as lags × patterns × outputs numbers: 10⁶ lags is 40 minutes at
        // 2 ms, and about 2 GB for 84 patterns and 4 hot spots.
        let max_lags = self.impulse_max_s / dt_s;
        if !(self.impulse_max_s.is_finite() && (1.0..=1e6).contains(&max_lags)) {
            return Err(bad(
                "impulse_max_s",
                format!(
                    "{} s must be at least one load step ({dt_s} s) and at most 10⁶ of them",
                    self.impulse_max_s
                ),
            ));
        }
        for (key, v) in [
            ("validation_s", self.validation_s),
            ("validation_budget", self.validation_budget),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(bad(key, format!("{v} must be ≥ 0")));
            }
        }
        if !(self.yield_pa > 0.0 && self.yield_pa.is_finite()) {
            return Err(bad("yield_pa", format!("{} must be > 0", self.yield_pa)));
        }
        let max_panel_distance_m = self.max_panel_distance_m.unwrap_or(0.05 * hull.depth_m);
        if !(max_panel_distance_m > 0.0 && max_panel_distance_m.is_finite()) {
            return Err(bad(
                "max_panel_distance_m",
                format!("{max_panel_distance_m} must be > 0"),
            ));
        }
        let gmsh_model = self
            .model
            .as_ref()
            .is_some_and(|m| m.extension().is_some_and(|e| e == "msh"));
        if (self.gmsh_sections.is_some() || self.gmsh_fixed.is_some()) && !gmsh_model {
            return Err(bad(
                "gmsh_sections",
                "gmsh_sections and gmsh_fixed go with a Gmsh model (model = \"NAME.msh\")".into(),
            ));
        }
        if gmsh_model && self.gmsh_sections.as_ref().is_none_or(|s| s.is_empty()) {
            return Err(bad(
                "gmsh_sections",
                "a Gmsh model is given: give each shell physical group's section, e.g. { \"shell\" = { thickness_m = 0.012 } }".into(),
            ));
        }
        for (name, g) in self.gmsh_sections.iter().flatten() {
            let ok = g.thickness_m > 0.0
                && g.thickness_m.is_finite()
                && g.young_pa > 0.0
                && g.young_pa.is_finite()
                && g.poisson > -1.0
                && g.poisson < 0.5
                && g.density_kg_m3 >= 0.0
                && g.density_kg_m3.is_finite();
            if !ok {
                return Err(bad(
                    "gmsh_sections",
                    format!(
                        "{name:?}: thickness_m > 0, young_pa > 0, -1 < poisson < 0.5, density_kg_m3 >= 0 (finite)"
                    ),
                ));
            }
        }
        if self.model.is_some() && self.hot_spots.as_ref().is_none_or(|h| h.is_empty()) {
            return Err(bad(
                "hot_spots",
                "model is given: list its hot_spots too".into(),
            ));
        }
        Ok(FemSettings {
            structure,
            method: self.method,
            integrator: self.integrator,
            load_mapping: self.load_mapping,
            modes: self.modes,
            ritz_blocks: self.ritz_blocks,
            ritz_modes: self.ritz_modes,
            impulse_tolerance: self.impulse_tolerance,
            impulse_max_s: self.impulse_max_s,
            kernel_cache_dir: self.kernel_cache.dir(),
            damping_ratio: self.damping_ratio,
            damping_band_hz: self.damping_band_hz,
            lumped_mass: self.lumped_mass,
            dt_s,
            validation_s: self.validation_s,
            validation_budget: self.validation_budget,
            max_panel_distance_m,
            yield_pa: self.yield_pa,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings_of(json: serde_json::Value) -> Result<FemSettings, ParamError> {
        let params: FemParams = serde_json::from_value(json).expect("params");
        params.settings(&HullParams::ice_class_cargo_120m(), 2e-3)
    }

    #[test]
    fn the_impulse_methods_settings_are_checked() {
        let refused = |json: serde_json::Value, key: &str| {
            let e = settings_of(json).expect_err("refused");
            assert!(e.to_string().contains(key), "{e}");
        };
        refused(
            serde_json::json!({"impulse_tolerance": 0.0}),
            "impulse_tolerance",
        );
        refused(
            serde_json::json!({"impulse_tolerance": 1.5}),
            "impulse_tolerance",
        );
        refused(serde_json::json!({"impulse_max_s": 1e-3}), "impulse_max_s");
        refused(serde_json::json!({"impulse_max_s": 1e4}), "impulse_max_s");
        let s =
            settings_of(serde_json::json!({"method": "impulse", "kernel_cache": false})).unwrap();
        assert_eq!(s.method, Method::Impulse);
        assert_eq!(s.kernel_cache_dir, None);
        let s = settings_of(serde_json::json!({"kernel_cache": "cache/kernels"})).unwrap();
        assert_eq!(s.kernel_cache_dir, Some("cache/kernels".into()));
        assert!(
            serde_json::from_value::<FemParams>(serde_json::json!({"kernel_cache": 3})).is_err(),
            "a number is neither a switch nor a directory"
        );
    }
}
