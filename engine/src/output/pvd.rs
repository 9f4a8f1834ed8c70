//! The `.pvd` collection of a run's snapshots: ParaView reads each snapshot's physical
//! time from it (a numbered series of files only gives their order). It is rewritten
//! whole at each snapshot, so it lists exactly the snapshots already whole on disk.

use std::path::Path;

use super::atomic::write_atomic;

/// A snapshot in the collection: its simulated time and its file, relative to the
/// collection's folder.
#[derive(Clone, Debug, PartialEq)]
pub struct CollectionEntry {
    pub time: f64,
    pub file: String,
}

/// Writes the collection of `entries` to `path`.
pub fn write_collection(path: &Path, entries: &[CollectionEntry]) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for e in entries {
            writeln!(
                w,
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>",
                e.time, e.file
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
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
}
