//! The FEM stage without transport (issue 15's validity checks): fed a hull mesh and panel loads
//! in memory, it flags a hot-spot stress above yield and a reduced model over its error budget,
//! and stays silent within them.

use brash_fem::dynamics::stream::Method;
use brash_fem::hotspot::{HotSpot, Surface};
use brash_fem::params::FemParams;
use brash_fem::problems;
use brash_fem::shell::ShellSection;
use brash_fem::ship::ShipStructure;
use brash_fem::stage::{FemModel, FemStage};
use brash_schemas::messages::{HullTriangle, PanelIceLoad};
use brash_schemas::validity;

/// A cantilever strip 1 m × 0.2 m × 20 mm (t × t mesh) with a hot spot at the toe 0.3 m from
/// the clamp, and one hull panel covering its free half.
fn strip() -> (ShipStructure, Vec<HullTriangle>) {
    let (l, b, t) = (1.0, 0.2, 0.02);
    let (s, _) = problems::cantilever_strip(
        l,
        b,
        (l / t) as usize,
        (b / t) as usize,
        ShellSection::steel(t),
        [0.0; 3],
    );
    let hot_spots = vec![HotSpot {
        name: "toe".into(),
        toe_m: [0.3, 0.01, 0.0],
        direction: [1.0, 0.0, 0.0],
        surface: Surface::Top,
    }];
    let (y0, y1) = (-0.5 * b, 0.5 * b);
    let tri = |v: [[f64; 3]; 3]| HullTriangle {
        panel_id: 7,
        reserved: 0,
        vertices_m: v,
    };
    let mesh = vec![
        tri([[0.5, y0, 0.0], [1.0, y0, 0.0], [1.0, y1, 0.0]]),
        tri([[0.5, y0, 0.0], [1.0, y1, 0.0], [0.5, y1, 0.0]]),
    ];
    (
        ShipStructure {
            structure: s,
            hot_spots,
        },
        mesh,
    )
}

fn settings(method: Method, budget: f64) -> brash_fem::stage::FemSettings {
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let params = FemParams {
        method,
        modes: 3,
        validation_s: 0.05,
        validation_budget: budget,
        max_panel_distance_m: Some(0.01),
        ..Default::default()
    };
    params.settings(&hull, 1e-3).unwrap()
}

/// Steps `n` samples of a downward force `force_n` on the panel; the stresses and flags.
fn run(model: &FemModel, mesh: &[HullTriangle], force_n: f64, n: usize) -> Vec<(f64, u32)> {
    let mut stage = FemStage::new(model).unwrap();
    stage.set_hull_mesh(mesh);
    (0..n)
        .map(|k| {
            let load = PanelIceLoad {
                panel_id: 7,
                force_n: [0.0, 0.0, -force_n],
                ..Default::default()
            };
            let y = stage.on_loads(k as f64 * 1e-3, &[load]).unwrap();
            (y[0].stress_pa, y[0].flags)
        })
        .collect()
}

#[test]
fn a_stress_above_yield_is_flagged_and_one_below_is_not() {
    // The panel's resultant acts 0.75 m from the clamp, 0.45 m beyond the toe: quasi-statically
    // σ = 6 F (0.75 − 0.3) / (b t²) = 33.75 kPa per N at the toe (top surface). 5 kN there is
    // 169 MPa; 15 kN is 506 MPa, beyond the 355 MPa yield. Quasi-static, so the sample is the
    // load's.
    let (ship, mesh) = strip();
    let model = FemModel::new(
        settings(Method::QuasiStatic, 0.1),
        &brash_hull::HullParams::ice_class_cargo_120m(),
        Some(ship),
    )
    .unwrap();
    let low = run(&model, &mesh, 5e3, 3);
    let expected = 6.0 * 5e3 * 0.45 / (0.2 * 0.02 * 0.02);
    assert!(
        (low[2].0 / expected - 1.0).abs() < 0.02,
        "{} vs {expected}",
        low[2].0
    );
    assert!(low.iter().all(|s| s.1 == 0), "{low:?}");
    let high = run(&model, &mesh, 15e3, 3);
    assert!(
        high.iter().all(|s| s.1 & validity::ABOVE_YIELD != 0),
        "{high:?}"
    );
    let mut stage = FemStage::new(&model).unwrap();
    stage.set_hull_mesh(&mesh);
    let load = PanelIceLoad {
        panel_id: 7,
        force_n: [0.0, 0.0, -15e3],
        ..Default::default()
    };
    stage.on_loads(0.0, &[load]).unwrap();
    let report = stage.report();
    assert!(!report.is_valid());
    let first = report.first_above_yield.unwrap();
    assert_eq!((first.time_s, first.hot_spot_id), (0.0, 1));
    assert!(first.value > 355e6 && first.limit == 355e6);
}

#[test]
fn a_reduced_model_over_its_budget_is_flagged_after_its_window() {
    // Three modes with their static correction against direct Newmark for a suddenly applied
    // load: a small error (the modes above the third ring a little), here over a budget set at
    // 0.2 % to see the check work: the stresses are flagged from the end of the 50 ms window on
    // (it starts at the first load, 5 ms in), not before.
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let model = FemModel::new(settings(Method::Modal, 0.002), &hull, Some(ship)).unwrap();
    let mut stage = FemStage::new(&model).unwrap();
    stage.set_hull_mesh(&mesh);
    let mut flags = Vec::new();
    for k in 0..100 {
        let f = if k >= 5 { 1e3 } else { 0.0 };
        let load = PanelIceLoad {
            panel_id: 7,
            force_n: [0.0, 0.0, -f],
            ..Default::default()
        };
        flags.push(stage.on_loads(k as f64 * 1e-3, &[load]).unwrap()[0].flags);
    }
    let report = stage.report();
    let error = report.error_against_direct.as_ref().unwrap()[0];
    println!(
        "3 modes against direct Newmark over 50 ms: {:.2} % of the peak",
        100.0 * error
    );
    assert!(error > 0.002 && error < 0.05, "{error}");
    assert!(flags[..55].iter().all(|f| *f == 0), "{flags:?}");
    assert!(
        flags[56..]
            .iter()
            .all(|f| *f & validity::REDUCED_MODEL != 0),
        "{flags:?}"
    );
    assert!(report.reduced_model_over_budget.is_some());
}

#[test]
fn the_loads_flags_pass_through_to_the_stresses() {
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let model = FemModel::new(settings(Method::QuasiStatic, 0.1), &hull, Some(ship)).unwrap();
    let mut stage = FemStage::new(&model).unwrap();
    stage.set_hull_mesh(&mesh);
    let load = PanelIceLoad {
        panel_id: 7,
        flags: validity::JAM,
        force_n: [0.0, 0.0, -10.0],
        ..Default::default()
    };
    assert_eq!(
        stage.on_loads(0.0, &[load]).unwrap()[0].flags,
        validity::JAM
    );
}

#[test]
fn the_ritz_method_follows_direct_newmark_on_the_strip() {
    // The same suddenly applied load: the panel's six traction patterns and two Krylov blocks
    // each hold its static response exactly and the first ringing; its error against direct
    // Newmark over the 50 ms window is well inside a 10 % budget, and nothing is flagged.
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let model = FemModel::new(settings(Method::Ritz, 0.10), &hull, Some(ship)).unwrap();
    let mut stage = FemStage::new(&model).unwrap();
    stage.set_hull_mesh(&mesh);
    step_load(&mut stage, 100);
    let report = stage.report();
    let error = report.error_against_direct.as_ref().unwrap()[0];
    println!(
        "Ritz (2 blocks) against direct Newmark over 50 ms: {:.3} % of the peak",
        100.0 * error
    );
    assert!(error < 0.01, "{error}");
    assert_eq!(report.flags, 0);
    assert!(report.reduced_model_over_budget.is_none());
}

#[test]
fn the_ritz_method_with_the_modes_first_follows_direct_newmark_on_the_strip() {
    // The same load with the strip's three kept modes put into the basis before the panel's
    // blocks (ritz_modes = 3): with one block per pattern the error falls by an order of
    // magnitude, well inside the budget.
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let error_with = |ritz_modes: usize| {
        let mut settings = settings(Method::Ritz, 0.10);
        settings.ritz_blocks = 1;
        settings.ritz_modes = ritz_modes;
        let model = FemModel::new(settings, &hull, Some(ship.clone())).unwrap();
        let mut stage = FemStage::new(&model).unwrap();
        stage.set_hull_mesh(&mesh);
        step_load(&mut stage, 100);
        let report = stage.report();
        assert_eq!(report.flags, 0, "ritz_modes = {ritz_modes}");
        report.error_against_direct.as_ref().unwrap()[0]
    };
    let (without, with) = (error_with(0), error_with(3));
    println!(
        "Ritz (1 block) against direct Newmark over 50 ms: {:.3} % without the modes, {:.3} % with them",
        100.0 * without,
        100.0 * with
    );
    // (Measured: 1.23 % without, 0.11 % with.)
    assert!(with < 0.005, "{with}");
    assert!(with < 0.5 * without, "{with} against {without}");
}

#[test]
fn a_run_shorter_than_its_validation_window_still_reports_a_reduced_model_over_budget() {
    // 30 ms run inside a 50 ms window: the error of the three modes is what was compared, and
    // over its 0.2 % budget the report flags it (it used to pass unnoticed).
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let model = FemModel::new(settings(Method::Modal, 0.002), &hull, Some(ship)).unwrap();
    let mut stage = FemStage::new(&model).unwrap();
    stage.set_hull_mesh(&mesh);
    step_load(&mut stage, 30);
    let report = stage.report();
    assert!(report.reduced_model_over_budget.is_some(), "{report:?}");
    assert!(report.flags & validity::REDUCED_MODEL != 0);
}

/// `samples` samples of a 1 kN downward force on panel 7 applied from the sixth on, 1 ms apart.
fn step_load(stage: &mut FemStage, samples: usize) {
    for k in 0..samples {
        let f = if k >= 5 { 1e3 } else { 0.0 };
        let load = PanelIceLoad {
            panel_id: 7,
            force_n: [0.0, 0.0, -f],
            ..Default::default()
        };
        stage.on_loads(k as f64 * 1e-3, &[load]).unwrap();
    }
}

#[test]
fn a_damping_band_in_hz_keeps_the_damping_when_the_modes_kept_change() {
    // Rayleigh damping from the first and last kept mode moves with `modes`; given as a band
    // in Hz it does not: ζ(2π f) = damping_ratio at both ends of the band, whatever `modes` is.
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let model = |modes: usize, band: Option<[f64; 2]>| {
        let params = FemParams {
            method: Method::Modal,
            modes,
            damping_band_hz: band,
            max_panel_distance_m: Some(0.01),
            ..Default::default()
        };
        let settings = params.settings(&hull, 1e-3).unwrap();
        FemModel::new(settings, &hull, Some(strip().0)).unwrap()
    };
    let (a, b) = (model(3, None), model(6, None));
    assert_ne!(
        a.system.damping, b.system.damping,
        "the default follows the modes"
    );
    let band = [20.0, 400.0];
    let (a, b) = (model(3, Some(band)), model(6, Some(band)));
    assert_eq!(a.system.damping, b.system.damping);
    for f in band {
        let zeta = a.system.damping.ratio_at(std::f64::consts::TAU * f);
        assert!((zeta - 0.02).abs() < 1e-12, "ζ at {f} Hz = {zeta}");
    }
    // A band the wrong way round is refused naming the key.
    let err = FemParams {
        damping_band_hz: Some([400.0, 20.0]),
        ..Default::default()
    }
    .settings(&hull, 1e-3)
    .unwrap_err();
    assert!(err.to_string().contains("damping_band_hz"), "{err}");
}

/// The stresses of `samples` samples of a 1 kN downward force on panel 7 applied from sample
/// `first_loaded` on (1 ms apart), and the stage's report.
fn step_load_history(
    model: &FemModel,
    mesh: &[HullTriangle],
    samples: usize,
    first_loaded: usize,
) -> (Vec<f64>, brash_fem::stage::FemReport) {
    let mut stage = FemStage::new(model).unwrap();
    stage.set_hull_mesh(mesh);
    let stresses = (0..samples)
        .map(|k| {
            let f = if k >= first_loaded { 1e3 } else { 0.0 };
            let load = PanelIceLoad {
                panel_id: 7,
                force_n: [0.0, 0.0, -f],
                ..Default::default()
            };
            stage.on_loads(k as f64 * 1e-3, &[load]).unwrap()[0].stress_pa
        })
        .collect();
    (stresses, stage.report())
}

/// The worst |stress − reference| over the samples `window`, relative to the reference's peak
/// there, and that peak (Pa): what the stage's validation reports, measured by hand.
fn error_over(stresses: &[f64], reference: &[f64], window: std::ops::Range<usize>) -> (f64, f64) {
    let peak = reference[window.clone()]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = stresses[window.clone()]
        .iter()
        .zip(&reference[window])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    (worst / peak, peak)
}

/// The impulse method on the strip: its kernel at most `max_s` long, no cache.
fn impulse_settings(max_s: f64, budget: f64) -> brash_fem::stage::FemSettings {
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    FemParams {
        method: Method::Impulse,
        modes: 3,
        validation_s: 0.05,
        validation_budget: budget,
        impulse_max_s: max_s,
        kernel_cache: brash_fem::params::KernelCache::Default(false),
        max_panel_distance_m: Some(0.01),
        ..Default::default()
    }
    .settings(&hull, 1e-3)
    .unwrap()
}

#[test]
fn the_impulse_method_is_direct_newmark_on_the_strip_and_reports_the_error_it_has() {
    // With a kernel longer than the 100 ms run nothing is truncated: the stresses are direct
    // Newmark's to rounding, and the report's error against its own direct Newmark says so.
    // With a kernel cut at 5 ms the modes above the three kept ones lose their ringing: the
    // answer is visibly off (about 1 %) — and the report measures exactly that error (the same
    // as comparing the two runs by hand); over a 0.2 % budget it is flagged.
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let direct = FemModel::new(settings(Method::Direct, 0.10), &hull, Some(ship.clone())).unwrap();
    let (reference, _) = step_load_history(&direct, &mesh, 100, 5);
    // The 50 ms window from the first load (the sixth sample) on.
    let window_error = |stresses: &[f64]| error_over(stresses, &reference, 5..56).0;
    for (max_s, exact) in [(1.0, true), (0.005, false)] {
        let budget = if exact { 0.10 } else { 0.002 };
        let model =
            FemModel::new(impulse_settings(max_s, budget), &hull, Some(ship.clone())).unwrap();
        let (stresses, report) = step_load_history(&model, &mesh, 100, 5);
        let reported = report.error_against_direct.as_ref().unwrap()[0];
        let measured = window_error(&stresses);
        let kernel = report
            .kernel
            .expect("the impulse method reports its kernel");
        println!(
            "kernel ≤ {max_s} s: {} lags, tail {:.1e}; error reported {reported:.3e}, measured {measured:.3e}",
            kernel.lags, kernel.tail_ratio
        );
        assert!(
            (reported - measured).abs() <= 1e-12 + 1e-9 * measured,
            "{reported} vs {measured}"
        );
        if exact {
            assert!(kernel.converged, "{kernel:?}");
            let whole = stresses
                .iter()
                .zip(&reference)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(whole < 1e-9 * peak, "{whole} of {peak}");
            assert_eq!(report.flags, 0);
        } else {
            assert_eq!(kernel.lags, 5);
            assert!(!kernel.converged);
            assert!(reported > 0.002, "{reported}");
            assert!(report.flags & validity::REDUCED_MODEL != 0);
        }
    }
}

#[test]
fn the_validation_window_starts_at_the_first_load_and_measures_what_it_reports() {
    // The ice reaches the bow well after the run starts (at 3 kn, seconds in): a window from the
    // first sample would compare two answers at rest. Here the load comes at 60 ms, after a
    // 50 ms window from the first sample would have ended: the window runs 60-110 ms, and the
    // error it reports is the one measured by hand against direct Newmark run on its own from
    // the first sample — the direct answer beside the reduced one is exactly that one. With no
    // load at all nothing is compared, and the report says so (no error, no start).
    let (ship, mesh) = strip();
    let hull = brash_hull::HullParams::ice_class_cargo_120m();
    let direct = FemModel::new(settings(Method::Direct, 0.10), &hull, Some(ship.clone())).unwrap();
    let modal = FemModel::new(settings(Method::Modal, 0.10), &hull, Some(ship)).unwrap();
    let (reference, direct_report) = step_load_history(&direct, &mesh, 150, 60);
    assert!(direct_report.validation_start_s.is_none());
    let (stresses, report) = step_load_history(&modal, &mesh, 150, 60);
    let (measured, peak) = error_over(&stresses, &reference, 60..111);
    let reported = report.error_against_direct.as_ref().unwrap()[0];
    println!("3 modes, load from 60 ms: error reported {reported:.6e}, measured {measured:.6e}");
    assert_eq!(report.validation_start_s, Some(0.060));
    assert_eq!(report.validation_samples, 51);
    assert!(peak > 0.0 && reported > 0.0);
    assert_eq!(
        reported, measured,
        "the same bits as direct Newmark on its own"
    );
    assert_eq!(report.validation_direct_peak_pa.as_ref().unwrap()[0], peak);

    let (_, unloaded) = step_load_history(&modal, &mesh, 150, 150);
    assert_eq!(unloaded.validation_samples, 0);
    assert!(unloaded.error_against_direct.is_none());
    assert!(unloaded.validation_start_s.is_none());
}
