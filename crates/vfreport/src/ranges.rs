//! Threshold ranges of constant Betti numbers, and the widest range with given numbers.
//!
//! These are the definitions of the facade's `vfmesh::report::BettiInterval` and
//! `Run::interval_for_betti`, restated here because this crate sits below the facade; the
//! page computes nothing else (it reads these ranges from the embedded JSON).

use dualcomplex::VfDiagram;
use serde::{Deserialize, Serialize};

/// A range of thresholds over which `(b0, b1)` is constant: every `t` with
/// `above < t <= at_most` (`above` `None`: down to and including every cell).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThresholdRange {
    /// Highest threshold of the range (inclusive): a birth or death fraction.
    pub at_most: f64,
    /// The next lower event (exclusive), `None` for the last range.
    pub above: Option<f64>,
    /// Components.
    pub b0: usize,
    /// Holes.
    pub b1: usize,
}

impl ThresholdRange {
    /// Width of the range: `at_most − above`, and for the last range `at_most − lowest`
    /// (`lowest`: the lowest fraction of any cell).
    pub fn width(&self, lowest: f64) -> f64 {
        self.at_most - self.above.unwrap_or(lowest)
    }

    /// The threshold `vfmesh mesh --betti` takes in this range: the midpoint of
    /// `(above, at_most]`, or `at_most` for the last range.
    pub fn representative_threshold(&self) -> f64 {
        match self.above {
            Some(lo) => 0.5 * (lo + self.at_most),
            None => self.at_most,
        }
    }

    /// True when the range holds a threshold the CLI accepts, one in `(0, 1]`: for fractions
    /// clamped to `[0, 1]` only the last range, `at_most = 0` (every cell), does not.
    pub fn is_reachable(&self) -> bool {
        self.at_most > 0.0
    }
}

/// The ranges of `diagram`, from the highest threshold down (one per event of
/// [`VfDiagram::betti_curve`]).
pub fn threshold_ranges(diagram: &VfDiagram) -> Vec<ThresholdRange> {
    let curve = diagram.betti_curve();
    (0..curve.len())
        .map(|k| ThresholdRange {
            at_most: curve[k].0,
            above: curve.get(k + 1).map(|c| c.0),
            b0: curve[k].1[0],
            b1: curve[k].1[1],
        })
        .collect()
}

/// The widest range with Betti numbers `(b0, b1)`, as `Run::interval_for_betti` chooses
/// it: widths by [`ThresholdRange::width`] with `lowest`, and of equally wide ranges the
/// lowest (the last in order, as [`Iterator::max_by`] keeps the last maximum).
pub fn widest_range(
    ranges: &[ThresholdRange],
    lowest: f64,
    b0: usize,
    b1: usize,
) -> Option<ThresholdRange> {
    ranges
        .iter()
        .filter(|r| r.b0 == b0 && r.b1 == b1)
        .max_by(|a, b| a.width(lowest).total_cmp(&b.width(lowest)))
        .copied()
}
