//! Period and tick-time statistics, recorded on the servo thread without allocation:
//! fixed 1 µs histograms up to [`HISTOGRAM_US`] plus an exact maximum.

use serde::Serialize;

/// Histogram range, µs; longer durations count in the last bin (the maximum stays exact).
pub const HISTOGRAM_US: usize = 20_000;

/// A duration histogram in whole microseconds.
#[derive(Clone, Debug)]
pub struct Histogram {
    bins: Vec<u32>,
    count: u64,
    max_us: f64,
    sum_us: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Histogram::new()
    }
}

/// p50, p99 and maximum, µs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub max: f64,
}

impl Histogram {
    /// Allocates the bins (do this before the loop starts).
    pub fn new() -> Histogram {
        Histogram {
            bins: vec![0; HISTOGRAM_US + 1],
            count: 0,
            max_us: 0.0,
            sum_us: 0.0,
        }
    }

    /// Records one duration, µs.
    pub fn record(&mut self, us: f64) {
        if !us.is_finite() || us < 0.0 {
            return;
        }
        let bin = (us.round() as usize).min(HISTOGRAM_US);
        self.bins[bin] += 1;
        self.count += 1;
        self.sum_us += us;
        if us > self.max_us {
            self.max_us = us;
        }
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.sum_us / self.count as f64
        }
    }

    /// The smallest bin value at or below which a fraction `q` of the samples lie, µs.
    pub fn quantile(&self, q: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (us, &n) in self.bins.iter().enumerate() {
            seen += n as u64;
            if seen >= rank {
                return (us as f64).min(self.max_us);
            }
        }
        self.max_us
    }

    pub fn percentiles(&self) -> Percentiles {
        Percentiles {
            p50: self.quantile(0.5),
            p99: self.quantile(0.99),
            max: self.max_us,
        }
    }
}

/// Everything the servo loop measures about its own timing.
#[derive(Clone, Debug, Default)]
pub struct TimingStats {
    /// Start-to-start time of consecutive ticks.
    pub period: Histogram,
    /// Time from a tick's start to its force being sent.
    pub tick: Histogram,
    /// Ticks whose period or work exceeded the overrun limit.
    pub overruns: u64,
    /// Ticks that started after their deadline plus one period (the loop re-based).
    pub rebased: u64,
}

impl TimingStats {
    pub fn new() -> TimingStats {
        TimingStats {
            period: Histogram::new(),
            tick: Histogram::new(),
            overruns: 0,
            rebased: 0,
        }
    }
}

/// How many of the largest durations a [`RecentWindow`] keeps: its p99 is exact up to
/// `100 · (TOP_K − 1)` samples per window (a 1 kHz loop makes about 1000 a second).
pub const TOP_K: usize = 32;

/// The `TOP_K` largest values seen, largest first (a fixed array: no allocation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TopK {
    values: [f64; TOP_K],
    len: usize,
}

impl Default for TopK {
    fn default() -> Self {
        TopK {
            values: [0.0; TOP_K],
            len: 0,
        }
    }
}

impl TopK {
    /// Keeps `x` if it is among the largest so far.
    pub fn insert(&mut self, x: f64) {
        if !x.is_finite() {
            return;
        }
        if self.len < TOP_K {
            self.len += 1;
        } else if x <= self.values[TOP_K - 1] {
            return;
        }
        // Insertion from the end: shift the smaller values down one place.
        let mut i = self.len - 1;
        while i > 0 && self.values[i - 1] < x {
            self.values[i] = self.values[i - 1];
            i -= 1;
        }
        self.values[i] = x;
    }

    /// The `q` quantile of `count` samples of which these are the largest (the
    /// nearest-rank definition [`Histogram::quantile`] uses); when the rank falls below the
    /// values kept, the smallest kept value (an upper bound). 0 with no samples.
    pub fn quantile(&self, q: f64, count: u64) -> f64 {
        if self.len == 0 || count == 0 {
            return 0.0;
        }
        let rank = ((q.clamp(0.0, 1.0) * count as f64).ceil() as u64).max(1);
        // 1-based position counted from the largest.
        let from_top = (count - rank.min(count)) as usize;
        self.values[from_top.min(self.len - 1)]
    }

    pub fn max(&self) -> f64 {
        if self.len == 0 {
            0.0
        } else {
            self.values[0]
        }
    }
}

/// The servo's timing over its last completed window (about a second), for a status bar:
/// `Copy`, carried in every snapshot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WindowSummary {
    /// Periods measured in the window.
    pub count: u64,
    /// The window's length, s.
    pub seconds: f64,
    /// Ticks per second over the window.
    pub rate_hz: f64,
    pub period_mean_us: f64,
    pub period_p99_us: f64,
    pub period_max_us: f64,
    pub tick_p99_us: f64,
    pub tick_max_us: f64,
    /// Ticks over the overrun limit in the window.
    pub overruns: u64,
}

/// Accumulates one window of periods and tick times on the servo thread (no allocation)
/// and closes it every `length_s`.
#[derive(Clone, Copy, Debug, Default)]
pub struct RecentWindow {
    pub length_s: f64,
    start: Option<f64>,
    count: u64,
    ticks: u64,
    period_sum: f64,
    period: TopK,
    tick: TopK,
    overruns: u64,
}

impl RecentWindow {
    pub fn new(length_s: f64) -> RecentWindow {
        RecentWindow {
            length_s,
            ..Default::default()
        }
    }

    /// Records one tick at `now` (s): its start-to-start period (none for the first tick)
    /// and its work, µs. Returns the summary of the window this tick closed, if any.
    pub fn record(
        &mut self,
        now: f64,
        period_us: Option<f64>,
        tick_us: f64,
        overrun: bool,
    ) -> Option<WindowSummary> {
        let start = *self.start.get_or_insert(now);
        if let Some(p) = period_us.filter(|p| p.is_finite() && *p >= 0.0) {
            self.count += 1;
            self.period_sum += p;
            self.period.insert(p);
        }
        self.ticks += 1;
        self.tick.insert(tick_us);
        self.overruns += u64::from(overrun);
        let seconds = now - start;
        if seconds < self.length_s || self.count == 0 {
            return None;
        }
        let summary = WindowSummary {
            count: self.count,
            seconds,
            rate_hz: if seconds > 0.0 {
                self.count as f64 / seconds
            } else {
                0.0
            },
            period_mean_us: self.period_sum / self.count as f64,
            period_p99_us: self.period.quantile(0.99, self.count),
            period_max_us: self.period.max(),
            tick_p99_us: self.tick.quantile(0.99, self.ticks),
            tick_max_us: self.tick.max(),
            overruns: self.overruns,
        };
        *self = RecentWindow {
            start: Some(now),
            ..RecentWindow::new(self.length_s)
        };
        Some(summary)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_a_sorted_reference() {
        let mut h = Histogram::new();
        let mut v: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 1000) as f64 * 1.5 + 900.0)
            .collect();
        for &x in &v {
            h.record(x);
        }
        h.record(50_000.0);
        v.push(50_000.0);
        v.sort_by(f64::total_cmp);
        for q in [0.5, 0.9, 0.99] {
            let rank = (q * v.len() as f64).ceil() as usize - 1;
            let exact = v[rank];
            assert!(
                (h.quantile(q) - exact).abs() <= 0.5,
                "q{q}: {} vs {exact}",
                h.quantile(q)
            );
        }
        assert_eq!(h.percentiles().max, 50_000.0);
        assert_eq!(h.count(), 1001);
    }

    #[test]
    fn top_k_quantiles_match_a_sorted_reference() {
        for n in [1usize, 5, 31, 32, 100, 1000, 2500] {
            let mut v: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1009) as f64 + 0.25).collect();
            let mut top = TopK::default();
            for &x in &v {
                top.insert(x);
            }
            v.sort_by(f64::total_cmp);
            for q in [0.5, 0.9, 0.99, 1.0] {
                let rank = ((q * n as f64).ceil() as usize).max(1);
                let exact = v[rank - 1];
                let got = top.quantile(q, n as u64);
                if n - rank < TOP_K {
                    assert_eq!(got, exact, "n {n} q {q}");
                } else {
                    assert!(
                        got >= exact,
                        "n {n} q {q}: {got} is not an upper bound of {exact}"
                    );
                }
            }
            assert_eq!(top.max(), *v.last().unwrap());
        }
    }

    #[test]
    fn a_window_closes_after_its_length_with_its_own_rate_and_p99() {
        let mut w = RecentWindow::new(1.0);
        let mut closed = Vec::new();
        // 2.5 s of 1 ms periods with every 100th one 3 ms and one 9 ms in the second window
        let mut t = 0.0;
        for k in 0..2300u64 {
            let p = if k == 1500 {
                9000.0
            } else if k % 100 == 50 {
                3000.0
            } else {
                1000.0
            };
            t += p * 1e-6;
            if let Some(s) = w.record(t, (k > 0).then_some(p), 40.0 + (k % 10) as f64, p > 2000.0) {
                closed.push(s);
            }
        }
        assert_eq!(closed.len(), 2, "{closed:?}");
        for s in &closed {
            assert!((s.rate_hz - s.count as f64 / s.seconds).abs() < 1e-9);
            assert!(s.seconds >= 1.0 && s.seconds < 1.01, "{s:?}");
            // ~1% of the periods are 3 ms: p99 sits on 1 or 3 ms, the mean a bit over 1 ms
            assert!(
                s.period_p99_us == 3000.0 || s.period_p99_us == 1000.0,
                "{s:?}"
            );
            assert!(
                s.period_mean_us > 1000.0 && s.period_mean_us < 1100.0,
                "{s:?}"
            );
            assert_eq!(s.tick_max_us, 49.0);
        }
        assert_eq!(closed[0].period_max_us, 3000.0);
        assert_eq!(closed[1].period_max_us, 9000.0);
        assert!(closed[1].overruns >= 9, "{:?}", closed[1]);
    }
}
