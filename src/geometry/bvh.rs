//! A binary bounding-volume hierarchy over a mesh's triangles, in flat arrays.
//!
//! Nodes are stored depth-first in one `Vec`; an interior node's two children sit next to
//! each other at `first` and `first + 1`; a leaf names a range of at most
//! [`MAX_LEAF_SIZE`] entries of [`Bvh::order`] (triangle indices, reordered so each leaf's
//! triangles are contiguous). Splits use binned SAH on the axis of largest centroid
//! spread; past [`SAH_DEPTH_LIMIT`] levels the build switches to object-median splits,
//! which halve the count at every level. That bounds the depth by
//! `SAH_DEPTH_LIMIT + 31 < TRAVERSAL_STACK` for any `u32`-indexable mesh, so the queries'
//! fixed-size traversal stacks can never overflow.

use crate::math::Point;

/// Most triangles one leaf holds.
pub const MAX_LEAF_SIZE: usize = 4;
/// Deepest level at which SAH splits are still used (object-median splits below it).
pub const SAH_DEPTH_LIMIT: u32 = 24;
/// Size of the fixed traversal stacks the queries use; greater than any build's depth.
pub const TRAVERSAL_STACK: usize = 64;
const BINS: usize = 16;

/// One node of the hierarchy: its box and either two children or a range of triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BvhNode {
    /// Box minimum corner.
    pub min: [f64; 3],
    /// Box maximum corner.
    pub max: [f64; 3],
    /// Leaf: first index into [`Bvh::order`]. Interior: index of the left child (the
    /// right child is `first + 1`).
    pub first: u32,
    /// Number of triangles in a leaf; 0 for an interior node.
    pub count: u32,
}

impl BvhNode {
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
            let e = if v < self.min[i] {
                self.min[i] - v
            } else if v > self.max[i] {
                v - self.max[i]
            } else {
                0.0
            };
            d2 += e * e;
        }
        d2
    }

    /// Whether the node's box overlaps the box `[lo, hi]`.
    #[inline]
    pub fn overlaps(&self, lo: &[f64; 3], hi: &[f64; 3]) -> bool {
        (0..3).all(|i| self.min[i] <= hi[i] && self.max[i] >= lo[i])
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
        let (mut t0, mut t1) = (0.0_f64, t_max);
        for i in 0..3 {
            let lo = self.min[i] - margin;
            let hi = self.max[i] + margin;
            let s = start[i];
            let d = motion[i];
            if d == 0.0 {
                if s < lo || s > hi {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / d;
            let (mut a, mut b) = ((lo - s) * inv, (hi - s) * inv);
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

/// Per-triangle data the build works on.
struct Item {
    min: [f64; 3],
    max: [f64; 3],
    centroid: [f64; 3],
}

#[derive(Clone, Copy)]
struct Bin {
    min: [f64; 3],
    max: [f64; 3],
    count: usize,
}

const EMPTY_BIN: Bin = Bin {
    min: [f64::INFINITY; 3],
    max: [f64::NEG_INFINITY; 3],
    count: 0,
};

impl Bin {
    fn grow(&mut self, other_min: &[f64; 3], other_max: &[f64; 3], n: usize) {
        for i in 0..3 {
            self.min[i] = self.min[i].min(other_min[i]);
            self.max[i] = self.max[i].max(other_max[i]);
        }
        self.count += n;
    }

    fn half_area(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let e = [
            self.max[0] - self.min[0],
            self.max[1] - self.min[1],
            self.max[2] - self.min[2],
        ];
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }
}

impl Bvh {
    /// Builds the hierarchy over the triangles given by their corners (`tris[i]` is
    /// triangle `i`). An empty list gives an empty hierarchy.
    pub fn build(tris: &[[Point; 3]]) -> Bvh {
        let items: Vec<Item> = tris
            .iter()
            .map(|t| {
                let mut min = [0.0; 3];
                let mut max = [0.0; 3];
                let mut centroid = [0.0; 3];
                for i in 0..3 {
                    min[i] = t[0][i].min(t[1][i]).min(t[2][i]);
                    max[i] = t[0][i].max(t[1][i]).max(t[2][i]);
                    centroid[i] = 0.5 * (min[i] + max[i]);
                }
                Item { min, max, centroid }
            })
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(items.len()),
            order: (0..items.len() as u32).collect(),
            depth: 0,
        };
        if items.is_empty() {
            return bvh;
        }
        bvh.nodes.push(bounds(&items, &bvh.order));
        // Explicit work list of (node index, range start, range end, depth).
        let mut work: Vec<(usize, usize, usize, u32)> = vec![(0, 0, items.len(), 0)];
        while let Some((node, lo, hi, depth)) = work.pop() {
            bvh.depth = bvh.depth.max(depth);
            let count = hi - lo;
            if count <= MAX_LEAF_SIZE {
                bvh.nodes[node].first = lo as u32;
                bvh.nodes[node].count = count as u32;
                continue;
            }
            let mid = split(&items, &mut bvh.order[lo..hi], depth) + lo;
            let left = bvh.nodes.len();
            bvh.nodes.push(bounds(&items, &bvh.order[lo..mid]));
            bvh.nodes.push(bounds(&items, &bvh.order[mid..hi]));
            bvh.nodes[node].first = left as u32;
            bvh.nodes[node].count = 0;
            work.push((left + 1, mid, hi, depth + 1));
            work.push((left, lo, mid, depth + 1));
        }
        debug_assert!((bvh.depth as usize) < TRAVERSAL_STACK);
        bvh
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

    /// Triangle indices held by leaf `node`.
    #[inline]
    pub fn leaf_triangles(&self, node: &BvhNode) -> &[u32] {
        let s = node.first as usize;
        &self.order[s..s + node.count as usize]
    }
}

/// Box of the listed items.
fn bounds(items: &[Item], order: &[u32]) -> BvhNode {
    let mut b = EMPTY_BIN;
    for &i in order {
        let it = &items[i as usize];
        b.grow(&it.min, &it.max, 1);
    }
    BvhNode {
        min: b.min,
        max: b.max,
        first: 0,
        count: 0,
    }
}

/// Partitions `order` (more than `MAX_LEAF_SIZE` entries) into two non-empty halves and
/// returns the size of the first.
fn split(items: &[Item], order: &mut [u32], depth: u32) -> usize {
    let mut cmin = [f64::INFINITY; 3];
    let mut cmax = [f64::NEG_INFINITY; 3];
    for &i in order.iter() {
        let c = &items[i as usize].centroid;
        for k in 0..3 {
            cmin[k] = cmin[k].min(c[k]);
            cmax[k] = cmax[k].max(c[k]);
        }
    }
    let spread = [cmax[0] - cmin[0], cmax[1] - cmin[1], cmax[2] - cmin[2]];
    let axis = if spread[0] >= spread[1] && spread[0] >= spread[2] {
        0
    } else if spread[1] >= spread[2] {
        1
    } else {
        2
    };
    let n = order.len();
    if spread[axis] <= 0.0 {
        // All centroids coincide: any even split is as good as another.
        return n / 2;
    }
    if depth >= SAH_DEPTH_LIMIT {
        return median_split(items, order, axis);
    }
    let scale = BINS as f64 / spread[axis];
    let bin_of = |c: f64| (((c - cmin[axis]) * scale) as usize).min(BINS - 1);
    let mut bins = [EMPTY_BIN; BINS];
    for &i in order.iter() {
        let it = &items[i as usize];
        bins[bin_of(it.centroid[axis])].grow(&it.min, &it.max, 1);
    }
    // Sweep from the right to get suffix costs, then from the left to pick the best plane.
    let mut right_cost = [0.0; BINS];
    let mut acc = EMPTY_BIN;
    for b in (1..BINS).rev() {
        acc.grow(&bins[b].min, &bins[b].max, bins[b].count);
        right_cost[b] = acc.half_area() * acc.count as f64;
    }
    let mut best = (f64::INFINITY, 0usize);
    let mut acc = EMPTY_BIN;
    for b in 0..BINS - 1 {
        acc.grow(&bins[b].min, &bins[b].max, bins[b].count);
        if acc.count == 0 || acc.count == n {
            continue;
        }
        let cost = acc.half_area() * acc.count as f64 + right_cost[b + 1];
        if cost < best.0 {
            best = (cost, b);
        }
    }
    if !best.0.is_finite() {
        return median_split(items, order, axis);
    }
    // Partition in place: bins 0..=best.1 to the left.
    let mut left = 0;
    for j in 0..n {
        if bin_of(items[order[j] as usize].centroid[axis]) <= best.1 {
            order.swap(left, j);
            left += 1;
        }
    }
    if left == 0 || left == n {
        return median_split(items, order, axis);
    }
    left
}

/// Object-median split along `axis`.
fn median_split(items: &[Item], order: &mut [u32], axis: usize) -> usize {
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        items[a as usize].centroid[axis]
            .total_cmp(&items[b as usize].centroid[axis])
            .then(a.cmp(&b))
    });
    mid
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_at(x: f64) -> [Point; 3] {
        [
            Point::new(x, 0.0, 0.0),
            Point::new(x, 1.0, 0.0),
            Point::new(x, 0.0, 1.0),
        ]
    }

    /// Every triangle appears in exactly one leaf, leaves hold at most 4, and every node's
    /// box encloses its children / triangles.
    fn check(bvh: &Bvh, tris: &[[Point; 3]]) {
        let mut seen = vec![0u32; tris.len()];
        let mut stack = vec![(0usize, 0u32)];
        let mut max_depth = 0;
        while let Some((ni, depth)) = stack.pop() {
            max_depth = max_depth.max(depth);
            let n = bvh.nodes()[ni];
            let inside = |lo: &[f64; 3], hi: &[f64; 3]| {
                (0..3).all(|k| n.min[k] <= lo[k] && n.max[k] >= hi[k])
            };
            if n.is_leaf() {
                assert!(n.count as usize <= MAX_LEAF_SIZE);
                for &t in bvh.leaf_triangles(&n) {
                    seen[t as usize] += 1;
                    for p in &tris[t as usize] {
                        let c = [p.x, p.y, p.z];
                        assert!(inside(&c, &c));
                    }
                }
            } else {
                for c in [n.first as usize, n.first as usize + 1] {
                    let ch = bvh.nodes()[c];
                    assert!(inside(&ch.min, &ch.max));
                    stack.push((c, depth + 1));
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        assert_eq!(max_depth, bvh.depth());
        assert!((bvh.depth() as usize) < TRAVERSAL_STACK);
    }

    #[test]
    fn uniform_row_is_balanced() {
        let tris: Vec<_> = (0..1000).map(|i| tri_at(i as f64)).collect();
        let bvh = Bvh::build(&tris);
        check(&bvh, &tris);
        assert!(bvh.depth() <= 12, "depth {}", bvh.depth());
    }

    #[test]
    fn exponential_spacing_stays_within_stack() {
        // SAH puts one far-away triangle per level here; the depth limit must kick in.
        let tris: Vec<_> = (0..3000).map(|i| tri_at(1.02f64.powi(i))).collect();
        let bvh = Bvh::build(&tris);
        check(&bvh, &tris);
    }

    #[test]
    fn coincident_and_tiny_inputs() {
        let same: Vec<_> = (0..37).map(|_| tri_at(0.0)).collect();
        check(&Bvh::build(&same), &same);
        let one = vec![tri_at(3.0)];
        let bvh = Bvh::build(&one);
        check(&bvh, &one);
        assert_eq!(bvh.nodes().len(), 1);
        assert!(Bvh::build(&[]).nodes().is_empty());
    }

    #[test]
    fn segment_entry_matches_geometry() {
        let n = BvhNode {
            min: [0.0; 3],
            max: [1.0; 3],
            first: 0,
            count: 1,
        };
        let s = Point::new(-2.0, 0.5, 0.5);
        let t = n.segment_entry(&s, &[4.0, 0.0, 0.0], 0.0, 1.0);
        assert_eq!(t, Some(0.5));
        assert_eq!(n.segment_entry(&s, &[4.0, 0.0, 0.0], 0.0, 0.4), None);
        assert_eq!(n.segment_entry(&s, &[4.0, 0.0, 0.0], 1.0, 1.0), Some(0.25));
        assert_eq!(n.segment_entry(&s, &[0.0, 1.0, 0.0], 0.0, 1.0), None);
        assert_eq!(n.distance_squared(&s), 4.0);
    }
}
