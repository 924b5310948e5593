//! The tree walks that fill a [`Neighbourhood`]: its subtrees and its leaves.

#[cfg(doc)]
use super::Neighbourhood;
use super::{NEIGHBOURHOOD_CAPACITY, TRIANGLE_CAPACITY};
use crate::geometry::bvh::{BvhNode, NodeDisk};
use crate::geometry::query::traverse::{Enter, Visitor};
use crate::math::Point;

/// Nodes within a ball: the key is the squared distance from its centre to a node's box.
#[derive(Clone, Copy)]
pub(super) struct Ball {
    pub(super) center: Point,
    pub(super) r2: f64,
}

impl Ball {
    #[inline]
    fn key(&self, node: &BvhNode) -> Option<f64> {
        Some(node.distance_squared(&self.center))
    }

    #[inline]
    fn open(&self, key: f64) -> bool {
        key <= self.r2
    }
}

/// [`Neighbourhood::fill`]'s walk: every leaf, or node no larger than half the radius across,
/// within the ball is taken as a seed; the walk ends when they do not fit.
pub(super) struct Subtrees<'a> {
    pub(super) ball: Ball,
    pub(super) radius: f64,
    pub(super) seeds: &'a mut [u32; NEIGHBOURHOOD_CAPACITY],
    pub(super) len: usize,
}

impl Visitor for Subtrees<'_> {
    const BEST_FIRST: bool = false;
    const DISKS: bool = true;

    #[inline]
    fn key(&self, node: &BvhNode) -> Option<f64> {
        self.ball.key(node)
    }

    /// The farther of the box and the disk: a subtree whose surface passes beside the
    /// ball is no seed (every later query would key it for nothing).
    #[inline]
    fn key_disk(&self, node: &BvhNode, disk: &NodeDisk) -> Option<f64> {
        Some(disk.point_key(node, &self.ball.center, self.ball.r2))
    }

    #[inline]
    fn open(&self, key: f64) -> bool {
        self.ball.open(key)
    }

    #[inline]
    fn enter(&mut self, index: u32, node: &BvhNode) -> Enter {
        let (lo, hi) = node.bounds();
        let size = (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max);
        if !(node.is_leaf() || size <= 0.5 * self.radius) {
            return Enter::Open;
        }
        if self.len == NEIGHBOURHOOD_CAPACITY {
            return Enter::Abort;
        }
        self.seeds[self.len] = index;
        self.len += 1;
        Enter::Taken
    }
}

/// [`Neighbourhood::collect_triangles`]' walk: the leaves within the ball, counted; the
/// walk ends when their triangles do not fit.
pub(super) struct Leaves {
    pub(super) ball: Ball,
    pub(super) leaves: [u32; TRIANGLE_CAPACITY],
    pub(super) n_leaves: usize,
    pub(super) n: usize,
}

impl Visitor for Leaves {
    const BEST_FIRST: bool = false;

    #[inline]
    fn key(&self, node: &BvhNode) -> Option<f64> {
        self.ball.key(node)
    }

    #[inline]
    fn open(&self, key: f64) -> bool {
        self.ball.open(key)
    }

    #[inline]
    fn enter(&mut self, index: u32, node: &BvhNode) -> Enter {
        if !node.is_leaf() {
            return Enter::Open;
        }
        self.n += node.count as usize;
        if self.n > TRIANGLE_CAPACITY {
            return Enter::Abort;
        }
        self.leaves[self.n_leaves] = index;
        self.n_leaves += 1;
        Enter::Taken
    }
}
