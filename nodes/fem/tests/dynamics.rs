//! Dynamics (issue 5): shift-invert Lanczos against the analytic frequencies of a simply
//! supported plate and against a dense eigen-solution; modal superposition with static
//! correction against direct Newmark for an ice-impact history; the quasi-static response as the
//! slow limit.

use brash_fem::dynamics::history::{DirectResponse, ModalResponse, QuasiStatic, RitzResponse};
use brash_fem::dynamics::impulse::{KernelLength, KernelSummary};
use brash_fem::dynamics::lanczos::{Modes, lowest_modes};
use brash_fem::dynamics::mode_cache::{ModesSource, lowest_modes_cached};
use brash_fem::dynamics::stream::{Method, StreamingResponse};
use brash_fem::dynamics::{LoadBasis, LoadHistory, OutputMap, Rayleigh, direct};
use brash_fem::problems;
use brash_fem::shell::ShellSection;
use brash_fem::structure::Model;
use std::f64::consts::PI;

/// A simply supported square steel plate, 1 m × 10 mm, n × n quads.
fn plate(n: usize) -> Model {
    Model::new(problems::square_plate(n, 1.0, ShellSection::steel(0.01), 0.0, false).structure)
        .unwrap()
}

#[test]
fn plate_frequencies_match_the_analytic_ones() {
    // ω_mn = π² (m² + n²)/a² √(D/(ρt)): modes (1,1), (1,2) = (2,1), (2,2), (1,3) = (3,1).
    let s = ShellSection::steel(0.01);
    let d = s.young_pa * s.thickness_m.powi(3) / (12.0 * (1.0 - s.poisson.powi(2)));
    let w =
        |m: f64, n: f64| PI * PI * (m * m + n * n) * (d / (s.density_kg_m3 * s.thickness_m)).sqrt();
    let expected = [
        w(1., 1.),
        w(1., 2.),
        w(2., 1.),
        w(2., 2.),
        w(1., 3.),
        w(3., 1.),
    ];
    let model = plate(32);
    for lumped in [false, true] {
        let sys = model.linear_system(lumped, Rayleigh::NONE);
        let modes = lowest_modes(&sys, 6, 0.0, 1e-10).unwrap();
        for (k, (got, want)) in modes.omega_rad_s.iter().zip(&expected).enumerate() {
            let err = got / want - 1.0;
            println!(
                "lumped {lumped}: mode {k}: {got:.3} rad/s vs {want:.3} ({:+.3} %)",
                100.0 * err
            );
            assert!(
                err.abs() < 0.01,
                "lumped {lumped}, mode {k}: {got} vs {want}"
            );
        }
        println!("  {} Lanczos steps", modes.steps);
    }
}

#[test]
fn lanczos_agrees_with_a_dense_eigen_solution() {
    let model = plate(4);
    let sys = model.linear_system(false, Rayleigh::NONE);
    let n = sys.pattern.dim();
    let dense = |v: &[f64]| {
        nalgebra::DMatrix::from_fn(n, n, |r, c| {
            sys.pattern.position(r, c).map_or(0.0, |k| v[k])
        })
    };
    let (k, m) = (dense(&sys.stiffness), dense(&sys.mass));
    let l = m.clone().cholesky().unwrap();
    let linv = l.l().try_inverse().unwrap();
    let a = &linv * k * linv.transpose();
    let mut exact: Vec<f64> = nalgebra::SymmetricEigen::new(0.5 * (&a + a.transpose()))
        .eigenvalues
        .iter()
        .map(|v| v.sqrt())
        .collect();
    exact.sort_by(f64::total_cmp);
    let modes = lowest_modes(&sys, 8, 0.0, 1e-12).unwrap();
    for (got, want) in modes.omega_rad_s.iter().zip(&exact) {
        assert!((got / want - 1.0).abs() < 1e-8, "{got} vs {want}");
    }
    // The shapes are M-orthonormal.
    let mut mphi = vec![0.0; n];
    for (i, a) in modes.shapes.iter().enumerate() {
        sys.pattern.mul_vec(&sys.mass, a, &mut mphi);
        for (j, b) in modes.shapes.iter().enumerate() {
            let p: f64 = b.iter().zip(&mphi).map(|(x, y)| x * y).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((p - want).abs() < 1e-8, "({i}, {j}): {p}");
        }
    }
}

/// Ice impacts on four patches of the plate: half-sine pulses of 20–80 ms, some overlapping, at
/// a 1 ms step for 1 s — the character of the recorded bow load.
fn impacts(model: &Model) -> (LoadBasis, LoadHistory) {
    let s = &model.structure;
    let centres = [[0.3, 0.3], [0.6, 0.45], [0.5, 0.7], [0.25, 0.75]];
    let columns = centres
        .iter()
        .map(|c| {
            let mut nodal = Vec::new();
            for (i, p) in s.nodes.iter().enumerate() {
                if (p[0] - c[0]).abs() < 0.07 && (p[1] - c[1]).abs() < 0.07 {
                    nodal.push((i, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]));
                }
            }
            let count = nodal.len() as f64;
            let f = model.load_vector(&nodal);
            f.iter()
                .enumerate()
                .filter(|(_, v)| **v != 0.0)
                .map(|(i, v)| (i, v / count))
                .collect()
        })
        .collect();
    let dt = 1e-3;
    let pulses = [
        (0, 0.05, 0.02, 40e3),
        (1, 0.12, 0.08, 25e3),
        (2, 0.15, 0.03, 60e3),
        (3, 0.40, 0.05, 35e3),
        (0, 0.42, 0.06, 30e3),
        (2, 0.70, 0.04, 50e3),
    ];
    let values = (0..=1000)
        .map(|n| {
            let t = n as f64 * dt;
            let mut f = vec![0.0; 4];
            for &(patch, start, duration, peak) in &pulses {
                if t > start && t < start + duration {
                    f[patch] += peak * (PI * (t - start) / duration).sin();
                }
            }
            f
        })
        .collect();
    (LoadBasis { columns }, LoadHistory { dt_s: dt, values })
}

/// Bottom-surface σx at the centres of a few elements.
fn stress_outputs(model: &Model, n: usize) -> OutputMap {
    let rows = [
        (n / 4, n / 4),
        (n / 2, n / 2),
        (3 * n / 4, n / 4),
        (n / 3, 2 * n / 3),
    ]
    .iter()
    .map(|&(i, j)| model.stress_rows(i * n + j, 0.0, 0.0).unwrap()[0].clone())
    .collect();
    OutputMap { rows }
}

fn worst_relative(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let outputs = a[0].len();
    (0..outputs)
        .map(|k| {
            let peak = b.iter().map(|y| y[k].abs()).fold(0.0, f64::max);
            a.iter()
                .zip(b)
                .map(|(x, y)| (x[k] - y[k]).abs())
                .fold(0.0, f64::max)
                / peak
        })
        .fold(0.0, f64::max)
}

#[test]
fn modal_superposition_with_static_correction_matches_direct_newmark() {
    let n = 12;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 10, 0.0, 1e-10).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let direct = DirectResponse::respond(&sys, &loads, &history, &outputs).unwrap();
    let peak = direct
        .iter()
        .flat_map(|y| y.iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    assert!(peak > 1e6, "the impacts stress the plate: peak {peak} Pa");
    let modes = lowest_modes(&sys, 30, 0.0, 1e-10).unwrap();
    let corrected = ModalResponse::respond(&sys, &modes, &loads, &outputs, &history, true).unwrap();
    let plain = ModalResponse::respond(&sys, &modes, &loads, &outputs, &history, false).unwrap();
    let quasi = QuasiStatic::respond(&sys, &loads, &outputs, &history).unwrap();
    let (e_corr, e_plain, e_quasi) = (
        worst_relative(&corrected, &direct),
        worst_relative(&plain, &direct),
        worst_relative(&quasi, &direct),
    );
    println!(
        "30 modes: worst error against direct Newmark, relative to each output's peak: with static correction {:.3} %, without {:.3} %; quasi-static {:.1} %",
        100.0 * e_corr,
        100.0 * e_plain,
        100.0 * e_quasi
    );
    assert!(e_corr < 0.01, "modal + static correction: {e_corr}");
    assert!(
        e_corr < e_plain,
        "the static correction must help: {e_corr} vs {e_plain}"
    );
}

#[test]
fn load_dependent_ritz_vectors_match_direct_newmark_and_converge_with_their_blocks() {
    // The same impacts as the modal test (four patches, 20–80 ms pulses, 1 ms step): the Ritz
    // reduction is the direct integrator on the span of each patch's static response and its
    // Krylov blocks, so its only error is the subspace's, and it falls with every block.
    let n = 12;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 10, 0.0, 1e-10).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let direct = DirectResponse::respond(&sys, &loads, &history, &outputs).unwrap();
    let errors: Vec<f64> = (1..=4)
        .map(|blocks| {
            let ritz = RitzResponse::respond(&sys, &loads, &outputs, &history, blocks).unwrap();
            worst_relative(&ritz, &direct)
        })
        .collect();
    println!(
        "Ritz, 4 patterns × 1..4 blocks (4..16 vectors): worst error against direct Newmark {:?} %",
        errors.iter().map(|e| 100.0 * e).collect::<Vec<_>>()
    );
    // With the static response alone the first sample is exact but the ringing is not.
    for w in errors.windows(2) {
        assert!(w[1] < w[0], "each block must help: {errors:?}");
    }
    assert!(errors[3] < 0.01, "4 blocks: {:.4}", errors[3]);
    // 16 Ritz vectors against 30 eigenmodes with static correction.
    let modes = lowest_modes(&sys, 30, 0.0, 1e-10).unwrap();
    let modal = ModalResponse::respond(&sys, &modes, &loads, &outputs, &history, true).unwrap();
    println!(
        "30 eigenmodes with static correction: {:.3} %",
        100.0 * worst_relative(&modal, &direct)
    );
}

#[test]
fn a_load_pattern_that_appears_mid_run_grows_the_ritz_basis_and_the_state_carries_over() {
    // A stage adds a bow panel's patterns the first time it carries load: the basis grows then,
    // the old coordinates keep their state (the old vectors stay, the new are M-orthogonal to
    // them). Direct Newmark streamed the same way is the reference. Until every pattern is known
    // the subspace holds only the blocks seen so far (4 vectors for the first pulse instead of
    // 16), so the error is larger than with all known — the coupler therefore sends every bow
    // panel in every message, and the FEM stage knows them all at its first sample.
    let n = 12;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 10, 0.0, 1e-10).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let streamed = |method: Method| -> Vec<Vec<f64>> {
        let mut s = StreamingResponse::with_ritz_blocks(
            &sys,
            &outputs,
            method,
            history.dt_s,
            None,
            false,
            direct::NewmarkParams::AVERAGE_ACCELERATION,
            4,
        )
        .unwrap();
        let mut known = 0;
        history
            .values
            .iter()
            .map(|f| {
                // Each patch's pattern added at its first non-zero load.
                while known < f.len() && f[known..].iter().any(|&v| v != 0.0) {
                    let next = f.iter().position(|&v| v != 0.0).unwrap().max(known);
                    while known <= next {
                        s.add_load(loads.columns[known].clone());
                        known += 1;
                    }
                }
                s.step(&f[..known]).unwrap().to_vec()
            })
            .collect()
    };
    let ritz = streamed(Method::Ritz);
    let reference = streamed(Method::Direct);
    let all_known = RitzResponse::respond(&sys, &loads, &outputs, &history, 4).unwrap();
    let (late, early) = (
        worst_relative(&ritz, &reference),
        worst_relative(&all_known, &reference),
    );
    println!(
        "patterns added as they appear: {:.3} %, all known at the start: {:.3} %",
        100.0 * late,
        100.0 * early
    );
    assert!(early < 0.02, "all known: {early}");
    // (5.4 %; 12.9 % while a growth restarted the integrator one sample late.)
    assert!(late < 0.08, "patterns added as they appear: {late}");
}

/// The centre stress of the 12 × 12 plate under a 5 ms half-sine pressure pulse on a patch,
/// integrated to 60 ms at step `dt` by `p` (the pulse sampled at each step's end).
fn plate_pulse_history(
    model: &Model,
    sys: &brash_fem::dynamics::LinearSystem,
    p: direct::NewmarkParams,
    dt: f64,
) -> Vec<f64> {
    let (loads, _) = impacts(model);
    let outputs = stress_outputs(model, 12);
    let mut f = vec![0.0; sys.pattern.dim()];
    let load_at = |t: f64, f: &mut Vec<f64>| {
        f.fill(0.0);
        if t > 0.002 && t < 0.007 {
            loads.apply(&[5e4 * (PI * (t - 0.002) / 0.005).sin(), 0.0, 0.0, 0.0], f);
        }
    };
    load_at(0.0, &mut f);
    let mut s = direct::Newmark::new(sys, dt, p, &f).unwrap();
    let mut y = vec![0.0; outputs.len()];
    let steps = (0.06 / dt).round() as usize;
    let mut out = Vec::new();
    for n in 1..=steps {
        load_at(n as f64 * dt, &mut f);
        s.step(&f);
        outputs.apply(&s.u, &mut y);
        out.push(y[1]);
    }
    out
}

#[test]
fn a_plate_under_a_short_pulse_converges_at_the_integrators_order() {
    // The plate's first mode is at 49 Hz (20 ms), the pulse 5 ms long; its mesh carries modes up
    // to several kHz that no step here resolves. Against a 1/256 ms reference, the centre stress
    // history (compared every 1 ms) converges at order 2 for both schemes: the error falls by
    // about 4 per halving from 0.25 ms to 1/16 ms (at 0.5 ms, 40 steps per first period, it is not
    // yet asymptotic: order 1.7).
    let model = plate(12);
    let mut sys = model.linear_system(true, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 10, 0.0, 1e-10).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    for (name, p) in [
        (
            "average acceleration",
            direct::NewmarkParams::AVERAGE_ACCELERATION,
        ),
        (
            "generalized-α 0.8",
            direct::NewmarkParams::generalized_alpha(0.8),
        ),
    ] {
        let reference = plate_pulse_history(&model, &sys, p, 1.0 / 256_000.0);
        let peak = reference.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(peak > 1e6, "the pulse stresses the plate: {peak} Pa");
        let error = |dt_ms: f64| -> f64 {
            let h = plate_pulse_history(&model, &sys, p, dt_ms / 1000.0);
            let (every, every_ref) = ((1.0 / dt_ms).round() as usize, 256);
            (1..=60)
                .map(|k| (h[k * every - 1] - reference[k * every_ref - 1]).abs())
                .fold(0.0, f64::max)
                / peak
        };
        let errors: Vec<f64> = [0.25, 0.125, 0.0625].iter().map(|&d| error(d)).collect();
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            println!(
                "{name}: {:.3e} -> {:.3e} of the peak: order {order:.2}",
                w[0], w[1]
            );
            assert!((1.8..2.2).contains(&order), "{name}: order {order}");
        }
    }
}

#[test]
fn added_mass_of_a_wetted_plate_panel_matches_the_potential_flow_value() {
    // A simply supported panel a × a, 10 mm steel, wetted on one side, vibrating in its (1, 1)
    // mode w = W sin(πx/a) sin(πy/a) as part of a stiffened plate (its neighbours in antiphase).
    // The potential φ = −(Ẇ/k) sin(πx/a) sin(πy/a) e^{−kz} with k = π √2 / a satisfies Laplace's
    // equation and ∂φ/∂z = ẇ on the plate; the pressure −ρ_w ∂φ/∂t = (ρ_w/k) ẅ is an added mass
    // ρ_w/k per unit area, uniform for this mode: f_wet = f_dry / √(1 + ρ_w/(k ρ_s t)).
    let a = 0.7;
    let section = ShellSection::steel(0.01);
    let rho_w = 1025.0;
    let k = PI * 2f64.sqrt() / a;
    let per_area = rho_w / k;
    let dry = problems::square_plate(16, a, section, 0.0, false).structure;
    let mut wet = dry.clone();
    wet.point_masses = brash_fem::ship::wetted_plating_mass(&wet, |_| true, 1.0, per_area);
    // Along the normal only: the blocks sum to ρ_w/k × area in z and nothing in x or y.
    let total = |r: usize| {
        wet.point_masses
            .iter()
            .map(|m| m.mass_kg[r][r])
            .sum::<f64>()
    };
    assert!(
        (total(2) / (per_area * a * a) - 1.0).abs() < 1e-12,
        "{}",
        total(2)
    );
    assert!(total(0).abs() < 1e-12 && total(1).abs() < 1e-12);
    let first = |s: brash_fem::structure::Structure| {
        let m = Model::new(s).unwrap();
        lowest_modes(&m.linear_system(true, Rayleigh::NONE), 1, 0.0, 1e-10)
            .unwrap()
            .omega_rad_s[0]
    };
    let (w_dry, w_wet) = (first(dry), first(wet));
    let expected = 1.0 / (1.0 + per_area / (section.density_kg_m3 * section.thickness_m)).sqrt();
    println!(
        "panel {a} m, t = 10 mm: added mass {per_area:.1} kg/m² ({:.2} × the plate's); f_wet/f_dry = {:.4} (analytic {expected:.4})",
        per_area / (section.density_kg_m3 * section.thickness_m),
        w_wet / w_dry
    );
    assert!(
        (w_wet / w_dry / expected - 1.0).abs() < 2e-3,
        "{} vs {expected}",
        w_wet / w_dry
    );
}

/// The impulse-response method's outputs for `history`, and its kernel's summary.
fn impulse_history(
    sys: &brash_fem::dynamics::LinearSystem,
    modes: Option<&brash_fem::dynamics::lanczos::Modes>,
    loads: &LoadBasis,
    history: &LoadHistory,
    outputs: &OutputMap,
    scheme: direct::NewmarkParams,
    length: KernelLength,
) -> (Vec<Vec<f64>>, KernelSummary) {
    impulse_history_cached(sys, modes, loads, history, outputs, scheme, length, None)
}

/// [`impulse_history`] with its kernel kept in `cache`.
#[allow(clippy::too_many_arguments)]
fn impulse_history_cached(
    sys: &brash_fem::dynamics::LinearSystem,
    modes: Option<&brash_fem::dynamics::lanczos::Modes>,
    loads: &LoadBasis,
    history: &LoadHistory,
    outputs: &OutputMap,
    scheme: direct::NewmarkParams,
    length: KernelLength,
    cache: Option<std::path::PathBuf>,
) -> (Vec<Vec<f64>>, KernelSummary) {
    let mut r = StreamingResponse::new(
        sys,
        outputs,
        Method::Impulse,
        history.dt_s,
        modes,
        false,
        scheme,
    )
    .unwrap();
    r.set_kernel_length(length);
    r.set_kernel_cache(cache);
    let ys = stream_history(&mut r, loads, history);
    (ys, r.kernel_summary().expect("made at the first step"))
}

/// `r`'s outputs at every sample of `history` on the patterns of `loads`.
fn stream_history(
    r: &mut StreamingResponse,
    loads: &LoadBasis,
    history: &LoadHistory,
) -> Vec<Vec<f64>> {
    for c in &loads.columns {
        r.add_load(c.clone());
    }
    history
        .values
        .iter()
        .map(|f| r.step(f).unwrap().to_vec())
        .collect()
}

/// Direct Newmark (or generalized-α) on the whole history.
fn direct_history(
    sys: &brash_fem::dynamics::LinearSystem,
    loads: &LoadBasis,
    history: &LoadHistory,
    outputs: &OutputMap,
    scheme: direct::NewmarkParams,
) -> Vec<Vec<f64>> {
    let mut r = StreamingResponse::new(
        sys,
        outputs,
        Method::Direct,
        history.dt_s,
        None,
        false,
        scheme,
    )
    .unwrap();
    stream_history(&mut r, loads, history)
}

#[test]
fn the_impulse_response_method_is_direct_newmark_as_a_convolution() {
    // Direct integration with a fixed step is linear and time-invariant, so its outputs are the
    // load history convolved with the scheme's impulse response. With a kernel as long as the
    // run nothing is truncated: the method must give direct Newmark's numbers to rounding —
    // with no modes split off, with 10 or 30 (integrated by the same scheme) and the rest
    // through the kernel found by reciprocity, for both schemes.
    let n = 12;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 30, 0.0, 1e-12).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let whole = KernelLength {
        tolerance: 0.0,
        max_lags: history.values.len(),
    };
    let ten = lowest_modes(&sys, 10, 0.0, 1e-12).unwrap();
    for scheme in [
        direct::NewmarkParams::AVERAGE_ACCELERATION,
        direct::NewmarkParams::generalized_alpha(0.8),
    ] {
        let reference = direct_history(&sys, &loads, &history, &outputs, scheme);
        for (name, modes) in [
            ("no modes", None),
            ("10 modes", Some(&ten)),
            ("30 modes", Some(&probe)),
        ] {
            let (ys, summary) =
                impulse_history(&sys, modes, &loads, &history, &outputs, scheme, whole);
            let err = worst_relative(&ys, &reference);
            println!(
                "{scheme:?}, {name}: {} lags, worst error {err:.2e} of the peak",
                summary.lags
            );
            assert_eq!(summary.lags, history.values.len());
            // Rounding, and the modes' residual (Lanczos to 1e-12) leaking into the kernel.
            assert!(err < 1e-10, "{name}: {err}");
        }
    }
}

#[test]
fn the_impulse_kernel_is_truncated_where_its_tail_has_died_and_the_modes_shorten_it() {
    // A kernel cut at a 10⁻³ tail: shorter than the run, and its outputs within 0.1 % of
    // direct Newmark's. Splitting off the lowest modes (which ring longest) makes
    // the residual kernel die sooner: fewer lags for the same tail.
    let n = 12;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let probe = lowest_modes(&sys, 10, 0.0, 1e-12).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, probe.omega_rad_s[0], probe.omega_rad_s[9]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let scheme = direct::NewmarkParams::AVERAGE_ACCELERATION;
    let reference = direct_history(&sys, &loads, &history, &outputs, scheme);
    let cut = KernelLength {
        tolerance: 1e-3,
        max_lags: 4 * history.values.len(),
    };
    let (plain, plain_summary) =
        impulse_history(&sys, None, &loads, &history, &outputs, scheme, cut);
    let (split, split_summary) =
        impulse_history(&sys, Some(&probe), &loads, &history, &outputs, scheme, cut);
    let (e_plain, e_split) = (
        worst_relative(&plain, &reference),
        worst_relative(&split, &reference),
    );
    println!(
        "tail 1e-3: no modes {} lags (tail {:.1e}), error {:.3} %; 10 modes {} lags (tail {:.1e}), error {:.3} %",
        plain_summary.lags,
        plain_summary.tail_ratio,
        100.0 * e_plain,
        split_summary.lags,
        split_summary.tail_ratio,
        100.0 * e_split
    );
    for s in [plain_summary, split_summary] {
        assert!(s.converged && s.tail_ratio <= 1e-3, "{s:?}");
    }
    assert!(
        split_summary.lags < history.values.len(),
        "{split_summary:?}"
    );
    assert!(
        split_summary.lags < plain_summary.lags / 2,
        "{split_summary:?} vs {plain_summary:?}"
    );
    assert!(e_plain < 1e-3 && e_split < 1e-3, "{e_plain} {e_split}");
    // A kernel cut far too early is visibly wrong: the error is there to be caught by the
    // validation against direct Newmark.
    let (short, _) = impulse_history(
        &sys,
        None,
        &loads,
        &history,
        &outputs,
        scheme,
        KernelLength {
            tolerance: 0.0,
            max_lags: 10,
        },
    );
    assert!(worst_relative(&short, &reference) > 0.1);
}

#[test]
fn a_cached_kernel_gives_the_same_bits_and_a_damaged_one_is_computed_again() {
    let n = 8;
    let model = plate(n);
    let mut sys = model.linear_system(false, Rayleigh::NONE);
    let modes = lowest_modes(&sys, 6, 0.0, 1e-12).unwrap();
    sys.damping = Rayleigh::from_two_frequencies(0.02, modes.omega_rad_s[0], modes.omega_rad_s[5]);
    let (loads, history) = impacts(&model);
    let outputs = stress_outputs(&model, n);
    let scheme = direct::NewmarkParams::AVERAGE_ACCELERATION;
    let length = KernelLength {
        tolerance: 1e-3,
        max_lags: 4000,
    };
    let dir = std::env::temp_dir().join(format!("brash-kernel-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |length| {
        impulse_history_cached(
            &sys,
            Some(&modes),
            &loads,
            &history,
            &outputs,
            scheme,
            length,
            Some(dir.clone()),
        )
    };
    let (first, s1) = run(length);
    assert!(!s1.from_cache, "an empty cache computes");
    let files = files_in(&dir);
    assert_eq!(
        files.len(),
        1,
        "one kernel file, no temporary left: {files:?}"
    );
    let (second, s2) = run(length);
    assert!(s2.from_cache, "the same inputs read the cache");
    assert_eq!(first, second, "the cached kernel gives the same bits");
    assert_eq!((s1.lags, s1.tail_ratio), (s2.lags, s2.tail_ratio));
    // One flipped byte in the middle of the kernel: refused, computed again, the same bits.
    let mut bytes = std::fs::read(&files[0]).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    std::fs::write(&files[0], &bytes).unwrap();
    let (third, s3) = run(length);
    assert!(!s3.from_cache, "a damaged file is not used");
    assert_eq!(first, third);
    assert!(
        run(length).1.from_cache,
        "and it was replaced by a good one"
    );
    // Another tolerance is another kernel: not read from this one's file.
    let (_, s4) = run(KernelLength {
        tolerance: 1e-2,
        ..length
    });
    assert!(!s4.from_cache);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The files in a cache directory.
fn files_in(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect()
}

/// Every bit of a set of modes: the frequencies, then the shapes.
fn mode_bits(m: &Modes) -> Vec<u64> {
    m.omega_rad_s
        .iter()
        .chain(m.shapes.iter().flatten())
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn cached_modes_are_the_solved_bits_and_a_damaged_file_is_solved_again() {
    let sys = plate(8).linear_system(true, Rayleigh::NONE);
    let dir = std::env::temp_dir().join(format!("brash-modes-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let solve = |count| lowest_modes_cached(Some(&dir), &sys, count, 0.0, 1e-10).unwrap();
    let plain = lowest_modes(&sys, 6, 0.0, 1e-10).unwrap();
    let (first, s1) = solve(6);
    assert_eq!(s1, ModesSource::Solved, "an empty cache solves");
    assert_eq!(
        mode_bits(&first),
        mode_bits(&plain),
        "and solves as without one"
    );
    let files = files_in(&dir);
    assert_eq!(
        files.len(),
        1,
        "one modes file, no temporary left: {files:?}"
    );
    let (second, s2) = solve(6);
    assert_eq!(
        s2,
        ModesSource::Cache,
        "the same structure and count read the cache"
    );
    assert_eq!(mode_bits(&second), mode_bits(&plain), "the same bits");
    assert_eq!(second.steps, plain.steps);
    // One flipped bit in a shape: refused, solved again (the same bits), the file replaced.
    let mut bytes = std::fs::read(&files[0]).unwrap();
    let at = bytes.len() - 100;
    bytes[at] ^= 0x01;
    std::fs::write(&files[0], &bytes).unwrap();
    let (third, s3) = solve(6);
    assert_eq!(s3, ModesSource::Solved, "a damaged file is not used");
    assert_eq!(mode_bits(&third), mode_bits(&plain));
    assert_eq!(
        solve(6).1,
        ModesSource::Cache,
        "and it was replaced by a good one"
    );
    // Another count is another solve (another file); a changed stiffness another structure.
    assert_eq!(solve(4).1, ModesSource::Solved);
    let mut stiffer = sys.clone();
    stiffer.stiffness.iter_mut().for_each(|k| *k *= 1.5);
    let (modes, source) = lowest_modes_cached(Some(&dir), &stiffer, 6, 0.0, 1e-10).unwrap();
    assert_eq!(
        source,
        ModesSource::Solved,
        "a stiffer plate is not read from the other's file"
    );
    let ratio = modes.omega_rad_s[0] / plain.omega_rad_s[0];
    assert!(
        (ratio - 1.5f64.sqrt()).abs() < 1e-9,
        "its frequencies are its own: {ratio}"
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}
