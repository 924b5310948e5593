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
        let (nmin, nmax) = n.bounds();
        let inside =
            |lo: &[f64; 3], hi: &[f64; 3]| (0..3).all(|k| nmin[k] <= lo[k] && nmax[k] >= hi[k]);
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
                let (cmin, cmax) = ch.bounds();
                assert!(inside(&cmin, &cmax));
                stack.push((c, depth + 1));
            }
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
    assert_eq!(max_depth, bvh.depth());
    assert!((bvh.depth() as usize) < TRAVERSAL_STACK);
}

/// The same tree, walked from the root, whatever the node array's layout.
fn same_tree(a: &Bvh, b: &Bvh, i: usize, j: usize) {
    let (x, y) = (a.nodes[i], b.nodes[j]);
    assert_eq!((x.min, x.max, x.count), (y.min, y.max, y.count));
    if x.count == 0 {
        same_tree(a, b, x.first as usize, y.first as usize);
        same_tree(a, b, x.first as usize + 1, y.first as usize + 1);
    } else {
        assert_eq!(a.leaf_triangles(&x), b.leaf_triangles(&y));
    }
}

#[test]
fn two_thread_build_gives_the_one_thread_tree() {
    // A bumpy grid of 2 × 60 × 60 triangles, and a row: big enough to split in two.
    let mut tris = Vec::new();
    for i in 0..60 {
        for j in 0..60 {
            let z = |u: f64, v: f64| ((u * 0.7).sin() + (v * 1.3).cos()) * 2.0;
            let p = |u: f64, v: f64| Point::new(u, v, z(u, v));
            let (u, v) = (i as f64, j as f64);
            tris.push([p(u, v), p(u + 1.0, v), p(u, v + 1.0)]);
            tris.push([p(u + 1.0, v), p(u + 1.0, v + 1.0), p(u, v + 1.0)]);
        }
    }
    for k in 0..500 {
        tris.push(tri_at(k as f64 * 3.0));
    }
    let one = Bvh::build_with(&tris, usize::MAX);
    let two = Bvh::build_with(&tris, 1);
    check(&two, &tris);
    assert_eq!(one.nodes.len(), two.nodes.len());
    assert_eq!(one.order, two.order);
    assert_eq!(one.depth, two.depth);
    same_tree(&one, &two, 0, 0);
    // Small inputs stay on one thread whatever the threshold.
    let few = &tris[..9];
    assert_eq!(
        Bvh::build_with(few, 1).nodes,
        Bvh::build_with(few, usize::MAX).nodes
    );
}

/// Every node's box is exactly the union of its triangles' f32 boxes (no looser).
fn tight(bvh: &Bvh, tris: &[[Point; 3]], ni: usize) -> ([f32; 3], [f32; 3]) {
    let n = bvh.nodes()[ni];
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let mut add = |a: [f32; 3], b: [f32; 3]| {
        for k in 0..3 {
            lo[k] = lo[k].min(a[k]);
            hi[k] = hi[k].max(b[k]);
        }
    };
    if n.is_leaf() {
        for &t in bvh.leaf_triangles(&n) {
            let p = &tris[t as usize];
            let down = |k: usize| f32_down(p[0][k].min(p[1][k]).min(p[2][k]));
            let up = |k: usize| f32_up(p[0][k].max(p[1][k]).max(p[2][k]));
            add([0, 1, 2].map(down), [0, 1, 2].map(up));
        }
    } else {
        for c in [n.first as usize, n.first as usize + 1] {
            let (a, b) = tight(bvh, tris, c);
            add(a, b);
        }
    }
    assert_eq!((n.min, n.max), (lo, hi), "node {ni}");
    (lo, hi)
}

#[test]
fn large_nodes_split_from_a_sample_keep_exact_boxes() {
    // 2 × 80 × 80 triangles of a bumpy grid, in a scrambled order: the top levels pick
    // their planes from a sample and take their halves' boxes from the partition.
    let mut tris = Vec::new();
    for i in 0..80 {
        for j in 0..80 {
            let z = |u: f64, v: f64| ((u * 0.3).sin() * (v * 0.2).cos()) * 5.0;
            let p = |u: f64, v: f64| Point::new(u, v, z(u, v));
            let (u, v) = (i as f64, j as f64);
            tris.push([p(u, v), p(u + 1.0, v), p(u, v + 1.0)]);
            tris.push([p(u + 1.0, v), p(u + 1.0, v + 1.0), p(u, v + 1.0)]);
        }
    }
    assert!(tris.len() >= 2 * build::SAMPLE);
    let scrambled: Vec<_> = (0..tris.len())
        .map(|k| tris[(k * 7919) % tris.len()])
        .collect();
    for t in [&tris, &scrambled] {
        let bvh = Bvh::build_with(t, usize::MAX);
        check(&bvh, t);
        tight(&bvh, t, 0);
        // A sampled plane is as good as the exact one here: the build from every item
        // costs 31.01.
        assert!(bvh.sah_cost() < 32.0, "{}", bvh.sah_cost());
    }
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
fn f32_rounding_goes_outwards() {
    for v in [
        0.1, -0.1, 1e-30, -1e-50, 0.0, 3.0, 1e300, -1e300, 123.456789,
    ] {
        assert!(
            f64::from(f32_down(v)) <= v && f64::from(f32_up(v)) >= v,
            "{v}"
        );
        assert!(f32_down(v) <= f32_up(v));
    }
    assert_eq!(f32_down(0.5), 0.5);
    assert_eq!(f32_up(0.5), 0.5);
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

#[test]
fn sah_cost_counts_visits_and_tests_by_area() {
    assert_eq!(Bvh::default().sah_cost(), 0.0);
    // One leaf: the root's box, 3 triangles tested.
    let few: Vec<_> = (0..3).map(|k| tri_at(k as f64)).collect();
    assert_eq!(Bvh::build(&few).sah_cost(), 3.0);
    // Eight unit boxes' triangles at x = 0, 2, .., 14: two leaves of four, x ∈ [0, 7] and
    // [8, 15] (half areas 15 each), under a root of half area 15 + 1 + 15.
    let row: Vec<_> = (0..8)
        .map(|k| {
            let x = 2.0 * k as f64;
            [
                Point::new(x, 0.0, 0.0),
                Point::new(x + 1.0, 1.0, 0.0),
                Point::new(x, 0.0, 1.0),
            ]
        })
        .collect();
    let c = Bvh::build(&row).sah_cost();
    assert!(
        (c - (1.0 + (15.0 * 4.0 + 15.0 * 4.0) / 31.0)).abs() < 1e-12,
        "{c}"
    );
}
