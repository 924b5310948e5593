//! The force constraint plane (paper §3.3.2, Fig. 12): a spring that keeps the HIP on a
//! plane through a guiding segment and an operator-chosen point while a path is taught.

use crate::math::{Point, Vector};

/// A plane through `origin` with unit `normal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstraintPlane {
    pub origin: Point,
    pub normal: Vector,
    /// Spring gain, N/mm.
    pub gain: f64,
}

impl ConstraintPlane {
    /// The plane through segment `p1 p2` and the point `through`; `None` if the three are
    /// (nearly) collinear.
    pub fn through_segment(p1: &Point, p2: &Point, through: &Point, gain: f64) -> Option<Self> {
        let n = (p2 - p1).cross(&(through - p1));
        let len = n.norm();
        let scale = (p2 - p1).norm() * (through - p1).norm();
        if len.is_nan() || len <= 1e-9 * scale {
            return None;
        }
        Some(ConstraintPlane {
            origin: *p1,
            normal: n / len,
            gain,
        })
    }

    /// Spring force `−k · ((HIP − O)·n) · n` pulling the HIP back onto the plane.
    pub fn force(&self, hip: &Point) -> Vector {
        -self.normal * (self.gain * (hip - self.origin).dot(&self.normal))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulls_back_onto_the_plane_only_across_it() {
        let c = ConstraintPlane::through_segment(
            &Point::origin(),
            &Point::new(10.0, 0.0, 0.0),
            &Point::new(0.0, 0.0, 5.0),
            0.4,
        )
        .unwrap();
        // plane y = 0
        let f = c.force(&Point::new(3.0, 2.0, 7.0));
        assert!((f - Vector::new(0.0, -0.8, 0.0)).norm() < 1e-12);
        assert!(c.force(&Point::new(3.0, 0.0, 7.0)).norm() < 1e-12);
        assert!(ConstraintPlane::through_segment(
            &Point::origin(),
            &Point::new(1.0, 0.0, 0.0),
            &Point::new(2.0, 0.0, 0.0),
            1.0
        )
        .is_none());
    }
}
