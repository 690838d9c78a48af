//! Abaqus input files (`.inp`, the keyword format of Abaqus 6.x and later).
//!
//! - `*NODE`: `id, x, y`, ids = node ids + 1.
//! - `*ELEMENT, TYPE=CPS4, ELSET=block_1` (or `CPE4`): `id, n1, n2, n3, n4`, ids = element
//!   ids + 1, counter-clockwise.
//! - Per side set (`outer`, `hole_<k>`): `*NSET, NSET=<name>` with its nodes, one
//!   `*ELSET, ELSET=<name>_S<f>` per face `f` in 1..=4 that occurs, and
//!   `*SURFACE, NAME=<name>, TYPE=ELEMENT` listing `<name>_S<f>, S<f>`. Face `S<f>` of CPS4
//!   runs from node `f` to node `f + 1`, that is local side `f - 1`.
//! - Set data lines hold at most 16 ids.
//!
//! Fields are not written (an `.inp` has no place for per-element results).

use std::io::Write;

use super::Out;
use crate::error::Error;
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
    let mut o = Out::new(w);
    o.str("*HEADING\nquadout quad mesh\n")?;
    o.str("*NODE\n")?;
    for (k, p) in mesh.nodes().iter().enumerate() {
        o.fmt(format_args!("{}, {}, {}\n", k + 1, p.x, p.y))?;
    }
    let ty = match options.element {
        Element::Cps4 => "CPS4",
        Element::Cpe4 => "CPE4",
    };
    o.fmt(format_args!("*ELEMENT, TYPE={ty}, ELSET=block_1\n"))?;
    for (e, q) in mesh.quads().iter().enumerate() {
        let [a, b, c, d] = q.map(|v| v as u64 + 1);
        o.ints(&[e as u64 + 1, a, b, c, d], b", ", b"\n")?;
    }
    for (side_set, node_set) in mesh.side_sets().iter().zip(mesh.node_sets()) {
        o.fmt(format_args!("*NSET, NSET={}\n", node_set.name))?;
        id_lines(&mut o, node_set.nodes.iter().map(|&v| v + 1))?;
        let mut faces = Vec::new();
        for f in 0..4u8 {
            let mut elems: Vec<u32> = side_set
                .sides
                .iter()
                .filter(|s| s.side == f)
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
