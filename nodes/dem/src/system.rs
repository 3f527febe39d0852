//! The ice stepped in time (velocity Verlet for translation, a symplectic splitting for the
//! rotation of clumps), in passes over plain data:
//!
//! 1. clumps: half kick, drift, turn; their member spheres placed;
//! 2. own loads ([`crate::first_half`]): the free spheres' half kick and drift (unless the last
//!    step's force pass did them), and those spheres' and every clump member's own loads —
//!    gravity, external loads, walls — at the new place, in one pass that also measures how far
//!    the spheres moved;
//! 3. the pair list ([`crate::pair_list`]) rebuilt if a sphere moved half its skin (the force
//!    pass bounds the displacements — the bound so far plus each drift — and the pair list
//!    measures them only when the bound passes half the skin), on the stepper's threads;
//! 4. bonds and hull contacts, as loads on their spheres;
//! 5. the force pass ([`crate::force_pass`]): sphere–sphere contacts onto both spheres, each
//!    free sphere's second half kick as soon as its loads are complete, its energies when due,
//!    and — when another step of the same call follows ([`Stepper::advance_steps`]) — that
//!    step's pass 2 for it right there (the spheres cut into blocks per thread anew each step,
//!    a thread done with its block computing contacts for another);
//! 6. member loads onto their clumps, the clumps' second half kick; their energies when due.
//!
//! State apart from the stepper: the ice is plain data ([`Ice`]) passed in on every step; the
//! stepper owns only its scratch buffers, the contact histories, the energy ledger and its
//! threads ([`crate::team::Team`], as many as the current rayon pool).
//!
//! Deterministic for a given thread count: pairs come sorted from the broad phase, every sphere
//! sums its loads in one fixed order, and the work is cut into pieces fixed by the data and the
//! thread count, never by scheduling. (Pass 2's sums are per fixed chunk of spheres and the same
//! for any thread count; the force pass sums the spheres at its block boundaries in an order
//! that depends on the thread count.)

#![allow(clippy::needless_range_loop)] // structure-of-arrays: one index runs over several arrays

use crate::bond::BondFailure;
use crate::broad_phase::TriangleGrid;
use crate::clump::FreeRotor;
use crate::first_half::{Displacement, FirstHalf};
use crate::force_pass::{ForceInputs, ForcePass, ForceState, ForceSums};
use crate::hertz_mindlin::ContactLaw;
use crate::material::{Effective, Material};
use crate::normal::{NormalLaw, Tension};
use crate::pair_list::PairList;
use crate::particles::{Bond, FREE, Ice};
use crate::tangential::TangentialHistory;
use crate::team::Team;
use crate::vec3::{add, add_to, cross, dot, scale, sub};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::sync::Arc;

/// Spheres per parallel work item; partial sums are formed per chunk and added in chunk order,
/// so the totals do not depend on the number of threads.
const CHUNK: usize = 1024;

/// Below this many spheres (or pairs, or bonds) a loop runs on the calling thread: handing
/// small work to other threads costs more than it saves. (The chunked per-sphere loops give the
/// same bits either way; the force pass cuts its blocks by thread count.)
const PARALLEL_MIN: usize = 4096;

pub use crate::particles::{Spheres, Vec3};
pub use crate::step_common::{SceneSettings, SphereMotion, Wall};
use crate::step_common::{rigid_contact, surface_law, with_added_mass};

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
    /// Verlet skin over the largest radius (0.2 by default). It sets only the speed: the pair
    /// list is rebuilt before any pair can have come into contact unseen, whatever the skin.
    pub skin_ratio: f64,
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
    /// The force pass (its blocks and spill buffers).
    force_pass: ForcePass,
    /// The threads of the per-step passes.
    team: Option<Arc<Team>>,
    /// Whether each pair slot touched in the last step (its history is in use).
    pair_touching: Vec<bool>,
    /// Per sphere, bit w set when wall w was within the skin at the last pair-list rebuild
    /// (no other wall can be touched before the next one).
    wall_near: Vec<u32>,
    /// The walls and pair-list rebuild `wall_near` was made for.
    wall_near_for: WallNearFor,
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

/// What one bond contributes in a step.
#[derive(Debug, Clone, Copy, Default)]
struct BondLoad {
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
            force_pass: ForcePass::default(),
            team: None,
            pair_touching: Vec::new(),
            wall_near: Vec::new(),
            wall_near_for: None,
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

    /// The team for the per-step passes of `n` spheres: as large as the current rayon pool
    /// from [`PARALLEL_MIN`] spheres on, the calling thread alone below (made again when that
    /// changes).
    fn team(&mut self, n: usize) -> Arc<Team> {
        let threads = if n >= PARALLEL_MIN {
            rayon::current_num_threads().max(1)
        } else {
            1
        };
        match &self.team {
            Some(t) if t.size() == threads => Arc::clone(t),
            _ => {
                let t = Arc::new(Team::new(threads));
                self.team = Some(Arc::clone(&t));
                t
            }
        }
    }

    /// Rebuilds of the pair list so far.
    pub fn pair_list_rebuilds(&self) -> u64 {
        self.pair_list.rebuilds
    }

    /// Chunks of the force pass whose contacts a thread done with its own block computed for
    /// another, so far ([`crate::force_pass`]).
    pub fn stolen_chunks(&self) -> u64 {
        self.force_pass.stolen_chunks
    }

    /// Stolen chunks of the force pass whose spheres a thread other than their block's owner
    /// finished, so far ([`crate::force_pass`]).
    pub fn handed_chunks(&self) -> u64 {
        self.force_pass.handed_chunks
    }

    /// Makes every thread of the force pass first steal chunks from another block, then walk
    /// its own, and leave the finishing of the chunks stolen from it to the others (for the
    /// tests: which thread computes a contact or finishes a sphere must not change a bit).
    #[doc(hidden)]
    pub fn steal_first_for_tests(&mut self, on: bool) {
        self.force_pass.steal_first = on;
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
        mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
    ) {
        self.advance_steps(ice, mesh, settings, 1, |_| {});
    }

    /// Advances the ice and the moving `mesh` (the hull) by `steps` steps, calling
    /// `after_step` after each with the stepper (that step's [`Stepper::panel_loads`],
    /// [`Stepper::broken_bonds`], [`Stepper::energy`]). The ice ends in the same state, bit for
    /// bit, as after `steps` calls of [`Stepper::advance`] (the ledger's sums may differ in
    /// rounding), and faster: inside a call the force pass gives every free sphere the next
    /// step's first half as soon as it has finished the current step (see
    /// [`crate::force_pass`]), so its data pass through memory once per step instead of twice.
    /// The ice is therefore half-way into the next step while `after_step` runs, and the
    /// external loads hold over the whole call.
    pub fn advance_steps(
        &mut self,
        ice: &mut Ice,
        mut mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
        steps: usize,
        mut after_step: impl FnMut(&Stepper),
    ) {
        if steps == 0 {
            return;
        }
        let n = ice.spheres.len();
        let nw = settings.walls.len();
        assert!(nw <= 32, "at most 32 walls (got {nw})");
        // Particles added since the last call start without a force.
        self.force.resize(n, [0.0; 3]);
        self.torque.resize(n, [0.0; 3]);
        self.clump_force.resize(ice.clumps.len(), [0.0; 3]);
        self.clump_torque.resize(ice.clumps.len(), [0.0; 3]);
        self.wall_history
            .resize(n * nw.max(1), TangentialHistory::default());
        self.wall_touching.resize(n, 0);
        let team = self.team(n);
        let rmax = ice.spheres.radius_m.iter().fold(0.0f64, |a, &r| a.max(r));
        let mut mass = std::mem::take(&mut self.mass);
        mass.resize(n, 0.0);
        // The sums of the free spheres' first half when the last step did it.
        let mut done = None;
        for k in 0..steps {
            let last = k + 1 == steps;
            done = self.one_step(
                ice,
                mesh.as_deref_mut(),
                settings,
                &mut mass,
                rmax,
                &team,
                done,
                last,
            );
            after_step(self);
        }
        self.mass = mass;
    }

    /// One step. `done`: the sums of the free spheres' first half if the last step did it
    /// (else it is done here); unless the step is the `last`, the force pass does the next
    /// one's and its sums are returned.
    #[allow(clippy::too_many_arguments)]
    fn one_step(
        &mut self,
        ice: &mut Ice,
        mut mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
        mass: &mut Vec<f64>,
        rmax: f64,
        team: &Team,
        done: Option<ForceSums>,
        last: bool,
    ) -> Option<ForceSums> {
        let dt = settings.dt_s;
        let n = ice.spheres.len();
        let mat = &settings.material;
        // Clumps: half kick with the last loads, drift and turn; their members placed.
        self.kick_clumps(ice, dt);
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
        // Free spheres (unless the last step did it): half kick and drift; clump members and
        // those free spheres: their own loads (gravity, external loads, walls), in one pass
        // that also finds the contact masses and how far the spheres moved since the pair list
        // was built.
        let walls = &settings.walls;
        let mut own = self.kick_drift_and_own_loads(ice, mass, settings, team, done.is_none());
        if let Some(d) = &done {
            own.add(d);
        }
        let mut energy = Energy::default();
        let mut damping_j = own.damping_j;
        let mut friction_j = own.friction_j;
        let mut external_j = own.external_j;
        energy.elastic += own.elastic_j;
        energy.max_overlap_ratio = own.max_overlap;
        // Pair candidates: the Verlet list, rebuilt when a sphere moved half its skin.
        self.pair_list.update(
            &ice.spheres.position_m,
            &ice.spheres.radius_m,
            &ice.spheres.clump_of,
            self.skin_ratio * rmax,
            own.moved2_m2,
            team,
        );
        // The walls each sphere may touch before the next rebuild: those within the skin now.
        let rebuilds = self.pair_list.rebuilds;
        let skin = self.pair_list.skin_m();
        if self
            .wall_near_for
            .as_ref()
            .is_none_or(|(r, w)| *r != rebuilds || w != walls)
        {
            let state = &ice.spheres;
            let near = |(x, &r): (&Vec3, &f64)| {
                let mut bits = 0u32;
                for (w, wall) in walls.iter().enumerate() {
                    if dot(sub(*x, wall.point_m), wall.normal) - r < skin {
                        bits |= 1 << w;
                    }
                }
                bits
            };
            self.wall_near.resize(n, 0);
            let pieces = self
                .wall_near
                .chunks_mut(CHUNK)
                .zip(
                    state
                        .position_m
                        .chunks(CHUNK)
                        .zip(state.radius_m.chunks(CHUNK)),
                )
                .collect();
            team.run_queue(pieces, |(bits, (x, r))| {
                for (b, xr) in bits.iter_mut().zip(x.iter().zip(r)) {
                    *b = near(xr);
                }
            });
            self.wall_near_for = Some((rebuilds, walls.clone()));
        }
        // Bond and hull loads, added in bond order, then in contact order.
        self.bond_forces(ice, &mut energy, dt);
        self.panel_loads.clear();
        self.next_mesh_history.clear();
        if let Some(m) = mesh.as_deref() {
            let (d, f) = self.mesh_forces(&ice.spheres, mass, m, settings, &mut energy);
            damping_j += d;
            friction_j += f;
        }
        std::mem::swap(&mut self.mesh_history, &mut self.next_mesh_history);
        // The force pass: the pairs onto both spheres, then each free sphere's second kick
        // (and, unless this is the last step, the next step's first half).
        let fresh = rebuilds != self.seen_rebuilds;
        self.seen_rebuilds = rebuilds;
        let due = (self.steps + 1).is_multiple_of(self.energy_interval.max(1));
        let stale_beyond_m2 = self.pair_list.stale_beyond_m2();
        let moved_bound_m = self.pair_list.moved_bound_m();
        let (pairs, history, reference) = self.pair_list.pairs_history_and_reference();
        self.pair_touching.resize(pairs.len(), false);
        let s = &mut ice.spheres;
        let next = (!last).then(|| {
            first_half_of(
                settings,
                self.beta,
                &ice.external,
                n,
                (reference, Some(moved_bound_m)),
                stale_beyond_m2,
                (&self.wall_near, &self.wall_near_for, rebuilds),
            )
        });
        let sums = self.force_pass.run(
            &ForceInputs {
                radius_m: &s.radius_m,
                kinematic: &s.kinematic,
                clump_of: &s.clump_of,
                mass,
                external: &ice.external,
                law: {
                    let moduli = Effective::spheres(mat, 1.0, 1.0, mat, 1.0, 1.0);
                    ContactLaw::new(
                        moduli.young_pa,
                        moduli.shear_pa,
                        self.beta,
                        settings.friction,
                        dt,
                    )
                },
                settings,
                energy_due: due,
                next,
            },
            ForceState {
                pairs,
                history,
                touching: &mut self.pair_touching,
                fresh,
                rebuilds,
                force: &mut self.force,
                torque: &mut self.torque,
                wall_history: &mut self.wall_history,
                wall_touching: &mut self.wall_touching,
                wall_stride: walls.len().max(1),
                position_m: &mut s.position_m,
                velocity_m_s: &mut s.velocity_m_s,
                angular_velocity_rad_s: &mut s.angular_velocity_rad_s,
            },
            team,
            PARALLEL_MIN,
        );
        let step = &sums.step;
        damping_j += step.damping_j;
        friction_j += step.friction_j;
        external_j += step.external_j;
        let kinematic_j = step.kinematic_j;
        energy.elastic += step.elastic_j;
        energy.max_overlap_ratio = energy.max_overlap_ratio.max(step.max_overlap);
        self.touching = step.touching_pairs;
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
        // Second half kick of the clumps (the free spheres had theirs in the force pass).
        self.kick_clumps(ice, dt);
        ice.place_members(false);
        if due {
            // The free spheres' energies were summed in the force pass.
            energy.kinetic = step.kinetic_j;
            energy.rotational = step.rotational_j;
            energy.potential = step.potential_j;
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
        self.steps += 1;
        (!last).then_some(sums.next)
    }

    /// The first half of a velocity-Verlet step for the free spheres (when `free_too`), and
    /// the own loads of those and of every clump member ([`crate::first_half`]), in one pass
    /// over fixed chunks of spheres. The same pass writes their contact masses (their own, or
    /// their clump's) into `mass` and returns the sums of their own loads, with the largest
    /// squared displacement since the pair list was built.
    fn kick_drift_and_own_loads(
        &mut self,
        ice: &mut Ice,
        mass: &mut [f64],
        settings: &SceneSettings,
        team: &Team,
        free_too: bool,
    ) -> ForceSums {
        if !free_too && ice.clumps.is_empty() {
            return ForceSums::default();
        }
        let n = ice.spheres.len();
        let material = &settings.material;
        let first_half = first_half_of(
            settings,
            self.beta,
            &ice.external,
            n,
            (self.pair_list.reference(), None),
            self.pair_list.stale_beyond_m2(),
            (
                &self.wall_near,
                &self.wall_near_for,
                self.pair_list.rebuilds,
            ),
        );
        let stride = settings.walls.len().max(1);
        let clumps = &ice.clumps;
        let s = &mut ice.spheres;
        let (clump_of, kinematic, radius) = (&s.clump_of, &s.kinematic, &s.radius_m);
        type Chunk<'a> = (
            usize,
            (
                (
                    (&'a mut [Vec3], &'a mut [Vec3]),
                    (&'a mut [Vec3], &'a mut [f64]),
                ),
                (
                    (&'a mut [Vec3], &'a mut [Vec3]),
                    (&'a mut [TangentialHistory], &'a mut [u32]),
                ),
            ),
        );
        let pass = |(c, (((v, w), (x, m)), ((f, t), (wall_hist, wall_bits)))): Chunk| {
            let mut sums = ForceSums::default();
            for k in 0..v.len() {
                let i = c * CHUNK + k;
                let r = radius[i];
                let free = clump_of[i] == FREE;
                if free {
                    if !free_too {
                        continue;
                    }
                    m[k] = material.sphere_mass_kg(r);
                    first_half.kick_and_drift(
                        m[k],
                        r,
                        kinematic[i],
                        f[k],
                        t[k],
                        &mut x[k],
                        &mut v[k],
                        &mut w[k],
                    );
                } else {
                    m[k] = clumps[clump_of[i] as usize].mass_kg;
                }
                let motion = SphereMotion {
                    radius_m: r,
                    velocity_m_s: v[k],
                    angular_velocity_rad_s: w[k],
                };
                (f[k], t[k]) = first_half.own_loads(
                    i,
                    x[k],
                    &motion,
                    m[k],
                    free,
                    kinematic[i],
                    &mut wall_hist[k * stride..(k + 1) * stride],
                    &mut wall_bits[k],
                    &mut sums,
                );
            }
            sums
        };
        let mut all: Vec<Chunk> = s
            .velocity_m_s
            .chunks_mut(CHUNK)
            .zip(s.angular_velocity_rad_s.chunks_mut(CHUNK))
            .zip(s.position_m.chunks_mut(CHUNK).zip(mass.chunks_mut(CHUNK)))
            .zip(
                self.force
                    .chunks_mut(CHUNK)
                    .zip(self.torque.chunks_mut(CHUNK))
                    .zip(
                        self.wall_history
                            .chunks_mut(CHUNK * stride)
                            .zip(self.wall_touching.chunks_mut(CHUNK)),
                    ),
            )
            .enumerate()
            .collect();
        // Consecutive chunks to each member; the per-chunk results in chunk order (so the
        // sums do not depend on the team's size).
        let members = team.size();
        let per = all.len().div_ceil(members).max(1);
        let mut groups = Vec::with_capacity(members);
        while !all.is_empty() {
            let rest = all.split_off(per.min(all.len()));
            groups.push(std::mem::replace(&mut all, rest));
        }
        let chunks: Vec<ForceSums> = team
            .run_each(groups, |g| g.into_iter().map(pass).collect::<Vec<_>>())
            .into_iter()
            .flatten()
            .collect();
        // (Without a reference every sphere's displacement is infinite: see `first_half_of`.)
        let mut sums = ForceSums::default();
        for o in &chunks {
            sums.add(o);
        }
        sums
    }

    /// Half a kick of the clumps with their last loads: v += F/M Δt/2, L += τ Δt/2.
    fn kick_clumps(&self, ice: &mut Ice, dt: f64) {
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

/// The first half of a step for `n` spheres as the pair list and the walls' near bits stand
/// now: compared with the pair list's `reference` positions if it has them for every sphere
/// (or, given `bound_m` — how far any sphere may have moved since the build — bounded by it),
/// the walls limited to the near bits `(bits, made for (rebuild, walls), rebuilds now)` if
/// those were made for this build and these walls.
fn first_half_of<'a>(
    settings: &'a SceneSettings,
    beta: f64,
    external: &'a crate::particles::ExternalLoads,
    n: usize,
    (reference, bound_m): (&'a [Vec3], Option<f64>),
    stale_beyond_m2: f64,
    near: (&'a [u32], &WallNearFor, u64),
) -> FirstHalf<'a> {
    let (bits, made_for, rebuilds) = near;
    let compare = reference.len() == n;
    let near_valid = compare
        && bits.len() == n
        && made_for
            .as_ref()
            .is_some_and(|(r, w)| *r == rebuilds && *w == settings.walls);
    FirstHalf {
        settings,
        wall_law: surface_law(settings, &settings.wall, beta),
        external,
        displacement: match (compare, bound_m) {
            (false, _) => Displacement::Unknown,
            (true, Some(b)) => Displacement::bounded(b, stale_beyond_m2, settings.dt_s),
            (true, None) => Displacement::FromReference(reference),
        },
        stale_beyond_m2,
        wall_near: near_valid.then_some(bits),
    }
}

/// The pair-list rebuild and the walls that the walls' near bits were made for.
type WallNearFor = Option<(u64, Vec<Wall>)>;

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
        let hull_law = surface_law(settings, &m.material, self.beta);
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
                let motion = SphereMotion {
                    radius_m: s.radius_m[i],
                    velocity_m_s: s.velocity_m_s[i],
                    angular_velocity_rad_s: s.angular_velocity_rad_s[i],
                };
                let c = rigid_contact(
                    &motion,
                    mass[i],
                    &hull_law,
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
