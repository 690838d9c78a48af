//! VTK legacy files, format version 4.2 (`# vtk DataFile Version 4.2`), dataset
//! `UNSTRUCTURED_GRID`, ASCII or binary.
//!
//! - `POINTS n double`: x, y and z per node (z = 0 for quads).
//! - Quads ([`write()`]): `CELLS m 5m`, `4 n0 n1 n2 n3` per element, 0-based node ids,
//!   counter-clockwise; `CELL_TYPES m`: 9 (`VTK_QUAD`) per element.
//! - Hexes ([`write_hex`]): `CELLS m 9m`, `8 n0 … n7` per element in
//!   [`HEX_CORNERS`](crate::HEX_CORNERS) order; `CELL_TYPES m`: 12 (`VTK_HEXAHEDRON`).
//! - `CELL_DATA` / `POINT_DATA`: one `SCALARS name double 1` (f64 fields) or
//!   `SCALARS name int 1` (i64 fields, which must fit in 32 bits) per field, with
//!   `LOOKUP_TABLE default`.
//! - Binary: the same headers as text lines, each data block as big-endian values (as the
//!   legacy format requires) followed by a newline.
//!
//! Side sets and node sets have no place in the legacy format and are not written.

use std::io::Write;

use super::{Mesh, Out, write_values};
use crate::error::{Error, ErrorKind};
use crate::hex::HexMesh;
use crate::mesh::{Field, FieldData, QuadMesh};

/// ASCII or binary (big-endian) data.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// Text values.
    Ascii,
    /// Big-endian binary values.
    #[default]
    Binary,
}

/// Writes `mesh` as a VTK legacy 4.2 file.
///
/// Errors on I/O or when an integer field value does not fit in 32 bits.
pub fn write<W: Write>(w: W, mesh: &QuadMesh, encoding: Encoding) -> Result<(), Error> {
    write_any(w, Mesh::Quad(mesh), encoding)
}

/// Writes a hex mesh as a VTK legacy 4.2 file (`VTK_HEXAHEDRON` cells).
///
/// Errors on I/O or when an integer field value does not fit in 32 bits.
pub fn write_hex<W: Write>(w: W, mesh: &HexMesh, encoding: Encoding) -> Result<(), Error> {
    write_any(w, Mesh::Hex(mesh), encoding)
}

fn write_any<W: Write>(w: W, mesh: Mesh, encoding: Encoding) -> Result<(), Error> {
    for f in mesh.cell_fields().iter().chain(mesh.node_fields()) {
        check_i32(f, "VTK")?;
    }
    let bin = encoding == Encoding::Binary;
    let mut o = Out::new(w);
    let (n, m, npe) = (mesh.num_nodes(), mesh.num_elements(), mesh.npe());
    let cell_type = match mesh {
        Mesh::Quad(_) => 9i32,
        Mesh::Hex(_) => 12i32,
    };
    o.str("# vtk DataFile Version 4.2\n")?;
    o.fmt(format_args!("quadout {} mesh\n", mesh.kind()))?;
    o.str(if bin { "BINARY\n" } else { "ASCII\n" })?;
    o.str("DATASET UNSTRUCTURED_GRID\n")?;
    o.fmt(format_args!("POINTS {n} double\n"))?;
    if bin {
        write_values(&mut o, (0..n).map(|k| mesh.point(k)), |p| {
            let mut b = [0u8; 24];
            for c in 0..3 {
                b[8 * c..8 * c + 8].copy_from_slice(&p[c].to_be_bytes());
            }
            b
        })?;
        o.str("\n")?;
    } else {
        for k in 0..n {
            let p = mesh.point(k);
            match mesh {
                Mesh::Quad(_) => o.fmt(format_args!("{} {} 0\n", p[0], p[1]))?,
                Mesh::Hex(_) => o.fmt(format_args!("{} {} {}\n", p[0], p[1], p[2]))?,
            }
        }
    }
    o.fmt(format_args!("CELLS {m} {}\n", (npe + 1) * m))?;
    let conn = mesh.conn();
    if bin {
        let values = conn
            .chunks_exact(npe)
            .flat_map(|e| std::iter::once(npe as i32).chain(e.iter().map(|&v| v as i32)));
        write_values(&mut o, values, i32::to_be_bytes)?;
        o.str("\n")?;
    } else {
        let mut line = [0u64; 9];
        line[0] = npe as u64;
        for e in conn.chunks_exact(npe) {
            for (k, &v) in e.iter().enumerate() {
                line[k + 1] = v as u64;
            }
            o.ints(&line[..=npe], b" ", b"\n")?;
        }
    }
    o.fmt(format_args!("CELL_TYPES {m}\n"))?;
    if bin {
        write_values(&mut o, 0..m, |_| cell_type.to_be_bytes())?;
        o.str("\n")?;
    } else {
        for _ in 0..m {
            o.fmt(format_args!("{cell_type}\n"))?;
        }
    }
    if !mesh.cell_fields().is_empty() {
        o.fmt(format_args!("CELL_DATA {m}\n"))?;
        for f in mesh.cell_fields() {
            scalars(&mut o, f, bin)?;
        }
    }
    if !mesh.node_fields().is_empty() {
        o.fmt(format_args!("POINT_DATA {n}\n"))?;
        for f in mesh.node_fields() {
            scalars(&mut o, f, bin)?;
        }
    }
    o.finish()?;
    Ok(())
}

fn scalars<W: Write>(o: &mut Out<W>, f: &Field, bin: bool) -> std::io::Result<()> {
    match &f.data {
        FieldData::F64(v) => {
            o.fmt(format_args!(
                "SCALARS {} double 1\nLOOKUP_TABLE default\n",
                f.name
            ))?;
            if bin {
                write_values(o, v.iter(), |x| x.to_be_bytes())?;
            } else {
                for x in v {
                    o.fmt(format_args!("{x}\n"))?;
                }
            }
        }
        FieldData::I64(v) => {
            o.fmt(format_args!(
                "SCALARS {} int 1\nLOOKUP_TABLE default\n",
                f.name
            ))?;
            if bin {
                write_values(o, v.iter(), |&x| (x as i32).to_be_bytes())?;
            } else {
                for x in v {
                    o.fmt(format_args!("{x}\n"))?;
                }
            }
        }
    }
    if bin {
        o.str("\n")?;
    }
    Ok(())
}

/// Errors when an integer field has a value outside `i32`.
pub(crate) fn check_i32(f: &Field, format: &'static str) -> Result<(), Error> {
    if let FieldData::I64(v) = &f.data
        && let Some(&x) = v.iter().find(|&&x| i32::try_from(x).is_err())
    {
        return Err(Error::new(ErrorKind::ValueOutOfRange {
            field: f.name.clone(),
            value: x,
            format,
        }));
    }
    Ok(())
}
