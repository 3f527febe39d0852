//! Panel meshes of the bodies the panel method is run on: a sphere (the verification case) and
//! the wetted hull of [`brash_hull::HullParams`] as a double body.

#![allow(clippy::needless_range_loop)] // vector components and θ nodes indexed together

use brash_hull::{HullError, HullParams};

use crate::flow::PanelBody;
use crate::panel::SourcePanel;

/// A sphere of radius `radius_m` about `center_m`, `rings` panels from pole to pole and
/// `sectors` around (triangles at the poles, quadrilaterals elsewhere). Rings are spaced
/// evenly in the polar angle.
pub fn sphere(radius_m: f64, center_m: [f64; 3], rings: usize, sectors: usize) -> PanelBody {
    use std::f64::consts::PI;
    let point = |i: usize, j: usize| {
        let theta = PI * i as f64 / rings as f64;
        let phi = 2.0 * PI * j as f64 / sectors as f64;
        [
            center_m[0] + radius_m * theta.sin() * phi.cos(),
            center_m[1] + radius_m * theta.sin() * phi.sin(),
            center_m[2] + radius_m * theta.cos(),
        ]
    };
    let mut panels = Vec::with_capacity(rings * sectors);
    for i in 0..rings {
        for j in 0..sectors {
            // Counter-clockwise seen from outside.
            let quad = [
                point(i, j),
                point(i + 1, j),
                point(i + 1, j + 1),
                point(i, j + 1),
            ];
            if let Some(p) = SourcePanel::from_polygon(&quad) {
                panels.push(p);
            }
        }
    }
    PanelBody {
        panels,
        mirror_z: false,
    }
}

/// Panel counts of the wetted hull.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HullPanelling {
    /// Panels along the length.
    pub stations: usize,
    /// Panels over the draught on each side.
    pub levels: usize,
    /// Panels across the flat bottom.
    pub across: usize,
}

impl Default for HullPanelling {
    fn default() -> Self {
        HullPanelling {
            stations: 60,
            levels: 6,
            across: 8,
        }
    }
}

/// The wetted hull below the waterline as a double body, in the ship frame: origin midship on
/// the centreline *at the waterline*, x forward, y to port, z up (so z = −T at the keel).
pub fn wetted_hull(hull: &HullParams, n: HullPanelling) -> Result<PanelBody, HullError> {
    hull.validate()?;
    if n.stations < 4 || n.levels < 1 || n.across < 1 {
        return Err(HullError(format!(
            "panelling needs stations >= 4, levels >= 1, across >= 1 (got {}, {}, {})",
            n.stations, n.levels, n.across
        )));
    }
    let t = hull.draught_m;
    let x0 = 0.5 * hull.length_m;
    // Side vertex of station i, level j (j = 0 keel, j = levels waterline), side ±1.
    let side = |i: usize, j: usize, sign: f64| -> [f64; 3] {
        let z = t * j as f64 / n.levels as f64;
        let x = hull.stem_x_m(z) * i as f64 / n.stations as f64;
        [x - x0, sign * hull.half_breadth_m(x, z), z - t]
    };
    let mut panels = Vec::new();
    let mut push = |corners: [[f64; 3]; 4]| {
        if let Some(p) = SourcePanel::from_polygon(&corners) {
            panels.push(p);
        }
    };
    for i in 0..n.stations {
        for j in 0..n.levels {
            // Port (+y): counter-clockwise seen from +y is (i, j), (i, j+1), (i+1, j+1), (i+1, j).
            push([
                side(i, j, 1.0),
                side(i, j + 1, 1.0),
                side(i + 1, j + 1, 1.0),
                side(i + 1, j, 1.0),
            ]);
            push([
                side(i, j, -1.0),
                side(i + 1, j, -1.0),
                side(i + 1, j + 1, -1.0),
                side(i, j + 1, -1.0),
            ]);
        }
        // Bottom (outward −z): from starboard to port across.
        let (a, b) = (side(i, 0, 1.0), side(i + 1, 0, 1.0));
        for k in 0..n.across {
            let f0 = -1.0 + 2.0 * k as f64 / n.across as f64;
            let f1 = -1.0 + 2.0 * (k + 1) as f64 / n.across as f64;
            let at = |p: [f64; 3], f: f64| [p[0], p[1] * f, p[2]];
            push([at(a, f0), at(a, f1), at(b, f1), at(b, f0)]);
        }
    }
    Ok(PanelBody {
        panels,
        mirror_z: true,
    })
}

/// Whether a ship-frame point lies inside the double body of the hull (below the waterline,
/// or above it within its mirror image; for the grid: the flow is not sampled there).
pub fn inside_hull(hull: &HullParams, p_m: [f64; 3]) -> bool {
    let z = hull.draught_m - p_m[2].abs();
    if !(0.0..=hull.draught_m).contains(&z) {
        return false;
    }
    let x = p_m[0] + 0.5 * hull.length_m;
    p_m[1].abs() < hull.half_breadth_m(x, z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panel::dot;

    /// Volume by the divergence theorem, Σ (c·n) A / 3, and the closure Σ n A.
    fn volume_and_closure(body: &PanelBody) -> (f64, f64) {
        let mut v = 0.0;
        let mut s = [0.0f64; 3];
        for p in &body.panels {
            v += dot(p.centroid_m, p.normal) * p.area_m2 / 3.0;
            for k in 0..3 {
                s[k] += p.normal[k] * p.area_m2;
            }
        }
        (v, (s[0].powi(2) + s[1].powi(2) + s[2].powi(2)).sqrt())
    }

    #[test]
    fn the_sphere_is_closed_and_faces_out() {
        let body = sphere(1.0, [0.0; 3], 24, 48);
        let (v, closure) = volume_and_closure(&body);
        assert!(closure < 1e-9, "{closure}");
        assert!(
            (v / (4.0 / 3.0 * std::f64::consts::PI) - 1.0).abs() < 0.01,
            "{v}"
        );
    }

    #[test]
    fn the_wetted_hull_faces_out_and_holds_the_displacement() {
        let hull = HullParams::ice_class_cargo_120m();
        let body = wetted_hull(&hull, HullPanelling::default()).unwrap();
        // Open at the waterline: the divergence theorem with the missing lid (z = 0, where
        // c·n = 0) still gives the volume; the closure misses the lid's area, upward.
        let (v, _) = volume_and_closure(&body);
        let below: f64 = {
            // Displacement by strips of the construction geometry.
            let (nx, nz) = (2000, 200);
            let mut sum = 0.0;
            for i in 0..nx {
                let x = hull.length_m * (i as f64 + 0.5) / nx as f64;
                for k in 0..nz {
                    let z = hull.draught_m * (k as f64 + 0.5) / nz as f64;
                    sum += 2.0 * hull.half_breadth_m(x, z);
                }
            }
            sum * hull.length_m / nx as f64 * hull.draught_m / nz as f64
        };
        assert!((v / below - 1.0).abs() < 0.01, "{v} vs {below}");
        assert!(body.panels.iter().all(|p| p.centroid_m[2] < 0.0));
        assert!(inside_hull(&hull, [0.0, 0.0, -1.0]) && !inside_hull(&hull, [0.0, 11.0, -1.0]));
    }
}
