//! The `.pvd` collection of a run's snapshots: ParaView reads each snapshot's physical
//! time from it (a numbered series of files only gives their order). Each snapshot's
//! entry is added once the snapshot is whole on disk, over the closing tags and with
//! them, so it lists exactly the snapshots already whole.

use std::path::Path;

use super::atomic::{append_at, write_atomic};

/// A snapshot in the collection: its simulated time and its file, relative to the
/// collection's folder.
#[derive(Clone, Debug, PartialEq)]
pub struct CollectionEntry {
    pub time: f64,
    pub file: String,
}

/// What closes the collection, after its last entry.
const TAIL: &str = "  </Collection>\n</VTKFile>\n";

fn entry(e: &CollectionEntry) -> String {
    format!(
        "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
        e.time, e.file
    )
}

/// Writes the collection of `entries` to `path`; returns where its closing tags
/// begin, for `append_collection`.
pub fn write_collection(path: &Path, entries: &[CollectionEntry]) -> std::io::Result<u64> {
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for e in entries {
            w.write_all(entry(e).as_bytes())?;
        }
        w.write_all(TAIL.as_bytes())
    })?;
    Ok(std::fs::metadata(path)?.len() - TAIL.len() as u64)
}

/// Adds `e` to the collection at `path` whose closing tags begin at `tail`, and its
/// closing tags after it, in one write over the old ones: what a snapshot costs does
/// not grow with the collection. Returns where the closing tags begin now. A write
/// that fails puts the closing tags back after the entries before it.
pub fn append_collection(path: &Path, tail: u64, e: &CollectionEntry) -> std::io::Result<u64> {
    let line = entry(e);
    match append_at(path, tail, format!("{line}{TAIL}").as_bytes()) {
        Ok(_) => Ok(tail + line.len() as u64),
        Err(err) => {
            let _ = append_at(path, tail, TAIL.as_bytes());
            Err(err)
        }
    }
}

/// The entries of a collection `write_collection` wrote, in order (a restart goes on
/// with them); an entry it cannot read ends the list.
pub fn read_collection(path: &Path) -> std::io::Result<Vec<CollectionEntry>> {
    let text = std::fs::read_to_string(path)?;
    let attribute = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
        let len = line[start..].find('"')?;
        Some(line[start..start + len].to_owned())
    };
    Ok(text
        .lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .map_while(|l| {
            Some(CollectionEntry {
                time: attribute(l, "timestep")?.parse().ok()?,
                file: attribute(l, "file")?,
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_collection_reads_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("snapshots.pvd");
        let entries = vec![
            CollectionEntry {
                time: 0.0,
                file: "snap_00000.vtp".into(),
            },
            CollectionEntry {
                time: 0.1000000001,
                file: "snap_00001.vtp".into(),
            },
        ];
        write_collection(&path, &entries).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("timestep=\"0.1000000001\""), "{text}");
        assert_eq!(read_collection(&path).unwrap(), entries);
    }

    #[test]
    fn appended_entries_make_the_collection_written_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let (once, grown) = (dir.path().join("once.pvd"), dir.path().join("grown.pvd"));
        let entries: Vec<CollectionEntry> = (0..5)
            .map(|i| CollectionEntry {
                time: i as f64 * 0.05,
                file: format!("snap_{i:05}.vtp"),
            })
            .collect();
        write_collection(&once, &entries).unwrap();
        let mut tail = write_collection(&grown, &entries[..1]).unwrap();
        for e in &entries[1..] {
            tail = append_collection(&grown, tail, e).unwrap();
        }
        let text = std::fs::read_to_string(&grown).unwrap();
        assert_eq!(text, std::fs::read_to_string(&once).unwrap());
        assert_eq!(tail, (text.len() - TAIL.len()) as u64);
        assert_eq!(read_collection(&grown).unwrap(), entries);
    }
}
