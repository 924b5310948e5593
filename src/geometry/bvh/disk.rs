//! Thick disks around the tree's nodes: a second, oriented bound beside each node's box.
//!
//! A node over a smooth patch of a fine mesh lies in a flat cylinder — a disk of some
//! radius about a centre, normal to the patch's mean normal, thickened by a few µm where
//! the box, tilted against the axes, is as tall as it is wide. A ball resting on or
//! sliding over such a surface comes within its radius of every box around the contact
//! but of only the few disks that hold the contact point; the queries that take both
//! bounds (the closest point, the sphere cast) so open a chain of nodes instead of a
//! neighbourhood of them. The bound converges with the square of the node's size, the
//! box's only linearly (Gottschalk's OBB-tree argument).
//!
//! Leaves' disks come from their corners; an interior node's from its children's disks
//! (its normal the direction of its vector area). Every bound is sound: the stored f32
//! values are rounded outwards and the queries allow for the stored normal not being
//! exactly of unit length.

use super::{f32_up, BvhNode};
use crate::geometry::parallel::join;
use crate::math::Point;

/// A node's thick disk (32 bytes): every point of its triangles lies within
/// `half_thickness` of the plane through `centre` normal to `normal` and within `radius`
/// of the line through `centre` along `normal`. A node without a useful disk (folded or
/// degenerate triangles) has an infinite radius and thickness: no bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeDisk {
    /// The disk's centre.
    pub centre: [f32; 3],
    /// Its unit normal (to f32 rounding).
    pub normal: [f32; 3],
    /// Lateral radius (rounded up).
    pub radius: f32,
    /// Half the thickness (rounded up).
    pub half_thickness: f32,
}

/// No bound at all.
pub const NO_DISK: NodeDisk = NodeDisk {
    centre: [0.0; 3],
    normal: [0.0; 3],
    radius: f32::INFINITY,
    half_thickness: f32::INFINITY,
};

/// The squared bounds below are scaled by this: the stored normal's length differs from 1
/// by a few f32 ulps, which scales the decomposition's distances by less than 1e-6.
const SHRINK: f64 = 1.0 - 1.0e-6;

/// Relative slack for the f64 rounding of the bounds (of the coordinates involved).
const ROUNDING: f64 = 1.0e-12;

/// `a · b` for f64 arrays.
#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a − k·b`.
#[inline]
fn sub_scaled(a: &[f64; 3], k: f64, b: &[f64; 3]) -> [f64; 3] {
    [a[0] - k * b[0], a[1] - k * b[1], a[2] - k * b[2]]
}

impl NodeDisk {
    /// Centre and normal in f64.
    #[inline]
    fn frame(&self) -> ([f64; 3], [f64; 3]) {
        (self.centre.map(f64::from), self.normal.map(f64::from))
    }

    /// Whether the disk bounds anything (finite radius and thickness).
    #[inline]
    pub fn is_bound(&self) -> bool {
        self.radius.is_finite() && self.half_thickness.is_finite()
    }

    /// A lower bound on the squared distance from `p` to anything the disk holds.
    #[inline]
    pub fn distance_squared_below(&self, p: &Point) -> f64 {
        let (c, n) = self.frame();
        let v = [p.x - c[0], p.y - c[1], p.z - c[2]];
        let h = dot(&n, &v);
        let lat = sub_scaled(&v, h, &n);
        let eps = ROUNDING * (v[0].abs() + v[1].abs() + v[2].abs());
        let a = (h.abs() - f64::from(self.half_thickness) - eps).max(0.0);
        let b = (dot(&lat, &lat).sqrt() - f64::from(self.radius) - eps).max(0.0);
        (a * a + b * b) * SHRINK
    }

    /// The point key of a walk over box and disk: the squared distance from `p` to the
    /// node's box, or, where that is within `limit` (the walk's bound), the farther of it
    /// and [`NodeDisk::distance_squared_below`] — the disk is computed only for nodes the
    /// box does not prune already.
    #[inline]
    pub fn point_key(&self, node: &BvhNode, p: &Point, limit: f64) -> f64 {
        let boxed = node.distance_squared(p);
        if boxed > limit {
            return boxed;
        }
        boxed.max(self.distance_squared_below(p))
    }

    /// For a ball of radius `margin` whose centre moves along `start + t·motion`,
    /// `t ∈ [0, t_max]`: `None` if it stays farther than `margin` from the disk all the
    /// way (it touches nothing the disk holds), else a lower bound on the first `t` at
    /// which it can touch it.
    #[inline]
    pub fn sweep_entry(
        &self,
        start: &Point,
        motion: &[f64; 3],
        margin: f64,
        t_max: f64,
    ) -> Option<f64> {
        let (c, n) = self.frame();
        let (radius, half_thickness) = (f64::from(self.radius), f64::from(self.half_thickness));
        let v = [start.x - c[0], start.y - c[1], start.z - c[2]];
        let eps = ROUNDING * (0..3).map(|i| v[i].abs() + motion[i].abs()).sum::<f64>();
        let tau = half_thickness + eps;
        let h0 = dot(&n, &v);
        let hm = dot(&n, motion);
        // Where the path's height over the disk's plane is within reach.
        let reach = tau + margin / SHRINK;
        // The height at the end of the stretch: a path above (or below) the reach at
        // both ends stays there (with room for the rounding of `h1`), no division.
        let h1 = h0 + t_max * hm;
        let room = reach + 1.0e-9 * (h0.abs() + h1.abs() + reach);
        if h0.min(h1) > room || h0.max(h1) < -room {
            return None;
        }
        let (lo, hi) = if hm == 0.0 {
            if h0.abs() > reach {
                return None;
            }
            (0.0, t_max)
        } else {
            let (a, b) = ((-reach - h0) / hm, (reach - h0) / hm);
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            (a.max(0.0), (b * (1.0 + 1.0e-9)).min(t_max))
        };
        if lo > hi || lo.is_nan() {
            return None;
        }
        // On [lo, hi]: the least height and the least lateral distance, each a lower
        // bound of its part of the distance, so together a bound on the least distance.
        let (hl, hh) = (h0 + lo * hm, h0 + hi * hm);
        let hmin = if (hl <= 0.0) != (hh <= 0.0) {
            0.0
        } else {
            hl.abs().min(hh.abs())
        };
        let l0 = sub_scaled(&v, h0, &n);
        let lm = sub_scaled(motion, hm, &n);
        let mm = dot(&lm, &lm);
        let t = if mm > 0.0 {
            (-dot(&l0, &lm) / mm).clamp(lo, hi)
        } else {
            lo
        };
        let l = [l0[0] + t * lm[0], l0[1] + t * lm[1], l0[2] + t * lm[2]];
        let a = (hmin - tau).max(0.0);
        let b = (dot(&l, &l).sqrt() - radius - eps).max(0.0);
        if (a * a + b * b) * SHRINK > margin * margin {
            return None;
        }
        Some(lo * (1.0 - 1.0e-9))
    }
}

/// The unit normal of a vector area, rounded to f32; `None` for a zero one.
fn unit_f32(area: &[f64; 3]) -> Option<[f64; 3]> {
    let len = dot(area, area).sqrt();
    if len <= 0.0 || !len.is_finite() {
        return None;
    }
    Some(area.map(|a| f64::from((a / len) as f32)))
}

/// The node's box centre, in f64.
fn box_centre(node: &BvhNode) -> [f64; 3] {
    let (lo, hi) = node.bounds();
    [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]))
}

/// Stores a disk of normal `n` whose content spans heights `[h_lo, h_hi]` over the plane
/// through `c0`: the centre moved to the middle of that span and rounded to f32, then
/// `extent(centre)` gives the half thickness and radius about that rounded centre, which
/// are rounded up.
fn store(
    n: [f64; 3],
    c0: [f64; 3],
    (h_lo, h_hi): (f64, f64),
    extent: impl Fn(&[f64; 3]) -> (f64, f64),
) -> NodeDisk {
    let mid = 0.5 * (h_lo + h_hi);
    let centre = [0, 1, 2].map(|i| (c0[i] + mid * n[i]) as f32);
    let c = centre.map(f64::from);
    let (tau, rho) = extent(&c);
    if !(tau.is_finite() && rho.is_finite()) {
        return NO_DISK;
    }
    let slack = 1.0e3 * ROUNDING * (c[0].abs() + c[1].abs() + c[2].abs() + tau + rho);
    NodeDisk {
        centre,
        normal: n.map(|x| x as f32),
        radius: f32_up(rho + slack),
        half_thickness: f32_up(tau + slack),
    }
}

/// A node of at most this many triangles gets its disk from its corners (exact) rather
/// than from its children's disks (which overestimate the radius by up to a third).
pub const EXACT_DISK_MAX: usize = 64;

/// A node's disk from its triangles' corners, and its vector area, which orients it: the
/// thickness and radius are the corners' greatest height and lateral distance.
fn corner_disk<'a>(
    node: &BvhNode,
    tris: impl Iterator<Item = &'a [Point; 3]> + Clone,
) -> (NodeDisk, [f32; 3]) {
    let mut area = [0.0; 3];
    for t in tris.clone() {
        let cr = (t[1] - t[0]).cross(&(t[2] - t[0]));
        for i in 0..3 {
            area[i] += cr[i];
        }
    }
    let area32 = area.map(|a| a as f32);
    let Some(n) = unit_f32(&area) else {
        return (NO_DISK, area32);
    };
    let corners = || tris.clone().flatten().map(|p| [p.x, p.y, p.z]);
    let c0 = box_centre(node);
    let rel = |p: &[f64; 3], c: &[f64; 3]| [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    let span = corners().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        let h = dot(&n, &rel(&p, &c0));
        (lo.min(h), hi.max(h))
    });
    let disk = store(n, c0, span, |c| {
        let (mut tau, mut rho2) = (0.0f64, 0.0f64);
        for p in corners() {
            let v = rel(&p, c);
            let h = dot(&n, &v);
            let lat = sub_scaled(&v, h, &n);
            tau = tau.max(h.abs());
            rho2 = rho2.max(dot(&lat, &lat));
        }
        (tau, rho2.sqrt())
    });
    (disk, area32)
}

/// An interior node's disk holding its two children's, normal along the sum of their
/// vector areas (`kids`: each child's disk and vector area); each child's disk, tilted
/// by θ against it, reaches `τ cos θ + ρ sin θ` out of the plane and `ρ + τ sin θ`
/// sideways beyond its centre.
fn parent_disk(node: &BvhNode, kids: [(&NodeDisk, &[f32; 3]); 2]) -> (NodeDisk, [f32; 3]) {
    let area = [0, 1, 2].map(|i| f64::from(kids[0].1[i]) + f64::from(kids[1].1[i]));
    let area32 = area.map(|a| a as f32);
    let bounded = kids.iter().all(|k| k.0.is_bound());
    let Some(n) = unit_f32(&area).filter(|_| bounded) else {
        return (NO_DISK, area32);
    };
    // Per child: centre, and how far its disk reaches out of and along the plane.
    let reach = kids.map(|(disk, _)| {
        let (c, ni) = disk.frame();
        let (rho, tau) = (f64::from(disk.radius), f64::from(disk.half_thickness));
        // From the cross product: exact for the small angles that matter, where
        // `√(1 − cos²)` would turn the normals' f32 rounding into a tilt of 1e-4 rad.
        let lens = (dot(&n, &n) * dot(&ni, &ni)).sqrt();
        let cross = [
            n[1] * ni[2] - n[2] * ni[1],
            n[2] * ni[0] - n[0] * ni[2],
            n[0] * ni[1] - n[1] * ni[0],
        ];
        let cos = (dot(&n, &ni).abs() / lens).min(1.0);
        let sin = (dot(&cross, &cross).sqrt() / lens).min(1.0) + 1.0e-6;
        let up = tau * cos + rho * sin + 1.0e-6 * (rho + tau);
        let side = rho * (1.0 + 1.0e-6) + tau * sin;
        (c, up, side)
    });
    let c0 = box_centre(node);
    let span = reach.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), (c, up, _)| {
            let h = dot(&n, &[c[0] - c0[0], c[1] - c0[1], c[2] - c0[2]]);
            (lo.min(h - up), hi.max(h + up))
        },
    );
    let disk = store(n, c0, span, |cc| {
        let (mut tau, mut rho) = (0.0f64, 0.0f64);
        for (c, up, side) in &reach {
            let v = [c[0] - cc[0], c[1] - cc[1], c[2] - cc[2]];
            let h = dot(&n, &v);
            let lat = sub_scaled(&v, h, &n);
            tau = tau.max(h.abs() + up);
            rho = rho.max(dot(&lat, &lat).sqrt() + side);
        }
        (tau, rho)
    });
    (disk, area32)
}

/// The disks of all `nodes` (parallel to them), given `tris(lo, hi)`: the corners of the
/// triangles at leaf positions `lo..hi` (a subtree's are contiguous). Nodes of up to
/// [`EXACT_DISK_MAX`] triangles get theirs from their corners (on two threads where
/// `parallel`); the larger ones from their children, bottom up (a child's index is always
/// above its parent's).
pub fn node_disks<'a, I>(
    nodes: &[BvhNode],
    tris: impl Fn(usize, usize) -> I + Sync,
    parallel: bool,
) -> Vec<NodeDisk>
where
    I: Iterator<Item = &'a [Point; 3]> + Clone,
{
    // Each node's range of leaf positions, bottom up.
    let mut ranges = vec![(0u32, 0u32); nodes.len()];
    for (i, node) in nodes.iter().enumerate().rev() {
        ranges[i] = if node.is_leaf() {
            (node.first, node.first + node.count)
        } else {
            let l = node.first as usize;
            debug_assert!(l > i);
            (ranges[l].0, ranges[l + 1].1)
        };
    }
    let small = |r: &(u32, u32)| (r.1 - r.0) as usize <= EXACT_DISK_MAX;
    let mut disks = vec![NO_DISK; nodes.len()];
    let mut areas = vec![[0.0f32; 3]; nodes.len()];
    let exact = |from: usize, disks: &mut [NodeDisk], areas: &mut [[f32; 3]]| {
        for (k, (d, a)) in disks.iter_mut().zip(areas).enumerate() {
            let r = &ranges[from + k];
            if small(r) {
                (*d, *a) = corner_disk(&nodes[from + k], tris(r.0 as usize, r.1 as usize));
            }
        }
    };
    let half = nodes.len() / 2;
    let (d0, d1) = disks.split_at_mut(half);
    let (a0, a1) = areas.split_at_mut(half);
    join(parallel, || exact(0, d0, a0), || exact(half, d1, a1));
    for (i, node) in nodes.iter().enumerate().rev() {
        if !small(&ranges[i]) {
            let l = node.first as usize;
            let kids = [(&disks[l], &areas[l]), (&disks[l + 1], &areas[l + 1])];
            (disks[i], areas[i]) = parent_disk(node, kids);
        }
    }
    disks
}
