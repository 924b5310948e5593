//! What the operator feels: the proxy on the surface, axial vs radial stiffness, eq 1 on
//! invalid collisions, force caps, and the proxy against thin walls at 1 m/s.

mod common;

use common::{brute_closest, sample, scene, Rng};
use hvcmm::geometry::shapes::{box_mesh, bumpy_sphere};
use hvcmm::haptics::collision::Obstacle;
use hvcmm::haptics::{Contact, HapticScene, Servo, ServoEvent, ServoOutput};
use hvcmm::machine::Component;
use hvcmm::math::{Point, Vector};

/// Drives the HIP in a straight line from `a` to `b` at `speed` mm/s (1 kHz samples) and
/// returns the last output.
fn drive(servo: &mut Servo, scene: &HapticScene, a: Point, b: Point, speed: f64) -> ServoOutput {
    let d = b - a;
    let n = ((d.norm() / speed) * 1000.0).ceil().max(1.0) as usize;
    let v = d.normalize() * speed;
    let mut out = None;
    for k in 1..=n {
        let p = a + d * (k as f64 / n as f64);
        out = Some(servo.tick(scene, &sample(k as f64 / 1000.0, p, v, 0)));
    }
    out.unwrap()
}

fn block() -> hvcmm::geometry::Mesh {
    box_mesh(Point::new(-50.0, -50.0, 0.0), Point::new(50.0, 50.0, 50.0))
}

#[test]
fn proxy_rests_on_the_top_face_with_its_normal() {
    let sc = scene(block(), 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let mut servo = Servo::new();
    drive(
        &mut servo,
        &sc,
        Point::new(10.0, 5.0, 80.0),
        Point::new(10.0, 5.0, 60.0),
        50.0,
    );
    let out = drive(
        &mut servo,
        &sc,
        Point::new(10.0, 5.0, 60.0),
        Point::new(10.0, 5.0, 50.0 + r - 2.0),
        50.0,
    );
    assert!(
        (out.proxy.z - (50.0 + r)).abs() < 1e-5,
        "proxy {:?}",
        out.proxy
    );
    assert!((out.proxy.x - 10.0).abs() < 1e-9 && (out.proxy.y - 5.0).abs() < 1e-9);
    let Contact::Tip(t) = out.contact else {
        panic!("expected tip contact, got {:?}", out.contact)
    };
    assert_eq!(t.on, Obstacle::Part);
    assert!((t.point - Point::new(10.0, 5.0, 50.0)).norm() < 1e-9);
    assert!((t.normal - Vector::z()).norm() < 1e-12);
    assert!((t.depth - 2.0).abs() < 1e-5);
    // the force pushes the HIP back out, along +z
    assert!(out.force.z > 0.0 && out.force.x.abs() < 1e-9 && out.force.y.abs() < 1e-9);
}

#[test]
fn axial_press_feels_at_least_three_times_a_radial_one() {
    let sc = scene(block(), 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let speed = 20.0;
    // axial: down onto the top face
    let mut s1 = Servo::new();
    let top = drive(
        &mut s1,
        &sc,
        Point::new(0.0, 0.0, 70.0),
        Point::new(0.0, 0.0, 50.0 + r - 0.5),
        speed,
    );
    // radial: sideways into the +x face near its top edge, the stylus vertical (lower down,
    // the probe body above the tip would be inside the block: an invalid collision)
    let mut s2 = Servo::new();
    let side = drive(
        &mut s2,
        &sc,
        Point::new(70.0, 0.0, 45.0),
        Point::new(50.0 + r - 0.5, 0.0, 45.0),
        speed,
    );
    for out in [&top, &side] {
        let Contact::Tip(t) = out.contact else {
            panic!("no tip contact: {:?}", out.contact)
        };
        assert!((t.depth - 0.5).abs() < 1e-5, "depth {}", t.depth);
    }
    let (fa, fr) = (top.force.norm(), side.force.norm());
    assert!(fr > 0.0 && fa >= 3.0 * fr, "axial {fa} N vs radial {fr} N");
    assert!(
        side.force.x > 0.0,
        "radial force must push back out of the +x face"
    );
}

#[test]
fn tilted_probe_pressing_down_is_an_invalid_collision_of_the_body() {
    // A90: the stylus lies horizontal, so the probe body (wider than the tip ball) sinks
    // into the top face when the tip touches it.
    let sc = scene(block(), 90.0, 0.0);
    let r = sc.assembly.tip_radius();
    let mut servo = Servo::new();
    let a = Point::new(0.0, -30.0, 50.0 + r + 30.0);
    let b = Point::new(0.0, -30.0, 50.0 + r - 0.3);
    let d = b - a;
    let n = 400;
    let v = d / (n as f64 / 1000.0);
    let mut began = Vec::new();
    let mut last = None;
    for k in 1..=n {
        let out = servo.tick(
            &sc,
            &sample(k as f64 / 1000.0, a + d * (k as f64 / n as f64), v, 0),
        );
        for e in out.events.iter() {
            if let ServoEvent::InvalidBegin(c) = e {
                began.push(c);
            }
        }
        last = Some(out);
    }
    let out = last.unwrap();
    assert!(!began.is_empty(), "an InvalidBegin event");
    assert!(began
        .iter()
        .all(|c| c.component != Component::Tip && c.obstacle == Obstacle::Part));
    let Contact::Invalid { collision, .. } = out.contact else {
        panic!("{:?}", out.contact)
    };
    // the lowest colliding component of the chain is named: the body (the head knuckle,
    // wider still, touches too)
    assert_eq!(collision.component, Component::ProbeBody);
    assert_eq!(began.last(), Some(&collision));
    // eq 1: full device force against the motion
    let fmax = sc.device.max_force;
    assert!((out.force.norm() - fmax).abs() < 1e-9);
    assert!((out.force.normalize() + v.normalize()).norm() < 1e-9);
    // at rest the alert is still felt, at full force
    let held = servo.tick(&sc, &sample(1.0, b, Vector::zeros(), 0));
    assert!((held.force.norm() - fmax).abs() < 1e-9);
}

#[test]
fn forces_are_finite_and_capped_for_random_and_faulty_samples() {
    let sc = scene(block(), 0.0, 0.0);
    let fmax = sc.device.max_force;
    let mut servo = Servo::new();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut p = Point::new(0.0, 0.0, 80.0);
    let mut bad_events = 0;
    for k in 0..20_000u32 {
        let jump = if k % 97 == 0 { 60.0 } else { 1.5 };
        p += rng.unit_vector() * rng.range(0.0, jump);
        p.z = p.z.clamp(-20.0, 120.0);
        let mut pos = p;
        if k % 1013 == 0 {
            pos.x = f64::NAN;
        }
        if k % 1511 == 0 {
            pos.y = 1e300;
        }
        let v = rng.unit_vector() * rng.range(0.0, 1500.0);
        let out = servo.tick(&sc, &sample(k as f64 / 1000.0, pos, v, 0));
        assert!(
            out.force.iter().all(|c| c.is_finite()),
            "tick {k}: {:?}",
            out.force
        );
        assert!(
            out.force.norm() <= fmax + 1e-12,
            "tick {k}: {} N",
            out.force.norm()
        );
        if !pos.iter().all(|c| c.is_finite() && c.abs() < 1e6) {
            assert_eq!(out.force, Vector::zeros());
            bad_events += out
                .events
                .iter()
                .filter(|e| *e == ServoEvent::BadSample)
                .count();
        }
        assert!(out.proxy.iter().all(|c| c.is_finite()));
    }
    assert!(
        bad_events >= 10,
        "each faulty sample after a good one reports BadSample ({bad_events})"
    );
}

#[test]
fn proxy_never_crosses_a_half_millimetre_wall_at_one_metre_per_second() {
    // wall x in [-0.25, 0.25], 40 x 40 mm, standing on the table
    let wall = box_mesh(Point::new(-0.25, -20.0, 0.0), Point::new(0.25, 20.0, 40.0));
    let reference = wall.clone();
    let sc = scene(wall, 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let mut rng = Rng(42);
    for trial in 0..300 {
        let side = if trial % 2 == 0 { -1.0 } else { 1.0 };
        let a = Point::new(
            side * rng.range(r + 0.5, 15.0),
            rng.range(-15.0, 15.0),
            rng.range(r + 2.0, 35.0),
        );
        let b = Point::new(
            -side * rng.range(r + 0.5, 15.0),
            rng.range(-15.0, 15.0),
            rng.range(r + 2.0, 35.0),
        );
        let mut servo = Servo::new();
        servo.tick(&sc, &sample(0.0, a, Vector::zeros(), 0));
        let out = drive(&mut servo, &sc, a, b, 1000.0);
        assert!(
            out.proxy.x * side > 0.25,
            "trial {trial}: proxy crossed to {:?}",
            out.proxy
        );
        let (d, _, _) = brute_closest(&reference, &out.proxy);
        assert!(d >= r - 1e-9, "trial {trial}: proxy inside by {}", r - d);
        // and back again, the other way
        let back = drive(&mut servo, &sc, b, a, 1000.0);
        assert!(back.proxy.x * side > 0.25);
    }
}

#[test]
fn table_stops_the_tip_and_counts_as_machine_contact() {
    let sc = scene(block(), 0.0, 0.0);
    let r = sc.assembly.tip_radius();
    let mut servo = Servo::new();
    let out = drive(
        &mut servo,
        &sc,
        Point::new(80.0, 0.0, 30.0),
        Point::new(80.0, 0.0, r - 1.0),
        50.0,
    );
    assert!((out.proxy.z - r).abs() < 1e-5);
    match out.contact {
        Contact::Tip(t) => assert_eq!(t.on, Obstacle::Table),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_hand_below_the_table_under_a_part_searches_the_part_only_up_to_the_table() {
    // A ball of a part resting on the table (point contact at the bottom), the proxy on
    // the table beside it, the stylus clear of it, the hand 3 mm below the table. Each tick's
    // sweep towards the hand meets the table at once; the part is searched only up to
    // there, in the servo's neighbourhood — a sweep of the whole motion (4 mm, more than
    // the neighbourhood holds, and hitting nothing) went to the whole tree every tick.
    let sc = scene(
        bumpy_sphere(Point::new(0.0, 0.0, 10.0), 10.0, 0.0, 96, 64),
        0.0,
        0.0,
    );
    let r = sc.assembly.tip_radius();
    let mut servo = Servo::new();
    let start = Point::new(12.0, -3.0, -3.0);
    drive(&mut servo, &sc, Point::new(12.0, -3.0, 30.0), start, 50.0);
    let before = servo.near_stats();
    let n = 1000;
    for k in 1..=n {
        let hip = start + Vector::y() * (6.0 * k as f64 / n as f64);
        let out = servo.tick(&sc, &sample(k as f64 / 1000.0, hip, Vector::y() * 6.0, 0));
        assert!((out.proxy.z - r).abs() < 1e-5, "tick {k}: {}", out.proxy);
        assert!(
            (out.proxy.xy() - hip.xy()).norm() < 1e-9,
            "tick {k}: {}",
            out.proxy
        );
        assert!(
            matches!(out.contact, Contact::Tip(t) if t.on == Obstacle::Table),
            "{:?}",
            out.contact
        );
    }
    let after = servo.near_stats();
    assert_eq!(after.ensures - before.ensures, n as u64);
    assert_eq!(after.tree, before.tree, "{before:?} -> {after:?}");
}
