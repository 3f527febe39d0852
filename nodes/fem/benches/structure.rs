//! FEM cost against size, and a static solve side by side with CalculiX (issue 5).
//!
//! `cargo bench -p brash-fem --bench structure` — for a simply supported steel plate meshed
//! with n × n MITC4 quads at about 10⁴, 10⁵ and 3·10⁵ degrees of freedom: element build +
//! assembly, Cholesky (symbolic + numeric), one static solve, 20 modes by Lanczos, a direct
//! Newmark step (and the 300 s response at 200 Hz it implies), and the 300 s modal response
//! with static correction (measured). Then the same plate (32 × 32, and 96 × 96) in CalculiX
//! (`ccx`, Debian package calculix-ccx; S4 shells) when it is installed: the centre
//! deflection of both and the wall-time ratio. Medians of `BRASH_BENCH_REPEATS` (default 3).

use std::time::Instant;

use brash_fem::dynamics::history::ModalResponse;
use brash_fem::dynamics::lanczos::lowest_modes;
use brash_fem::dynamics::{LinearSystem, LoadBasis, LoadHistory, OutputMap, Rayleigh, direct};
use brash_fem::problems;
use brash_fem::shell::ShellSection;
use brash_fem::structure::Model;

fn steel() -> ShellSection {
    ShellSection {
        thickness_m: 0.01,
        young_pa: 2.06e11,
        poisson: 0.3,
        density_kg_m3: 7850.0,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        last = Some(f());
        times.push(t.elapsed().as_secs_f64());
    }
    (median(times), last.expect("at least one repeat"))
}

fn scaling(repeats: usize) {
    println!(
        "{:>5} {:>8} {:>10} {:>10} {:>10} {:>10} {:>12} {:>14} {:>12}",
        "n",
        "dofs",
        "assemble",
        "factor",
        "solve",
        "20 modes",
        "Newmark step",
        "300 s direct*",
        "300 s modal"
    );
    for n in [40, 128, 224] {
        let p = problems::square_plate(n, 1.0, steel(), 1e3, false);
        let (t_assemble, (model, k, m)) = time(repeats, || {
            let model = Model::new(p.structure.clone()).unwrap();
            let k = model.stiffness();
            let m = model.mass(true);
            (model, k, m)
        });
        let (t_factor, mut chol) = time(repeats, || model.factor(&k).unwrap());
        let f = model.load_vector(&p.loads);
        let (t_solve, _) = time(repeats, || {
            let mut x = f.clone();
            chol.solve_in_place(&mut x);
            x
        });
        let sys = LinearSystem {
            pattern: model.pattern.clone(),
            stiffness: k.clone(),
            mass: m.clone(),
            damping: Rayleigh::NONE,
        };
        let (t_modes, modes) = time(1, || lowest_modes(&sys, 20, 0.0, 1e-8).unwrap());
        let mut sys = sys;
        sys.damping =
            Rayleigh::from_two_frequencies(0.02, modes.omega_rad_s[0], modes.omega_rad_s[19]);
        let dt = 0.005;
        let mut newmark =
            direct::Newmark::new(&sys, dt, direct::NewmarkParams::AVERAGE_ACCELERATION, &f)
                .unwrap();
        let steps = 20;
        let t = Instant::now();
        for _ in 0..steps {
            newmark.step(&f);
        }
        let t_step = t.elapsed().as_secs_f64() / steps as f64;
        // 300 s at 200 Hz of a load on 4 single nodes, 2 outputs, by modes + static correction.
        let loads = LoadBasis {
            columns: (0..4)
                .map(|k| {
                    let node = p.loads[(k + 1) * p.loads.len() / 5].0;
                    model
                        .load_vector(&[(node, [0.0, 0.0, -1.0, 0.0, 0.0, 0.0])])
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| **v != 0.0)
                        .map(|(i, v)| (i, *v))
                        .collect()
                })
                .collect(),
        };
        let outputs = OutputMap {
            rows: vec![
                model.stress_rows(n * n / 2 + n / 2, 0.0, 0.0).unwrap()[0].clone(),
                model.stress_rows(n * n / 4, 0.0, 0.0).unwrap()[3].clone(),
            ],
        };
        let samples = 60_000;
        let history = LoadHistory {
            dt_s: dt,
            values: (0..=samples)
                .map(|s| {
                    (0..4)
                        .map(|k| 1e4 * (s as f64 * 0.013 * (k + 1) as f64).sin().max(0.0))
                        .collect()
                })
                .collect(),
        };
        let t = Instant::now();
        let y = ModalResponse::respond(&sys, &modes, &loads, &outputs, &history, true).unwrap();
        let t_modal = t.elapsed().as_secs_f64();
        assert_eq!(y.len(), samples + 1);
        println!(
            "{n:>5} {:>8} {:>9.3}s {:>9.3}s {:>9.4}s {:>9.2}s {:>11.4}s {:>13.0}s {:>11.2}s",
            model.free_dofs,
            t_assemble,
            t_factor,
            t_solve,
            t_modes,
            t_step,
            t_step * samples as f64,
            t_modal
        );
    }
    println!("* projected: the measured Newmark step × 60 000 steps (300 s at 200 Hz)");
}

/// The plate as a CalculiX input deck: S4 shells, the same supports on the translations and the
/// same nodal loads.
fn calculix_deck(p: &problems::Problem) -> String {
    let s = &p.structure;
    let mut deck = String::from("*NODE, NSET=NALL\n");
    for (i, x) in s.nodes.iter().enumerate() {
        deck += &format!("{}, {:.12e}, {:.12e}, {:.12e}\n", i + 1, x[0], x[1], x[2]);
    }
    deck += "*ELEMENT, TYPE=S4, ELSET=PLATE\n";
    for (e, sh) in s.shells.iter().enumerate() {
        let n = sh.nodes.as_slice();
        deck += &format!(
            "{}, {}, {}, {}, {}\n",
            e + 1,
            n[0] + 1,
            n[1] + 1,
            n[2] + 1,
            n[3] + 1
        );
    }
    let m = &s.shell_sections[0];
    deck += &format!(
        "*MATERIAL, NAME=STEEL\n*ELASTIC\n{:e}, {}\n*SHELL SECTION, ELSET=PLATE, MATERIAL=STEEL\n{}\n",
        m.young_pa, m.poisson, m.thickness_m
    );
    deck += "*BOUNDARY\n";
    for &(node, dof) in &s.fixed {
        if dof < 3 {
            deck += &format!("{}, {}, {}\n", node + 1, dof + 1, dof + 1);
        }
    }
    deck += "*STEP\n*STATIC\n*CLOAD\n";
    // Loads on supported degrees of freedom go to the support (CalculiX refuses them); values
    // short enough for CalculiX's 20-character fields.
    for (node, f) in p.loads.iter().filter(|(n, _)| !s.fixed.contains(&(*n, 2))) {
        deck += &format!("{}, 3, {:.10e}\n", node + 1, f[2]);
    }
    deck += "*NODE FILE\nU\n*END STEP\n";
    deck
}

/// The displacement along z of node `node` (1-based) from a CalculiX .frd file.
fn frd_uz(text: &str, node: usize) -> Option<f64> {
    let mut in_disp = false;
    for line in text.lines() {
        if line.contains("DISP") {
            in_disp = true;
            continue;
        }
        if in_disp && line.starts_with(" -1") && line.len() >= 49 {
            let id: usize = line[3..13].trim().parse().ok()?;
            if id == node {
                return line[37..49].trim().parse().ok();
            }
        }
        if in_disp && line.starts_with(" -3") {
            in_disp = false;
        }
    }
    None
}

fn calculix(repeats: usize) {
    if std::process::Command::new("ccx")
        .arg("-v")
        .output()
        .is_err()
    {
        println!(
            "CalculiX (ccx) is not installed: `apt-get install calculix-ccx` for the comparison"
        );
        return;
    }
    println!(
        "\nstatic solve of the same plate mesh (S4 in CalculiX, MITC4 here); Navier: w = 0.0040624 q a⁴/D"
    );
    for n in [32, 96] {
        let p = problems::square_plate(n, 1.0, steel(), 1e3, false);
        let dir = std::env::temp_dir().join(format!("brash-ccx-{n}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("plate.inp"), calculix_deck(&p)).unwrap();
        let (t_ccx, out) = time(repeats, || {
            std::process::Command::new("ccx")
                .arg("plate")
                .current_dir(&dir)
                .env("OMP_NUM_THREADS", "1")
                .output()
                .unwrap()
        });
        assert!(
            out.status.success(),
            "ccx failed: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        let frd = std::fs::read_to_string(dir.join("plate.frd")).unwrap();
        // CalculiX expands each shell node i (1-based) of an N-node mesh into three through the
        // thickness, N + 3(i − 1) + 1..=3, and writes the two faces: their mean is the mid-plane.
        let base = p.structure.nodes.len() + 3 * p.probe.0;
        let w_ccx = 0.5
            * (frd_uz(&frd, base + 1).expect("the centre's bottom node in the .frd")
                + frd_uz(&frd, base + 3).expect("the centre's top node in the .frd"));
        let (t_ours, w_ours) = time(repeats, || {
            let model = Model::new(p.structure.clone()).unwrap();
            model.solve_static(&p.loads).unwrap()[p.probe.0][2]
        });
        println!(
            "n = {n:>3}: brash w = {w_ours:.6e} m in {t_ours:.3} s, CalculiX w = {w_ccx:.6e} m in {t_ccx:.3} s (1 thread): difference {:+.3} %, Navier {:.6e} m, time ratio CalculiX/brash {:.1}",
            100.0 * (w_ours / w_ccx - 1.0),
            p.expected,
            t_ccx / t_ours
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let repeats = std::env::var("BRASH_BENCH_REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    scaling(repeats);
    calculix(repeats);
}
