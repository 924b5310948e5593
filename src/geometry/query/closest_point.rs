//! Nearest surface point of a part to a point.

use super::local::touch::TouchCollector;
use super::local::SEEDED_STACK;
use super::traverse::{walk, Visitor};
use super::triangle::closest_point_on_triangle;
use crate::geometry::bvh::{BvhNode, NodeDisk, TRAVERSAL_STACK};
use crate::geometry::part::Part;
use crate::math::Point;

/// The feature of a triangle a closest point lies on. Edge `k` joins corner `k` and corner
/// `k + 1 (mod 3)`; vertex `k` is corner `k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Feature {
    /// The triangle's interior.
    Face,
    /// Edge `k` (excluding its end points).
    Edge(u8),
    /// Corner `k`.
    Vertex(u8),
}

/// Result of [`Part::closest_point`].
#[derive(Clone, Copy, Debug)]
pub struct ClosestPoint {
    /// Index of the triangle the point lies on.
    pub triangle: u32,
    /// The nearest surface point.
    pub point: Point,
    /// Distance from the query point to `point`.
    pub distance: f64,
    /// Where on the triangle `point` lies.
    pub feature: Feature,
}

impl Part {
    /// Nearest surface point to `p` no farther than `max_distance` (`f64::INFINITY`
    /// allowed), or `None` if there is none (or the input is not finite / negative).
    ///
    /// Ties go to the lowest triangle index, so the answer is the same on every call and
    /// the same as a brute-force loop's. Allocation-free.
    pub fn closest_point(&self, p: &Point, max_distance: f64) -> Option<ClosestPoint> {
        self.closest_point_hinted(p, max_distance, None)
    }

    /// [`Part::closest_point`] warm-started from `hint`, a triangle believed to be near
    /// `p` (typically the previous answer along a trajectory): its distance bounds the
    /// search from the start, so far fewer nodes are visited. Same answer as without the
    /// hint. Allocation-free.
    pub fn closest_point_hinted(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
    ) -> Option<ClosestPoint> {
        self.closest_point_from(p, max_distance, hint, &[0])
    }

    /// The search from the given subtrees (`&[0]`: the whole tree); see
    /// [`super::local::Neighbourhood`] for when a few subtrees hold every candidate.
    pub(crate) fn closest_point_from(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        seeds: &[u32],
    ) -> Option<ClosestPoint> {
        let mut off = TouchCollector::OFF;
        self.closest_point_collecting(p, max_distance, hint, seeds, &mut off)
    }

    /// [`Part::closest_point_from`] that also notes in `collect` every triangle within
    /// its radius (cut to `max_distance`) of `p`: the walk keeps the nodes within that
    /// radius open too.
    pub(crate) fn closest_point_collecting(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        seeds: &[u32],
        collect: &mut TouchCollector,
    ) -> Option<ClosestPoint> {
        collect.limit(max_distance);
        if !super::non_negative(max_distance) || !p.coords.iter().all(|c| c.is_finite()) {
            return None;
        }
        self.bvh().nodes().first()?;
        let v = self.nearest(p, max_distance, hint, seeds, *collect);
        *collect = v.collect;
        v.best
    }

    /// The walk of [`Part::closest_point_collecting`].
    fn nearest(
        &self,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        seeds: &[u32],
        collect: TouchCollector,
    ) -> Nearest {
        let mut v = Nearest {
            p: *p,
            best_d2: max_distance * max_distance,
            best: None,
            collect,
        };
        if let Some(tri) = hint.filter(|&h| (h as usize) < self.triangle_count()) {
            v.consider(tri, &self.corners(tri));
        }
        let seeds = seeds.iter().rev().take(SEEDED_STACK - TRAVERSAL_STACK);
        walk::<_, SEEDED_STACK>(self, seeds.copied(), &mut v);
        v
    }
}

/// The closest-point search: nodes by squared box distance, the nearest triangle so far
/// (ties to the lowest index) bounding the rest.
struct Nearest {
    p: Point,
    best_d2: f64,
    best: Option<ClosestPoint>,
    /// The triangles within its radius, where it collects (nodes within it stay open).
    collect: TouchCollector,
}

impl Nearest {
    /// The squared distance beyond which nothing matters: the best so far, or the
    /// collection's radius if larger.
    #[inline]
    fn bound(&self) -> f64 {
        self.best_d2.max(self.collect.r2)
    }

    /// Takes `tri` if nearer (or tied and lower); returns its squared distance.
    #[inline]
    fn consider(&mut self, tri: u32, corners: &[Point; 3]) -> f64 {
        let (q, feature) = closest_point_on_triangle(&self.p, corners);
        let d2 = (self.p - q).norm_squared();
        let better = match &self.best {
            None => d2 <= self.best_d2,
            Some(b) => d2 < self.best_d2 || (d2 == self.best_d2 && tri < b.triangle),
        };
        if better {
            self.best_d2 = d2;
            self.best = Some(ClosestPoint {
                triangle: tri,
                point: q,
                distance: d2.sqrt(),
                feature,
            });
        }
        d2
    }
}

impl Visitor for Nearest {
    const BEST_FIRST: bool = true;
    const DISKS: bool = true;

    #[inline]
    fn key(&self, node: &BvhNode) -> Option<f64> {
        Some(node.distance_squared(&self.p))
    }

    /// The farther of the box and the thick disk: on a fine surface the disk's bound
    /// rejects the boxes around the nearest point that the box's does not.
    #[inline]
    fn key_disk(&self, node: &BvhNode, disk: &NodeDisk) -> Option<f64> {
        Some(disk.point_key(node, &self.p, self.bound()))
    }

    #[inline]
    fn open(&self, key: f64) -> bool {
        key <= self.bound()
    }

    #[inline]
    fn triangle(&mut self, tri: u32, corners: &[Point; 3]) {
        let d2 = self.consider(tri, corners);
        self.collect.note(tri, d2);
    }
}
