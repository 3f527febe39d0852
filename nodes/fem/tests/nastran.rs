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
            "coordinate system CP = 5 is not supported",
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
