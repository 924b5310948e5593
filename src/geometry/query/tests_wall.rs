//! The haptic proxy's guarantees: never through a thin wall, free to slide along a face.

use super::test_support::*;
use crate::geometry::part::Part;
use crate::math::{Point, Vector};
use crate::na::{Rotation3, Unit};

/// A 40 × 40 × 0.5 mm closed slab, z ∈ [0, 0.5], finely meshed.
fn wall() -> Part {
    Part::new(grid_box(
        Point::new(-20.0, -20.0, 0.0),
        Point::new(20.0, 20.0, 0.5),
        16,
    ))
}

/// Moves the proxy by `motion`, sliding along what it hits (up to 4 contacts), as a
/// constraint-based haptic proxy does. Returns the new centre.
fn slide(part: &Part, mut p: Point, motion: Vector, r: f64) -> Point {
    let mut rest = motion;
    for _ in 0..4 {
        if rest.norm() < 1e-12 {
            break;
        }
        match part.cast_sphere(&p, &rest, r) {
            None => return p + rest,
            Some(h) => {
                p += rest * h.t;
                rest *= 1.0 - h.t;
                let into = rest.dot(&h.normal);
                if into < 0.0 {
                    rest -= h.normal * into;
                }
            }
        }
    }
    p
}

#[test]
fn thin_wall_is_never_crossed() {
    let part = wall();
    let mut rng = Rng::new(2024);
    let mut contacts = 0;
    for trial in 0..300 {
        let r = [1.0, 0.2, 0.05][trial % 3];
        // 1 mm/tick is 1 m/s; 5 mm for good measure. The walk stays within 18 mm of the
        // centre, so it cannot go round the wall's rim.
        let (step, steps) = [(1.0, 12), (1.0, 12), (5.0, 3)][trial / 3 % 3];
        let below = trial % 2 == 0;
        let side = if below { -1.0 } else { 1.0 };
        // Start clear of the wall on one side, 0 to 3 mm away.
        let face_z = if below { 0.0 } else { 0.5 };
        let z0 = face_z + side * (r + rng.range(0.0, 3.0));
        let mut p = Point::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), z0);
        let sliding = trial % 4 < 2;
        for _ in 0..steps {
            // Mostly towards the wall, from any angle down to grazing.
            let mut u = rng.direction();
            u.z = -side * u.z.abs().max(0.02);
            let motion = u.normalize() * step;
            let before = p;
            p = if sliding {
                slide(&part, p, motion, r)
            } else {
                part.cast_sphere(&p, &motion, r)
                    .map_or(p + motion, |h| p + motion * h.t)
            };
            if (p - (before + motion)).norm() > 1e-9 {
                contacts += 1;
            }
            // The centre stays on its side, at least r from the face (up to rounding).
            let clearance = side * (p.z - face_z);
            assert!(
                clearance >= r - 1e-9,
                "trial {trial}: crossed to z = {}",
                p.z
            );
            assert!(mesh_distance(&part, &p) >= r - 1e-9);
        }
    }
    assert!(contacts > 500, "{contacts}");
}

#[test]
fn resting_sphere_slides_freely_and_stops_when_pushed() {
    let r = 1.0;
    // Axis-aligned top face: distance exactly r.
    let part = wall();
    let p = Point::new(1.3, -2.1, 0.5 + r);
    for d in [Vector::new(0.7, 0.2, 0.0), Vector::new(-3.0, 1.0, 0.0)] {
        assert!(part.cast_sphere(&p, &d, r).is_none(), "tangential {d}");
    }
    assert!(
        part.cast_sphere(&p, &Vector::new(0.1, 0.0, 0.3), r)
            .is_none(),
        "away"
    );
    for d in [Vector::new(0.0, 0.0, -0.4), Vector::new(0.5, 0.3, -0.01)] {
        let h = part.cast_sphere(&p, &d, r).expect("pushing in is a hit");
        assert_eq!(h.t, 0.0);
        assert!((h.normal - Vector::z()).norm() < 1e-12, "{}", h.normal);
        assert!((part.facet_normal(h.triangle) - Vector::z()).norm() < 1e-12);
        assert!((h.point - Point::new(1.3, -2.1, 0.5)).norm() < 1e-12);
    }

    // A tilted slab: the resting distance r is only exact up to rounding, which the
    // tangent tolerance absorbs.
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector::new(0.3, -1.0, 0.4)), 0.7);
    let mut mesh = grid_box(
        Point::new(-20.0, -20.0, 0.0),
        Point::new(20.0, 20.0, 0.5),
        4,
    );
    for v in &mut mesh.vertices {
        *v = rot * *v;
    }
    let part = Part::new(mesh);
    let n = rot * Vector::z();
    let (t1, t2) = (rot * Vector::x(), rot * Vector::y());
    let mut rng = Rng::new(8);
    for _ in 0..50 {
        let on_face = rot * Point::new(rng.range(-10.0, 10.0), rng.range(-10.0, 10.0), 0.5);
        let p = on_face + n * r;
        let d = (t1 * rng.range(-1.0, 1.0) + t2 * rng.range(-1.0, 1.0)) * 2.0;
        let h = part.cast_sphere(&p, &d, r);
        assert!(
            h.is_none(),
            "tangential on tilted face {h:?} {} {} n {n} d {d} dn {}",
            d.dot(&n),
            mesh_distance(&part, &p) - r,
            h.map_or(0.0, |h| h.normal.dot(&d))
        );
        let h = part
            .cast_sphere(&p, &(d - n * 0.01), r)
            .expect("into the tilted face");
        assert!(h.t < 1e-6, "{}", h.t);
        assert!((h.normal - n).norm() < 1e-9);
    }
}

#[test]
fn hit_on_an_edge_and_a_corner_reports_the_right_normal() {
    let part = wall();
    let r = 0.5;
    // Straight down onto the slab's edge line at x = 20 from beyond it: edge contact.
    let s = Point::new(20.0 + 0.3, 0.0, 0.5 + 2.0);
    let h = part
        .cast_sphere(&s, &Vector::new(0.0, 0.0, -3.0), r)
        .expect("edge");
    let c = s + Vector::new(0.0, 0.0, -3.0) * h.t;
    assert!(
        (h.point - Point::new(20.0, 0.0, 0.5)).norm() < 1e-9,
        "{}",
        h.point
    );
    assert!(((c - h.point).norm() - r).abs() < 1e-12);
    assert!((h.normal - Vector::new(0.3, 0.0, 0.4).normalize()).norm() < 1e-9);
    // Diagonally onto the corner.
    let corner = Point::new(20.0, 20.0, 0.5);
    let dir = Vector::new(1.0, 1.0, 1.0).normalize();
    let s = corner + dir * 3.0;
    let h = part.cast_sphere(&s, &(-dir * 4.0), r).expect("corner");
    assert!((h.point - corner).norm() < 1e-9);
    assert!((h.t - (3.0 - r) / 4.0).abs() < 1e-12);
    assert!((h.normal - dir).norm() < 1e-9);
}
