//! What the pipeline tells the analyst, as serde types: the diagram JSON, threshold
//! intervals of constant topology, choosing a threshold by Betti numbers, and keeping only
//! the most persistent features.

use bitvec::vec::BitVec;
use serde::Serialize;

use crate::{Error, Run};

/// The grid, as the diagram JSON describes it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridInfo {
    /// `[xmin, ymin, xmax, ymax]`.
    pub bbox: [f64; 4],
    /// `[nx, ny]`.
    pub cells: [usize; 2],
    /// `"exact"`, `"sampled"` or `"given"`.
    pub method: &'static str,
    /// Samples per axis for `"sampled"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
}

/// One persistence pair in volume-fraction units (`birth >= death`; `death` null when
/// essential).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pair {
    /// 0: component, 1: hole.
    pub dim: u8,
    /// Fraction at which the feature appears while lowering the threshold.
    pub birth: f64,
    /// Fraction at which it disappears, `None` for the essential component.
    pub death: Option<f64>,
    /// `[i, j]` of the cell that creates it.
    pub birth_cell: [usize; 2],
    /// `[i, j]` of the cell that destroys it.
    pub death_cell: Option<[usize; 2]>,
}

/// A range of thresholds over which the Betti numbers are constant: every `t` with
/// `above < t <= at_most` (`above` null: down to and including every cell).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BettiInterval {
    /// Highest threshold of the range (inclusive).
    pub at_most: f64,
    /// The next lower event (exclusive), `None` for the last range.
    pub above: Option<f64>,
    /// Components.
    pub b0: usize,
    /// Holes.
    pub b1: usize,
}

impl BettiInterval {
    /// Width of the range (`at_most − above`; for the last range, down to the lowest fraction).
    pub fn width(&self, lowest: f64) -> f64 {
        self.at_most - self.above.unwrap_or(lowest)
    }

    /// A threshold inside the range: the middle, or `at_most` for the last range.
    pub fn representative_threshold(&self) -> f64 {
        match self.above {
            Some(lo) => 0.5 * (lo + self.at_most),
            None => self.at_most,
        }
    }
}

/// The diagram JSON: stable and documented in the README.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiagramReport {
    /// The grid.
    pub grid: GridInfo,
    /// Always `">="`: a cell is retained at `t` when its fraction is at least `t`.
    pub threshold_convention: &'static str,
    /// Pairs of nonzero persistence.
    pub pairs: Vec<Pair>,
    /// Zero-persistence pairs left out, `[dim 0, dim 1]`.
    pub zero_persistence: [usize; 2],
    /// Threshold ranges of constant `(b0, b1)`, from the highest down.
    pub betti_intervals: Vec<BettiInterval>,
}

/// What `keep` did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KeepReport {
    /// The threshold.
    pub threshold: f64,
    /// Components present at the threshold / kept.
    pub components: [usize; 2],
    /// Holes present at the threshold / kept (of those that survived removing components).
    pub holes: [usize; 2],
    /// Cells removed with dropped components.
    pub cells_removed: usize,
    /// Cells added to fill dropped holes.
    pub cells_filled: usize,
}

impl Run {
    /// The grid description.
    pub fn grid_info(&self) -> GridInfo {
        let g = self.fractions.grid();
        let b = g.bbox();
        let (method, samples) = match self.fractions.method() {
            vfgrid::Method::Exact => ("exact", None),
            vfgrid::Method::Sampled { k } => ("sampled", Some(k)),
            _ => ("given", None),
        };
        GridInfo {
            bbox: [b.min.x, b.min.y, b.max.x, b.max.y],
            cells: [g.nx(), g.ny()],
            method,
            samples,
        }
    }

    /// Threshold ranges of constant Betti numbers, from the highest threshold down.
    pub fn betti_intervals(&self) -> Vec<BettiInterval> {
        let curve = self.diagram.betti_curve();
        (0..curve.len())
            .map(|k| BettiInterval {
                at_most: curve[k].0,
                above: curve.get(k + 1).map(|c| c.0),
                b0: curve[k].1[0],
                b1: curve[k].1[1],
            })
            .collect()
    }

    /// The diagram JSON.
    pub fn diagram_report(&self) -> DiagramReport {
        DiagramReport {
            grid: self.grid_info(),
            threshold_convention: ">=",
            pairs: self
                .diagram
                .intervals()
                .iter()
                .map(|i| Pair {
                    dim: i.dim,
                    birth: i.birth,
                    death: i.death,
                    birth_cell: i.birth_cell,
                    death_cell: i.death_cell,
                })
                .collect(),
            zero_persistence: [
                self.diagram.zero_persistence(0),
                self.diagram.zero_persistence(1),
            ],
            betti_intervals: self.betti_intervals(),
        }
    }

    /// The lowest fraction of any cell.
    pub fn lowest_fraction(&self) -> f64 {
        self.fractions
            .values()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// The widest (most stable) threshold range with Betti numbers `(b0, b1)`, or an error
    /// listing the achievable pairs.
    pub fn interval_for_betti(&self, b0: usize, b1: usize) -> Result<BettiInterval, Error> {
        let intervals = self.betti_intervals();
        let lowest = self.lowest_fraction();
        intervals
            .iter()
            .filter(|i| i.b0 == b0 && i.b1 == b1)
            .max_by(|a, b| a.width(lowest).total_cmp(&b.width(lowest)))
            .cloned()
            .ok_or_else(|| {
                let mut pairs: Vec<(usize, usize)> =
                    intervals.iter().map(|i| (i.b0, i.b1)).collect();
                pairs.sort_unstable();
                pairs.dedup();
                let shown: Vec<String> = pairs
                    .iter()
                    .take(40)
                    .map(|(a, b)| format!("({a}, {b})"))
                    .collect();
                Error::Unachievable {
                    b0,
                    b1,
                    achievable: shown.join(", ") + if pairs.len() > 40 { ", …" } else { "" },
                }
            })
    }

    /// The cells retained at `t`, keeping only the `b0` most persistent components and
    /// the `b1` most persistent holes: other components' cells are removed, other holes
    /// filled. Persistence is `birth − death` (essential: infinite); ties keep the earlier
    /// feature in diagram order.
    pub fn keep(&self, b0: usize, b1: usize, t: f64) -> Result<(BitVec, KeepReport), Error> {
        let mut mask = self.retained(t)?;
        let grid = self.fractions.grid();
        let (nx, ny) = (grid.nx(), grid.ny());
        let persistence =
            |i: &dualcomplex::VfInterval| i.birth - i.death.unwrap_or(f64::NEG_INFINITY);
        let alive = |i: &dualcomplex::VfInterval| i.birth >= t && i.death.is_none_or(|d| t > d);
        let index = |[i, j]: [usize; 2]| j * nx + i;
        // Components at t are labelled once; each alive H0 feature owns the component of its
        // birth cell (the oldest cell, still retained at t).
        let mut components: Vec<_> = self.diagram.in_dim(0).into_iter().filter(alive).collect();
        components.sort_by(|a, b| persistence(b).total_cmp(&persistence(a)));
        let (labels, _) = quadout::defects::component_labels(grid, &mask)?;
        let kept: std::collections::HashSet<u32> = components
            .iter()
            .take(b0)
            .map(|c| labels[index(c.birth_cell)])
            .collect();
        let mut cells_removed = 0;
        for (c, &label) in labels.iter().enumerate() {
            if label != u32::MAX && !kept.contains(&label) {
                mask.set(c, false);
                cells_removed += 1;
            }
        }
        // Holes of what is left, most persistent first: each alive H1 feature's death cell
        // lies inside its hole at t. Keep the first b1 that survived the removal, fill the rest.
        let as_values: Vec<f64> = mask.iter().map(|b| if *b { 1.0 } else { 0.0 }).collect();
        let mut holes: Vec<_> = self.diagram.in_dim(1).into_iter().filter(alive).collect();
        holes.sort_by(|a, b| persistence(b).total_cmp(&persistence(a)));
        let mut keep_cells = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for h in &holes {
            if keep_cells.len() == b1 {
                break;
            }
            let Some(cell) = h.death_cell else { continue };
            if let Some(cells) = dualcomplex::hole_at(nx, ny, &as_values, 0.5, cell)? {
                if seen.insert(cells.interior[0]) {
                    keep_cells.push(index(cell));
                }
            }
        }
        let cells_filled = quadout::defects::fill_holes_except(grid, &mut mask, &keep_cells)?;
        let report = KeepReport {
            threshold: t,
            components: [components.len(), components.len().min(b0)],
            holes: [holes.len(), keep_cells.len()],
            cells_removed,
            cells_filled,
        };
        Ok((mask, report))
    }
}

/// The persistence diagram (parameter 1 − fraction, as the note's figure 3) and a barcode,
/// on axes spanning the data (raw fractions may leave [0, 1]).
pub fn diagram_svg(run: &Run) -> String {
    let intervals = run.diagram.intervals();
    let values = run.fractions.values();
    let (fmin, fmax) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    // Parameter p = 1 − fraction, from 1 − fmax (first cell in) to 1 − fmin (every cell in).
    let (p0, p1) = (1.0 - fmax.max(1.0), 1.0 - fmin.min(0.0));
    let span = (p1 - p0).max(1e-12);
    let (size, pad, top) = (380.0, 50.0, 40.0);
    let to_x = |p: f64| pad + (p - p0) / span * size;
    let to_y = |p: f64| top + size - (p - p0) / span * size;
    let colour = |dim: u8| if dim == 0 { "#1f77b4" } else { "#d62728" };
    let width = 3.0 * (size + 2.0 * pad);
    let height = size + top + 60.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    s += &format!(
        "<text x=\"{pad}\" y=\"22\">persistence diagram, parameter 1 − volume fraction</text>\n"
    );
    s += &format!(
        "<rect x=\"{pad}\" y=\"{top}\" width=\"{size}\" height=\"{size}\" fill=\"none\" stroke=\"#888\"/>\n<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#bbb\"/>\n",
        to_x(p0),
        to_y(p0),
        to_x(p1),
        to_y(p1)
    );
    for k in 0..=4 {
        let p = p0 + span * k as f64 / 4.0;
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#555\">{p:.2}</text>\n",
            to_x(p),
            top + size + 16.0
        );
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" fill=\"#555\">{p:.2}</text>\n",
            pad - 4.0,
            to_y(p) + 4.0
        );
    }
    s += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">birth</text>\n",
        pad + size / 2.0,
        top + size + 34.0
    );
    s += &format!(
        "<text x=\"12\" y=\"{:.1}\" transform=\"rotate(-90 12 {:.1})\" text-anchor=\"middle\">death</text>\n",
        top + size / 2.0,
        top + size / 2.0
    );
    for i in &intervals {
        let b = 1.0 - i.birth;
        let d = i.death.map_or(p1, |d| 1.0 - d);
        s += &format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"2.5\" fill=\"{}\" fill-opacity=\"0.7\"/>\n",
            to_x(b),
            to_y(d),
            colour(i.dim)
        );
    }
    s += &format!(
        "<text x=\"{pad}\" y=\"{:.1}\"><tspan fill=\"#1f77b4\">● H0 components</tspan>   <tspan fill=\"#d62728\">● H1 holes</tspan>   (top edge: never dies)</text>\n",
        top + size + 52.0
    );
    let mut ranked: Vec<_> = intervals.iter().collect();
    ranked.sort_by(|a, b| {
        let pa = a.death.map_or(f64::INFINITY, |d| a.birth - d);
        let pb = b.death.map_or(f64::INFINITY, |d| b.birth - d);
        pb.total_cmp(&pa)
    });
    let x0 = size + 3.0 * pad;
    let bar = |p: f64| x0 + (p - p0) / span * size;
    s += &format!("<text x=\"{x0}\" y=\"22\">barcode: the 60 most persistent features</text>\n");
    for (k, i) in ranked.iter().take(60).enumerate() {
        let y = top + 6.0 * k as f64 + 3.0;
        let (a, b) = (1.0 - i.birth, i.death.map_or(p1, |d| 1.0 - d));
        s += &format!(
            "<line x1=\"{:.2}\" y1=\"{y:.1}\" x2=\"{:.2}\" y2=\"{y:.1}\" stroke=\"{}\" stroke-width=\"4\"/>\n",
            bar(a),
            bar(b),
            colour(i.dim)
        );
    }
    for k in 0..=4 {
        let p = p0 + span * k as f64 / 4.0;
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#555\">{p:.2}</text>\n",
            bar(p),
            top + size + 16.0
        );
    }
    // Betti curve: b0 and b1 against the same parameter, as steps.
    let x0 = 2.0 * (size + 2.0 * pad) + pad;
    let curve = run.betti_intervals();
    let b_max = curve
        .iter()
        .map(|i| i.b0.max(i.b1))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let cx = |p: f64| x0 + (p - p0) / span * size;
    let cy = |b: usize| top + size - b as f64 / b_max * size;
    s += &format!(
        "<text x=\"{x0}\" y=\"22\">Betti curve: b0 (blue), b1 (red) against 1 − threshold</text>\n"
    );
    s += &format!(
        "<rect x=\"{x0}\" y=\"{top}\" width=\"{size}\" height=\"{size}\" fill=\"none\" stroke=\"#888\"/>\n"
    );
    for (dim, col) in [(0usize, "#1f77b4"), (1, "#d62728")] {
        let start = curve.first().map_or(p0, |i| 1.0 - i.at_most);
        let mut d = format!("M{:.2},{:.2}", cx(start), cy(0));
        for i in &curve {
            let b = if dim == 0 { i.b0 } else { i.b1 };
            let pb = i.above.map_or(p1, |a| 1.0 - a);
            d += &format!("V{:.2}H{:.2}", cy(b), cx(pb));
        }
        s += &format!("<path d=\"{d}\" stroke=\"{col}\" stroke-width=\"1.5\" fill=\"none\"/>\n");
    }
    for k in 0..=4 {
        let p = p0 + span * k as f64 / 4.0;
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#555\">{p:.2}</text>\n",
            cx(p),
            top + size + 16.0
        );
    }
    s += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" fill=\"#555\">{}</text>\n",
        x0 - 4.0,
        top + 4.0,
        b_max
    );
    s += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\" fill=\"#555\">0</text>\n",
        x0 - 4.0,
        top + size + 4.0
    );
    s += "</svg>\n";
    s
}

/// One cell size of a sweep: the Betti numbers at the threshold for every grid shift.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRow {
    /// Cell size (square cells).
    pub cell_size: f64,
    /// `[b0, b1]` per shift, shift `k/N` of a cell for `k = 0..N`.
    pub betti_by_offset: Vec<[usize; 2]>,
    /// True when the shifts disagree.
    pub offset_dependent: bool,
}

impl SweepRow {
    /// A row from its measurements.
    pub fn new(cell_size: f64, betti_by_offset: Vec<[usize; 2]>) -> SweepRow {
        let offset_dependent = betti_by_offset.windows(2).any(|w| w[0] != w[1]);
        SweepRow {
            cell_size,
            betti_by_offset,
            offset_dependent,
        }
    }
}

/// Rows by decreasing cell size (the order of refinement).
fn by_refinement(rows: &[SweepRow]) -> Vec<&SweepRow> {
    let mut sorted: Vec<&SweepRow> = rows.iter().collect();
    sorted.sort_by(|a, b| b.cell_size.total_cmp(&a.cell_size));
    sorted
}

/// True when `b0` or `b1` at the unshifted grid goes both up and down as the cells shrink.
pub fn non_monotone_under_refinement(rows: &[SweepRow]) -> bool {
    let series: Vec<[usize; 2]> = by_refinement(rows)
        .iter()
        .filter_map(|r| r.betti_by_offset.first().copied())
        .collect();
    (0..2).any(|d| {
        let up = series.windows(2).any(|w| w[1][d] > w[0][d]);
        let down = series.windows(2).any(|w| w[1][d] < w[0][d]);
        up && down
    })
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
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{pad}\" y=\"20\">b0 (blue) and b1 (red) at fraction &gt;= {threshold}, cell size decreasing to the right; one dot per grid shift</text>\n"
    );
    for (k, r) in rows.iter().enumerate() {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n",
            x(k),
            h - pad + 16.0,
            r.cell_size
        );
        for b in &r.betti_by_offset {
            s += &format!(
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"#1f77b4\" fill-opacity=\"0.6\"/>\n",
                x(k) - 3.0,
                y(b[0])
            );
            s += &format!(
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"#d62728\" fill-opacity=\"0.6\"/>\n",
                x(k) + 3.0,
                y(b[1])
            );
        }
    }
    s += &format!(
        "<text x=\"10\" y=\"{:.1}\">{}</text><text x=\"10\" y=\"{:.1}\">0</text>\n</svg>\n",
        pad,
        max_b,
        h - pad
    );
    s
}
