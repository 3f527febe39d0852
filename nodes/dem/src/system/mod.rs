//! The ice stepped in time (velocity Verlet for translation, a symplectic splitting for the
//! rotation of clumps), in passes over plain data:
//!
//! 1. clumps: half kick, drift, turn; their member spheres placed (in fixed chunks of clumps
//!    on the team, as is step 6);
//! 2. own loads (`first_half`): the free spheres' half kick and drift (unless the last
//!    step's force pass did them), and those spheres' and every clump member's own loads —
//!    gravity, external loads, walls — at the new place, in one pass that also measures how far
//!    the spheres moved;
//! 3. the pair list ([`crate::pair_list`]) rebuilt if a sphere moved half its skin (the force
//!    pass bounds the displacements — the bound so far plus each drift — and the pair list
//!    measures them only when the bound passes half the skin), on the stepper's threads;
//! 4. bonds and hull contacts, as loads on their spheres (the hull's from its near list,
//!    `hull_near`: the spheres that may touch it and their candidate triangles, kept between
//!    rebuilds while no sphere can have moved a margin relative to the hull);
//! 5. the force pass (`force_pass`): sphere–sphere contacts onto both spheres, each
//!    free sphere's second half kick as soon as its loads are complete, its energies when due,
//!    and — when another step of the same call follows ([`Stepper::advance_steps`]) — that
//!    step's pass 2 for it right there (the spheres cut into blocks per thread anew each step,
//!    a thread done with its block computing contacts for another);
//! 6. member loads onto their clumps, the clumps' second half kick (their members' velocities
//!    placed on a call's last step only); their energies when due.
//!
//! State apart from the stepper: the ice is plain data ([`Ice`]) passed in on every step; the
//! stepper owns only its scratch buffers, the contact histories, the energy ledger and its
//! threads (`team::Team`, as many as the current rayon pool).
//!
//! Deterministic for a given thread count: pairs come sorted from the broad phase, every sphere
//! sums its loads in one fixed order, and the work is cut into pieces fixed by the data and the
//! thread count, never by scheduling. (Pass 2's sums are per fixed chunk of spheres and the same
//! for any thread count; the force pass sums the spheres at its block boundaries in an order
//! that depends on the thread count.)

#![allow(clippy::needless_range_loop)] // structure-of-arrays: one index runs over several arrays

mod bonds;
mod clumps;
mod contact_forces;
mod energy;
mod hull;
mod hull_near;
mod integration;
mod moving_mesh;
mod removal;
mod timings;
mod walls;

use crate::force_pass::{ForcePass, ForceSums};
use crate::material::Effective;
use crate::normal::{NormalLaw, Tension};
use crate::pair_list::PairList;
use crate::particles::{Bond, Ice};
use crate::tangential::TangentialHistory;
use crate::team::Team;
use crate::vec3::scale;
use bonds::BondLoad;
use energy::StepSums;
use std::sync::Arc;
use timings::StageClock;
use walls::WallNearFor;

pub use crate::bond::BondFailure;
pub use energy::{Energy, EnergyLedger};
pub use hull::PanelLoad;
pub use moving_mesh::MovingMesh;
pub use timings::StageTimes;

/// Spheres per parallel work item; partial sums are formed per chunk and added in chunk order,
/// so the totals do not depend on the number of threads.
const CHUNK: usize = 1024;

/// Below this many spheres (or pairs, or bonds) a loop runs on the calling thread: handing
/// small work to other threads costs more than it saves. (The chunked per-sphere loops give the
/// same bits either way; the force pass cuts its blocks by thread count.) Under Miri 64, so that
/// the parallel paths are checked on a lattice small enough for the interpreter.
const PARALLEL_MIN: usize = if cfg!(miri) { 64 } else { 4096 };

pub use crate::particles::{Spheres, Vec3};
pub use crate::step_common::{SceneSettings, SphereMotion, Wall};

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
    /// The hull stage's buffers, one per chunk of the near list.
    hull_scratch: Vec<hull::HullScratch>,
    /// The spheres near the hull and the triangles each may touch.
    hull_near: hull_near::HullNearList,
    /// Search the hull grid for every sphere every step (no margin) instead of keeping the
    /// near list between rebuilds: for the tests.
    hull_near_every_step: bool,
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
    /// The threads of the per-step passes: `None` (the default) as many as the current rayon
    /// pool, `Some(n)` exactly `n` (without touching rayon's pool).
    pub threads: Option<usize>,
    /// Wall time per stage so far.
    stage_times: StageTimes,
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
            hull_scratch: Vec::new(),
            hull_near: hull_near::HullNearList::default(),
            hull_near_every_step: false,
            energy: Energy::default(),
            ledger: EnergyLedger::default(),
            panel_loads: Vec::new(),
            broken_bonds: Vec::new(),
            steps: 0,
            threads: None,
            stage_times: StageTimes::default(),
        }
    }

    /// The team for the per-step passes of `n` spheres: as large as the current rayon pool
    /// from [`PARALLEL_MIN`] spheres on, the calling thread alone below (made again when that
    /// changes).
    fn team(&mut self, n: usize) -> Arc<Team> {
        let threads = if n >= PARALLEL_MIN {
            self.threads
                .unwrap_or_else(rayon::current_num_threads)
                .max(1)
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

    /// Wall time spent in each stage of the step so far.
    pub fn stage_times(&self) -> StageTimes {
        self.stage_times
    }

    /// Rebuilds of the pair list so far.
    pub fn pair_list_rebuilds(&self) -> u64 {
        self.pair_list.rebuilds
    }

    /// Builds of the hull's near list so far (the spheres that may touch the hull, with their
    /// candidate triangles), and the spheres on it now.
    pub fn hull_near_list(&self) -> (u64, usize) {
        (self.hull_near.builds, self.hull_near.spheres.len())
    }

    /// Chunks of the force pass whose contacts a thread done with its own block computed for
    /// another, so far (`force_pass`).
    pub fn stolen_chunks(&self) -> u64 {
        self.force_pass.stolen_chunks
    }

    /// Stolen chunks of the force pass whose spheres a thread other than their block's owner
    /// finished, so far (`force_pass`).
    pub fn handed_chunks(&self) -> u64 {
        self.force_pass.handed_chunks
    }

    /// In steal-first mode, stolen chunks that the other threads missed (their thief was still
    /// claiming them when they looked) and their block's owner finished last, so far.
    pub fn late_chunks(&self) -> u64 {
        self.force_pass.late_chunks
    }

    /// Makes every thread of the force pass first steal chunks from another block, then walk
    /// its own, and leave the finishing of the chunks stolen from it to the others (for the
    /// tests: which thread computes a contact or finishes a sphere must not change a bit).
    #[doc(hidden)]
    pub fn steal_first_for_tests(&mut self, on: bool) {
        self.force_pass.steal_first = on;
    }

    /// Makes the hull stage search the hull's grid for every sphere in every step (the near
    /// list made anew each step without a margin) — the search the near list stands in for —
    /// so that tests can compare the two bit for bit.
    #[doc(hidden)]
    pub fn hull_search_every_step_for_tests(&mut self, on: bool) {
        self.hull_near_every_step = on;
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
    /// `force_pass`), so its data pass through memory once per step instead of twice.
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

    /// One step: the stages in order, each timed ([`StageTimes`]). `done`: the sums of the free
    /// spheres' first half if the last step did it (else it is done here); unless the step is
    /// the `last`, the force pass does the next one's and its sums are returned.
    #[allow(clippy::too_many_arguments)]
    fn one_step(
        &mut self,
        ice: &mut Ice,
        mut mesh: Option<&mut MovingMesh>,
        settings: &SceneSettings,
        mass: &mut [f64],
        rmax: f64,
        team: &Team,
        done: Option<ForceSums>,
        last: bool,
    ) -> Option<ForceSums> {
        let dt = settings.dt_s;
        let mut times = self.stage_times;
        let mut clock = StageClock::start();
        // 1. Clumps: half kick with the last loads, drift and turn, members placed; the hull moved.
        self.clumps_first_half(ice, dt, team);
        if let Some(m) = mesh.as_deref_mut() {
            m.translate(scale(m.velocity_m_s, dt));
        }
        clock.lap(&mut times.clumps_s);
        // 2. Integration, first half: the free spheres' half kick and drift (unless the last
        //    step did it), their own loads and the clump members'.
        let mut own = self.kick_drift_and_own_loads(ice, mass, settings, team, done.is_none());
        if let Some(d) = &done {
            own.add(d);
        }
        let mut sums = StepSums::from_own_loads(&own);
        clock.lap(&mut times.integration_s);
        // 3. Neighbour search: the Verlet list, rebuilt when a sphere moved half its skin.
        self.pair_list.update(
            &ice.spheres.position_m,
            &ice.spheres.radius_m,
            &ice.spheres.clump_of,
            self.skin_ratio * rmax,
            own.moved2_m2,
            team,
        );
        clock.lap(&mut times.neighbour_search_s);
        // 4. Walls: those each sphere may touch before the next rebuild.
        self.update_wall_near(ice, &settings.walls, team);
        clock.lap(&mut times.walls_s);
        // 5. Bonds, then 6. the hull, as loads on their spheres (in bond, then contact order).
        self.bond_forces(ice, &mut sums.energy, dt);
        clock.lap(&mut times.bonds_s);
        self.hull_forces(
            &ice.spheres,
            mass,
            mesh.as_deref(),
            settings,
            &mut sums,
            team,
        );
        clock.lap(&mut times.hull_s);
        // 7. Contact forces: the pairs onto both spheres, each free sphere's second kick (and,
        //    unless this is the last step, the next step's first half).
        let energy_due = (self.steps + 1).is_multiple_of(self.energy_interval.max(1));
        let pass = self.contact_forces(ice, mass, settings, team, energy_due, last);
        sums.add_pass(&pass.step);
        self.touching = pass.step.touching_pairs;
        clock.lap(&mut times.contact_forces_s);
        // 8. Clumps: their members' loads gathered, their second half kick (their members'
        //    velocities placed on the last step: the next step's first half places them).
        self.clumps_second_half(ice, settings, team, &mut sums.external_j, last);
        clock.lap(&mut times.clumps_s);
        // 9. Energy: the energies (when due) and the ledger.
        self.book_energy(ice, settings, sums, energy_due.then_some(&pass.step));
        clock.lap(&mut times.energy_s);
        times.steps += 1;
        self.stage_times = times;
        self.steps += 1;
        (!last).then_some(pass.next)
    }
}

/// Scene settings for the stages' unit tests: ice-like spheres (E 50 MPa, ν 0.3, 910 kg/m³),
/// restitution 0.3, friction 0.2, gravity, no walls, a 0.4 ms step.
#[cfg(test)]
fn test_settings() -> SceneSettings {
    let m = crate::material::Material {
        young_pa: 5e7,
        poisson: 0.3,
        density_kg_m3: 910.0,
    };
    SceneSettings {
        material: m,
        wall: m,
        restitution: 0.3,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls: Vec::new(),
        dt_s: 4e-4,
    }
}
