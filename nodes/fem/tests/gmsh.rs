//! Gmsh meshes (issue 19): a hand-written 4.1 mesh of the public Patran plate of
//! `tests/nastran.rs` (the same 36 nodes and 25 quadrangles, its physical groups as the section
//! and the clamped edge) solves as the Nastran deck does; what the reader does not model is
//! refused naming the line.

use brash_fem::gmsh::{self, GroupRoles, GroupSection};
use brash_fem::nastran;
use brash_fem::structure::Model;

/// The plate as Gmsh 4.1 writes it: surface 1 in group "plate", the clamped edge x = 0 as the
/// 2-node lines of curve 1 in group "clamped".
fn plate_msh() -> String {
    let mut m = String::from(
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n1 1 \"clamped\"\n2 2 \"plate\"\n$EndPhysicalNames\n\
         $Entities\n0 1 1 0\n1 0 0 0 0 10 0 1 1 0\n1 0 0 0 10 10 0 1 2 0\n$EndEntities\n$Nodes\n1 36 1 36\n2 1 0 36\n",
    );
    for i in 1..=36 {
        m += &format!("{i}\n");
    }
    for i in 0..36 {
        m += &format!("{} {} 0\n", 2 * (i % 6), 2 * (i / 6));
    }
    m += "$EndNodes\n$Elements\n2 30 1 30\n1 1 1 5\n";
    for k in 0..5 {
        m += &format!("{} {} {}\n", k + 1, 6 * k + 1, 6 * k + 7);
    }
    m += "2 1 3 25\n";
    for r in 0..5 {
        for c in 0..5 {
            let a = 6 * r + c + 1;
            m += &format!("{} {} {} {} {}\n", 6 + 5 * r + c, a, a + 1, a + 7, a + 6);
        }
    }
    m + "$EndElements\n"
}

fn roles() -> GroupRoles {
    GroupRoles {
        sections: [(
            "plate".to_string(),
            GroupSection {
                thickness_m: 0.3,
                young_pa: 7e7,
                poisson: 0.3,
                density_kg_m3: 0.0,
            },
        )]
        .into(),
        fixed: vec!["clamped".into()],
    }
}

#[test]
fn a_gmsh_mesh_solves_as_the_same_nastran_deck() {
    let from_gmsh = gmsh::read("plate.msh", &plate_msh(), &roles()).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/models/pynastran-plate.bdf"
    );
    let (from_deck, _) = nastran::read(path, &std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(from_gmsh.nodes, from_deck.nodes);
    assert_eq!(from_gmsh.fixed, from_deck.fixed);
    assert_eq!(from_gmsh.shells, from_deck.shells);
    let load = |s: &brash_fem::structure::Structure| -> Vec<(usize, [f64; 6])> {
        [6u64, 12, 18, 24, 30, 36]
            .iter()
            .map(|g| {
                let n = s.node_labels.iter().position(|l| l == g).unwrap();
                (n, [100.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            })
            .collect()
    };
    let a = Model::new(from_gmsh.clone())
        .unwrap()
        .solve_static(&load(&from_gmsh))
        .unwrap();
    let b = Model::new(from_deck.clone())
        .unwrap()
        .solve_static(&load(&from_deck))
        .unwrap();
    assert_eq!(a, b, "the same model, the same bits");
    // …and so MSC Nastran's 3.683496e-05 at grid 6 (tests/nastran.rs: within 0.1 %).
    assert!((a[5][0] / 3.683496e-05 - 1.0).abs() < 0.01, "{}", a[5][0]);
}

#[test]
fn what_the_gmsh_reader_does_not_model_is_refused_naming_the_line() {
    let m = plate_msh();
    let no_section = GroupRoles {
        sections: Default::default(),
        fixed: vec!["clamped".into()],
    };
    let mut steel = roles();
    steel.fixed.clear();
    for (text, roles, expected) in [
        (
            m.replace("4.1 0 8", "2.2 0 8"),
            roles(),
            "plate.msh:2: mesh format \"2.2\": only 4.1 is read",
        ),
        (
            m.replace("4.1 0 8", "4.1 1 8"),
            roles(),
            "plate.msh:2: a binary mesh",
        ),
        (
            m.clone(),
            no_section,
            "no section: give one in gmsh_sections",
        ),
        (
            m.clone(),
            steel,
            "line element 1 on curve 1 (physical groups: [\"clamped\"]): beams are not read from Gmsh",
        ),
        (
            m.replace("2 1 3 25", "2 1 10 25"),
            roles(),
            "element type 10: only points (15), 2-node lines (1)",
        ),
        (
            m.replace("$EndNodes", "$EndNode"),
            roles(),
            "expected $EndNodes, found \"$EndNode\"",
        ),
        (
            m.replace(
                "\n1 36 1 36\n2 1 0 36\n",
                "\n1 36 1 36\n2 1 0 3600000000000\n",
            ),
            roles(),
            "a node block's tags: \"$EndNodes\" is not a row of numbers",
        ),
        (
            m.replace("6 1 2 8 7\n", "6 1 2 8 99\n"),
            roles(),
            "element 6: node 99 is not defined",
        ),
        (
            m.clone(),
            GroupRoles {
                fixed: vec!["aft".into()],
                ..roles()
            },
            "physical group \"aft\" is not in the mesh",
        ),
    ] {
        let e = gmsh::read("plate.msh", &text, &roles)
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "expected {expected:?} in {e}");
    }
}
