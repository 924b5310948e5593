//! Swept-volume overlap tests for shapes that translate along a straight line: the exact
//! volume a ball, capsule or box sweeps, tested against the part's surface. No sampling,
//! so a wall of any thickness between the two ends is found. Allocation-free.
//!
//! - a ball of radius r swept by d is the capsule (c, c + d, r) — `intersects_capsule`;
//! - a capsule (segment p q, radius r) swept by d is everything within r of the
//!   parallelogram p, q, q + d, p + d;
//! - a box swept by d is the convex polytope box ⊕ [0, d], tested by separating axes.

use super::triangle::{segment_triangle_distance_squared, triangle_box_overlap};
use crate::geometry::part::Part;
use crate::math::{Isometry, Point, Vector};

impl Part {
    /// A triangle within `radius` of the parallelogram swept by segment `p q` moving by
    /// `motion` (the capsule p q r translated along `motion`), if any.
    pub fn intersects_swept_capsule(
        &self,
        p: &Point,
        q: &Point,
        motion: &Vector,
        radius: f64,
    ) -> Option<u32> {
        if !(radius.is_finite() && radius >= 0.0 && finite(&[p.coords, q.coords, *motion])) {
            return None;
        }
        let quad = [*p, *q, q + motion, p + motion];
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for c in &quad {
            for i in 0..3 {
                lo[i] = lo[i].min(c[i] - radius);
                hi[i] = hi[i].max(c[i] + radius);
            }
        }
        let r2 = radius * radius;
        let halves = [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]];
        let sat = QuadSat::new(&quad, &(q - p), motion, radius);
        let quad = Parallelogram::new(p, &(q - p), motion);
        self.first_overlap(
            |n| {
                let (nlo, nhi) = n.bounds();
                n.overlaps(&lo, &hi) && sat.box_may_touch(&nlo, &nhi)
            },
            |tri| {
                let (tlo, thi) = triangle_box(tri);
                if !sat.box_may_touch(&tlo, &thi) {
                    return false;
                }
                // Cheap bounds first: a corner within r is a hit; corners all farther than
                // r plus the longest edge cannot bring any point of the triangle within r.
                let dv2 = tri
                    .iter()
                    .map(|v| quad.distance_squared(v))
                    .fold(f64::INFINITY, f64::min);
                if dv2 <= r2 {
                    return true;
                }
                let longest = (0..3)
                    .map(|k| (tri[(k + 1) % 3] - tri[k]).norm())
                    .fold(0.0, f64::max);
                if dv2.sqrt() - longest > radius * (1.0 + 1e-9) + 1e-9 {
                    return false;
                }
                halves
                    .iter()
                    .any(|h| triangle_triangle_distance_squared(h, tri) <= r2)
            },
        )
    }

    /// A triangle overlapping the box (`half_extents`, at `pose`) swept by `motion`, if any.
    pub fn intersects_swept_cuboid(
        &self,
        pose: &Isometry,
        half_extents: &Vector,
        motion: &Vector,
    ) -> Option<u32> {
        if !finite(&[pose.translation.vector, *half_extents, *motion])
            || half_extents.iter().any(|h| *h < 0.0)
        {
            return None;
        }
        let m = pose.rotation.to_rotation_matrix();
        let m = m.matrix();
        let c = pose.translation.vector;
        let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
        for i in 0..3 {
            let e = (0..3)
                .map(|j| m[(i, j)].abs() * half_extents[j])
                .sum::<f64>()
                * (1.0 + 1e-12);
            lo[i] = c[i] - e + motion[i].min(0.0);
            hi[i] = c[i] + e + motion[i].max(0.0);
        }
        let d_local = pose.inverse_transform_vector(motion);
        self.first_overlap(
            |n| n.overlaps(&lo, &hi),
            |tri| {
                let local = tri.map(|p| pose.inverse_transform_point(&p));
                triangle_swept_box_overlap(&local, half_extents, &d_local)
            },
        )
    }
}

/// Separating-axis pruning for "a box comes within `r` of a parallelogram": the box grown
/// by `r` on every side (which contains everything within `r` of it) against the
/// parallelogram, on the axes beyond the three box axes: the parallelogram's normal and
/// the crosses of its two edge directions with the box axes. Conservative: it may keep a
/// box that is out of reach, never drops one within reach.
struct QuadSat {
    axes: [[f64; 3]; 7],
    /// Projection interval of the parallelogram on each axis, widened for rounding.
    ranges: [(f64, f64); 7],
    len: usize,
    r: f64,
}

impl QuadSat {
    fn new(quad: &[Point; 4], edge: &Vector, motion: &Vector, r: f64) -> QuadSat {
        let mut sat = QuadSat {
            axes: [[0.0; 3]; 7],
            ranges: [(0.0, 0.0); 7],
            len: 0,
            r,
        };
        let mut candidates = [Vector::zeros(); 7];
        candidates[0] = edge.cross(motion);
        for (i, e) in [Vector::x(), Vector::y(), Vector::z()].iter().enumerate() {
            candidates[1 + i] = e.cross(edge);
            candidates[4 + i] = e.cross(motion);
        }
        let scale = quad.iter().map(|c| c.coords.amax()).fold(r, f64::max);
        for a in candidates {
            let Some(a) = a.try_normalize(1e-9 * (edge.norm() + motion.norm())) else {
                continue;
            };
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for c in quad {
                let s = a.dot(&c.coords);
                lo = lo.min(s);
                hi = hi.max(s);
            }
            let eps = 1e-9 * scale;
            sat.axes[sat.len] = [a.x, a.y, a.z];
            sat.ranges[sat.len] = (lo - eps, hi + eps);
            sat.len += 1;
        }
        sat
    }

    #[inline]
    fn box_may_touch(&self, lo: &[f64; 3], hi: &[f64; 3]) -> bool {
        let c = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let h = [
            0.5 * (hi[0] - lo[0]) + self.r,
            0.5 * (hi[1] - lo[1]) + self.r,
            0.5 * (hi[2] - lo[2]) + self.r,
        ];
        for k in 0..self.len {
            let a = &self.axes[k];
            let mid = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
            let ext = a[0].abs() * h[0] + a[1].abs() * h[1] + a[2].abs() * h[2];
            let (qlo, qhi) = self.ranges[k];
            if mid - ext > qhi || mid + ext < qlo {
                return false;
            }
        }
        true
    }
}

/// The parallelogram `o + s·u + t·v`, `s, t ∈ [0, 1]`, for exact point distances.
struct Parallelogram {
    o: Point,
    u: Vector,
    v: Vector,
    /// Inverse Gram matrix entries (`None` for a degenerate parallelogram) and unit normal.
    inv: Option<([f64; 3], Vector)>,
}

impl Parallelogram {
    fn new(o: &Point, u: &Vector, v: &Vector) -> Parallelogram {
        let (uu, uv, vv) = (u.dot(u), u.dot(v), v.dot(v));
        let det = uu * vv - uv * uv;
        let n = u.cross(v);
        let inv = (det > 1e-18 * (uu * vv).max(f64::MIN_POSITIVE))
            .then(|| n.try_normalize(0.0))
            .flatten()
            .map(|n| ([vv / det, -uv / det, uu / det], n));
        Parallelogram {
            o: *o,
            u: *u,
            v: *v,
            inv,
        }
    }

    /// Squared distance from `x` to the parallelogram.
    fn distance_squared(&self, x: &Point) -> f64 {
        let w = x - self.o;
        if let Some((g, n)) = &self.inv {
            let (wu, wv) = (w.dot(&self.u), w.dot(&self.v));
            let s = g[0] * wu + g[1] * wv;
            let t = g[1] * wu + g[2] * wv;
            if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
                let h = w.dot(n);
                return h * h;
            }
        }
        let corners = [
            self.o,
            self.o + self.u,
            self.o + self.u + self.v,
            self.o + self.v,
        ];
        (0..4)
            .map(|k| point_segment_distance_squared(x, &corners[k], &corners[(k + 1) % 4]))
            .fold(f64::INFINITY, f64::min)
    }
}

fn point_segment_distance_squared(x: &Point, a: &Point, b: &Point) -> f64 {
    let d = b - a;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        ((x - a).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (x - (a + d * t)).norm_squared()
}

/// Bounding box of a triangle.
#[inline]
fn triangle_box(tri: &[Point; 3]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for i in 0..3 {
        lo[i] = tri[0][i].min(tri[1][i]).min(tri[2][i]);
        hi[i] = tri[0][i].max(tri[1][i]).max(tri[2][i]);
    }
    (lo, hi)
}

fn finite(vs: &[Vector]) -> bool {
    vs.iter().all(|v| v.iter().all(|c| c.is_finite()))
}

/// Squared distance between two triangles (0 when they intersect): the minimum over the
/// edges of each against the other triangle, which is exact for two triangles.
pub fn triangle_triangle_distance_squared(a: &[Point; 3], b: &[Point; 3]) -> f64 {
    let mut best = f64::INFINITY;
    for (s, t) in [(a, b), (b, a)] {
        for k in 0..3 {
            best = best.min(segment_triangle_distance_squared(&s[k], &s[(k + 1) % 3], t));
            if best == 0.0 {
                return 0.0;
            }
        }
    }
    best
}

/// Separating-axis test of a triangle (in the box's frame) against the box of half extents
/// `half` centred at the origin swept by `d`. Axes: the box's 3 face normals, the
/// triangle's normal, the 3 normals `d × e_i` of the sweep's side faces, and the crosses of
/// every edge direction of the swept box (e_1, e_2, e_3, d) with the triangle's 3 edges.
pub fn triangle_swept_box_overlap(tri: &[Point; 3], half: &Vector, d: &Vector) -> bool {
    if d.norm_squared() == 0.0 {
        return triangle_box_overlap(tri, half);
    }
    let edges = [tri[1] - tri[0], tri[2] - tri[1], tri[0] - tri[2]];
    let dirs = [Vector::x(), Vector::y(), Vector::z(), *d];
    let separated = |axis: &Vector| -> bool {
        let len2 = axis.norm_squared();
        if len2 < 1e-24 {
            return false;
        }
        let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in tri {
            let s = v.coords.dot(axis);
            tmin = tmin.min(s);
            tmax = tmax.max(s);
        }
        let r = half.x * axis.x.abs() + half.y * axis.y.abs() + half.z * axis.z.abs();
        let s = d.dot(axis);
        let (bmin, bmax) = (-r + s.min(0.0), r + s.max(0.0));
        let eps = 1e-12 * (r + s.abs() + tmax.abs().max(tmin.abs()) + 1.0);
        tmin > bmax + eps || tmax < bmin - eps
    };
    for axis in dirs.iter().take(3) {
        if separated(axis) {
            return false;
        }
    }
    if separated(&edges[0].cross(&edges[1])) {
        return false;
    }
    for e in &dirs[..3] {
        if separated(&d.cross(e)) {
            return false;
        }
    }
    for dir in &dirs {
        for e in &edges {
            if separated(&dir.cross(e)) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::box_mesh;

    fn wall() -> Part {
        // a 0.5 mm wall x in [-0.25, 0.25]
        Part::new(box_mesh(
            Point::new(-0.25, -20.0, 0.0),
            Point::new(0.25, 20.0, 40.0),
        ))
    }

    #[test]
    fn swept_capsule_finds_a_thin_wall_between_its_ends() {
        let part = wall();
        let (p, q) = (Point::new(-5.0, 0.0, 10.0), Point::new(-5.0, 0.0, 30.0));
        assert!(part
            .intersects_swept_capsule(&p, &q, &Vector::new(10.0, 0.0, 0.0), 0.5)
            .is_some());
        // neither end touches
        assert!(part.intersects_capsule(&p, &q, 0.5).is_none());
        let (p2, q2) = (
            p + Vector::new(10.0, 0.0, 0.0),
            q + Vector::new(10.0, 0.0, 0.0),
        );
        assert!(part.intersects_capsule(&p2, &q2, 0.5).is_none());
        // passing above the wall: clear; just grazing the top within the radius: hit
        let above = Vector::new(0.0, 0.0, 41.0);
        assert!(part
            .intersects_swept_capsule(
                &(p + above),
                &(q + above),
                &Vector::new(10.0, 0.0, 0.0),
                0.5
            )
            .is_none());
        let graze = Vector::new(0.0, 0.0, 30.4);
        assert!(part
            .intersects_swept_capsule(
                &(p + graze),
                &(q + graze),
                &Vector::new(10.0, 0.0, 0.0),
                0.5
            )
            .is_some());
    }

    #[test]
    fn swept_box_finds_a_thin_wall_and_misses_when_clear() {
        let part = wall();
        let half = Vector::new(2.0, 2.0, 5.0);
        let start = Isometry::translation(-10.0, 0.0, 20.0);
        assert!(part.intersects_cuboid(&start, &half).is_none());
        assert!(part
            .intersects_swept_cuboid(&start, &half, &Vector::new(20.0, 0.0, 0.0))
            .is_some());
        assert!(part
            .intersects_swept_cuboid(&start, &half, &Vector::new(7.0, 0.0, 0.0))
            .is_none());
        // diagonal over the top corner region: a rotated box going up and over
        let high = Isometry::translation(-10.0, 0.0, 46.0);
        assert!(part
            .intersects_swept_cuboid(&high, &half, &Vector::new(20.0, 0.0, 0.0))
            .is_none());
        assert!(part
            .intersects_swept_cuboid(&high, &half, &Vector::new(20.0, 0.0, -2.0))
            .is_some());
    }

    #[test]
    fn swept_box_agrees_with_dense_sampling_on_random_cases() {
        // Sampling can only find fewer hits than the exact sweep, never more; with a fine
        // step it finds the same on these cases.
        let part = Part::new(crate::geometry::shapes::bumpy_sphere(
            Point::origin(),
            10.0,
            0.1,
            24,
            12,
        ));
        let mut s = 12345u64;
        let mut rnd = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut agree = 0;
        for _ in 0..300 {
            let rot =
                crate::na::UnitQuaternion::from_euler_angles(rnd() * 3.0, rnd() * 3.0, rnd() * 3.0);
            let start = Isometry::from_parts(
                crate::na::Translation3::new(rnd() * 20.0, rnd() * 20.0, rnd() * 20.0),
                rot,
            );
            let half = Vector::new(1.0 + rnd().abs(), 0.5 + rnd().abs(), 2.0 + rnd().abs());
            let d = Vector::new(rnd(), rnd(), rnd()) * 25.0;
            let exact = part.intersects_swept_cuboid(&start, &half, &d).is_some();
            let sampled = (0..=2000).any(|k| {
                let pose = Isometry::from_parts(
                    (start.translation.vector + d * (k as f64 / 2000.0)).into(),
                    rot,
                );
                part.intersects_cuboid(&pose, &half).is_some()
            });
            assert!(exact || !sampled, "sampling found a hit the sweep missed");
            agree += usize::from(exact == sampled);
        }
        assert!(agree >= 295, "{agree}/300 agree");
    }

    #[test]
    fn triangle_distance_is_exact_on_simple_cases() {
        let a = [
            Point::new(0.0, 0.0, 0.0),
            Point::new(1.0, 0.0, 0.0),
            Point::new(0.0, 1.0, 0.0),
        ];
        let b = [
            Point::new(0.0, 0.0, 2.0),
            Point::new(1.0, 0.0, 2.0),
            Point::new(0.0, 1.0, 2.0),
        ];
        assert!((triangle_triangle_distance_squared(&a, &b) - 4.0).abs() < 1e-12);
        let c = [
            Point::new(0.2, 0.2, -1.0),
            Point::new(0.2, 0.2, 1.0),
            Point::new(0.3, 0.25, 1.0),
        ];
        assert_eq!(triangle_triangle_distance_squared(&a, &c), 0.0);
    }
}
