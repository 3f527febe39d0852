//! The hull stage: the moving mesh, its sphere contacts (forces on the spheres, equal and
//! opposite loads on the hull's panels, the hull's work) and the panel loads of a step.

use super::Stepper;
use super::energy::{Energy, StepSums};
use crate::broad_phase::TriangleGrid;
use crate::material::Material;
use crate::particles::{Spheres, Vec3};
use crate::step_common::{SceneSettings, SphereMotion, rigid_contact, surface_law};
use crate::tangential::TangentialHistory;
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

/// Ice load on one hull panel during a step: force on the hull and its moment about the panel
/// centroid.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PanelLoad {
    /// Panel id.
    pub panel_id: u32,
    /// Number of contacts.
    pub contacts: u32,
    /// Force on the hull, N.
    pub force_n: Vec3,
    /// Moment about the panel centroid, N·m.
    pub moment_nm: Vec3,
}

/// The hull's near list is built with a margin of this many pair-list skins: the spheres may
/// have moved up to a skin between them (half a skin each, at the build and now), the rest is
/// the hull's travel before the list goes stale.
const HULL_MARGIN_SKINS: f64 = 2.0;

fn find(h: &[((u32, u32), TangentialHistory)], key: (u32, u32)) -> TangentialHistory {
    h.binary_search_by(|e| e.0.cmp(&key))
        .map(|i| h[i].1)
        .unwrap_or_default()
}

impl Stepper {
    /// The hull stage: the panel loads of the step made anew, the sphere–hull contacts of
    /// `mesh` (if any) as loads on the spheres and the panels, their histories kept for the
    /// next step; dissipation added to `sums`.
    pub(super) fn hull_forces(
        &mut self,
        s: &Spheres,
        mass: &[f64],
        mesh: Option<&MovingMesh>,
        settings: &SceneSettings,
        sums: &mut StepSums,
    ) {
        self.panel_loads.clear();
        self.next_mesh_history.clear();
        if let Some(m) = mesh {
            let (d, f) = self.mesh_forces(s, mass, m, settings, &mut sums.energy);
            sums.damping_j += d;
            sums.friction_j += f;
        }
        std::mem::swap(&mut self.mesh_history, &mut self.next_mesh_history);
    }

    /// Sphere–hull contacts: forces on the spheres, loads on the panels (equal and opposite),
    /// the hull's work booked. Each sphere of the hull's near list is tested against its
    /// candidate triangles (`hull_near`: the same contacts as testing every sphere against the
    /// triangles in the hull grid cells its box touches). Returns the energy dissipated by
    /// (damping, friction).
    fn mesh_forces(
        &mut self,
        s: &Spheres,
        mass: &[f64],
        m: &MovingMesh,
        settings: &SceneSettings,
        energy: &mut Energy,
    ) -> (f64, f64) {
        let mut loads: std::collections::BTreeMap<u32, PanelLoad> = Default::default();
        let mut nearby = std::mem::take(&mut self.nearby_triangles);
        let (mut damping_j, mut friction_j, mut work_j) = (0.0, 0.0, 0.0);
        let hull_law = surface_law(settings, &m.material, self.beta);
        // The spheres near the hull and the triangles each may touch (rebuilt when stale).
        let mut near = std::mem::take(&mut self.hull_near);
        let (rebuilds, bound_m) = (self.pair_list.rebuilds, self.pair_list.moved_bound_m());
        if self.hull_near_every_step || !near.is_valid(rebuilds, bound_m, s.len(), m) {
            let margin_m = if self.hull_near_every_step {
                0.0
            } else {
                HULL_MARGIN_SKINS * self.pair_list.skin_m()
            };
            near.build(s, m, margin_m, rebuilds, bound_m);
        }
        for (k, &i) in near.spheres.iter().enumerate() {
            let i = i as usize;
            let (c, r) = (s.position_m[i], s.radius_m[i]);
            let index = near.triangles_of(k);
            nearby.clear();
            nearby.extend(index.iter().map(|&k| m.triangles[k as usize]));
            self.mesh_contacts.clear();
            crate::mesh_contact::sphere_mesh_contacts(c, r, &nearby, &mut self.mesh_contacts);
            for contact in &self.mesh_contacts {
                let tri = index[contact.triangle];
                let key = (i as u32, tri);
                let mut hist = find(&self.mesh_history, key);
                let motion = SphereMotion {
                    radius_m: s.radius_m[i],
                    velocity_m_s: s.velocity_m_s[i],
                    angular_velocity_rad_s: s.angular_velocity_rad_s[i],
                };
                let c = rigid_contact(
                    &motion,
                    mass[i],
                    &hull_law,
                    contact.normal,
                    contact.overlap_m,
                    m.velocity_m_s,
                    &mut hist,
                    settings,
                );
                self.next_mesh_history.push((key, hist));
                let f_sphere = c.force_n;
                add_to(&mut self.force[i], f_sphere);
                add_to(&mut self.torque[i], c.torque_nm);
                energy.elastic += c.elastic_j;
                damping_j += c.damping_j;
                friction_j += c.friction_j;
                work_j += dot(f_sphere, m.velocity_m_s) * settings.dt_s;
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(contact.overlap_m / r);
                let panel = m.panel_of[tri as usize];
                let centroid = m
                    .panels
                    .binary_search_by(|p| p.0.cmp(&panel))
                    .map(|k| m.panels[k].1)
                    .unwrap_or(contact.point_m);
                let load = loads.entry(panel).or_insert(PanelLoad {
                    panel_id: panel,
                    ..Default::default()
                });
                let f_hull = scale(f_sphere, -1.0);
                load.contacts += 1;
                add_to(&mut load.force_n, f_hull);
                add_to(
                    &mut load.moment_nm,
                    cross(sub(contact.point_m, centroid), f_hull),
                );
            }
        }
        self.next_mesh_history.sort_by_key(|e| e.0);
        self.nearby_triangles = nearby;
        self.hull_near = near;
        self.panel_loads.extend(loads.into_values());
        self.ledger.hull_work_j += work_j;
        (damping_j, friction_j)
    }
}
