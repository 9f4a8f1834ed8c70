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
    pub fn of(samples: &Samples) -> Stats {
        if samples.seen == 0 {
            return Stats::default();
        }
        let mut sorted = samples.kept.clone();
        sorted.sort_by(f64::total_cmp);
        Stats {
            count: samples.seen,
            total_s: samples.total,
            mean_s: samples.total / samples.seen as f64,
            median_s: quantile(&sorted, 0.5),
            p95_s: quantile(&sorted, 0.95),
            max_s: samples.max,
        }
    }
}

/// Most samples a `Samples` keeps.
const KEEP: usize = 4096;

/// A span's samples in bounded memory: a profiled run of a million steps would keep
/// a float per row per step (over 100 MB) to report a median. The count, the total
/// and the largest are exact; the median and the 95th percentile come from every
/// `stride`-th sample, the stride doubling (and every other kept sample dropped)
/// whenever `KEEP` are held, so they are exact up to `KEEP` samples and an even
/// subsample of the whole run after.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    kept: Vec<f64>,
    stride: u64,
    seen: u64,
    total: f64,
    max: f64,
}

impl Default for Samples {
    fn default() -> Samples {
        Samples {
            kept: Vec::new(),
            stride: 1,
            seen: 0,
            total: 0.0,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Samples {
    pub fn push(&mut self, s: f64) {
        if self.seen.is_multiple_of(self.stride) {
            if self.kept.len() == KEEP {
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                self.kept.push(s);
            }
        }
        self.seen += 1;
        self.total += s;
        self.max = self.max.max(s);
    }

    /// Samples pushed.
    pub fn len(&self) -> usize {
        self.seen as usize
    }

    pub fn is_empty(&self) -> bool {
        self.seen == 0
    }

    /// The samples kept, in the order pushed: all of them up to `KEEP`.
    pub fn kept(&self) -> &[f64] {
        &self.kept
    }

    pub fn total(&self) -> f64 {
        self.total
    }
}

impl FromIterator<f64> for Samples {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Samples {
        let mut samples = Samples::default();
        for s in iter {
            samples.push(s);
        }
        samples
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
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0].into_iter().collect());
        assert_eq!(s.count, 4);
        assert_eq!(s.total_s, 10.0);
        assert_eq!(s.mean_s, 2.5);
        assert_eq!(s.median_s, 2.5);
        assert!((s.p95_s - 3.85).abs() < 1e-12);
        assert_eq!(s.max_s, 4.0);
    }

    #[test]
    fn p95_of_a_hundred_ranks() {
        let samples: Samples = (1..=101).map(f64::from).collect();
        let s = Stats::of(&samples);
        assert_eq!(s.median_s, 51.0);
        assert_eq!(s.p95_s, 96.0);
    }

    #[test]
    fn empty_is_zero() {
        assert_eq!(Stats::of(&Samples::default()), Stats::default());
    }

    #[test]
    fn a_long_run_keeps_an_even_subsample_in_bounded_memory() {
        let n = 1_000_003u64;
        let samples: Samples = (0..n).map(|i| (i % 1000) as f64).collect();
        assert!(samples.kept().len() <= KEEP);
        assert!(samples.kept().len() > KEEP / 2);
        let s = Stats::of(&samples);
        assert_eq!(s.count, n);
        assert_eq!(s.max_s, 999.0);
        assert!((s.mean_s - 499.5).abs() < 0.01, "{}", s.mean_s);
        // A stride of a power of two over a period of 1000 visits every residue class
        // of 8 evenly: the quantiles are within a few ranks of the exact ones.
        assert!((s.median_s - 499.5).abs() < 10.0, "{}", s.median_s);
        assert!((s.p95_s - 949.0).abs() < 10.0, "{}", s.p95_s);
        let few: Samples = (0..100).map(f64::from).collect();
        assert_eq!(few.kept(), (0..100).map(f64::from).collect::<Vec<_>>());
    }
}
