//! Clumps: inertia of a non-overlapping clump against the analytic value, an overlapping one
//! against an analytic union, and a free clump spinning about a non-principal axis.

use brash_dem::clump::{ClumpSphere, FreeRotor, mass_properties};
use nalgebra::{UnitQuaternion, Vector3};

const PI: f64 = std::f64::consts::PI;

#[test]
fn non_overlapping_clump_has_the_analytic_inertia() {
    // Two spheres of radius r, centres ±d on x: I_xx = 2·(2/5) m r², I_yy = 2·((2/5) m r² + m d²).
    let (r, d) = (0.5, 1.2);
    let s = [
        ClumpSphere {
            center_m: [-d, 0.0, 0.0],
            radius_m: r,
        },
        ClumpSphere {
            center_m: [d, 0.0, 0.0],
            radius_m: r,
        },
    ];
    let p = mass_properties(&s, 1e-3);
    let m = 4.0 / 3.0 * PI * r.powi(3);
    assert_eq!(p.relative_error, 0.0);
    assert!((p.volume_m3 - 2.0 * m).abs() < 1e-12);
    assert!((p.inertia_m5[(0, 0)] - 2.0 * 0.4 * m * r * r).abs() < 1e-12);
    assert!((p.inertia_m5[(1, 1)] - 2.0 * (0.4 * m * r * r + m * d * d)).abs() < 1e-12);
    assert!(p.inertia_m5[(0, 1)].abs() < 1e-12);
}

#[test]
fn overlapping_spheres_are_not_counted_twice() {
    // Two unit spheres with centres 1 apart: the union's volume is 2·(4/3)π − the lens
    // π (4R + d)(2R − d)² / 12 = 2.5 π·… computed from the formula.
    let (r, d) = (1.0f64, 1.0f64);
    let s = [
        ClumpSphere {
            center_m: [0.0, 0.0, 0.0],
            radius_m: r,
        },
        ClumpSphere {
            center_m: [d, 0.0, 0.0],
            radius_m: r,
        },
    ];
    let tol = 1e-3;
    let p = mass_properties(&s, tol);
    let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    let union = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
    assert!(
        ((p.volume_m3 - union) / union).abs() < 5.0 * tol,
        "{} vs {union} (est. error {})",
        p.volume_m3,
        p.relative_error
    );
    assert!((p.centroid_m.x - 0.5).abs() < 1e-3 && p.centroid_m.y.abs() < 1e-9);
    // Symmetric about x: the principal axes are x and two in the y–z plane.
    assert!(
        (p.principal_axes.column(0).x.abs() - 1.0).abs() < 1e-6
            || (p.principal_axes.column(2).x.abs() - 1.0).abs() < 1e-6
    );
}

#[test]
fn a_free_clump_spinning_about_a_non_principal_axis_conserves_energy_and_momentum() {
    // A three-sphere L-shaped clump (asymmetric top), spun about a skew axis, 10⁵ steps.
    let s = [
        ClumpSphere {
            center_m: [0.0, 0.0, 0.0],
            radius_m: 0.3,
        },
        ClumpSphere {
            center_m: [0.7, 0.0, 0.0],
            radius_m: 0.25,
        },
        ClumpSphere {
            center_m: [0.0, 0.5, 0.0],
            radius_m: 0.2,
        },
    ];
    let p = mass_properties(&s, 1e-3);
    let density = 910.0;
    let inertia = p.principal_m5 * density;
    assert!(
        inertia[0] < inertia[1] && inertia[1] < inertia[2],
        "an asymmetric top: {inertia:?}"
    );
    let omega_body = Vector3::new(3.0, 1.0, 2.0); // not along a principal axis
    let mut rotor = FreeRotor {
        orientation: UnitQuaternion::identity(),
        body_momentum: inertia.component_mul(&omega_body),
        inertia,
    };
    let (e0, l0) = (rotor.energy_j(), rotor.world_momentum());
    let dt = 1e-4;
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..100_000 {
        rotor.step(dt);
        worst.0 = worst.0.max(((rotor.energy_j() - e0) / e0).abs());
        worst.1 = worst
            .1
            .max((rotor.world_momentum() - l0).norm() / l0.norm());
    }
    assert!(worst.0 < 1e-6, "energy drift {}", worst.0);
    assert!(worst.1 < 1e-6, "angular momentum drift {}", worst.1);
    // It really tumbles: the body-frame momentum moved.
    let l_body_end = rotor.body_momentum;
    assert!((l_body_end - inertia.component_mul(&omega_body)).norm() > 1e-3 * l0.norm());
}
