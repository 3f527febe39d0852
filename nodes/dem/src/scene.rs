//! The brash ice channel scene (§3.1, §4.2): the parametric hull sailing at a prescribed speed
//! through a channel twice its breadth wide, between bonded level-ice edges, filled with plate
//! pieces to a concentration by the inverse method, in a window that moves with the ship (ice
//! seeded ahead of the bow in strips, removed far behind the stern) so that the cost does not
//! grow with the distance sailed.
//!
//! World frame: x along the channel (the ship sails +x), y to port, z up from the still water
//! surface. The hull frame (of [`brash_hull`]) has its origin at midship on the keel, so a hull
//! vertex sits at world position hull + (x_mid(t), 0, −T).
//!
//! Physics only: the DEM node (`node.rs`) moves these data to and from channels.

use brash_hull::{HullMesh, HullParams};
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};

use crate::bond::{BondProperties, BondState};
use crate::channel::{PlateStripSpec, fill_plate_strip};
use crate::material::{Effective, Material};
use crate::particles::{Bond, FREE, Ice, Vec3};
use crate::pieces::PlateLibrary;
use crate::system::{MovingMesh, SceneSettings, Stepper};
use crate::timestep::stable_time_step_s;
use crate::vec3::{add, sub};

pub use brash_hull::KNOT_M_S;

/// The ice of the channel.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IceConfig {
    /// Ice thickness h (plate pieces are one sphere of diameter h thick), m.
    pub thickness_m: f64,
    /// Concentration (plan area covered / channel area), 0–1.
    pub concentration: f64,
    /// Smallest and largest plan side of a piece, m.
    pub side_range_m: [f64; 2],
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus of the contact model, Pa.
    pub young_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Coefficient of restitution (ice–ice and ice–hull).
    pub restitution: f64,
    /// Friction coefficient (ice–ice and ice–hull).
    pub friction: f64,
    /// Rolling resistance coefficient μ_r (0: none).
    pub rolling_friction: f64,
}

impl Default for IceConfig {
    fn default() -> Self {
        IceConfig {
            thickness_m: 0.7,
            concentration: 0.9,
            side_range_m: [1.05, 2.8],
            density_kg_m3: 910.0,
            young_pa: 5e7,
            poisson: 0.3,
            restitution: 0.3,
            friction: 0.2,
            rolling_friction: 0.0,
        }
    }
}

/// How the level-ice edges are modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum EdgeModel {
    /// A row of spheres bonded to their neighbours and to a fixed row behind them: the edge
    /// yields a little and breaks where its bonds fail (Eq. 3–8). The bonds' axial period sets
    /// the time step (about half what the contacts need).
    #[default]
    Bonded,
    /// A fixed row of spheres: the edge neither yields nor breaks, and the time step is the
    /// contacts'. Checked every step: a load on an edge sphere above what a bond carries
    /// (the smaller strength times the bond's area) marks the loads from then on invalid
    /// ([`brash_schemas::validity::RIGID_EDGE`]) — there the bonded edge would have broken.
    Rigid,
}

/// The level-ice edges of the channel: a row of spheres (diameter h) along each edge, bonded to
/// their neighbours and to a fixed row behind them (the intact ice sheet), or fixed.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LevelIceConfig {
    /// Model the edges (false: open edges, nothing holds the ice in the channel).
    pub enabled: bool,
    /// `bonded` (default) or `rigid`.
    pub model: EdgeModel,
    /// Bond tensile strength σ_b^n, Pa.
    pub tensile_strength_pa: f64,
    /// Bond shear strength σ_b^s, Pa.
    pub shear_strength_pa: f64,
    /// Bond internal friction μ_b.
    pub bond_friction: f64,
    /// Normal over shear bond stiffness, k̄_n / k̄_s.
    pub stiffness_ratio: f64,
}

impl Default for LevelIceConfig {
    fn default() -> Self {
        LevelIceConfig {
            enabled: true,
            model: EdgeModel::Bonded,
            tensile_strength_pa: 6e5,
            shear_strength_pa: 6e5,
            bond_friction: 0.0,
            stiffness_ratio: 2.5,
        }
    }
}

/// The moving window.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindowConfig {
    /// Ice is kept filled this far ahead of the bow, m.
    pub ahead_m: f64,
    /// Ice is removed this far behind the stern, m.
    pub behind_m: f64,
    /// If given, ice is removed this far behind the bow (the stem at the waterline) instead, m:
    /// a window that keeps only the ice about the forward part of the ship (what loads the bow)
    /// and leaves out the ice along the aft body. Less than the ship's length plus `behind_m`.
    pub behind_bow_m: Option<f64>,
    /// Length of the strips the window is filled by, m.
    pub strip_m: f64,
}

impl Default for WindowConfig {
    fn default() -> Self {
        WindowConfig {
            ahead_m: 30.0,
            behind_m: 10.0,
            behind_bow_m: None,
            strip_m: 10.0,
        }
    }
}

/// How the hull is meshed for contact (and grouped into load panels).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HullMeshConfig {
    /// Intervals along the length.
    pub stations: usize,
    /// Intervals over the depth.
    pub levels: usize,
    /// Stations per panel.
    pub panel_stations: usize,
    /// Levels per panel.
    pub panel_levels: usize,
}

impl Default for HullMeshConfig {
    fn default() -> Self {
        HullMeshConfig {
            stations: 60,
            levels: 10,
            panel_stations: 2,
            panel_levels: 2,
        }
    }
}

/// The channel scene, as a launch file gives it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChannelSceneConfig {
    /// Hull preset: `cargo-120m` (default), `hsva-full` or `hsva-model` (1:30.66).
    pub hull: String,
    /// Full hull parameters instead of a preset.
    pub hull_params: Option<HullParams>,
    /// Ship speed, kn.
    pub speed_kn: f64,
    /// Channel width over the ship's breadth.
    pub width_over_breadth: f64,
    /// The ice.
    pub ice: IceConfig,
    /// The level-ice edges.
    pub level_ice: LevelIceConfig,
    /// The moving window.
    pub window: WindowConfig,
    /// The hull mesh.
    pub mesh: HullMeshConfig,
    /// Time step, s (default: the stable bound).
    pub dt_s: Option<f64>,
    /// Time steps over the Hertz contact time of a sphere meeting the hull at the ship's speed
    /// plus 1 m/s: the stable step's contact bound is t_c / `steps_per_contact`. 20 by default
    /// (DEM practice: 10–20 or more); 10 ..= 100 allowed — fewer resolve an impact's force
    /// pulse in too few steps. A speed knob: the step (and the DEM's cost) goes as its inverse
    /// where the contacts set the step (BENCHMARKS.md, "DEM: steps per contact").
    pub steps_per_contact: f64,
    /// Distance from the bow to the ice edge at the start, m.
    pub start_gap_m: f64,
}

impl Default for ChannelSceneConfig {
    fn default() -> Self {
        ChannelSceneConfig {
            hull: "cargo-120m".into(),
            hull_params: None,
            speed_kn: 6.0,
            width_over_breadth: 2.0,
            ice: IceConfig::default(),
            level_ice: LevelIceConfig::default(),
            window: WindowConfig::default(),
            mesh: HullMeshConfig::default(),
            dt_s: None,
            steps_per_contact: 20.0,
            start_gap_m: 2.0,
        }
    }
}

/// A scene that cannot be built as asked; names the key.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{0}")]
pub struct SceneError(pub String);

impl ChannelSceneConfig {
    /// The hull the configuration names.
    pub fn hull_params(&self) -> Result<HullParams, SceneError> {
        if let Some(p) = self.hull_params {
            p.validate()
                .map_err(|e| SceneError(format!("hull_params: {e}")))?;
            return Ok(p);
        }
        HullParams::preset(&self.hull).map_err(|e| SceneError(e.0))
    }

    /// The scene the other nodes share ([`brash_hull::ShipScene`]): this configuration's hull,
    /// speed, track and ice, with the owner's load and coupling intervals, s.
    pub fn ship_scene(
        &self,
        owner: &str,
        load_interval_s: f64,
        coupling_interval_s: f64,
    ) -> Result<brash_hull::ShipScene, SceneError> {
        let hull = self.hull_params()?;
        Ok(brash_hull::ShipScene {
            owner: owner.to_string(),
            hull,
            speed_kn: self.speed_kn,
            origin_x0_m: self.hull_origin_m(&hull, 0.0)[0],
            ice_thickness_m: self.ice.thickness_m,
            load_interval_s,
            coupling_interval_s,
        })
    }

    /// World position of the hull frame's origin (midship, keel, centreline) at `time_s` for
    /// the hull `hull` of this configuration: the bow at the waterline starts `start_gap_m`
    /// before the ice (which begins at x = 0) and sails at `speed_kn` along x, m.
    pub fn hull_origin_m(&self, hull: &HullParams, time_s: f64) -> [f64; 3] {
        let bow_hull_x = hull.stem_x_m(hull.draught_m) - 0.5 * hull.length_m;
        [
            -self.start_gap_m - bow_hull_x + self.speed_kn * KNOT_M_S * time_s,
            0.0,
            -hull.draught_m,
        ]
    }

    /// Checks every value, naming the key and what is allowed.
    pub fn check(&self) -> Result<(), SceneError> {
        let bad = |key: &str, v: f64, allowed: &str| {
            Err(SceneError(format!(
                "{key} = {v} is out of range (allowed {allowed})"
            )))
        };
        let i = &self.ice;
        if !(self.speed_kn.is_finite() && self.speed_kn >= 0.0 && self.speed_kn <= 30.0) {
            return bad("speed_kn", self.speed_kn, "0 ..= 30");
        }
        if !(self.width_over_breadth >= 1.2 && self.width_over_breadth <= 10.0) {
            return bad("width_over_breadth", self.width_over_breadth, "1.2 ..= 10");
        }
        if !(i.thickness_m > 0.0 && i.thickness_m <= 10.0) {
            return bad("ice.thickness_m", i.thickness_m, "> 0 and <= 10");
        }
        if !(i.density_kg_m3 > 0.0 && i.young_pa > 0.0) {
            return bad(
                "ice.density_kg_m3 / ice.young_pa",
                i.density_kg_m3.min(i.young_pa),
                "> 0",
            );
        }
        if !(i.poisson > -1.0 && i.poisson < 0.5) {
            return bad("ice.poisson", i.poisson, "-1 < ν < 0.5");
        }
        if !(i.restitution > 0.0 && i.restitution <= 1.0) {
            return bad("ice.restitution", i.restitution, "0 < e <= 1");
        }
        if !(i.friction >= 0.0 && i.friction.is_finite()) {
            return bad("ice.friction", i.friction, ">= 0");
        }
        let w = &self.window;
        if !(w.ahead_m > 0.0 && w.behind_m >= 0.0 && w.strip_m > 2.0 * i.side_range_m[1]) {
            return Err(SceneError(format!(
                "window: ahead_m = {} must be > 0, behind_m = {} >= 0 and strip_m = {} longer than two of the largest pieces ({} m)",
                w.ahead_m,
                w.behind_m,
                w.strip_m,
                2.0 * i.side_range_m[1]
            )));
        }
        if let Some(behind) = w.behind_bow_m {
            let hull = self.hull_params()?;
            let longest = hull.stem_x_m(hull.draught_m) + w.behind_m;
            if !(behind > 0.0 && behind < longest) {
                return bad(
                    "window.behind_bow_m",
                    behind,
                    &format!(
                        "> 0 and < {longest} m, the stem's distance from the stern plus behind_m; leave it out to cut behind the stern"
                    ),
                );
            }
        }
        if let Some(dt) = self.dt_s
            && !(dt > 0.0 && dt.is_finite())
        {
            return bad("dt_s", dt, "> 0");
        }
        if !(self.steps_per_contact >= 10.0 && self.steps_per_contact <= 100.0) {
            return bad(
                "steps_per_contact",
                self.steps_per_contact,
                "10 ..= 100: fewer steps than 10 over a contact resolve its force too coarsely",
            );
        }
        Ok(())
    }
}

/// The channel scene: hull, ice, stepper and the moving window.
pub struct ChannelScene {
    /// The configuration it was built from.
    pub config: ChannelSceneConfig,
    /// The hull.
    pub hull: HullParams,
    /// The hull mesh in the hull frame (what `hull_mesh` publishes).
    pub hull_mesh: HullMesh,
    /// The hull as the contact sees it (world frame, moving).
    pub mesh: MovingMesh,
    /// The ice.
    pub ice: Ice,
    /// The stepper.
    pub stepper: Stepper,
    /// Materials, gravity and the time step.
    pub settings: SceneSettings,
    /// Plate shapes.
    pub library: PlateLibrary,
    /// Why the time step is what it is (the stable bound and what sets it).
    pub time_step_bound: (f64, String),
    /// Ship speed, m/s.
    pub speed_m_s: f64,
    /// Channel width, m.
    pub width_m: f64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Concentration reached in each strip filled so far.
    pub strip_concentrations: Vec<f64>,
    hull_origin0: Vec3,
    filled_to_m: f64,
    covered_m2: f64,
    next_particle_id: u64,
    seed: u64,
    last_edge: [Option<u64>; 2],
    edge_bond: Option<BondProperties>,
}

impl ChannelScene {
    /// With rigid level-ice edges, the largest load across the edge (along it, x, and vertical,
    /// z) an edge sphere may take before its bond to the sheet behind would have broken, N:
    /// in shear at σ_s A, or in bending at σ_t A / 4 (the load at the sphere's centre, a
    /// radius from the bond: σ = F r · r / I = 4 F / A) — whichever comes first. Conservative:
    /// the edge's neighbour bonds share the load, and a load pressing the edge outward, along
    /// the bond's axis, breaks nothing. `None` without rigid edges.
    pub fn rigid_edge_limit_n(&self) -> Option<f64> {
        let bond = self.edge_bond.as_ref()?;
        (self.config.level_ice.model == EdgeModel::Rigid)
            .then(|| bond.area_m2() * bond.shear_strength_pa.min(0.25 * bond.tensile_strength_pa))
    }

    /// Whether `load_n` (per-axis largest components on the kinematic spheres, as
    /// [`crate::system::Energy::max_kinematic_load_n`]) overloads a rigid edge
    /// ([`ChannelScene::rigid_edge_limit_n`]): its part across the edge, bounded by
    /// √(Fx² + Fz²), beyond the limit.
    pub fn rigid_edge_overloaded(&self, load_n: Vec3) -> bool {
        self.rigid_edge_limit_n()
            .is_some_and(|limit| load_n[0].hypot(load_n[2]) > limit)
    }
}

impl ChannelScene {
    /// Builds the scene; `gravity` on when the ice is held up by a coupled fluid.
    pub fn new(
        config: ChannelSceneConfig,
        seed: u64,
        gravity: bool,
    ) -> Result<ChannelScene, SceneError> {
        config.check()?;
        let hull = config.hull_params()?;
        let m = &config.mesh;
        let hull_mesh = hull
            .mesh(m.stations, m.levels, m.panel_stations, m.panel_levels)
            .map_err(|e| SceneError(format!("mesh: {e}")))?;
        let ice_cfg = &config.ice;
        let material = Material {
            young_pa: ice_cfg.young_pa,
            poisson: ice_cfg.poisson,
            density_kg_m3: ice_cfg.density_kg_m3,
        };
        let steel = Material {
            young_pa: 2.06e11,
            poisson: 0.3,
            density_kg_m3: 7850.0,
        };
        let speed_m_s = config.speed_kn * KNOT_M_S;
        let r = 0.5 * ice_cfg.thickness_m;
        // Stable step: Rayleigh time of one sphere, the Hertz time of a sphere hitting the hull
        // at the ship's speed plus 1 m/s, and the bonds' axial period.
        let sphere_mass = material.sphere_mass_kg(r);
        let contact = Effective::sphere_wall(&material, r, sphere_mass, &steel);
        let mut bound = stable_time_step_s(
            &material,
            r,
            &contact,
            speed_m_s + 1.0,
            0.2,
            config.steps_per_contact,
        );
        let edge_bond = config.level_ice.enabled.then(|| {
            let kn = ice_cfg.young_pa / (2.0 * r);
            BondProperties {
                radius_m: r,
                normal_stiffness_pa_m: kn,
                shear_stiffness_pa_m: kn / config.level_ice.stiffness_ratio,
                tensile_strength_pa: config.level_ice.tensile_strength_pa,
                shear_strength_pa: config.level_ice.shear_strength_pa,
                friction: config.level_ice.bond_friction,
            }
        });
        let rigid_edges = config.level_ice.model == EdgeModel::Rigid;
        if let Some(b) = edge_bond.as_ref().filter(|_| !rigid_edges) {
            let axial = 0.2 * (sphere_mass / (b.normal_stiffness_pa_m * b.area_m2())).sqrt();
            if axial < bound.0 {
                bound = (axial, "0.2 x the axial period of a level-ice bond".into());
            }
        }
        let dt = match config.dt_s {
            Some(dt) => {
                crate::timestep::check_time_step(dt, bound.clone())
                    .map_err(|e| SceneError(format!("dt_s: {e}")))?;
                dt
            }
            None => bound.0,
        };
        let settings = SceneSettings {
            material,
            wall: steel,
            restitution: ice_cfg.restitution,
            friction: ice_cfg.friction,
            rolling_friction: ice_cfg.rolling_friction,
            gravity_m_s2: if gravity { [0.0, 0.0, -9.81] } else { [0.0; 3] },
            walls: Vec::new(),
            dt_s: dt,
        };
        let hull_origin0 = config.hull_origin_m(&hull, 0.0);
        let triangles = hull_mesh
            .triangles
            .iter()
            .map(|t| t.vertices_m.map(|v| add(v, hull_origin0)))
            .collect();
        let panel_of = hull_mesh.triangles.iter().map(|t| t.panel_id).collect();
        let mesh = MovingMesh::new(triangles, panel_of, [speed_m_s, 0.0, 0.0], steel);
        let stepper = Stepper::new(&settings);
        let mut scene = ChannelScene {
            width_m: config.width_over_breadth * hull.breadth_m,
            library: PlateLibrary::new(ice_cfg.thickness_m),
            config,
            hull,
            hull_mesh,
            mesh,
            ice: Ice::default(),
            stepper,
            settings,
            time_step_bound: bound,
            speed_m_s,
            time_s: 0.0,
            strip_concentrations: Vec::new(),
            hull_origin0,
            filled_to_m: 0.0,
            covered_m2: 0.0,
            next_particle_id: 0,
            seed,
            last_edge: [None, None],
            edge_bond,
        };
        scene.maintain_window()?;
        Ok(scene)
    }

    /// World position of the hull frame's origin (midship, keel, centreline), m.
    pub fn hull_origin_m(&self) -> Vec3 {
        add(self.hull_origin0, self.mesh.displacement_m)
    }

    /// World x of the stem at the waterline, m.
    pub fn bow_x_m(&self) -> f64 {
        self.hull_origin_m()[0] + self.hull.stem_x_m(self.hull.draught_m) - 0.5 * self.hull.length_m
    }

    /// World x of the aft perpendicular, m.
    pub fn stern_x_m(&self) -> f64 {
        self.hull_origin_m()[0] - 0.5 * self.hull.length_m
    }

    /// Height of a floating plate's centre: half the thickness above the draft ρ_i h / ρ_w
    /// (ρ_w = 1025 kg/m³), m.
    pub fn floating_center_z_m(&self) -> f64 {
        let h = self.config.ice.thickness_m;
        0.5 * h - h * self.config.ice.density_kg_m3 / 1025.0
    }

    /// One DEM step.
    pub fn step(&mut self) {
        self.steps(1, |_| {});
    }

    /// `n` DEM steps in one go ([`Stepper::advance_steps`]: the same states as `n` calls of
    /// [`ChannelScene::step`], faster), `after_step` called after each with the stepper (that
    /// step's panel loads). The external loads hold over the `n` steps.
    pub fn steps(&mut self, n: usize, after_step: impl FnMut(&Stepper)) {
        self.stepper.advance_steps(
            &mut self.ice,
            Some(&mut self.mesh),
            &self.settings,
            n,
            after_step,
        );
        for _ in 0..n {
            self.time_s += self.settings.dt_s;
        }
    }

    /// Seeds strips until the ice reaches `ahead_m` beyond the bow and removes what is more
    /// than `behind_m` behind the stern (or `behind_bow_m` behind the bow). Call it every
    /// coupling interval (cheap when nothing is due).
    pub fn maintain_window(&mut self) -> Result<(), SceneError> {
        let front = self.bow_x_m() + self.config.window.ahead_m;
        while self.filled_to_m < front {
            self.add_strip()?;
        }
        let tail = match self.config.window.behind_bow_m {
            Some(behind) => self.bow_x_m() - behind,
            None => self.stern_x_m() - self.config.window.behind_m,
        };
        let any_behind = self.ice.spheres.position_m.iter().any(|p| p[0] < tail);
        if any_behind {
            self.stepper
                .remove_particles(&mut self.ice, &self.settings, |p| p[0] < tail);
        }
        Ok(())
    }

    fn add_strip(&mut self) -> Result<(), SceneError> {
        let strip_index = self.strip_concentrations.len() as u64;
        let x0 = self.filled_to_m;
        let length = self.config.window.strip_m;
        // Ice already in the strip (pushed ahead by the bow, or flung there running dry) counts
        // towards its concentration.
        let inside = |x: f64, y: f64| x >= x0 && x < x0 + length && y.abs() <= 0.5 * self.width_m;
        let mut present = 0.0;
        for c in &self.ice.clumps {
            if inside(c.position_m[0], c.position_m[1])
                && let Some((nx, ny)) = crate::pieces::plate_counts(c.shape_id)
            {
                present += self
                    .library
                    .get(crate::pieces::plate_shape_id(nx, ny))
                    .plan_area_m2;
            }
        }
        let spec = PlateStripSpec {
            width_m: self.width_m,
            x0_m: x0,
            length_m: length,
            concentration: self.config.ice.concentration,
            target_area_m2: self.config.ice.concentration * self.width_m * (x0 + length)
                - self.covered_m2
                - present,
            side_range_m: (
                self.config.ice.side_range_m[0],
                self.config.ice.side_range_m[1],
            ),
            seed: self
                .seed
                .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                .wrapping_add(strip_index),
        };
        let strip = fill_plate_strip(&spec, &mut self.library)
            .map_err(|e| SceneError(format!("ice: {e}")))?;
        let z = self.floating_center_z_m();
        let density = self.config.ice.density_kg_m3;
        // Ice pushed ahead by the bow may already lie in the new strip: pieces that would
        // overlap it are not seeded (the shortfall is carried into the next strip's target).
        let occupied = Occupancy::of(
            &self.ice.spheres,
            x0 - 2.0 * self.config.ice.side_range_m[1],
            2.0 * self.library.radius_m,
        );
        let mut covered = present;
        for piece in &strip.pieces {
            let shape = self.library.get(piece.shape_id);
            let center = [piece.center_m[0], piece.center_m[1], z];
            if shape.spheres.iter().any(|s| {
                let c = add(center, sub(s.center_m, shape.mass.centroid_m.into()));
                occupied.overlaps(&self.ice.spheres, c, s.radius_m)
            }) {
                continue;
            }
            covered += shape.plan_area_m2;
            let id = self.next_particle_id;
            self.next_particle_id += 1;
            self.ice.add_clump(
                &shape.spheres,
                &shape.mass,
                density,
                [piece.center_m[0], piece.center_m[1], z],
                UnitQuaternion::identity(),
                id,
                piece.shape_id,
            );
        }
        self.strip_concentrations
            .push(covered / (self.width_m * length));
        self.covered_m2 += covered;
        if let Some(bond) = self.edge_bond {
            self.add_edges(x0, length, z, bond, &occupied);
        }
        self.filled_to_m = x0 + length;
        Ok(())
    }

    /// Level-ice edge spheres for [x0, x0 + length): an inner row bonded along the edge (to the
    /// previous strip's last sphere too) and to a kinematic anchor row behind it — or, with
    /// rigid edges, the inner row alone, kinematic and unbonded.
    fn add_edges(
        &mut self,
        x0: f64,
        length: f64,
        z: f64,
        bond: BondProperties,
        occupied: &Occupancy,
    ) {
        let r = 0.5 * self.config.ice.thickness_m;
        let count = (length / (2.0 * r)).floor() as usize;
        for (side, sign) in [(0usize, 1.0f64), (1, -1.0)] {
            let y_inner = sign * (0.5 * self.width_m + r);
            let y_anchor = sign * (0.5 * self.width_m + 3.0 * r);
            for k in 0..count {
                let x = x0 + r + 2.0 * r * k as f64;
                if occupied.overlaps(&self.ice.spheres, [x, y_inner, z], r)
                    || occupied.overlaps(&self.ice.spheres, [x, y_anchor, z], r)
                {
                    // Loose ice lies where the edge would be: leave a gap (a crack in the edge).
                    self.last_edge[side] = None;
                    continue;
                }
                let s = &mut self.ice.spheres;
                let inner = s.len() as u32;
                if self.config.level_ice.model == EdgeModel::Rigid {
                    s.push_with_id([x, y_inner, z], r, self.next_particle_id);
                    s.kinematic[inner as usize] = true;
                    self.next_particle_id += 1;
                    continue;
                }
                s.push_with_id([x, y_inner, z], r, self.next_particle_id);
                s.push_with_id([x, y_anchor, z], r, self.next_particle_id + 1);
                s.kinematic[inner as usize + 1] = true;
                let bonded = |i: u32, j: u32| Bond {
                    i,
                    j,
                    properties: bond,
                    state: BondState::default(),
                };
                self.ice.bonds.push(bonded(inner, inner + 1));
                if let Some(prev) = self.last_edge[side]
                    && let Some(p) = s.particle_id.iter().rposition(|&id| id == prev)
                    && s.clump_of[p] == FREE
                {
                    self.ice.bonds.push(bonded(p as u32, inner));
                }
                self.last_edge[side] = Some(self.next_particle_id);
                self.next_particle_id += 2;
            }
        }
    }

    /// Concentration of all the ice seeded so far (plan area over channel area).
    pub fn seeded_concentration(&self) -> f64 {
        self.covered_m2 / (self.width_m * self.filled_to_m)
    }

    /// Number of spheres.
    pub fn sphere_count(&self) -> usize {
        self.ice.spheres.len()
    }
}

/// The spheres beyond some x, binned on a coarse grid, to test new pieces against.
struct Occupancy {
    cell_m: f64,
    cells: std::collections::HashMap<[i64; 3], Vec<u32>>,
}

impl Occupancy {
    fn of(s: &crate::particles::Spheres, x_from: f64, cell_m: f64) -> Occupancy {
        let mut cells: std::collections::HashMap<[i64; 3], Vec<u32>> = Default::default();
        for (i, p) in s.position_m.iter().enumerate() {
            if p[0] >= x_from {
                cells
                    .entry(p.map(|v| (v / cell_m).floor() as i64))
                    .or_default()
                    .push(i as u32);
            }
        }
        Occupancy { cell_m, cells }
    }

    /// Whether a sphere at `c` of radius `r` would overlap one of the binned spheres (radii up
    /// to the cell size / 2).
    fn overlaps(&self, s: &crate::particles::Spheres, c: Vec3, r: f64) -> bool {
        let k = c.map(|v| (v / self.cell_m).floor() as i64);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(list) = self.cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for &j in list {
                            let p = s.position_m[j as usize];
                            let d = sub(p, c);
                            let reach = r + s.radius_m[j as usize];
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < reach * reach {
                                return true;
                            }
                        }
                    }
                }
            }
        }
        false
    }
}
