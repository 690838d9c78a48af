//! Writers, each to an `impl Write`, streaming through a fixed-size buffer: memory beyond
//! the mesh stays bounded and every writer is linear in the mesh size.

pub mod abaqus;
pub mod exodus;
pub mod msh;
mod netcdf3;
pub mod obj;
pub mod vtk;
pub mod vtu;

use std::io::Write;

use crate::error::{Error, ErrorKind};
use crate::hex::HexMesh;
use crate::mesh::{Field, NodeSet, QuadMesh, SideSet};

/// A mesh of either kind as the writers see it: the element-generic core the VTU, VTK,
/// Exodus II and Abaqus writers share, so quads and hexes go through the same code.
#[derive(Clone, Copy)]
pub(crate) enum Mesh<'a> {
    Quad(&'a QuadMesh),
    Hex(&'a HexMesh),
}

impl Mesh<'_> {
    pub(crate) fn num_nodes(&self) -> usize {
        match self {
            Mesh::Quad(m) => m.num_nodes(),
            Mesh::Hex(m) => m.num_nodes(),
        }
    }

    pub(crate) fn num_elements(&self) -> usize {
        match self {
            Mesh::Quad(m) => m.num_elements(),
            Mesh::Hex(m) => m.num_elements(),
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.num_elements() == 0
    }

    /// Nodes per element.
    pub(crate) fn npe(&self) -> usize {
        match self {
            Mesh::Quad(_) => 4,
            Mesh::Hex(_) => 8,
        }
    }

    /// Spatial dimension: 2 for quads (z = 0), 3 for hexes.
    pub(crate) fn dim(&self) -> usize {
        match self {
            Mesh::Quad(_) => 2,
            Mesh::Hex(_) => 3,
        }
    }

    /// Every element's node ids, [`npe`](Self::npe) per element.
    pub(crate) fn conn(&self) -> &[u32] {
        match self {
            Mesh::Quad(m) => m.quads().as_flattened(),
            Mesh::Hex(m) => m.hexes().as_flattened(),
        }
    }

    /// Node `k` as `[x, y, z]` (z = 0 for quads).
    #[inline]
    pub(crate) fn point(&self, k: usize) -> [f64; 3] {
        match self {
            Mesh::Quad(m) => {
                let p = m.nodes()[k];
                [p.x, p.y, 0.0]
            }
            Mesh::Hex(m) => m.nodes()[k].to_array(),
        }
    }

    pub(crate) fn cell_fields(&self) -> &[Field] {
        match self {
            Mesh::Quad(m) => m.cell_fields(),
            Mesh::Hex(m) => m.cell_fields(),
        }
    }

    pub(crate) fn node_fields(&self) -> &[Field] {
        match self {
            Mesh::Quad(m) => m.node_fields(),
            Mesh::Hex(m) => m.node_fields(),
        }
    }

    pub(crate) fn side_sets(&self) -> Vec<SideSet> {
        match self {
            Mesh::Quad(m) => m.side_sets(),
            Mesh::Hex(m) => m.side_sets(),
        }
    }

    pub(crate) fn node_sets(&self) -> Vec<NodeSet> {
        match self {
            Mesh::Quad(m) => m.node_sets(),
            Mesh::Hex(m) => m.node_sets(),
        }
    }

    /// `quad` or `hex`, for titles.
    pub(crate) fn kind(&self) -> &'static str {
        match self {
            Mesh::Quad(_) => "quad",
            Mesh::Hex(_) => "hex",
        }
    }
}

/// Bytes buffered before a write to the underlying writer.
const CHUNK: usize = 1 << 20;

/// A write buffer of about [`CHUNK`] bytes in front of `w`, so that writers stay fast on
/// unbuffered outputs and memory stays bounded.
pub(crate) struct Out<W: Write> {
    w: W,
    buf: Vec<u8>,
    written: u64,
}

impl<W: Write> Out<W> {
    pub(crate) fn new(w: W) -> Self {
        Out {
            w,
            buf: Vec::with_capacity(CHUNK + 4096),
            written: 0,
        }
    }

    #[inline]
    pub(crate) fn bytes(&mut self, b: &[u8]) -> std::io::Result<()> {
        if self.buf.len() + b.len() > CHUNK {
            self.drain()?;
            if b.len() > CHUNK {
                self.written += b.len() as u64;
                return self.w.write_all(b);
            }
        }
        self.buf.extend_from_slice(b);
        Ok(())
    }

    #[inline]
    pub(crate) fn str(&mut self, s: &str) -> std::io::Result<()> {
        self.bytes(s.as_bytes())
    }

    /// Formatted text, e.g. `o.fmt(format_args!("{x} {y}\n"))`.
    #[inline]
    pub(crate) fn fmt(&mut self, args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
        if self.buf.len() > CHUNK {
            self.drain()?;
        }
        self.buf.write_fmt(args)
    }

    /// Integers separated by `sep` and ended by `end`, formatted without `fmt` (the hot path
    /// of the text formats' connectivity).
    #[inline]
    pub(crate) fn ints(&mut self, values: &[u64], sep: &[u8], end: &[u8]) -> std::io::Result<()> {
        if self.buf.len() > CHUNK {
            self.drain()?;
        }
        for (k, &v) in values.iter().enumerate() {
            if k > 0 {
                self.buf.extend_from_slice(sep);
            }
            let mut tmp = [0u8; 20];
            let mut at = tmp.len();
            let mut v = v;
            loop {
                at -= 1;
                tmp[at] = b'0' + (v % 10) as u8;
                v /= 10;
                if v == 0 {
                    break;
                }
            }
            self.buf.extend_from_slice(&tmp[at..]);
        }
        self.buf.extend_from_slice(end);
        Ok(())
    }

    fn drain(&mut self) -> std::io::Result<()> {
        self.written += self.buf.len() as u64;
        self.w.write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }

    /// Bytes passed to this writer so far.
    pub(crate) fn position(&self) -> u64 {
        self.written + self.buf.len() as u64
    }

    pub(crate) fn finish(mut self) -> std::io::Result<W> {
        self.drain()?;
        self.w.flush()?;
        Ok(self.w)
    }
}

impl<W: Write> Write for Out<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.bytes(buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.drain()?;
        self.w.flush()
    }
}

/// Values encoded into a local buffer and written in blocks of 64 KiB.
pub(crate) fn write_values<S: Write, T: Copy, const N: usize>(
    s: &mut S,
    values: impl Iterator<Item = T>,
    encode: impl Fn(T) -> [u8; N],
) -> std::io::Result<()> {
    let mut buf = Vec::with_capacity(1 << 16);
    for v in values {
        buf.extend_from_slice(&encode(v));
        if buf.len() >= (1 << 16) - N {
            s.write_all(&buf)?;
            buf.clear();
        }
    }
    s.write_all(&buf)
}

/// The file formats `quadout` writes meshes in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Format {
    /// VTK legacy 4.2, ASCII (`.vtk`).
    VtkAscii,
    /// VTK legacy 4.2, binary big-endian (`.vtk`).
    VtkBinary,
    /// VTK XML `UnstructuredGrid` 1.0, raw appended binary (`.vtu`).
    Vtu,
    /// Gmsh MSH 4.1 ASCII (`.msh`).
    Msh,
    /// Abaqus input file with CPS4 elements (`.inp`).
    Abaqus,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Exodus II on netCDF-3 64-bit offset (`.exo`, `.e`).
    Exodus,
}

impl Format {
    /// The format for a file extension (`vtk` gives binary VTK; `e`, `ex2`, `exo` give
    /// Exodus II), case-insensitive, or `None`.
    pub fn from_extension(ext: &str) -> Option<Format> {
        Some(match ext.to_ascii_lowercase().as_str() {
            "vtk" => Format::VtkBinary,
            "vtu" => Format::Vtu,
            "msh" => Format::Msh,
            "inp" => Format::Abaqus,
            "obj" => Format::Obj,
            "e" | "ex2" | "exo" | "exii" => Format::Exodus,
            _ => return None,
        })
    }

    /// The usual extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::VtkAscii | Format::VtkBinary => "vtk",
            Format::Vtu => "vtu",
            Format::Msh => "msh",
            Format::Abaqus => "inp",
            Format::Obj => "obj",
            Format::Exodus => "exo",
        }
    }

    /// Every format.
    pub const ALL: [Format; 7] = [
        Format::VtkAscii,
        Format::VtkBinary,
        Format::Vtu,
        Format::Msh,
        Format::Abaqus,
        Format::Obj,
        Format::Exodus,
    ];
}

/// Writes a hex mesh in `format` with that format's default options: C3D8 for Abaqus, the
/// title `quadout hex mesh` for Exodus II.
///
/// Errors with [`ErrorKind::Unsupported`] for [`Format::Obj`], which cannot hold volume
/// elements: [`obj::write_hex_boundary`] writes the boundary surface instead, when that is
/// what is wanted.
pub fn write_hex_mesh<W: Write>(w: W, mesh: &HexMesh, format: Format) -> Result<(), Error> {
    match format {
        Format::VtkAscii => vtk::write_hex(w, mesh, vtk::Encoding::Ascii),
        Format::VtkBinary => vtk::write_hex(w, mesh, vtk::Encoding::Binary),
        Format::Vtu => vtu::write_hex(w, mesh, vtu::Encoding::Appended),
        Format::Msh => msh::write_hex(w, mesh),
        Format::Abaqus => abaqus::write_hex(w, mesh, &abaqus::HexOptions::default()),
        Format::Obj => Err(Error::new(ErrorKind::Unsupported {
            format: "OBJ",
            what: "volume elements (hexahedra); write the boundary surface with obj::write_hex_boundary",
        })),
        Format::Exodus => exodus::write_hex(w, mesh, &exodus::Options::hex()),
    }
}

/// Writes `mesh` in `format` with that format's default options.
pub fn write_mesh<W: Write>(w: W, mesh: &QuadMesh, format: Format) -> Result<(), Error> {
    match format {
        Format::VtkAscii => vtk::write(w, mesh, vtk::Encoding::Ascii),
        Format::VtkBinary => vtk::write(w, mesh, vtk::Encoding::Binary),
        Format::Vtu => vtu::write(w, mesh, vtu::Encoding::Appended),
        Format::Msh => msh::write(w, mesh),
        Format::Abaqus => abaqus::write(w, mesh, &abaqus::Options::default()),
        Format::Obj => obj::write(w, mesh),
        Format::Exodus => exodus::write(w, mesh, &exodus::Options::default()),
    }
}
