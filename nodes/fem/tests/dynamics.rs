//! Dynamics (issue 5): shift-invert Lanczos against the analytic frequencies of a simply
//! supported plate and against a dense eigen-solution; modal superposition with static
//! correction against direct Newmark for an ice-impact history; the quasi-static response as the
//! slow limit.

use brash_fem::dynamics::lanczos::lowest_modes;
use brash_fem::dynamics::modal::{ModalResponse, QuasiStatic};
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
    let direct = direct::respond(&sys, &loads, &history, &outputs).unwrap();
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
