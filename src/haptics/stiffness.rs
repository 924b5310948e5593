//! Stylus stiffness, paper eq 2–7: the stylus is a cantilever that is far stiffer along its
//! axis (compression) than across it (bending).
//!
//! Units: E in N/mm², lengths in mm, stiffness in N/mm, force in N.

use std::f64::consts::PI;

/// Cross-section area `A = π r²` of a stylus shaft of radius `r`.
pub fn shaft_area(radius: f64) -> f64 {
    PI * radius * radius
}

/// Slenderness `C = r / L` (used in eq 7).
pub fn slenderness(radius: f64, length: f64) -> f64 {
    radius / length
}

/// Eq 2: axial displacement of the tip under an axial force, `δ_a = F·L / (E·A)`.
pub fn axial_displacement(force: f64, e: f64, area: f64, length: f64) -> f64 {
    force * length / (e * area)
}

/// Eq 3 and eq 6: Hooke's law for the stylus, `F = k·δ`.
pub fn spring_force(k: f64, delta: f64) -> f64 {
    k * delta
}

/// Eq 4: axial spring constant `k_a = E·A / L`.
pub fn axial_stiffness(e: f64, area: f64, length: f64) -> f64 {
    e * area / length
}

/// Eq 5: radial (bending) displacement of the tip, `δ_r = 5·F·L³ / (48·E·A·r²)`.
pub fn radial_displacement(force: f64, e: f64, area: f64, length: f64, radius: f64) -> f64 {
    5.0 * force * length.powi(3) / (48.0 * e * area * radius * radius)
}

/// Eq 7: radial spring constant `k_r = 48·E·A·C² / (5·L)`, with `C = r / L`.
pub fn radial_stiffness(e: f64, area: f64, length: f64, radius: f64) -> f64 {
    let c = slenderness(radius, length);
    48.0 * e * area * c * c / (5.0 * length)
}

/// The two physical spring constants of one stylus.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StylusStiffness {
    /// Axial, eq 4 (N/mm).
    pub k_a: f64,
    /// Radial, eq 7 (N/mm).
    pub k_r: f64,
}

impl StylusStiffness {
    /// From the shaft radius `r`, length `L` (mm) and modulus `E` (N/mm²).
    pub fn of_stylus(radius: f64, length: f64, e: f64) -> StylusStiffness {
        let a = shaft_area(radius);
        StylusStiffness {
            k_a: axial_stiffness(e, a, length),
            k_r: radial_stiffness(e, a, length, radius),
        }
    }

    /// `k_a / k_r = 5 / (48 C²)`.
    pub fn ratio(&self) -> f64 {
        self.k_a / self.k_r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEEL: f64 = 210_000.0;

    #[test]
    fn paper_example_ratio_is_about_260() {
        // r = 2 mm, L = 100 mm: C = 0.02, k_a/k_r = 5/(48·0.0004) = 260.4.
        let s = StylusStiffness::of_stylus(2.0, 100.0, STEEL);
        assert!((s.ratio() - 260.4167).abs() < 1e-3, "ratio {}", s.ratio());
        assert!(s.ratio() > 255.0 && s.ratio() < 265.0);
    }

    #[test]
    fn springs_invert_the_displacements() {
        let (r, l, e) = (1.5, 40.0, 600_000.0);
        let a = shaft_area(r);
        let f = 2.5;
        let ka = axial_stiffness(e, a, l);
        let kr = radial_stiffness(e, a, l, r);
        assert!((spring_force(ka, axial_displacement(f, e, a, l)) - f).abs() < 1e-12);
        assert!((spring_force(kr, radial_displacement(f, e, a, l, r)) - f).abs() < 1e-12);
    }

    #[test]
    fn longer_thinner_styli_bend_more() {
        let short = StylusStiffness::of_stylus(2.0, 50.0, STEEL);
        let long = StylusStiffness::of_stylus(2.0, 100.0, STEEL);
        assert!(long.k_r < short.k_r / 7.9 && long.k_r > short.k_r / 8.1); // k_r ∝ 1/L³
        assert!((long.k_a - short.k_a / 2.0).abs() < 1e-9); // k_a ∝ 1/L
    }
}
