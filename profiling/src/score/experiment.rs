//! The measured SPHERIC Test 2 signals (Kleefsman et al. 2005), read from the text
//! export that AQUAgpusph ships (`scenes/data/spheric_test2/`).

use std::path::{Path, PathBuf};

/// Numbers on every data row: time, P1-P8, then four heights.
const COLUMNS: usize = 13;

/// Signal names for columns 1-12, by physical meaning. The file's header labels
/// columns 9 and 11 "H1" and "H3" the wrong way round; SOURCE.md gives the four
/// checks (arrival order, the reservoir depth, Kleefsman's plots, both codes that ship
/// the file) that pin this order.
const SIGNAL_NAMES: [&str; COLUMNS - 1] = [
    "P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8", "H3", "H2", "H1", "H4",
];

/// A measured run: one shared, strictly increasing time base and named signals on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Seconds since the gate was released. The steps are uneven (0.98-1.01 ms in the
    /// SPHERIC file), so nothing may assume a fixed dt.
    pub time: Vec<f64>,
    /// `(name, samples)` pairs, each as long as `time`: pressures in Pa (gauge), heights
    /// in m.
    pub signals: Vec<(String, Vec<f64>)>,
}

/// Why an experiment could not be read: always says which file and, for bad content,
/// which line, so a corrupted download is found without a debugger.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    #[error("cannot read {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}, line {line}: {reason}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    #[error("{}: no data rows", path.display())]
    Empty { path: PathBuf },
}

impl Experiment {
    /// Reads the whitespace-separated SPHERIC Test 2 file. The first non-blank line is
    /// taken as the header when it does not start with a number: its units in
    /// parentheses make it split into 26 tokens, so it cannot be parsed as a row, and
    /// its height labels are wrong anyway (the columns are mapped by physical meaning,
    /// as SOURCE.md establishes).
    pub fn load(path: impl AsRef<Path>) -> Result<Experiment, ExperimentError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ExperimentError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(path, &text)
    }

    /// The samples of a signal such as `"P1"` or `"H2"`, on [`Experiment::time`].
    pub fn signal(&self, name: &str) -> Option<&[f64]> {
        self.signals
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| s.as_slice())
    }

    fn parse(path: &Path, text: &str) -> Result<Experiment, ExperimentError> {
        let line_error = |line: usize, reason: String| ExperimentError::Line {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let mut time = Vec::new();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); COLUMNS - 1];
        let mut seen_first = false;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let mut tokens = raw.split_whitespace().peekable();
            let Some(first) = tokens.peek() else {
                continue;
            };
            if !seen_first {
                seen_first = true;
                if first.parse::<f64>().is_err() {
                    continue;
                }
            }
            let mut row = [0.0; COLUMNS];
            let mut count = 0;
            for token in tokens {
                if count < COLUMNS {
                    row[count] = parse_number(token).map_err(|reason| {
                        line_error(line, format!("column {}: {reason}", count + 1))
                    })?;
                }
                count += 1;
            }
            if count != COLUMNS {
                return Err(line_error(
                    line,
                    format!("expected {COLUMNS} numbers, found {count}"),
                ));
            }
            if let Some(&previous) = time.last()
                && row[0] <= previous
            {
                return Err(line_error(
                    line,
                    format!(
                        "time {} does not increase (previous row: {previous})",
                        row[0]
                    ),
                ));
            }
            time.push(row[0]);
            for (column, &value) in columns.iter_mut().zip(&row[1..]) {
                column.push(value);
            }
        }
        if time.is_empty() {
            return Err(ExperimentError::Empty {
                path: path.to_path_buf(),
            });
        }
        let signals = SIGNAL_NAMES
            .iter()
            .zip(columns)
            .map(|(name, samples)| (name.to_string(), samples))
            .collect();
        Ok(Experiment { time, signals })
    }
}

/// Rust's float parser accepts "NaN" and "inf"; a measurement file holding them is
/// damaged, and letting them through would silently poison every metric.
fn parse_number(token: &str) -> Result<f64, String> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{token:?} is not a finite number")),
        Err(_) => Err(format!("{token:?} is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::COLUMNS;
    use super::ExperimentError;
    use crate::score::{DryLevel, Experiment, arrival_time, first_peak};
    use std::path::Path;

    const DATA: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/data/spheric_test2/test_case_2_exp_data.dat"
    );

    fn row(t: f64) -> String {
        let mut s = format!("{t}");
        for k in 1..COLUMNS {
            s.push_str(&format!(" {}", k as f64 * 0.5));
        }
        s
    }

    fn parse_str(text: &str) -> Result<Experiment, ExperimentError> {
        Experiment::parse(Path::new("inline.dat"), text)
    }

    #[test]
    fn real_file_loads_with_physical_mapping() {
        let exp = Experiment::load(DATA).expect("the SPHERIC data file loads");
        assert_eq!(exp.time.len(), 7395);
        assert_eq!(exp.signals.len(), 12);
        for (name, samples) in &exp.signals {
            assert_eq!(samples.len(), 7395, "{name}");
        }
        let h4 = exp.signal("H4").unwrap();
        assert!((h4[0] - 0.547).abs() < 0.002, "H4 starts at {}", h4[0]);
        for (name, expected) in [("H3", 0.190), ("H2", 0.354), ("H1", 0.912)] {
            let h = exp.signal(name).unwrap();
            let t = arrival_time(&exp.time, h, DryLevel::MedianOfFirst(100), 0.005)
                .unwrap_or_else(|| panic!("{name} never wets"));
            assert!(
                (t - expected).abs() < 0.01,
                "{name} arrives at {t}, expected {expected}"
            );
        }
    }

    #[test]
    fn real_file_first_impact_on_p1() {
        let exp = Experiment::load(DATA).unwrap();
        let p1 = exp.signal("P1").unwrap();
        let (t, p) = first_peak(&exp.time, p1, 100.0, 0.05).unwrap();
        assert!((t - 0.415).abs() < 0.002, "P1 peak at {t}");
        assert!((p - 11240.0).abs() < 50.0, "P1 peak {p}");
    }

    #[test]
    fn skips_header_and_blank_lines() {
        let text = format!("Time (s) P1 (Pa)\n\n{}\n   \n{}\n \n", row(0.0), row(0.001));
        let exp = parse_str(&text).unwrap();
        assert_eq!(exp.time, vec![0.0, 0.001]);
        assert_eq!(exp.signal("P1").unwrap(), &[0.5, 0.5]);
        assert_eq!(exp.signal("H4").unwrap(), &[6.0, 6.0]);
        assert!(exp.signal("P9").is_none());
    }

    #[test]
    fn short_row_names_its_line() {
        let short = row(0.001).rsplit_once(' ').unwrap().0.to_string();
        let text = format!("Time (s)\n{}\n{short}\n", row(0.0));
        let err = parse_str(&text).unwrap_err();
        match &err {
            ExperimentError::Line { line, reason, .. } => {
                assert_eq!(*line, 3);
                assert!(reason.contains("found 12"), "{reason}");
            }
            other => panic!("unexpected error {other:?}"),
        }
        let message = err.to_string();
        assert!(message.contains("inline.dat") && message.contains("line 3"));
    }

    #[test]
    fn non_number_names_its_line() {
        let bad = row(0.001).replacen(" 1.5 ", " 1.5x ", 1);
        let text = format!("Time (s)\n{}\n\n{bad}\n", row(0.0));
        let message = parse_str(&text).unwrap_err().to_string();
        assert!(message.contains("line 4"), "{message}");
        assert!(message.contains("1.5x"), "{message}");
        let nan = row(0.001).replacen(" 1.5 ", " NaN ", 1);
        let message = parse_str(&format!("{}\n{nan}\n", row(0.0)))
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("line 2") && message.contains("NaN"),
            "{message}"
        );
    }

    #[test]
    fn time_must_increase() {
        let text = format!("Time (s)\n{}\n{}\n", row(0.5), row(0.5));
        let message = parse_str(&text).unwrap_err().to_string();
        assert!(message.contains("line 3"), "{message}");
    }

    #[test]
    fn missing_or_empty_file_is_an_error() {
        let err = Experiment::load("/nonexistent/spheric.dat").unwrap_err();
        assert!(err.to_string().contains("/nonexistent/spheric.dat"));
        assert!(matches!(
            parse_str("Time (s) P1\n \n"),
            Err(ExperimentError::Empty { .. })
        ));
    }
}
