//! The tick's tail by what the servo's cache did: the ticks sorted by their time, cut
//! into bands (the fastest half, to p90, to p99, the slowest 1%), each band's mean time
//! and its mean count per tick of each kind of cache answer, so that a slow p99 shows
//! whether it is refills, subtree walks, whole-tree sweeps or their number.

use crate::geometry::query::NearStats;

/// What a tick's counts hold, in order.
pub const KINDS: [&str; 5] = ["refills", "scanned", "subtrees", "tree", "touched"];

/// The bands: name and the fraction of the sorted ticks where each ends.
const BANDS: [(&str, f64); 4] = [
    ("p0_50", 0.5),
    ("p50_90", 0.9),
    ("p90_99", 0.99),
    ("p99_100", 1.0),
];

/// One band of the tail.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TailBand {
    pub name: &'static str,
    pub ticks: usize,
    pub mean_us: f64,
    /// Mean count per tick of each of [`KINDS`].
    pub per_tick: [f64; 5],
}

/// The counts one tick added, `after` less `before`.
pub fn delta(before: &NearStats, after: &NearStats) -> [u32; 5] {
    let d = |a: u64, b: u64| u32::try_from(b.saturating_sub(a)).unwrap_or(u32::MAX);
    [
        d(before.refills, after.refills),
        d(before.scanned, after.scanned),
        d(before.subtrees, after.subtrees),
        d(before.tree, after.tree),
        d(before.touched, after.touched),
    ]
}

/// The bands of ticks timed `ns` (nanoseconds) with counts `counts` (one per tick, the
/// same order). Empty for no ticks.
pub fn bands(ns: &[u64], counts: &[[u32; 5]]) -> Vec<TailBand> {
    let n = ns.len().min(counts.len());
    if n == 0 {
        return Vec::new();
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (ns[i], i));
    let mut out = Vec::with_capacity(BANDS.len());
    let mut lo = 0;
    for (name, end) in BANDS {
        let hi = ((n as f64 * end).round() as usize).clamp(lo, n);
        let sel = &order[lo..hi];
        let m = sel.len().max(1) as f64;
        let mut per_tick = [0.0; 5];
        for (k, p) in per_tick.iter_mut().enumerate() {
            *p = sel.iter().map(|&i| f64::from(counts[i][k])).sum::<f64>() / m;
        }
        out.push(TailBand {
            name,
            ticks: sel.len(),
            mean_us: sel.iter().map(|&i| ns[i] as f64).sum::<f64>() / m / 1000.0,
            per_tick,
        });
        lo = hi;
    }
    out
}

/// `{"p0_50": {"ticks": .., "mean_us": .., "refills": .., ...}, ...}`.
pub fn to_json(bands: &[TailBand]) -> String {
    let band = |b: &TailBand| {
        let kinds: Vec<String> = KINDS
            .iter()
            .zip(b.per_tick)
            .map(|(k, v)| format!("\"{k}\": {v:.3}"))
            .collect();
        format!(
            "\"{}\": {{\"ticks\": {}, \"mean_us\": {:.3}, {}}}",
            b.name,
            b.ticks,
            b.mean_us,
            kinds.join(", ")
        )
    };
    let all: Vec<String> = bands.iter().map(band).collect();
    format!("{{{}}}", all.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_cut_the_sorted_ticks_and_average_their_counts() {
        // 200 ticks: the slowest two each did a whole-tree sweep, the rest one scan.
        let ns: Vec<u64> = (0..200u64).map(|i| 1000 + 10 * ((i * 37) % 200)).collect();
        let counts: Vec<[u32; 5]> = ns
            .iter()
            .map(|&t| {
                if t >= 1000 + 10 * 198 {
                    [0, 0, 0, 1, 0]
                } else {
                    [0, 1, 0, 0, 0]
                }
            })
            .collect();
        let b = bands(&ns, &counts);
        let names: Vec<_> = b.iter().map(|b| b.name).collect();
        assert_eq!(names, ["p0_50", "p50_90", "p90_99", "p99_100"]);
        assert_eq!(
            b.iter().map(|b| b.ticks).collect::<Vec<_>>(),
            [100, 80, 18, 2]
        );
        assert!(b.windows(2).all(|w| w[0].mean_us < w[1].mean_us));
        assert_eq!(b[3].per_tick, [0.0, 0.0, 0.0, 1.0, 0.0]);
        assert_eq!(b[2].per_tick, [0.0, 1.0, 0.0, 0.0, 0.0]);
        // The slowest two: 1000 + 10·198 and 10·199 ns.
        assert!((b[3].mean_us - 2.985).abs() < 1e-9, "{}", b[3].mean_us);
        let json = to_json(&b);
        assert!(json.starts_with("{\"p0_50\": {\"ticks\": 100, \"mean_us\": "));
        assert!(json.contains("\"p99_100\": {\"ticks\": 2, \"mean_us\": 2.985, \"refills\": 0.000, \"scanned\": 0.000, \"subtrees\": 0.000, \"tree\": 1.000, \"touched\": 0.000}}"), "{json}");
        assert!(bands(&[], &[]).is_empty());
    }
}
