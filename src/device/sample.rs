//! The sample a haptic device reports each millisecond.

use crate::math::{Point, Vector};

/// Bit of the main stylus button in [`DeviceSample::buttons`].
pub const MAIN_BUTTON: u32 = 1;

/// One device reading, in the machine frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeviceSample {
    /// Time, s.
    pub t: f64,
    /// Haptic interface point: the tip-centre position the operator commands, mm.
    pub position: Point,
    /// HIP velocity, mm/s.
    pub velocity: Vector,
    /// Button bits; bit 0 is the main button.
    pub buttons: u32,
}

/// Positions further than this from the machine origin (mm) are treated as device faults.
pub const MAX_ABS_COORDINATE: f64 = 1.0e6;

impl DeviceSample {
    /// True when every number is finite and within [`MAX_ABS_COORDINATE`].
    pub fn is_sane(&self) -> bool {
        self.t.is_finite()
            && self
                .position
                .iter()
                .all(|c| c.is_finite() && c.abs() < MAX_ABS_COORDINATE)
            && self
                .velocity
                .iter()
                .all(|c| c.is_finite() && c.abs() < MAX_ABS_COORDINATE)
    }
}
