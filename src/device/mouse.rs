//! A virtual stylus for everyone without a haptic device: the GUI moves the HIP with the
//! mouse (a cursor ray meets a work plane; the wheel moves the HIP along the plane's
//! normal) and shows the force the servo computed — it is not felt.
//!
//! [`mouse_stylus`] makes the two halves: the [`MouseStylus`] device runs on the servo
//! thread, the [`MouseControl`] stays with the GUI. They talk through two triple buffers
//! (wait-free, no allocation after creation).

use std::time::Instant;

use triple_buffer::{triple_buffer, Input, Output};

use super::{cap_force, DeviceFault, DeviceSample, HapticDevice};
use crate::math::{Point, Vector};

/// What the GUI publishes: the HIP and the buttons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseInput {
    pub hip: Point,
    pub buttons: u32,
}

/// What the servo publishes back: the force it computed for the HIP, N, machine frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouseFeedback {
    pub force: Vector,
    pub hip: Point,
}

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
    let (input_in, input_out) = triple_buffer(&MouseInput { hip, buttons: 0 });
    let (fb_in, fb_out) = triple_buffer(&MouseFeedback {
        force: Vector::zeros(),
        hip,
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
        },
        MouseControl {
            input: input_in,
            feedback: fb_out,
            plane_point: config.plane_point,
            normal,
            depth: 0.0,
            depth_per_notch: config.depth_per_notch,
            on_plane: config.plane_point,
            state: MouseInput { hip, buttons: 0 },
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
        self.publish();
    }

    /// The HIP the GUI asked for.
    pub fn hip(&self) -> Point {
        self.state.hip
    }

    /// The latest force the servo computed for the mouse HIP (to show, not felt).
    pub fn force(&mut self) -> MouseFeedback {
        *self.feedback.read()
    }

    fn publish(&mut self) {
        self.state.hip = self.on_plane + self.normal * self.depth;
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
}

impl HapticDevice for MouseStylus {
    fn name(&self) -> &str {
        "mouse"
    }
    fn read(&mut self) -> Result<Option<DeviceSample>, DeviceFault> {
        let now = Instant::now();
        let t0 = *self.t0.get_or_insert(now);
        let m = *self.input.read();
        if let Some((t_last, p_last)) = self.last {
            let dt = (now - t_last).as_secs_f64();
            if dt > 1e-6 {
                let v = (m.hip - p_last) / dt;
                self.velocity += (v - self.velocity) * self.smoothing;
            }
        }
        self.last = Some((now, m.hip));
        self.hip = m.hip;
        Ok(Some(DeviceSample {
            t: (now - t0).as_secs_f64(),
            position: m.hip,
            velocity: self.velocity,
            buttons: m.buttons,
        }))
    }
    fn send_force(&mut self, force: Vector) -> Result<(), DeviceFault> {
        self.feedback.write(MouseFeedback {
            force: cap_force(force, self.max_force),
            hip: self.hip,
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
}
