//! Tick timing: every tick's latency and period kept, percentiles at the end.
//!
//! A drive of an hour is 36 000 ticks, so every sample is kept (two `f32` per
//! tick) and the percentiles are exact, not a histogram's bucket bounds.

use serde::Serialize;

/// Percentiles of one timing series, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Percentiles {
    pub count: usize,
    pub p50_ms: f64,
    pub p90_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
}

/// The samples of one series.
#[derive(Debug, Clone, Default)]
pub struct Series {
    samples_ms: Vec<f32>,
}

impl Series {
    pub fn push(&mut self, ms: f64) {
        if ms.is_finite() {
            self.samples_ms.push(ms as f32);
        }
    }

    pub fn len(&self) -> usize {
        self.samples_ms.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples_ms.is_empty()
    }

    /// Nearest-rank percentiles; `None` with no sample.
    pub fn percentiles(&self) -> Option<Percentiles> {
        if self.samples_ms.is_empty() {
            return None;
        }
        let mut s = self.samples_ms.clone();
        s.sort_by(f32::total_cmp);
        let rank = |p: f64| {
            let n = s.len();
            let k = ((p / 100.0) * n as f64).ceil() as usize;
            f64::from(s[k.clamp(1, n) - 1])
        };
        Some(Percentiles {
            count: s.len(),
            p50_ms: rank(50.0),
            p90_ms: rank(90.0),
            p99_ms: rank(99.0),
            max_ms: f64::from(s[s.len() - 1]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_one_to_a_hundred() {
        let mut s = Series::default();
        for i in (1..=100).rev() {
            s.push(f64::from(i));
        }
        s.push(f64::NAN);
        let p = s.percentiles().expect("samples");
        assert_eq!(p.count, 100);
        assert_eq!(p.p50_ms, 50.0);
        assert_eq!(p.p90_ms, 90.0);
        assert_eq!(p.p99_ms, 99.0);
        assert_eq!(p.max_ms, 100.0);
        assert!(Series::default().percentiles().is_none());
    }
}
