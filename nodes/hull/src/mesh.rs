//! The closed triangle mesh of a hull, grouped into panels.

use brash_schemas::messages::HullTriangle;

use crate::{HullError, HullParams};

/// A hull panel: a patch of the surface whose ice loads are summed together.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel id (the `panel_id` of its triangles).
    pub id: u32,
    /// 0 port side, 1 starboard side, 2 bottom, 3 deck.
    pub surface: u8,
    /// Area, m².
    pub area_m2: f64,
    /// Area-weighted centroid (hull frame), m.
    pub centroid_m: [f64; 3],
    /// Area-weighted outward unit normal.
    pub normal: [f64; 3],
}

/// A closed triangle mesh of the hull in the hull frame, with its panels.
#[derive(Debug, Clone)]
pub struct HullMesh {
    /// Triangles, outward normals (counter-clockwise seen from outside).
    pub triangles: Vec<HullTriangle>,
    /// Panels.
    pub panels: Vec<Panel>,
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

impl HullMesh {
    /// Enclosed volume by the divergence theorem, m³ (positive for outward triangles).
    pub fn volume_m3(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.vertices_m;
                let n = cross(b, c);
                (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) / 6.0
            })
            .sum()
    }

    /// Total surface area, m².
    pub fn area_m2(&self) -> f64 {
        self.triangles.iter().map(triangle_area).sum()
    }
}

fn triangle_area(t: &HullTriangle) -> f64 {
    let [a, b, c] = t.vertices_m;
    let n = cross(sub(b, a), sub(c, a));
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

impl HullParams {
    /// Meshes the hull with `stations` intervals along its length and `levels` intervals over
    /// its depth, grouping every `panel_stations` × `panel_levels` cells into one panel.
    pub fn mesh(
        &self,
        stations: usize,
        levels: usize,
        panel_stations: usize,
        panel_levels: usize,
    ) -> Result<HullMesh, HullError> {
        self.validate()?;
        if stations < 4 || levels < 2 || panel_stations == 0 || panel_levels == 0 {
            return Err(HullError(format!(
                "mesh needs stations >= 4, levels >= 2 and panels of at least one cell (got {stations}, {levels}, {panel_stations}, {panel_levels})"
            )));
        }
        let x0 = 0.5 * self.length_m;
        // Side vertex (i, j) of side `sign` (+1 port, −1 starboard), in the hull frame.
        let vertex = |i: usize, j: usize, sign: f64| -> [f64; 3] {
            let z = self.depth_m * j as f64 / levels as f64;
            let x = self.stem_x_m(z) * i as f64 / stations as f64;
            [x - x0, sign * self.half_breadth_m(x, z), z]
        };
        let bands_x = stations.div_ceil(panel_stations);
        let bands_z = levels.div_ceil(panel_levels);
        let panel_of = |surface: u32, i: usize, j: usize| -> u32 {
            let base = surface * (bands_x * bands_z) as u32;
            base + ((i / panel_stations) * bands_z + j / panel_levels) as u32
        };
        let mut triangles = Vec::new();
        let mut push = |panel_id: u32, a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
            let t = HullTriangle {
                panel_id,
                reserved: 0,
                vertices_m: [a, b, c],
            };
            if triangle_area(&t) > 1e-12 {
                triangles.push(t);
            }
        };
        for i in 0..stations {
            for j in 0..levels {
                for (surface, sign) in [(0u32, 1.0), (1u32, -1.0)] {
                    let (a, b, c, d) = (
                        vertex(i, j, sign),
                        vertex(i + 1, j, sign),
                        vertex(i + 1, j + 1, sign),
                        vertex(i, j + 1, sign),
                    );
                    let id = panel_of(surface, i, j);
                    if sign > 0.0 {
                        push(id, a, c, b);
                        push(id, a, d, c);
                    } else {
                        push(id, a, b, c);
                        push(id, a, c, d);
                    }
                }
            }
            // Bottom (z = 0, outward −z) and deck (z = D, outward +z).
            for (surface, j) in [(2u32, 0usize), (3u32, levels)] {
                let (p0, p1) = (vertex(i, j, 1.0), vertex(i + 1, j, 1.0));
                let (s0, s1) = (vertex(i, j, -1.0), vertex(i + 1, j, -1.0));
                let id = panel_of(surface, i, 0);
                if surface == 2 {
                    push(id, p0, p1, s0);
                    push(id, p1, s1, s0);
                } else {
                    push(id, p0, s0, p1);
                    push(id, p1, s0, s1);
                }
            }
        }
        let panels = panels_of(&triangles, (bands_x * bands_z) as u32);
        Ok(HullMesh { triangles, panels })
    }
}

/// Geometry of one hull panel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PanelGeometry {
    /// Area, m².
    pub area_m2: f64,
    /// Area-weighted centroid (hull frame), m.
    pub centroid_m: [f64; 3],
    /// Area-weighted outward unit normal.
    pub normal: [f64; 3],
}

/// The geometry of every panel of a set of hull triangles (e.g. a received `hull_mesh`), by id.
pub fn panel_geometry(
    triangles: &[HullTriangle],
) -> std::collections::BTreeMap<u32, PanelGeometry> {
    let mut by_id: std::collections::BTreeMap<u32, (f64, [f64; 3], [f64; 3])> = Default::default();
    for t in triangles {
        let [a, b, c] = t.vertices_m;
        let n = cross(sub(b, a), sub(c, a));
        let area = triangle_area(t);
        let e = by_id.entry(t.panel_id).or_insert((0.0, [0.0; 3], [0.0; 3]));
        e.0 += area;
        for k in 0..3 {
            e.1[k] += (a[k] + b[k] + c[k]) / 3.0 * area;
            e.2[k] += 0.5 * n[k];
        }
    }
    by_id
        .into_iter()
        .map(|(id, (area, moment, normal))| {
            let len = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2])
                .sqrt()
                .max(1e-300);
            (
                id,
                PanelGeometry {
                    area_m2: area,
                    centroid_m: moment.map(|m| m / area.max(1e-300)),
                    normal: normal.map(|n| n / len),
                },
            )
        })
        .collect()
}

fn panels_of(triangles: &[HullTriangle], per_surface: u32) -> Vec<Panel> {
    panel_geometry(triangles)
        .into_iter()
        .map(|(id, g)| Panel {
            id,
            surface: (id / per_surface) as u8,
            area_m2: g.area_m2,
            centroid_m: g.centroid_m,
            normal: g.normal,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn ship() -> HullParams {
        HullParams::ice_class_cargo_120m()
    }

    /// ∫∫ 2 y(x, z) dx dz from the keel up to `top`, by a fine midpoint rule.
    fn volume_below(h: &HullParams, top: f64) -> f64 {
        let (nx, nz) = (4000, 400);
        let mut v = 0.0;
        for j in 0..nz {
            let z = (j as f64 + 0.5) * top / nz as f64;
            let xe = h.stem_x_m(z);
            for i in 0..nx {
                let x = (i as f64 + 0.5) * xe / nx as f64;
                v += 2.0 * h.half_breadth_m(x, z) * (xe / nx as f64) * (top / nz as f64);
            }
        }
        v
    }

    #[test]
    fn the_waterline_meets_the_stem_at_the_entrance_angle_and_the_stem_has_its_rake() {
        let h = ship();
        let t = h.draught_m;
        assert_eq!(h.half_breadth_m(60.0, t), 10.0);
        assert!(h.half_breadth_m(h.length_m, t).abs() < 1e-12);
        let dx = 1e-4;
        let slope = (h.half_breadth_m(h.length_m - dx, t) - h.half_breadth_m(h.length_m, t)) / dx;
        assert!(
            (slope.atan().to_degrees() - 30.0).abs() < 0.05,
            "{}",
            slope.atan().to_degrees()
        );
        // The stem line: tan φ = Δz/Δx between keel and waterline.
        let run = h.stem_x_m(t) - h.stem_x_m(0.0);
        assert!(((t / run).atan().to_degrees() - 30.0).abs() < 1e-9);
    }

    #[test]
    fn the_mesh_is_closed_with_outward_normals() {
        let mesh = ship().mesh(120, 20, 6, 5).unwrap();
        let key = |p: [f64; 3]| {
            [
                (p[0] * 1e6).round() as i64,
                (p[1] * 1e6).round() as i64,
                (p[2] * 1e6).round() as i64,
            ]
        };
        let mut edges: HashMap<([i64; 3], [i64; 3]), i32> = HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (key(t.vertices_m[k]), key(t.vertices_m[(k + 1) % 3]));
                // Directed edges of a closed, consistently oriented mesh cancel in pairs.
                *edges.entry((a, b)).or_default() += 1;
                *edges.entry((b, a)).or_default() -= 1;
            }
        }
        let open: Vec<_> = edges.iter().filter(|(_, n)| **n != 0).collect();
        assert!(
            open.is_empty(),
            "{} unmatched edges, e.g. {:?}",
            open.len(),
            open.first()
        );
        assert!(mesh.volume_m3() > 0.0);
        for p in mesh.panels.iter().filter(|p| p.surface == 0) {
            assert!(
                p.normal[1] > 0.0,
                "port panel {} faces {:?}",
                p.id,
                p.normal
            );
        }
    }

    #[test]
    fn the_mesh_volume_converges_to_the_volume_of_the_surface() {
        let h = ship();
        let exact = volume_below(&h, h.depth_m);
        let coarse = h.mesh(60, 10, 6, 5).unwrap().volume_m3();
        let fine = h.mesh(240, 40, 6, 5).unwrap().volume_m3();
        assert!(((fine - exact) / exact).abs() < 0.005, "{fine} vs {exact}");
        assert!(
            (fine - exact).abs() < (coarse - exact).abs(),
            "refinement does not converge"
        );
        // Block coefficient below the waterline, a plausible 0.55–0.9 for a cargo ship.
        let below = volume_below(&h, h.draught_m);
        let cb = below / (h.length_m * h.breadth_m * h.draught_m);
        assert!(cb > 0.55 && cb < 0.9, "C_B = {cb}");
    }

    #[test]
    fn panels_cover_the_surface() {
        let mesh = ship().mesh(120, 20, 6, 5).unwrap();
        let total: f64 = mesh.panels.iter().map(|p| p.area_m2).sum();
        assert!((total / mesh.area_m2() - 1.0).abs() < 1e-12);
        assert!(
            mesh.triangles
                .iter()
                .all(|t| mesh.panels.iter().any(|p| p.id == t.panel_id))
        );
    }

    #[test]
    fn impossible_hulls_are_refused_naming_the_key() {
        let e = HullParams {
            draught_m: 12.0,
            ..ship()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("draught_m = 12 must be below depth_m = 10"),
            "{e}"
        );
        let e = HullParams {
            entrance_half_angle_deg: 5.0,
            ..ship()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("entrance_half_angle_deg = 5 is too fine"), "{e}");
        assert!(HullParams::hsva_panamax_bulker(30.66).validate().is_ok());
    }
}
