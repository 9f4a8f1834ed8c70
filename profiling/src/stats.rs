use serde::{Deserialize, Serialize};

/// Summary statistics of a span's time per step, seconds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Steps (or, outside steps, runs) with a sample.
    pub count: u64,
    pub total_s: f64,
    pub mean_s: f64,
    pub median_s: f64,
    pub p95_s: f64,
    pub max_s: f64,
}

impl Stats {
    pub fn of(samples: &[f64]) -> Stats {
        if samples.is_empty() {
            return Stats::default();
        }
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let total: f64 = sorted.iter().sum();
        Stats {
            count: sorted.len() as u64,
            total_s: total,
            mean_s: total / sorted.len() as f64,
            median_s: quantile(&sorted, 0.5),
            p95_s: quantile(&sorted, 0.95),
            max_s: sorted[sorted.len() - 1],
        }
    }
}

/// The `q` quantile of sorted samples, linearly interpolated between closest ranks
/// (NumPy's default), so a median of an even count is the mean of the middle two.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_quantiles() {
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(s.count, 4);
        assert_eq!(s.total_s, 10.0);
        assert_eq!(s.mean_s, 2.5);
        assert_eq!(s.median_s, 2.5);
        assert!((s.p95_s - 3.85).abs() < 1e-12);
        assert_eq!(s.max_s, 4.0);
    }

    #[test]
    fn p95_of_a_hundred_ranks() {
        let samples: Vec<f64> = (1..=101).map(f64::from).collect();
        let s = Stats::of(&samples);
        assert_eq!(s.median_s, 51.0);
        assert_eq!(s.p95_s, 96.0);
    }

    #[test]
    fn empty_is_zero() {
        assert_eq!(Stats::of(&[]), Stats::default());
    }
}
