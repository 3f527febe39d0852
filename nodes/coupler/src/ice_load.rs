//! The ice load on the hull (§4.3): per-panel contact loads from the DEM summed over the bow
//! high-pressure area and over the whole hull, with the resultant the paper synthesizes from
//! x, y and z, per-panel pressure, and the mean ice resistance of a run.

use std::collections::BTreeMap;

use brash_schemas::messages::{HullPanelLoad, IceLoad, PanelIceLoad};

use crate::jam::JamCheck;
use serde::{Deserialize, Serialize};

pub use brash_hull::{PanelGeometry, panel_geometry};

/// Which panels make the bow high-pressure area: listed by id, or every panel whose centroid
/// (hull frame: x from midship, z from the keel) lies in the given box.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct BowArea {
    /// Panel ids (takes precedence when not empty).
    #[serde(default)]
    pub panels: Vec<u32>,
    /// Smallest centroid x (hull frame), m.
    #[serde(default)]
    pub x_from_m: Option<f64>,
    /// Centroid z range (from the keel), m.
    #[serde(default)]
    pub z_range_m: Option<[f64; 2]>,
}

impl BowArea {
    /// The panel ids of the area for this hull.
    pub fn select(&self, geometry: &BTreeMap<u32, PanelGeometry>) -> Vec<u32> {
        if !self.panels.is_empty() {
            return self.panels.clone();
        }
        geometry
            .iter()
            .filter(|(_, g)| {
                self.x_from_m.is_none_or(|x| g.centroid_m[0] >= x)
                    && self
                        .z_range_m
                        .is_none_or(|[lo, hi]| (lo..=hi).contains(&g.centroid_m[2]))
            })
            .map(|(&id, _)| id)
            .collect()
    }
}

/// Sums panel loads into the ice load, and keeps the run's mean resistance.
#[derive(Debug, Clone)]
pub struct IceLoadSummer {
    bow: Vec<u32>,
    geometry: BTreeMap<u32, PanelGeometry>,
    resistance_sum_n: f64,
    samples: u64,
    /// Largest bow resultant so far, N.
    pub peak_bow_n: f64,
    jam: Option<JamCheck>,
    last_time_s: Option<f64>,
}

impl IceLoadSummer {
    /// For the bow area `bow` (sorted ids) of a hull with panel `geometry`.
    pub fn new(mut bow: Vec<u32>, geometry: BTreeMap<u32, PanelGeometry>) -> IceLoadSummer {
        bow.sort_unstable();
        IceLoadSummer {
            bow,
            geometry,
            resistance_sum_n: 0.0,
            samples: 0,
            peak_bow_n: 0.0,
            jam: None,
            last_time_s: None,
        }
    }

    /// Checks every sample for a jam ([`JamCheck`]): its flag goes onto the bow panels' loads.
    pub fn with_jam_check(mut self, check: JamCheck) -> IceLoadSummer {
        self.jam = Some(check);
        self
    }

    /// The jam check, if there is one.
    pub fn jam_check(&self) -> Option<&JamCheck> {
        self.jam.as_ref()
    }

    /// Bow panel ids.
    pub fn bow_panels(&self) -> &[u32] {
        &self.bow
    }

    /// The ice load of one message of panel loads (the interval ending at `time_s`), and the bow
    /// panels' loads (every bow panel, zero where nothing touched it, so that a consumer sees a
    /// fixed set), each carrying the sample's validity flags: the DEM's and the jam check's.
    pub fn sum(
        &mut self,
        time_s: f64,
        loads: &[HullPanelLoad],
        panels: &mut Vec<PanelIceLoad>,
    ) -> IceLoad {
        let mut bow = [0.0; 3];
        let mut hull = [0.0; 3];
        let mut moment = [0.0; 3];
        panels.clear();
        panels.extend(self.bow.iter().map(|&id| PanelIceLoad {
            panel_id: id,
            ..Default::default()
        }));
        for l in loads {
            let g = self.geometry.get(&l.panel_id).copied().unwrap_or_default();
            let c = g.centroid_m;
            let f = l.force_n;
            for k in 0..3 {
                hull[k] += f[k];
            }
            // Moment about the hull reference point: the panel moment plus c × F.
            let cf = [
                c[1] * f[2] - c[2] * f[1],
                c[2] * f[0] - c[0] * f[2],
                c[0] * f[1] - c[1] * f[0],
            ];
            for k in 0..3 {
                moment[k] += l.moment_nm[k] + cf[k];
            }
            if let Ok(k) = self.bow.binary_search(&l.panel_id) {
                for a in 0..3 {
                    bow[a] += f[a];
                }
                // Pressure: the force pressing on the panel (against its outward normal).
                let press = -(f[0] * g.normal[0] + f[1] * g.normal[1] + f[2] * g.normal[2]);
                panels[k] = PanelIceLoad {
                    panel_id: l.panel_id,
                    flags: 0,
                    force_n: f,
                    moment_nm: l.moment_nm,
                    pressure_pa: press.max(0.0) / g.area_m2.max(1e-300),
                };
            }
        }
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let mut flags = loads.iter().fold(0, |f, l| f | l.flags);
        let dt = self.last_time_s.map_or(0.0, |t0| time_s - t0);
        self.last_time_s = Some(time_s);
        if let Some(jam) = self.jam.as_mut() {
            flags |= jam.push(time_s, -hull[0], dt);
        }
        for p in panels.iter_mut() {
            p.flags = flags;
        }
        self.resistance_sum_n += -hull[0];
        self.samples += 1;
        let bow_resultant = norm(bow);
        self.peak_bow_n = self.peak_bow_n.max(bow_resultant);
        IceLoad {
            bow_force_n: bow,
            bow_resultant_n: bow_resultant,
            hull_force_n: hull,
            hull_resultant_n: norm(hull),
            hull_moment_nm: moment,
        }
    }

    /// Mean ice resistance (the hull force against the sailing direction, −F_x) so far, N.
    pub fn mean_resistance_n(&self) -> f64 {
        self.resistance_sum_n / self.samples.max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use brash_schemas::messages::HullTriangle;

    fn tri(panel: u32, x0: f64) -> HullTriangle {
        HullTriangle {
            panel_id: panel,
            reserved: 0,
            // A unit right triangle in the plane y = 1, outward normal +y.
            vertices_m: [[x0, 1.0, 0.0], [x0, 1.0, 1.0], [x0 + 1.0, 1.0, 0.0]],
        }
    }

    #[test]
    fn loads_are_summed_over_the_bow_and_the_hull_conserving_force_and_moment() {
        let geometry = panel_geometry(&[tri(0, 0.0), tri(1, 10.0)]);
        assert!((geometry[&0].area_m2 - 0.5).abs() < 1e-12);
        assert!((geometry[&0].normal[1] - 1.0).abs() < 1e-12);
        let bow = BowArea {
            x_from_m: Some(5.0),
            ..Default::default()
        }
        .select(&geometry);
        assert_eq!(bow, vec![1]);
        let mut s = IceLoadSummer::new(bow, geometry);
        let loads = [
            HullPanelLoad {
                panel_id: 0,
                contact_count: 1,
                flags: 0,
                reserved: 0,
                force_n: [-1.0, -2.0, 0.0],
                moment_nm: [0.0; 3],
            },
            HullPanelLoad {
                panel_id: 1,
                contact_count: 2,
                flags: 0,
                reserved: 0,
                force_n: [-3.0, -4.0, 12.0],
                moment_nm: [0.5, 0.0, 0.0],
            },
        ];
        let mut panels = Vec::new();
        let l = s.sum(0.005, &loads, &mut panels);
        assert_eq!(l.hull_force_n, [-4.0, -6.0, 12.0]);
        assert_eq!(l.bow_force_n, [-3.0, -4.0, 12.0]);
        assert!((l.bow_resultant_n - 13.0).abs() < 1e-12);
        // Pressure on the bow panel: 4 N pressing against +y over 0.5 m².
        assert_eq!(panels.len(), 1);
        assert!((panels[0].pressure_pa - 8.0).abs() < 1e-12);
        // Moment about the origin: Σ c × F + panel moments, against a direct sum.
        let c1 = [10.0 + 1.0 / 3.0, 1.0, 1.0 / 3.0];
        let mx = 0.5 + (c1[1] * 12.0 - c1[2] * -4.0) + (1.0 / 3.0 * 2.0 * 0.0 - 1.0 / 3.0 * -2.0);
        assert!(
            (l.hull_moment_nm[0] - mx).abs() < 1e-12,
            "{:?}",
            l.hull_moment_nm
        );
        assert!((s.mean_resistance_n() - 4.0).abs() < 1e-12);
    }
}
