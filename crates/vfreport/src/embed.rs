//! The page's data: one JSON object ([`Meta`]) and typed arrays, each stored little-endian,
//! byte-shuffled, zlib-compressed and base64-encoded in its own `<script>` element; and
//! [`Embedded::from_html`], which reads them back (for tests and tools).
//!
//! # Format
//! - `<script type="application/json" id="vf-meta">`: [`Meta`] as JSON, with every `<`
//!   written `\u003c` so no string can close the element. Its numbers are for display and
//!   layout: every value the page compares thresholds with is in a typed array, bit for bit.
//! - `<script type="application/octet-stream" id="vf-a-NAME" data-dtype="f64" data-len="N">`:
//!   array `NAME` of `N` elements of `f64`, `f32`, `u32` or `u8`. The bytes of the
//!   little-endian array are *shuffled* (all first bytes of the elements, then all second
//!   bytes, …: the exponent bytes of fractions line up and compress well), then zlib
//!   compressed (RFC 1950, what `DecompressionStream("deflate")` reads), then base64.
//!
//! Arrays: `fractions` (clamped, per cell, when [`Meta::exact`]) or `block_max` and
//! `block_mean` (per view block, otherwise); `defects` (`u8` per cell or block, bit 1: raw
//! fraction above 1, bit 2: below 0; only when there are any); the diagram as `dim` (`u8`),
//! `birth`, `death` (`f64`, NaN for the essential component), `birth_cell`, `death_cell`
//! (`u32` linear cell indices `j * nx + i`, `u32::MAX` for none), in the order of
//! [`dualcomplex::VfDiagram::intervals`]; the simplified curves as `curve_len` (`u32`
//! points per polyline) and `curve_xy` (`f32` pairs in cell units from the grid origin); the
//! threshold ranges of [`dualcomplex::VfDiagram::ranges`] as `range_at_most`, `range_above`
//! (`f64`, every one a number: the ranges partition `(0, 1]`, the first `at_most` is 1, the
//! last `above` is 0, each `above` is the next range's `at_most`), `range_b0`, `range_b1`
//! (`u32`), from the highest down; and `scalars` (`f64`): the initial threshold.
//!
//! Format 2 (this one) replaced format 1's ranges, one per event of the Betti curve with NaN
//! for the last `range_above`, and its `scalars` `[lowest fraction, initial threshold]`.

use std::collections::BTreeMap;
use std::io::Write;

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use dualcomplex::BettiRange;

use crate::{Error, ErrorKind};

/// The format version written in [`Meta::format`].
pub const FORMAT: u32 = 2;

/// Everything the page knows besides the typed arrays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Meta {
    /// Format version, [`FORMAT`].
    pub format: u32,
    /// Title shown on the page.
    pub title: String,
    /// Grid columns.
    pub nx: usize,
    /// Grid rows.
    pub ny: usize,
    /// The grid's box `[xmin, ymin, xmax, ymax]`.
    pub bbox: [f64; 4],
    /// True when every cell's fraction is embedded (views and highlights exact); false when
    /// only block maxima and means are (a grid above [`crate::ReportOptions::max_exact_cells`]).
    pub exact: bool,
    /// Cells per view pixel along each axis (1: one pixel per cell).
    pub block: usize,
    /// View size `[columns, rows]`: `ceil(nx / block)`, `ceil(ny / block)`.
    pub view: [usize; 2],
    /// Number of threshold ranges of constant `(b0, b1)` (arrays `range_*`).
    pub ranges: usize,
    /// Zero-persistence pairs left out of the diagram, `[H0, H1]`.
    pub zero_persistence: [usize; 2],
    /// Raw fractions outside `[0, 1]`.
    pub defects: Defects,
    /// Curve simplification tolerance, in cells.
    pub curve_tolerance: f64,
    /// Curve points given and kept: `[input, drawn]`.
    pub curve_points: [usize; 2],
    /// The `vfmesh mesh` command around the threshold, when known.
    pub command: Option<CommandParts>,
    /// Features per dimension in the barcode (most persistent first).
    pub barcode_features: usize,
    /// The arrays present: name → (element type, length).
    pub arrays: BTreeMap<String, ArrayInfo>,
}

/// Raw fractions outside `[0, 1]`: overlaps (above 1) and reversed pieces (below 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Defects {
    /// Cells whose raw fraction exceeds 1.
    pub above_one: usize,
    /// Cells whose raw fraction is below 0.
    pub below_zero: usize,
    /// Highest raw fraction (`None` when not finite).
    pub max_raw: Option<f64>,
    /// Lowest raw fraction (`None` when not finite).
    pub min_raw: Option<f64>,
}

/// The command as the page prints it: `prefix + T + suffix`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandParts {
    /// Up to and including `--threshold `.
    pub prefix: String,
    /// From ` -o` on.
    pub suffix: String,
}

/// Element type and length of an embedded array.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArrayInfo {
    /// `"f64"`, `"f32"`, `"u32"` or `"u8"`.
    pub dtype: String,
    /// Number of elements.
    pub len: usize,
}

/// An embedded array.
#[derive(Clone, Debug, PartialEq)]
pub enum Array {
    /// `f64` values.
    F64(Vec<f64>),
    /// `f32` values.
    F32(Vec<f32>),
    /// `u32` values.
    U32(Vec<u32>),
    /// `u8` values.
    U8(Vec<u8>),
}

impl Array {
    fn dtype(&self) -> &'static str {
        match self {
            Array::F64(_) => "f64",
            Array::F32(_) => "f32",
            Array::U32(_) => "u32",
            Array::U8(_) => "u8",
        }
    }

    fn len(&self) -> usize {
        match self {
            Array::F64(v) => v.len(),
            Array::F32(v) => v.len(),
            Array::U32(v) => v.len(),
            Array::U8(v) => v.len(),
        }
    }

    fn le_bytes(&self) -> (usize, Vec<u8>) {
        match self {
            Array::F64(v) => (8, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
            Array::F32(v) => (4, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
            Array::U32(v) => (4, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
            Array::U8(v) => (1, v.clone()),
        }
    }
}

/// `bytes` (elements of `size` bytes) with byte `k` of element `e` moved to `k * n + e`.
fn shuffle(bytes: &[u8], size: usize) -> Vec<u8> {
    let n = bytes.len() / size;
    let mut out = vec![0u8; bytes.len()];
    for (e, chunk) in bytes.chunks_exact(size).enumerate() {
        for (k, &b) in chunk.iter().enumerate() {
            out[k * n + e] = b;
        }
    }
    out
}

fn unshuffle(bytes: &[u8], size: usize) -> Vec<u8> {
    let n = bytes.len() / size;
    let mut out = vec![0u8; bytes.len()];
    for (e, chunk) in out.chunks_exact_mut(size).enumerate() {
        for (k, b) in chunk.iter_mut().enumerate() {
            *b = bytes[k * n + e];
        }
    }
    out
}

/// The base64 text of `array`: shuffled, zlib-compressed (best compression).
pub(crate) fn encode(array: &Array) -> Result<String, Error> {
    let (size, bytes) = array.le_bytes();
    let shuffled = shuffle(&bytes, size);
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::best());
    z.write_all(&shuffled)?;
    Ok(BASE64.encode(z.finish()?))
}

fn decode(dtype: &str, len: usize, text: &str) -> Result<Array, Error> {
    let bad = |m: String| Error::new(ErrorKind::Malformed(m));
    let z = BASE64
        .decode(text.trim())
        .map_err(|e| bad(format!("base64: {e}")))?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::ZlibDecoder::new(&z[..]), &mut bytes)
        .map_err(|e| bad(format!("zlib: {e}")))?;
    let size = match dtype {
        "f64" => 8,
        "f32" | "u32" => 4,
        "u8" => 1,
        _ => return Err(bad(format!("unknown dtype {dtype:?}"))),
    };
    if bytes.len() != len * size {
        return Err(bad(format!(
            "{} bytes for {len} elements of {dtype}",
            bytes.len()
        )));
    }
    let b = unshuffle(&bytes, size);
    Ok(match dtype {
        "f64" => Array::F64(
            b.chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect(),
        ),
        "f32" => Array::F32(
            b.chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect(),
        ),
        "u32" => Array::U32(
            b.chunks_exact(4)
                .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
                .collect(),
        ),
        _ => Array::U8(b),
    })
}

/// The `<script>` elements of the data: the JSON, then one per array. `meta` is the 2D
/// report's [`Meta`] or the 3D report's [`crate::volume::Meta3`].
pub(crate) fn write_data(
    w: &mut impl Write,
    meta: &impl Serialize,
    arrays: &BTreeMap<String, Array>,
) -> Result<(), Error> {
    let json = serde_json::to_string(meta)
        .map_err(|e| Error::new(ErrorKind::Malformed(format!("meta: {e}"))))?
        .replace('<', "\\u003c");
    writeln!(
        w,
        "<script type=\"application/json\" id=\"vf-meta\">{json}</script>"
    )?;
    for (name, a) in arrays {
        writeln!(
            w,
            "<script type=\"application/octet-stream\" id=\"vf-a-{name}\" data-dtype=\"{}\" data-len=\"{}\">{}</script>",
            a.dtype(),
            a.len(),
            encode(a)?
        )?;
    }
    Ok(())
}

/// The array table of [`Meta::arrays`].
pub(crate) fn array_infos(arrays: &BTreeMap<String, Array>) -> BTreeMap<String, ArrayInfo> {
    arrays
        .iter()
        .map(|(k, a)| {
            (
                k.clone(),
                ArrayInfo {
                    dtype: a.dtype().to_string(),
                    len: a.len(),
                },
            )
        })
        .collect()
}

/// A report's data read back from its HTML: the JSON part `M` and the arrays.
///
/// [`Embedded`] is a planar report's, [`crate::volume::Embedded3`] a volumetric one's; both
/// are read by the same code, so the 3D page uses exactly the 2D page's format.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbeddedData<M> {
    /// The JSON part.
    pub meta: M,
    /// The arrays by name.
    pub arrays: BTreeMap<String, Array>,
}

/// A planar report's data read back from its HTML ([`Embedded::from_html`]).
pub type Embedded = EmbeddedData<Meta>;

/// The text between `<script … id="ID" …>` and the next `</script>`, and the opening tag.
fn script_by_id<'a>(html: &'a str, id: &str) -> Option<(&'a str, &'a str)> {
    let at = html.find(&format!("id=\"{id}\""))?;
    let open = html[..at].rfind("<script")?;
    let body = open + html[open..].find('>')? + 1;
    let end = body + html[body..].find("</script>")?;
    Some((&html[open..body], &html[body..end]))
}

/// Reads the JSON part of a report as `M` and the arrays `table(&meta)` lists.
pub(crate) fn read_data<M: DeserializeOwned>(
    html: &str,
    table: impl Fn(&M) -> &BTreeMap<String, ArrayInfo>,
) -> Result<EmbeddedData<M>, Error> {
    let bad = |m: String| Error::new(ErrorKind::Malformed(m));
    let (_, json) = script_by_id(html, "vf-meta").ok_or_else(|| bad("no vf-meta".into()))?;
    let meta: M = serde_json::from_str(json).map_err(|e| bad(format!("meta: {e}")))?;
    let mut arrays = BTreeMap::new();
    for (name, info) in table(&meta) {
        let (_, text) = script_by_id(html, &format!("vf-a-{name}"))
            .ok_or_else(|| bad(format!("no array {name}")))?;
        arrays.insert(name.clone(), decode(&info.dtype, info.len, text)?);
    }
    Ok(EmbeddedData { meta, arrays })
}

impl Embedded {
    /// Reads the data of a report written by [`crate::write_html`].
    pub fn from_html(html: &str) -> Result<Embedded, Error> {
        read_data(html, |m: &Meta| &m.arrays)
    }

    /// The threshold ranges (arrays `range_*`), from the highest down: as written,
    /// [`dualcomplex::VfDiagram::ranges`] of the report's diagram.
    pub fn ranges(&self) -> Result<Vec<BettiRange>, Error> {
        let bad = || {
            Error::new(ErrorKind::Malformed(
                "range arrays missing or of unequal length".into(),
            ))
        };
        let (at_most, above) = (
            self.f64s("range_at_most").ok_or_else(bad)?,
            self.f64s("range_above").ok_or_else(bad)?,
        );
        let (b0, b1) = (
            self.u32s("range_b0").ok_or_else(bad)?,
            self.u32s("range_b1").ok_or_else(bad)?,
        );
        if [above.len(), b0.len(), b1.len()] != [at_most.len(); 3] {
            return Err(bad());
        }
        Ok((0..at_most.len())
            .map(|k| BettiRange {
                at_most: at_most[k],
                above: above[k],
                b0: b0[k] as usize,
                b1: b1[k] as usize,
            })
            .collect())
    }
}

impl<M> EmbeddedData<M> {
    /// The threshold the page opens at (array `scalars`).
    pub fn initial_threshold(&self) -> Option<f64> {
        match self.f64s("scalars")? {
            &[initial] => Some(initial),
            _ => None,
        }
    }

    /// Array `name` as `f64`s, if present with that type.
    pub fn f64s(&self, name: &str) -> Option<&[f64]> {
        match self.arrays.get(name) {
            Some(Array::F64(v)) => Some(v),
            _ => None,
        }
    }

    /// Array `name` as `f32`s, if present with that type.
    pub fn f32s(&self, name: &str) -> Option<&[f32]> {
        match self.arrays.get(name) {
            Some(Array::F32(v)) => Some(v),
            _ => None,
        }
    }

    /// Array `name` as `u32`s, if present with that type.
    pub fn u32s(&self, name: &str) -> Option<&[u32]> {
        match self.arrays.get(name) {
            Some(Array::U32(v)) => Some(v),
            _ => None,
        }
    }

    /// Array `name` as `u8`s, if present with that type.
    pub fn u8s(&self, name: &str) -> Option<&[u8]> {
        match self.arrays.get(name) {
            Some(Array::U8(v)) => Some(v),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_round_trip_bit_for_bit() {
        let f = vec![
            0.0,
            1.0,
            -0.0,
            f64::NAN,
            0.1 + 0.2,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
        ];
        for a in [
            Array::F64(f.clone()),
            Array::F32(vec![1.5, -2.25, f32::MAX]),
            Array::U32(vec![0, 7, u32::MAX]),
            Array::U8(vec![0, 1, 2, 255]),
            Array::F64(Vec::new()),
        ] {
            let back = decode(a.dtype(), a.len(), &encode(&a).unwrap()).unwrap();
            match (&a, &back) {
                (Array::F64(x), Array::F64(y)) => {
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(x), bits(y));
                }
                _ => assert_eq!(a, back),
            }
        }
    }

    #[test]
    fn shuffle_moves_bytes_by_plane() {
        assert_eq!(shuffle(&[1, 2, 3, 4, 5, 6], 2), vec![1, 3, 5, 2, 4, 6]);
        assert_eq!(unshuffle(&[1, 3, 5, 2, 4, 6], 2), vec![1, 2, 3, 4, 5, 6]);
    }
}
