//! VTK legacy files, format version 4.2 (`# vtk DataFile Version 4.2`), dataset
//! `UNSTRUCTURED_GRID`, ASCII or binary.
//!
//! - `POINTS n double`: x, y and z = 0 per node.
//! - `CELLS m 5m`: `4 n0 n1 n2 n3` per element, 0-based node ids, counter-clockwise;
//!   `CELL_TYPES m`: 9 (`VTK_QUAD`) per element.
//! - `CELL_DATA` / `POINT_DATA`: one `SCALARS name double 1` (f64 fields) or
//!   `SCALARS name int 1` (i64 fields, which must fit in 32 bits) per field, with
//!   `LOOKUP_TABLE default`.
//! - Binary: the same headers as text lines, each data block as big-endian values (as the
//!   legacy format requires) followed by a newline.
//!
//! Side sets and node sets have no place in the legacy format and are not written.

use std::io::Write;

use super::{Out, write_values};
use crate::error::{Error, ErrorKind};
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
    for f in mesh.cell_fields().iter().chain(mesh.node_fields()) {
        check_i32(f, "VTK")?;
    }
    let bin = encoding == Encoding::Binary;
    let mut o = Out::new(w);
    let (n, m) = (mesh.num_nodes(), mesh.num_elements());
    o.str("# vtk DataFile Version 4.2\n")?;
    o.str("quadout quad mesh\n")?;
    o.str(if bin { "BINARY\n" } else { "ASCII\n" })?;
    o.str("DATASET UNSTRUCTURED_GRID\n")?;
    o.fmt(format_args!("POINTS {n} double\n"))?;
    if bin {
        write_values(&mut o, mesh.nodes().iter(), |p| {
            let mut b = [0u8; 24];
            b[..8].copy_from_slice(&p.x.to_be_bytes());
            b[8..16].copy_from_slice(&p.y.to_be_bytes());
            b
        })?;
        o.str("\n")?;
    } else {
        for p in mesh.nodes() {
            o.fmt(format_args!("{} {} 0\n", p.x, p.y))?;
        }
    }
    o.fmt(format_args!("CELLS {m} {}\n", 5 * m))?;
    if bin {
        write_values(&mut o, mesh.quads().iter(), |q| {
            let mut b = [0u8; 20];
            b[..4].copy_from_slice(&4i32.to_be_bytes());
            for k in 0..4 {
                b[4 + 4 * k..8 + 4 * k].copy_from_slice(&(q[k] as i32).to_be_bytes());
            }
            b
        })?;
        o.str("\n")?;
    } else {
        for q in mesh.quads() {
            o.ints(
                &[4, q[0] as u64, q[1] as u64, q[2] as u64, q[3] as u64],
                b" ",
                b"\n",
            )?;
        }
    }
    o.fmt(format_args!("CELL_TYPES {m}\n"))?;
    if bin {
        write_values(&mut o, 0..m, |_| 9i32.to_be_bytes())?;
        o.str("\n")?;
    } else {
        for _ in 0..m {
            o.str("9\n")?;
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
