//! Abaqus input files (`.inp`, the keyword format of Abaqus 6.x and later).
//!
//! - `*NODE`: `id, x, y`, ids = node ids + 1.
//! - `*ELEMENT, TYPE=CPS4, ELSET=block_1` (or `CPE4`): `id, n1, n2, n3, n4`, ids = element
//!   ids + 1, counter-clockwise.
//! - Per side set (`outer`, `hole_<k>`): `*NSET, NSET=<name>` with its nodes, one
//!   `*ELSET, ELSET=<name>_S<f>` per face `f` in 1..=4 that occurs, and
//!   `*SURFACE, NAME=<name>, TYPE=ELEMENT` listing `<name>_S<f>, S<f>`. Face `S<f>` of CPS4
//!   runs from node `f` to node `f + 1`, that is local side `f - 1`.
//! - Hexes ([`write_hex`]): `*NODE` lines `id, x, y, z`; `*ELEMENT, TYPE=C3D8,
//!   ELSET=block_1` (or `C3D8R`) with 8 nodes in [`HEX_CORNERS`](crate::HEX_CORNERS) order
//!   (Abaqus's C3D8 order); the sets as above with C3D8's face numbers, which are not
//!   Exodus's: S1 = nodes 1-2-3-4 (Exodus side 5, −z), S2 = 5-8-7-6 (side 6, +z),
//!   S3 = 1-5-6-2 (side 1, −y), S4 = 2-6-7-3 (side 2, +x), S5 = 3-7-8-4 (side 3, +y),
//!   S6 = 4-8-5-1 (side 4, −x).
//! - Set data lines hold at most 16 ids.
//!
//! Fields are not written (an `.inp` has no place for per-element results).

use std::io::Write;

use super::{Mesh, Out, push_ints};
use crate::error::Error;
use crate::hex::HexMesh;
use crate::mesh::QuadMesh;

/// The Abaqus element type.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Element {
    /// 4-node bilinear plane stress.
    #[default]
    Cps4,
    /// 4-node bilinear plane strain.
    Cpe4,
}

/// Options of the Abaqus writer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Element type.
    pub element: Element,
}

/// The Abaqus hex element type.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HexElement {
    /// 8-node linear brick.
    #[default]
    C3d8,
    /// 8-node linear brick, reduced integration.
    C3d8r,
}

/// Options of the Abaqus writer for hex meshes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HexOptions {
    /// Element type.
    pub element: HexElement,
}

/// Abaqus C3D8 face number of each local hex face (Exodus side − 1).
const HEX_FACE_TO_ABAQUS: [u8; 6] = [3, 4, 5, 6, 1, 2];

fn id_lines<W: Write>(o: &mut Out<W>, ids: impl Iterator<Item = u32>) -> std::io::Result<()> {
    let mut k = 0;
    for id in ids {
        if k > 0 {
            o.str(if k % 16 == 0 { "\n" } else { ", " })?;
        }
        o.fmt(format_args!("{id}"))?;
        k += 1;
    }
    if k > 0 {
        o.str("\n")?;
    }
    Ok(())
}

/// Writes `mesh` as an Abaqus input file.
pub fn write<W: Write>(w: W, mesh: &QuadMesh, options: &Options) -> Result<(), Error> {
    let ty = match options.element {
        Element::Cps4 => "CPS4",
        Element::Cpe4 => "CPE4",
    };
    write_any(w, Mesh::Quad(mesh), ty)
}

/// Writes a hex mesh as an Abaqus input file (C3D8 or C3D8R; see the [module docs](self)
/// for the face numbers).
pub fn write_hex<W: Write>(w: W, mesh: &HexMesh, options: &HexOptions) -> Result<(), Error> {
    let ty = match options.element {
        HexElement::C3d8 => "C3D8",
        HexElement::C3d8r => "C3D8R",
    };
    write_any(w, Mesh::Hex(mesh), ty)
}

fn write_any<W: Write>(w: W, mesh: Mesh, ty: &str) -> Result<(), Error> {
    let mut o = Out::new(w);
    o.fmt(format_args!("*HEADING\nquadout {} mesh\n", mesh.kind()))?;
    o.str("*NODE\n")?;
    o.par_lines(mesh.num_nodes(), |k, buf| {
        let p = mesh.point(k);
        match mesh {
            Mesh::Quad(_) => writeln!(buf, "{}, {}, {}", k + 1, p[0], p[1]),
            Mesh::Hex(_) => writeln!(buf, "{}, {}, {}, {}", k + 1, p[0], p[1], p[2]),
        }
    })?;
    o.fmt(format_args!("*ELEMENT, TYPE={ty}, ELSET=block_1\n"))?;
    let npe = mesh.npe();
    let conn = mesh.conn();
    o.par_lines(conn.len() / npe, |e, buf| {
        let mut line = [0u64; 9];
        line[0] = e as u64 + 1;
        for (k, &v) in conn[e * npe..(e + 1) * npe].iter().enumerate() {
            line[k + 1] = v as u64 + 1;
        }
        push_ints(buf, &line[..=npe], b", ", b"\n");
        Ok(())
    })?;
    // Local side of each Abaqus face number 1..
    let sides: Vec<u8> = match mesh {
        Mesh::Quad(_) => vec![0, 1, 2, 3],
        Mesh::Hex(_) => (1..=6u8)
            .map(|f| HEX_FACE_TO_ABAQUS.iter().position(|&a| a == f).unwrap() as u8)
            .collect(),
    };
    for (side_set, node_set) in mesh.side_sets().iter().zip(mesh.node_sets()) {
        o.fmt(format_args!("*NSET, NSET={}\n", node_set.name))?;
        id_lines(&mut o, node_set.nodes.iter().map(|&v| v + 1))?;
        let mut faces = Vec::new();
        for (f, &local) in sides.iter().enumerate() {
            let f = f as u8;
            let mut elems: Vec<u32> = side_set
                .sides
                .iter()
                .filter(|s| s.side == local)
                .map(|s| s.element + 1)
                .collect();
            if elems.is_empty() {
                continue;
            }
            elems.sort_unstable();
            o.fmt(format_args!("*ELSET, ELSET={}_S{}\n", side_set.name, f + 1))?;
            id_lines(&mut o, elems.into_iter())?;
            faces.push(f + 1);
        }
        o.fmt(format_args!(
            "*SURFACE, NAME={}, TYPE=ELEMENT\n",
            side_set.name
        ))?;
        for f in faces {
            o.fmt(format_args!("{}_S{f}, S{f}\n", side_set.name))?;
        }
    }
    o.finish()?;
    Ok(())
}
