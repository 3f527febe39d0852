//! The walls stage: which walls each sphere may touch before the next pair-list rebuild (those
//! within the skin now), made again at each rebuild or when the walls change. The wall contacts
//! themselves are each sphere's own loads (`first_half`).

use super::{CHUNK, Stepper};
use crate::particles::{Ice, Vec3};
use crate::step_common::Wall;
use crate::team::Team;
use crate::vec3::{dot, sub};

/// The pair-list rebuild and the walls that the walls' near bits were made for.
pub(super) type WallNearFor = Option<(u64, Vec<Wall>)>;

impl Stepper {
    /// Makes the walls' near bits again if the pair list was rebuilt or the walls changed since
    /// they were made.
    pub(super) fn update_wall_near(&mut self, ice: &Ice, walls: &[Wall], team: &Team) {
        let rebuilds = self.pair_list.rebuilds;
        let skin = self.pair_list.skin_m();
        if self
            .wall_near_for
            .as_ref()
            .is_some_and(|(r, w)| *r == rebuilds && w == walls)
        {
            return;
        }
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
        self.wall_near.resize(state.len(), 0);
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
        self.wall_near_for = Some((rebuilds, walls.to_vec()));
    }
}
