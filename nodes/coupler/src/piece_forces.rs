//! Hydrodynamic force and torque on whole ice pieces (§2.3), in still water or in the flow
//! around the ship ([`brash_fluid::grid::FlowSample`] at the piece): buoyancy of the submerged
//! part of the piece below the local free surface, at its centroid (so plates get righting
//! moments); Morison drag (Eq. 14) on the submerged projected area with the velocity relative to
//! the water; added mass (Eq. 16); Saffman lift (Eq. 15, optional); a quadratic damping of
//! rotation.
//!
//! The pressure field of the flow acts on a piece through the buoyancy against the local
//! surface (vertically) and, horizontally, as the Froude–Krylov force ρ V Du/Dt, Du/Dt the
//! water's acceleration following it (((u − U x̂)·∇)u for a flow steady in the ship frame): the
//! slope of the surface a floating piece sits on.
//!
//! Added mass (Eq. 16), F_a = C_vm ρ V (Du/Dt − dv/dt): the part C_vm ρ V Du/Dt is a force;
//! the part −m_a dv/dt goes to the left-hand side — the DEM integrates the piece with
//! m + m_a, which it gets in [`HydroForce::added_mass_kg`] — so it is stable however light the
//! piece. As m_a changes with the submergence (ṁ_a = (∂m_a/∂z) w_z, ∂m_a/∂z = −C_vm ρ A_wp,
//! A_wp the waterplane area, w = v − u), a piece going deeper must set the extra water moving:
//! the momentum balance d/dt((m + m_a) w) = F adds −ṁ_a w while ṁ_a > 0 (an inelastic entry,
//! like a slam: it dissipates ½ ṁ_a |w|²). Coming out, the entrained water is left behind and
//! no force is added (its kinetic energy ½ |ṁ_a| |w|² is lost to the water). Both ways the
//! mechanical energy can only fall — a model without the entry term would gain energy, and the
//! conservative Lagrangian form would hand the water's kinetic energy back to a piece leaving
//! it, flinging light pieces out of the water. Rotational added inertia is not modelled.
//!
//! Lift (Eq. 15, as corrected on the reference sheet): F = C_L d² (ρ μ)^½ |ω|^(−½) (u − v) × ω,
//! ω = ∇ × u the water's vorticity, d the equivalent diameter, times the submerged fraction.
//! Potential flow has no vorticity, so it vanishes there; it matters only for a flow with
//! shear (a recorded or measured flow field); off by default.
//!
//! A plate's spheres overlap, so buoyancy is *not* a sum of sphere caps: the piece's volume is
//! represented by columns (the plan grid of [`brash_dem::pieces`] at r/8 spacing, each cell
//! carrying the union's column |z| ≤ t(x, y) in the piece's frame). A column is a straight
//! segment however the piece is turned, so its submerged part and that part's centroid are exact;
//! only the plan is discretised (error < 1 % against the exact cap of a single sphere, tested
//! below). A free sphere uses the exact spherical cap. In the flow the surface at a piece is
//! taken flat at the elevation sampled at its centre (its slope across a piece is neglected:
//! the waves kept are several piece lengths long).
//!
//! Projected area for drag: a plate of plan extents a × b and thickness h, a fraction s of
//! its volume submerged, shows |n_x| b h s + |n_y| a h s + |n_z| a b min(1, 2s) along the unit
//! flow direction n in its own frame (a box estimate; stated, not fitted). Rotation is damped by
//! the strip-theory drag of the plate (see [`WaterModel::rotation_damping`]).
//!
//! Not modelled: wave radiation, which in reality damps a floe's heave and roll quickly; here a
//! disturbed piece rocks for tens of seconds, damped by drag alone.
//!

use std::collections::BTreeMap;

use brash_dem::pieces::plate_counts;
use brash_fluid::grid::{FlowGrid, FlowSample};
use brash_schemas::messages::{HydroForce, ParticleState};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::drag::drag_force_n;
use crate::hydrostatics::{cap_centroid_from_center_m, cap_volume_m3, waterplane_area_m2};

/// Water and coefficients.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WaterModel {
    /// Water density, kg/m³.
    pub density_kg_m3: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Drag coefficient C_d (Eq. 14).
    pub drag_coefficient: f64,
    /// Rotational damping: a multiplier on the strip-theory drag of a rotating plate (each
    /// strip of the submerged plate dragged with C_d at its speed ω r: about a plan axis
    /// ½ C_d ρ s (a b⁴ / 32) ω|ω| with b across the axis; about the normal the edges,
    /// ½ C_d ρ s h (a⁴ + b⁴) / 32 ω|ω|; s the submerged fraction). A free sphere gets
    /// C_r ρ R⁵ |ω| ω with C_r = 0.1 × this multiplier.
    pub rotation_damping: f64,
    /// Added-mass coefficient C_vm (Eq. 16; ½ for a sphere in unbounded water).
    pub added_mass_coefficient: f64,
    /// Saffman lift on (Eq. 15).
    pub lift: bool,
    /// Lift coefficient C_L (1.615 in the literature; the paper prints 1.515).
    pub lift_coefficient: f64,
    /// Dynamic viscosity of the water, Pa·s (sea water near 0 °C).
    pub viscosity_pa_s: f64,
}

impl Default for WaterModel {
    fn default() -> Self {
        WaterModel {
            density_kg_m3: 1025.0,
            gravity_m_s2: 9.81,
            drag_coefficient: 1.0,
            rotation_damping: 1.0,
            added_mass_coefficient: 0.5,
            lift: false,
            lift_coefficient: 1.615,
            viscosity_pa_s: 1.88e-3,
        }
    }
}

/// What lies under the water of a piece: volume, its centroid, and the waterplane area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Submerged {
    /// Submerged volume, m³.
    pub volume_m3: f64,
    /// Its centroid (world), m.
    pub centroid_m: [f64; 3],
    /// Horizontal area of the piece where the surface cuts it, m².
    pub waterplane_m2: f64,
}

/// Quadrature of one plate shape: columns (centre x, y and half-height t in the shape frame)
/// and their plan cell area.
#[derive(Debug, Clone)]
struct PlateQuadrature {
    columns: Vec<[f64; 3]>,
    /// The columns again as lanes of [`LANES`] (x, y, t, 1/t), padded with empty columns
    /// (t = 0, 1/t = 0: no volume, never cut) — the layout the submerged sums run over.
    lanes: Vec<[[f64; LANES]; 4]>,
    cell_m2: f64,
    extent: [f64; 2],
    thickness: f64,
    total: f64,
}

/// Columns summed side by side (independent sums the compiler can keep in one vector register).
const LANES: usize = 4;

/// A plate's submerged sums over its quadrature's columns: volume, moments in the shape frame
/// (Σ dv·x, Σ dv·y, Σ dv·t), and the number of columns the surface cuts. `base_z` is the shape
/// origin's height above the surface, `ex_z`, `ey_z`, `up_z` the heights of the shape axes.
/// Each column runs from t = −h to h along `up`; its low end is at t = −side·h (side = ±1, the
/// sign of `up_z`); below the surface lies the fraction f = clamp(−z_low / (2 h |up_z|), 0, 1) of
/// it, whose centre is at t = side·h·(f − 1). No branch per column: the lanes of [`LANES`]
/// columns are summed apart and added at the end.
fn plate_submerged_sums(
    q: &PlateQuadrature,
    base_z: f64,
    (ex_z, ey_z, up_z): (f64, f64, f64),
) -> (f64, [f64; 3], f64) {
    let side = if up_z >= 0.0 { 1.0 } else { -1.0 };
    let tilt = up_z.abs();
    let inv_rise = 0.5 / tilt;
    let mut v = [0.0; LANES];
    let mut mx = [0.0; LANES];
    let mut my = [0.0; LANES];
    let mut mt = [0.0; LANES];
    let mut cut = [0.0; LANES];
    for [x, y, t, inv_t] in &q.lanes {
        for k in 0..LANES {
            let mid = base_z + ex_z * x[k] + ey_z * y[k];
            let half = tilt * t[k];
            let (lo, hi) = (mid - half, mid + half);
            let f = (-lo * inv_rise * inv_t[k]).clamp(0.0, 1.0);
            let dv = 2.0 * t[k] * f;
            v[k] += dv;
            mx[k] += x[k] * dv;
            my[k] += y[k] * dv;
            mt[k] += side * t[k] * (f - 1.0) * dv;
            cut[k] += if lo < 0.0 && hi > 0.0 { 1.0 } else { 0.0 };
        }
    }
    let total = |a: [f64; LANES]| a.iter().sum::<f64>();
    let cell = q.cell_m2;
    (
        total(v) * cell,
        [total(mx) * cell, total(my) * cell, total(mt) * cell],
        total(cut),
    )
}

fn plate_quadrature(nx: u32, ny: u32, r: f64) -> PlateQuadrature {
    let half = [0.5 * (nx - 1) as f64 * r, 0.5 * (ny - 1) as f64 * r];
    let h = r / 8.0;
    let (cx, cy) = (
        ((2.0 * half[0] + 2.0 * r) / h).ceil() as usize,
        ((2.0 * half[1] + 2.0 * r) / h).ceil() as usize,
    );
    let mut columns = Vec::new();
    for j in 0..cy {
        let y = -half[1] - r + (j as f64 + 0.5) * h;
        for i in 0..cx {
            let x = -half[0] - r + (i as f64 + 0.5) * h;
            let mut top2: f64 = 0.0;
            for b in 0..ny {
                for a in 0..nx {
                    let (sx, sy) = (a as f64 * r - half[0], b as f64 * r - half[1]);
                    top2 = top2.max(r * r - (x - sx).powi(2) - (y - sy).powi(2));
                }
            }
            if top2 > 0.0 {
                columns.push([x, y, top2.sqrt()]);
            }
        }
    }
    let cell_m2 = h * h;
    let total = columns.iter().map(|c| 2.0 * c[2] * cell_m2).sum();
    let lanes = columns
        .chunks(LANES)
        .map(|group| {
            let mut lane = [[0.0; LANES]; 4];
            for (k, c) in group.iter().enumerate() {
                lane[0][k] = c[0];
                lane[1][k] = c[1];
                lane[2][k] = c[2];
                lane[3][k] = 1.0 / c[2];
            }
            lane
        })
        .collect();
    PlateQuadrature {
        columns,
        lanes,
        cell_m2,
        extent: [(nx + 1) as f64 * r, (ny + 1) as f64 * r],
        thickness: 2.0 * r,
        total,
    }
}

/// Computes hydrodynamic forces for pieces of ice of one thickness.
#[derive(Debug, Clone)]
pub struct PieceForces {
    /// The water model.
    pub model: WaterModel,
    radius_m: f64,
    plates: BTreeMap<u32, PlateQuadrature>,
}

impl PieceForces {
    /// For ice of thickness `thickness_m` (plate spheres of radius h/2).
    pub fn new(model: WaterModel, thickness_m: f64) -> PieceForces {
        PieceForces {
            model,
            radius_m: 0.5 * thickness_m,
            plates: BTreeMap::new(),
        }
    }

    /// Submerged volume (m³) and its centroid (world, m) of a piece in still water.
    pub fn submerged(&mut self, p: &ParticleState) -> (f64, [f64; 3]) {
        let s = self.submerged_below(p, 0.0);
        (s.volume_m3, s.centroid_m)
    }

    /// The quadrature of a prepared plate shape.
    fn plate(&self, shape_id: u32, (nx, ny): (u32, u32)) -> &PlateQuadrature {
        self.plates.get(&shape_id).unwrap_or_else(|| {
            panic!("the {nx} x {ny} plate's quadrature was not prepared (PieceForces::prepare)")
        })
    }

    /// Makes the column quadrature of `shape_id` if it is a plate's and not yet made: once it
    /// is, the `*_prepared` methods find it from `&self` (so pieces can be summed side by side).
    pub fn prepare(&mut self, shape_id: u32) {
        if let Some((nx, ny)) = plate_counts(shape_id) {
            let r = self.radius_m;
            self.plates
                .entry(shape_id)
                .or_insert_with(|| plate_quadrature(nx, ny, r));
        }
    }

    /// What of a piece lies below a flat surface at height `surface_m`.
    pub fn submerged_below(&mut self, p: &ParticleState, surface_m: f64) -> Submerged {
        self.prepare(p.shape_id);
        self.submerged_below_prepared(p, surface_m)
    }

    /// As [`PieceForces::submerged_below`], from `&self`, for a piece whose shape was
    /// [prepared](PieceForces::prepare).
    ///
    /// # Panics
    /// If the piece is a plate whose shape was not prepared.
    pub fn submerged_below_prepared(&self, p: &ParticleState, surface_m: f64) -> Submerged {
        let x = p.position_m;
        match plate_counts(p.shape_id) {
            None => {
                let r = p.equivalent_radius_m;
                let h = (r - (x[2] - surface_m)).clamp(0.0, 2.0 * r);
                let d = cap_centroid_from_center_m(r, h);
                Submerged {
                    volume_m3: cap_volume_m3(r, h),
                    centroid_m: [x[0], x[1], x[2] - d],
                    waterplane_m2: waterplane_area_m2(r, h),
                }
            }
            Some((nx, ny)) => {
                let q = self.plate(p.shape_id, (nx, ny));
                let o = p.orientation_wxyz;
                let rot = UnitQuaternion::from_quaternion(Quaternion::new(o[0], o[1], o[2], o[3]));
                let mut waterplane = 0.0;
                let r = rot.to_rotation_matrix();
                let (ex, ey, up) = (
                    r.matrix().column(0).into_owned(),
                    r.matrix().column(1).into_owned(),
                    r.matrix().column(2).into_owned(),
                );
                let origin = Vector3::from(x);
                let (v, m) = if up.z.abs() > 1e-9 {
                    // Only heights are needed per column: the submerged parts' moments are
                    // summed in the shape frame and turned into the world once.
                    let (v, [m_x, m_y, m_t], cut) =
                        plate_submerged_sums(q, origin.z - surface_m, (ex.z, ey.z, up.z));
                    waterplane = cut * q.cell_m2 / up.z.abs().max(0.1);
                    let m = if v > 0.0 {
                        ex * (m_x / v) + ey * (m_y / v) + up * (m_t / v)
                    } else {
                        Vector3::zeros()
                    };
                    (v, m)
                } else {
                    // On its edge (the columns horizontal): each column is under water or not
                    // as a whole.
                    let (mut v, mut m) = (0.0, Vector3::zeros());
                    for col in &q.columns {
                        let at = ex * col[0] + ey * col[1];
                        if origin.z + at.z < surface_m {
                            let dv = 2.0 * col[2] * q.cell_m2;
                            v += dv;
                            m += at * dv;
                        }
                    }
                    (v, if v > 0.0 { m / v } else { m })
                };
                let c = origin + m;
                Submerged {
                    volume_m3: v,
                    centroid_m: c.into(),
                    waterplane_m2: waterplane,
                }
            }
        }
    }

    /// Force and torque (about the centre of mass) on one piece in still water.
    pub fn force(&mut self, p: &ParticleState) -> HydroForce {
        self.prepare(p.shape_id);
        self.force_prepared(p)
    }

    /// As [`PieceForces::force`], from `&self` (see [`PieceForces::submerged_below_prepared`]).
    pub fn force_prepared(&self, p: &ParticleState) -> HydroForce {
        self.force_in_prepared(p, &FlowSample::default(), 0.0)
    }

    /// Force, torque and added mass of one piece in the water `flow` sampled at its centre,
    /// the flow steady in a ship frame moving at `ship_speed_m_s` along x.
    pub fn force_in(
        &mut self,
        p: &ParticleState,
        flow: &FlowSample,
        ship_speed_m_s: f64,
    ) -> HydroForce {
        self.prepare(p.shape_id);
        self.force_in_prepared(p, flow, ship_speed_m_s)
    }

    /// As [`PieceForces::force_in`], from `&self` (see
    /// [`PieceForces::submerged_below_prepared`]).
    pub fn force_in_prepared(
        &self,
        p: &ParticleState,
        flow: &FlowSample,
        ship_speed_m_s: f64,
    ) -> HydroForce {
        let m = self.model;
        let sub = self.submerged_below_prepared(p, flow.elevation_m);
        let v_sub = sub.volume_m3;
        let x = Vector3::from(p.position_m);
        let rho = m.density_kg_m3;
        let buoyancy = Vector3::new(0.0, 0.0, rho * m.gravity_m_s2 * v_sub);
        let mut force = buoyancy;
        let mut torque = (Vector3::from(sub.centroid_m) - x).cross(&buoyancy);
        let water = Vector3::from(flow.velocity_m_s);
        let relative = Vector3::from(p.velocity_m_s) - water;
        let speed = relative.norm();
        if v_sub > 0.0 && speed > 0.0 {
            let area = self.projected_area(p, v_sub, &(relative / speed));
            let f = drag_force_n(m.drag_coefficient, rho, area, speed);
            force += relative / speed * f;
        }
        // The water's own acceleration Du/Dt = ((u − U x̂)·∇)u (steady in the ship frame):
        // the added-mass force C_vm ρ V Du/Dt (Eq. 16), and horizontally the pressure gradient
        // that drives it, ρ V Du/Dt (Froude–Krylov; its vertical part is the buoyancy against
        // the local surface, which already holds the dynamic pressure).
        let added = m.added_mass_coefficient * rho * v_sub;
        let g = &flow.gradient_1_s;
        let convecting = [water.x - ship_speed_m_s, water.y, water.z];
        for i in 0..3 {
            let accel: f64 = (0..3).map(|j| convecting[j] * g[i][j]).sum();
            let pressure = if i < 2 { rho * v_sub } else { 0.0 };
            force[i] += (added + pressure) * accel;
        }
        let dma_dt = -m.added_mass_coefficient * rho * sub.waterplane_m2 * relative.z;
        if dma_dt > 0.0 {
            force -= relative * dma_dt;
        }
        if m.lift && v_sub > 0.0 {
            let vorticity = Vector3::new(g[2][1] - g[1][2], g[0][2] - g[2][0], g[1][0] - g[0][1]);
            let w = vorticity.norm();
            if w > 0.0 {
                let d = 2.0 * p.equivalent_radius_m;
                let fraction = (v_sub / self.volume_m3(p)).clamp(0.0, 1.0);
                force += (-relative).cross(&vorticity)
                    * (m.lift_coefficient * d * d * (rho * m.viscosity_pa_s / w).sqrt() * fraction);
            }
        }
        let spin = Vector3::from(p.angular_velocity_rad_s);
        if v_sub > 0.0 {
            torque += self.rotation_drag(p, v_sub, &spin);
        }
        HydroForce {
            particle_id: p.particle_id,
            force_n: force.into(),
            torque_nm: torque.into(),
            added_mass_kg: added,
        }
    }

    /// As [`PieceForces::force_in`], the flow sampled from `grid` (the fluid node's, ship frame)
    /// at the piece's centre; `waterline_origin_m` is where the ship frame's origin (midship,
    /// centreline, waterline) is in the world now.
    pub fn force_in_grid(
        &mut self,
        p: &ParticleState,
        grid: &FlowGrid,
        waterline_origin_m: [f64; 3],
        ship_speed_m_s: f64,
    ) -> HydroForce {
        self.prepare(p.shape_id);
        self.force_in_grid_prepared(p, grid, waterline_origin_m, ship_speed_m_s)
    }

    /// As [`PieceForces::force_in_grid`], from `&self` (see
    /// [`PieceForces::submerged_below_prepared`]).
    pub fn force_in_grid_prepared(
        &self,
        p: &ParticleState,
        grid: &FlowGrid,
        waterline_origin_m: [f64; 3],
        ship_speed_m_s: f64,
    ) -> HydroForce {
        let (x, o) = (p.position_m, waterline_origin_m);
        let here = grid.sample([x[0] - o[0], x[1] - o[1], x[2] - o[2]]);
        self.force_in_prepared(p, &here, ship_speed_m_s)
    }

    /// Volume of a piece, m³.
    fn volume_m3(&self, p: &ParticleState) -> f64 {
        match self.plates.get(&p.shape_id) {
            Some(q) => q.total,
            None => 4.0 / 3.0 * std::f64::consts::PI * p.equivalent_radius_m.powi(3),
        }
    }

    /// Drag torque on a rotating piece (see [`WaterModel::rotation_damping`]), N·m.
    fn rotation_drag(&self, p: &ParticleState, v_sub: f64, w: &Vector3<f64>) -> Vector3<f64> {
        let m = self.model;
        let Some(q) = self.plates.get(&p.shape_id) else {
            let l = p.equivalent_radius_m;
            return -w * (w.norm() * 0.1 * m.rotation_damping * m.density_kg_m3 * l.powi(5));
        };
        let o = p.orientation_wxyz;
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(o[0], o[1], o[2], o[3]));
        let wb = rot.inverse() * w;
        let s = (v_sub / q.total).clamp(0.0, 1.0);
        let [a, b] = q.extent;
        let k = 0.5 * m.drag_coefficient * m.density_kg_m3 * s * m.rotation_damping / 32.0;
        let coefficients = [
            k * a * b.powi(4),
            k * b * a.powi(4),
            k * q.thickness * (a.powi(4) + b.powi(4)),
        ];
        let tb = Vector3::new(
            -coefficients[0] * wb.x * wb.x.abs(),
            -coefficients[1] * wb.y * wb.y.abs(),
            -coefficients[2] * wb.z * wb.z.abs(),
        );
        rot * tb
    }

    /// Projected area of the submerged part along unit direction `n` (world), m².
    fn projected_area(&self, p: &ParticleState, v_sub: f64, n: &Vector3<f64>) -> f64 {
        // A free sphere (`SPHERE_SHAPE`, or any id that is not a plate).
        if plate_counts(p.shape_id).is_none() {
            let r = p.equivalent_radius_m;
            let s = v_sub / (4.0 / 3.0 * std::f64::consts::PI * r.powi(3));
            return std::f64::consts::PI * r * r * s.clamp(0.0, 1.0).sqrt();
        }
        let q = &self.plates[&p.shape_id];
        let o = p.orientation_wxyz;
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(o[0], o[1], o[2], o[3]));
        let nb = rot.inverse() * n;
        let s = (v_sub / q.total).clamp(0.0, 1.0);
        let [a, b] = q.extent;
        let h = q.thickness;
        nb.x.abs() * b * h * s + nb.y.abs() * a * h * s + nb.z.abs() * a * b * (2.0 * s).min(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(shape_id: u32, z: f64, r_eq: f64) -> ParticleState {
        ParticleState {
            particle_id: 1,
            shape_id,
            reserved: 0,
            position_m: [0.0, 0.0, z],
            orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
            velocity_m_s: [0.0; 3],
            angular_velocity_rad_s: [0.0; 3],
            equivalent_radius_m: r_eq,
        }
    }

    #[test]
    fn a_one_sphere_plate_buoys_like_its_exact_cap() {
        let r = 0.35;
        let mut f = PieceForces::new(WaterModel::default(), 2.0 * r);
        let id = brash_dem::pieces::plate_shape_id(1, 1);
        for z in [0.2, 0.0, -0.15] {
            let (v, c) = f.submerged(&state(id, z, r));
            let exact = cap_volume_m3(r, r - z);
            assert!((v / exact - 1.0).abs() < 0.01, "z = {z}: {v} vs {exact}");
            let d = cap_centroid_from_center_m(r, r - z);
            assert!((z - c[2] - d).abs() < 0.02 * r, "centroid {c:?} vs {d}");
        }
    }

    #[test]
    fn a_plate_floats_where_buoyancy_equals_its_weight_and_rights_itself() {
        let r = 0.35;
        let mut f = PieceForces::new(WaterModel::default(), 2.0 * r);
        let id = brash_dem::pieces::plate_shape_id(4, 3);
        let (props, _) = brash_dem::pieces::plate_mass_properties(4, 3, r, 1e-4);
        let weight = 910.0 * props.volume_m3 * 9.81;
        // Deep under water the quadrature holds the DEM's volume of the union (the two codes
        // see the same piece).
        let (v_all, _) = f.submerged(&state(id, -10.0, 0.5));
        assert!(
            (v_all / props.volume_m3 - 1.0).abs() < 0.01,
            "{v_all} vs {}",
            props.volume_m3
        );
        // It floats where buoyancy meets its weight (bisection on the height): 910/1025 of its
        // volume under water, its centre a little below the surface.
        let (mut lo, mut hi) = (-r, r);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f.force(&state(id, mid, 0.5)).force_n[2] > weight {
                lo = mid
            } else {
                hi = mid
            }
        }
        let z = 0.5 * (lo + hi);
        let (v_sub, _) = f.submerged(&state(id, z, 0.5));
        assert!((v_sub / v_all - 910.0 / 1025.0).abs() < 0.01);
        assert!(z < 0.0 && z > -r, "floats with its centre at {z} m");
        // Tilted about x: the torque turns it back.
        let mut s = state(id, z, 0.5);
        let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
        s.orientation_wxyz = [q.w, q.i, q.j, q.k];
        let t = f.force(&s).torque_nm;
        assert!(t[0] < 0.0, "righting torque {t:?}");
    }

    /// The submerged volume and centroid of a plate summed column by column in the world (the
    /// quadrature written out directly), to check the shape-frame sums against.
    fn submerged_in_the_world(
        f: &mut PieceForces,
        p: &ParticleState,
        surface_m: f64,
    ) -> (f64, Vector3<f64>) {
        let (nx, ny) = plate_counts(p.shape_id).unwrap();
        let q = plate_quadrature(nx, ny, f.radius_m);
        let o = p.orientation_wxyz;
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(o[0], o[1], o[2], o[3]));
        let r = rot.to_rotation_matrix();
        let (ex, ey, up) = (
            r.matrix().column(0).into_owned(),
            r.matrix().column(1).into_owned(),
            r.matrix().column(2).into_owned(),
        );
        let origin = Vector3::from(p.position_m);
        let (mut v, mut m) = (0.0, Vector3::zeros());
        for col in &q.columns {
            let mid = origin + ex * col[0] + ey * col[1];
            let (a, b) = (mid - up * col[2], mid + up * col[2]);
            let (lo, hi) = if a.z <= b.z { (a, b) } else { (b, a) };
            let (lo_z, hi_z) = (lo.z - surface_m, hi.z - surface_m);
            if lo_z >= 0.0 {
                continue;
            }
            let frac = if hi_z <= 0.0 {
                1.0
            } else {
                -lo_z / (hi_z - lo_z)
            };
            let dv = 2.0 * col[2] * q.cell_m2 * frac;
            v += dv;
            m += (lo + (hi - lo) * (0.5 * frac)) * dv;
        }
        (v, if v > 0.0 { m / v } else { origin })
    }

    #[test]
    fn the_shape_frame_sums_give_the_columns_volume_and_centroid_at_any_tilt() {
        let r = 0.35;
        let mut f = PieceForces::new(WaterModel::default(), 2.0 * r);
        let id = brash_dem::pieces::plate_shape_id(4, 3);
        let mut checked = 0;
        for (k, z) in [-0.4, -0.2, -0.05, 0.0, 0.1, 0.3].into_iter().enumerate() {
            for tilt in [0.0, 0.15, 0.7, std::f64::consts::FRAC_PI_2, 1.6, 2.5, 3.1] {
                // About a skew axis, so that the plate is also turned in plan (upside down at
                // the larger angles: the low end of each column swaps).
                let axis =
                    nalgebra::Unit::new_normalize(Vector3::new(1.0, 0.3 + 0.1 * k as f64, 0.2));
                let q = UnitQuaternion::from_axis_angle(&axis, tilt);
                let mut s = state(id, z, 0.5);
                s.position_m = [3.0, -2.0, z];
                s.orientation_wxyz = [q.w, q.i, q.j, q.k];
                let surface = 0.05;
                let got = f.submerged_below(&s, surface);
                let (v, c) = submerged_in_the_world(&mut f, &s, surface);
                assert!(
                    (got.volume_m3 - v).abs() <= 1e-12 * v.max(1e-3),
                    "z {z}, tilt {tilt}: volumes {} and {v}",
                    got.volume_m3
                );
                let gap = (Vector3::from(got.centroid_m) - c).norm();
                assert!(gap < 1e-12, "z {z}, tilt {tilt}: centroids {gap} m apart");
                checked += usize::from(v > 0.0);
            }
        }
        assert!(checked > 20, "only {checked} cases under water");
    }

    fn submerged_sphere(z: f64) -> ParticleState {
        state(SPHERE_SHAPE_ID, z, 0.5)
    }

    const SPHERE_SHAPE_ID: u32 = brash_dem::pieces::SPHERE_SHAPE;

    #[test]
    fn in_a_flow_the_water_sets_buoyancy_drag_added_mass_and_lift() {
        let model = WaterModel {
            lift: true,
            ..WaterModel::default()
        };
        let mut f = PieceForces::new(model, 1.0);
        let r: f64 = 0.5;
        // Buoyancy follows the local surface: 0.1 m of elevation is the same as the piece
        // 0.1 m lower in still water.
        let raised = FlowSample {
            elevation_m: 0.1,
            ..Default::default()
        };
        let a = f.force_in(&submerged_sphere(0.2), &raised, 0.0);
        let b = f.force(&submerged_sphere(0.1));
        assert!((a.force_n[2] - b.force_n[2]).abs() < 1e-9 * b.force_n[2]);
        // A piece at rest in a current is dragged along it: ½ C_d ρ A |u| u.
        let current = FlowSample {
            velocity_m_s: [0.5, 0.0, 0.0],
            ..Default::default()
        };
        let deep = submerged_sphere(-2.0);
        let drag = f.force_in(&deep, &current, 0.0).force_n[0];
        let expected = 0.5 * 1.0 * 1025.0 * std::f64::consts::PI * r * r * 0.25;
        assert!(
            (drag / expected - 1.0).abs() < 1e-12,
            "{drag} vs {expected}"
        );
        // Added mass: m_a = C_vm ρ V, and along x the force (m_a + ρ V) ((u − U x̂)·∇)u of the
        // water's own acceleration (added mass and pressure gradient; a flow steady in a frame
        // moving at U = 3 m/s along x).
        let gradient = [[0.2, 0.0, 0.0], [0.0, -0.1, 0.0], [0.0, 0.0, -0.1]];
        let accelerating = FlowSample {
            velocity_m_s: [0.5, 0.0, 0.0],
            gradient_1_s: gradient,
            elevation_m: 0.0,
        };
        let moving = ParticleState {
            velocity_m_s: [0.5, 0.0, 0.0],
            ..deep
        };
        let h = f.force_in(&moving, &accelerating, 3.0);
        let volume = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        assert!((h.added_mass_kg - 0.5 * 1025.0 * volume).abs() < 1e-9);
        let expected = (h.added_mass_kg + 1025.0 * volume) * (0.5 - 3.0) * 0.2;
        assert!(
            (h.force_n[0] - expected).abs() < 1e-9 * expected.abs(),
            "{h:?}"
        );
        // Lift in a shear u = G z x̂ (vorticity G ŷ) on a sphere sliding against it along x:
        // C_L d² (ρ μ)^½ |G|^½ |u − v|, along (u − v) × ω.
        let g = 0.4;
        let shear = FlowSample {
            gradient_1_s: [[0.0, 0.0, g], [0.0; 3], [0.0; 3]],
            ..Default::default()
        };
        let sliding = ParticleState {
            velocity_m_s: [-0.3, 0.0, 0.0],
            ..deep
        };
        let lift = f.force_in(&sliding, &shear, 0.0).force_n[2]
            - f.force_in(&sliding, &FlowSample::default(), 0.0).force_n[2];
        let expected = 1.615 * 1.0 * (1025.0f64 * 1.88e-3 * g).sqrt() * 0.3;
        assert!(
            (lift / expected - 1.0).abs() < 1e-12,
            "{lift} vs {expected}"
        );
        // Potential flow has no vorticity: no lift.
        let irrotational = FlowSample {
            gradient_1_s: [[0.0, 0.0, g], [0.0; 3], [g, 0.0, 0.0]],
            ..Default::default()
        };
        assert_eq!(
            f.force_in(&sliding, &irrotational, 0.0).force_n[2],
            f.force_in(&sliding, &FlowSample::default(), 0.0).force_n[2]
        );
    }
}
