//! Figure 5: an unaligned gap of constant width.
//!
//! The unit square `[0, 1]²` of material minus a straight strip of width `w = 1/20` through
//! its centre, tilted by `θ` from the vertical, as two polygons (left and right of the
//! strip). Grids of `n × n` cells (`h = 1/n`) exactly cover the square, so the square's own
//! edges are grid lines at every `n` and only the strip is unaligned. A row of cells is
//! *bridged* when every cell in it is retained (a run of material cells crosses the gap in
//! that row); the gap is *consistently closed* when every row is bridged, *consistently
//! open* when the retained cells have two components (no bridge at all, not even through a
//! corner), and *inconsistent* otherwise. Where it is bridged is located by the retained
//! cells whose closed box meets the strip's centre line: a connection across the gap, even
//! through a corner, needs at least one (the centre line would otherwise separate).

use anyhow::Context;
use glam::DVec2;
use serde_json::json;
use vfgrid::{BBox, Grid};

use super::pipeline::{self, Measured, r9, ring, soup};
use super::{Claim, Figure, Params};

const WIDTH: f64 = 1.0 / 20.0;
const TILTS_DEG: [f64; 2] = [12.0, 33.0];
const CELLS: [usize; 17] = [
    2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 96, 128,
];

fn blocks(theta: f64) -> Vec<Vec<DVec2>> {
    let t = theta.tan();
    let half = 0.5 * WIDTH / theta.cos();
    let xc = |y: f64| 0.5 + (y - 0.5) * t;
    let left = ring(&[
        DVec2::new(0.0, 0.0),
        DVec2::new(xc(0.0) - half, 0.0),
        DVec2::new(xc(1.0) - half, 1.0),
        DVec2::new(0.0, 1.0),
    ]);
    let right = ring(&[
        DVec2::new(xc(0.0) + half, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(xc(1.0) + half, 1.0),
    ]);
    vec![left, right]
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum State {
    Closed,
    Open,
    Inconsistent,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Closed => "consistently closed",
            State::Open => "consistently open",
            State::Inconsistent => "inconsistent",
        }
    }
}

struct Level {
    n: usize,
    b0: usize,
    /// Rows crossed by a run of retained cells.
    bridged: Vec<usize>,
    /// Retained cells whose closed box meets the strip's centre line, and their rows: a
    /// connection across the gap (even through a corner) needs one.
    centre_retained: usize,
    centre_cells: usize,
    centre_rows: Vec<usize>,
    state: State,
    m: Measured,
}

fn level(
    soup: &pipeline::Geometry,
    theta: f64,
    n: usize,
    params: &Params,
) -> anyhow::Result<Level> {
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::ONE), n, n).context("figure 5 grid")?;
    let m = pipeline::measure(soup, grid, params.method)?;
    let bridged: Vec<usize> = (0..n)
        .filter(|&j| (0..n).all(|i| m.mask[grid.cell_index(i, j)]))
        .collect();
    let xc = |y: f64| 0.5 + (y - 0.5) * theta.tan();
    let (mut centre_cells, mut centre_retained, mut centre_rows) = (0, 0, Vec::new());
    for j in 0..n {
        let (a, b) = (xc(grid.y_line(j)), xc(grid.y_line(j + 1)));
        let (lo, hi) = (a.min(b), a.max(b));
        let cells: Vec<usize> = (0..n)
            .filter(|&i| grid.x_line(i) <= hi && grid.x_line(i + 1) >= lo)
            .collect();
        centre_cells += cells.len();
        let kept = cells
            .iter()
            .filter(|&&i| m.mask[grid.cell_index(i, j)])
            .count();
        centre_retained += kept;
        if kept > 0 {
            centre_rows.push(j);
        }
    }
    let state = if bridged.len() == n {
        State::Closed
    } else if m.betti[0] == 2 {
        State::Open
    } else {
        State::Inconsistent
    };
    Ok(Level {
        n,
        b0: m.betti[0],
        bridged,
        centre_retained,
        centre_cells,
        centre_rows,
        state,
        m,
    })
}

/// Runs of consecutive rows as `a-b` strings.
fn runs(rows: &[usize]) -> Vec<String> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < rows.len() {
        let start = rows[k];
        while k + 1 < rows.len() && rows[k + 1] == rows[k] + 1 {
            k += 1;
        }
        out.push(if rows[k] == start {
            format!("{start}")
        } else {
            format!("{start}-{}", rows[k])
        });
        k += 1;
    }
    out
}

pub fn run(params: &Params) -> anyhow::Result<Figure> {
    let mut claims = Vec::new();
    let mut findings = Vec::new();
    let mut markdown = String::new();
    let mut data = Vec::new();
    let mut pictures = Vec::new();
    for (t_idx, &deg) in TILTS_DEG.iter().enumerate() {
        let theta = deg.to_radians();
        let rings = blocks(theta);
        let soup = soup(&rings)?;
        let levels: Vec<Level> = CELLS
            .iter()
            .map(|&n| level(&soup, theta, n, params))
            .collect::<anyhow::Result<_>>()?;
        // CELLS is coarse to fine. Consistently closed from the coarsest down to h_c,
        // consistently open from the finest up to h_o.
        let closed_prefix = levels
            .iter()
            .take_while(|l| l.state == State::Closed)
            .count();
        let open_suffix = levels
            .iter()
            .rev()
            .take_while(|l| l.state == State::Open)
            .count();
        let inconsistent: Vec<&Level> = levels
            .iter()
            .filter(|l| l.state == State::Inconsistent)
            .collect();
        let hw = |n: usize| r9(1.0 / (n as f64 * WIDTH));
        let id = |k: usize| format!("5.{}{}", k, ['a', 'b'][t_idx]);
        let tilt = format!("tilt {deg} deg");
        let mixed_rows = inconsistent
            .iter()
            .filter(|l| !l.bridged.is_empty() && l.bridged.len() < l.n)
            .count();
        claims.push(Claim {
            id: id(1),
            claim: format!("The unaligned gap is resolved inconsistently ({tilt})"),
            measured: format!(
                "{} of {} grids are neither consistently open nor closed (h/w = {}); {} of them mix bridged and open rows",
                inconsistent.len(),
                levels.len(),
                inconsistent
                    .iter()
                    .map(|l| format!("{}", hw(l.n)))
                    .collect::<Vec<_>>()
                    .join(", "),
                mixed_rows
            ),
            pass: !inconsistent.is_empty(),
        });
        let finest_open = open_suffix > 0;
        claims.push(Claim {
            id: id(2),
            claim: format!("Refining the grid makes the gap consistently open ({tilt})"),
            measured: if finest_open {
                format!(
                    "consistently open (2 components, no bridged row) for every h/w <= {} ({} finest grids)",
                    hw(levels[levels.len() - open_suffix].n),
                    open_suffix
                )
            } else {
                format!(
                    "the finest grid (h/w = {}) is {}",
                    hw(levels[levels.len() - 1].n),
                    levels[levels.len() - 1].state.name()
                )
            },
            pass: finest_open,
        });
        claims.push(Claim {
            id: id(3),
            claim: format!("Coarsening the grid makes the gap consistently closed ({tilt})"),
            measured: if closed_prefix > 0 {
                format!(
                    "consistently closed (every row bridged) for every h/w >= {} ({} coarsest grids)",
                    hw(levels[closed_prefix - 1].n),
                    closed_prefix
                )
            } else {
                format!(
                    "the coarsest grid (h/w = {}) is {}",
                    hw(levels[0].n),
                    levels[0].state.name()
                )
            },
            pass: closed_prefix > 0,
        });
        let middle = &levels[closed_prefix..levels.len() - open_suffix];
        if middle.iter().any(|l| l.state != State::Inconsistent) {
            findings.push(format!(
                "{tilt}: between the consistent ranges the state is not monotone in h: {}",
                middle
                    .iter()
                    .map(|l| format!("h/w = {}: {}", hw(l.n), l.state.name()))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
        }
        if closed_prefix > 0 && open_suffix > 0 {
            findings.push(format!(
                "{tilt}: consistently closed for h >= {} w, consistently open for h <= {} w, inconsistent in between (h/w = {}).",
                hw(levels[closed_prefix - 1].n),
                hw(levels[levels.len() - open_suffix].n),
                middle
                    .iter()
                    .map(|l| format!("{}", hw(l.n)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let rows: Vec<Vec<String>> = levels
            .iter()
            .map(|l| {
                vec![
                    format!("{}", l.n),
                    format!("{}", hw(l.n)),
                    format!("{}", l.b0),
                    format!("{} / {}", l.bridged.len(), l.n),
                    if l.bridged.is_empty() || l.bridged.len() == l.n {
                        "-".into()
                    } else {
                        runs(&l.bridged).join(", ")
                    },
                    format!("{} / {}", l.centre_retained, l.centre_cells),
                    if l.centre_rows.is_empty() || l.centre_rows.len() == l.n {
                        "-".into()
                    } else {
                        runs(&l.centre_rows).join(", ")
                    },
                    l.state.name().into(),
                ]
            })
            .collect();
        markdown.push_str(&format!(
            "Tilt {deg} deg from the vertical, w = 1/20 (rows numbered from the bottom):\n\n"
        ));
        markdown.push_str(&pipeline::table(
            &[
                "n",
                "h/w",
                "components",
                "rows bridged straight across",
                "which",
                "retained centre-line cells",
                "in rows",
                "state",
            ],
            &rows,
        ));
        markdown.push('\n');
        data.push(json!({
            "tilt_deg": deg,
            "width": WIDTH,
            "levels": levels.iter().map(|l| json!({
                "n": l.n,
                "h_over_w": hw(l.n),
                "b0": l.b0,
                "b1": l.m.betti[1],
                "bridged_rows": runs(&l.bridged),
                "centre_line_cells": l.centre_cells,
                "centre_line_cells_retained": l.centre_retained,
                "rows_with_retained_centre_line_cell": runs(&l.centre_rows),
                "state": l.state.name(),
            })).collect::<Vec<_>>(),
        }));
        // Pictures: the coarsest closed, every inconsistent one (at most four), the
        // coarsest open.
        let mut shown: Vec<&Level> = Vec::new();
        if closed_prefix > 0 {
            shown.push(&levels[closed_prefix - 1]);
        }
        shown.extend(inconsistent.iter().take(4));
        if open_suffix > 0 {
            shown.push(&levels[levels.len() - open_suffix]);
        }
        let panels = shown
            .iter()
            .map(|l| {
                pipeline::panel(
                    &l.m,
                    &rings,
                    format!(
                        "h/w = {:.2}: {}, b0 = {}, {}/{} rows bridged",
                        hw(l.n),
                        match l.state {
                            State::Closed => "closed",
                            State::Open => "open",
                            State::Inconsistent => "inconsistent",
                        },
                        l.b0,
                        l.bridged.len(),
                        l.n
                    ),
                    &[],
                    360,
                )
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        pictures.push((
            format!("fig5_tilt{deg}.svg"),
            pipeline::compose(
                &panels,
                3,
                &format!("Figure 5: a gap of width w tilted {deg} deg, coarse to fine"),
            ),
        ));
    }
    Ok(Figure {
        figure: 5,
        title: "unaligned constant-width gap: inconsistent, until refined or coarsened".into(),
        construction: format!(
            "The unit square minus a strip of width w = 1/20 through (1/2, 1/2), tilted {} deg \
             from the vertical (two polygons); n x n grids covering the square exactly, n = {}.",
            TILTS_DEG.map(|d| d.to_string()).join(" or "),
            CELLS.map(|n| n.to_string()).join(", ")
        ),
        claims,
        findings,
        data: json!(data),
        markdown,
        pictures,
    })
}
