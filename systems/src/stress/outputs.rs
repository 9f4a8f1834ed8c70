//! The check, after a case's run has ended (or failed), that every file its recorder
//! wrote (snapshots, `gauges.csv`, as `sluice run` writes them) is still whole: the
//! count of points and the particle ids a snapshot holds, and every row of the gauges.

use std::path::Path;

use serde::Serialize;
use sluice_engine::driver::{COLLECTION, Recorder, SnapshotFile};
use sluice_engine::output::read_collection;
use vtkio::model::{Attribute, DataSet, IOBuffer, Vtk};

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

/// A snapshot as the recorder wrote it: an XML poly-data file with the point count and
/// the particle ids it was written with, listed in the run's collection at its time.
fn check_snapshot(s: &SnapshotFile) -> Result<(), String> {
    let vtk = Vtk::import(&s.path).map_err(|e| format!("cannot be read: {e}"))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err("not poly data".into());
    };
    let [piece] = <[_; 1]>::try_from(pieces).map_err(|p| format!("{} pieces", p.len()))?;
    let piece = piece
        .into_loaded_piece_data(None)
        .map_err(|e| format!("its piece cannot be read: {e}"))?;
    let points = piece.num_points();
    if points != s.particles {
        return Err(format!(
            "{points} points where {} were written",
            s.particles
        ));
    }
    let ids = piece
        .data
        .point
        .iter()
        .find_map(|a| match a {
            Attribute::DataArray(d) if d.name == "id" => Some(&d.data),
            _ => None,
        })
        .ok_or("no id array")?;
    let IOBuffer::U32(ids) = ids else {
        return Err("the id array is not of u32".into());
    };
    if ids.iter().map(|&i| i as u64).sum::<u64>() != s.id_sum {
        return Err("the ids read back are not those written".into());
    }
    let name = s.path.file_name().map(|n| n.to_string_lossy().into_owned());
    let dir = s.path.parent().unwrap_or(Path::new("."));
    let listed = read_collection(&dir.join(COLLECTION))
        .map_err(|e| format!("{COLLECTION} cannot be read: {e}"))?
        .into_iter()
        .any(|e| Some(&e.file) == name.as_ref() && e.time == s.time);
    if !listed {
        return Err(format!("{COLLECTION} does not list it at t = {}", s.time));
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
