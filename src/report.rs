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

/// `[b0, b1]` of the union of the closed squares of `mask` (cells touching at a corner are
/// connected; holes are void regions not reaching the grid border), computed from the mask
/// itself.
pub fn betti_of_mask(
    grid: &vfgrid::Grid,
    mask: &bitvec::slice::BitSlice,
) -> Result<[usize; 2], Error> {
    let values: Vec<f64> = mask.iter().map(|b| if *b { 1.0 } else { 0.0 }).collect();
    let diagram = dualcomplex::persistence_of(grid.nx(), grid.ny(), &values)?;
    Ok(diagram.betti(0.5))
}
