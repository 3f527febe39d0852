//! The response computed sample by sample, as a node receives its load: the methods of the
//! whole-history drivers of [`super::history`] and the load-dependent Ritz reduction
//! ([`super::ritz`]), with load patterns added as they first appear (a bow panel's load mapped
//! onto the nodes the first time it carries load).

use super::direct::{Newmark, NewmarkParams};
use super::impulse::{ImpulseResponse, KernelLength, KernelSummary};
use super::lanczos::Modes;
use super::ritz::RitzBasis;
use super::{LinearSystem, OutputMap, SparseVector};
use crate::sparse::{Cholesky, NotPositiveDefinite};

/// Which method a scene runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Influence coefficients: y = H K⁻¹ B F (no dynamics).
    QuasiStatic,
    /// Modal superposition with static correction.
    Modal,
    /// Direct Newmark on the full system.
    Direct,
    /// The direct method's integrator on the structure projected onto load-dependent Ritz
    /// vectors ([`super::ritz`]): each load pattern's static response and its first Krylov
    /// blocks.
    Ritz,
    /// Direct Newmark's own answer as a convolution ([`super::impulse`]): the kept modes by
    /// the direct scheme, every other mode through the scheme's residual impulse response.
    Impulse,
}

/// The Ritz reduction's state as samples arrive.
#[derive(Debug)]
struct RitzState {
    /// Krylov blocks per load pattern (1: the static response only).
    blocks: usize,
    basis: RitzBasis,
    /// H X: outputs × basis vectors.
    outputs: Vec<Vec<f64>>,
    /// Xᵀ b per load pattern.
    loads: Vec<Vec<f64>>,
    /// Patterns added since the basis was last extended (their blocks are made together, at
    /// the next sample: one set of matrix products instead of one per pattern).
    pending: Vec<SparseVector>,
    /// The integrator on the reduced system; made again when the basis grew.
    newmark: Option<Newmark<'static>>,
    /// The basis size the integrator was made for.
    made_for: usize,
    force: Vec<f64>,
    /// The last sample's amplitudes (to restart the integrator from the last step's balance
    /// when the basis grows).
    previous: Vec<f64>,
}

impl RitzState {
    /// Appends H x_b to each output's row for the basis vectors from `from` on.
    fn extend_outputs(&mut self, outputs: &OutputMap, from: usize) {
        for (row, h) in self.outputs.iter_mut().zip(&outputs.rows) {
            row.extend((from..self.basis.len()).map(|b| {
                let x = self.basis.vector(b);
                h.iter().map(|&(i, v)| v * x[i]).sum::<f64>()
            }));
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Per load column: its nodal vector, and what the reduced methods precompute from it.
#[derive(Debug, Clone)]
struct Column {
    nodal: SparseVector,
    /// H K⁻¹ b (quasi-static) or H K⁻¹ b − Σ ψᵢ Γᵢ/ωᵢ² (modal residual).
    influence: Vec<f64>,
    /// Γ = Φᵀ b (modal).
    participation: Vec<f64>,
}

/// State of one method as samples arrive.
pub struct StreamingResponse<'a> {
    system: &'a LinearSystem,
    outputs: &'a OutputMap,
    method: Method,
    dt: f64,
    factor: Option<Cholesky>,
    modes: Option<&'a Modes>,
    /// ψ = H Φ, outputs × modes.
    psi: Vec<Vec<f64>>,
    columns: Vec<Column>,
    newmark: Option<Newmark<'a>>,
    integrator: NewmarkParams,
    force: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    static_correction: bool,
    modal_force: Vec<f64>,
    residual: Vec<f64>,
    residual_target: Vec<f64>,
    residual_target_prev: Vec<f64>,
    y: Vec<f64>,
    started: bool,
    ritz: Option<RitzState>,
    impulse: Option<ImpulseResponse<'a>>,
}

impl std::fmt::Debug for StreamingResponse<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StreamingResponse")
            .field("method", &self.method)
            .field("columns", &self.columns.len())
            .finish()
    }
}

impl<'a> StreamingResponse<'a> {
    /// Prepares `method` on the system with time step `dt` (s); `modes` is needed for
    /// [`Method::Modal`], whose static correction can be left out (`static_correction`) to
    /// measure what it brings; `integrator` is the direct method's scheme (the modal equations
    /// use average acceleration).
    pub fn new(
        system: &'a LinearSystem,
        outputs: &'a OutputMap,
        method: Method,
        dt: f64,
        modes: Option<&'a Modes>,
        static_correction: bool,
        integrator: NewmarkParams,
    ) -> Result<Self, NotPositiveDefinite> {
        Self::with_ritz_blocks(
            system,
            outputs,
            method,
            dt,
            modes,
            static_correction,
            integrator,
            2,
        )
    }

    /// As [`StreamingResponse::new`], with `ritz_blocks` Krylov blocks per load pattern for
    /// [`Method::Ritz`] (1: each pattern's static response only).
    #[allow(clippy::too_many_arguments)]
    pub fn with_ritz_blocks(
        system: &'a LinearSystem,
        outputs: &'a OutputMap,
        method: Method,
        dt: f64,
        modes: Option<&'a Modes>,
        static_correction: bool,
        integrator: NewmarkParams,
        ritz_blocks: usize,
    ) -> Result<Self, NotPositiveDefinite> {
        let factor = match method {
            Method::Direct | Method::Impulse => None,
            Method::Ritz => Some(Cholesky::new(&system.pattern, &system.stiffness)?),
            Method::Modal if !static_correction => None,
            _ => Some(Cholesky::new(&system.pattern, &system.stiffness)?),
        };
        let n_modes = modes.map_or(0, |m| m.shapes.len());
        assert!(method != Method::Modal || n_modes > 0, "modal needs modes");
        let psi = modes.map_or_else(
            || vec![Vec::new(); outputs.len()],
            |m| m.at_outputs(outputs),
        );
        let impulse = match method {
            Method::Impulse => Some(ImpulseResponse::new(
                system,
                outputs,
                modes,
                dt,
                integrator,
                KernelLength::default_for(dt),
            )?),
            _ => None,
        };
        Ok(StreamingResponse {
            system,
            outputs,
            method,
            dt,
            factor,
            modes: if method == Method::Modal { modes } else { None },
            psi,
            columns: Vec::new(),
            newmark: None,
            integrator,
            force: vec![0.0; system.pattern.dim()],
            q: vec![0.0; n_modes],
            v: vec![0.0; n_modes],
            a: vec![0.0; n_modes],
            static_correction,
            modal_force: vec![0.0; n_modes],
            residual: vec![0.0; outputs.len()],
            residual_target: vec![0.0; outputs.len()],
            residual_target_prev: vec![0.0; outputs.len()],
            y: vec![0.0; outputs.len()],
            started: false,
            impulse,
            ritz: (method == Method::Ritz).then(|| RitzState {
                blocks: ritz_blocks.max(1),
                basis: RitzBasis::default(),
                outputs: vec![Vec::new(); outputs.len()],
                loads: Vec::new(),
                pending: Vec::new(),
                newmark: None,
                made_for: 0,
                force: Vec::new(),
                previous: Vec::new(),
            }),
        })
    }

    /// Makes [`Method::Impulse`]'s kernel to `length` (before the first step; the default is
    /// a 10⁻³ tail within 10 s). Nothing for the other methods.
    pub fn set_kernel_length(&mut self, length: KernelLength) {
        if let Some(r) = self.impulse.as_mut() {
            r.set_length(length);
        }
    }

    /// Keeps the impulse method's kernels in the directory `cache` between runs (none: always
    /// computed).
    pub fn set_kernel_cache(&mut self, cache: Option<std::path::PathBuf>) {
        if let Some(r) = self.impulse.as_mut() {
            r.set_cache(cache);
        }
    }

    /// The impulse method's kernel, once made.
    pub fn kernel_summary(&self) -> Option<KernelSummary> {
        self.impulse.as_ref().and_then(ImpulseResponse::summary)
    }

    /// Puts the `count` lowest of `modes` into the Ritz basis before any load pattern's block
    /// ([`RitzBasis::add_vectors`]); call it before the first load pattern is added. Returns
    /// how many went in. (Nothing for the other methods.)
    pub fn add_ritz_modes(&mut self, modes: &Modes, count: usize) -> usize {
        let Some(ritz) = self.ritz.as_mut() else {
            return 0;
        };
        assert!(
            self.columns.is_empty() && ritz.basis.is_empty(),
            "the modes go in before any load pattern"
        );
        let count = count.min(modes.shapes.len());
        let added = ritz.basis.add_vectors(self.system, &modes.shapes[..count]);
        ritz.extend_outputs(self.outputs, 0);
        added
    }

    /// Adds a load pattern (a nodal vector on the free degrees of freedom); returns its index
    /// in the amplitudes [`StreamingResponse::step`] takes. The reduced methods solve once here.
    pub fn add_load(&mut self, nodal: SparseVector) -> usize {
        let mut influence = vec![0.0; self.outputs.len()];
        let mut participation = Vec::new();
        if let Some(r) = self.impulse.as_mut() {
            r.add_load(nodal.clone());
            self.columns.push(Column {
                nodal,
                influence,
                participation,
            });
            return self.columns.len() - 1;
        }
        if let Some(ritz) = self.ritz.as_mut() {
            ritz.pending.push(nodal.clone());
            ritz.loads.push(Vec::new());
            self.columns.push(Column {
                nodal,
                influence,
                participation,
            });
            return self.columns.len() - 1;
        }
        if let Some(factor) = self.factor.as_mut() {
            let mut x = vec![0.0; self.system.pattern.dim()];
            for &(i, v) in &nodal {
                x[i] += v;
            }
            factor.solve_in_place(&mut x);
            self.outputs.apply(&x, &mut influence);
        }
        if let Some(modes) = self.modes {
            participation = modes.participation(&nodal);
            if self.static_correction {
                for (k, g) in influence.iter_mut().enumerate() {
                    for (i, w) in modes.omega_rad_s.iter().enumerate() {
                        *g -= self.psi[k][i] * participation[i] / (w * w);
                    }
                }
            }
        }
        self.columns.push(Column {
            nodal,
            influence,
            participation,
        });
        self.columns.len() - 1
    }

    /// Number of load patterns.
    pub fn loads(&self) -> usize {
        self.columns.len()
    }

    /// The outputs for the next sample of load amplitudes (one per pattern; missing ones are
    /// zero). The first call is the state at rest under that load.
    pub fn step(&mut self, amplitudes: &[f64]) -> Result<&[f64], NotPositiveDefinite> {
        let amp = |j: usize| amplitudes.get(j).copied().unwrap_or(0.0);
        match self.method {
            Method::QuasiStatic => {
                self.y.fill(0.0);
                for (j, c) in self.columns.iter().enumerate() {
                    let f = amp(j);
                    if f != 0.0 {
                        self.y
                            .iter_mut()
                            .zip(&c.influence)
                            .for_each(|(y, g)| *y += g * f);
                    }
                }
            }
            Method::Direct => {
                self.force.fill(0.0);
                for (j, c) in self.columns.iter().enumerate() {
                    let f = amp(j);
                    if f != 0.0 {
                        for &(i, v) in &c.nodal {
                            self.force[i] += v * f;
                        }
                    }
                }
                match self.newmark.as_mut() {
                    None => {
                        self.newmark = Some(Newmark::new(
                            self.system,
                            self.dt,
                            self.integrator,
                            &self.force,
                        )?)
                    }
                    Some(n) => n.step(&self.force),
                }
                let u = &self.newmark.as_ref().expect("started").u;
                self.outputs.apply(u, &mut self.y);
            }
            Method::Impulse => {
                let r = self.impulse.as_mut().expect("made with the method");
                let y = r.step(amp)?;
                self.y.copy_from_slice(y);
            }
            Method::Ritz => {
                let ritz = self.ritz.as_mut().expect("Ritz state");
                if !ritz.pending.is_empty() {
                    // The new patterns' blocks, together; the new vectors' outputs and every
                    // pattern's projection on them.
                    let factor = self.factor.as_mut().expect("Ritz factors K");
                    let before = ritz.basis.len();
                    let pending = std::mem::take(&mut ritz.pending);
                    ritz.basis
                        .add_loads(self.system, factor, &pending, ritz.blocks);
                    ritz.extend_outputs(self.outputs, before);
                    for (c, projected) in self.columns.iter().zip(ritz.loads.iter_mut()) {
                        let from = if projected.is_empty() { 0 } else { before };
                        projected.extend(ritz.basis.project(&c.nodal, from));
                    }
                }
                let m = ritz.basis.len();
                ritz.force.clear();
                ritz.force.resize(m, 0.0);
                for (j, projected) in ritz.loads.iter().enumerate() {
                    let f = amp(j);
                    if f != 0.0 {
                        ritz.force
                            .iter_mut()
                            .zip(projected)
                            .for_each(|(r, p)| *r += p * f);
                    }
                }
                if m > 0 {
                    match ritz.newmark.take() {
                        Some(mut n) if ritz.made_for == m => {
                            n.step(&ritz.force);
                            ritz.newmark = Some(n);
                        }
                        None => {
                            // The first sample: at rest under its load, as direct Newmark.
                            let reduced = ritz.basis.reduced_system(self.system);
                            ritz.newmark = Some(Newmark::owning(
                                reduced,
                                self.dt,
                                self.integrator,
                                vec![0.0; m],
                                vec![0.0; m],
                                &ritz.force,
                            )?);
                        }
                        Some(n) => {
                            // The basis grew: the last sample's state carries over (the old
                            // vectors stay, the new coordinates at rest), balanced under the
                            // last sample's load on the new basis, then stepped to this one.
                            let (mut u, mut v) = (n.u, n.v);
                            u.resize(m, 0.0);
                            v.resize(m, 0.0);
                            let mut last = vec![0.0; m];
                            for (j, projected) in ritz.loads.iter().enumerate() {
                                let f = ritz.previous.get(j).copied().unwrap_or(0.0);
                                if f != 0.0 {
                                    last.iter_mut()
                                        .zip(projected)
                                        .for_each(|(r, p)| *r += p * f);
                                }
                            }
                            let reduced = ritz.basis.reduced_system(self.system);
                            let mut n =
                                Newmark::owning(reduced, self.dt, self.integrator, u, v, &last)?;
                            n.step(&ritz.force);
                            ritz.newmark = Some(n);
                        }
                    }
                    ritz.made_for = m;
                }
                ritz.previous.clear();
                ritz.previous.extend((0..ritz.loads.len()).map(amp));
                let q = ritz.newmark.as_ref().map_or(&[][..], |n| &n.u[..]);
                for (y, row) in self.y.iter_mut().zip(&ritz.outputs) {
                    *y = dot(row, q);
                }
            }
            Method::Modal => {
                let modes = self.modes.expect("modal has modes");
                let dt = self.dt;
                let (b, g) = (0.25, 0.5);
                // The modal forces Γ F and the residual's target R F.
                self.residual_target.fill(0.0);
                self.modal_force.fill(0.0);
                for (j, c) in self.columns.iter().enumerate() {
                    let f = amp(j);
                    if f != 0.0 {
                        self.residual_target
                            .iter_mut()
                            .zip(&c.influence)
                            .for_each(|(r, g)| *r += g * f);
                        self.modal_force
                            .iter_mut()
                            .zip(&c.participation)
                            .for_each(|(p, g)| *p += g * f);
                    }
                }
                if !self.started {
                    self.a.copy_from_slice(&self.modal_force);
                    self.residual.copy_from_slice(&self.residual_target);
                } else {
                    for i in 0..self.q.len() {
                        let w = modes.omega_rad_s[i];
                        let c = 2.0 * self.system.damping.ratio_at(w) * w;
                        let eff = w * w + c * g / (b * dt) + 1.0 / (b * dt * dt);
                        let (q, v, a) = (self.q[i], self.v[i], self.a[i]);
                        let rhs = self.modal_force[i]
                            + (q / (b * dt * dt) + v / (b * dt) + (0.5 / b - 1.0) * a)
                            + c * (g / (b * dt) * q
                                + (g / b - 1.0) * v
                                + dt * (0.5 * g / b - 1.0) * a);
                        let q_new = rhs / eff;
                        let a_new =
                            (q_new - q) / (b * dt * dt) - v / (b * dt) - (0.5 / b - 1.0) * a;
                        self.v[i] = v + dt * ((1.0 - g) * a + g * a_new);
                        self.q[i] = q_new;
                        self.a[i] = a_new;
                    }
                    // r + b ṙ = R F by the trapezoidal rule.
                    let lag = self.system.damping.stiffness_s / dt;
                    for k in 0..self.residual.len() {
                        let target = 0.5 * (self.residual_target[k] + self.residual_target_prev[k]);
                        self.residual[k] = (target + (lag - 0.5) * self.residual[k]) / (lag + 0.5);
                    }
                }
                self.residual_target_prev
                    .copy_from_slice(&self.residual_target);
                for k in 0..self.y.len() {
                    self.y[k] = dot(&self.psi[k], &self.q) + self.residual[k];
                }
            }
        }
        self.started = true;
        Ok(&self.y)
    }
}
