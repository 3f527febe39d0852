//! Prints the shell verification problems' answers against mesh density (for the tests' and
//! BENCHMARKS.md's tables): `cargo run --release -p brash-fem --example shell_convergence`.

use brash_fem::problems::{self, Problem};
use brash_fem::shell::ShellSection;
use brash_fem::structure::Model;

fn run(name: &str, p: Problem) {
    let dofs_start = std::time::Instant::now();
    let model = Model::new(p.structure.clone()).unwrap();
    let u = model.solve_static(&p.loads).unwrap();
    let v = u[p.probe.0][p.probe.1];
    println!(
        "{name:32} dofs {:7}  value {:+.5e}  expected {:+.5e}  ratio {:.4}  {:.3} s",
        model.free_dofs,
        v,
        p.expected,
        v / p.expected,
        dofs_start.elapsed().as_secs_f64()
    );
}

fn main() {
    for n in [4, 8, 16, 32] {
        run(&format!("Scordelis-Lo {n}x{n}"), problems::scordelis_lo(n));
    }
    for n in [4, 8, 16, 32] {
        run(
            &format!("pinched cylinder {n}x{n}"),
            problems::pinched_cylinder(n),
        );
    }
    for n in [4, 8, 16, 32] {
        run(
            &format!("hemisphere {n}x{n}"),
            problems::pinched_hemisphere(n),
        );
    }
    for (a, b) in [(6, 1), (12, 2), (24, 4), (48, 8)] {
        run(
            &format!("twisted in-plane {a}x{b}"),
            problems::twisted_beam(a, b, true),
        );
        run(
            &format!("twisted out-of-plane {a}x{b}"),
            problems::twisted_beam(a, b, false),
        );
    }
    let section = ShellSection {
        thickness_m: 0.01,
        young_pa: 2.06e11,
        poisson: 0.3,
        density_kg_m3: 7850.0,
    };
    for n in [4, 8, 16, 32] {
        run(
            &format!("Navier plate quads {n}x{n}"),
            problems::square_plate(n, 1.0, section, 1e3, false),
        );
        run(
            &format!("Navier plate triangles {n}x{n}"),
            problems::square_plate(n, 1.0, section, 1e3, true),
        );
    }
}
