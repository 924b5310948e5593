//! The mouse stylus: a click on the part casts the tip ball along the picking ray to where
//! it first touches, then presses the virtual stylus a little into the surface through the
//! real servo (`Servo::tick`), so the servo's own contact logic — tip on the part, tip on the
//! table, or another component in invalid collision — decides whether the click captures
//! a measuring point ([`capture_click`]).

use crate::device::sample::MAIN_BUTTON;
use crate::device::DeviceSample;
use crate::haptics::{Contact, HapticScene, Servo};
use crate::math::{Point, Vector};
use crate::plan::capture::{capture_click_on, plan_magnets, ClickOutcome};
use crate::plan::Plan;

/// How far the stylus is pressed past first contact, mm.
pub const PRESS_DEPTH: f64 = 0.3;

/// Where the tip ball centre first touches the part along a ray (machine frame), and the
/// ray parameter (mm from `origin`); `None` when the ray misses within `max_distance`.
pub fn cast_tip(
    scene: &HapticScene,
    origin: &Point,
    dir: &Vector,
    max_distance: f64,
) -> Option<(Point, f64)> {
    let d = dir.try_normalize(0.0)?;
    let start = scene.part_pose_inv * origin;
    let motion = scene.part_pose_inv * (d * max_distance);
    let hit = scene
        .part
        .cast_sphere(&start, &motion, scene.assembly.tip_radius())?;
    let dist = hit.t * max_distance;
    Some((origin + d * dist, dist))
}

/// The mouse stylus' answer to a click.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// What the servo reported at the press.
    pub contact: Contact,
    /// Tip centre at first contact, machine frame.
    pub tip: Point,
    /// The servo's last output at the press: HIP and proxy (machine frame) and the force
    /// (N) it would send — the HIP ghost and the force arrow.
    pub hip: Point,
    pub proxy: Point,
    pub force: Vector,
}

impl Touch {
    /// Whether `other` draws as this one, to within `eps` mm: the same contact and
    /// component in collision, ghost and arrow shown alike, the tip, HIP and proxy within
    /// `eps`, and the force arrow's end (10 mm per newton) too. A servo settling by a
    /// fraction of a pixel then does not redraw the picture.
    pub fn draws_as(&self, other: &Touch, eps: f64) -> bool {
        let invalid = |t: &Touch| match t.contact {
            Contact::Invalid { collision, .. } => Some(collision.component),
            _ => None,
        };
        let ghost = |t: &Touch| (t.hip - t.proxy).norm() > 1e-6;
        let arrow = |t: &Touch| t.force.norm() > 1e-9;
        self.contact.label() == other.contact.label()
            && invalid(self) == invalid(other)
            && ghost(self) == ghost(other)
            && arrow(self) == arrow(other)
            && (self.tip - other.tip).norm() <= eps
            && (self.hip - other.hip).norm() <= eps
            && (self.proxy - other.proxy).norm() <= eps
            && (self.force - other.force).norm() * 10.0 <= eps
    }
}

/// Moves the stylus along the ray to the surface and presses; `None` when the ray misses
/// the part.
pub fn touch_along_ray(scene: &HapticScene, origin: &Point, dir: &Vector) -> Option<Touch> {
    let d = dir.try_normalize(0.0)?;
    let (tip, _) = cast_tip(scene, origin, &d, 1.0e6)?;
    let mut servo = Servo::new();
    let speed = 20.0;
    let approach = 2.0;
    // Start outside, then press in: the proxy sweeps to the surface and stops there.
    let steps = 8;
    let mut out = None;
    for i in 0..=steps {
        let s = -approach + (approach + PRESS_DEPTH) * i as f64 / steps as f64;
        let sample = DeviceSample {
            t: i as f64 * 1e-3,
            position: tip + d * s,
            velocity: d * speed,
            buttons: if i == steps { MAIN_BUTTON } else { 0 },
        };
        out = Some(servo.tick(scene, &sample));
    }
    let out = out?;
    Some(Touch {
        contact: out.contact,
        tip,
        hip: out.hip,
        proxy: out.proxy,
        force: out.force,
    })
}

/// A click on the part: touch, capture (or refuse), and refresh the scene's magnets.
pub fn click_capture(
    scene: &mut HapticScene,
    plan: &mut Plan,
    origin: &Point,
    dir: &Vector,
) -> Option<(ClickOutcome, Touch)> {
    let touch = touch_along_ray(scene, origin, dir)?;
    let r = scene.assembly.tip_radius();
    let outcome = capture_click_on(plan, &touch.contact, &scene.part, r);
    if let ClickOutcome::Captured(_) = outcome {
        let (points, lines) = plan_magnets(plan, scene.assembly.tip_radius());
        scene.set_magnets_part_frame(&points, &lines);
    }
    Some((outcome, touch))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::document::{machine_aabb, sample_part_path, Document};
    use crate::geometry::Units;

    #[test]
    fn a_touch_draws_as_another_only_within_the_tolerance_and_the_same_contact() {
        let p = Point::new(1.0, 2.0, 3.0);
        let a = Touch {
            contact: Contact::None,
            tip: p,
            hip: p - Vector::z() * 0.3,
            proxy: p,
            force: Vector::new(0.0, 0.0, 0.6),
        };
        let nudged = |d: Vector| Touch {
            proxy: a.proxy + d,
            tip: a.tip + d,
            hip: a.hip + d,
            ..a
        };
        assert!(a.draws_as(&a, 0.0));
        assert!(a.draws_as(&nudged(Vector::x() * 0.004), 0.005));
        assert!(!a.draws_as(&nudged(Vector::x() * 0.006), 0.005));
        // The HIP alone, the force arrow's end (10 mm/N), the contact, the ghost.
        assert!(!a.draws_as(
            &Touch {
                hip: a.hip + Vector::y() * 0.01,
                ..a
            },
            0.005
        ));
        let f = Touch {
            force: a.force + Vector::x() * 0.001,
            ..a
        };
        assert!(a.draws_as(&f, 0.011) && !a.draws_as(&f, 0.009));
        let tip = Contact::Tip(crate::haptics::TipContact {
            on: crate::haptics::collision::Obstacle::Table,
            point: p,
            normal: Vector::z(),
            point_part: p,
            normal_part: Vector::z(),
            triangle: None,
            depth: 0.0,
            push: Vector::z(),
            theta: 0.0,
        });
        assert!(!a.draws_as(&Touch { contact: tip, ..a }, 1.0));
        assert!(!a.draws_as(&Touch { hip: a.proxy, ..a }, 1.0));
    }

    #[test]
    fn a_click_from_above_captures_an_mp_on_the_top_face_and_a_miss_captures_nothing() {
        let d = Document::open_part(&sample_part_path(), Units::Mm).unwrap();
        let (mut scene, mut plan) = (d.scene().clone(), d.plan().clone());
        let bb = machine_aabb(&scene);
        let c = bb.center();
        // Straight down onto the middle of the top region: the tip lands on the part.
        let origin = Point::new(c.x, c.y, bb.max.z + 200.0);
        let (cast, _) = cast_tip(&scene, &origin, &-Vector::z(), 1e4).unwrap();
        let (outcome, touch) =
            click_capture(&mut scene, &mut plan, &origin, &-Vector::z()).unwrap();
        assert_eq!(outcome, ClickOutcome::Captured(1), "{:?}", touch.contact);
        assert_eq!(touch.tip, cast);
        let mp = &plan.points[0];
        // The MP lies under the tip ball: tip centre = MP + r n, in the part frame.
        let r = scene.assembly.tip_radius();
        let tip_part = scene.part_pose_inv * touch.tip;
        assert!((mp.point + mp.normal * r - tip_part).norm() < 0.05);
        assert!(mp.normal.z > 0.9, "top face normal {:?}", mp.normal);
        assert!(!scene.magnetic_points.is_empty());
        // A ray beside the part misses it.
        let away = Point::new(bb.max.x + 500.0, c.y, bb.max.z + 200.0);
        assert!(click_capture(&mut scene, &mut plan, &away, &-Vector::z()).is_none());
        assert_eq!(plan.points.len(), 1);
    }
}
