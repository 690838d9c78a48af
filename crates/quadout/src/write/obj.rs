//! Wavefront OBJ: `v x y 0` per node, then `f a b c d` per element (1-based node ids,
//! counter-clockwise, so the face normal is +z), in one object `block_1`.
//!
//! Fields and boundary sets have no place in OBJ and are not written.

use std::io::Write;

use super::{Out, push_ints};
use crate::error::Error;
use crate::mesh::QuadMesh;

/// Writes `mesh` as a Wavefront OBJ file.
pub fn write<W: Write>(w: W, mesh: &QuadMesh) -> Result<(), Error> {
    let mut o = Out::new(w);
    o.fmt(format_args!(
        "# quadout quad mesh: {} nodes, {} quads\no block_1\n",
        mesh.num_nodes(),
        mesh.num_elements()
    ))?;
    let nodes = mesh.nodes();
    o.par_lines(nodes.len(), |k, buf| {
        writeln!(buf, "v {} {} 0", nodes[k].x, nodes[k].y)
    })?;
    let quads = mesh.quads();
    o.par_lines(quads.len(), |e, buf| {
        buf.extend_from_slice(b"f ");
        push_ints(buf, &quads[e].map(|v| v as u64 + 1), b" ", b"\n");
        Ok(())
    })?;
    o.finish()?;
    Ok(())
}

/// OBJ holds no volume elements, so a hex mesh is refused by
/// [`write_hex_mesh`](crate::write_hex_mesh); this writes its **boundary surface** instead,
/// when that is what is wanted (a picture, a surface to check): `v x y z` per node of the
/// mesh (every node, so ids match the mesh's), then one group per side set (`g outer`,
/// `g cavity_<k>`) with `f a b c d` per boundary face, 1-based, counter-clockwise seen from
/// outside the material (normals point out of the solid, into cavities).
pub fn write_hex_boundary<W: Write>(w: W, mesh: &crate::HexMesh) -> Result<(), Error> {
    let mut o = Out::new(w);
    o.fmt(format_args!(
        "# quadout hex mesh boundary: {} nodes, {} faces\no boundary\n",
        mesh.num_nodes(),
        mesh.boundary_faces().len()
    ))?;
    let nodes = mesh.nodes();
    o.par_lines(nodes.len(), |k, buf| {
        let p = nodes[k];
        writeln!(buf, "v {} {} {}", p.x, p.y, p.z)
    })?;
    for s in mesh.side_sets() {
        o.fmt(format_args!("g {}\n", s.name))?;
        for &f in &s.sides {
            o.str("f ")?;
            o.ints(&mesh.face_nodes(f).map(|v| v as u64 + 1), b" ", b"\n")?;
        }
    }
    o.finish()?;
    Ok(())
}
