//! The radii a [`Neighbourhood`] tries, from the part's triangle density.

#[cfg(doc)]
use super::Neighbourhood;
use super::TRIANGLE_CAPACITY;
#[cfg(doc)]
use crate::geometry::part::Part;

/// Extras over the height above the surface the radii of [`near_radii`] are chosen from,
/// largest first, mm.
/// (None with less room: a ball that barely covers the tip's travel
/// would refill every tick, and [`Neighbourhood::ensure`] keeps to the smaller radii
/// once one was kept.)
const EXTRAS: [f64; 5] = [2.0, 1.0, 0.5, 0.25, 0.15];
/// Extras of [`near_radii`]'s radii for the subtrees alone (no ball holds few enough
/// triangles for the scan), mm.
const SUBTREE_EXTRAS: [f64; 3] = [1.0, 0.5, 0.25];
/// Most radii [`near_radii`] gives.
pub const RADII: usize = 4;
/// Cached triangles per triangle of the ball's cap at which a radius is not even tried:
/// [`Neighbourhood::ensure`] counts what actually fits, so this only drops radii that
/// cannot (the leaves within the ball reach past it, a curved or folded surface puts more
/// of itself within it: the count is rarely below the cap's).
const OVERSHOOT: f64 = 1.0;

/// The radii a [`Neighbourhood`] tries, chosen for the part's density (see [`near_radii`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearRadii {
    radii: [f64; RADII],
    len: usize,
    /// Whether any of them is expected to hold few enough triangles for the scan.
    pub scan: bool,
}

impl NearRadii {
    /// The radii, largest first.
    pub fn as_slice(&self) -> &[f64] {
        &self.radii[..self.len]
    }
}

/// The radii for a neighbourhood of a point about `height` mm off the surface (the tip
/// proxy: the tip radius) that must cover `reach` (mm), on a part with `density`
/// triangles per mm² ([`Part::density`]): `height` plus each extra whose ball is expected
/// to hold at most [`TRIANGLE_CAPACITY`] triangles — `π·(R² − height²)·density`, the cap
/// a plane at `height` cuts from the ball, times [`OVERSHOOT`] — the largest [`RADII`] of
/// them ([`Neighbourhood::ensure`] skips those below its reach). Where none is, the
/// radii of [`SUBTREE_EXTRAS`], at least `reach` (the subtrees alone: the neighbourhood
/// then skips the triangle scan). So the neighbourhood's reach
/// shrinks as the mesh gets finer, down to what its capacity holds.
pub fn near_radii(density: f64, height: f64, reach: f64) -> NearRadii {
    let mut out = NearRadii {
        radii: [0.0; RADII],
        len: 0,
        scan: true,
    };
    let expected = |r: f64| std::f64::consts::PI * (r * r - height * height).max(0.0) * density;
    for e in EXTRAS {
        let r = height + e;
        if expected(r) * OVERSHOOT <= TRIANGLE_CAPACITY as f64 && out.len < RADII {
            out.radii[out.len] = r;
            out.len += 1;
        }
    }
    if out.len == 0 {
        out.scan = false;
        for e in SUBTREE_EXTRAS {
            out.radii[out.len] = (height + e).max(reach);
            out.len += 1;
        }
    }
    out
}
