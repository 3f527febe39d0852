//! Mindlin tangential contact with Coulomb friction (Eq. 12), history kept in the tangent plane.
//!
//! Spring: F_s = −S_t ξ with S_t = 8 G* √(R* δ) and ξ the tangential displacement accumulated from
//! the relative tangential velocity of the contact points; damping −γ_t v_t with
//! γ_t = −2 √(5/6) β √(S_t m*). Coulomb limit: |F_t| ≤ μ F_n; when it is reached the force is
//! scaled back to μ F_n and the spring is reset to match (the LIGGGHTS convention), so that
//! sliding dissipates and sticking resumes from the limit. Each step the stored ξ is projected
//! onto the current tangent plane with its length kept, so the history follows a rolling contact.

use crate::material::Effective;
use crate::vec3::{dot, scale, sub};

pub use crate::vec3::Vec3;

/// The tangential law of one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialLaw {
    /// Effective values of the contact.
    pub effective: Effective,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Damping parameter β (as the normal law's).
    pub beta: f64,
}

/// Per-contact tangential history (24 bytes: the force pass reads and writes one for every
/// touching pair every step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TangentialHistory {
    /// Tangential spring displacement ξ, m.
    pub displacement_m: Vec3,
}

impl TangentialLaw {
    /// Updates `history` for one step `dt_s` and returns the tangential force on body i (N).
    ///
    /// `normal`: unit contact normal; `delta_m`: overlap; `normal_force_n`: the (non-negative)
    /// normal force; `slip_velocity_m_s`: relative velocity of the contact point of i with
    /// respect to j.
    pub fn force(
        &self,
        history: &mut TangentialHistory,
        normal: Vec3,
        delta_m: f64,
        normal_force_n: f64,
        slip_velocity_m_s: Vec3,
        dt_s: f64,
    ) -> Vec3 {
        self.force_with_energy(
            history,
            normal,
            delta_m,
            normal_force_n,
            slip_velocity_m_s,
            dt_s,
        )
        .force_n
    }

    /// [`TangentialLaw::force`] with the energy bookkeeping of the step.
    pub fn force_with_energy(
        &self,
        history: &mut TangentialHistory,
        normal: Vec3,
        delta_m: f64,
        normal_force_n: f64,
        slip_velocity_m_s: Vec3,
        dt_s: f64,
    ) -> TangentialStep {
        let e = &self.effective;
        let st = 8.0 * e.shear_pa * (e.radius_m * delta_m.max(0.0)).sqrt();
        let gamma = -2.0 * (5.0f64 / 6.0).sqrt() * self.beta * (st * e.mass_kg).sqrt();
        let vt = sub(
            slip_velocity_m_s,
            scale(normal, dot(slip_velocity_m_s, normal)),
        );
        let limit = self.friction * normal_force_n.max(0.0);
        let (f, sliding) = spring_step(history, normal, vt, st, gamma, limit, dt_s);
        // Work of the tangential force on the slip, taken out of the motion: −F·v_t Δt. The
        // spring's content is counted here too (it comes back as negative work when it
        // unloads), so that kinetic + potential + normal elastic + this sum is conserved.
        let removed = -dot(f, vt) * dt_s;
        let (damping_j, friction_j) = if sliding {
            (0.0, removed)
        } else {
            (removed, 0.0)
        };
        TangentialStep {
            force_n: f,
            damping_j,
            friction_j,
        }
    }
}

/// The tangential spring and dashpot over one step `dt_s` (Eq. 12): the stored displacement ξ
/// turned into the plane normal to `normal` (its length kept) and grown by the tangential slip
/// velocity `vt`; the force −S_t ξ − γ_t v_t (stiffness `st`, damping `gamma_t`) capped at
/// `limit` = μ F_n, the spring then reset to match the capped force. Updates `history`; returns
/// the force on body i and whether the contact slides.
#[inline]
pub(crate) fn spring_step(
    history: &mut TangentialHistory,
    normal: Vec3,
    vt: Vec3,
    st: f64,
    gamma_t: f64,
    limit: f64,
    dt_s: f64,
) -> (Vec3, bool) {
    let old = history.displacement_m;
    let mut xi = sub(old, scale(normal, dot(old, normal)));
    let l2 = dot(xi, xi);
    if l2 > 0.0 {
        xi = scale(xi, (dot(old, old) / l2).sqrt());
    }
    xi = [
        xi[0] + vt[0] * dt_s,
        xi[1] + vt[1] * dt_s,
        xi[2] + vt[2] * dt_s,
    ];
    let mut f = [
        -st * xi[0] - gamma_t * vt[0],
        -st * xi[1] - gamma_t * vt[1],
        -st * xi[2] - gamma_t * vt[2],
    ];
    let f2 = dot(f, f);
    let sliding = f2 > limit * limit;
    if sliding {
        f = scale(f, limit / f2.sqrt());
        // Spring consistent with the capped force: −S_t ξ − γ v_t = F.
        xi = if st > 0.0 {
            [
                -(f[0] + gamma_t * vt[0]) / st,
                -(f[1] + gamma_t * vt[1]) / st,
                -(f[2] + gamma_t * vt[2]) / st,
            ]
        } else {
            [0.0; 3]
        };
    }
    history.displacement_m = xi;
    (f, sliding)
}

/// One step of a tangential contact: its force and energies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialStep {
    /// Tangential force on body i, N.
    pub force_n: Vec3,
    /// Work of the tangential force taken out of the motion in a step while sticking (the
    /// dashpot, and the spring loading or unloading), −F·v_t Δt, J.
    pub damping_j: f64,
    /// The same while sliding (friction), J.
    pub friction_j: f64,
}

/// The rigid-body rule for an impact with friction (Chung & Ooi tests 4–7): the contact slides
/// throughout iff the initial slip speed ≥ μ(1+e)·v_n·m*·(1/m_i + 1/m_j + R_i²/I_i + R_j²/I_j)
/// (a wall: 1/m_j = R_j²/I_j = 0).
pub fn slides_throughout(
    slip_speed: f64,
    normal_speed: f64,
    mu: f64,
    e: f64,
    mass_star: f64,
    compliance_sum: f64,
) -> bool {
    slip_speed >= mu * (1.0 + e) * normal_speed * mass_star * compliance_sum
}
