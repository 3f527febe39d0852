//! The bonds stage: each parallel bond's loads on its two spheres (Eq. 3–8), its failure
//! (Eq. 5–6), the broken bonds removed and reported.

#![allow(clippy::needless_range_loop)]

use super::energy::Energy;
use super::{PARALLEL_MIN, Stepper};
use crate::bond::BondFailure;
use crate::particles::{Bond, Ice, Spheres, Vec3};
use crate::vec3::{add, add_to, cross, dot, scale, sub};
use rayon::prelude::*;

/// What one bond contributes in a step.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct BondLoad {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    elastic_j: f64,
    failure: Option<BondFailure>,
}

/// One step of a parallel bond between spheres i and j (incremental, Potyondy & Cundall): the
/// stored shear force and bending moment are turned into the current tangent plane, the loads
/// grow with the relative motion of the step (half-step velocities × Δt), and the criterion of
/// Eq. 5–6 is checked.
fn bond_step(s: &Spheres, b: &mut Bond, dt: f64) -> BondLoad {
    let (iu, ju) = (b.i as usize, b.j as usize);
    let (xi, xj) = (s.position_m[iu], s.position_m[ju]);
    let d = sub(xj, xi);
    let dist = dot(d, d).sqrt();
    if dist == 0.0 {
        return BondLoad::default();
    }
    let n = scale(d, 1.0 / dist);
    let (ri, rj) = (s.radius_m[iu], s.radius_m[ju]);
    // The bond disc sits in the middle of the gap (or overlap) between the two surfaces.
    let c = add(xi, scale(n, ri + 0.5 * (dist - ri - rj)));
    let (ai, aj) = (sub(c, xi), sub(c, xj));
    let (wi, wj) = (s.angular_velocity_rad_s[iu], s.angular_velocity_rad_s[ju]);
    let vrel = sub(
        add(s.velocity_m_s[iu], cross(wi, ai)),
        add(s.velocity_m_s[ju], cross(wj, aj)),
    );
    let wrel = sub(wi, wj);
    let st = &mut b.state;
    st.shear_force_n = in_plane(st.shear_force_n, n);
    st.bending_nm = in_plane(st.bending_nm, n);
    let un = dot(vrel, n);
    let wn = dot(wrel, n);
    st.accumulate(
        &b.properties,
        un * dt,
        scale(sub(vrel, scale(n, un)), dt),
        wn * dt,
        scale(sub(wrel, scale(n, wn)), dt),
    );
    let p = &b.properties;
    let (a, inertia, polar) = (p.area_m2(), p.inertia_m4(), p.polar_m4());
    let kn = p.normal_stiffness_pa_m;
    let ks = p.shear_stiffness_pa_m;
    let elastic_j = st.normal_force_n.powi(2) / (2.0 * kn * a)
        + dot(st.shear_force_n, st.shear_force_n) / (2.0 * ks * a)
        + st.twist_nm.powi(2) / (2.0 * ks * polar)
        + dot(st.bending_nm, st.bending_nm) / (2.0 * kn * inertia);
    let force_i = add(scale(n, -st.normal_force_n), st.shear_force_n);
    let moment = add(st.bending_nm, scale(n, st.twist_nm));
    BondLoad {
        force_i,
        torque_i: add(cross(ai, st.shear_force_n), moment),
        torque_j: sub(cross(aj, scale(st.shear_force_n, -1.0)), moment),
        elastic_j,
        failure: st.failure(p),
    }
}

/// `v` turned into the plane normal to `n`, its length kept.
fn in_plane(v: Vec3, n: Vec3) -> Vec3 {
    let len = dot(v, v).sqrt();
    let w = sub(v, scale(n, dot(v, n)));
    let l = dot(w, w).sqrt();
    if l > 0.0 { scale(w, len / l) } else { w }
}

impl Stepper {
    /// Bond loads (in parallel, summed in bond order); broken bonds are removed and reported.
    pub(super) fn bond_forces(&mut self, ice: &mut Ice, energy: &mut Energy, dt: f64) {
        self.broken_bonds.clear();
        if ice.bonds.is_empty() {
            return;
        }
        let s = &ice.spheres;
        self.bond_results.clear();
        if ice.bonds.len() >= PARALLEL_MIN {
            ice.bonds
                .par_iter_mut()
                .map(|b| bond_step(s, b, dt))
                .collect_into_vec(&mut self.bond_results);
        } else {
            self.bond_results
                .extend(ice.bonds.iter_mut().map(|b| bond_step(s, b, dt)));
        }
        for (b, r) in ice.bonds.iter().zip(&self.bond_results) {
            if let Some(f) = r.failure {
                // A broken bond carries nothing from this step on; its stored energy is released.
                self.broken_bonds.push((*b, f));
                self.ledger.fracture_j += r.elastic_j;
                continue;
            }
            let (iu, ju) = (b.i as usize, b.j as usize);
            add_to(&mut self.force[iu], r.force_i);
            add_to(&mut self.force[ju], scale(r.force_i, -1.0));
            add_to(&mut self.torque[iu], r.torque_i);
            add_to(&mut self.torque[ju], r.torque_j);
            energy.bond += r.elastic_j;
        }
        if !self.broken_bonds.is_empty() {
            let results = &self.bond_results;
            let mut k = 0;
            ice.bonds.retain(|_| {
                k += 1;
                results[k - 1].failure.is_none()
            });
        }
    }
}
