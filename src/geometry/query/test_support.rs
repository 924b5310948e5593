//! Seeded random meshes and brute-force references for the query tests.

use super::closest_point::ClosestPoint;
use super::sphere_cast::{cast_sphere_triangle, SphereHit};
use super::triangle::closest_point_on_triangle;
use crate::geometry::part::Part;
use crate::geometry::Mesh;
use crate::math::{Point, Vector};

/// xorshift64* generator: tiny, seeded, reproducible.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    pub fn point(&mut self, h: f64) -> Point {
        Point::new(self.range(-h, h), self.range(-h, h), self.range(-h, h))
    }
    /// Uniform on the unit sphere.
    pub fn direction(&mut self) -> Vector {
        loop {
            let v = self.point(1.0).coords;
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }
}

/// `n` random triangles of assorted sizes inside roughly `[-10, 10]³`.
pub fn triangle_soup(rng: &mut Rng, n: usize) -> Mesh {
    let mut mesh = Mesh::default();
    while mesh.triangles.len() < n {
        let c = rng.point(10.0);
        let size = rng.range(0.2, 4.0);
        let t = [0, 1, 2].map(|_| c + rng.point(size).coords);
        if (t[1] - t[0]).cross(&(t[2] - t[0])).norm() < 1e-3 {
            continue;
        }
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend_from_slice(&t);
        mesh.triangles.push([base, base + 1, base + 2]);
    }
    mesh
}

/// A closed, bumpy UV sphere of radius about 8 (shared edges and vertices).
pub fn bumpy_sphere(rng: &mut Rng, rings: usize, segments: usize) -> Mesh {
    let mut mesh = Mesh::default();
    let mut push = |p: Point| {
        mesh.vertices.push(p);
        (mesh.vertices.len() - 1) as u32
    };
    let south = push(Point::new(0.0, 0.0, -8.0));
    let mut rows = Vec::new();
    for i in 1..rings {
        let th = std::f64::consts::PI * i as f64 / rings as f64;
        let row: Vec<u32> = (0..segments)
            .map(|j| {
                let ph = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
                let r = 8.0 * (1.0 + rng.range(-0.15, 0.15));
                push(Point::new(
                    r * th.sin() * ph.cos(),
                    r * th.sin() * ph.sin(),
                    -r * th.cos(),
                ))
            })
            .collect();
        rows.push(row);
    }
    let north = push(Point::new(0.0, 0.0, 8.0));
    let s = segments;
    for j in 0..s {
        mesh.triangles
            .push([south, rows[0][(j + 1) % s], rows[0][j]]);
    }
    for w in rows.windows(2) {
        for j in 0..s {
            let (a, b, c, d) = (w[0][j], w[0][(j + 1) % s], w[1][j], w[1][(j + 1) % s]);
            mesh.triangles.push([a, b, d]);
            mesh.triangles.push([a, d, c]);
        }
    }
    let last = &rows[rows.len() - 1];
    for j in 0..s {
        mesh.triangles.push([north, last[j], last[(j + 1) % s]]);
    }
    mesh
}

/// Closed axis-aligned box `[lo, hi]`, each face split into `cells × cells` quads,
/// wound outwards.
pub fn grid_box(lo: Point, hi: Point, cells: usize) -> Mesh {
    let mut mesh = Mesh::default();
    // (normal axis, sign) for the six faces; u, v are the other two axes, ordered so
    // that u × v points along +axis.
    for (axis, side) in [(0, 0), (0, 1), (1, 0), (1, 1), (2, 0), (2, 1)] {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let base = mesh.vertices.len() as u32;
        for i in 0..=cells {
            for j in 0..=cells {
                let mut p = Point::origin();
                p[axis] = if side == 0 { lo[axis] } else { hi[axis] };
                p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / cells as f64;
                p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / cells as f64;
                mesh.vertices.push(p);
            }
        }
        let id = |i: usize, j: usize| base + (i * (cells + 1) + j) as u32;
        for i in 0..cells {
            for j in 0..cells {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if side == 1 {
                    mesh.triangles.push([a, b, c]);
                    mesh.triangles.push([a, c, d]);
                } else {
                    mesh.triangles.push([a, c, b]);
                    mesh.triangles.push([a, d, c]);
                }
            }
        }
    }
    mesh
}

/// Brute-force nearest point: lexicographic minimum of (squared distance, index).
pub fn brute_closest(part: &Part, p: &Point, max_distance: f64) -> Option<ClosestPoint> {
    let mut best: Option<(f64, ClosestPoint)> = None;
    for i in 0..part.triangle_count() {
        let (q, feature) = closest_point_on_triangle(p, &part.mesh().triangle(i));
        let d2 = (p - q).norm_squared();
        if d2 <= max_distance * max_distance && best.as_ref().is_none_or(|b| d2 < b.0) {
            let cp = ClosestPoint {
                triangle: i as u32,
                point: q,
                distance: d2.sqrt(),
                feature,
            };
            best = Some((d2, cp));
        }
    }
    best.map(|b| b.1)
}

/// Brute-force sphere cast: lexicographic minimum of (t, index).
pub fn brute_cast(part: &Part, s: &Point, d: &Vector, r: f64) -> Option<SphereHit> {
    if d.norm_squared() == 0.0 {
        return None;
    }
    let mut best: Option<SphereHit> = None;
    for i in 0..part.triangle_count() {
        if let Some(h) = cast_sphere_triangle(s, d, r, &part.mesh().triangle(i), 1.0) {
            if best.is_none_or(|b| h.t < b.t) {
                best = Some(SphereHit {
                    t: h.t,
                    triangle: i as u32,
                    point: h.point,
                    normal: h.normal,
                });
            }
        }
    }
    best
}

/// Brute-force distance from the centre at `t` to the whole mesh.
pub fn mesh_distance(part: &Part, p: &Point) -> f64 {
    (0..part.triangle_count())
        .map(|i| {
            let (q, _) = closest_point_on_triangle(p, &part.mesh().triangle(i));
            (p - q).norm()
        })
        .fold(f64::INFINITY, f64::min)
}
