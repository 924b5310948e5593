//! The velocity coefficient, paper eq 10.

use serde::{Deserialize, Serialize};

/// The paper's maximum probe speed, mm/s.
pub const PAPER_V_MAX: f64 = 100.0;

/// Eq 10: `k_v = v / v_max`, taken literally (zero at rest, above 1 past v_max).
pub fn velocity_coefficient(speed: f64, v_max: f64) -> f64 {
    speed / v_max
}

/// How eq 10 is applied to the tip contact force.
///
/// Taken literally, a stylus pressed and held still feels nothing, which makes a surface
/// feel like it vanishes under a resting hand. The default is therefore `Floored`:
/// `k_v = clamp(v / v_max, floor, 1)` — the paper's law above the floor, never more than
/// the full contact force. `Literal` keeps the paper's law (the device maximum still caps
/// the force).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum VelocityLaw {
    Literal { v_max: f64 },
    Floored { v_max: f64, floor: f64 },
}

impl Default for VelocityLaw {
    fn default() -> Self {
        VelocityLaw::Floored {
            v_max: PAPER_V_MAX,
            floor: 0.35,
        }
    }
}

impl VelocityLaw {
    /// The coefficient for a tip speed in mm/s (non-finite speeds give 0).
    pub fn coefficient(&self, speed: f64) -> f64 {
        if !speed.is_finite() {
            return 0.0;
        }
        match *self {
            VelocityLaw::Literal { v_max } => velocity_coefficient(speed.abs(), v_max),
            VelocityLaw::Floored { v_max, floor } => {
                velocity_coefficient(speed.abs(), v_max).clamp(floor, 1.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literal_law_is_proportional() {
        let law = VelocityLaw::Literal { v_max: 100.0 };
        assert_eq!(law.coefficient(0.0), 0.0);
        assert!((law.coefficient(25.0) - 0.25).abs() < 1e-15);
        assert!((law.coefficient(200.0) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn floored_law_has_floor_and_ceiling() {
        let law = VelocityLaw::Floored {
            v_max: 100.0,
            floor: 0.35,
        };
        assert_eq!(law.coefficient(0.0), 0.35);
        assert!((law.coefficient(50.0) - 0.5).abs() < 1e-15);
        assert_eq!(law.coefficient(500.0), 1.0);
        assert_eq!(law.coefficient(f64::NAN), 0.0);
    }
}
