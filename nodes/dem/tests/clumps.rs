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

fn l_shape() -> [ClumpSphere; 3] {
    [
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
    ]
}

fn dry(dt: f64, walls: Vec<brash_dem::system::Wall>) -> brash_dem::system::SceneSettings {
    use brash_dem::material::Material;
    brash_dem::system::SceneSettings {
        material: Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        },
        wall: Material {
            young_pa: 2e11,
            poisson: 0.3,
            density_kg_m3: 7850.0,
        },
        restitution: 0.3,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls,
        dt_s: dt,
    }
}

#[test]
fn a_free_clump_in_the_stepper_conserves_energy_and_momentum_over_1e5_steps() {
    use brash_dem::particles::Ice;
    use brash_dem::system::Stepper;
    let shape = l_shape();
    let p = mass_properties(&shape, 1e-3);
    let mut settings = dry(1e-4, vec![]);
    settings.gravity_m_s2 = [0.0; 3];
    let mut ice = Ice::default();
    let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
    ice.add_clump(&shape, &p, 910.0, [1.0, 2.0, 3.0], q, 7, 0);
    // Spin about a skew world axis, and drift.
    let c = &mut ice.clumps[0];
    let w_body = Vector3::new(3.0, 1.0, 2.0);
    let inertia = Vector3::from(c.inertia_kg_m2);
    c.angular_momentum = (c.orientation * inertia.component_mul(&w_body)).into();
    c.velocity_m_s = [0.1, 0.0, 0.0];
    let e0 = c.rotational_energy_j();
    let l0 = Vector3::from(c.angular_momentum);
    let mut stepper = Stepper::new(&settings);
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..100_000 {
        stepper.advance(&mut ice, None, &settings);
        let c = &ice.clumps[0];
        worst.0 = worst.0.max((c.rotational_energy_j() / e0 - 1.0).abs());
        worst.1 = worst
            .1
            .max((Vector3::from(c.angular_momentum) - l0).norm() / l0.norm());
    }
    assert!(worst.0 < 1e-6, "energy drift {}", worst.0);
    assert!(worst.1 < 1e-6, "angular momentum drift {}", worst.1);
    // The members followed the body rigidly: their distances are those of the shape.
    let s = &ice.spheres;
    let d01 = (0..3)
        .map(|k| (s.position_m[0][k] - s.position_m[1][k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((d01 - 0.7).abs() < 1e-9, "{d01}");
    assert!((ice.clumps[0].position_m[0] - (1.0 + 0.1 * 10.0)).abs() < 1e-9);
}

#[test]
fn a_clump_dropped_on_the_floor_comes_to_rest_and_its_energy_is_accounted_for() {
    use brash_dem::particles::Ice;
    use brash_dem::system::{Stepper, Wall};
    use brash_dem::timestep::rayleigh_time_s;
    let shape = l_shape();
    let p = mass_properties(&shape, 1e-3);
    let floor = Wall {
        point_m: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
    };
    let settings0 = dry(1.0, vec![floor]);
    // The ledger's dissipation is estimated from half-step velocities: an O(Δt) error that grows
    // with the damping (e = 0.3 here); 0.05 T_R keeps it within the 2 % asked below.
    let dt = 0.05 * rayleigh_time_s(&settings0.material, 0.2);
    let settings = brash_dem::system::SceneSettings {
        dt_s: dt,
        ..settings0
    };
    let mut ice = Ice::default();
    let q = UnitQuaternion::from_euler_angles(0.5, 0.4, 0.0);
    ice.add_clump(&shape, &p, 910.0, [0.0, 0.0, 1.0], q, 0, 0);
    ice.clumps[0].angular_momentum = [0.0, 5.0, 0.0];
    let mut stepper = Stepper::new(&settings);
    stepper.advance(&mut ice, None, &settings);
    let e0 = stepper.energy.total();
    let mut worst_balance = 0.0f64;
    for _ in 0..(3.0 / dt) as usize {
        stepper.advance(&mut ice, None, &settings);
        let l = &stepper.ledger;
        let balance = stepper.energy.total() + l.dissipated_j() - l.supplied_j() - e0;
        worst_balance = worst_balance.max(balance.abs() / e0.abs());
        for (i, x) in ice.spheres.position_m.iter().enumerate() {
            assert!(
                x[2] > 0.5 * ice.spheres.radius_m[i],
                "sphere {i} sank into the floor: {x:?}"
            );
        }
    }
    let c = &ice.clumps[0];
    let speed = Vector3::from(c.velocity_m_s).norm();
    let spin = Vector3::from(c.angular_velocity_rad_s()).norm();
    assert!(
        speed < 1e-3 && spin < 1e-2,
        "not at rest: {speed} m/s, {spin} rad/s"
    );
    // At rest on its three spheres: all three touch the floor (a stable pose for this shape).
    for i in 0..3 {
        let z = ice.spheres.position_m[i][2];
        assert!(
            (z - ice.spheres.radius_m[i]).abs() < 0.02 * ice.spheres.radius_m[i],
            "sphere {i} at z = {z}"
        );
    }
    assert!(
        worst_balance < 0.02,
        "kinetic + potential + elastic + dissipated drifted by {worst_balance} of the initial energy"
    );
    assert!(stepper.ledger.dissipated_j() > 0.5 * e0);
}
