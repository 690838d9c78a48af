//! Readers for triangle surfaces: STL (ASCII and binary, detected by content) and Wavefront
//! OBJ. They read bytes or text (this crate opens no file), check every coordinate once, and
//! refuse sizes beyond a limit before allocating for them.
//!
//! # Detection of STL flavours
//! A file is binary STL when its length is exactly `84 + 50·n` for the facet count `n` in
//! bytes 80..84: many binary writers start their 80-byte header with `solid`, so the
//! header alone cannot decide. Otherwise, data starting with `solid` (after white space) is
//! ASCII. Anything else is treated as binary, and its length error reported.
//!
//! # OBJ
//! `v x y z [w]` and `f` with `i`, `i/t`, `i/t/n` or `i//n` corners; negative indices count
//! back from the last vertex defined; polygons are split into a fan `(v0, vk, vk+1)`; lines
//! ending with `\` continue on the next; every other statement (`vt`, `vn`, `g`, `o`, `s`,
//! `usemtl`, `mtllib`, `l`, `p`, …) and `#` comments are ignored.

use glam::DVec3;

use crate::{Error, ErrorKind};

/// Triangles read from a file, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleList {
    /// The triangles' corners, counter-clockwise seen from outside by convention.
    pub triangles: Vec<[DVec3; 3]>,
    /// For text formats, the 1-based line where each triangle's facet or face starts
    /// (empty for binary STL, where the triangle index is the facet number).
    pub lines: Vec<u32>,
    /// The format detected.
    pub format: Format,
}

/// A surface file format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Format {
    /// Binary STL.
    #[default]
    StlBinary,
    /// ASCII STL.
    StlAscii,
    /// Wavefront OBJ.
    Obj,
}

/// Limits checked while reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadLimits {
    /// Most triangles accepted (default 2^28, about 13 GiB of binary STL).
    pub max_triangles: u64,
}

impl Default for ReadLimits {
    fn default() -> Self {
        ReadLimits {
            max_triangles: 1 << 28,
        }
    }
}

fn err(kind: ErrorKind) -> Error {
    Error::new(kind)
}

/// Reads STL, binary or ASCII (see the module documentation for the detection).
pub fn read_stl(data: &[u8]) -> Result<TriangleList, Error> {
    read_stl_limited(data, &ReadLimits::default())
}

/// [`read_stl`] with explicit limits.
pub fn read_stl_limited(data: &[u8], limits: &ReadLimits) -> Result<TriangleList, Error> {
    if data.len() >= 84 {
        let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
        if 84 + 50 * n == data.len() as u64 {
            return read_binary(data, n, limits);
        }
    }
    let start = data
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(data.len());
    if data[start..].len() >= 5 && data[start..start + 5].eq_ignore_ascii_case(b"solid") {
        let ascii = read_ascii(data, limits);
        // A binary file whose header starts with `solid` but whose length is wrong: report
        // the length, not the grammar, when the data is not text.
        let binary_looking =
            data.len() >= 84 && data.iter().take(4096).any(|&b| b == 0 || b >= 0x80);
        if ascii.is_ok() || !binary_looking {
            return ascii;
        }
    }
    if data.len() < 84 {
        return Err(err(ErrorKind::Truncated(format!(
            "{} bytes: shorter than a binary STL header (84 bytes) and not ASCII STL (no 'solid')",
            data.len()
        ))));
    }
    let n = u32::from_le_bytes([data[80], data[81], data[82], data[83]]) as u64;
    if n > limits.max_triangles {
        return Err(err(ErrorKind::TooManyTriangles {
            triangles: n,
            limit: limits.max_triangles,
        }));
    }
    Err(err(ErrorKind::LengthMismatch {
        facets: n,
        expected: 84 + 50 * n,
        found: data.len() as u64,
    }))
}

fn read_binary(data: &[u8], n: u64, limits: &ReadLimits) -> Result<TriangleList, Error> {
    if n > limits.max_triangles {
        return Err(err(ErrorKind::TooManyTriangles {
            triangles: n,
            limit: limits.max_triangles,
        }));
    }
    let mut triangles = Vec::with_capacity(n as usize);
    for (f, rec) in data[84..].chunks_exact(50).enumerate() {
        let mut tri = [DVec3::ZERO; 3];
        for (v, corner) in tri.iter_mut().enumerate() {
            let base = 12 + 12 * v;
            let c = |k: usize| {
                let o = base + 4 * k;
                f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as f64
            };
            *corner = DVec3::new(c(0), c(1), c(2));
            if !corner.is_finite() {
                return Err(err(ErrorKind::NonFinite {
                    location: format!("facet {f}, vertex {v}"),
                    value: *corner,
                }));
            }
        }
        triangles.push(tri);
    }
    Ok(TriangleList {
        triangles,
        lines: Vec::new(),
        format: Format::StlBinary,
    })
}

/// At most 40 characters of a token, for messages.
fn clip(token: &str) -> String {
    match token.char_indices().nth(40) {
        Some((k, _)) => format!("{}…", &token[..k]),
        None => token.to_string(),
    }
}

fn parse_f64(token: &str, line: usize) -> Result<f64, Error> {
    token.parse::<f64>().map_err(|_| {
        err(ErrorKind::Syntax {
            line,
            message: format!("expected a number, found '{}'", clip(token)),
        })
    })
}

struct Tokens<'a, I: Iterator<Item = (usize, &'a str)>> {
    iter: I,
    last_line: usize,
}

impl<'a, I: Iterator<Item = (usize, &'a str)>> Tokens<'a, I> {
    fn next(&mut self, what: &str) -> Result<(usize, &'a str), Error> {
        match self.iter.next() {
            Some((l, t)) => {
                self.last_line = l;
                Ok((l, t))
            }
            None => Err(err(ErrorKind::Syntax {
                line: self.last_line,
                message: format!("file ends where {what} was expected"),
            })),
        }
    }

    fn expect(&mut self, word: &str) -> Result<usize, Error> {
        let (l, t) = self.next(&format!("'{word}'"))?;
        if t.eq_ignore_ascii_case(word) {
            Ok(l)
        } else {
            Err(err(ErrorKind::Syntax {
                line: l,
                message: format!("expected '{word}', found '{}'", clip(t)),
            }))
        }
    }
}

fn read_ascii(data: &[u8], limits: &ReadLimits) -> Result<TriangleList, Error> {
    let text = String::from_utf8_lossy(data);
    // Tokens with their line numbers; keywords are case-insensitive.
    let iter = text
        .lines()
        .enumerate()
        .flat_map(|(k, l)| l.split_ascii_whitespace().map(move |t| (k + 1, t)));
    let mut tok = Tokens { iter, last_line: 1 };
    let mut triangles = Vec::new();
    let mut lines = Vec::new();
    // solid [name] (facet ...)* endsolid [name], possibly repeated; names run to the end of
    // their line.
    let mut in_solid = false;
    let mut name_line = 0usize;
    loop {
        let Some((l, t)) = tok.iter.next() else {
            if in_solid {
                return Err(err(ErrorKind::Syntax {
                    line: tok.last_line,
                    message: "file ends inside a solid (no 'endsolid')".into(),
                }));
            }
            break;
        };
        tok.last_line = l;
        if l == name_line {
            continue;
        }
        if !in_solid {
            if !t.eq_ignore_ascii_case("solid") {
                return Err(err(ErrorKind::Syntax {
                    line: l,
                    message: format!("expected 'solid', found '{}'", clip(t)),
                }));
            }
            in_solid = true;
            name_line = l;
            continue;
        }
        if t.eq_ignore_ascii_case("endsolid") {
            in_solid = false;
            name_line = l;
            continue;
        }
        if !t.eq_ignore_ascii_case("facet") {
            return Err(err(ErrorKind::Syntax {
                line: l,
                message: format!("expected 'facet' or 'endsolid', found '{}'", clip(t)),
            }));
        }
        let facet_line = l;
        tok.expect("normal")?;
        for _ in 0..3 {
            let (l, t) = tok.next("a normal component")?;
            parse_f64(t, l)?; // the normal is ignored, but must be a number
        }
        tok.expect("outer")?;
        tok.expect("loop")?;
        let mut corners: Vec<DVec3> = Vec::with_capacity(3);
        loop {
            let (l, t) = tok.next("'vertex' or 'endloop'")?;
            if t.eq_ignore_ascii_case("endloop") {
                break;
            }
            if !t.eq_ignore_ascii_case("vertex") {
                return Err(err(ErrorKind::Syntax {
                    line: l,
                    message: format!("expected 'vertex', found '{}'", clip(t)),
                }));
            }
            let mut c = [0.0; 3];
            for v in &mut c {
                let (l, t) = tok.next("a coordinate")?;
                *v = parse_f64(t, l)?;
            }
            let p = DVec3::from_array(c);
            if !p.is_finite() {
                return Err(err(ErrorKind::NonFinite {
                    location: format!(
                        "line {l} (facet {}, vertex {})",
                        triangles.len(),
                        corners.len()
                    ),
                    value: p,
                }));
            }
            corners.push(p);
        }
        tok.expect("endfacet")?;
        if corners.len() < 3 {
            return Err(err(ErrorKind::Syntax {
                line: facet_line,
                message: format!("facet has {} vertices; at least 3 needed", corners.len()),
            }));
        }
        for k in 1..corners.len() - 1 {
            triangles.push([corners[0], corners[k], corners[k + 1]]);
            lines.push(facet_line as u32);
        }
        if triangles.len() as u64 > limits.max_triangles {
            return Err(err(ErrorKind::TooManyTriangles {
                triangles: triangles.len() as u64,
                limit: limits.max_triangles,
            }));
        }
    }
    Ok(TriangleList {
        triangles,
        lines,
        format: Format::StlAscii,
    })
}

/// Reads Wavefront OBJ text (see the module documentation).
pub fn read_obj(text: &str) -> Result<TriangleList, Error> {
    read_obj_limited(text, &ReadLimits::default())
}

/// [`read_obj`] with explicit limits.
pub fn read_obj_limited(text: &str, limits: &ReadLimits) -> Result<TriangleList, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut vertices: Vec<DVec3> = Vec::new();
    let mut triangles = Vec::new();
    let mut lines = Vec::new();
    let mut pending = String::new();
    let mut pending_line = 0usize;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        let raw = raw.split('#').next().unwrap_or("");
        if pending.is_empty() {
            pending_line = line_no;
        }
        if let Some(cont) = raw.trim_end().strip_suffix('\\') {
            pending.push_str(cont);
            pending.push(' ');
            continue;
        }
        pending.push_str(raw);
        let statement = std::mem::take(&mut pending);
        let l = pending_line;
        let mut words = statement.split_ascii_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for v in &mut c {
                    let t = words.next().ok_or_else(|| {
                        err(ErrorKind::Syntax {
                            line: l,
                            message: "vertex needs 3 coordinates".into(),
                        })
                    })?;
                    *v = parse_f64(t, l)?;
                }
                let p = DVec3::from_array(c);
                if !p.is_finite() {
                    return Err(err(ErrorKind::NonFinite {
                        location: format!("line {l} (vertex {})", vertices.len() + 1),
                        value: p,
                    }));
                }
                vertices.push(p);
            }
            Some("f") => {
                let mut corners = Vec::with_capacity(4);
                for w in words {
                    let idx = w.split('/').next().unwrap_or("");
                    let i: i64 = idx.parse().map_err(|_| {
                        err(ErrorKind::Syntax {
                            line: l,
                            message: format!("expected a vertex index, found '{}'", clip(w)),
                        })
                    })?;
                    let n = vertices.len() as i64;
                    let resolved = if i > 0 { i - 1 } else { n + i };
                    if i == 0 || resolved < 0 || resolved >= n {
                        return Err(err(ErrorKind::IndexOutOfRange {
                            line: l,
                            index: i,
                            vertices: vertices.len(),
                        }));
                    }
                    corners.push(vertices[resolved as usize]);
                }
                if corners.len() < 3 {
                    return Err(err(ErrorKind::Syntax {
                        line: l,
                        message: format!("face has {} vertices; at least 3 needed", corners.len()),
                    }));
                }
                for j in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[j], corners[j + 1]]);
                    lines.push(l as u32);
                }
                if triangles.len() as u64 > limits.max_triangles {
                    return Err(err(ErrorKind::TooManyTriangles {
                        triangles: triangles.len() as u64,
                        limit: limits.max_triangles,
                    }));
                }
            }
            _ => {}
        }
    }
    Ok(TriangleList {
        triangles,
        lines,
        format: Format::Obj,
    })
}

/// Writes triangles as binary STL (normals computed from the corners; coordinates rounded
/// to f32, as the format stores them).
pub fn write_stl_binary<W: std::io::Write>(
    mut out: W,
    triangles: &[[DVec3; 3]],
) -> std::io::Result<()> {
    let mut header = [0u8; 80];
    header[..16].copy_from_slice(b"binary STL vfmsh");
    out.write_all(&header)?;
    out.write_all(&(triangles.len() as u32).to_le_bytes())?;
    for t in triangles {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
        for v in std::iter::once(n).chain(t.iter().copied()) {
            for c in v.to_array() {
                out.write_all(&(c as f32).to_le_bytes())?;
            }
        }
        out.write_all(&[0, 0])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid cube part\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid cube part\n";

    #[test]
    fn ascii_stl_reads_and_names_lines() {
        let t = read_stl(ASCII.as_bytes()).unwrap();
        assert_eq!(t.format, Format::StlAscii);
        assert_eq!(t.triangles, vec![[DVec3::ZERO, DVec3::X, DVec3::Y]]);
        assert_eq!(t.lines, vec![2]);
        let bad = ASCII.replace("vertex 1 0 0", "vertx 1 0 0");
        let e = read_stl(bad.as_bytes()).unwrap_err().to_string();
        assert_eq!(e, "line 5: expected 'vertex', found 'vertx'");
        let nan = ASCII.replace("vertex 1 0 0", "vertex nan 0 0");
        let e = read_stl(nan.as_bytes()).unwrap_err().to_string();
        assert_eq!(
            e,
            "line 5 (facet 0, vertex 1): coordinate (NaN, 0, 0) is not finite"
        );
        let cut = &ASCII[..ASCII.len() - 30];
        assert!(read_stl(cut.as_bytes()).is_err());
    }

    fn binary(tris: &[[DVec3; 3]], header: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        write_stl_binary(&mut out, tris).unwrap();
        out[..header.len()].copy_from_slice(header);
        out
    }

    #[test]
    fn binary_stl_with_a_solid_header_is_binary() {
        let tris = [
            [DVec3::ZERO, DVec3::X, DVec3::Y],
            [DVec3::Z, DVec3::X, DVec3::Y],
        ];
        let data = binary(&tris, b"solid but binary");
        let t = read_stl(&data).unwrap();
        assert_eq!(t.format, Format::StlBinary);
        assert_eq!(t.triangles, tris.to_vec());
        // Truncated: the count disagrees with the length.
        let e = read_stl(&data[..data.len() - 1]).unwrap_err().to_string();
        assert!(
            e.contains("declares 2 facets (184 bytes) but the data has 183"),
            "{e}"
        );
        // A header claiming 2^31 facets in a 100-byte file is refused at once.
        let mut huge = vec![0u8; 100];
        huge[80..84].copy_from_slice(&(1u32 << 31).to_le_bytes());
        let e = read_stl(&huge).unwrap_err().to_string();
        assert!(e.contains("exceed the limit"), "{e}");
        let e = read_stl(b"tiny").unwrap_err().to_string();
        assert!(e.contains("shorter than a binary STL header"), "{e}");
    }

    #[test]
    fn binary_stl_non_finite_names_the_facet() {
        let tris = [
            [DVec3::ZERO, DVec3::X, DVec3::Y],
            [DVec3::Z, DVec3::new(f64::INFINITY, 0.0, 0.0), DVec3::Y],
        ];
        let e = read_stl(&binary(&tris, b"x")).unwrap_err().to_string();
        assert_eq!(e, "facet 1, vertex 1: coordinate (inf, 0, 0) is not finite");
    }

    #[test]
    fn obj_faces_indices_and_errors() {
        let text = "# cube corner\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3//1 4\nf -4 -2 -1\n";
        let t = read_obj(text).unwrap();
        assert_eq!(t.triangles.len(), 3);
        assert_eq!(
            t.triangles[1],
            [DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0), DVec3::Y]
        );
        assert_eq!(
            t.triangles[2],
            [DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0), DVec3::Y]
        );
        assert_eq!(t.lines, vec![8, 8, 9]);
        let e = read_obj("v 0 0 0\nf 1 2 3\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "line 2: vertex index 2 is out of range (1 vertices defined before this line)"
        );
        let e = read_obj("v 0 0 inf\n").unwrap_err().to_string();
        assert_eq!(e, "line 1 (vertex 1): coordinate (0, 0, inf) is not finite");
        let e = read_obj("v 0 0 0\nv 1 0 0\nf 1 2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least 3"), "{e}");
        let cont = read_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 3\n").unwrap();
        assert_eq!(cont.triangles.len(), 1);
    }
}
