//! The sphere system on hard cases: a pile settling in a box, a fast head-on impact, and
//! determinism.

mod common;

use brash_dem::material::{Effective, Material};
use brash_dem::particles::Ice;
use brash_dem::system::{Energy, SceneSettings, Spheres, Stepper, Wall};
use brash_dem::timestep::{hertz_peak_overlap_m, rayleigh_time_s};

const ICE: Material = Material {
    young_pa: 5e7,
    poisson: 0.3,
    density_kg_m3: 910.0,
};

fn boxed(dt: f64, e: f64) -> SceneSettings {
    let wall = |p: [f64; 3], n: [f64; 3]| Wall {
        point_m: p,
        normal: n,
    };
    SceneSettings {
        material: ICE,
        wall: Material {
            young_pa: 2e11,
            poisson: 0.3,
            density_kg_m3: 7850.0,
        },
        restitution: e,
        friction: 0.2,
        rolling_friction: 0.0,
        gravity_m_s2: [0.0, 0.0, -9.81],
        walls: vec![
            wall([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            wall([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            wall([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
            wall([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            wall([0.0, 1.0, 0.0], [0.0, -1.0, 0.0]),
        ],
        dt_s: dt,
    }
}

fn pile(r: f64) -> Spheres {
    // A loose column of spheres in a 1 m box, slightly jittered so they do not stack perfectly.
    let mut s = Spheres::default();
    let mut x = 0x2545_f491_u64;
    let mut jitter = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.2 * r
    };
    for k in 0..8 {
        for j in 0..4 {
            for i in 0..4 {
                let p = [
                    0.125 + 0.25 * i as f64 + jitter(),
                    0.125 + 0.25 * j as f64 + jitter(),
                    r + 0.01 + 2.3 * r * k as f64,
                ];
                // Three sizes, 0.9 r to r: not a crystal.
                s.push(p, r * (0.9 + 0.05 * ((i + j + k) % 3) as f64));
            }
        }
    }
    s
}

#[test]
fn a_tall_pile_settles_without_energy_gain_deep_overlaps_or_escapes() {
    let r = 0.1;
    let dt = 0.1 * rayleigh_time_s(&ICE, 0.9 * r);
    let settings = boxed(dt, 0.3);
    let mut s = pile(r);
    let mut stepper = Stepper::new(&settings);
    stepper.step(&mut s, &settings);
    let e0 = stepper.energy.total();
    let mut lowest = e0;
    let mut worst_overlap = 0.0f64;
    let steps = (2.5 / dt) as usize; // 2.5 s
    for _ in 0..steps {
        stepper.step(&mut s, &settings);
        let e = stepper.energy.total();
        assert!(
            e <= lowest + 0.01 * e0,
            "energy grew: {e} after {lowest} (E0 {e0})"
        );
        lowest = lowest.min(e);
        worst_overlap = worst_overlap.max(stepper.energy.max_overlap_ratio);
    }
    assert!(
        worst_overlap < 0.05,
        "overlap reached {worst_overlap} of a radius"
    );
    for (i, p) in s.position_m.iter().enumerate() {
        let r = s.radius_m[i];
        assert!(
            p[2] > 0.9 * r
                && p[0] > 0.9 * r
                && p[0] < 1.0 - 0.9 * r
                && p[1] > 0.9 * r
                && p[1] < 1.0 - 0.9 * r,
            "sphere {i} left the box: {p:?}"
        );
    }
    // Settled: little kinetic energy left.
    assert!(
        stepper.energy.kinetic < 1e-3 * e0,
        "still moving: {} J of {e0} J",
        stepper.energy.kinetic
    );
}

/// Two spheres of R = 0.25 m 1 cm apart closing at 10 m/s: the spheres, the contact's effective
/// values and its Hertz contact time.
fn head_on() -> (f64, Spheres, Effective, f64) {
    let r = 0.25;
    let mut s = Spheres::default();
    s.push([0.0, 0.0, 0.0], r);
    s.push([2.0 * r + 0.01, 0.0, 0.0], r);
    s.velocity_m_s[0] = [5.0, 0.0, 0.0];
    s.velocity_m_s[1] = [-5.0, 0.0, 0.0];
    let m = ICE.sphere_mass_kg(r);
    let eff = Effective::spheres(&ICE, r, m, &ICE, r, m);
    let tc = brash_dem::timestep::hertz_contact_time_s(&eff, 10.0);
    (r, s, eff, tc)
}

#[test]
fn a_10_m_s_head_on_impact_rebounds_with_its_restitution_and_bounded_overlap() {
    let (r, mut s, eff, tc) = head_on();
    let settings = SceneSettings {
        walls: vec![],
        gravity_m_s2: [0.0; 3],
        dt_s: tc / 100.0,
        ..boxed(0.0, 0.5)
    };
    let mut stepper = Stepper::new(&settings);
    let mut worst = 0.0f64;
    for _ in 0..400 {
        stepper.step(&mut s, &settings);
        worst = worst.max(stepper.energy.max_overlap_ratio);
    }
    let rebound = (s.velocity_m_s[1][0] - s.velocity_m_s[0][0]) / 10.0;
    assert!((rebound - 0.5).abs() < 0.01, "rebound {rebound}");
    // No pass-through, and the overlap stays below the elastic Hertz peak.
    assert!(s.position_m[0][0] < s.position_m[1][0]);
    assert!(
        worst * r <= hertz_peak_overlap_m(&eff, 10.0) * 1.01,
        "overlap {worst}"
    );
}

#[test]
fn the_same_inputs_give_bit_identical_states_after_1e4_steps() {
    let r = 0.1;
    let dt = 0.1 * rayleigh_time_s(&ICE, 0.9 * r);
    let settings = boxed(dt, 0.3);
    let run = || {
        let mut s = pile(r);
        let mut stepper = Stepper::new(&settings);
        for _ in 0..10_000 {
            stepper.step(&mut s, &settings);
        }
        s
    };
    let (a, b) = (run(), run());
    let bits = |s: &Spheres| {
        s.position_m
            .iter()
            .flat_map(|p| p.iter().map(|v| v.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn one_and_two_threads_give_bit_identical_states() {
    let r = 0.1;
    let dt = 0.1 * rayleigh_time_s(&ICE, 0.9 * r);
    let settings = boxed(dt, 0.3);
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut s = pile(r);
            let mut stepper = Stepper::new(&settings);
            for _ in 0..2000 {
                stepper.step(&mut s, &settings);
            }
            s
        })
    };
    let bits = |s: &Spheres| {
        s.position_m
            .iter()
            .flat_map(|p| p.iter().map(|v| v.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&run(1)), bits(&run(2)));
}

#[test]
fn a_sphere_resting_on_a_triangulated_hull_loads_its_panels_with_its_weight() {
    use brash_dem::system::MovingMesh;
    // A horizontal hexagon of six triangles (panels 0..5) with the sphere right over the shared
    // centre vertex: one contact, not six.
    let steel = Material {
        young_pa: 2e11,
        poisson: 0.3,
        density_kg_m3: 7850.0,
    };
    let tris: Vec<[[f64; 3]; 3]> = (0..6)
        .map(|k| {
            let (a, b) = (
                k as f64 * std::f64::consts::PI / 3.0,
                (k + 1) as f64 * std::f64::consts::PI / 3.0,
            );
            [
                [0.0, 0.0, 0.0],
                [a.cos(), a.sin(), 0.0],
                [b.cos(), b.sin(), 0.0],
            ]
        })
        .collect();
    let mut hull = MovingMesh::new(tris, (0..6).collect(), [0.0; 3], steel);
    let r = 0.1;
    let mut s = Spheres::default();
    s.push([0.0, 0.0, r], r);
    let dt = 0.1 * rayleigh_time_s(&ICE, r);
    let settings = SceneSettings {
        walls: vec![],
        ..boxed(dt, 0.3)
    };
    let mut stepper = Stepper::new(&settings);
    for _ in 0..(1.0 / dt) as usize {
        stepper.step_with_mesh(&mut s, Some(&mut hull), &settings);
    }
    let weight = ICE.sphere_mass_kg(r) * 9.81;
    let contacts: u32 = stepper.panel_loads.iter().map(|l| l.contacts).sum();
    assert_eq!(contacts, 1, "{:?}", stepper.panel_loads);
    let fz: f64 = stepper.panel_loads.iter().map(|l| l.force_n[2]).sum();
    assert!(
        (fz + weight).abs() < 0.005 * weight,
        "hull load {fz} N, weight {weight} N"
    );
}

#[test]
fn a_moving_plate_pushes_a_row_of_ice_and_nothing_passes_through() {
    use brash_dem::system::MovingMesh;
    let steel = Material {
        young_pa: 2e11,
        poisson: 0.3,
        density_kg_m3: 7850.0,
    };
    // A vertical plate x = −0.2 (y from −1 to 1, z from 0 to 1), moving +x at 1 m/s.
    let (x0, y0, y1) = (-0.2, -1.0, 1.0);
    let plate = vec![
        [[x0, y0, 0.0], [x0, y1, 0.0], [x0, y1, 1.0]],
        [[x0, y0, 0.0], [x0, y1, 1.0], [x0, y0, 1.0]],
    ];
    let mut hull = MovingMesh::new(plate, vec![0, 1], [1.0, 0.0, 0.0], steel);
    let r = 0.1;
    let mut s = Spheres::default();
    for k in 0..8 {
        s.push([0.1 + 0.25 * k as f64, 0.0, r], r);
    }
    let dt = 0.1 * rayleigh_time_s(&ICE, r);
    let settings = SceneSettings {
        walls: vec![boxed(dt, 0.3).walls[0]],
        ..boxed(dt, 0.3)
    };
    let mut stepper = Stepper::new(&settings);
    let mut peak_load = 0.0f64;
    for step in 0..(1.5 / dt) as usize {
        stepper.step_with_mesh(&mut s, Some(&mut hull), &settings);
        let plate_x = x0 + (step + 1) as f64 * dt;
        for (i, p) in s.position_m.iter().enumerate() {
            assert!(
                p[0] > plate_x + 0.5 * r,
                "sphere {i} is through the plate at step {step}: {p:?}, plate at {plate_x}"
            );
        }
        peak_load = peak_load.max(
            stepper
                .panel_loads
                .iter()
                .map(|l| -l.force_n[0])
                .sum::<f64>(),
        );
    }
    assert!(peak_load > 0.0);
}

#[test]
fn a_blow_up_from_an_oversized_time_step_is_caught_and_named() {
    use brash_dem::monitor::{Blowup, Monitor};
    use brash_dem::particles::Ice;
    // The same 10 m/s head-on impact, stepped with more than the contact time per step (the
    // stepper itself takes what it is given; the scene's check refuses this before a run, the
    // monitor catches it in one).
    let (_, s, _, tc) = head_on();
    let settings = SceneSettings {
        walls: vec![],
        gravity_m_s2: [0.0; 3],
        dt_s: 1.2 * tc,
        restitution: 0.9,
        ..boxed(0.0, 0.9)
    };
    let mut stepper = Stepper::new(&settings);
    let mut ice = Ice::from_spheres(s);
    let mut monitor = Monitor::default();
    let mut caught = None;
    for _ in 0..50 {
        stepper.advance(&mut ice, None, &settings);
        if let Err(b) = monitor.check(&stepper, &ice) {
            caught = Some(b);
            break;
        }
    }
    let b = caught.expect("the blow-up went unnoticed");
    assert!(
        matches!(b, Blowup::Overlap { .. } | Blowup::EnergyGain { .. }),
        "{b:?}"
    );
    assert!(b.to_string().contains("step"), "{b}");
    // The same impact at a stable step passes the monitor throughout.
    let settings = SceneSettings {
        dt_s: tc / 50.0,
        ..settings
    };
    let mut stepper = Stepper::new(&settings);
    let mut ice = Ice::from_spheres(head_on().1);
    let mut monitor = Monitor::default();
    for _ in 0..200 {
        stepper.advance(&mut ice, None, &settings);
        monitor.check(&stepper, &ice).unwrap();
    }
}

/// Spheres per side of [`falling_lattice`]: 18³ = 5 832, above the 4 096 from which the
/// stepper cuts its work into blocks per thread.
const LATTICE_SIDE: usize = if cfg!(miri) { 4 } else { 18 };

/// A lattice of spheres of radius `r`, slightly wobbled, just above the floor of
/// [`falling_lattice_box`], one of them sliding.
fn falling_lattice(r: f64) -> Spheres {
    let side = LATTICE_SIDE;
    let mut s = Spheres::default();
    for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                let wobble = 0.01 * r * ((i * 7 + j * 3 + k) % 5) as f64;
                s.push(
                    [
                        r * 1.02 + 2.05 * r * i as f64 + wobble,
                        r * 1.02 + 2.05 * r * j as f64,
                        r * 1.001 + 2.01 * r * k as f64,
                    ],
                    r,
                );
            }
        }
    }
    s.velocity_m_s[0] = [0.3, 0.1, 0.0];
    s
}

/// The box around [`falling_lattice`] of radius 0.1 m, at a tenth of the Rayleigh time.
fn falling_lattice_box() -> SceneSettings {
    let r = 0.1;
    let mut settings = boxed(0.1 * rayleigh_time_s(&ICE, r), 0.3);
    let size = 2.05 * r * LATTICE_SIDE as f64;
    settings.walls[2].point_m = [size, 0.0, 0.0];
    settings.walls[4].point_m = [0.0, size, 0.0];
    settings
}

#[test]
fn the_parallel_paths_give_bit_identical_states_for_a_given_thread_count() {
    // 18³ = 5 832 spheres falling into a box: above the size where the stepper hands its loops
    // to its threads (4 096), so that the parallel paths — blocks of spheres per thread, the
    // spills between them added in block order — are the ones compared; 300 steps reach the
    // first contacts with the floor and between layers. The same thread count gives the same
    // bits; another count sums the spheres at the block boundaries in another order, so its
    // states differ only by rounding.
    let (r, settings) = (0.1, falling_lattice_box());
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut s = falling_lattice(r);
            let mut stepper = Stepper::new(&settings);
            for _ in 0..300 {
                stepper.step(&mut s, &settings);
            }
            assert!(
                stepper.contact_count() > 1000,
                "{}",
                stepper.contact_count()
            );
            (s, stepper.energy)
        })
    };
    let bits = |s: &Spheres| {
        s.position_m
            .iter()
            .chain(&s.velocity_m_s)
            .chain(&s.angular_velocity_rad_s)
            .flat_map(|p| p.iter().map(|v| v.to_bits()))
            .collect::<Vec<_>>()
    };
    let (a, ea) = run(2);
    let (b, eb) = run(2);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(ea.total().to_bits(), eb.total().to_bits());
    let (c, ec) = run(1);
    let (d, _) = run(1);
    assert_eq!(bits(&c), bits(&d));
    // Three blocks: the last one's deferred spheres get spills from two blocks, finished once
    // both are walked (on two cores the three threads also take turns).
    let (e, ee) = run(3);
    let (f, ef) = run(3);
    assert_eq!(bits(&e), bits(&f));
    assert_eq!(ee.total().to_bits(), ef.total().to_bits());
    // One thread against two: rounding only (positions to 1e-9 m, energy to 1e-9).
    let gap = a
        .position_m
        .iter()
        .zip(&c.position_m)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0, f64::max);
    assert!(gap < 1e-9, "1 and 2 threads {gap} m apart");
    assert!(
        ((ea.total() - ec.total()) / ec.total()).abs() < 1e-9,
        "{} against {}",
        ea.total(),
        ec.total()
    );
}

#[test]
fn rolling_resistance_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g() {
    // A sphere rolling without slip on the floor under a resisting torque μ_r R N:
    // (m + I/R²) dv/dt = −μ_r N  ⇒  dv/dt = −(5/7) μ_r g.
    let r = 0.1;
    let dt = 0.1 * rayleigh_time_s(&ICE, r);
    let mut settings = boxed(dt, 0.3);
    settings.walls.truncate(1); // the floor only
    settings.friction = 0.8;
    settings.rolling_friction = 0.05;
    let mut s = Spheres::default();
    let m = ICE.sphere_mass_kg(r);
    let weight = m * 9.81;
    let e = Effective::sphere_wall(&ICE, r, m, &settings.wall);
    // Start at the static overlap, rolling at 1 m/s.
    let delta = (3.0 * weight / (4.0 * e.young_pa * r.sqrt())).powf(2.0 / 3.0);
    s.push([0.0, 0.0, r - delta], r);
    let v0 = 1.0;
    s.velocity_m_s[0] = [v0, 0.0, 0.0];
    s.angular_velocity_rad_s[0] = [0.0, v0 / (r - delta), 0.0];
    let mut stepper = Stepper::new(&settings);
    let t_end = 1.0;
    let steps = (t_end / dt) as usize;
    for _ in 0..steps {
        stepper.step(&mut s, &settings);
    }
    let expected = v0 - 5.0 / 7.0 * 0.05 * 9.81 * steps as f64 * dt;
    let v = s.velocity_m_s[0][0];
    assert!(
        (v / expected - 1.0).abs() < 0.02,
        "speed after {t_end} s: {v} m/s, rolling law {expected} m/s"
    );
    // Still rolling, not sliding: ω R = v within 1 %.
    let w = s.angular_velocity_rad_s[0][1];
    assert!((w * r / v - 1.0).abs() < 0.01, "ω R = {}, v = {v}", w * r);
    // Without rolling resistance it keeps its speed.
    settings.rolling_friction = 0.0;
    let mut s2 = Spheres::default();
    s2.push([0.0, 0.0, r - delta], r);
    s2.velocity_m_s[0] = [v0, 0.0, 0.0];
    s2.angular_velocity_rad_s[0] = [0.0, v0 / (r - delta), 0.0];
    let mut stepper = Stepper::new(&settings);
    for _ in 0..steps {
        stepper.step(&mut s2, &settings);
    }
    assert!((s2.velocity_m_s[0][0] - v0).abs() < 0.01 * v0);
}

#[test]
fn steps_taken_in_one_call_give_the_states_of_one_call_each() {
    // Inside one call the force pass gives each free sphere the next step's first half (kick,
    // drift, own loads) as it finishes the current step: the states must come out bit for bit
    // as from one call per step. 5 832 spheres (above the size where the work is cut into
    // blocks per thread) falling into a box, with external loads and added masses on some and
    // a kinematic sphere pushing through, over 300 steps on 1 and on 2 threads.
    let (r, settings) = (0.1, falling_lattice_box());
    let ice = || {
        let mut s = falling_lattice(r);
        s.kinematic[100] = true;
        s.velocity_m_s[100] = [0.5, 0.0, 0.0];
        let n = s.len();
        let mut ice = Ice::from_spheres(s);
        let e = &mut ice.external;
        e.sphere_force_n = (0..n).map(|i| [0.01 * (i % 7) as f64, 0.0, 0.02]).collect();
        e.sphere_torque_nm = (0..n).map(|i| [0.0, 1e-4 * (i % 3) as f64, 0.0]).collect();
        e.sphere_added_mass_kg = (0..n).map(|i| 0.5 * (i % 2) as f64).collect();
        ice
    };
    let run = |threads: usize, one_call: bool| {
        common::on_threads(threads, || {
            let mut ice = ice();
            let mut stepper = Stepper::new(&settings);
            let mut energies = Vec::new();
            if one_call {
                stepper.advance_steps(&mut ice, None, &settings, 300, |s| energies.push(s.energy));
            } else {
                for _ in 0..300 {
                    stepper.advance(&mut ice, None, &settings);
                    energies.push(stepper.energy);
                }
            }
            assert!(stepper.contact_count() > 1000);
            (ice, energies, stepper.ledger, stepper.pair_list_rebuilds())
        })
    };
    for threads in [1, 2] {
        let (a, ea, la, ra) = run(threads, false);
        let (b, eb, lb, rb) = run(threads, true);
        assert!(a == b, "{threads} thread(s): the states differ");
        // (In one call the pair list is checked against a bound on the displacements, and
        // measured only when the bound passes half the skin: it must rebuild at the same steps.)
        assert!(ra > 3, "{ra} rebuilds");
        assert_eq!(ra, rb, "{threads} thread(s): rebuilds");
        for (k, (x, y)) in ea.iter().zip(&eb).enumerate() {
            // The free spheres' energies are summed in the same pass either way; the walls' own
            // loads are summed in another pass, in another order: rounding.
            assert_eq!(x.kinetic.to_bits(), y.kinetic.to_bits(), "step {k}");
            assert_eq!(x.potential.to_bits(), y.potential.to_bits(), "step {k}");
            assert!(
                (x.elastic - y.elastic).abs() <= 1e-12 * x.elastic.abs().max(1e-30),
                "step {k}: {} against {}",
                x.elastic,
                y.elastic
            );
        }
        for (p, q) in [
            (la.damping_j, lb.damping_j),
            (la.friction_j, lb.friction_j),
            (la.external_work_j, lb.external_work_j),
            (la.kinematic_work_j, lb.kinematic_work_j),
        ] {
            assert!((p - q).abs() <= 1e-12 * p.abs(), "ledger: {p} against {q}");
        }
        assert!(la.damping_j > 0.0 && la.external_work_j != 0.0 && la.kinematic_work_j != 0.0);
    }
}

/// What a run of `steps` steps of the falling lattice in one call on 2 threads leaves: the ice,
/// the energies, the contact count, and the chunks stolen and handed back — with every thread
/// made to steal first and leave its stolen chunks' finishing to the other, or left to timing.
/// (On the stepper's own two threads, not a rayon pool's: Miri finds Stacked-Borrows faults in
/// crossbeam-epoch, which rayon's pool uses, before it reaches brash's code.)
fn stealing_run(steps: usize, steal_first: bool) -> (Ice, Energy, usize, u64, [u64; 2]) {
    let (r, settings) = (0.1, falling_lattice_box());
    {
        let mut ice = Ice::from_spheres(falling_lattice(r));
        let mut stepper = Stepper::new(&settings);
        stepper.threads = Some(2);
        stepper.steal_first_for_tests(steal_first);
        stepper.advance_steps(&mut ice, None, &settings, steps, |_| {});
        (
            ice,
            stepper.energy,
            stepper.contact_count(),
            stepper.stolen_chunks(),
            [stepper.handed_chunks(), stepper.late_chunks()],
        )
    }
}

#[test]
fn contacts_computed_by_another_thread_give_the_same_bits() {
    // A thread done with its block of the force pass computes the contacts of chunks at the
    // back of another block; the owner sums them in its own order, and the spheres of such a
    // chunk are finished by whichever thread is free. Forcing every thread to steal first and
    // to leave the finishing of its stolen chunks to the other (so that many chunks change
    // hands twice) must give the same bits as leaving it to timing: 5 832 spheres falling into
    // a box, 300 steps in one call on 2 threads.
    let (a, ea, contacts_a, _, _) = stealing_run(300, false);
    let (b, eb, contacts_b, stolen, [handed, late]) = stealing_run(300, true);
    assert!(contacts_a > 1000 && contacts_b > 1000);
    assert!(stolen > 300, "only {stolen} chunks stolen in 300 steps");
    // Every stolen chunk finished once: nearly all by the other thread, the rest — a chunk
    // whose thief was still claiming it when the other looked — by its owner, last.
    assert_eq!(handed + late, stolen, "{handed} handed + {late} late");
    assert!(
        handed * 2 > stolen,
        "{handed} of {stolen} stolen chunks finished by a thread other than the owner"
    );
    assert!(a == b, "the states differ");
    assert_eq!(ea.total().to_bits(), eb.total().to_bits());
    assert_eq!(ea.kinetic.to_bits(), eb.kinetic.to_bits());
    assert_eq!(ea.elastic.to_bits(), eb.elastic.to_bits());
}

#[test]
fn a_few_parallel_steps_with_stolen_chunks_are_sound_under_miri() {
    // Sized for Miri (`.ci/miri`: `cargo +nightly miri test -p brash-dem --no-default-features
    // --test system under_miri`): the parallel force pass — its shared motion and loads, stolen
    // chunks finished by the other thread, spills between blocks — over 3 steps (2 under Miri) of
    // the lattice on 2 threads, against the same steps left to timing. Under Miri the lattice is 4³ = 64
    // spheres in chunks of 16 (natively 18³ in chunks of 256), so every parallel path runs.
    let steps = if cfg!(miri) { 2 } else { 3 };
    let (a, ..) = stealing_run(steps, false);
    let (b, _, _, stolen, [handed, late]) = stealing_run(steps, true);
    assert!(stolen > 0, "no chunk was stolen");
    assert_eq!(handed + late, stolen, "each stolen chunk finished once");
    assert!(a == b, "the states differ");
}
