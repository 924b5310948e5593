//! The teach pendant in the editor: the Teach section's state and the editor's teach and
//! constraint-plane commands (begin, end, hover, wheel, the per-frame advance, the plane
//! presets and the numeric plane), and what the overlay draws of them.

use super::*;

/// The Teach section's state in the editor.
#[derive(Clone, Debug)]
pub struct TeachState {
    /// The teach recording in progress.
    pub drive: Option<TeachDrive>,
    /// HIP speed towards the cursor, mm/s.
    pub speed: f64,
    /// The numeric constraint plane edit: a point and a normal, part frame.
    pub plane_point: Point,
    pub plane_normal: Vector,
    /// The constraint plane the edit fields last showed.
    seen: Option<ConstraintPlane>,
    /// The drive already ran this frame (from the cursor).
    stepped: bool,
}

impl Default for TeachState {
    fn default() -> Self {
        TeachState {
            drive: None,
            speed: DEFAULT_HIP_SPEED,
            plane_point: Point::origin(),
            plane_normal: Vector::z(),
            seen: None,
            stepped: false,
        }
    }
}

impl Editor {
    /// Whether a mouse teach recording is running.
    pub fn teaching(&self) -> bool {
        self.teach.drive.is_some()
    }

    fn view_dir(&self) -> Vector {
        -self.camera.eye_direction()
    }

    /// Begins teaching the selected guiding segment.
    pub fn begin_teach(&mut self) {
        if let Some(b) = &self.busy {
            self.message = format!("busy ({b}): teaching not started");
            return;
        }
        let Some(segment) = self.segment else {
            self.message = "select a guiding segment to teach".into();
            return;
        };
        let view = self.view_dir();
        let Some(s) = &mut self.session else { return };
        match TeachDrive::new(s, segment, &view) {
            Ok((mut d, log)) => {
                d.set_speed(self.teach.speed);
                self.message = format!(
                    "{}: move the mouse from OP{segment} to OP{} ({})",
                    log.join("; "),
                    segment + 1,
                    if s.scene.constraint.is_some() {
                        "on the constraint plane"
                    } else {
                        "on a plane facing the view; the wheel moves it"
                    }
                );
                self.touch = None;
                self.hover_tip = None;
                self.teach.drive = Some(d);
                self.sim_stop();
            }
            Err(e) => self.message = format!("BeginTeach: {e}"),
        }
    }

    /// Ends teaching (a recording that has not reached the other end is dropped) and
    /// releases the constraint plane.
    pub fn end_teach(&mut self) {
        if let Some(b) = &self.busy {
            self.message = format!("busy ({b}): teaching goes on");
            return;
        }
        let log = self
            .teach
            .drive
            .take()
            .map(|mut d| d.take_log())
            .unwrap_or_default();
        let released = self
            .session
            .as_ref()
            .is_some_and(|s| s.scene.constraint.is_some());
        self.action(Action::EndTeach);
        if !log.is_empty() {
            let end = if released {
                "; the constraint plane is released"
            } else {
                ""
            };
            self.message = format!("{}{end}", log.join("; "));
        }
    }

    /// The cursor at pixel (x, y) while teaching: aims the HIP and runs this frame's
    /// ticks. False (nothing done) when not teaching.
    pub fn teach_hover(&mut self, x: f64, y: f64, width: u32, height: u32) -> bool {
        if self.teach.drive.is_none() {
            return false;
        }
        let (o, d) = self.camera.ray(x, y, width, height);
        let view = self.view_dir();
        if let (Some(drive), Some(s)) = (&mut self.teach.drive, &self.session) {
            drive.aim(&s.scene, &view, &o, &d);
        }
        self.step_teach();
        true
    }

    /// The mouse wheel while teaching without a constraint plane: moves the HIP along the
    /// work plane's normal. False when it should zoom instead.
    pub fn teach_wheel(&mut self, scroll_points: f64) -> bool {
        let (Some(drive), Some(s)) = (&mut self.teach.drive, &self.session) else {
            return false;
        };
        let moved = drive.wheel(&s.scene, scroll_points * WHEEL_MM_PER_POINT);
        if moved {
            self.step_teach();
        }
        moved
    }

    /// Once a frame: the drive carries on towards its target unless the cursor already
    /// ran it this frame. Paused while a background job holds the workspace.
    pub fn advance_teach(&mut self) {
        // Teaching ended elsewhere (an EndTeach or Undo from a panel, another part opened).
        let ended = self.busy.is_none()
            && self
                .session
                .as_ref()
                .is_none_or(|s| !s.workspace.teaching());
        if ended && self.teach.drive.take().is_some() {
            self.teach.stepped = false;
            return;
        }
        // A real haptic device moves the HIP itself: the drive follows it, resampled in
        // 1 ms steps from one frame's device position to the next.
        if let Some(hip) = self.live.as_ref().and_then(|l| l.device_hip()) {
            if let Some(drive) = &mut self.teach.drive {
                drive.set_target(hip);
            }
        }
        if !std::mem::take(&mut self.teach.stepped) {
            self.step_teach();
            self.teach.stepped = false;
        }
    }

    fn step_teach(&mut self) {
        if self.busy.is_some() {
            return;
        }
        let (Some(drive), Some(s)) = (&mut self.teach.drive, &mut self.session) else {
            return;
        };
        self.teach.stepped = true;
        // The mouse's HIP moves at the set speed; a haptic device's HIP has moved already,
        // so the drive catches up with it within the frame.
        let following = self.live.as_ref().is_some_and(|l| l.device_hip().is_some());
        drive.set_speed(if following {
            DEVICE_FOLLOW_SPEED
        } else {
            self.teach.speed
        });
        if drive.advance(s) == TeachProgress::Reached {
            self.end_teach();
        }
    }

    /// Sets the constraint plane (point and normal in the part frame).
    pub fn set_constraint(&mut self, point: Point, normal: Vector) {
        let Some(s) = &mut self.session else { return };
        let to_m = s.scene.part_pose;
        match WorkPlane::new(to_m * point, to_m * normal) {
            Some(w) => {
                s.scene.constraint = Some(ConstraintPlane {
                    origin: w.origin,
                    normal: w.normal,
                    gain: CONSTRAINT_GAIN,
                });
                self.message = "constraint plane set".into();
                self.scene_changed();
            }
            None => self.message = "the constraint plane needs a finite point and a normal".into(),
        }
    }

    /// The constraint plane through the selected guiding segment, facing the view.
    pub fn constraint_facing_view(&mut self) {
        let Some(segment) = self.segment else {
            self.message = "select a guiding segment for the constraint plane".into();
            return;
        };
        let view = self.view_dir();
        let Some(s) = &self.session else { return };
        let k = segment - 1;
        let (Some(a), Some(b)) = (s.plan.points.get(k), s.plan.points.get(k + 1)) else {
            return;
        };
        let to_m = s.scene.part_pose;
        match facing_view_point(&(to_m * a.offset_point), &(to_m * b.offset_point), &view) {
            Some(p) => {
                let through = s.scene.part_pose_inv * p;
                self.action(Action::ConstraintPlane { segment, through });
            }
            None => {
                self.message = format!("segment {segment} runs along the view: turn the camera")
            }
        }
    }

    /// The horizontal constraint plane at the selected segment's start height.
    pub fn constraint_horizontal(&mut self) {
        let Some(segment) = self.segment else {
            self.message = "select a guiding segment for the constraint plane".into();
            return;
        };
        let Some(s) = &self.session else { return };
        let Some(m) = s.plan.points.get(segment - 1) else {
            return;
        };
        let up = s.scene.part_pose_inv * Vector::z();
        self.set_constraint(m.offset_point, up);
    }

    /// Keeps the numeric edit fields showing the active constraint plane when it changed
    /// elsewhere; returns whether one is active.
    pub fn sync_constraint_fields(&mut self) -> bool {
        let Some(s) = &self.session else { return false };
        let c = s.scene.constraint;
        if c != self.teach.seen {
            if let Some(c) = &c {
                self.teach.plane_point = s.scene.part_pose_inv * c.origin;
                self.teach.plane_normal = s.scene.part_pose_inv * c.normal;
            }
            self.teach.seen = c;
        }
        c.is_some()
    }

    /// Draws the teach drive (probe at the proxy, ghost HIP, force, the component in
    /// invalid collision, the recorded trail) and the constraint plane when active.
    pub fn teach_overlay(&self, o: &mut Overlay) {
        let Some(s) = &self.session else { return };
        if let Some(c) = &s.scene.constraint {
            let half = (s.scene.part.aabb().extents().norm() * 0.5).max(20.0);
            // Centred where the HIP is (or the plane's origin), projected onto it.
            let at = self.teach.drive.as_ref().map_or(c.origin, |d| d.hip());
            let center = at - c.normal * (at - c.origin).dot(&c.normal);
            o.constraint = Some(PlaneDraw {
                center,
                normal: c.normal,
                half,
            });
        }
        let Some(d) = &self.teach.drive else { return };
        o.probe = Some(s.scene.assembly.posed_at(&d.proxy()));
        if let Some(out) = d.output() {
            o.invalid = match out.contact {
                Contact::Invalid { collision, .. } if collision.component != Component::Tip => {
                    Some(collision.component)
                }
                _ => None,
            };
            o.ghost_hip = ((out.hip - out.proxy).norm() > 1e-6).then_some(out.hip);
            o.force = (out.force.norm() > 1e-9).then_some((out.proxy, out.force));
        }
        o.trail = d.trail().to_vec();
    }
}
