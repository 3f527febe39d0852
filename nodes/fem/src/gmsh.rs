//! A user's shell model as a Gmsh mesh (`.msh`, format 4.1, ASCII): nodes, 3-node triangles and
//! 4-node quadrangles, their physical groups as properties.
//!
//! Each surface's elements take the section of the first of its physical groups that the
//! parameters give one (`gmsh_sections = { "side shell" = { thickness_m = 0.012 } }`); the nodes
//! of the groups named in `gmsh_fixed` (points, curves or surfaces) are clamped. What the
//! reader does not model is refused naming the file, the line and what to do: the binary and
//! the older (2.x) formats, line elements outside a fixed group (stiffeners: give them in a
//! Nastran model), higher-order elements, a surface without a section. Counts read from the
//! file never size an allocation beyond what the file's text can hold.

use std::collections::{BTreeMap, BTreeSet};

use crate::shell::ShellSection;
use crate::structure::{Shell, ShellNodes, Structure};

/// A mesh that cannot be read: the line (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct GmshError {
    /// The file, as given.
    pub file: String,
    /// The line, 1-based (0: the file as a whole).
    pub line: usize,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// The shell section of a physical group: steel unless said otherwise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupSection {
    /// Plate thickness, m.
    pub thickness_m: f64,
    /// Young's modulus, Pa (default 206 GPa).
    #[serde(default = "steel_young")]
    pub young_pa: f64,
    /// Poisson's ratio (default 0.3).
    #[serde(default = "steel_poisson")]
    pub poisson: f64,
    /// Density, kg/m³ (default 7850).
    #[serde(default = "steel_density")]
    pub density_kg_m3: f64,
}

fn steel_young() -> f64 {
    206e9
}
fn steel_poisson() -> f64 {
    0.3
}
fn steel_density() -> f64 {
    7850.0
}

/// How the physical groups become the structure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GroupRoles {
    /// Sections of the shell groups, by physical name.
    pub sections: BTreeMap<String, GroupSection>,
    /// Physical names whose nodes are clamped (all six degrees of freedom).
    pub fixed: Vec<String>,
}

/// The lines of the file with their numbers, section by section.
struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    at: usize,
    file: &'a str,
}

impl<'a> Lines<'a> {
    fn err(&self, line: usize, message: String) -> GmshError {
        GmshError {
            file: self.file.to_string(),
            line,
            message,
        }
    }

    /// The next line and its number.
    fn next(&mut self, what: &str) -> Result<(usize, &'a str), GmshError> {
        let l = self.lines.get(self.at).copied().ok_or_else(|| {
            self.err(
                self.lines.last().map_or(0, |l| l.0),
                format!("the file ends inside {what}"),
            )
        })?;
        self.at += 1;
        Ok(l)
    }

    /// The next line's numbers.
    fn numbers<T: std::str::FromStr>(&mut self, what: &str) -> Result<(usize, Vec<T>), GmshError> {
        let (n, line) = self.next(what)?;
        let v = line
            .split_whitespace()
            .map(|w| w.parse::<T>())
            .collect::<Result<Vec<T>, _>>()
            .map_err(|_| self.err(n, format!("{what}: {line:?} is not a row of numbers")))?;
        Ok((n, v))
    }

    /// The section's end marker `$EndNAME` must follow.
    fn end(&mut self, name: &str) -> Result<(), GmshError> {
        let (n, line) = self.next(name)?;
        if line != format!("$End{name}") {
            return Err(self.err(n, format!("expected $End{name}, found {line:?}")));
        }
        Ok(())
    }
}

fn count(v: &[f64], k: usize) -> usize {
    v.get(k).copied().unwrap_or(0.0) as usize
}

/// Reads a Gmsh 4.1 ASCII mesh. `file` names it in messages.
pub fn read(file: &str, text: &str, roles: &GroupRoles) -> Result<Structure, GmshError> {
    let mut lines = Lines {
        lines: text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty())
            .collect(),
        at: 0,
        file,
    };
    // Room that counts from the file may reserve: what its text can hold.
    let cap = |n: usize| n.min(text.len() / 2 + 1);
    let mut physical_names: BTreeMap<(u32, i64), String> = BTreeMap::new();
    // (dimension, entity tag) → its physical tags.
    let mut entity_groups: BTreeMap<(u32, i64), Vec<i64>> = BTreeMap::new();
    let mut nodes: BTreeMap<u64, [f64; 3]> = BTreeMap::new();
    // (element tag, type, node tags, entity dim, entity tag, line)
    let mut elements: Vec<(u64, u32, Vec<u64>, u32, i64, usize)> = Vec::new();
    let mut version_seen = false;
    while lines.at < lines.lines.len() {
        let (n, header) = lines.next("the file")?;
        match header {
            "$MeshFormat" => {
                let (vn, v) = lines.next("$MeshFormat")?;
                let f: Vec<&str> = v.split_whitespace().collect();
                if f.first() != Some(&"4.1") {
                    return Err(lines.err(
                        vn,
                        format!("mesh format {:?}: only 4.1 is read (Gmsh: File > Export, Version 4 ASCII; or -format msh41)", f.first().unwrap_or(&"")),
                    ));
                }
                if f.get(1) != Some(&"0") {
                    return Err(lines.err(
                        vn,
                        "a binary mesh: only ASCII is read (export with Binary unticked)".into(),
                    ));
                }
                version_seen = true;
                lines.end("MeshFormat")?;
            }
            "$PhysicalNames" => {
                let (_, c) = lines.numbers::<usize>("$PhysicalNames")?;
                for _ in 0..c.first().copied().unwrap_or(0) {
                    let (ln, l) = lines.next("$PhysicalNames")?;
                    let mut parts = l.splitn(3, ' ');
                    let dim = parts.next().and_then(|d| d.parse::<u32>().ok());
                    let tag = parts.next().and_then(|t| t.parse::<i64>().ok());
                    let name = parts.next().map(|s| s.trim().trim_matches('"').to_string());
                    match (dim, tag, name) {
                        (Some(d), Some(t), Some(name)) => {
                            physical_names.insert((d, t), name);
                        }
                        _ => {
                            return Err(lines.err(
                                ln,
                                format!("a physical name is `DIM TAG \"NAME\"`, not {l:?}"),
                            ));
                        }
                    }
                }
                lines.end("PhysicalNames")?;
            }
            "$Entities" => {
                let (_, c) = lines.numbers::<usize>("$Entities")?;
                if c.len() != 4 {
                    return Err(lines.err(
                        n + 1,
                        "$Entities: numPoints numCurves numSurfaces numVolumes".into(),
                    ));
                }
                for (dim, &k) in c.iter().enumerate() {
                    for _ in 0..k {
                        let (ln, v) = lines.numbers::<f64>("$Entities")?;
                        // Points: tag x y z nphys phys…; others: tag 6 bounds nphys phys… nbound ….
                        let at = if dim == 0 { 4 } else { 7 };
                        let np = count(&v, at);
                        // `np` is the file's: never trusted to add without overflow.
                        let Some(end) = (at + 1).checked_add(np).filter(|&e| e <= v.len()) else {
                            return Err(
                                lines.err(ln, "an entity's physical tags run past its line".into())
                            );
                        };
                        let tags = v[at + 1..end].iter().map(|&t| t as i64).collect();
                        entity_groups.insert((dim as u32, v[0] as i64), tags);
                    }
                }
                lines.end("Entities")?;
            }
            "$Nodes" => {
                let (hn, h) = lines.numbers::<u64>("$Nodes")?;
                if h.len() != 4 {
                    return Err(lines.err(
                        hn,
                        "$Nodes: numEntityBlocks numNodes minNodeTag maxNodeTag".into(),
                    ));
                }
                for _ in 0..h[0] {
                    let (bn, b) = lines.numbers::<u64>("a node block")?;
                    if b.len() != 4 {
                        return Err(lines.err(
                            bn,
                            "a node block: entityDim entityTag parametric numNodes".into(),
                        ));
                    }
                    let parametric = b[2] != 0;
                    let mut tags = Vec::with_capacity(cap(b[3] as usize));
                    for _ in 0..b[3] {
                        let (_, t) = lines.numbers::<u64>("a node block's tags")?;
                        tags.push(t.first().copied().unwrap_or(0));
                    }
                    for tag in tags {
                        let (cn, x) = lines.numbers::<f64>("a node block's coordinates")?;
                        if x.len() < 3
                            || (!parametric && x.len() != 3)
                            || x.iter().any(|v| !v.is_finite())
                        {
                            return Err(lines
                                .err(cn, format!("node {tag}: x y z (finite numbers) expected")));
                        }
                        if nodes.insert(tag, [x[0], x[1], x[2]]).is_some() {
                            return Err(lines.err(cn, format!("node {tag} is defined twice")));
                        }
                    }
                }
                lines.end("Nodes")?;
            }
            "$Elements" => {
                let (hn, h) = lines.numbers::<u64>("$Elements")?;
                if h.len() != 4 {
                    return Err(lines.err(
                        hn,
                        "$Elements: numEntityBlocks numElements minTag maxTag".into(),
                    ));
                }
                for _ in 0..h[0] {
                    let (bn, b) = lines.numbers::<i64>("an element block")?;
                    if b.len() != 4 || b[3] < 0 {
                        return Err(lines.err(
                            bn,
                            "an element block: entityDim entityTag elementType numElements".into(),
                        ));
                    }
                    let (dim, entity, kind) = (b[0] as u32, b[1], b[2] as u32);
                    let per = match kind {
                        15 => 1,
                        1 => 2,
                        2 => 3,
                        3 => 4,
                        other => {
                            return Err(lines.err(
                                bn,
                                format!("element type {other}: only points (15), 2-node lines (1), 3-node triangles (2) and 4-node quadrangles (3) are read (mesh with Mesh.ElementOrder = 1; no solids)"),
                            ));
                        }
                    };
                    for _ in 0..b[3] {
                        let (en, e) = lines.numbers::<u64>("an element block's elements")?;
                        if e.len() != per + 1 {
                            return Err(lines.err(
                                en,
                                format!(
                                    "element {}: {per} nodes expected for type {kind}",
                                    e.first().copied().unwrap_or(0)
                                ),
                            ));
                        }
                        elements.push((e[0], kind, e[1..].to_vec(), dim, entity, en));
                    }
                }
                lines.end("Elements")?;
            }
            other if other.starts_with('$') && !other.starts_with("$End") => {
                // Sections brash does not use ($PartitionedEntities, $NodeData, …): skipped.
                let name = &other[1..];
                loop {
                    let (_, l) = lines.next(other)?;
                    if l == format!("$End{name}") {
                        break;
                    }
                }
            }
            other => {
                return Err(lines.err(
                    n,
                    format!("{other:?} is not a section header ($MeshFormat, $Nodes …)"),
                ));
            }
        }
    }
    if !version_seen {
        return Err(lines.err(0, "no $MeshFormat: is this a Gmsh .msh file?".into()));
    }
    if nodes.is_empty() {
        return Err(lines.err(0, "no nodes".into()));
    }
    let name_of = |dim: u32, entity: i64| -> Vec<String> {
        entity_groups
            .get(&(dim, entity))
            .into_iter()
            .flatten()
            .filter_map(|&t| physical_names.get(&(dim, t.abs())).cloned())
            .collect()
    };
    for name in roles.sections.keys().chain(&roles.fixed) {
        if !physical_names.values().any(|n| n == name) {
            let known: BTreeSet<&String> = physical_names.values().collect();
            return Err(lines.err(
                0,
                format!("physical group {name:?} is not in the mesh (its groups: {known:?})"),
            ));
        }
    }
    let index: BTreeMap<u64, usize> = nodes.keys().enumerate().map(|(i, &t)| (t, i)).collect();
    let mut s = Structure {
        nodes: nodes.values().copied().collect(),
        node_labels: nodes.keys().copied().collect(),
        ..Default::default()
    };
    let mut section_of: BTreeMap<String, usize> = BTreeMap::new();
    let mut fixed_nodes: BTreeSet<usize> = BTreeSet::new();
    for (tag, kind, node_tags, dim, entity, line) in &elements {
        let groups = name_of(*dim, *entity);
        let mut n = Vec::with_capacity(node_tags.len());
        for t in node_tags {
            n.push(*index.get(t).ok_or_else(|| {
                lines.err(*line, format!("element {tag}: node {t} is not defined"))
            })?);
        }
        let fixed = groups.iter().any(|g| roles.fixed.contains(g));
        if fixed {
            fixed_nodes.extend(&n);
        }
        match kind {
            2 | 3 => {
                let group = groups.iter().find(|g| roles.sections.contains_key(*g));
                let Some(group) = group else {
                    if fixed {
                        continue;
                    }
                    return Err(lines.err(
                        *line,
                        format!("element {tag} on surface {entity} (physical groups: {groups:?}): no section: give one in gmsh_sections, or put the surface in a group that has one"),
                    ));
                };
                let g = roles.sections[group];
                let section = *section_of.entry(group.clone()).or_insert_with(|| {
                    s.shell_sections.push(ShellSection {
                        thickness_m: g.thickness_m,
                        young_pa: g.young_pa,
                        poisson: g.poisson,
                        density_kg_m3: g.density_kg_m3,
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
                s.element_labels.push(*tag);
            }
            1 if !fixed => {
                return Err(lines.err(
                    *line,
                    format!("line element {tag} on curve {entity} (physical groups: {groups:?}): beams are not read from Gmsh (give stiffeners in a Nastran model, or the curve to gmsh_fixed to clamp it)"),
                ));
            }
            _ => {}
        }
    }
    if s.shells.is_empty() {
        return Err(lines.err(0, "no triangles or quadrangles with a section".into()));
    }
    for node in fixed_nodes {
        s.fixed.extend((0..6).map(|d| (node, d)));
    }
    Ok(s.without_unused_nodes())
}
