//! The brash ice channel (§3.1, §4.2): ice pieces between two level-ice edges, the channel twice
//! the ship's breadth, at a target concentration set by the inverse method.
//!
//! Inverse method (§4.2): the target concentration C (area covered by ice / channel area) and the
//! channel area give the ice-covered area; divided by the mean area of a piece it gives the number
//! of pieces. Pieces are spheres here (clumps come later) whose waterplane disc is the piece's
//! plan area. They are placed on a jittered hexagonal lattice whose spacing is chosen for the
//! count, so that pieces never overlap and stay inside the level-ice edges: the hexagonal packing
//! of equal discs, π/(2√3) ≈ 0.9069, bounds the concentration that can be reached this way
//! (lower still for a spread of sizes), and a higher target is refused with that bound in the
//! message. The paper's 90 % needs non-spherical pieces (clumps, still to come).

use crate::pieces::PlateLibrary;
use crate::system::Spheres;

/// Densest coverage of a plane by equal discs (hexagonal packing), π/(2√3).
pub const HEXAGONAL_PACKING: f64 = 0.906_899_682_117_108_9;

/// The channel and its ice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSpec {
    /// Channel width (2 × ship breadth), m.
    pub width_m: f64,
    /// Length of channel to fill, m.
    pub length_m: f64,
    /// Target concentration, 0–1.
    pub concentration: f64,
    /// Smallest and largest piece radius (uniform distribution of radius), m.
    pub radius_range_m: (f64, f64),
    /// Height of the piece centres (the floating draft puts them near the surface), m.
    pub center_height_m: f64,
    /// Seed of the placement.
    pub seed: u64,
}

/// A channel that cannot be filled as asked.
#[derive(Debug, Clone, thiserror::Error)]
#[error("brash channel: {0}")]
pub struct ChannelError(pub String);

/// The ice of a channel: the spheres and the concentration reached.
#[derive(Debug, Clone)]
pub struct ChannelIce {
    /// The pieces (x along the channel from 0, y across it from −W/2 to W/2).
    pub spheres: Spheres,
    /// Area covered by the pieces' plan discs over the channel area.
    pub concentration: f64,
}

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        // SplitMix64.
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Fills a channel by the inverse method.
pub fn fill_channel(spec: &ChannelSpec) -> Result<ChannelIce, ChannelError> {
    let (r_lo, r_hi) = spec.radius_range_m;
    if !(r_lo > 0.0 && r_hi >= r_lo && spec.width_m > 4.0 * r_hi && spec.length_m > 4.0 * r_hi) {
        return Err(ChannelError(format!(
            "radius_range_m = ({r_lo}, {r_hi}) must be positive, increasing and fit the channel ({} x {} m)",
            spec.length_m, spec.width_m
        )));
    }
    let pi = std::f64::consts::PI;
    let mean_area = pi * (r_lo * r_lo + r_lo * r_hi + r_hi * r_hi) / 3.0;
    let area = spec.width_m * spec.length_m;
    // Centres stay r_hi from the level-ice edges; a lattice of spacing 2 r_hi is the densest that
    // holds the largest piece.
    let centre_width = spec.width_m - 2.0 * r_hi;
    let bound =
        HEXAGONAL_PACKING * (mean_area / (pi * r_hi * r_hi)) * (centre_width / spec.width_m);
    if !(spec.concentration > 0.0 && spec.concentration <= bound) {
        return Err(ChannelError(format!(
            "concentration = {} is out of range for spherical pieces of radius {r_lo}..{r_hi} m in a {} m channel \
             (allowed > 0 and <= {bound:.4}; the paper's 90 % needs non-spherical pieces)",
            spec.concentration, spec.width_m
        )));
    }
    // Inverse method: pieces = covered area / mean piece area.
    let count = ((spec.concentration * area / mean_area).round() as usize).max(1);
    // Hexagonal lattice of `count` sites over the centre region.
    let a = (centre_width * spec.length_m / (count as f64 * 3f64.sqrt() / 2.0)).sqrt();
    let rows = ((centre_width / (a * 3f64.sqrt() / 2.0)).round() as usize + 1).max(2);
    let dy = centre_width / (rows - 1) as f64;
    let cols = count.div_ceil(rows);
    let dx = spec.length_m / cols as f64;
    let nearest = dx.min(((0.5 * dx).powi(2) + dy * dy).sqrt());
    if nearest < 2.0 * r_hi {
        return Err(ChannelError(format!(
            "concentration = {} does not fit this channel on a lattice (neighbours {nearest:.3} m apart, pieces up to {:.3} m across); lower it",
            spec.concentration,
            2.0 * r_hi
        )));
    }
    let mut rng = Rng(spec.seed);
    let mut spheres = Spheres::default();
    let mut covered = 0.0;
    'fill: for row in 0..rows {
        for col in 0..cols {
            if spheres.len() == count {
                break 'fill;
            }
            let r = r_lo + (r_hi - r_lo) * rng.uniform();
            // Jitter within half the free room: neighbours stay at least r_i + r_j apart.
            let room = 0.5 * (nearest - 2.0 * r);
            let shift = if row % 2 == 1 { 0.5 * dx } else { 0.0 };
            let x = ((col as f64 + 0.5) * dx + shift) % spec.length_m
                + 0.5 * room * (2.0 * rng.uniform() - 1.0);
            let edge_row = row == 0 || row == rows - 1;
            let jitter_y = if edge_row {
                0.0
            } else {
                0.5 * room * (2.0 * rng.uniform() - 1.0)
            };
            let y = -0.5 * spec.width_m + r_hi + row as f64 * dy + jitter_y;
            spheres.push([x, y, spec.center_height_m], r);
            covered += pi * r * r;
        }
    }
    Ok(ChannelIce {
        concentration: covered / area,
        spheres,
    })
}

/// A strip of channel to be filled with plate pieces (the moving window fills one strip at a
/// time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateStripSpec {
    /// Channel width (between the level-ice edges), m.
    pub width_m: f64,
    /// Start of the strip along the channel, m.
    pub x0_m: f64,
    /// Length of the strip, m.
    pub length_m: f64,
    /// Target concentration, 0–1.
    pub concentration: f64,
    /// Plan area the strip's pieces should cover, m²: the concentration times the strip area,
    /// plus what earlier strips fell short by (so that the field as a whole reaches the target
    /// to within one piece, however small the strips).
    pub target_area_m2: f64,
    /// Smallest and largest plan side of a piece, m (uniform distribution).
    pub side_range_m: (f64, f64),
    /// Seed of this strip.
    pub seed: u64,
}

/// A plate piece placed in the channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedPlate {
    /// Shape id in the library.
    pub shape_id: u32,
    /// Plan position of its centre, m.
    pub center_m: [f64; 2],
}

/// A strip filled with plates: the pieces and the concentration reached.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateStrip {
    /// The pieces.
    pub pieces: Vec<PlacedPlate>,
    /// Plan area of the pieces over the strip area.
    pub concentration: f64,
    /// Plan area of the pieces, m².
    pub covered_m2: f64,
}

/// Side counts of a sequence of cells filling `length`: each cell holds a plate of n spheres,
/// (n + 1) r long, plus the gap g; sides drawn uniformly from `side_range_m`, the last one
/// shrunk to fit (dropped when not even one sphere fits).
fn split(
    length: f64,
    r: f64,
    g: f64,
    side_range_m: (f64, f64),
    rng: &mut Rng,
    lib: &PlateLibrary,
) -> Vec<u32> {
    let mut out = Vec::new();
    let mut used = 0.0;
    loop {
        let side = side_range_m.0 + (side_range_m.1 - side_range_m.0) * rng.uniform();
        let mut n = lib.count_for(side);
        let room = length - used;
        if (n + 1) as f64 * r + g > room {
            // The last cell: the largest plate that fits.
            let fit = ((room - g) / r).floor() as i64 - 1;
            if fit < 1 {
                break;
            }
            n = fit as u32;
        }
        used += (n + 1) as f64 * r + g;
        out.push(n);
    }
    out
}

fn layout(spec: &PlateStripSpec, lib: &mut PlateLibrary, g: f64) -> PlateStrip {
    let r = lib.radius_m;
    let mut rng = Rng(spec.seed ^ 0x0005_eed0_f1ce);
    let rows = split(spec.width_m, r, g, spec.side_range_m, &mut rng, lib);
    // Spread the rows' leftover evenly over the channel width.
    let row_total: f64 = rows.iter().map(|&n| (n + 1) as f64 * r + g).sum();
    let row_spare = (spec.width_m - row_total) / rows.len().max(1) as f64;
    let mut pieces = Vec::new();
    let mut covered = 0.0;
    let mut y = -0.5 * spec.width_m;
    for &ny in &rows {
        let h = (ny + 1) as f64 * r + g + row_spare;
        let cells = split(spec.length_m, r, g, spec.side_range_m, &mut rng, lib);
        let cell_total: f64 = cells.iter().map(|&n| (n + 1) as f64 * r + g).sum();
        let spare = (spec.length_m - cell_total) / cells.len().max(1) as f64;
        let mut x = spec.x0_m;
        for &nx in &cells {
            let w = (nx + 1) as f64 * r + g + spare;
            let id = lib.shape(nx, ny);
            let shape = lib.get(id);
            // Jitter within half the free room on each side.
            let (fx, fy) = (w - shape.extent_m[0], h - shape.extent_m[1]);
            let jx = 0.25 * fx * (2.0 * rng.uniform() - 1.0);
            let jy = 0.25 * fy * (2.0 * rng.uniform() - 1.0);
            pieces.push(PlacedPlate {
                shape_id: id,
                center_m: [x + 0.5 * w + jx, y + 0.5 * h + jy],
            });
            covered += shape.plan_area_m2;
            x += w;
        }
        y += h;
    }
    PlateStrip {
        pieces,
        concentration: covered / (spec.width_m * spec.length_m),
        covered_m2: covered,
    }
}

/// Fills a strip with plate pieces by the inverse method: pieces of the drawn sizes are laid in
/// rows, each piece in a cell with a gap g around it, and g is found (bisection) so that the
/// pieces' plan area comes closest to the strip's target area. A concentration above what
/// touching pieces reach is refused with that bound.
pub fn fill_plate_strip(
    spec: &PlateStripSpec,
    lib: &mut PlateLibrary,
) -> Result<PlateStrip, ChannelError> {
    let r = lib.radius_m;
    let (lo, hi) = spec.side_range_m;
    if !(lo >= 2.0 * r && hi >= lo && spec.width_m > 2.0 * hi && spec.length_m > 2.0 * hi) {
        return Err(ChannelError(format!(
            "piece sides {lo}..{hi} m must be at least the ice thickness ({} m), increasing, and fit the channel ({} m wide) and the strip ({} m)",
            2.0 * r,
            spec.width_m,
            spec.length_m
        )));
    }
    let densest = layout(spec, lib, 0.0);
    if !(spec.concentration > 0.0 && spec.concentration <= densest.concentration) {
        return Err(ChannelError(format!(
            "concentration = {} is out of range for plates of {lo}..{hi} m sides and {} m thickness (allowed > 0 and <= {:.4}, touching pieces; larger pieces or thinner ice reach more)",
            spec.concentration,
            2.0 * r,
            densest.concentration
        )));
    }
    let target = spec.target_area_m2;
    let (mut g_lo, mut g_hi) = (0.0, hi);
    let mut best = densest;
    for _ in 0..40 {
        let g = 0.5 * (g_lo + g_hi);
        let strip = layout(spec, lib, g);
        if strip.covered_m2 > target {
            g_lo = g;
        } else {
            g_hi = g;
        }
        if (strip.covered_m2 - target).abs() < (best.covered_m2 - target).abs() {
            best = strip;
        }
        if (best.covered_m2 / target - 1.0).abs() < 1e-3 {
            break;
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(c: f64) -> ChannelSpec {
        ChannelSpec {
            width_m: 40.0,
            length_m: 100.0,
            concentration: c,
            radius_range_m: (0.9, 1.0),
            center_height_m: 0.0,
            seed: 7,
        }
    }

    #[test]
    fn the_inverse_method_reaches_50_and_70_percent_without_overlaps() {
        for c in [0.5, 0.7, 0.75] {
            let ice = fill_channel(&spec(c)).unwrap();
            assert!(
                (ice.concentration / c - 1.0).abs() < 0.02,
                "asked {c}, got {}",
                ice.concentration
            );
            let s = &ice.spheres;
            for i in 0..s.len() {
                let (p, r) = (s.position_m[i], s.radius_m[i]);
                assert!(
                    p[1] - r >= -20.0 - 1e-9 && p[1] + r <= 20.0 + 1e-9,
                    "piece {i} crosses the level-ice edge"
                );
                for j in i + 1..s.len() {
                    let q = s.position_m[j];
                    let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                    assert!(
                        d >= r + s.radius_m[j] - 1e-9,
                        "pieces {i} and {j} overlap at {c}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_concentration_beyond_the_packing_bound_is_refused_with_the_bound() {
        let e = fill_channel(&spec(0.9)).unwrap_err().to_string();
        let mean = std::f64::consts::PI * (0.81 + 0.9 + 1.0) / 3.0;
        let bound = HEXAGONAL_PACKING * mean / std::f64::consts::PI * (38.0 / 40.0);
        assert!(
            e.contains("concentration = 0.9 is out of range")
                && e.contains(&format!("<= {bound:.4}")),
            "{e}"
        );
    }

    #[test]
    fn the_same_seed_gives_the_same_field() {
        let (a, b) = (
            fill_channel(&spec(0.7)).unwrap(),
            fill_channel(&spec(0.7)).unwrap(),
        );
        assert_eq!(a.spheres, b.spheres);
        let c = fill_channel(&ChannelSpec {
            seed: 8,
            ..spec(0.7)
        })
        .unwrap();
        assert_ne!(a.spheres, c.spheres);
    }

    #[test]
    fn plates_reach_90_percent_without_overlaps_and_inside_the_edges() {
        let mut lib = PlateLibrary::new(0.7);
        let spec = PlateStripSpec {
            width_m: 40.0,
            x0_m: 10.0,
            length_m: 20.0,
            concentration: 0.9,
            target_area_m2: 0.9 * 40.0 * 20.0,
            side_range_m: (1.05, 2.8),
            seed: 3,
        };
        let strip = fill_plate_strip(&spec, &mut lib).unwrap();
        assert!(
            (strip.concentration / 0.9 - 1.0).abs() < 0.01,
            "{}",
            strip.concentration
        );
        // Plan rectangles (a conservative outline of each plate) do not overlap.
        let rect = |p: &PlacedPlate| {
            let e = lib.get(p.shape_id).extent_m;
            (
                p.center_m[0] - 0.5 * e[0],
                p.center_m[0] + 0.5 * e[0],
                p.center_m[1] - 0.5 * e[1],
                p.center_m[1] + 0.5 * e[1],
            )
        };
        for (i, a) in strip.pieces.iter().enumerate() {
            let ra = rect(a);
            assert!(
                ra.0 >= 10.0 - 1e-9 && ra.1 <= 30.0 + 1e-9,
                "piece {i} leaves the strip"
            );
            assert!(
                ra.2 >= -20.0 - 1e-9 && ra.3 <= 20.0 + 1e-9,
                "piece {i} crosses an edge"
            );
            for b in &strip.pieces[i + 1..] {
                let rb = rect(b);
                let apart = ra.1 <= rb.0 + 1e-9
                    || rb.1 <= ra.0 + 1e-9
                    || ra.3 <= rb.2 + 1e-9
                    || rb.3 <= ra.2 + 1e-9;
                assert!(apart, "pieces overlap: {ra:?} {rb:?}");
            }
        }
        // Sizes are spread: more than one shape.
        assert!(lib.len() > 3);
        let e = fill_plate_strip(
            &PlateStripSpec {
                concentration: 0.99,
                ..spec
            },
            &mut lib,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("concentration = 0.99 is out of range"), "{e}");
    }
}
