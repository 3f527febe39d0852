//! The hull stage: the moving mesh's sphere contacts (forces on the spheres, equal and
//! opposite loads on the hull's panels, the hull's work) and the panel loads of a step.

use super::Stepper;
use super::energy::{Energy, StepSums};
use super::hull_near::HullNearList;
use super::moving_mesh::MovingMesh;
use crate::hertz_mindlin::ContactLaw;
use crate::particles::{Spheres, Vec3};
use crate::step_common::{RigidContact, SceneSettings, SphereMotion, rigid_contact, surface_law};
use crate::tangential::TangentialHistory;
use crate::team::Team;
use crate::vec3::{add_to, cross, dot, scale, sub};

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

/// Spheres of the hull's near list per work item on the team (the paper's ship has about
/// 2 000 listed once it is in the ice).
const HULL_CHUNK: usize = 128;

/// One sphere–hull contact found on the team: what is applied to the sphere, the panel and the
/// ledger afterwards, in the near list's order.
#[derive(Debug, Clone, Copy)]
struct HullHit {
    /// (sphere, triangle).
    key: (u32, u32),
    /// Contact point on the triangle, m.
    point_m: Vec3,
    /// Overlap over the sphere's radius.
    overlap_ratio: f64,
    /// The contact's force on the sphere, torque and energies.
    force: RigidContact,
    /// Its tangential history after the step.
    history: TangentialHistory,
}

/// A chunk's buffers: its hits and the scratch of its contact search.
#[derive(Debug, Default)]
pub(super) struct HullScratch {
    hits: Vec<HullHit>,
    nearby: Vec<[Vec3; 3]>,
    contacts: Vec<crate::mesh_contact::MeshContact>,
}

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
        team: &Team,
    ) {
        self.panel_loads.clear();
        self.next_mesh_history.clear();
        if let Some(m) = mesh {
            let (d, f) = self.mesh_forces(s, mass, m, settings, &mut sums.energy, team);
            sums.damping_j += d;
            sums.friction_j += f;
        }
        std::mem::swap(&mut self.mesh_history, &mut self.next_mesh_history);
    }

    /// Sphere–hull contacts: forces on the spheres, loads on the panels (equal and opposite),
    /// the hull's work booked. Each sphere of the hull's near list is tested against its
    /// candidate triangles (`hull_near`: the same contacts as testing every sphere against the
    /// triangles in the hull grid cells its box touches). The contacts are found and their
    /// forces computed on the team, in fixed chunks of the near list, then applied here one
    /// after the other in the list's order: the same sums, in the same order, as one pass.
    /// Returns the energy dissipated by (damping, friction).
    fn mesh_forces(
        &mut self,
        s: &Spheres,
        mass: &[f64],
        m: &MovingMesh,
        settings: &SceneSettings,
        energy: &mut Energy,
        team: &Team,
    ) -> (f64, f64) {
        let mut loads: std::collections::BTreeMap<u32, PanelLoad> = Default::default();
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
            near.build(s, m, margin_m, (rebuilds, bound_m), team);
        }
        let done = self.find_hull_hits(s, mass, m, &near, &hull_law, settings, team);
        for scratch in &done {
            for hit in &scratch.hits {
                let (i, tri) = (hit.key.0 as usize, hit.key.1);
                let c = &hit.force;
                self.next_mesh_history.push((hit.key, hit.history));
                let f_sphere = c.force_n;
                add_to(&mut self.force[i], f_sphere);
                add_to(&mut self.torque[i], c.torque_nm);
                energy.elastic += c.elastic_j;
                damping_j += c.damping_j;
                friction_j += c.friction_j;
                work_j += dot(f_sphere, m.velocity_m_s) * settings.dt_s;
                energy.max_overlap_ratio = energy.max_overlap_ratio.max(hit.overlap_ratio);
                let panel = m.panel_of[tri as usize];
                let centroid = m
                    .panels
                    .binary_search_by(|p| p.0.cmp(&panel))
                    .map(|k| m.panels[k].1)
                    .unwrap_or(hit.point_m);
                let load = loads.entry(panel).or_insert(PanelLoad {
                    panel_id: panel,
                    ..Default::default()
                });
                let f_hull = scale(f_sphere, -1.0);
                load.contacts += 1;
                add_to(&mut load.force_n, f_hull);
                add_to(
                    &mut load.moment_nm,
                    cross(sub(hit.point_m, centroid), f_hull),
                );
            }
        }
        self.hull_scratch
            .resize_with(self.hull_scratch.len().max(done.len()), Default::default);
        for (c, scratch) in done.into_iter().enumerate() {
            self.hull_scratch[c] = scratch;
        }
        self.next_mesh_history.sort_by_key(|e| e.0);
        self.hull_near = near;
        self.panel_loads.extend(loads.into_values());
        self.ledger.hull_work_j += work_j;
        (damping_j, friction_j)
    }

    /// The hull stage's search: the contacts of the near list's spheres with their candidate
    /// triangles and each contact's force and new history, in fixed chunks of [`HULL_CHUNK`]
    /// spheres on the team (each chunk's scratch kept between steps); the chunks in list order.
    #[allow(clippy::too_many_arguments)]
    fn find_hull_hits(
        &mut self,
        s: &Spheres,
        mass: &[f64],
        m: &MovingMesh,
        near: &HullNearList,
        hull_law: &ContactLaw,
        settings: &SceneSettings,
        team: &Team,
    ) -> Vec<HullScratch> {
        // Fixed chunks of the near list, each with its own scratch (kept between steps).
        let listed = near.spheres.len();
        let mut work = Vec::with_capacity(listed.div_ceil(HULL_CHUNK));
        for (c, start) in (0..listed).step_by(HULL_CHUNK).enumerate() {
            let mut scratch = self
                .hull_scratch
                .get_mut(c)
                .map(std::mem::take)
                .unwrap_or_default();
            scratch.hits.clear();
            work.push((start..(start + HULL_CHUNK).min(listed), scratch));
        }
        let history = &self.mesh_history;
        team.run_queue(work, |(range, mut scratch)| {
            let HullScratch {
                hits,
                nearby,
                contacts,
            } = &mut scratch;
            for k in range {
                let i = near.spheres[k] as usize;
                let (c, r) = (s.position_m[i], s.radius_m[i]);
                let index = near.triangles_of(k);
                nearby.clear();
                nearby.extend(index.iter().map(|&t| m.triangles[t as usize]));
                contacts.clear();
                crate::mesh_contact::sphere_mesh_contacts(c, r, nearby, contacts);
                for contact in contacts.iter() {
                    let tri = index[contact.triangle];
                    let key = (i as u32, tri);
                    let mut hist = find(history, key);
                    let motion = SphereMotion {
                        radius_m: s.radius_m[i],
                        velocity_m_s: s.velocity_m_s[i],
                        angular_velocity_rad_s: s.angular_velocity_rad_s[i],
                    };
                    let force = rigid_contact(
                        &motion,
                        mass[i],
                        hull_law,
                        contact.normal,
                        contact.overlap_m,
                        m.velocity_m_s,
                        &mut hist,
                        settings,
                    );
                    hits.push(HullHit {
                        key,
                        point_m: contact.point_m,
                        overlap_ratio: contact.overlap_m / r,
                        force,
                        history: hist,
                    });
                }
            }
            scratch
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::test_settings;

    /// A wavy strip of 2 × 200 triangles along x (z = 0.1 sin x), 8 panels, moving at 3 m/s.
    fn mesh() -> MovingMesh {
        let z = |x: f64| 0.1 * x.sin();
        let mut triangles = Vec::new();
        let mut panel_of = Vec::new();
        for k in 0..200 {
            let (x0, x1) = (0.25 * k as f64, 0.25 * (k + 1) as f64);
            let (a, b) = ([x0, -1.0, z(x0)], [x1, -1.0, z(x1)]);
            let (c, d) = ([x1, 1.0, z(x1)], [x0, 1.0, z(x0)]);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
            panel_of.extend([(k / 25) as u32; 2]);
        }
        let m = test_settings().material;
        MovingMesh::new(triangles, panel_of, [3.0, 0.0, 0.0], m)
    }

    #[test]
    fn the_hull_stage_on_the_team_gives_the_bits_of_one_thread() {
        // 1 200 spheres over the strip — above, touching it on faces and edges, some touching
        // two triangles — moving and turning: more than HULL_CHUNK spheres near the hull, so
        // the contacts are found in several chunks. Two steps (the second with the first's
        // tangential histories) on teams of 1, 2 and 3: the same forces, torques, panel loads,
        // histories and energies, bit for bit.
        let settings = test_settings();
        let mut spheres = Spheres::default();
        for i in 0..1200 {
            let x = 0.04 * i as f64 + 0.013;
            let y = -0.8 + 1.6 * ((i * 7919) % 1000) as f64 / 1000.0;
            let lift = 0.05 * ((i * 31) % 11) as f64;
            spheres.push([x, y, 0.1 * x.sin() + lift], 0.2);
            spheres.velocity_m_s[i] = [-0.5, 0.01 * (i % 9) as f64, -0.2];
            spheres.angular_velocity_rad_s[i] = [0.0, 0.3, 0.1 * (i % 5) as f64];
        }
        let mass = vec![30.0; spheres.len()];
        let run = |threads: usize| {
            let team = Team::new(threads);
            let mut stepper = Stepper::new(&settings);
            stepper.hull_search_every_step_for_tests(true);
            stepper.force = vec![[0.0; 3]; spheres.len()];
            stepper.torque = vec![[0.0; 3]; spheres.len()];
            let mut sums = StepSums::default();
            let mut loads = Vec::new();
            for _ in 0..2 {
                stepper.hull_forces(&spheres, &mass, Some(&mesh()), &settings, &mut sums, &team);
                loads.push(stepper.panel_loads.clone());
            }
            let s = (
                sums.damping_j.to_bits(),
                sums.friction_j.to_bits(),
                sums.energy.elastic.to_bits(),
                sums.energy.max_overlap_ratio.to_bits(),
            );
            let histories: Vec<_> = stepper.mesh_history.iter().map(|e| (e.0, e.1)).collect();
            (
                stepper.force,
                stepper.torque,
                loads,
                histories,
                s,
                stepper.ledger.hull_work_j.to_bits(),
            )
        };
        let one = run(1);
        assert!(
            one.3.len() > 2 * HULL_CHUNK,
            "{} contacts: fewer than two chunks' worth",
            one.3.len()
        );
        assert!(
            one.2[1].len() == 8,
            "not every panel loaded: {:?}",
            one.2[1]
        );
        for threads in [2, 3] {
            let other = run(threads);
            assert!(other.0 == one.0, "{threads} threads: sphere forces differ");
            assert!(other.1 == one.1, "{threads} threads: sphere torques differ");
            assert!(other.2 == one.2, "{threads} threads: panel loads differ");
            assert!(other.3 == one.3, "{threads} threads: histories differ");
            assert_eq!(other.4, one.4, "{threads} threads: energies differ");
            assert_eq!(other.5, one.5, "{threads} threads: hull work differs");
        }
    }
}
