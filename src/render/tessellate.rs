//! Triangles and line segments for everything drawn besides the part: the machine's boxes,
//! the probe assembly's balls, capsules and cuboids, markers and arrows (CPU side, f32,
//! machine frame), and screen-width line segments.

use crate::machine::{ComponentShape, PosedComponent};
use crate::math::{Isometry, Point, Vector};
use bytemuck::{Pod, Zeroable};
use parry3d_f64::shape::Cuboid;
use std::f64::consts::{PI, TAU};

/// Segments around a ball or capsule.
const SLICES: usize = 20;
/// Rings from pole to pole of a ball (even, so a capsule splits at the equator).
const STACKS: usize = 12;

/// One vertex of a lit, coloured triangle.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SolidVertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// One corner of a line segment's screen-space quad (6 per segment).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    pub a: [f32; 3],
    /// 0 at `a`, 1 at `b`.
    pub end: f32,
    pub b: [f32; 3],
    /// −1 or +1: which side of the centre line.
    pub side: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
    /// Full width, pixels.
    pub width: f32,
    pub _pad: [f32; 3],
}

fn f32v(p: &Point) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

fn f32n(v: &Vector) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A growing triangle list of [`SolidVertex`].
#[derive(Clone, Debug, Default)]
pub struct Solids {
    pub vertices: Vec<SolidVertex>,
}

impl Solids {
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    fn push(&mut self, pose: &Isometry, p: Point, n: Vector, color: [f32; 4]) {
        self.vertices.push(SolidVertex {
            position: f32v(&(pose * p)),
            normal: f32n(&(pose * n)),
            color,
        });
    }

    /// A quad grid over (u, v) ∈ [0,1]² mapped by `f` to (point, normal), local frame.
    fn grid(
        &mut self,
        pose: &Isometry,
        nu: usize,
        nv: usize,
        color: [f32; 4],
        f: impl Fn(f64, f64) -> (Point, Vector),
    ) {
        for i in 0..nu {
            for j in 0..nv {
                let (u0, u1) = (i as f64 / nu as f64, (i + 1) as f64 / nu as f64);
                let (v0, v1) = (j as f64 / nv as f64, (j + 1) as f64 / nv as f64);
                for (u, v) in [(u0, v0), (u1, v0), (u1, v1), (u0, v0), (u1, v1), (u0, v1)] {
                    let (p, n) = f(u, v);
                    self.push(pose, p, n, color);
                }
            }
        }
    }

    /// A ball of `radius` centred on `center`.
    pub fn ball(&mut self, center: &Point, radius: f64, color: [f32; 4]) {
        let pose = Isometry::translation(center.x, center.y, center.z);
        self.grid(&pose, SLICES, STACKS, color, |u, v| {
            let n = sphere_dir(u * TAU, v * PI);
            (Point::from(n * radius), n)
        });
    }

    /// A capsule: segment from −half_height to +half_height along local Z, posed.
    pub fn capsule(&mut self, pose: &Isometry, half_height: f64, radius: f64, color: [f32; 4]) {
        let h = half_height;
        let half = STACKS / 2;
        // Upper cap (polar angle 0..π/2) at +h, lower cap at −h, cylinder between.
        self.grid(pose, SLICES, half, color, |u, v| {
            let n = sphere_dir(u * TAU, v * PI * 0.5);
            (Point::from(n * radius) + Vector::z() * h, n)
        });
        self.grid(pose, SLICES, half, color, |u, v| {
            let n = sphere_dir(u * TAU, PI * 0.5 + v * PI * 0.5);
            (Point::from(n * radius) - Vector::z() * h, n)
        });
        self.grid(pose, SLICES, 1, color, |u, v| {
            let n = sphere_dir(u * TAU, PI * 0.5);
            (Point::from(n * radius) + Vector::z() * (h - 2.0 * h * v), n)
        });
    }

    /// A box with these half extents, posed at its centre.
    pub fn cuboid(&mut self, pose: &Isometry, half: &Vector, color: [f32; 4]) {
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let mut n = Vector::zeros();
                n[axis] = sign;
                let (a1, a2) = ((axis + 1) % 3, (axis + 2) % 3);
                // Counter-clockwise seen from outside.
                let (a1, a2) = if sign > 0.0 { (a1, a2) } else { (a2, a1) };
                let corner = |s: f64, t: f64| {
                    let mut p = Vector::zeros();
                    p[axis] = sign * half[axis];
                    p[a1] = s * half[a1];
                    p[a2] = t * half[a2];
                    Point::from(p)
                };
                for (s, t) in [
                    (-1., -1.),
                    (1., -1.),
                    (1., 1.),
                    (-1., -1.),
                    (1., 1.),
                    (-1., 1.),
                ] {
                    self.push(pose, corner(s, t), n, color);
                }
            }
        }
    }

    /// A parry cuboid, posed.
    pub fn parry_cuboid(&mut self, pose: &Isometry, c: &Cuboid, color: [f32; 4]) {
        self.cuboid(pose, &c.half_extents, color);
    }

    /// A probe-assembly component.
    pub fn component(&mut self, c: &PosedComponent, color: [f32; 4]) {
        match &c.shape {
            ComponentShape::Ball(b) => {
                let p = Point::from(c.pose.translation.vector);
                self.ball(&p, b.radius, color)
            }
            ComponentShape::Capsule(cap) => {
                let hh = (cap.segment.b - cap.segment.a).norm() * 0.5;
                let mid = Isometry::translation(
                    (cap.segment.a.x + cap.segment.b.x) * 0.5,
                    (cap.segment.a.y + cap.segment.b.y) * 0.5,
                    (cap.segment.a.z + cap.segment.b.z) * 0.5,
                );
                self.capsule(&(c.pose * mid), hh, cap.radius, color)
            }
            ComponentShape::Cuboid(q) => self.cuboid(&c.pose, &q.half_extents, color),
        }
    }

    /// An arrow from `from` to `to`: a shaft and a cone head; nothing for a zero length.
    pub fn arrow(&mut self, from: &Point, to: &Point, radius: f64, color: [f32; 4]) {
        let d = to - from;
        let len = d.norm();
        if len.is_nan() || len <= 1.0e-9 {
            return;
        }
        let head = (radius * 4.0).min(len * 0.5);
        let rot = crate::na::UnitQuaternion::rotation_between(&Vector::z(), &(d / len))
            .unwrap_or_else(|| crate::na::UnitQuaternion::from_axis_angle(&Vector::x_axis(), PI));
        let pose = Isometry::from_parts(from.coords.into(), rot);
        let shaft = len - head;
        self.grid(&pose, SLICES, 1, color, |u, v| {
            let n = sphere_dir(u * TAU, PI * 0.5);
            (Point::from(n * radius) + Vector::z() * (shaft * v), n)
        });
        let r_head = radius * 2.5;
        let slope = (r_head / head).atan();
        self.grid(&pose, SLICES, 1, color, |u, v| {
            let ring = sphere_dir(u * TAU, PI * 0.5);
            let n = (ring * slope.cos() + Vector::z() * slope.sin()).normalize();
            let p = Point::from(ring * (r_head * (1.0 - v))) + Vector::z() * (shaft + head * v);
            (p, n)
        });
    }
}

/// Unit vector at azimuth `phi` and polar angle `theta` (from +Z).
fn sphere_dir(phi: f64, theta: f64) -> Vector {
    Vector::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// A growing list of screen-width line segments.
#[derive(Clone, Debug, Default)]
pub struct Lines {
    pub vertices: Vec<LineVertex>,
}

impl Lines {
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    /// A segment `width` pixels wide.
    pub fn segment(&mut self, a: &Point, b: &Point, width: f32, color: [f32; 4]) {
        let (a, b) = (f32v(a), f32v(b));
        for (end, side) in [
            (0.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (0.0, 1.0),
        ] {
            self.vertices.push(LineVertex {
                a,
                end,
                b,
                side,
                color,
                width,
                _pad: [0.0; 3],
            });
        }
    }

    /// A polyline through `points`.
    pub fn polyline(&mut self, points: &[Point], width: f32, color: [f32; 4]) {
        for w in points.windows(2) {
            self.segment(&w[0], &w[1], width, color);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::na::UnitQuaternion;

    fn point(v: &SolidVertex) -> Point {
        Point::new(
            v.position[0] as f64,
            v.position[1] as f64,
            v.position[2] as f64,
        )
    }

    fn normal(v: &SolidVertex) -> Vector {
        Vector::new(v.normal[0] as f64, v.normal[1] as f64, v.normal[2] as f64)
    }

    #[test]
    fn ball_vertices_lie_on_the_sphere_with_radial_normals() {
        let mut s = Solids::default();
        let c = Point::new(10.0, -5.0, 3.0);
        s.ball(&c, 2.5, [1.0; 4]);
        assert_eq!(s.vertices.len(), SLICES * STACKS * 6);
        for v in &s.vertices {
            let d = point(v) - c;
            assert!((d.norm() - 2.5).abs() < 1e-5);
            assert!((d.normalize() - normal(v)).norm() < 1e-5);
        }
    }

    #[test]
    fn capsule_vertices_are_at_radius_from_the_posed_segment() {
        let mut s = Solids::default();
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        let pose = Isometry::from_parts(Vector::new(1.0, 2.0, 3.0).into(), rot);
        s.capsule(&pose, 20.0, 1.5, [1.0; 4]);
        let a = pose * Point::new(0.0, 0.0, -20.0);
        let b = pose * Point::new(0.0, 0.0, 20.0);
        let mut reached = [false, false];
        for v in &s.vertices {
            let p = point(v);
            let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            let closest = a + (b - a) * t;
            assert!(((p - closest).norm() - 1.5).abs() < 1e-4);
            assert!(((p - closest).normalize() - normal(v)).norm() < 1e-4);
            reached[0] |= (p - a).norm() > 1.49 && t == 0.0;
            reached[1] |= t == 1.0;
        }
        assert!(reached[0] && reached[1], "both caps are drawn");
    }

    #[test]
    fn cuboid_faces_wind_outward_and_cover_the_box() {
        let mut s = Solids::default();
        let half = Vector::new(3.0, 4.0, 5.0);
        s.cuboid(&Isometry::identity(), &half, [1.0; 4]);
        assert_eq!(s.vertices.len(), 36);
        let mut area = 0.0;
        for t in s.vertices.chunks(3) {
            let [a, b, c] = [point(&t[0]), point(&t[1]), point(&t[2])];
            let n = (b - a).cross(&(c - a));
            assert!(
                n.dot(&normal(&t[0])) > 0.0,
                "counter-clockwise from outside"
            );
            assert!(
                n.normalize().dot(&a.coords) > 0.0,
                "normal points away from the centre"
            );
            area += n.norm() * 0.5;
        }
        let want = 8.0 * (3.0 * 4.0 + 4.0 * 5.0 + 3.0 * 5.0);
        assert!((area - want).abs() < 1e-3, "{area} vs {want}");
    }

    #[test]
    fn arrow_spans_from_tail_to_tip_and_lines_make_six_corners_each() {
        let mut s = Solids::default();
        let (a, b) = (Point::new(0.0, 0.0, 0.0), Point::new(0.0, 30.0, -40.0));
        s.arrow(&a, &b, 0.5, [1.0; 4]);
        let along = |p: Point| (p - a).dot(&(b - a).normalize());
        let max = s
            .vertices
            .iter()
            .map(|v| along(point(v)))
            .fold(f64::MIN, f64::max);
        let min = s
            .vertices
            .iter()
            .map(|v| along(point(v)))
            .fold(f64::MAX, f64::min);
        assert!((max - 50.0).abs() < 1e-4 && min.abs() < 1e-4);
        let before = s.vertices.len();
        s.arrow(&a, &a, 0.5, [1.0; 4]);
        assert_eq!(s.vertices.len(), before);
        let mut l = Lines::default();
        l.polyline(&[a, b, Point::new(1.0, 1.0, 1.0)], 3.0, [1.0; 4]);
        assert_eq!(l.vertices.len(), 12);
        assert_eq!(std::mem::size_of::<LineVertex>(), 64);
    }
}
