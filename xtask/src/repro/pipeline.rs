//! The real pipeline on exact geometry, and the pictures: every figure goes through here.
//!
//! Closed rings → [`vfmesh::Pipeline`] on a given grid (exact or sampled volume fractions) →
//! its diagram (Betti numbers at [`THRESHOLD`]) and, as a cross-check,
//! `quadout::defects::component_labels` of the retained cells. The two component counts
//! must agree, or the run is an error: the repro measures the product's pipeline, it does
//! not re-implement it.

use anyhow::{Context, bail, ensure};
use bitvec::prelude::{BitSlice, BitVec};
use dualcomplex::VfDiagram;
use glam::DVec2;
use quadout::defects::{DefectReport, SmallComponent};
use quadout::svg::SvgOptions;
use vfgrid::{Grid, Method};
use vfmesh::{GridSpec, Pipeline};
use winding::Soup;

/// A cell is retained when its fraction is `>=` this (the note's one-half).
pub const THRESHOLD: f64 = 0.5;

/// Counter-clockwise closed ring through `points` (the first point is repeated at the end).
///
/// # Panics
/// When the points are not counter-clockwise: constructions are written CCW (material on
/// the left), and a clockwise one would be a bug in the construction, not in the data.
pub fn ring(points: &[DVec2]) -> Vec<DVec2> {
    let n = points.len();
    let twice_area: f64 = (0..n)
        .map(|k| points[k].perp_dot(points[(k + 1) % n]))
        .sum();
    assert!(
        twice_area > 0.0,
        "construction rings are counter-clockwise (material on the left)"
    );
    let mut r = points.to_vec();
    r.push(points[0]);
    r
}

/// A construction: closed rings, checked clean once (any soup warning is an error).
#[derive(Clone, Debug)]
pub struct Geometry {
    rings: Vec<Vec<DVec2>>,
}

/// The construction of `rings`; any warning is an error (the constructions are clean).
pub fn soup(rings: &[Vec<DVec2>]) -> anyhow::Result<Geometry> {
    let (_, warnings) = Soup::from_polylines(rings).context("building the soup")?;
    ensure!(
        warnings.is_empty(),
        "construction soup has warnings: {warnings:?}"
    );
    Ok(Geometry {
        rings: rings.to_vec(),
    })
}

/// The product's pipeline on `grid`.
fn run(geometry: &Geometry, grid: Grid, method: Method) -> anyhow::Result<vfmesh::Run> {
    Pipeline::new(geometry.rings.clone(), GridSpec::Given(grid))
        .method(method)
        .run()
        .context("the pipeline")
}

/// The volume fraction of one cell `(i, j)` of `grid`, through the pipeline.
pub fn cell_fraction(
    geometry: &Geometry,
    grid: &Grid,
    i: usize,
    j: usize,
    method: Method,
) -> anyhow::Result<f64> {
    let one = Grid::from_origin(grid.node(i, j), grid.cell_size(), 1, 1).context("cell")?;
    Ok(run(geometry, one, method)?.fractions.values()[0])
}

/// What the pipeline says about one grid.
pub struct Measured {
    /// The grid.
    pub grid: Grid,
    /// Volume fraction per cell, row-major.
    pub values: Vec<f64>,
    /// Retained cells (fraction `>=` [`THRESHOLD`]).
    pub mask: BitVec,
    /// `[b0, b1]` of the retained cells, from the persistence diagram.
    pub betti: [usize; 2],
    /// Component of each retained cell (`u32::MAX` for the others), from `quadout`.
    pub labels: Vec<u32>,
    /// The persistence diagram.
    pub diagram: VfDiagram,
}

impl Measured {
    /// The fraction of cell `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[self.grid.cell_index(i, j)]
    }

    /// Cells of each component, by label.
    pub fn component_cells(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); self.betti[0]];
        for (cell, &l) in self.labels.iter().enumerate() {
            if l != u32::MAX {
                out[l as usize].push(cell);
            }
        }
        out
    }
}

/// Volume fractions of `geometry` on `grid` by `method`, then the topology of the retained
/// cells.
pub fn measure(geometry: &Geometry, grid: Grid, method: Method) -> anyhow::Result<Measured> {
    let run = run(geometry, grid, method)?;
    let diagram = run.diagram().context("persistence")?.clone();
    let betti = diagram.betti(THRESHOLD);
    let grid = *run.fractions.grid();
    let values = run.fractions.into_values();
    let mask: BitVec = values.iter().map(|&f| f >= THRESHOLD).collect();
    let (labels, count) =
        quadout::defects::component_labels(&grid, &mask).context("component labels")?;
    if count != betti[0] {
        bail!(
            "pipeline disagreement on a {} x {} grid: persistence says b0 = {}, component labels say {count}",
            grid.nx(),
            grid.ny(),
            betti[0]
        );
    }
    Ok(Measured {
        grid,
        values,
        mask,
        betti,
        labels,
        diagram,
    })
}

/// One SVG picture, with its pixel size and the label drawn above it.
pub struct Panel {
    /// The label.
    pub label: String,
    /// The SVG document.
    pub svg: String,
    /// Width in pixels.
    pub width: f64,
    /// Height in pixels.
    pub height: f64,
}

/// A picture of `m` like the note's: retained cells shaded (outlined in black), open cells
/// faded, `curves` in red, and the cells of `marked` components boxed in orange.
pub fn panel(
    m: &Measured,
    curves: &[Vec<DVec2>],
    title: String,
    marked: &[Vec<usize>],
    width: u32,
) -> anyhow::Result<Panel> {
    panel_cells(&m.grid, &m.mask, &m.values, curves, title, marked, width)
}

/// [`panel`] for any grid, mask and shading values.
pub fn panel_cells(
    grid: &Grid,
    mask: &BitSlice,
    values: &[f64],
    curves: &[Vec<DVec2>],
    title: String,
    marked: &[Vec<usize>],
    width: u32,
) -> anyhow::Result<Panel> {
    let report = DefectReport {
        small_components_found: marked
            .iter()
            .map(|c| SmallComponent { cells: c.clone() })
            .collect(),
        ..DefectReport::default()
    };
    let options = SvgOptions {
        width,
        ..SvgOptions::default()
    };
    let mut bytes = Vec::new();
    quadout::svg::write_cells(
        &mut bytes,
        grid,
        mask,
        Some(values),
        (!marked.is_empty()).then_some(&report),
        curves,
        &options,
    )
    .context("drawing the svg")?;
    let svg = String::from_utf8(bytes).context("svg is utf-8")?;
    let size = grid.bbox().size();
    let w = f64::from(width.max(16));
    Ok(Panel {
        label: title,
        svg,
        width: w,
        height: (w * size.y / size.x).max(1.0).round(),
    })
}

/// Panels side by side, `columns` per row, each under its label, all under a caption.
pub fn compose(panels: &[Panel], columns: usize, caption: &str) -> String {
    const GAP: f64 = 12.0;
    const HEAD: f64 = 28.0;
    const LABEL: f64 = 18.0;
    let columns = columns.max(1);
    let col_width = panels.iter().map(|p| p.width).fold(0.0, f64::max);
    let mut row_heights = Vec::new();
    for row in panels.chunks(columns) {
        row_heights.push(LABEL + row.iter().map(|p| p.height).fold(0.0, f64::max));
    }
    let total_w = GAP + columns.min(panels.len()) as f64 * (col_width + GAP);
    let total_h = HEAD + row_heights.iter().map(|h| h + GAP).sum::<f64>();
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"{total_w}\" height=\"{total_h}\" viewBox=\"0 0 {total_w} {total_h}\">\n<rect width=\"{total_w}\" height=\"{total_h}\" fill=\"#ffffff\"/>\n<text x=\"{GAP}\" y=\"20\" font-family=\"sans-serif\" font-size=\"16\">{}</text>\n",
        escape(caption)
    );
    let mut y = HEAD;
    for (r, row) in panels.chunks(columns).enumerate() {
        for (c, p) in row.iter().enumerate() {
            let x = GAP + c as f64 * (col_width + GAP);
            out.push_str(&format!(
                "<text x=\"{x}\" y=\"{}\" font-family=\"sans-serif\" font-size=\"13\">{}</text>\n",
                y + LABEL - 5.0,
                escape(&p.label)
            ));
            // Nested <svg> elements clip to their own viewport.
            let py = y + LABEL;
            let body = p
                .svg
                .replacen("<svg ", &format!("<svg x=\"{x}\" y=\"{py}\" "), 1);
            out.push_str(&body);
        }
        y += row_heights[r] + GAP;
    }
    out.push_str("</svg>\n");
    out
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `x` rounded to 9 decimals, so that summary.json does not depend on the last bits of a
/// platform's libm.
pub fn r9(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 { 0.0 } else { r }
}

/// A markdown table (`|` in a cell is escaped).
pub fn table(headers: &[&str], rows: &[Vec<String>]) -> String {
    let cell = |c: &str| c.replace('|', "\\|");
    let head: Vec<String> = headers.iter().map(|h| cell(h)).collect();
    let mut s = format!("| {} |\n|", head.join(" | "));
    for _ in headers {
        s.push_str("---|");
    }
    s.push('\n');
    for row in rows {
        let row: Vec<String> = row.iter().map(|c| cell(c)).collect();
        s.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    s
}
