//! A clump plate released tilted and too high in still water, the DEM stepping it and the
//! coupler's forces exchanged every step: it rights itself and settles about level at the height
//! where its buoyancy carries its weight. Drag is the only damping (no wave radiation), so it
//! still rocks by a couple of degrees after 30 s; the checks are on the mean state and on the
//! decay.

use brash_coupler::piece_forces::{PieceForces, WaterModel};
use brash_dem::material::Material;
use brash_dem::particles::Ice;
use brash_dem::pieces::PlateLibrary;
use brash_dem::stage::clump_state as state;
use brash_dem::system::{SceneSettings, Stepper};
use nalgebra::{UnitQuaternion, Vector3};

#[test]
fn a_clump_plate_released_tilted_floats_level_at_its_equilibrium_height() {
    let thickness = 0.7;
    let mut library = PlateLibrary::new(thickness);
    let id = library.shape(5, 3);
    let shape = library.get(id);
    let mut ice = Ice::default();
    let tilt = UnitQuaternion::from_euler_angles(0.25, -0.15, 0.4);
    ice.add_clump(
        &shape.spheres,
        &shape.mass,
        910.0,
        [0.0, 0.0, 0.05],
        tilt,
        0,
        id,
    );
    let settings = SceneSettings {
        material: Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        },
        wall: Material {
            young_pa: 5e7,
            poisson: 0.3,
            density_kg_m3: 910.0,
        },
        restitution: 0.3,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls: vec![],
        dt_s: 1e-3,
    };
    let mut stepper = Stepper::new(&settings);
    let mut water = PieceForces::new(WaterModel::default(), thickness);
    let (mut normal_sum, mut z_sum, mut late) = (Vector3::zeros(), 0.0, 0usize);
    let mut late_tilt = 0.0f64;
    for it in 0..30_000 {
        // 30 s: exchange every 1 ms (every DEM step).
        let f = water.force(&state(&ice.clumps[0]));
        ice.external.clump_force_n = vec![f.force_n];
        ice.external.clump_torque_nm = vec![f.torque_nm];
        ice.external.clump_added_mass_kg = vec![f.added_mass_kg];
        stepper.advance(&mut ice, None, &settings);
        if it >= 20_000 {
            // The last 10 s: the mean state, and the largest tilt.
            let c = &ice.clumps[0];
            let n = c.shape_orientation() * Vector3::z();
            let n = if n.z < 0.0 { -n } else { n };
            normal_sum += n;
            z_sum += c.position_m[2];
            late += 1;
            late_tilt = late_tilt.max(n.z.min(1.0).acos().to_degrees());
        }
    }
    let c = &ice.clumps[0];
    // Level on average (the mean normal vertical within 0.5°), and the rocking has decayed to
    // less than a third of the 16.7° release tilt (drag alone damps it slowly).
    let mean_normal = normal_sum / late as f64;
    let mean_tilt = (mean_normal.z / mean_normal.norm()).acos().to_degrees();
    assert!(mean_tilt < 0.5, "mean tilt {mean_tilt}°");
    assert!(late_tilt < 16.66 / 3.0, "still rocking by {late_tilt}°");
    let weight = c.mass_kg * 9.81;
    let mut level = |z: f64| {
        let mut s = state(c);
        s.position_m = [0.0, 0.0, z];
        s.orientation_wxyz = [1.0, 0.0, 0.0, 0.0];
        s.velocity_m_s = [0.0; 3];
        s.angular_velocity_rad_s = [0.0; 3];
        water.force(&s).force_n[2]
    };
    let (mut lo, mut hi) = (-thickness, thickness);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if level(mid) > weight {
            lo = mid
        } else {
            hi = mid
        }
    }
    let z_eq = 0.5 * (lo + hi);
    let mean_z = z_sum / late as f64;
    assert!(
        (mean_z - z_eq).abs() < 5e-3,
        "floats at {mean_z} m on average, equilibrium {z_eq} m"
    );
}
