//! Computing volume fractions of a soup on a grid.

use glam::DVec2;
use rayon::prelude::*;
use winding::integrals::CellMoments;
use winding::integrals::crossing_area;
use winding::{BBox, Segment, Soup};

use crate::chordterm::{ROOT, add_chord_term_to_band};
use crate::{Error, ErrorKind, Grid, Method, VolumeFractions};

impl VolumeFractions {
    /// The volume fraction of every cell of `grid` for `soup`, by `method`.
    ///
    /// - [`Method::Exact`]: `(1/|cell|) ∫∫_cell w(p) dp` in closed form. The crossing part
    ///   is, per segment of the closed loops (soup plus reversed chords, see [`winding`]),
    ///   the signed area of the cell left of the segment within its y-span, so for closed
    ///   rings it is exactly the clipped area of ring ∩ cell with multiplicity. The chord
    ///   part integrates each chord's subtended angle: closed form (the antiderivative
    ///   `G(u, v)` of [`winding::integrals::angle_integral`]) in cells near the chord, a
    ///   Taylor-moment series with error below 1e-13 radians per chord in far cells, where
    ///   the four-corner closed form would cancel.
    /// - [`Method::Sampled`]: the note's method, the mean winding number at the centres of
    ///   a `k × k` split of each cell (fast exact point evaluation).
    ///
    /// Parallel over rows of cells; the values do not depend on the number of threads.
    pub fn compute(soup: &Soup, grid: &Grid, method: Method) -> Result<VolumeFractions, Error> {
        let values = match method {
            Method::Exact => exact(soup, grid),
            Method::Sampled { k } if k >= 1 => sampled(soup, grid, k),
            Method::Sampled { .. } => return Err(Error::new(ErrorKind::NoSamples)),
            Method::Given => {
                return Err(Error::new(ErrorKind::Format(
                    "Method::Given names values from elsewhere; it cannot be computed".into(),
                )));
            }
        };
        VolumeFractions::from_values(*grid, method, values)
    }
}

/// Grid lines in the soup's local frame, computed once from the grid's own positions so that
/// every cell edge is the same number in every cell that shares it.
struct LocalLines {
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl LocalLines {
    fn new(soup: &Soup, grid: &Grid) -> LocalLines {
        let o = soup.origin();
        LocalLines {
            xs: (0..=grid.nx()).map(|i| grid.x_line(i) - o.x).collect(),
            ys: (0..=grid.ny()).map(|j| grid.y_line(j) - o.y).collect(),
        }
    }

    fn cell(&self, i: usize, j: usize) -> BBox {
        BBox::new(
            DVec2::new(self.xs[i], self.ys[j]),
            DVec2::new(self.xs[i + 1], self.ys[j + 1]),
        )
    }
}

fn exact(soup: &Soup, grid: &Grid) -> Vec<f64> {
    let nx = grid.nx();
    let lines = LocalLines::new(soup, grid);
    let rows = segments_by_row(soup.local_closed_loops(), &lines.ys);
    let mut values = vec![0.0; grid.len()];
    values.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
        let (y0, y1) = (lines.ys[j], lines.ys[j + 1]);
        // `full[i]` accumulates signed band heights covering cells 0..i completely.
        let mut full = vec![0.0; nx + 1];
        for &s in &rows[j] {
            let s: &Segment = &soup.local_closed_loops()[s as usize];
            add_segment_to_row(s, y0, y1, &lines, row, &mut full);
        }
        let mut height = 0.0;
        for i in (0..nx).rev() {
            height += full[i + 1];
            row[i] += height * (lines.xs[i + 1] - lines.xs[i]);
        }
    });
    let chords = soup.local_chords();
    let moments = CellMoments::new(grid.cell_size());
    values
        .par_chunks_mut(nx * ROOT)
        .enumerate()
        .for_each(|(band, rows)| {
            if !chords.is_empty() {
                add_chord_term_to_band(chords, &lines.xs, &lines.ys, band * ROOT, rows, &moments);
            }
            for (k, v) in rows.iter_mut().enumerate() {
                let cell = lines.cell(k % nx, band * ROOT + k / nx);
                *v /= cell.size().x * cell.size().y;
            }
        });
    values
}

/// For each row of cells, the indices of the segments whose y-span overlaps it.
fn segments_by_row(segments: &[Segment], ys: &[f64]) -> Vec<Vec<u32>> {
    let ny = ys.len() - 1;
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); ny];
    let (y_min, y_max) = (ys[0], ys[ny]);
    let h = (y_max - y_min) / ny as f64;
    for (k, s) in segments.iter().enumerate() {
        let lo = s.p0.y.min(s.p1.y);
        let hi = s.p0.y.max(s.p1.y);
        if hi <= y_min || lo >= y_max || lo == hi {
            continue;
        }
        // A generous range; rows it does not really touch add nothing.
        let j0 = (((lo - y_min) / h).floor() as isize - 1).clamp(0, ny as isize - 1) as usize;
        let j1 = (((hi - y_min) / h).floor() as isize + 1).clamp(0, ny as isize - 1) as usize;
        for row in &mut rows[j0..=j1] {
            row.push(k as u32);
        }
    }
    rows
}

/// Adds one segment's crossing areas to a row of cells `[y0, y1]`: partial cells directly,
/// cells wholly left of the segment's piece through `full` (cells `0..i` get the signed
/// height `full[i]` times their width).
fn add_segment_to_row(
    s: &Segment,
    y0: f64,
    y1: f64,
    lines: &LocalLines,
    row: &mut [f64],
    full: &mut [f64],
) {
    let nx = row.len();
    let (lo, hi, sign) = if s.p1.y > s.p0.y {
        (s.p0, s.p1, 1.0)
    } else {
        (s.p1, s.p0, -1.0)
    };
    let ya = lo.y.max(y0);
    let yb = hi.y.min(y1);
    if ya >= yb {
        return;
    }
    let (xa, xb) = (s.x_at_y(ya), s.x_at_y(yb));
    let (x_min, x_max) = (xa.min(xb), xa.max(xb));
    let xs = &lines.xs;
    // Cells whose right edge is at or left of the piece are fully covered over [ya, yb].
    let first_partial = xs[1..].partition_point(|&x| x <= x_min);
    full[first_partial.min(nx)] += sign * (yb - ya);
    if first_partial >= nx {
        return;
    }
    let last_partial = xs[..nx].partition_point(|&x| x < x_max).max(1) - 1;
    for i in first_partial..=last_partial.max(first_partial).min(nx - 1) {
        let cell = BBox::new(DVec2::new(xs[i], y0), DVec2::new(xs[i + 1], y1));
        row[i] += crossing_area(s, &cell);
    }
}

fn sampled(soup: &Soup, grid: &Grid, k: usize) -> Vec<f64> {
    let nx = grid.nx();
    let h = grid.cell_size();
    let xs: Vec<f64> = (0..nx * k)
        .map(|s| grid.origin().x + (s as f64 + 0.5) * h.x / k as f64)
        .collect();
    let weight = 1.0 / (k * k) as f64;
    let mut values = vec![0.0; grid.len()];
    values.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
        let mut w = vec![0.0; xs.len()];
        for b in 0..k {
            let y = grid.origin().y + (j as f64 + (b as f64 + 0.5) / k as f64) * h.y;
            soup.winding_numbers_on_row(y, &xs, &mut w);
            for (s, &value) in w.iter().enumerate() {
                row[s / k] += value;
            }
        }
        for v in row.iter_mut() {
            *v *= weight;
        }
    });
    values
}
