//! Figure 4: a grid-aligned vertical gap between two blocks.
//!
//! Blocks `[-3, 0] × [0, 2]` and `[g, g + 3] × [0, 2]`; grid of unit cells (`h = 1`, the
//! claims are scale-free) with vertical lines at `x = s + k` and horizontal lines at
//! integers, 10 × 2 cells from `(s - 4, 0)`. `g/h` runs over `k/64`, `k = 1..=96`, and `s/h`
//! over `k/64`, `k = 0..64`: every coordinate is a dyadic rational, so the exact fractions
//! are exact in floating point and the ties at exactly 1/2 (`g = h/2`, `g = h`) really are
//! ties.
//!
//! Geometry predicts the whole phase diagram: the gap's left edge `x = 0` sits at
//! `p = (-s) mod h` in its column; for `h/2 < g <= h` the gap is bridged iff
//! `h/2 <= p <= 3h/2 - g`, i.e. iff `g - h/2 <= s <= h/2` (and `p = 0` is never bridged).

use anyhow::Context;
use bitvec::prelude::BitVec;
use glam::DVec2;
use serde_json::json;
use vfgrid::Grid;

use super::pipeline::{self, Measured, Panel, r9, ring, soup};
use super::{Claim, Figure, Params};

/// Sweep steps per cell size.
const N: usize = 64;
/// Gap widths `a/N` for `a = 1..=G_MAX` (`g/h` up to 1.5).
const G_MAX: usize = 96;

/// A cell size that is not dyadic, to check that nothing hangs on exact arithmetic.
const H_ODD: f64 = 0.37;

/// The blocks for gap `g` on cells of size `h`.
fn blocks(g: f64, h: f64) -> Vec<Vec<DVec2>> {
    let r = |x0: f64, x1: f64| {
        ring(&[
            DVec2::new(x0, 0.0),
            DVec2::new(x1, 0.0),
            DVec2::new(x1, 2.0 * h),
            DVec2::new(x0, 2.0 * h),
        ])
    };
    vec![r(-3.0 * h, 0.0), r(g, g + 3.0 * h)]
}

fn grid(s: f64, h: f64) -> anyhow::Result<Grid> {
    Grid::from_origin(DVec2::new(s - 4.0 * h, 0.0), DVec2::splat(h), 10, 2).context("figure 4 grid")
}

/// `phase[a - 1][b]` for `g = a h / N`, `s = b h / N`.
fn sweep(h: f64, params: &Params) -> anyhow::Result<Vec<Vec<Cell>>> {
    let mut phase: Vec<Vec<Cell>> = Vec::with_capacity(G_MAX);
    for a in 1..=G_MAX {
        let g = a as f64 * h / N as f64;
        let soup = soup(&blocks(g, h))?;
        let mut row = Vec::with_capacity(N);
        for b in 0..N {
            row.push(one(&soup, g, b as f64 * h / N as f64, h, params)?.0);
        }
        phase.push(row);
    }
    Ok(phase)
}

type Range = (usize, usize);

/// Claim statistics of one sweep: component ranges below h/2 and above h, and how many
/// widths between depend on the shift.
fn stats(phase: &[Vec<Cell>]) -> (Range, Range, usize) {
    let range = |rows: std::ops::RangeInclusive<usize>| {
        let v: Vec<usize> = rows
            .flat_map(|a| phase[a - 1].iter().map(|c| c.b0))
            .collect();
        (
            v.iter().copied().min().unwrap_or(0),
            v.iter().copied().max().unwrap_or(0),
        )
    };
    let mixed = (N / 2 + 1..N)
        .filter(|&a| {
            let row = &phase[a - 1];
            row.iter().any(|c| c.b0 == 1) && row.iter().any(|c| c.b0 != 1)
        })
        .count();
    (range(1..=N / 2 - 1), range(N + 1..=G_MAX), mixed)
}

/// Bridged according to the geometric prediction (module docs), in sweep units.
fn predicted_closed(a: usize, b: usize) -> bool {
    if 2 * a <= N {
        true
    } else if a <= N {
        // g - h/2 <= s <= h/2
        a - N / 2 <= b && b <= N / 2
    } else {
        false
    }
}

struct Cell {
    b0: usize,
    b1: usize,
    /// The smallest fraction of a cell meeting the gap.
    min_fraction: f64,
    /// How many cells have a fraction of exactly 1/2.
    ties: usize,
    /// Distance from 1/2 of the gap cell nearest it.
    nearest_half: f64,
}

fn one(
    soup: &pipeline::Geometry,
    g: f64,
    s: f64,
    h: f64,
    params: &Params,
) -> anyhow::Result<(Cell, Measured)> {
    let m = pipeline::measure(soup, grid(s, h)?, params.method)?;
    // Cells meeting the open gap (0, g) in row 0: column i covers [s - 4 + i, s - 3 + i].
    let gap_cells: Vec<f64> = (0..m.grid.nx())
        .filter(|&i| m.grid.x_line(i + 1) > 0.0 && m.grid.x_line(i) < g)
        .map(|i| m.get(i, 0))
        .collect();
    let min_fraction = gap_cells.iter().copied().fold(f64::INFINITY, f64::min);
    let ties = gap_cells.iter().filter(|&&f| f == 0.5).count();
    let nearest_half = gap_cells
        .iter()
        .map(|f| (f - 0.5).abs())
        .fold(f64::INFINITY, f64::min);
    Ok((
        Cell {
            b0: m.betti[0],
            b1: m.betti[1],
            min_fraction,
            ties,
            nearest_half,
        },
        m,
    ))
}

pub fn run(params: &Params) -> anyhow::Result<Figure> {
    let phase = sweep(1.0, params)?;
    let odd = sweep(H_ODD, params)?;
    let ((lo1, hi1), (lo2, hi2), mixed) = stats(&phase);
    let ((olo1, ohi1), (olo2, ohi2), omixed) = stats(&odd);
    let at = |a: usize, b: usize| &phase[a - 1][b];
    let closed = |a: usize, b: usize| at(a, b).b0 == 1;

    let between = N / 2 + 1..N;
    let any_b1 = phase.iter().flatten().any(|c| c.b1 != 0);

    let claims = vec![
        Claim {
            id: "4.1".into(),
            claim: "A gap smaller than half the grid size is always closed (one component)".into(),
            measured: format!(
                "g/h = 1/64 .. 31/64, 64 shifts each: components {lo1}..{hi1} (h = 1), {olo1}..{ohi1} (h = {H_ODD})"
            ),
            pass: lo1 == 1 && hi1 == 1 && olo1 == 1 && ohi1 == 1,
        },
        Claim {
            id: "4.2".into(),
            claim: "A gap larger than the grid size is always open (two components)".into(),
            measured: format!(
                "g/h = 65/64 .. 96/64, 64 shifts each: components {lo2}..{hi2} (h = 1), {olo2}..{ohi2} (h = {H_ODD})"
            ),
            pass: lo2 == 2 && hi2 == 2 && olo2 == 2 && ohi2 == 2,
        },
        Claim {
            id: "4.3".into(),
            claim:
                "Between these, shifting the grid makes the mesh alternate between closed and open"
                    .into(),
            measured: format!(
                "{mixed} (h = 1) and {omixed} (h = {H_ODD}) of {} widths g/h in (1/2, 1) are closed at some shifts and open at others",
                between.len()
            ),
            pass: mixed == between.len() && omixed == between.len(),
        },
    ];

    // Measured boundaries.
    let all_closed_up_to = (1..=G_MAX)
        .take_while(|&a| (0..N).all(|b| closed(a, b)))
        .last()
        .unwrap_or(0);
    let all_open_from = (1..=G_MAX)
        .rev()
        .take_while(|&a| (0..N).all(|b| !closed(a, b)))
        .last()
        .unwrap_or(G_MAX + 1);
    let mismatches: Vec<(usize, usize)> = (1..=G_MAX)
        .flat_map(|a| (0..N).map(move |b| (a, b)))
        .filter(|&(a, b)| closed(a, b) != predicted_closed(a, b))
        .collect();
    let half = N / 2;
    let half_closed = (0..N).filter(|&b| closed(half, b)).count();
    let half_ties = (0..N).filter(|&b| at(half, b).min_fraction == 0.5).count();
    let full_closed: Vec<usize> = (0..N).filter(|&b| closed(N, b)).collect();
    let full_ties = (0..N).filter(|&b| at(N, b).ties > 0).count();
    let just_above = half + 1;
    let just_above_closed = (0..N).filter(|&b| closed(just_above, b)).count();
    let f = |a: usize| format!("{a}/{N}");

    let mut findings = vec![format!(
        "Measured boundaries: closed at every shift for g/h <= {} and open at every shift for \
         g/h >= {}; the measured phase diagram equals the geometric prediction (bridged iff \
         g - h/2 <= s <= h/2 for h/2 < g <= h) in {} of {} configurations{}.",
        f(all_closed_up_to),
        f(all_open_from),
        G_MAX * N - mismatches.len(),
        G_MAX * N,
        if mismatches.is_empty() {
            String::new()
        } else {
            format!(
                " (mismatches at (a, b) = {:?})",
                &mismatches[..mismatches.len().min(8)]
            )
        }
    )];
    findings.push(format!(
        "Edge case g = h/2: closed at {half_closed} of {N} shifts; at {half_ties} shifts the gap \
         lies inside one column whose fraction is exactly 1/2, retained by the >= rule. The \
         closed share of shifts jumps from 1 at g = h/2 to {just_above_closed}/{N} at g = \
         {}: the h/2 boundary is sharp and belongs to the closed side.",
        f(just_above)
    ));
    findings.push(format!(
        "Edge case g = h: open at {} of {N} shifts; closed at s/h = {} where the gap is \
         centred on a grid line and both cells it meets have fraction exactly 1/2 (shifts \
         with a tie: {}). So 'g >= h is always open' would be false; the note's 'larger than' is \
         exactly right.",
        N - full_closed.len(),
        full_closed
            .iter()
            .map(|&b| f(b))
            .collect::<Vec<_>>()
            .join(", "),
        full_ties
    ));
    let odd_closed = |a: usize, b: usize| odd[a - 1][b].b0 == 1;
    let odd_mismatch: Vec<(usize, usize)> = (1..=G_MAX)
        .flat_map(|a| (0..N).map(move |b| (a, b)))
        .filter(|&(a, b)| odd_closed(a, b) != predicted_closed(a, b))
        .collect();
    let odd_mismatches = odd_mismatch.len();
    // How far the deciding cell is from a tie: the gap cell nearest 1/2.
    let tie_distance = odd_mismatch
        .iter()
        .map(|&(a, b)| odd[a - 1][b].nearest_half)
        .fold(0.0, f64::max);
    let odd_half = (0..N).filter(|&b| odd_closed(half, b)).count();
    let odd_full = (0..N).filter(|&b| odd_closed(N, b)).count();
    findings.push(format!(
        "At h = {H_ODD} (not dyadic) the same sweep agrees with the prediction in {} of {} \
         configurations{}; at g = h/2 it is closed at {odd_half} of {N} shifts, at g = h at \
         {odd_full}. Exactly half-filled cells stay ties only while the coordinates are exact.",
        G_MAX * N - odd_mismatches,
        G_MAX * N,
        if odd_mismatch.is_empty() {
            String::new()
        } else {
            format!(
                " (the others, at (g/h, s/h) = {}, are ties that rounding decided: the deciding \
                 cell is within {} of 1/2)",
                odd_mismatch
                    .iter()
                    .map(|&(a, b)| format!("({}, {})", f(a), f(b)))
                    .collect::<Vec<_>>()
                    .join(", "),
                if tie_distance < 1e-12 {
                    "1e-12"
                } else {
                    "MORE THAN 1e-12"
                }
            )
        }
    ));
    if any_b1 {
        findings.push("Some configuration has b1 != 0 (unexpected for two blocks).".into());
    }

    // The phase picture, text: rows g/h from the top (1.5) down, columns s/h.
    let mut text = String::new();
    let mut rows_json = Vec::new();
    for a in (1..=G_MAX).rev() {
        let line: String = (0..N)
            .map(|b| if closed(a, b) { '#' } else { '.' })
            .collect();
        text.push_str(&format!("{:>6} {line}\n", f(a)));
    }
    for a in 1..=G_MAX {
        rows_json.push(
            (0..N)
                .map(|b| if closed(a, b) { '#' } else { '.' })
                .collect::<String>(),
        );
    }
    let markdown = format!(
        "Phase table: one row per g/h (from 96/64 at the top to 1/64), one column per grid \
         shift s/h = 0/64 .. 63/64 (left to right); `#` = closed (one component), `.` = open \
         (two).\n\n```text\n{text}```\n\n"
    );

    let data = json!({
        "h": 1.0,
        "steps_per_h": N,
        "g_over_h": format!("k/{N}, k = 1..={G_MAX}"),
        "s_over_h": format!("k/{N}, k = 0..{N}"),
        "closed_for_every_shift_up_to_g_over_h": r9(all_closed_up_to as f64 / N as f64),
        "open_for_every_shift_from_g_over_h": r9(all_open_from as f64 / N as f64),
        "mismatches_vs_geometric_prediction": mismatches.len(),
        "g_half": {
            "closed_shifts": half_closed,
            "shifts_with_gap_cell_exactly_half": half_ties,
        },
        "g_h": {
            "closed_at_s_over_h": full_closed.iter().map(|&b| r9(b as f64 / N as f64)).collect::<Vec<_>>(),
            "shifts_with_a_cell_exactly_half": full_ties,
        },
        "closed_shifts_per_g": (1..=G_MAX).map(|a| (0..N).filter(|&b| closed(a, b)).count()).collect::<Vec<_>>(),
        "phase_rows_from_g_1_over_64": rows_json,
    });

    let pictures = vec![
        ("fig4_phase.svg".to_string(), phase_svg(&phase)?),
        ("fig4_gaps.svg".to_string(), examples_svg(params)?),
    ];
    Ok(Figure {
        figure: 4,
        title: "grid-aligned gap: closed, open, or depending on the shift".into(),
        construction: "Blocks [-3, 0] x [0, 2] and [g, g+3] x [0, 2]; unit grid (h = 1) with \
                       vertical lines at x = s + k; g/h = 1/64 .. 96/64, s/h = 0 .. 63/64 \
                       (6144 runs, all coordinates dyadic so ties at 1/2 are exact)."
            .into(),
        claims,
        findings,
        data,
        markdown,
        pictures,
    })
}

fn phase_svg(phase: &[Vec<Cell>]) -> anyhow::Result<String> {
    let step = 1.0 / N as f64;
    // Cell (b, a - 1) is centred on (s, g) = (b/N, a/N).
    let grid = Grid::from_origin(
        DVec2::new(-0.5 * step, 0.5 * step),
        DVec2::splat(step),
        N,
        G_MAX,
    )
    .context("phase grid")?;
    let mut mask = BitVec::repeat(false, grid.len());
    let mut shade = vec![0.0; grid.len()];
    for (a1, row) in phase.iter().enumerate() {
        for (b, c) in row.iter().enumerate() {
            let k = grid.cell_index(b, a1);
            mask.set(k, c.b0 == 1);
            shade[k] = c.min_fraction.clamp(0.0, 1.0);
        }
    }
    let l = |p: &[(f64, f64)]| p.iter().map(|&(x, y)| DVec2::new(x, y)).collect::<Vec<_>>();
    let curves = vec![
        l(&[(-1.0, 0.5), (2.0, 0.5)]),
        l(&[(-1.0, 1.0), (2.0, 1.0)]),
        l(&[(0.0, 0.5), (0.5, 1.0)]),
        l(&[(0.5, 0.5), (0.5, 1.0)]),
    ];
    let p = pipeline::panel_cells(
        &grid,
        &mask,
        &shade,
        &curves,
        "x: grid shift s/h (0 .. 1), y: gap g/h (0 .. 1.5); outlined = closed".into(),
        &[],
        640,
    )?;
    Ok(pipeline::compose(
        &[p],
        1,
        "Figure 4 phase diagram; red: g = h/2, g = h, s = g - h/2, s = h/2",
    ))
}

fn examples_svg(params: &Params) -> anyhow::Result<String> {
    let cases = [
        (0.25, 0.3, "g = h/4"),
        (1.25, 0.3, "g = 5h/4"),
        (0.75, 0.0, "g = 3h/4, s = 0"),
        (0.75, 0.375, "g = 3h/4, s = 3h/8"),
    ];
    let mut panels: Vec<Panel> = Vec::new();
    for (g, s, label) in cases {
        let rings = blocks(g, 1.0);
        let (c, m) = one(&soup(&rings)?, g, s, 1.0, params)?;
        let state = if c.b0 == 1 { "closed" } else { "open" };
        panels.push(pipeline::panel(
            &m,
            &rings,
            format!("{label}: {state}, {} component(s)", c.b0),
            &[],
            480,
        )?);
    }
    Ok(pipeline::compose(
        &panels,
        2,
        "Figure 4: small gaps close, large gaps open, intermediate ones depend on the shift",
    ))
}
