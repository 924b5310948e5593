//! The warm-started queries (hinted closest point, segment distance) against brute force,
//! on random points and along coherent trajectories with hints from the previous answer.

use super::test_support::*;
use super::triangle::segment_triangle_distance_squared;
use crate::geometry::part::Part;
use crate::geometry::Mesh;
use crate::math::Point;

fn meshes() -> Vec<(&'static str, Mesh)> {
    let mut rng = Rng::new(41);
    vec![
        ("soup", triangle_soup(&mut rng, 300)),
        ("sphere", bumpy_sphere(&mut rng, 16, 22)),
        (
            "grid_box",
            grid_box(Point::new(-6.0, -4.0, -1.0), Point::new(6.0, 4.0, 1.5), 6),
        ),
    ]
}

/// Lexicographic minimum of (squared distance, index) over all triangles.
fn brute_segment(part: &Part, a: &Point, b: &Point, max: f64) -> Option<(u32, f64)> {
    let mut best: Option<(u32, f64)> = None;
    for i in 0..part.triangle_count() {
        let d2 = segment_triangle_distance_squared(a, b, &part.mesh().triangle(i));
        if d2 <= max * max && best.is_none_or(|(_, b)| d2 < b) {
            best = Some((i as u32, d2));
        }
    }
    best
}

#[test]
fn segment_distance_matches_brute_force_with_and_without_hints() {
    let mut found = 0;
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(8);
        let mut hint = None;
        let mut a = rng.point(12.0);
        for i in 0..300 {
            // alternate random jumps with small coherent moves
            a = if i % 3 == 0 {
                rng.point(14.0)
            } else {
                a + rng.direction() * 0.3
            };
            let b = a + rng.direction() * rng.range(0.0, 10.0);
            let max = [f64::INFINITY, 1.0, 3.0][i % 3];
            let want = brute_segment(&part, &a, &b, max);
            for h in [None, hint, Some((i * 7 % part.triangle_count()) as u32)] {
                let got = part.segment_distance_hinted(&a, &b, max, h);
                match (got, want) {
                    (None, None) => {}
                    (Some(g), Some((t, d2))) => {
                        assert_eq!(g.triangle, t, "{name} {a} {b} hint {h:?}");
                        assert!((g.distance - d2.sqrt()).abs() <= 1e-12, "{name}");
                    }
                    (g, w) => panic!("{name} {a} {b} max {max}: {g:?} vs {w:?}"),
                }
            }
            if let Some(g) = part.segment_distance(&a, &b, max) {
                hint = Some(g.triangle);
                found += 1;
            }
        }
    }
    assert!(found > 300, "{found}");
    let part = Part::new(Mesh::default());
    assert!(part
        .segment_distance(&Point::origin(), &Point::new(1.0, 0.0, 0.0), f64::INFINITY)
        .is_none());
}

#[test]
fn hinted_closest_point_matches_brute_force_along_a_trajectory() {
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(19);
        let mut p = rng.point(8.0);
        let mut hint = None;
        for i in 0..600 {
            p += rng.direction() * 0.2;
            if i % 50 == 0 {
                p = rng.point(12.0);
            }
            let max = [f64::INFINITY, 2.0][i % 2];
            let want = brute_closest(&part, &p, max);
            for h in [hint, Some(0), Some(u32::MAX)] {
                let got = part.closest_point_hinted(&p, max, h);
                match (got, want) {
                    (None, None) => {}
                    (Some(g), Some(w)) => {
                        assert_eq!(g.triangle, w.triangle, "{name} {p} hint {h:?}");
                        assert_eq!(g.feature, w.feature);
                        assert!((g.distance - w.distance).abs() <= 1e-12);
                        assert!((g.point - w.point).norm() <= 1e-12);
                    }
                    (g, w) => panic!("{name} {p} max {max}: {g:?} vs {w:?}"),
                }
            }
            hint = part.closest_point(&p, f64::INFINITY).map(|c| c.triangle);
        }
    }
}

#[test]
fn swept_capsule_pruning_matches_brute_force() {
    use super::swept::triangle_triangle_distance_squared;
    let mut hits = [0usize; 2];
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(77);
        for _ in 0..300 {
            let p = rng.point(13.0);
            let q = p + rng.direction() * rng.range(0.0, 9.0);
            let d = rng.direction() * rng.range(0.0, 12.0);
            let r = rng.range(0.0, 2.0);
            let quad = [p, q, q + d, p + d];
            let halves = [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]];
            let brute = (0..part.triangle_count()).any(|i| {
                let t = part.mesh().triangle(i);
                halves
                    .iter()
                    .any(|h| triangle_triangle_distance_squared(h, &t) <= r * r)
            });
            let got = part.intersects_swept_capsule(&p, &q, &d, r);
            assert_eq!(got.is_some(), brute, "{name} {p} {q} {d} {r}");
            hits[usize::from(brute)] += 1;
        }
    }
    assert!(hits[0] > 100 && hits[1] > 100, "{hits:?}");
}

#[test]
fn neighbourhood_queries_match_brute_force_along_a_walk() {
    use super::local::Neighbourhood;
    let mut local_casts = 0;
    let mut scanned = 0;
    // A fine mesh too, on which the larger radii hold too many triangles for the scan.
    let mut all = meshes();
    all.push(("fine_sphere", bumpy_sphere(&mut Rng::new(3), 60, 80)));
    for (name, mesh) in all {
        let part = Part::new(mesh);
        let mut rng = Rng::new(5);
        let mut near = Neighbourhood::new();
        let mut p = rng.point(10.0);
        for i in 0..800 {
            p += rng.direction() * 0.15;
            if i % 100 == 0 {
                p = rng.point(12.0);
            }
            let r = 0.5;
            let d = rng.direction() * rng.range(0.0, 0.4);
            near.ensure(&part, &p, d.norm() + r + 1e-6, &[r + 2.0, r + 1.0, r + 0.5]);
            let covered = near.covers(&part, &p, d.norm() + r + 1e-6);
            local_casts += usize::from(covered);
            scanned += usize::from(covered && near.has_triangles());
            let got = near.cast_sphere(&part, &p, &d, r);
            let want = brute_cast(&part, &p, &d, r);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => {
                    assert_eq!(g.triangle, w.triangle, "{name} {p}");
                    assert_eq!(g.t, w.t, "{name} {p}");
                    assert_eq!(g.normal, w.normal);
                }
                (g, w) => panic!("{name} {p} {d}: {g:?} vs {w:?}"),
            }
            let max = rng.range(0.2, 1.5);
            let got = near.closest_point(&part, &p, max, None);
            let want = brute_closest(&part, &p, max);
            assert_eq!(got.map(|c| c.triangle), want.map(|c| c.triangle), "{name}");
            assert_eq!(got.map(|c| c.point), want.map(|c| c.point), "{name}");
        }
        // A neighbourhood of one part never answers for another.
        let other = Part::new(part.mesh().clone());
        assert!(!near.covers(&other, &p, 0.0) || near.is_empty());
    }
    assert!(local_casts > 1000, "{local_casts}");
    // Both local modes ran: the triangle scan and the subtree search.
    assert!(
        scanned > 500 && scanned < local_casts,
        "{scanned} of {local_casts}"
    );
}

#[test]
fn refills_centred_ahead_last_longer_and_stay_exact_when_the_motion_turns_back() {
    use super::local::{Neighbourhood, LEAD};
    use crate::math::Vector;
    let part = Part::new(grid_box(
        Point::new(-6.0, -4.0, -1.0),
        Point::new(6.0, 4.0, 1.5),
        6,
    ));
    let (r, extra) = (0.5, 1.0);
    let mut near = Neighbourhood::new();
    let mut p = Point::new(-5.0, 0.3, 1.9);
    let dir = Vector::new(1.0, 0.1, -0.05).normalize();
    let step = 0.05;
    let mut refills_at = Vec::new();
    for i in 0..300 {
        // Out along `dir`, then straight back (the lead then points the wrong way).
        p += if i < 150 { dir * step } else { -dir * step };
        let d = Vector::new(0.02, -0.03, -0.6);
        let reach = d.norm() + r + 1e-6;
        if !near.covers(&part, &p, reach) {
            refills_at.push(i);
        }
        assert!(near.ensure(&part, &p, reach, &[r + extra]));
        assert!(near.covers(&part, &p, reach));
        let got = near.cast_sphere(&part, &p, &d, r);
        let want = brute_cast(&part, &p, &d, r);
        assert_eq!(
            got.map(|h| (h.triangle, h.t)),
            want.map(|h| (h.triangle, h.t))
        );
        let got = near.closest_point(&part, &p, 1.2, None);
        let want = brute_closest(&part, &p, 1.2);
        assert_eq!(
            got.map(|c| (c.triangle, c.point)),
            want.map(|c| (c.triangle, c.point))
        );
    }
    // Away from the turn, a refill on the straight walk lasts past the room a ball
    // centred on the point would have (r + extra - reach), thanks to the lead.
    let room = r + extra - (0.6f64.hypot(0.036) + r + 1e-6);
    let straight: Vec<_> = refills_at
        .windows(2)
        .filter(|w| w[0] > 0 && w[1] < 150)
        .collect();
    assert!(!straight.is_empty(), "{refills_at:?}");
    for w in straight {
        let travelled = (w[1] - w[0]) as f64 * step;
        assert!(travelled > room * (1.0 + LEAD * 0.9), "{refills_at:?}");
    }
}

#[test]
fn sweeps_that_leave_the_neighbourhood_match_brute_force() {
    use super::local::Neighbourhood;
    let mut answered_inside = 0;
    let mut left = 0;
    for (name, mesh) in meshes() {
        let part = Part::new(mesh);
        let mut rng = Rng::new(17);
        let mut near = Neighbourhood::new();
        for i in 0..600 {
            let p = if i % 3 == 0 {
                rng.point(10.0)
            } else {
                // Near the surface: a point just off a random triangle.
                let t = part
                    .mesh()
                    .triangle(rng.next_u64() as usize % part.triangle_count());
                let c = Point::from((t[0].coords + t[1].coords + t[2].coords) / 3.0);
                c + rng.direction() * rng.range(0.45, 0.7)
            };
            let r = 0.5;
            // Refilled for a short reach only; the sweeps go much farther.
            near.ensure(&part, &p, r + 0.05, &[r + 0.8, r + 0.4, r + 0.2]);
            let d = rng.direction() * rng.range(0.05, 3.0);
            let full = near.covers(&part, &p, d.norm() + r + 1e-6);
            let got = near.cast_sphere_hinted(&part, &p, &d, r, None);
            let want = brute_cast(&part, &p, &d, r);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => {
                    assert_eq!((g.triangle, g.t), (w.triangle, w.t), "{name} {p} {d}");
                    assert_eq!(g.normal, w.normal, "{name}");
                    assert_eq!(g.point, w.point, "{name}");
                    // Hit within the part of the sweep the neighbourhood holds.
                    if !full && near.has_triangles() && near.covers(&part, &(p + d * w.t), r + 1e-6)
                    {
                        answered_inside += 1;
                    }
                }
                (g, w) => panic!("{name} {p} {d}: {g:?} vs {w:?}"),
            }
            left += usize::from(!full);
        }
    }
    assert!(left > 500, "{left}");
    assert!(answered_inside > 50, "{answered_inside}");
}

#[test]
fn sweeps_bounded_early_match_brute_force_up_to_the_bound() {
    use super::local::Neighbourhood;
    // Each sweep is cut at `t_max` (as the proxy cuts the part's sweep where the ball
    // meets the table): the hit is the brute-force one where that is at t ≤ t_max, else
    // none — from the tree, from the neighbourhood's triangles and from its subtrees.
    let (mut hits, mut cut, mut from_near, mut subtree_only) = (0, 0, 0, 0);
    let mut all = meshes();
    // Cells of 0.4 mm: too many triangles near the ball for the scan.
    let fine = grid_box(Point::new(-6.0, -4.0, -1.0), Point::new(6.0, 4.0, 1.5), 30);
    all.push(("fine_grid_box", fine));
    for (name, mesh) in all {
        let part = Part::new(mesh);
        let mut rng = Rng::new(23);
        // A scanning neighbourhood (few triangles, small radii) and one too large for
        // the scan (its subtrees only, mostly).
        let mut near = Neighbourhood::new();
        let mut subtrees = Neighbourhood::new();
        for i in 0..600 {
            let t = part
                .mesh()
                .triangle(rng.next_u64() as usize % part.triangle_count());
            let c = Point::from((t[0].coords + t[1].coords + t[2].coords) / 3.0);
            let p = c + rng.direction() * rng.range(0.45, 0.7);
            let r = 0.5;
            let d = rng.direction() * rng.range(0.05, 4.0);
            let t_max = [0.0, 1e-9, 0.02, 0.1, 0.3, 0.7, 1.0][i % 7];
            let want = brute_cast(&part, &p, &d, r);
            let want_cut = want.filter(|w| w.t <= t_max);
            hits += usize::from(want.is_some());
            cut += usize::from(want.is_some() && want_cut.is_none());
            near.ensure(&part, &p, r + 0.05, &[r + 0.8, r + 0.4, r + 0.2]);
            subtrees.fill(&part, &p, r + 2.5);
            subtree_only += usize::from(!subtrees.has_triangles());
            let before = near.stats().tree + subtrees.stats().tree;
            let got = [
                part.cast_sphere_from(&p, &d, r, &[0], None, t_max),
                near.cast_sphere_until(&part, &p, &d, r, None, t_max),
                subtrees.cast_sphere_until(&part, &p, &d, r, None, t_max),
            ];
            let after = near.stats().tree + subtrees.stats().tree;
            from_near += usize::from(after == before && d.norm() > 1.0);
            for (k, g) in got.iter().enumerate() {
                match (g, &want_cut) {
                    (None, None) => {}
                    (Some(g), Some(w)) => {
                        assert_eq!((g.triangle, g.t), (w.triangle, w.t), "{name} {k} {p} {d}");
                        assert_eq!((g.point, g.normal), (w.point, w.normal), "{name} {k}");
                    }
                    (g, w) => panic!("{name} {k} {p} {d} {t_max}: {g:?} vs {w:?}"),
                }
            }
        }
    }
    // Some hits lie beyond the cut, and long sweeps cut short stay in the neighbourhoods.
    assert!(hits > 300 && cut > 50, "{hits} {cut}");
    assert!(from_near > 100, "{from_near}");
    assert!(subtree_only > 300, "{subtree_only}");
}
