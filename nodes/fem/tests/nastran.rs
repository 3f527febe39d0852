//! Nastran bulk data (issue 5): a generated model written and read back solves identically; a
//! hand-written small-field deck (continuations, implicit exponents, a skipped card) reads as the
//! structure it describes; bad decks are named by file, line and field.

use brash_fem::nastran;
use brash_fem::problems;
use brash_fem::structure::{Model, ShellNodes};

#[test]
fn a_written_deck_reads_back_to_the_same_solution() {
    let p = problems::scordelis_lo(8);
    let deck = nastran::write(&p.structure);
    let (read, summary) = nastran::read("roof.bdf", &deck).unwrap();
    assert!(summary.skipped.is_empty(), "{summary:?}");
    assert_eq!(read.nodes.len(), p.structure.nodes.len());
    assert_eq!(read.fixed, p.structure.fixed);
    let a = Model::new(p.structure.clone())
        .unwrap()
        .solve_static(&p.loads)
        .unwrap();
    let b = Model::new(read).unwrap().solve_static(&p.loads).unwrap();
    let (n, d) = p.probe;
    assert!(
        (a[n][d] - b[n][d]).abs() <= 1e-9 * a[n][d].abs(),
        "{} vs {}",
        a[n][d],
        b[n][d]
    );
}

/// A card in small-field format: the name in columns 1–8, each field right-aligned in 8.
fn card(name: &str, fields: &[&str]) -> String {
    let mut line = format!("{name:<8}");
    for f in fields {
        line += &format!("{f:>8}");
    }
    line + "\n"
}

/// A cantilever strip of two quads (grids 101–106), clamped at x = 0, in small-field format, with
/// a comment, case control, implicit-exponent reals, a continuation and a card brash skips.
fn strip() -> String {
    let mut d = String::from("$ a two-element cantilever strip\nSOL 101\nCEND\nBEGIN BULK\n");
    for (id, x, y) in [
        (101, "0.0", "0.0"),
        (102, "0.5", "0.0"),
        (103, "1.0", "0.0"),
        (104, "0.0", ".2"),
        (105, ".5", ".2"),
        (106, "1.", "2.-1"),
    ] {
        d += &card("GRID", &[&id.to_string(), "", x, y, "0.0"]);
    }
    d += &card("CQUAD4", &["1", "10", "101", "102", "105", "104"]);
    d += &card("CQUAD4", &["2", "10", "102", "103", "106", "105"]);
    d += &card("PSHELL", &["10", "20", ".01"]);
    d += &card("MAT1", &["20", "2.06+11", "", "0.3", "7850."]);
    d += &card("SPC1", &["1", "123456", "101", "104"]);
    d += &card("FORCE", &["1", "103", "0", "50.", "0.0", "0.0", "-1.0"]);
    d += "ENDDATA\n";
    d
}

#[test]
fn a_small_field_deck_reads_as_the_structure_it_describes() {
    let (s, summary) = nastran::read("strip.bdf", &strip()).unwrap();
    assert_eq!(summary.skipped.get("FORCE"), Some(&1));
    assert_eq!(s.nodes.len(), 6);
    assert_eq!(s.node_labels, vec![101, 102, 103, 104, 105, 106]);
    assert_eq!(s.shells.len(), 2);
    assert_eq!(s.shells[1].nodes, ShellNodes::Quad([1, 2, 5, 4]));
    assert_eq!(s.shell_sections[0].thickness_m, 0.01);
    assert_eq!(s.shell_sections[0].young_pa, 2.06e11);
    assert_eq!(s.shell_sections[0].density_kg_m3, 7850.0);
    assert_eq!(s.fixed.len(), 12);
    // A tip load of 50 N down on each tip grid: the strip bends as a cantilever in cylindrical
    // bending (one element across cannot curve anticlastically): w = P L³/(3 D b),
    // D = E t³/(12 (1 − ν²)); within 2 % on these two elements.
    let model = Model::new(s).unwrap();
    let u = model
        .solve_static(&[
            (2, [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]),
            (5, [0.0, 0.0, -50.0, 0.0, 0.0, 0.0]),
        ])
        .unwrap();
    let d = 2.06e11 * 0.01f64.powi(3) / (12.0 * (1.0 - 0.09));
    let strip = 100.0 / (3.0 * d * 0.2);
    let w = -u[2][2];
    assert!((w / strip - 1.0).abs() < 0.02, "{w} vs {strip}");
}

#[test]
fn bad_decks_are_named_by_line_and_field() {
    let deck = strip();
    let cases = [
        (
            deck.replace("     106     105\n", "     107     105\n"),
            "strip.bdf:12: CQUAD4 2: GRID 107 is not defined",
        ),
        (
            deck.replace("GRID         106", "GRID         105"),
            "strip.bdf:10: GRID 105 is defined twice (also on line 9)",
        ),
        (
            deck.replace("PSHELL        10      20", "PSHELL        10      21"),
            "PSHELL 10: MAT1 21 is not defined",
        ),
        (
            deck.replace("GRID         103        ", "GRID         103       5"),
            "GRID 103: CP 5: coordinate system 5 is not defined",
        ),
        (
            deck.replace("2.06+11", "2.06x11"),
            "strip.bdf:14: MAT1 field 3 (E): \"2.06x11\" is not a number",
        ),
        (
            deck.replace("  123456", "  123457"),
            "component '7' (allowed 1–6)",
        ),
    ];
    for (deck, want) in cases {
        let msg = nastran::read("strip.bdf", &deck).unwrap_err().to_string();
        assert!(msg.contains(want), "{msg}\n  wanted: {want}");
    }
    // A deck that reads but is no structure: zero thickness, named by the user's element id.
    let (s, _) = nastran::read("strip.bdf", &deck.replace("     .01", "     0.0")).unwrap();
    let msg = Model::new(s).unwrap_err().to_string();
    assert!(
        msg.contains("shell element 1") && msg.contains("thickness"),
        "{msg}"
    );
}

/// Issue 19: a public example model — pyNastran's `models/plate/plate.bdf`, written by MSC
/// Patran — read as it is and solved under its FORCE cards (100 in x at each grid of the free
/// edge; brash skips load cards, so they are applied here), against MSC Nastran 2012's
/// displacements in `plate.f06` beside it. Measured: the free edge's T1 within 0.1 % at every
/// grid (the mean within 0.02 %); tolerances 0.5 % (the mean) and 1 % (each grid, and T2).
#[test]
fn a_public_patran_deck_solves_as_msc_nastran_does() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/models/pynastran-plate.bdf"
    );
    let (s, summary) = nastran::read(path, &std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!((s.nodes.len(), s.shells.len()), (36, 25));
    assert_eq!(summary.skipped.get("FORCE"), Some(&6));
    assert_eq!(s.fixed.len(), 36, "six clamped grids");
    let node = |id: u64| s.node_labels.iter().position(|&l| l == id).unwrap();
    let edge = [6u64, 12, 18, 24, 30, 36];
    let loads: Vec<(usize, [f64; 6])> = edge
        .iter()
        .map(|&g| (node(g), [100.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
        .collect();
    let u = Model::new(s.clone()).unwrap().solve_static(&loads).unwrap();
    // MSC Nastran 2012, plate.f06, DISPLACEMENT VECTOR, T1 of grids 6 … 36.
    let nastran_t1 = [
        3.683496e-05,
        2.663531e-05,
        2.542402e-05,
        2.542402e-05,
        2.663531e-05,
        3.683496e-05,
    ];
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let brash_t1: Vec<f64> = edge.iter().map(|&g| u[node(g)][0]).collect();
    let mean_error = mean(&brash_t1) / mean(&nastran_t1) - 1.0;
    let grid_errors: Vec<String> = brash_t1
        .iter()
        .zip(nastran_t1)
        .map(|(b, n)| format!("{:+.1} %", 100.0 * (b / n - 1.0)))
        .collect();
    eprintln!(
        "plate.bdf against MSC Nastran: mean free-edge T1 {:+.2} %, per grid {}",
        100.0 * mean_error,
        grid_errors.join(", ")
    );
    assert!(
        mean_error.abs() < 0.005,
        "mean T1 {:.4e} vs {:.4e}",
        mean(&brash_t1),
        mean(&nastran_t1)
    );
    for (b, n) in brash_t1.iter().zip(nastran_t1) {
        assert!((b / n - 1.0).abs() < 0.01, "{b:.4e} vs {n:.4e}");
    }
    // Symmetric about y = 5, as Nastran's: T2 of grid 6 and 36 opposite (9.305489e-06).
    let (t2_6, t2_36) = (u[node(6)][1], u[node(36)][1]);
    assert!(
        (t2_6 + t2_36).abs() < 1e-12 * t2_6.abs().max(1e-30) + 1e-18,
        "{t2_6} {t2_36}"
    );
    assert!((t2_6 / 9.305489e-06 - 1.0).abs() < 0.01, "{t2_6:.4e}");
}

/// A cantilever of two CBAR (or CBEAM) elements along x, orientation vector along z (or G0 on
/// the z axis): a tip load along the orientation bends it about the element z axis, with I1;
/// across it, with I2 — δ = P L³ / (3 E I) each (Euler–Bernoulli: PBAR has no shear area).
fn cantilever(element: &str, orientation: &str, property: &str) -> String {
    format!(
        "BEGIN BULK
GRID,1,,0.,0.,0.
GRID,2,,1.,0.,0.
GRID,3,,2.,0.,0.
GRID,9,,0.,0.,5.
{element},1,7,1,2,{orientation}
{element},2,7,2,3,{orientation}
{property}
MAT1,3,2.0E11,,0.3,7850.
SPC1,1,123456,1
ENDDATA
"
    )
}

#[test]
fn cbar_and_cbeam_bend_about_the_axes_their_orientation_gives() {
    let (p, length, e, i1, i2): (f64, f64, f64, f64, f64) = (1000.0, 2.0, 2.0e11, 2.0e-6, 5.0e-6);
    for (element, orientation, property) in [
        ("CBAR", "0.,0.,1.", "PBAR,7,3,1.E-3,2.E-6,5.E-6,1.E-6"),
        ("CBEAM", "9", "PBEAM,7,3,1.E-3,2.E-6,5.E-6,0.,1.E-6"),
    ] {
        let deck = cantilever(element, orientation, property);
        let (s, _) = nastran::read("beam.bdf", &deck).unwrap();
        assert_eq!(s.beams.len(), 2, "{element}");
        let s = s.without_unused_nodes();
        let model = Model::new(s).unwrap();
        let tip = |load: [f64; 6]| model.solve_static(&[(2, load)]).unwrap()[2];
        let along = tip([0.0, 0.0, p, 0.0, 0.0, 0.0])[2];
        let across = tip([0.0, p, 0.0, 0.0, 0.0, 0.0])[1];
        let expected = |i: f64| p * length.powi(3) / (3.0 * e * i);
        assert!(
            (along / expected(i1) - 1.0).abs() < 1e-6,
            "{element}: {along} vs {}",
            expected(i1)
        );
        assert!(
            (across / expected(i2) - 1.0).abs() < 1e-6,
            "{element}: {across} vs {}",
            expected(i2)
        );
    }
}

#[test]
fn grids_in_rectangular_cylindrical_and_chained_systems_are_placed_in_the_basic_one() {
    // System 1: origin (1, 2, 3), rotated 90° about z (its x along basic y); system 2:
    // cylindrical about basic z; system 3: rectangular, given in system 1 (RID = 1).
    let deck = "BEGIN BULK
CORD2R,1,,1.,2.,3.,1.,2.,4.,
,1.,3.,3.
CORD2C,2,,0.,0.,0.,0.,0.,1.,
,1.,0.,0.
CORD2R,3,1,1.,0.,0.,1.,0.,1.,
,2.,0.,0.
GRID,1,1,1.,0.,0.
GRID,2,2,2.,90.,0.5
GRID,3,3,0.,1.,0.
GRID,4,,0.,0.,0.
CTRIA3,1,5,1,2,4
CTRIA3,2,5,2,3,4
PSHELL,5,6,0.01
MAT1,6,2.0E11,,0.3,7850.
CONM2,10,4,,250.
ENDDATA
";
    let (s, _) = nastran::read("systems.bdf", deck).unwrap();
    let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12);
    assert!(close(s.nodes[0], [1.0, 3.0, 3.0]), "{:?}", s.nodes[0]);
    assert!(close(s.nodes[1], [0.0, 2.0, 0.5]), "{:?}", s.nodes[1]);
    // System 3's origin is system 1's (1, 0, 0) = basic (1, 3, 3), its axes system 1's: its
    // (0, 1, 0) is system 1's y, basic −x.
    assert!(close(s.nodes[2], [0.0, 3.0, 3.0]), "{:?}", s.nodes[2]);
    assert_eq!(s.point_masses.len(), 1);
    assert_eq!(s.point_masses[0].node, 3);
    assert_eq!(s.point_masses[0].mass_kg[2][2], 250.0);
    // PS on a GRID constrains it as an SPC does.
    let ps = deck.replace("GRID,4,,0.,0.,0.", "GRID,4,,0.,0.,0.,,123");
    let (s, _) = nastran::read("ps.bdf", &ps).unwrap();
    assert_eq!(s.fixed, vec![(3, 0), (3, 1), (3, 2)]);
}

#[test]
fn structural_cards_brash_does_not_model_are_refused_naming_card_and_line() {
    let base = "BEGIN BULK
GRID,1,,0.,0.,0.
GRID,2,,1.,0.,0.
GRID,3,,1.,1.,0.,7
CTRIA3,1,5,1,2,3
PSHELL,5,6,0.01
MAT1,6,2.0E11,,0.3,7850.
";
    for (extra, expected) in [
        (
            "RBE2,9,1,123456,2\n",
            "systems.bdf:8: RBE2: rigid elements and multipoint constraints are not modelled",
        ),
        (
            "PCOMP,8\n",
            "systems.bdf:8: PCOMP: layered or anisotropic material is not modelled",
        ),
        (
            "CHEXA,4,1,1,2,3\n",
            "systems.bdf:8: CHEXA: this card is not supported",
        ),
        (
            "CONM2,4,1,,10.,0.,0.,0.1\n",
            "systems.bdf:8: CONM2 4: offsets X1–X3 and rotary inertias",
        ),
        (
            "SPC1,1,123,3\n",
            "SPC on GRID 3, whose displacement system is CD = 7 (line 4)",
        ),
        (
            "CORD2R,4,5,0.,0.,0.,0.,0.,1.,1.,0.,0.\nCORD2R,5,4,0.,0.,0.,0.,0.,1.,1.,0.,0.\nGRID,8,4,0.,0.,0.\n",
            "coordinate systems refer to each other in a cycle",
        ),
        (
            "CORD2R,4,,0.,0.,0.,0.,0.,1.,0.,0.,2.\nGRID,8,4,0.,0.,0.\n",
            "A, B and C must not lie on one line",
        ),
        (
            "CBAR,2,7,1,2,0.,0.,1.,,1\nPBAR,7,6,1.E-3\n",
            "CBAR 2: pin flags",
        ),
    ] {
        let deck = format!("{base}{extra}ENDDATA\n");
        let e = nastran::read("systems.bdf", &deck).unwrap_err().to_string();
        assert!(e.contains(expected), "expected {expected:?} in {e}");
    }
}
