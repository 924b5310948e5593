//! Per-call timings: count, median, 99th percentile and maximum in microseconds.

use std::time::Instant;

/// Count, median, p99 and maximum of a set of per-call times, µs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    pub n: usize,
    pub median_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl Timing {
    /// Summarises per-call times in nanoseconds (empty: all zero).
    pub fn from_nanos(mut ns: Vec<u64>) -> Timing {
        if ns.is_empty() {
            return Timing::default();
        }
        ns.sort_unstable();
        let at = |q: f64| ns[((ns.len() - 1) as f64 * q).round() as usize] as f64 / 1000.0;
        Timing {
            n: ns.len(),
            median_us: at(0.5),
            p99_us: at(0.99),
            max_us: at(1.0),
        }
    }

    /// `{"n": .., "median_us": .., "p99_us": .., "max_us": ..}`.
    pub fn to_json(&self) -> String {
        format!(
            "{{\"n\": {}, \"median_us\": {:.3}, \"p99_us\": {:.3}, \"max_us\": {:.3}}}",
            self.n, self.median_us, self.p99_us, self.max_us
        )
    }
}

/// Calls `f` once per item, timing each call on its own; returns the timing and the sum of
/// what `f` returned (kept so the work cannot be optimised away).
pub fn time_each<T, R: Into<f64>>(items: &[T], mut f: impl FnMut(&T) -> R) -> (Timing, f64) {
    let mut sum = 0.0;
    let ns = time_each_nanos(items, |it| sum += f(it).into());
    (Timing::from_nanos(ns), sum)
}

/// Calls `f` once per item and returns each call's time, ns (what `f` returns goes
/// through `black_box`, so the work cannot be optimised away).
pub fn time_each_nanos<T, R>(items: &[T], mut f: impl FnMut(&T) -> R) -> Vec<u64> {
    let mut ns = Vec::with_capacity(items.len());
    for it in items {
        let t0 = Instant::now();
        std::hint::black_box(f(it));
        ns.push(t0.elapsed().as_nanos() as u64);
    }
    ns
}

/// Peak resident set size of this process, MB (`VmHWM` in /proc/self/status), where the
/// system reports it.
pub fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_p99_of_a_known_set() {
        let t = Timing::from_nanos((1..=1000).rev().map(|i| i * 1000).collect());
        assert_eq!(t.n, 1000);
        assert!((t.median_us - 500.0).abs() <= 1.0, "{t:?}");
        assert!((t.p99_us - 990.0).abs() <= 1.0, "{t:?}");
        assert!((t.max_us - 1000.0).abs() <= 1e-9, "{t:?}");
        assert_eq!(Timing::from_nanos(Vec::new()), Timing::default());
        assert!(t.to_json().starts_with("{\"n\": 1000, \"median_us\": "));
    }
}
