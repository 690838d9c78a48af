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

/// Lines per parallel task of [`Out::par_lines`], and tasks formatted before their text is
/// written (about 64 × 16 384 lines of some 40 bytes: 40 MB at most in flight).
const LINE_BLOCK: usize = 1 << 14;
const BLOCKS_IN_FLIGHT: usize = 64;

/// [`Out::ints`] into a buffer.
pub(crate) fn push_ints(buf: &mut Vec<u8>, values: &[u64], sep: &[u8], end: &[u8]) {
    for (k, &v) in values.iter().enumerate() {
        if k > 0 {
            buf.extend_from_slice(sep);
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
        buf.extend_from_slice(&tmp[at..]);
    }
    buf.extend_from_slice(end);
}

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
        push_ints(&mut self.buf, values, sep, end);
        Ok(())
    }

    /// Lines `0..count`, each appended to a buffer by `line(k, buf)`: formatted in parallel
    /// in blocks of [`LINE_BLOCK`] lines, a bounded number of blocks at a time, and written
    /// in order, so the bytes are those of formatting them one by one (the text formats'
    /// nodes, elements and values, whose formatting dominates their writing).
    pub(crate) fn par_lines(
        &mut self,
        count: usize,
        line: impl Fn(usize, &mut Vec<u8>) -> std::io::Result<()> + Sync,
    ) -> std::io::Result<()> {
        use rayon::prelude::*;
        let blocks = count.div_ceil(LINE_BLOCK);
        let mut first = 0;
        while first < blocks {
            let last = (first + BLOCKS_IN_FLIGHT).min(blocks);
            let texts: Vec<std::io::Result<Vec<u8>>> = (first..last)
                .into_par_iter()
                .map(|b| {
                    let mut text = Vec::with_capacity(LINE_BLOCK * 32);
                    for k in b * LINE_BLOCK..((b + 1) * LINE_BLOCK).min(count) {
                        line(k, &mut text)?;
                    }
                    Ok(text)
                })
                .collect();
            for text in texts {
                self.bytes(&text?)?;
            }
            first = last;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel lines are the bytes of the lines written one by one, for counts on both
    /// sides of a block's and of a batch of blocks' ends, and an error in a line is returned.
    #[test]
    fn parallel_lines_are_the_sequential_bytes() {
        let line = |k: usize, buf: &mut Vec<u8>| -> std::io::Result<()> {
            write!(buf, "{k} {} ", (k as f64).sqrt() * 1e-7)?;
            push_ints(buf, &[k as u64, 7 * k as u64], b", ", b"\n");
            Ok(())
        };
        let batch = BLOCKS_IN_FLIGHT * LINE_BLOCK;
        for count in [
            0,
            1,
            2,
            LINE_BLOCK - 1,
            LINE_BLOCK,
            LINE_BLOCK + 1,
            batch,
            batch + 3,
        ] {
            let mut want = Vec::new();
            for k in 0..count {
                line(k, &mut want).unwrap();
            }
            let mut out = Out::new(Vec::new());
            out.str("head\n").unwrap();
            out.par_lines(count, line).unwrap();
            out.str("tail\n").unwrap();
            let got = out.finish().unwrap();
            let want = [b"head\n".as_slice(), &want, b"tail\n"].concat();
            assert!(got == want, "{count} lines differ");
        }
        let mut out = Out::new(Vec::new());
        let failing = out.par_lines(3 * LINE_BLOCK, |k, _| {
            if k == 2 * LINE_BLOCK + 5 {
                Err(std::io::Error::other("line 2·B + 5"))
            } else {
                Ok(())
            }
        });
        assert_eq!(failing.unwrap_err().to_string(), "line 2·B + 5");
    }
}
