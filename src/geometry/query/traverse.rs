//! The one BVH traversal the tree queries share: a depth-first walk with a fixed-size
//! stack, driven by a [`Visitor`] that gives each node a key (a lower bound on what the
//! node can hold: a squared distance, a sweep's entry time), says whether a key can
//! still matter against its current bound, and receives the triangles of the leaves it
//! opens. Best-first visitors see the nearer child first; a visitor may also take a node
//! whole instead of descending (the neighbourhood's subtrees) or end the walk.
//! Allocation-free.

use crate::geometry::bvh::{BvhNode, NodeDisk};
use crate::geometry::part::Part;
use crate::math::Point;

/// What the walk does with a node it pops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Enter {
    /// Descend (or, for a leaf, visit its triangles).
    Open,
    /// The visitor took the node whole: go on with the rest.
    Taken,
    /// End the walk.
    Abort,
}

/// How a query walks the tree.
pub(crate) trait Visitor {
    /// Children are visited nearer (smaller key) first; otherwise left first.
    const BEST_FIRST: bool;

    /// Whether the walk keys nodes with [`Visitor::key_disk`] (their thick disk too).
    const DISKS: bool = false;

    /// The node's key; `None`: it cannot hold an answer.
    fn key(&self, node: &BvhNode) -> Option<f64>;

    /// The key from the node's box and its thick disk (for visitors with `DISKS`).
    #[inline]
    fn key_disk(&self, node: &BvhNode, _disk: &NodeDisk) -> Option<f64> {
        self.key(node)
    }

    /// Whether a node with `key` can still hold an answer (the bound only tightens, so a
    /// node pushed earlier is checked again when popped).
    fn open(&self, key: f64) -> bool;

    /// Called for every node popped and still open, before it is descended.
    #[inline]
    fn enter(&mut self, _index: u32, _node: &BvhNode) -> Enter {
        Enter::Open
    }

    /// A triangle of an opened leaf.
    #[inline]
    fn triangle(&mut self, _tri: u32, _corners: &[Point; 3]) {}
}

/// Walks `part`'s tree from `seeds` (pushed in this order, so the last is visited first)
/// with a stack of `N` entries. Returns false if the visitor ended the walk.
#[inline]
pub(crate) fn walk<V: Visitor, const N: usize>(
    part: &Part,
    seeds: impl Iterator<Item = u32>,
    v: &mut V,
) -> bool {
    let nodes = part.bvh().nodes();
    let disks = part.disks();
    let key_of = |v: &V, i: u32| {
        if V::DISKS {
            v.key_disk(&nodes[i as usize], &disks[i as usize])
        } else {
            v.key(&nodes[i as usize])
        }
    };
    let mut stack = [(0u32, 0.0f64); N];
    let mut sp = 0;
    for s in seeds {
        if let Some(k) = key_of(v, s).filter(|&k| v.open(k)) {
            stack[sp] = (s, k);
            sp += 1;
        }
    }
    if V::BEST_FIRST && sp > 1 {
        // The seeds by key, nearest on top: the first answer comes from the subtree most
        // likely to hold it, and bounds the others, which are then taken nearest first
        // (an insertion sort: a few dozen seeds at most, nearly sorted after a refill).
        for i in 1..sp {
            let e = stack[i];
            let mut j = i;
            while j > 0 && stack[j - 1].1 < e.1 {
                stack[j] = stack[j - 1];
                j -= 1;
            }
            stack[j] = e;
        }
    }
    while sp > 0 {
        sp -= 1;
        let (ni, key) = stack[sp];
        if !v.open(key) {
            continue;
        }
        let node = &nodes[ni as usize];
        match v.enter(ni, node) {
            Enter::Open => {}
            Enter::Taken => continue,
            Enter::Abort => return false,
        }
        if node.is_leaf() {
            for (tri, corners) in part.leaf(node) {
                v.triangle(tri, corners);
            }
            continue;
        }
        let (l, r) = (node.first, node.first + 1);
        let (kl, kr) = (key_of(v, l), key_of(v, r));
        let right_first = V::BEST_FIRST && matches!((kl, kr), (Some(a), Some(b)) if b < a);
        let (near, far) = if right_first {
            ((r, kr), (l, kl))
        } else {
            ((l, kl), (r, kr))
        };
        for (ni, k) in [far, near] {
            if let Some(k) = k.filter(|&k| v.open(k)) {
                stack[sp] = (ni, k);
                sp += 1;
            }
        }
    }
    true
}
