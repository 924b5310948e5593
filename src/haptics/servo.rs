//! `Servo::tick`: one deterministic step of the haptic loop, shared by the live 1 kHz
//! thread and the headless harness. It allocates nothing, locks nothing and does no I/O.

use super::collision::{invalid_contact, InvalidContact, Obstacle};
use super::effects::{total_force, EffectInput};
use super::events::{EventList, ServoEvent};
use super::passivity::PassivityObserver;
use super::proxy::{advance_proxy_in, SKIN};
use super::scene::HapticScene;
use super::tip_contact::contact_angle;
use crate::device::sample::MAIN_BUTTON;
use crate::device::DeviceSample;
use crate::geometry::query::closest_point::Feature;
use crate::geometry::query::local::TOUCH_ROOM;
use crate::geometry::query::{NearStats, Neighbourhood};
use crate::math::{Point, Vector};

/// The passivity controller's largest damping, as a multiple of the device's nominal
/// maximum damping (still far below the handle mass over a tick, where a backward-difference
/// damper itself goes unstable).
pub const PC_DAMPING_MAX_SHARE: f64 = 10.0;

/// How far (beyond the tip radius) the proxy may be from a surface to count as touching it.
pub const CONTACT_TOLERANCE: f64 = 1.0e-3;

/// The tip touching a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipContact {
    pub on: Obstacle,
    /// Contact point on the surface and outward unit normal, machine frame.
    pub point: Point,
    pub normal: Vector,
    /// The same in the part's own frame (exactly on the mesh for `Obstacle::Part`).
    pub point_part: Point,
    pub normal_part: Vector,
    /// The touched triangle, for `Obstacle::Part`.
    pub triangle: Option<u32>,
    /// Penetration δ: distance from the proxy to the HIP, mm.
    pub depth: f64,
    /// The unit direction of the contact's push (HIP → proxy; the normal when δ = 0).
    pub push: Vector,
    /// Contact angle θ between stylus axis and the push, radians (eq 9).
    pub theta: f64,
}

/// What touches what this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Contact {
    None,
    Tip(TipContact),
    /// Another component touches; `tip` is the tip's own contact if it has one too.
    Invalid {
        collision: InvalidContact,
        tip: Option<TipContact>,
    },
}

impl Contact {
    /// `none`, `tip` or `invalid` (the trace's contact column).
    pub fn label(&self) -> &'static str {
        match self {
            Contact::None => "none",
            Contact::Tip(_) => "tip",
            Contact::Invalid { .. } => "invalid",
        }
    }
}

/// One tick's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoOutput {
    /// Force to send, N, machine frame: finite and never above the device maximum.
    pub force: Vector,
    pub hip: Point,
    pub proxy: Point,
    pub contact: Contact,
    pub events: EventList,
}

/// The servo's state between ticks: the proxy and the edges it reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct Servo {
    proxy: Option<Point>,
    buttons: u32,
    touching: bool,
    invalid: Option<InvalidContact>,
    bad_sample: bool,
    /// Where the HIP was when the current invalid collision began (eq 1's wall).
    invalid_anchor: Option<Point>,
    /// The part's neighbourhood of the proxy, kept between ticks (temporal coherence: it
    /// changes the time a tick takes, never its result).
    near: Neighbourhood,
    /// The triangle of the last tip contact, to warm-start the next contact search.
    last_triangle: Option<u32>,
    /// The contact's onset: eq 10's coefficient at the approach speed, and its time (s).
    onset: Onset,
    /// The tip contact's energy account (passivity controller).
    port: PassivityObserver,
}

/// Eq 10 evaluated once, when a contact begins (see [`super::velocity`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Onset {
    pub k_v: f64,
    pub t: f64,
}

impl Servo {
    pub fn new() -> Servo {
        Servo::default()
    }

    /// What the tip's neighbourhood cache did over this servo's ticks (refills, queries
    /// answered from the cache, queries that fell back to the whole tree).
    pub fn near_stats(&self) -> NearStats {
        self.near.stats()
    }

    /// The proxy position, once the first sample has placed it.
    pub fn proxy(&self) -> Option<Point> {
        self.proxy
    }

    /// One servo step: move the proxy, find contacts, compute and cap the force.
    pub fn tick(&mut self, scene: &HapticScene, sample: &DeviceSample) -> ServoOutput {
        let mut events = EventList::default();
        if !sample.is_sane() {
            if !self.bad_sample {
                events.push(ServoEvent::BadSample);
            }
            self.bad_sample = true;
            let proxy = self.proxy.unwrap_or_else(Point::origin);
            return ServoOutput {
                force: Vector::zeros(),
                hip: proxy,
                proxy,
                contact: Contact::None,
                events,
            };
        }
        self.bad_sample = false;
        let hip = sample.position;
        let from = *self.proxy.get_or_insert(hip);
        let step = advance_proxy_in(scene, &mut self.near, &from, &hip, self.last_triangle);
        let proxy = step.position;
        self.proxy = Some(proxy);

        let tip = if step.planes > 0 {
            let hint = step.triangle.or(self.last_triangle);
            tip_contact(scene, &mut self.near, hint, &proxy, &hip)
        } else {
            None
        };
        if let Some(t) = tip.and_then(|t| t.triangle) {
            self.last_triangle = Some(t);
        }
        let invalid = invalid_contact(scene, &proxy);
        if let (Some(c), false) = (&tip, self.touching) {
            let approach = -sample.velocity.dot(&c.normal);
            self.onset = Onset {
                k_v: scene.velocity_law.onset_coefficient(approach),
                t: sample.t,
            };
        }

        let invalid_anchor = match invalid {
            Some(_) => *self.invalid_anchor.get_or_insert(hip),
            None => {
                self.invalid_anchor = None;
                hip
            }
        };
        let extra_damping = match &tip {
            Some(c) => {
                self.port.observe(&hip);
                self.port.damping(
                    sample.velocity.dot(&c.push),
                    PC_DAMPING_MAX_SHARE * scene.device.damping,
                )
            }
            None => 0.0,
        };
        let input = EffectInput {
            sample,
            proxy,
            tip: tip.as_ref(),
            invalid: invalid.is_some(),
            onset: self.onset,
            invalid_anchor,
            extra_damping,
        };
        let forces = total_force(scene, &input);
        let force = scene.device.clamp_force(forces.total);
        if tip.is_some() {
            let n = forces.total.norm();
            let sent = if n > 0.0 { force.norm() / n } else { 1.0 };
            self.port.record(hip, forces.contact * sent);
        } else {
            self.port.reset();
        }

        self.report_edges(&mut events, sample.buttons, tip.as_ref(), invalid);
        let contact = match (invalid, tip) {
            (Some(collision), tip) => Contact::Invalid { collision, tip },
            (None, Some(t)) => Contact::Tip(t),
            (None, None) => Contact::None,
        };
        ServoOutput {
            force,
            hip,
            proxy,
            contact,
            events,
        }
    }

    fn report_edges(
        &mut self,
        events: &mut EventList,
        buttons: u32,
        tip: Option<&TipContact>,
        invalid: Option<InvalidContact>,
    ) {
        let down = buttons & MAIN_BUTTON != 0;
        let was_down = self.buttons & MAIN_BUTTON != 0;
        if down && !was_down {
            events.push(ServoEvent::ButtonDown);
        } else if !down && was_down {
            events.push(ServoEvent::ButtonUp);
        }
        self.buttons = buttons;
        match (tip, self.touching) {
            (Some(t), false) => events.push(ServoEvent::ContactBegin { on: t.on }),
            (None, true) => events.push(ServoEvent::ContactEnd),
            _ => {}
        }
        self.touching = tip.is_some();
        if invalid != self.invalid {
            if self.invalid.is_some() {
                events.push(ServoEvent::InvalidEnd);
            }
            if let Some(c) = invalid {
                events.push(ServoEvent::InvalidBegin(c));
            }
            self.invalid = invalid;
        }
    }
}

/// The tip's contact at the stopped proxy: the nearest of the part and the table.
fn tip_contact(
    scene: &HapticScene,
    near: &mut Neighbourhood,
    hint: Option<u32>,
    proxy: &Point,
    hip: &Point,
) -> Option<TipContact> {
    let radius = scene.assembly.tip_radius();
    let reach = radius + SKIN + CONTACT_TOLERANCE;
    let proxy_part = scene.part_pose_inv * proxy;
    // The triangles around the stopped proxy are kept for the next tick's first sweep,
    // which starts here.
    let part = near
        .closest_point_touching(&scene.part, &proxy_part, reach, hint, radius + TOUCH_ROOM)
        .map(|cp| {
            let normal_part = match cp.feature {
                Feature::Face => {
                    let n = scene.part.facet_normal(cp.triangle);
                    if n.dot(&(proxy_part - cp.point)) < 0.0 {
                        -n
                    } else {
                        n
                    }
                }
                _ => (proxy_part - cp.point)
                    .try_normalize(0.0)
                    .unwrap_or_else(|| scene.part.facet_normal(cp.triangle)),
            };
            (
                cp.distance,
                cp.point,
                normal_part,
                Some(cp.triangle),
                Obstacle::Part,
            )
        });
    let table_gap = proxy.z - scene.table_top_z;
    let table = (table_gap <= reach).then(|| {
        let p = scene.part_pose_inv * Point::new(proxy.x, proxy.y, scene.table_top_z);
        (
            table_gap,
            p,
            scene.part_pose_inv * Vector::z(),
            None,
            Obstacle::Table,
        )
    });
    let (_, point_part, normal_part, triangle, on) = match (part, table) {
        (Some(a), Some(b)) => {
            if b.0 < a.0 {
                b
            } else {
                a
            }
        }
        (a, b) => a.or(b)?,
    };
    let normal = scene.part_pose * normal_part;
    // The direction the god-object spring pushes: the face normal on a face, the blend of
    // the faces' constraints in a crease or over an edge (continuous in the HIP, where the
    // nearest face may flip from tick to tick).
    let push = (proxy - hip).try_normalize(1.0e-9).unwrap_or(normal);
    Some(TipContact {
        on,
        point: scene.part_pose * point_part,
        normal,
        point_part,
        normal_part,
        triangle,
        depth: (hip - proxy).norm(),
        push,
        theta: contact_angle(&scene.assembly.stylus_axis(), &push),
    })
}
