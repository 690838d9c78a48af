//! What the pipeline tells the analyst, as data: the grid description, the persistence
//! summary, and the whole diagram as JSON (streamed) or as a `.npy` array.
//!
//! # The diagram files
//! - JSON (`persistence -o diagram.json`): `{"grid": {...}, "threshold_convention": ">=",
//!   "pairs": [{"dim", "birth", "death", "birth_cell", "death_cell"}, ...],
//!   "zero_persistence": [n0, n1], "betti_intervals": [{"at_most", "above", "b0", "b1"}, ...]}`.
//!   Written as it is serialized, never built in memory.
//! - `.npy` (`persistence -o diagram.npy`): float64, shape `(pairs, 7)`, one row per pair:
//!   `dim, birth, death, birth_i, birth_j, death_i, death_j`. The essential component has
//!   `death = -inf` and death cell `-1, -1`. Units are volume fractions (`birth >= death`);
//!   GUDHI and CubicalRipser run on `1 − fraction`, where a pair is `(1 − birth, 1 − death)`.

use std::io::Write;

use dualcomplex::{BettiRange, VfDiagram, VfInterval};
use serde::Serialize;
use serde::ser::{SerializeSeq, Serializer};

use crate::{Error, Run};

/// The grid, as the outputs describe it.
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

impl Run {
    /// The grid description.
    pub fn grid_info(&self) -> GridInfo {
        let g = self.fractions.grid();
        let b = g.bbox();
        let method = self.fractions.method();
        GridInfo {
            bbox: [b.min.x, b.min.y, b.max.x, b.max.y],
            cells: [g.nx(), g.ny()],
            method: method.name(),
            samples: method.samples(),
        }
    }
}

/// One persistence pair in volume-fraction units (`birth >= death`; `death` null when
/// essential), as the JSON files spell it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

impl From<VfInterval> for Pair {
    fn from(i: VfInterval) -> Pair {
        Pair {
            dim: i.dim,
            birth: i.birth,
            death: i.death,
            birth_cell: i.birth_cell,
            death_cell: i.death_cell,
        }
    }
}

/// Where raw fractions leave `[0, 1]`, as reports spell it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutOfRangeInfo {
    /// Cells above 1 (overlapping or duplicated geometry).
    pub above_one: usize,
    /// The largest value and its cell.
    pub max: Option<(f64, [usize; 2])>,
    /// Cells below 0 (reversed pieces).
    pub below_zero: usize,
    /// The smallest value and its cell.
    pub min: Option<(f64, [usize; 2])>,
}

impl From<vfgrid::OutOfRange> for OutOfRangeInfo {
    fn from(r: vfgrid::OutOfRange) -> OutOfRangeInfo {
        OutOfRangeInfo {
            above_one: r.above_one,
            max: r.max,
            below_zero: r.below_zero,
            min: r.min,
        }
    }
}

/// The persistence summary a command prints: counts, the most persistent features, Betti
/// numbers at chosen thresholds and for all cells, and the widest ranges of constant
/// topology. Built by selection and single passes, never by sorting the whole diagram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PersistenceSummary {
    /// The grid.
    pub grid: GridInfo,
    /// Always `">="`.
    pub threshold_convention: &'static str,
    /// Features of nonzero persistence, `[components, holes]`.
    pub features: [usize; 2],
    /// Zero-persistence pairs left out, `[dim 0, dim 1]`.
    pub zero_persistence: [usize; 2],
    /// The most persistent features, most persistent first.
    pub most_persistent: Vec<Pair>,
    /// `(threshold, [b0, b1])` at each requested threshold.
    pub at: Vec<(f64, [usize; 2])>,
    /// `[b0, b1]` with every cell retained.
    pub all_cells: [usize; 2],
    /// The widest ranges of constant `(b0, b1)` in `(0, 1]`, widest first.
    pub widest_ranges: Vec<BettiRange>,
    /// Raw fractions outside `[0, 1]`.
    pub out_of_range: OutOfRangeInfo,
}

/// How many features and ranges a summary lists.
pub const SUMMARY_TOP: usize = 8;
/// How many widest ranges a summary lists.
pub const SUMMARY_RANGES: usize = 5;

impl Run {
    /// The persistence summary with Betti numbers at `thresholds` (each must be in `(0, 1]`).
    pub fn persistence_summary(&self, thresholds: &[f64]) -> Result<PersistenceSummary, Error> {
        for &t in thresholds {
            crate::check_threshold(t)?;
        }
        let d = self.diagram()?;
        let counts = [0u8, 1].map(|dim| d.inner().dim_slice(dim).len());
        let mut at_list: Vec<f64> = thresholds.to_vec();
        at_list.push(0.0); // every cell: the clamped fractions are >= 0
        let (widest, (betti, most_persistent, out_of_range)) = rayon::join(
            || d.widest_ranges(SUMMARY_RANGES),
            || {
                (
                    d.betti_at(&at_list),
                    d.most_persistent(SUMMARY_TOP, None),
                    self.out_of_range(),
                )
            },
        );
        Ok(PersistenceSummary {
            grid: self.grid_info(),
            threshold_convention: ">=",
            features: counts,
            zero_persistence: [d.zero_persistence(0), d.zero_persistence(1)],
            most_persistent: most_persistent.into_iter().map(Pair::from).collect(),
            at: thresholds
                .iter()
                .copied()
                .zip(betti.iter().copied())
                .collect(),
            all_cells: betti[thresholds.len()],
            widest_ranges: widest,
            out_of_range: out_of_range.into(),
        })
    }
}

/// The pairs of a diagram as a JSON array, serialized one by one.
struct Pairs<'a>(&'a VfDiagram);

impl Serialize for Pairs<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for iv in self.0.iter() {
            seq.serialize_element(&Pair::from(iv))?;
        }
        seq.end()
    }
}

/// The threshold ranges of a diagram as a JSON array, serialized one by one.
struct Ranges<'a>(&'a VfDiagram);

impl Serialize for Ranges<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(None)?;
        let mut failed = None;
        self.0.for_each_range(|r| {
            if failed.is_none() {
                failed = seq.serialize_element(&r).err();
            }
        });
        match failed {
            Some(e) => Err(e),
            None => seq.end(),
        }
    }
}

#[derive(Serialize)]
struct DiagramJson<'a> {
    grid: GridInfo,
    threshold_convention: &'static str,
    pairs: Pairs<'a>,
    zero_persistence: [usize; 2],
    betti_intervals: Ranges<'a>,
}

/// Writes the whole diagram as JSON (see the [module docs](self)), streaming.
pub fn write_diagram_json(w: &mut dyn Write, run: &Run) -> Result<(), Error> {
    let d = run.diagram()?;
    let doc = DiagramJson {
        grid: run.grid_info(),
        threshold_convention: ">=",
        pairs: Pairs(d),
        zero_persistence: [d.zero_persistence(0), d.zero_persistence(1)],
        betti_intervals: Ranges(d),
    };
    serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::from)?;
    w.write_all(b"\n")?;
    Ok(())
}

/// Writes the interactive HTML report of `run` (see [`vfreport`]): the fraction field and
/// input curves, the cells retained at a slider threshold, diagram, barcode, Betti curve and
/// ranges, and `command`, the `vfmesh mesh` line that remakes this grid.
pub fn write_html_report(
    w: &mut dyn Write,
    run: &Run,
    title: &str,
    command: vfreport::MeshCommand,
) -> Result<(), Error> {
    let diagram = run.diagram()?;
    let input = vfreport::ReportInput::new(&run.fractions, diagram)
        .polylines(&run.polylines)
        .title(title)
        .command(command);
    vfreport::write_html(w, &input, &vfreport::ReportOptions::default())?;
    Ok(())
}

/// Writes the interactive 3D HTML report of `run` (see [`vfreport::volume`]): slices of the
/// fraction field with the voxels retained at a slider threshold, the live `(b0, b1, b2)`,
/// the diagram (H0, H1, H2), the 3D Betti curve, targets, and `command`, the `vfmesh mesh`
/// line that remakes this grid. Grids above [`vfreport::MAX_REPORT_VOXELS`] (256³) are
/// refused before the diagram is computed.
pub fn write_html_report3(
    w: &mut dyn Write,
    run: &crate::volume::Run3,
    title: &str,
    command: vfreport::MeshCommand,
) -> Result<(), Error> {
    vfreport::volume::check_size(run.fractions.grid().counts(), vfreport::MAX_REPORT_VOXELS)?;
    let diagram = run.diagram()?;
    let input = vfreport::ReportInput3::new(&run.fractions, diagram)
        .title(title)
        .command(command);
    vfreport::write_html3(w, &input, &vfreport::Report3Options::default())?;
    Ok(())
}

/// Writes the whole diagram as a float64 `.npy` array of shape `(pairs, 7)` (see the
/// [module docs](self)), streaming.
pub fn write_diagram_npy(w: &mut dyn Write, run: &Run) -> Result<(), Error> {
    let d = run.diagram()?;
    let values = d.iter().flat_map(|iv| {
        let (di, dj) = iv
            .death_cell
            .map_or((-1.0, -1.0), |[i, j]| (i as f64, j as f64));
        [
            f64::from(iv.dim),
            iv.birth,
            iv.death.unwrap_or(f64::NEG_INFINITY),
            iv.birth_cell[0] as f64,
            iv.birth_cell[1] as f64,
            di,
            dj,
        ]
    });
    vfgrid::npy::write_f64_array(w, &[d.len(), 7], values)?;
    Ok(())
}
