//! Broad phase: candidate contact pairs from a uniform cell grid, in a fixed order.
//!
//! Cells are cubes of side ≥ the largest contact distance; every particle is sorted into its cell
//! (a counting sort, no allocation once the buffers have grown), and each sphere takes its pairs
//! with the later spheres (higher index) in its own cell and the 26 around it, sorted. So the
//! pair list comes out sorted as it is made, in parallel over fixed ranges of spheres (on the
//! stepper's `Team`, whose threads are already spinning), and everything downstream is
//! independent of how the work was shared out.

use crate::team::Team;

/// Spheres per piece of the bounding box and the cell indices shared out over the team.
const PIECE: usize = 8192;

/// Scratch buffers of the cell grid (allocated once, reused every step).
#[derive(Debug, Default, Clone)]
pub struct CellGrid {
    cell_of: Vec<usize>,
    starts: Vec<usize>,
    sorted: Vec<u32>,
    /// Each range's pairs before they are joined (kept for their room).
    parts: Vec<Vec<(u32, u32)>>,
    /// Candidate pairs (i < j), sorted.
    pub pairs: Vec<(u32, u32)>,
}

impl CellGrid {
    /// Rebuilds the candidate pairs of spheres at `positions` with radii `radii`: every pair
    /// closer than the sum of radii plus `skin` is included (on the calling thread).
    pub fn build(&mut self, positions: &[[f64; 3]], radii: &[f64], skin: f64) {
        self.build_grouped(positions, radii, skin, None, &Team::new(1));
    }

    /// [`CellGrid::build`], leaving out pairs whose `group` entries are equal and not
    /// `u32::MAX` (the spheres of one rigid clump never touch each other); from 4 096 spheres on
    /// in ranges of spheres shared out over `team` (the same pairs either way).
    pub fn build_grouped(
        &mut self,
        positions: &[[f64; 3]],
        radii: &[f64],
        skin: f64,
        group: Option<&[u32]>,
        team: &Team,
    ) {
        self.pairs.clear();
        let n = positions.len();
        if n < 2 {
            return;
        }
        // The largest radius and the bounding box, in pieces over the team.
        let pieces = positions.chunks(PIECE).zip(radii.chunks(PIECE)).collect();
        let bounds = team.run_queue(pieces, |(x, r)| {
            let rmax = r.iter().cloned().fold(0.0, f64::max);
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in x {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (rmax, lo, hi)
        });
        let (mut rmax, mut lo, mut hi) = (0.0f64, [f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for (r, l, h) in bounds {
            rmax = rmax.max(r);
            for k in 0..3 {
                lo[k] = lo[k].min(l[k]);
                hi[k] = hi[k].max(h[k]);
            }
        }
        // Cells at least the largest contact distance, and no more than ~8 per particle (a few
        // particles flung far away must not make the grid huge).
        let mut cell = (2.0 * rmax + skin).max(1e-12);
        let cells_for = |cell: f64| -> f64 {
            (0..3)
                .map(|k| ((hi[k] - lo[k]) / cell).floor() + 1.0)
                .product()
        };
        let budget = (8 * n).max(1024) as f64;
        while cells_for(cell) > budget {
            cell *= 1.25;
        }
        let dims: [usize; 3] =
            std::array::from_fn(|k| ((hi[k] - lo[k]) / cell).floor() as usize + 1);
        let ncells = dims[0] * dims[1] * dims[2];
        let coord = |p: &[f64; 3]| -> [usize; 3] {
            std::array::from_fn(|k| (((p[k] - lo[k]) / cell) as usize).min(dims[k] - 1))
        };
        let index = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        self.cell_of.resize(n, 0);
        let pieces = self
            .cell_of
            .chunks_mut(PIECE)
            .zip(positions.chunks(PIECE))
            .collect();
        team.run_queue(pieces, |(cells, x)| {
            for (c, p) in cells.iter_mut().zip(x) {
                *c = index(coord(p));
            }
        });
        self.starts.clear();
        self.starts.resize(ncells + 1, 0);
        for &c in &self.cell_of {
            self.starts[c + 1] += 1;
        }
        for c in 0..ncells {
            self.starts[c + 1] += self.starts[c];
        }
        self.sorted.clear();
        self.sorted.resize(n, 0);
        let mut fill = self.starts.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.sorted[fill[c]] = i as u32;
            fill[c] += 1;
        }
        let close = |i: usize, j: usize| {
            if let Some(g) = group {
                let (gi, gj) = (g[i], g[j]);
                if gi == gj && gi != u32::MAX {
                    return false;
                }
            }
            let (a, b) = (positions[i], positions[j]);
            let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
            let reach = radii[i] + radii[j] + skin;
            d2 <= reach * reach
        };
        // The pairs (i, j > i) of the spheres in `range`, in order: each sphere's later
        // neighbours in its own and the 26 cells around it, sorted by j. So the list comes out
        // sorted as it is made, whichever way the ranges are shared out.
        let (sorted, starts, cell_of) = (&self.sorted, &self.starts, &self.cell_of);
        let pairs_of = |range: std::ops::Range<usize>, out: &mut Vec<(u32, u32)>| {
            for i in range {
                let c = cell_of[i];
                let (x, y, z) = (
                    c % dims[0],
                    (c / dims[0]) % dims[1],
                    c / (dims[0] * dims[1]),
                );
                let first = out.len();
                for nz in z.saturating_sub(1)..(z + 2).min(dims[2]) {
                    for ny in y.saturating_sub(1)..(y + 2).min(dims[1]) {
                        let row = index([0, ny, nz]);
                        let (x0, x1) = (x.saturating_sub(1), (x + 2).min(dims[0]));
                        // Cells x0..x1 of a row are contiguous in `sorted`.
                        for &j in &sorted[starts[row + x0]..starts[row + x1]] {
                            let j = j as usize;
                            if j > i && close(i, j) {
                                out.push((i as u32, j as u32));
                            }
                        }
                    }
                }
                out[first..].sort_unstable();
            }
        };
        if n >= 4096 {
            const SPHERES_PER_TASK: usize = 2048;
            let tasks = n.div_ceil(SPHERES_PER_TASK);
            let mut parts = std::mem::take(&mut self.parts);
            parts.resize_with(tasks, Vec::new);
            let ranges = (0..tasks)
                .map(|k| k * SPHERES_PER_TASK..((k + 1) * SPHERES_PER_TASK).min(n))
                .zip(parts.drain(..))
                .collect();
            // (Each range's buffer is the last build's: no allocation once they have grown.)
            let parts = team.run_queue(ranges, |(range, mut out)| {
                out.clear();
                pairs_of(range, &mut out);
                out
            });
            team.concat(&parts, &mut self.pairs);
            self.parts = parts;
        } else {
            let mut out = std::mem::take(&mut self.pairs);
            pairs_of(0..n, &mut out);
            self.pairs = out;
        }
    }
}

/// Triangles of a rigid mesh binned on a uniform grid in the mesh's own frame (built once; the
/// mesh then only translates), so that a sphere is tested against the few triangles near it
/// instead of all of them.
#[derive(Debug, Clone, Default)]
pub struct TriangleGrid {
    lo: [f64; 3],
    cell_m: f64,
    dims: [usize; 3],
    starts: Vec<u32>,
    triangles: Vec<u32>,
}

impl TriangleGrid {
    /// Bins `triangles` (mesh frame) on cells of about `cell_m` (at least the mesh extent / 256
    /// per axis).
    pub fn new(triangles: &[[[f64; 3]; 3]], cell_m: f64) -> TriangleGrid {
        if triangles.is_empty() {
            return TriangleGrid::default();
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for t in triangles {
            for v in t {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let cell = cell_m.max(extent / 256.0).max(1e-9);
        let dims: [usize; 3] =
            std::array::from_fn(|k| ((hi[k] - lo[k]) / cell).floor() as usize + 1);
        let mut grid = TriangleGrid {
            lo,
            cell_m: cell,
            dims,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            triangles: Vec::new(),
        };
        // Two passes over each triangle's box of cells: count, then fill (CSR).
        for pass in 0..2 {
            let mut fill = grid.starts.clone();
            for (t, tri) in triangles.iter().enumerate() {
                let (a, b) = grid.cell_box(tri_box(tri));
                for z in a[2]..=b[2] {
                    for y in a[1]..=b[1] {
                        for x in a[0]..=b[0] {
                            let c = (z * dims[1] + y) * dims[0] + x;
                            if pass == 0 {
                                grid.starts[c + 1] += 1;
                            } else {
                                grid.triangles[fill[c] as usize] = t as u32;
                                fill[c] += 1;
                            }
                        }
                    }
                }
            }
            if pass == 0 {
                for c in 0..grid.starts.len() - 1 {
                    grid.starts[c + 1] += grid.starts[c];
                }
                grid.triangles = vec![0; *grid.starts.last().expect("one cell") as usize];
            }
        }
        grid
    }

    fn cell_box(&self, (lo, hi): ([f64; 3], [f64; 3])) -> ([usize; 3], [usize; 3]) {
        let c = |p: f64, k: usize| {
            (((p - self.lo[k]) / self.cell_m).floor().max(0.0) as usize).min(self.dims[k] - 1)
        };
        (
            std::array::from_fn(|k| c(lo[k], k)),
            std::array::from_fn(|k| c(hi[k], k)),
        )
    }

    /// Appends to `out` (sorted, each once) the triangles whose cells the box `lo..hi` (mesh
    /// frame) touches.
    pub fn query(&self, lo: [f64; 3], hi: [f64; 3], out: &mut Vec<u32>) {
        if self.starts.is_empty() {
            return;
        }
        for k in 0..3 {
            let top = self.lo[k] + self.dims[k] as f64 * self.cell_m;
            if hi[k] < self.lo[k] || lo[k] > top {
                return;
            }
        }
        let start = out.len();
        let (a, b) = self.cell_box((lo, hi));
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    let c = (z * self.dims[1] + y) * self.dims[0] + x;
                    let (s, e) = (self.starts[c] as usize, self.starts[c + 1] as usize);
                    out.extend_from_slice(&self.triangles[s..e]);
                }
            }
        }
        out[start..].sort_unstable();
        let mut w = start;
        for r in start..out.len() {
            if w == start || out[r] != out[w - 1] {
                out[w] = out[r];
                w += 1;
            }
        }
        out.truncate(w);
    }
}

fn tri_box(t: &[[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    (
        std::array::from_fn(|k| t[0][k].min(t[1][k]).min(t[2][k])),
        std::array::from_fn(|k| t[0][k].max(t[1][k]).max(t[2][k])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_finds_exactly_the_pairs_of_a_brute_force_search() {
        let mut x = 12345u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let positions: Vec<[f64; 3]> = (0..600)
            .map(|_| [next() * 10.0, next() * 10.0, next() * 4.0])
            .collect();
        let radii: Vec<f64> = (0..600).map(|_| 0.2 + 0.2 * next()).collect();
        let skin = 0.05;
        let mut grid = CellGrid::default();
        grid.build(&positions, &radii, skin);
        let mut brute = Vec::new();
        for i in 0..600 {
            for j in i + 1..600 {
                let d = ((positions[i][0] - positions[j][0]).powi(2)
                    + (positions[i][1] - positions[j][1]).powi(2)
                    + (positions[i][2] - positions[j][2]).powi(2))
                .sqrt();
                if d <= radii[i] + radii[j] + skin {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(!brute.is_empty());
        assert_eq!(grid.pairs, brute);
    }

    #[test]
    fn the_parallel_build_finds_exactly_the_grouped_pairs_of_a_brute_force_search() {
        // Above 4 096 spheres the pairs are gathered over ranges of spheres in parallel; spheres
        // of one group (a clump: groups of 3 consecutive spheres here, a few free) never pair.
        let n = 6000;
        let mut x = 987u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let positions: Vec<[f64; 3]> = (0..n)
            .map(|_| [next() * 12.0, next() * 12.0, next() * 3.0])
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| 0.1 + 0.15 * next()).collect();
        let group: Vec<u32> = (0..n)
            .map(|i| if i % 7 == 0 { u32::MAX } else { (i / 3) as u32 })
            .collect();
        let skin = 0.04;
        let mut grid = CellGrid::default();
        grid.build_grouped(&positions, &radii, skin, Some(&group), &Team::new(2));
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if group[i] == group[j] && group[i] != u32::MAX {
                    continue;
                }
                let d2 = (0..3)
                    .map(|k| (positions[i][k] - positions[j][k]).powi(2))
                    .sum::<f64>();
                let reach = radii[i] + radii[j] + skin;
                if d2 <= reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        assert!(brute.len() > 5000, "{} pairs", brute.len());
        assert!(
            brute
                .iter()
                .any(|&(i, j)| group[i as usize] == u32::MAX && group[j as usize] != u32::MAX)
        );
        assert_eq!(grid.pairs, brute);
    }
}
