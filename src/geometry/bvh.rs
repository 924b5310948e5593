//! A binary bounding-volume hierarchy over a mesh's triangles, in flat arrays.
//!
//! Nodes are stored depth-first in one `Vec`; an interior node's two children sit next to
//! each other at `first` and `first + 1`; a leaf names a range of at most
//! [`MAX_LEAF_SIZE`] entries of [`Bvh::order`] (triangle indices, reordered so each leaf's
//! triangles are contiguous). Splits use binned SAH on the axis of largest centroid
//! spread (a node of many thousand triangles bins an even sample of them); past
//! [`SAH_DEPTH_LIMIT`] levels the build switches to object-median splits, which halve
//! the count at every level. That bounds the depth by
//! `SAH_DEPTH_LIMIT + 31 < TRAVERSAL_STACK` for any `u32`-indexable mesh, so the queries'
//! fixed-size traversal stacks can never overflow.

use crate::math::Point;

/// Most triangles one leaf holds.
pub const MAX_LEAF_SIZE: usize = 4;
/// Deepest level at which SAH splits are still used (object-median splits below it).
pub const SAH_DEPTH_LIMIT: u32 = 24;
/// Size of the fixed traversal stacks the queries use; greater than any build's depth.
pub const TRAVERSAL_STACK: usize = 64;
/// From this many triangles the two subtrees under the root are built on two threads.
pub const PARALLEL_BUILD_MIN: usize = 100_000;

/// One node of the hierarchy (32 bytes): its box and either two children or a range of
/// triangles. The box is stored in f32, rounded outwards from the exact f64 bounds, so it
/// always encloses its triangles; the triangle tests themselves stay exact in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhNode {
    /// Box minimum corner (rounded down).
    pub min: [f32; 3],
    /// Box maximum corner (rounded up).
    pub max: [f32; 3],
    /// Leaf: first index into [`Bvh::order`]. Interior: index of the left child (the
    /// right child is `first + 1`).
    pub first: u32,
    /// Number of triangles in a leaf; 0 for an interior node.
    pub count: u32,
}

/// The largest f32 not above `v` (−∞ stays −∞).
#[inline]
pub fn f32_down(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) <= v {
        f
    } else {
        next_toward_neg_inf(f)
    }
}

/// The smallest f32 not below `v` (+∞ stays +∞).
#[inline]
pub fn f32_up(v: f64) -> f32 {
    -f32_down(-v)
}

fn next_toward_neg_inf(f: f32) -> f32 {
    if f == f32::INFINITY {
        f32::MAX
    } else if f == 0.0 {
        -f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() - 1)
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

impl BvhNode {
    /// The box corners in f64 (exact conversions of the stored f32 corners).
    #[inline]
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.min.map(f64::from), self.max.map(f64::from))
    }

    /// Whether this node is a leaf.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }

    /// Squared distance from `p` to the node's box (0 inside).
    #[inline]
    pub fn distance_squared(&self, p: &Point) -> f64 {
        let mut d2 = 0.0;
        for i in 0..3 {
            let v = p[i];
            let (lo, hi) = (f64::from(self.min[i]), f64::from(self.max[i]));
            let e = if v < lo {
                lo - v
            } else if v > hi {
                v - hi
            } else {
                0.0
            };
            d2 += e * e;
        }
        d2
    }

    /// Squared distance between the node's box and the box `[lo, hi]` (0 where they
    /// overlap): a lower bound on the distance from anything in one to anything in the other.
    #[inline]
    pub fn box_distance_squared(&self, lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
        let mut d2 = 0.0;
        for i in 0..3 {
            let e = (lo[i] - f64::from(self.max[i]))
                .max(f64::from(self.min[i]) - hi[i])
                .max(0.0);
            d2 += e * e;
        }
        d2
    }

    /// Whether the node's box overlaps the box `[lo, hi]`.
    #[inline]
    pub fn overlaps(&self, lo: &[f64; 3], hi: &[f64; 3]) -> bool {
        (0..3).all(|i| f64::from(self.min[i]) <= hi[i] && f64::from(self.max[i]) >= lo[i])
    }

    /// Entry parameter of the segment `start + t·motion`, `t ∈ [0, t_max]`, into the node's
    /// box grown by `margin` on every side, or `None` if the segment misses it.
    #[inline]
    pub fn segment_entry(
        &self,
        start: &Point,
        motion: &[f64; 3],
        margin: f64,
        t_max: f64,
    ) -> Option<f64> {
        let inv = motion.map(|d| 1.0 / d);
        self.segment_entry_inv(start, motion, &inv, margin, t_max)
    }

    /// [`BvhNode::segment_entry`] with the motion's reciprocals `inv` (`1 / motion[i]`).
    #[inline]
    fn segment_entry_inv(
        &self,
        start: &Point,
        motion: &[f64; 3],
        inv: &[f64; 3],
        margin: f64,
        t_max: f64,
    ) -> Option<f64> {
        let (mut t0, mut t1) = (0.0_f64, t_max);
        for i in 0..3 {
            let lo = f64::from(self.min[i]) - margin;
            let hi = f64::from(self.max[i]) + margin;
            let s = start[i];
            if motion[i] == 0.0 {
                if s < lo || s > hi {
                    return None;
                }
                continue;
            }
            let (mut a, mut b) = ((lo - s) * inv[i], (hi - s) * inv[i]);
            if a > b {
                std::mem::swap(&mut a, &mut b);
            }
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }
}

/// The hierarchy: nodes (root at index 0) and the reordered triangle indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<BvhNode>,
    order: Vec<u32>,
    depth: u32,
}

impl Bvh {
    /// Builds the hierarchy over the triangles given by their corners (`tris[i]` is
    /// triangle `i`). An empty list gives an empty hierarchy.
    pub fn build(tris: &[[Point; 3]]) -> Bvh {
        Bvh::build_with(tris, PARALLEL_BUILD_MIN)
    }

    /// [`Bvh::build`] over `count` triangles whose corners `corners(k)` gives, so a caller
    /// need not gather every triangle's corners first.
    pub fn build_by(count: usize, corners: impl Fn(usize) -> [Point; 3]) -> Bvh {
        Bvh::build_by_with(count, corners, PARALLEL_BUILD_MIN)
    }

    /// [`Bvh::build`], building the root's two subtrees on two threads from
    /// `parallel_min` triangles (where the machine has two cores).
    pub fn build_with(tris: &[[Point; 3]], parallel_min: usize) -> Bvh {
        Bvh::build_by_with(tris.len(), |k| tris[k], parallel_min)
    }

    /// All nodes; the root is `nodes()[0]` (empty for an empty mesh).
    #[inline]
    pub fn nodes(&self) -> &[BvhNode] {
        &self.nodes
    }

    /// Triangle indices in leaf order.
    #[inline]
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Depth of the deepest leaf (the root is depth 0).
    pub fn depth(&self) -> u32 {
        self.depth
    }

    /// The tree's surface-area cost: the expected number of node visits plus triangle
    /// tests of a ray through the root's box, `Σ interior A(n)/A(root) + Σ leaf
    /// A(n)/A(root) · count` (0 for an empty tree). Lower is better; it only measures the
    /// build's quality (queries are exact on any valid tree).
    pub fn sah_cost(&self) -> f64 {
        let half_area = |n: &BvhNode| {
            let (lo, hi) = n.bounds();
            let e = [0, 1, 2].map(|i| hi[i] - lo[i]);
            e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
        };
        let Some(root) = self.nodes.first().map(half_area).filter(|a| *a > 0.0) else {
            return 0.0;
        };
        let sum: f64 = self
            .nodes
            .iter()
            .map(|n| half_area(n) * f64::from(n.count.max(1)))
            .sum();
        sum / root
    }

    /// Triangle indices held by leaf `node`.
    #[inline]
    pub fn leaf_triangles(&self, node: &BvhNode) -> &[u32] {
        let s = node.first as usize;
        &self.order[s..s + node.count as usize]
    }
}

mod build;
mod disk;

pub use disk::{node_disks, NodeDisk, EXACT_DISK_MAX, NO_DISK};

#[cfg(test)]
mod tests;
