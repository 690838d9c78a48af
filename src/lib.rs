//! vfmesh: mesh ugly planar geometry the way Sandia's Sculpt does, and see and choose the
//! topology of the mesh before it is built.
//!
//! The pipeline, one crate per stage (this facade only wires them):
//!
//! 1. [`winding`]: a segment soup (open chains, gaps, overlaps allowed) and its generalized
//!    winding number, so "inside" is defined for broken geometry.
//! 2. [`vfgrid`]: a background grid and the volume fraction of every cell, exact or sampled.
//! 3. [`dualcomplex`]: the note's filtration of the grid by volume fraction.
//! 4. [`phom`]: its persistent homology: births, deaths, Betti numbers at any threshold.
//! 5. [`quadout`]: the quad mesh of the retained cells (`fraction >= threshold`), its defects
//!    and quality, in VTK/VTU/Gmsh/Abaqus/OBJ/Exodus II, and pictures.
//!
//! # Example
//! ```
//! use vfmesh::{GridSpec, Pipeline};
//!
//! let text = "0 0 4 0 4 4 0 4 0 0\n1 1 1 3 3 3 3 1 1 1\n"; // a square with a square hole
//! let polylines = vfmesh::parse_soup_text(text, "inline.txt")?;
//! let run = Pipeline::new(polylines, GridSpec::Cells { nx: 8, ny: 8 }).run()?;
//! assert_eq!(run.diagram.betti(0.5), [1, 1]);
//! let mesh = run.mesh_at(0.5)?;
//! assert_eq!(mesh.num_elements(), 64 - 16);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

use std::path::{Path, PathBuf};

use bitvec::vec::BitVec;
use glam::DVec2;

pub mod input;
pub mod report;

pub use dualcomplex;
pub use phom;
pub use quadout;
pub use vfgrid;
pub use winding;

/// An error of the pipeline: what failed, with the file and line where one is concerned.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Occurs when an input file cannot be parsed.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Occurs when an input file is malformed as a whole (no line to name).
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Occurs when an input file cannot be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Occurs when the input has no segment.
    #[error("{0}: no segments: the input is empty")]
    EmptyInput(String),
    /// Occurs when a grid would exceed the cell limit.
    #[error("a grid of {nx} x {ny} cells exceeds the limit of {limit} cells (see --max-cells)")]
    TooManyCells {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
        /// The limit.
        limit: usize,
    },
    /// Occurs when no threshold gives the requested Betti numbers.
    #[error("no threshold gives b0 = {b0}, b1 = {b1}; achievable (b0, b1): {achievable}")]
    Unachievable {
        /// Requested b0.
        b0: usize,
        /// Requested b1.
        b1: usize,
        /// The pairs some threshold gives.
        achievable: String,
    },
    /// Occurs when a threshold is not a finite number.
    #[error("threshold {0} is not a finite number")]
    BadThreshold(f64),
    /// From `winding`.
    #[error(transparent)]
    Winding(#[from] winding::Error),
    /// From `vfgrid`.
    #[error(transparent)]
    Grid(#[from] vfgrid::Error),
    /// From `dualcomplex`.
    #[error(transparent)]
    Filtration(#[from] dualcomplex::Error),
    /// From `quadout`.
    #[error(transparent)]
    Mesh(#[from] quadout::Error),
}

/// Parses the plain-text segment-soup format: one polyline per line, `x0 y0 x1 y1 …`
/// separated by whitespace; a closed ring repeats its first point; blank lines and lines
/// starting with `#` are skipped. `origin` names the source in errors.
pub fn parse_soup_text(text: &str, origin: impl AsRef<Path>) -> Result<Vec<Vec<DVec2>>, Error> {
    winding::text::parse_polylines(text).map_err(|e| Error::Parse {
        path: origin.as_ref().to_path_buf(),
        line: e.line,
        message: e.message,
    })
}

/// Reads a segment-soup text file (see [`parse_soup_text`]).
pub fn read_soup_text(path: impl AsRef<Path>) -> Result<Vec<Vec<DVec2>>, Error> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_soup_text(&text, path)
}

/// How the background grid is laid over the geometry's bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridSpec {
    /// `nx × ny` cells over the box.
    Cells {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Cells of this size, as many as cover the box.
    CellSize(DVec2),
}

/// The pipeline's settings, builder style.
#[derive(Clone, Debug)]
pub struct Pipeline {
    fractions: Option<vfgrid::VolumeFractions>,
    bbox: Option<vfgrid::BBox>,
    polylines: Vec<Vec<DVec2>>,
    grid: GridSpec,
    method: vfgrid::Method,
    bbox_expand: f64,
    offset: DVec2,
    flip: bool,
    name: String,
    max_cells: usize,
}

/// Default limit on grid cells (`Pipeline::max_cells`): 2^28 cells, about 2 GiB of fractions.
pub const DEFAULT_MAX_CELLS: usize = 1 << 28;

/// Everything the pipeline computed.
#[derive(Clone, Debug)]
pub struct Run {
    /// The input curves (for pictures; empty when the input was a fraction grid).
    pub polylines: Vec<Vec<DVec2>>,
    /// The soup (`None` when the input was a fraction grid).
    pub soup: Option<winding::Soup>,
    /// Warnings from building the soup.
    pub warnings: Vec<winding::Warning>,
    /// Volume fractions on the grid.
    pub fractions: vfgrid::VolumeFractions,
    /// The persistence diagram in volume-fraction units.
    pub diagram: dualcomplex::VfDiagram,
}

impl Pipeline {
    /// A pipeline over `polylines` on the grid `grid`, with exact fractions, no box expansion.
    pub fn new(polylines: Vec<Vec<DVec2>>, grid: GridSpec) -> Pipeline {
        Pipeline {
            fractions: None,
            bbox: None,
            polylines,
            grid,
            method: vfgrid::Method::Exact,
            bbox_expand: 0.0,
            offset: DVec2::ZERO,
            flip: false,
            name: "input".into(),
            max_cells: DEFAULT_MAX_CELLS,
        }
    }

    /// A pipeline over fractions computed elsewhere (an `.npy` grid): no geometry, no grid
    /// options; the diagram and meshes come from these values.
    pub fn from_fractions(fractions: vfgrid::VolumeFractions) -> Pipeline {
        let grid = fractions.grid();
        let mut p = Pipeline::new(
            Vec::new(),
            GridSpec::Cells {
                nx: grid.nx(),
                ny: grid.ny(),
            },
        );
        p.fractions = Some(fractions);
        p
    }

    /// Lays the grid over this box instead of the geometry's bounding box.
    pub fn bbox(mut self, bbox: Option<vfgrid::BBox>) -> Pipeline {
        self.bbox = bbox;
        self
    }

    /// Volume-fraction method (exact by default).
    pub fn method(mut self, method: vfgrid::Method) -> Pipeline {
        self.method = method;
        self
    }

    /// Grows the bounding box by this fraction of its extent on every side (Sculpt's
    /// `bbox_expand`).
    pub fn bbox_expand(mut self, fraction: f64) -> Pipeline {
        self.bbox_expand = fraction;
        self
    }

    /// Shifts the grid by `offset` (in input units).
    pub fn offset(mut self, offset: DVec2) -> Pipeline {
        self.offset = offset;
        self
    }

    /// Reverses every segment (for inputs whose domain winds −1).
    pub fn flip(mut self, flip: bool) -> Pipeline {
        self.flip = flip;
        self
    }

    /// Refuses grids of more cells than this, before allocating anything.
    pub fn max_cells(mut self, max_cells: usize) -> Pipeline {
        self.max_cells = max_cells;
        self
    }

    /// Names the input in errors.
    pub fn name(mut self, name: impl Into<String>) -> Pipeline {
        self.name = name.into();
        self
    }

    /// Runs soup → grid → fractions → diagram.
    pub fn run(self) -> Result<Run, Error> {
        if let Some(fractions) = self.fractions {
            let diagram = dualcomplex::persistence(&fractions)?;
            return Ok(Run {
                polylines: Vec::new(),
                soup: None,
                warnings: Vec::new(),
                fractions,
                diagram,
            });
        }
        let (mut soup, warnings) = winding::Soup::from_polylines(&self.polylines)?;
        if soup.is_empty() {
            return Err(Error::EmptyInput(self.name));
        }
        if self.flip {
            soup = soup.flipped();
        }
        let bbox = self
            .bbox
            .unwrap_or_else(|| soup.bbox())
            .expanded_by_fraction(self.bbox_expand);
        let grid = match self.grid {
            GridSpec::Cells { nx, ny } => vfgrid::Grid::new(bbox, nx, ny)?,
            GridSpec::CellSize(h) => vfgrid::Grid::from_cell_size(bbox, h)?,
        }
        .shifted(self.offset);
        if grid.nx().saturating_mul(grid.ny()) > self.max_cells {
            return Err(Error::TooManyCells {
                nx: grid.nx(),
                ny: grid.ny(),
                limit: self.max_cells,
            });
        }
        let fractions = vfgrid::VolumeFractions::compute(&soup, &grid, self.method)?;
        let diagram = dualcomplex::persistence(&fractions)?;
        Ok(Run {
            polylines: self.polylines,
            soup: Some(soup),
            warnings,
            fractions,
            diagram,
        })
    }
}

impl Run {
    /// The cells retained at threshold `t` (`fraction >= t`).
    pub fn retained(&self, t: f64) -> Result<BitVec, Error> {
        if !t.is_finite() {
            return Err(Error::BadThreshold(t));
        }
        Ok(self.fractions.values().iter().map(|&v| v >= t).collect())
    }

    /// The quad mesh of the cells retained at `t`, with the volume fraction as cell data.
    pub fn mesh_at(&self, t: f64) -> Result<quadout::QuadMesh, Error> {
        let mask = self.retained(t)?;
        let mut mesh =
            quadout::QuadMesh::extract(self.fractions.grid(), &mask, quadout::PinchMode::Keep)?;
        mesh.add_cell_field("volume_fraction", self.fractions.values())?;
        Ok(mesh)
    }
}
