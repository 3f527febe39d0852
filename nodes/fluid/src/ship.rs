//! The water around the ship at one speed: the hull's double-body flow (Hess–Smith panels),
//! its wave pattern above a Froude number, the free-surface elevation of both, sampled on the
//! ship-frame grid the coupler reads, and the interpolation error of that grid against direct
//! evaluation.
//!
//! Frames: the ship frame has its origin midship on the centreline at the waterline, x forward,
//! y to port, z up; it moves with the ship at U x̂ in the earth-fixed world. Velocities are
//! given in the earth-fixed frame (the water's own velocity: zero far from the ship), so that
//! the coupler can set them directly against the ice pieces' velocities.

use std::time::Instant;

use brash_hull::{HullError, HullParams};
use brash_schemas::messages::FlowFieldNode;
use rayon::prelude::*;

use crate::body::{HullPanelling, inside_hull, wetted_hull};
use crate::flow::{FlowError, PotentialFlow};
use crate::grid::{FlowGrid, FlowSample, GridBox};
use crate::waves::{KelvinWaves, KochinTable, PointSource};

/// Errors building the flow.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ShipFlowError {
    /// The hull or its panelling.
    #[error(transparent)]
    Hull(#[from] HullError),
    /// The panel solution.
    #[error(transparent)]
    Flow(#[from] FlowError),
}

/// How the wave pattern is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveSettings {
    /// Shorter waves are left out, m. Near a source the free-wave term alone (without the
    /// local part of the Havelock source) is accurate only for waves long against the
    /// distance, so this should not fall below about half the transverse wavelength 2πU²/g.
    pub shortest_wavelength_m: f64,
    /// Largest distance from a source at which the field is evaluated, m.
    pub reach_m: f64,
    /// Only the forebody's sources (forward of midship) make waves: the bow wave system.
    /// Linear theory on a closed stern overpredicts the stern waves badly (it ignores the
    /// viscous wake that weakens them; behind the 12 m test hull at Fr 0.28 it gives amplitudes
    /// near 1 m), and the stern waves do not reach the ice at the bow.
    pub forebody_only: bool,
}

/// The ship's flow.
#[derive(Debug, Clone)]
pub struct ShipFlow {
    hull: HullParams,
    speed_m_s: f64,
    gravity_m_s2: f64,
    flow: PotentialFlow,
    waves: Option<KelvinWaves>,
    /// How far off the hull nodes are evaluated (a quarter of a panel's length), m.
    clearance_m: f64,
}

/// The grid's accuracy away from the hull and next to it.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct GridAccuracy {
    /// Cells with no grid node inside the hull within one cell.
    pub away: InterpolationError,
    /// Cells next to the hull (outside it).
    pub near: InterpolationError,
}

/// How well the grid reproduces the direct evaluation at cell centres (where trilinear
/// interpolation is worst).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct InterpolationError {
    /// Points compared.
    pub points: usize,
    /// Largest |u_grid − u| over U.
    pub max_velocity_over_speed: f64,
    /// Where it is, ship frame, m.
    pub worst_point_m: [f64; 3],
    /// Root mean square of |u_grid − u| over U.
    pub rms_velocity_over_speed: f64,
    /// Largest |ζ_grid − ζ|, m.
    pub max_elevation_m: f64,
    /// Largest |ζ|, m (for scale).
    pub peak_elevation_m: f64,
    /// Direct evaluation, s per point.
    pub direct_s_per_point: f64,
    /// Grid interpolation, s per point.
    pub grid_s_per_point: f64,
}

impl ShipFlow {
    /// The flow around `hull` at `speed_m_s`; `waves` switches the wave pattern on.
    pub fn new(
        hull: &HullParams,
        speed_m_s: f64,
        gravity_m_s2: f64,
        panels: HullPanelling,
        waves: Option<WaveSettings>,
    ) -> Result<ShipFlow, ShipFlowError> {
        let body = wetted_hull(hull, panels)?;
        let flow = PotentialFlow::solve(body, [-speed_m_s, 0.0, 0.0])?;
        let waves = waves.filter(|_| speed_m_s > 0.0).map(|w| {
            let sources = flow
                .point_sources()
                .into_iter()
                .filter(|(p, _, _)| !w.forebody_only || p[0] > 0.0)
                .map(|(position_m, flux_m3_s, length_m)| PointSource {
                    position_m,
                    flux_m3_s,
                    length_m,
                })
                .collect();
            KelvinWaves::new(
                sources,
                speed_m_s,
                gravity_m_s2,
                w.shortest_wavelength_m,
                w.reach_m,
            )
        });
        Ok(ShipFlow {
            hull: *hull,
            speed_m_s,
            gravity_m_s2,
            flow,
            waves,
            clearance_m: 0.25 * hull.length_m / panels.stations as f64,
        })
    }

    /// The panel solution.
    pub fn potential(&self) -> &PotentialFlow {
        &self.flow
    }

    /// The wave model, if on.
    pub fn waves(&self) -> Option<&KelvinWaves> {
        self.waves.as_ref()
    }

    /// Froude number U/√(gL).
    pub fn froude(&self) -> f64 {
        self.speed_m_s / (self.gravity_m_s2 * self.hull.length_m).sqrt()
    }

    /// Ship speed, m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.speed_m_s
    }

    /// Where the flow is evaluated for a grid node. Constant-strength panels make the velocity
    /// logarithmically infinite on their edges, so a node on or just off the hull (within a
    /// quarter of a panel's length, `clearance_m`) — or inside it — is evaluated at that
    /// clearance outside the side (or below the keel): the value there continues the outside
    /// flow for the interpolation in the cells the hull cuts.
    fn evaluation_point(&self, p: [f64; 3]) -> [f64; 3] {
        let h = &self.hull;
        let c = self.clearance_m;
        let x = p[0] + 0.5 * h.length_m;
        let height = h.draught_m - p[2].abs();
        if !(-c..=h.draught_m).contains(&height) || x < 0.0 || x > h.stem_x_m(height.max(0.0)) {
            return p;
        }
        let half = h.half_breadth_m(x, height.max(0.0));
        if p[1].abs() >= half + c {
            return p;
        }
        let side = if p[1] >= 0.0 { 1.0 } else { -1.0 };
        if height < 0.0 {
            // Just below the keel (or above the image's deck): move away from the bottom.
            let sign = if p[2] <= 0.0 { -1.0 } else { 1.0 };
            return [p[0], p[1], sign * (h.draught_m + c)];
        }
        [p[0], side * (half + c), p[2]]
    }

    /// Double-body part: earth-frame velocity, gradient, and the elevation of Bernoulli's
    /// (U² − |V|²)/(2g) at (x, y, 0).
    fn double_body(&self, p: [f64; 3]) -> FlowSample {
        let (v, g) = self.flow.velocity_and_gradient(p);
        let s = self.flow.velocity([p[0], p[1], 0.0]);
        let speed2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
        FlowSample {
            velocity_m_s: [v[0] + self.speed_m_s, v[1], v[2]],
            gradient_1_s: g,
            elevation_m: (self.speed_m_s.powi(2) - speed2) / (2.0 * self.gravity_m_s2),
        }
    }

    fn add_waves(&self, mut s: FlowSample, w: crate::waves::WaveSample) -> FlowSample {
        for i in 0..3 {
            s.velocity_m_s[i] += w.velocity_m_s[i];
            for j in 0..3 {
                s.gradient_1_s[i][j] += w.gradient_1_s[i][j];
            }
        }
        s.elevation_m += w.elevation_m;
        s
    }

    /// The flow at ship-frame point `p_m`, evaluated directly.
    pub fn at(&self, p_m: [f64; 3]) -> FlowSample {
        let p = self.evaluation_point(p_m);
        let s = self.double_body(p);
        match &self.waves {
            Some(w) => self.add_waves(s, w.at(p)),
            None => s,
        }
    }

    /// The flow sampled on `grid` (in parallel; the same bits for any number of threads).
    pub fn sample_grid(&self, grid: GridBox) -> FlowGrid {
        let positions = grid.positions();
        let evaluation: Vec<[f64; 3]> = positions
            .iter()
            .map(|&p| self.evaluation_point(p))
            .collect();
        let table: Option<KochinTable> = self.waves.as_ref().map(|w| {
            let xs: Vec<f64> = evaluation.iter().map(|p| p[0]).collect();
            w.table(&xs)
        });
        let nodes: Vec<FlowFieldNode> = positions
            .par_iter()
            .zip(&evaluation)
            .map(|(&p, &e)| {
                let mut s = self.double_body(e);
                if let (Some(w), Some(t)) = (&self.waves, &table) {
                    s = self.add_waves(s, w.at_station(t, e));
                }
                FlowFieldNode {
                    position_m: p,
                    velocity_m_s: s.velocity_m_s,
                    velocity_gradient_1_s: s.gradient_1_s,
                    surface_elevation_m: s.elevation_m,
                }
            })
            .collect();
        FlowGrid::new(grid, nodes)
    }

    /// The grid's interpolation error against direct evaluation at cell centres: up to
    /// `points` spread evenly over the cells away from the hull (no grid node inside it within
    /// one cell), and as many over the cells next to it (where the hull's sharp stem, stern and
    /// bilge make the flow singular, so the error there does not fall with the spacing).
    pub fn interpolation_error(&self, grid: &FlowGrid, points: usize) -> GridAccuracy {
        let b = *grid.grid();
        let [nx, ny, nz] = b.counts;
        let inside = |i: isize, j: isize, k: isize| {
            let ok = |v: isize, n: usize| v >= 0 && (v as usize) < n;
            ok(i, nx)
                && ok(j, ny)
                && ok(k, nz)
                && inside_hull(&self.hull, b.position(i as usize, j as usize, k as usize))
        };
        let (mut away, mut near) = (Vec::new(), Vec::new());
        for k in 0..nz - 1 {
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    let p = b.position(i, j, k);
                    let centre = [
                        p[0] + 0.5 * b.spacing_m[0],
                        p[1] + 0.5 * b.spacing_m[1],
                        p[2] + 0.5 * b.spacing_m[2],
                    ];
                    if inside_hull(&self.hull, centre) {
                        continue;
                    }
                    let (i, j, k) = (i as isize, j as isize, k as isize);
                    let close = (i - 1..=i + 2)
                        .any(|a| (j - 1..=j + 2).any(|c| (k - 1..=k + 2).any(|d| inside(a, c, d))));
                    if close {
                        near.push(centre)
                    } else {
                        away.push(centre)
                    }
                }
            }
        }
        GridAccuracy {
            away: self.errors_at(grid, away, points),
            near: self.errors_at(grid, near, points),
        }
    }

    fn errors_at(
        &self,
        grid: &FlowGrid,
        centres: Vec<[f64; 3]>,
        points: usize,
    ) -> InterpolationError {
        let stride = centres.len().div_ceil(points.max(1)).max(1);
        let chosen: Vec<[f64; 3]> = centres.into_iter().step_by(stride).collect();
        let t0 = Instant::now();
        let direct: Vec<FlowSample> = chosen.iter().map(|&p| self.at(p)).collect();
        let direct_s = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let interpolated: Vec<FlowSample> = chosen.iter().map(|&p| grid.sample(p)).collect();
        let grid_s = t0.elapsed().as_secs_f64();
        let mut e = InterpolationError {
            points: chosen.len(),
            direct_s_per_point: direct_s / chosen.len().max(1) as f64,
            grid_s_per_point: grid_s / chosen.len().max(1) as f64,
            ..Default::default()
        };
        let mut sum2 = 0.0;
        for ((d, g), p) in direct.iter().zip(&interpolated).zip(&chosen) {
            let dv: f64 = (0..3)
                .map(|i| (d.velocity_m_s[i] - g.velocity_m_s[i]).powi(2))
                .sum::<f64>()
                .sqrt()
                / self.speed_m_s.max(f64::MIN_POSITIVE);
            if dv > e.max_velocity_over_speed {
                e.max_velocity_over_speed = dv;
                e.worst_point_m = *p;
            }
            sum2 += dv * dv;
            e.max_elevation_m = e.max_elevation_m.max((d.elevation_m - g.elevation_m).abs());
            e.peak_elevation_m = e.peak_elevation_m.max(d.elevation_m.abs());
        }
        e.rms_velocity_over_speed = (sum2 / e.points.max(1) as f64).sqrt();
        e
    }
}
