//! Exact swept-sphere cast against a part: the haptic tip proxy's sweep.

use super::local::SEEDED_STACK;
use super::traverse::{walk, Visitor};
use super::triangle::{closest_point_on_triangle, inside_prism};
use crate::geometry::bvh::{BvhNode, NodeDisk, NO_DISK, TRAVERSAL_STACK};
use crate::geometry::part::Part;
use crate::math::{Point, Vector};

/// Relative tolerance under which a motion counts as tangential, not approaching, for a
/// sphere that already touches a triangle at `t = 0`: approaching means
/// `motion · u < -TANGENT_TOLERANCE · |motion|` with `u` the unit vector from the
/// closest point to the centre. It keeps a proxy resting at exactly `r` (up to rounding)
/// free to slide.
pub const TANGENT_TOLERANCE: f64 = 1e-10;

/// A triangle within `radius + CONTACT_SLACK` (mm) of the start counts as touched at
/// `t = 0` (and is then subject to the approaching rule), so that a proxy left at
/// `r` plus rounding noise does not register a spurious contact at a tiny `t` while
/// sliding. Together with [`TANGENT_TOLERANCE`], the most a cast lets the sphere sink into
/// a triangle is `CONTACT_SLACK + TANGENT_TOLERANCE · |motion|`.
pub const CONTACT_SLACK: f64 = 1e-9;

/// Result of [`Part::cast_sphere`].
#[derive(Clone, Copy, Debug)]
pub struct SphereHit {
    /// Fraction of the motion at which the sphere first touches, in `[0, 1]`.
    pub t: f64,
    /// Triangle touched.
    pub triangle: u32,
    /// Contact point on the surface.
    pub point: Point,
    /// Unit normal from the contact point towards the sphere centre at `t`.
    pub normal: Vector,
}

impl SphereHit {
    /// Triangle `tri`'s hit `h` as the cast's answer.
    #[inline]
    pub(crate) fn of(tri: u32, h: &TriangleHit) -> SphereHit {
        SphereHit {
            t: h.t,
            triangle: tri,
            point: h.point,
            normal: h.normal,
        }
    }

    /// Whether triangle `tri`'s hit at `t` replaces `best`: earlier, or as early and a
    /// lower index (the rule every search and scan of the cast keeps).
    #[inline]
    pub(crate) fn beats(t: f64, tri: u32, best: &Option<SphereHit>) -> bool {
        best.is_none_or(|b| t < b.t || (t == b.t && tri < b.triangle))
    }
}

/// One triangle's answer to a sphere cast (see [`cast_sphere_triangle`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Fraction of the motion, in `[0, 1]`.
    pub t: f64,
    /// Contact point on the triangle.
    pub point: Point,
    /// Unit normal from the contact point towards the centre.
    pub normal: Vector,
}

/// Earliest `t ∈ [0, t_max]` (`t_max ≤ 1`) at which a sphere of `radius` whose centre
/// moves from `start` by `motion` touches the (two-sided) triangle while approaching it;
/// see [`Part::cast_sphere`] for the rules at `t = 0` and for grazes.
pub fn cast_sphere_triangle(
    start: &Point,
    motion: &Vector,
    radius: f64,
    tri: &[Point; 3],
    t_max: f64,
) -> Option<TriangleHit> {
    if !swept_box_overlaps(start, motion, radius, &triangle_box(tri), t_max) {
        return None;
    }
    cast_sphere_prepared(start, motion, radius, &PreparedTriangle::new(tri), t_max)
}

/// A triangle's axis-aligned box, `[lo, hi]` per axis (exact minima and maxima).
#[inline]
pub(crate) fn triangle_box(tri: &[Point; 3]) -> [[f64; 3]; 2] {
    let mut b = [[0.0; 3]; 2];
    for i in 0..3 {
        b[0][i] = tri[0][i].min(tri[1][i]).min(tri[2][i]);
        b[1][i] = tri[0][i].max(tri[1][i]).max(tri[2][i]);
    }
    b
}

/// The first cheap reject of [`cast_sphere_triangle`]: whether the box of the sweep up to
/// `t_max`, grown by the touch distance, overlaps the triangle's box.
#[inline]
pub(crate) fn swept_box_overlaps(
    start: &Point,
    motion: &Vector,
    radius: f64,
    tri_box: &[[f64; 3]; 2],
    t_max: f64,
) -> bool {
    let touch = radius + CONTACT_SLACK;
    let end = start + motion * t_max;
    (0..3).all(|i| {
        let lo = start[i].min(end[i]) - touch;
        let hi = start[i].max(end[i]) + touch;
        !(tri_box[1][i] < lo || tri_box[0][i] > hi)
    })
}

/// A lower bound on when a point moving from `start` by `motion` (per unit of `t`) first
/// comes within `margin` of the box `[lo, hi]`: `Some(0.0)` if it already is, `None` if it
/// never does. Two sound bounds, the later one kept:
/// - the distance to a convex set is convex along a straight path, so it never falls
///   faster than its slope at the start, `motion · u` (`u` the unit vector from the box's
///   nearest point to `start`): nothing is reached before `(d − margin) / −(motion · u)`,
///   and nothing at all while the path does not approach the box;
/// - the box lies in the ball about its centre through its corners: nothing is reached
///   before the path enters that ball grown by `margin` (a ray–sphere entry), and nothing
///   if it passes beside it.
///
/// For a ball sliding along a surface, whose motion barely approaches the boxes beneath
/// it and passes over them, both are far sharper than the grown box's slab test or
/// `(d − margin) / |motion|`. Rounded down; `margin` must cover the rounding of the
/// distances (the callers' margins carry a relative slack of the coordinates).
#[inline]
pub(crate) fn box_reach_time(
    lo: &[f64; 3],
    hi: &[f64; 3],
    start: &Point,
    motion: &[f64; 3],
    margin: f64,
) -> Option<f64> {
    let (mut d2, mut dot) = (0.0, 0.0);
    // The ball about the box's centre: `rel` from the start to the centre, `h2` the
    // squared half-diagonal.
    let (mut rel_m, mut rel2, mut h2, mut m2) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..3 {
        let e = start[i] - start[i].max(lo[i]).min(hi[i]);
        d2 += e * e;
        dot += motion[i] * e;
        let rel = 0.5 * (lo[i] + hi[i]) - start[i];
        let half = 0.5 * (hi[i] - lo[i]);
        rel_m += rel * motion[i];
        rel2 += rel * rel;
        h2 += half * half;
        m2 += motion[i] * motion[i];
    }
    if d2 <= margin * margin {
        return Some(0.0);
    }
    if dot >= 0.0 {
        // Not approaching the box: farther than `margin` all the way.
        return None;
    }
    let d = d2.sqrt();
    let convex = (d - margin) * d / -dot;
    // Entry into the ball of radius `h + margin` about the centre: the smaller root of
    // `m2 t² − 2 rel_m t + rel2 − R² = 0`, in the cancellation-free form. From outside it,
    // a path moving away from its centre, or passing beside it, never enters.
    let big_r = h2.sqrt() * (1.0 + 1.0e-12) + margin;
    let c = rel2 - big_r * big_r;
    let sphere = if c <= 0.0 {
        0.0
    } else {
        let disc = rel_m * rel_m - m2 * c;
        if rel_m <= 0.0 || disc < 0.0 {
            return None;
        }
        c / (rel_m + disc.sqrt())
    };
    Some(convex.max(sphere) * (1.0 - 1.0e-9))
}

/// Whether the segment `start`–`end` stays on one side of the plane of `tri`, farther
/// than `touch` from it with room for rounding: then [`cast_sphere_prepared`]'s slab test
/// rejects the triangle (its plane distances are these, rounded differently by far less
/// than the room). Computed from the raw normal, squared, before (and instead of) the
/// triangle's preparation; a degenerate triangle is never rejected here.
#[inline]
fn beside_plane(tri: &[Point; 3], start: &Point, end: &Point, touch: f64) -> bool {
    let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
    let (w0, w1) = (start - tri[0], end - tri[0]);
    let (a, b) = (n.dot(&w0), n.dot(&w1));
    if (a > 0.0) != (b > 0.0) || a == 0.0 || b == 0.0 {
        return false;
    }
    let room = touch + 1.0e-9 * (1.0 + w0.amax() + w1.amax());
    let lim = room * room * n.norm_squared();
    a * a > lim && b * b > lim
}

/// What [`cast_sphere_triangle`] derives from a triangle alone, computed once so that a
/// cache (the servo's [`super::local::Neighbourhood`]) can reuse it across sweeps. The
/// cast from it performs exactly the same arithmetic, so the answer is bit-identical.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedTriangle {
    pub corners: [Point; 3],
    /// Centroid of the corners.
    pub centroid: Point,
    /// Largest distance of a corner from the centroid.
    pub bound: f64,
    n_raw: Vector,
    /// Unit normal; `None` for a degenerate triangle (never hit).
    pub n: Option<Vector>,
}

impl PreparedTriangle {
    pub(crate) const EMPTY: PreparedTriangle = PreparedTriangle {
        corners: [Point::new(0.0, 0.0, 0.0); 3],
        centroid: Point::new(0.0, 0.0, 0.0),
        bound: 0.0,
        n_raw: Vector::new(0.0, 0.0, 0.0),
        n: None,
    };

    /// Centroid, bounding radius about it, raw and unit normals of `tri`.
    #[inline]
    pub(crate) fn new(tri: &[Point; 3]) -> PreparedTriangle {
        let centroid = Point::from((tri[0].coords + tri[1].coords + tri[2].coords) / 3.0);
        let bound2 = tri
            .iter()
            .map(|v| (v - centroid).norm_squared())
            .fold(0.0, f64::max);
        let n_raw = (tri[1] - tri[0]).cross(&(tri[2] - tri[0]));
        PreparedTriangle {
            corners: *tri,
            centroid,
            bound: bound2.sqrt(),
            n_raw,
            n: n_raw.try_normalize(0.0),
        }
    }
}

/// [`cast_sphere_triangle`] past its box reject, from a [`PreparedTriangle`].
#[inline]
pub(crate) fn cast_sphere_prepared(
    start: &Point,
    motion: &Vector,
    radius: f64,
    prep: &PreparedTriangle,
    t_max: f64,
) -> Option<TriangleHit> {
    let tri = &prep.corners;
    let touch = radius + CONTACT_SLACK;
    let end = start + motion * t_max;
    // Bounding sphere of the triangle (about its centroid) against the swept capsule.
    let centroid = prep.centroid;
    let seg = end - start;
    let rel = centroid - start;
    let seg2 = seg.norm_squared();
    let along = if seg2 > 0.0 {
        (rel.dot(&seg) / seg2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let reach = touch + prep.bound;
    if (rel - seg * along).norm_squared() > reach * reach * (1.0 + 1e-12) {
        return None;
    }
    let n_raw = prep.n_raw;
    let n = prep.n?;
    let h0 = n.dot(&(start - tri[0]));
    let h1 = n.dot(&(end - tri[0]));
    if (h0 > touch && h1 > touch) || (h0 < -touch && h1 < -touch) {
        return None;
    }
    // A cheap lower bound on the start's distance to the triangle, which lies in its plane
    // within `bound` of the centroid: plane distance and in-plane distance beyond `bound`.
    // Out of reach of the whole motion (see below) means no contact.
    let reach_all = (radius + motion.norm() * t_max) * (1.0 + 1e-12) + CONTACT_SLACK;
    let lateral2 = (rel.norm_squared() - h0 * h0).max(0.0);
    let lateral = (lateral2.sqrt() - prep.bound).max(0.0);
    if h0 * h0 + lateral * lateral > reach_all * reach_all * (1.0 + 1e-9) {
        return None;
    }

    let r2 = radius * radius;
    let (q0, _) = closest_point_on_triangle(start, tri);
    let w = start - q0;
    let w2 = w.norm_squared();
    if w2 <= touch * touch {
        // Already touching: a hit now if approaching, else never (distance is convex).
        let wn = w2.sqrt();
        if wn > 0.0 && motion.dot(&w) < -TANGENT_TOLERANCE * motion.norm() * wn {
            return Some(TriangleHit {
                t: 0.0,
                point: q0,
                normal: w / wn,
            });
        }
        return None;
    }
    // The centre moves at most |motion|·t_max: a triangle farther than that plus r from
    // the start cannot be reached.
    if w2 > reach_all * reach_all {
        return None;
    }
    // Moving away (or tangentially): the distance to the (convex) triangle is convex in
    // `t` with slope `motion · w / |w|` at the start, so it never falls below
    // `|w| > touch`, and no face, edge or corner can be touched.
    if motion.dot(&w) >= 0.0 {
        return None;
    }
    let approach = -TANGENT_TOLERANCE * motion.norm();
    // Face: the plane offset by r towards the start side, contact inside the triangle.
    // Every point of the triangle lies on its plane, which the sphere touches no later
    // than the face contact: when it is inside, no edge or corner is touched earlier.
    let ns = if h0 >= 0.0 { n } else { -n };
    let h = h0.abs();
    let speed = -motion.dot(&ns);
    if h > radius && speed > 0.0 && motion.dot(&ns) < approach {
        let t = (h - radius) / speed;
        if t <= t_max {
            let c = start + motion * t;
            let x = c - ns * radius;
            if inside_prism(&x, tri, &n_raw) {
                return Some(TriangleHit {
                    t,
                    point: x,
                    normal: ns,
                });
            }
        }
    }
    let mut best: Option<TriangleHit> = None;
    // A touch counts only while approaching: `motion · normal` is the rate of change of
    // the distance, so this drops grazing touches (e.g. sliding at exactly r across an
    // edge shared by two coplanar triangles). By convexity a dropped graze lets the
    // sphere sink at most `TANGENT_TOLERANCE · |motion|`.
    let mut consider = |t: f64, point: Point, normal: Vector| {
        if t <= t_max && motion.dot(&normal) < approach && best.is_none_or(|b| t < b.t) {
            best = Some(TriangleHit { t, point, normal });
        }
    };

    // Edges: ray against the infinite cylinder, contact within the edge.
    let graze = CONTACT_SLACK * (2.0 * radius - CONTACT_SLACK);
    for k in 0..3 {
        let a = tri[k];
        let e = tri[(k + 1) % 3] - a;
        let ee = e.norm_squared();
        let m = start - a;
        let mp = m - e * (m.dot(&e) / ee);
        let dp = motion - e * (motion.dot(&e) / ee);
        if let Some(t) = first_root(
            dp.norm_squared(),
            mp.dot(&dp),
            mp.norm_squared() - r2,
            graze,
        ) {
            let c = start + motion * t;
            let u = (c - a).dot(&e) / ee;
            if t <= t_max && (0.0..=1.0).contains(&u) {
                let x = a + e * u;
                if let Some(nrm) = (c - x).try_normalize(0.0) {
                    consider(t, x, nrm);
                }
            }
        }
    }

    // Vertices: ray against the sphere around each corner.
    let a2 = motion.norm_squared();
    for v in tri {
        let m = start - v;
        if let Some(t) = first_root(a2, m.dot(motion), m.norm_squared() - r2, graze) {
            let c = start + motion * t;
            if let Some(nrm) = (c - v).try_normalize(0.0) {
                consider(t, *v, nrm);
            }
        }
    }
    best
}

/// Smaller root of `a t² + 2 b t + c = 0` for a start outside (`c > 0`) and approaching
/// (`b < 0`), computed in the cancellation-free form `c / (-b + √(b² − a c))`, which
/// stays finite when `a → 0`.
///
/// Here `|m + t d|² − r²` is the quadratic, so `(b² − a c) / a = r² − (closest approach)²`.
/// A pass that would sink into the cylinder / sphere by no more than `CONTACT_SLACK`
/// (`b² − a c ≤ a · graze`) is a graze, not a hit: its root and normal are
/// ill-conditioned (errors ~ √ε), and ignoring it costs at most that slack.
#[inline]
fn first_root(a: f64, b: f64, c: f64, graze: f64) -> Option<f64> {
    if !(c > 0.0 && b < 0.0) {
        return None;
    }
    let disc = b * b - a * c;
    if !(disc > 0.0 && disc > a * graze) {
        return None;
    }
    let t = c / (-b + disc.sqrt());
    t.is_finite().then_some(t)
}

impl Part {
    /// Sweeps a sphere of `radius` whose centre moves from `start` to `start + motion`
    /// and returns the first contact: the smallest `t ∈ [0, 1]` at which it touches a
    /// triangle (either face) while approaching it.
    ///
    /// A triangle the sphere already overlaps at `t = 0` (within `radius +`
    /// [`CONTACT_SLACK`]) is a hit at `t = 0` only if the motion takes the centre towards
    /// that triangle's closest point (beyond [`TANGENT_TOLERANCE`]); otherwise it is
    /// ignored, as it cannot be hit later. Later contacts count only while approaching
    /// (same tolerance), and a pass that would sink into an edge or corner by no more
    /// than `CONTACT_SLACK` is a graze, not a hit. So a sphere resting at `r` slides
    /// freely, and no cast lets it sink deeper than about
    /// `CONTACT_SLACK + TANGENT_TOLERANCE · |motion|`.
    ///
    /// A zero-length or non-finite motion, or a negative radius, returns `None`. Ties go
    /// to the lowest triangle index. Allocation-free.
    pub fn cast_sphere(&self, start: &Point, motion: &Vector, radius: f64) -> Option<SphereHit> {
        self.cast_sphere_from(start, motion, radius, &[0], None, 1.0)
    }

    /// [`Part::cast_sphere`] that tries triangle `hint` (one the ball is likely to hit
    /// first, e.g. the last one it hit) before the tree: its hit bounds the search at
    /// once. Same answer as without it.
    pub fn cast_sphere_hinted(
        &self,
        start: &Point,
        motion: &Vector,
        radius: f64,
        hint: Option<u32>,
    ) -> Option<SphereHit> {
        self.cast_sphere_from(start, motion, radius, &[0], hint, 1.0)
    }

    /// The cast over the given subtrees (`&[0]`: the whole tree), trying `hint` first,
    /// for a hit up to `t_max` (≤ 1: the part of the motion that matters, e.g. up to
    /// where the ball meets the table); see [`super::local::Neighbourhood`] for when a
    /// few subtrees hold every candidate. `hint` may be any triangle: a hit on it is a
    /// real hit, and the subtrees are then searched for anything earlier (or tied with a
    /// lower index). A hit found has the same `t` whatever `t_max` above it.
    pub(crate) fn cast_sphere_from(
        &self,
        start: &Point,
        motion: &Vector,
        radius: f64,
        seeds: &[u32],
        hint: Option<u32>,
        t_max: f64,
    ) -> Option<SphereHit> {
        let finite = |v: &Vector| v.iter().all(|c| c.is_finite());
        if !super::non_negative(radius) || !finite(&start.coords) || !finite(motion) {
            return None;
        }
        if motion.norm_squared() == 0.0 || !super::non_negative(t_max) {
            return None;
        }
        self.bvh().nodes().first()?;
        // Grow the boxes a hair so rounding in the slab test cannot prune a true contact.
        let scale = start.coords.amax() + motion.amax() + radius;
        // (and by the contact slack: a triangle that close at the start is a hit at t = 0,
        // the hinted one too, so no node that may hold one is pruned).
        let margin = radius + CONTACT_SLACK + 1e-12 * scale + f64::MIN_POSITIVE;
        // Rounded pruning too: a node farther than the margin from the box of the motion
        // up to t_max is out of reach.
        let end = start + motion * t_max;
        let mut v = Sweep {
            start: *start,
            motion: *motion,
            d: [motion.x, motion.y, motion.z],
            radius,
            margin,
            margin2: margin * margin,
            seg_lo: [start.x.min(end.x), start.y.min(end.y), start.z.min(end.z)],
            seg_hi: [start.x.max(end.x), start.y.max(end.y), start.z.max(end.z)],
            best_t: t_max,
            best: None,
        };
        if let Some(h) = hint.filter(|&h| (h as usize) < self.triangle_count()) {
            v.triangle(h, &self.corners(h));
        }
        let seeds = seeds.iter().rev().take(SEEDED_STACK - TRAVERSAL_STACK);
        walk::<_, SEEDED_STACK>(self, seeds.copied(), &mut v);
        v.best
    }
}

/// The sphere cast: nodes by the time the centre's path enters their grown box (none if
/// out of reach before the earliest hit so far), the earliest hit (ties to the lowest
/// index) bounding the rest.
struct Sweep {
    start: Point,
    motion: Vector,
    d: [f64; 3],
    radius: f64,
    margin: f64,
    margin2: f64,
    seg_lo: [f64; 3],
    seg_hi: [f64; 3],
    best_t: f64,
    best: Option<SphereHit>,
}

impl Visitor for Sweep {
    const BEST_FIRST: bool = true;
    const DISKS: bool = true;

    /// The key without a disk (the walk keys this visitor by [`Visitor::key_disk`]).
    #[inline]
    fn key(&self, n: &BvhNode) -> Option<f64> {
        self.key_disk(n, &NO_DISK)
    }

    /// The time the centre's path can first reach anything in the node's box, and the
    /// time it can first come within the margin of the node's thick disk (each `None`:
    /// never before the best hit), the later of them. (The grown box's slab entry is not
    /// taken: past the test of the motion's box below it pruned no node on the dense
    /// parts, and the reach time orders the nodes it keeps.)
    #[inline]
    fn key_disk(&self, n: &BvhNode, disk: &NodeDisk) -> Option<f64> {
        // Rounded pruning: a node farther than the margin from the motion's box is out
        // of reach.
        if n.box_distance_squared(&self.seg_lo, &self.seg_hi) > self.margin2 {
            return None;
        }
        // A ball sliding over a fine surface passes beside the disks of the patches
        // around its contact that its boxes cannot tell from the surface (tested before
        // the dearer reach time).
        let disk = if disk.is_bound() {
            disk.sweep_entry(&self.start, &self.d, self.margin, self.best_t)?
        } else {
            0.0
        };
        // Nothing in the box is touched before the centre comes within the margin of it
        // (see `box_reach_time`). Near a surface every box around the contact would
        // have entry 0 in a slab test; this orders them by how soon the motion can reach
        // them and prunes those it slides past or moves away from.
        let (lo, hi) = n.bounds();
        let reach = box_reach_time(&lo, &hi, &self.start, &self.d, self.margin)?;
        Some(reach.max(disk))
    }

    #[inline]
    fn open(&self, entry: f64) -> bool {
        entry <= self.best_t
    }

    #[inline]
    fn triangle(&mut self, tri: u32, corners: &[Point; 3]) {
        // `cast_sphere_triangle`, with two sound rejects before the triangle's
        // preparation: the reach bound on its own box (every contact lies within the
        // margin of that box) and the side of its plane.
        let tb = triangle_box(corners);
        if !swept_box_overlaps(&self.start, &self.motion, self.radius, &tb, self.best_t) {
            return;
        }
        match box_reach_time(&tb[0], &tb[1], &self.start, &self.d, self.margin) {
            Some(t) if t <= self.best_t => {}
            _ => return,
        }
        let end = self.start + self.motion * self.best_t;
        if beside_plane(corners, &self.start, &end, self.radius + CONTACT_SLACK) {
            return;
        }
        let prep = PreparedTriangle::new(corners);
        let Some(h) =
            cast_sphere_prepared(&self.start, &self.motion, self.radius, &prep, self.best_t)
        else {
            return;
        };
        if SphereHit::beats(h.t, tri, &self.best) {
            self.best_t = h.t;
            self.best = Some(SphereHit::of(tri, &h));
            // Only the path up to this hit matters now: nodes farther than the margin
            // from its box cannot hold an earlier (or tied) hit. On a dense mesh this
            // leaves the few leaves around the contact instead of every one within the
            // radius of the whole motion.
            let end = self.start + self.motion * h.t;
            for i in 0..3 {
                self.seg_lo[i] = self.start[i].min(end[i]);
                self.seg_hi[i] = self.start[i].max(end[i]);
            }
        }
    }
}
