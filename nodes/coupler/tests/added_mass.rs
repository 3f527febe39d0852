//! The hydrodynamics through the DEM exchange, as the coupler and the DEM run it: the coupler's
//! forces and added mass (Eq. 16, C_vm ρ V_sub) each step, the DEM integrating the piece with
//! m + m_a. Stable for ice far lighter than the water it displaces (an explicit added-mass force
//! is unstable once m_a > m), no energy gain in still water over 10⁵ steps, and the analytic
//! draft, heave period and terminal speed.

use std::f64::consts::PI;

use brash_coupler::floating::{HeavingSphere, StillWater};
use brash_coupler::piece_forces::{PieceForces, WaterModel};
use brash_dem::material::Material;
use brash_dem::particles::{Ice, Spheres};
use brash_dem::pieces::{PlateLibrary, SPHERE_SHAPE};
use brash_dem::stage::clump_state;
use brash_dem::system::{SceneSettings, Stepper};
use brash_schemas::messages::ParticleState;

fn settings(density: f64, dt: f64) -> SceneSettings {
    let ice = Material {
        young_pa: 5e7,
        poisson: 0.3,
        density_kg_m3: density,
    };
    SceneSettings {
        material: ice,
        wall: ice,
        restitution: 0.3,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls: vec![],
        dt_s: dt,
    }
}

/// Water without drag or rotational damping: a conservative heave.
fn frictionless() -> WaterModel {
    WaterModel {
        drag_coefficient: 0.0,
        rotation_damping: 0.0,
        ..WaterModel::default()
    }
}

/// One coupling step of a single free sphere of radius `r`: the coupler's answer to its state
/// set as its external load and added mass, then one DEM step.
fn exchange(
    water: &mut PieceForces,
    ice: &mut Ice,
    stepper: &mut Stepper,
    settings: &SceneSettings,
    r: f64,
) {
    let f = water.force(&sphere_state(ice, r));
    ice.external.sphere_force_n = vec![f.force_n];
    ice.external.sphere_torque_nm = vec![f.torque_nm];
    ice.external.sphere_added_mass_kg = vec![f.added_mass_kg];
    stepper.advance(ice, None, settings);
}

fn sphere_state(ice: &Ice, r: f64) -> ParticleState {
    ParticleState {
        particle_id: ice.spheres.particle_id[0],
        shape_id: SPHERE_SHAPE,
        reserved: 0,
        position_m: ice.spheres.position_m[0],
        orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
        velocity_m_s: ice.spheres.velocity_m_s[0],
        angular_velocity_rad_s: [0.0; 3],
        equivalent_radius_m: r,
    }
}

/// A sphere of 100 kg/m³ (its added mass fully submerged is 5.1 times its mass) released 0.6 m
/// under water, frictionless (C_d = 0): it shoots up, breaks the surface, falls back and
/// heaves. The mechanical energy — body and added mass kinetic energy, gravity, the buoyancy
/// potential (the same as [`HeavingSphere::energy_j`]) — must never exceed its initial value by
/// more than 0.1 % of m g R over 10⁵ steps of 1 ms, with the forces exchanged every step.
#[test]
fn a_very_light_sphere_heaves_stably_and_gains_no_energy() {
    let (r, density, dt) = (0.5, 100.0, 1e-3);
    let settings = settings(density, dt);
    let mut spheres = Spheres::default();
    spheres.push([0.0, 0.0, -0.6], r);
    let mut ice = Ice::from_spheres(spheres);
    let model = frictionless();
    let mut water = PieceForces::new(model, 2.0 * r);
    let mass = density * 4.0 / 3.0 * PI * r.powi(3);
    let reference = StillWater {
        density_kg_m3: model.density_kg_m3,
        gravity_m_s2: model.gravity_m_s2,
        drag_coefficient: 0.0,
        added_mass_coefficient: model.added_mass_coefficient,
    };
    let energy = |ice: &Ice| {
        HeavingSphere {
            radius_m: r,
            mass_kg: mass,
            z_m: ice.spheres.position_m[0][2],
            w_m_s: ice.spheres.velocity_m_s[0][2],
        }
        .energy_j(&reference)
    };
    let mut stepper = Stepper::new(&settings);
    let e0 = energy(&ice);
    let scale = mass * 9.81 * r;
    let (mut worst, mut top, mut peak_speed) = (0.0f64, f64::NEG_INFINITY, 0.0f64);
    for _ in 0..100_000 {
        exchange(&mut water, &mut ice, &mut stepper, &settings, r);
        worst = worst.max(energy(&ice) - e0);
        top = top.max(ice.spheres.position_m[0][2]);
        peak_speed = peak_speed.max(ice.spheres.velocity_m_s[0][2].abs());
    }
    println!(
        "light sphere: energy gain at most {:.3e} of m g R; highest centre {top:.3} m; peak heave speed {peak_speed:.2} m/s",
        worst / scale
    );
    assert!(
        worst <= 1e-3 * scale,
        "energy grew by {worst} J (m g R = {scale} J)"
    );
    // It did break the surface (a real heave, not a creep).
    assert!(top > 0.0, "centre rose to {top} m only");
    assert!(peak_speed.is_finite() && peak_speed < 20.0);
}

/// The smallest plate of the small channel scene (0.4 m ice, three spheres by three), dropped
/// flat from 0.3 m above its floating height, with drag and exchanges every 10 steps as in a
/// scene: with its added mass (more than half its mass) nothing blows up, its heave decays and
/// it floats where its buoyancy carries its weight.
#[test]
fn the_lightest_plate_of_the_scene_settles_with_its_added_mass() {
    let thickness = 0.4;
    let mut library = PlateLibrary::new(thickness);
    let id = library.shape(3, 3);
    let shape = library.get(id).clone();
    let start = 0.5 * thickness - thickness * 910.0 / 1025.0 + 0.3;
    let run = |with_added_mass: bool| {
        let settings = settings(910.0, 5e-4);
        let mut ice = Ice::default();
        ice.add_clump(
            &shape.spheres,
            &shape.mass,
            910.0,
            [0.0, 0.0, start],
            nalgebra::UnitQuaternion::identity(),
            0,
            id,
        );
        let mut water = PieceForces::new(WaterModel::default(), thickness);
        let mut stepper = Stepper::new(&settings);
        let (mut lowest, mut early, mut late, mut late_z) = (f64::INFINITY, 0.0f64, 0.0f64, 0.0);
        let mut added_max = 0.0f64;
        let steps = 60_000;
        for step in 0..steps {
            // 30 s, exchanged every 10 steps (5 ms).
            if step % 10 == 0 {
                let f = water.force(&clump_state(&ice.clumps[0]));
                ice.external.clump_force_n = vec![f.force_n];
                ice.external.clump_torque_nm = vec![f.torque_nm];
                ice.external.clump_added_mass_kg = vec![if with_added_mass {
                    f.added_mass_kg
                } else {
                    0.0
                }];
                added_max = added_max.max(f.added_mass_kg / ice.clumps[0].mass_kg);
            }
            stepper.advance(&mut ice, None, &settings);
            let c = &ice.clumps[0];
            lowest = lowest.min(c.position_m[2]);
            let speed = c.velocity_m_s[2].abs();
            assert!(
                speed.is_finite() && speed < 10.0,
                "blew up at step {step}: {speed} m/s"
            );
            if step < 4_000 {
                early = early.max(speed);
            }
            if step >= steps - 10_000 {
                late = late.max(speed);
                late_z += c.position_m[2] / 10_000.0;
            }
        }
        (late_z, lowest, early, late, added_max, water)
    };
    let (z, lowest, early, late, ratio, mut water) = run(true);
    let (_, lowest_without, ..) = run(false);
    // Where buoyancy carries the weight, level (bisection on the height).
    let (props, _) = brash_dem::pieces::plate_mass_properties(3, 3, 0.5 * thickness, 1e-4);
    let weight = 910.0 * props.volume_m3 * 9.81;
    let mut probe = ParticleState {
        shape_id: id,
        orientation_wxyz: [1.0, 0.0, 0.0, 0.0],
        equivalent_radius_m: 0.5,
        ..Default::default()
    };
    let (mut lo, mut hi) = (-thickness, thickness);
    for _ in 0..60 {
        probe.position_m[2] = 0.5 * (lo + hi);
        if water.force(&probe).force_n[2] > weight {
            lo = probe.position_m[2]
        } else {
            hi = probe.position_m[2]
        }
    }
    let floating = 0.5 * (lo + hi);
    println!(
        "plate 3 × 3: mean centre over the last 5 s {z:.4} m (floating {floating:.4} m); lowest {lowest:.4} m (without added mass {lowest_without:.4} m); heave speed first 2 s {early:.2} m/s, last 5 s {late:.3} m/s; m_a/m up to {ratio:.2}"
    );
    assert!(ratio > 0.4, "added mass / mass {ratio}");
    assert!((z - floating).abs() < 0.01, "{z} vs {floating}");
    assert!(late < 0.1 * early, "heave {late} m/s after {early} m/s");
    // Heavier to move, it plunges deeper than without added mass.
    assert!(lowest < lowest_without, "{lowest} vs {lowest_without}");
}

/// Small heave oscillations of a floating ice sphere through the exchange: the period is the
/// analytic 2π √((m + m_a)/(ρ g A_wp)), added mass included, within 2 %.
#[test]
fn small_heave_through_the_exchange_has_the_analytic_period() {
    use brash_coupler::hydrostatics::{cap_volume_m3, floating_draft_m, waterplane_area_m2};
    let (r, density, dt) = (0.5, 900.0, 1e-3);
    let settings = settings(density, dt);
    let draft = floating_draft_m(r, density, 1025.0).unwrap();
    let z_eq = r - draft;
    let a = 0.002 * r;
    let mut spheres = Spheres::default();
    spheres.push([0.0, 0.0, z_eq + a], r);
    let mut ice = Ice::from_spheres(spheres);
    let mut water = PieceForces::new(frictionless(), 2.0 * r);
    let mut stepper = Stepper::new(&settings);
    let (mut crossings, mut prev, mut t) = (Vec::new(), a, 0.0);
    while crossings.len() < 6 && t < 60.0 {
        exchange(&mut water, &mut ice, &mut stepper, &settings, r);
        t += dt;
        let x = ice.spheres.position_m[0][2] - z_eq;
        if prev < 0.0 && x >= 0.0 {
            crossings.push(t - dt * x / (x - prev));
        }
        prev = x;
    }
    let period = (crossings[5] - crossings[0]) / 5.0;
    let m = density * 4.0 / 3.0 * PI * r.powi(3);
    let m_added = 0.5 * 1025.0 * cap_volume_m3(r, draft);
    let expected =
        2.0 * PI * ((m + m_added) / (1025.0 * 9.81 * waterplane_area_m2(r, draft))).sqrt();
    println!("heave period {period:.4} s, analytic {expected:.4} s");
    assert!(
        (period / expected - 1.0).abs() < 0.02,
        "{period} vs {expected}"
    );
}

/// An ice sphere (900 kg/m³) released touching the water, through the exchange with drag:
/// after 300 s it heaves about the analytic draft of the spherical-cap balance, the mean depth
/// over the last 20 s within 0.1 % of it.
#[test]
fn a_released_sphere_settles_through_the_exchange_to_its_analytic_draft() {
    use brash_coupler::hydrostatics::floating_draft_m;
    let (r, density, dt) = (0.5, 900.0, 1e-3);
    let settings = settings(density, dt);
    let mut spheres = Spheres::default();
    spheres.push([0.0, 0.0, r], r);
    let mut ice = Ice::from_spheres(spheres);
    let mut water = PieceForces::new(WaterModel::default(), 2.0 * r);
    let mut stepper = Stepper::new(&settings);
    let draft = floating_draft_m(r, density, 1025.0).unwrap();
    let (mut sum, mut count) = (0.0, 0usize);
    for k in 0..300_000 {
        exchange(&mut water, &mut ice, &mut stepper, &settings, r);
        if k >= 280_000 {
            sum += r - ice.spheres.position_m[0][2];
            count += 1;
        }
    }
    let mean = sum / count as f64;
    println!("settled draft {mean:.5} m, analytic {draft:.5} m");
    assert!((mean / draft - 1.0).abs() < 1e-3, "{mean} vs {draft}");
}

/// A dense sphere (2500 kg/m³, r = 5 cm, C_d = 0.47) released at rest under water, through the
/// exchange: it reaches the analytic terminal speed (8 r g (ρ_p − ρ)/(3 C_d ρ))^½ within 0.5 %.
#[test]
fn a_sinking_sphere_reaches_its_terminal_speed_through_the_exchange() {
    use brash_coupler::drag::terminal_speed_m_s;
    let (r, density, dt) = (0.05, 2500.0, 1e-4);
    let settings = settings(density, dt);
    let mut spheres = Spheres::default();
    spheres.push([0.0, 0.0, -1.0], r);
    let mut ice = Ice::from_spheres(spheres);
    let model = WaterModel {
        drag_coefficient: 0.47,
        ..WaterModel::default()
    };
    let mut water = PieceForces::new(model, 2.0 * r);
    let mut stepper = Stepper::new(&settings);
    for _ in 0..30_000 {
        exchange(&mut water, &mut ice, &mut stepper, &settings, r);
    }
    let speed = -ice.spheres.velocity_m_s[0][2];
    let expected = terminal_speed_m_s(r, density, 1025.0, 0.47, 9.81);
    println!("sinking speed {speed:.5} m/s, terminal {expected:.5} m/s");
    assert!(
        (speed / expected - 1.0).abs() < 5e-3,
        "{speed} vs {expected}"
    );
}
