//! The channel scene on a small ship: a 90 % field of plate pieces pushed by the bow, the
//! moving window, level-ice edges, an unsafe time step refused, and determinism.

mod common;

use brash_dem::scene::{ChannelScene, ChannelSceneConfig, IceConfig, WindowConfig};
use brash_hull::HullParams;

/// A 12 m hull (3 m breadth) in 0.4 m ice at 90 %: ~1 000 spheres, quick enough for CI.
fn small(speed_kn: f64) -> ChannelSceneConfig {
    ChannelSceneConfig {
        hull_params: Some(HullParams {
            length_m: 12.0,
            breadth_m: 3.0,
            draught_m: 1.0,
            depth_m: 2.0,
            bow_length_m: 4.0,
            stern_length_m: 3.0,
            stem_angle_deg: 30.0,
            entrance_half_angle_deg: 30.0,
            flare_deg: 10.0,
        }),
        speed_kn,
        ice: IceConfig {
            thickness_m: 0.4,
            concentration: 0.9,
            side_range_m: [1.2, 2.0],
            ..IceConfig::default()
        },
        window: WindowConfig {
            ahead_m: 8.0,
            behind_m: 2.0,
            behind_bow_m: None,
            strip_m: 4.5,
        },
        mesh: brash_dem::scene::HullMeshConfig {
            stations: 24,
            levels: 6,
            panel_stations: 2,
            panel_levels: 2,
        },
        start_gap_m: 0.5,
        ..ChannelSceneConfig::default()
    }
}

/// Signed distance of `p` (world) from the hull surface along y at its (x, z): negative inside.
fn outside_by(scene: &ChannelScene, p: [f64; 3]) -> f64 {
    let o = scene.hull_origin_m();
    let (x, z) = (p[0] - o[0] + 0.5 * scene.hull.length_m, p[2] - o[2]);
    if !(0.0..=scene.hull.depth_m).contains(&z) {
        return f64::INFINITY;
    }
    let half = scene.hull.half_breadth_m(x, z);
    if half <= 0.0 {
        return f64::INFINITY;
    }
    p[1].abs() - half
}

#[test]
fn a_90_percent_field_pushed_by_the_bow_stays_outside_the_hull_and_gains_no_energy() {
    let mut scene = ChannelScene::new(small(6.0), 1, false).unwrap();
    // The strips seeded before the bow arrives, in undisturbed water, reach the target; later
    // strips count the ice already pushed (running dry, nothing slows it) into them.
    let c = scene.seeded_concentration();
    assert!(
        (c / 0.9 - 1.0).abs() < 0.01,
        "concentration {c} ({:?})",
        scene.strip_concentrations
    );
    let dt = scene.settings.dt_s;
    let steps = (3.0 / dt) as usize; // the bow sails ~9 m: past the first strips
    let mut worst_overlap = 0.0f64;
    let mut peak_load = 0.0f64;
    let mut worst_gain = 0.0f64;
    let mut max_spheres = 0;
    let mut e_prev = None;
    for step in 0..steps {
        scene.step();
        if step % 50 == 0 {
            scene.maintain_window().unwrap();
        }
        max_spheres = max_spheres.max(scene.sphere_count());
        let e = &scene.stepper.energy;
        worst_overlap = worst_overlap.max(e.max_overlap_ratio);
        // Energy never grows without a source: E_mech + dissipated − supplied + removed is
        // constant up to the ledger's discretisation error; it must not rise.
        let l = &scene.stepper.ledger;
        let balance = e.total() + l.dissipated_j() - l.supplied_j() + l.removed_j;
        let start = *e_prev.get_or_insert(balance);
        let scale = l.supplied_j().max(1.0);
        worst_gain = worst_gain.max((balance - start) / scale);
        peak_load = peak_load.max(
            scene
                .stepper
                .panel_loads
                .iter()
                .map(|p| -p.force_n[0])
                .sum::<f64>(),
        );
    }
    // No sphere centre is inside the hull.
    for (i, &p) in scene.ice.spheres.position_m.iter().enumerate() {
        let d = outside_by(&scene, p);
        assert!(d > 0.0, "sphere {i} at {p:?} is {d} m inside the hull");
    }
    // Soft contact (E = 50 MPa) and 3 m/s impacts of pieces of ~1 t: Hertz puts the peak overlap
    // near 0.2 r; a quarter of the radius is the stated bound.
    assert!(
        worst_overlap < 0.25,
        "largest overlap {worst_overlap} of the radius"
    );
    assert!(
        worst_gain < 0.05,
        "energy grew by {worst_gain} of the work the hull supplied"
    );
    assert!(peak_load > 0.0, "the bow never touched the ice");
    assert!(scene.stepper.ledger.hull_work_j > 0.0);
    // The window moved: ice was added ahead and removed behind, and stays bounded.
    assert!(scene.strip_concentrations.len() >= 4);
    assert!(
        scene.stepper.ledger.removed_j != 0.0
            || scene
                .ice
                .spheres
                .position_m
                .iter()
                .all(|p| p[0] > scene.stern_x_m() - 2.0)
    );
    assert!(max_spheres < 3000, "{max_spheres} spheres");
}

#[test]
fn a_window_cut_behind_the_bow_keeps_only_the_ice_ahead_of_the_cut() {
    // The 12 m ship through the field, the window cut 3 m behind the bow (11 m ahead of the
    // stern's cut): after every upkeep no piece's centre lies behind the cut, and fewer spheres are
    // stepped at the end than with the window behind the stern; the cut out of range is refused by name.
    let run = |behind_bow_m: Option<f64>| {
        let mut config = small(6.0);
        config.start_gap_m = 0.0;
        config.window.behind_bow_m = behind_bow_m;
        let mut scene = ChannelScene::new(config, 1, false).unwrap();
        for step in 0..6000 {
            scene.step();
            if step % 50 == 0 {
                scene.maintain_window().unwrap();
                if let Some(b) = behind_bow_m {
                    let cut = scene.bow_x_m() - b;
                    // Pieces are removed by their centres (a clump's, a free sphere's).
                    let s = &scene.ice.spheres;
                    let free =
                        (0..s.len()).filter(|&i| s.clump_of[i] == brash_dem::particles::FREE);
                    let last = scene
                        .ice
                        .clumps
                        .iter()
                        .map(|c| c.position_m[0])
                        .chain(free.map(|i| s.position_m[i][0]))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        last >= cut,
                        "a piece at x = {last} m behind the cut at {cut} m"
                    );
                }
            }
        }
        if let Some(b) = behind_bow_m {
            // The cut has moved into the ice (which starts at x = 0): ice was removed.
            assert!(
                scene.bow_x_m() - b > 1.0,
                "the cut at {} m",
                scene.bow_x_m() - b
            );
        }
        scene.sphere_count()
    };
    let (cut, whole) = (run(Some(3.0)), run(None));
    assert!(
        (cut as f64) < 0.9 * whole as f64,
        "{cut} spheres with the cut behind the bow, {whole} behind the stern"
    );
    for bad in [0.0, -1.0, 14.5] {
        let mut config = small(6.0);
        config.window.behind_bow_m = Some(bad);
        let e = ChannelScene::new(config, 1, false)
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("window.behind_bow_m"), "{bad}: {e}");
    }
}

#[test]
fn an_unsafe_time_step_is_refused_with_its_bound() {
    let mut config = small(6.0);
    let bound = ChannelScene::new(config.clone(), 1, false)
        .unwrap()
        .time_step_bound;
    config.dt_s = Some(2.0 * bound.0);
    let e = ChannelScene::new(config, 1, false)
        .err()
        .unwrap()
        .to_string();
    assert!(e.starts_with("dt_s:"), "{e}");
    assert!(
        e.contains(&format!("{:e}", bound.0)) || e.contains(&format!("{}", bound.0)),
        "{e}"
    );
}

#[test]
fn fewer_steps_per_contact_give_a_longer_step_and_too_few_are_refused() {
    use brash_dem::material::{Effective, Material};
    use brash_dem::timestep::{hertz_contact_time_s, rayleigh_time_s};
    // The small scene's step is the Hertz contact time of a sphere meeting the steel hull at
    // the ship's speed + 1 m/s over `steps_per_contact`, unless 0.2 x the Rayleigh time is
    // smaller: each computed here from the formulas (to 1e-12).
    let ice = Material {
        young_pa: 5e7,
        poisson: 0.3,
        density_kg_m3: 910.0,
    };
    let steel = Material {
        young_pa: 2.06e11,
        poisson: 0.3,
        density_kg_m3: 7850.0,
    };
    let r = 0.2;
    let contact = Effective::sphere_wall(&ice, r, ice.sphere_mass_kg(r), &steel);
    let t_c = hertz_contact_time_s(&contact, 6.0 * brash_dem::scene::KNOT_M_S + 1.0);
    let rayleigh = 0.2 * rayleigh_time_s(&ice, r);
    for steps in [20.0, 15.0, 10.0] {
        let mut config = small(6.0);
        config.level_ice.model = brash_dem::scene::EdgeModel::Rigid;
        config.steps_per_contact = steps;
        let bound = ChannelScene::new(config, 1, false).unwrap().time_step_bound;
        let want = (t_c / steps).min(rayleigh);
        assert!(
            (bound.0 - want).abs() < 1e-12 * want,
            "{steps} steps: {bound:?}, want {want:e}"
        );
    }
    for steps in [9.9, 0.0, 101.0, f64::NAN] {
        let mut config = small(6.0);
        config.steps_per_contact = steps;
        let e = ChannelScene::new(config, 1, false)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.starts_with(&format!(
                "steps_per_contact = {steps} is out of range (allowed 10 ..= 100"
            )),
            "{e}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_scene_after_many_steps() {
    let run = |seed| {
        let mut scene = ChannelScene::new(small(4.0), seed, false).unwrap();
        for step in 0..2000 {
            scene.step();
            if step % 50 == 0 {
                scene.maintain_window().unwrap();
            }
        }
        scene.ice
    };
    let (a, b) = (run(3), run(3));
    assert!(a == b, "same seed, different states");
    assert!(run(4) != a);
}

#[test]
fn the_parallel_paths_with_clumps_bonds_and_hull_are_deterministic_per_thread_count() {
    // The small ship with a long window: more than the 4 096 spheres from which the stepper cuts
    // its work into blocks per thread, so plate clumps, the bonded level-ice edges and the hull
    // all go through the blocks, their spills and the deferred spheres.
    let config = || {
        let mut c = small(6.0);
        c.window.ahead_m = 80.0;
        // (Over that many strips some cannot reach 90 % with these pieces: 80 % here.)
        c.ice.concentration = 0.8;
        // The bow starts at the ice, so that the hull is in contact within the 1000 steps.
        c.start_gap_m = 0.0;
        c
    };
    let run = |threads: usize| {
        common::on_threads(threads, || {
            let mut scene = ChannelScene::new(config(), 1, false).unwrap();
            let spheres = scene.sphere_count();
            let mut hull_steps = 0;
            for _ in 0..1000 {
                scene.step();
                hull_steps += usize::from(!scene.stepper.panel_loads.is_empty());
            }
            assert!(!scene.ice.clumps.is_empty() && !scene.ice.bonds.is_empty());
            (scene.ice, (spheres, hull_steps))
        })
    };
    let (a, (spheres, hull_steps)) = run(2);
    assert!(
        spheres > 4096,
        "{spheres} spheres: below the parallel paths"
    );
    assert!(
        hull_steps > 100,
        "the hull touched the ice in {hull_steps} of 1000 steps"
    );
    let (b, _) = run(2);
    assert!(a == b, "2 threads twice, different states");
    let (c, _) = run(1);
    let gap = a
        .spheres
        .position_m
        .iter()
        .zip(&c.spheres.position_m)
        .flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs()))
        .fold(0.0, f64::max);
    assert!(gap < 1e-6, "1 and 2 threads {gap} m apart after 1000 steps");
}

#[test]
fn steps_taken_in_one_call_give_the_states_and_hull_loads_of_one_call_each() {
    // Plate clumps, bonded level-ice edges, the hull in contact: 50 steps per call (as the node
    // takes the steps between two load outputs) against one call per step, over 2000 steps.
    let run = |one_call: bool| {
        let mut c = small(4.0);
        c.start_gap_m = 0.0;
        let mut scene = ChannelScene::new(c, 5, false).unwrap();
        let mut loads = Vec::new();
        for _ in 0..40 {
            if one_call {
                scene.steps(50, |s| loads.push(s.panel_loads.clone()));
            } else {
                for _ in 0..50 {
                    scene.step();
                    loads.push(scene.stepper.panel_loads.clone());
                }
            }
            scene.maintain_window().unwrap();
        }
        assert!(
            loads.iter().any(|l| !l.is_empty()),
            "the hull never touched"
        );
        assert!(!scene.ice.clumps.is_empty() && !scene.ice.bonds.is_empty());
        (scene.ice, loads, scene.time_s)
    };
    let (a, la, ta) = run(false);
    let (b, lb, tb) = run(true);
    assert!(a == b, "the states differ");
    assert!(la == lb, "the hull panel loads differ");
    assert_eq!(ta.to_bits(), tb.to_bits());
}

#[test]
fn the_hull_near_list_finds_the_same_contacts_as_searching_every_sphere_every_step() {
    // The bow pushing a 90 % field at 9 kn (fast relative motion: the list goes stale often),
    // the window moving (spheres added and removed: the list must be rebuilt), on two threads.
    // The near list, kept between rebuilds, must give the same hull contacts as searching the
    // hull's grid for every sphere every step: the same ice and panel loads, bit for bit.
    let run = |every_step: bool| {
        common::on_threads(2, || {
            let mut config = small(9.0);
            config.start_gap_m = 0.0;
            let mut scene = ChannelScene::new(config, 1, false).unwrap();
            scene.stepper.hull_search_every_step_for_tests(every_step);
            let mut loads = Vec::new();
            for step in 0..3000 {
                scene.step();
                loads.extend(scene.stepper.panel_loads.iter().copied());
                if step % 50 == 0 {
                    scene.maintain_window().unwrap();
                }
            }
            let (builds, listed) = scene.stepper.hull_near_list();
            let spheres = scene.sphere_count();
            (scene.ice, loads, builds, listed, spheres)
        })
    };
    let (ice_list, loads_list, builds, listed, spheres) = run(false);
    let (ice_all, loads_all, builds_all, _, _) = run(true);
    assert!(
        loads_list.len() > 1000,
        "only {} panel loads: the hull barely touched the ice",
        loads_list.len()
    );
    assert_eq!(builds_all, 3000, "the full search runs every step");
    assert!(
        builds < 1000,
        "the near list was rebuilt in {builds} of 3000 steps: it is not reused"
    );
    assert!(
        listed > 0 && listed < spheres / 2,
        "{listed} of {spheres} spheres on the near list"
    );
    assert!(loads_list == loads_all, "different panel loads");
    assert!(ice_list == ice_all, "different ice");
}

#[test]
fn rigid_level_ice_edges_let_the_contacts_set_the_time_step_and_flag_a_load_their_bonds_would_not_carry()
 {
    use brash_dem::params::DemParams;
    use brash_dem::scene::EdgeModel;
    use brash_dem::stage::{DemError, DemStage};
    use brash_schemas::validity::RIGID_EDGE;
    let with = |model: EdgeModel, strength_pa: f64| {
        let mut c = small(6.0);
        c.start_gap_m = 0.0;
        c.level_ice.model = model;
        c.level_ice.tensile_strength_pa = strength_pa;
        c.level_ice.shear_strength_pa = strength_pa;
        c
    };
    let bonded = ChannelScene::new(with(EdgeModel::Bonded, 6e5), 1, false).unwrap();
    let rigid = ChannelScene::new(with(EdgeModel::Rigid, 6e5), 1, false).unwrap();
    // The bonds' axial period sets the bonded scene's step; the contacts set the rigid one's.
    assert!(
        bonded.time_step_bound.1.contains("bond"),
        "{:?}",
        bonded.time_step_bound
    );
    assert!(
        !rigid.time_step_bound.1.contains("bond"),
        "{:?}",
        rigid.time_step_bound
    );
    assert!(
        rigid.time_step_bound.0 > 1.5 * bonded.time_step_bound.0,
        "{:?} against {:?}",
        rigid.time_step_bound,
        bonded.time_step_bound
    );
    // A rigid edge: one fixed row, no bonds; the bonded edge: two rows per side and bonds.
    let edge_spheres = |s: &ChannelScene| s.ice.spheres.kinematic.iter().filter(|&&k| k).count();
    assert!(rigid.ice.bonds.is_empty() && !bonded.ice.bonds.is_empty());
    assert!(edge_spheres(&rigid) > 0);
    assert_eq!(
        rigid.sphere_count() + edge_spheres(&bonded),
        bonded.sphere_count(),
        "the rigid edge should be the bonded edge's inner row"
    );
    // The check: the bow pushes the dry field into the edges for 3 s (a jam: the edges take
    // tens of kN across). Strong enough (1 GPa) the loads stay valid; at the bonds' own strength
    // (0.6 MPa: 19 kN across an edge sphere) they are flagged, as at 1 Pa.
    let flags = |config: ChannelSceneConfig| {
        let params = DemParams {
            scene: config,
            ..DemParams::default()
        };
        let mut stage = DemStage::new(&params, 1, false, 3.0).unwrap();
        let mut flagged_at = None;
        while !stage.is_finished() {
            stage
                .advance(|_| {}, |_, _, _, _| Ok::<(), DemError>(()))
                .unwrap();
            stage.scene.maintain_window().unwrap();
            if flagged_at.is_none() && stage.flags() & RIGID_EDGE != 0 {
                flagged_at = Some(stage.time_s());
            }
        }
        (stage.flags(), flagged_at)
    };
    let (strong, _) = flags(with(EdgeModel::Rigid, 1e9));
    assert_eq!(strong & RIGID_EDGE, 0, "a 1 GPa edge flagged");
    let (real, real_at) = flags(with(EdgeModel::Rigid, 6e5));
    assert!(
        real & RIGID_EDGE != 0,
        "the jam never overloaded a 0.6 MPa edge"
    );
    let (weak, at) = flags(with(EdgeModel::Rigid, 1.0));
    assert!(weak & RIGID_EDGE != 0, "a 1 Pa edge was never overloaded");
    assert!(
        at <= real_at,
        "a weaker edge flagged later: {at:?} > {real_at:?}"
    );
    let (bonded_weak, _) = flags(with(EdgeModel::Bonded, 1.0));
    assert_eq!(bonded_weak & RIGID_EDGE, 0, "bonded edges break instead");
    eprintln!("rigid edges flagged at {at:?} s (1 Pa), {real_at:?} s (0.6 MPa)");
}

/// The panel loads published over a run of `params` for `duration_s`: each load interval's
/// (time, panel id → force) and every step's panel forces, as the stepper had them.
type PanelForces = std::collections::BTreeMap<u32, [f64; 3]>;

fn loads_and_steps(
    params: &brash_dem::params::DemParams,
    duration_s: f64,
) -> (f64, Vec<(f64, PanelForces)>, Vec<PanelForces>) {
    use brash_dem::stage::{DemError, DemStage};
    let mut stage = DemStage::new(params, 1, false, duration_s).unwrap();
    let (mut loads, mut steps) = (Vec::new(), Vec::new());
    while !stage.is_finished() {
        stage
            .advance(
                |stepper| {
                    steps.push(
                        stepper
                            .panel_loads
                            .iter()
                            .map(|l| (l.panel_id, l.force_n))
                            .collect::<PanelForces>(),
                    );
                },
                |_, t, panels, _| {
                    loads.push((
                        t,
                        panels
                            .iter()
                            .map(|p| (p.panel_id, p.force_n))
                            .collect::<PanelForces>(),
                    ));
                    Ok::<(), DemError>(())
                },
            )
            .unwrap();
    }
    (stage.dt_s(), loads, steps)
}

#[test]
fn a_step_dividing_only_the_coupling_interval_shares_the_step_a_load_edge_falls_in() {
    use brash_dem::params::{DemParams, StepDivides};
    // The bow 0.5 m before the ice: in it from 0.16 s on.
    let mut config = small(6.0);
    let (coupling_s, load_s) = (0.01, 0.002);
    // A step of 10 ms / n with n not a multiple of 5 (the loads per coupling interval), within
    // the stable bound: the load edges fall inside steps.
    let bound = ChannelScene::new(config.clone(), 1, false)
        .unwrap()
        .time_step_bound
        .0;
    let mut n = (coupling_s / bound + 0.5).ceil() as u64;
    while n.is_multiple_of(5) {
        n += 1;
    }
    config.dt_s = Some(coupling_s / (n as f64 - 0.5));
    let params = |divides| DemParams {
        coupling_interval_s: coupling_s,
        load_interval_s: load_s,
        step_divides: divides,
        scene: config.clone(),
        ..DemParams::default()
    };
    let duration_s = 1.0;
    let (dt, loads, steps) = loads_and_steps(&params(StepDivides::CouplingInterval), duration_s);
    assert!(
        (dt * n as f64 - coupling_s).abs() < 1e-15,
        "dt {dt:e}, n {n}"
    );
    assert_eq!(steps.len() as u64, n * 100);
    assert_eq!(loads.len(), 500);
    // Each load: the mean over its interval of the steps' forces, each step (held over
    // ((j − 1) dt, j dt]) weighted by the time it spends in the interval.
    let mut loaded = 0;
    for (k, (t, panels)) in loads.iter().enumerate() {
        let (lo, hi) = (k as f64 * load_s, (k + 1) as f64 * load_s);
        assert!((t - hi).abs() < 1e-12, "load {k} at {t} s, want {hi} s");
        let mut want = PanelForces::new();
        let mut weight = 0.0;
        for (j, step) in steps.iter().enumerate() {
            let (a, b) = (j as f64 * dt, (j + 1) as f64 * dt);
            let w = ((b.min(hi) - a.max(lo)) / dt).max(0.0);
            if w < 1e-9 {
                continue;
            }
            weight += w;
            for (&id, f) in step {
                let e = want.entry(id).or_insert([0.0; 3]);
                for c in 0..3 {
                    e[c] += w * f[c];
                }
            }
        }
        assert!(
            (weight - load_s / dt).abs() < 1e-9,
            "load {k}: {weight} steps"
        );
        assert_eq!(
            panels.keys().collect::<Vec<_>>(),
            want.keys().collect::<Vec<_>>(),
            "load {k}'s panels"
        );
        for (id, f) in panels {
            let scale = want.values().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
            for c in 0..3 {
                let w = want[id][c] / weight;
                assert!(
                    (f[c] - w).abs() <= 1e-12 * scale,
                    "load {k}, panel {id}: {f:?} against {:?}",
                    want[id].map(|v| v / weight)
                );
            }
            if f.iter().any(|&v| v != 0.0) {
                loaded += 1;
            }
        }
    }
    assert!(loaded > 100, "only {loaded} panel loads were nonzero");
    // Where a step divides the load interval anyway, both settings are the same steps and
    // loads, bit for bit.
    let mut whole = config.clone();
    whole.dt_s = Some(coupling_s / ((5 * (n / 5 + 1)) as f64 - 0.5));
    let on_steps = |divides| {
        let p = DemParams {
            scene: whole.clone(),
            ..params(divides)
        };
        loads_and_steps(&p, 0.1)
    };
    let (dt_c, loads_c, _) = on_steps(StepDivides::CouplingInterval);
    let (dt_l, loads_l, _) = on_steps(StepDivides::LoadInterval);
    assert_eq!(dt_c.to_bits(), dt_l.to_bits());
    assert!(loads_c == loads_l, "the same steps gave other loads");
}
