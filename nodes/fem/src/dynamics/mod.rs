//! Dynamic response of the structure to a load history (paper §5.2): M ü + C u̇ + K u = B F(t).
//!
//! The load is a set of fixed spatial patterns (the columns of B: one per ice-load panel and
//! component, mapped onto the nodes once) scaled by the recorded history F(t); the outputs are
//! fixed linear functionals of the displacement (hot-spot stresses, displacements), y = H u.
//! That structure lets each method work in the smallest space it can:
//!
//! * [`direct::Newmark`] — direct integration, average acceleration (β = ¼, γ = ½), the effective
//!   stiffness factored once; the reference the others are measured against;
//! * [`history::ModalResponse`] — modal superposition on the lowest modes ([`lanczos`]), each
//!   modal equation by the same Newmark rule, plus the static correction of the modes left out
//!   (mode acceleration: y = H K⁻¹ B F − Σ ψᵢ Γᵢ F / ωᵢ²), all precomputed so that a step costs
//!   O(modes × (loads + outputs)) whatever the mesh size;
//! * [`history::QuasiStatic`] — influence coefficients y = H K⁻¹ B F, where the dynamics do not
//!   matter;
//! * [`impulse::ImpulseResponse`] — direct Newmark's own answer as a convolution: the lowest
//!   modes by the scheme, every other mode through the scheme's residual impulse response,
//!   computed once by reciprocity with one right-hand side per output;
//! * [`stream::StreamingResponse`] — any of them sample by sample, as the FEM node receives
//!   its load (the whole-history functions above run it).
//!
//! Damping is Rayleigh's, C = a M + b K ([`Rayleigh`]), diagonal in the modes.

pub mod direct;
mod disk_cache;
pub mod history;
pub mod impulse;
pub mod lanczos;
pub mod mode_cache;
pub mod ritz;
pub mod stream;

use crate::sparse::Pattern;

/// Rayleigh damping C = a M + b K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rayleigh {
    /// Mass coefficient a, 1/s.
    pub mass_per_s: f64,
    /// Stiffness coefficient b, s.
    pub stiffness_s: f64,
}

impl Rayleigh {
    /// No damping.
    pub const NONE: Rayleigh = Rayleigh {
        mass_per_s: 0.0,
        stiffness_s: 0.0,
    };

    /// The coefficients giving damping ratio `zeta` at the two angular frequencies `w1`, `w2`
    /// (rad/s): ζ(ω) = a/(2ω) + bω/2.
    pub fn from_two_frequencies(zeta: f64, w1: f64, w2: f64) -> Rayleigh {
        Rayleigh {
            mass_per_s: 2.0 * zeta * w1 * w2 / (w1 + w2),
            stiffness_s: 2.0 * zeta / (w1 + w2),
        }
    }

    /// The damping ratio at angular frequency `w` (rad/s).
    pub fn ratio_at(&self, w: f64) -> f64 {
        self.mass_per_s / (2.0 * w) + self.stiffness_s * w / 2.0
    }
}

/// The linear structure: stiffness and mass on one pattern (free degrees of freedom), damping.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    /// The pattern of K and M.
    pub pattern: Pattern,
    /// Stiffness values, N/m (N·m/rad on rotations).
    pub stiffness: Vec<f64>,
    /// Mass values, kg (kg·m² on rotations).
    pub mass: Vec<f64>,
    /// Damping.
    pub damping: Rayleigh,
}

/// A sparse vector: (index, value) pairs.
pub type SparseVector = Vec<(usize, f64)>;

/// Load patterns: column j of B is the nodal load vector (on the free degrees of freedom) of a
/// unit value of load component j.
#[derive(Debug, Clone, Default)]
pub struct LoadBasis {
    /// The columns of B.
    pub columns: Vec<SparseVector>,
}

impl LoadBasis {
    /// f = B F (added into `f`, which the caller has cleared).
    pub fn apply(&self, amplitudes: &[f64], f: &mut [f64]) {
        for (col, &a) in self.columns.iter().zip(amplitudes) {
            if a != 0.0 {
                for &(i, v) in col {
                    f[i] += v * a;
                }
            }
        }
    }

    /// Number of load components.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
}

/// Outputs: row k of H gives output k = H_k · u (u on the free degrees of freedom).
#[derive(Debug, Clone, Default)]
pub struct OutputMap {
    /// The rows of H.
    pub rows: Vec<SparseVector>,
}

impl OutputMap {
    /// y = H u.
    pub fn apply(&self, u: &[f64], y: &mut [f64]) {
        for (row, out) in self.rows.iter().zip(y.iter_mut()) {
            *out = row.iter().map(|&(i, v)| v * u[i]).sum();
        }
    }

    /// Number of outputs.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

/// A load history sampled at a fixed step: `values[n]` holds the load amplitudes F at t = n Δt.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadHistory {
    /// The step, s.
    pub dt_s: f64,
    /// Amplitudes per sample (one per load component).
    pub values: Vec<Vec<f64>>,
}
