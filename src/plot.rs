//! Pictures for people: the persistence diagram, barcode and Betti curve of a run, and the
//! Betti numbers of a sweep, as SVG.
//!
//! Axes run over the thresholds a user can choose, parameter `1 − fraction` in `[0, 1]` as
//! the note's figure 3 draws it. A diagram of millions of pairs stays a small picture: points
//! are binned to the pixels they would cover, one mark per occupied pixel and dimension.

use std::fmt::Write as _;

use dualcomplex::VfDiagram;

use crate::sweep::{SweepRow, by_refinement};

/// Colour-blind-safe pair (blue and orange, Okabe–Ito) for components and holes.
const COLOURS: [&str; 2] = ["#0072B2", "#E69F00"];

/// A small SVG writer: the document and the handful of elements the plots use.
struct Svg(String);

impl Svg {
    fn new(width: f64, height: f64) -> Svg {
        Svg(format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" \
             font-family=\"sans-serif\" font-size=\"12\">\n\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        ))
    }

    fn text(&mut self, x: f64, y: f64, anchor: &str, fill: &str, text: &str) {
        let _ = writeln!(
            self.0,
            "<text x=\"{x:.1}\" y=\"{y:.1}\" text-anchor=\"{anchor}\" fill=\"{fill}\">{text}</text>"
        );
    }

    fn frame(&mut self, x: f64, y: f64, size: f64) {
        let _ = writeln!(
            self.0,
            "<rect x=\"{x}\" y=\"{y}\" width=\"{size}\" height=\"{size}\" fill=\"none\" stroke=\"#888\"/>"
        );
    }

    fn line(&mut self, a: (f64, f64), b: (f64, f64), stroke: &str, width: f64) {
        let _ = writeln!(
            self.0,
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{stroke}\" stroke-width=\"{width}\"/>",
            a.0, a.1, b.0, b.1
        );
    }

    fn dot(&mut self, x: f64, y: f64, r: f64, fill: &str) {
        let _ = writeln!(
            self.0,
            "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{r}\" fill=\"{fill}\" fill-opacity=\"0.7\"/>"
        );
    }

    /// Tick labels 0, 0.25, ..., 1 along an axis from `at(0)` to `at(1)`.
    fn ticks(&mut self, at: impl Fn(f64) -> (f64, f64), anchor: &str) {
        for k in 0..=4 {
            let p = k as f64 / 4.0;
            let (x, y) = at(p);
            self.text(x, y, anchor, "#555", &format!("{p:.2}"));
        }
    }

    fn finish(mut self) -> String {
        self.0.push_str("</svg>\n");
        self.0
    }
}

/// The diagram (parameter `1 − fraction`, as the note's figure 3), the barcode of the 60 most
/// persistent features, and the Betti curve over the thresholds `(0, 1]`, side by side.
pub fn diagram_svg(d: &VfDiagram) -> String {
    const SIZE: f64 = 380.0;
    const PAD: f64 = 50.0;
    const TOP: f64 = 40.0;
    let width = 3.0 * (SIZE + 2.0 * PAD);
    let mut s = Svg::new(width, SIZE + TOP + 60.0);
    // Diagram: x = 1 − birth, y = 1 − death (the top edge for the essential component).
    let to_x = |p: f64| PAD + p.clamp(0.0, 1.0) * SIZE;
    let to_y = |p: f64| TOP + SIZE - p.clamp(0.0, 1.0) * SIZE;
    s.text(
        PAD,
        22.0,
        "start",
        "black",
        "persistence diagram, parameter 1 − volume fraction",
    );
    s.frame(PAD, TOP, SIZE);
    s.line((to_x(0.0), to_y(0.0)), (to_x(1.0), to_y(1.0)), "#bbb", 1.0);
    s.ticks(|p| (to_x(p), TOP + SIZE + 16.0), "middle");
    s.ticks(|p| (PAD - 4.0, to_y(p) + 4.0), "end");
    s.text(
        PAD + SIZE / 2.0,
        TOP + SIZE + 34.0,
        "middle",
        "black",
        "birth",
    );
    let _ = writeln!(
        s.0,
        "<text x=\"12\" y=\"{0:.1}\" transform=\"rotate(-90 12 {0:.1})\" text-anchor=\"middle\">death</text>",
        TOP + SIZE / 2.0
    );
    // One mark per occupied pixel and dimension, so millions of pairs stay a small picture.
    let bins = SIZE as usize;
    let mut seen = vec![[false; 2]; bins * bins];
    for iv in d.iter() {
        let dim = usize::from(iv.dim.min(1));
        let (b, dd) = (1.0 - iv.birth, iv.death.map_or(1.0, |x| 1.0 - x));
        let bin = |p: f64| ((p.clamp(0.0, 1.0) * (bins - 1) as f64).round()) as usize;
        let cell = &mut seen[bin(dd) * bins + bin(b)][dim];
        if !std::mem::replace(cell, true) {
            s.dot(to_x(b), to_y(dd), 2.5, COLOURS[dim]);
        }
    }
    let _ = writeln!(
        s.0,
        "<text x=\"{PAD}\" y=\"{:.1}\"><tspan fill=\"{}\">● H0 components</tspan>   <tspan fill=\"{}\">● H1 holes</tspan>   (top edge: never dies)</text>",
        TOP + SIZE + 52.0,
        COLOURS[0],
        COLOURS[1]
    );
    // Barcode of the most persistent features.
    let x0 = SIZE + 3.0 * PAD;
    let bar = |p: f64| x0 + p.clamp(0.0, 1.0) * SIZE;
    s.text(
        x0,
        22.0,
        "start",
        "black",
        "barcode: the 60 most persistent features",
    );
    for (k, iv) in d.most_persistent(60, None).iter().enumerate() {
        let y = TOP + 6.0 * k as f64 + 3.0;
        let (a, b) = (1.0 - iv.birth, iv.death.map_or(1.0, |x| 1.0 - x));
        s.line(
            (bar(a), y),
            (bar(b), y),
            COLOURS[usize::from(iv.dim.min(1))],
            4.0,
        );
    }
    s.ticks(|p| (bar(p), TOP + SIZE + 16.0), "middle");
    // Betti curve: b0 and b1 against 1 − threshold over the ranges of (0, 1].
    let x0 = 2.0 * (SIZE + 2.0 * PAD) + PAD;
    let ranges = d.ranges();
    let b_max = ranges
        .iter()
        .map(|r| r.b0.max(r.b1))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let cx = |p: f64| x0 + p.clamp(0.0, 1.0) * SIZE;
    let cy = |b: usize| TOP + SIZE - b as f64 / b_max * SIZE;
    s.text(
        x0,
        22.0,
        "start",
        "black",
        "Betti curve: b0 (blue), b1 (orange) against 1 − threshold",
    );
    s.frame(x0, TOP, SIZE);
    for (dim, colour) in COLOURS.iter().enumerate() {
        let mut path = format!("M{:.2},{:.2}", cx(0.0), cy(0));
        for r in &ranges {
            let b = if dim == 0 { r.b0 } else { r.b1 };
            let _ = write!(path, "V{:.2}H{:.2}", cy(b), cx(1.0 - r.above));
        }
        let _ = writeln!(
            s.0,
            "<path d=\"{path}\" stroke=\"{colour}\" stroke-width=\"1.5\" fill=\"none\"/>"
        );
    }
    s.ticks(|p| (cx(p), TOP + SIZE + 16.0), "middle");
    s.text(x0 - 4.0, TOP + 4.0, "end", "#555", &format!("{b_max}"));
    s.text(x0 - 4.0, TOP + SIZE + 4.0, "end", "#555", "0");
    s.finish()
}

/// A plot of a sweep: for each cell size (decreasing to the right) the Betti numbers at
/// `threshold` of every grid shift.
pub fn sweep_svg(rows: &[SweepRow], threshold: f64) -> String {
    let rows = by_refinement(rows);
    let (w, h, pad) = (640.0, 360.0, 50.0);
    let max_b = rows
        .iter()
        .flat_map(|r| r.betti_by_offset.iter().map(|b| b[0].max(b[1])))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let n = rows.len().max(2) as f64 - 1.0;
    let x = |k: usize| pad + k as f64 / n * (w - 2.0 * pad);
    let y = |b: usize| h - pad - b as f64 / max_b * (h - 2.0 * pad);
    let mut s = Svg::new(w, h);
    s.text(
        pad,
        20.0,
        "start",
        "black",
        &format!(
            "b0 (blue) and b1 (orange) at fraction &gt;= {threshold}, cell size decreasing to the right; one dot per grid shift"
        ),
    );
    for (k, r) in rows.iter().enumerate() {
        s.text(
            x(k),
            h - pad + 16.0,
            "middle",
            "black",
            &r.cell_size.to_string(),
        );
        for b in &r.betti_by_offset {
            s.dot(x(k) - 3.0, y(b[0]), 3.0, COLOURS[0]);
            s.dot(x(k) + 3.0, y(b[1]), 3.0, COLOURS[1]);
        }
    }
    s.text(10.0, pad, "start", "black", &max_b.to_string());
    s.text(10.0, h - pad, "start", "black", "0");
    s.finish()
}
