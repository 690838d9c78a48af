//! The note's section 4.2 as a workflow: Betti numbers of the retained cells at one
//! threshold over grid sizes and grid shifts, to see whether topology converges.

use glam::DVec2;
use serde::Serialize;

use crate::{Error, GridSpec, Limits, Pipeline, check_threshold};

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRequest {
    /// Square cell sizes, user units.
    pub cell_sizes: Vec<f64>,
    /// Shifts per cell size: the grid moves by `k/offsets` of a cell in x and y, `k = 0..offsets`.
    pub offsets: usize,
    /// Retained iff fraction `>=` this, in `(0, 1]`.
    pub threshold: f64,
    /// Volume-fraction method.
    pub method: vfgrid::Method,
    /// Reverse every segment first.
    pub flip: bool,
    /// Limits per grid; the whole sweep is also held to `offsets × cells` within
    /// `max_cells × 64` (see [`SweepRequest::MAX_OFFSETS`]).
    pub limits: Limits,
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

impl SweepRequest {
    /// Shifts per cell size are at most this many (each is a whole grid computed).
    pub const MAX_OFFSETS: usize = 4096;

    /// Checks the threshold, the offsets and the cell sizes; returns the threshold.
    pub fn check(&self) -> Result<f64, Error> {
        let threshold = check_threshold(self.threshold)?;
        if self.offsets == 0 || self.offsets > SweepRequest::MAX_OFFSETS {
            return Err(Error::Request(format!(
                "offsets per cell size must be 1 to {}, not {}",
                SweepRequest::MAX_OFFSETS,
                self.offsets
            )));
        }
        if let Some(h) = self
            .cell_sizes
            .iter()
            .find(|h| !(h.is_finite() && **h > 0.0))
        {
            return Err(Error::Request(format!(
                "cell size {h} is not a positive number"
            )));
        }
        Ok(threshold)
    }

    /// Refuses the whole sweep up front when its grids together hold more than
    /// 64 × `--max-cells` cells; `cells_at(h)` is the size of one grid of cell size `h`.
    pub(crate) fn check_total_cells(&self, cells_at: impl Fn(f64) -> u128) -> Result<(), Error> {
        let total: u128 = self
            .cell_sizes
            .iter()
            .map(|&h| cells_at(h) * self.offsets as u128)
            .sum();
        let budget = self.limits.max_cells as u128 * 64;
        if total > budget {
            return Err(Error::OverLimit {
                what: format!(
                    "a sweep of {} cell sizes × {} offsets",
                    self.cell_sizes.len(),
                    self.offsets
                ),
                needed: format!("{total} cells in all"),
                limit: format!("{budget} (64 × --max-cells)"),
                option: "--max-cells",
            });
        }
        Ok(())
    }
}

/// The grid of cell size `h` shifted by `shift` in x and y: it starts at `min − 2h + shift`
/// and has as many cells as reach `max + h`, so for every shift in `[0, h)` the geometry's
/// box `[min, max]` has a margin of at least one whole cell on every side.
pub fn shifted_grid(
    bbox: &vfgrid::BBox,
    h: f64,
    shift: f64,
) -> Result<vfgrid::Grid, vfgrid::Error> {
    let origin = bbox.min - DVec2::splat(2.0 * h) + DVec2::splat(shift);
    let count = |lo: f64, hi: f64| (((hi + h - lo) / h).ceil() as usize).max(1);
    vfgrid::Grid::from_origin(
        origin,
        DVec2::splat(h),
        count(origin.x, bbox.max.x),
        count(origin.y, bbox.max.y),
    )
}

/// Runs the sweep over `polylines`; `progress` hears about each grid before it is computed.
pub fn sweep(
    polylines: &[Vec<DVec2>],
    request: &SweepRequest,
    name: &str,
    mut progress: impl FnMut(&str),
) -> Result<Vec<SweepRow>, Error> {
    let threshold = request.check()?;
    let bbox = vfgrid::BBox::from_points(polylines.iter().flatten().copied());
    if bbox.is_empty() {
        return Err(Error::EmptyInput(name.to_string()));
    }
    request.check_total_cells(|h| {
        let size = bbox.size() / h + DVec2::splat(3.0);
        (size.x.ceil() * size.y.ceil()) as u128
    })?;
    let mut rows = Vec::with_capacity(request.cell_sizes.len());
    for &h in &request.cell_sizes {
        let mut per_offset = Vec::with_capacity(request.offsets);
        for k in 0..request.offsets {
            progress(&format!("cell size {h}, offset {k}/{}", request.offsets));
            let shift = h * k as f64 / request.offsets as f64;
            let grid = shifted_grid(&bbox, h, shift)?;
            let run = Pipeline::new(polylines.to_vec(), GridSpec::Given(grid))
                .name(name)
                .flip(request.flip)
                .method(request.method)
                .limits(request.limits)
                .run()?;
            per_offset.push(run.betti_of_cells(threshold)?);
        }
        rows.push(SweepRow::new(h, per_offset));
    }
    Ok(rows)
}

/// Rows by decreasing cell size (the order of refinement).
pub fn by_refinement(rows: &[SweepRow]) -> Vec<&SweepRow> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shift_leaves_a_cell_of_margin_on_every_side() {
        // Extents that are and are not multiples of h, shifts over the whole of [0, h).
        for (extent, h) in [(4.0, 1.0), (4.0, 0.5), (3.7, 1.0), (1.0, 0.3), (10.0, 2.5)] {
            let bbox = vfgrid::BBox::new(
                DVec2::new(-1.0, 2.0),
                DVec2::new(-1.0 + extent, 2.0 + extent),
            );
            for k in 0..64 {
                let shift = h * k as f64 / 64.0;
                let g = shifted_grid(&bbox, h, shift).unwrap();
                let b = g.bbox();
                let tol = 1e-12 * extent;
                assert!(b.min.x <= bbox.min.x - h + tol && b.min.y <= bbox.min.y - h + tol);
                assert!(
                    b.max.x >= bbox.max.x + h - tol && b.max.y >= bbox.max.y + h - tol,
                    "extent {extent}, h {h}, shift {shift}: grid ends at {:?}",
                    b.max
                );
            }
        }
    }
}
