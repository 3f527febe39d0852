//! The first half of a velocity-Verlet step for one sphere, and its own loads at its new place.
//!
//! A free sphere is kicked with its last loads (v += F Δt/2m, ω += τ Δt/2I, a solid sphere's
//! I = 2/5 m r²; a kinematic sphere keeps its velocities) and drifted (x += v Δt); every sphere
//! (a clump member too, once its clump has placed it) then gets its *own loads* there: gravity
//! and external loads for a free sphere, and the walls it touches.
//!
//! Two passes of the stepper call this: its first pass over all spheres at the start of a run
//! of steps (and over the clump members at every step), and the force pass, which gives a free
//! sphere the next step's first half as soon as it has finished this step's second half, while
//! the sphere's data are still in cache ([`crate::force_pass`]). Both give the same bits.

use crate::hertz_mindlin::ContactLaw;
use crate::pair_list::displacement2_m2;
use crate::particles::{ExternalLoads, Vec3};
use crate::step_common::ForceSums;
use crate::step_common::{SceneSettings, SphereMotion, rigid_contact};
use crate::tangential::TangentialHistory;
use crate::vec3::{add_to, dot, scale, sub};

/// What the first half reads: the scene, the walls' contact law, the external loads and what
/// the pair list says about how far the spheres may move before it is stale.
#[derive(Clone, Copy)]
pub struct FirstHalf<'a> {
    /// The scene (time step, gravity, walls).
    pub settings: &'a SceneSettings,
    /// The Hertz–Mindlin law of an ice sphere against a wall.
    pub wall_law: ContactLaw,
    /// External loads (hydrodynamics), constant over the steps of one call.
    pub external: &'a ExternalLoads,
    /// How far each sphere may have moved since the pair list's last build.
    pub displacement: Displacement<'a>,
    /// The squared displacement from the reference past which the pair list is stale, m².
    pub stale_beyond_m2: f64,
    /// Per sphere, the walls within the skin at the last build (`None`: not known for this
    /// build or these walls; every wall is tested).
    pub wall_near: Option<&'a [u32]>,
}

/// How the first half knows how far a sphere has moved since the pair list's last build.
#[derive(Clone, Copy, Debug)]
pub enum Displacement<'a> {
    /// Measured from the sphere centres at the build, m.
    FromReference(&'a [Vec3]),
    /// Bounded: at most `before_m` before this drift, plus the drift |v| Δt itself — so the
    /// sphere's centre at the build need not be read (the force pass's case; the pair list
    /// measures exactly only when the bound says it may be stale). Made by
    /// [`Displacement::bounded`].
    Bounded {
        /// The bound before this drift, m.
        before_m: f64,
        /// |v|² up to which the bound surely stays within the stale distance, m²/s² (negative
        /// when none does).
        within_speed2_m2_s2: f64,
    },
    /// No build to compare with: every sphere counts as moved infinitely far.
    Unknown,
}

impl Displacement<'_> {
    /// [`Displacement::Bounded`] by `before_m` before a drift of `dt_s`, against the stale
    /// distance √`stale_beyond_m2`.
    pub fn bounded(before_m: f64, stale_beyond_m2: f64, dt_s: f64) -> Self {
        // A hair under the exact speed, against rounding: a sphere in that hair tests every
        // wall, which gives the same loads (a wall it does not touch adds nothing).
        let room = stale_beyond_m2.sqrt() * (1.0 - 1e-9) - before_m;
        let within_speed2_m2_s2 = if room > 0.0 {
            (room / dt_s).powi(2) * (1.0 - 1e-9)
        } else {
            -1.0
        };
        Displacement::Bounded {
            before_m,
            within_speed2_m2_s2,
        }
    }
}

impl FirstHalf<'_> {
    /// The largest squared displacement since the pair list's build of the spheres summed in
    /// `sums` (their own loads by this first half), m²: with a bound, from their largest
    /// speed, (bound + |v|max Δt)² — the largest of each sphere's own bound, since the bound
    /// grows with the speed (monotone, also in rounding), without a square root per sphere.
    pub fn moved2_m2(&self, sums: &ForceSums) -> f64 {
        match (self.displacement, sums.fastest_speed2_m2_s2) {
            (Displacement::Bounded { before_m, .. }, Some(v2)) => {
                let d = before_m + v2.sqrt() * self.settings.dt_s;
                sums.moved2_m2.max(d * d)
            }
            _ => sums.moved2_m2,
        }
    }

    /// Kicks (unless `kinematic`) and drifts a free sphere of mass `mass` and radius `radius`
    /// with its last force `f` and torque `t`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn kick_and_drift(
        &self,
        mass: f64,
        radius: f64,
        kinematic: bool,
        f: Vec3,
        t: Vec3,
        x: &mut Vec3,
        v: &mut Vec3,
        w: &mut Vec3,
    ) {
        let dt = self.settings.dt_s;
        if !kinematic {
            let inertia = 0.4 * mass * radius * radius;
            add_to(v, scale(f, 0.5 * dt / mass));
            add_to(w, scale(t, 0.5 * dt / inertia));
        }
        add_to(x, scale(*v, dt));
    }

    /// The own loads of sphere `i` at `position` (after its drift or placement) moving with
    /// `motion` (half-step velocities): gravity and external loads if it is `free` and not
    /// `kinematic`, and its wall contacts (none for a kinematic sphere), their sums added to
    /// `sums`. `wall_history` and `wall_bits` are the sphere's wall histories and in-use bits.
    /// Returns its force and torque; its squared displacement since the build goes into
    /// `sums.moved2_m2` (measured), or its squared speed into `sums.fastest_speed2_m2_s2`
    /// (bounded: see [`FirstHalf::moved2_m2`]).
    ///
    /// A sphere tests only the walls that were within the skin at the last build, unless it
    /// moved more than half the skin since (then the list is rebuilt this step) or the walls
    /// changed: then it tests them all.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn own_loads(
        &self,
        i: usize,
        position: Vec3,
        motion: &SphereMotion,
        mass: f64,
        free: bool,
        kinematic: bool,
        wall_history: &mut [TangentialHistory],
        wall_bits: &mut u32,
        sums: &mut ForceSums,
    ) -> (Vec3, Vec3) {
        let settings = self.settings;
        // Whether the sphere is surely within half the skin of where it was at the build.
        let within = match self.displacement {
            Displacement::FromReference(reference) => {
                let d2 = displacement2_m2(position, reference[i]);
                sums.moved2_m2 = sums.moved2_m2.max(d2);
                d2 <= self.stale_beyond_m2
            }
            Displacement::Bounded {
                within_speed2_m2_s2,
                ..
            } => {
                let v = motion.velocity_m_s;
                let v2 = dot(v, v);
                sums.fastest_speed2_m2_s2 =
                    Some(sums.fastest_speed2_m2_s2.map_or(v2, |f| f.max(v2)));
                v2 <= within_speed2_m2_s2
            }
            Displacement::Unknown => {
                sums.moved2_m2 = f64::INFINITY;
                false
            }
        };
        let walls = settings.walls.len();
        let candidates = if kinematic || walls == 0 {
            0
        } else {
            match self.wall_near {
                Some(near) if within => near[i] | *wall_bits,
                _ => u32::MAX >> (32 - walls),
            }
        };
        let (mut f, mut t) = ([0.0; 3], [0.0; 3]);
        if free && !kinematic {
            f = scale(settings.gravity_m_s2, mass);
            if let Some(&e) = self.external.sphere_force_n.get(i) {
                add_to(&mut f, e);
                sums.external_j += dot(e, motion.velocity_m_s) * settings.dt_s;
            }
            if let Some(&e) = self.external.sphere_torque_nm.get(i) {
                add_to(&mut t, e);
                sums.external_j += dot(e, motion.angular_velocity_rad_s) * settings.dt_s;
            }
        }
        if candidates != 0 {
            self.wall_loads(
                motion,
                position,
                mass,
                candidates,
                wall_history,
                wall_bits,
                sums,
                (&mut f, &mut t),
            );
        }
        (f, t)
    }

    /// The wall contacts of [`FirstHalf::own_loads`] (bit w of `candidates` for wall w), added
    /// to `loads` (out of line: most spheres have none).
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn wall_loads(
        &self,
        motion: &SphereMotion,
        position: Vec3,
        mass: f64,
        mut candidates: u32,
        wall_history: &mut [TangentialHistory],
        wall_bits: &mut u32,
        sums: &mut ForceSums,
        loads: (&mut Vec3, &mut Vec3),
    ) {
        let settings = self.settings;
        let (f, t) = loads;
        let r = motion.radius_m;
        while candidates != 0 {
            let wi = candidates.trailing_zeros() as usize;
            let bit = 1u32 << wi;
            candidates &= !bit;
            let wall = &settings.walls[wi];
            let delta = r - dot(sub(position, wall.point_m), wall.normal);
            let hist = &mut wall_history[wi];
            if delta <= 0.0 {
                if *wall_bits & bit != 0 {
                    *hist = TangentialHistory::default();
                    *wall_bits &= !bit;
                }
                continue;
            }
            *wall_bits |= bit;
            let c = rigid_contact(
                motion,
                mass,
                &self.wall_law,
                wall.normal,
                delta,
                [0.0; 3],
                hist,
                settings,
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
