//! The ship structure generated from the shared parametric hull (paper §5.2): the bow region and
//! a mid-ship hold, in the hull frame of the DEM and fluid nodes (x from midship, y to port, z
//! from the keel), so that the ice load's panel centroids fall on its shell.
//!
//! What is built, from the aft cut (clamped: the rest of the ship is much stiffer than the bow
//! plating) to the stem:
//!
//! * side shell (both sides, meeting on the stem line), bottom and deck plating — MITC4 quads,
//!   with triangle fans where the bottom and deck close at the stem;
//! * a hatch opening in the deck over the hold, with its vertical coaming plate;
//! * longitudinal stiffeners on side, bottom and deck, and transverse frames at every frame
//!   station, all flat bars as Timoshenko beams offset inward by half the plate thickness plus
//!   half the web (their eccentricity);
//! * hot spots: HS1 on the deck at the port side coaming near the forward hatch corner (top
//!   surface, stress across the coaming weld; see [`Hatch::hot_spot_aft_m`]), and
//!   side-shell hot spots at a longitudinal's weld toe (inner surface, stress across the
//!   stiffener), each at a station and height given in the parameters.
//!
//! The mesh is a tensor grid: stations along the ship (vertical in the mid-body, fanning to the
//! raked stem in the bow run), levels up the side, and lines across bottom and deck. Around each
//! hot spot the lines are graded from t (the plate thickness, so the elements there are t × t as
//! surface extrapolation needs) to the base element size by the growth ratio. Grading a tensor
//! grid refines whole strips through the hot spot, not only a patch: simple and conforming, at
//! the price of long thin elements along those strips (aspect up to size / t) and more degrees of
//! freedom than a local refinement would need.

use serde::{Deserialize, Serialize};

use brash_hull::HullParams;

use crate::beam::BeamSection;
use crate::hotspot::{HotSpot, Surface};
use crate::shell::ShellSection;
use crate::structure::{Beam, Shell, ShellNodes, Structure};

/// A flat-bar stiffener or frame web.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlatBar {
    /// Web height, m.
    pub height_m: f64,
    /// Web thickness, m.
    pub thickness_m: f64,
}

/// The hatch opening over the hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hatch {
    /// Aft end of the opening, m from the aft perpendicular.
    pub x_from_m: f64,
    /// Forward end, m from the aft perpendicular (HS1 is near this end, port side).
    pub x_to_m: f64,
    /// Half-width of the opening, m.
    pub half_width_m: f64,
    /// Coaming height above the deck, m.
    pub coaming_height_m: f64,
    /// Coaming plate thickness, m.
    pub coaming_thickness_m: f64,
    /// HS1 lies on the deck at the port side coaming's weld toe, this far aft of the forward
    /// end of the opening, m. (Not at the corner itself: a sharp corner is a singular point of a
    /// shell model — the stress read at 0.5 t and 1.5 t from it grows without bound as the mesh
    /// follows t — while the real corner is rounded and often reinforced.)
    pub hot_spot_aft_m: f64,
}

/// A side-shell hot spot: at a longitudinal stiffener's weld toe on the port side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SideHotSpot {
    /// Name, e.g. "HS2".
    pub name: String,
    /// Station: x at the waterline, m from the aft perpendicular.
    pub x_m: f64,
    /// Height above the keel, m; the toe is at the nearest longitudinal stiffener.
    pub z_m: f64,
}

/// The hydrodynamic added mass of the wetted plating (side shell and bottom below the design
/// waterline).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum AddedMass {
    /// None: the plating vibrates as in air (its local modes too high by about 1/0.6).
    None,
    /// The added mass of a plate panel's fundamental mode, lumped at the wetted nodes along the
    /// plate's normal: m_a = ρ_w / k per unit area, k = π √(1/s² + 1/S²) with s the stiffener
    /// and S the frame spacing. It is exact for the panel between stiffeners and frames
    /// vibrating in its (1, 1) mode as part of a stiffened plate (the potential
    /// φ ∝ sin(πx/S) sin(πy/s) e^{−kz} satisfies Laplace's equation and gives the pressure
    /// ρ_w ẅ / k on the plate); it is too much for the panels' higher modes (ρ_w/k_mn) and too
    /// little for the hull girder's global modes, whose added mass scales with the section, not
    /// the panel — so it sets the local plating's frequencies right and the global ones a little
    /// high.
    Panel {
        /// Water density, kg/m³.
        water_density_kg_m3: f64,
    },
}

impl Default for AddedMass {
    fn default() -> Self {
        AddedMass::Panel {
            water_density_kg_m3: 1025.0,
        }
    }
}

/// Everything the ship structure is built from. SI units; x in construction coordinates (m
/// from the aft perpendicular) as in [`HullParams`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShipStructureParams {
    /// Aft cut of the model (clamped), m from the aft perpendicular.
    pub aft_end_m: f64,
    /// Side shell thickness, m.
    pub side_thickness_m: f64,
    /// Bottom plating thickness, m.
    pub bottom_thickness_m: f64,
    /// Deck plating thickness, m.
    pub deck_thickness_m: f64,
    /// Longitudinal stiffener spacing, m (side: from the keel up; bottom and deck: from the
    /// centreline out).
    pub stiffener_spacing_m: f64,
    /// Longitudinal stiffener.
    pub stiffener: FlatBar,
    /// Transverse frame spacing, m (from the aft cut forward).
    pub frame_spacing_m: f64,
    /// Transverse frame web.
    pub frame: FlatBar,
    /// The hatch.
    pub hatch: Hatch,
    /// Side-shell hot spots (HS2 …).
    pub side_hot_spots: Vec<SideHotSpot>,
    /// Base element size, m.
    pub element_size_m: f64,
    /// Growth ratio of element sizes away from a hot spot (1 < r ≤ 2).
    pub growth_ratio: f64,
    /// Young's modulus, Pa.
    pub young_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// The wetted plating's added mass.
    pub added_mass: AddedMass,
}

impl Default for ShipStructureParams {
    /// Scantlings of an ice-class cargo ship of about 120 m (stated assumptions, as the hull):
    /// side 18 mm, bottom 16 mm, deck 14 mm; flat-bar longitudinals 200 × 12 at 0.7 m; frames
    /// 400 × 12 at 2.8 m; a 20 m hatch, 12 m wide, ending 5 m aft of the bow run; HS2 below
    /// the waterline, HS3 at it, HS4 further forward in the direct contact area.
    fn default() -> Self {
        ShipStructureParams {
            aft_end_m: 55.0,
            side_thickness_m: 0.018,
            bottom_thickness_m: 0.016,
            deck_thickness_m: 0.014,
            stiffener_spacing_m: 0.7,
            stiffener: FlatBar {
                height_m: 0.2,
                thickness_m: 0.012,
            },
            frame_spacing_m: 2.8,
            frame: FlatBar {
                height_m: 0.4,
                thickness_m: 0.012,
            },
            hatch: Hatch {
                x_from_m: 60.0,
                x_to_m: 80.0,
                half_width_m: 6.0,
                coaming_height_m: 1.0,
                coaming_thickness_m: 0.014,
                hot_spot_aft_m: 1.4,
            },
            side_hot_spots: vec![
                SideHotSpot {
                    name: "HS2".into(),
                    x_m: 100.0,
                    z_m: 4.2,
                },
                SideHotSpot {
                    name: "HS3".into(),
                    x_m: 100.0,
                    z_m: 7.0,
                },
                SideHotSpot {
                    name: "HS4".into(),
                    x_m: 112.0,
                    z_m: 7.0,
                },
            ],
            element_size_m: 0.7,
            growth_ratio: 1.5,
            young_pa: 2.06e11,
            poisson: 0.3,
            density_kg_m3: 7850.0,
            added_mass: AddedMass::default(),
        }
    }
}

/// The generated model: the structure, its hot spots (HS1 first), and counts for the report.
#[derive(Debug, Clone)]
pub struct ShipStructure {
    /// The structure, in the hull frame.
    pub structure: Structure,
    /// The hot spots.
    pub hot_spots: Vec<HotSpot>,
}

/// Parameters that do not make a structure; names the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("ship structure: {0}")]
pub struct ShipStructureError(pub String);

/// Grid lines from `a` to `b` through the `hard` points, no wider than `size`, graded down to
/// `fine` (and t × t for three elements) around each of `centres`.
fn lines(a: f64, b: f64, hard: &[f64], size: f64, centres: &[(f64, f64)], growth: f64) -> Vec<f64> {
    let spacing = |x: f64| -> f64 {
        let mut s = size;
        for &(c, fine) in centres {
            let d = ((x - c).abs() - 3.0 * fine).max(0.0);
            s = s.min(fine + d * (growth - 1.0));
        }
        s.max(1e-6)
    };
    let mut points: Vec<f64> = hard
        .iter()
        .copied()
        .chain(centres.iter().map(|c| c.0))
        .chain([a, b])
        .filter(|&x| x >= a - 1e-9 && x <= b + 1e-9)
        .collect();
    points.sort_by(f64::total_cmp);
    points.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
    let mut out = vec![points[0]];
    for w in points.windows(2) {
        let (lo, hi) = (w[0], w[1]);
        // March with the local spacing; the last step ends on `hi` (between 0.5 and 1.5 of
        // the local spacing).
        let mut x = lo;
        loop {
            // The step equals the spacing at its own midpoint (a contraction: the spacing's
            // slope is at most (r − 1) ≤ 1, halved).
            let mut step = spacing(x);
            for _ in 0..30 {
                step = spacing((x + 0.5 * step).min(hi));
            }
            if x + 1.5 * step >= hi {
                break;
            }
            x += step;
            out.push(x);
        }
        out.push(hi);
    }
    out.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    out
}

fn nearest(values: &[f64], x: f64) -> usize {
    (0..values.len())
        .min_by(|&a, &b| (values[a] - x).abs().total_cmp(&(values[b] - x).abs()))
        .expect("non-empty")
}

/// The grid lines of the ship model ([`ShipStructureParams::build`]'s first step).
struct GridLines {
    /// Frame stations, m from the aft end (x at the waterline).
    frames: Vec<f64>,
    /// Stations, m (x at the waterline; the bow's are drawn along the stem).
    xs: Vec<f64>,
    /// Levels up the side, m from the keel.
    zs: Vec<f64>,
    /// Lines across bottom and deck, as a fraction of the local half-breadth (−1 ..= 1).
    etas: Vec<f64>,
    /// Levels of the side longitudinals, m.
    stiffener_z: Vec<f64>,
    /// Bottom and deck longitudinals, as a fraction of the half-breadth (one side).
    stiffener_eta: Vec<f64>,
    /// HS1's station, m.
    hs1_x: f64,
    /// The side hot spots' levels (at their stiffeners), m.
    hs_z: Vec<f64>,
    /// The hatch's half-width as a fraction of the half-breadth.
    eta_h: f64,
    /// The hatch's ends, m.
    hatch_x_m: (f64, f64),
    /// Where the bow starts, m.
    bow_m: f64,
    /// The ship's length, m.
    length_m: f64,
}

/// The nodes on the grid lines: `side[port = 0 | starboard = 1][station][level]` (the stem
/// station shared), and `bottom` and `deck` `[station][line across]` (η = ±1 the side's).
struct GridNodes {
    side: Vec<Vec<Vec<usize>>>,
    bottom: Vec<Vec<usize>>,
    deck: Vec<Vec<usize>>,
}

impl GridLines {
    /// The station `xw` (at the waterline) at level `z`: aft of the bow as it is, in the bow
    /// drawn along the stem's rake.
    fn station_x(&self, hull: &HullParams, xw: f64, z: f64) -> f64 {
        let (bow, l) = (self.bow_m, self.length_m);
        if xw <= bow {
            xw
        } else {
            bow + (xw - bow) / (l - bow) * (hull.stem_x_m(z) - bow)
        }
    }

    /// Whether the deck cell (station interval `i`, line interval `k`) lies in the hatch opening.
    fn in_hatch(&self, i: usize, k: usize) -> bool {
        let xm = 0.5 * (self.xs[i] + self.xs[i + 1]);
        let em = 0.5 * (self.etas[k] + self.etas[k + 1]);
        xm > self.hatch_x_m.0 && xm < self.hatch_x_m.1 && em.abs() < self.eta_h
    }

    /// Places the nodes: the sides (on the hull surface), then the bottom's and the deck's
    /// across (η = ±1 being the sides' nodes).
    fn place_nodes(&self, s: &mut Structure, hull: &HullParams) -> GridNodes {
        let x0 = 0.5 * hull.length_m;
        let (xs, zs, etas) = (&self.xs, &self.zs, &self.etas);
        let (nx, nz, ne) = (xs.len(), zs.len(), etas.len());
        let last = nx - 1;
        let mut side = vec![vec![vec![usize::MAX; nz]; nx]; 2];
        for j in 0..nz {
            for i in 0..nx {
                let x = self.station_x(hull, xs[i], zs[j]);
                for (k, sign) in [(0usize, 1.0), (1, -1.0)] {
                    if i == last && k == 1 {
                        side[1][i][j] = side[0][i][j];
                        continue;
                    }
                    let y = if i == last {
                        0.0
                    } else {
                        sign * hull.half_breadth_m(x, zs[j])
                    };
                    side[k][i][j] = s.nodes.len();
                    s.nodes.push([x - x0, y, zs[j]]);
                }
            }
        }
        let across = |s: &mut Structure, j: usize| -> Vec<Vec<usize>> {
            let mut grid = vec![vec![usize::MAX; ne]; nx];
            for i in 0..nx {
                for (k, &eta) in etas.iter().enumerate() {
                    grid[i][k] = if k == 0 {
                        side[1][i][j]
                    } else if k == ne - 1 || i == last {
                        side[0][i][j]
                    } else {
                        let x = self.station_x(hull, xs[i], zs[j]);
                        let y = eta * hull.half_breadth_m(x, zs[j]);
                        s.nodes.push([x - x0, y, zs[j]]);
                        s.nodes.len() - 1
                    };
                }
            }
            grid
        };
        let bottom = across(s, 0);
        let deck = across(s, nz - 1);
        GridNodes { side, bottom, deck }
    }
}

/// Adds the shell on nodes `n` (a quadrilateral, or a triangle where two corners coincide,
/// nothing where both pairs do).
fn quad(s: &mut Structure, n: [usize; 4], section: usize) {
    if n[0] == n[1] && n[2] == n[3] {
        return;
    }
    let nodes = if n[1] == n[2] {
        ShellNodes::Tri([n[0], n[1], n[3]])
    } else if n[2] == n[3] {
        ShellNodes::Tri([n[0], n[1], n[2]])
    } else {
        ShellNodes::Quad(n)
    };
    s.shells.push(Shell { nodes, section });
}

/// Clamps every node of the aft cut (the first station: sides, bottom, deck).
fn clamp_aft_cut(s: &mut Structure, n: &GridNodes) {
    let nz = n.side[0][0].len();
    let mut cut: Vec<usize> = (0..nz)
        .flat_map(|j| [n.side[0][0][j], n.side[1][0][j]])
        .collect();
    cut.extend(n.bottom[0].iter().copied());
    cut.extend(n.deck[0].iter().copied());
    cut.sort_unstable();
    cut.dedup();
    for node in cut {
        s.fixed.extend((0..6).map(|dof| (node, dof)));
    }
}

impl ShipStructureParams {
    /// The defaults (drawn for the 120 m ship) scaled to `hull` by geometric similarity: the aft
    /// cut and the hatch keep their distances aft of the bow run's start (scaled by L/120), the
    /// side hot spots their fractions of the bow run and their heights as fractions of the
    /// draught (HS3 and HS4 stay at the waterline, where the ice is), the coaming's height
    /// scales by D/10, breadths by B/20, thicknesses, spacings, bars and the element size by
    /// L/120. For the 120 m ship it is [`Default::default`].
    pub fn for_hull(hull: &HullParams) -> ShipStructureParams {
        let d = ShipStructureParams::default();
        let reference = HullParams::ice_class_cargo_120m();
        let sx = hull.length_m / 120.0;
        let (bow0, bow) = (reference.bow_start_m(), hull.bow_start_m());
        let aft = |x: f64| bow - (bow0 - x) * sx;
        let run = |x: f64| bow + (x - bow0) / reference.bow_length_m * hull.bow_length_m;
        let sz = hull.depth_m / reference.depth_m;
        let st = hull.draught_m / reference.draught_m;
        let sy = hull.breadth_m / 20.0;
        let bar = |b: FlatBar| FlatBar {
            height_m: b.height_m * sx,
            thickness_m: b.thickness_m * sx,
        };
        ShipStructureParams {
            aft_end_m: aft(d.aft_end_m),
            side_thickness_m: d.side_thickness_m * sx,
            bottom_thickness_m: d.bottom_thickness_m * sx,
            deck_thickness_m: d.deck_thickness_m * sx,
            stiffener_spacing_m: d.stiffener_spacing_m * sx,
            stiffener: bar(d.stiffener),
            frame_spacing_m: d.frame_spacing_m * sx,
            frame: bar(d.frame),
            hatch: Hatch {
                x_from_m: aft(d.hatch.x_from_m),
                x_to_m: aft(d.hatch.x_to_m),
                half_width_m: d.hatch.half_width_m * sy,
                coaming_height_m: d.hatch.coaming_height_m * sz,
                coaming_thickness_m: d.hatch.coaming_thickness_m * sx,
                hot_spot_aft_m: d.hatch.hot_spot_aft_m * sx,
            },
            side_hot_spots: d
                .side_hot_spots
                .iter()
                .map(|h| SideHotSpot {
                    name: h.name.clone(),
                    x_m: run(h.x_m),
                    z_m: h.z_m * st,
                })
                .collect(),
            element_size_m: d.element_size_m * sx,
            ..d
        }
    }

    fn check(&self, hull: &HullParams) -> Result<(), ShipStructureError> {
        let bad = |k: &str, why: String| Err(ShipStructureError(format!("{k}: {why}")));
        for (k, v) in [
            ("side_thickness_m", self.side_thickness_m),
            ("bottom_thickness_m", self.bottom_thickness_m),
            ("deck_thickness_m", self.deck_thickness_m),
            ("stiffener_spacing_m", self.stiffener_spacing_m),
            ("frame_spacing_m", self.frame_spacing_m),
            ("element_size_m", self.element_size_m),
            ("stiffener.height_m", self.stiffener.height_m),
            ("stiffener.thickness_m", self.stiffener.thickness_m),
            ("frame.height_m", self.frame.height_m),
            ("frame.thickness_m", self.frame.thickness_m),
            ("hatch.coaming_height_m", self.hatch.coaming_height_m),
            ("hatch.coaming_thickness_m", self.hatch.coaming_thickness_m),
            ("young_pa", self.young_pa),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(k, format!("{v} must be > 0"));
            }
        }
        if !(self.growth_ratio > 1.0 && self.growth_ratio <= 2.0) {
            return bad(
                "growth_ratio",
                format!("{} must lie in (1, 2]", self.growth_ratio),
            );
        }
        let bow = hull.bow_start_m();
        if !(self.aft_end_m > 0.0 && self.aft_end_m < bow) {
            return bad(
                "aft_end_m",
                format!("{} must lie in the mid-body, (0, {bow})", self.aft_end_m),
            );
        }
        let h = &self.hatch;
        if !(h.x_from_m > self.aft_end_m && h.x_to_m > h.x_from_m && h.x_to_m < bow) {
            return bad(
                "hatch",
                format!(
                    "x_from_m = {} .. x_to_m = {} must lie in the mid-body between aft_end_m = {} and the bow run at {bow} m",
                    h.x_from_m, h.x_to_m, self.aft_end_m
                ),
            );
        }
        if !(h.hot_spot_aft_m > 0.0 && h.hot_spot_aft_m < h.x_to_m - h.x_from_m) {
            return bad(
                "hatch.hot_spot_aft_m",
                format!(
                    "{} must lie in (0, {}): on the side of the opening",
                    h.hot_spot_aft_m,
                    h.x_to_m - h.x_from_m
                ),
            );
        }
        if !(h.half_width_m > 0.0
            && h.half_width_m < 0.5 * hull.breadth_m - self.stiffener_spacing_m)
        {
            return bad(
                "hatch.half_width_m",
                format!(
                    "{} must leave at least one stiffener spacing of deck beside the opening (< {})",
                    h.half_width_m,
                    0.5 * hull.breadth_m - self.stiffener_spacing_m
                ),
            );
        }
        for hs in &self.side_hot_spots {
            if !(hs.x_m > self.aft_end_m
                && hs.x_m < hull.length_m
                && hs.z_m > 0.0
                && hs.z_m < hull.depth_m)
            {
                return bad(
                    &format!("side_hot_spots.{}", hs.name),
                    format!(
                        "({}, {}) must lie on the modelled side: x in ({}, {}), z in (0, {})",
                        hs.x_m, hs.z_m, self.aft_end_m, hull.length_m, hull.depth_m
                    ),
                );
            }
        }
        Ok(())
    }

    /// Builds the structure on `hull`, in named steps: the grid lines, the sections, the
    /// nodes, the plating (side, bottom, deck with its opening), the hatch coaming, the
    /// stiffeners and frames, the wetted plating's added mass, the clamped aft cut and the hot
    /// spots. (The order of nodes and elements is the order of these steps.)
    pub fn build(&self, hull: &HullParams) -> Result<ShipStructure, ShipStructureError> {
        hull.validate()
            .map_err(|e| ShipStructureError(e.to_string()))?;
        self.check(hull)?;
        let lines = self.grid_lines(hull)?;
        let mut s = self.sections();
        let nodes = lines.place_nodes(&mut s, hull);
        self.plating(&mut s, &lines, &nodes);
        self.hatch_coaming(&mut s, &lines, &nodes);
        self.stiffeners_and_frames(&mut s, hull, &lines, &nodes);
        self.add_wetted_mass(&mut s, hull.draught_m);
        clamp_aft_cut(&mut s, &nodes);
        let hot_spots = self.hot_spots(&s, &lines, &nodes);
        Ok(ShipStructure {
            structure: s.without_unused_nodes(),
            hot_spots,
        })
    }

    /// The grid lines: stations along the ship (frames, the bow's start, the hatch's ends), levels
    /// up the side (stiffeners, the waterline), lines across bottom and deck as a fraction η of
    /// the half-breadth (stiffeners, the hatch's sides), each graded down around the hot spots.
    fn grid_lines(&self, hull: &HullParams) -> Result<GridLines, ShipStructureError> {
        let (l, d) = (hull.length_m, hull.depth_m);
        let bow = hull.bow_start_m();
        let half = 0.5 * hull.breadth_m;
        let g = self.growth_ratio;
        let size = self.element_size_m;
        // Stations (x at the waterline).
        let frames: Vec<f64> = (0..)
            .map(|k| self.aft_end_m + k as f64 * self.frame_spacing_m)
            .take_while(|&x| x < l - 1e-6)
            .collect();
        let mut hard_x = frames.clone();
        hard_x.extend([bow, self.hatch.x_from_m, self.hatch.x_to_m]);
        let hs1_x = self.hatch.x_to_m - self.hatch.hot_spot_aft_m;
        let mut centres_x = vec![(hs1_x, self.deck_thickness_m)];
        centres_x.extend(
            self.side_hot_spots
                .iter()
                .map(|h| (h.x_m, self.side_thickness_m)),
        );
        let xs = lines(self.aft_end_m, l, &hard_x, size, &centres_x, g);
        // Levels up the side: longitudinal stiffeners, the waterline, hot spots at stiffeners.
        let stiffener_z: Vec<f64> = (1..)
            .map(|k| k as f64 * self.stiffener_spacing_m)
            .take_while(|&z| z < d - 0.5 * self.stiffener_spacing_m)
            .collect();
        if stiffener_z.is_empty() {
            return Err(ShipStructureError(format!(
                "stiffener_spacing_m = {}: no longitudinal fits the depth {d} m",
                self.stiffener_spacing_m
            )));
        }
        let hs_z: Vec<f64> = self
            .side_hot_spots
            .iter()
            .map(|h| stiffener_z[nearest(&stiffener_z, h.z_m)])
            .collect();
        let mut hard_z = stiffener_z.clone();
        hard_z.push(hull.draught_m);
        let centres_z: Vec<(f64, f64)> = hs_z.iter().map(|&z| (z, self.side_thickness_m)).collect();
        let zs = lines(0.0, d, &hard_z, size, &centres_z, g);
        // Lines across bottom and deck as a fraction η of the local half-breadth.
        let eta_h = self.hatch.half_width_m / half;
        let stiffener_eta: Vec<f64> = (1..)
            .map(|k| k as f64 * self.stiffener_spacing_m / half)
            .take_while(|&e| e < 1.0 - 0.5 * self.stiffener_spacing_m / half)
            .collect();
        let mut hard_eta: Vec<f64> = stiffener_eta.iter().flat_map(|&e| [e, -e]).collect();
        hard_eta.extend([0.0, eta_h, -eta_h]);
        let etas = lines(
            -1.0,
            1.0,
            &hard_eta,
            size / half,
            &[(eta_h, self.deck_thickness_m / half)],
            g,
        );
        Ok(GridLines {
            frames,
            xs,
            zs,
            etas,
            stiffener_z,
            stiffener_eta,
            hs1_x,
            hs_z,
            eta_h,
            hatch_x_m: (self.hatch.x_from_m, self.hatch.x_to_m),
            bow_m: bow,
            length_m: l,
        })
    }

    /// An empty structure with the shell sections (side, bottom, deck, coaming) and the beam
    /// sections (longitudinal, frame).
    fn sections(&self) -> Structure {
        Structure {
            shell_sections: vec![
                self.section(self.side_thickness_m),
                self.section(self.bottom_thickness_m),
                self.section(self.deck_thickness_m),
                self.section(self.hatch.coaming_thickness_m),
            ],
            beam_sections: vec![
                BeamSection::rectangle(
                    self.stiffener.thickness_m,
                    self.stiffener.height_m,
                    self.young_pa,
                    self.poisson,
                    self.density_kg_m3,
                ),
                BeamSection::rectangle(
                    self.frame.thickness_m,
                    self.frame.height_m,
                    self.young_pa,
                    self.poisson,
                    self.density_kg_m3,
                ),
            ],
            ..Default::default()
        }
    }

    /// The plating: the side shell (outward normals: port a, d, c, b; starboard a, b, c, d),
    /// the bottom (outward −z) and the deck (outward +z) without the hatch opening.
    fn plating(&self, s: &mut Structure, g: &GridLines, n: &GridNodes) {
        let (nz, ne) = (g.zs.len(), g.etas.len());
        let last = g.xs.len() - 1;
        for i in 0..last {
            for j in 0..nz - 1 {
                let p = &n.side[0];
                quad(s, [p[i][j], p[i][j + 1], p[i + 1][j + 1], p[i + 1][j]], 0);
                let q = &n.side[1];
                quad(s, [q[i][j], q[i + 1][j], q[i + 1][j + 1], q[i][j + 1]], 0);
            }
        }
        for i in 0..last {
            for k in 0..ne - 1 {
                let b = &n.bottom;
                let m = [b[i][k], b[i][k + 1], b[i + 1][k + 1], b[i + 1][k]];
                // At the stem station all nodes coincide: the last interval closes as a fan.
                if i + 1 == last {
                    s.shells.push(Shell {
                        nodes: ShellNodes::Tri([m[0], m[1], m[2]]),
                        section: 1,
                    });
                } else {
                    quad(s, m, 1);
                }
                if g.in_hatch(i, k) {
                    continue;
                }
                let t = &n.deck;
                let m = [t[i][k], t[i + 1][k], t[i + 1][k + 1], t[i][k + 1]];
                if i + 1 == last {
                    s.shells.push(Shell {
                        nodes: ShellNodes::Tri([m[0], m[1], m[3]]),
                        section: 2,
                    });
                } else {
                    quad(s, m, 2);
                }
            }
        }
    }

    /// The hatch coaming: a vertical plate on the opening's edge, two elements high.
    fn hatch_coaming(&self, s: &mut Structure, g: &GridLines, n: &GridNodes) {
        let deck = &n.deck;
        let (i_from, i_to) = (nearest(&g.xs, g.hatch_x_m.0), nearest(&g.xs, g.hatch_x_m.1));
        let (k_lo, k_hi) = (nearest(&g.etas, -g.eta_h), nearest(&g.etas, g.eta_h));
        let mut edge: Vec<usize> = Vec::new();
        edge.extend((i_from..=i_to).map(|i| deck[i][k_lo]));
        edge.extend((k_lo + 1..=k_hi).map(|k| deck[i_to][k]));
        edge.extend((i_from..i_to).rev().map(|i| deck[i][k_hi]));
        edge.extend((k_lo + 1..k_hi).rev().map(|k| deck[i_from][k]));
        let levels = 2;
        let mut rings = vec![edge.clone()];
        for lev in 1..=levels {
            let dz = self.hatch.coaming_height_m * lev as f64 / levels as f64;
            let ring: Vec<usize> = edge
                .iter()
                .map(|&n| {
                    let p = s.nodes[n];
                    s.nodes.push([p[0], p[1], p[2] + dz]);
                    s.nodes.len() - 1
                })
                .collect();
            rings.push(ring);
        }
        for lev in 0..levels {
            for m in 0..edge.len() {
                let m2 = (m + 1) % edge.len();
                let (a, b) = (&rings[lev], &rings[lev + 1]);
                quad(s, [a[m], a[m2], b[m2], b[m]], 3);
            }
        }
    }

    /// The longitudinals (beam section 0) and frames (section 1) on the sides, the bottom and
    /// the deck (not across the hatch opening), offset inward by half the plate and half the web.
    fn stiffeners_and_frames(
        &self,
        s: &mut Structure,
        hull: &HullParams,
        g: &GridLines,
        n: &GridNodes,
    ) {
        let x0 = 0.5 * hull.length_m;
        let (nz, ne) = (g.zs.len(), g.etas.len());
        let last = g.xs.len() - 1;
        let beam =
            |s: &mut Structure, a: usize, b: usize, inward: [f64; 3], section: usize, t: f64| {
                let web = if section == 0 {
                    self.stiffener.height_m
                } else {
                    self.frame.height_m
                };
                let (pa, pb) = (s.nodes[a], s.nodes[b]);
                let dir = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
                let e = 0.5 * t + 0.5 * web;
                // up = inward × dir makes the web's height lie along `inward`.
                let up = [
                    inward[1] * dir[2] - inward[2] * dir[1],
                    inward[2] * dir[0] - inward[0] * dir[2],
                    inward[0] * dir[1] - inward[1] * dir[0],
                ];
                s.beams.push(Beam {
                    nodes: [a, b],
                    section,
                    up,
                    offset_m: inward.map(|c| c * e),
                });
            };
        // The inward normal of a side (y = ±b(x, z)), horizontal: (∂b/∂x, ∓1, 0) normalised.
        let side_inward = |s: &Structure, a: usize, sign: f64| -> [f64; 3] {
            let p = s.nodes[a];
            let (x, z, dx) = (p[0] + x0, p[2], 0.05);
            let slope =
                (hull.half_breadth_m(x + dx, z) - hull.half_breadth_m(x - dx, z)) / (2.0 * dx);
            let norm = (slope * slope + 1.0).sqrt();
            [slope / norm, -sign / norm, 0.0]
        };
        for (k, sign) in [(0usize, 1.0), (1, -1.0)] {
            for &zj in &g.stiffener_z {
                let j = nearest(&g.zs, zj);
                for i in 0..last - 1 {
                    let (a, b) = (n.side[k][i][j], n.side[k][i + 1][j]);
                    let inward = side_inward(s, a, sign);
                    beam(s, a, b, inward, 0, self.side_thickness_m);
                }
            }
            for &xf in g.frames.iter().skip(1) {
                let i = nearest(&g.xs, xf);
                for j in 0..nz - 1 {
                    let (a, b) = (n.side[k][i][j], n.side[k][i][j + 1]);
                    let inward = side_inward(s, a, sign);
                    beam(s, a, b, inward, 1, self.side_thickness_m);
                }
            }
        }
        for (grid, inward, t, hatch) in [
            (&n.bottom, [0.0, 0.0, 1.0], self.bottom_thickness_m, false),
            (&n.deck, [0.0, 0.0, -1.0], self.deck_thickness_m, true),
        ] {
            for &e in &g.stiffener_eta {
                for eta in [e, -e] {
                    let k = nearest(&g.etas, eta);
                    for i in 0..last - 1 {
                        if hatch
                            && g.in_hatch(i, k.min(ne - 2))
                            && g.in_hatch(i, k.saturating_sub(1))
                        {
                            continue;
                        }
                        beam(s, grid[i][k], grid[i + 1][k], inward, 0, t);
                    }
                }
            }
            for &xf in g.frames.iter().skip(1) {
                let i = nearest(&g.xs, xf);
                for k in 0..ne - 1 {
                    if hatch && i > 0 && g.in_hatch(i - 1, k) && i < last && g.in_hatch(i, k) {
                        continue;
                    }
                    beam(s, grid[i][k], grid[i][k + 1], inward, 1, t);
                }
            }
        }
    }

    /// The hot spots: HS1 at the hatch corner's toe on the deck (stress across the ship, top
    /// surface), then each side hot spot at its stiffener on the port side (stress up the side,
    /// inner surface).
    fn hot_spots(&self, s: &Structure, g: &GridLines, n: &GridNodes) -> Vec<HotSpot> {
        let k_hi = nearest(&g.etas, g.eta_h);
        let mut hot_spots = vec![HotSpot {
            name: "HS1".into(),
            toe_m: s.nodes[n.deck[nearest(&g.xs, g.hs1_x)][k_hi]],
            direction: [0.0, 1.0, 0.0],
            surface: Surface::Top,
        }];
        for (h, &z) in self.side_hot_spots.iter().zip(&g.hs_z) {
            let i = nearest(&g.xs, h.x_m);
            let j = nearest(&g.zs, z);
            let (a, b) = (s.nodes[n.side[0][i][j]], s.nodes[n.side[0][i][j + 1]]);
            hot_spots.push(HotSpot {
                name: h.name.clone(),
                toe_m: a,
                direction: [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
                surface: Surface::Bottom,
            });
        }
        hot_spots
    }

    /// The added mass per unit area of the wetted plating (kg/m², 0 without), ρ_w / k.
    pub fn added_mass_per_area_kg_m2(&self) -> f64 {
        match self.added_mass {
            AddedMass::None => 0.0,
            AddedMass::Panel {
                water_density_kg_m3,
            } => {
                let k = std::f64::consts::PI
                    * (self.stiffener_spacing_m.powi(-2) + self.frame_spacing_m.powi(-2)).sqrt();
                water_density_kg_m3 / k
            }
        }
    }

    /// Lumps the added mass of the side shell and bottom (sections 0 and 1) below the waterline
    /// `waterline_m` (height above the keel): see [`wetted_plating_mass`].
    fn add_wetted_mass(&self, s: &mut Structure, waterline_m: f64) {
        let per_area = self.added_mass_per_area_kg_m2();
        if per_area > 0.0 {
            let masses = wetted_plating_mass(s, |e| e.section <= 1, waterline_m, per_area);
            s.point_masses.extend(masses);
        }
    }

    fn section(&self, t: f64) -> ShellSection {
        ShellSection {
            thickness_m: t,
            young_pa: self.young_pa,
            poisson: self.poisson,
            density_kg_m3: self.density_kg_m3,
        }
    }
}

/// The added mass `per_area_kg_m2` of the shells `wetted` selects, lumped at their nodes at or
/// below `waterline_m` (z, m): each element gives each of its nodes m_a A / (its node count)
/// along its unit normal n, as the block m n nᵀ — no mass for in-plane motion.
pub fn wetted_plating_mass(
    s: &Structure,
    wetted: impl Fn(&crate::structure::Shell) -> bool,
    waterline_m: f64,
    per_area_kg_m2: f64,
) -> Vec<crate::structure::PointMass> {
    let mut blocks: std::collections::BTreeMap<usize, [[f64; 3]; 3]> = Default::default();
    for shell in s.shells.iter().filter(|e| wetted(e)) {
        let nodes = shell.nodes.as_slice();
        let p: Vec<[f64; 3]> = nodes.iter().map(|&i| s.nodes[i]).collect();
        let d = |a: usize, b: usize| [p[b][0] - p[a][0], p[b][1] - p[a][1], p[b][2] - p[a][2]];
        // Twice the area and the normal: the diagonals' cross product (a quad), the sides' (a
        // triangle).
        let (u, v) = if nodes.len() == 4 {
            (d(0, 2), d(1, 3))
        } else {
            (d(0, 1), d(0, 2))
        };
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let twice_area = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if twice_area <= 0.0 {
            continue;
        }
        let unit = n.map(|c| c / twice_area);
        let share = per_area_kg_m2 * 0.5 * twice_area / nodes.len() as f64;
        for (&node, pos) in nodes.iter().zip(&p) {
            if pos[2] > waterline_m + 1e-9 {
                continue;
            }
            let b = blocks.entry(node).or_insert([[0.0; 3]; 3]);
            for r in 0..3 {
                for c in 0..3 {
                    b[r][c] += share * unit[r] * unit[c];
                }
            }
        }
    }
    blocks
        .into_iter()
        .map(|(node, mass_kg)| crate::structure::PointMass { node, mass_kg })
        .collect()
}
