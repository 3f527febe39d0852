//! The direct scheme's own impulse response: direct Newmark's answer without stepping the full
//! structure at every sample.
//!
//! Direct Newmark (or generalized-α) applied to M ü + C u̇ + K u = B F(t) with a fixed step is a
//! linear, time-invariant recursion. Its hot-spot outputs are therefore a discrete convolution of
//! the load history with the scheme's impulse response, y_n = Σ_k h_k F_{n−k}, where h_k
//! (outputs × load patterns) is what a unit load sample of each pattern gives k steps later.
//! Nothing is approximated in that statement; what makes it cheap is splitting the response in
//! two, exactly, along the structure's modes (C = a M + b K is diagonal in them, so the scheme
//! decouples mode by mode):
//!
//! * the **kept modes** (the lowest, which ring longest) are integrated as modal equations by the
//!   same scheme — a few hundred scalar recursions per sample;
//! * **everything else** — every mode above them, local plate modes of the bow included, however
//!   many there are — is a convolution with the residual impulse response h_k − Σ_kept. Those
//!   modes are damped faster (Rayleigh damping grows with frequency), so the residual response
//!   dies out within a window of L lags, and the convolution is truncated there, at a stated
//!   tolerance.
//!
//! The residual kernel is found by **reciprocity**. The scheme's transfer matrix is symmetric
//! (every term is a scalar polynomial in the shift times M, C or K, all symmetric), so the
//! response of output i to pattern p equals the response of pattern p's work-conjugate to a
//! load shaped like output i's row: h_k[i][p] = b_pᵀ w_k⁽ⁱ⁾, where w⁽ⁱ⁾ is the scheme's response
//! to the unit load sample Hᵢᵀ (with its components on the kept modes removed,
//! Hᵢᵀ − M Φ Φᵀ Hᵢᵀ). One direct run of L steps with one right-hand side per *output* (the four
//! hot spots) gives the kernel for every load pattern at once — instead of one run per pattern.
//!
//! The answer then equals direct Newmark's to within the truncation (and the modes' accuracy),
//! whatever the load's spectrum: unlike a reduced basis, nothing of the structure is left out.
//! One difference at the first sample: direct Newmark starts at rest *balanced under* the first
//! load (a₀ = M⁻¹ F₀), this convolution takes the first load as applied to the structure at rest
//! (the scheme's own first step); the two agree from the first sample on when the load starts
//! from zero, and otherwise differ by the response to that first sample alone, which dies out.

use std::path::{Path, PathBuf};
use std::time::Instant;

mod cache;
mod window;

use crate::dynamics::disk_cache::{key_hex, store};
use cache::{cache_key, decode, encode};
use window::LoadWindow;

use super::direct::{Newmark, NewmarkParams};
use super::lanczos::Modes;
use super::{LinearSystem, OutputMap, SparseVector};
use crate::sparse::{NotPositiveDefinite, Pattern};

/// How long the residual kernel is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelLength {
    /// The kernel ends when, over the last window of lags, every significant entry has fallen
    /// below this fraction of its own peak.
    pub tolerance: f64,
    /// At most this many lags, whether or not the tolerance is met (the report says which).
    pub max_lags: usize,
}

impl KernelLength {
    /// The default at step `dt` (s): a tail of 10⁻³ of each entry's peak, within 10 s.
    pub fn default_for(dt: f64) -> KernelLength {
        KernelLength {
            tolerance: 1e-3,
            max_lags: (10.0 / dt).ceil() as usize,
        }
    }
}

/// What the kernel's computation found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KernelSummary {
    /// Lags kept (L).
    pub lags: usize,
    /// The kernel's length, s (L Δt).
    pub length_s: f64,
    /// The largest entry of the last window relative to its own peak, worst over the
    /// significant entries: the truncation's size.
    pub tail_ratio: f64,
    /// Whether `tail_ratio` met the tolerance (otherwise the kernel stopped at `max_lags`).
    pub converged: bool,
    /// Modes integrated as modal equations (removed from the kernel).
    pub modes: usize,
    /// Load patterns the kernel covers.
    pub patterns: usize,
    /// Wall time of the kernel's computation, s.
    pub seconds: f64,
    /// How many times the kernel was computed in the run (again when a new load pattern
    /// appeared).
    pub computed: usize,
    /// Whether it was read from the kernel cache (made by an earlier run of the same
    /// structure, patterns, outputs, modes, step and scheme) instead of computed.
    #[serde(default)]
    pub from_cache: bool,
}

/// What a kernel is made from.
#[derive(Debug, Clone, Copy)]
pub struct KernelInputs<'a> {
    /// The structure.
    pub system: &'a LinearSystem,
    /// The outputs (hot-spot stress rows).
    pub outputs: &'a OutputMap,
    /// The load patterns' nodal vectors.
    pub patterns: &'a [SparseVector],
    /// The modes split off (M-normalised), if any.
    pub modes: Option<&'a Modes>,
    /// The step, s.
    pub dt: f64,
    /// The direct scheme.
    pub scheme: NewmarkParams,
    /// How long the kernel is made.
    pub length: KernelLength,
}

/// The residual impulse response, laid out for the convolution: per output, the lags in
/// reverse order (oldest first), each lag's entries per pattern.
#[derive(Debug, Clone)]
pub struct ImpulseKernel {
    /// Per output: `reversed[i][(L − 1 − k) · P + p]` = h_k[i][p].
    reversed: Vec<Vec<f64>>,
    /// Load patterns (P).
    patterns: usize,
    /// What the computation found.
    pub summary: KernelSummary,
}

/// Entries below this fraction of their output's largest entry are not used to judge the
/// tail (their own decay is rounding noise).
const SIGNIFICANT: f64 = 1e-3;

impl ImpulseKernel {
    /// Lags (L).
    pub fn lags(&self) -> usize {
        self.summary.lags
    }

    /// Computes the residual kernel of the scheme at its step for the load patterns and the
    /// outputs, with the modes removed, by one block run of the direct scheme with a
    /// right-hand side per output (reciprocity; module doc).
    pub fn compute(inputs: &KernelInputs) -> Result<ImpulseKernel, NotPositiveDefinite> {
        let KernelInputs {
            system,
            outputs,
            patterns,
            modes,
            dt,
            scheme: p,
            length,
        } = *inputs;
        let clock = Instant::now();
        let trace = std::env::var_os("BRASH_KERNEL_TRACE").is_some();
        let n = system.pattern.dim();
        let r = outputs.len();
        let np = patterns.len();
        // The unit loads Hᵢᵀ − M Φ (Φᵀ Hᵢᵀ), column by column.
        let mut impulse = vec![0.0; n * r];
        for (i, row) in outputs.rows.iter().enumerate() {
            let col = &mut impulse[i * n..(i + 1) * n];
            for &(d, v) in row {
                col[d] += v;
            }
        }
        let kept = modes.map_or(0, |m| m.shapes.len());
        if let Some(m) = modes {
            deflate(&system.pattern, &system.mass, m, &mut impulse, r);
        }
        let mut scheme = Newmark::at_rest_unloaded(system, dt, p, r)?;
        let window = modes.and_then(|m| m.omega_rad_s.last()).map_or(64, |w| {
            ((std::f64::consts::TAU / (w * dt)).ceil() as usize).max(16)
        });
        // Per lag, per output, per pattern.
        let mut lags: Vec<Vec<f64>> = Vec::new();
        let mut peak = vec![0.0f64; r * np];
        let zero = vec![0.0; n * r];
        let mut tail_ratio = 1.0;
        let mut converged = false;
        while lags.len() < length.max_lags.max(1) {
            let load = if lags.is_empty() { &impulse } else { &zero };
            scheme.step(load);
            let mut h = vec![0.0; r * np];
            for i in 0..r {
                let w = &scheme.u[i * n..(i + 1) * n];
                for (j, b) in patterns.iter().enumerate() {
                    h[i * np + j] = b.iter().map(|&(d, v)| v * w[d]).sum();
                }
            }
            for (pk, v) in peak.iter_mut().zip(&h) {
                *pk = pk.max(v.abs());
            }
            lags.push(h);
            if lags.len() >= 2 * window && lags.len().is_multiple_of(window) {
                tail_ratio = tail(&lags[lags.len() - window..], &peak, r, np);
                if trace {
                    eprintln!(
                        "kernel: {} lags, tail {tail_ratio:.2e}, {:.1} s",
                        lags.len(),
                        clock.elapsed().as_secs_f64()
                    );
                }
                if tail_ratio <= length.tolerance {
                    converged = true;
                    break;
                }
            }
        }
        if !converged {
            // Cut at max_lags: the tail over the last window (or all of a shorter kernel).
            tail_ratio = tail(&lags[lags.len().saturating_sub(window)..], &peak, r, np);
        }
        let count = lags.len();
        let mut reversed = vec![vec![0.0; count * np]; r];
        for (k, h) in lags.iter().enumerate() {
            let slot = (count - 1 - k) * np;
            for (i, rev) in reversed.iter_mut().enumerate() {
                rev[slot..slot + np].copy_from_slice(&h[i * np..(i + 1) * np]);
            }
        }
        Ok(ImpulseKernel {
            reversed,
            patterns: np,
            summary: KernelSummary {
                lags: count,
                length_s: count as f64 * dt,
                tail_ratio,
                converged,
                modes: kept,
                patterns: np,
                seconds: clock.elapsed().as_secs_f64(),
                computed: 1,
                from_cache: false,
            },
        })
    }
}

impl ImpulseKernel {
    /// As [`ImpulseKernel::compute`], kept in `cache` (a directory) between runs: a kernel
    /// stored there for the same inputs — every number it depends on goes into its key — is
    /// read instead of computed (the same bits), and a new one is stored. A damaged or
    /// mismatching file is ignored and replaced; a cache that cannot be written only costs the
    /// next run the computation again (said on stderr).
    pub fn compute_cached(
        cache: Option<&Path>,
        inputs: &KernelInputs,
    ) -> Result<ImpulseKernel, NotPositiveDefinite> {
        let Some(dir) = cache else {
            return Self::compute(inputs);
        };
        let (outputs, patterns) = (inputs.outputs, inputs.patterns);
        let clock = Instant::now();
        let key = cache_key(inputs);
        let path = dir.join(format!("kernel-{}.bin", key_hex(&key)));
        if let Ok(bytes) = std::fs::read(&path) {
            if let Some(mut kernel) = decode(&bytes, &key, outputs.len(), patterns.len()) {
                kernel.summary.from_cache = true;
                kernel.summary.seconds = clock.elapsed().as_secs_f64();
                return Ok(kernel);
            }
            eprintln!(
                "fem: the kernel cache file {} is damaged or not this kernel's: computing it again",
                path.display()
            );
        }
        eprintln!(
            "fem: making the impulse-response kernel of {} load patterns (once: it is kept in {} for later runs)",
            patterns.len(),
            dir.display()
        );
        let kernel = Self::compute(inputs)?;
        let s = &kernel.summary;
        eprintln!(
            "fem: kernel made in {:.0} s: {} lags ({:.2} s), tail {:.1e}{}",
            s.seconds,
            s.lags,
            s.length_s,
            s.tail_ratio,
            if s.converged {
                ""
            } else {
                " (cut at impulse_max_s before the tolerance)"
            }
        );
        if let Err(e) = store(dir, &path, &encode(&kernel, &key)) {
            eprintln!(
                "fem: could not keep the kernel in {}: {e} (the next run computes it again)",
                dir.display()
            );
        }
        Ok(kernel)
    }
}

/// Removes from each of `columns` load vectors its components on the modes: g − M Φ (Φᵀ g), so
/// that the response to it has none of them.
fn deflate(pattern: &Pattern, mass: &[f64], modes: &Modes, g: &mut [f64], columns: usize) {
    let n = pattern.dim();
    let mut m_phi = vec![0.0; n];
    for phi in &modes.shapes {
        pattern.mul_vec(mass, phi, &mut m_phi);
        for c in 0..columns {
            let col = &mut g[c * n..(c + 1) * n];
            let weight: f64 = phi.iter().zip(col.iter()).map(|(a, b)| a * b).sum();
            col.iter_mut()
                .zip(&m_phi)
                .for_each(|(x, m)| *x -= weight * m);
        }
    }
}

/// The largest entry of `window` relative to its own peak, over the entries at least
/// [`SIGNIFICANT`] of their output's largest peak.
fn tail(window: &[Vec<f64>], peak: &[f64], outputs: usize, patterns: usize) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..outputs {
        let row = &peak[i * patterns..(i + 1) * patterns];
        let top = row.iter().copied().fold(0.0, f64::max);
        if top == 0.0 {
            continue;
        }
        for (j, &pk) in row.iter().enumerate() {
            if pk < SIGNIFICANT * top {
                continue;
            }
            let late = window
                .iter()
                .map(|h| h[i * patterns + j].abs())
                .fold(0.0, f64::max);
            worst = worst.max(late / pk);
        }
    }
    worst
}

/// The response sample by sample: the kept modes by the scheme, the rest by the kernel.
#[derive(Debug)]
pub struct ImpulseResponse<'a> {
    system: &'a LinearSystem,
    outputs: &'a OutputMap,
    /// The kept modes (none: everything through the kernel).
    modes: Option<&'a Modes>,
    dt: f64,
    scheme: NewmarkParams,
    /// The kernel (made at the first sample, again when patterns were added).
    kernel: Option<ImpulseKernel>,
    length: KernelLength,
    /// The kept modes as a diagonal system (ω², unit mass, the structure's damping), integrated
    /// by the direct scheme from rest.
    modal: Option<Newmark<'static>>,
    /// ψ = H Φ: outputs × kept modes.
    psi: Vec<Vec<f64>>,
    /// The load patterns' nodal vectors.
    patterns: Vec<SparseVector>,
    /// Γ = Φᵀ b per pattern.
    participation: Vec<Vec<f64>>,
    modal_force: Vec<f64>,
    window: LoadWindow,
    computed: usize,
    /// Where kernels are kept between runs (none: always computed).
    cache: Option<PathBuf>,
    y: Vec<f64>,
}

impl<'a> ImpulseResponse<'a> {
    /// Prepares the response for `outputs` on `system` with the `modes` kept (their modal
    /// equations by the scheme, step `dt`), its kernel made to `length`.
    pub fn new(
        system: &'a LinearSystem,
        outputs: &'a OutputMap,
        modes: Option<&'a Modes>,
        dt: f64,
        scheme: NewmarkParams,
        length: KernelLength,
    ) -> Result<ImpulseResponse<'a>, NotPositiveDefinite> {
        let kept = modes.map_or(0, |m| m.shapes.len());
        let modal = match modes {
            Some(m) if kept > 0 => {
                let columns: Vec<Vec<usize>> = (0..kept).map(|j| vec![j]).collect();
                let diagonal = LinearSystem {
                    pattern: Pattern::from_columns(&columns),
                    stiffness: m.omega_rad_s.iter().map(|w| w * w).collect(),
                    mass: vec![1.0; kept],
                    damping: system.damping,
                };
                let zero = vec![0.0; kept];
                Some(Newmark::owning(
                    diagonal,
                    dt,
                    scheme,
                    zero.clone(),
                    zero.clone(),
                    &zero,
                )?)
            }
            _ => None,
        };
        Ok(ImpulseResponse {
            system,
            outputs,
            modes,
            dt,
            scheme,
            kernel: None,
            length,
            modal,
            psi: modes.map_or_else(
                || vec![Vec::new(); outputs.len()],
                |m| m.at_outputs(outputs),
            ),
            patterns: Vec::new(),
            participation: Vec::new(),
            modal_force: vec![0.0; kept],
            window: LoadWindow::default(),
            computed: 0,
            cache: None,
            y: vec![0.0; outputs.len()],
        })
    }

    /// Makes the kernel to `length` instead (before the first step).
    pub fn set_length(&mut self, length: KernelLength) {
        assert!(
            self.kernel.is_none(),
            "the kernel's length is set before it is made"
        );
        self.length = length;
    }

    /// Adds a load pattern (a nodal vector on the free degrees of freedom) and its modal
    /// participation Φᵀ b; its kernel entries are made at the next step.
    pub fn add_load(&mut self, nodal: SparseVector) {
        self.participation.push(
            self.modes
                .map_or_else(Vec::new, |m| m.participation(&nodal)),
        );
        self.patterns.push(nodal);
    }

    /// Keeps kernels in the directory `cache` between runs ([`ImpulseKernel::compute_cached`]).
    pub fn set_cache(&mut self, cache: Option<PathBuf>) {
        self.cache = cache;
    }

    /// The kernel's summary, once made.
    pub fn summary(&self) -> Option<KernelSummary> {
        self.kernel.as_ref().map(|k| KernelSummary {
            computed: self.computed,
            ..k.summary
        })
    }

    /// The outputs for the next sample of the patterns' amplitudes (`amp(j)`, pattern j); the
    /// kernel is made first if patterns were added since it was.
    pub fn step(&mut self, amp: impl Fn(usize) -> f64) -> Result<&[f64], NotPositiveDefinite> {
        let np = self.patterns.len();
        if self.kernel.as_ref().is_none_or(|k| k.patterns != np) {
            let inputs = KernelInputs {
                system: self.system,
                outputs: self.outputs,
                patterns: &self.patterns,
                modes: self.modes,
                dt: self.dt,
                scheme: self.scheme,
                length: self.length,
            };
            let kernel = ImpulseKernel::compute_cached(self.cache.as_deref(), &inputs)?;
            self.window = self.window.resized(kernel.lags(), np);
            self.kernel = Some(kernel);
            self.computed += 1;
        }
        let kernel = self.kernel.as_ref().expect("made above");
        let window = self.window.push(&amp);
        for (y, rev) in self.y.iter_mut().zip(&kernel.reversed) {
            *y = dot(rev, window);
        }
        if let Some(modal) = self.modal.as_mut() {
            self.modal_force.fill(0.0);
            for (j, gamma) in self.participation.iter().enumerate() {
                let f = amp(j);
                if f != 0.0 {
                    self.modal_force
                        .iter_mut()
                        .zip(gamma)
                        .for_each(|(m, g)| *m += g * f);
                }
            }
            modal.step(&self.modal_force);
            for (y, psi) in self.y.iter_mut().zip(&self.psi) {
                *y += dot(psi, &modal.u);
            }
        }
        Ok(&self.y)
    }
}

/// a · b, in four lanes (the convolution's inner loop: vectorizes).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            lanes[l] += x[l] * y[l];
        }
    }
    let mut sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for (x, y) in ra.iter().zip(rb) {
        sum += x * y;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dot_product_is_the_sum_of_products() {
        let a: Vec<f64> = (0..11).map(|i| i as f64).collect();
        let b: Vec<f64> = (0..11).map(|i| (i * i) as f64).collect();
        assert_eq!(
            dot(&a, &b),
            (0..11).map(|i| (i * i * i) as f64).sum::<f64>()
        );
    }
}
