//! The published errors a validation is read against: Crespo et al. 2011, Table 1
//! (water heights H1-H3 at three resolutions) and Table 2 (pressures P1-P2 at 1M).

/// One resolution of Table 1: (A_F, P_F) of H1, H2 and H3.
pub struct PaperRow {
    pub label: &'static str,
    /// The nominal particle count the row is named after.
    pub particles: f64,
    pub heights: [(f64, f64); 3],
}

pub const TABLE_1: [PaperRow; 3] = [
    PaperRow {
        label: "10k",
        particles: 1e4,
        heights: [(1.71, 1.49), (1.71, 1.51), (1.46, 1.17)],
    },
    PaperRow {
        label: "100k",
        particles: 1e5,
        heights: [(1.27, 1.04), (1.28, 1.07), (1.18, 0.88)],
    },
    PaperRow {
        label: "1M",
        particles: 1e6,
        heights: [(1.04, 0.80), (1.02, 0.81), (1.00, 0.68)],
    },
];

/// Table 2, 1M particles: (gauge, A_F, P_F).
pub const TABLE_2_1M: [(&str, f64, f64); 2] = [("P1", 1.07, 0.46), ("P2", 1.04, 0.56)];

impl PaperRow {
    /// Mean |A_F - 1| and mean P_F over H1-H3, as the summary figure reads a run.
    pub fn mean_errors(&self) -> (f64, f64) {
        mean_errors(self.heights.iter().copied())
    }
}

/// Mean |A_F - 1| and mean P_F of Table 2's pressures.
pub fn pressure_mean_errors() -> (f64, f64) {
    mean_errors(TABLE_2_1M.iter().map(|&(_, a, p)| (a, p)))
}

/// Mean |A_F - 1| and mean P_F of (A_F, P_F) pairs; NaN for none.
pub fn mean_errors(pairs: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    let (mut a, mut p, mut n) = (0.0, 0.0, 0.0);
    for (af, pf) in pairs {
        a += (af - 1.0).abs();
        p += pf;
        n += 1.0;
    }
    (a / n, p / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_of_the_published_rows() {
        let (a, p) = TABLE_1[1].mean_errors();
        assert!((a - 0.73 / 3.0).abs() < 1e-12, "{a}");
        assert!((p - 2.99 / 3.0).abs() < 1e-12, "{p}");
        let (a, p) = pressure_mean_errors();
        assert!((a - 0.055).abs() < 1e-12 && (p - 0.51).abs() < 1e-12);
        assert!(mean_errors(std::iter::empty()).0.is_nan());
    }
}
