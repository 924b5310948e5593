//! The editor's viewport input and picture: hover and click through the camera (capture,
//! auxiliary point and feature tools), the live stylus' frames, the frame's overlay and a
//! run's results drawn on it.

use super::*;

impl Editor {
    /// True when hover and click go to the live servo (else the synchronous stylus).
    pub fn live_active(&self) -> bool {
        self.pointer.live_active()
    }

    /// The mouse moved over the viewport at pixel (x, y): while teaching it aims the
    /// teach HIP; else the mouse stylus presses the part where the tip ball touches along
    /// the ray (through the servo, or the live servo).
    pub fn hover(&mut self, x: f64, y: f64, width: u32, height: u32) {
        let (o, dir) = self.view.camera.ray(x, y, width, height);
        let view = self.view_dir();
        let following = self.pointer.device_hip().is_some();
        let Some(d) = &mut self.doc else { return };
        if !self.teach.teaching() {
            return self.pointer.hover(d, &o, &dir);
        }
        if self.jobs.busy().is_none() {
            let r = self.teach.hover(d, &view, &o, &dir, following);
            self.report(r);
        }
    }

    /// The mouse left the viewport.
    pub fn unhover(&mut self) {
        self.pointer.unhover(self.doc.as_ref());
    }

    /// The mouse wheel over the viewport while teaching without a constraint plane
    /// moves the HIP; false when it should zoom instead.
    pub fn teach_wheel(&mut self, scroll_points: f64) -> bool {
        let following = self.pointer.device_hip().is_some();
        let Some(d) = &mut self.doc else { return false };
        if self.jobs.busy().is_some() {
            return false;
        }
        match self.teach.wheel(d, scroll_points, following) {
            Some(r) => {
                self.report(r);
                true
            }
            None => false,
        }
    }

    /// A click in the viewport at pixel (x, y): captures an MP, or with the auxiliary
    /// tool inserts a point into the selected segment.
    pub fn click(&mut self, x: f64, y: f64, width: u32, height: u32) {
        if let Some(b) = self.jobs.busy() {
            self.message = format!("busy ({b})");
            return;
        }
        if self.teach.teaching() {
            self.message =
                "teaching: move the mouse to the segment's other end, or End teach".into();
            return;
        }
        let Some(d) = &self.doc else { return };
        let (o, dir) = self.view.camera.ray(x, y, width, height);
        if self.view.tool == Tool::Auxiliary {
            let Some(segment) = self.view.segment else {
                self.message = "select a guiding segment for the auxiliary point".into();
                return;
            };
            match aux_click_point(d, segment, &o, &dir) {
                Some(at) => self.action(Action::InsertAux { segment, at }),
                None => self.message = "no point there (the ray runs along the view)".into(),
            }
            return;
        }
        match self.pointer.click(d, &o, &dir) {
            PointerClick::Capture(c) if self.view.tool == Tool::Feature => self.feature_at(&c),
            PointerClick::Capture(c) => self.capture_contact(&c),
            PointerClick::Pending => {}
            PointerClick::Missed => self.message = "the click missed the part".into(),
        }
    }

    /// Captures a measuring point at the stylus' contact (or says why not), as a click
    /// does: the synchronous click's touch, or the live servo's press event.
    pub fn capture_contact(&mut self, contact: &Contact) {
        if self.doc.is_none() {
            return;
        }
        self.pointer.pressed(contact);
        self.command(Command::Capture(*contact));
    }

    /// The feature tool: the face the stylus touches becomes a feature of its own kind.
    pub fn feature_at(&mut self, contact: &Contact) {
        let tip = match contact {
            Contact::Tip(t) | Contact::Invalid { tip: Some(t), .. } => t,
            _ => {
                self.message = "the feature tool needs the tip on the part".into();
                return;
            }
        };
        self.action(Action::AddFeature {
            kind: crate::feature::RequestKind::Auto,
            near: tip.point_part,
            hits: None,
            levels: None,
            depth: None,
        });
    }

    /// One frame of the live stylus: start it once a document is open, heartbeat,
    /// publish a changed scene, drive the mouse, capture on presses, show the snapshot.
    pub fn poll_live(&mut self) {
        let eye = self.view.camera.eye();
        let Some(d) = &self.doc else { return };
        // A quarter pixel at the tip (the picture's height as the window framed it).
        let cam = &self.view.camera;
        let height = cam.viewport.map_or(800.0, |r| r.height);
        let at = self.pointer.tip().unwrap_or(cam.target);
        let still = 0.25 * cam.mm_per_pixel(&at, height);
        let frame = self.pointer.poll(d, self.generation, &eye, still);
        for contact in frame.presses {
            if self.view.tool == Tool::Capture {
                self.capture_contact(&contact);
            } else if self.view.tool == Tool::Feature {
                self.feature_at(&contact);
            } else {
                self.message = "the stylus button captures with the capture tool".into();
            }
        }
        if let Some(m) = frame.message {
            self.message = m;
        }
    }

    /// The status bar's servo part: the live servo's status, why it is not running, or
    /// the synchronous stylus' last contact.
    pub fn servo_status(&mut self) -> String {
        self.pointer.status_line()
    }

    /// The tip position drawn this frame.
    pub fn tip(&self) -> Option<Point> {
        self.pointer.tip()
    }

    /// This frame's overlay: the document's plan, probe at the tip, the stylus' ghost
    /// HIP, force and invalid component, the clearance region when shown, the teach
    /// pendant and the simulated run.
    pub fn overlay(&self) -> Overlay {
        let Some(d) = &self.doc else {
            return Overlay::default();
        };
        let mut o = document_overlay(d, self.tip());
        if let Some(t) = self.pointer.touch() {
            apply_touch(&mut o, t);
        }
        if self.view.show_clearance {
            let bypass = d.workspace().bypass;
            let (min, max) = crate::path::bypass::clearance_box(d.scene(), bypass.clearance);
            o.clearance = Some(ClearanceDraw {
                min,
                max,
                cube: bypass.shape == crate::path::bypass::ClearanceShape::Cube,
            });
        }
        if let Some(r) = &self.view.results {
            o.deviations = crate::render::deviations::deviations(d.plan(), r);
        }
        self.teach.overlay(d, &mut o);
        self.sim.overlay(d, &mut o);
        self.reach.overlay(d, self.view.selected_mp, &mut o);
        o
    }

    /// Draws a run's measured deviations (`--results`): read now, matched to the plan's
    /// hits every frame.
    pub fn show_results(&mut self, path: &std::path::Path) {
        match crate::render::shot::load_results(path) {
            Ok(r) => {
                self.message = format!(
                    "showing the deviations of {} ({} features)",
                    path.display(),
                    r.features.len()
                );
                self.view.results = Some(r);
            }
            Err(e) => self.message = format!("{e:#}"),
        }
    }
}
