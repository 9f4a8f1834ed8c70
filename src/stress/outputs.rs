//! The files a case writes as `sluice run` would (VTK snapshots, `gauges.csv`), and
//! the check, after the run has ended (or failed), that every one is still whole: the
//! count of points and the particle ids a snapshot holds, and every row of the gauges.

use std::path::{Path, PathBuf};

use serde::Serialize;
use sluice_engine::output::{write_atomic, write_snapshot};
use sluice_engine::{Kind, Simulation};

use crate::CliError;

struct Snapshot {
    path: PathBuf,
    time: f64,
    particles: usize,
    /// Sum of the ids written, to check the content and not only the header.
    id_sum: u64,
}

pub struct Writer {
    dir: PathBuf,
    /// Holds a temporary folder alive when the suite has no `--out`.
    _temp: Option<tempfile::TempDir>,
    interval: f64,
    next: f64,
    snapshots: Vec<Snapshot>,
    /// Rows of gauges.csv at its last write, and their last time.
    gauge_rows: Option<(usize, f64)>,
}

/// What the check of the written files found.
#[derive(Clone, Debug, Serialize)]
pub struct Written {
    pub snapshots: usize,
    pub gauge_rows: Option<usize>,
    /// The first file found not whole, and why; None if all are.
    pub problem: Option<String>,
}

impl Writer {
    /// Writes into `dir`, or into a temporary folder removed with the writer.
    pub fn new(dir: Option<PathBuf>, interval: f64) -> Result<Writer, CliError> {
        let fail = |d: &Path, e: std::io::Error| {
            CliError::Other(format!(
                "{}: cannot write the case's output: {e}",
                d.display()
            ))
        };
        let (dir, temp) = match dir {
            Some(d) => {
                std::fs::create_dir_all(&d).map_err(|e| fail(&d, e))?;
                (d, None)
            }
            None => {
                let t = tempfile::tempdir().map_err(|e| fail(&std::env::temp_dir(), e))?;
                (t.path().to_owned(), Some(t))
            }
        };
        Ok(Writer {
            dir,
            _temp: temp,
            interval,
            next: 0.0,
            snapshots: Vec::new(),
            gauge_rows: None,
        })
    }

    /// Writes a snapshot (and the gauges so far) if the time has reached the next one.
    pub fn maybe_write(&mut self, sim: &mut Simulation) -> Result<(), CliError> {
        if sim.state.time < self.next {
            return Ok(());
        }
        sim.sync();
        let s = &sim.state;
        let p = &s.particles;
        let path = self
            .dir
            .join(format!("snap_{:05}.vtk", self.snapshots.len()));
        write_snapshot(&path, p, s.time)
            .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
        let live = (0..p.len()).filter(|&i| p.kind[i] != Kind::EXCLUDED);
        self.snapshots.push(Snapshot {
            path,
            time: s.time,
            particles: live.clone().count(),
            id_sum: live.map(|i| p.id[i] as u64).sum(),
        });
        if !s.gauges.names.is_empty() {
            let path = self.dir.join("gauges.csv");
            write_atomic(&path, |w| s.gauges.write_csv(w))
                .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
            self.gauge_rows = Some((
                s.gauges.rows.len(),
                s.gauges.times.last().copied().unwrap_or(0.0),
            ));
        }
        self.next = ((s.time / self.interval).floor() + 1.0) * self.interval;
        Ok(())
    }

    /// Reads back every file written.
    pub fn verify(&self) -> Written {
        let problem = self
            .snapshots
            .iter()
            .find_map(|s| {
                check_snapshot(s)
                    .err()
                    .map(|e| format!("{}: {e}", s.path.display()))
            })
            .or_else(|| {
                let (rows, last) = self.gauge_rows?;
                let path = self.dir.join("gauges.csv");
                check_gauges(&path, rows, last)
                    .err()
                    .map(|e| format!("{}: {e}", path.display()))
            });
        Written {
            snapshots: self.snapshots.len(),
            gauge_rows: self.gauge_rows.map(|g| g.0),
            problem,
        }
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
fn check_snapshot(s: &Snapshot) -> Result<(), String> {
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
