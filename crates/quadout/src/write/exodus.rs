//! Exodus II files on netCDF-3 64-bit offset (CDF-2), the layout `ex_put_init` and friends
//! write (Exodus II API 8.03, file version 8.03), so meshio (`netCDF4`) and SEACAS tools read
//! them (checked in the tests with meshio and with VTK's Exodus reader, which is SEACAS
//! libexodus). The netCDF-3 layer is written by hand, per the NetCDF Classic Format
//! Specification: the `netcdf3` crate (0.6) needs a seekable output it opens itself or a
//! `Box<dyn SeekWrite>`, and every variable as one slice, so it can neither stream to an
//! `impl Write` nor avoid copying the mesh.
//!
//! Contents:
//! - Global attributes `api_version`, `version` (float 8.03), `floating_point_word_size` (8),
//!   `file_size` (1: 64-bit offsets), `maximum_name_length` (32), `int64_status` (0),
//!   `title`.
//! - Dimensions `len_string` (33), `len_line` (81), `four`, `len_name` (33), `time_step`
//!   (unlimited), `num_dim` (2 for quads, 3 for hexes), `num_nodes`, `num_elem`, `num_el_blk`
//!   (1), `num_node_sets`, `num_side_sets`, `num_el_in_blk1`, `num_nod_per_el1` (4 or 8),
//!   `num_nod_ns<k>`, `num_side_ss<k>`, and `num_elem_var` / `num_nod_var` when there are
//!   fields.
//! - `coordx`, `coordy` (and `coordz` for hexes; double), `coor_names`; one element block
//!   (id 1, `block_1`): `connect1` (1-based) with `elem_type = "QUAD4"` (counter-clockwise,
//!   [`write()`]) or `"HEX8"` ([`HEX_CORNERS`](crate::HEX_CORNERS) order, [`write_hex`]);
//!   `eb_status`, `eb_prop1` (`name = "ID"`), `eb_names`.
//! - One node set and one side set per [`SideSet`](crate::SideSet) (`outer`, `hole_<k>` or
//!   `cavity_<k>`, ids 1..): `node_ns<k>`, `elem_ss<k>` (1-based elements), `side_ss<k>`
//!   (Exodus side numbers: QUAD4 1..=4, side `s` from node `s` to `s + 1`; HEX8 1..=6 as in
//!   [`HEX_FACES`](crate::HEX_FACES)), `*_status`, `*_prop1`, `*_names`.
//! - Cell and node fields as element and nodal variables at one time step (`time_whole` =
//!   0): `name_elem_var`, `elem_var_tab`, `vals_elem_var<v>eb1`, `name_nod_var`,
//!   `vals_nod_var<v>`, all double.

use std::io::Write;

use super::netcdf3::{Attr, Header, NcType, write_var};
use super::{Mesh, Out};
use crate::error::{Error, ErrorKind};
use crate::hex::HexMesh;
use crate::mesh::QuadMesh;

/// Options of the Exodus II writer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// The `title` attribute (at most 80 bytes are kept).
    pub title: String,
}

impl Options {
    /// The options [`write_hex_mesh`](crate::write_hex_mesh) uses: title `quadout hex mesh`.
    pub fn hex() -> Options {
        Options {
            title: "quadout hex mesh".to_string(),
        }
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            title: "quadout quad mesh".to_string(),
        }
    }
}

const LEN_NAME: usize = 33;

fn names<W: Write>(o: &mut Out<W>, names: &[&str]) -> std::io::Result<()> {
    for n in names {
        let mut b = [0u8; LEN_NAME];
        let len = n.len().min(LEN_NAME - 1);
        b[..len].copy_from_slice(&n.as_bytes()[..len]);
        o.bytes(&b)?;
    }
    Ok(())
}

fn ints<W: Write>(o: &mut Out<W>, v: impl Iterator<Item = i32>) -> std::io::Result<()> {
    super::write_values(o, v, i32::to_be_bytes)
}

fn doubles<W: Write>(o: &mut Out<W>, v: impl Iterator<Item = f64>) -> std::io::Result<()> {
    super::write_values(o, v, f64::to_be_bytes)
}

/// Writes `mesh` as an Exodus II file. Errors when the mesh is empty (netCDF-3 has no
/// zero-length fixed dimensions) or a variable would exceed netCDF-3's 4 GiB.
pub fn write<W: Write>(w: W, mesh: &QuadMesh, options: &Options) -> Result<(), Error> {
    write_any(w, Mesh::Quad(mesh), options)
}

/// Writes a hex mesh as an Exodus II file: one `HEX8` block, coordinates x, y, z, side sets
/// by element and HEX8 side (1..=6), node sets. Errors as [`write()`].
pub fn write_hex<W: Write>(w: W, mesh: &HexMesh, options: &Options) -> Result<(), Error> {
    write_any(w, Mesh::Hex(mesh), options)
}

fn write_any<W: Write>(w: W, mesh: Mesh, options: &Options) -> Result<(), Error> {
    if mesh.is_empty() {
        return Err(Error::new(ErrorKind::EmptyMesh {
            format: "Exodus II",
        }));
    }
    let (n, m) = (mesh.num_nodes() as u64, mesh.num_elements() as u64);
    let side_sets = mesh.side_sets();
    let node_sets = mesh.node_sets();
    let nsets = side_sets.len() as u64;
    let cell_fields = mesh.cell_fields();
    let node_fields = mesh.node_fields();
    let has_fields = !cell_fields.is_empty() || !node_fields.is_empty();

    let mut h = Header {
        numrecs: u32::from(has_fields),
        ..Header::default()
    };
    let mut title = options.title.clone();
    title.truncate(80);
    h.attrs = vec![
        ("api_version".into(), Attr::Float(8.03)),
        ("version".into(), Attr::Float(8.03)),
        ("floating_point_word_size".into(), Attr::Int(8)),
        ("file_size".into(), Attr::Int(1)),
        ("maximum_name_length".into(), Attr::Int(32)),
        ("int64_status".into(), Attr::Int(0)),
        ("title".into(), Attr::Text(title)),
    ];
    h.dim("len_string", 33);
    h.dim("len_line", 81);
    h.dim("four", 4);
    let len_name = h.dim("len_name", LEN_NAME as u64);
    let time_step = h.dim("time_step", 0);
    let dim = mesh.dim();
    let num_dim = h.dim("num_dim", dim as u64);
    let num_nodes = h.dim("num_nodes", n);
    h.dim("num_elem", m);
    let num_el_blk = h.dim("num_el_blk", 1);
    let (num_node_sets, num_side_sets) = if nsets > 0 {
        (h.dim("num_node_sets", nsets), h.dim("num_side_sets", nsets))
    } else {
        (0, 0)
    };
    let in_blk = h.dim("num_el_in_blk1", m);
    let npe = mesh.npe();
    let per_el = h.dim("num_nod_per_el1", npe as u64);
    let mut ns_dims = Vec::new();
    for (k, s) in node_sets.iter().enumerate() {
        ns_dims.push(h.dim(&format!("num_nod_ns{}", k + 1), s.nodes.len() as u64));
    }
    let mut ss_dims = Vec::new();
    for (k, s) in side_sets.iter().enumerate() {
        ss_dims.push(h.dim(&format!("num_side_ss{}", k + 1), s.sides.len() as u64));
    }
    let num_elem_var =
        (!cell_fields.is_empty()).then(|| h.dim("num_elem_var", cell_fields.len() as u64));
    let num_nod_var =
        (!node_fields.is_empty()).then(|| h.dim("num_nod_var", node_fields.len() as u64));

    let id_attr = || vec![("name".to_string(), Attr::Text("ID".into()))];
    h.var("time_whole", NcType::Double, &[time_step], vec![]);
    h.var("eb_status", NcType::Int, &[num_el_blk], vec![]);
    h.var("eb_prop1", NcType::Int, &[num_el_blk], id_attr());
    if nsets > 0 {
        h.var("ns_status", NcType::Int, &[num_node_sets], vec![]);
        h.var("ns_prop1", NcType::Int, &[num_node_sets], id_attr());
        h.var("ss_status", NcType::Int, &[num_side_sets], vec![]);
        h.var("ss_prop1", NcType::Int, &[num_side_sets], id_attr());
    }
    h.var("coor_names", NcType::Char, &[num_dim, len_name], vec![]);
    h.var("eb_names", NcType::Char, &[num_el_blk, len_name], vec![]);
    if nsets > 0 {
        h.var("ns_names", NcType::Char, &[num_node_sets, len_name], vec![]);
        h.var("ss_names", NcType::Char, &[num_side_sets, len_name], vec![]);
    }
    if let Some(d) = num_elem_var {
        h.var("name_elem_var", NcType::Char, &[d, len_name], vec![]);
        h.var("elem_var_tab", NcType::Int, &[num_el_blk, d], vec![]);
    }
    if let Some(d) = num_nod_var {
        h.var("name_nod_var", NcType::Char, &[d, len_name], vec![]);
    }
    let coords = ["coordx", "coordy", "coordz"];
    for name in &coords[..dim] {
        h.var(name, NcType::Double, &[num_nodes], vec![]);
    }
    let elem_type = match mesh {
        Mesh::Quad(_) => "QUAD4",
        Mesh::Hex(_) => "HEX8",
    };
    h.var(
        "connect1",
        NcType::Int,
        &[in_blk, per_el],
        vec![("elem_type".into(), Attr::Text(elem_type.into()))],
    );
    for (k, &d) in ns_dims.iter().enumerate() {
        h.var(&format!("node_ns{}", k + 1), NcType::Int, &[d], vec![]);
    }
    for (k, &d) in ss_dims.iter().enumerate() {
        h.var(&format!("elem_ss{}", k + 1), NcType::Int, &[d], vec![]);
        h.var(&format!("side_ss{}", k + 1), NcType::Int, &[d], vec![]);
    }
    for k in 0..cell_fields.len() {
        let name = format!("vals_elem_var{}eb1", k + 1);
        h.var(&name, NcType::Double, &[time_step, in_blk], vec![]);
    }
    for k in 0..node_fields.len() {
        let name = format!("vals_nod_var{}", k + 1);
        h.var(&name, NcType::Double, &[time_step, num_nodes], vec![]);
    }

    let mut o = Out::new(w);
    let layout = h.write(&mut o)?;
    let set_ids = || 1..=nsets as i32;
    let mut k = 0;
    let mut next = || {
        k += 1;
        k - 1
    };
    // Fixed-size variables, in definition order. `time_whole` is a record variable.
    let time_whole = next();
    write_var(&mut o, &layout, next(), |o| ints(o, [1].into_iter()))?;
    write_var(&mut o, &layout, next(), |o| ints(o, [1].into_iter()))?;
    if nsets > 0 {
        write_var(&mut o, &layout, next(), |o| ints(o, set_ids().map(|_| 1)))?;
        write_var(&mut o, &layout, next(), |o| ints(o, set_ids()))?;
        write_var(&mut o, &layout, next(), |o| ints(o, set_ids().map(|_| 1)))?;
        write_var(&mut o, &layout, next(), |o| ints(o, set_ids()))?;
    }
    write_var(&mut o, &layout, next(), |o| {
        names(o, &["x", "y", "z"][..dim])
    })?;
    write_var(&mut o, &layout, next(), |o| names(o, &["block_1"]))?;
    let set_names: Vec<&str> = side_sets.iter().map(|s| s.name.as_str()).collect();
    if nsets > 0 {
        write_var(&mut o, &layout, next(), |o| names(o, &set_names))?;
        write_var(&mut o, &layout, next(), |o| names(o, &set_names))?;
    }
    if !cell_fields.is_empty() {
        let list: Vec<&str> = cell_fields.iter().map(|f| f.name.as_str()).collect();
        write_var(&mut o, &layout, next(), |o| names(o, &list))?;
        write_var(&mut o, &layout, next(), |o| ints(o, list.iter().map(|_| 1)))?;
    }
    if !node_fields.is_empty() {
        let list: Vec<&str> = node_fields.iter().map(|f| f.name.as_str()).collect();
        write_var(&mut o, &layout, next(), |o| names(o, &list))?;
    }
    for c in 0..dim {
        write_var(&mut o, &layout, next(), |o| {
            doubles(o, (0..mesh.num_nodes()).map(|k| mesh.point(k)[c]))
        })?;
    }
    write_var(&mut o, &layout, next(), |o| {
        ints(o, mesh.conn().iter().map(|&v| v as i32 + 1))
    })?;
    for s in &node_sets {
        write_var(&mut o, &layout, next(), |o| {
            ints(o, s.nodes.iter().map(|&v| v as i32 + 1))
        })?;
    }
    for s in &side_sets {
        write_var(&mut o, &layout, next(), |o| {
            ints(o, s.sides.iter().map(|s| s.element as i32 + 1))
        })?;
        write_var(&mut o, &layout, next(), |o| {
            ints(o, s.sides.iter().map(|s| s.side as i32 + 1))
        })?;
    }
    // The one record, when there are fields.
    if has_fields {
        write_var(&mut o, &layout, time_whole, |o| {
            doubles(o, [0.0].into_iter())
        })?;
        for f in cell_fields.iter().chain(node_fields) {
            write_var(&mut o, &layout, next(), |o| {
                doubles(o, (0..f.data.len()).map(|i| f.data.get_f64(i)))
            })?;
        }
    }
    o.finish()?;
    Ok(())
}
