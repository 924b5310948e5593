//! Exact per-triangle primitives: closest point (Ericson's Voronoi-region method),
//! segment–segment and segment–triangle distance, and the box–triangle separating-axis
//! test. Triangles are given by their three corners; they must not be degenerate.

use super::closest_point::Feature;
use crate::math::{Point, Vector};

/// Closest point of triangle `[a, b, c]` to `p`, with the feature it lies on.
///
/// Edge `k` joins corner `k` and corner `k + 1 (mod 3)`.
pub fn closest_point_on_triangle(p: &Point, tri: &[Point; 3]) -> (Point, Feature) {
    let [a, b, c] = tri;
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        // d1 - d3 = |ab|² > 0.
        let v = d1 / (d1 - d3);
        return (a + ab * v, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        // d2 - d6 = |ac|² > 0.
        let w = d2 / (d2 - d6);
        return (a + ac * w, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        // (d4 - d3) + (d5 - d6) = |bc|² > 0.
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, Feature::Edge(1));
    }
    // va + vb + vc = |ab × ac|² > 0 for a non-degenerate triangle.
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Feature::Face)
}

/// Squared distance between segments `p1 q1` and `p2 q2` (either may be a point).
pub fn segment_segment_distance_squared(p1: &Point, q1: &Point, p2: &Point, q2: &Point) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let (s, t);
    if a <= 0.0 && e <= 0.0 {
        return r.norm_squared();
    }
    if a <= 0.0 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= 0.0 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    ((p1 + d1 * s) - (p2 + d2 * t)).norm_squared()
}

/// Whether the in-plane point `x` lies inside (or on) the triangle with normal `n`.
pub(crate) fn inside_prism(x: &Point, tri: &[Point; 3], n: &Vector) -> bool {
    (0..3).all(|k| {
        let u = tri[(k + 1) % 3] - tri[k];
        u.cross(&(x - tri[k])).dot(n) >= 0.0
    })
}

/// Squared distance between segment `p q` and the triangle.
pub fn segment_triangle_distance_squared(p: &Point, q: &Point, tri: &[Point; 3]) -> f64 {
    let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
    let dp = n.dot(&(p - tri[0]));
    let dq = n.dot(&(q - tri[0]));
    // The segment pierces the plane (not lying in it): check the piercing point.
    if (dp <= 0.0 && dq >= 0.0 || dp >= 0.0 && dq <= 0.0) && dp != dq {
        let x = p + (q - p) * (dp / (dp - dq));
        if inside_prism(&x, tri, &n) {
            return 0.0;
        }
    }
    let mut best = f64::INFINITY;
    for e in [p, q] {
        let (c, _) = closest_point_on_triangle(e, tri);
        best = best.min((e - c).norm_squared());
    }
    for k in 0..3 {
        best = best.min(segment_segment_distance_squared(
            p,
            q,
            &tri[k],
            &tri[(k + 1) % 3],
        ));
    }
    best
}

/// Separating-axis test (13 axes) between a triangle given in the box's own frame and the
/// box `[-half, half]`. Touching counts as overlapping.
pub fn triangle_box_overlap(tri: &[Point; 3], half: &Vector) -> bool {
    let v = [tri[0].coords, tri[1].coords, tri[2].coords];
    let f = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated = |axis: &Vector| {
        let p0 = v[0].dot(axis);
        let p1 = v[1].dot(axis);
        let p2 = v[2].dot(axis);
        let r = half.x * axis.x.abs() + half.y * axis.y.abs() + half.z * axis.z.abs();
        p0.min(p1).min(p2) > r || p0.max(p1).max(p2) < -r
    };
    // Box face normals: the triangle's bounding box against the box.
    for i in 0..3 {
        let lo = v[0][i].min(v[1][i]).min(v[2][i]);
        let hi = v[0][i].max(v[1][i]).max(v[2][i]);
        if lo > half[i] || hi < -half[i] {
            return false;
        }
    }
    if separated(&f[0].cross(&f[1])) {
        return false;
    }
    for e in [Vector::x(), Vector::y(), Vector::z()] {
        for fj in &f {
            if separated(&e.cross(fj)) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> [Point; 3] {
        [
            Point::new(0.0, 0.0, 0.0),
            Point::new(2.0, 0.0, 0.0),
            Point::new(0.0, 2.0, 0.0),
        ]
    }

    #[test]
    fn regions_report_their_feature() {
        let t = tri();
        let cases = [
            (
                Point::new(0.5, 0.5, 3.0),
                Point::new(0.5, 0.5, 0.0),
                Feature::Face,
            ),
            (Point::new(-1.0, -1.0, 1.0), t[0], Feature::Vertex(0)),
            (Point::new(3.0, -1.0, 0.0), t[1], Feature::Vertex(1)),
            (Point::new(-0.5, 3.0, -2.0), t[2], Feature::Vertex(2)),
            (
                Point::new(1.0, -1.0, 0.0),
                Point::new(1.0, 0.0, 0.0),
                Feature::Edge(0),
            ),
            (
                Point::new(2.0, 2.0, 0.0),
                Point::new(1.0, 1.0, 0.0),
                Feature::Edge(1),
            ),
            (
                Point::new(-1.0, 1.0, 1.0),
                Point::new(0.0, 1.0, 0.0),
                Feature::Edge(2),
            ),
        ];
        for (p, want, feat) in cases {
            let (c, f) = closest_point_on_triangle(&p, &t);
            assert!((c - want).norm() < 1e-12, "{p}: {c} vs {want}");
            assert_eq!(f, feat, "{p}");
        }
    }

    #[test]
    fn segment_distances() {
        let t = tri();
        // Piercing the interior.
        let d = segment_triangle_distance_squared(
            &Point::new(0.5, 0.5, -1.0),
            &Point::new(0.5, 0.5, 1.0),
            &t,
        );
        assert_eq!(d, 0.0);
        // Passing beside edge 1 (x + y = 2), at distance 1 from it in the plane.
        let out = Vector::new(1.0, 1.0, 0.0).normalize();
        let s = Point::new(1.0, 1.0, 0.0) + out;
        let d = segment_triangle_distance_squared(
            &(s + Vector::new(0.0, 0.0, -1.0)),
            &(s + Vector::new(0.0, 0.0, 1.0)),
            &t,
        );
        assert!((d - 1.0).abs() < 1e-12, "{d}");
        // Lying in the plane across the triangle: 0.
        let d = segment_triangle_distance_squared(
            &Point::new(-1.0, 0.5, 0.0),
            &Point::new(3.0, 0.5, 0.0),
            &t,
        );
        assert_eq!(d, 0.0);
        let ss = segment_segment_distance_squared(
            &Point::new(0.0, 0.0, 1.0),
            &Point::new(1.0, 0.0, 1.0),
            &Point::new(0.5, -1.0, 0.0),
            &Point::new(0.5, 1.0, 0.0),
        );
        assert!((ss - 1.0).abs() < 1e-15);
    }

    #[test]
    fn box_sat_edge_axis_matters() {
        // In the box's mid-plane, its edge x + y = 2.2 just past the box's edge (x + y = 2):
        // face axes and the triangle normal all overlap; only z × edge separates.
        let half = Vector::new(1.0, 1.0, 1.0);
        let t = [
            Point::new(2.2, 0.0, 0.0),
            Point::new(0.0, 2.2, 0.0),
            Point::new(3.0, 3.0, 0.0),
        ];
        assert!(!triangle_box_overlap(&t, &half));
        let t_in = [
            Point::new(1.8, 0.0, 0.0),
            Point::new(0.0, 1.8, 0.0),
            Point::new(3.0, 3.0, 0.0),
        ];
        assert!(triangle_box_overlap(&t_in, &half));
    }
}
