use std::path::Path;

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, ElementType, IOBuffer, PolyDataPiece, Version,
    VertexNumbers, Vtk,
};

use super::atomic::write_atomic;
use crate::particles::{Kind, Particles};

/// Writes the particles (excluded ones left out) as an XML poly-data file (`.vtp`,
/// binary, little-endian) that ParaView opens: position, velocity, density, pressure,
/// kind and id. The XML form, unlike the legacy one, can be listed in a `.pvd`
/// collection with its time, and split into pieces (`.pvtp`).
pub fn write_snapshot(path: &Path, p: &Particles, time: f64) -> std::io::Result<()> {
    let live: Vec<usize> = (0..p.len())
        .filter(|&i| p.kind[i] != Kind::EXCLUDED)
        .collect();
    let n = live.len() as u32;
    let vec3 =
        |v: &[glam::Vec3]| -> Vec<f32> { live.iter().flat_map(|&i| v[i].to_array()).collect() };
    let scalar = |name: &str, data: IOBuffer| {
        Attribute::DataArray(vtkio::model::DataArray {
            name: name.into(),
            elem: ElementType::Scalars {
                num_comp: 1,
                lookup_table: None,
            },
            data,
        })
    };
    let vector = |name: &str, data: Vec<f32>| {
        Attribute::DataArray(vtkio::model::DataArray {
            name: name.into(),
            elem: ElementType::Vectors,
            data: data.into(),
        })
    };
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: format!("sluice t={time}"),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(PolyDataPiece {
            points: vec3(&p.pos).into(),
            verts: Some(VertexNumbers::XML {
                connectivity: (0..n as u64).collect(),
                offsets: (1..=n as u64).collect(),
            }),
            lines: None,
            polys: None,
            strips: None,
            data: Attributes {
                point: vec![
                    vector("velocity", vec3(&p.vel)),
                    scalar(
                        "density",
                        live.iter().map(|&i| p.rho[i]).collect::<Vec<f32>>().into(),
                    ),
                    scalar(
                        "pressure",
                        live.iter()
                            .map(|&i| p.press[i])
                            .collect::<Vec<f32>>()
                            .into(),
                    ),
                    scalar(
                        "kind",
                        live.iter()
                            .map(|&i| p.kind[i].0)
                            .collect::<Vec<u32>>()
                            .into(),
                    ),
                    scalar(
                        "id",
                        live.iter().map(|&i| p.id[i]).collect::<Vec<u32>>().into(),
                    ),
                ],
                cell: vec![],
            },
        }),
    };
    write_atomic(path, |w| {
        vtk.write_xml(w)
            .map_err(|e| std::io::Error::other(e.to_string()))
    })
}
