//! VTK XML unstructured grid files (`.vtu`): `<VTKFile type="UnstructuredGrid"
//! version="1.0" byte_order="LittleEndian" header_type="UInt64">`, as ParaView reads them.
//!
//! - `Points`: `Float64`, 3 components (z = 0 for quads).
//! - `Cells`: `connectivity` (`Int32`, 0-based; quads counter-clockwise, hexes in
//!   [`HEX_CORNERS`](crate::HEX_CORNERS) order), `offsets` (`Int32`, or `Int64` past
//!   2^31 - 1) and `types` (`UInt8`, 9 = `VTK_QUAD` from [`write()`], 12 = `VTK_HEXAHEDRON`
//!   from [`write_hex`]).
//! - `CellData` / `PointData`: one `DataArray` per field, `Float64` or `Int64`.
//! - [`Encoding::Appended`]: every array in one `<AppendedData encoding="raw">` block after
//!   `_`, each as a `UInt64` byte count followed by the little-endian values; the XML offsets
//!   count from the byte after `_`. [`Encoding::Base64`]: each array inline as
//!   `format="binary"`, the base64 of the same byte count and values together.
//!
//! Side sets and node sets are not written.

use std::io::Write;

use super::{Mesh, Out, write_values};
use crate::b64::Base64;
use crate::error::Error;
use crate::hex::HexMesh;
use crate::mesh::{Field, FieldData, QuadMesh};

/// How array data are stored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Raw little-endian binary in one appended block: the smallest and fastest.
    #[default]
    Appended,
    /// Base64 inline in each `DataArray` (`format="binary"`): a pure-text XML file.
    Base64,
}

#[derive(Clone, Copy)]
enum Array<'a> {
    Field(&'a Field),
    Points,
    Connectivity,
    Offsets { wide: bool },
    Types,
}

impl Array<'_> {
    fn attrs(&self) -> String {
        match self {
            Array::Field(f) => {
                let ty = match f.data {
                    FieldData::F64(_) => "Float64",
                    FieldData::I64(_) => "Int64",
                };
                format!(r#"type="{ty}" Name="{}""#, f.name)
            }
            Array::Points => r#"type="Float64" Name="Points" NumberOfComponents="3""#.into(),
            Array::Connectivity => r#"type="Int32" Name="connectivity""#.into(),
            Array::Offsets { wide } => {
                let ty = if *wide { "Int64" } else { "Int32" };
                format!(r#"type="{ty}" Name="offsets""#)
            }
            Array::Types => r#"type="UInt8" Name="types""#.into(),
        }
    }

    fn byte_len(&self, mesh: Mesh) -> u64 {
        let (n, m) = (mesh.num_nodes() as u64, mesh.num_elements() as u64);
        match self {
            Array::Field(f) => 8 * f.data.len() as u64,
            Array::Points => 24 * n,
            Array::Connectivity => 4 * mesh.npe() as u64 * m,
            Array::Offsets { wide } => m * if *wide { 8 } else { 4 },
            Array::Types => m,
        }
    }

    /// The `UInt64` byte count, then the values.
    fn emit<S: Write>(&self, mesh: Mesh, s: &mut S) -> std::io::Result<()> {
        s.write_all(&self.byte_len(mesh).to_le_bytes())?;
        let npe = mesh.npe();
        match self {
            Array::Field(f) => match &f.data {
                FieldData::F64(v) => write_values(s, v.iter().copied(), f64::to_le_bytes),
                FieldData::I64(v) => write_values(s, v.iter().copied(), i64::to_le_bytes),
            },
            Array::Points => write_values(s, (0..mesh.num_nodes()).map(|k| mesh.point(k)), |p| {
                let mut b = [0u8; 24];
                for c in 0..3 {
                    b[8 * c..8 * c + 8].copy_from_slice(&p[c].to_le_bytes());
                }
                b
            }),
            Array::Connectivity => {
                write_values(s, mesh.conn().iter(), |&v| (v as i32).to_le_bytes())
            }
            Array::Offsets { wide: true } => {
                let npe = npe as i64;
                write_values(s, 1..=mesh.num_elements() as i64, |k| {
                    (npe * k).to_le_bytes()
                })
            }
            Array::Offsets { wide: false } => {
                let npe = npe as i32;
                write_values(s, 1..=mesh.num_elements() as i32, |k| {
                    (npe * k).to_le_bytes()
                })
            }
            Array::Types => {
                let ty = match mesh {
                    Mesh::Quad(_) => 9u8,
                    Mesh::Hex(_) => 12u8,
                };
                write_values(s, 0..mesh.num_elements(), |_| [ty])
            }
        }
    }
}

/// Writes `mesh` as a VTU file.
pub fn write<W: Write>(w: W, mesh: &QuadMesh, encoding: Encoding) -> Result<(), Error> {
    write_any(w, Mesh::Quad(mesh), encoding)
}

/// Writes a hex mesh as a VTU file (`VTK_HEXAHEDRON` cells).
pub fn write_hex<W: Write>(w: W, mesh: &HexMesh, encoding: Encoding) -> Result<(), Error> {
    write_any(w, Mesh::Hex(mesh), encoding)
}

fn write_any<W: Write>(w: W, mesh: Mesh, encoding: Encoding) -> Result<(), Error> {
    let (n, m) = (mesh.num_nodes(), mesh.num_elements());
    let wide = (mesh.npe() * m) as u64 > i32::MAX as u64;
    let point_data: Vec<Array> = mesh.node_fields().iter().map(Array::Field).collect();
    let cell_data: Vec<Array> = mesh.cell_fields().iter().map(Array::Field).collect();
    let cells = [Array::Connectivity, Array::Offsets { wide }, Array::Types];
    let mut o = Out::new(w);
    let mut offset = 0u64;
    let appended = encoding == Encoding::Appended;
    o.str("<?xml version=\"1.0\"?>\n")?;
    o.str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    )?;
    o.str("  <UnstructuredGrid>\n")?;
    o.fmt(format_args!(
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{m}\">\n"
    ))?;
    let mut section = |o: &mut Out<W>, tag: &str, arrays: &[Array]| -> std::io::Result<()> {
        o.fmt(format_args!("      <{tag}>\n"))?;
        for a in arrays {
            if appended {
                o.fmt(format_args!(
                    "        <DataArray {} format=\"appended\" offset=\"{offset}\"/>\n",
                    a.attrs()
                ))?;
                offset += 8 + a.byte_len(mesh);
            } else {
                o.fmt(format_args!(
                    "        <DataArray {} format=\"binary\">\n          ",
                    a.attrs()
                ))?;
                let mut b = Base64::new(&mut *o);
                a.emit(mesh, &mut b)?;
                b.finish()?;
                o.str("\n        </DataArray>\n")?;
            }
        }
        o.fmt(format_args!("      </{tag}>\n"))
    };
    section(&mut o, "PointData", &point_data)?;
    section(&mut o, "CellData", &cell_data)?;
    section(&mut o, "Points", &[Array::Points])?;
    section(&mut o, "Cells", &cells)?;
    o.str("    </Piece>\n  </UnstructuredGrid>\n")?;
    if appended {
        o.str("  <AppendedData encoding=\"raw\">\n   _")?;
        for a in point_data
            .iter()
            .chain(&cell_data)
            .chain(&[Array::Points])
            .chain(&cells)
        {
            a.emit(mesh, &mut o)?;
        }
        o.str("\n  </AppendedData>\n")?;
    }
    o.str("</VTKFile>\n")?;
    o.finish()?;
    Ok(())
}
