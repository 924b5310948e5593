//! The contact query's touch list against brute force: it holds exactly the triangles
//! within its radius, and the sweeps it answers are the tree's.

use super::local::touch::{TouchCollector, TOUCH_CAPACITY};
use super::local::Neighbourhood;
use super::test_support::*;
use super::triangle::closest_point_on_triangle;
use crate::geometry::part::Part;
use crate::geometry::Mesh;
use crate::math::Point;

fn meshes() -> Vec<(&'static str, Mesh)> {
    let mut rng = Rng::new(53);
    vec![
        ("soup", triangle_soup(&mut rng, 300)),
        ("sphere", bumpy_sphere(&mut rng, 16, 22)),
        // Cells of 0.4 mm: more triangles near the ball than the scan keeps.
        (
            "fine_grid_box",
            grid_box(Point::new(-6.0, -4.0, -1.0), Point::new(6.0, 4.0, 1.5), 30),
        ),
    ]
}

/// A point just off a random triangle, at `off` from its centroid.
fn near_surface(part: &Part, rng: &mut Rng, off: f64) -> Point {
    let t = part
        .mesh()
        .triangle(rng.next_u64() as usize % part.triangle_count());
    let c = Point::from((t[0].coords + t[1].coords + t[2].coords) / 3.0);
    c + rng.direction() * off
}

#[test]
fn touch_list_holds_exactly_the_triangles_within_its_radius() {
    // From the tree, and from a neighbourhood (its triangle scan on the coarser meshes,
    // its subtrees on the fine one).
    let (mut lists, mut held, mut scanned) = (0, 0, 0);
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(5);
        let mut near = Neighbourhood::new();
        for i in 0..600 {
            let off = rng.range(0.3, 0.8);
            let p = near_surface(&part, &mut rng, off);
            let max = 0.5 + 1e-3;
            let collect = [0.5 + 1e-4, 0.5 + 0.05, 0.2, 2.0][i / 2 % 4];
            let (got, list) = if i % 2 == 0 {
                let mut c = TouchCollector::within(collect);
                let got = part.closest_point_collecting(&p, max, None, &[0], &mut c);
                (got, c.finish(&part, &p))
            } else {
                near.ensure(&part, &p, max, &[max + 0.3, max + 0.1]);
                let s0 = near.stats().scanned;
                let got = near.closest_point_touching(&part, &p, max, None, collect);
                scanned += (near.stats().scanned - s0) as usize;
                (got, *near.touch_list())
            };
            let want = part.closest_point_from(&p, max, None, &[0]);
            assert_eq!(
                got.map(|c| (c.triangle, c.point, c.distance)),
                want.map(|c| (c.triangle, c.point, c.distance)),
                "{name} {p}"
            );
            let radius = collect.min(max);
            let mut within: Vec<u32> = (0..part.triangle_count() as u32)
                .filter(|&t| {
                    let q = closest_point_on_triangle(&p, &part.mesh().triangle(t as usize)).0;
                    (p - q).norm_squared() <= radius * radius
                })
                .collect();
            let mut listed = list.triangles().to_vec();
            if list.radius < 0.0 {
                // Dropped only when they do not fit.
                assert!(within.len() > TOUCH_CAPACITY, "{name} {}", within.len());
                continue;
            }
            lists += 1;
            held += listed.len();
            listed.sort_unstable();
            within.sort_unstable();
            assert_eq!(listed, within, "{name} {p} r {radius}");
            assert_eq!((list.centre, list.radius), (p, radius));
        }
    }
    assert!(lists > 1200 && held > 1200, "{lists} {held}");
    assert!(scanned > 300, "{scanned}");
}

#[test]
fn sweeps_from_the_contact_point_match_brute_force() {
    // As the servo runs them: the contact query at a point, then sweeps from that point
    // (into the surface, along it, away), cut at t_max or not.
    let mut touched = 0;
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(9);
        let mut near = Neighbourhood::new();
        let r = 0.5;
        for i in 0..600 {
            // On the surface to within a few µm, as a stopped proxy is.
            let seed = near_surface(&part, &mut rng, 0.6);
            let Some(cp) = part.closest_point(&seed, f64::INFINITY) else {
                continue;
            };
            let away = (seed - cp.point).normalize();
            let p = cp.point + away * (r + [1e-6, 3e-5, 2e-4][i % 3]);
            near.ensure(&part, &p, r + 0.05, &[r + 0.8, r + 0.4, r + 0.2]);
            near.closest_point_touching(&part, &p, r + 1e-3, Some(cp.triangle), r + 1e-4);
            let d = (rng.direction() - away * rng.range(0.0, 1.5)) * rng.range(0.01, 1.0);
            let t_max = [1.0, 0.5, 1e-3][i % 3];
            let before = near.stats().touched;
            let got = near.cast_sphere_until(&part, &p, &d, r, Some(cp.triangle), t_max);
            touched += (near.stats().touched - before) as usize;
            let want = brute_cast(&part, &p, &d, r).filter(|w| w.t <= t_max);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => {
                    assert_eq!((g.triangle, g.t), (w.triangle, w.t), "{name} {p} {d}");
                    assert_eq!((g.point, g.normal), (w.point, w.normal), "{name}");
                }
                (g, w) => panic!("{name} {i} {p} {d}: {g:?} vs {w:?}"),
            }
        }
    }
    assert!(touched > 120, "{touched}");
}
