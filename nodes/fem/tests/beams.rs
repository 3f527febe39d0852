//! Beams (issue 5): a cantilever's tip deflection with bending and shear against
//! P L³/(3EI) + P L/(κGA), and the natural frequencies of a simply supported beam against the
//! closed form with shear deformation (rotary inertia left out, as in the element's mass),
//! ω_n² = ω_EB² / (1 + (nπ/L)² EI/(κGA)), ω_EB = (nπ/L)² √(EI/ρA), converging under refinement;
//! bad input named.

use brash_fem::beam::BeamSection;
use brash_fem::frame::{Frame, FrameBeam, FrameError};
use nalgebra::DVector;

/// A straight beam along x of `n` elements from 0 to `l`.
fn line(n: usize, l: f64, section: BeamSection) -> Frame {
    Frame {
        nodes: (0..=n)
            .map(|k| [l * k as f64 / n as f64, 0.0, 0.0])
            .collect(),
        beams: (0..n)
            .map(|k| FrameBeam {
                a: k,
                b: k + 1,
                section,
                up: [0.0, 1.0, 0.0],
            })
            .collect(),
        fixed: Vec::new(),
    }
}

#[test]
fn a_cantilever_deflects_by_bending_plus_shear() {
    // A deep steel bar (L/h = 3) where shear is about a twelfth of the deflection.
    let (l, b, h) = (0.3, 0.05, 0.1);
    let s = BeamSection::rectangle(b, h, 2.06e11, 0.3, 7850.0);
    for n in [1, 4] {
        let mut frame = line(n, l, s);
        frame.fixed = (0..6).map(|d| (0, d)).collect();
        let p = 1.0e4;
        let mut f = DVector::zeros(6 * (n + 1));
        f[6 * n + 2] = -p; // along −z: bending about y, I = b h³/12
        let u = frame.solve_static(&f).unwrap();
        let bending = p * l.powi(3) / (3.0 * s.young_pa * s.iy_m4);
        let shear = p * l / (s.shear_factor_z * s.shear_pa * s.area_m2);
        let expected = bending + shear;
        let w = -u[6 * n + 2];
        assert!(
            (w / expected - 1.0).abs() < 1e-9,
            "{n} elements: {w:e} m, expected {expected:e} m ({:.1} % shear)",
            100.0 * shear / expected
        );
        assert!(shear / expected > 0.05, "shear matters in this bar");
        // The tip rotation is the bending one, P L² / (2EI) (shear adds none at the tip).
        let theta = u[6 * n + 4];
        let expected_theta = p * l * l / (2.0 * s.young_pa * s.iy_m4);
        assert!(
            (theta / expected_theta - 1.0).abs() < 1e-9,
            "{theta} vs {expected_theta}"
        );
    }
}

#[test]
fn a_simply_supported_beam_has_the_analytic_bending_frequencies() {
    // L/h = 20, so that shear lowers the third mode by about 2 %. Only bending in the x–z plane
    // is left free (v, θx, θz fixed).
    let (l, b, h) = (2.0, 0.1, 0.1);
    let s = BeamSection::rectangle(b, h, 2.06e11, 0.3, 7850.0);
    let exact = |k: usize| {
        let kl = k as f64 * std::f64::consts::PI / l;
        let eb = kl * kl * (s.young_pa * s.iy_m4 / (s.density_kg_m3 * s.area_m2)).sqrt();
        let shear = kl * kl * s.young_pa * s.iy_m4 / (s.shear_factor_z * s.shear_pa * s.area_m2);
        eb / (1.0 + shear).sqrt()
    };
    let mut errors = Vec::new();
    for n in [8, 16] {
        let mut frame = line(n, l, s);
        for node in 0..=n {
            for d in [0, 1, 3, 5] {
                frame.fixed.push((node, d));
            }
        }
        frame.fixed.push((0, 2));
        frame.fixed.push((n, 2));
        let w = frame.natural_frequencies(false).unwrap();
        let err: Vec<f64> = (1..=3).map(|k| (w[k - 1] / exact(k) - 1.0).abs()).collect();
        for (k, e) in err.iter().enumerate() {
            assert!(
                *e < 0.01,
                "{n} elements, mode {}: {} vs {}",
                k + 1,
                w[k],
                exact(k + 1)
            );
        }
        errors.push(err[2]);
    }
    // Converging: the third mode's error falls with refinement.
    assert!(errors[1] < 0.5 * errors[0], "{errors:?}");
}

#[test]
fn an_unconstrained_frame_and_a_bad_beam_are_named() {
    let s = BeamSection::rectangle(0.02, 0.05, 2.06e11, 0.3, 7850.0);
    let frame = line(2, 1.0, s);
    let f = DVector::zeros(18);
    assert_eq!(frame.solve_static(&f), Err(FrameError::Unconstrained));
    let mut bad = line(2, 1.0, s);
    bad.beams[1].up = [1.0, 0.0, 0.0];
    bad.fixed = (0..6).map(|d| (0, d)).collect();
    assert_eq!(
        bad.solve_static(&f).unwrap_err().to_string(),
        "beam 1: its ends coincide or its 'up' vector lies along it"
    );
    let mut missing = line(2, 1.0, s);
    missing.beams[0].b = 7;
    assert!(
        missing
            .solve_static(&f)
            .unwrap_err()
            .to_string()
            .contains("beam 0: node 7: no such node")
    );
}
