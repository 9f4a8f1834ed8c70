//! `gauges.csv`, written as the run goes: the first output writes the header and the
//! rows so far (atomically), each later one appends its rows, so what an output costs
//! does not grow with the run. The run's checkpoint holds the file's length, and a
//! restart cuts the file back to it.

use std::path::Path;

use super::atomic::{append_at, write_atomic};
use crate::state::{GaugeLog, OnDisk};

/// Moves the rows of `log` in memory into the file at `path`.
pub fn append_gauges(path: &Path, log: &mut GaugeLog) -> std::io::Result<()> {
    let bytes = match log.on_disk {
        None => {
            write_atomic(path, |w| log.write_csv(w))?;
            std::fs::metadata(path)?.len()
        }
        Some(OnDisk { bytes, .. }) => {
            let mut text = Vec::new();
            log.write_rows(&mut text)?;
            append_at(path, bytes, &text)?
        }
    };
    log.moved_to_disk(bytes);
    Ok(())
}

/// The whole series of a run whose rows went to `path` as `log` says, with those still
/// in memory.
pub fn whole_series(path: &Path, log: &GaugeLog) -> Result<GaugeLog, String> {
    let Some(on_disk) = log.on_disk else {
        return Ok(log.clone());
    };
    let mut whole = read_gauges(path)?;
    if whole.names != log.names {
        return Err(format!(
            "{}: its columns ({}) are not the run's gauges ({})",
            path.display(),
            whole.names.join(", "),
            log.names.join(", ")
        ));
    }
    if whole.rows.len() < on_disk.rows {
        return Err(format!(
            "{}: {} rows, where the run had written {}",
            path.display(),
            whole.rows.len(),
            on_disk.rows
        ));
    }
    whole.times.truncate(on_disk.rows);
    whole.rows.truncate(on_disk.rows);
    whole.times.extend(&log.times);
    whole.rows.extend(log.rows.iter().cloned());
    Ok(whole)
}

/// Reads a `gauges.csv` as `GaugeLog::write_csv` writes it; an error names the line
/// and the column.
pub fn read_gauges(path: &Path) -> Result<GaugeLog, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let at = |line: usize, col: usize, what: String| {
        format!("{}:{}:{}: {what}", path.display(), line + 1, col + 1)
    };
    let mut lines = text.lines().enumerate();
    let header = match lines.next() {
        Some((_, h)) if h.starts_with("time") => h,
        _ => return Err(at(0, 0, "expected the header `time,...`".to_owned())),
    };
    let names: Vec<String> = header.split(',').skip(1).map(str::to_owned).collect();
    let mut log = GaugeLog {
        names,
        ..GaugeLog::default()
    };
    for (n, line) in lines {
        let mut col = 0;
        let mut fields = line.split(',').map(|f| {
            let start = col;
            col += f.len() + 1;
            (start, f)
        });
        let (c, t) = fields.next().unwrap_or((0, ""));
        let time = t
            .parse::<f64>()
            .map_err(|_| at(n, c, format!("expected a time, found `{t}`")))?;
        let row = fields
            .map(|(c, f)| {
                f.parse::<f32>()
                    .map_err(|_| at(n, c, format!("expected a number, found `{f}`")))
            })
            .collect::<Result<Vec<f32>, String>>()?;
        if row.len() != log.names.len() {
            return Err(at(
                n,
                0,
                format!(
                    "{} values where the header names {} gauges",
                    row.len(),
                    log.names.len()
                ),
            ));
        }
        log.times.push(time);
        log.rows.push(row);
    }
    Ok(log)
}

/// Cuts the file at `path` back to the rows a checkpoint's `log` counts (a restart).
pub fn cut_back(path: &Path, log: &GaugeLog) -> std::io::Result<()> {
    match log.on_disk {
        Some(on_disk) => append_at(path, on_disk.bytes, &[]).map(drop),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(rows: usize, from: usize) -> GaugeLog {
        GaugeLog {
            names: vec!["H1".into(), "P1".into()],
            // Times at whole milliseconds, as the file's six decimals keep them.
            times: (from..from + rows).map(|i| i as f64 / 1000.0).collect(),
            rows: (from..from + rows)
                .map(|i| vec![i as f32 * 0.1, 1.0 / (i as f32 + 3.0)])
                .collect(),
            on_disk: None,
        }
    }

    #[test]
    fn appended_rows_read_back_as_the_series_written_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gauges.csv");
        let mut live = log(3, 0);
        append_gauges(&path, &mut live).unwrap();
        assert!(live.rows.is_empty());
        for from in [3, 7] {
            let next = log(4, from);
            live.times = next.times;
            live.rows = next.rows;
            append_gauges(&path, &mut live).unwrap();
        }
        assert_eq!(live.total_rows(), 11);
        let once = log(11, 0);
        assert_eq!(read_gauges(&path).unwrap(), once);
        assert_eq!(whole_series(&path, &live).unwrap().rows, once.rows);
        assert_eq!(
            std::fs::metadata(&path).unwrap().len(),
            live.on_disk.unwrap().bytes
        );
    }

    #[test]
    fn a_restart_cuts_the_rows_after_its_checkpoint() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gauges.csv");
        let mut live = log(5, 0);
        append_gauges(&path, &mut live).unwrap();
        let checkpoint = live.clone();
        let later = log(2, 5);
        (live.times, live.rows) = (later.times, later.rows);
        append_gauges(&path, &mut live).unwrap();
        cut_back(&path, &checkpoint).unwrap();
        assert_eq!(read_gauges(&path).unwrap(), log(5, 0));
        std::fs::write(&path, "time,H1,P1\n").unwrap();
        let err = cut_back(&path, &checkpoint).unwrap_err().to_string();
        assert!(err.contains("had written"), "{err}");
    }

    #[test]
    fn a_damaged_file_is_refused_with_its_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gauges.csv");
        std::fs::write(&path, "time,H1,P1\n0.001,1,2\n0.002,1,x\n").unwrap();
        let err = read_gauges(&path).unwrap_err();
        assert!(err.ends_with(":3:9: expected a number, found `x`"), "{err}");
        std::fs::write(&path, "time,H1,P1\n0.001,1\n").unwrap();
        let err = read_gauges(&path).unwrap_err();
        assert!(
            err.contains(":2:1: 1 values where the header names 2"),
            "{err}"
        );
    }
}
