//! Broad phase: candidate contact pairs from a uniform cell grid, in a fixed order.
//!
//! Cells are cubes of side ≥ the largest contact distance; every particle is sorted into its cell
//! (a counting sort, no allocation once the buffers have grown), and pairs are taken from each
//! cell and its 13 "forward" neighbours, so each pair appears once. The pair list is sorted, so
//! everything downstream is independent of how the grid was traversed.

/// Scratch buffers of the cell grid (allocated once, reused every step).
#[derive(Debug, Default, Clone)]
pub struct CellGrid {
    cell_of: Vec<usize>,
    starts: Vec<usize>,
    sorted: Vec<u32>,
    /// Candidate pairs (i < j), sorted.
    pub pairs: Vec<(u32, u32)>,
}

const FORWARD: [(i64, i64, i64); 13] = [
    (1, 0, 0),
    (-1, 1, 0),
    (0, 1, 0),
    (1, 1, 0),
    (-1, -1, 1),
    (0, -1, 1),
    (1, -1, 1),
    (-1, 0, 1),
    (0, 0, 1),
    (1, 0, 1),
    (-1, 1, 1),
    (0, 1, 1),
    (1, 1, 1),
];

impl CellGrid {
    /// Rebuilds the candidate pairs of spheres at `positions` with radii `radii`: every pair
    /// closer than the sum of radii plus `skin` is included.
    pub fn build(&mut self, positions: &[[f64; 3]], radii: &[f64], skin: f64) {
        self.pairs.clear();
        let n = positions.len();
        if n < 2 {
            return;
        }
        let rmax = radii.iter().cloned().fold(0.0, f64::max);
        let cell = (2.0 * rmax + skin).max(1e-12);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let dims: [usize; 3] =
            std::array::from_fn(|k| (((hi[k] - lo[k]) / cell).floor() as usize + 1).min(1 << 20));
        let ncells = dims[0] * dims[1] * dims[2];
        let coord = |p: &[f64; 3]| -> [usize; 3] {
            std::array::from_fn(|k| (((p[k] - lo[k]) / cell) as usize).min(dims[k] - 1))
        };
        let index = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        self.cell_of.clear();
        self.cell_of
            .extend(positions.iter().map(|p| index(coord(p))));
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
        let close = |i: u32, j: u32| {
            let (a, b) = (positions[i as usize], positions[j as usize]);
            let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
            let reach = radii[i as usize] + radii[j as usize] + skin;
            d2 <= reach * reach
        };
        for z in 0..dims[2] {
            for y in 0..dims[1] {
                for x in 0..dims[0] {
                    let c = index([x, y, z]);
                    let here = &self.sorted[self.starts[c]..self.starts[c + 1]];
                    for (a, &i) in here.iter().enumerate() {
                        for &j in &here[a + 1..] {
                            if close(i, j) {
                                self.pairs.push((i.min(j), i.max(j)));
                            }
                        }
                    }
                    for (dx, dy, dz) in FORWARD {
                        let (nx, ny, nz) = (x as i64 + dx, y as i64 + dy, z as i64 + dz);
                        if nx < 0
                            || ny < 0
                            || nz < 0
                            || nx >= dims[0] as i64
                            || ny >= dims[1] as i64
                            || nz >= dims[2] as i64
                        {
                            continue;
                        }
                        let d = index([nx as usize, ny as usize, nz as usize]);
                        let there = &self.sorted[self.starts[d]..self.starts[d + 1]];
                        for &i in here {
                            for &j in there {
                                if close(i, j) {
                                    self.pairs.push((i.min(j), i.max(j)));
                                }
                            }
                        }
                    }
                }
            }
        }
        self.pairs.sort_unstable();
    }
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
}
