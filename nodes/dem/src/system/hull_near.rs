//! The hull's near list: the spheres that may touch the hull before the list goes stale, each
//! with the triangles it may touch (a Verlet list for the sphere–hull contacts).
//!
//! Built from the hull's triangle grid with every sphere's box grown by a margin, and kept only
//! where a triangle's closest point lies within the sphere's radius plus the margin. It stays
//! valid while no sphere can have moved, relative to the hull, more than the margin since the
//! build — the sphere's displacement bounded by the pair list's bound at the build plus its
//! bound now (the pair list holds the positions of its own build), the hull's by its
//! translation — and as long as the pair list has not been rebuilt (spheres added, removed or
//! far moved). Every triangle left out is then still farther than the radius: the contacts
//! found from the list are exactly those a search of the whole grid finds, in the same order
//! (each sphere's triangles are kept sorted), so the hull stage gives the same bits either way
//! — and tests a few triangles per sphere near the hull instead of querying the grid for every
//! sphere of the window every step.

use super::moving_mesh::MovingMesh;
use crate::mesh_contact::closest_point_on_triangle;
use crate::particles::{Spheres, Vec3};
use crate::team::Team;
use crate::vec3::{dot, sub};

/// Spheres per work item of the list's build on the team.
const BUILD_CHUNK: usize = 2048;

/// One work item's part of a build: its listed spheres, how many triangles each keeps, and
/// those triangles (kept between builds, as is its scratch).
#[derive(Debug, Default)]
struct BuildPart {
    spheres: Vec<u32>,
    counts: Vec<u32>,
    triangles: Vec<u32>,
    /// The grid's candidates of one sphere.
    scratch: Vec<u32>,
}

/// The spheres near the hull and their candidate triangles (CSR), and what the list's validity
/// is measured from.
#[derive(Debug, Default)]
pub(super) struct HullNearList {
    /// Spheres that may touch the hull, ascending.
    pub spheres: Vec<u32>,
    /// Start of each listed sphere's triangles in [`HullNearList::triangles`] (one more entry
    /// than spheres).
    pub starts: Vec<u32>,
    /// Candidate triangles of each listed sphere, ascending per sphere.
    pub triangles: Vec<u32>,
    /// Margin the list was built with, m.
    margin_m: f64,
    /// Pair-list rebuilds when the list was built (`None`: never built).
    pair_rebuilds: Option<u64>,
    /// The pair list's displacement bound at the build, m.
    sphere_bound_at_build_m: f64,
    /// The hull's displacement at the build, m.
    hull_at_build_m: Vec3,
    /// Spheres and triangles at the build.
    counts: (usize, usize),
    /// Builds so far.
    pub builds: u64,
    /// The build's parts, one per chunk of [`BUILD_CHUNK`] spheres.
    parts: Vec<BuildPart>,
}

impl HullNearList {
    /// Whether the list still holds every sphere–triangle pair that can touch: the pair list
    /// not rebuilt since (`pair_rebuilds`), the same spheres and triangles, and the spheres'
    /// displacement bound now (`sphere_bound_m`) plus the one at the build plus the hull's
    /// translation since within the margin.
    pub fn is_valid(
        &self,
        pair_rebuilds: u64,
        sphere_bound_m: f64,
        spheres: usize,
        mesh: &MovingMesh,
    ) -> bool {
        if self.pair_rebuilds != Some(pair_rebuilds)
            || self.counts != (spheres, mesh.triangles.len())
        {
            return false;
        }
        let d = sub(mesh.displacement_m, self.hull_at_build_m);
        let hull_m = dot(d, d).sqrt();
        sphere_bound_m + self.sphere_bound_at_build_m + hull_m <= self.margin_m
    }

    /// Builds the list for spheres `s` and `mesh` with `margin_m` (kinematic spheres left out:
    /// the hull stage skips them), in fixed chunks of spheres on `team`, put together in
    /// sphere order: the same list for any thread count.
    pub fn build(
        &mut self,
        s: &Spheres,
        mesh: &MovingMesh,
        margin_m: f64,
        (pair_rebuilds, sphere_bound_m): (u64, f64),
        team: &Team,
    ) {
        let n = s.len();
        let chunks = n.div_ceil(BUILD_CHUNK);
        if self.parts.len() < chunks {
            self.parts.resize_with(chunks, BuildPart::default);
        }
        let work: Vec<(usize, &mut BuildPart)> =
            self.parts[..chunks].iter_mut().enumerate().collect();
        team.run_queue(work, |(c, part)| {
            part.spheres.clear();
            part.counts.clear();
            part.triangles.clear();
            for i in c * BUILD_CHUNK..n.min((c + 1) * BUILD_CHUNK) {
                if s.kinematic[i] {
                    continue;
                }
                let (centre, r) = (s.position_m[i], s.radius_m[i]);
                let reach = r + margin_m;
                part.scratch.clear();
                mesh.candidates(centre, reach, &mut part.scratch);
                let before = part.triangles.len();
                for &k in &part.scratch {
                    let t = &mesh.triangles[k as usize];
                    let (q, _) = closest_point_on_triangle(centre, t[0], t[1], t[2]);
                    let d = sub(centre, q);
                    if dot(d, d) < reach * reach {
                        part.triangles.push(k);
                    }
                }
                if part.triangles.len() > before {
                    part.spheres.push(i as u32);
                    part.counts.push((part.triangles.len() - before) as u32);
                }
            }
        });
        self.spheres.clear();
        self.triangles.clear();
        self.starts.clear();
        self.starts.push(0);
        for part in &self.parts[..chunks] {
            self.spheres.extend_from_slice(&part.spheres);
            self.triangles.extend_from_slice(&part.triangles);
            let mut end = *self.starts.last().expect("starts begins with 0");
            for &count in &part.counts {
                end += count;
                self.starts.push(end);
            }
        }
        self.margin_m = margin_m;
        self.pair_rebuilds = Some(pair_rebuilds);
        self.sphere_bound_at_build_m = sphere_bound_m;
        self.hull_at_build_m = mesh.displacement_m;
        self.counts = (n, mesh.triangles.len());
        self.builds += 1;
    }

    /// The candidate triangles of the `k`-th listed sphere.
    pub fn triangles_of(&self, k: usize) -> &[u32] {
        &self.triangles[self.starts[k] as usize..self.starts[k + 1] as usize]
    }
}
