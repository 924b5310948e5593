//! The operator's check (paper §3.2): tracing a segment with the stylus under magnetic-line
//! guidance marks it colliding where the servo reports a collision on it — any component
//! other than the tip touching something near a segment, or the tip touching the part on a
//! guiding segment's line.

use super::plan_check::touch_position;
use crate::haptics::collision::Obstacle;
use crate::haptics::Contact;
use crate::machine::Component;
use crate::math::Point;
use crate::plan::{Plan, SegmentCollision, SegmentRef, SegmentStatus};

/// How close to a guiding segment's line the tip proxy must be for its contact with the
/// part to count as a collision on that segment, mm.
pub const TIP_TRACE_TOLERANCE: f64 = 0.05;

/// The segment a servo contact marks as colliding, if any: for an invalid contact, the
/// nearest segment within `reach` of the proxy; for a tip contact with the part, a
/// guiding segment passing within [`TIP_TRACE_TOLERANCE`]. Segments already marked
/// colliding are left alone (the first contact stays). `proxy` is in the part frame.
pub fn traced_collision(
    plan: &Plan,
    tip_radius: f64,
    proxy: &Point,
    contact: &Contact,
    reach: f64,
) -> Option<(SegmentRef, SegmentCollision)> {
    let (component, obstacle, guiding_only, tolerance) = match contact {
        Contact::None => return None,
        Contact::Tip(t) if t.on == Obstacle::Part => {
            (Component::Tip, Obstacle::Part, true, TIP_TRACE_TOLERANCE)
        }
        Contact::Tip(_) => return None,
        Contact::Invalid { collision, .. } => {
            (collision.component, collision.obstacle, false, reach)
        }
    };
    let mut best: Option<(f64, SegmentRef, usize, f64)> = None;
    let mut consider = |seg: SegmentRef, pts: &[Point]| {
        for (i, w) in pts.windows(2).enumerate() {
            let (d, t) = distance_and_parameter(proxy, &w[0], &w[1]);
            if d <= tolerance && best.is_none_or(|b| d < b.0) {
                best = Some((d, seg, i + 1, t));
            }
        }
    };
    for k in 0..plan.legs.len() {
        consider(SegmentRef::Guiding(k), &plan.leg_points(k));
    }
    if !guiding_only {
        for (k, mp) in plan.points.iter().enumerate() {
            if let Some(touch) = touch_position(plan, k, tip_radius) {
                consider(SegmentRef::Approach(k), &[mp.offset_point, touch]);
            }
        }
    }
    let (_, seg, piece, t) = best?;
    if plan.status(seg).is_colliding() {
        return None;
    }
    Some((
        seg,
        SegmentCollision {
            piece,
            t,
            point: *proxy,
            component,
            obstacle,
        },
    ))
}

/// Applies [`traced_collision`] to the plan; returns the marked segment.
pub fn mark_traced_collision(
    plan: &mut Plan,
    tip_radius: f64,
    proxy: &Point,
    contact: &Contact,
    reach: f64,
) -> Option<(SegmentRef, SegmentStatus)> {
    let (seg, c) = traced_collision(plan, tip_radius, proxy, contact, reach)?;
    let st = SegmentStatus::Colliding(c);
    plan.set_status(seg, st);
    Some((seg, st))
}

/// Distance from `p` to segment `a b` and the parameter of the nearest point, in [0, 1].
fn distance_and_parameter(p: &Point, a: &Point, b: &Point) -> (f64, f64) {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p - (a + ab * t)).norm(), t)
}
