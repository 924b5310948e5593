//! The scans' lower bounds (`scan_bounds`) against exact distances, and the hinted
//! neighbourhood scans (narrow and wide) against brute force.

use super::local::{Neighbourhood, WIDE_SCAN};
use super::scan_bounds::{TriangleBounds, CAPACITY};
use super::sphere_cast::{cast_sphere_triangle, PreparedTriangle, CONTACT_SLACK};
use super::test_support::*;
use super::triangle::closest_point_on_triangle;
use crate::geometry::part::Part;
use crate::math::{Point, Vector};

/// A random triangle near `center`: ordinary, sliver (nearly collinear) or tiny.
fn random_triangle(rng: &mut Rng, center: &Point) -> [Point; 3] {
    let a = center + rng.direction() * rng.range(0.0, 2.0);
    match rng.next_u64() % 3 {
        0 => [a, a + rng.direction() * 2.0, a + rng.direction() * 2.0],
        1 => {
            let d = rng.direction() * rng.range(0.5, 3.0);
            [
                a,
                a + d,
                a + d * rng.range(0.1, 0.9) + rng.direction() * 1e-10,
            ]
        }
        _ => [a, a + rng.direction() * 1e-4, a + rng.direction() * 1e-4],
    }
}

fn distance(p: &Point, tri: &[Point; 3]) -> f64 {
    (p - closest_point_on_triangle(p, tri).0).norm()
}

/// Fills `bounds` with `CAPACITY` random triangles around `center`.
fn filled(rng: &mut Rng, center: &Point) -> (TriangleBounds, Vec<[Point; 3]>) {
    let mut bounds = TriangleBounds::default();
    let tris: Vec<_> = (0..CAPACITY)
        .map(|_| random_triangle(rng, center))
        .collect();
    for (k, t) in tris.iter().enumerate() {
        bounds.set(k, &PreparedTriangle::new(t));
    }
    (bounds, tris)
}

#[test]
fn point_bounds_never_exceed_the_distance() {
    let mut rng = Rng::new(12);
    let mut excluding = 0;
    // Near the origin and far from it (rounding grows with the coordinates).
    for center in [Point::origin(), Point::new(900.0, -700.0, 350.0)] {
        for _ in 0..20 {
            let (bounds, tris) = filled(&mut rng, &center);
            for _ in 0..40 {
                // Random points, and points on a triangle (distance 0: must not skip).
                let k0 = (rng.next_u64() % CAPACITY as u64) as usize;
                let t = &tris[k0];
                let (u, v) = (rng.unit() * 0.5, rng.unit() * 0.5);
                let on = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                let p = if rng.unit() < 0.5 {
                    center + rng.direction() * rng.range(0.0, 4.0)
                } else {
                    on
                };
                let mut all = [0.0; CAPACITY];
                let eps = bounds.point_bounds(CAPACITY, &p, &mut all);
                assert_eq!(eps, bounds.slack_at(&p));
                for (k, tri) in tris.iter().enumerate() {
                    let d = distance(&p, tri);
                    for lb in [all[k], bounds.point_bound(k, &p)] {
                        assert!(lb.sqrt() <= d + eps, "{p} {tri:?}: {} > {d}", lb.sqrt());
                    }
                    excluding += usize::from(all[k].sqrt() > 0.5 * d + eps);
                }
            }
        }
    }
    // The bounds are tight enough to exclude most far triangles.
    assert!(excluding > 100_000, "{excluding}");
}

#[test]
fn sweep_bounds_never_drop_a_touched_triangle() {
    let mut rng = Rng::new(31);
    let (mut dropped, mut touched) = (0, 0);
    for center in [Point::origin(), Point::new(-800.0, 600.0, 900.0)] {
        for _ in 0..20 {
            let (bounds, tris) = filled(&mut rng, &center);
            for _ in 0..25 {
                let start = center + rng.direction() * rng.range(0.0, 4.0);
                let motion = rng.direction() * rng.range(0.0, 2.0);
                let r = rng.range(0.1, 1.5);
                let t_max = [1.0, rng.unit(), 0.0][(rng.next_u64() % 3) as usize];
                let s = bounds.sweep(&start, &motion, t_max, r);
                let mut margin = [0.0; CAPACITY];
                bounds.sweep_margins(CAPACITY, &start, &motion, t_max, r, &mut margin);
                for (k, tri) in tris.iter().enumerate() {
                    let min_sampled = (0..=200)
                        .map(|i| distance(&(start + motion * (t_max * i as f64 / 200.0)), tri))
                        .fold(f64::INFINITY, f64::min);
                    let hit = cast_sphere_triangle(&start, &motion, r, tri, t_max);
                    let keeps = [bounds.may_touch(k, &s), margin[k] <= 0.0];
                    for keep in keeps {
                        if !keep {
                            dropped += 1;
                            assert!(hit.is_none(), "dropped a hit: {tri:?}");
                            assert!(min_sampled > r, "dropped a touch: {min_sampled} <= {r}");
                        }
                    }
                    if min_sampled <= r + CONTACT_SLACK {
                        touched += 1;
                        assert!(
                            keeps[0] && keeps[1],
                            "must not skip {tri:?} {start} {motion}"
                        );
                    }
                }
            }
        }
    }
    assert!(dropped > 100_000 && touched > 3000, "{dropped} {touched}");
}

#[test]
fn hinted_neighbourhood_scans_match_brute_force() {
    let mut rng = Rng::new(23);
    let (mut narrow, mut wide) = (0, 0);
    let meshes = [
        bumpy_sphere(&mut rng, 16, 22),
        bumpy_sphere(&mut Rng::new(3), 60, 80),
        grid_box(Point::new(-6.0, -4.0, -1.0), Point::new(6.0, 4.0, 1.5), 14),
    ];
    for mesh in meshes {
        let part = Part::new(mesh);
        let count = part.triangle_count() as u64;
        let mut near = Neighbourhood::new();
        let mut p = rng.point(10.0);
        let mut last: Option<u32> = None;
        for i in 0..900 {
            p += rng.direction() * 0.15;
            if i % 50 == 0 {
                // Restart near the surface (a random triangle's centroid), or anywhere.
                let t = part.mesh().triangle((rng.next_u64() % count) as usize);
                let c = Point::from((t[0].coords + t[1].coords + t[2].coords) / 3.0);
                p = if i % 200 == 0 {
                    rng.point(12.0)
                } else {
                    c + rng.direction() * rng.range(0.0, 1.0)
                };
            }
            let r = [0.5, 1.0][i % 2];
            let d: Vector = rng.direction() * rng.range(0.0, 0.6);
            near.ensure(&part, &p, d.norm() + r + 1e-6, &[r + 2.0, r + 1.0, r + 0.5]);
            if near.covers(&part, &p, d.norm() + r + 1e-6) && near.has_triangles() {
                if near.cached_triangles() >= WIDE_SCAN && near.wide_scan(r + d.norm()) {
                    wide += 1;
                } else {
                    narrow += 1;
                }
            }
            let hint = match i % 3 {
                0 => last,
                1 => Some((rng.next_u64() % count) as u32),
                _ => None,
            };
            let got = near.cast_sphere_hinted(&part, &p, &d, r, hint);
            let want = brute_cast(&part, &p, &d, r);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => {
                    assert_eq!((g.triangle, g.t), (w.triangle, w.t), "{p} {d} {hint:?}");
                    assert_eq!((g.point, g.normal), (w.point, w.normal));
                    last = Some(g.triangle);
                }
                (g, w) => panic!("{p} {d} {hint:?}: {g:?} vs {w:?}"),
            }
            let max = rng.range(0.2, 1.5);
            let got = near.closest_point(&part, &p, max, hint);
            let want = brute_closest(&part, &p, max);
            assert_eq!(got.map(|c| c.triangle), want.map(|c| c.triangle), "{p}");
            assert_eq!(got.map(|c| c.point), want.map(|c| c.point), "{p}");
            assert_eq!(got.map(|c| c.feature), want.map(|c| c.feature), "{p}");
            if let Some(c) = got {
                last = Some(c.triangle);
            }
        }
    }
    assert!(narrow > 300 && wide > 100, "narrow {narrow}, wide {wide}");
}
