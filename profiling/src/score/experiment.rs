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
    #[error("{}: no data rows (lines read: {lines})", path.display())]
    Empty { path: PathBuf, lines: usize },
}

impl Experiment {
    /// Reads the whitespace-separated SPHERIC Test 2 file. The first non-blank line is
    /// taken as the header when none of its words is a number: its units in
    /// parentheses make it split into 26 tokens, so it cannot be parsed as a row, and
    /// its height labels are wrong anyway (the columns are mapped by physical meaning,
    /// as SOURCE.md establishes). A first line that mixes numbers and text is a damaged
    /// row, not a header, and is refused rather than skipped.
    pub fn load(path: impl AsRef<Path>) -> Result<Experiment, ExperimentError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| ExperimentError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            // Where the text stops being text: a binary file, or a damaged download.
            let at = e.valid_up_to();
            let before = &bytes[..at];
            let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
            let start = before
                .iter()
                .rposition(|&b| b == b'\n')
                .map_or(0, |i| i + 1);
            let column = 1 + String::from_utf8_lossy(&before[start..]).chars().count();
            ExperimentError::Line {
                path: path.to_path_buf(),
                line,
                reason: format!(
                    "character {column}: byte {:#04x} is not UTF-8 text",
                    bytes[at]
                ),
            }
        })?;
        Self::parse(path, text)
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
        let mut lines = 0;
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            lines = line;
            let mut tokens = raw.split_whitespace().peekable();
            if tokens.peek().is_none() {
                continue;
            }
            if !seen_first {
                seen_first = true;
                if raw.split_whitespace().all(|t| t.parse::<f64>().is_err()) {
                    continue;
                }
            }
            let mut row = [0.0; COLUMNS];
            let mut count = 0;
            for token in tokens {
                if count < COLUMNS {
                    row[count] = parse_number(token).map_err(|reason| {
                        let field = field_name(count);
                        line_error(line, format!("column {} ({field}): {reason}", count + 1))
                    })?;
                }
                count += 1;
            }
            if count != COLUMNS {
                return Err(line_error(
                    line,
                    format!(
                        "expected {COLUMNS} numbers (time, P1-P8, four heights), found {count}"
                    ),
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
                lines,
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

/// What an error calls column `index` (0-based): by physical meaning, as the signals
/// are named, since the file's own labels for two heights are wrong.
fn field_name(index: usize) -> &'static str {
    match index {
        0 => "time",
        i => SIGNAL_NAMES[i - 1],
    }
}

/// Rust's float parser accepts "NaN" and "inf"; a measurement file holding them is
/// damaged, and letting them through would silently poison every metric.
fn parse_number(token: &str) -> Result<f64, String> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{} is not a finite number", quoted(token))),
        Err(_) => Err(format!("{} is not a number", quoted(token))),
    }
}

/// The token as an error shows it: whole when short, its start when not, so that a
/// line of garbage a megabyte long does not become a megabyte of message.
fn quoted(token: &str) -> String {
    const SHOWN: usize = 40;
    match token.char_indices().nth(SHOWN) {
        None => format!("{token:?}"),
        Some((end, _)) => format!(
            "{:?}... (a word of {} characters)",
            &token[..end],
            token.chars().count()
        ),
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
    fn unsorted_times_name_the_first_line_out_of_order() {
        let text = format!(
            "Time (s)\n{}\n{}\n{}\n{}\n",
            row(0.0),
            row(0.003),
            row(0.002),
            row(0.004)
        );
        let message = parse_str(&text).unwrap_err().to_string();
        assert!(
            message.contains("line 4: time 0.002 does not increase (previous row: 0.003)"),
            "{message}"
        );
    }

    #[test]
    fn a_damaged_first_row_is_not_taken_for_the_header() {
        // No header, and text in the first row's time: refused, not skipped.
        let text = format!("{}\n{}\n", row(0.0).replacen('0', "x", 1), row(0.001));
        let message = parse_str(&text).unwrap_err().to_string();
        assert!(
            message.contains("line 1: column 1 (time): \"x\" is not a number"),
            "{message}"
        );
    }

    #[test]
    fn errors_name_the_field_and_cut_long_words() {
        let bad = row(0.001).replacen(" 5.5 ", " 5,5 ", 1);
        let message = parse_str(&format!("{}\n{bad}\n", row(0.0)))
            .unwrap_err()
            .to_string();
        assert!(
            message.ends_with("line 2: column 12 (H1): \"5,5\" is not a number"),
            "{message}"
        );
        let long = format!("{} {}", row(0.001), "9".repeat(100_000));
        let message = parse_str(&format!("{}\n{long}\n", row(0.0)))
            .unwrap_err()
            .to_string();
        assert!(message.contains("found 14"), "{message}");
        let long = row(0.001).replacen(" 1.5 ", &format!(" 1{} ", "x".repeat(100_000)), 1);
        let message = parse_str(&format!("{}\n{long}\n", row(0.0)))
            .unwrap_err()
            .to_string();
        assert!(message.len() < 200, "{message}");
        assert!(
            message.contains("(a word of 100001 characters)"),
            "{message}"
        );
    }

    #[test]
    fn binary_garbage_names_its_line_and_character() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("garbage.dat");
        let mut bytes = format!("Time (s)\n{}\n", row(0.0)).into_bytes();
        bytes.extend_from_slice(b"0.001 2\xff\xfe 3\n");
        std::fs::write(&path, &bytes).unwrap();
        let message = Experiment::load(&path).unwrap_err().to_string();
        assert!(
            message.ends_with("line 3: character 8: byte 0xff is not UTF-8 text"),
            "{message}"
        );
    }

    #[test]
    fn crlf_and_tabs_are_whitespace() {
        let text = format!(
            "Time (s)\r\n{}\r\n{}\r\n",
            row(0.0),
            row(0.001).replace(' ', "\t")
        );
        assert_eq!(parse_str(&text).unwrap().time, vec![0.0, 0.001]);
    }

    #[test]
    fn missing_or_empty_file_is_an_error() {
        let err = Experiment::load("/nonexistent/spheric.dat").unwrap_err();
        assert!(err.to_string().contains("/nonexistent/spheric.dat"));
        assert!(matches!(
            parse_str("Time (s) P1\n \n"),
            Err(ExperimentError::Empty { lines: 2, .. })
        ));
        let message = parse_str("").unwrap_err().to_string();
        assert_eq!(message, "inline.dat: no data rows (lines read: 0)");
    }
}
