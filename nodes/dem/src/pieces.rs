//! Brash ice pieces as flat multi-sphere plates (the paper's composite pieces, §4.1): an
//! `nx × ny` grid of equal spheres of radius r = h/2 (h the ice thickness) at spacing r, so that
//! neighbours overlap by half and the plate's plan outline is close to a rounded rectangle of
//! (nx + 1) r × (ny + 1) r.
//!
//! Mass properties of such a plate are integrated exactly in the thickness direction: all
//! centres lie in one plane and all radii are equal, so over a plan point (x, y) the union spans
//! |z| ≤ max_i √(r² − d_i²). The remaining plan integral is done on a grid refined until two
//! successive resolutions agree within the stated tolerance; the same integral gives the plan
//! area (the piece's share of the concentration).

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::clump::{ClumpSphere, MassProperties};

/// One plate shape of the library.
#[derive(Debug, Clone)]
pub struct PlateShape {
    /// Spheres along x and y.
    pub nx: u32,
    /// Spheres along y.
    pub ny: u32,
    /// The spheres (construction frame, centred on the origin), m.
    pub spheres: Vec<ClumpSphere>,
    /// Mass properties per unit density.
    pub mass: MassProperties,
    /// Plan area of the union (its waterplane footprint), m².
    pub plan_area_m2: f64,
    /// Plan extent along x and y, (n + 1) r, m.
    pub extent_m: [f64; 2],
}

/// The spheres of an `nx × ny` plate of radius `r`, centred on the origin.
pub fn plate_spheres(nx: u32, ny: u32, r: f64) -> Vec<ClumpSphere> {
    let mut out = Vec::with_capacity((nx * ny) as usize);
    for j in 0..ny {
        for i in 0..nx {
            out.push(ClumpSphere {
                center_m: [
                    (i as f64 - 0.5 * (nx - 1) as f64) * r,
                    (j as f64 - 0.5 * (ny - 1) as f64) * r,
                    0.0,
                ],
                radius_m: r,
            });
        }
    }
    out
}

/// Plan-grid integration at `n` cells per unit r: (volume, first moments, second moments, plan
/// area) of the union of an `nx × ny` plate of spheres of radius r at spacing r, centred on the
/// origin. Over a plan point only the spheres of the nearest grid nodes can reach highest, so
/// each cell looks at 3 × 3 of them.
fn integrate_plate(nx: u32, ny: u32, r: f64, n: usize) -> (f64, Vector3<f64>, Matrix3<f64>, f64) {
    let half = [0.5 * (nx - 1) as f64 * r, 0.5 * (ny - 1) as f64 * r];
    let lo = [-half[0] - r, -half[1] - r];
    let h = r / n as f64;
    let (cx, cy) = (
        ((2.0 * half[0] + 2.0 * r) / h).ceil() as usize,
        ((2.0 * half[1] + 2.0 * r) / h).ceil() as usize,
    );
    let nearest = |p: f64, half: f64, count: u32| -> i64 {
        (((p + half) / r).round() as i64).clamp(0, count as i64 - 1)
    };
    let (mut v, mut m1, mut m2, mut area) = (0.0, Vector3::zeros(), Matrix3::zeros(), 0.0);
    for j in 0..cy {
        let y = lo[1] + (j as f64 + 0.5) * h;
        let gj = nearest(y, half[1], ny);
        for i in 0..cx {
            let x = lo[0] + (i as f64 + 0.5) * h;
            let gi = nearest(x, half[0], nx);
            let mut top2: f64 = 0.0;
            for b in (gj - 1).max(0)..=(gj + 1).min(ny as i64 - 1) {
                let sy = b as f64 * r - half[1];
                for a in (gi - 1).max(0)..=(gi + 1).min(nx as i64 - 1) {
                    let sx = a as f64 * r - half[0];
                    top2 = top2.max(r * r - (x - sx).powi(2) - (y - sy).powi(2));
                }
            }
            if top2 <= 0.0 {
                continue;
            }
            let t = top2.sqrt();
            let da = h * h;
            // Column |z| ≤ t: ∫dz = 2t, ∫z dz = 0, ∫z² dz = 2t³/3.
            let col = 2.0 * t * da;
            area += da;
            v += col;
            m1 += Vector3::new(x, y, 0.0) * col;
            m2[(0, 0)] += x * x * col;
            m2[(1, 1)] += y * y * col;
            m2[(0, 1)] += x * y * col;
            m2[(2, 2)] += 2.0 * t.powi(3) / 3.0 * da;
        }
    }
    m2[(1, 0)] = m2[(0, 1)];
    (v, m1, m2, area)
}

/// Mass properties and plan area of an `nx × ny` plate of spheres of radius `r` (see
/// [`plate_spheres`]), to `tolerance` (relative agreement of two successive plan resolutions;
/// at most 512 cells per r).
pub fn plate_mass_properties(nx: u32, ny: u32, r: f64, tolerance: f64) -> (MassProperties, f64) {
    let mut previous: Option<(f64, Matrix3<f64>, f64)> = None;
    let mut n = 16;
    loop {
        let (v, m1, m2, area) = integrate_plate(nx, ny, r, n);
        let centroid = m1 / v;
        let m2c = m2 - centroid * centroid.transpose() * v;
        let inertia = Matrix3::identity() * m2c.trace() - m2c;
        if let Some((pv, pi, pa)) = previous {
            let err = ((v - pv) / v)
                .abs()
                .max((inertia - pi).norm() / inertia.norm())
                .max(((area - pa) / area).abs());
            if err < tolerance || n >= 512 {
                return (
                    crate::clump::finish_properties(v, centroid, inertia, err),
                    area,
                );
            }
        }
        previous = Some((v, inertia, area));
        n *= 2;
    }
}

pub use brash_schemas::messages::{SPHERE_SHAPE, plate_counts, plate_shape_id};

/// A library of plate shapes for one ice thickness, each computed once.
#[derive(Debug, Clone, Default)]
pub struct PlateLibrary {
    /// Sphere radius (half the thickness), m.
    pub radius_m: f64,
    shapes: BTreeMap<u32, PlateShape>,
}

impl PlateLibrary {
    /// An empty library for ice of thickness `thickness_m`.
    pub fn new(thickness_m: f64) -> PlateLibrary {
        PlateLibrary {
            radius_m: 0.5 * thickness_m,
            ..Default::default()
        }
    }

    /// The shape id of an `nx × ny` plate (its mass properties computed on first use, to a
    /// relative tolerance of 1e-3).
    pub fn shape(&mut self, nx: u32, ny: u32) -> u32 {
        let id = plate_shape_id(nx, ny);
        let r = self.radius_m;
        self.shapes.entry(id).or_insert_with(|| {
            let spheres = plate_spheres(nx, ny, r);
            let (mass, plan_area_m2) = plate_mass_properties(nx, ny, r, 1e-3);
            PlateShape {
                nx,
                ny,
                spheres,
                mass,
                plan_area_m2,
                extent_m: [(nx + 1) as f64 * r, (ny + 1) as f64 * r],
            }
        });
        id
    }

    /// A shape by id (one made by [`PlateLibrary::shape`]).
    pub fn get(&self, shape_id: u32) -> &PlateShape {
        &self.shapes[&shape_id]
    }

    /// Number of distinct shapes made so far.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// True before any shape was made.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Spheres along one side of a plate of about `length_m` (at least 1).
    pub fn count_for(&self, length_m: f64) -> u32 {
        ((length_m / self.radius_m).round() as i64 - 1).max(1) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clump::mass_properties;

    #[test]
    fn one_sphere_plate_is_a_sphere() {
        let (p, area) = plate_mass_properties(1, 1, 0.5, 1e-5);
        let v = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
        assert!((p.volume_m3 / v - 1.0).abs() < 1e-4, "{}", p.volume_m3);
        let i = 0.4 * v * 0.25;
        for k in 0..3 {
            assert!(
                (p.principal_m5[k] / i - 1.0).abs() < 1e-4,
                "{:?}",
                p.principal_m5
            );
        }
        assert!((area / (std::f64::consts::PI * 0.25) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn a_plate_agrees_with_the_general_union_integrator() {
        let s = plate_spheres(3, 2, 0.35);
        let (p, _) = plate_mass_properties(3, 2, 0.35, 1e-5);
        let g = mass_properties(&s, 1e-3);
        assert!((p.volume_m3 / g.volume_m3 - 1.0).abs() < 3e-3);
        for k in 0..3 {
            assert!(
                (p.principal_m5[k] / g.principal_m5[k] - 1.0).abs() < 3e-3,
                "{:?} vs {:?}",
                p.principal_m5,
                g.principal_m5
            );
        }
    }
}
