//! Exact, allocation-free geometric queries against a part.
//!
//! All of them walk the part's [`Bvh`](crate::geometry::bvh::Bvh) with a fixed-size stack
//! and test triangles with the exact primitives in [`triangle`].

pub mod closest_point;
pub mod local;
pub mod overlap;
mod scan_bounds;
pub mod segment_distance;
pub mod sphere_cast;
pub mod swept;
mod traverse;
pub mod triangle;

pub use closest_point::{ClosestPoint, Feature};
pub use local::{NearStats, Neighbourhood};
pub use segment_distance::SegmentNearest;
pub use sphere_cast::{SphereHit, CONTACT_SLACK, TANGENT_TOLERANCE};

/// `x ≥ 0` (false for NaN): the check every query makes on its radius / bound.
#[inline]
fn non_negative(x: f64) -> bool {
    x >= 0.0
}

#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests_bounds;
#[cfg(test)]
mod tests_brute;
#[cfg(test)]
mod tests_coherent;
#[cfg(test)]
mod tests_disks;
#[cfg(test)]
mod tests_parry;
#[cfg(test)]
mod tests_perf;
#[cfg(test)]
mod tests_reach;
#[cfg(test)]
mod tests_touch;
#[cfg(test)]
mod tests_wall;
