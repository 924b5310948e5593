//! The tree's thick disks (`bvh::disk`): they hold their nodes' triangles, their distance
//! and sweep bounds never exceed the exact ones, and on a fine smooth surface they are
//! far thinner than the boxes.

use super::test_support::{bumpy_sphere, triangle_soup, Rng};
use super::triangle::segment_triangle_distance_squared;
use crate::geometry::bvh::{NodeDisk, EXACT_DISK_MAX};
use crate::geometry::part::Part;
use crate::geometry::shapes::height_field;
use crate::geometry::Mesh;
use crate::math::{Point, Vector};

/// Each node's triangles' corners, by walking its subtree.
fn node_corners(part: &Part, node: usize) -> Vec<[Point; 3]> {
    let nodes = part.bvh().nodes();
    let mut out = Vec::new();
    let mut stack = vec![node];
    while let Some(i) = stack.pop() {
        let n = &nodes[i];
        if n.is_leaf() {
            out.extend(part.leaf(n).map(|(_, c)| *c));
        } else {
            stack.extend([n.first as usize, n.first as usize + 1]);
        }
    }
    out
}

/// Height and lateral distance of `p` in the disk's frame, as the bounds compute them.
fn frame(d: &NodeDisk, p: &Point) -> (f64, f64) {
    let c = d.centre.map(f64::from);
    let n = d.normal.map(f64::from);
    let v = [p.x - c[0], p.y - c[1], p.z - c[2]];
    let h = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
    let lat = [0, 1, 2].map(|i| v[i] - h * n[i]);
    (h, lat.iter().map(|x| x * x).sum::<f64>().sqrt())
}

/// The test parts: a bumpy sphere, a fine height field far from the origin (rounding),
/// a random soup (folded, nothing smooth), a tilted fine plane.
fn parts() -> Vec<(&'static str, Part)> {
    let mut rng = Rng::new(41);
    // Turned 45° about x: its boxes are as tall as they are wide.
    let mut far = height_field(40, 0.05, 0.005);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for v in &mut far.vertices {
        *v = Point::new(v.x, h * (v.y - v.z), h * (v.y + v.z)) + Vector::new(1200.0, -800.0, 350.0);
    }
    let mut tilted = height_field(30, 0.1, 0.0);
    for v in &mut tilted.vertices {
        *v = Point::new(v.x, v.y * 0.6, v.y * 0.8 + 0.3 * v.x);
    }
    vec![
        ("sphere", Part::new(bumpy_sphere(&mut rng, 30, 40))),
        ("far field", Part::new(far)),
        ("soup", Part::new(triangle_soup(&mut rng, 400))),
        ("tilted plane", Part::new(tilted)),
    ]
}

#[test]
fn every_disk_holds_its_nodes_triangles() {
    for (name, part) in parts() {
        let disks = part.disks();
        assert_eq!(disks.len(), part.bvh().nodes().len(), "{name}");
        let mut bounded = 0;
        for (i, d) in disks.iter().enumerate() {
            if !d.is_bound() {
                continue;
            }
            bounded += 1;
            let tris = node_corners(&part, i);
            let mut widest = 0.0f64;
            for p in tris.iter().flatten() {
                let (h, l) = frame(d, p);
                assert!(
                    h.abs() <= f64::from(d.half_thickness),
                    "{name} node {i}: h {h}"
                );
                assert!(l <= f64::from(d.radius), "{name} node {i}: lateral {l}");
                widest = widest.max(l);
            }
            // A small node's disk is its corners' own: no wider than rounding allows.
            if tris.len() <= EXACT_DISK_MAX {
                let r = f64::from(d.radius);
                assert!(
                    r <= widest * (1.0 + 1e-5) + 1e-5,
                    "{name} node {i}: {r} > {widest}"
                );
            }
        }
        // Only the soup's folded nodes go without a disk.
        assert!(
            bounded * 10 >= disks.len() * 9 || name == "soup",
            "{name}: {bounded}"
        );
    }
}

#[test]
fn disks_on_smooth_fine_surfaces_are_far_thinner_than_boxes() {
    for (name, part) in parts()
        .into_iter()
        .filter(|(n, _)| n.contains("field") || n.contains("plane"))
    {
        let (mut thin, mut leaves) = (0, 0);
        for (node, d) in part.bvh().nodes().iter().zip(part.disks()) {
            let (lo, hi) = node.bounds();
            let smallest = (0..3).map(|i| hi[i] - lo[i]).fold(f64::INFINITY, f64::min);
            if node.is_leaf() {
                leaves += 1;
                thin += usize::from(2.0 * f64::from(d.half_thickness) < 0.2 * smallest);
            }
            if name == "tilted plane" {
                // Coplanar all the way up: thickness only from rounding.
                assert!(d.half_thickness < 1.0e-4, "{name}: {}", d.half_thickness);
            }
        }
        assert!(
            thin * 10 > leaves * 9,
            "{name}: {thin} of {leaves} leaves thin"
        );
    }
}

#[test]
fn disk_bounds_never_exceed_the_exact_distances() {
    let mut rng = Rng::new(7);
    let mut checked = (0, 0);
    for (name, part) in parts() {
        let disks = part.disks();
        let centre = part.aabb().min + (part.aabb().max - part.aabb().min) * 0.5;
        let size = (part.aabb().max - part.aabb().min).norm();
        for _ in 0..300 {
            let i = (rng.next_u64() % disks.len() as u64) as usize;
            let tris = node_corners(&part, i);
            let p = centre + rng.direction() * rng.range(0.0, 0.7 * size);
            let m = rng.direction() * rng.range(0.0, 0.5 * size);
            let near = |a: &Point, b: &Point| {
                tris.iter()
                    .map(|t| segment_triangle_distance_squared(a, b, t))
                    .fold(f64::INFINITY, f64::min)
            };
            let exact = near(&p, &p);
            assert!(
                disks[i].distance_squared_below(&p) <= exact,
                "{name} node {i}"
            );
            let margin = rng.range(0.0, 0.3 * size);
            let t_max = rng.range(0.2, 1.0);
            let end = p + m * t_max;
            match disks[i].sweep_entry(&p, &[m.x, m.y, m.z], margin, t_max) {
                None => {
                    assert!(near(&p, &end) > margin * margin, "{name} node {i}: missed");
                    checked.0 += 1;
                }
                Some(t) => {
                    assert!((0.0..=t_max).contains(&t), "{name}: {t}");
                    if t > 0.0 {
                        let before = near(&p, &(p + m * t));
                        assert!(before >= margin * margin * (1.0 - 1e-9), "{name} node {i}");
                        checked.1 += 1;
                    }
                }
            }
        }
    }
    // Both outcomes were exercised.
    assert!(checked.0 > 50 && checked.1 > 5, "{checked:?}");
}

#[test]
fn an_empty_or_degenerate_part_has_disks_that_bound_nothing() {
    let empty = Part::new(Mesh::default());
    assert!(empty.disks().is_empty());
    let flat = Part::new(Mesh {
        vertices: vec![
            Point::origin(),
            Point::new(1.0, 0.0, 0.0),
            Point::new(2.0, 0.0, 0.0),
        ],
        triangles: vec![[0, 1, 2]],
    });
    let d = &flat.disks()[0];
    assert!(!d.is_bound());
    assert_eq!(d.distance_squared_below(&Point::new(5.0, 5.0, 5.0)), 0.0);
}
