//! A flat source panel of constant strength (Hess & Smith 1967): the velocity it induces
//! anywhere, exactly near the panel and as a point source far from it.
//!
//! Convention: a source density σ (m/s, volume flux per unit area) on the panel S has the
//! potential φ(p) = −σ/(4π) ∫_S dS/|p − q| and the velocity V = σ/(4π) ∫_S (p − q)/|p − q|³ dS,
//! pointing away from the panel. In the panel's frame (e₁, e₂ in the plane, n its unit normal,
//! corners counter-clockwise seen from +n) the in-plane components are sums of logarithms over
//! the edges and the normal component is σ Ω/(4π), Ω the signed solid angle the panel subtends
//! at p (van Oosterom & Strackee 1983), so that V·n → ±σ/2 on either face.

#![allow(clippy::needless_range_loop)] // vector components and θ nodes indexed together

use std::f64::consts::PI;

/// Beyond this many panel diameters from its centroid a panel acts as a point source of flux
/// σ A (relative error of its velocity there below 1e-3, tested).
pub const FAR_FIELD_DIAMETERS: f64 = 8.0;

/// Between this many diameters and [`FAR_FIELD_DIAMETERS`] a panel acts as point sources at
/// its Gauss points (2 × 2 on a quadrilateral, 3 on a triangle; relative error below 1e-3 at
/// the switch, tested), closer it is integrated exactly.
pub const MID_FIELD_DIAMETERS: f64 = 2.5;

/// Most corners a panel may have.
pub const MAX_CORNERS: usize = 4;

/// A plane polygon (triangle or quadrilateral) carrying a uniform source density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourcePanel {
    /// Area-weighted centroid of the projected polygon (the collocation point), m.
    pub centroid_m: [f64; 3],
    /// Unit normal (the side the corners turn counter-clockwise about).
    pub normal: [f64; 3],
    /// In-plane unit axes e₁, e₂ (e₁ × e₂ = n).
    axes: [[f64; 3]; 2],
    /// Corners in the panel frame, relative to the centroid, m.
    corners: [[f64; 2]; MAX_CORNERS],
    corner_count: usize,
    /// Area of the projected polygon, m².
    pub area_m2: f64,
    /// Largest distance between two corners, m.
    pub diameter_m: f64,
    /// Gauss points (world) and their areas, for the mid field.
    gauss: [([f64; 3], f64); MAX_CORNERS],
    gauss_count: usize,
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

impl SourcePanel {
    /// The panel of a polygon of 3 or 4 corners (repeated corners dropped, so a quadrilateral
    /// with a collapsed edge becomes a triangle), projected onto its mean plane (Newell's
    /// normal). `None` if fewer than three distinct corners remain or the area is zero.
    pub fn from_polygon(vertices: &[[f64; 3]]) -> Option<SourcePanel> {
        let extent = vertices
            .iter()
            .flat_map(|a| vertices.iter().map(move |b| norm(sub(*a, *b))))
            .fold(0.0, f64::max);
        let tiny = 1e-9 * extent.max(f64::MIN_POSITIVE);
        let mut v: Vec<[f64; 3]> = Vec::with_capacity(MAX_CORNERS);
        for &p in vertices {
            if v.last().is_none_or(|&q| norm(sub(p, q)) > tiny) {
                v.push(p);
            }
        }
        while v.len() > 1 && norm(sub(v[0], *v.last().unwrap())) <= tiny {
            v.pop();
        }
        if v.len() < 3 || v.len() > MAX_CORNERS {
            return None;
        }
        // Newell's area vector and the mean point.
        let mut area_vector = [0.0; 3];
        let mut mean = [0.0; 3];
        for k in 0..v.len() {
            let c = cross(v[k], v[(k + 1) % v.len()]);
            for d in 0..3 {
                area_vector[d] += 0.5 * c[d];
                mean[d] += v[k][d] / v.len() as f64;
            }
        }
        let a = norm(area_vector);
        if a <= tiny * tiny {
            return None;
        }
        let n = scale(area_vector, 1.0 / a);
        let first = sub(v[1], v[0]);
        let e1 = {
            let t = sub(first, scale(n, dot(first, n)));
            scale(t, 1.0 / norm(t))
        };
        let e2 = cross(n, e1);
        // Projected corners about the mean point, then the polygon's own centroid.
        let local: Vec<[f64; 2]> = v
            .iter()
            .map(|p| {
                let d = sub(*p, mean);
                [dot(d, e1), dot(d, e2)]
            })
            .collect();
        let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for k in 0..local.len() {
            let (p, q) = (local[k], local[(k + 1) % local.len()]);
            let w = p[0] * q[1] - q[0] * p[1];
            area += 0.5 * w;
            cx += (p[0] + q[0]) * w / 6.0;
            cy += (p[1] + q[1]) * w / 6.0;
        }
        if area <= 0.0 {
            return None;
        }
        let (cx, cy) = (cx / area, cy / area);
        let mut corners = [[0.0; 2]; MAX_CORNERS];
        for (k, p) in local.iter().enumerate() {
            corners[k] = [p[0] - cx, p[1] - cy];
        }
        let centroid = [
            mean[0] + e1[0] * cx + e2[0] * cy,
            mean[1] + e1[1] * cx + e2[1] * cy,
            mean[2] + e1[2] * cx + e2[2] * cy,
        ];
        let world = |q: [f64; 2]| {
            [
                centroid[0] + e1[0] * q[0] + e2[0] * q[1],
                centroid[1] + e1[1] * q[0] + e2[1] * q[1],
                centroid[2] + e1[2] * q[0] + e2[2] * q[1],
            ]
        };
        let c = &corners;
        let mut gauss = [([0.0; 3], 0.0); MAX_CORNERS];
        let gauss_count = if local.len() == 3 {
            for (k, b) in [
                [2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0],
                [1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0],
                [1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
            ]
            .iter()
            .enumerate()
            {
                let q = [
                    b[0] * c[0][0] + b[1] * c[1][0] + b[2] * c[2][0],
                    b[0] * c[0][1] + b[1] * c[1][1] + b[2] * c[2][1],
                ];
                gauss[k] = (world(q), area / 3.0);
            }
            3
        } else {
            // Bilinear map of the unit square, corners at (−1, −1), (1, −1), (1, 1), (−1, 1).
            let g = 1.0 / 3f64.sqrt();
            for (k, (xi, eta)) in [(-g, -g), (g, -g), (g, g), (-g, g)].into_iter().enumerate() {
                let shape = [
                    0.25 * (1.0 - xi) * (1.0 - eta),
                    0.25 * (1.0 + xi) * (1.0 - eta),
                    0.25 * (1.0 + xi) * (1.0 + eta),
                    0.25 * (1.0 - xi) * (1.0 + eta),
                ];
                let d_xi = [
                    -0.25 * (1.0 - eta),
                    0.25 * (1.0 - eta),
                    0.25 * (1.0 + eta),
                    -0.25 * (1.0 + eta),
                ];
                let d_eta = [
                    -0.25 * (1.0 - xi),
                    -0.25 * (1.0 + xi),
                    0.25 * (1.0 + xi),
                    0.25 * (1.0 - xi),
                ];
                let (mut q, mut a, mut b) = ([0.0; 2], [0.0; 2], [0.0; 2]);
                for m in 0..4 {
                    for d in 0..2 {
                        q[d] += shape[m] * c[m][d];
                        a[d] += d_xi[m] * c[m][d];
                        b[d] += d_eta[m] * c[m][d];
                    }
                }
                gauss[k] = (world(q), (a[0] * b[1] - a[1] * b[0]).abs());
            }
            4
        };
        Some(SourcePanel {
            centroid_m: centroid,
            normal: n,
            axes: [e1, e2],
            corners,
            corner_count: local.len(),
            area_m2: area,
            diameter_m: extent,
            gauss,
            gauss_count,
        })
    }

    /// Velocity and gradient of point sources at the Gauss points (or the centroid alone).
    fn point_sources(&self, p_m: [f64; 3], gauss: bool) -> ([f64; 3], [[f64; 3]; 3]) {
        let single = [(self.centroid_m, self.area_m2)];
        let points: &[([f64; 3], f64)] = if gauss {
            &self.gauss[..self.gauss_count]
        } else {
            &single
        };
        let (mut v, mut g) = ([0.0; 3], [[0.0; 3]; 3]);
        for &(q, w) in points {
            let d = sub(p_m, q);
            let r2 = dot(d, d);
            let r = r2.sqrt();
            let k = w / (4.0 * PI * r2 * r);
            for i in 0..3 {
                v[i] += k * d[i];
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    g[i][j] += k * (delta - 3.0 * d[i] * d[j] / r2);
                }
            }
        }
        (v, g)
    }

    /// Whether `p_m` is in the mid field (Gauss points) but not the far field.
    fn is_mid(&self, p_m: [f64; 3]) -> bool {
        norm(sub(p_m, self.centroid_m)) > MID_FIELD_DIAMETERS * self.diameter_m
    }

    /// Corners of the projected polygon, world frame, m.
    pub fn corners_m(&self) -> Vec<[f64; 3]> {
        let [e1, e2] = self.axes;
        self.corners[..self.corner_count]
            .iter()
            .map(|c| {
                [
                    self.centroid_m[0] + e1[0] * c[0] + e2[0] * c[1],
                    self.centroid_m[1] + e1[1] * c[0] + e2[1] * c[1],
                    self.centroid_m[2] + e1[2] * c[0] + e2[2] * c[1],
                ]
            })
            .collect()
    }

    /// Whether `p_m` is far enough for the point-source form.
    pub fn is_far(&self, p_m: [f64; 3]) -> bool {
        norm(sub(p_m, self.centroid_m)) > FAR_FIELD_DIAMETERS * self.diameter_m
    }

    /// Velocity induced at `p_m` by unit source density, m/s per (m/s): the exact form near
    /// the panel, the point source far away.
    pub fn velocity(&self, p_m: [f64; 3]) -> [f64; 3] {
        if self.is_far(p_m) {
            self.point_source_velocity(p_m)
        } else if self.is_mid(p_m) {
            self.point_sources(p_m, true).0
        } else {
            self.exact_velocity(p_m, false)
        }
    }

    /// The point-source approximation, A (p − c)/(4π |p − c|³).
    pub fn point_source_velocity(&self, p_m: [f64; 3]) -> [f64; 3] {
        let d = sub(p_m, self.centroid_m);
        let r = norm(d);
        scale(d, self.area_m2 / (4.0 * PI * r * r * r))
    }

    /// The velocity at the panel's own centroid on its +n face (the collocation point of the
    /// panel method): normal component ½, the in-plane part of the edge sums.
    pub fn self_velocity(&self) -> [f64; 3] {
        self.exact_velocity(self.centroid_m, true)
    }

    /// The exact velocity per unit density. `on_face`: p lies on the panel, +n face.
    pub fn exact_velocity(&self, p_m: [f64; 3], on_face: bool) -> [f64; 3] {
        let d = sub(p_m, self.centroid_m);
        let [e1, e2] = self.axes;
        let (x, y, z) = (dot(d, e1), dot(d, e2), dot(d, self.normal));
        let n = self.corner_count;
        let (mut u, mut v) = (0.0, 0.0);
        let mut radius = [0.0; MAX_CORNERS];
        for k in 0..n {
            let c = self.corners[k];
            radius[k] = ((x - c[0]).powi(2) + (y - c[1]).powi(2) + z * z).sqrt();
        }
        for k in 0..n {
            let (a, b) = (self.corners[k], self.corners[(k + 1) % n]);
            let length = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            let s = radius[k] + radius[(k + 1) % n];
            let gap = s - length;
            // On the edge itself the in-plane velocity is logarithmically infinite: skip.
            if length <= 0.0 || gap <= 1e-14 * s {
                continue;
            }
            let log = (gap / (s + length)).ln();
            u += (a[1] - b[1]) / length * log;
            v += (b[0] - a[0]) / length * log;
        }
        let w = if on_face {
            0.5
        } else {
            self.solid_angle([x, y, z]) / (4.0 * PI)
        };
        let (u, v) = (u / (4.0 * PI), v / (4.0 * PI));
        [
            e1[0] * u + e2[0] * v + self.normal[0] * w,
            e1[1] * u + e2[1] * v + self.normal[1] * w,
            e1[2] * u + e2[2] * v + self.normal[2] * w,
        ]
    }

    /// Signed solid angle subtended at the local point `p` (positive on the +n side), by a fan
    /// of triangles from the centroid.
    fn solid_angle(&self, p: [f64; 3]) -> f64 {
        let n = self.corner_count;
        let to = |c: [f64; 2]| [c[0] - p[0], c[1] - p[1], -p[2]];
        let o = [-p[0], -p[1], -p[2]];
        let lo = norm(o);
        let mut omega = 0.0;
        for k in 0..n {
            let (b, c) = (to(self.corners[k]), to(self.corners[(k + 1) % n]));
            let (lb, lc) = (norm(b), norm(c));
            let det = dot(o, cross(b, c));
            let den = lo * lb * lc + dot(o, b) * lc + dot(o, c) * lb + dot(b, c) * lo;
            omega += 2.0 * (-det).atan2(den);
        }
        omega
    }

    /// Velocity and its gradient ∂V_i/∂x_j at `p_m` per unit density: analytic for the point
    /// sources of the far and mid field, central differences (step 1e-5 diameters) of the
    /// exact form near the panel.
    pub fn velocity_and_gradient(&self, p_m: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        if self.is_far(p_m) {
            return self.point_sources(p_m, false);
        }
        if self.is_mid(p_m) {
            return self.point_sources(p_m, true);
        }
        let h = 1e-5 * self.diameter_m;
        let v = self.exact_velocity(p_m, false);
        let mut g = [[0.0; 3]; 3];
        for j in 0..3 {
            let (mut a, mut b) = (p_m, p_m);
            a[j] += h;
            b[j] -= h;
            let (va, vb) = (self.exact_velocity(a, false), self.exact_velocity(b, false));
            for i in 0..3 {
                g[i][j] = (va[i] - vb[i]) / (2.0 * h);
            }
        }
        (v, g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> SourcePanel {
        SourcePanel::from_polygon(&[
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ])
        .unwrap()
    }

    /// The panel's velocity by brute-force quadrature of σ/(4π) ∫ (p − q)/|p − q|³ dS.
    fn quadrature(p: [f64; 3]) -> [f64; 3] {
        let m = 400;
        let h = 2.0 / m as f64;
        let mut v = [0.0; 3];
        for i in 0..m {
            for j in 0..m {
                let q = [
                    -1.0 + (i as f64 + 0.5) * h,
                    -1.0 + (j as f64 + 0.5) * h,
                    0.0,
                ];
                let d = sub(p, q);
                let r = norm(d);
                for k in 0..3 {
                    v[k] += d[k] * h * h / (4.0 * PI * r * r * r);
                }
            }
        }
        v
    }

    #[test]
    fn the_exact_form_matches_quadrature_and_the_far_field() {
        let panel = square();
        assert!((panel.area_m2 - 4.0).abs() < 1e-12);
        for p in [[0.7, 0.4, 0.9], [2.5, -0.3, 0.4], [0.2, 0.1, -1.5]] {
            let (exact, q) = (panel.exact_velocity(p, false), quadrature(p));
            for k in 0..3 {
                assert!((exact[k] - q[k]).abs() < 2e-4, "{p:?}: {exact:?} vs {q:?}");
            }
        }
        // Far away: the point source, relative error below 1e-3 at the switch distance.
        let p = [FAR_FIELD_DIAMETERS * panel.diameter_m * 1.001, 0.0, 0.0];
        let (exact, far) = (
            panel.exact_velocity(p, false),
            panel.point_source_velocity(p),
        );
        let e = norm(sub(exact, far)) / norm(far);
        println!("far-field error at the switch {e:.3e}");
        assert!(e < 1e-3, "{e}");
        assert!(exact[0] > 0.0);
        // The mid field (Gauss points) at its switch, in any direction.
        for dir in [
            [1.0, 0.0, 0.0],
            [0.6, 0.0, 0.8],
            [0.0, 0.0, 1.0],
            [0.5, 0.5, std::f64::consts::FRAC_1_SQRT_2],
        ] {
            let r = MID_FIELD_DIAMETERS * panel.diameter_m * 1.001;
            let p = [dir[0] * r, dir[1] * r, dir[2] * r];
            let (exact, mid) = (panel.exact_velocity(p, false), panel.velocity(p));
            let e = norm(sub(exact, mid)) / norm(exact);
            assert!(e < 1e-3, "mid field at {p:?}: {e}");
        }
        let triangle =
            SourcePanel::from_polygon(&[[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.3, 1.5, 0.0]])
                .unwrap();
        let p = [0.0, MID_FIELD_DIAMETERS * triangle.diameter_m * 1.001, 0.5];
        let p = [
            p[0] + triangle.centroid_m[0],
            p[1] + triangle.centroid_m[1],
            p[2],
        ];
        let (exact, mid) = (triangle.exact_velocity(p, false), triangle.velocity(p));
        assert!(norm(sub(exact, mid)) / norm(exact) < 1e-3);
    }

    #[test]
    fn the_normal_velocity_jumps_by_the_density_across_the_panel() {
        let panel = square();
        let up = panel.exact_velocity([0.1, 0.2, 1e-9], false);
        let down = panel.exact_velocity([0.1, 0.2, -1e-9], false);
        assert!((up[2] - 0.5).abs() < 1e-8 && (down[2] + 0.5).abs() < 1e-8);
        assert!((up[0] - down[0]).abs() < 1e-6);
        let own = panel.self_velocity();
        assert!((own[2] - 0.5).abs() < 1e-15 && own[0].abs() < 1e-12);
    }

    #[test]
    fn the_gradient_is_that_of_the_velocity_and_traceless() {
        let panel = SourcePanel::from_polygon(&[
            [0.0, 0.0, 0.0],
            [1.0, 0.1, 0.0],
            [0.9, 1.2, 0.1],
            [-0.1, 0.8, 0.0],
        ])
        .unwrap();
        for p in [[0.3, 0.4, 0.5], [9.0, 2.0, 1.0]] {
            let (_, g) = panel.velocity_and_gradient(p);
            assert!((g[0][0] + g[1][1] + g[2][2]).abs() < 1e-6, "{g:?}");
            assert!((g[0][1] - g[1][0]).abs() < 1e-6, "irrotational: {g:?}");
            let h = 1e-4;
            let (a, b) = (
                panel.velocity([p[0], p[1], p[2] + h]),
                panel.velocity([p[0], p[1], p[2] - h]),
            );
            assert!(((a[0] - b[0]) / (2.0 * h) - g[0][2]).abs() < 1e-5);
        }
    }
}
