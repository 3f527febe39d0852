//! The flow sampled on a regular grid in the ship frame and read back by trilinear
//! interpolation: how the fluid node hands the flow to the coupler (one `flow_field` message of
//! [`FlowFieldNode`]s, x varying fastest, then y, then z).

use brash_schemas::messages::FlowFieldNode;

/// The water at one point: velocity (earth-fixed frame: zero far from the ship), its gradient
/// and the free-surface elevation above the point's (x, y).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlowSample {
    /// Water velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// ∂u_i/∂x_j, 1/s.
    pub gradient_1_s: [[f64; 3]; 3],
    /// Free-surface elevation above z = 0, m.
    pub elevation_m: f64,
}

/// A box in the ship frame and the grid spacing in it, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridBox {
    /// Lowest corner, m.
    pub min_m: [f64; 3],
    /// Number of nodes along x, y, z (each ≥ 2).
    pub counts: [usize; 3],
    /// Spacing, m.
    pub spacing_m: [f64; 3],
}

impl GridBox {
    /// The nodes' positions, x fastest.
    pub fn positions(&self) -> Vec<[f64; 3]> {
        let [nx, ny, nz] = self.counts;
        let mut out = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    out.push(self.position(i, j, k));
                }
            }
        }
        out
    }

    /// Position of node (i, j, k), m.
    pub fn position(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        [
            self.min_m[0] + i as f64 * self.spacing_m[0],
            self.min_m[1] + j as f64 * self.spacing_m[1],
            self.min_m[2] + k as f64 * self.spacing_m[2],
        ]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }

    /// Whether it has no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A `flow_field` message that is not a regular grid.
#[derive(Debug, Clone, thiserror::Error)]
#[error("flow_field: {0}")]
pub struct GridError(pub String);

/// A sampled flow with its interpolation.
#[derive(Debug, Clone)]
pub struct FlowGrid {
    grid: GridBox,
    nodes: Vec<FlowFieldNode>,
}

impl FlowGrid {
    /// A grid of `nodes` at the positions of `grid` (x fastest).
    pub fn new(grid: GridBox, nodes: Vec<FlowFieldNode>) -> FlowGrid {
        assert_eq!(grid.len(), nodes.len(), "one node per grid point");
        FlowGrid { grid, nodes }
    }

    /// The grid of a received `flow_field` message: its box recovered from the positions,
    /// which must be a complete regular grid in x-fastest order.
    pub fn from_nodes(nodes: Vec<FlowFieldNode>) -> Result<FlowGrid, GridError> {
        if nodes.len() < 8 {
            return Err(GridError(format!(
                "{} nodes; a grid needs at least 2 × 2 × 2",
                nodes.len()
            )));
        }
        let first = nodes[0].position_m;
        let count_along = |axis: usize, stride: usize| {
            let mut n = 1;
            while n * stride < nodes.len()
                && nodes[n * stride].position_m[axis] > nodes[(n - 1) * stride].position_m[axis]
            {
                n += 1;
            }
            n
        };
        let nx = count_along(0, 1);
        let ny = count_along(1, nx);
        let nz = nodes.len() / (nx * ny).max(1);
        if nx < 2 || ny < 2 || nz < 2 || nx * ny * nz != nodes.len() {
            return Err(GridError(format!(
                "{} nodes do not form an x-fastest regular grid (found {nx} × {ny} × {nz})",
                nodes.len()
            )));
        }
        let spacing = [
            nodes[1].position_m[0] - first[0],
            nodes[nx].position_m[1] - first[1],
            nodes[nx * ny].position_m[2] - first[2],
        ];
        let grid = GridBox {
            min_m: first,
            counts: [nx, ny, nz],
            spacing_m: spacing,
        };
        for (index, n) in nodes.iter().enumerate() {
            let (i, j, k) = (index % nx, (index / nx) % ny, index / (nx * ny));
            let expected = grid.position(i, j, k);
            let off = (0..3)
                .map(|d| (n.position_m[d] - expected[d]).abs() / spacing[d])
                .fold(0.0, f64::max);
            if off > 1e-6 {
                return Err(GridError(format!(
                    "node {index} at {:?} is off the regular grid (expected {expected:?})",
                    n.position_m
                )));
            }
        }
        Ok(FlowGrid { grid, nodes })
    }

    /// The box.
    pub fn grid(&self) -> &GridBox {
        &self.grid
    }

    /// The nodes (the `flow_field` message).
    pub fn nodes(&self) -> &[FlowFieldNode] {
        &self.nodes
    }

    /// The flow at ship-frame point `p_m`: trilinear in the box, the nearest level above or
    /// below it, water at rest (and a flat surface) outside it in x or y.
    pub fn sample(&self, p_m: [f64; 3]) -> FlowSample {
        let g = &self.grid;
        let mut index = [0usize; 3];
        let mut frac = [0.0; 3];
        for d in 0..3 {
            let s = (p_m[d] - g.min_m[d]) / g.spacing_m[d];
            let last = (g.counts[d] - 1) as f64;
            let s = if d == 2 {
                s.clamp(0.0, last)
            } else if !(0.0..=last).contains(&s) {
                return FlowSample::default();
            } else {
                s
            };
            let i = (s.floor() as usize).min(g.counts[d] - 2);
            index[d] = i;
            frac[d] = s - i as f64;
        }
        let [nx, ny, _] = g.counts;
        let mut out = FlowSample::default();
        for corner in 0..8 {
            let (a, b, c) = (corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
            let w = (if a == 1 { frac[0] } else { 1.0 - frac[0] })
                * (if b == 1 { frac[1] } else { 1.0 - frac[1] })
                * (if c == 1 { frac[2] } else { 1.0 - frac[2] });
            if w == 0.0 {
                continue;
            }
            let n = &self.nodes[(index[0] + a) + nx * ((index[1] + b) + ny * (index[2] + c))];
            for i in 0..3 {
                out.velocity_m_s[i] += w * n.velocity_m_s[i];
                for j in 0..3 {
                    out.gradient_1_s[i][j] += w * n.velocity_gradient_1_s[i][j];
                }
            }
            out.elevation_m += w * n.surface_elevation_m;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(p: [f64; 3]) -> FlowFieldNode {
        FlowFieldNode {
            position_m: p,
            velocity_m_s: [1.0 + 2.0 * p[0], -p[1] + 0.5 * p[2], 3.0 * p[2]],
            velocity_gradient_1_s: [[2.0, 0.0, 0.0], [0.0, -1.0, 0.5], [0.0, 0.0, 3.0]],
            surface_elevation_m: 0.1 * p[0] - 0.2 * p[1],
        }
    }

    #[test]
    fn a_linear_field_is_interpolated_exactly_and_the_grid_recovered() {
        let b = GridBox {
            min_m: [-3.0, -2.0, -1.5],
            counts: [7, 5, 4],
            spacing_m: [1.0, 1.0, 0.5],
        };
        let nodes: Vec<_> = b.positions().into_iter().map(linear).collect();
        let g = FlowGrid::from_nodes(nodes).unwrap();
        assert_eq!(g.grid(), &b);
        let p = [0.37, -1.21, -0.66];
        let s = g.sample(p);
        let e = linear(p);
        for i in 0..3 {
            assert!((s.velocity_m_s[i] - e.velocity_m_s[i]).abs() < 1e-12);
        }
        assert!((s.elevation_m - e.surface_elevation_m).abs() < 1e-12);
        // Outside in x: water at rest.
        assert_eq!(g.sample([10.0, 0.0, 0.0]), FlowSample::default());
        // A broken grid is named.
        let mut nodes = g.nodes().to_vec();
        nodes[9].position_m[1] += 0.3;
        let err = FlowGrid::from_nodes(nodes).unwrap_err().to_string();
        assert!(err.contains("node 9"), "{err}");
    }
}
