//! Agreement between a simulated and a measured signal (PHYSICS.md, "Measurements
//! (validation)", eqs. 6-7) and the event times that SOURCE.md quotes for the
//! experiment (arrival of the front, first pressure peak).
//!
//! Every function takes the time base explicitly: the measured steps are uneven and a
//! simulation writes its gauges at its own times, so samples are matched by
//! [`interpolate`], never by index.

use std::ops::Range;

/// Resamples `(t_src, f_src)` at `t_dst` by linear interpolation. Outside the source
/// range the end values are held: a run that stops a little before the experiment (or
/// starts a little after t = 0) is then compared against its last (first) state rather
/// than against an extrapolated trend that could run away. An empty source gives NaN
/// everywhere, which the metrics propagate rather than hide.
///
/// `t_src` must increase; `t_dst` may be in any order.
///
/// # Panics
/// If `t_src` and `f_src` differ in length: that is a programming error, not bad data.
pub fn interpolate(t_src: &[f64], f_src: &[f64], t_dst: &[f64]) -> Vec<f64> {
    assert_eq!(
        t_src.len(),
        f_src.len(),
        "interpolate: time and signal lengths differ"
    );
    let n = t_src.len();
    t_dst
        .iter()
        .map(|&t| {
            if n == 0 {
                return f64::NAN;
            }
            let i = t_src.partition_point(|&s| s <= t);
            if i == 0 {
                f_src[0]
            } else if i == n {
                f_src[n - 1]
            } else {
                let (t0, t1) = (t_src[i - 1], t_src[i]);
                let (f0, f1) = (f_src[i - 1], f_src[i]);
                f0 + (f1 - f0) * (t - t0) / (t1 - t0)
            }
        })
        .collect()
}

/// The paper's amplitude factor A_F = sqrt(sum num^2 / sum exp^2) (eq. 6): 1 when the
/// simulated signal carries the measured energy, whatever its timing.
///
/// Returns NaN when `sum exp^2 = 0` (an all-zero or empty reference): the ratio has no
/// meaning there, and NaN keeps a degenerate comparison from passing as a good one.
///
/// # Panics
/// If the two slices differ in length; resample with [`interpolate`] first.
pub fn amplitude_factor(num: &[f64], exp: &[f64]) -> f64 {
    assert_eq!(num.len(), exp.len(), "amplitude_factor: lengths differ");
    let reference = sum_of_squares(exp);
    if reference == 0.0 {
        return f64::NAN;
    }
    (sum_of_squares(num) / reference).sqrt()
}

/// The paper's phase factor P_F = sqrt(sum (num - exp)^2 / sum exp^2) (eq. 7): 0 for a
/// perfect match. Unlike [`amplitude_factor`] it also punishes timing errors: a sine
/// shifted by phi scores sqrt(2 - 2 cos phi) although its amplitude is right.
///
/// Returns NaN when `sum exp^2 = 0`, for the same reason as [`amplitude_factor`].
///
/// # Panics
/// If the two slices differ in length; resample with [`interpolate`] first.
pub fn phase_factor(num: &[f64], exp: &[f64]) -> f64 {
    assert_eq!(num.len(), exp.len(), "phase_factor: lengths differ");
    let reference = sum_of_squares(exp);
    if reference == 0.0 {
        return f64::NAN;
    }
    let error: f64 = num.iter().zip(exp).map(|(a, b)| (a - b) * (a - b)).sum();
    (error / reference).sqrt()
}

/// The indices of the samples with `lo <= t <= hi`, so that metrics can be restricted
/// to a stretch of the record (the paper scores the first seconds, where the run and
/// the experiment can still agree). `t` must increase. Empty when `lo > hi` or no
/// sample falls inside.
pub fn window(t: &[f64], lo: f64, hi: f64) -> Range<usize> {
    let start = t.partition_point(|&s| s < lo);
    let end = t.partition_point(|&s| s <= hi).max(start);
    start..end
}

/// What a height probe reads before the water arrives. A dry probe is not at zero (the
/// SPHERIC probes read 0.2-0.5 mm), and a simulated probe may see a film of particles,
/// so the arrival is measured from this level rather than from 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DryLevel {
    /// The median of the first `n` samples: robust against single-sample noise, and
    /// right as long as those samples end before the front arrives.
    MedianOfFirst(usize),
    /// A level known beforehand.
    Baseline(f64),
}

/// The time at which the height `h` first exceeds the dry level by `rise` (SOURCE.md
/// uses 5 mm), interpolated linearly between the two samples that bracket the
/// crossing so the result is not quantised to the 1 ms sampling. `None` when it never
/// rises that far, or the dry level cannot be formed (no samples, or all NaN). If the
/// first sample is already above the level, that sample's time is returned: the
/// crossing happened before the record began.
///
/// # Panics
/// If `t` and `h` differ in length.
pub fn arrival_time(t: &[f64], h: &[f64], dry_level: DryLevel, rise: f64) -> Option<f64> {
    assert_eq!(t.len(), h.len(), "arrival_time: lengths differ");
    let dry = match dry_level {
        DryLevel::Baseline(level) => level,
        DryLevel::MedianOfFirst(n) => median(&h[..n.min(h.len())])?,
    };
    let level = dry + rise;
    let i = h.iter().position(|&v| v > level)?;
    if i == 0 {
        return Some(t[0]);
    }
    let (t0, t1, h0, h1) = (t[i - 1], t[i], h[i - 1], h[i]);
    if h0.is_nan() {
        return Some(t1);
    }
    Some(t0 + (t1 - t0) * (level - h0) / (h1 - h0))
}

/// The first peak of an impact: once `p` first exceeds `threshold`, the time and value
/// of its maximum over the next `window_s` seconds (from that first crossing, both
/// ends included). A window keeps the later, slower loading (the sloshing plateau, the
/// second impact) from being mistaken for the impact peak. `None` when `p` never
/// exceeds `threshold`; NaN samples are ignored.
///
/// # Panics
/// If `t` and `p` differ in length.
pub fn first_peak(t: &[f64], p: &[f64], threshold: f64, window_s: f64) -> Option<(f64, f64)> {
    assert_eq!(t.len(), p.len(), "first_peak: lengths differ");
    let start = p.iter().position(|&v| v > threshold)?;
    let end = t[start] + window_s;
    let mut best = (t[start], p[start]);
    for (&ti, &pi) in t.iter().zip(p).skip(start + 1) {
        if ti > end {
            break;
        }
        if pi > best.1 {
            best = (ti, pi);
        }
    }
    Some(best)
}

fn sum_of_squares(values: &[f64]) -> f64 {
    values.iter().map(|v| v * v).sum()
}

fn median(values: &[f64]) -> Option<f64> {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| !v.is_nan()).collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let mid = sorted.len() / 2;
    Some(if sorted.len().is_multiple_of(2) {
        0.5 * (sorted[mid - 1] + sorted[mid])
    } else {
        sorted[mid]
    })
}

#[cfg(test)]
mod tests {
    use crate::score::{
        DryLevel, amplitude_factor, arrival_time, first_peak, interpolate, phase_factor, window,
    };
    use std::f64::consts::TAU;

    fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()
    }

    /// Whole periods sampled without the duplicated end point, so that sums of sin^2
    /// and of sin*cos are exact up to rounding.
    fn sine(n: usize, periods: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| (TAU * periods * i as f64 / n as f64 + phase).sin())
            .collect()
    }

    #[test]
    fn identical_signals_are_perfect() {
        let f = sine(1000, 3.0, 0.3);
        assert!((amplitude_factor(&f, &f) - 1.0).abs() < 1e-12);
        assert_eq!(phase_factor(&f, &f), 0.0);
    }

    #[test]
    fn scaled_sine() {
        let exp = sine(1000, 2.0, 0.0);
        for k in [0.0, 0.5, 1.0, 1.7, 3.0] {
            let num: Vec<f64> = exp.iter().map(|v| k * v).collect();
            assert!((amplitude_factor(&num, &exp) - k).abs() < 1e-9, "k = {k}");
            assert!((phase_factor(&num, &exp) - (k - 1.0).abs()).abs() < 1e-9);
        }
    }

    #[test]
    fn phase_shifted_sine() {
        let exp = sine(10_000, 5.0, 0.0);
        for phi in [0.1, 0.5, 1.0, std::f64::consts::PI, 4.0] {
            let num = sine(10_000, 5.0, phi);
            assert!(
                (amplitude_factor(&num, &exp) - 1.0).abs() < 1e-6,
                "phi {phi}"
            );
            let expected = (2.0 - 2.0 * phi.cos()).sqrt();
            assert!(
                (phase_factor(&num, &exp) - expected).abs() < 1e-6,
                "phi {phi}"
            );
        }
    }

    #[test]
    fn zero_reference_is_nan() {
        let zero = [0.0; 4];
        let num = [1.0, 2.0, 3.0, 4.0];
        assert!(amplitude_factor(&num, &zero).is_nan());
        assert!(phase_factor(&num, &zero).is_nan());
        assert!(amplitude_factor(&[], &[]).is_nan());
    }

    #[test]
    fn interpolation_is_exact_on_a_line() {
        let t_src = [0.0, 0.3, 0.35, 1.0, 2.5];
        let f_src: Vec<f64> = t_src.iter().map(|t| 2.0 * t - 1.0).collect();
        let t_dst = linspace(0.0, 2.5, 101);
        for (t, f) in t_dst.iter().zip(interpolate(&t_src, &f_src, &t_dst)) {
            assert!((f - (2.0 * t - 1.0)).abs() < 1e-12, "t = {t}");
        }
        assert_eq!(
            interpolate(&t_src, &f_src, &[-1.0, 2.5, 9.0]),
            vec![-1.0, 4.0, 4.0]
        );
        assert!(interpolate(&[], &[], &[0.0])[0].is_nan());
    }

    #[test]
    fn window_selects_closed_interval() {
        let t = [0.0, 0.1, 0.2, 0.3, 0.4];
        assert_eq!(window(&t, 0.1, 0.3), 1..4);
        assert_eq!(window(&t, 0.05, 0.25), 1..3);
        assert_eq!(window(&t, -1.0, 9.0), 0..5);
        assert!(window(&t, 0.3, 0.1).is_empty());
        assert!(window(&t, 5.0, 6.0).is_empty());
    }

    #[test]
    fn arrival_of_a_ramp() {
        // Dry at 0.4 mm until 0.2 s, then rising at 0.1 m/s: 5 mm over dry at 0.25 s.
        let t = linspace(0.0, 1.0, 101);
        let h: Vec<f64> = t
            .iter()
            .map(|&t| 0.0004 + 0.1 * (t - 0.2).max(0.0))
            .collect();
        let got = arrival_time(&t, &h, DryLevel::MedianOfFirst(10), 0.005).unwrap();
        assert!((got - 0.25).abs() < 1e-9, "{got}");
        let got = arrival_time(&t, &h, DryLevel::Baseline(0.0), 0.005).unwrap();
        assert!((got - 0.246).abs() < 1e-9, "{got}");
        assert_eq!(arrival_time(&t, &h, DryLevel::Baseline(0.0), 1.0), None);
        assert_eq!(
            arrival_time(&[], &[], DryLevel::MedianOfFirst(10), 0.005),
            None
        );
    }

    #[test]
    fn first_peak_of_a_pulse() {
        // A Gaussian pulse of 10 at 0.4 s, then a taller, later one at 2 s that the
        // window must leave out.
        let t = linspace(0.0, 3.0, 3001);
        let p: Vec<f64> = t
            .iter()
            .map(|&t| {
                10.0 * (-((t - 0.4) / 0.01f64).powi(2)).exp()
                    + 20.0 * (-((t - 2.0) / 0.05f64).powi(2)).exp()
            })
            .collect();
        let (tp, vp) = first_peak(&t, &p, 1.0, 0.1).unwrap();
        assert!((tp - 0.4).abs() < 1e-9, "{tp}");
        assert!((vp - 10.0).abs() < 1e-9, "{vp}");
        let (tp, vp) = first_peak(&t, &p, 1.0, 5.0).unwrap();
        assert!((tp - 2.0).abs() < 1e-9 && (vp - 20.0).abs() < 1e-9);
        assert_eq!(first_peak(&t, &p, 50.0, 0.1), None);
    }
}
