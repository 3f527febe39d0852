//! Rigid multi-sphere clumps (the paper's composite brash ice pieces, §4.1): mass properties of a
//! union of possibly overlapping spheres, and torque-free rotational dynamics.
//!
//! Overlaps are not counted twice: volume, centroid and inertia tensor are integrated over the
//! union on a grid of the bounding box, each cell split further where it straddles a sphere
//! surface, refined until two successive resolutions agree within the stated tolerance. A clump
//! whose spheres do not overlap gets the exact sum of spheres with the parallel-axis theorem.

use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};

/// One sphere of a clump, in the clump's construction frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpSphere {
    /// Centre, m.
    pub center_m: [f64; 3],
    /// Radius, m.
    pub radius_m: f64,
}

/// Mass properties per unit density (multiply by ρ): volume, centroid, inertia about the centroid.
#[derive(Debug, Clone, PartialEq)]
pub struct MassProperties {
    /// Volume, m³.
    pub volume_m3: f64,
    /// Centroid in the construction frame, m.
    pub centroid_m: Vector3<f64>,
    /// Inertia tensor about the centroid per unit density, m⁵.
    pub inertia_m5: Matrix3<f64>,
    /// Principal moments per unit density (ascending), m⁵.
    pub principal_m5: Vector3<f64>,
    /// Principal axes (columns), in the construction frame.
    pub principal_axes: Matrix3<f64>,
    /// Estimated relative error of the integration (0 when exact).
    pub relative_error: f64,
}

fn sphere_inertia_about(c: Vector3<f64>, r: f64, about: Vector3<f64>) -> Matrix3<f64> {
    let v = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let d = c - about;
    Matrix3::identity() * (0.4 * v * r * r)
        + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * v
}

fn overlapping(spheres: &[ClumpSphere]) -> bool {
    for (i, a) in spheres.iter().enumerate() {
        for b in &spheres[i + 1..] {
            let d = Vector3::from(a.center_m) - Vector3::from(b.center_m);
            if d.norm() < a.radius_m + b.radius_m {
                return true;
            }
        }
    }
    false
}

pub(crate) fn finish_properties(
    volume: f64,
    centroid: Vector3<f64>,
    inertia: Matrix3<f64>,
    relative_error: f64,
) -> MassProperties {
    let eig = SymmetricEigen::new(inertia);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let principal = Vector3::new(
        eig.eigenvalues[order[0]],
        eig.eigenvalues[order[1]],
        eig.eigenvalues[order[2]],
    );
    let axes = Matrix3::from_columns(&[
        eig.eigenvectors.column(order[0]).into_owned(),
        eig.eigenvectors.column(order[1]).into_owned(),
        eig.eigenvectors.column(order[2]).into_owned(),
    ]);
    MassProperties {
        volume_m3: volume,
        centroid_m: centroid,
        inertia_m5: inertia,
        principal_m5: principal,
        principal_axes: axes,
        relative_error,
    }
}

/// Grid integration of (volume, first moments, second moments) over the union at `n` cells per
/// axis, with each boundary cell sampled on a finer `sub`³ lattice.
fn integrate(
    spheres: &[ClumpSphere],
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    n: usize,
    sub: usize,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let h = (hi - lo) / n as f64;
    let inside = |p: Vector3<f64>| {
        spheres
            .iter()
            .any(|s| (p - Vector3::from(s.center_m)).norm_squared() <= s.radius_m * s.radius_m)
    };
    let half_diag = 0.5 * h.norm();
    let (mut v, mut m1, mut m2) = (0.0, Vector3::zeros(), Matrix3::zeros());
    let cell_volume = h.x * h.y * h.z;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = lo
                    + Vector3::new(
                        (i as f64 + 0.5) * h.x,
                        (j as f64 + 0.5) * h.y,
                        (k as f64 + 0.5) * h.z,
                    );
                // Classify the cell: fully inside one sphere, fully outside all, or on a surface.
                let mut full = false;
                let mut near = false;
                for s in spheres {
                    let d = (c - Vector3::from(s.center_m)).norm();
                    if d + half_diag <= s.radius_m {
                        full = true;
                        break;
                    }
                    if d - half_diag <= s.radius_m {
                        near = true;
                    }
                }
                if full {
                    // Exact moments of a box cell.
                    v += cell_volume;
                    m1 += c * cell_volume;
                    let box_self =
                        Matrix3::from_diagonal(&Vector3::new(h.x * h.x, h.y * h.y, h.z * h.z))
                            * (cell_volume / 12.0);
                    m2 += c * c.transpose() * cell_volume + box_self;
                } else if near {
                    let hs = h / sub as f64;
                    let dv = hs.x * hs.y * hs.z;
                    for a in 0..sub {
                        for b in 0..sub {
                            for d in 0..sub {
                                let p = c - h * 0.5
                                    + Vector3::new(
                                        (a as f64 + 0.5) * hs.x,
                                        (b as f64 + 0.5) * hs.y,
                                        (d as f64 + 0.5) * hs.z,
                                    );
                                if inside(p) {
                                    v += dv;
                                    m1 += p * dv;
                                    m2 += p * p.transpose() * dv;
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    (v, m1, m2)
}

/// Mass properties of a clump; `tolerance` is the relative agreement asked of two successive
/// grid resolutions for overlapping spheres (e.g. 1e-3).
pub fn mass_properties(spheres: &[ClumpSphere], tolerance: f64) -> MassProperties {
    assert!(!spheres.is_empty(), "a clump needs at least one sphere");
    if !overlapping(spheres) {
        let mut volume = 0.0;
        let mut first = Vector3::zeros();
        for s in spheres {
            let v = 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3);
            volume += v;
            first += Vector3::from(s.center_m) * v;
        }
        let centroid = first / volume;
        let inertia = spheres
            .iter()
            .map(|s| sphere_inertia_about(Vector3::from(s.center_m), s.radius_m, centroid))
            .sum();
        return finish_properties(volume, centroid, inertia, 0.0);
    }
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for s in spheres {
        let c = Vector3::from(s.center_m);
        lo = lo.inf(&(c - Vector3::repeat(s.radius_m)));
        hi = hi.sup(&(c + Vector3::repeat(s.radius_m)));
    }
    let mut previous: Option<(f64, Vector3<f64>, Matrix3<f64>)> = None;
    let mut n = 16;
    loop {
        let (v, m1, m2) = integrate(spheres, lo, hi, n, 8);
        let centroid = m1 / v;
        // Second moments about the centroid, then the inertia tensor tr(M)I − M.
        let m2c = m2 - centroid * centroid.transpose() * v;
        let inertia = Matrix3::identity() * m2c.trace() - m2c;
        if let Some((pv, _, pi)) = previous {
            let err = ((v - pv) / v)
                .abs()
                .max((inertia - pi).norm() / inertia.norm());
            if err < tolerance || n >= 256 {
                return finish_properties(v, centroid, inertia, err);
            }
        }
        previous = Some((v, centroid, inertia));
        n *= 2;
    }
}

/// Torque-free rotation of a rigid body: orientation and body-frame angular velocity, advanced by
/// splitting the Euler equations into exact rotations about the principal axes
/// (Dullweber, Leimkuhler & McLachlan 1997): symplectic, so energy and angular momentum do not
/// drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeRotor {
    /// Body-to-world orientation.
    pub orientation: UnitQuaternion<f64>,
    /// Body-frame angular momentum (principal axes), kg m²/s.
    pub body_momentum: Vector3<f64>,
    /// Principal moments of inertia, kg m².
    pub inertia: Vector3<f64>,
}

impl FreeRotor {
    /// Kinetic energy Σ L_i²/(2 I_i), J.
    pub fn energy_j(&self) -> f64 {
        (0..3)
            .map(|i| self.body_momentum[i].powi(2) / (2.0 * self.inertia[i]))
            .sum()
    }

    /// Angular momentum in the world frame, kg m²/s.
    pub fn world_momentum(&self) -> Vector3<f64> {
        self.orientation * self.body_momentum
    }

    /// Rotation about body axis `axis` for time `t`: L turns the opposite way in the body frame
    /// and the orientation turns with it.
    fn rotate_about(&mut self, axis: usize, t: f64) {
        let omega = self.body_momentum[axis] / self.inertia[axis];
        let angle = omega * t;
        let mut unit = Vector3::zeros();
        unit[axis] = 1.0;
        let r = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(unit), angle);
        self.body_momentum = r.inverse() * self.body_momentum;
        self.orientation *= r;
    }

    /// One step of length `dt_s` (symmetric splitting x/2, y/2, z, y/2, x/2).
    pub fn step(&mut self, dt_s: f64) {
        self.rotate_about(0, 0.5 * dt_s);
        self.rotate_about(1, 0.5 * dt_s);
        self.rotate_about(2, dt_s);
        self.rotate_about(1, 0.5 * dt_s);
        self.rotate_about(0, 0.5 * dt_s);
    }
}
