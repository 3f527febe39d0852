//! The ice stepped in time: broad phase → contact forces (normal + tangential, with per-contact
//! history) → bonds → walls → hull → reduction onto clumps → velocity Verlet (translation) and a
//! symplectic splitting for the rotation of clumps. State apart from the stepper: the ice is plain
//! data ([`Ice`]) passed in on every step; the stepper owns only its scratch buffers, the contact
//! histories and the energy ledger.
//!
//! Deterministic: pairs come sorted from the broad phase; their forces are computed in parallel
//! (rayon) into one slot per pair and summed in pair order, so the same inputs give bit-identical
//! states for any number of threads.

#![allow(clippy::needless_range_loop)] // structure-of-arrays: one index runs over several arrays

use crate::bond::BondFailure;
use crate::broad_phase::TriangleGrid;
use crate::clump::FreeRotor;
use crate::material::{Effective, Material};
use crate::normal::{NormalLaw, Tension, elastic_energy_j};
use crate::pair_list::PairList;
use crate::particles::{Bond, FREE, Ice};
use crate::tangential::{TangentialHistory, TangentialLaw};
use nalgebra::Vector3;
use rayon::prelude::*;

/// Spheres per parallel work item; partial sums are formed per chunk and added in chunk order,
/// so the totals do not depend on the number of threads.
const CHUNK: usize = 1024;

/// Below this many spheres (or pairs, or bonds) a loop runs on the calling thread: handing
/// small work to the thread pool costs more than it saves. Both paths give the same bits.
const PARALLEL_MIN: usize = 4096;

/// Per-chunk sums of a step.
#[derive(Debug, Clone, Copy, Default)]
struct SphereSums {
    elastic_j: f64,
    damping_j: f64,
    friction_j: f64,
    external_j: f64,
    max_overlap: f64,
    touching: usize,
}

pub use crate::particles::{Spheres, Vec3};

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
    /// How far the mesh has moved since it was built, m.
    pub displacement_m: Vec3,
    /// The triangles binned in the mesh's own frame (the broad phase against the hull).
    grid: TriangleGrid,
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
        let mut mean_edge = 0.0;
        for (t, &p) in triangles.iter().zip(&panel_of) {
            let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
            let area = 0.5 * dot(n, n).sqrt();
            let c = scale(add(add(t[0], t[1]), t[2]), 1.0 / 3.0);
            let e = acc.entry(p).or_insert((0.0, [0.0; 3]));
            e.0 += area;
            add_to(&mut e.1, scale(c, area));
            mean_edge += (2.0 * area).sqrt();
        }
        mean_edge /= triangles.len().max(1) as f64;
        let panels = acc
            .into_iter()
            .map(|(id, (a, m))| (id, scale(m, 1.0 / a.max(1e-300))))
            .collect();
        let grid = TriangleGrid::new(&triangles, mean_edge);
        MovingMesh {
            triangles,
            panel_of,
            velocity_m_s,
            material,
            panels,
            displacement_m: [0.0; 3],
            grid,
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
        add_to(&mut self.displacement_m, d);
    }

    /// Appends to `out` the triangles whose grid cells a sphere at `center` of radius `r` (world
    /// frame) touches, sorted.
    pub fn candidates(&self, center: Vec3, r: f64, out: &mut Vec<u32>) {
        let c = sub(center, self.displacement_m);
        self.grid.query(
            [c[0] - r, c[1] - r, c[2] - r],
            [c[0] + r, c[1] + r, c[2] + r],
            out,
        );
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
    /// Rolling resistance coefficient μ_r (0: none): a torque μ_r R* F_n against the relative
    /// rotation of the contact (constant directional torque, Ai et al. 2011, type A), never
    /// more than stops that rotation within the step.
    pub rolling_friction: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: Vec3,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Time step, s.
    pub dt_s: f64,
}

/// Energies of the system now, J.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Translational kinetic energy.
    pub kinetic: f64,
    /// Rotational kinetic energy.
    pub rotational: f64,
    /// Gravitational potential energy (relative to the plane through the origin normal to g).
    pub potential: f64,
    /// Elastic energy stored in the normal contacts, Σ (8/15) E* √R* δ^(5/2). (What the
    /// tangential springs hold is booked with their work in [`EnergyLedger`].)
    pub elastic: f64,
    /// Elastic energy stored in the bonds, Σ F²/2k over their four springs.
    pub bond: f64,
    /// Largest overlap over radius seen this step.
    pub max_overlap_ratio: f64,
}

impl Energy {
    /// Mechanical total.
    pub fn total(&self) -> f64 {
        self.kinetic + self.rotational + self.potential + self.elastic + self.bond
    }
}

/// Energy that has left or entered the ice since the stepper was made, J (running sums).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyLedger {
    /// Dissipated by the normal dashpots (and the no-tension clamp), plus the work of the
    /// tangential forces on the slip while contacts stick (dashpot and spring content).
    pub damping_j: f64,
    /// Dissipated by sliding friction.
    pub friction_j: f64,
    /// Released by broken bonds.
    pub fracture_j: f64,
    /// Work done on the ice by the moving hull (a source).
    pub hull_work_j: f64,
    /// Work done on the ice by the external loads (hydrodynamics; a source or a sink).
    pub external_work_j: f64,
    /// Work done on the ice by kinematic spheres (prescribed motion; a source or a sink).
    pub kinematic_work_j: f64,
    /// Mechanical energy of particles removed by the moving window.
    pub removed_j: f64,
}

impl EnergyLedger {
    /// Total dissipated.
    pub fn dissipated_j(&self) -> f64 {
        self.damping_j + self.friction_j + self.fracture_j
    }

    /// Total supplied from outside.
    pub fn supplied_j(&self) -> f64 {
        self.hull_work_j + self.external_work_j + self.kinematic_work_j
    }
}

/// The stepper: scratch buffers, contact histories and the energy ledger.
pub struct Stepper {
    pair_list: PairList,
    /// Verlet skin over the largest radius.
    skin_ratio: f64,
    /// Pairs touching in the last step.
    touching: usize,
    force: Vec<Vec3>,
    torque: Vec<Vec3>,
    clump_force: Vec<Vec3>,
    clump_torque: Vec<Vec3>,
    /// Wall contact histories, sphere-major (sphere × walls + wall).
    wall_history: Vec<TangentialHistory>,
    /// Per sphere, bit w set while its history with wall w is in use (so that spheres away
    /// from the walls touch only this byte-sized word, not the histories).
    wall_touching: Vec<u32>,
    beta: f64,
    pair_results: Vec<PairForce>,
    /// Whether each pair slot touched in the last step (its `pair_results` entry is valid).
    pair_touching: Vec<bool>,
    /// Pair-list rebuilds seen (a new one invalidates `pair_touching`).
    seen_rebuilds: u64,
    /// Compute the kinetic and potential energies every this many steps (the ledger's
    /// dissipation and work are summed every step regardless). 1 by default.
    pub energy_interval: u64,
    bond_results: Vec<BondLoad>,
    mass: Vec<f64>,
    mesh_history: Vec<((u32, u32), TangentialHistory)>,
    next_mesh_history: Vec<((u32, u32), TangentialHistory)>,
    mesh_contacts: Vec<crate::mesh_contact::MeshContact>,
    nearby_triangles: Vec<[Vec3; 3]>,
    nearby_index: Vec<u32>,
    /// Energies after the last step.
    pub energy: Energy,
    /// Energy dissipated and supplied so far.
    pub ledger: EnergyLedger,
    /// Loads on the hull panels in the last step (only panels in contact), sorted by panel.
    pub panel_loads: Vec<PanelLoad>,
    /// Bonds that broke in the last step, with how.
    pub broken_bonds: Vec<(Bond, BondFailure)>,
    /// Steps taken.
    pub steps: u64,
}

/// The loads of one pair slot in a step (zero while not touching): all the gather reads.
#[derive(Debug, Clone, Copy, Default)]
struct PairForce {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
}

/// What one sphere–sphere contact contributes in a step.
#[derive(Debug, Clone, Copy)]
struct PairContact {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    elastic_j: f64,
    damping_j: f64,
    friction_j: f64,
    overlap_ratio: f64,
}

/// What one bond contributes in a step.
#[derive(Debug, Clone, Copy, Default)]
struct BondLoad {
    force_i: Vec3,
    torque_i: Vec3,
    torque_j: Vec3,
    elastic_j: f64,
    failure: Option<BondFailure>,
}

/// The contact of spheres i and j, if they touch.
#[allow(clippy::too_many_arguments)]
fn pair_contact(
    s: &Spheres,
    mass: &[f64],
    moduli: &Effective,
    settings: &SceneSettings,
    beta: f64,
    hist: &mut TangentialHistory,
    was_touching: bool,
    i: u32,
    j: u32,
) -> Option<PairContact> {
    // (The pair list never holds two spheres of one clump.)
    let (iu, ju) = (i as usize, j as usize);
    let (ri, rj) = (s.radius_m[iu], s.radius_m[ju]);
    let d = sub(s.position_m[ju], s.position_m[iu]);
    let dist2 = dot(d, d);
    let reach = ri + rj;
    if dist2 >= reach * reach || dist2 == 0.0 || (s.kinematic[iu] && s.kinematic[ju]) {
        if was_touching {
            *hist = TangentialHistory::default();
        }
        return None;
    }
    let dist = dist2.sqrt();
    let delta = reach - dist;
    let nrm = scale(d, 1.0 / dist); // from i to j
    let eff = Effective::spheres_of(moduli, ri, mass[iu], rj, mass[ju]);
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
    let rate = dot(rel, nrm);
    let fn_ = law.force(delta, rate);
    let tlaw = TangentialLaw {
        effective: eff,
        friction: settings.friction,
        beta,
    };
    let t = tlaw.force_with_energy(hist, nrm, delta, fn_, rel, settings.dt_s);
    let ft = t.force_n;
    // Force on i: −fn n + ft; on j the opposite.
    let force_i = add(scale(nrm, -fn_), ft);
    let inertia_i = 0.4 * mass[iu] * ri * ri;
    let (rolling, rolling_j) = rolling_torque(
        settings,
        eff.radius_m,
        fn_,
        sub(s.angular_velocity_rad_s[iu], s.angular_velocity_rad_s[ju]),
        inertia_i,
    );
    Some(PairContact {
        force_i,
        torque_i: add(cross(scale(nrm, ri), ft), rolling),
        torque_j: sub(cross(scale(nrm, -rj), scale(ft, -1.0)), rolling),
        elastic_j: elastic_energy_j(&eff, delta),
        // Normal dashpot (and the clamp): (F − F_elastic)·δ̇ Δt.
        damping_j: (fn_ - law.elastic_force(delta)) * rate * settings.dt_s + t.damping_j,
        friction_j: t.friction_j + rolling_j,
        overlap_ratio: delta / ri.min(rj),
    })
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

/// Rolling resistance on body i of a contact with normal force `fn_` and relative angular
/// velocity `w_rel` (i minus j): the torque and the energy it takes out in the step.
fn rolling_torque(
    settings: &SceneSettings,
    r_star: f64,
    fn_: f64,
    w_rel: Vec3,
    inertia_i: f64,
) -> (Vec3, f64) {
    if settings.rolling_friction <= 0.0 || fn_ <= 0.0 {
        return ([0.0; 3], 0.0);
    }
    let w = dot(w_rel, w_rel).sqrt();
    if w == 0.0 {
        return ([0.0; 3], 0.0);
    }
    let m = (settings.rolling_friction * r_star * fn_).min(inertia_i * w / settings.dt_s);
    (scale(w_rel, -m / w), m * w * settings.dt_s)
}

/// `v` turned into the plane normal to `n`, its length kept.
fn in_plane(v: Vec3, n: Vec3) -> Vec3 {
    let len = dot(v, v).sqrt();
    let w = sub(v, scale(n, dot(v, n)));
    let l = dot(w, w).sqrt();
    if l > 0.0 { scale(w, len / l) } else { w }
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
use crate::particles::{add, cross};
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
            pair_list: PairList::default(),
            skin_ratio: 0.2,
            touching: 0,
            force: Vec::new(),
            torque: Vec::new(),
            clump_force: Vec::new(),
            clump_torque: Vec::new(),
            wall_history: Vec::new(),
            wall_touching: Vec::new(),
            beta,
            pair_results: Vec::new(),
            pair_touching: Vec::new(),
            seen_rebuilds: u64::MAX,
            energy_interval: 1,
            bond_results: Vec::new(),
            mass: Vec::new(),
            mesh_history: Vec::new(),
            next_mesh_history: Vec::new(),
            mesh_contacts: Vec::new(),
            nearby_triangles: Vec::new(),
            nearby_index: Vec::new(),
            energy: Energy::default(),
            ledger: EnergyLedger::default(),
            panel_loads: Vec::new(),
            broken_bonds: Vec::new(),
            steps: 0,
        }
    }

    /// Rebuilds of the pair list so far.
    pub fn pair_list_rebuilds(&self) -> u64 {
        self.pair_list.rebuilds
    }

    /// Contacts in the last step: sphere pairs, sphere–wall and sphere–hull.
    pub fn contact_count(&self) -> usize {
        self.touching
            + self
                .wall_touching
                .iter()
                .map(|b| b.count_ones() as usize)
                .sum::<usize>()
            + self.mesh_history.len()
    }

    /// Advances free spheres `s` by one step.
    pub fn step(&mut self, s: &mut Spheres, settings: &SceneSettings) {
        self.step_with_mesh(s, None, settings);
    }

    /// Advances free spheres `s` and the moving `mesh` (the hull) by one step.
    pub fn step_with_mesh(
        &mut self,
        s: &mut Spheres,
        mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
    ) {
        let mut ice = Ice::from_spheres(std::mem::take(s));
        self.advance(&mut ice, mesh, settings);
        *s = ice.spheres;
    }

    /// Advances the ice and the moving `mesh` (the hull) by one step; the loads on the hull's
    /// panels are left in [`Stepper::panel_loads`], bonds that broke in
    /// [`Stepper::broken_bonds`] (and removed from the ice).
    pub fn advance(
        &mut self,
        ice: &mut Ice,
        mut mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
    ) {
        let dt = settings.dt_s;
        let n = ice.spheres.len();
        let mat = &settings.material;
        // Contact mass of each sphere: its own, or its clump's.
        let mut mass = std::mem::take(&mut self.mass);
        mass.clear();
        let mass_of = |(&r, &c): (&f64, &u32)| {
            if c == FREE {
                mat.sphere_mass_kg(r)
            } else {
                ice.clumps[c as usize].mass_kg
            }
        };
        if n >= PARALLEL_MIN {
            ice.spheres
                .radius_m
                .par_iter()
                .zip(&ice.spheres.clump_of)
                .map(mass_of)
                .collect_into_vec(&mut mass);
        } else {
            mass.extend(
                ice.spheres
                    .radius_m
                    .iter()
                    .zip(&ice.spheres.clump_of)
                    .map(mass_of),
            );
        }
        // Particles added since the last step start without a force.
        self.force.resize(n, [0.0; 3]);
        self.torque.resize(n, [0.0; 3]);
        self.clump_force.resize(ice.clumps.len(), [0.0; 3]);
        self.clump_torque.resize(ice.clumps.len(), [0.0; 3]);
        // Half kick with the last forces and drift, in one pass.
        self.half_kick(ice, &mass, dt, true);
        for c in &mut ice.clumps {
            add_to(&mut c.position_m, scale(c.velocity_m_s, dt));
            let mut rotor = FreeRotor {
                orientation: c.orientation,
                body_momentum: c.orientation.inverse() * Vector3::from(c.angular_momentum),
                inertia: Vector3::from(c.inertia_kg_m2),
            };
            rotor.step(dt);
            c.orientation = rotor.orientation;
            c.angular_momentum = rotor.world_momentum().into();
        }
        ice.place_members(true);
        if let Some(m) = mesh.as_deref_mut() {
            let d = scale(m.velocity_m_s, dt);
            m.translate(d);
        }
        // Pair candidates: the Verlet list, rebuilt when a sphere moved half its skin.
        let rmax = ice.spheres.radius_m.iter().cloned().fold(0.0, f64::max);
        self.pair_list.update(
            &ice.spheres.position_m,
            &ice.spheres.radius_m,
            &ice.spheres.clump_of,
            self.skin_ratio * rmax,
        );
        // Pair forces in parallel, one result per pair slot (the slot keeps its history). The
        // effective moduli of two ice spheres are the same for every pair.
        let moduli = Effective::spheres(mat, 1.0, 1.0, mat, 1.0, 1.0);
        let beta = self.beta;
        let state = &ice.spheres;
        // One pass over the pair slots: each slot's loads, its history updated in place, and
        // the energies summed per fixed chunk of pairs.
        let pair_sums: Vec<SphereSums> = {
            let rebuilds = self.pair_list.rebuilds;
            let (pairs, history) = self.pair_list.pairs_and_history_mut();
            // (Slots keep stale values where they do not touch; the touch flags say which are
            // valid, so nothing is cleared.)
            self.pair_results.resize(pairs.len(), PairForce::default());
            self.pair_touching.resize(pairs.len(), false);
            // After a rebuild the slots hold other pairs: treat every history as possibly in
            // use (a carried history of a pair that no longer touches is then cleared).
            let fresh = rebuilds != self.seen_rebuilds;
            self.seen_rebuilds = rebuilds;
            type PairChunk<'a> = (
                (&'a [(u32, u32)], &'a mut [TangentialHistory]),
                (&'a mut [PairForce], &'a mut [bool]),
            );
            let contact = |((pairs, history), (out, touching)): PairChunk| {
                let mut sums = SphereSums::default();
                for k in 0..pairs.len() {
                    let (i, j) = pairs[k];
                    let was = touching[k] || fresh;
                    let c = pair_contact(
                        state,
                        &mass,
                        &moduli,
                        settings,
                        beta,
                        &mut history[k],
                        was,
                        i,
                        j,
                    );
                    touching[k] = c.is_some();
                    if let Some(c) = c {
                        out[k] = PairForce {
                            force_i: c.force_i,
                            torque_i: c.torque_i,
                            torque_j: c.torque_j,
                        };
                        sums.elastic_j += c.elastic_j;
                        sums.damping_j += c.damping_j;
                        sums.friction_j += c.friction_j;
                        sums.max_overlap = sums.max_overlap.max(c.overlap_ratio);
                        sums.touching += 1;
                    }
                }
                sums
            };
            if pairs.len() >= PARALLEL_MIN {
                pairs
                    .par_chunks(CHUNK)
                    .zip(history.par_chunks_mut(CHUNK))
                    .zip(
                        self.pair_results
                            .par_chunks_mut(CHUNK)
                            .zip(self.pair_touching.par_chunks_mut(CHUNK)),
                    )
                    .map(contact)
                    .collect()
            } else {
                pairs
                    .chunks(CHUNK)
                    .zip(history.chunks_mut(CHUNK))
                    .zip(
                        self.pair_results
                            .chunks_mut(CHUNK)
                            .zip(self.pair_touching.chunks_mut(CHUNK)),
                    )
                    .map(contact)
                    .collect()
            }
        };
        // Forces on each sphere: gravity, external loads, then its pairs in pair order — the
        // same bits whatever the number of threads.
        let mut energy = Energy::default();
        let ext = &ice.external;
        let gravity = settings.gravity_m_s2;
        let (results, touching, list) = (&self.pair_results, &self.pair_touching, &self.pair_list);
        let walls = &settings.walls;
        let nw = walls.len();
        // (One slot per sphere even without walls, so that the chunks below line up.)
        let stride = nw.max(1);
        assert!(nw <= 32, "at most 32 walls (got {nw})");
        self.wall_history
            .resize(n * stride, TangentialHistory::default());
        self.wall_touching.resize(n, 0);
        // (Every entry is overwritten below, in parallel.)
        self.force.resize(n, [0.0; 3]);
        self.torque.resize(n, [0.0; 3]);
        let beta = self.beta;
        type Chunk<'a> = (
            usize,
            (
                (&'a mut [Vec3], &'a mut [Vec3]),
                (&'a mut [TangentialHistory], &'a mut [u32]),
            ),
        );
        let sphere_work = |(c, ((force, torque), (wall_hist, wall_bits))): Chunk| {
            let mut sums = SphereSums::default();
            for k in 0..force.len() {
                let i = c * CHUNK + k;
                let (f, t) = (&mut force[k], &mut torque[k]);
                *f = [0.0; 3];
                *t = [0.0; 3];
                let free = state.clump_of[i] == FREE && !state.kinematic[i];
                if free {
                    add_to(f, scale(gravity, mass[i]));
                    if let Some(&e) = ext.sphere_force_n.get(i) {
                        add_to(f, e);
                        sums.external_j += dot(e, state.velocity_m_s[i]) * dt;
                    }
                    if let Some(&e) = ext.sphere_torque_nm.get(i) {
                        add_to(t, e);
                        sums.external_j += dot(e, state.angular_velocity_rad_s[i]) * dt;
                    }
                }
                for &e in list.of_sphere(i) {
                    let k = (e >> 1) as usize;
                    if !touching[k] {
                        continue;
                    }
                    let p = &results[k];
                    if e & 1 == 0 {
                        add_to(f, p.force_i);
                        add_to(t, p.torque_i);
                    } else {
                        add_to(f, scale(p.force_i, -1.0));
                        add_to(t, p.torque_j);
                    }
                }
                if nw > 0 && !state.kinematic[i] {
                    let r = state.radius_m[i];
                    for (w, wall) in walls.iter().enumerate() {
                        let height = dot(sub(state.position_m[i], wall.point_m), wall.normal);
                        let delta = r - height;
                        let bit = 1u32 << w;
                        let hist = &mut wall_hist[k * stride + w];
                        if delta <= 0.0 {
                            if wall_bits[k] & bit != 0 {
                                *hist = TangentialHistory::default();
                                wall_bits[k] &= !bit;
                            }
                            continue;
                        }
                        wall_bits[k] |= bit;
                        let c = rigid_contact(
                            state,
                            i,
                            mass[i],
                            &settings.wall,
                            wall.normal,
                            delta,
                            [0.0; 3],
                            hist,
                            settings,
                            beta,
                        );
                        add_to(f, c.force_n);
                        add_to(t, c.torque_nm);
                        sums.elastic_j += c.elastic_j;
                        sums.damping_j += c.damping_j;
                        sums.friction_j += c.friction_j;
                        sums.max_overlap = sums.max_overlap.max(delta / r);
                    }
                }
            }
            sums
        };
        let per_sphere: Vec<SphereSums> = if n >= PARALLEL_MIN {
            self.force
                .par_chunks_mut(CHUNK)
                .zip(self.torque.par_chunks_mut(CHUNK))
                .zip(
                    self.wall_history
                        .par_chunks_mut(CHUNK * stride)
                        .zip(self.wall_touching.par_chunks_mut(CHUNK)),
                )
                .enumerate()
                .map(sphere_work)
                .collect()
        } else {
            self.force
                .chunks_mut(CHUNK)
                .zip(self.torque.chunks_mut(CHUNK))
                .zip(
                    self.wall_history
                        .chunks_mut(CHUNK * stride)
                        .zip(self.wall_touching.chunks_mut(CHUNK)),
                )
                .enumerate()
                .map(sphere_work)
                .collect()
        };
        let mut damping_j = 0.0;
        let mut friction_j = 0.0;
        let mut external_j = 0.0;
        self.touching = 0;
        for sums in per_sphere.iter().chain(&pair_sums) {
            energy.elastic += sums.elastic_j;
            damping_j += sums.damping_j;
            friction_j += sums.friction_j;
            external_j += sums.external_j;
            energy.max_overlap_ratio = energy.max_overlap_ratio.max(sums.max_overlap);
            self.touching += sums.touching;
        }
        self.bond_forces(ice, &mut energy, dt);
        self.panel_loads.clear();
        self.next_mesh_history.clear();
        if let Some(m) = mesh.as_deref() {
            let (d, f) = self.mesh_forces(&ice.spheres, &mass, m, settings, &mut energy);
            damping_j += d;
            friction_j += f;
        }
        std::mem::swap(&mut self.mesh_history, &mut self.next_mesh_history);
        // Work of the prescribed motion of kinematic spheres: their contact forces at their
        // velocities (taken with the sign of the work done *on* the other particles).
        let mut kinematic_j = 0.0;
        for i in 0..n {
            if ice.spheres.kinematic[i] {
                kinematic_j -= dot(self.force[i], ice.spheres.velocity_m_s[i]) * dt;
            }
        }
        // Added mass of free spheres: their translation integrated with m + m_a (Eq. 16,
        // implicit), once every force on them — pairs, walls, bonds, hull — is summed.
        for (i, &added) in ice.external.sphere_added_mass_kg.iter().enumerate().take(n) {
            let s = &ice.spheres;
            if added > 0.0 && s.clump_of[i] == FREE && !s.kinematic[i] {
                external_j +=
                    with_added_mass(&mut self.force[i], mass[i], added, s.velocity_m_s[i], dt);
            }
        }
        // Member forces onto their clumps: F = Σ F_i + M g, τ = Σ (x_i − x) × F_i + τ_i.
        for (k, c) in ice.clumps.iter().enumerate() {
            let mut f = scale(settings.gravity_m_s2, c.mass_kg);
            let mut t = [0.0; 3];
            for i in c.first as usize..(c.first + c.count) as usize {
                add_to(&mut f, self.force[i]);
                add_to(
                    &mut t,
                    cross(sub(ice.spheres.position_m[i], c.position_m), self.force[i]),
                );
                add_to(&mut t, self.torque[i]);
            }
            if let Some(&e) = ice.external.clump_force_n.get(k) {
                add_to(&mut f, e);
                external_j += dot(e, c.velocity_m_s) * dt;
            }
            if let Some(&e) = ice.external.clump_torque_nm.get(k) {
                add_to(&mut t, e);
                external_j += dot(e, c.angular_velocity_rad_s()) * dt;
            }
            if let Some(&added) = ice.external.clump_added_mass_kg.get(k) {
                external_j += with_added_mass(&mut f, c.mass_kg, added, c.velocity_m_s, dt);
            }
            self.clump_force[k] = f;
            self.clump_torque[k] = t;
        }
        // Second half kick.
        self.half_kick(ice, &mass, dt, false);
        ice.place_members(false);
        let s = &ice.spheres;
        let due = (self.steps + 1).is_multiple_of(self.energy_interval.max(1));
        let energy_of = |c: usize| {
            let mut e = [0.0; 3];
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                if s.clump_of[i] != FREE || s.kinematic[i] {
                    continue;
                }
                let inertia = 0.4 * mass[i] * s.radius_m[i].powi(2);
                let v = s.velocity_m_s[i];
                let w = s.angular_velocity_rad_s[i];
                e[0] += 0.5 * mass[i] * dot(v, v);
                e[1] += 0.5 * inertia * dot(w, w);
                e[2] -= mass[i] * dot(settings.gravity_m_s2, s.position_m[i]);
            }
            e
        };
        let chunks = if due { n.div_ceil(CHUNK) } else { 0 };
        let partial: Vec<[f64; 3]> = if n >= PARALLEL_MIN {
            (0..chunks).into_par_iter().map(energy_of).collect()
        } else {
            (0..chunks).map(energy_of).collect()
        };
        for e in partial {
            energy.kinetic += e[0];
            energy.rotational += e[1];
            energy.potential += e[2];
        }
        if due {
            for c in &ice.clumps {
                energy.kinetic += 0.5 * c.mass_kg * dot(c.velocity_m_s, c.velocity_m_s);
                energy.rotational += c.rotational_energy_j();
                energy.potential -= c.mass_kg * dot(settings.gravity_m_s2, c.position_m);
            }
        } else {
            // Not due: keep the last computed kinetic and potential energies.
            energy.kinetic = self.energy.kinetic;
            energy.rotational = self.energy.rotational;
            energy.potential = self.energy.potential;
        }
        self.ledger.damping_j += damping_j;
        self.ledger.friction_j += friction_j;
        self.ledger.external_work_j += external_j;
        self.ledger.kinematic_work_j += kinematic_j;
        self.energy = energy;
        self.mass = mass;
        self.steps += 1;
    }

    /// Half a velocity-Verlet kick with the current forces: free spheres v += F Δt/2m,
    /// ω += τ Δt/2I (solid spheres, I = 2/5 m r², the factors computed in the pass: reading
    /// them from a table costs more than the two divisions); clumps v += F/M Δt/2, L += τ Δt/2.
    /// Kinematic spheres keep their velocities. With `drift` the free spheres then move by v Δt
    /// in the same pass.
    fn half_kick(&self, ice: &mut Ice, mass: &[f64], dt: f64, drift: bool) {
        let s = &mut ice.spheres;
        let (clump_of, kinematic, radius) = (&s.clump_of, &s.kinematic, &s.radius_m);
        let (force, torque) = (&self.force, &self.torque);
        let step = |(i, ((v, w), x)): (usize, ((&mut Vec3, &mut Vec3), &mut Vec3))| {
            if clump_of[i] != FREE {
                return;
            }
            if !kinematic[i] {
                let inertia = 0.4 * mass[i] * radius[i].powi(2);
                add_to(v, scale(force[i], 0.5 * dt / mass[i]));
                add_to(w, scale(torque[i], 0.5 * dt / inertia));
            }
            if drift {
                add_to(x, scale(*v, dt));
            }
        };
        if s.len() >= PARALLEL_MIN {
            s.velocity_m_s
                .par_iter_mut()
                .zip(s.angular_velocity_rad_s.par_iter_mut())
                .zip(s.position_m.par_iter_mut())
                .enumerate()
                .for_each(step);
        } else {
            s.velocity_m_s
                .iter_mut()
                .zip(s.angular_velocity_rad_s.iter_mut())
                .zip(s.position_m.iter_mut())
                .enumerate()
                .for_each(step);
        }
        for (k, c) in ice.clumps.iter_mut().enumerate() {
            add_to(
                &mut c.velocity_m_s,
                scale(self.clump_force[k], 0.5 * dt / c.mass_kg),
            );
            add_to(
                &mut c.angular_momentum,
                scale(self.clump_torque[k], 0.5 * dt),
            );
        }
    }

    /// Bond loads (in parallel, summed in bond order); broken bonds are removed and reported.
    fn bond_forces(&mut self, ice: &mut Ice, energy: &mut Energy, dt: f64) {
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
            let (iu, ju) = (b.i as usize, b.j as usize);
            if let Some(f) = r.failure {
                // A broken bond carries nothing from this step on; its stored energy is released.
                self.broken_bonds.push((*b, f));
                self.ledger.fracture_j += r.elastic_j;
                continue;
            }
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

    /// Removes particles from the ice (the moving window's far end) for which `remove` is true
    /// given the particle's centre, keeping the contact histories of the rest; their mechanical
    /// energy is booked in [`EnergyLedger::removed_j`]. Returns how many spheres were removed.
    pub fn remove_particles(
        &mut self,
        ice: &mut Ice,
        settings: &SceneSettings,
        mut remove: impl FnMut(Vec3) -> bool,
    ) -> usize {
        let before = ice.spheres.len();
        // Book the energy of what leaves.
        let mat = &settings.material;
        for i in 0..before {
            let s = &ice.spheres;
            if s.clump_of[i] == FREE && !s.kinematic[i] && remove(s.position_m[i]) {
                let m = mat.sphere_mass_kg(s.radius_m[i]);
                let (v, w) = (s.velocity_m_s[i], s.angular_velocity_rad_s[i]);
                self.ledger.removed_j += 0.5 * m * dot(v, v)
                    + 0.2 * m * s.radius_m[i].powi(2) * dot(w, w)
                    - m * dot(settings.gravity_m_s2, s.position_m[i]);
            }
        }
        for c in &ice.clumps {
            if remove(c.position_m) {
                self.ledger.removed_j += 0.5 * c.mass_kg * dot(c.velocity_m_s, c.velocity_m_s)
                    + c.rotational_energy_j()
                    - c.mass_kg * dot(settings.gravity_m_s2, c.position_m);
            }
        }
        let kept_clumps: Vec<bool> = ice.clumps.iter().map(|c| !remove(c.position_m)).collect();
        let map = ice.remove_particles(&mut remove);
        // Pair histories by pair, re-indexed; the pair list is rebuilt at the next step.
        let mut carried = self.pair_list.touching();
        carried.retain_mut(|((a, b), _)| {
            let (na, nb) = (map[*a as usize], map[*b as usize]);
            *a = na;
            *b = nb;
            na != u32::MAX && nb != u32::MAX
        });
        carried.sort_by_key(|e| e.0);
        self.pair_list.invalidate(carried);
        let nw = settings.walls.len().max(1);
        if self.wall_history.len() == map.len() * nw {
            let mut k = 0;
            self.wall_history.retain(|_| {
                k += 1;
                map[(k - 1) / nw] != u32::MAX
            });
            let mut k = 0;
            self.wall_touching.retain(|_| {
                k += 1;
                map[k - 1] != u32::MAX
            });
        } else {
            self.wall_history.clear();
            self.wall_touching.clear();
        }
        self.mesh_history.retain_mut(|((a, _), _)| {
            *a = map[*a as usize];
            *a != u32::MAX
        });
        self.mesh_history.sort_by_key(|e| e.0);
        let mut keep_force = map.iter().map(|&m| m != u32::MAX);
        self.force
            .retain(|_| keep_force.next().expect("one per sphere"));
        let mut keep_torque = map.iter().map(|&m| m != u32::MAX);
        self.torque
            .retain(|_| keep_torque.next().expect("one per sphere"));
        let mut kc = kept_clumps.iter();
        self.clump_force
            .retain(|_| *kc.next().expect("one per clump"));
        let mut kc = kept_clumps.iter();
        self.clump_torque
            .retain(|_| *kc.next().expect("one per clump"));
        before - ice.spheres.len()
    }
}

/// What a contact with a rigid surface does to sphere i in a step.
struct RigidContact {
    force_n: Vec3,
    torque_nm: Vec3,
    elastic_j: f64,
    damping_j: f64,
    friction_j: f64,
}

/// Contact of sphere `i` with a rigid surface (a wall or the hull) of material `surface`:
/// `normal` points from the surface to the sphere centre, `delta` is the overlap and
/// `surface_velocity` the velocity of the surface. Updates the tangential `history`.
#[allow(clippy::too_many_arguments)]
fn rigid_contact(
    s: &Spheres,
    i: usize,
    mass: f64,
    surface: &Material,
    normal: Vec3,
    delta: f64,
    surface_velocity: Vec3,
    history: &mut TangentialHistory,
    settings: &SceneSettings,
    beta: f64,
) -> RigidContact {
    let r = s.radius_m[i];
    let eff = Effective::sphere_wall(&settings.material, r, mass, surface);
    let law = NormalLaw {
        effective: eff,
        restitution: settings.restitution,
        beta,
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
    let rate = dot(vc, into);
    let fn_ = law.force(delta, rate);
    let tlaw = TangentialLaw {
        effective: eff,
        friction: settings.friction,
        beta,
    };
    let t = tlaw.force_with_energy(history, into, delta, fn_, vc, settings.dt_s);
    let inertia = 0.4 * mass * r * r;
    let (rolling, rolling_j) = rolling_torque(
        settings,
        eff.radius_m,
        fn_,
        s.angular_velocity_rad_s[i],
        inertia,
    );
    RigidContact {
        force_n: add(scale(normal, fn_), t.force_n),
        torque_nm: add(cross(scale(into, r), t.force_n), rolling),
        elastic_j: elastic_energy_j(&eff, delta),
        damping_j: (fn_ - law.elastic_force(delta)) * rate * settings.dt_s + t.damping_j,
        friction_j: t.friction_j + rolling_j,
    }
}

impl Stepper {
    /// Sphere–hull contacts: forces on the spheres, loads on the panels (equal and opposite),
    /// the hull's work booked. Each sphere is tested against the triangles in the hull grid
    /// cells its box touches. Returns the energy dissipated by (damping, friction).
    fn mesh_forces(
        &mut self,
        s: &Spheres,
        mass: &[f64],
        m: &MovingMesh,
        settings: &SceneSettings,
        energy: &mut Energy,
    ) -> (f64, f64) {
        let mut loads: std::collections::BTreeMap<u32, PanelLoad> = Default::default();
        let mut nearby = std::mem::take(&mut self.nearby_triangles);
        let mut index = std::mem::take(&mut self.nearby_index);
        let (mut damping_j, mut friction_j, mut work_j) = (0.0, 0.0, 0.0);
        for i in 0..s.len() {
            if s.kinematic[i] {
                continue;
            }
            let (c, r) = (s.position_m[i], s.radius_m[i]);
            index.clear();
            m.candidates(c, r, &mut index);
            if index.is_empty() {
                continue;
            }
            nearby.clear();
            nearby.extend(index.iter().map(|&k| m.triangles[k as usize]));
            self.mesh_contacts.clear();
            crate::mesh_contact::sphere_mesh_contacts(c, r, &nearby, &mut self.mesh_contacts);
            for contact in &self.mesh_contacts {
                let tri = index[contact.triangle];
                let key = (i as u32, tri);
                let mut hist = find(&self.mesh_history, key);
                let c = rigid_contact(
                    s,
                    i,
                    mass[i],
                    &m.material,
                    contact.normal,
                    contact.overlap_m,
                    m.velocity_m_s,
                    &mut hist,
                    settings,
                    self.beta,
                );
                self.next_mesh_history.push((key, hist));
                let f_sphere = c.force_n;
                add_to(&mut self.force[i], f_sphere);
                add_to(&mut self.torque[i], c.torque_nm);
                energy.elastic += c.elastic_j;
                damping_j += c.damping_j;
                friction_j += c.friction_j;
                work_j += dot(f_sphere, m.velocity_m_s) * settings.dt_s;
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(contact.overlap_m / r);
                let panel = m.panel_of[tri as usize];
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
        self.ledger.hull_work_j += work_j;
        (damping_j, friction_j)
    }
}

/// Scales the total force `f` on a body of mass `mass_kg` carrying `added_kg` of entrained
/// water to the force that gives the body the acceleration f/(m + m_a) (Eq. 16 integrated
/// implicitly: stable for any m_a/m). Returns the work of the difference — the reaction
/// −m_a a of the entrained water — over the step, J (external work: it goes into the water's
/// kinetic energy).
fn with_added_mass(f: &mut Vec3, mass_kg: f64, added_kg: f64, velocity: Vec3, dt: f64) -> f64 {
    if added_kg <= 0.0 {
        return 0.0;
    }
    let scaled = scale(*f, mass_kg / (mass_kg + added_kg));
    let work = dot(sub(scaled, *f), velocity) * dt;
    *f = scaled;
    work
}
