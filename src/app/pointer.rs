//! What the pointer means in the viewport: the [`Pointer`] (the synchronous mouse stylus
//! or the live one, as the window drives it), the stylus' servo answer drawn into the
//! overlay (ghost HIP, force arrow, the component in invalid collision), and where an
//! auxiliary-tool click puts its point.

use super::live_stylus::{LiveClick, LiveFrame, LiveStylus};
use super::stylus::{cast_tip, touch_along_ray, Touch};
use crate::document::{machine_aabb, Document};
use crate::haptics::Contact;
use crate::machine::Component;
use crate::math::{Point, Vector};
use crate::render::Overlay;

/// The servo's answer drawn: the component in invalid collision red, the HIP as a ghost
/// when it is past the proxy (inside the part), the force arrow at the proxy.
pub fn apply_touch(o: &mut Overlay, t: &Touch) {
    o.invalid = match t.contact {
        Contact::Invalid { collision, .. } => Some(collision.component),
        _ => None,
    };
    if o.invalid == Some(Component::Tip) {
        o.invalid = None;
    }
    o.ghost_hip = ((t.hip - t.proxy).norm() > 1e-6).then_some(t.hip);
    o.force = (t.force.norm() > 1e-9).then_some((t.proxy, t.force));
}

/// Where an auxiliary-tool click puts the point (part frame): where the tip touches the
/// part along the ray, else on the plane through the segment's middle facing the camera.
pub fn aux_click_point(
    d: &Document,
    segment: usize,
    origin: &Point,
    dir: &Vector,
) -> Option<Point> {
    let scene = d.scene();
    if let Some((tip, _)) = cast_tip(scene, origin, dir, 1.0e6) {
        return Some(scene.part_pose_inv * tip);
    }
    let pts = d.plan().leg_points(segment.checked_sub(1)?);
    let (a, b) = (pts.first()?, pts.last()?);
    let mid = scene.part_pose * Point::from((a.coords + b.coords) * 0.5);
    let d = dir.try_normalize(0.0)?;
    // Plane through `mid` with normal `d`: origin + t d.
    let t = (mid - origin).dot(&d);
    (t > 0.0).then(|| scene.part_pose_inv * (origin + d * t))
}

/// What a click on the stylus did.
#[derive(Clone, Debug, PartialEq)]
pub enum PointerClick {
    /// Capture at this contact (the synchronous press, or a real device where it is).
    Capture(Contact),
    /// The live mouse stylus is on its way; the capture follows its press event.
    Pending,
    /// The ray missed the part.
    Missed,
}

/// The stylus as the window drives it: the synchronous mouse stylus (its last touch,
/// where the tip would touch and rests, the contact of the last click) or, while it runs,
/// the stylus on the live servo.
#[derive(Default)]
pub struct Pointer {
    hover_tip: Option<Point>,
    touch: Option<Touch>,
    rest_tip: Option<Point>,
    contact: &'static str,
    live: Option<LiveStylus>,
}

impl Pointer {
    /// The mouse stylus pressed against the part under the mouse (HIP, force, contact).
    pub fn touch(&self) -> Option<&Touch> {
        self.touch.as_ref()
    }

    /// Where the tip rests when the mouse is off the part (machine frame).
    pub fn rest_tip(&self) -> Option<Point> {
        self.rest_tip
    }

    /// The servo's contact state at the last click ("tip", "invalid", "none").
    pub fn contact(&self) -> &'static str {
        if self.contact.is_empty() {
            "none"
        } else {
            self.contact
        }
    }

    pub fn live(&self) -> Option<&LiveStylus> {
        self.live.as_ref()
    }

    pub fn live_mut(&mut self) -> Option<&mut LiveStylus> {
        self.live.as_mut()
    }

    pub fn set_live(&mut self, live: LiveStylus) {
        self.live = Some(live);
    }

    /// True when hover and click go to the live servo.
    pub fn live_active(&self) -> bool {
        self.live.as_ref().is_some_and(LiveStylus::is_running)
    }

    /// The HIP a real haptic device puts the stylus at, if one is running.
    pub fn device_hip(&self) -> Option<Point> {
        self.live.as_ref().and_then(LiveStylus::device_hip)
    }

    /// A new part: the tip rests 30 mm above its box, nothing touched.
    pub fn opened(&mut self, doc: &Document) {
        let scene = doc.scene();
        let bb = machine_aabb(scene);
        self.rest_tip = Some(Point::new(
            bb.center().x,
            bb.center().y,
            bb.max.z + scene.assembly.tip_radius() + 30.0,
        ));
    }

    fn rest(&self, doc: &Document) -> Point {
        self.rest_tip.unwrap_or_else(|| doc.default_tip())
    }

    /// Nothing touched (teaching took the stylus).
    pub fn clear(&mut self) {
        self.touch = None;
        self.hover_tip = None;
    }

    /// The pointer ray `origin + t·dir` over the viewport: the mouse stylus presses the
    /// part where the tip ball touches (through the servo, or sent to the live servo).
    pub fn hover(&mut self, doc: &Document, origin: &Point, dir: &Vector) {
        let rest = self.rest(doc);
        if self.live_active() {
            if let Some(live) = &mut self.live {
                live.hover(doc.scene(), rest, origin, dir);
            }
            return;
        }
        self.touch = touch_along_ray(doc.scene(), origin, dir);
        self.hover_tip = self.touch.map(|t| t.proxy);
    }

    /// The pointer left the viewport.
    pub fn unhover(&mut self, doc: Option<&Document>) {
        if self.live_active() {
            if let (Some(live), Some(d)) = (&mut self.live, doc) {
                live.unhover(self.rest_tip.unwrap_or_else(|| d.default_tip()));
            }
            return;
        }
        self.clear();
    }

    /// A capture click along the ray.
    pub fn click(&mut self, doc: &Document, origin: &Point, dir: &Vector) -> PointerClick {
        let got = if self.live_active() {
            match self
                .live
                .as_mut()
                .map(|l| l.click(doc.scene(), origin, dir))
            {
                Some(LiveClick::Capture(c)) => PointerClick::Capture(c),
                Some(LiveClick::Pending) => PointerClick::Pending,
                _ => PointerClick::Missed,
            }
        } else {
            touch_along_ray(doc.scene(), origin, dir)
                .map_or(PointerClick::Missed, |t| PointerClick::Capture(t.contact))
        };
        match &got {
            PointerClick::Capture(c) => self.contact = c.label(),
            PointerClick::Missed => self.contact = "none",
            PointerClick::Pending => {}
        }
        got
    }

    /// A capture is about to be made at `contact` (shown in the status bar).
    pub fn pressed(&mut self, contact: &Contact) {
        self.contact = contact.label();
    }

    /// One frame of the live stylus (see [`LiveStylus::poll`]); the presses and a message.
    /// The touch shown changes only when the new one does not draw as it to within
    /// `still` mm ([`Touch::draws_as`]; a fraction of a pixel at the tip), so a servo
    /// settling by less does not redraw an idle picture.
    pub fn poll(&mut self, doc: &Document, generation: u64, eye: &Point, still: f64) -> LiveFrame {
        let rest = self.rest(doc);
        let Some(live) = &mut self.live else {
            return LiveFrame::default();
        };
        let frame = live.poll(doc, rest, generation, eye);
        if let Some(t) = frame.touch {
            let same = match (&self.touch, &t) {
                (Some(old), Some(new)) => old.draws_as(new, still),
                (None, None) => true,
                _ => false,
            };
            if !same {
                self.touch = t;
                self.hover_tip = t.map(|t| t.proxy);
            }
        }
        frame
    }

    /// The status bar's servo part.
    pub fn status_line(&mut self) -> String {
        let contact = self.contact();
        match &mut self.live {
            Some(live) => live.status_line(contact),
            None => format!(
                "servo: mouse stylus, 1 kHz ticks per click | device: mouse | contact: {contact}"
            ),
        }
    }

    /// The tip position drawn this frame.
    pub fn tip(&self) -> Option<Point> {
        self.hover_tip.or(self.rest_tip)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::editor::Editor;
    use crate::document::{machine_aabb, sample_part_path};
    use crate::haptics::collision::{InvalidContact, Obstacle};
    use crate::render::ViewPreset;

    #[test]
    fn hovering_the_part_presses_the_stylus_and_the_overlay_shows_ghost_force_and_probe() {
        let mut ed = Editor::new();
        ed.recovery_mut().config_mut().untitled = None;
        ed.open_now(&sample_part_path()).unwrap();
        let view = [800, 600];
        ed.set_view(ViewPreset::Top, view[0], view[1]);
        let bb = machine_aabb(ed.document().unwrap().scene());
        let cam = &ed.view_state().camera;
        let [x, y, _] = cam.project(&bb.center(), view[0], view[1]).unwrap();
        ed.hover(x, y, view[0], view[1]);
        let t = *ed.touch().expect("the ray hits the part");
        assert_eq!(t.contact.label(), "tip");
        // Pressed PRESS_DEPTH past the surface: the HIP is inside, the proxy on the
        // surface, the force pushes back up (top view: against the ray).
        assert!((t.hip - t.proxy).norm() > 0.1, "{t:?}");
        assert!(t.force.z > 0.0, "{t:?}");
        let o = ed.overlay();
        assert_eq!(o.ghost_hip, Some(t.hip));
        assert_eq!(o.force, Some((t.proxy, t.force)));
        assert_eq!(o.invalid, None);
        // The probe is drawn where the servo put the proxy.
        let probe = o.probe.expect("probe drawn");
        let tip = probe
            .components()
            .iter()
            .find(|c| c.component == Component::Tip)
            .map(|c| c.pose.translation.vector)
            .unwrap();
        assert!((Point::from(tip) - t.proxy).norm() < 1e-9);
        ed.unhover();
        let o = ed.overlay();
        assert!(o.ghost_hip.is_none() && o.force.is_none());
    }

    #[test]
    fn an_invalid_contact_paints_that_component_and_a_free_stylus_nothing() {
        let mut o = Overlay::default();
        let p = Point::new(1.0, 2.0, 3.0);
        let touch = |contact| Touch {
            contact,
            tip: p,
            hip: p,
            proxy: p,
            force: Vector::zeros(),
        };
        apply_touch(
            &mut o,
            &touch(Contact::Invalid {
                collision: InvalidContact {
                    component: Component::Stylus,
                    obstacle: Obstacle::Part,
                },
                tip: None,
            }),
        );
        assert_eq!(o.invalid, Some(Component::Stylus));
        assert!(o.ghost_hip.is_none() && o.force.is_none());
        apply_touch(&mut o, &touch(Contact::None));
        assert_eq!(o.invalid, None);
    }
}
