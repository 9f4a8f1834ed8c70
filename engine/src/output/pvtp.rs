//! The `.pvtp` of a distributed run's snapshot: one dataset for ParaView made of every
//! rank's piece (`write_snapshot`'s file), written by rank 0 once all pieces are whole.
//! Its arrays must be declared with the names, types and components the pieces hold.

use std::path::Path;

use super::atomic::write_atomic;

/// The point arrays of a snapshot piece: name, VTK type, components.
const ARRAYS: [(&str, &str, u32); 5] = [
    ("velocity", "Float32", 3),
    ("density", "Float32", 1),
    ("pressure", "Float32", 1),
    ("kind", "UInt32", 1),
    ("id", "UInt32", 1),
];

/// Writes `path`, the parallel file of `pieces` (relative to its folder).
pub fn write_parallel_snapshot(path: &Path, pieces: &[String]) -> std::io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">"
        )?;
        writeln!(w, "  <PPolyData GhostLevel=\"0\">")?;
        writeln!(w, "    <PPointData>")?;
        for (name, kind, components) in ARRAYS {
            writeln!(
                w,
                "      <PDataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{components}\"/>"
            )?;
        }
        writeln!(w, "    </PPointData>")?;
        writeln!(w, "    <PPoints>")?;
        writeln!(
            w,
            "      <PDataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\"/>"
        )?;
        writeln!(w, "    </PPoints>")?;
        for piece in pieces {
            writeln!(w, "    <Piece Source=\"{piece}\"/>")?;
        }
        writeln!(w, "  </PPolyData>")?;
        writeln!(w, "</VTKFile>")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::write_snapshot;
    use crate::particles::{Kind, Particles};
    use glam::Vec3;

    fn piece(ids: std::ops::Range<u32>) -> Particles {
        let n = ids.len();
        Particles {
            pos: ids.clone().map(|i| Vec3::splat(i as f32)).collect(),
            vel: vec![Vec3::X; n],
            rho: vec![1000.0; n],
            press: vec![0.0; n],
            kind: vec![Kind::FLUID; n],
            id: ids.collect(),
            ..Particles::default()
        }
    }

    /// ParaView's reader and vtkio's follow the same rules: the parallel file names
    /// pieces that load, and together they hold every particle of every piece.
    #[test]
    fn the_parallel_file_loads_with_all_its_pieces() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("snap_00000")).unwrap();
        let names = vec![
            "snap_00000/0000.vtp".to_owned(),
            "snap_00000/0001.vtp".to_owned(),
        ];
        write_snapshot(&dir.path().join(&names[0]), &piece(0..3), 0.5).unwrap();
        write_snapshot(&dir.path().join(&names[1]), &piece(3..8), 0.5).unwrap();
        let pvtp = dir.path().join("snap_00000.pvtp");
        write_parallel_snapshot(&pvtp, &names).unwrap();
        let mut vtk = vtkio::Vtk::import(&pvtp).unwrap();
        vtk.load_all_pieces().unwrap();
        let vtkio::model::DataSet::PolyData { pieces, .. } = vtk.data else {
            panic!("a .pvtp is poly data");
        };
        let points: usize = pieces
            .iter()
            .map(|p| match p {
                vtkio::model::Piece::Inline(p) => p.num_points(),
                _ => panic!("every piece is loaded"),
            })
            .sum();
        assert_eq!(points, 8);
    }
}
