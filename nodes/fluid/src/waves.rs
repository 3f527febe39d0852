//! The ship's steady wave pattern from its sources (Kelvin waves, linear theory).
//!
//! In the ship frame the water streams past at −U x̂. A point source of volume flux m at depth
//! f makes, downstream of it, the free-wave potential (the residue part of the Havelock source
//! under the radiation condition; the Lagally force of this field on the sources is exactly
//! Michell's wave resistance, which `tests/potential_flow.rs` checks)
//!
//! φ_w(x, y, z) = (m/π) ∫_{−θ_max}^{θ_max} κ e^{κ(z − f)} sin(κ ϖ) dθ,
//! κ = k₀ sec²θ, k₀ = g/U², ϖ = (x − x_s) cos θ + (y − y_s) sin θ,
//!
//! zero upstream (x > x_s) and half of it at x = x_s (a source standing for a panel is spread
//! over the panel's length, [`PointSource::length_m`]). The elevation is ζ = (U/g) ∂φ_w/∂x at
//! z = 0 (linearised Bernoulli), the orbital velocity ∇φ_w. Waves shorter than the
//! `shortest_wavelength_m` of the model (κ > 2π/λ_min) are left out: they are far shorter than
//! the ice pieces and the grid; the angular spectrum is tapered (cos²) over its outer tenth so
//! that the cut does not ring. A double body's panel sources ([`crate::flow`]) feed this, so the
//! waves are those of the hull's own displacement flow.
//!
//! Above the surface (z > 0) the field is taken at z = 0.
//!
//! For many points the Kochin sum K(θ) = Σ m e^{−κf} e^{−iκ(x_s cos θ + y_s sin θ)} over the
//! sources upstream of a point is shared by all points with the same x ([`KochinTable`]).

#![allow(clippy::needless_range_loop)] // vector components and θ nodes indexed together

use std::f64::consts::PI;

use rayon::prelude::*;

/// A source: position (ship frame, z < 0), volume flux, and the length along x it stands for
/// (a panel's extent; 0 for a point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSource {
    /// Position, m.
    pub position_m: [f64; 3],
    /// Volume flux, m³/s.
    pub flux_m3_s: f64,
    /// Extent along x, m: the flux is spread evenly over it, so a point at x sees the part of
    /// it upstream — a ramp from 0 to 1 across the extent instead of a step (which would make
    /// the field jump at every panel's station).
    pub length_m: f64,
}

impl PointSource {
    /// The fraction of the source upstream of x (½ at its own station).
    pub fn upstream_fraction(&self, x_m: f64) -> f64 {
        let d = self.position_m[0] - x_m;
        if self.length_m > 0.0 {
            (0.5 + d / self.length_m).clamp(0.0, 1.0)
        } else if d > 0.0 {
            1.0
        } else if d == 0.0 {
            0.5
        } else {
            0.0
        }
    }

    fn downstream_end_m(&self) -> f64 {
        self.position_m[0] - 0.5 * self.length_m
    }
}

/// Elevation, velocity and velocity gradient of the waves at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WaveSample {
    /// Free-surface elevation at (x, y), m.
    pub elevation_m: f64,
    /// Orbital velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// ∂u_i/∂x_j, 1/s.
    pub gradient_1_s: [[f64; 3]; 3],
}

/// The wave model of a set of sources at one speed.
#[derive(Debug, Clone)]
pub struct KelvinWaves {
    speed_m_s: f64,
    gravity_m_s2: f64,
    /// Quadrature in θ: κ, cos θ, sin θ, weight (taper included).
    nodes: Vec<[f64; 4]>,
    /// Sources, sorted by x from the bow aft.
    sources: Vec<PointSource>,
}

/// The Kochin sums at a set of x stations (descending), one vector over the θ nodes each.
#[derive(Debug, Clone)]
pub struct KochinTable {
    stations_m: Vec<f64>,
    sums: Vec<Vec<(f64, f64)>>,
}

impl KelvinWaves {
    /// The waves of `sources` at `speed_m_s`. `shortest_wavelength_m` cuts the spectrum;
    /// `reach_m` is the largest distance from a source at which the field will be evaluated
    /// (it sets the θ resolution: 8 nodes per 2π of phase at that distance).
    pub fn new(
        sources: Vec<PointSource>,
        speed_m_s: f64,
        gravity_m_s2: f64,
        shortest_wavelength_m: f64,
        reach_m: f64,
    ) -> KelvinWaves {
        let k0 = gravity_m_s2 / (speed_m_s * speed_m_s);
        let k_max = 2.0 * PI / shortest_wavelength_m;
        let mut sources = sources;
        sources.sort_by(|a, b| b.downstream_end_m().total_cmp(&a.downstream_end_m()));
        let mut nodes = Vec::new();
        if k_max > k0 {
            let theta_max = (k0 / k_max).sqrt().acos();
            let sec2 = k_max / k0;
            let spread = 2.0 * theta_max * k0 * reach_m * sec2 * (2.0 * theta_max.tan() + 1.0);
            let count = ((8.0 / (2.0 * PI) * spread).ceil() as usize).clamp(64, 400_000);
            let h = 2.0 * theta_max / count as f64;
            for k in 0..count {
                let theta = -theta_max + (k as f64 + 0.5) * h;
                let edge = (theta_max - theta.abs()) / (0.1 * theta_max);
                let taper = if edge >= 1.0 {
                    1.0
                } else {
                    (0.5 * PI * edge).sin().powi(2)
                };
                let (s, c) = theta.sin_cos();
                nodes.push([k0 / (c * c), c, s, h * taper]);
            }
        }
        KelvinWaves {
            speed_m_s,
            gravity_m_s2,
            nodes,
            sources,
        }
    }

    /// Number of θ nodes (0: every wave is shorter than the cut, no waves).
    pub fn quadrature_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Transverse wavelength 2πU²/g, m.
    pub fn transverse_wavelength_m(&self) -> f64 {
        2.0 * PI * self.speed_m_s.powi(2) / self.gravity_m_s2
    }

    /// The Kochin sum of the sources upstream of x, each by its upstream fraction.
    fn kochin_at(&self, x_m: f64) -> Vec<(f64, f64)> {
        let mut sum = vec![(0.0, 0.0); self.nodes.len()];
        for s in &self.sources {
            let w = s.upstream_fraction(x_m);
            if w > 0.0 {
                add_source(&self.nodes, &mut sum, s, w);
            }
        }
        sum
    }

    /// Kochin sums at stations `x_m` (any order; evaluated aft from the bow, each source added
    /// once).
    pub fn table(&self, x_m: &[f64]) -> KochinTable {
        let mut stations: Vec<f64> = x_m.to_vec();
        stations.sort_by(|a, b| b.total_cmp(a));
        stations.dedup();
        let mut sums = Vec::with_capacity(stations.len());
        let mut running = vec![(0.0, 0.0); self.nodes.len()];
        let mut next = 0;
        for &x in &stations {
            // Sources wholly upstream of x join the running sum (sorted by their downstream
            // end); the rest are added by their fraction.
            while next < self.sources.len()
                && self.sources[next].downstream_end_m() >= x
                && self.sources[next].upstream_fraction(x) == 1.0
            {
                add_source(&self.nodes, &mut running, &self.sources[next], 1.0);
                next += 1;
            }
            let mut at = running.clone();
            for s in &self.sources[next..] {
                let w = s.upstream_fraction(x);
                if w > 0.0 {
                    add_source(&self.nodes, &mut at, s, w);
                }
            }
            sums.push(at);
        }
        KochinTable {
            stations_m: stations,
            sums,
        }
    }

    /// The waves at `p_m` (ship frame), summing the sources directly.
    pub fn at(&self, p_m: [f64; 3]) -> WaveSample {
        let k = self.kochin_at(p_m[0]);
        self.sample(&k, p_m)
    }

    /// The waves at `p_m` with the Kochin sums of its station from `table` (p's x must be one
    /// of the table's stations).
    pub fn at_station(&self, table: &KochinTable, p_m: [f64; 3]) -> WaveSample {
        let i = table
            .stations_m
            .binary_search_by(|x| p_m[0].total_cmp(x))
            .expect("the point's x is a station of the table");
        self.sample(&table.sums[i], p_m)
    }

    /// Many points with one table, in parallel.
    pub fn at_points(&self, table: &KochinTable, points: &[[f64; 3]]) -> Vec<WaveSample> {
        points
            .par_iter()
            .map(|&p| self.at_station(table, p))
            .collect()
    }

    fn sample(&self, kochin: &[(f64, f64)], p_m: [f64; 3]) -> WaveSample {
        let z = p_m[2].min(0.0);
        let (mut u, mut g) = ([0.0; 3], [[0.0; 3]; 3]);
        let mut u_surface = 0.0;
        for (node, &(kr, ki)) in self.nodes.iter().zip(kochin) {
            let [kappa, c, s, w] = *node;
            let (sn, cs) = (kappa * (p_m[0] * c + p_m[1] * s)).sin_cos();
            // e^{iκϖ} K = C + i S.
            let re = cs * kr - sn * ki;
            let im = cs * ki + sn * kr;
            let k2 = w * kappa * kappa;
            let e = (kappa * z).exp();
            u_surface += k2 * c * re;
            let (a2, a3) = (k2 * e, k2 * e * kappa);
            u[0] += a2 * c * re;
            u[1] += a2 * s * re;
            u[2] += a2 * im;
            g[0][0] -= a3 * c * c * im;
            g[0][1] -= a3 * c * s * im;
            g[0][2] += a3 * c * re;
            g[1][1] -= a3 * s * s * im;
            g[1][2] += a3 * s * re;
            g[2][2] += a3 * im;
        }
        g[1][0] = g[0][1];
        g[2][0] = g[0][2];
        g[2][1] = g[1][2];
        let f = 1.0 / PI;
        for i in 0..3 {
            u[i] *= f;
            for j in 0..3 {
                g[i][j] *= f;
            }
        }
        WaveSample {
            elevation_m: self.speed_m_s / self.gravity_m_s2 * u_surface * f,
            velocity_m_s: u,
            gradient_1_s: g,
        }
    }
}

/// Adds w m e^{−κf} e^{−iκ(x_s cos θ + y_s sin θ)} to every θ node's sum.
fn add_source(nodes: &[[f64; 4]], sum: &mut [(f64, f64)], s: &PointSource, w: f64) {
    let [x, y, z] = s.position_m;
    for (node, acc) in nodes.iter().zip(sum.iter_mut()) {
        let [kappa, c, sn, _] = *node;
        let a = w * s.flux_m3_s * (kappa * z.min(0.0)).exp();
        let (si, co) = (kappa * (x * c + y * sn)).sin_cos();
        acc.0 += a * co;
        acc.1 -= a * si;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_waves_upstream_and_the_table_matches_the_direct_sum() {
        let sources = vec![
            PointSource {
                position_m: [5.0, 1.0, -2.0],
                flux_m3_s: 3.0,
                length_m: 0.0,
            },
            PointSource {
                position_m: [-5.0, -1.0, -2.0],
                flux_m3_s: -3.0,
                length_m: 0.5,
            },
        ];
        let waves = KelvinWaves::new(sources, 5.0, 9.81, 1.0, 60.0);
        let ahead = waves.at([6.0, 0.0, -0.5]);
        assert_eq!(ahead.elevation_m, 0.0);
        let points = [[-20.0, 3.0, -0.5], [0.0, -7.0, 0.0], [-5.0, 2.0, -1.0]];
        let table = waves.table(&points.map(|p| p[0]));
        for p in points {
            let (a, b) = (waves.at(p), waves.at_station(&table, p));
            assert!((a.elevation_m - b.elevation_m).abs() < 1e-12);
            let trace = a.gradient_1_s[0][0] + a.gradient_1_s[1][1] + a.gradient_1_s[2][2];
            assert!(trace.abs() < 1e-9 * a.gradient_1_s[0][0].abs().max(1.0));
        }
    }
}
