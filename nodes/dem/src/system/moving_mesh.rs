//! The hull as the DEM sees it: a rigid, kinematic triangle mesh, its panels and its triangle
//! grid, moved at a prescribed velocity.

use crate::broad_phase::TriangleGrid;
use crate::material::Material;
use crate::particles::Vec3;
use crate::vec3::{add, add_to, cross, dot, scale, sub};

/// A rigid, kinematic triangle mesh (the hull) moving at a prescribed velocity.
#[derive(Debug, Clone)]
pub struct MovingMesh {
    /// Triangles in the world frame, m.
    pub triangles: Vec<[Vec3; 3]>,
    /// Panel of each triangle.
    pub panel_of: Vec<u32>,
    /// Velocity, m/s.
    pub velocity_m_s: Vec3,
    /// Its material.
    pub material: Material,
    /// Panel ids and their (area-weighted) centroids, m, sorted by id.
    pub panels: Vec<(u32, Vec3)>,
    /// How far the mesh has moved since it was built, m.
    pub displacement_m: Vec3,
    /// The triangles binned in the mesh's own frame (the broad phase against the hull).
    grid: TriangleGrid,
}

impl MovingMesh {
    /// A mesh from triangles and their panels, moving at `velocity_m_s`.
    pub fn new(
        triangles: Vec<[Vec3; 3]>,
        panel_of: Vec<u32>,
        velocity_m_s: Vec3,
        material: Material,
    ) -> MovingMesh {
        let mut acc: std::collections::BTreeMap<u32, (f64, Vec3)> = Default::default();
        let mut mean_edge = 0.0;
        for (t, &p) in triangles.iter().zip(&panel_of) {
            let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
            let area = 0.5 * dot(n, n).sqrt();
            let c = scale(add(add(t[0], t[1]), t[2]), 1.0 / 3.0);
            let e = acc.entry(p).or_insert((0.0, [0.0; 3]));
            e.0 += area;
            add_to(&mut e.1, scale(c, area));
            mean_edge += (2.0 * area).sqrt();
        }
        mean_edge /= triangles.len().max(1) as f64;
        let panels = acc
            .into_iter()
            .map(|(id, (a, m))| (id, scale(m, 1.0 / a.max(1e-300))))
            .collect();
        let grid = TriangleGrid::new(&triangles, mean_edge);
        MovingMesh {
            triangles,
            panel_of,
            velocity_m_s,
            material,
            panels,
            displacement_m: [0.0; 3],
            grid,
        }
    }

    /// Moves the mesh by `d`, m.
    pub(super) fn translate(&mut self, d: Vec3) {
        for t in &mut self.triangles {
            for v in t.iter_mut() {
                add_to(v, d);
            }
        }
        for p in &mut self.panels {
            add_to(&mut p.1, d);
        }
        add_to(&mut self.displacement_m, d);
    }

    /// Appends to `out` the triangles whose grid cells a sphere at `center` of radius `r` (world
    /// frame) touches, sorted.
    pub fn candidates(&self, center: Vec3, r: f64, out: &mut Vec<u32>) {
        let c = sub(center, self.displacement_m);
        self.grid.query(
            [c[0] - r, c[1] - r, c[2] - r],
            [c[0] + r, c[1] + r, c[2] + r],
            out,
        );
    }
}
