//! The integration stage's first half: the free spheres' half kick and drift (velocity
//! Verlet) and the own loads of those and of every clump member (gravity, external loads,
//! walls), in one pass over fixed chunks of spheres (`first_half`).

#![allow(clippy::needless_range_loop)]

use super::walls::WallNearFor;
use super::{CHUNK, Stepper};
use crate::first_half::{Displacement, FirstHalf};
use crate::force_pass::ForceSums;
use crate::particles::{FREE, Ice, Vec3};
use crate::step_common::{SceneSettings, SphereMotion, surface_law};
use crate::tangential::TangentialHistory;
use crate::team::Team;

impl Stepper {
    /// The first half of a velocity-Verlet step for the free spheres (when `free_too`), and
    /// the own loads of those and of every clump member (`first_half`), in one pass
    /// over fixed chunks of spheres. The same pass writes their contact masses (their own, or
    /// their clump's) into `mass` and returns the sums of their own loads, with the largest
    /// squared displacement since the pair list was built.
    pub(super) fn kick_drift_and_own_loads(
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
}

/// The first half of a step for `n` spheres as the pair list and the walls' near bits stand
/// now: compared with the pair list's `reference` positions if it has them for every sphere
/// (or, given `bound_m` — how far any sphere may have moved since the build — bounded by it),
/// the walls limited to the near bits `(bits, made for (rebuild, walls), rebuilds now)` if
/// those were made for this build and these walls.
pub(super) fn first_half_of<'a>(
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
