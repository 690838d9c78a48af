//! Wavefront OBJ: `v x y 0` per node, then `f a b c d` per element (1-based node ids,
//! counter-clockwise, so the face normal is +z), in one object `block_1`.
//!
//! Fields and boundary sets have no place in OBJ and are not written.

use std::io::Write;

use super::Out;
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
    for p in mesh.nodes() {
        o.fmt(format_args!("v {} {} 0\n", p.x, p.y))?;
    }
    for q in mesh.quads() {
        o.str("f ")?;
        o.ints(&q.map(|v| v as u64 + 1), b" ", b"\n")?;
    }
    o.finish()?;
    Ok(())
}
