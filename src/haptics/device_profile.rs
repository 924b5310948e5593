//! What a desk haptic device can render, and the documented mapping from the stylus's
//! physical stiffness (eq 4, 7, 9: tens of thousands of N/mm) into that range.
//!
//! The mapping is a power law anchored at both ends:
//! `k_dev(k) = k_dev_radial · (k / k_r)^β`, `β = ln(k_dev_axial / k_dev_radial) / ln(k_a / k_r)`,
//! so the physical radial stiffness k_r maps to `radial_stiffness`, the axial k_a to
//! `axial_stiffness`, everything in between keeps its order and eq 9 stays continuous; the
//! result is capped at `stiffness_cap`. The force sent is then capped at `max_force`.

use serde::{Deserialize, Serialize};

use crate::math::Vector;

/// A haptic device's rendering limits. Defaults: 3D Systems Touch (3.3 N peak force,
/// nominal stiffness about 1 N/mm on its softest axis).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeviceProfile {
    /// Peak force F_s, N. Also eq 1's `c`.
    pub max_force: f64,
    /// Device stiffness rendered for an axial press (θ ≤ θ_s), N/mm.
    pub axial_stiffness: f64,
    /// Device stiffness rendered for a radial press (θ = 90°), N/mm.
    pub radial_stiffness: f64,
    /// Hard cap on any rendered stiffness, N/mm.
    pub stiffness_cap: f64,
}

impl Default for DeviceProfile {
    fn default() -> Self {
        DeviceProfile::touch()
    }
}

impl DeviceProfile {
    /// 3D Systems Touch: 3.3 N peak, ~1.02 N/mm nominal (z axis).
    pub fn touch() -> DeviceProfile {
        DeviceProfile {
            max_force: 3.3,
            axial_stiffness: 1.0,
            radial_stiffness: 0.25,
            stiffness_cap: 1.0,
        }
    }

    /// Maps a physical stiffness `k` (between `k_r` and `k_a`, N/mm) into device stiffness.
    pub fn map_stiffness(&self, k: f64, k_a: f64, k_r: f64) -> f64 {
        let span = (k_a / k_r).ln();
        let k_dev = if span > 0.0 && k.is_finite() && k > 0.0 {
            let beta = (self.axial_stiffness / self.radial_stiffness).ln() / span;
            self.radial_stiffness * (k / k_r).powf(beta)
        } else {
            self.radial_stiffness
        };
        k_dev.clamp(0.0, self.stiffness_cap)
    }

    /// The force actually sent: non-finite components give zero force, and the magnitude
    /// never exceeds `max_force`.
    pub fn clamp_force(&self, f: Vector) -> Vector {
        if !f.iter().all(|c| c.is_finite()) {
            return Vector::zeros();
        }
        let n = f.norm();
        if n > self.max_force {
            f * (self.max_force / n)
        } else {
            f
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::haptics::stiffness::StylusStiffness;
    use crate::haptics::tip_contact::contact_stiffness;

    #[test]
    fn end_points_map_to_the_anchors_and_order_is_kept() {
        let d = DeviceProfile::touch();
        let s = StylusStiffness::of_stylus(2.0, 100.0, 210_000.0);
        assert!((d.map_stiffness(s.k_a, s.k_a, s.k_r) - d.axial_stiffness).abs() < 1e-12);
        assert!((d.map_stiffness(s.k_r, s.k_a, s.k_r) - d.radial_stiffness).abs() < 1e-12);
        let mut last = 0.0;
        for deg in (0..=90).rev() {
            let k = contact_stiffness((deg as f64).to_radians(), s.k_a, s.k_r);
            let m = d.map_stiffness(k, s.k_a, s.k_r);
            assert!(m >= last - 1e-12 && m <= d.stiffness_cap);
            last = m;
        }
    }

    #[test]
    fn sent_force_is_capped_and_never_nan() {
        let d = DeviceProfile::touch();
        assert!((d.clamp_force(Vector::new(10.0, 0.0, 0.0)).norm() - 3.3).abs() < 1e-12);
        assert_eq!(
            d.clamp_force(Vector::new(f64::NAN, 1.0, 0.0)),
            Vector::zeros()
        );
        assert_eq!(
            d.clamp_force(Vector::new(f64::INFINITY, 1.0, 0.0)),
            Vector::zeros()
        );
        let small = Vector::new(0.1, 0.2, 0.3);
        assert_eq!(d.clamp_force(small), small);
    }
}
