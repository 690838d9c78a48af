//! Reading inputs: segment-soup text, GeoJSON, SVG and volume-fraction `.npy` grids.
//!
//! # Orientation
//! Winding numbers depend on orientation: a counter-clockwise ring (y up) winds +1.
//! - GeoJSON (RFC 7946) orders polygon exteriors counter-clockwise and holes clockwise (the
//!   right-hand rule), so a valid polygon winds +1 inside and 0 in its holes. LineStrings
//!   keep their direction; the domain should be on their left.
//! - SVG's user space has y *down*. vfmesh maps it to y up by negating y, which keeps what
//!   the eye sees: a ring that runs counter-clockwise on screen is counter-clockwise here and
//!   winds +1 (its path, read in SVG's own y-down numbers, has negative shoelace area). The
//!   shared fixtures, drawn inside `scale(1,-1)`, come back in their own y-up coordinates.
//!   Curves are flattened to polylines within a stated tolerance. usvg stores coordinates in
//!   `f32`: about 7 significant digits.
//! - Wrongly oriented input (most of the domain winds −1) is reported by
//!   [`orientation_verdict`]; `Pipeline::flip` reverses it.
//!
//! # Hostile input
//! Text and JSON may start with a UTF-8 byte-order mark. SVG is read with every external
//! resource off (an `<image href>` to a file, a device or a FIFO is never opened; embedded
//! data images are not decoded), nesting deeper than [`MAX_SVG_DEPTH`] elements is refused
//! before usvg recurses into it, and curves are flattened only when the number of segments
//! that needs, estimated by Wang's formula before any point is made, stays within
//! [`ReadOptions::max_segments`].
//!
//! # Crate features
//! SVG input needs the `svg` feature (default).

use std::path::{Path, PathBuf};

use glam::DVec2;

use crate::Error;

/// The input formats, chosen from the file extension or given explicitly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputFormat {
    /// Plain segment soup: one polyline per line, `x0 y0 x1 y1 …` (`.txt`).
    Text,
    /// GeoJSON: Polygon, MultiPolygon, LineString, MultiLineString, Feature(Collection)
    /// (`.geojson`, `.json`).
    GeoJson,
    /// SVG: paths with curves, transforms and groups (`.svg`).
    Svg,
    /// A volume-fraction grid (`.npy`, with an optional `NAME.npy.json` sidecar).
    Npy,
}

impl InputFormat {
    /// The format for a path's extension, if known.
    pub fn from_path(path: &Path) -> Option<InputFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        InputFormat::from_name(&ext)
    }

    /// The format for a name: `txt`, `geojson`, `json`, `svg`, `npy`.
    pub fn from_name(name: &str) -> Option<InputFormat> {
        match name {
            "txt" | "text" => Some(InputFormat::Text),
            "geojson" | "json" => Some(InputFormat::GeoJson),
            "svg" => Some(InputFormat::Svg),
            "npy" => Some(InputFormat::Npy),
            _ => None,
        }
    }
}

/// What an input file holds: geometry, or volume fractions computed elsewhere.
#[derive(Clone, Debug)]
pub enum Input {
    /// Polylines (closed rings repeat their first point).
    Geometry(Vec<Vec<DVec2>>),
    /// A volume-fraction grid.
    Fractions(vfgrid::VolumeFractions),
}

/// Default SVG flattening tolerance, in SVG user units.
pub const DEFAULT_SVG_TOLERANCE: f64 = 0.01;

/// SVG documents nested deeper than this many elements are refused.
pub const MAX_SVG_DEPTH: usize = 256;

/// How inputs are read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadOptions {
    /// SVG flattening tolerance in SVG user units.
    ///
    /// # Tolerance
    /// Bounds the distance between a flattened polyline and the SVG curve it replaces
    /// ([`DEFAULT_SVG_TOLERANCE`] suits the fixtures); segments per curve grow like
    /// `tolerance^(-1/2)`.
    pub svg_tolerance: f64,
    /// The most segments SVG flattening may produce (`--max-segments`; default 2^24).
    pub max_segments: u64,
    /// The most cells an `.npy` grid may have, checked on its header before its data is
    /// read (`--max-cells`; default [`crate::Limits::DEFAULT`]'s).
    pub max_cells: usize,
}

impl Default for ReadOptions {
    fn default() -> ReadOptions {
        ReadOptions {
            svg_tolerance: DEFAULT_SVG_TOLERANCE,
            max_segments: 1 << 24,
            max_cells: crate::Limits::DEFAULT.max_cells,
        }
    }
}

/// Reads `path` in `format` (from the extension when `None`).
pub fn read_input(
    path: &Path,
    format: Option<InputFormat>,
    options: &ReadOptions,
) -> Result<Input, Error> {
    let format = match format.or_else(|| InputFormat::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(Error::Invalid {
                path: path.to_path_buf(),
                message: "unknown input format (use .txt, .geojson, .json, .svg, .npy or --format)"
                    .into(),
            });
        }
    };
    let read_error = |err| Error::Read {
        path: path.to_path_buf(),
        err,
    };
    match format {
        InputFormat::Npy => {
            let file = std::fs::File::open(path).map_err(read_error)?;
            let sidecar = read_sidecar(path)?;
            let fractions =
                vfgrid::npy::read_npy_file(&file, sidecar.as_deref(), options.max_cells)
                    .map_err(|e| e.with_path(path))?;
            Ok(Input::Fractions(fractions))
        }
        _ => {
            let text = std::fs::read_to_string(path).map_err(read_error)?;
            let polylines = match format {
                InputFormat::Text => crate::parse_soup_text(&text, path)?,
                InputFormat::GeoJson => parse_geojson(&text, path)?,
                InputFormat::Svg => parse_svg(&text, path, options)?,
                InputFormat::Npy => unreachable!("handled above"),
            };
            Ok(Input::Geometry(polylines))
        }
    }
}

/// The sidecar `PATH.json` of an `.npy` grid, if there is one.
pub(crate) fn read_sidecar(path: &Path) -> Result<Option<String>, Error> {
    let sidecar_path = PathBuf::from(format!("{}.json", path.display()));
    match std::fs::read_to_string(&sidecar_path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(err) => Err(Error::Read {
            path: sidecar_path,
            err,
        }),
    }
}

/// Polylines of an SVG text (the `svg` feature is off: an error).
#[cfg(not(feature = "svg"))]
pub fn parse_svg(
    _text: &str,
    origin: impl AsRef<Path>,
    _options: &ReadOptions,
) -> Result<Vec<Vec<DVec2>>, Error> {
    Err(parse_error(
        origin.as_ref(),
        "SVG input needs vfmesh's `svg` feature".into(),
    ))
}

fn parse_error(origin: &Path, message: String) -> Error {
    Error::Invalid {
        path: origin.to_path_buf(),
        message,
    }
}

/// Polylines of a GeoJSON text: every ring of every Polygon and MultiPolygon, every
/// LineString and MultiLineString, in Features, FeatureCollections and
/// GeometryCollections. Points are ignored. Errors name the feature (its index, and its
/// `id` when it has one) and the position: a position that is not an array of at least two
/// numbers, or a geometry of an unknown type.
pub fn parse_geojson(text: &str, origin: impl AsRef<Path>) -> Result<Vec<Vec<DVec2>>, Error> {
    use serde_json::Value;
    let origin = origin.as_ref();
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let doc: Value = serde_json::from_str(text)
        .map_err(|e| parse_error(origin, format!("not valid GeoJSON: {e}")))?;
    let mut out = Vec::new();
    let name_of = |k: usize, f: &Value| match f.get("id") {
        Some(Value::String(id)) => format!("feature {k} (id {id:?})"),
        Some(Value::Number(id)) => format!("feature {k} (id {id})"),
        _ => format!("feature {k}"),
    };
    match doc.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => {
            let features = doc
                .get("features")
                .and_then(Value::as_array)
                .ok_or_else(|| {
                    parse_error(origin, "FeatureCollection without \"features\"".into())
                })?;
            for (k, f) in features.iter().enumerate() {
                geojson_feature(f, &name_of(k, f), origin, &mut out)?;
            }
        }
        Some("Feature") => geojson_feature(&doc, "the feature", origin, &mut out)?,
        Some(_) => geojson_geometry(&doc, "the geometry", origin, &mut out)?,
        None => return Err(parse_error(origin, "not GeoJSON: no \"type\"".into())),
    }
    Ok(out)
}

fn geojson_feature(
    feature: &serde_json::Value,
    name: &str,
    origin: &Path,
    out: &mut Vec<Vec<DVec2>>,
) -> Result<(), Error> {
    match feature.get("geometry") {
        None | Some(serde_json::Value::Null) => Ok(()),
        Some(g) => geojson_geometry(g, name, origin, out),
    }
}

fn geojson_geometry(
    geometry: &serde_json::Value,
    name: &str,
    origin: &Path,
    out: &mut Vec<Vec<DVec2>>,
) -> Result<(), Error> {
    use serde_json::Value;
    let kind = geometry.get("type").and_then(Value::as_str).unwrap_or("");
    let fail = |what: String| parse_error(origin, format!("{name}: {what}"));
    if kind == "GeometryCollection" {
        let parts = geometry
            .get("geometries")
            .and_then(Value::as_array)
            .ok_or_else(|| fail("GeometryCollection without \"geometries\"".into()))?;
        for g in parts {
            geojson_geometry(g, name, origin, out)?;
        }
        return Ok(());
    }
    let coords = geometry
        .get("coordinates")
        .ok_or_else(|| fail(format!("{kind} without \"coordinates\"")))?;
    // Nesting depth of the coordinates: 1 line, 2 lines, 3 polygons of lines.
    let depth = match kind {
        "Point" | "MultiPoint" => return Ok(()),
        "LineString" => 1,
        "MultiLineString" | "Polygon" => 2,
        "MultiPolygon" => 3,
        other => return Err(fail(format!("unknown geometry type {other:?}"))),
    };
    let line = |v: &Value, at: &str| -> Result<Vec<DVec2>, Error> {
        let positions = v
            .as_array()
            .ok_or_else(|| fail(format!("{at}: expected an array of positions")))?;
        positions
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let xy = p
                    .as_array()
                    .and_then(|a| (a.len() >= 2).then(|| (a[0].as_f64(), a[1].as_f64())));
                match xy {
                    Some((Some(x), Some(y))) if x.is_finite() && y.is_finite() => {
                        Ok(DVec2::new(x, y))
                    }
                    _ => Err(fail(format!(
                        "{at}position {k}: {} is not an [x, y] pair of numbers",
                        clip_json(p)
                    ))),
                }
            })
            .collect()
    };
    type Line<'a> = &'a dyn Fn(&Value, &str) -> Result<Vec<DVec2>, Error>;
    fn walk(
        v: &Value,
        depth: usize,
        at: String,
        line: Line,
        fail: &dyn Fn(String) -> Error,
        out: &mut Vec<Vec<DVec2>>,
    ) -> Result<(), Error> {
        if depth == 1 {
            out.push(line(v, &at)?);
            return Ok(());
        }
        let parts = v
            .as_array()
            .ok_or_else(|| fail(format!("{at}expected an array")))?;
        for (k, part) in parts.iter().enumerate() {
            walk(part, depth - 1, format!("{at}part {k}, "), line, fail, out)?;
        }
        Ok(())
    }
    walk(coords, depth, String::new(), &line, &fail, out)
}

/// A JSON value for an error message, at most 40 characters of it.
fn clip_json(v: &serde_json::Value) -> String {
    let text = v.to_string();
    match text.char_indices().nth(40) {
        Some((k, _)) => format!("{}…", &text[..k]),
        None => text,
    }
}

/// Polylines of an SVG document: every path, polyline, polygon, rect, circle and ellipse
/// (usvg turns shapes into paths and applies transforms and groups), each subpath one
/// polyline, curves flattened within `options.svg_tolerance` user units, y negated (see the
/// module docs). External resources are never read; see "Hostile input" there.
#[cfg(feature = "svg")]
pub fn parse_svg(
    text: &str,
    origin: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<Vec<Vec<DVec2>>, Error> {
    let origin = origin.as_ref();
    let tolerance = options.svg_tolerance;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(parse_error(
            origin,
            format!("SVG flattening tolerance {tolerance} is not positive"),
        ));
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // roxmltree's tokenizer recurses per nesting level, so the depth is measured on the text
    // first, without recursion.
    let depth = element_depth(text);
    if depth > MAX_SVG_DEPTH {
        return Err(parse_error(
            origin,
            format!("SVG elements nest {depth} deep, more than the {MAX_SVG_DEPTH} allowed"),
        ));
    }
    let xml = usvg::roxmltree::Document::parse_with_options(
        text,
        usvg::roxmltree::ParsingOptions {
            allow_dtd: true,
            nodes_limit: 1 << 22,
        },
    )
    .map_err(|e| parse_error(origin, format!("not valid SVG: {e}")))?;
    let usvg_options = usvg::Options {
        // Never open what an <image> names (a file, /dev/zero, a FIFO) nor decode data URLs.
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(|_, _, _| None),
            resolve_string: Box::new(|_, _| None),
        },
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_xmltree(&xml, &usvg_options)
        .map_err(|e| parse_error(origin, format!("not valid SVG: {e}")))?;
    // usvg maps the viewBox onto the viewport (width × height); undo that mapping so that
    // coordinates stay in user units, the document's own units.
    let to_user = viewport_transform(text, tree.size())
        .and_then(|t| t.invert())
        .unwrap_or_default();
    let mut paths = Vec::new();
    collect_group(tree.root(), to_user, &mut paths);
    let estimate: f64 = paths.iter().map(|p| wang_segments(p, tolerance)).sum();
    if estimate > options.max_segments as f64 {
        return Err(parse_error(
            origin,
            format!(
                "flattening its curves within {tolerance} needs about {estimate:.3e} segments, over \
                 the limit of {} (raise --svg-tolerance or --max-segments)",
                options.max_segments
            ),
        ));
    }
    let mut polylines = Vec::new();
    for p in paths {
        flatten(p, tolerance, &mut polylines);
    }
    Ok(polylines)
}

/// The deepest element nesting of an XML text, by one scan without recursion: start tags
/// open a level, end tags close one, self-closing tags, comments, CDATA, processing
/// instructions and the DOCTYPE (with its internal subset) do neither. Malformed text gives
/// some number; the parser that follows reports what is wrong with it.
#[cfg(feature = "svg")]
fn element_depth(text: &str) -> usize {
    let b = text.as_bytes();
    let find = |from: usize, pat: &[u8]| -> usize {
        b[from.min(b.len())..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map_or(b.len(), |p| from + p + pat.len())
    };
    let (mut k, mut depth, mut deepest) = (0usize, 0usize, 0usize);
    while k < b.len() {
        if b[k] != b'<' {
            k += 1;
            continue;
        }
        let rest = &b[k..];
        if rest.starts_with(b"<!--") {
            k = find(k + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            k = find(k + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            k = find(k + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            // A DOCTYPE: its internal subset, in brackets, may hold '>'.
            let mut j = k + 2;
            let mut bracket = 0i32;
            while j < b.len() && !(b[j] == b'>' && bracket <= 0) {
                match b[j] {
                    b'[' => bracket += 1,
                    b']' => bracket -= 1,
                    _ => {}
                }
                j += 1;
            }
            k = j + 1;
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            k = find(k + 2, b">");
        } else {
            // A start tag: to its '>', quotes honoured; '/>' closes it at once.
            let mut j = k + 1;
            let mut quote = 0u8;
            while j < b.len() {
                let c = b[j];
                if quote != 0 {
                    if c == quote {
                        quote = 0;
                    }
                } else if c == b'"' || c == b'\'' {
                    quote = c;
                } else if c == b'>' {
                    break;
                }
                j += 1;
            }
            if !(j > 0 && j < b.len() && b[j - 1] == b'/') {
                depth += 1;
                deepest = deepest.max(depth);
            }
            k = j + 1;
        }
    }
    deepest
}

#[cfg(feature = "svg")]
fn viewport_transform(text: &str, size: usvg::Size) -> Option<usvg::Transform> {
    let doc = usvg::roxmltree::Document::parse(text).ok()?;
    let root = doc.root_element();
    let vb: Vec<f32> = root
        .attribute("viewBox")?
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    let [x, y, w, h] = <[f32; 4]>::try_from(vb).ok()?;
    if !(w > 0.0 && h > 0.0) {
        return None;
    }
    let (sx, sy) = (size.width() / w, size.height() / h);
    let aspect = root
        .attribute("preserveAspectRatio")
        .unwrap_or("xMidYMid meet");
    let mut parts = aspect.split_whitespace();
    let align = parts.next().unwrap_or("xMidYMid");
    if align == "none" {
        return Some(usvg::Transform::from_row(
            sx,
            0.0,
            0.0,
            sy,
            -x * sx,
            -y * sy,
        ));
    }
    let scale = if parts.next() == Some("slice") {
        sx.max(sy)
    } else {
        sx.min(sy)
    };
    let free_x = size.width() - w * scale;
    let free_y = size.height() - h * scale;
    let offset = |axis: &str, free: f32| -> f32 {
        if align.contains(&format!("{axis}Mid")) {
            free / 2.0
        } else if align.contains(&format!("{axis}Max")) {
            free
        } else {
            0.0
        }
    };
    let (ox, oy) = (offset("x", free_x), offset("Y", free_y));
    Some(usvg::Transform::from_row(
        scale,
        0.0,
        0.0,
        scale,
        ox - x * scale,
        oy - y * scale,
    ))
}

#[cfg(feature = "svg")]
fn collect_group(group: &usvg::Group, to_user: usvg::Transform, out: &mut Vec<kurbo::BezPath>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => collect_group(g, to_user, out),
            usvg::Node::Path(p) => out.push(bezier(p, to_user)),
            _ => {}
        }
    }
}

/// The path in user units, y up, transformed in f64.
#[cfg(feature = "svg")]
fn bezier(path: &usvg::Path, to_user: usvg::Transform) -> kurbo::BezPath {
    let t = to_user.pre_concat(path.abs_transform());
    let map = |p: usvg::tiny_skia_path::Point| -> kurbo::Point {
        let (x, y) = (p.x as f64, p.y as f64);
        kurbo::Point::new(
            t.sx as f64 * x + t.kx as f64 * y + t.tx as f64,
            -(t.ky as f64 * x + t.sy as f64 * y + t.ty as f64),
        )
    };
    let mut bez = kurbo::BezPath::new();
    for segment in path.data().segments() {
        use usvg::tiny_skia_path::PathSegment as S;
        match segment {
            S::MoveTo(p) => bez.move_to(map(p)),
            S::LineTo(p) => bez.line_to(map(p)),
            S::QuadTo(p1, p2) => bez.quad_to(map(p1), map(p2)),
            S::CubicTo(p1, p2, p3) => bez.curve_to(map(p1), map(p2), map(p3)),
            S::Close => bez.close_path(),
        }
    }
    bez
}

/// Segments that flattening `path` within `tolerance` needs, by Wang's formula: a quadratic
/// or cubic whose second differences reach `m` needs `ceil(sqrt(c · m / tolerance))` pieces
/// (`c = 1/4` for quadratics, `3/4` for cubics) for a uniform subdivision within
/// `tolerance`, which bounds kurbo's adaptive count. Lines count one.
#[cfg(feature = "svg")]
fn wang_segments(path: &kurbo::BezPath, tolerance: f64) -> f64 {
    use kurbo::PathEl;
    let mut last = kurbo::Point::ZERO;
    let mut start = kurbo::Point::ZERO;
    let mut total = 0.0;
    for el in path.elements() {
        total += match *el {
            PathEl::MoveTo(p) => {
                last = p;
                start = p;
                0.0
            }
            PathEl::LineTo(p) => {
                last = p;
                1.0
            }
            PathEl::QuadTo(p1, p2) => {
                let m = (last.to_vec2() - 2.0 * p1.to_vec2() + p2.to_vec2()).hypot();
                last = p2;
                (0.25 * m / tolerance).sqrt().ceil().max(1.0)
            }
            PathEl::CurveTo(p1, p2, p3) => {
                let a = (last.to_vec2() - 2.0 * p1.to_vec2() + p2.to_vec2()).hypot();
                let b = (p1.to_vec2() - 2.0 * p2.to_vec2() + p3.to_vec2()).hypot();
                last = p3;
                (0.75 * a.max(b) / tolerance).sqrt().ceil().max(1.0)
            }
            PathEl::ClosePath => {
                last = start;
                1.0
            }
        };
    }
    // A NaN estimate (from non-finite control points) must not slip under the limit.
    if total.is_nan() { f64::INFINITY } else { total }
}

/// Flattens one path into polylines, one per subpath.
#[cfg(feature = "svg")]
fn flatten(bez: kurbo::BezPath, tolerance: f64, out: &mut Vec<Vec<DVec2>>) {
    let mut current: Vec<DVec2> = Vec::new();
    let mut start = DVec2::ZERO;
    kurbo::flatten(bez, tolerance, |el| match el {
        kurbo::PathEl::MoveTo(p) => {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            start = DVec2::new(p.x, p.y);
            current.push(start);
        }
        kurbo::PathEl::LineTo(p) => current.push(DVec2::new(p.x, p.y)),
        kurbo::PathEl::ClosePath => {
            if current.last() != Some(&start) {
                current.push(start);
            }
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
        }
        _ => {}
    });
    if current.len() >= 2 {
        out.push(current);
    }
}

/// A verdict on the orientation of a soup, from its signed area (`½ Σ p0 × p1`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// Most of the domain winds +1: as expected.
    Positive,
    /// Most of the domain winds −1: the input is probably reversed; use `--flip`.
    Negative,
    /// No enclosed area to speak of (open chains only, or cancelling rings).
    Undetermined,
}

/// Judges orientation: negative when the signed area is below `−1e-9` of the box area.
pub fn orientation_verdict(soup: &winding::Soup) -> Orientation {
    let b = soup.bbox();
    let box_area = if b.is_empty() {
        0.0
    } else {
        b.size().x * b.size().y
    };
    let a = soup.stats().signed_area;
    if a > 1e-9 * box_area {
        Orientation::Positive
    } else if a < -1e-9 * box_area {
        Orientation::Negative
    } else {
        Orientation::Undetermined
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geojson_polygon_rings_and_lines() {
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}},
          {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[2,2],[3,3]]}}]}"#;
        let lines = parse_geojson(text, "t.geojson").unwrap();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].len(), 4);
    }

    #[test]
    fn geojson_errors_name_the_feature_and_position() {
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}},
          {"type":"Feature","id":"bay","geometry":{"type":"LineString","coordinates":[[2,2],[3]]}}]}"#;
        let err = parse_geojson(text, "t.geojson").unwrap_err().to_string();
        assert_eq!(
            err,
            "t.geojson: feature 1 (id \"bay\"): position 1: [3] is not an [x, y] pair of numbers"
        );
        let text = r#"{"type":"Feature","geometry":{"type":"MultiPolygon","coordinates":[[[[0,0],[1,0],[0,1],[0,0]]],[[[0,0],[1,"x"]]]]}}"#;
        let err = parse_geojson(text, "t.geojson").unwrap_err().to_string();
        assert!(
            err.contains("the feature: part 1, part 0, position 1: [1,\"x\"]"),
            "{err}"
        );
        let err = parse_geojson(r#"{"type":"Circle","coordinates":[]}"#, "t.geojson")
            .unwrap_err()
            .to_string();
        assert!(err.contains("unknown geometry type \"Circle\""), "{err}");
        let err = parse_geojson("{", "t.geojson").unwrap_err().to_string();
        assert!(err.contains("not valid GeoJSON"), "{err}");
    }

    #[test]
    fn element_depth_counts_start_tags_only() {
        assert_eq!(element_depth("<svg><g><g/><g><rect/></g></g></svg>"), 3);
        assert_eq!(
            element_depth(
                "<?xml version=\"1.0\"?><!DOCTYPE svg [<!ENTITY a \"<g>\">]><!-- <g><g> -->\
                 <svg a='x>y'><![CDATA[<g><g><g>]]><g></g></svg>"
            ),
            2
        );
        let deep = format!("<svg>{}{}</svg>", "<g>".repeat(5000), "</g>".repeat(5000));
        assert_eq!(element_depth(&deep), 5001);
        assert!(
            parse_svg(&deep, "d.svg", &ReadOptions::default())
                .unwrap_err()
                .to_string()
                .contains("nest 5001 deep")
        );
    }

    #[test]
    fn a_ring_counter_clockwise_on_screen_winds_plus_one() {
        // On screen (y down) (0, 4) is the bottom-left corner: the path runs right along the
        // bottom, up the right side and left along the top, counter-clockwise to the eye.
        let text = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
          <path d="M 0 4 L 4 4 L 4 0 L 0 0 Z"/></svg>"#;
        let lines = parse_svg(text, "t.svg", &ReadOptions::default()).unwrap();
        let (soup, _) = winding::Soup::from_polylines(&lines).unwrap();
        let inside = glam::DVec2::new(2.0, -2.0);
        assert!((soup.winding_number(inside) - 1.0).abs() < 1e-12);
        assert_eq!(orientation_verdict(&soup), Orientation::Positive);
    }

    #[test]
    fn svg_is_flipped_to_y_up_and_curves_flattened() {
        let text = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
          <path d="M 0 0 L 4 0 L 4 4 Z" fill="black"/>
          <g transform="translate(5,5)"><circle cx="0" cy="0" r="2" fill="black"/></g></svg>"#;
        let options = ReadOptions {
            svg_tolerance: 1e-3,
            ..ReadOptions::default()
        };
        let lines = parse_svg(text, "t.svg", &options).unwrap();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0][1], DVec2::new(4.0, 0.0));
        assert_eq!(lines[0][2], DVec2::new(4.0, -4.0));
        // The circle: many points, all within the tolerance of radius 2 around (5, -5).
        assert!(lines[1].len() > 20);
        for p in &lines[1] {
            assert!((p.distance(DVec2::new(5.0, -5.0)) - 2.0).abs() < 2e-3);
        }
    }
}
