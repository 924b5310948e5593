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
//!
//! Where the leaves within the radius hold at most [`TRIANGLE_CAPACITY`] triangles (the
//! usual case on the tip's scale), the neighbourhood also keeps those triangles
//! themselves, in a compact array of boxes plus their precomputed sweep data
//! ([`PreparedTriangle`]): a sweep or a closest-point query is then a linear scan that
//! rejects most of them on the box alone and never touches the tree. The scan runs the
//! same per-triangle arithmetic as the tree search and keeps the same
//! (lowest `t` / distance, then lowest index) winner, so the answer is identical.
//!
//! The scans start from a hint (the triangle the caller last touched), which usually
//! settles the answer's bound at once, and pass the others through the branch-free
//! lower bounds of [`TriangleBounds`] first: only the few that those cannot exclude reach
//! the exact per-triangle code.

//!
//! Here: the cache, its refills and the queries' choice of scan, subtrees or tree;
//! `radii` (the radii tried, from the part's density), `scan` (the linear scans over the
//! cached triangles), `walks` (the tree walks that fill it).

mod radii;
mod scan;
pub mod touch;
mod walks;

pub use radii::{near_radii, NearRadii, RADII};
use touch::TouchCollector;
pub use touch::{TouchList, TOUCH_ROOM};

use super::closest_point::ClosestPoint;
use super::scan_bounds::TriangleBounds;
use super::sphere_cast::{triangle_box, PreparedTriangle, SphereHit, CONTACT_SLACK};
use super::traverse::walk;
use crate::geometry::bvh::TRAVERSAL_STACK;
use crate::geometry::part::Part;
use crate::math::{Point, Vector};
use walks::{Ball, Leaves, Subtrees};

/// Most subtrees a neighbourhood lists.
pub const NEIGHBOURHOOD_CAPACITY: usize = 128;
/// Most triangles a neighbourhood keeps for the linear scan (more: tree search only).
pub const TRIANGLE_CAPACITY: usize = 128;
/// From this many cached triangles on, a scan whose reach spans much of the neighbourhood
/// computes the lower bounds of all of them in one branch-free pass (otherwise the box
/// test, which then rejects most, goes first and the bounds only see what it keeps).
pub(crate) const WIDE_SCAN: usize = 32;
/// Refills that skip the triangle scan after one where no radius could keep it.
const SKIP_SCAN_REFILLS: u8 = 8;
/// How far ahead along the motion [`Neighbourhood::ensure`] centres a refilled ball, as
/// a fraction of the room between its radius and the reach it must cover (0: on the point).
pub const LEAD: f64 = 0.75;
/// Stack size of a traversal started from up to that many seeds.
pub(crate) const SEEDED_STACK: usize = TRAVERSAL_STACK + NEIGHBOURHOOD_CAPACITY;

/// What a [`Neighbourhood`] did since it was made: counts, for benchmarks and tests (a
/// coherent trajectory should refill rarely and almost never query the whole tree).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NearStats {
    /// [`Neighbourhood::ensure`] calls.
    pub ensures: u64,
    /// Those that refilled the neighbourhood (it did not cover the reach).
    pub refills: u64,
    /// Those after which it still did not cover the reach (no radius fitted).
    pub uncovered: u64,
    /// Queries answered by the linear scan over the cached triangles alone.
    pub scanned: u64,
    /// Queries answered by searching the listed subtrees.
    pub subtrees: u64,
    /// Queries that searched the whole tree (also after a partial scan).
    pub tree: u64,
    /// Those of them that reached farther than the neighbourhood's radius (a sweep as
    /// long as that: the proxy far behind a HIP pressed deep into the part), which no
    /// neighbourhood of its size holds.
    pub tree_long: u64,
    /// Sweeps answered by the touch list of the last contact query alone.
    pub touched: u64,
}

impl NearStats {
    /// The counts of two runs together.
    pub fn plus(&self, o: &NearStats) -> NearStats {
        NearStats {
            ensures: self.ensures + o.ensures,
            refills: self.refills + o.refills,
            uncovered: self.uncovered + o.uncovered,
            scanned: self.scanned + o.scanned,
            subtrees: self.subtrees + o.subtrees,
            tree: self.tree + o.tree,
            tree_long: self.tree_long + o.tree_long,
            touched: self.touched + o.touched,
        }
    }
}

/// A cached neighbourhood of a part (see the module docs). `Copy`, fixed size, no heap.
#[derive(Clone, Copy, Debug)]
pub struct Neighbourhood {
    part_id: u64,
    center: Point,
    radius: f64,
    seeds: [u32; NEIGHBOURHOOD_CAPACITY],
    len: usize,
    /// Number of cached triangles; meaningful only when `has_tris`.
    n_tris: usize,
    has_tris: bool,
    /// Index into the radii of the last refill that kept triangles: the next refill
    /// starts there, not at a larger radius already known to overflow.
    start_radius: usize,
    /// Refills left that go straight to the subtrees after one where no radius kept the
    /// triangles (a part too fine for the scan here need not pay for every try).
    skip_scan: u8,
    tri_ids: [u32; TRIANGLE_CAPACITY],
    tri_boxes: [[[f64; 3]; 2]; TRIANGLE_CAPACITY],
    tri_prep: [PreparedTriangle; TRIANGLE_CAPACITY],
    tri_bounds: TriangleBounds,
    /// The point of the last [`Neighbourhood::ensure`]: a refill centres its ball ahead
    /// of the new point, along the motion since.
    last_p: Option<Point>,
    /// The triangles around the point of the last contact query (see [`touch`]).
    touch: TouchList,
    stats: NearStats,
}

impl Default for Neighbourhood {
    fn default() -> Self {
        Neighbourhood {
            part_id: 0,
            center: Point::origin(),
            radius: -1.0,
            seeds: [0; NEIGHBOURHOOD_CAPACITY],
            len: 0,
            n_tris: 0,
            has_tris: false,
            start_radius: 0,
            skip_scan: 0,
            tri_ids: [0; TRIANGLE_CAPACITY],
            tri_boxes: [[[0.0; 3]; 2]; TRIANGLE_CAPACITY],
            tri_prep: [PreparedTriangle::EMPTY; TRIANGLE_CAPACITY],
            tri_bounds: TriangleBounds::default(),
            last_p: None,
            touch: TouchList::default(),
            stats: NearStats::default(),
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
    /// (by box and disk) whose box is no larger than half of `radius` across, or leaves:
    /// smaller subtrees, more tightly around the ball, cost the queries fewer node keys.
    /// Returns false (and covers nothing) if more than [`NEIGHBOURHOOD_CAPACITY`] are
    /// needed.
    pub fn fill(&mut self, part: &Part, center: &Point, radius: f64) -> bool {
        self.radius = -1.0;
        self.len = 0;
        self.has_tris = false;
        let nodes = part.bvh().nodes();
        if nodes.is_empty()
            || !super::non_negative(radius)
            || !center.coords.iter().all(|c| c.is_finite())
        {
            return false;
        }
        let r2 = radius * radius;
        let mut v = Subtrees {
            ball: Ball {
                center: *center,
                r2,
            },
            radius,
            seeds: &mut self.seeds,
            len: 0,
        };
        let fits = walk::<_, TRAVERSAL_STACK>(part, std::iter::once(0), &mut v);
        self.len = if fits { v.len } else { 0 };
        if !fits {
            return false;
        }
        self.part_id = part.id();
        self.center = *center;
        self.radius = radius;
        self.has_tris = self.collect_triangles(part, r2);
        true
    }

    /// Copies the triangles of every leaf within `sqrt(r2)` of the centre (under the
    /// seeds) into the scan arrays; false if they do not fit. The leaves are counted
    /// first, so an overflowing radius costs a descent, not the triangles' preparation.
    fn collect_triangles(&mut self, part: &Part, r2: f64) -> bool {
        let nodes = part.bvh().nodes();
        let mut v = Leaves {
            ball: Ball {
                center: self.center,
                r2,
            },
            leaves: [0u32; TRIANGLE_CAPACITY],
            n_leaves: 0,
            n: 0,
        };
        let seeds = self.seeds[..self.len].iter().copied();
        if !walk::<_, SEEDED_STACK>(part, seeds, &mut v) {
            self.n_tris = 0;
            return false;
        }
        let (leaves, n_leaves) = (v.leaves, v.n_leaves);
        let mut k = 0;
        self.tri_bounds.clear();
        for &ni in &leaves[..n_leaves] {
            for (tri, corners) in part.leaf(&nodes[ni as usize]) {
                self.tri_ids[k] = tri;
                self.tri_boxes[k] = triangle_box(corners);
                self.tri_prep[k] = PreparedTriangle::new(corners);
                self.tri_bounds.set(k, &self.tri_prep[k]);
                k += 1;
            }
        }
        self.n_tris = k;
        true
    }

    /// Whether this neighbourhood keeps its triangles for the linear scan (see the
    /// module docs); its queries give the same answers either way.
    pub fn has_triangles(&self) -> bool {
        self.radius >= 0.0 && self.has_tris
    }

    /// Number of triangles kept for the scan (0 when it does not keep them).
    pub fn cached_triangles(&self) -> usize {
        if self.has_triangles() {
            self.n_tris
        } else {
            0
        }
    }

    /// The touch list of the last [`Neighbourhood::closest_point_touching`].
    pub fn touch_list(&self) -> &TouchList {
        &self.touch
    }

    /// What this neighbourhood did since it was made.
    pub fn stats(&self) -> NearStats {
        self.stats
    }

    /// Number of listed subtrees.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no subtree is listed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Makes sure this neighbourhood covers `reach` around `p`, refilling it with the first
    /// radius `r` in `radii` (tried in order, from the one the last refill on this part
    /// kept; none for a few refills after one where none fitted) whose triangles fit the
    /// scan arrays, else the first whose subtrees fit; false if none fits (the caller then
    /// queries the whole tree). A refill centres its ball [`LEAD`] of the room `r - reach`
    /// ahead of `p` along the motion since the last call, so that it lasts longer while
    /// the motion keeps its direction; it covers `reach` around `p` all the same.
    pub fn ensure(&mut self, part: &Part, p: &Point, reach: f64, radii: &[f64]) -> bool {
        let last = self.last_p.replace(*p);
        self.stats.ensures += 1;
        if self.covers(part, p, reach) {
            return true;
        }
        self.stats.refills += 1;
        let covered = self.refill(part, p, last, reach, radii);
        if !covered {
            self.stats.uncovered += 1;
        }
        covered
    }

    /// [`Neighbourhood::ensure`]'s refill, from `last`, the point of the call before.
    fn refill(
        &mut self,
        part: &Part,
        p: &Point,
        last: Option<Point>,
        reach: f64,
        radii: &[f64],
    ) -> bool {
        let same_part = self.part_id == part.id();
        let ahead = last
            .filter(|_| same_part)
            .and_then(|l| (p - l).try_normalize(1.0e-9));
        let centre = |r: f64| match ahead {
            Some(d) => p + d * ((r - reach) * LEAD),
            None => *p,
        };
        if same_part && self.skip_scan > 0 {
            self.skip_scan -= 1;
        } else {
            let from = if same_part { self.start_radius } else { 0 };
            for (k, &r) in radii.iter().enumerate().skip(from) {
                if r >= reach && self.fill(part, &centre(r), r) && self.has_tris {
                    self.start_radius = k;
                    return true;
                }
            }
            // None fits the scan here: the next few refills go straight to the subtrees,
            // and the one after tries every radius again.
            self.start_radius = 0;
            self.skip_scan = SKIP_SCAN_REFILLS;
        }
        radii
            .iter()
            .copied()
            .filter(|&r| r >= reach)
            .any(|r| self.fill(part, &centre(r), r))
    }

    /// [`Neighbourhood::ensure`] with radii from [`near_radii`]: where none is expected to
    /// hold few enough triangles, straight to the subtrees (no triangle scan is tried).
    pub fn ensure_radii(&mut self, part: &Part, p: &Point, reach: f64, radii: &NearRadii) -> bool {
        if !radii.scan && self.part_id == part.id() {
            self.skip_scan = self.skip_scan.max(1);
        }
        self.ensure(part, p, reach, radii.as_slice())
    }

    /// [`Part::cast_sphere`], searching only this neighbourhood when it covers the cast
    /// (the whole tree otherwise). Same answer either way.
    pub fn cast_sphere(
        &mut self,
        part: &Part,
        start: &Point,
        motion: &Vector,
        radius: f64,
    ) -> Option<SphereHit> {
        self.cast_sphere_hinted(part, start, motion, radius, None)
    }

    /// [`Neighbourhood::cast_sphere`] that tries `hint` (a triangle the ball is likely to
    /// hit first, e.g. the last one it hit) before the others. Same answer as without it.
    /// A sweep that leaves the neighbourhood is first scanned up to where it leaves: a
    /// hit there is the answer (e.g. a proxy pressed into the surface, stopped at once),
    /// and only a sweep that hits nothing there goes to the whole tree.
    pub fn cast_sphere_hinted(
        &mut self,
        part: &Part,
        start: &Point,
        motion: &Vector,
        radius: f64,
        hint: Option<u32>,
    ) -> Option<SphereHit> {
        self.cast_sphere_until(part, start, motion, radius, hint, 1.0)
    }

    /// [`Neighbourhood::cast_sphere_hinted`] for a hit up to `t_max` only (≤ 1; e.g. up
    /// to where the ball meets something else, the table): the same hit where that one
    /// is at `t ≤ t_max`, else `None`. The neighbourhood need cover only that part of
    /// the motion, so a long motion stopped early is answered from it.
    pub fn cast_sphere_until(
        &mut self,
        part: &Part,
        start: &Point,
        motion: &Vector,
        radius: f64,
        hint: Option<u32>,
        t_max: f64,
    ) -> Option<SphereHit> {
        if !super::non_negative(t_max) {
            return None;
        }
        let t_max = t_max.min(1.0);
        if let Some(answer) = self.touch.cast_sphere(part, start, motion, radius, t_max) {
            self.stats.touched += 1;
            return answer;
        }
        let touch = radius + 2.0 * CONTACT_SLACK;
        let reach = motion.norm() * t_max + touch;
        if !self.covers(part, start, reach) {
            // The part of the sweep that stays inside the ball: a hit there, among the
            // cached triangles, is the first hit of the whole sweep (no other triangle
            // comes that close that early); none there leaves it to the whole tree.
            let cover = (self.radius >= 0.0 && self.part_id == part.id())
                .then(|| cover_time(&self.center, self.radius, start, motion, touch))
                .flatten();
            if let Some(t_cover) = cover {
                if self.has_tris {
                    let h = self.scan_cast_sphere(start, motion, radius, hint, t_cover);
                    if let Some(h) = h {
                        self.stats.scanned += 1;
                        return Some(h);
                    }
                } else if let Some(h) = part
                    .cast_sphere_from(start, motion, radius, &self.seeds[..self.len], hint, t_max)
                    .filter(|h| h.t <= t_cover)
                {
                    // The subtrees hold every triangle the sweep meets up to t_cover.
                    self.stats.subtrees += 1;
                    return Some(h);
                }
            }
            self.stats.tree += 1;
            self.stats.tree_long += u64::from(reach > self.radius);
            part.cast_sphere_from(start, motion, radius, &[0], hint, t_max)
        } else if self.has_tris {
            self.stats.scanned += 1;
            self.scan_cast_sphere(start, motion, radius, hint, t_max)
        } else {
            self.stats.subtrees += 1;
            part.cast_sphere_from(start, motion, radius, &self.seeds[..self.len], hint, t_max)
        }
    }

    /// [`Neighbourhood::closest_point`] that also keeps the list of every triangle
    /// within `collect_radius` (at most `max_distance`) of `p`, for the sweeps that
    /// start there next (see [`touch`]). Same answer.
    pub fn closest_point_touching(
        &mut self,
        part: &Part,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        collect_radius: f64,
    ) -> Option<ClosestPoint> {
        let mut collect = TouchCollector::within(collect_radius);
        let best = self.nearest(part, p, max_distance, hint, &mut collect);
        self.touch = collect.finish(part, p);
        best
    }

    /// [`Part::closest_point`] within a finite `max_distance`, searching only this
    /// neighbourhood when it covers that ball (the whole tree otherwise). Same answer.
    pub fn closest_point(
        &mut self,
        part: &Part,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
    ) -> Option<ClosestPoint> {
        let mut off = TouchCollector::OFF;
        self.nearest(part, p, max_distance, hint, &mut off)
    }

    /// The closest point by the scan, the subtrees or the tree, noting in `collect` the
    /// triangles within its radius.
    fn nearest(
        &mut self,
        part: &Part,
        p: &Point,
        max_distance: f64,
        hint: Option<u32>,
        collect: &mut TouchCollector,
    ) -> Option<ClosestPoint> {
        collect.limit(max_distance);
        let covered = self.covers(part, p, max_distance);
        if covered && self.has_tris {
            self.stats.scanned += 1;
            return self.scan_closest_point(p, max_distance, hint, collect);
        }
        let seeds: &[u32] = if covered {
            self.stats.subtrees += 1;
            &self.seeds[..self.len]
        } else {
            self.stats.tree += 1;
            self.stats.tree_long += u64::from(max_distance > self.radius);
            &[0]
        };
        part.closest_point_collecting(p, max_distance, hint, seeds, collect)
    }
}

/// Up to which fraction of `motion` a ball of radius `touch` whose centre moves from
/// `start` stays inside the ball (`centre`, `radius`), so that everything it touches by
/// then lies within that ball (rounded down); `None` if it does not start inside or the
/// motion is zero or not finite.
fn cover_time(
    centre: &Point,
    radius: f64,
    start: &Point,
    motion: &Vector,
    touch: f64,
) -> Option<f64> {
    let room = radius - (start - centre).norm() - touch;
    let len = motion.norm();
    (room > 0.0 && len > 0.0 && len.is_finite()).then(|| room / len * (1.0 - 1e-9))
}
