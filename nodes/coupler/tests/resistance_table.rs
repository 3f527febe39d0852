//! Ice resistance of a ship through a brash channel at 5 kn, the coupled DEM beside the
//! Finnish-Swedish R_CH and the paper's Dubrovin load, printed as a table (a comparison, not a
//! number tuned to pass: only sanity is asserted). The ship is the small one of
//! `launch/channel-small.toml` (12 m, 0.4 m ice at 90 %), 10 s simulated, the mean taken over the
//! last 4 s with the whole hull in the ice; `cargo bench --bench channel -- resistance` runs the
//! 120 m ship.

use std::path::Path;

use brash_coupler::in_process::{run_coupled, run_coupled_in};
use brash_coupler::resistance::{
    dubrovin_for_hull, fsicr_channel_resistance_n, fsicr_ship_from_hull,
};
use brash_dem::params::DemParams;
use brash_dem::scene::KNOT_M_S;

#[test]
fn ice_resistance_at_5_kn_beside_fsicr_and_dubrovin() {
    let launch = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../launch/channel-small.toml");
    let plan = brash_launch::load(&launch).unwrap();
    let node = plan.nodes.iter().find(|n| n.name == "dem").unwrap();
    let mut params: DemParams = serde_json::from_value(node.params.clone()).unwrap();
    params.scene.speed_kn = 5.0;
    let run = run_coupled(&params, plan.seed, 6.0, 4.0).unwrap();
    let hull = params.scene.hull_params().unwrap();
    // The same in the potential flow around the hull (the fluid node's default model and grid
    // of launch/channel-small-potential.toml; Fr 0.24, waves on).
    let potential = {
        use brash_fluid::params::{FluidParams, grid_box};
        use brash_fluid::stage::ship_flow;
        let plan =
            brash_launch::load(&launch.with_file_name("channel-small-potential.toml")).unwrap();
        let fluid: FluidParams = serde_json::from_value(
            plan.nodes
                .iter()
                .find(|n| n.name == "fluid")
                .unwrap()
                .params
                .clone(),
        )
        .unwrap();
        let grid = grid_box(&hull, &fluid.grid).unwrap();
        let flow = ship_flow(&fluid, &hull, 5.0 * KNOT_M_S, &grid).unwrap();
        let sampled = flow.sample_grid(grid);
        run_coupled_in(&params, plan.seed, 6.0, 4.0, Some(&sampled)).unwrap()
    };
    let ice = &params.scene.ice;
    let fsicr = fsicr_ship_from_hull(&hull, ice.thickness_m);
    let r_ch = fsicr_channel_resistance_n(&fsicr);
    let dubrovin = dubrovin_for_hull(
        &hull,
        ice.thickness_m,
        ice.density_kg_m3 / 1000.0,
        ice.friction,
        5.0 * KNOT_M_S,
    );
    println!(
        "| ship | DEM mean ice resistance, N: still water | in the potential flow | FSICR R_CH, N | Dubrovin Eq. 17 (paper units) |"
    );
    println!("|---|---|---|---|---|");
    println!(
        "| {} m × {} m, {} m ice at {} %, 5 kn | {:.4e} | {:.4e} | {:.4e} | {:.4e} |",
        hull.length_m,
        hull.breadth_m,
        ice.thickness_m,
        ice.concentration * 100.0,
        run.mean_resistance_n,
        potential.mean_resistance_n,
        r_ch,
        dubrovin
    );
    println!(
        "(FSICR inputs from the hull: L_PAR {} m, A_wf {:.2} m², α {:.1}°, φ₂ {:.1}°, H_M = h)",
        fsicr.parallel_length_m,
        fsicr.foreship_waterplane_m2,
        fsicr.waterline_angle_deg,
        fsicr.bow_angle_deg
    );
    for (what, v) in [
        ("DEM", run.mean_resistance_n),
        ("DEM in the flow", potential.mean_resistance_n),
        ("R_CH", r_ch),
        ("Dubrovin", dubrovin),
    ] {
        assert!(v.is_finite() && v > 0.0, "{what}: {v}");
    }
}
