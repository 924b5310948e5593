//! Temporal coherence for the servo: the neighbourhood of the tip proxy as a short list of
//! BVH subtrees that together hold every triangle within a validity radius of a centre.
//! While a query's whole reach stays inside that ball, searching those subtrees alone
//! gives exactly the answer of a search from the root — without the root-to-leaf descent,
//! whose cache misses dominate on million-triangle parts — and it is refilled from the
//! tree only when the proxy leaves it.
//!
//! Exactness: every triangle within `radius` of `center` lies in a leaf whose box is within
//! `radius` of `center`, and every such leaf lies under one of the listed subtrees (the
//! collection descends every node whose box is within `radius`). A query all of whose
//! candidates lie within `radius` of `center` therefore sees all of them.

use super::closest_point::ClosestPoint;
use super::sphere_cast::{SphereHit, CONTACT_SLACK};
use crate::geometry::bvh::TRAVERSAL_STACK;
use crate::geometry::part::Part;
use crate::math::{Point, Vector};

/// Most subtrees a neighbourhood lists.
pub const NEIGHBOURHOOD_CAPACITY: usize = 48;
/// Stack size of a traversal started from up to that many seeds.
pub(crate) const SEEDED_STACK: usize = TRAVERSAL_STACK + NEIGHBOURHOOD_CAPACITY;

/// A cached neighbourhood of a part (see the module docs). `Copy`, fixed size, no heap.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood {
    part_id: u64,
    center: Point,
    radius: f64,
    seeds: [u32; NEIGHBOURHOOD_CAPACITY],
    len: usize,
}

impl Default for Neighbourhood {
    fn default() -> Self {
        Neighbourhood {
            part_id: 0,
            center: Point::origin(),
            radius: -1.0,
            seeds: [0; NEIGHBOURHOOD_CAPACITY],
            len: 0,
        }
    }
}

impl Neighbourhood {
    /// An empty neighbourhood (covers nothing).
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether everything within `reach` of `p` lies inside this neighbourhood of `part`.
    #[inline]
    pub fn covers(&self, part: &Part, p: &Point, reach: f64) -> bool {
        self.part_id == part.id() && (p - self.center).norm() + reach <= self.radius
    }

    /// Collects the subtrees for the ball (`center`, `radius`): nodes within `radius`
    /// whose box is no larger than `radius` across, or leaves. Returns false (and covers
    /// nothing) if more than [`NEIGHBOURHOOD_CAPACITY`] are needed.
    pub fn fill(&mut self, part: &Part, center: &Point, radius: f64) -> bool {
        self.radius = -1.0;
        self.len = 0;
        let nodes = part.bvh().nodes();
        if nodes.is_empty()
            || !super::non_negative(radius)
            || !center.coords.iter().all(|c| c.is_finite())
        {
            return false;
        }
        let r2 = radius * radius;
        let mut stack = [0u32; TRAVERSAL_STACK];
        let mut sp = 0;
        if nodes[0].distance_squared(center) <= r2 {
            stack[0] = 0;
            sp = 1;
        }
        while sp > 0 {
            sp -= 1;
            let ni = stack[sp];
            let node = &nodes[ni as usize];
            let (lo, hi) = node.bounds();
            let size = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
            if node.is_leaf() || size <= radius {
                if self.len == NEIGHBOURHOOD_CAPACITY {
                    self.len = 0;
                    return false;
                }
                self.seeds[self.len] = ni;
                self.len += 1;
                continue;
            }
            for child in [node.first + 1, node.first] {
                if nodes[child as usize].distance_squared(center) <= r2 {
                    stack[sp] = child;
                    sp += 1;
                }
            }
        }
        self.part_id = part.id();
        self.center = *center;
        self.radius = radius;
        true
    }

    /// Number of listed subtrees.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no subtree is listed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Makes sure this neighbourhood covers `reach` around `p`, refilling it around `p`
    /// with the largest radius in `radii` (tried in order) that fits; false if none fits
    /// (the caller then queries the whole tree).
    pub fn ensure(&mut self, part: &Part, p: &Point, reach: f64, radii: &[f64]) -> bool {
        if self.covers(part, p, reach) {
            return true;
        }
        radii
            .iter()
            .filter(|&&r| r >= reach)
            .any(|&r| self.fill(part, p, r))
    }

    /// [`Part::cast_sphere`], searching only this neighbourhood when it covers the cast
    /// (the whole tree otherwise). Same answer either way.
    pub fn cast_sphere(
        &self,
        part: &Part,
        start: &Point,
        motion: &Vector,
        radius: f64,
    ) -> Option<SphereHit> {
        let reach = motion.norm() + radius + 2.0 * CONTACT_SLACK;
        if self.covers(part, start, reach) {
            part.cast_sphere_from(start, motion, radius, &self.seeds[..self.len])
        } else {
            part.cast_sphere(start, motion, radius)
        }
    }

    /// [`Part::closest_point`] within a finite `max_distance`, searching only this
    /// neighbourhood when it covers that ball (the whole tree otherwise). Same answer.
    pub fn closest_point(
        &self,
        part: &Part,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
    ) -> Option<ClosestPoint> {
        if self.covers(part, p, max_distance) {
            part.closest_point_from(p, max_distance, hint, &self.seeds[..self.len])
        } else {
            part.closest_point_hinted(p, max_distance, hint)
        }
    }
}
