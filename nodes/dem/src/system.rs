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
use crate::normal::{NormalLaw, Tension, elastic_energy_j};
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

/// A rigid, kinematic triangle mesh (the hull) moving at a prescribed velocity.
#[derive(Debug, Clone)]
pub struct MovingMesh {
    /// Triangles in the world frame, m.
    pub triangles: Vec<[Vec3; 3]>,
    /// Panel of each triangle.
    pub panel_of: Vec<u32>,
    /// Velocity, m/s.
    pub velocity_m_s: Vec3,
    /// Its material.
    pub material: Material,
    /// Panel ids and their (area-weighted) centroids, m, sorted by id.
    pub panels: Vec<(u32, Vec3)>,
}

impl MovingMesh {
    /// A mesh from triangles and their panels, moving at `velocity_m_s`.
    pub fn new(
        triangles: Vec<[Vec3; 3]>,
        panel_of: Vec<u32>,
        velocity_m_s: Vec3,
        material: Material,
    ) -> MovingMesh {
        let mut acc: std::collections::BTreeMap<u32, (f64, Vec3)> = Default::default();
        for (t, &p) in triangles.iter().zip(&panel_of) {
            let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
            let area = 0.5 * dot(n, n).sqrt();
            let c = scale(add(add(t[0], t[1]), t[2]), 1.0 / 3.0);
            let e = acc.entry(p).or_insert((0.0, [0.0; 3]));
            e.0 += area;
            add_to(&mut e.1, scale(c, area));
        }
        let panels = acc
            .into_iter()
            .map(|(id, (a, m))| (id, scale(m, 1.0 / a.max(1e-300))))
            .collect();
        MovingMesh {
            triangles,
            panel_of,
            velocity_m_s,
            material,
            panels,
        }
    }

    fn translate(&mut self, d: Vec3) {
        for t in &mut self.triangles {
            for v in t.iter_mut() {
                add_to(v, d);
            }
        }
        for p in &mut self.panels {
            add_to(&mut p.1, d);
        }
    }
}

/// Ice load on one hull panel during a step: force on the hull and its moment about the panel
/// centroid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PanelLoad {
    /// Panel id.
    pub panel_id: u32,
    /// Number of contacts.
    pub contacts: u32,
    /// Force on the hull, N.
    pub force_n: Vec3,
    /// Moment about the panel centroid, N·m.
    pub moment_nm: Vec3,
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
    mass: Vec<f64>,
    mesh_history: Vec<((u32, u32), TangentialHistory)>,
    next_mesh_history: Vec<((u32, u32), TangentialHistory)>,
    mesh_contacts: Vec<crate::mesh_contact::MeshContact>,
    nearby_triangles: Vec<[Vec3; 3]>,
    nearby_index: Vec<usize>,
    /// Energies after the last step.
    pub energy: Energy,
    /// Loads on the hull panels in the last step (only panels in contact), sorted by panel.
    pub panel_loads: Vec<PanelLoad>,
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
        elastic_j: elastic_energy_j(&eff, delta),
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
            mass: Vec::new(),
            mesh_history: Vec::new(),
            next_mesh_history: Vec::new(),
            mesh_contacts: Vec::new(),
            nearby_triangles: Vec::new(),
            nearby_index: Vec::new(),
            energy: Energy::default(),
            panel_loads: Vec::new(),
        }
    }

    /// Advances `s` by one step.
    pub fn step(&mut self, s: &mut Spheres, settings: &SceneSettings) {
        self.step_with_mesh(s, None, settings);
    }

    /// Advances `s` and the moving `mesh` (the hull) by one step; the loads on the hull's panels
    /// are left in [`Stepper::panel_loads`].
    pub fn step_with_mesh(
        &mut self,
        s: &mut Spheres,
        mut mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
    ) {
        let dt = settings.dt_s;
        let n = s.len();
        let mat = &settings.material;
        let mut mass = std::mem::take(&mut self.mass);
        mass.clear();
        mass.extend(s.radius_m.iter().map(|&r| mat.sphere_mass_kg(r)));
        // Half kick and drift.
        if self.force.len() == n {
            half_kick(s, &self.force, &self.torque, &mass, dt);
        }
        for i in 0..n {
            let v = s.velocity_m_s[i];
            add_to(&mut s.position_m[i], scale(v, dt));
        }
        if let Some(m) = mesh.as_deref_mut() {
            let d = scale(m.velocity_m_s, dt);
            m.translate(d);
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
                let key = (i as u32, w as u32);
                let mut hist = find(&self.wall_history, key);
                let c = self.rigid_contact(
                    s,
                    i,
                    mass[i],
                    &settings.wall,
                    wall.normal,
                    delta,
                    [0.0; 3],
                    &mut hist,
                    settings,
                );
                self.next_wall_history.push((key, hist));
                add_to(&mut self.force[i], c.force_n);
                add_to(&mut self.torque[i], c.torque_nm);
                energy.elastic += c.elastic_j;
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(delta / r);
            }
        }
        std::mem::swap(&mut self.wall_history, &mut self.next_wall_history);
        self.panel_loads.clear();
        self.next_mesh_history.clear();
        if let Some(m) = mesh.as_deref() {
            self.mesh_forces(s, &mass, m, settings, &mut energy);
        }
        std::mem::swap(&mut self.mesh_history, &mut self.next_mesh_history);
        // Second half kick.
        half_kick(s, &self.force, &self.torque, &mass, dt);
        for i in 0..n {
            let inertia = 0.4 * mass[i] * s.radius_m[i].powi(2);
            let v = s.velocity_m_s[i];
            let w = s.angular_velocity_rad_s[i];
            energy.kinetic += 0.5 * mass[i] * dot(v, v);
            energy.rotational += 0.5 * inertia * dot(w, w);
            energy.potential -= mass[i] * dot(settings.gravity_m_s2, s.position_m[i]);
        }
        self.energy = energy;
        self.mass = mass;
    }
}

/// What a contact with a rigid surface does to sphere i in a step.
struct RigidContact {
    force_n: Vec3,
    torque_nm: Vec3,
    elastic_j: f64,
}

impl Stepper {
    /// Contact of sphere `i` with a rigid surface (a wall or the hull) of material `surface`:
    /// `normal` points from the surface to the sphere centre, `delta` is the overlap and
    /// `surface_velocity` the velocity of the surface. Updates the tangential `history`.
    #[allow(clippy::too_many_arguments)]
    fn rigid_contact(
        &self,
        s: &Spheres,
        i: usize,
        mass: f64,
        surface: &Material,
        normal: Vec3,
        delta: f64,
        surface_velocity: Vec3,
        history: &mut TangentialHistory,
        settings: &SceneSettings,
    ) -> RigidContact {
        let r = s.radius_m[i];
        let eff = Effective::sphere_wall(&settings.material, r, mass, surface);
        let law = NormalLaw {
            effective: eff,
            restitution: settings.restitution,
            beta: self.beta,
            tension: Tension::Clamped,
        };
        let into = scale(normal, -1.0); // from the sphere centre towards the surface
        let vc = sub(
            add(
                s.velocity_m_s[i],
                cross(s.angular_velocity_rad_s[i], scale(into, r)),
            ),
            surface_velocity,
        );
        let fn_ = law.force(delta, dot(vc, into));
        let tlaw = TangentialLaw {
            effective: eff,
            friction: settings.friction,
            beta: self.beta,
        };
        let ft = tlaw.force(history, into, delta, fn_, vc, settings.dt_s);
        RigidContact {
            force_n: add(scale(normal, fn_), ft),
            torque_nm: cross(scale(into, r), ft),
            elastic_j: elastic_energy_j(&eff, delta),
        }
    }

    /// Sphere–hull contacts: forces on the spheres, loads on the panels (equal and opposite).
    /// Each sphere is tested against the triangles whose bounding box its own box touches.
    fn mesh_forces(
        &mut self,
        s: &mut Spheres,
        mass: &[f64],
        m: &MovingMesh,
        settings: &SceneSettings,
        energy: &mut Energy,
    ) {
        let mut loads: std::collections::BTreeMap<u32, PanelLoad> = Default::default();
        let mut nearby = std::mem::take(&mut self.nearby_triangles);
        let mut index = std::mem::take(&mut self.nearby_index);
        for i in 0..s.len() {
            let (c, r) = (s.position_m[i], s.radius_m[i]);
            nearby.clear();
            index.clear();
            for (k, t) in m.triangles.iter().enumerate() {
                let outside = (0..3).any(|a| {
                    let lo = t[0][a].min(t[1][a]).min(t[2][a]);
                    let hi = t[0][a].max(t[1][a]).max(t[2][a]);
                    c[a] + r < lo || c[a] - r > hi
                });
                if !outside {
                    nearby.push(*t);
                    index.push(k);
                }
            }
            self.mesh_contacts.clear();
            crate::mesh_contact::sphere_mesh_contacts(c, r, &nearby, &mut self.mesh_contacts);
            for contact in &self.mesh_contacts {
                let tri = index[contact.triangle];
                let key = (i as u32, tri as u32);
                let mut hist = find(&self.mesh_history, key);
                let c = self.rigid_contact(
                    s,
                    i,
                    mass[i],
                    &m.material,
                    contact.normal,
                    contact.overlap_m,
                    m.velocity_m_s,
                    &mut hist,
                    settings,
                );
                self.next_mesh_history.push((key, hist));
                let f_sphere = c.force_n;
                add_to(&mut self.force[i], f_sphere);
                add_to(&mut self.torque[i], c.torque_nm);
                energy.elastic += c.elastic_j;
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(contact.overlap_m / r);
                let panel = m.panel_of[tri];
                let centroid = m
                    .panels
                    .binary_search_by(|p| p.0.cmp(&panel))
                    .map(|k| m.panels[k].1)
                    .unwrap_or(contact.point_m);
                let load = loads.entry(panel).or_insert(PanelLoad {
                    panel_id: panel,
                    ..Default::default()
                });
                let f_hull = scale(f_sphere, -1.0);
                load.contacts += 1;
                add_to(&mut load.force_n, f_hull);
                add_to(
                    &mut load.moment_nm,
                    cross(sub(contact.point_m, centroid), f_hull),
                );
            }
        }
        self.next_mesh_history.sort_by_key(|e| e.0);
        self.nearby_triangles = nearby;
        self.nearby_index = index;
        self.panel_loads.extend(loads.into_values());
    }
}

/// Half a velocity-Verlet kick: v += F/m Δt/2, ω += τ/I Δt/2 (solid spheres, I = 2/5 m r²).
fn half_kick(s: &mut Spheres, force: &[Vec3], torque: &[Vec3], mass: &[f64], dt: f64) {
    for i in 0..s.len() {
        let inertia = 0.4 * mass[i] * s.radius_m[i].powi(2);
        add_to(&mut s.velocity_m_s[i], scale(force[i], 0.5 * dt / mass[i]));
        add_to(
            &mut s.angular_velocity_rad_s[i],
            scale(torque[i], 0.5 * dt / inertia),
        );
    }
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
