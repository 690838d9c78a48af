//! SVG pictures for people: cells shaded by volume fraction, retained cells, defects and
//! the input curves.
//!
//! Up to [`SvgOptions::vector_cell_limit`] cells the cells are vector rectangles, runs of
//! equal colour in a row merged into one `<rect>`; larger grids are rasterised at one pixel
//! per cell into a PNG embedded as a base64 `data:` URI, drawn with `image-rendering:
//! pixelated`, so a 4096² grid stays a picture of a few MB that any browser opens. Curves,
//! defect marks and the legend stay vector either way.
//!
//! In [`write_cells`] the boundary of the retained cells is outlined in black (runs along a
//! grid line merged into one segment).
//!
//! [`write_mesh`] draws any [`QuadMesh`] (a staircase or a fitted one) element by element
//! in the same colours, so pictures of the same cells before and after fitting compare.
//!
//! Colours: fractions (clamped to `[0, 1]`) run from white through light blue to dark blue.
//! In [`write_cells`] retained cells use the upper 80 % of that ramp (a retained cell of
//! fraction 0 is light blue, not white) and cells not retained are drawn at a quarter of the
//! strength, so retained cells stand out while the field stays visible. Curves are red, pinch points magenta
//! circles, dropped small components orange squares, cells added to fill pinch points green
//! squares.

use std::io::Write;

use bitvec::slice::BitSlice;
use glam::DVec2;
use vfgrid::{Grid, VolumeFractions};

use crate::b64::Base64;
use crate::defects::DefectReport;
use crate::error::{Error, check_len};
use crate::mesh::{FieldData, QuadMesh};
use crate::write::Out;

/// Options of the SVG pictures.
#[derive(Clone, Debug, PartialEq)]
pub struct SvgOptions {
    /// Width of the picture in pixels; the height follows the grid's aspect ratio.
    pub width: u32,
    /// Grids with more cells are rasterised (default 256² = 65 536).
    pub vector_cell_limit: usize,
    /// Colour steps of the vector cells (runs merge within a step), at least 2 (default 32).
    pub levels: u32,
    /// Curve stroke width in pixels.
    pub curve_width: f64,
    /// A title drawn at the top left, if any.
    pub title: Option<String>,
    /// [`write_cells`] outlines the retained cells in black unless the outline has more
    /// unit edges than this (default 2 000 000).
    pub outline_edge_limit: usize,
    /// Outline the cells whose fraction leaves `[0, 1]`: above 1 (overlapping or duplicated
    /// geometry) in vermilion, below 0 (reversed pieces) in purple, runs along a row merged
    /// (default off).
    pub mark_out_of_range: bool,
}

impl Default for SvgOptions {
    fn default() -> Self {
        SvgOptions {
            width: 1024,
            vector_cell_limit: 256 * 256,
            levels: 32,
            curve_width: 1.5,
            title: None,
            outline_edge_limit: 2_000_000,
            mark_out_of_range: false,
        }
    }
}

fn ramp(f: f64) -> [u8; 3] {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    const STOPS: [[f64; 3]; 3] = [
        [255.0, 255.0, 255.0],
        [107.0, 174.0, 214.0],
        [8.0, 48.0, 107.0],
    ];
    let (a, b, t) = if f < 0.5 {
        (STOPS[0], STOPS[1], f * 2.0)
    } else {
        (STOPS[1], STOPS[2], f * 2.0 - 1.0)
    };
    [0, 1, 2].map(|k| (a[k] + (b[k] - a[k]) * t).round() as u8)
}

fn faded(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| (255.0 - (255.0 - v as f64) * 0.25).round() as u8)
}

/// Everything a picture shows.
struct Scene<'a> {
    grid: &'a Grid,
    fractions: Option<&'a [f64]>,
    mask: Option<&'a BitSlice>,
    defects: Option<&'a DefectReport>,
    curves: &'a [Vec<DVec2>],
}

/// Writes the fraction field of `fractions` (every cell shaded, no mask) with `curves` drawn
/// over: the demo picture.
pub fn write_fractions<W: Write>(
    w: W,
    fractions: &VolumeFractions,
    curves: &[Vec<DVec2>],
    options: &SvgOptions,
) -> Result<(), Error> {
    let scene = Scene {
        grid: fractions.grid(),
        fractions: Some(fractions.values()),
        mask: None,
        defects: None,
        curves,
    };
    draw(w, &scene, options)
}

/// Writes the cells of `grid`: those in `mask` shaded by `fractions` (or solid dark blue
/// without fractions), the others faded; the defects of `defects` marked and `curves` drawn
/// over.
///
/// Errors when `mask` or `fractions` does not have one entry per cell.
pub fn write_cells<W: Write>(
    w: W,
    grid: &Grid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    defects: Option<&DefectReport>,
    curves: &[Vec<DVec2>],
    options: &SvgOptions,
) -> Result<(), Error> {
    check_len("mask", grid.len(), mask.len())?;
    if let Some(f) = fractions {
        check_len("fractions", grid.len(), f.len())?;
    }
    let scene = Scene {
        grid,
        fractions,
        mask: Some(mask),
        defects,
        curves,
    };
    draw(w, &scene, options)
}

impl Scene<'_> {
    /// The fraction shown: without fractions, 1 for retained cells and 0 for the others.
    fn value(&self, cell: usize) -> f64 {
        match (self.fractions, self.mask) {
            (Some(f), _) => f[cell],
            (None, Some(m)) => f64::from(u8::from(m[cell])),
            (None, None) => 1.0,
        }
    }

    fn colour(&self, cell: usize, levels: Option<u32>) -> [u8; 3] {
        let mut f = self.value(cell);
        if let Some(l) = levels {
            let steps = (l.max(2) - 1) as f64;
            f = (f.clamp(0.0, 1.0) * steps).round() / steps;
        }
        match self.mask {
            // Retained cells start at light blue, so that a retained cell of fraction 0 is
            // still seen.
            Some(m) if m[cell] => ramp(0.2 + 0.8 * f.clamp(0.0, 1.0)),
            Some(_) => faded(ramp(f)),
            None => ramp(f),
        }
    }
}

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn draw<W: Write>(w: W, s: &Scene, opt: &SvgOptions) -> Result<(), Error> {
    let g = s.grid;
    let (nx, ny) = (g.nx(), g.ny());
    let bb = g.bbox();
    let size = bb.size();
    let width = opt.width.max(16) as f64;
    let height = (width * size.y / size.x).max(1.0).round();
    let to_px = |p: DVec2| {
        DVec2::new(
            (p.x - bb.min.x) / size.x * width,
            (bb.max.y - p.y) / size.y * height,
        )
    };
    let cx = width / nx as f64;
    let cy = height / ny as f64;
    let mut o = Out::new(w);
    o.fmt(format_args!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n"
    ))?;
    o.fmt(format_args!(
        "<rect width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>\n"
    ))?;
    if g.len() <= opt.vector_cell_limit {
        // Cell units: x right, y up, one unit per cell.
        o.fmt(format_args!(
            "<g transform=\"matrix({cx} 0 0 {} 0 {height})\" shape-rendering=\"crispEdges\" stroke=\"none\">\n",
            -cy
        ))?;
        for j in 0..ny {
            let mut i = 0;
            while i < nx {
                let c = s.colour(j * nx + i, Some(opt.levels));
                let mut k = i + 1;
                while k < nx && s.colour(j * nx + k, Some(opt.levels)) == c {
                    k += 1;
                }
                if c != [255, 255, 255] {
                    o.fmt(format_args!(
                        "<rect x=\"{i}\" y=\"{j}\" width=\"{}\" height=\"1\" fill=\"{}\"/>\n",
                        k - i,
                        hex(c)
                    ))?;
                }
                i = k;
            }
        }
        o.str("</g>\n")?;
    } else {
        o.fmt(format_args!(
            "<image x=\"0\" y=\"0\" width=\"{width}\" height=\"{height}\" preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" xlink:href=\"data:image/png;base64,"
        ))?;
        let mut b64 = Base64::new(&mut o);
        raster(&mut b64, s)?;
        b64.finish()?;
        o.str("\"/>\n")?;
    }
    if let Some(mask) = s.mask {
        outline(&mut o, g, mask, opt.outline_edge_limit, &to_px)?;
    }
    let r = (0.4 * cx.min(cy)).max(3.0);
    if let Some(d) = s.defects {
        o.str("<g fill=\"none\" stroke-width=\"1.5\">\n")?;
        let cell_box = |o: &mut Out<W>, cell: usize, colour: &str| {
            let (i, j) = g.cell_coords(cell);
            let p = to_px(g.node(i, j + 1));
            o.fmt(format_args!(
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" stroke=\"{colour}\"/>\n",
                p.x,
                p.y,
                cx.max(2.0),
                cy.max(2.0)
            ))
        };
        for c in &d.small_components_found {
            for &cell in &c.cells {
                cell_box(&mut o, cell, "#ff7f0e")?;
            }
        }
        for f in &d.pinches_filled {
            cell_box(&mut o, f.cell, "#2ca02c")?;
        }
        for p in &d.pinches_found {
            let q = to_px(g.node(p.node.0, p.node.1));
            o.fmt(format_args!(
                "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r:.2}\" stroke=\"#d000d0\"/>\n",
                q.x, q.y
            ))?;
        }
        o.str("</g>\n")?;
    }
    let mut out_of_range = [0usize; 2];
    if let (true, Some(f)) = (opt.mark_out_of_range, s.fractions) {
        o.str("<g fill=\"none\" stroke-width=\"1.5\">\n")?;
        for (k, (colour, test)) in [
            ("#d55e00", (|v: f64| v > 1.0) as fn(f64) -> bool),
            ("#7b3294", |v: f64| v < 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            for j in 0..ny {
                let mut i = 0;
                while i < nx {
                    if !test(f[j * nx + i]) {
                        i += 1;
                        continue;
                    }
                    let start = i;
                    while i < nx && test(f[j * nx + i]) {
                        i += 1;
                    }
                    out_of_range[k] += i - start;
                    let p = to_px(g.node(start, j + 1));
                    o.fmt(format_args!(
                        "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" stroke=\"{colour}\"/>\n",
                        p.x,
                        p.y,
                        (cx * (i - start) as f64).max(2.0),
                        cy.max(2.0)
                    ))?;
                }
            }
        }
        o.str("</g>\n")?;
    }
    if !s.curves.is_empty() {
        o.fmt(format_args!(
            "<g fill=\"none\" stroke=\"#d62728\" stroke-width=\"{}\" stroke-linejoin=\"round\">\n",
            opt.curve_width
        ))?;
        for c in s.curves.iter().filter(|c| c.len() >= 2) {
            o.str("<polyline points=\"")?;
            for (k, &p) in c.iter().enumerate() {
                let q = to_px(p);
                if k > 0 {
                    o.str(" ")?;
                }
                o.fmt(format_args!("{:.2},{:.2}", q.x, q.y))?;
            }
            o.str("\"/>\n")?;
        }
        o.str("</g>\n")?;
    }
    let mut legend = Vec::new();
    if let Some(t) = &opt.title {
        legend.push(escape(t));
    }
    legend.push(format!(
        "{nx} x {ny} cells; shade = volume fraction 0 (white) to 1 (blue)"
    ));
    if opt.mark_out_of_range {
        legend.push(format!(
            "fraction above 1 (vermilion): {} cells; below 0 (purple): {} cells",
            out_of_range[0], out_of_range[1]
        ));
    }
    if let Some(d) = s.defects {
        legend.push(format!(
            "pinch points (magenta): {}; filled cells (green): {}; small components (orange): {}",
            d.pinches_found.len(),
            d.pinches_filled.len(),
            d.small_components_found.len()
        ));
    }
    finish_with_legend(o, &legend, width)
}

/// The boundary of the retained cells as one black path of unit segments, unless it has
/// more than `limit` edges.
fn outline<W: Write>(
    o: &mut Out<W>,
    g: &Grid,
    mask: &BitSlice,
    limit: usize,
    to_px: &impl Fn(DVec2) -> DVec2,
) -> Result<(), Error> {
    let (nx, ny) = (g.nx(), g.ny());
    let at = |i: usize, j: usize| mask[j * nx + i];
    // Horizontal edges on line j: between rows j - 1 and j; vertical on column line i.
    let h_edge = |i: usize, j: usize| (j > 0 && at(i, j - 1)) != (j < ny && at(i, j));
    let v_edge = |i: usize, j: usize| (i > 0 && at(i - 1, j)) != (i < nx && at(i, j));
    let mut count = 0;
    for j in 0..=ny {
        count += (0..nx).filter(|&i| h_edge(i, j)).count();
    }
    for i in 0..=nx {
        count += (0..ny).filter(|&j| v_edge(i, j)).count();
    }
    if count == 0 || count > limit {
        return Ok(());
    }
    o.str("<path fill=\"none\" stroke=\"#000000\" stroke-width=\"1\" d=\"")?;
    // Runs of edges along each grid line become one segment.
    for j in 0..=ny {
        let mut i = 0;
        while i < nx {
            if !h_edge(i, j) {
                i += 1;
                continue;
            }
            let start = i;
            while i < nx && h_edge(i, j) {
                i += 1;
            }
            let (a, b) = (to_px(g.node(start, j)), to_px(g.node(i, j)));
            o.fmt(format_args!("M{:.2} {:.2}H{:.2}", a.x, a.y, b.x))?;
        }
    }
    for i in 0..=nx {
        let mut j = 0;
        while j < ny {
            if !v_edge(i, j) {
                j += 1;
                continue;
            }
            let start = j;
            while j < ny && v_edge(i, j) {
                j += 1;
            }
            let (a, b) = (to_px(g.node(i, start)), to_px(g.node(i, j)));
            o.fmt(format_args!("M{:.2} {:.2}V{:.2}", a.x, a.y, b.y))?;
        }
    }
    o.str("\"/>\n")?;
    Ok(())
}

fn raster<W: Write>(w: W, s: &Scene) -> Result<(), Error> {
    let g = s.grid;
    let (nx, ny) = (g.nx(), g.ny());
    let io = |e: png::EncodingError| Error::from(std::io::Error::other(e));
    let mut enc = png::Encoder::new(w, nx as u32, ny as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().map_err(io)?;
    let mut stream = writer.stream_writer().map_err(io)?;
    let mut row = vec![0u8; 3 * nx];
    for j in (0..ny).rev() {
        for i in 0..nx {
            row[3 * i..3 * i + 3].copy_from_slice(&s.colour(j * nx + i, None));
        }
        stream.write_all(&row)?;
    }
    stream.finish().map_err(io)?;
    writer.finish().map_err(io)?;
    Ok(())
}

/// The legend lines at the top left, haloed so they read over any shading, then the end of
/// the document.
fn finish_with_legend<W: Write>(mut o: Out<W>, legend: &[String], width: f64) -> Result<(), Error> {
    let font = (width / 64.0).clamp(10.0, 48.0);
    o.fmt(format_args!(
        "<g font-family=\"sans-serif\" font-size=\"{font:.0}\" fill=\"#000000\" stroke=\"#ffffff\" stroke-width=\"{:.1}\" paint-order=\"stroke\">\n",
        font / 6.0
    ))?;
    for (k, line) in legend.iter().enumerate() {
        o.fmt(format_args!(
            "<text x=\"{:.0}\" y=\"{:.0}\">{line}</text>\n",
            font * 0.5,
            font * (1.3 * k as f64 + 1.3)
        ))?;
    }
    o.str("</g>\n</svg>\n")?;
    o.finish()?;
    Ok(())
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Options of [`write_mesh`].
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSvgOptions {
    /// Width of the picture in pixels; the height follows the window's aspect ratio.
    pub width: u32,
    /// The part of the plane drawn; `None`: the mesh's bounds grown by 2 % on every side and
    /// by the legend's height at the top.
    pub window: Option<vfgrid::BBox>,
    /// Elements whose scaled Jacobian is below this are filled orange (`None`: none).
    pub highlight_below: Option<f64>,
    /// Element edges are drawn only when elements are on average at least this many pixels
    /// wide (default 4).
    pub min_element_pixels: f64,
    /// Curve stroke width in pixels.
    pub curve_width: f64,
    /// A title drawn at the top left, if any.
    pub title: Option<String>,
}

impl Default for MeshSvgOptions {
    fn default() -> Self {
        MeshSvgOptions {
            width: 1024,
            window: None,
            highlight_below: None,
            min_element_pixels: 4.0,
            curve_width: 1.5,
            title: None,
        }
    }
}

/// Writes `mesh` as a picture: every element meeting the window filled by its
/// `volume_fraction` cell field when there is one (the ramp of [`write_cells`]' retained
/// cells; else one light blue), element edges in white when elements are large enough
/// on screen, elements below [`MeshSvgOptions::highlight_below`] orange, the boundary loops
/// black, and `curves` red on top (only the runs of segments meeting the window).
///
/// Elements of one colour share one `<path>`, so the file grows with the elements drawn,
/// about 60 bytes each.
pub fn write_mesh<W: Write>(
    w: W,
    mesh: &QuadMesh,
    curves: &[Vec<DVec2>],
    options: &MeshSvgOptions,
) -> Result<(), Error> {
    let window = match options.window {
        Some(b) => b,
        None => match mesh.bounds() {
            Some((lo, hi)) => {
                let pad = 0.02 * (hi - lo).max_element().max(f64::MIN_POSITIVE);
                let (lo, hi) = (lo - DVec2::splat(pad), hi + DVec2::splat(pad));
                // Room above the mesh for the legend lines.
                let width = options.width.max(16) as f64;
                let font = (width / 64.0).clamp(10.0, 48.0);
                let lines = 1.0 + f64::from(u8::from(options.title.is_some()));
                let legend = font * (1.3 * lines + 0.5) * (hi.x - lo.x) / width;
                vfgrid::BBox::new(lo, hi + DVec2::new(0.0, legend))
            }
            None => mesh.grid().bbox(),
        },
    };
    let size = window.size();
    let width = options.width.max(16) as f64;
    let height = if size.x > 0.0 {
        (width * size.y / size.x).max(1.0).round()
    } else {
        width
    };
    let to_px = |p: DVec2| {
        DVec2::new(
            (p.x - window.min.x) / size.x * width,
            (window.max.y - p.y) / size.y * height,
        )
    };
    let nodes = mesh.nodes();
    let fractions: Option<&[f64]> = mesh
        .cell_fields()
        .iter()
        .find(|f| f.name == "volume_fraction")
        .and_then(|f| match &f.data {
            FieldData::F64(v) => Some(v.as_slice()),
            FieldData::I64(_) => None,
        });
    let visible = |q: &[u32; 4]| {
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for &v in q {
            lo = lo.min(nodes[v as usize]);
            hi = hi.max(nodes[v as usize]);
        }
        hi.x >= window.min.x && hi.y >= window.min.y && lo.x <= window.max.x && lo.y <= window.max.y
    };
    const LEVELS: f64 = 31.0;
    let mut by_colour: std::collections::BTreeMap<[u8; 3], String> = Default::default();
    let mut shown = 0usize;
    let mut extent = 0.0;
    let mut low = 0usize;
    for (e, q) in mesh.quads().iter().enumerate() {
        if !visible(q) {
            continue;
        }
        shown += 1;
        let p = q.map(|v| to_px(nodes[v as usize]));
        extent += (p[2] - p[0]).length();
        let bad = options
            .highlight_below
            .is_some_and(|t| crate::quality::scaled_jacobian(q.map(|v| nodes[v as usize])) < t);
        let colour = if bad {
            low += 1;
            [255, 127, 14]
        } else {
            let f = fractions.map_or(0.5, |v| (v[e].clamp(0.0, 1.0) * LEVELS).round() / LEVELS);
            ramp(0.2 + 0.8 * f)
        };
        let path = by_colour.entry(colour).or_default();
        use std::fmt::Write as _;
        let _ = write!(
            path,
            "M{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}L{:.2} {:.2}Z",
            p[0].x, p[0].y, p[1].x, p[1].y, p[2].x, p[2].y, p[3].x, p[3].y
        );
    }
    let edges = shown > 0 && extent / shown as f64 >= options.min_element_pixels;
    let mut o = Out::new(w);
    o.fmt(format_args!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\">\n"
    ))?;
    o.fmt(format_args!(
        "<rect width=\"{width}\" height=\"{height}\" fill=\"#ffffff\"/>\n"
    ))?;
    let stroke = if edges {
        "stroke=\"#ffffff\" stroke-width=\"0.7\" stroke-linejoin=\"round\""
    } else {
        "stroke=\"none\""
    };
    o.fmt(format_args!("<g {stroke}>\n"))?;
    for (colour, path) in &by_colour {
        o.fmt(format_args!(
            "<path fill=\"{}\" d=\"{path}\"/>\n",
            hex(*colour)
        ))?;
    }
    o.str("</g>\n")?;
    let meets = |a: DVec2, b: DVec2| {
        a.x.max(b.x) >= window.min.x
            && a.y.max(b.y) >= window.min.y
            && a.x.min(b.x) <= window.max.x
            && a.y.min(b.y) <= window.max.y
    };
    // The loops' sides that meet the window, as runs.
    o.str("<path fill=\"none\" stroke=\"#000000\" stroke-width=\"1.2\" stroke-linejoin=\"round\" d=\"")?;
    for l in mesh.loops() {
        let mut open = false;
        for &side in &l.sides {
            let [a, b] = mesh.side_nodes(side).map(|v| nodes[v as usize]);
            if !meets(a, b) {
                open = false;
                continue;
            }
            if !open {
                let p = to_px(a);
                o.fmt(format_args!("M{:.2} {:.2}", p.x, p.y))?;
                open = true;
            }
            let q = to_px(b);
            o.fmt(format_args!("L{:.2} {:.2}", q.x, q.y))?;
        }
    }
    o.str("\"/>\n")?;
    if !curves.is_empty() {
        o.fmt(format_args!(
            "<g fill=\"none\" stroke=\"#d62728\" stroke-width=\"{}\" stroke-linejoin=\"round\">\n",
            options.curve_width
        ))?;
        // Only the runs of segments whose boxes meet the window.
        for c in curves.iter().filter(|c| c.len() >= 2) {
            let mut k = 0;
            while k + 1 < c.len() {
                if !meets(c[k], c[k + 1]) {
                    k += 1;
                    continue;
                }
                o.str("<polyline points=\"")?;
                let q = to_px(c[k]);
                o.fmt(format_args!("{:.2},{:.2}", q.x, q.y))?;
                while k + 1 < c.len() && meets(c[k], c[k + 1]) {
                    let q = to_px(c[k + 1]);
                    o.fmt(format_args!(" {:.2},{:.2}", q.x, q.y))?;
                    k += 1;
                }
                o.str("\"/>\n")?;
            }
        }
        o.str("</g>\n")?;
    }
    let mut legend = Vec::new();
    if let Some(t) = &options.title {
        legend.push(escape(t));
    }
    let mut line = format!(
        "{} nodes, {} elements ({} drawn); shade = volume fraction",
        mesh.num_nodes(),
        mesh.num_elements(),
        shown
    );
    if let Some(t) = options.highlight_below {
        line.push_str(&format!("; orange: scaled Jacobian < {t} ({low})"));
    }
    legend.push(escape(&line));
    finish_with_legend(o, &legend, width)
}
