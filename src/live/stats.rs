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
}
