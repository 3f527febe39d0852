//! A user's structural model in Nastran bulk data: GRID, CQUAD4, CTRIA3, CBAR, PSHELL, PBAR,
//! MAT1, SPC1 and SPC, in small-field (8 characters), free-field (commas) or large-field
//! (`*`, 16 characters) format, so a real ship model can be assessed.
//!
//! Units are the deck's; brash expects SI (m, N, Pa, kg/m³). Cards it does not use are skipped
//! and counted; a card it uses but cannot read is an error naming the line and the field. GRID
//! coordinate systems other than the basic one (CP, CD) are refused, as are CBAR offsets given
//! per end (only equal offsets at both ends, the beam model here) and PBAR beyond A, I1, I2, J.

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
            line.split(',').map(|f| f.trim().to_string()).collect()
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
                if !field(1).is_empty() && field(1) != "0" {
                    return Err(err(
                        card.line,
                        format!(
                            "GRID {id}: coordinate system CP = {} is not supported (give basic coordinates)",
                            field(1)
                        ),
                    ));
                }
                if !field(5).is_empty() && field(5) != "0" {
                    return Err(err(
                        card.line,
                        format!(
                            "GRID {id}: output system CD = {} is not supported",
                            field(5)
                        ),
                    ));
                }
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
            "CQUAD4" | "CTRIA3" | "CBAR" => {
                let eid = int(0, "EID")?;
                let pid = int(1, "PID")?;
                let count = match card.name.as_str() {
                    "CQUAD4" => 4,
                    "CTRIA3" => 3,
                    _ => 2,
                };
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
        if name == "CBAR" {
            let &(mid, [a, i1, i2, j], pline) = pbar
                .get(pid)
                .ok_or_else(|| err(card.line, format!("CBAR {eid}: PBAR {pid} is not defined")))?;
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
            // Orientation vector X1–X3 (fields 6–8), or G0 (a grid in field 6 alone).
            let f = &card.fields;
            let g = |i: usize| f.get(i).map(String::as_str).unwrap_or("");
            let up = if !g(5).is_empty() && g(6).is_empty() && g(7).is_empty() {
                let g0 = node(
                    g(5).parse()
                        .map_err(|_| err(card.line, format!("CBAR {eid}: G0 {:?}", g(5))))?,
                )?;
                let (p0, pa) = (s.nodes[g0], s.nodes[n[0]]);
                [p0[0] - pa[0], p0[1] - pa[1], p0[2] - pa[2]]
            } else {
                [
                    real(g(5)).unwrap_or(0.0),
                    real(g(6)).unwrap_or(0.0),
                    real(g(7)).unwrap_or(0.0),
                ]
            };
            // Offsets WA (fields 10–12) and WB (13–15): equal at both ends only.
            let w: Vec<f64> = (9..15).map(|i| real(g(i)).unwrap_or(0.0)).collect();
            if (0..3).any(|k| (w[k] - w[k + 3]).abs() > 1e-12) {
                return Err(err(
                    card.line,
                    format!(
                        "CBAR {eid}: offsets WA {:?} and WB {:?} differ: only equal offsets at both ends are supported",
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
