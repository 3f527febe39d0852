//! Parallel bonds in the stepper: a cantilever chain of bonded spheres against its discrete
//! analytic deflection, two-particle stiffness reached by the dynamics, and bonds breaking at
//! the load their criterion gives (tension, and shear through twist).

#![allow(clippy::needless_range_loop)]

use brash_dem::bond::{BondFailure, BondProperties, BondState};
use brash_dem::material::Material;
use brash_dem::particles::{Bond, Ice};
use brash_dem::system::{SceneSettings, Spheres, Stepper};

const ICE: Material = Material {
    young_pa: 5e7,
    poisson: 0.3,
    density_kg_m3: 910.0,
};

fn settings(dt: f64) -> SceneSettings {
    SceneSettings {
        material: ICE,
        wall: ICE,
        restitution: 0.5,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0; 3],
        walls: vec![],
        dt_s: dt,
    }
}

fn bond_props(r: f64) -> BondProperties {
    BondProperties {
        radius_m: r,
        normal_stiffness_pa_m: 1e9,
        shear_stiffness_pa_m: 4e8,
        tensile_strength_pa: 1e12,
        shear_strength_pa: 1e12,
        friction: 0.0,
    }
}

/// A straight chain of `n` touching spheres of radius `r` along x, bonded neighbour to
/// neighbour, sphere 0 clamped (kinematic at rest).
fn chain(n: usize, r: f64, p: BondProperties) -> Ice {
    let mut s = Spheres::default();
    for k in 0..n {
        s.push([2.0 * r * k as f64, 0.0, 0.0], r);
    }
    s.kinematic[0] = true;
    let mut ice = Ice::from_spheres(s);
    for k in 1..n {
        ice.bonds.push(Bond {
            i: (k - 1) as u32,
            j: k as u32,
            properties: p,
            state: BondState::default(),
        });
    }
    ice
}

/// Steps with mass-proportional damping (rate `c_per_s`) added as an external load, the
/// `load` applied on top, for `steps` steps (dynamic relaxation to the static state).
fn relax(
    ice: &mut Ice,
    stepper: &mut Stepper,
    settings: &SceneSettings,
    c_per_s: f64,
    steps: usize,
    load: impl Fn(usize, &mut Vec<[f64; 3]>, &mut Vec<[f64; 3]>),
) -> Relaxed {
    let n = ice.spheres.len();
    let mut rotation = vec![[0.0; 3]; n];
    for step in 0..steps {
        let s = &ice.spheres;
        let mut f = vec![[0.0; 3]; n];
        let mut t = vec![[0.0; 3]; n];
        for i in 0..n {
            let m = ICE.sphere_mass_kg(s.radius_m[i]);
            let inertia = 0.4 * m * s.radius_m[i].powi(2);
            for k in 0..3 {
                f[i][k] = -c_per_s * m * s.velocity_m_s[i][k];
                t[i][k] = -c_per_s * inertia * s.angular_velocity_rad_s[i][k];
            }
        }
        load(step, &mut f, &mut t);
        ice.external.sphere_force_n = f;
        ice.external.sphere_torque_nm = t;
        stepper.advance(ice, None, settings);
        for i in 0..n {
            for k in 0..3 {
                rotation[i][k] += ice.spheres.angular_velocity_rad_s[i][k] * settings.dt_s;
            }
        }
        if !stepper.broken_bonds.is_empty() {
            return Relaxed {
                broke: true,
                rotation,
            };
        }
    }
    Relaxed {
        broke: false,
        rotation,
    }
}

/// What [`relax`] ends with.
struct Relaxed {
    /// A bond broke (the run stopped there).
    broke: bool,
    /// Rotation of each sphere, ∫ω dt, rad.
    rotation: Vec<[f64; 3]>,
}

#[test]
fn a_cantilever_chain_of_bonded_spheres_deflects_as_its_discrete_analytic_law() {
    // Ten spheres, the first clamped, a tip load P along −z.
    let (n, r, p_tip) = (10usize, 0.05, 1.0);
    let props = bond_props(r);
    let mut ice = chain(n, r, props);
    let dt = 2e-5;
    let settings = settings(dt);
    let mut stepper = Stepper::new(&settings);
    relax(
        &mut ice,
        &mut stepper,
        &settings,
        60.0,
        40_000,
        |_, f, _| {
            f[n - 1][2] -= p_tip;
        },
    );
    // Discrete analytic solution: bond k (between spheres k−1 and k, centre at (k − ½) L) carries
    // shear P and moment M_k = P (n − 1 − k + ½) L; it turns by M_k / (k̄_n I) and shears by
    // P / (k̄_s A) at the disc, so w_k = w_{k−1} + (L/2)(θ_{k−1} + θ_k) + P / (k̄_s A).
    let l = 2.0 * r;
    let (a, inertia) = (props.area_m2(), props.inertia_m4());
    let (mut theta, mut w) = (0.0f64, 0.0f64);
    let mut expected = vec![0.0; n];
    for k in 1..n {
        let moment = p_tip * ((n - 1 - k) as f64 + 0.5) * l;
        let theta_new = theta + moment / (props.normal_stiffness_pa_m * inertia);
        w += 0.5 * l * (theta + theta_new) + p_tip / (props.shear_stiffness_pa_m * a);
        theta = theta_new;
        expected[k] = w;
    }
    for k in 1..n {
        let got = -ice.spheres.position_m[k][2];
        assert!(
            (got / expected[k] - 1.0).abs() < 0.01,
            "sphere {k}: deflection {got:.6e} m, discrete analytic {:.6e} m",
            expected[k]
        );
    }
    // And the continuum check the discrete law approaches: P L³ / (3 EI) with EI = k̄_n I L_b.
    let length = (n - 1) as f64 * l;
    let euler = p_tip * length.powi(3) / (3.0 * props.normal_stiffness_pa_m * inertia * l);
    let tip = expected[n - 1];
    assert!(
        (tip / euler - 1.0).abs() < 0.1,
        "discrete {tip} vs Euler {euler}"
    );
}

#[test]
fn two_bonded_spheres_reach_the_analytic_axial_bending_and_twist_stiffness() {
    let r = 0.05;
    let props = bond_props(r);
    let dt = 2e-5;
    let settings = settings(dt);
    // (external force on sphere 1, external torque on sphere 1, expected displacement, rotation)
    let f_axial = 10.0;
    let m = 0.5;
    let cases: [([f64; 3], [f64; 3]); 3] = [
        ([f_axial, 0.0, 0.0], [0.0; 3]),
        ([0.0; 3], [0.0, m, 0.0]),
        ([0.0; 3], [m, 0.0, 0.0]),
    ];
    for (k, (force, torque)) in cases.iter().enumerate() {
        let mut ice = chain(2, r, props);
        let mut stepper = Stepper::new(&settings);
        let relaxed = relax(
            &mut ice,
            &mut stepper,
            &settings,
            200.0,
            20_000,
            |_, f, t| {
                for a in 0..3 {
                    f[1][a] += force[a];
                    t[1][a] += torque[a];
                }
            },
        );
        let b = ice.bonds[0].state;
        match k {
            0 => {
                let stretch = ice.spheres.position_m[1][0] - 2.0 * r;
                let expected = f_axial / (props.normal_stiffness_pa_m * props.area_m2());
                assert!(
                    (stretch / expected - 1.0).abs() < 0.01,
                    "axial: {stretch:e} vs {expected:e}"
                );
                assert!((b.normal_force_n + f_axial).abs() < 0.01 * f_axial);
            }
            1 => {
                // Bending: the sphere turns by M / (k̄_n I) relative to the clamped one.
                let (theta, expected) = (
                    relaxed.rotation[1][1],
                    m / (props.normal_stiffness_pa_m * props.inertia_m4()),
                );
                assert!(
                    (theta / expected - 1.0).abs() < 0.01,
                    "bending: {theta:e} vs {expected:e}"
                );
            }
            _ => {
                let (theta, expected) = (
                    relaxed.rotation[1][0],
                    m / (props.shear_stiffness_pa_m * props.polar_m4()),
                );
                assert!(
                    (theta / expected - 1.0).abs() < 0.01,
                    "twist: {theta:e} vs {expected:e}"
                );
            }
        }
    }
}

#[test]
fn a_bond_pulled_slowly_breaks_in_tension_at_its_strength_times_area() {
    let props = BondProperties {
        tensile_strength_pa: 2e5,
        ..bond_props(0.05)
    };
    let expected = props.tensile_strength_pa * props.area_m2();
    let (load_at_break, failure, stepper, ice) = ramp_to_break(props, expected, true);
    assert!(
        matches!(failure, BondFailure::Tension { .. }),
        "{failure:?}"
    );
    assert!(
        (load_at_break / expected - 1.0).abs() < 0.01,
        "broke at {load_at_break} N, σ_t A = {expected} N"
    );
    assert!(ice.bonds.is_empty());
    let bond = stepper.broken_bonds[0].0;
    assert_eq!((bond.i, bond.j), (0, 1));
    assert!(stepper.ledger.fracture_j > 0.0);
}

#[test]
fn a_twisted_bond_breaks_in_shear_at_its_strength_times_j_over_r() {
    let props = BondProperties {
        shear_strength_pa: 3e5,
        ..bond_props(0.05)
    };
    let expected = props.shear_strength_pa * props.polar_m4() / props.radius_m;
    let (load_at_break, failure, _, _) = ramp_to_break(props, expected, false);
    assert!(matches!(failure, BondFailure::Shear { .. }), "{failure:?}");
    assert!(
        (load_at_break / expected - 1.0).abs() < 0.01,
        "broke at {load_at_break} N·m, σ_s J / R = {expected} N·m"
    );
}

/// Ramps a load on sphere 1 of a clamped two-sphere bond (force along x with `force`, else
/// torque about x) to 1.5 × `expected` over 1 s — quasi-static, the bond periods are ~1 ms —
/// until the bond breaks: the load at the break and how it failed.
fn ramp_to_break(
    props: BondProperties,
    expected: f64,
    force: bool,
) -> (f64, BondFailure, Stepper, Ice) {
    let dt = 2e-5;
    let settings = settings(dt);
    let mut ice = chain(2, 0.05, props);
    let mut stepper = Stepper::new(&settings);
    let rate = 1.5 * expected / 1.0;
    let broke = relax(
        &mut ice,
        &mut stepper,
        &settings,
        2000.0,
        60_000,
        |step, f, t| {
            let load = rate * step as f64 * dt;
            if force {
                f[1][0] += load;
            } else {
                t[1][0] += load;
            }
        },
    )
    .broke;
    assert!(broke, "the bond never broke");
    let load_at_break = rate * (stepper.steps - 1) as f64 * dt;
    let failure = stepper.broken_bonds[0].1;
    (load_at_break, failure, stepper, ice)
}
