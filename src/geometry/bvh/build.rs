//! The binned-SAH build of a [`Bvh`] (see the parent module for the tree's layout).

use super::{f32_down, f32_up, Bvh, BvhNode, MAX_LEAF_SIZE, SAH_DEPTH_LIMIT, TRAVERSAL_STACK};
use crate::geometry::parallel::{join, two_cores};
use crate::math::Point;

const BINS: usize = 16;
/// A node of at least twice this many items picks its plane from about this many of them.
pub(super) const SAMPLE: usize = 4096;

/// Per-triangle data the build works on (28 bytes); permuted in place alongside the
/// split. The box is f32 rounded outwards (as the nodes are); the centroid, which only
/// steers the splits, is the box's centre in f32.
#[derive(Clone, Copy)]
struct Item {
    min: [f32; 3],
    max: [f32; 3],
    tri: u32,
}

impl Item {
    #[inline]
    fn centroid(&self) -> [f32; 3] {
        [
            0.5 * (self.min[0] + self.max[0]),
            0.5 * (self.min[1] + self.max[1]),
            0.5 * (self.min[2] + self.max[2]),
        ]
    }
}

/// A box with a count: SAH bins and running bounds. In f32, as the items' boxes are: the
/// unions are exact, so a node's box is exactly the union of its triangles' f32 boxes.
#[derive(Clone, Copy)]
struct Bin {
    min: [f32; 3],
    max: [f32; 3],
    count: usize,
}

const EMPTY_BIN: Bin = Bin {
    min: [f32::INFINITY; 3],
    max: [f32::NEG_INFINITY; 3],
    count: 0,
};

impl Bin {
    #[inline]
    fn grow(&mut self, other_min: &[f32; 3], other_max: &[f32; 3], n: usize) {
        // Selects rather than conditional stores (no NaN handling: boxes are finite or the
        // empty bin's ±∞), so they compile to single min/max instructions, no branches.
        for i in 0..3 {
            self.min[i] = if other_min[i] < self.min[i] {
                other_min[i]
            } else {
                self.min[i]
            };
            self.max[i] = if other_max[i] > self.max[i] {
                other_max[i]
            } else {
                self.max[i]
            };
        }
        self.count += n;
    }

    /// Half the box's surface area, in f64 (no overflow for any coordinate ≤ 1e10 mm).
    fn half_area(&self) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let e = [0, 1, 2].map(|i| f64::from(self.max[i]) - f64::from(self.min[i]));
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }

    fn node(&self) -> BvhNode {
        BvhNode {
            min: self.min,
            max: self.max,
            first: 0,
            count: 0,
        }
    }
}

/// A range of items still to split, with its box and centroid bounds.
struct Task {
    node: usize,
    lo: usize,
    hi: usize,
    depth: u32,
    centroids: Bin,
}

impl Bvh {
    pub(super) fn build_by_with(
        count: usize,
        corners: impl Fn(usize) -> [Point; 3],
        parallel_min: usize,
    ) -> Bvh {
        let mut items: Vec<Item> = (0..count).map(|k| item(k, &corners(k))).collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(items.len()),
            order: Vec::new(),
            depth: 0,
        };
        if items.is_empty() {
            return bvh;
        }
        let (bounds, centroids) = bounds_of(&items);
        bvh.nodes.push(bounds.node());
        if items.len() < parallel_min.max(2 * MAX_LEAF_SIZE + 1) || !two_cores() {
            bvh.depth = grow(&mut bvh.nodes, &mut items, centroids, 0);
        } else {
            bvh.depth = grow_on_two_threads(&mut bvh.nodes, &mut items, centroids);
        }
        bvh.order = items.iter().map(|it| it.tri).collect();
        debug_assert!((bvh.depth as usize) < TRAVERSAL_STACK);
        bvh
    }
}

/// Splits `items` (whose node is `nodes[0]`, at `depth`) down to leaves, appending the
/// nodes; leaf ranges and child indices are relative to `items` and `nodes`. Returns the
/// deepest level reached.
fn grow(nodes: &mut Vec<BvhNode>, items: &mut [Item], centroids: Bin, depth: u32) -> u32 {
    let mut deepest = depth;
    let mut work = vec![Task {
        node: 0,
        lo: 0,
        hi: items.len(),
        depth,
        centroids,
    }];
    while let Some(task) = work.pop() {
        deepest = deepest.max(task.depth);
        let count = task.hi - task.lo;
        if count <= MAX_LEAF_SIZE {
            nodes[task.node].first = task.lo as u32;
            nodes[task.node].count = count as u32;
            continue;
        }
        let [left, right] = split_task(&task, items, nodes);
        nodes[task.node].count = 0;
        work.push(right);
        work.push(left);
    }
    deepest
}

/// Open subtrees [`grow_on_two_threads`] shares out at most.
const MAX_SHARED: usize = 64;

/// [`grow`] on two threads. The top of the tree is split here, largest open subtree first,
/// until the open subtrees can be shared out (largest first, each to the thread with
/// fewer items) with at most 55% of the items on either thread: a root split as uneven
/// as the turbine blade's (a fifth of its triangles on one side) would otherwise leave
/// one thread idle most of the build. Each thread builds its subtrees into node lists of
/// their own, which are then appended with their indices moved. The splits are the
/// one-thread build's, so the tree is too (only where the nodes sit in the array differs).
fn grow_on_two_threads(nodes: &mut Vec<BvhNode>, items: &mut [Item], centroids: Bin) -> u32 {
    let n = items.len();
    let size = |t: &Task| t.hi - t.lo;
    let mut open = vec![Task {
        node: 0,
        lo: 0,
        hi: n,
        depth: 0,
        centroids,
    }];
    let mut deepest = 0;
    let shares = loop {
        let mut by_size: Vec<usize> = (0..open.len()).collect();
        by_size.sort_by_key(|&i| std::cmp::Reverse(size(&open[i])));
        let mut load = [0usize; 2];
        let mut share = vec![0usize; open.len()];
        for &i in &by_size {
            let t = usize::from(load[1] < load[0]);
            share[i] = t;
            load[t] += size(&open[i]);
        }
        let largest = by_size[0];
        let balanced = open.len() >= 2 && 20 * load[0].max(load[1]) <= 11 * n;
        if balanced || open.len() >= MAX_SHARED || size(&open[largest]) <= MAX_LEAF_SIZE {
            break share;
        }
        let task = open.swap_remove(largest);
        let [left, right] = split_task(&task, items, nodes);
        deepest = deepest.max(left.depth);
        open.push(left);
        open.push(right);
    };
    // The open subtrees cover the items in disjoint ranges: cut them apart in order.
    let mut tasks: Vec<(Task, usize)> = open.into_iter().zip(shares).collect();
    tasks.sort_by_key(|(t, _)| t.lo);
    let mut jobs: [Vec<Job>; 2] = [Vec::new(), Vec::new()];
    let mut rest = items;
    for (task, thread) in tasks {
        let (range, tail) = std::mem::take(&mut rest).split_at_mut(size(&task));
        rest = tail;
        jobs[thread].push((nodes[task.node], task, range));
    }
    let [mine, theirs] = jobs;
    let (a, b) = join(true, || grow_jobs(mine), move || grow_jobs(theirs));
    for (node, lo, mut local, depth) in a.into_iter().chain(b) {
        deepest = deepest.max(depth);
        relocate(&mut local, node as u32, nodes.len(), lo as u32);
        nodes[node] = local[0];
        nodes.extend_from_slice(&local[1..]);
    }
    deepest
}

/// An open subtree for a thread: its node as it stands, its task, its items.
type Job<'a> = (BvhNode, Task, &'a mut [Item]);

/// Grows each job's subtree into a node list of its own (local index 0 its root); gives
/// back the root's index in the whole tree, its first item, the list and the depth reached.
fn grow_jobs(jobs: Vec<Job<'_>>) -> Vec<(usize, usize, Vec<BvhNode>, u32)> {
    jobs.into_iter()
        .map(|(root, task, range)| {
            let mut local = vec![root];
            let depth = grow(&mut local, range, task.centroids, task.depth);
            (task.node, task.lo, local, depth)
        })
        .collect()
}

/// Moves a subtree's nodes built by [`grow`] into the whole tree: its root goes to `root`,
/// local node `i > 0` to `base + i - 1`, and its leaf ranges start `item_offset` later.
fn relocate(nodes: &mut [BvhNode], root: u32, base: usize, item_offset: u32) {
    let at = |i: u32| if i == 0 { root } else { (base as u32) + i - 1 };
    for n in nodes.iter_mut() {
        if n.count == 0 {
            n.first = at(n.first);
        } else {
            n.first += item_offset;
        }
    }
}

/// Triangle `k`'s build item: its exact f64 box rounded outwards to f32.
#[inline]
fn item(k: usize, t: &[Point; 3]) -> Item {
    let mut min = [0.0; 3];
    let mut max = [0.0; 3];
    for i in 0..3 {
        min[i] = f32_down(t[0][i].min(t[1][i]).min(t[2][i]));
        max[i] = f32_up(t[0][i].max(t[1][i]).max(t[2][i]));
    }
    Item {
        min,
        max,
        tri: k as u32,
    }
}

/// Box and centroid bounds of `items`.
fn bounds_of(items: &[Item]) -> (Bin, Bin) {
    let mut b = EMPTY_BIN;
    let mut c = EMPTY_BIN;
    for it in items {
        b.grow(&it.min, &it.max, 1);
        let c_ = it.centroid();
        c.grow(&c_, &c_, 1);
    }
    (b, c)
}

/// Splits `task`'s items (see [`split`]), appends its node's two children to `nodes` and
/// points the node at them; the children's tasks, left first.
fn split_task(task: &Task, items: &mut [Item], nodes: &mut Vec<BvhNode>) -> [Task; 2] {
    let range = &mut items[task.lo..task.hi];
    let (mid, [lb, lc, rb, rc]) = split(range, &task.centroids, task.depth);
    let left = nodes.len();
    nodes.push(lb.node());
    nodes.push(rb.node());
    nodes[task.node].first = left as u32;
    let depth = task.depth + 1;
    let mid = task.lo + mid;
    [
        Task {
            node: left,
            lo: task.lo,
            hi: mid,
            depth,
            centroids: lc,
        },
        Task {
            node: left + 1,
            lo: mid,
            hi: task.hi,
            depth,
            centroids: rc,
        },
    ]
}

/// Partitions `items` (more than `MAX_LEAF_SIZE`) into two non-empty halves; returns the
/// size of the first and the boxes / centroid bounds of both halves.
fn split(items: &mut [Item], centroids: &Bin, depth: u32) -> (usize, [Bin; 4]) {
    let spread = [
        centroids.max[0] - centroids.min[0],
        centroids.max[1] - centroids.min[1],
        centroids.max[2] - centroids.min[2],
    ];
    let axis = if spread[0] >= spread[1] && spread[0] >= spread[2] {
        0
    } else if spread[1] >= spread[2] {
        1
    } else {
        2
    };
    let n = items.len();
    if spread[axis].is_nan() || spread[axis] <= 0.0 {
        // All centroids coincide: any even split is as good as another.
        return halves(items, n / 2);
    }
    if depth >= SAH_DEPTH_LIMIT {
        return median_split(items, axis);
    }
    let lo = centroids.min[axis];
    let scale = BINS as f32 / spread[axis];
    let bin_of = |c: &[f32; 3]| (((c[axis] - lo) * scale) as usize).min(BINS - 1);
    // A large node's plane is chosen from an even sample of its items; its halves' boxes
    // then come from the partition, which reads every item anyway.
    let stride = if n >= 2 * SAMPLE { n / SAMPLE } else { 1 };
    let mut bins = [EMPTY_BIN; BINS];
    for it in items.iter().step_by(stride) {
        bins[bin_of(&it.centroid())].grow(&it.min, &it.max, 1);
    }
    let binned = n.div_ceil(stride);
    // Sweep from the right for suffix boxes, then from the left to pick the best plane.
    let mut suffix = [EMPTY_BIN; BINS];
    let mut acc = EMPTY_BIN;
    for b in (1..BINS).rev() {
        acc.grow(&bins[b].min, &bins[b].max, bins[b].count);
        suffix[b] = acc;
    }
    let mut best: Option<(f64, usize, Bin)> = None;
    let mut acc = EMPTY_BIN;
    for b in 0..BINS - 1 {
        acc.grow(&bins[b].min, &bins[b].max, bins[b].count);
        if acc.count == 0 || acc.count == binned {
            continue;
        }
        let right = &suffix[b + 1];
        let cost = acc.half_area() * acc.count as f64 + right.half_area() * right.count as f64;
        if best.as_ref().is_none_or(|(c, _, _)| cost < *c) {
            best = Some((cost, b, acc));
        }
    }
    let Some((_, split_bin, left_box)) = best else {
        return median_split(items, axis);
    };
    // Both halves hold a binned item, so neither is empty.
    let goes_left = |c: &[f32; 3]| bin_of(c) <= split_bin;
    if stride == 1 {
        let (mid, [_, lc, _, rc]) = partition::<false>(items, goes_left);
        (mid, [left_box, lc, suffix[split_bin + 1], rc])
    } else {
        partition::<true>(items, goes_left)
    }
}

/// Partitions `items` in place from both ends (only misplaced items move) into those
/// `goes_left` takes and the rest; returns the first half's size and both halves' boxes
/// (only with `BOXES`; empty otherwise) and centroid bounds.
#[inline]
fn partition<const BOXES: bool>(
    items: &mut [Item],
    goes_left: impl Fn(&[f32; 3]) -> bool,
) -> (usize, [Bin; 4]) {
    let (mut lb, mut lc, mut rb, mut rc) = (EMPTY_BIN, EMPTY_BIN, EMPTY_BIN, EMPTY_BIN);
    let add = |b: &mut Bin, c: &mut Bin, it: &Item, centroid: &[f32; 3]| {
        if BOXES {
            b.grow(&it.min, &it.max, 1);
        }
        c.grow(centroid, centroid, 1);
    };
    let (mut left, mut right) = (0, items.len());
    loop {
        while left < right {
            let c = items[left].centroid();
            if !goes_left(&c) {
                break;
            }
            add(&mut lb, &mut lc, &items[left], &c);
            left += 1;
        }
        while left < right {
            let c = items[right - 1].centroid();
            if goes_left(&c) {
                break;
            }
            add(&mut rb, &mut rc, &items[right - 1], &c);
            right -= 1;
        }
        if left >= right {
            break;
        }
        // items[left] goes right and items[right - 1] left: swap them into place.
        items.swap(left, right - 1);
        let (l, r) = (items[left].centroid(), items[right - 1].centroid());
        add(&mut lb, &mut lc, &items[left], &l);
        add(&mut rb, &mut rc, &items[right - 1], &r);
        left += 1;
        right -= 1;
    }
    (left, [lb, lc, rb, rc])
}

/// Object-median split along `axis`.
fn median_split(items: &mut [Item], axis: usize) -> (usize, [Bin; 4]) {
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| {
        a.centroid()[axis]
            .total_cmp(&b.centroid()[axis])
            .then(a.tri.cmp(&b.tri))
    });
    halves(items, mid)
}

/// Bounds of `items[..mid]` and `items[mid..]`.
fn halves(items: &[Item], mid: usize) -> (usize, [Bin; 4]) {
    let (lb, lc) = bounds_of(&items[..mid]);
    let (rb, rc) = bounds_of(&items[mid..]);
    (mid, [lb, lc, rb, rc])
}
