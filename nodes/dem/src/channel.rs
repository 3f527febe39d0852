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
}
