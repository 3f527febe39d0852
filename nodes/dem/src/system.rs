//! A system of spheres stepped in time: broad phase → contact forces (normal + tangential, with
//! per-contact history) → walls → velocity Verlet. State apart from the stepper: the particles are
//! plain data passed in on every step; the stepper owns only its scratch buffers and the contact
//! histories.
//!
//! Deterministic: pairs come sorted from the broad phase; their forces are computed in parallel
//! (rayon) into one slot per pair and summed in pair order, so the same inputs give bit-identical
//! states for any number of threads.

#![allow(clippy::needless_range_loop)] // structure-of-arrays: one index runs over several arrays

use crate::broad_phase::CellGrid;
use crate::material::{Effective, Material};
use crate::normal::{NormalLaw, Tension};
use crate::tangential::{TangentialHistory, TangentialLaw};

/// A 3-vector.
pub type Vec3 = [f64; 3];

/// The spheres (structure of arrays).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Spheres {
    /// Centres, m.
    pub position_m: Vec<Vec3>,
    /// Velocities, m/s.
    pub velocity_m_s: Vec<Vec3>,
    /// Angular velocities, rad/s.
    pub angular_velocity_rad_s: Vec<Vec3>,
    /// Radii, m.
    pub radius_m: Vec<f64>,
}

impl Spheres {
    /// Adds a sphere at rest.
    pub fn push(&mut self, position_m: Vec3, radius_m: f64) {
        self.position_m.push(position_m);
        self.velocity_m_s.push([0.0; 3]);
        self.angular_velocity_rad_s.push([0.0; 3]);
        self.radius_m.push(radius_m);
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.position_m.len()
    }

    /// True with no spheres.
    pub fn is_empty(&self) -> bool {
        self.position_m.is_empty()
    }
}

/// A rigid plane wall: points with (x − point)·normal ≥ 0 are inside the domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// A point of the plane, m.
    pub point_m: Vec3,
    /// Unit normal pointing into the domain.
    pub normal: Vec3,
}

/// What the spheres are made of and what acts on them.
#[derive(Debug, Clone)]
pub struct SceneSettings {
    /// Sphere material.
    pub material: Material,
    /// Wall material.
    pub wall: Material,
    /// Coefficient of restitution.
    pub restitution: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: Vec3,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Time step, s.
    pub dt_s: f64,
}

/// Energies of the system, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Translational kinetic energy.
    pub kinetic: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Gravitational potential energy (relative to z = 0 for gravity along −z).
    pub potential: f64,
    /// Elastic energy stored in the normal contacts, Σ (8/15) E* √R* δ^(5/2).
    pub elastic: f64,
    /// Largest overlap over radius seen this step.
    pub max_overlap_ratio: f64,
}

impl Energy {
    /// Mechanical total.
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.potential + self.elastic
    }
}

/// The stepper: scratch buffers and contact histories.
pub struct Stepper {
    grid: CellGrid,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    /// Pair contact histories, sorted by pair.
    history: Vec<((u32, u32), TangentialHistory)>,
    next_history: Vec<((u32, u32), TangentialHistory)>,
    /// Wall contact histories, sorted by (sphere, wall).
    wall_history: Vec<((u32, u32), TangentialHistory)>,
    next_wall_history: Vec<((u32, u32), TangentialHistory)>,
    beta: f64,
    pair_results: Vec<Option<PairContact>>,
    /// Energies after the last step.
    pub energy: Energy,
}

/// What one sphere–sphere contact contributes in a step.
#[derive(Debug, Clone, Copy)]
struct PairContact {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    history: TangentialHistory,
    elastic_j: f64,
    overlap_ratio: f64,
}

/// The contact of spheres i and j, if they touch.
#[allow(clippy::too_many_arguments)]
fn pair_contact(
    s: &Spheres,
    mass: &[f64],
    mat: &Material,
    settings: &SceneSettings,
    beta: f64,
    history: &[((u32, u32), TangentialHistory)],
    i: u32,
    j: u32,
) -> Option<PairContact> {
    let (iu, ju) = (i as usize, j as usize);
    let (ri, rj) = (s.radius_m[iu], s.radius_m[ju]);
    let d = sub(s.position_m[ju], s.position_m[iu]);
    let dist = dot(d, d).sqrt();
    let delta = ri + rj - dist;
    if delta <= 0.0 || dist == 0.0 {
        return None;
    }
    let nrm = scale(d, 1.0 / dist); // from i to j
    let eff = Effective::spheres(mat, ri, mass[iu], mat, rj, mass[ju]);
    let law = NormalLaw {
        effective: eff,
        restitution: settings.restitution,
        beta,
        tension: Tension::Clamped,
    };
    // Contact-point velocities: v + ω × (±r n).
    let vi = add(
        s.velocity_m_s[iu],
        cross(s.angular_velocity_rad_s[iu], scale(nrm, ri)),
    );
    let vj = add(
        s.velocity_m_s[ju],
        cross(s.angular_velocity_rad_s[ju], scale(nrm, -rj)),
    );
    let rel = sub(vi, vj);
    let fn_ = law.force(delta, dot(rel, nrm));
    let tlaw = TangentialLaw {
        effective: eff,
        friction: settings.friction,
        beta,
    };
    let mut hist = find(history, (i, j));
    let ft = tlaw.force(&mut hist, nrm, delta, fn_, rel, settings.dt_s);
    // Force on i: −fn n + ft; on j the opposite.
    let force_i = add(scale(nrm, -fn_), ft);
    Some(PairContact {
        force_i,
        torque_i: cross(scale(nrm, ri), ft),
        torque_j: cross(scale(nrm, -rj), scale(ft, -1.0)),
        history: hist,
        elastic_j: 8.0 / 15.0 * eff.young_pa * eff.radius_m.sqrt() * delta.powf(2.5),
        overlap_ratio: delta / ri.min(rj),
    })
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn add_to(a: &mut Vec3, b: Vec3) {
    a[0] += b[0];
    a[1] += b[1];
    a[2] += b[2];
}

fn find(h: &[((u32, u32), TangentialHistory)], key: (u32, u32)) -> TangentialHistory {
    h.binary_search_by(|e| e.0.cmp(&key))
        .map(|i| h[i].1)
        .unwrap_or_default()
}

impl Stepper {
    /// A stepper for `settings` (the clamped normal law's damping is calibrated once here).
    pub fn new(settings: &SceneSettings) -> Stepper {
        let probe = Effective {
            young_pa: 1.0,
            shear_pa: 1.0,
            radius_m: 1.0,
            mass_kg: 1.0,
        };
        let beta = NormalLaw::new(probe, settings.restitution, Tension::Clamped).beta;
        Stepper {
            grid: CellGrid::default(),
            force: Vec::new(),
            torque: Vec::new(),
            history: Vec::new(),
            next_history: Vec::new(),
            wall_history: Vec::new(),
            next_wall_history: Vec::new(),
            beta,
            pair_results: Vec::new(),
            energy: Energy::default(),
        }
    }

    /// Advances `s` by one step.
    pub fn step(&mut self, s: &mut Spheres, settings: &SceneSettings) {
        let dt = settings.dt_s;
        let n = s.len();
        let mat = &settings.material;
        let mass: Vec<f64> = s.radius_m.iter().map(|&r| mat.sphere_mass_kg(r)).collect();
        // Half kick and drift.
        if self.force.len() == n {
            for i in 0..n {
                let inertia = 0.4 * mass[i] * s.radius_m[i].powi(2);
                add_to(
                    &mut s.velocity_m_s[i],
                    scale(self.force[i], 0.5 * dt / mass[i]),
                );
                add_to(
                    &mut s.angular_velocity_rad_s[i],
                    scale(self.torque[i], 0.5 * dt / inertia),
                );
            }
        }
        for i in 0..n {
            let v = s.velocity_m_s[i];
            add_to(&mut s.position_m[i], scale(v, dt));
        }
        // Forces at the new positions, with velocities at the half step.
        self.force.clear();
        self.force.resize(n, [0.0; 3]);
        self.torque.clear();
        self.torque.resize(n, [0.0; 3]);
        let mut energy = Energy::default();
        for i in 0..n {
            add_to(&mut self.force[i], scale(settings.gravity_m_s2, mass[i]));
        }
        self.grid.build(&s.position_m, &s.radius_m, 0.0);
        // Pair forces in parallel, one result per candidate pair, then summed in pair order: the
        // same bits whatever the number of threads.
        use rayon::prelude::*;
        let history = &self.history;
        let beta = self.beta;
        let state = &*s;
        self.pair_results.clear();
        self.grid
            .pairs
            .par_iter()
            .map(|&(i, j)| pair_contact(state, &mass, mat, settings, beta, history, i, j))
            .collect_into_vec(&mut self.pair_results);
        self.next_history.clear();
        for (k, r) in self.pair_results.iter().enumerate() {
            let Some(c) = r else { continue };
            let (i, j) = self.grid.pairs[k];
            let (iu, ju) = (i as usize, j as usize);
            self.next_history.push(((i, j), c.history));
            add_to(&mut self.force[iu], c.force_i);
            add_to(&mut self.force[ju], scale(c.force_i, -1.0));
            add_to(&mut self.torque[iu], c.torque_i);
            add_to(&mut self.torque[ju], c.torque_j);
            energy.elastic += c.elastic_j;
            energy.max_overlap_ratio = energy.max_overlap_ratio.max(c.overlap_ratio);
        }
        std::mem::swap(&mut self.history, &mut self.next_history);
        self.next_wall_history.clear();
        for i in 0..n {
            let r = s.radius_m[i];
            for (w, wall) in settings.walls.iter().enumerate() {
                let height = dot(sub(s.position_m[i], wall.point_m), wall.normal);
                let delta = r - height;
                if delta <= 0.0 {
                    continue;
                }
                let eff = Effective::sphere_wall(mat, r, mass[i], &settings.wall);
                let law = NormalLaw {
                    effective: eff,
                    restitution: settings.restitution,
                    beta: self.beta,
                    tension: Tension::Clamped,
                };
                // Normal from the sphere into the wall: −n.
                let into = scale(wall.normal, -1.0);
                let vc = add(
                    s.velocity_m_s[i],
                    cross(s.angular_velocity_rad_s[i], scale(into, r)),
                );
                let fn_ = law.force(delta, dot(vc, into));
                let tlaw = TangentialLaw {
                    effective: eff,
                    friction: settings.friction,
                    beta: self.beta,
                };
                let key = (i as u32, w as u32);
                let mut hist = find(&self.wall_history, key);
                let ft = tlaw.force(&mut hist, into, delta, fn_, vc, dt);
                self.next_wall_history.push((key, hist));
                add_to(&mut self.force[i], add(scale(wall.normal, fn_), ft));
                add_to(&mut self.torque[i], cross(scale(into, r), ft));
                energy.elastic += 8.0 / 15.0 * eff.young_pa * eff.radius_m.sqrt() * delta.powf(2.5);
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(delta / r);
            }
        }
        std::mem::swap(&mut self.wall_history, &mut self.next_wall_history);
        // Second half kick.
        for i in 0..n {
            let inertia = 0.4 * mass[i] * s.radius_m[i].powi(2);
            add_to(
                &mut s.velocity_m_s[i],
                scale(self.force[i], 0.5 * dt / mass[i]),
            );
            add_to(
                &mut s.angular_velocity_rad_s[i],
                scale(self.torque[i], 0.5 * dt / inertia),
            );
            let v = s.velocity_m_s[i];
            let w = s.angular_velocity_rad_s[i];
            energy.kinetic += 0.5 * mass[i] * dot(v, v);
            energy.rotational += 0.5 * inertia * dot(w, w);
            energy.potential -= mass[i] * dot(settings.gravity_m_s2, s.position_m[i]);
        }
        self.energy = energy;
    }
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
