//! A user's structural model in Nastran bulk data: GRID (in the basic system or a CORD2R,
//! CORD2C or CORD2S system, chained through RID), CQUAD4, CTRIA3, CBAR, CBEAM, PSHELL, PBAR,
//! PBEAM (one constant section), MAT1, CONM2 (a point mass), SPC1 and SPC, in small-field
//! (8 characters), free-field (commas) or large-field (`*`, 16 characters) format, so a real
//! ship model can be assessed.
//!
//! Units are the deck's; brash expects SI (m, N, Pa, kg/m³). Cards that do not change the
//! structure (loads, parameters, output requests) are skipped and counted; a structural card
//! brash does not model (RBE2/RBE3 and other rigid elements, MPCs, PCOMP and anisotropic
//! materials, solids, springs, other elements) is refused naming the card and its line — the
//! model would be wrong without it — as is a card it uses but cannot read (the line and the
//! field). Also refused: CBAR/CBEAM offsets given per end (only equal offsets at both ends, the
//! beam model here), pin flags, tapered PBEAMs, I12, CONM2 offsets and rotary inertias, and
//! constraints on a grid with a displacement system CD (CD elsewhere only names an output
//! system, and brash's outputs are hot-spot stresses).

use std::collections::BTreeMap;

use crate::beam::BeamSection;
use crate::shell::ShellSection;
use crate::structure::{Beam, Shell, ShellNodes, Structure};

/// A deck that cannot be read: the line (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct NastranError {
    /// The file (as given).
    pub file: String,
    /// Line number, 1-based (0: the deck as a whole).
    pub line: usize,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// What was read, besides the structure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NastranSummary {
    /// Cards skipped (not used by brash), by name.
    pub skipped: BTreeMap<String, usize>,
}

/// The kind of a CORD2 coordinate system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SystemKind {
    /// (x, y, z).
    Rectangular,
    /// (r, θ in degrees, z).
    Cylindrical,
    /// (r, θ from the z axis, φ about it; degrees).
    Spherical,
}

/// The CORD2 systems of a deck by id: kind, reference system RID, points A, B, C, line.
type Systems = BTreeMap<u64, (SystemKind, u64, [[f64; 3]; 3], usize)>;

/// A coordinate system resolved to the basic one: origin, axes (rows), kind.
#[derive(Debug, Clone, Copy)]
struct Frame {
    origin: [f64; 3],
    axes: [[f64; 3]; 3],
    kind: SystemKind,
}

impl Frame {
    /// A point given in this system, in the basic system.
    fn to_basic(self, p: [f64; 3]) -> [f64; 3] {
        let local = match self.kind {
            SystemKind::Rectangular => p,
            SystemKind::Cylindrical => {
                let t = p[1].to_radians();
                [p[0] * t.cos(), p[0] * t.sin(), p[2]]
            }
            SystemKind::Spherical => {
                let (t, f) = (p[1].to_radians(), p[2].to_radians());
                [
                    p[0] * t.sin() * f.cos(),
                    p[0] * t.sin() * f.sin(),
                    p[0] * t.cos(),
                ]
            }
        };
        let mut x = self.origin;
        for (k, axis) in self.axes.iter().enumerate() {
            for j in 0..3 {
                x[j] += local[k] * axis[j];
            }
        }
        x
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// System `cid` resolved to the basic one (CORD2: A the origin, B on the z axis, C in the x–z
/// plane, all three in the reference system RID), memoised in `frames`; `path` catches cycles.
fn frame_of(
    cid: u64,
    systems: &Systems,
    frames: &mut BTreeMap<u64, Frame>,
    path: &mut Vec<u64>,
) -> Result<Frame, String> {
    if let Some(f) = frames.get(&cid) {
        return Ok(*f);
    }
    let &(kind, rid, [a, b, c], line) = systems.get(&cid).ok_or_else(|| {
        format!("coordinate system {cid} is not defined (CORD2R, CORD2C, CORD2S)")
    })?;
    if path.contains(&cid) {
        return Err(format!(
            "coordinate systems refer to each other in a cycle ({path:?})"
        ));
    }
    path.push(cid);
    let (a, b, c) = if rid == 0 {
        (a, b, c)
    } else {
        let r = frame_of(rid, systems, frames, path)?;
        (r.to_basic(a), r.to_basic(b), r.to_basic(c))
    };
    let bad =
        || format!("coordinate system {cid} (line {line}): A, B and C must not lie on one line");
    let ez = unit(sub(b, a)).ok_or_else(bad)?;
    let ey = unit(cross(ez, sub(c, a))).ok_or_else(bad)?;
    let ex = cross(ey, ez);
    let frame = Frame {
        origin: a,
        axes: [ex, ey, ez],
        kind,
    };
    frames.insert(cid, frame);
    Ok(frame)
}

/// The grids an SPC names: one id, or the defined grids of a `THRU` range.
#[derive(Debug, Clone, Copy)]
enum GridSet {
    One(u64),
    Range(u64, u64),
}

/// One card: its name, its fields, the line it starts on.
struct Card {
    name: String,
    fields: Vec<String>,
    line: usize,
}

/// Splits a bulk data deck into cards (continuations joined).
fn cards(text: &str) -> Vec<Card> {
    let mut out: Vec<Card> = Vec::new();
    let mut in_bulk = !text.lines().any(|l| {
        l.trim_start()
            .to_ascii_uppercase()
            .starts_with("BEGIN BULK")
    });
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('$').next().unwrap_or("").trim_end();
        let upper = line.trim_start().to_ascii_uppercase();
        if upper.starts_with("BEGIN BULK") {
            in_bulk = true;
            continue;
        }
        if upper.starts_with("ENDDATA") {
            break;
        }
        if !in_bulk || line.trim().is_empty() {
            continue;
        }
        let fields: Vec<String> = if line.contains(',') {
            let mut f: Vec<String> = line.split(',').map(|f| f.trim().to_string()).collect();
            // Field 10 of a free-field line is its continuation marker (empty or `+…`).
            if f.len() >= 10 && (f[9].is_empty() || f[9].starts_with('+')) {
                f.remove(9);
            }
            f
        } else {
            // Fixed fields: the name in 1–8, then 8 fields of 8 (small) or 4 of 16 (large, `*`);
            // the continuation marker in field 10 is dropped.
            let large = line
                .split_whitespace()
                .next()
                .is_some_and(|f| f.ends_with('*'))
                || line.starts_with('*');
            let (width, count) = if large { (16, 4) } else { (8, 8) };
            let mut f = vec![
                line.get(0..8.min(line.len()))
                    .unwrap_or("")
                    .trim()
                    .to_string(),
            ];
            let mut pos = 8;
            while pos < line.len() && f.len() <= count {
                let end = (pos + width).min(line.len());
                f.push(line.get(pos..end).unwrap_or("").trim().to_string());
                pos = end;
            }
            f
        };
        let first = fields[0].clone();
        let is_continuation = first.is_empty() || first.starts_with('+') || first.starts_with('*');
        if is_continuation && let Some(last) = out.last_mut() {
            last.fields.extend(fields.into_iter().skip(1));
            continue;
        }
        out.push(Card {
            name: first.trim_end_matches('*').to_ascii_uppercase(),
            fields: fields.into_iter().skip(1).collect(),
            line: k + 1,
        });
    }
    out
}

/// Parses a Nastran real ("1.5", "1.5E3", "1.5+3", "-2.-4", ".5").
fn real(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        return None;
    }
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    // Implicit exponent: a sign after the first character that is not after E/D.
    let bytes = s.as_bytes();
    for i in 1..bytes.len() {
        if (bytes[i] == b'+' || bytes[i] == b'-')
            && !matches!(bytes[i - 1], b'E' | b'e' | b'D' | b'd')
        {
            let (m, e) = s.split_at(i);
            return format!("{m}E{e}").parse().ok();
        }
    }
    s.replace(['D', 'd'], "E").parse().ok()
}

/// Reads a bulk data deck. `file` names it in messages.
pub fn read(file: &str, text: &str) -> Result<(Structure, NastranSummary), NastranError> {
    let err = |line: usize, message: String| NastranError {
        file: file.to_string(),
        line,
        message,
    };
    let mut grids: BTreeMap<u64, ([f64; 3], usize)> = BTreeMap::new();
    let mut grid_cp: BTreeMap<u64, u64> = BTreeMap::new();
    let mut grid_cd: BTreeMap<u64, (u64, usize)> = BTreeMap::new();
    let mut systems: Systems = BTreeMap::new();
    let mut masses: Vec<(u64, u64, f64, usize)> = Vec::new();
    let mut mats: BTreeMap<u64, (f64, f64, f64, usize)> = BTreeMap::new();
    let mut pshell: BTreeMap<u64, (u64, f64, usize)> = BTreeMap::new();
    let mut pbar: BTreeMap<u64, (u64, [f64; 4], usize)> = BTreeMap::new();
    let mut elems: Vec<(String, u64, u64, Vec<u64>, Card)> = Vec::new();
    let mut spcs: Vec<(String, Vec<GridSet>, usize)> = Vec::new();
    let mut summary = NastranSummary::default();
    for card in cards(text) {
        let f = &card.fields;
        let field = |i: usize| f.get(i).map(String::as_str).unwrap_or("");
        let int = |i: usize, what: &str| -> Result<u64, NastranError> {
            field(i).parse::<u64>().map_err(|_| {
                err(
                    card.line,
                    format!(
                        "{} field {} ({what}): {:?} is not a positive integer",
                        card.name,
                        i + 2,
                        field(i)
                    ),
                )
            })
        };
        let num = |i: usize, what: &str, default: Option<f64>| -> Result<f64, NastranError> {
            match real(field(i)) {
                Some(v) => Ok(v),
                None if field(i).is_empty() && default.is_some() => Ok(default.unwrap()),
                None => Err(err(
                    card.line,
                    format!(
                        "{} field {} ({what}): {:?} is not a number",
                        card.name,
                        i + 2,
                        field(i)
                    ),
                )),
            }
        };
        match card.name.as_str() {
            "GRID" => {
                let id = int(0, "ID")?;
                let system = |i: usize, what: &str| -> Result<u64, NastranError> {
                    if field(i).is_empty() {
                        Ok(0)
                    } else {
                        int(i, what)
                    }
                };
                let cp = system(1, "CP")?;
                let cd = system(5, "CD")?;
                let x = [
                    num(2, "X1", Some(0.0))?,
                    num(3, "X2", Some(0.0))?,
                    num(4, "X3", Some(0.0))?,
                ];
                if let Some((_, first)) = grids.insert(id, (x, card.line)) {
                    return Err(err(
                        card.line,
                        format!("GRID {id} is defined twice (also on line {first})"),
                    ));
                }
                if cp != 0 {
                    grid_cp.insert(id, cp);
                }
                if cd != 0 {
                    grid_cd.insert(id, (cd, card.line));
                }
                // PS: the grid's permanent single-point constraints.
                if !field(6).is_empty() && field(6) != "0" {
                    spcs.push((field(6).to_string(), vec![GridSet::One(id)], card.line));
                }
            }
            "CORD2R" | "CORD2C" | "CORD2S" => {
                let cid = int(0, "CID")?;
                let rid = if field(1).is_empty() {
                    0
                } else {
                    int(1, "RID")?
                };
                let mut abc = [[0.0; 3]; 3];
                for (k, point) in abc.iter_mut().enumerate() {
                    for (j, c) in point.iter_mut().enumerate() {
                        *c = num(
                            2 + 3 * k + j,
                            ["A1", "A2", "A3", "B1", "B2", "B3", "C1", "C2", "C3"][3 * k + j],
                            None,
                        )?;
                    }
                }
                let kind = match card.name.as_str() {
                    "CORD2R" => SystemKind::Rectangular,
                    "CORD2C" => SystemKind::Cylindrical,
                    _ => SystemKind::Spherical,
                };
                if cid == 0 {
                    return Err(err(
                        card.line,
                        format!("{}: CID 0 is the basic system", card.name),
                    ));
                }
                if let Some(first) = systems.insert(cid, (kind, rid, abc, card.line)) {
                    return Err(err(
                        card.line,
                        format!(
                            "coordinate system {cid} is defined twice (also on line {})",
                            first.3
                        ),
                    ));
                }
            }
            "CONM2" => {
                let eid = int(0, "EID")?;
                let g = int(1, "G")?;
                if !field(2).is_empty() && field(2) != "0" {
                    return Err(err(
                        card.line,
                        format!(
                            "CONM2 {eid}: CID = {} is not supported (give the offsets in the basic system, or none)",
                            field(2)
                        ),
                    ));
                }
                let m = num(3, "M", None)?;
                let rest: Vec<f64> = (4..13).map(|i| real(field(i)).unwrap_or(0.0)).collect();
                if rest.iter().any(|&v| v != 0.0) {
                    return Err(err(
                        card.line,
                        format!(
                            "CONM2 {eid}: offsets X1–X3 and rotary inertias I11–I33 are not modelled (a point mass at GRID {g} only: give them as 0, or model the item with elements)"
                        ),
                    ));
                }
                if !(m.is_finite() && m >= 0.0) {
                    return Err(err(
                        card.line,
                        format!("CONM2 {eid}: mass {m} must be >= 0"),
                    ));
                }
                masses.push((eid, g, m, card.line));
            }
            "PBEAM" => {
                let id = int(0, "PID")?;
                let a = num(2, "A(A)", None)?;
                let i1 = num(3, "I1(A)", Some(0.0))?;
                let i2 = num(4, "I2(A)", Some(0.0))?;
                let i12 = num(5, "I12(A)", Some(0.0))?;
                let j = num(6, "J(A)", Some(0.0))?;
                if i12 != 0.0 {
                    return Err(err(
                        card.line,
                        format!(
                            "PBEAM {id}: I12 = {i12}: unsymmetric sections are not modelled (principal axes only)"
                        ),
                    ));
                }
                // Stress-recovery points (C, D, E, F: fields 9–16) do not change the stiffness;
                // a tapered beam (a second station, SO in field 17 on) is not modelled.
                if f.len() > 16 && f[16..].iter().any(|x| !x.trim().is_empty()) {
                    return Err(err(
                        card.line,
                        format!(
                            "PBEAM {id}: tapered or multi-station sections are not modelled (give one constant section)"
                        ),
                    ));
                }
                pbar.insert(id, (int(1, "MID")?, [a, i1, i2, j], card.line));
            }
            "RBE2" | "RBE3" | "RBAR" | "RROD" | "MPC" | "MPCADD" => {
                return Err(err(
                    card.line,
                    format!(
                        "{}: rigid elements and multipoint constraints are not modelled: connect the parts with shells or beams (a stiff beam stands for a rigid link)",
                        card.name
                    ),
                ));
            }
            "PCOMP" | "PCOMPG" | "MAT2" | "MAT8" | "MAT9" => {
                return Err(err(
                    card.line,
                    format!(
                        "{}: layered or anisotropic material is not modelled (isotropic MAT1 shells only: a steel hull)",
                        card.name
                    ),
                ));
            }
            "CQUAD8" | "CTRIA6" | "CQUADR" | "CTRIAR" | "CSHEAR" | "CROD" | "CONROD" | "CTUBE"
            | "CELAS1" | "CELAS2" | "CELAS3" | "CELAS4" | "CBUSH" | "CGAP" | "CHEXA" | "CPENTA"
            | "CTETRA" | "CONM1" | "CMASS1" | "CMASS2" | "CMASS3" | "CMASS4" | "CORD1R"
            | "CORD1C" | "CORD1S" => {
                return Err(err(
                    card.line,
                    format!(
                        "{}: this card is not supported (elements: CQUAD4, CTRIA3, CBAR, CBEAM; masses: CONM2; coordinate systems: CORD2R, CORD2C, CORD2S); the model would be wrong without it",
                        card.name
                    ),
                ));
            }
            "MAT1" => {
                let id = int(0, "MID")?;
                let e = num(1, "E", None)?;
                let nu = match real(field(3)) {
                    Some(v) => v,
                    None => {
                        let g = num(2, "G or NU", None)?;
                        e / (2.0 * g) - 1.0
                    }
                };
                let rho = num(4, "RHO", Some(0.0))?;
                mats.insert(id, (e, nu, rho, card.line));
            }
            "PSHELL" => {
                let id = int(0, "PID")?;
                pshell.insert(id, (int(1, "MID1")?, num(2, "T", None)?, card.line));
            }
            "PBAR" => {
                let id = int(0, "PID")?;
                let a = num(2, "A", None)?;
                let i1 = num(3, "I1", Some(0.0))?;
                let i2 = num(4, "I2", Some(0.0))?;
                let j = num(5, "J", Some(0.0))?;
                pbar.insert(id, (int(1, "MID")?, [a, i1, i2, j], card.line));
            }
            "CQUAD4" | "CTRIA3" | "CBAR" | "CBEAM" => {
                let eid = int(0, "EID")?;
                let pid = int(1, "PID")?;
                let count = match card.name.as_str() {
                    "CQUAD4" => 4,
                    "CTRIA3" => 3,
                    _ => 2,
                };
                if card.name == "CBEAM"
                    && f.len() > 16
                    && f[16..].iter().any(|x| !x.trim().is_empty())
                {
                    return Err(err(
                        card.line,
                        format!("CBEAM {}: warping grids SA, SB are not modelled", field(0)),
                    ));
                }
                let nodes = (0..count)
                    .map(|k| int(2 + k, "grid"))
                    .collect::<Result<Vec<_>, _>>()?;
                let name = card.name.clone();
                elems.push((name, eid, pid, nodes, card));
            }
            "SPC1" => {
                let comps = field(1).to_string();
                let mut ids = Vec::new();
                let mut i = 2;
                while i < f.len() {
                    if field(i).is_empty() {
                        i += 1;
                        continue;
                    }
                    if field(i + 1).eq_ignore_ascii_case("THRU") {
                        // A range names the grids defined in it (never expanded id by id: a
                        // deck's range may span billions of ids).
                        let (a, b) = (int(i, "G")?, int(i + 2, "G")?);
                        if a > b {
                            return Err(err(
                                card.line,
                                format!("SPC1: range {a} THRU {b} runs backwards"),
                            ));
                        }
                        ids.push(GridSet::Range(a, b));
                        i += 3;
                    } else {
                        ids.push(GridSet::One(int(i, "G")?));
                        i += 1;
                    }
                }
                spcs.push((comps, ids, card.line));
            }
            "SPC" => {
                let mut i = 1;
                while i + 1 < f.len() && !field(i).is_empty() {
                    let g = int(i, "G")?;
                    if real(field(i + 2)).is_some_and(|v| v != 0.0) {
                        return Err(err(
                            card.line,
                            format!(
                                "SPC on GRID {g}: enforced displacement {} is not supported (only zero)",
                                field(i + 2)
                            ),
                        ));
                    }
                    spcs.push((field(i + 1).to_string(), vec![GridSet::One(g)], card.line));
                    i += 3;
                }
            }
            other => *summary.skipped.entry(other.to_string()).or_default() += 1,
        }
    }
    // GRID positions given in a coordinate system (CP), into the basic system.
    let mut frames: BTreeMap<u64, Frame> = BTreeMap::new();
    for (&id, &cp) in &grid_cp {
        let frame = frame_of(cp, &systems, &mut frames, &mut Vec::new())
            .map_err(|m| err(grids[&id].1, format!("GRID {id}: CP {cp}: {m}")))?;
        let g = grids.get_mut(&id).expect("a grid of the deck");
        g.0 = frame.to_basic(g.0);
    }
    if grids.is_empty() {
        return Err(err(
            0,
            "no GRID cards: is this a Nastran bulk data deck?".into(),
        ));
    }
    let index: BTreeMap<u64, usize> = grids.keys().enumerate().map(|(i, &id)| (id, i)).collect();
    let mut s = Structure {
        nodes: grids.values().map(|(x, _)| *x).collect(),
        node_labels: grids.keys().copied().collect(),
        ..Default::default()
    };
    let material = |mid: u64, line: usize, what: &str| -> Result<(f64, f64, f64), NastranError> {
        mats.get(&mid)
            .map(|&(e, nu, rho, _)| (e, nu, rho))
            .ok_or_else(|| err(line, format!("{what}: MAT1 {mid} is not defined")))
    };
    let mut shell_section_of: BTreeMap<u64, usize> = BTreeMap::new();
    let mut beam_section_of: BTreeMap<u64, usize> = BTreeMap::new();
    let mut shell_labels = Vec::new();
    let mut beam_labels = Vec::new();
    for (name, eid, pid, nodes, card) in &elems {
        let node = |g: u64| -> Result<usize, NastranError> {
            index
                .get(&g)
                .copied()
                .ok_or_else(|| err(card.line, format!("{name} {eid}: GRID {g} is not defined")))
        };
        let n: Vec<usize> = nodes.iter().map(|&g| node(g)).collect::<Result<_, _>>()?;
        if name == "CBAR" || name == "CBEAM" {
            let property = if name == "CBAR" { "PBAR" } else { "PBEAM" };
            let &(mid, [a, i1, i2, j], pline) = pbar.get(pid).ok_or_else(|| {
                err(
                    card.line,
                    format!("{name} {eid}: {property} {pid} is not defined"),
                )
            })?;
            let (e, nu, rho) = material(mid, pline, &format!("PBAR {pid}"))?;
            let section = *beam_section_of.entry(*pid).or_insert_with(|| {
                s.beam_sections.push(BeamSection {
                    young_pa: e,
                    shear_pa: e / (2.0 * (1.0 + nu)),
                    density_kg_m3: rho,
                    area_m2: a,
                    iy_m4: i2,
                    iz_m4: i1,
                    j_m4: j,
                    shear_factor_y: f64::INFINITY,
                    shear_factor_z: f64::INFINITY,
                });
                s.beam_sections.len() - 1
            });
            // Orientation vector X1–X3 (fields 6–8: `fields[4..7]`, the name being field 1 and
            // EID field 2), or G0 (a grid in field 6 alone).
            let f = &card.fields;
            let g = |i: usize| f.get(i).map(String::as_str).unwrap_or("");
            let up = if !g(4).is_empty() && g(5).is_empty() && g(6).is_empty() {
                let g0 = node(
                    g(4).parse()
                        .map_err(|_| err(card.line, format!("{name} {eid}: G0 {:?}", g(4))))?,
                )?;
                let (p0, pa) = (s.nodes[g0], s.nodes[n[0]]);
                [p0[0] - pa[0], p0[1] - pa[1], p0[2] - pa[2]]
            } else {
                [
                    real(g(4)).unwrap_or(0.0),
                    real(g(5)).unwrap_or(0.0),
                    real(g(6)).unwrap_or(0.0),
                ]
            };
            if up.iter().all(|&c| c == 0.0) {
                return Err(err(
                    card.line,
                    format!(
                        "{name} {eid}: no orientation: give X1–X3 (fields 6–8) or G0 (field 6)"
                    ),
                ));
            }
            // Pin flags PA, PB (continuation fields 2–3): released ends are not modelled.
            if !(g(8).is_empty() || g(8) == "0") || !(g(9).is_empty() || g(9) == "0") {
                return Err(err(
                    card.line,
                    format!(
                        "{name} {eid}: pin flags PA = {:?}, PB = {:?}: released ends are not modelled",
                        g(8),
                        g(9)
                    ),
                ));
            }
            // Offsets WA (continuation fields 4–6) and WB (7–9): equal at both ends only.
            let w: Vec<f64> = (10..16).map(|i| real(g(i)).unwrap_or(0.0)).collect();
            if (0..3).any(|k| (w[k] - w[k + 3]).abs() > 1e-12) {
                return Err(err(
                    card.line,
                    format!(
                        "{name} {eid}: offsets WA {:?} and WB {:?} differ: only equal offsets at both ends are supported",
                        &w[0..3],
                        &w[3..6]
                    ),
                ));
            }
            // Nastran's bar: I1 about the element z axis (bending in the x–y plane, v1 along y).
            // brash's beam: local y from `up` and iz about local z — the same convention.
            s.beams.push(Beam {
                nodes: [n[0], n[1]],
                section,
                up,
                offset_m: [w[0], w[1], w[2]],
            });
            beam_labels.push(*eid);
        } else {
            let &(mid, t, pline) = pshell.get(pid).ok_or_else(|| {
                err(
                    card.line,
                    format!("{name} {eid}: PSHELL {pid} is not defined"),
                )
            })?;
            let (e, nu, rho) = material(mid, pline, &format!("PSHELL {pid}"))?;
            let section = *shell_section_of.entry(*pid).or_insert_with(|| {
                s.shell_sections.push(ShellSection {
                    thickness_m: t,
                    young_pa: e,
                    poisson: nu,
                    density_kg_m3: rho,
                });
                s.shell_sections.len() - 1
            });
            s.shells.push(Shell {
                nodes: if n.len() == 4 {
                    ShellNodes::Quad([n[0], n[1], n[2], n[3]])
                } else {
                    ShellNodes::Tri([n[0], n[1], n[2]])
                },
                section,
            });
            shell_labels.push(*eid);
        }
    }
    s.element_labels = shell_labels.into_iter().chain(beam_labels).collect();
    for (comps, sets, line) in spcs {
        let mut nodes: Vec<(u64, usize)> = Vec::new();
        for set in sets {
            match set {
                GridSet::One(g) => nodes.push((
                    g,
                    *index
                        .get(&g)
                        .ok_or_else(|| err(line, format!("SPC: GRID {g} is not defined")))?,
                )),
                GridSet::Range(a, b) => nodes.extend(index.range(a..=b).map(|(&g, &n)| (g, n))),
            }
        }
        for (g, node) in nodes {
            if let Some(&(cd, cd_line)) = grid_cd.get(&g) {
                return Err(err(
                    line,
                    format!(
                        "SPC on GRID {g}, whose displacement system is CD = {cd} (line {cd_line}): constraints in a local system are not supported; give constrained grids CD = 0"
                    ),
                ));
            }
            for c in comps.chars() {
                let d = c
                    .to_digit(10)
                    .filter(|d| (1..=6).contains(d))
                    .ok_or_else(|| {
                        err(
                            line,
                            format!("SPC on GRID {g}: component {c:?} (allowed 1–6)"),
                        )
                    })?;
                s.fixed.push((node, d as usize - 1));
            }
        }
    }
    s.fixed.sort_unstable();
    s.fixed.dedup();
    for (eid, g, m, line) in masses {
        let node = *index
            .get(&g)
            .ok_or_else(|| err(line, format!("CONM2 {eid}: GRID {g} is not defined")))?;
        s.point_masses.push(crate::structure::PointMass {
            node,
            mass_kg: [[m, 0.0, 0.0], [0.0, m, 0.0], [0.0, 0.0, m]],
        });
    }
    Ok((s, summary))
}

/// Writes the shells and supports of a structure (not its beams) as a bulk data deck in
/// free-field format: for tests and for taking a generated plating model to another code.
pub fn write(s: &Structure) -> String {
    let mut out = String::from("BEGIN BULK\n");
    let label = |i: usize| s.node_labels.get(i).copied().unwrap_or(i as u64 + 1);
    for (i, p) in s.nodes.iter().enumerate() {
        out += &format!(
            "GRID,{},,{:.12e},{:.12e},{:.12e}\n",
            label(i),
            p[0],
            p[1],
            p[2]
        );
    }
    for (k, sec) in s.shell_sections.iter().enumerate() {
        out += &format!(
            "MAT1,{},{:.12e},,{},{:.6e}\n",
            k + 1,
            sec.young_pa,
            sec.poisson,
            sec.density_kg_m3
        );
        out += &format!(
            "PSHELL,{},{},{:.12e},{}\n",
            k + 1,
            k + 1,
            sec.thickness_m,
            k + 1
        );
    }
    for (e, sh) in s.shells.iter().enumerate() {
        let n = sh.nodes.as_slice();
        let name = if n.len() == 4 { "CQUAD4" } else { "CTRIA3" };
        out += &format!("{name},{},{}", e + 1, sh.section + 1);
        for &i in n {
            out += &format!(",{}", label(i));
        }
        out += "\n";
    }
    let mut by_node: BTreeMap<usize, String> = BTreeMap::new();
    for &(n, d) in &s.fixed {
        by_node
            .entry(n)
            .or_default()
            .push(char::from(b'1' + d as u8));
    }
    for (n, comps) in by_node {
        out += &format!("SPC1,1,{comps},{}\n", label(n));
    }
    out += "ENDDATA\n";
    out
}
