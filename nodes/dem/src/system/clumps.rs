//! The clumps stage: the rigid plate pieces' half kicks, drift and turn (a symplectic
//! splitting for the rotation, [`crate::clump::FreeRotor`]), and their members' loads gathered
//! onto them — in two passes over fixed chunks of clumps, shared out over the stepper's team:
//!
//! * at the start of the step ([`Stepper::clumps_first_half`]): half kick with the last loads,
//!   drift and turn, the members placed (positions and velocities);
//! * at the end ([`Stepper::clumps_second_half`]): the members' loads gathered, the second half
//!   kick, and — on the last step of a call — the members' velocities placed. (Inside a call
//!   nothing reads the members' velocities before the next step's first half places them
//!   again: the energies are the clumps' own, so placing them there would be work thrown away.)
//!
//! Each clump's arithmetic is its own and in the same order whoever runs it, so the ice is the
//! same bits for any thread count; only the external loads' work (a ledger sum) is summed per
//! chunk, in chunk order.

use super::Stepper;
use crate::clump::FreeRotor;
use crate::particles::{Clump, Ice, Vec3};
use crate::step_common::{SceneSettings, with_added_mass};
use crate::team::Team;
use crate::vec3::{add, add_to, cross, dot, scale, sub};
use nalgebra::Vector3;

/// Clumps per work item of the clump passes.
const CLUMP_CHUNK: usize = 256;

/// A chunk of clumps with the member spheres they own (a contiguous range starting at sphere
/// `first_sphere`) and their loads.
struct ClumpChunk<'a> {
    /// Index of the chunk's first clump.
    first_clump: usize,
    clumps: &'a mut [Clump],
    /// Index of the first sphere of the slices below.
    first_sphere: usize,
    position_m: &'a mut [Vec3],
    velocity_m_s: &'a mut [Vec3],
    angular_velocity_rad_s: &'a mut [Vec3],
    force_n: &'a mut [Vec3],
    torque_nm: &'a mut [Vec3],
}

/// The clumps of `ice` in chunks of [`CLUMP_CHUNK`], each with the sphere range its members
/// occupy and its loads. Clumps own contiguous, ascending ranges of spheres (they are appended
/// with their members and removed with them); should that ever not hold, one chunk holds them
/// all.
fn clump_chunks<'a>(
    ice: &'a mut Ice,
    force_n: &'a mut [Vec3],
    torque_nm: &'a mut [Vec3],
) -> Vec<ClumpChunk<'a>> {
    let clumps = &mut ice.clumps[..];
    let s = &mut ice.spheres;
    let starts: Vec<usize> = (0..clumps.len()).step_by(CLUMP_CHUNK).collect();
    let range = |a: usize, b: usize| {
        let lo = clumps[a].first as usize;
        let hi = clumps[a..b]
            .iter()
            .map(|c| (c.first + c.count) as usize)
            .max()
            .unwrap_or(lo);
        (lo, hi)
    };
    let mut ranges = Vec::with_capacity(starts.len());
    let mut ordered = true;
    for (k, &a) in starts.iter().enumerate() {
        let b = starts.get(k + 1).copied().unwrap_or(clumps.len());
        let (lo, hi) = range(a, b);
        let members_inside = clumps[a..b]
            .iter()
            .all(|c| c.first as usize >= lo && (c.first + c.count) as usize <= hi);
        if !members_inside || ranges.last().is_some_and(|&(_, _, _, end)| lo < end) {
            ordered = false;
        }
        ranges.push((a, b, lo, hi));
    }
    if !ordered && !clumps.is_empty() {
        ranges = vec![(0, clumps.len(), 0, s.len())];
    }
    let (mut x, mut v, mut w) = (
        &mut s.position_m[..],
        &mut s.velocity_m_s[..],
        &mut s.angular_velocity_rad_s[..],
    );
    let (mut f, mut t, mut cl) = (force_n, torque_nm, clumps);
    let (mut sphere_at, mut clump_at) = (0usize, 0usize);
    let mut chunks = Vec::with_capacity(ranges.len());
    for (a, b, lo, hi) in ranges {
        // Skip the spheres before this chunk's range (free spheres, or the last chunk's).
        let skip = lo - sphere_at;
        x = &mut std::mem::take(&mut x)[skip..];
        v = &mut std::mem::take(&mut v)[skip..];
        w = &mut std::mem::take(&mut w)[skip..];
        let take = hi - lo;
        let (xc, xr) = std::mem::take(&mut x).split_at_mut(take);
        let (vc, vr) = std::mem::take(&mut v).split_at_mut(take);
        let (wc, wr) = std::mem::take(&mut w).split_at_mut(take);
        (x, v, w) = (xr, vr, wr);
        let (fc, fr) = std::mem::take(&mut f).split_at_mut(b - a);
        let (tc, tr) = std::mem::take(&mut t).split_at_mut(b - a);
        let (cc, cr) = std::mem::take(&mut cl).split_at_mut(b - a);
        (f, t, cl) = (fr, tr, cr);
        debug_assert_eq!(a, clump_at);
        chunks.push(ClumpChunk {
            first_clump: a,
            clumps: cc,
            first_sphere: lo,
            position_m: xc,
            velocity_m_s: vc,
            angular_velocity_rad_s: wc,
            force_n: fc,
            torque_nm: tc,
        });
        sphere_at = hi;
        clump_at = b;
    }
    chunks
}

/// Half a kick of clump `c` with its loads `f`, `t`: v += F/M Δt/2, L += τ Δt/2.
#[inline]
fn half_kick(c: &mut Clump, f: Vec3, t: Vec3, dt: f64) {
    add_to(&mut c.velocity_m_s, scale(f, 0.5 * dt / c.mass_kg));
    add_to(&mut c.angular_momentum, scale(t, 0.5 * dt));
}

/// Drift and turn of clump `c` over `dt`.
#[inline]
fn drift_and_turn(c: &mut Clump, dt: f64) {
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

/// Sets clump `c`'s member spheres (in slices starting at sphere `first_sphere`) from its
/// state: positions (when `positions`), velocities v + ω × r and angular velocities ω — as
/// [`Ice::place_members`] does for all clumps.
#[inline]
fn place_members_of(
    c: &Clump,
    first_sphere: usize,
    x: &mut [Vec3],
    v: &mut [Vec3],
    w_out: &mut [Vec3],
    positions: bool,
) {
    let w = c.angular_velocity_rad_s();
    for k in 0..c.count as usize {
        let i = c.first as usize + k - first_sphere;
        let arm: Vec3 = (c.orientation * Vector3::from(c.offsets_m[k])).into();
        if positions {
            x[i] = add(c.position_m, arm);
        }
        v[i] = add(c.velocity_m_s, cross(w, arm));
        w_out[i] = w;
    }
}

impl Stepper {
    /// The clumps' first half: half kick with their last loads, drift and turn, their members
    /// placed.
    pub(super) fn clumps_first_half(&mut self, ice: &mut Ice, dt: f64, team: &Team) {
        if ice.clumps.is_empty() {
            return;
        }
        let chunks = clump_chunks(ice, &mut self.clump_force, &mut self.clump_torque);
        team.run_queue(chunks, |ch| {
            let ClumpChunk {
                clumps,
                first_sphere,
                position_m,
                velocity_m_s,
                angular_velocity_rad_s,
                force_n,
                torque_nm,
                ..
            } = ch;
            for (k, c) in clumps.iter_mut().enumerate() {
                half_kick(c, force_n[k], torque_nm[k], dt);
                drift_and_turn(c, dt);
                place_members_of(
                    c,
                    first_sphere,
                    position_m,
                    velocity_m_s,
                    angular_velocity_rad_s,
                    true,
                );
            }
        });
    }

    /// The clumps' second half: their members' loads gathered onto them — F = Σ F_i + M g
    /// (+ the external loads and the added mass), τ = Σ (x_i − x) × F_i + τ_i — their second
    /// half kick, and when `place_velocities` (the last step of a call) their members'
    /// velocities placed; the external loads' work added to `external_j`.
    pub(super) fn clumps_second_half(
        &mut self,
        ice: &mut Ice,
        settings: &SceneSettings,
        team: &Team,
        external_j: &mut f64,
        place_velocities: bool,
    ) {
        if ice.clumps.is_empty() {
            return;
        }
        let dt = settings.dt_s;
        let gravity = settings.gravity_m_s2;
        let (member_force, member_torque) = (&self.force, &self.torque);
        let external = std::mem::take(&mut ice.external);
        let chunks = clump_chunks(ice, &mut self.clump_force, &mut self.clump_torque);
        let work = team.run_queue(chunks, |ch| {
            let ClumpChunk {
                first_clump,
                clumps,
                first_sphere,
                position_m,
                velocity_m_s,
                angular_velocity_rad_s,
                force_n,
                torque_nm,
            } = ch;
            let mut work_j = 0.0;
            for (j, c) in clumps.iter_mut().enumerate() {
                let k = first_clump + j;
                let mut f = scale(gravity, c.mass_kg);
                let mut t = [0.0; 3];
                for i in c.first as usize..(c.first + c.count) as usize {
                    let fi = member_force[i];
                    add_to(&mut f, fi);
                    add_to(
                        &mut t,
                        cross(sub(position_m[i - first_sphere], c.position_m), fi),
                    );
                    add_to(&mut t, member_torque[i]);
                }
                if let Some(&e) = external.clump_force_n.get(k) {
                    add_to(&mut f, e);
                    work_j += dot(e, c.velocity_m_s) * dt;
                }
                if let Some(&e) = external.clump_torque_nm.get(k) {
                    add_to(&mut t, e);
                    work_j += dot(e, c.angular_velocity_rad_s()) * dt;
                }
                if let Some(&added) = external.clump_added_mass_kg.get(k) {
                    work_j += with_added_mass(&mut f, c.mass_kg, added, c.velocity_m_s, dt);
                }
                force_n[j] = f;
                torque_nm[j] = t;
                half_kick(c, f, t, dt);
                if place_velocities {
                    place_members_of(
                        c,
                        first_sphere,
                        position_m,
                        velocity_m_s,
                        angular_velocity_rad_s,
                        false,
                    );
                }
            }
            work_j
        });
        ice.external = external;
        *external_j += work.iter().sum::<f64>();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pieces::PlateLibrary;
    use crate::system::test_settings;
    use nalgebra::UnitQuaternion;

    /// More clumps than one chunk holds, free spheres between them, each clump turning and
    /// loaded differently.
    fn ice_with_clumps(clumps: usize) -> Ice {
        let mut library = PlateLibrary::new(0.7);
        let mut ice = Ice::default();
        for k in 0..clumps {
            let (nx, ny) = (1 + (k % 3) as u32, 1 + (k % 2) as u32);
            let id = library.shape(nx, ny);
            let shape = library.get(id).clone();
            let x = [3.0 * k as f64, 0.1 * k as f64, 0.0];
            let turn = UnitQuaternion::from_euler_angles(0.01 * k as f64, 0.2, 0.0);
            ice.add_clump(&shape.spheres, &shape.mass, 910.0, x, turn, k as u64, id);
            let c = ice.clumps.last_mut().unwrap();
            c.velocity_m_s = [0.1, -0.02 * (k % 5) as f64, 0.01];
            c.angular_momentum = [5.0, -3.0 + k as f64 * 0.01, 40.0];
            if k % 7 == 0 {
                ice.spheres.push([3.0 * k as f64 + 1.5, 5.0, 0.0], 0.35);
            }
        }
        ice.place_members(true);
        ice
    }

    #[test]
    fn the_chunked_passes_move_every_clump_and_its_members_as_one_pass_over_all_would() {
        let settings = test_settings();
        let clumps = 3 * CLUMP_CHUNK + 17;
        let ice0 = ice_with_clumps(clumps);
        let n = ice0.spheres.len();
        let mut stepper = Stepper::new(&settings);
        stepper.clump_force = (0..clumps).map(|k| [k as f64, -2.0, 3e3]).collect();
        stepper.clump_torque = (0..clumps).map(|k| [1.0, k as f64, -5.0]).collect();
        stepper.force = (0..n).map(|i| [0.5 * i as f64, 1.0, -1.0]).collect();
        stepper.torque = (0..n).map(|i| [0.0, 0.01 * i as f64, 2.0]).collect();
        // The reference: every clump in turn, the members placed by Ice::place_members.
        let mut reference = ice0.clone();
        for (k, c) in reference.clumps.iter_mut().enumerate() {
            half_kick(
                c,
                stepper.clump_force[k],
                stepper.clump_torque[k],
                settings.dt_s,
            );
            drift_and_turn(c, settings.dt_s);
        }
        reference.place_members(true);
        for threads in [1, 2, 3] {
            let team = Team::new(threads);
            let mut ice = ice0.clone();
            let mut s = Stepper::new(&settings);
            s.clump_force = stepper.clump_force.clone();
            s.clump_torque = stepper.clump_torque.clone();
            s.clumps_first_half(&mut ice, settings.dt_s, &team);
            assert!(ice == reference, "{threads} threads: first half differs");
            // Second half: gathered from the members, kicked, velocities placed.
            s.force = stepper.force.clone();
            s.torque = stepper.torque.clone();
            let mut external_j = 0.0;
            s.clumps_second_half(&mut ice, &settings, &team, &mut external_j, true);
            let mut second = reference.clone();
            for (k, c) in second.clumps.iter_mut().enumerate() {
                let mut f = scale(settings.gravity_m_s2, c.mass_kg);
                let mut t = [0.0; 3];
                for i in c.first as usize..(c.first + c.count) as usize {
                    add_to(&mut f, stepper.force[i]);
                    let arm = sub(reference.spheres.position_m[i], c.position_m);
                    add_to(&mut t, cross(arm, stepper.force[i]));
                    add_to(&mut t, stepper.torque[i]);
                }
                assert_eq!(s.clump_force[k], f, "clump {k}'s force");
                assert_eq!(s.clump_torque[k], t, "clump {k}'s torque");
                half_kick(c, f, t, settings.dt_s);
            }
            second.place_members(false);
            assert!(ice == second, "{threads} threads: second half differs");
        }
    }

    #[test]
    fn clumps_out_of_sphere_order_are_moved_in_one_chunk() {
        let mut ice = ice_with_clumps(2 * CLUMP_CHUNK);
        ice.clumps.swap(0, CLUMP_CHUNK + 1);
        let (mut f, mut t) = (
            vec![[0.0; 3]; ice.clumps.len()],
            vec![[0.0; 3]; ice.clumps.len()],
        );
        let n = ice.spheres.len();
        let chunks = clump_chunks(&mut ice, &mut f, &mut t);
        assert_eq!(chunks.len(), 1);
        assert_eq!((chunks[0].first_sphere, chunks[0].position_m.len()), (0, n));
    }
}
