//! Invalid collision force, paper eq 1: any probe-assembly component other than the tip
//! touching the part or the machine.

use crate::math::Vector;

/// Below this speed (mm/s) the motion direction is taken as unknown.
pub const MIN_DIRECTION_SPEED: f64 = 1.0;

/// Eq 1: `F = −c · v / |v|`, the full force `c` against the motion.
///
/// When the assembly is (nearly) at rest the paper's direction is undefined; then
/// `fallback` (a unit vector: the caller passes the opposite of the last significant
/// motion, or the retract direction up the stylus) is used, so the alert is always felt.
pub fn invalid_collision_force(c: f64, velocity: &Vector, fallback: &Vector) -> Vector {
    let speed = velocity.norm();
    if speed.is_finite() && speed >= MIN_DIRECTION_SPEED {
        -velocity * (c / speed)
    } else {
        fallback * c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opposes_motion_at_full_force() {
        let f = invalid_collision_force(3.3, &Vector::new(30.0, -40.0, 0.0), &Vector::z());
        assert!((f.norm() - 3.3).abs() < 1e-12);
        assert!((f.normalize() - Vector::new(-0.6, 0.8, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn at_rest_uses_the_fallback() {
        let f = invalid_collision_force(3.3, &Vector::new(0.1, 0.0, 0.0), &Vector::z());
        assert!((f - Vector::new(0.0, 0.0, 3.3)).norm() < 1e-12);
        let f = invalid_collision_force(3.3, &Vector::new(f64::NAN, 0.0, 0.0), &Vector::z());
        assert!(f.iter().all(|c| c.is_finite()));
    }
}
