//! Gmsh MSH files, format version 4.1, ASCII (`$MeshFormat 4.1 0 8`).
//!
//! - `$PhysicalNames`: the surface group `block_1` (dimension 2, tag 1); the curve groups
//!   `outer` (dimension 1, tag 1) and `hole_<k>` (dimension 1, tag k + 1).
//! - `$Entities`: one surface (tag 1, in `block_1`) bounded by one curve per boundary loop
//!   (tags 1.., each in `outer` or its `hole_<k>`); no points or volumes.
//! - `$Nodes`: one block on the surface; tags are node ids + 1; z = 0.
//! - `$Elements`: one block of 4-node quadrangles (type 3) on the surface, tags 1..=m in
//!   element order, counter-clockwise; then one block of 2-node lines (type 1) per curve,
//!   the loop's sides in order, tags continuing after the quads.
//! - Cell and node fields are written as `$ElementData` / `$NodeData` (one time step, time 0);
//!   a boundary line takes the value of the element it is a side of, so every element has a
//!   value (meshio needs that).

use std::io::Write;

use super::{Out, push_ints};
use crate::error::Error;
use crate::mesh::{FieldData, LoopKind, QuadMesh};

/// The line `tag value` of value `k` of a field, to the writer or to a buffer of
/// [`Out::par_lines`].
fn value(w: &mut impl Write, tag: usize, data: &FieldData, k: usize) -> std::io::Result<()> {
    match data {
        FieldData::F64(v) => writeln!(w, "{tag} {}", v[k]),
        FieldData::I64(v) => writeln!(w, "{tag} {}", v[k]),
    }
}

/// Writes `mesh` as an MSH 4.1 ASCII file.
pub fn write<W: Write>(w: W, mesh: &QuadMesh) -> Result<(), Error> {
    let mut o = Out::new(w);
    let (n, m) = (mesh.num_nodes(), mesh.num_elements());
    let loops = mesh.loops();
    // Physical tag of each loop's curve group.
    let mut hole = 0;
    let phys: Vec<usize> = loops
        .iter()
        .map(|l| match l.kind {
            LoopKind::Outer => 1,
            LoopKind::Hole => {
                hole += 1;
                hole + 1
            }
        })
        .collect();
    let has_outer = loops.iter().any(|l| l.kind == LoopKind::Outer);
    o.str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")?;
    o.str("$PhysicalNames\n")?;
    o.fmt(format_args!("{}\n", 1 + usize::from(has_outer) + hole))?;
    o.str("2 1 \"block_1\"\n")?;
    if has_outer {
        o.str("1 1 \"outer\"\n")?;
    }
    for k in 1..=hole {
        o.fmt(format_args!("1 {} \"hole_{k}\"\n", k + 1))?;
    }
    o.str("$EndPhysicalNames\n")?;

    let (lo, hi) = mesh.bounds().unwrap_or_default();
    o.str("$Entities\n")?;
    o.fmt(format_args!("0 {} 1 0\n", loops.len()))?;
    for (k, l) in loops.iter().enumerate() {
        let (mut a, mut b) = (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY);
        for &s in &l.sides {
            for v in mesh.side_nodes(s) {
                let p = mesh.nodes()[v as usize];
                a = a.min(p);
                b = b.max(p);
            }
        }
        o.fmt(format_args!(
            "{} {} {} 0 {} {} 0 1 {} 0\n",
            k + 1,
            a.x,
            a.y,
            b.x,
            b.y,
            phys[k]
        ))?;
    }
    o.fmt(format_args!(
        "1 {} {} 0 {} {} 0 1 1 {}",
        lo.x,
        lo.y,
        hi.x,
        hi.y,
        loops.len()
    ))?;
    for k in 0..loops.len() {
        o.fmt(format_args!(" {}", k + 1))?;
    }
    o.str("\n$EndEntities\n")?;

    o.str("$Nodes\n")?;
    o.fmt(format_args!("1 {n} {} {n}\n", n.min(1)))?;
    o.fmt(format_args!("2 1 0 {n}\n"))?;
    o.par_lines(n, |k, buf| {
        push_ints(buf, &[k as u64 + 1], b"", b"\n");
        Ok(())
    })?;
    let nodes = mesh.nodes();
    o.par_lines(n, |k, buf| writeln!(buf, "{} {} 0", nodes[k].x, nodes[k].y))?;
    o.str("$EndNodes\n")?;

    let nlines: usize = loops.iter().map(|l| l.sides.len()).sum();
    let total = m + nlines;
    o.str("$Elements\n")?;
    o.fmt(format_args!(
        "{} {total} {} {total}\n",
        1 + loops.len(),
        total.min(1)
    ))?;
    o.fmt(format_args!("2 1 3 {m}\n"))?;
    let quads = mesh.quads();
    o.par_lines(m, |e, buf| {
        let [a, b, c, d] = quads[e].map(|v| v as u64 + 1);
        push_ints(buf, &[e as u64 + 1, a, b, c, d], b" ", b"\n");
        Ok(())
    })?;
    let mut tag = m;
    for (k, l) in loops.iter().enumerate() {
        o.fmt(format_args!("1 {} 1 {}\n", k + 1, l.sides.len()))?;
        for &s in &l.sides {
            tag += 1;
            let [a, b] = mesh.side_nodes(s);
            o.fmt(format_args!("{tag} {} {}\n", a + 1, b + 1))?;
        }
    }
    o.str("$EndElements\n")?;

    for f in mesh.node_fields() {
        o.fmt(format_args!(
            "$NodeData\n1\n\"{}\"\n1\n0.0\n3\n0\n1\n{n}\n",
            f.name
        ))?;
        o.par_lines(n, |k, buf| value(buf, k + 1, &f.data, k))?;
        o.str("$EndNodeData\n")?;
    }
    for f in mesh.cell_fields() {
        o.fmt(format_args!(
            "$ElementData\n1\n\"{}\"\n1\n0.0\n3\n0\n1\n{total}\n",
            f.name
        ))?;
        o.par_lines(m, |e, buf| value(buf, e + 1, &f.data, e))?;
        let mut tag = m;
        for l in loops {
            for s in &l.sides {
                tag += 1;
                value(&mut o, tag, &f.data, s.element as usize)?;
            }
        }
        o.str("$EndElementData\n")?;
    }
    o.finish()?;
    Ok(())
}

/// Writes a hex mesh as an MSH 4.1 ASCII file:
///
/// - `$PhysicalNames`: the volume group `block_1` (dimension 3, tag 1) and one surface group
///   per side set (dimension 2, tags 1..: `outer`, `cavity_<k>`).
/// - `$Entities`: one surface per side set (tags 1.., each in its group, no bounding
///   curves) and one volume (tag 1, in `block_1`) bounded by them.
/// - `$Nodes`: one block on the volume; tags are node ids + 1.
/// - `$Elements`: one block of 8-node hexahedra (type 5, [`HEX_CORNERS`](crate::HEX_CORNERS)
///   order, Gmsh's) on the volume, tags 1..=m in element order; then per side set one block
///   of 4-node quadrangles (type 3) on its surface, the set's faces in order with their
///   nodes ordered outward, tags continuing after the hexes.
/// - Node sets are not written as groups: the node set of a side set is the nodes of its
///   surface group, which meshio and Gmsh give back.
/// - Fields as `$ElementData` / `$NodeData` (one time step, time 0); a boundary quad takes
///   the value of the element it is a face of, so every element has a value (meshio needs
///   that).
pub fn write_hex<W: Write>(w: W, mesh: &crate::HexMesh) -> Result<(), Error> {
    let mut o = Out::new(w);
    let (n, m) = (mesh.num_nodes(), mesh.num_elements());
    let sets = mesh.side_sets();
    o.str("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")?;
    o.str("$PhysicalNames\n")?;
    o.fmt(format_args!("{}\n", 1 + sets.len()))?;
    o.str("3 1 \"block_1\"\n")?;
    for (k, s) in sets.iter().enumerate() {
        o.fmt(format_args!("2 {} \"{}\"\n", k + 1, s.name))?;
    }
    o.str("$EndPhysicalNames\n")?;

    let bounds = |faces: &mut dyn Iterator<Item = u32>| {
        let (mut a, mut b) = (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY);
        for v in faces {
            let p = mesh.nodes()[v as usize];
            a = a.min(p);
            b = b.max(p);
        }
        (a, b)
    };
    o.str("$Entities\n")?;
    o.fmt(format_args!("0 0 {} 1\n", sets.len()))?;
    for (k, s) in sets.iter().enumerate() {
        let (a, b) = bounds(&mut s.sides.iter().flat_map(|&f| mesh.face_nodes(f)));
        o.fmt(format_args!(
            "{} {} {} {} {} {} {} 1 {} 0\n",
            k + 1,
            a.x,
            a.y,
            a.z,
            b.x,
            b.y,
            b.z,
            k + 1
        ))?;
    }
    let (lo, hi) = mesh.bounds().unwrap_or_default();
    o.fmt(format_args!(
        "1 {} {} {} {} {} {} 1 1 {}",
        lo.x,
        lo.y,
        lo.z,
        hi.x,
        hi.y,
        hi.z,
        sets.len()
    ))?;
    for k in 0..sets.len() {
        o.fmt(format_args!(" {}", k + 1))?;
    }
    o.str("\n$EndEntities\n")?;

    o.str("$Nodes\n")?;
    o.fmt(format_args!("1 {n} {} {n}\n", n.min(1)))?;
    o.fmt(format_args!("3 1 0 {n}\n"))?;
    o.par_lines(n, |k, buf| {
        push_ints(buf, &[k as u64 + 1], b"", b"\n");
        Ok(())
    })?;
    let nodes = mesh.nodes();
    o.par_lines(n, |k, buf| {
        let p = nodes[k];
        writeln!(buf, "{} {} {}", p.x, p.y, p.z)
    })?;
    o.str("$EndNodes\n")?;

    let nfaces: usize = sets.iter().map(|s| s.sides.len()).sum();
    let total = m + nfaces;
    o.str("$Elements\n")?;
    o.fmt(format_args!(
        "{} {total} {} {total}\n",
        1 + sets.len(),
        total.min(1)
    ))?;
    o.fmt(format_args!("3 1 5 {m}\n"))?;
    let hexes = mesh.hexes();
    o.par_lines(m, |e, buf| {
        let mut line = [0u64; 9];
        line[0] = e as u64 + 1;
        for (k, &v) in hexes[e].iter().enumerate() {
            line[k + 1] = v as u64 + 1;
        }
        push_ints(buf, &line, b" ", b"\n");
        Ok(())
    })?;
    let mut tag = m as u64;
    for (k, s) in sets.iter().enumerate() {
        o.fmt(format_args!("2 {} 3 {}\n", k + 1, s.sides.len()))?;
        for &f in &s.sides {
            tag += 1;
            let [a, b, c, d] = mesh.face_nodes(f).map(|v| v as u64 + 1);
            o.ints(&[tag, a, b, c, d], b" ", b"\n")?;
        }
    }
    o.str("$EndElements\n")?;

    for f in mesh.node_fields() {
        o.fmt(format_args!(
            "$NodeData\n1\n\"{}\"\n1\n0.0\n3\n0\n1\n{n}\n",
            f.name
        ))?;
        o.par_lines(n, |k, buf| value(buf, k + 1, &f.data, k))?;
        o.str("$EndNodeData\n")?;
    }
    for f in mesh.cell_fields() {
        o.fmt(format_args!(
            "$ElementData\n1\n\"{}\"\n1\n0.0\n3\n0\n1\n{total}\n",
            f.name
        ))?;
        o.par_lines(m, |e, buf| value(buf, e + 1, &f.data, e))?;
        let mut tag = m;
        for s in &sets {
            for side in &s.sides {
                tag += 1;
                value(&mut o, tag, &f.data, side.element as usize)?;
            }
        }
        o.str("$EndElementData\n")?;
    }
    o.finish()?;
    Ok(())
}
