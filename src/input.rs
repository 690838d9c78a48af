//! Reading inputs: segment-soup text, GeoJSON, SVG and volume-fraction `.npy` grids.
//!
//! # Orientation
//! Winding numbers depend on orientation: a counter-clockwise ring (y up) winds +1.
//! - GeoJSON (RFC 7946) orders polygon exteriors counter-clockwise and holes clockwise (the
//!   right-hand rule), so a valid polygon winds +1 inside and 0 in its holes. LineStrings
//!   keep their direction; the domain should be on their left.
//! - SVG's user space has y *down*. vfmesh maps it to y up by negating y, so a ring that is
//!   clockwise on screen is counter-clockwise (+1) here; the shared fixtures, drawn inside
//!   `scale(1,-1)`, come back in their own y-up coordinates. Curves are flattened to
//!   polylines within a stated tolerance. usvg stores coordinates in `f32`: about 7
//!   significant digits.
//! - Wrongly oriented input (most of the domain winds −1) is reported by
//!   [`orientation_verdict`]; `Pipeline::flip` reverses it.

use std::path::Path;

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

/// Reads `path` in `format` (from the extension when `None`).
///
/// # Tolerance
/// `svg_tolerance` bounds the distance between a flattened polyline and the SVG curve it
/// replaces, in SVG user units ([`DEFAULT_SVG_TOLERANCE`] suits the fixtures); the number of
/// segments per curve grows like `tolerance^(-1/2)`.
pub fn read_input(
    path: &Path,
    format: Option<InputFormat>,
    svg_tolerance: f64,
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
    let read_error = |source| Error::Read {
        path: path.to_path_buf(),
        source,
    };
    match format {
        InputFormat::Npy => {
            let bytes = std::fs::read(path).map_err(read_error)?;
            let sidecar_path = format!("{}.json", path.display());
            let sidecar = match std::fs::read_to_string(&sidecar_path) {
                Ok(text) => Some(text),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
                Err(source) => {
                    return Err(Error::Read {
                        path: sidecar_path.into(),
                        source,
                    });
                }
            };
            let fractions = vfgrid::npy::read_npy(&bytes[..], sidecar.as_deref())
                .map_err(|e| e.with_path(path))?;
            Ok(Input::Fractions(fractions))
        }
        _ => {
            let text = std::fs::read_to_string(path).map_err(read_error)?;
            let polylines = match format {
                InputFormat::Text => crate::parse_soup_text(&text, path)?,
                InputFormat::GeoJson => parse_geojson(&text, path)?,
                InputFormat::Svg => parse_svg(&text, path, svg_tolerance)?,
                InputFormat::Npy => unreachable!("handled above"),
            };
            Ok(Input::Geometry(polylines))
        }
    }
}

fn parse_error(origin: &Path, message: String) -> Error {
    Error::Invalid {
        path: origin.to_path_buf(),
        message,
    }
}

/// Polylines of a GeoJSON text: every ring of every Polygon and MultiPolygon, every
/// LineString and MultiLineString, in Features, FeatureCollections and
/// GeometryCollections. Points are ignored. Non-finite or short positions are errors naming
/// the feature.
pub fn parse_geojson(text: &str, origin: impl AsRef<Path>) -> Result<Vec<Vec<DVec2>>, Error> {
    let origin = origin.as_ref();
    let geojson: geojson::GeoJson = text
        .parse()
        .map_err(|e| parse_error(origin, format!("not valid GeoJSON: {e}")))?;
    let mut polylines = Vec::new();
    let mut add = |where_: &str, geometry: &geojson::Geometry| -> Result<(), Error> {
        collect_geometry(&geometry.value, where_, origin, &mut polylines)
    };
    match &geojson {
        geojson::GeoJson::Geometry(g) => add("geometry", g)?,
        geojson::GeoJson::Feature(f) => {
            if let Some(g) = &f.geometry {
                add("feature", g)?;
            }
        }
        geojson::GeoJson::FeatureCollection(fc) => {
            for (k, f) in fc.features.iter().enumerate() {
                if let Some(g) = &f.geometry {
                    add(&format!("feature {k}"), g)?;
                }
            }
        }
    }
    Ok(polylines)
}

fn collect_geometry(
    value: &geojson::Value,
    where_: &str,
    origin: &Path,
    out: &mut Vec<Vec<DVec2>>,
) -> Result<(), Error> {
    let line = |positions: &[Vec<f64>]| -> Result<Vec<DVec2>, Error> {
        positions
            .iter()
            .enumerate()
            .map(|(k, p)| {
                if p.len() < 2 || !p[0].is_finite() || !p[1].is_finite() {
                    Err(parse_error(
                        origin,
                        format!("{where_}, position {k}: {p:?} is not a finite [x, y]"),
                    ))
                } else {
                    Ok(DVec2::new(p[0], p[1]))
                }
            })
            .collect()
    };
    use geojson::Value as V;
    match value {
        V::Point(_) | V::MultiPoint(_) => {}
        V::LineString(ls) => out.push(line(ls)?),
        V::MultiLineString(lss) => {
            for ls in lss {
                out.push(line(ls)?);
            }
        }
        V::Polygon(rings) => {
            for r in rings {
                out.push(line(r)?);
            }
        }
        V::MultiPolygon(polys) => {
            for rings in polys {
                for r in rings {
                    out.push(line(r)?);
                }
            }
        }
        V::GeometryCollection(gs) => {
            for g in gs {
                collect_geometry(&g.value, where_, origin, out)?;
            }
        }
    }
    Ok(())
}

/// Polylines of an SVG document: every path, polyline, polygon, rect, circle and ellipse
/// (usvg turns shapes into paths and applies transforms and groups), each subpath one
/// polyline, curves flattened within `tolerance` user units, y negated (see the module docs).
pub fn parse_svg(
    text: &str,
    origin: impl AsRef<Path>,
    tolerance: f64,
) -> Result<Vec<Vec<DVec2>>, Error> {
    let origin = origin.as_ref();
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(parse_error(
            origin,
            format!("SVG flattening tolerance {tolerance} is not positive"),
        ));
    }
    let tree = usvg::Tree::from_str(text, &usvg::Options::default())
        .map_err(|e| parse_error(origin, format!("not valid SVG: {e}")))?;
    // usvg maps the viewBox onto the viewport (width × height); undo that mapping so that
    // coordinates stay in user units, the document's own units.
    let to_user = viewport_transform(text, tree.size())
        .and_then(|t| t.invert())
        .unwrap_or_default();
    let mut polylines = Vec::new();
    collect_group(tree.root(), to_user, tolerance, &mut polylines);
    Ok(polylines)
}

/// The transform from the root `viewBox` to the viewport, per SVG 1.1 §7.8
/// (`preserveAspectRatio` alignment with `meet` or `slice`, or `none`); `None` without a
/// valid `viewBox`.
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

fn collect_group(
    group: &usvg::Group,
    to_user: usvg::Transform,
    tolerance: f64,
    out: &mut Vec<Vec<DVec2>>,
) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => collect_group(g, to_user, tolerance, out),
            usvg::Node::Path(p) => collect_path(p, to_user, tolerance, out),
            _ => {}
        }
    }
}

fn collect_path(
    path: &usvg::Path,
    to_user: usvg::Transform,
    tolerance: f64,
    out: &mut Vec<Vec<DVec2>>,
) {
    let t = to_user.pre_concat(path.abs_transform());
    // Transform in f64, then y up.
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
    fn geojson_errors_name_the_feature() {
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[2,2],[3]]}}]}"#;
        let err = parse_geojson(text, "t.geojson").unwrap_err().to_string();
        assert!(err.starts_with("t.geojson: not valid GeoJSON: "), "{err}");
        let err = parse_geojson("{", "t.geojson").unwrap_err().to_string();
        assert!(err.contains("not valid GeoJSON"), "{err}");
    }

    #[test]
    fn svg_is_flipped_to_y_up_and_curves_flattened() {
        let text = r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">
          <path d="M 0 0 L 4 0 L 4 4 Z" fill="black"/>
          <g transform="translate(5,5)"><circle cx="0" cy="0" r="2" fill="black"/></g></svg>"#;
        let lines = parse_svg(text, "t.svg", 1e-3).unwrap();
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
