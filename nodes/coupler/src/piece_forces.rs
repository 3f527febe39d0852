//! Hydrodynamic force and torque on whole ice pieces in still water (§2.3): buoyancy of the
//! submerged part of the piece at its centroid (so plates get righting moments), Morison drag
//! (Eq. 14) on the submerged projected area, and a quadratic damping of rotation.
//!
//! A plate's spheres overlap, so buoyancy is *not* a sum of sphere caps: the piece's volume is
//! represented by columns (the plan grid of [`brash_dem::pieces`] at r/8 spacing, each cell
//! carrying the union's column |z| ≤ t(x, y) in the piece's frame). A column is a straight
//! segment however the piece is turned, so its submerged part and that part's centroid are exact;
//! only the plan is discretised (error < 1 % against the exact cap of a single sphere, tested
//! below). A free sphere uses the exact spherical cap.
//!
//! Projected area for drag: a plate of plan extents a × b and thickness h, a fraction s of
//! its volume submerged, shows |n_x| b h s + |n_y| a h s + |n_z| a b min(1, 2s) along the unit
//! flow direction n in its own frame (a box estimate; stated, not fitted). Rotation is damped by
//! the strip-theory drag of the plate (see [`StillWaterModel::rotation_damping`]).
//!
//! Not modelled: wave radiation, which in reality damps a floe's heave and roll quickly; here a
//! disturbed piece rocks for tens of seconds, damped by drag alone.
//!
//! Not yet: added mass (Eq. 16) and lift (Eq. 15) for whole pieces in the DEM exchange.

use std::collections::BTreeMap;

use brash_dem::pieces::plate_counts;
use brash_schemas::messages::{HydroForce, ParticleState};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use crate::drag::drag_force_n;
use crate::hydrostatics::{cap_centroid_from_center_m, cap_volume_m3};

/// Water and coefficients.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StillWaterModel {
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
}

impl Default for StillWaterModel {
    fn default() -> Self {
        StillWaterModel {
            density_kg_m3: 1025.0,
            gravity_m_s2: 9.81,
            drag_coefficient: 1.0,
            rotation_damping: 1.0,
        }
    }
}

/// Quadrature of one plate shape: columns (centre x, y and half-height t in the shape frame)
/// and their plan cell area.
#[derive(Debug, Clone)]
struct PlateQuadrature {
    columns: Vec<[f64; 3]>,
    cell_m2: f64,
    extent: [f64; 2],
    thickness: f64,
    total: f64,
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
    PlateQuadrature {
        columns,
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
    pub model: StillWaterModel,
    radius_m: f64,
    plates: BTreeMap<u32, PlateQuadrature>,
}

impl PieceForces {
    /// For ice of thickness `thickness_m` (plate spheres of radius h/2).
    pub fn new(model: StillWaterModel, thickness_m: f64) -> PieceForces {
        PieceForces {
            model,
            radius_m: 0.5 * thickness_m,
            plates: BTreeMap::new(),
        }
    }

    /// Submerged volume (m³) and its centroid (world, m) of a piece.
    pub fn submerged(&mut self, p: &ParticleState) -> (f64, [f64; 3]) {
        let x = p.position_m;
        match plate_counts(p.shape_id) {
            None => {
                let r = p.equivalent_radius_m;
                let h = (r - x[2]).clamp(0.0, 2.0 * r);
                let v = cap_volume_m3(r, h);
                let d = cap_centroid_from_center_m(r, h);
                (v, [x[0], x[1], x[2] - d])
            }
            Some((nx, ny)) => {
                let r = self.radius_m;
                let q = self
                    .plates
                    .entry(p.shape_id)
                    .or_insert_with(|| plate_quadrature(nx, ny, r));
                let o = p.orientation_wxyz;
                let rot = UnitQuaternion::from_quaternion(Quaternion::new(o[0], o[1], o[2], o[3]));
                let (mut v, mut m) = (0.0, Vector3::zeros());
                let r = rot.to_rotation_matrix();
                let (ex, ey, up) = (
                    r.matrix().column(0).into_owned(),
                    r.matrix().column(1).into_owned(),
                    r.matrix().column(2).into_owned(),
                );
                let origin = Vector3::from(x);
                for col in &q.columns {
                    // The column from (x, y, −t) to (x, y, t), in the world.
                    let mid = origin + ex * col[0] + ey * col[1];
                    let (a, b) = (mid - up * col[2], mid + up * col[2]);
                    let (lo, hi) = if a.z <= b.z { (a, b) } else { (b, a) };
                    if lo.z >= 0.0 {
                        continue;
                    }
                    // Fraction of the segment below z = 0, from its low end.
                    let f = if hi.z <= 0.0 {
                        1.0
                    } else {
                        -lo.z / (hi.z - lo.z)
                    };
                    let dv = 2.0 * col[2] * q.cell_m2 * f;
                    v += dv;
                    m += (lo + (hi - lo) * (0.5 * f)) * dv;
                }
                let c = if v > 0.0 { m / v } else { Vector3::from(x) };
                (v, c.into())
            }
        }
    }

    /// Force and torque (about the centre of mass) on one piece.
    pub fn force(&mut self, p: &ParticleState) -> HydroForce {
        let m = self.model;
        let (v_sub, c) = self.submerged(p);
        let x = Vector3::from(p.position_m);
        let buoyancy = Vector3::new(0.0, 0.0, m.density_kg_m3 * m.gravity_m_s2 * v_sub);
        let mut force = buoyancy;
        let mut torque = (Vector3::from(c) - x).cross(&buoyancy);
        let u = Vector3::from(p.velocity_m_s);
        let speed = u.norm();
        if v_sub > 0.0 && speed > 0.0 {
            let area = self.projected_area(p, v_sub, &(u / speed));
            let f = drag_force_n(m.drag_coefficient, m.density_kg_m3, area, speed);
            force += u / speed * f;
        }
        let w = Vector3::from(p.angular_velocity_rad_s);
        if v_sub > 0.0 {
            torque += self.rotation_drag(p, v_sub, &w);
        }
        HydroForce {
            particle_id: p.particle_id,
            force_n: force.into(),
            torque_nm: torque.into(),
        }
    }

    /// Drag torque on a rotating piece (see [`StillWaterModel::rotation_damping`]), N·m.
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
    fn projected_area(&mut self, p: &ParticleState, v_sub: f64, n: &Vector3<f64>) -> f64 {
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
        let mut f = PieceForces::new(StillWaterModel::default(), 2.0 * r);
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
        let mut f = PieceForces::new(StillWaterModel::default(), 2.0 * r);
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
}
