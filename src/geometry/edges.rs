//! Counting a mesh's open and non-manifold edges for the loaders: each triangle's three
//! edges bucketed by their lower vertex (a counting sort, linear in the edges), then each
//! vertex's few higher neighbours sorted and counted; two threads share the vertices of
//! a big mesh.

use super::parallel::{join, two_cores};

/// From this many edges, the buckets are counted on two threads.
const PARALLEL_EDGES_MIN: usize = 600_000;

/// Number of edges used by exactly one triangle and by more than two, over all `groups`
/// of triangles of a mesh of `vertices` vertices (every index below it, as the mesh
/// builder guarantees).
pub(super) fn count_edges(groups: &[&[[u32; 3]]], vertices: usize) -> (usize, usize) {
    count_edges_with(groups, vertices, PARALLEL_EDGES_MIN)
}

fn count_edges_with(
    groups: &[&[[u32; 3]]],
    vertices: usize,
    parallel_min: usize,
) -> (usize, usize) {
    let edges = || {
        groups
            .iter()
            .flat_map(|g| g.iter())
            .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
            .map(|(p, q)| if p < q { (p, q) } else { (q, p) })
    };
    // Bucket v, the higher ends of the edges whose lower end is v, is
    // `higher[start[v]..start[v + 1]]`: counted, summed to the buckets' ends, then filled
    // from each end down, which leaves `start[v]` at the bucket's beginning.
    let mut start = vec![0usize; vertices + 1];
    for (lo, _) in edges() {
        start[lo as usize] += 1;
    }
    let mut sum = 0;
    for s in start.iter_mut() {
        sum += *s;
        *s = sum;
    }
    let mut higher = vec![0u32; sum];
    for (lo, hi) in edges() {
        let k = &mut start[lo as usize];
        *k -= 1;
        higher[*k] = hi;
    }
    // Vertices `[from, to)`, whose buckets `part` holds (from `start[from]` on).
    let tally = |from: usize, to: usize, part: &mut [u32]| {
        let (mut boundary, mut non_manifold) = (0, 0);
        let base = start[from];
        for v in from..to {
            let bucket = &mut part[start[v] - base..start[v + 1] - base];
            bucket.sort_unstable();
            for run in bucket.chunk_by(|a, b| a == b) {
                match run.len() {
                    1 => boundary += 1,
                    2 => {}
                    _ => non_manifold += 1,
                }
            }
        }
        (boundary, non_manifold)
    };
    if higher.len() >= parallel_min.max(1) && two_cores() {
        let mid = vertices / 2;
        let (front, back) = higher.split_at_mut(start[mid]);
        let ((b0, n0), (b1, n1)) =
            join(true, || tally(0, mid, front), || tally(mid, vertices, back));
        (b0 + b1, n0 + n1)
    } else {
        tally(0, vertices, &mut higher)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: every edge as a sorted pair, all sorted, runs counted.
    fn by_sorting(groups: &[&[[u32; 3]]]) -> (usize, usize) {
        let mut all: Vec<(u32, u32)> = groups
            .iter()
            .flat_map(|g| g.iter())
            .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
            .map(|(p, q)| (p.min(q), p.max(q)))
            .collect();
        all.sort_unstable();
        let runs = all.chunk_by(|a, b| a == b);
        runs.fold((0, 0), |(b, n), r| match r.len() {
            1 => (b + 1, n),
            2 => (b, n),
            _ => (b, n + 1),
        })
    }

    #[test]
    fn bucket_counts_match_sorting_on_one_and_two_threads() {
        // Pseudo-random triangles over few vertices (repeats, triple edges) and a closed
        // tetrahedron with an extra fin (one non-manifold edge, two open ones).
        let mut x = 12345u64;
        let mut rnd = |n: u32| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 33) % u64::from(n)) as u32
        };
        let random: Vec<[u32; 3]> = (0..3000)
            .map(|_| [rnd(300), rnd(300), rnd(300)])
            .filter(|[a, b, c]| a != b && b != c && c != a)
            .collect();
        let tet = [[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0], [0, 1, 4]];
        for (groups, vertices) in [
            (vec![&random[..100], &random[100..]], 300),
            (vec![&tet[..]], 5),
            (vec![&tet[..0]], 0),
        ] {
            let want = by_sorting(&groups);
            for parallel_min in [1, usize::MAX] {
                assert_eq!(count_edges_with(&groups, vertices, parallel_min), want);
            }
        }
        assert_eq!(count_edges(&[&tet], 5), (2, 1));
        assert!(by_sorting(&[&random]).1 > 10);
    }
}
