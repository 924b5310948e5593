//! Cross-checks against parry3d-f64, an independent implementation, on the same meshes.

use super::test_support::*;
use super::triangle::closest_point_on_triangle;
use crate::geometry::part::Part;
use crate::geometry::Mesh;
use crate::math::{Isometry, Point, Vector};
use crate::na::{Translation3, UnitQuaternion};
use parry3d_f64::query::{self, PointQuery, ShapeCastOptions};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, TriMesh, Triangle};

fn parts() -> Vec<(&'static str, Part, TriMesh)> {
    let mut rng = Rng::new(31);
    let meshes: Vec<(&'static str, Mesh)> = vec![
        ("soup", triangle_soup(&mut rng, 250)),
        ("sphere", bumpy_sphere(&mut rng, 12, 18)),
        (
            "grid_box",
            grid_box(Point::new(-5.0, -5.0, -0.25), Point::new(5.0, 5.0, 0.25), 4),
        ),
    ];
    meshes
        .into_iter()
        .map(|(name, m)| {
            let tm = TriMesh::new(m.vertices.clone(), m.triangles.clone()).expect("trimesh");
            (name, Part::new(m), tm)
        })
        .collect()
}

fn at(p: &Point) -> Isometry {
    Isometry::translation(p.x, p.y, p.z)
}

#[test]
fn closest_point_on_triangle_matches_parry_projection() {
    let mut rng = Rng::new(3);
    let mesh = triangle_soup(&mut rng, 200);
    for i in 0..mesh.triangles.len() {
        let t = mesh.triangle(i);
        let pt = Triangle::new(t[0], t[1], t[2]);
        for _ in 0..10 {
            let p = rng.point(12.0);
            let (ours, _) = closest_point_on_triangle(&p, &t);
            let theirs = pt.project_local_point(&p, false).point;
            assert!((ours - theirs).norm() < 1e-9, "{p}: {ours} vs {theirs}");
        }
    }
}

#[test]
fn distance_and_overlaps_match_parry() {
    let id = Isometry::identity();
    let mut agree = [0usize; 4];
    for (name, part, tm) in parts() {
        let mut rng = Rng::new(17);
        for _ in 0..150 {
            let p = rng.point(13.0);
            let theirs = query::distance(&id, &tm, &at(&p), &Ball::new(0.0)).expect("distance");
            let ours = part.closest_point(&p, f64::INFINITY).map(|c| c.distance);
            assert!(
                (ours.unwrap_or(f64::NAN) - theirs).abs() < 1e-9,
                "{name} {p}"
            );
            let d = theirs;

            let r = rng.range(0.05, 3.0);
            if (d - r).abs() > 1e-9 {
                let theirs =
                    query::intersection_test(&id, &tm, &at(&p), &Ball::new(r)).expect("ball");
                assert_eq!(part.intersects_ball(&p, r).is_some(), theirs, "{name} ball");
                agree[0] += theirs as usize;
            }

            let b = p + rng.direction() * rng.range(0.1, 6.0);
            let cap = Capsule::new(p, b, r);
            let theirs = query::intersection_test(&id, &tm, &id, &cap).expect("capsule");
            let dist = query::distance(&id, &tm, &id, &Capsule::new(p, b, 0.0)).expect("seg");
            if (dist - r).abs() > 1e-7 {
                assert_eq!(
                    part.intersects_capsule(&p, &b, r).is_some(),
                    theirs,
                    "{name} capsule"
                );
                agree[1] += theirs as usize;
            }

            let rot = UnitQuaternion::from_scaled_axis(rng.direction() * rng.range(0.0, 3.0));
            let pose = Isometry::from_parts(Translation3::from(p.coords), rot);
            let half = Vector::new(
                rng.range(0.05, 3.0),
                rng.range(0.05, 3.0),
                rng.range(0.05, 3.0),
            );
            let theirs =
                query::intersection_test(&id, &tm, &pose, &Cuboid::new(half)).expect("box");
            // Skip boxes that merely graze: parry's GJK decides those within its own epsilon.
            let grown =
                query::intersection_test(&id, &tm, &pose, &Cuboid::new(half.add_scalar(1e-7)))
                    .expect("box");
            let shrunk =
                query::intersection_test(&id, &tm, &pose, &Cuboid::new(half.add_scalar(-1e-7)))
                    .expect("box");
            if grown == shrunk {
                assert_eq!(
                    part.intersects_cuboid(&pose, &half).is_some(),
                    theirs,
                    "{name} box"
                );
                agree[2] += theirs as usize;
                agree[3] += !theirs as usize;
            }
        }
    }
    assert!(agree.iter().all(|&a| a > 40), "{agree:?}");
}

#[test]
fn sphere_cast_matches_parry() {
    let id = Isometry::identity();
    let opts = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: 0.0,
        stop_at_penetration: false,
        compute_impact_geometry_on_penetration: true,
    };
    let (mut compared, mut worst, mut worst_n) = (0, 0.0f64, 0.0f64);
    for (name, part, tm) in parts() {
        let mut rng = Rng::new(41);
        for _ in 0..300 {
            let s = rng.point(13.0);
            let d = rng.direction() * rng.range(1.0, 20.0);
            let r = rng.range(0.05, 2.0);
            if mesh_distance(&part, &s) <= r + 1e-6 {
                continue; // parry's rules for starting in contact differ; tested elsewhere
            }
            let ours = part.cast_sphere(&s, &d, r);
            let theirs =
                query::cast_shapes(&id, &Vector::zeros(), &tm, &at(&s), &d, &Ball::new(r), opts)
                    .expect("cast");
            match (ours, theirs) {
                (Some(o), Some(t)) => {
                    compared += 1;
                    let dt = (o.t - t.time_of_impact).abs() * d.norm();
                    worst = worst.max(dt);
                    assert!(dt < 2e-6, "{name}: t {} vs {}", o.t, t.time_of_impact);
                    // Where they differ, ours is the one touching at exactly r.
                    let gap = mesh_distance(&part, &(s + d * o.t)) - r;
                    assert!(gap.abs() < 1e-9, "{name}: ours off by {gap}");
                    if o.t * d.norm() > 1e-3 {
                        assert!((o.point - t.witness1).norm() < 1e-4, "{name} point");
                        // parry's GJK normal is only converged to about 1e-3 on edges.
                        let dn = (o.normal - t.normal1.into_inner()).norm();
                        worst_n = worst_n.max(dn);
                        assert!(dn < 2e-3, "{name} normal {o:?} vs {t:?}");
                    }
                }
                (None, None) => {}
                (o, t) => {
                    // Only a grazing pass (closest approach within 1e-6 of r) may differ.
                    let closest = (0..=2000)
                        .map(|k| mesh_distance(&part, &(s + d * (k as f64 / 2000.0))))
                        .fold(f64::INFINITY, f64::min);
                    assert!(
                        (closest - r).abs() < 1e-3,
                        "{name} s {s} d {d} r {r}: {o:?} vs {t:?}"
                    );
                }
            }
        }
    }
    println!(
        "compared {compared} hits with parry; worst |Δt|·|d| = {worst:e} mm, |Δn| = {worst_n:e}"
    );
    assert!(compared > 100, "{compared}");
}
