//! The swept check of path segments: the whole assembly, continuous (thin walls between
//! the ends are found), the first contact located, approach lines allowed to touch at the
//! MP end only.

mod common;

use common::{scene, Rng};
use hvcmm::geometry::shapes::{box_mesh, bumpy_sphere};
use hvcmm::haptics::collision::{invalid_contact, Obstacle};
use hvcmm::machine::Component;
use hvcmm::math::{Point, Vector};
use hvcmm::path::check::{check_segment, segment_clear, SegmentKind};

fn wall() -> hvcmm::geometry::Mesh {
    box_mesh(Point::new(-0.25, -20.0, 0.0), Point::new(0.25, 20.0, 40.0))
}

#[test]
fn a_half_millimetre_wall_between_the_ends_is_found_and_located() {
    let sc = scene(wall(), 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let (a, b) = (Point::new(-10.0, 0.0, 20.0), Point::new(10.0, 0.0, 20.0));
    let c = check_segment(&sc, &a, &b, SegmentKind::Travel).expect("collision");
    assert_eq!((c.component, c.obstacle), (Component::Tip, Obstacle::Part));
    assert!(
        (c.tip_center.x - (-0.25 - r)).abs() < 2e-4,
        "{:?}",
        c.tip_center
    );
    assert!((c.t - (10.0 - 0.25 - r) / 20.0).abs() < 1e-5);
    assert!(!segment_clear(&sc, &a, &b, SegmentKind::Travel));
}

#[test]
fn the_whole_assembly_is_checked_not_just_the_tip() {
    // A90: the stylus lies along +y and the probe body (ø13.2) hangs lower than the tip
    // ball's top; the tip passes 1 mm over the wall but the body does not.
    let sc = scene(wall(), 90.0, 0.0);
    let r = sc.assembly.tip_radius();
    let z = 40.0 + r + 1.0;
    let (a, b) = (Point::new(-15.0, -30.0, z), Point::new(15.0, -30.0, z));
    let c = check_segment(&sc, &a, &b, SegmentKind::Travel).expect("the body hits the wall");
    assert_ne!(c.component, Component::Tip);
    assert_eq!(c.obstacle, Obstacle::Part);
    // well above, everything is clear
    let up = Vector::new(0.0, 0.0, 40.0);
    assert!(segment_clear(
        &sc,
        &(a + up),
        &(b + up),
        SegmentKind::Travel
    ));
    // with the head at A0 the same low pass is clear (nothing hangs below the tip)
    let sc0 = scene(wall(), 0.0, 0.0);
    assert!(segment_clear(&sc0, &a, &b, SegmentKind::Travel));
}

#[test]
fn approach_lines_may_touch_at_the_mp_end_only() {
    let block = box_mesh(Point::new(-50.0, -50.0, 0.0), Point::new(50.0, 50.0, 50.0));
    let sc = scene(block, 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let touch = Point::new(10.0, 10.0, 50.0 + r);
    let op = Point::new(10.0, 10.0, 55.0);
    assert!(segment_clear(&sc, &op, &touch, SegmentKind::Approach));
    assert!(!segment_clear(&sc, &op, &touch, SegmentKind::Travel));
    // an approach that ends 0.1 mm inside is a collision
    let deep = touch - Vector::new(0.0, 0.0, 0.1);
    assert!(!segment_clear(&sc, &op, &deep, SegmentKind::Approach));
}

#[test]
fn going_below_the_table_top_is_a_machine_collision() {
    let sc = scene(wall(), 0.0, 0.0);
    let c = check_segment(
        &sc,
        &Point::new(30.0, 0.0, 10.0),
        &Point::new(30.0, 0.0, -10.0),
        SegmentKind::Travel,
    )
    .unwrap();
    assert_eq!(c.obstacle, Obstacle::Table);
    assert!((c.tip_center.z - sc.assembly.tip_radius()).abs() < 2e-4);
}

#[test]
fn sweep_finds_everything_dense_sampling_finds_and_no_later() {
    let center = Point::new(0.0, 0.0, 40.0);
    let sc = scene(bumpy_sphere(center, 25.0, 0.08, 96, 48), 45.0, 90.0);
    let mut rng = Rng(99);
    let (mut hits, mut agree) = (0, 0);
    for _ in 0..120 {
        let a = center + rng.unit_vector() * rng.range(28.0, 60.0);
        let b = center + rng.unit_vector() * rng.range(28.0, 60.0);
        let swept = check_segment(&sc, &a, &b, SegmentKind::Travel);
        let n = 1500;
        let sampled = (0..=n).map(|k| k as f64 / n as f64).find(|&t| {
            let p = a + (b - a) * t;
            let tip_hit = sc
                .part
                .intersects_ball(&p, sc.assembly.tip_radius())
                .is_some()
                || p.z < sc.assembly.tip_radius();
            tip_hit || invalid_contact(&sc, &p).is_some()
        });
        if let Some(ts) = sampled {
            let c = swept.expect("sampling found a collision the sweep missed");
            assert!(
                c.t <= ts + 1e-9,
                "sweep's first contact {} after a sampled one {ts}",
                c.t
            );
            hits += 1;
        }
        agree += usize::from(swept.is_some() == sampled.is_some());
    }
    assert!(
        hits > 20,
        "the cases must collide often enough to test ({hits})"
    );
    assert!(agree >= 116, "{agree}/120");
}
