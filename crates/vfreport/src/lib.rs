//! One self-contained interactive HTML file in which an analyst sees the threshold filtration
//! of a volume-fraction grid and chooses the topology of the mesh.
//!
//! [`write_html`] embeds the fractions, the persistence diagram, the threshold ranges of
//! constant Betti numbers and the input curves (simplified for drawing) compactly in one page
//! with inline script and style: no network, no external file. In the page a threshold slider
//! and number field update the retained cells and the live `(b0, b1)` at once; clicking a
//! point of the persistence diagram or a bar of the barcode highlights the feature's cells;
//! choosing a target `(b0, b1)` jumps to the widest range that gives it; and the page prints
//! the `vfmesh mesh … --threshold T` command for the current choice.
//!
//! [`write_html3`] does the same for a 3D grid ([`volume`]): slices of the fractions along x,
//! y or z with the voxels retained at the threshold outlined, the live `(b0, b1, b2)`, the
//! diagram of [`dualcomplex::persistence3`] (H0, H1, H2; a click slices through the feature's
//! birth voxel), the 3D Betti curve, targets and the command. Its conventions are those below
//! with [`dualcomplex::VfDiagram3`] for [`dualcomplex::VfDiagram`]; every voxel is embedded,
//! up to [`MAX_REPORT_VOXELS`] (256³), and larger grids are refused.
//!
//! # Conventions
//! - **One definition.** Every diagram, threshold range and target in the report is
//!   `dualcomplex`'s, the one `vfmesh mesh` uses: the diagram is
//!   [`dualcomplex::persistence`] (of the fractions clamped to `[0, 1]`), the ranges are
//!   [`dualcomplex::VfDiagram::ranges`] and a target `(b0, b1)` goes to
//!   [`dualcomplex::widest_with`]'s range at its
//!   [`representative_threshold`](dualcomplex::BettiRange::representative_threshold). The
//!   page reads the ranges from the embedded data and computes none of its own.
//! - **Clamped fractions.** [`ReportInput::new`] takes the *raw* fractions (cells outside
//!   `[0, 1]` are shown as input defects: above 1 from overlaps, below 0 from reversed
//!   pieces; the field is drawn and embedded clamped) or already clamped ones (then no
//!   defect is shown), and the diagram [`dualcomplex::persistence`] of the same fractions.
//!   Each feature's birth and death are checked against the clamped fraction of its cell,
//!   so a diagram of the raw values is refused ([`ErrorKind::DiagramMismatch`]).
//! - **Thresholds.** A cell is retained at `t` iff its (clamped) fraction `>= t`; thresholds
//!   are in `(0, 1]` ([`dualcomplex::THRESHOLDS`]), where clamped and raw fractions retain
//!   the same cells. The page's live `(b0, b1)` counts the features with `birth >= t` and
//!   (`death` essential or `t > death`), in `f64` on the embedded values:
//!   [`dualcomplex::VfDiagram::betti`] exactly.
//! - **Cells** are `[i, j]`, column from `xmin`, row from `ymin` (y up), index `j * nx + i`,
//!   as [`vfgrid::Grid`]; the page draws row 0 at the bottom. Retained cells touching at a
//!   corner are connected, void cells only through edges, and outside the grid is void
//!   (`phom::grid2d`): the page's highlights are [`dualcomplex::component_at`] and
//!   [`dualcomplex::hole_at`], computed in the page by flood fill on the embedded fractions.
//! - **Ranges and targets.** The ranges partition `(0, 1]` from the top down (the first has
//!   `at_most = 1`, the last `above = 0`); a target jumps to the widest range with the
//!   requested numbers (of equally wide ones the highest), at its midpoint.
//! - **Large grids.** Up to [`ReportOptions::max_exact_cells`] cells every fraction is
//!   embedded; views wider than [`ReportOptions::max_view_side`] show blocks (a block is
//!   drawn retained when any of its cells is, the field as the block mean), as the page says.
//!   Above the limit only block maxima and means are embedded: `(b0, b1)` stay exact, cell
//!   highlights are replaced by markers of the birth and death cells.
//!
//! # Example
//! ```
//! use glam::DVec2;
//! use vfgrid::{BBox, Grid, Method, VolumeFractions};
//! use vfreport::{MeshCommand, ReportInput, ReportOptions};
//!
//! // A ring around a hole on a 3 × 3 grid; one cell overlaps (raw fraction 1.2).
//! let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::splat(3.0)), 3, 3)?;
//! let raw = vec![0.9, 1.2, 0.9, 0.9, 0.2, 0.9, 0.9, 0.9, 0.9];
//! let fractions = VolumeFractions::from_values(grid, Method::Given, raw)?;
//! let diagram = dualcomplex::persistence(&fractions)?; // of the clamped fractions
//! assert_eq!(diagram.betti(0.5), [1, 1]);
//!
//! let input = ReportInput::new(&fractions, &diagram)
//!     .title("ring")
//!     .command(MeshCommand::new("ring.txt", ["--cells", "3"]));
//! let mut html = Vec::new();
//! vfreport::write_html(&mut html, &input, &ReportOptions::default())?;
//!
//! let data = vfreport::Embedded::from_html(std::str::from_utf8(&html)?)?;
//! assert_eq!(data.meta.defects.above_one, 1);
//! assert_eq!(data.f64s("fractions").map(|f| f[1]), Some(1.0)); // clamped
//! assert_eq!(data.ranges()?, diagram.ranges());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod command;
pub mod embed;
mod error;
mod html;
pub mod simplify;
pub mod volume;

use std::io::Write;

use dualcomplex::VfDiagram;
use glam::DVec2;
use vfgrid::VolumeFractions;

pub use command::{MeshCommand, format_threshold, shell_quote};
pub use embed::{Embedded, EmbeddedData};
pub use error::{Error, ErrorKind};
pub use volume::{Embedded3, MAX_REPORT_VOXELS, Report3Options, ReportInput3, write_html3};

/// What a report shows: the fractions, their diagram, and optionally the input curves, a
/// title and the command line that made the grid.
#[derive(Clone, Debug)]
pub struct ReportInput<'a> {
    fractions: &'a VolumeFractions,
    diagram: &'a VfDiagram,
    polylines: &'a [Vec<DVec2>],
    title: Option<String>,
    command: Option<MeshCommand>,
}

impl<'a> ReportInput<'a> {
    /// A report of `fractions` (raw or clamped; see the crate's conventions) and `diagram`,
    /// their diagram by [`dualcomplex::persistence`] (that of the fractions clamped to
    /// `[0, 1]`).
    pub fn new(fractions: &'a VolumeFractions, diagram: &'a VfDiagram) -> Self {
        ReportInput {
            fractions,
            diagram,
            polylines: &[],
            title: None,
            command: None,
        }
    }

    /// The input curves, in the grid's coordinates, drawn over the fraction field
    /// (simplified by Douglas–Peucker to [`ReportOptions::curve_tolerance`]; non-finite
    /// points are skipped).
    pub fn polylines(mut self, polylines: &'a [Vec<DVec2>]) -> Self {
        self.polylines = polylines;
        self
    }

    /// The page's title (the input's name, say).
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The command line pieces for the page's `vfmesh mesh …` line.
    pub fn command(mut self, command: MeshCommand) -> Self {
        self.command = Some(command);
        self
    }
}

/// How a report is laid out.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ReportOptions {
    /// Douglas–Peucker tolerance for drawing the curves, in cells (of the smaller cell
    /// side after scaling each axis to cells). Default 0.25: below what a view shows.
    pub curve_tolerance: f64,
    /// Widest view in pixels per axis before cells are shown in blocks. Default 1024.
    pub max_view_side: usize,
    /// Largest grid whose fractions are all embedded. Default 2²² (2048²). Above it only
    /// block maxima and means are.
    pub max_exact_cells: usize,
    /// Most persistent features per dimension shown in the barcode. Default 30.
    pub barcode_features: usize,
    /// The threshold the page opens at, in `(0, 1]`. Default 0.5.
    pub initial_threshold: f64,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            curve_tolerance: 0.25,
            max_view_side: 1024,
            max_exact_cells: 1 << 22,
            barcode_features: 30,
            initial_threshold: 0.5,
        }
    }
}

/// Writes the report of `input` as one self-contained HTML file.
///
/// Errors when a fraction is NaN, when the diagram is not that of the clamped fractions,
/// when an option is out of range, or when writing fails.
pub fn write_html(
    w: impl Write,
    input: &ReportInput,
    options: &ReportOptions,
) -> Result<(), Error> {
    html::write(w, input, options)
}
