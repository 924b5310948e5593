//! A virtual stylus for everyone without a haptic device: the GUI moves the HIP with the
//! mouse (a cursor ray meets a work plane; the wheel moves the HIP along the plane's
//! normal) and shows the force the servo computed — it is not felt.
//!
//! [`mouse_stylus`] makes the two halves: the [`MouseStylus`] device runs on the servo
//! thread, the [`MouseControl`] stays with the GUI. They talk through two triple buffers
//! (wait-free, no allocation after creation).
//!
//! Besides jumping the HIP ([`MouseControl::set_ray`], [`MouseControl::set_hip`]) the GUI
//! can send a short [`Waypoint`] path ([`MouseControl::travel`]) that the device plays at
//! each waypoint's bounded speed, so the god-object proxy is led through free space
//! instead of being dragged around the part by a jump. Button changes wait until the
//! path has been played (a click acts where the stylus arrives), and the feedback says
//! which path was completed.

use std::time::Instant;

use triple_buffer::{triple_buffer, Input, Output};

use super::{cap_force, DeviceFault, DeviceSample, HapticDevice};
use crate::math::{Point, Vector};

/// Most waypoints one path holds.
pub const MAX_WAYPOINTS: usize = 8;

/// One point of a HIP path, reached from the previous one in a straight line at `speed`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub at: Point,
    /// mm/s (> 0; a non-finite or non-positive speed jumps).
    pub speed: f64,
}

/// What the GUI publishes: the HIP (the end of the path), the buttons and the path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseInput {
    pub hip: Point,
    pub buttons: u32,
    /// Bumped for every new path; a path with no waypoints jumps to `hip`.
    pub path_id: u64,
    pub path: [Waypoint; MAX_WAYPOINTS],
    pub path_len: usize,
}

impl MouseInput {
    fn at(hip: Point) -> MouseInput {
        MouseInput {
            hip,
            buttons: 0,
            path_id: 0,
            path: [Waypoint {
                at: hip,
                speed: 0.0,
            }; MAX_WAYPOINTS],
            path_len: 0,
        }
    }
}

/// What the servo publishes back: the force it computed for the HIP, N, machine frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseFeedback {
    pub force: Vector,
    pub hip: Point,
    /// The last path played to its end.
    pub path_done: u64,
}

/// Longest stretch of time one read advances along a path, s (a late tick does not make
/// the HIP leap).
const MAX_STEP_S: f64 = 0.002;

/// Settings of the virtual stylus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseConfig {
    /// A point of the work plane, machine frame, mm.
    pub plane_point: Point,
    /// The work plane's normal (need not be unit).
    pub plane_normal: Vector,
    /// HIP displacement along the normal per wheel notch, mm.
    pub depth_per_notch: f64,
    /// Force the GUI shows at most, N (the force is not felt; this keeps the same cap as a
    /// real device so what is shown is what a device would render).
    pub max_force: f64,
    /// Velocity smoothing: weight of the newest finite difference (0..1].
    pub velocity_smoothing: f64,
}

impl Default for MouseConfig {
    fn default() -> Self {
        MouseConfig {
            plane_point: Point::new(0.0, 0.0, 100.0),
            plane_normal: Vector::z(),
            depth_per_notch: 1.0,
            max_force: 3.3,
            velocity_smoothing: 0.2,
        }
    }
}

/// Makes the device (for the servo thread) and its control (for the GUI).
pub fn mouse_stylus(config: MouseConfig) -> (MouseStylus, MouseControl) {
    let hip = config.plane_point;
    let (input_in, input_out) = triple_buffer(&MouseInput::at(hip));
    let (fb_in, fb_out) = triple_buffer(&MouseFeedback {
        force: Vector::zeros(),
        hip,
        path_done: 0,
    });
    let normal = config
        .plane_normal
        .try_normalize(1e-12)
        .unwrap_or_else(Vector::z);
    (
        MouseStylus {
            input: input_out,
            feedback: fb_in,
            max_force: config.max_force,
            smoothing: config.velocity_smoothing.clamp(1e-3, 1.0),
            last: None,
            velocity: Vector::zeros(),
            t0: None,
            hip,
            path_id: 0,
            next: 0,
            buttons: 0,
            done_id: 0,
        },
        MouseControl {
            input: input_in,
            feedback: fb_out,
            plane_point: config.plane_point,
            normal,
            depth: 0.0,
            depth_per_notch: config.depth_per_notch,
            on_plane: config.plane_point,
            state: MouseInput::at(hip),
        },
    )
}

/// The GUI's half: turns cursor rays and wheel notches into a HIP.
pub struct MouseControl {
    input: Input<MouseInput>,
    feedback: Output<MouseFeedback>,
    plane_point: Point,
    normal: Vector,
    /// Offset of the HIP from the work plane along its normal, mm.
    depth: f64,
    depth_per_notch: f64,
    /// Where the last ray met the plane.
    on_plane: Point,
    state: MouseInput,
}

impl MouseControl {
    /// Moves the work plane (the HIP keeps its depth above the new plane).
    pub fn set_work_plane(&mut self, point: Point, normal: Vector) {
        if let Some(n) = normal.try_normalize(1e-12) {
            self.plane_point = point;
            self.normal = n;
            self.on_plane = point;
            self.publish();
        }
    }

    /// The cursor ray (origin, direction), machine frame. Returns the new HIP, or `None`
    /// (HIP unchanged) when the ray is parallel to the plane or points away from it.
    pub fn set_ray(&mut self, origin: Point, direction: Vector) -> Option<Point> {
        let denom = direction.dot(&self.normal);
        if denom.abs() < 1e-9 {
            return None;
        }
        let s = (self.plane_point - origin).dot(&self.normal) / denom;
        if !s.is_finite() || s < 0.0 {
            return None;
        }
        self.on_plane = origin + direction * s;
        self.publish();
        Some(self.state.hip)
    }

    /// Wheel notches (positive: along the plane normal, i.e. away from a part below).
    pub fn wheel(&mut self, notches: f64) -> Point {
        if notches.is_finite() {
            self.depth += notches * self.depth_per_notch;
            self.publish();
        }
        self.state.hip
    }

    /// The button bits (bit 0: the main button, a click captures a point).
    pub fn set_buttons(&mut self, buttons: u32) {
        self.state.buttons = buttons;
        self.input.write(self.state);
    }

    /// Jumps the HIP to `hip` (no path; the work plane's depth is unchanged).
    pub fn set_hip(&mut self, hip: Point) {
        self.state.path_id += 1;
        self.state.path_len = 0;
        self.state.hip = hip;
        self.input.write(self.state);
    }

    /// Sends a path: the device moves from wherever its HIP is through `waypoints` (at
    /// most [`MAX_WAYPOINTS`]; extra ones are dropped), each at its speed, and ends on the
    /// last. Returns the path's id ([`MouseFeedback::path_done`] says when it has been
    /// played), or `None` for an empty path.
    pub fn travel(&mut self, waypoints: &[Waypoint]) -> Option<u64> {
        let last = waypoints
            .get(..MAX_WAYPOINTS.min(waypoints.len()))?
            .last()?;
        let n = waypoints.len().min(MAX_WAYPOINTS);
        self.state.path[..n].copy_from_slice(&waypoints[..n]);
        self.state.path_len = n;
        self.state.path_id += 1;
        self.state.hip = last.at;
        self.input.write(self.state);
        Some(self.state.path_id)
    }

    /// The id of the last path (or jump) sent.
    pub fn path_id(&self) -> u64 {
        self.state.path_id
    }

    /// The HIP the GUI asked for (the end of the last path).
    pub fn hip(&self) -> Point {
        self.state.hip
    }

    /// The latest force the servo computed for the mouse HIP (to show, not felt).
    pub fn force(&mut self) -> MouseFeedback {
        *self.feedback.read()
    }

    fn publish(&mut self) {
        self.state.hip = self.on_plane + self.normal * self.depth;
        self.state.path_id += 1;
        self.state.path_len = 0;
        self.input.write(self.state);
    }
}

/// The servo thread's half: a [`HapticDevice`] whose HIP the GUI sets.
pub struct MouseStylus {
    input: Output<MouseInput>,
    feedback: Input<MouseFeedback>,
    max_force: f64,
    smoothing: f64,
    last: Option<(Instant, Point)>,
    velocity: Vector,
    t0: Option<Instant>,
    hip: Point,
    /// The path being played (or last played) and the index of its next waypoint.
    path_id: u64,
    next: usize,
    /// The buttons reported (they change once the path has been played).
    buttons: u32,
    /// The last path played to its end.
    done_id: u64,
}

impl MouseStylus {
    /// Moves the HIP along the current path for `dt` seconds; true once at its end.
    fn advance(&mut self, m: &MouseInput, dt: f64) -> bool {
        if m.path_id != self.path_id {
            self.path_id = m.path_id;
            self.next = 0;
        }
        if m.path_len == 0 {
            self.hip = m.hip;
            return true;
        }
        let mut budget = dt.clamp(0.0, MAX_STEP_S);
        while self.next < m.path_len.min(MAX_WAYPOINTS) {
            let w = m.path[self.next];
            let to_go = (w.at - self.hip).norm();
            if !(w.speed.is_finite() && w.speed > 0.0) || to_go <= w.speed * budget {
                if w.speed.is_finite() && w.speed > 0.0 {
                    budget -= to_go / w.speed;
                }
                self.hip = w.at;
                self.next += 1;
                continue;
            }
            self.hip += (w.at - self.hip) * (w.speed * budget / to_go);
            return false;
        }
        true
    }
}

impl HapticDevice for MouseStylus {
    fn name(&self) -> &str {
        "mouse"
    }
    fn read(&mut self) -> Result<Option<DeviceSample>, DeviceFault> {
        let now = Instant::now();
        let t0 = *self.t0.get_or_insert(now);
        let m = *self.input.read();
        let dt = self.last.map_or(0.0, |(t, _)| (now - t).as_secs_f64());
        let arrived = self.advance(&m, dt);
        if arrived {
            self.buttons = m.buttons;
            self.done_id = m.path_id;
        }
        if let Some((_, p_last)) = self.last {
            if dt > 1e-6 {
                let v = (self.hip - p_last) / dt;
                self.velocity += (v - self.velocity) * self.smoothing;
            }
        }
        self.last = Some((now, self.hip));
        Ok(Some(DeviceSample {
            t: (now - t0).as_secs_f64(),
            position: self.hip,
            velocity: self.velocity,
            buttons: self.buttons,
        }))
    }
    fn send_force(&mut self, force: Vector) -> Result<(), DeviceFault> {
        self.feedback.write(MouseFeedback {
            force: cap_force(force, self.max_force),
            hip: self.hip,
            path_done: self.done_id,
        });
        Ok(())
    }
    fn max_force(&self) -> f64 {
        self.max_force
    }
    fn stop(&mut self) {
        self.feedback.write(MouseFeedback {
            force: Vector::zeros(),
            hip: self.hip,
            path_done: self.done_id,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_meets_the_plane_and_the_wheel_moves_along_its_normal() {
        let (mut dev, mut ctl) = mouse_stylus(MouseConfig {
            plane_point: Point::new(0.0, 0.0, 50.0),
            plane_normal: Vector::new(0.0, 0.0, 2.0),
            depth_per_notch: 0.5,
            ..Default::default()
        });
        // a ray from a camera at (10, 20, 250) looking down and sideways
        let dir = Vector::new(1.0, -2.0, -4.0);
        let hip = ctl.set_ray(Point::new(10.0, 20.0, 250.0), dir).unwrap();
        // brute force: walk the ray until it crosses z = 50
        let s = (250.0 - 50.0) / 4.0;
        let expect = Point::new(10.0 + s, 20.0 - 2.0 * s, 50.0);
        assert!((hip - expect).norm() < 1e-9, "{hip} vs {expect}");
        assert!((ctl.wheel(-4.0) - (expect - Vector::z() * 2.0)).norm() < 1e-9);
        // parallel and backwards rays leave the HIP alone
        assert!(ctl.set_ray(Point::origin(), Vector::x()).is_none());
        assert!(ctl
            .set_ray(Point::new(0.0, 0.0, 10.0), -Vector::z())
            .is_none());
        ctl.set_buttons(1);
        let s = dev.read().unwrap().unwrap();
        assert!((s.position - (expect - Vector::z() * 2.0)).norm() < 1e-9);
        assert_eq!(s.buttons, 1);
    }

    #[test]
    fn velocity_follows_the_motion_and_forces_come_back_capped() {
        let (mut dev, mut ctl) = mouse_stylus(MouseConfig {
            velocity_smoothing: 1.0,
            max_force: 2.0,
            ..Default::default()
        });
        ctl.set_ray(Point::new(0.0, 0.0, 200.0), -Vector::z());
        dev.read().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        ctl.set_ray(Point::new(5.0, 0.0, 200.0), -Vector::z());
        let s = dev.read().unwrap().unwrap();
        // 5 mm in a bit more than 20 ms: between 0 and 250 mm/s, along +x
        assert!(
            s.velocity.x > 0.0 && s.velocity.x <= 250.0,
            "{}",
            s.velocity
        );
        assert!(s.velocity.y.abs() < 1e-9 && s.velocity.z.abs() < 1e-9);
        dev.send_force(Vector::new(0.0, 0.0, 10.0)).unwrap();
        let fb = ctl.force();
        assert!((fb.force.norm() - 2.0).abs() < 1e-12);
        assert_eq!(fb.hip, Point::new(5.0, 0.0, 100.0));
        dev.stop();
        assert_eq!(ctl.force().force, Vector::zeros());
    }

    /// Distance from `p` to the polyline through `pts`.
    fn to_polyline(p: &Point, pts: &[Point]) -> f64 {
        pts.windows(2)
            .map(|w| {
                let (a, b) = (w[0], w[1]);
                let ab = b - a;
                let t = ((p - a).dot(&ab) / ab.norm_squared().max(1e-18)).clamp(0.0, 1.0);
                (p - (a + ab * t)).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn a_path_is_played_through_its_waypoints_at_bounded_speed_and_the_button_waits() {
        let start = Point::new(0.0, 0.0, 100.0);
        let (mut dev, mut ctl) = mouse_stylus(MouseConfig {
            plane_point: start,
            ..Default::default()
        });
        assert_eq!(dev.read().unwrap().unwrap().position, start);
        let w = [
            Waypoint {
                at: Point::new(0.0, 0.0, 110.0),
                speed: 2000.0,
            },
            Waypoint {
                at: Point::new(30.0, 0.0, 110.0),
                speed: 2000.0,
            },
            Waypoint {
                at: Point::new(30.0, 0.0, 95.0),
                speed: 500.0,
            },
        ];
        let id = ctl.travel(&w).unwrap();
        ctl.set_buttons(1);
        let corners = [start, w[0].at, w[1].at, w[2].at];
        let mut prev = start;
        let mut reads = 0;
        loop {
            std::thread::sleep(std::time::Duration::from_micros(500));
            let s = dev.read().unwrap().unwrap();
            dev.send_force(Vector::zeros()).unwrap();
            reads += 1;
            let step = (s.position - prev).norm();
            assert!(
                step <= 2000.0 * MAX_STEP_S + 1e-9,
                "read {reads}: {step} mm"
            );
            assert!(to_polyline(&s.position, &corners) < 1e-9, "{}", s.position);
            prev = s.position;
            let done = ctl.force().path_done == id;
            if s.position == w[2].at {
                assert_eq!(s.buttons, 1, "pressed on arrival");
                assert!(done);
                break;
            }
            assert_eq!(s.buttons, 0, "the button waits for the end of the path");
            assert!(!done);
            assert!(reads < 10_000, "never arrived");
        }
        // 10 + 30 mm at 2 m/s and 15 mm at 0.5 m/s take at least 50 ms
        assert!(reads >= 50 / 2, "{reads} reads");
        // An empty path is refused; a jump is immediate.
        assert_eq!(ctl.travel(&[]), None);
        ctl.set_hip(start);
        assert_eq!(dev.read().unwrap().unwrap().position, start);
    }
}
