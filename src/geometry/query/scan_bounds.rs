//! Cheap, sound lower bounds on the distance from a point or a swept ball to each of the
//! neighbourhood's cached triangles, kept as plain `f64` arrays (one per field; a scan reads
//! them in order, after the cheaper box test). They only decide which triangles
//! the exact per-triangle code needs to see; a triangle is dropped only when the bound,
//! less a rounding slack, already excludes it, so the exact answer never changes. (The
//! mesh's coordinates are finite, so the bounds are too.)
//!
//! Each triangle `T` is bounded by the disk of radius `b` (its corners' largest distance
//! from the centroid `c`) in the slab of half-width `dev` (its corners' largest distance
//! from the plane through `c` with the unit normal `n`). For any point `p`, with
//! `h = n·(p − c)` and `lat = √(|p − c|² − h²)`, every `x ∈ T` satisfies
//! `|p − x|² ≥ max(0, |h| − dev)² + max(0, lat − b)²`. The bound holds for any unit `n`
//! (even one rounding made inaccurate on a sliver, since `dev` is measured), and for a
//! degenerate triangle `n = 0` makes it the plain bounding-ball bound.

use super::sphere_cast::{PreparedTriangle, CONTACT_SLACK};
use crate::math::{Point, Vector};

/// Most triangles held (the neighbourhood's capacity).
pub(crate) const CAPACITY: usize = super::local::TRIANGLE_CAPACITY;

/// Relative rounding slack of the bounds (times the coordinates' magnitude).
const SLACK: f64 = 1e-11;

/// The bounding data of up to [`CAPACITY`] triangles, structure-of-arrays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriangleBounds {
    cx: [f64; CAPACITY],
    cy: [f64; CAPACITY],
    cz: [f64; CAPACITY],
    nx: [f64; CAPACITY],
    ny: [f64; CAPACITY],
    nz: [f64; CAPACITY],
    b: [f64; CAPACITY],
    dev: [f64; CAPACITY],
    /// Largest `|coordinate| + b` over the held triangles (the rounding slack's scale).
    scale: f64,
}

impl Default for TriangleBounds {
    fn default() -> Self {
        TriangleBounds {
            cx: [0.0; CAPACITY],
            cy: [0.0; CAPACITY],
            cz: [0.0; CAPACITY],
            nx: [0.0; CAPACITY],
            ny: [0.0; CAPACITY],
            nz: [0.0; CAPACITY],
            b: [0.0; CAPACITY],
            dev: [0.0; CAPACITY],
            scale: 0.0,
        }
    }
}

/// Largest magnitude among a point's coordinates.
#[inline]
fn magnitude(p: &Point) -> f64 {
    p.x.abs().max(p.y.abs()).max(p.z.abs())
}

impl TriangleBounds {
    /// Forgets every triangle.
    pub(crate) fn clear(&mut self) {
        self.scale = 0.0;
    }

    /// Stores the bounds of triangle `prep` in slot `k`.
    pub(crate) fn set(&mut self, k: usize, prep: &PreparedTriangle) {
        let c = prep.centroid;
        let n = prep.n.unwrap_or_else(Vector::zeros);
        let dev = prep
            .corners
            .iter()
            .map(|v| n.dot(&(v - c)).abs())
            .fold(0.0, f64::max);
        // Rounded up: the slack below covers the absolute rounding, this the relative.
        let up = 1.0 + 1e-12;
        self.cx[k] = c.x;
        self.cy[k] = c.y;
        self.cz[k] = c.z;
        self.nx[k] = n.x;
        self.ny[k] = n.y;
        self.nz[k] = n.z;
        self.b[k] = prep.bound * up;
        self.dev[k] = dev * up;
        self.scale = self.scale.max(magnitude(&c) + prep.bound);
    }

    /// Absolute rounding slack for a query whose points have coordinates up to `m`.
    #[inline]
    fn slack(&self, m: f64) -> f64 {
        SLACK * (1.0 + m.max(self.scale))
    }

    /// Lower bounds on the squared distance from `p` to each of the first `n` triangles,
    /// into `out`; returns the slack (mm) to add to a distance before comparing with them.
    pub(crate) fn point_bounds(&self, n: usize, p: &Point, out: &mut [f64; CAPACITY]) -> f64 {
        let n = n.min(CAPACITY);
        let (px, py, pz) = (p.x, p.y, p.z);
        let (cx, cy, cz) = (&self.cx[..n], &self.cy[..n], &self.cz[..n]);
        let (nx, ny, nz) = (&self.nx[..n], &self.ny[..n], &self.nz[..n]);
        let (bs, devs) = (&self.b[..n], &self.dev[..n]);
        for k in 0..n {
            let rx = px - cx[k];
            let ry = py - cy[k];
            let rz = pz - cz[k];
            let h0 = nx[k] * rx + ny[k] * ry + nz[k] * rz;
            let r2 = rx * rx + ry * ry + rz * rz;
            let h = (h0.abs() - devs[k]).max(0.0);
            let lat = ((r2 - h0 * h0).max(0.0).sqrt() - bs[k]).max(0.0);
            out[k] = h * h + lat * lat;
        }
        self.slack(magnitude(p))
    }

    /// For each of the first `n` triangles, into `out`: a value > 0 when a ball of
    /// `radius` whose centre moves from `start` by `motion · t_max` cannot touch it (within
    /// `radius +` [`CONTACT_SLACK`]), so that cast cannot hit it. Three bounds, each one
    /// of the exact cast's own rejects made sound against rounding: the bounding ball
    /// against the swept ball, the slab against the segment's side of it, and the start's
    /// distance against the reach of the whole motion.
    pub(crate) fn sweep_margins(
        &self,
        n: usize,
        start: &Point,
        motion: &Vector,
        t_max: f64,
        radius: f64,
        out: &mut [f64; CAPACITY],
    ) {
        let n = n.min(CAPACITY);
        let seg = motion * t_max;
        let end = start + seg;
        let eps = self.slack(magnitude(start).max(magnitude(&end)));
        let touch = radius + CONTACT_SLACK + eps;
        let seg2 = seg.norm_squared();
        let inv = if seg2 > 0.0 { 1.0 / seg2 } else { 0.0 };
        let reach_all = radius + motion.norm() * t_max + CONTACT_SLACK + eps;
        let reach_all2 = reach_all * reach_all;
        let (sx, sy, sz) = (start.x, start.y, start.z);
        let (gx, gy, gz) = (seg.x, seg.y, seg.z);
        let (cx, cy, cz) = (&self.cx[..n], &self.cy[..n], &self.cz[..n]);
        let (nx, ny, nz) = (&self.nx[..n], &self.ny[..n], &self.nz[..n]);
        let (bs, devs) = (&self.b[..n], &self.dev[..n]);
        for k in 0..n {
            // rel = c − start
            let rx = cx[k] - sx;
            let ry = cy[k] - sy;
            let rz = cz[k] - sz;
            let along = ((rx * gx + ry * gy + rz * gz) * inv).clamp(0.0, 1.0);
            let dx = rx - gx * along;
            let dy = ry - gy * along;
            let dz = rz - gz * along;
            let reach = touch + bs[k];
            let from_segment = dx * dx + dy * dy + dz * dz - reach * reach;
            let h0 = -(nx[k] * rx + ny[k] * ry + nz[k] * rz);
            let h1 = h0 + nx[k] * gx + ny[k] * gy + nz[k] * gz;
            // > 0: the segment stays on one side of the slab, farther than the touch.
            let beside = h0.min(h1).max(-h0.max(h1)) - (touch + devs[k]);
            let r2 = rx * rx + ry * ry + rz * rz;
            let h = (h0.abs() - devs[k]).max(0.0);
            let lat = ((r2 - h0 * h0).max(0.0).sqrt() - bs[k]).max(0.0);
            let from_start = h * h + lat * lat - reach_all2;
            out[k] = from_segment.max(beside).max(from_start);
        }
    }

    /// Lower bound on the squared distance from `p` to triangle `k` (`k <` [`CAPACITY`]);
    /// compare it with a distance plus [`TriangleBounds::slack_at`]`(p)`.
    #[inline]
    pub(crate) fn point_bound(&self, k: usize, p: &Point) -> f64 {
        let rx = p.x - self.cx[k];
        let ry = p.y - self.cy[k];
        let rz = p.z - self.cz[k];
        let h0 = self.nx[k] * rx + self.ny[k] * ry + self.nz[k] * rz;
        let r2 = rx * rx + ry * ry + rz * rz;
        let h = pos(h0.abs() - self.dev[k]);
        let lat = pos(pos(r2 - h0 * h0).sqrt() - self.b[k]);
        h * h + lat * lat
    }

    /// The rounding slack (mm) of the bounds for a query at `p`.
    #[inline]
    pub(crate) fn slack_at(&self, p: &Point) -> f64 {
        self.slack(magnitude(p))
    }

    /// The quantities of a ball of `radius` whose centre moves from `start` by
    /// `motion · t_max`, shared by every [`TriangleBounds::may_touch`] test.
    pub(crate) fn sweep(&self, start: &Point, motion: &Vector, t_max: f64, radius: f64) -> Sweep {
        let seg = motion * t_max;
        let end = start + seg;
        let eps = self.slack(magnitude(start).max(magnitude(&end)));
        let seg2 = seg.norm_squared();
        let reach_all = radius + motion.norm() * t_max + CONTACT_SLACK + eps;
        Sweep {
            start: *start,
            seg,
            inv_seg2: if seg2 > 0.0 { 1.0 / seg2 } else { 0.0 },
            touch: radius + CONTACT_SLACK + eps,
            reach_all2: reach_all * reach_all,
        }
    }

    /// Whether the swept ball `s` may touch triangle `k` (within `radius +`
    /// [`CONTACT_SLACK`]); false means that cast cannot hit it. Three bounds, each one of
    /// the exact cast's own rejects made sound against rounding: the bounding ball against
    /// the swept ball, the slab against the segment's side of it, and the start's distance
    /// against the reach of the whole motion.
    #[inline]
    pub(crate) fn may_touch(&self, k: usize, s: &Sweep) -> bool {
        // rel = c − start
        let rx = self.cx[k] - s.start.x;
        let ry = self.cy[k] - s.start.y;
        let rz = self.cz[k] - s.start.z;
        let (gx, gy, gz) = (s.seg.x, s.seg.y, s.seg.z);
        let along = ((rx * gx + ry * gy + rz * gz) * s.inv_seg2).clamp(0.0, 1.0);
        let dx = rx - gx * along;
        let dy = ry - gy * along;
        let dz = rz - gz * along;
        let reach = s.touch + self.b[k];
        if dx * dx + dy * dy + dz * dz > reach * reach {
            return false;
        }
        let h0 = -(self.nx[k] * rx + self.ny[k] * ry + self.nz[k] * rz);
        let h1 = h0 + self.nx[k] * gx + self.ny[k] * gy + self.nz[k] * gz;
        let slab = s.touch + self.dev[k];
        if (h0 > slab && h1 > slab) || (h0 < -slab && h1 < -slab) {
            return false;
        }
        let r2 = rx * rx + ry * ry + rz * rz;
        let h = pos(h0.abs() - self.dev[k]);
        let lat = pos(pos(r2 - h0 * h0).sqrt() - self.b[k]);
        h * h + lat * lat <= s.reach_all2
    }
}

/// `max(x, 0)` (plain compare-and-select; the bounds are finite).
#[inline]
fn pos(x: f64) -> f64 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// A sweep's quantities for [`TriangleBounds::may_touch`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sweep {
    start: Point,
    seg: Vector,
    inv_seg2: f64,
    touch: f64,
    reach_all2: f64,
}
