//! The check, after a case's run has ended (or failed), that every file its recorder
//! wrote (snapshots, `gauges.csv`, as `sluice run` writes them) is still whole: the
//! count of points and the particle ids a snapshot holds, and every row of the gauges.

use std::path::Path;

use serde::Serialize;
use sluice_engine::driver::{Recorder, SnapshotFile};

/// What the check of the written files found.
#[derive(Clone, Debug, Serialize)]
pub struct Written {
    pub snapshots: usize,
    pub gauge_rows: Option<usize>,
    /// The first file found not whole, and why; None if all are.
    pub problem: Option<String>,
}

/// Reads back every file a recorder wrote.
pub fn verify(recorder: &Recorder) -> Written {
    let problem = recorder
        .written()
        .iter()
        .find_map(|s| {
            check_snapshot(s)
                .err()
                .map(|e| format!("{}: {e}", s.path.display()))
        })
        .or_else(|| {
            let (rows, last) = recorder.gauge_rows()?;
            let path = recorder.dir().join("gauges.csv");
            check_gauges(&path, rows, last)
                .err()
                .map(|e| format!("{}: {e}", path.display()))
        });
    Written {
        snapshots: recorder.written().len(),
        gauge_rows: recorder.gauge_rows().map(|g| g.0),
        problem,
    }
}

fn line<'a>(bytes: &'a [u8], at: &mut usize) -> Result<&'a str, String> {
    let rest = &bytes[*at..];
    let end = rest
        .iter()
        .position(|&b| b == b'\n')
        .ok_or("the file ends inside its header")?;
    *at += end + 1;
    std::str::from_utf8(&rest[..end]).map_err(|_| "a header line is not text".to_owned())
}

/// A legacy binary VTK file as `write_snapshot` writes it: the header, the point count
/// it was written with, the time in its title, and the ids at its end.
fn check_snapshot(s: &SnapshotFile) -> Result<(), String> {
    let bytes = std::fs::read(&s.path).map_err(|e| format!("cannot be read: {e}"))?;
    let mut at = 0;
    if !line(&bytes, &mut at)?.starts_with("# vtk DataFile Version") {
        return Err("no VTK header".into());
    }
    let title = line(&bytes, &mut at)?;
    if title != format!("sluice t={}", s.time) {
        return Err(format!("title {title:?}, written at t = {}", s.time));
    }
    let points = loop {
        let l = line(&bytes, &mut at)?;
        if l.starts_with("POINTS ") {
            break l;
        }
    };
    if points != format!("POINTS {} float", s.particles) {
        return Err(format!(
            "{points:?} where {} points were written",
            s.particles
        ));
    }
    // The ids are the last array: 4 bytes each, big-endian.
    let tail = "SCALARS id unsigned_int 1\nLOOKUP_TABLE default\n";
    let start = bytes
        .windows(tail.len())
        .rposition(|w| w == tail.as_bytes())
        .ok_or("no id array")?
        + tail.len();
    let ids = bytes
        .get(start..start + 4 * s.particles)
        .ok_or_else(|| format!("the id array is cut short ({} bytes)", bytes.len() - start))?;
    let sum: u64 = ids
        .chunks_exact(4)
        .map(|c| u32::from_be_bytes([c[0], c[1], c[2], c[3]]) as u64)
        .sum();
    if sum != s.id_sum {
        return Err("the ids read back are not those written".into());
    }
    Ok(())
}

/// Every row of `gauges.csv` has a value for every column and the right count.
fn check_gauges(path: &Path, rows: usize, last: f64) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot be read: {e}"))?;
    let mut lines = text.lines();
    let columns = lines.next().ok_or("empty")?.split(',').count();
    let mut n = 0;
    let mut time = f64::NAN;
    for (i, l) in lines.enumerate() {
        let values: Vec<f64> = l
            .split(',')
            .map(|v| v.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("row {}: {e}", i + 1))?;
        if values.len() != columns {
            return Err(format!(
                "row {} has {} values for {columns} columns",
                i + 1,
                values.len()
            ));
        }
        time = values[0];
        n += 1;
    }
    if n != rows {
        return Err(format!("{n} rows where {rows} were written"));
    }
    // The times are written with 6 decimals.
    if rows > 0 && (time - last).abs() > 1e-6 {
        return Err(format!("its last row is at t = {time}, written at {last}"));
    }
    Ok(())
}
