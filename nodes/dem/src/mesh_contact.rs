//! Sphere–triangle-mesh contact (the rigid hull): closest points on triangles, with contacts at
//! shared edges and vertices counted once.
//!
//! The closest point of a triangle to the sphere centre is found by region (Ericson, *Real-Time
//! Collision Detection*, §5.1.5): face interior, one of three edges, or one of three vertices. A
//! sphere lying across an edge or vertex shared by several triangles finds the *same* closest
//! point on each of them; such contacts are merged, so a flat surface split into triangles pushes
//! exactly like the plane, while two faces of a concave corner both push.

use crate::vec3::{dot, sub};

pub use crate::vec3::Vec3;

fn madd(a: Vec3, b: Vec3, s: f64) -> Vec3 {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}

/// Which feature of a triangle is closest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// The interior of the face.
    Face,
    /// Edge k (from vertex k to vertex k+1).
    Edge(u8),
    /// Vertex k.
    Vertex(u8),
}

/// Closest point of triangle (a, b, c) to `p`, and the feature it lies on.
pub fn closest_point_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> (Vec3, Feature) {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (madd(a, ab, d1 / (d1 - d3)), Feature::Edge(0));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (madd(a, ac, d2 / (d2 - d6)), Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (
            madd(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))),
            Feature::Edge(1),
        );
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (madd(madd(a, ab, v), ac, w), Feature::Face)
}

/// One sphere–mesh contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Index of the triangle (the first one, when merged at a shared edge or vertex).
    pub triangle: usize,
    /// Contact point on the mesh, m.
    pub point_m: Vec3,
    /// Unit normal from the contact point to the sphere centre.
    pub normal: Vec3,
    /// Overlap R − distance, m.
    pub overlap_m: f64,
    /// Feature of the first triangle the point lies on.
    pub feature: Feature,
}

/// Appends to `out` the contacts of a sphere (`center`, `radius`) with `triangles` (vertex
/// triples), each contact point once.
pub fn sphere_mesh_contacts(
    center: Vec3,
    radius: f64,
    triangles: &[[Vec3; 3]],
    out: &mut Vec<MeshContact>,
) {
    let start = out.len();
    let merge_tolerance = 1e-9 * radius;
    for (k, t) in triangles.iter().enumerate() {
        let (q, feature) = closest_point_on_triangle(center, t[0], t[1], t[2]);
        let d = sub(center, q);
        let dist = dot(d, d).sqrt();
        if dist >= radius || dist == 0.0 {
            continue;
        }
        if out[start..].iter().any(|c| {
            let e = sub(c.point_m, q);
            dot(e, e).sqrt() <= merge_tolerance
        }) {
            continue;
        }
        out.push(MeshContact {
            triangle: k,
            point_m: q,
            normal: [d[0] / dist, d[1] / dist, d[2] / dist],
            overlap_m: radius - dist,
            feature,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_points_of_every_region() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let (q, f) = closest_point_on_triangle([0.2, 0.2, 1.0], a, b, c);
        assert_eq!(f, Feature::Face);
        assert!((q[0] - 0.2).abs() < 1e-15 && (q[1] - 0.2).abs() < 1e-15 && q[2] == 0.0);
        assert_eq!(
            closest_point_on_triangle([-1.0, -1.0, 0.5], a, b, c).1,
            Feature::Vertex(0)
        );
        assert_eq!(
            closest_point_on_triangle([2.0, -0.5, 0.0], a, b, c).1,
            Feature::Vertex(1)
        );
        assert_eq!(
            closest_point_on_triangle([-0.5, 2.0, 0.0], a, b, c).1,
            Feature::Vertex(2)
        );
        assert_eq!(
            closest_point_on_triangle([0.5, -1.0, 0.0], a, b, c),
            ([0.5, 0.0, 0.0], Feature::Edge(0))
        );
        assert_eq!(
            closest_point_on_triangle([-1.0, 0.5, 0.0], a, b, c),
            ([0.0, 0.5, 0.0], Feature::Edge(2))
        );
        let (q, f) = closest_point_on_triangle([1.0, 1.0, 0.0], a, b, c);
        assert_eq!(f, Feature::Edge(1));
        assert!((q[0] - 0.5).abs() < 1e-15 && (q[1] - 0.5).abs() < 1e-15);
    }

    /// A flat square z = 0 of side 2 centred on the origin, split into `fan` triangles around the
    /// centre vertex.
    fn fan(n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|k| {
                let t0 = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                let t1 = 2.0 * std::f64::consts::PI * (k + 1) as f64 / n as f64;
                [
                    [0.0, 0.0, 0.0],
                    [t0.cos(), t0.sin(), 0.0],
                    [t1.cos(), t1.sin(), 0.0],
                ]
            })
            .collect()
    }

    #[test]
    fn a_sphere_on_a_shared_vertex_or_edge_touches_once() {
        let r = 0.3;
        let tris = fan(6);
        // Right above the shared centre vertex.
        let mut out = Vec::new();
        sphere_mesh_contacts([0.0, 0.0, 0.25], r, &tris, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].overlap_m - 0.05).abs() < 1e-12);
        assert_eq!(out[0].normal, [0.0, 0.0, 1.0]);
        // Above the shared edge of triangles 0 and 1 (along angle 60°).
        out.clear();
        let t = std::f64::consts::PI / 3.0;
        sphere_mesh_contacts([0.5 * t.cos(), 0.5 * t.sin(), 0.25], r, &tris, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].overlap_m - 0.05).abs() < 1e-12);
        // Inside one face: one contact, of that face.
        out.clear();
        sphere_mesh_contacts(
            [0.5 * (t / 2.0).cos(), 0.5 * (t / 2.0).sin(), 0.25],
            r,
            &tris,
            &mut out,
        );
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].feature, Feature::Face);
    }

    #[test]
    fn a_concave_corner_pushes_from_both_faces_and_a_convex_edge_once() {
        let r = 0.3;
        // Floor z = 0 and a wall x = 0, meeting along the y axis (a concave corner for x, z > 0).
        let floor = [[0.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]];
        let wall = [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 1.0]];
        let mut out = Vec::new();
        sphere_mesh_contacts([0.25, 0.0, 0.25], r, &[floor, wall], &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        // A convex edge: the top (z = 0, x ≥ 0) and the side (x = 0, z ≤ 0) of a block, a sphere
        // outside beyond the edge: both triangles' closest point is the same edge point, merged.
        out.clear();
        let side = [[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, -1.0]];
        sphere_mesh_contacts([-0.2, 0.0, 0.2], r, &[floor, side], &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(
            out[0].feature,
            Feature::Edge(_) | Feature::Vertex(_)
        ));
    }
}
