//! Simplifying a taught path (paper §3.3.2): successive points closer than a threshold are
//! merged; where two non-successive points are closer than it, they are merged and the
//! loop between them is dropped. The end points are always kept.

use crate::math::Point;

/// The indices into `pts` of the simplified path, first and last included, increasing.
/// Afterwards no two successive kept points are closer than `threshold` (unless only the
/// two end points are left) and no two non-successive ones are.
pub fn simplify_indices(pts: &[Point], threshold: f64) -> Vec<usize> {
    if pts.len() <= 2 {
        return (0..pts.len()).collect();
    }
    let keep = merge_successive(pts, &(0..pts.len()).collect::<Vec<_>>(), threshold);
    let keep = remove_loops(pts, keep, threshold);
    merge_successive(pts, &keep, threshold)
}

/// The simplified points themselves.
pub fn simplify(pts: &[Point], threshold: f64) -> Vec<Point> {
    simplify_indices(pts, threshold)
        .into_iter()
        .map(|i| pts[i])
        .collect()
}

/// Keeps a point only if it is at least `threshold` from the last kept one; the last
/// point replaces kept points closer to it than `threshold` (never the first).
fn merge_successive(pts: &[Point], idx: &[usize], threshold: f64) -> Vec<usize> {
    let (Some(&first), Some(&last)) = (idx.first(), idx.last()) else {
        return vec![];
    };
    let mut keep = vec![first];
    for &i in &idx[1..idx.len() - 1] {
        let prev = keep[keep.len() - 1];
        if (pts[i] - pts[prev]).norm() >= threshold {
            keep.push(i);
        }
    }
    while keep.len() > 1 && (pts[last] - pts[keep[keep.len() - 1]]).norm() < threshold {
        keep.pop();
    }
    if last != first {
        keep.push(last);
    }
    keep
}

/// For each kept point in order, the farthest later non-successive point closer than
/// `threshold` is merged into it and everything between is dropped (a loop). A loop that
/// closes on the last point keeps the last point instead.
fn remove_loops(pts: &[Point], mut keep: Vec<usize>, threshold: f64) -> Vec<usize> {
    let close = |a: usize, b: usize| (pts[a] - pts[b]).norm() < threshold;
    let mut i = 0;
    while i + 2 < keep.len() {
        let last = keep.len() - 1;
        if let Some(j) = (i + 2..keep.len()).rev().find(|&j| close(keep[i], keep[j])) {
            if j == last {
                // The loop closes on the end point: keep the end (and the start).
                keep.drain(i.max(1)..last);
                break;
            }
            keep.drain(i + 1..=j);
        }
        i += 1;
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use crate::plan::tests::Rng;

    fn check_properties(raw: &[Point], idx: &[usize], thr: f64) {
        assert_eq!(idx.first(), Some(&0));
        assert_eq!(idx.last(), Some(&(raw.len() - 1)));
        assert!(idx.windows(2).all(|w| w[0] < w[1]), "{idx:?}");
        let p: Vec<Point> = idx.iter().map(|&i| raw[i]).collect();
        if p.len() > 2 {
            for w in p.windows(2) {
                assert!((w[1] - w[0]).norm() >= thr, "successive points too close");
            }
        }
        for i in 0..p.len() {
            for j in i + 2..p.len() {
                if i == 0 && j == p.len() - 1 {
                    continue; // a path that ends where it began keeps both ends
                }
                assert!(
                    (p[i] - p[j]).norm() >= thr,
                    "points {i} and {j} of {} form a loop",
                    p.len()
                );
            }
        }
    }

    #[test]
    fn random_walks_satisfy_the_properties() {
        let mut rng = Rng::new(0xfeed);
        for case in 0..60 {
            let thr = rng.range(0.3, 3.0);
            let mut p = Point::new(0.0, 0.0, 0.0);
            let mut raw = vec![p];
            let n = 50 + (case * 37) % 900;
            for _ in 0..n {
                p += Vector::new(
                    rng.range(-0.5, 0.6),
                    rng.range(-0.5, 0.5),
                    rng.range(-0.5, 0.5),
                );
                raw.push(p);
            }
            let idx = simplify_indices(&raw, thr);
            check_properties(&raw, &idx, thr);
        }
    }

    #[test]
    fn a_loop_is_cut_out() {
        // Along x, then a square loop of side 5 returning to (10, 0, 0), then on along x.
        let mut raw = Vec::new();
        let push_line = |a: Point, b: Point, n: usize, raw: &mut Vec<Point>| {
            for k in 0..n {
                raw.push(a + (b - a) * (k as f64 / n as f64));
            }
        };
        let p = |x, y| Point::new(x, y, 0.0);
        push_line(p(0.0, 0.0), p(10.0, 0.0), 100, &mut raw);
        push_line(p(10.0, 0.0), p(10.0, 5.0), 50, &mut raw);
        push_line(p(10.0, 5.0), p(15.0, 5.0), 50, &mut raw);
        push_line(p(15.0, 5.0), p(15.0, 0.0), 50, &mut raw);
        push_line(p(15.0, 0.0), p(10.0, 0.0), 50, &mut raw);
        push_line(p(10.0, 0.0), p(20.0, 0.0), 100, &mut raw);
        raw.push(p(20.0, 0.0));
        let out = simplify(&raw, 1.0);
        check_properties(&raw, &simplify_indices(&raw, 1.0), 1.0);
        assert!(
            out.iter().all(|q| q.y.abs() < 1e-9),
            "the loop's points are gone: {out:?}"
        );
        assert_eq!(out.first(), Some(&p(0.0, 0.0)));
        assert_eq!(out.last(), Some(&p(20.0, 0.0)));
        // 20 mm at ≥ 1 mm spacing, and no more than that.
        assert!(out.len() >= 11 && out.len() <= 21, "{}", out.len());
    }

    #[test]
    fn short_and_dense_inputs() {
        let a = Point::new(0.0, 0.0, 0.0);
        let b = Point::new(0.2, 0.0, 0.0);
        assert_eq!(simplify_indices(&[a], 1.0), vec![0]);
        assert_eq!(simplify_indices(&[a, b], 1.0), vec![0, 1]);
        // All within the threshold: only the ends are left.
        let raw: Vec<Point> = (0..10)
            .map(|i| Point::new(0.02 * i as f64, 0.0, 0.0))
            .collect();
        assert_eq!(simplify_indices(&raw, 1.0), vec![0, 9]);
    }
}
