//! PH10-like probe head indexing: A (tilt) and B (rotation) in 7.5° steps.
//!
//! Convention: A = 0 points the probe straight down (−Z). A tilts the probe towards −Y
//! (the operator's side) at B = 0; B then turns it about +Z (right-handed), so
//! A90B90 points along +X.

use crate::math::{Isometry, Vector};
use crate::na::{Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Indexing step of the head, degrees.
pub const INDEX_STEP_DEG: f64 = 7.5;
/// A-axis range, degrees.
pub const A_RANGE_DEG: (f64, f64) = (0.0, 105.0);
/// B-axis range, degrees.
pub const B_RANGE_DEG: (f64, f64) = (-180.0, 180.0);

/// Probe head angles in degrees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HeadAngles {
    pub a: f64,
    pub b: f64,
}

impl HeadAngles {
    /// Checked constructor: both angles within range and on the 7.5° index grid.
    pub fn new(a: f64, b: f64) -> Result<HeadAngles, String> {
        let h = HeadAngles { a, b };
        h.validate()?;
        Ok(h)
    }

    /// Checks range and indexing of both angles.
    pub fn validate(&self) -> Result<(), String> {
        check_axis("A", self.a, A_RANGE_DEG)?;
        check_axis("B", self.b, B_RANGE_DEG)
    }

    /// Rotation from the probe's own frame (probe pointing along −Z) to the machine frame.
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        let rz = Rotation3::from_axis_angle(&Vector::z_axis(), self.b.to_radians());
        let rx = Rotation3::from_axis_angle(&Vector::x_axis(), -self.a.to_radians());
        UnitQuaternion::from_rotation_matrix(&(rz * rx))
    }

    /// Unit vector from the head towards the tip (the DMIS probe direction).
    pub fn probe_direction(&self) -> Vector {
        self.rotation() * Vector::new(0.0, 0.0, -1.0)
    }

    /// Unit vector along the stylus from the tip towards the head.
    pub fn stylus_axis(&self) -> Vector {
        -self.probe_direction()
    }

    /// The probe frame placed at `origin` (used to pose the assembly).
    pub fn frame_at(&self, origin: Vector) -> Isometry {
        Isometry::from_parts(origin.into(), self.rotation())
    }
}

fn check_axis(name: &str, v: f64, (lo, hi): (f64, f64)) -> Result<(), String> {
    if !v.is_finite() || v < lo - 1e-9 || v > hi + 1e-9 {
        return Err(format!("head angle {name} = {v}° is outside {lo}°..{hi}°"));
    }
    let steps = v / INDEX_STEP_DEG;
    if (steps - steps.round()).abs() > 1e-6 {
        return Err(format!(
            "head angle {name} = {v}° is not on the {INDEX_STEP_DEG}° index grid"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vector, b: Vector) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn directions_follow_the_convention() {
        assert!(close(
            HeadAngles::new(0.0, 0.0).unwrap().probe_direction(),
            -Vector::z()
        ));
        assert!(close(
            HeadAngles::new(90.0, 0.0).unwrap().probe_direction(),
            -Vector::y()
        ));
        assert!(close(
            HeadAngles::new(90.0, 90.0).unwrap().probe_direction(),
            Vector::x()
        ));
        let h = HeadAngles::new(45.0, 0.0).unwrap();
        assert!((h.stylus_axis().dot(&Vector::z()) - 45f64.to_radians().cos()).abs() < 1e-12);
    }

    #[test]
    fn indexing_is_enforced() {
        assert!(HeadAngles::new(7.5, -172.5).is_ok());
        assert!(HeadAngles::new(10.0, 0.0).is_err());
        assert!(HeadAngles::new(112.5, 0.0).is_err());
        assert!(HeadAngles::new(0.0, 187.5).is_err());
        assert!(HeadAngles::new(f64::NAN, 0.0).is_err());
    }
}
