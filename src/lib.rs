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
//! 6. [`meshfit`]: the mesh fitted to the geometry (pillowed, projected onto the interface,
//!    smoothed to a guaranteed quality), topology kept.
//! 7. [`vfreport`]: one self-contained HTML file in which to see the filtration and choose
//!    the topology.
//! 8. [`winding3d`] and [`vfgrid3d`]: the same for volumetric data: triangle soups (STL,
//!    OBJ), 3D grids and their fractions; [`volume`] wires them to the 3D diagram and to hex
//!    meshes ([`volume::Pipeline3`], [`volume::Run3::mesh`]).
//!
//! The workflows a user runs are here too, each one call: [`Pipeline::run`] (soup → grid →
//! fractions; the diagram when first asked for), [`Run::mesh`] (threshold or Betti target,
//! keep, defects, checks), [`sweep::sweep`] (the note's refinement study),
//! [`output::Outputs`] (a command's files land together or not at all), [`report`] (the
//! diagram as JSON or `.npy`, summaries) and [`plot`] (pictures of diagrams and sweeps).
//!
//! # Conventions
//! - y up; counter-clockwise rings wind +1. Raw volume fractions may leave `[0, 1]` (overlaps,
//!   reversed pieces) and are written as they are; the filtration and every threshold
//!   choice use them clamped to `[0, 1]`, and a threshold must lie in `(0, 1]`: a cell is
//!   retained when its fraction is `>= t`.
//! - Computation happens in a local frame (see [`frame`]), so any finite input of positive
//!   extent works; results come back in user units.
//!
//! # Example
//! ```
//! use vfmesh::{GridSpec, MeshRequest, Pipeline};
//!
//! let text = "0 0 4 0 4 4 0 4 0 0\n1 1 1 3 3 3 3 1 1 1\n"; // a square with a square hole
//! let polylines = vfmesh::parse_soup_text(text, "inline.txt")?;
//! let run = Pipeline::new(polylines, GridSpec::Cells { nx: 8, ny: 8 }).run()?;
//! assert_eq!(run.diagram()?.betti(0.5), [1, 1]);
//! // The staircase: the retained cells themselves, 64 minus the 16 of the hole.
//! let staircase = run.mesh(&MeshRequest::at(0.5).staircase())?;
//! assert_eq!(staircase.mesh.num_elements(), 64 - 16);
//! assert_eq!(staircase.mesh_betti, [1, 1]);
//! // The default mesh is fitted to the geometry (pillowed, so it has more elements),
//! // with the same topology.
//! let fitted = run.mesh(&MeshRequest::at(0.5))?;
//! assert!(fitted.mesh.num_elements() > staircase.mesh.num_elements());
//! assert_eq!(fitted.mesh_betti, [1, 1]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Crate features
//! - `svg` (default): SVG input (usvg + kurbo). GeoJSON and the text format need nothing.
//! - `cli` (default): the `vfmesh` binary (clap, anyhow, indicatif).
#![deny(missing_docs)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use bitvec::vec::BitVec;
use glam::DVec2;

pub mod frame;
pub mod input;
mod mesh;
pub mod output;
pub mod plot;
pub mod report;
pub mod sweep;
pub mod volume;

pub use dualcomplex;
pub use meshfit;
pub use phom;
pub use quadout;
pub use vfgrid;
pub use vfgrid3d;
pub use vfreport;
pub use winding;
pub use winding3d;

pub use frame::{Frame, Frame3};
pub use mesh::{MeshOutcome, MeshRequest, ThresholdChoice};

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
    #[error("{}: {err}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error (shown in the message, not as a source, so it prints once).
        err: std::io::Error,
    },
    /// Occurs when the input has no segment.
    #[error("{0}: no segments: the input is empty")]
    EmptyInput(String),
    /// Occurs when every segment of the input has zero length in double precision.
    #[error(
        "{name}: all {dropped} segments have zero length: their end points coincide in double precision (coordinates up to {magnitude:e})"
    )]
    AllZeroLength {
        /// The input.
        name: String,
        /// Segments dropped.
        dropped: usize,
        /// The largest coordinate magnitude.
        magnitude: f64,
    },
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
    /// Occurs when a request would take more work or memory than its limit allows.
    #[error("{what} needs about {needed}, over the limit of {limit} (raise it with {option})")]
    OverLimit {
        /// What would be done.
        what: String,
        /// The estimate, with its unit.
        needed: String,
        /// The limit, with its unit.
        limit: String,
        /// The option that raises the limit.
        option: &'static str,
    },
    /// Occurs when no threshold gives the requested Betti numbers.
    #[error("no threshold in (0, 1] gives b0 = {b0}, b1 = {b1}; achievable (b0, b1): {achievable}")]
    Unachievable {
        /// Requested b0.
        b0: usize,
        /// Requested b1.
        b1: usize,
        /// The pairs some threshold gives.
        achievable: String,
    },
    /// Occurs when a 3D grid would exceed the cell limit.
    #[error(
        "a grid of {} x {} x {} cells exceeds the limit of {limit} cells (see --max-cells)",
        n[0], n[1], n[2]
    )]
    TooManyCells3 {
        /// Cells along x, y, z.
        n: [usize; 3],
        /// The limit.
        limit: usize,
    },
    /// Occurs when no threshold gives the requested 3D Betti numbers.
    #[error(
        "no threshold in (0, 1] gives b0 = {}, b1 = {}, b2 = {}; achievable (b0, b1, b2): {achievable}",
        betti[0], betti[1], betti[2]
    )]
    Unachievable3 {
        /// Requested `[b0, b1, b2]`.
        betti: [usize; 3],
        /// The triples some threshold gives.
        achievable: String,
    },
    /// Occurs when a threshold is not a number in `(0, 1]`.
    #[error(
        "threshold {0} is not in (0, 1]: a cell is retained when its volume fraction is >= the threshold"
    )]
    BadThreshold(f64),
    /// Occurs when no cell is retained at the threshold.
    #[error("no cell has volume fraction >= {0}: the mesh would be empty")]
    EmptyMesh(f64),
    /// Occurs when the input or grid cannot be represented in double precision.
    #[error("{0}")]
    Unrepresentable(String),
    /// Occurs when a request is inconsistent (an option that does not apply, say).
    #[error("{0}")]
    Request(String),
    /// Occurs when writing an output fails (the output layer names the file).
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// Occurs when producing the bytes of an output fails.
    #[error("{}: {err}", path.display())]
    Writing {
        /// The output.
        path: PathBuf,
        /// What failed (shown in the message, not as a source, so it prints once).
        err: Box<Error>,
    },
    /// From `winding`.
    #[error(transparent)]
    Winding(#[from] winding::Error),
    /// From `vfgrid`.
    #[error(transparent)]
    Grid(#[from] vfgrid::Error),
    /// From `dualcomplex`.
    #[error(transparent)]
    Filtration(#[from] dualcomplex::Error),
    /// From `quadout` (meshes and output files).
    #[error(transparent)]
    Mesh(#[from] quadout::Error),
    /// From `vfreport`.
    #[error(transparent)]
    Report(#[from] vfreport::Error),
    /// From `meshfit`.
    #[error(transparent)]
    Fit(#[from] meshfit::Error),
    /// From `winding3d`.
    #[error(transparent)]
    Winding3(#[from] winding3d::Error),
    /// From `vfgrid3d`.
    #[error(transparent)]
    Grid3(#[from] vfgrid3d::Error),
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
    let text = std::fs::read_to_string(path).map_err(|err| Error::Read {
        path: path.to_path_buf(),
        err,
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
    /// Exactly this grid (user units); box, expansion and offset options do not apply.
    Given(vfgrid::Grid),
}

/// Limits checked before any work starts, so that a request too large for the machine is
/// refused with an estimate instead of an abort (see [`Limits::DEFAULT`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Cells of a grid (`--max-cells`).
    pub max_cells: usize,
    /// Winding-number evaluations of sampled fractions, cells × k² (`--max-samples`).
    pub max_samples: u64,
    /// Memory a run may use, bytes (`--max-memory`): a command's estimate, cells times its
    /// bytes per cell ([`Pipeline::memory_per_cell`]), must fit.
    pub max_memory: u64,
}

impl Limits {
    /// 2^30 cells, 2^32 sample evaluations (about a minute), and no memory limit (see
    /// [`Limits::for_this_machine`]).
    pub const DEFAULT: Limits = Limits {
        max_cells: 1 << 30,
        max_samples: 1 << 32,
        max_memory: u64::MAX,
    };

    /// [`Limits::DEFAULT`] with the memory limit set to the memory available now
    /// (`MemAvailable` of `/proc/meminfo`; no limit where that cannot be read).
    pub fn for_this_machine() -> Limits {
        let available = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
            m.lines()
                .find_map(|l| l.strip_prefix("MemAvailable:"))
                .and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
        });
        Limits {
            max_memory: available.map_or(u64::MAX, |kib| kib.saturating_mul(1024)),
            ..Limits::DEFAULT
        }
    }
}

impl Default for Limits {
    fn default() -> Limits {
        Limits::DEFAULT
    }
}

/// Bytes per cell that each workflow needs at its peak, measured on noisy and messy inputs
/// with a margin (BENCHMARKS.md): the estimates checked against [`Limits::max_memory`].
pub mod memory {
    /// Volume fractions (values and row buffers; 8.2 measured at 16384²).
    pub const FRACTIONS: u64 = 16;
    /// Fractions and the persistence diagram of a noisy field.
    pub const PERSISTENCE: u64 = 64;
    /// Fractions and a staircase mesh of every cell, before writing (27 measured at 16384²
    /// with 25 % of the cells retained).
    pub const MESH: u64 = 64;
    /// Fractions, diagram and the report's embedded data.
    pub const REPORT: u64 = 64;
}

/// The pipeline's settings, builder style.
#[derive(Clone, Debug)]
pub struct Pipeline {
    source: Source,
    grid: GridSpec,
    method: vfgrid::Method,
    bbox: Option<vfgrid::BBox>,
    bbox_expand: f64,
    offset: DVec2,
    flip: bool,
    name: String,
    limits: Limits,
    memory_per_cell: u64,
}

#[derive(Clone, Debug)]
enum Source {
    Geometry(Vec<Vec<DVec2>>),
    Fractions(vfgrid::VolumeFractions),
}

/// Everything the pipeline computed. The diagram is computed when first asked for.
#[derive(Debug)]
pub struct Run {
    /// The input curves in user units (for pictures; empty when the input was a grid).
    pub polylines: Vec<Vec<DVec2>>,
    /// The soup, in the local frame (`None` when the input was a fraction grid).
    pub soup: Option<winding::Soup>,
    /// Warnings from building the soup.
    pub warnings: Vec<winding::Warning>,
    /// Raw volume fractions on the grid in user units.
    pub fractions: vfgrid::VolumeFractions,
    /// The frame the soup and [`Run::local_grid`] live in.
    pub frame: Frame,
    local_grid: vfgrid::Grid,
    diagram: OnceLock<dualcomplex::VfDiagram>,
}

impl Pipeline {
    /// A pipeline over `polylines` on the grid `grid`, with exact fractions, no box expansion.
    pub fn new(polylines: Vec<Vec<DVec2>>, grid: GridSpec) -> Pipeline {
        Pipeline {
            source: Source::Geometry(polylines),
            grid,
            method: vfgrid::Method::Exact,
            bbox: None,
            bbox_expand: 0.0,
            offset: DVec2::ZERO,
            flip: false,
            name: "input".into(),
            limits: Limits::DEFAULT,
            memory_per_cell: memory::FRACTIONS,
        }
    }

    /// A pipeline over fractions computed elsewhere (an `.npy` grid): no geometry. Grid,
    /// method, box, offset and flip settings do not apply; [`Pipeline::run`] refuses them.
    pub fn from_fractions(fractions: vfgrid::VolumeFractions) -> Pipeline {
        let grid = GridSpec::Given(*fractions.grid());
        let mut p = Pipeline::new(Vec::new(), grid);
        p.source = Source::Fractions(fractions);
        p.method = vfgrid::Method::Given;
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

    /// Refuses grids of more cells, and sampling of more evaluations, than these limits,
    /// before allocating anything.
    pub fn limits(mut self, limits: Limits) -> Pipeline {
        self.limits = limits;
        self
    }

    /// The bytes per cell the caller's whole workflow needs (see [`memory`]), checked with
    /// the grid's cells against [`Limits::max_memory`] before anything is computed.
    pub fn memory_per_cell(mut self, bytes: u64) -> Pipeline {
        self.memory_per_cell = bytes;
        self
    }

    /// Shorthand for [`Pipeline::limits`] with only the cell limit changed.
    pub fn max_cells(mut self, max_cells: usize) -> Pipeline {
        self.limits.max_cells = max_cells;
        self
    }

    /// Names the input in errors.
    pub fn name(mut self, name: impl Into<String>) -> Pipeline {
        self.name = name.into();
        self
    }

    /// Runs soup → grid → fractions. The diagram follows on the first call of
    /// [`Run::diagram`].
    pub fn run(mut self) -> Result<Run, Error> {
        let polylines = match std::mem::replace(&mut self.source, Source::Geometry(Vec::new())) {
            Source::Fractions(fractions) => return self.run_on_fractions(fractions),
            Source::Geometry(p) => p,
        };
        let soup_box = vfgrid::BBox::from_points(polylines.iter().flatten().copied());
        let frame = if soup_box.is_empty() || !soup_box.min.is_finite() || !soup_box.max.is_finite()
        {
            // An empty input, or non-finite points, which the soup names below.
            Frame::IDENTITY
        } else {
            match self.bbox {
                Some(user) if user.min.is_finite() && user.max.is_finite() => {
                    Frame::of(&soup_box.union(user))
                }
                _ => Frame::of(&soup_box),
            }
        };
        let local: Vec<Vec<DVec2>> = polylines
            .iter()
            .map(|l| l.iter().map(|&p| frame.to_local(p)).collect())
            .collect();
        let (mut soup, warnings) = winding::Soup::from_polylines(&local)?;
        drop(local);
        if soup.is_empty() {
            let dropped = soup.stats().zero_length_dropped;
            if dropped > 0 {
                return Err(Error::AllZeroLength {
                    name: self.name,
                    dropped,
                    magnitude: soup_box.min.abs().max(soup_box.max.abs()).max_element(),
                });
            }
            return Err(Error::EmptyInput(self.name));
        }
        if self.flip {
            soup = soup.flipped();
        }
        // Errors of the grid stage name the input and the options that lay the grid.
        let grid_error = |e: Error| match e {
            Error::Grid(e) => Error::Request(format!(
                "{}: the grid (from --cells, --cell-size, --bbox, --bbox-expand, --offset): {e}",
                self.name
            )),
            Error::Request(m) => Error::Request(format!("{}: {m}", self.name)),
            other => other,
        };
        let local_grid = self.local_grid(&frame, &soup_box).map_err(grid_error)?;
        let cells = local_grid.nx().saturating_mul(local_grid.ny());
        if cells > self.limits.max_cells {
            return Err(Error::TooManyCells {
                nx: local_grid.nx(),
                ny: local_grid.ny(),
                limit: self.limits.max_cells,
            });
        }
        self.check_memory(cells)?;
        if let vfgrid::Method::Sampled { k } = self.method {
            let evaluations = (cells as u128) * (k as u128) * (k as u128);
            if evaluations > self.limits.max_samples as u128 {
                return Err(Error::OverLimit {
                    what: format!("sampling {k} x {k} points in each of {cells} cells"),
                    needed: format!("{evaluations} winding-number evaluations"),
                    limit: format!("{}", self.limits.max_samples),
                    option: "--max-samples",
                });
            }
        }
        let user_grid = frame.grid_to_user(&local_grid).map_err(|e| match e {
            Error::Unrepresentable(m) => Error::Unrepresentable(format!("{}: {m}", self.name)),
            other => other,
        })?;
        let local = vfgrid::VolumeFractions::compute(&soup, &local_grid, self.method)?;
        let fractions =
            vfgrid::VolumeFractions::from_values(user_grid, self.method, local.into_values())?;
        Ok(Run {
            polylines,
            soup: Some(soup),
            warnings,
            fractions,
            frame,
            local_grid,
            diagram: OnceLock::new(),
        })
    }

    /// A run over given fractions, refusing the settings that only apply to geometry.
    fn run_on_fractions(self, fractions: vfgrid::VolumeFractions) -> Result<Run, Error> {
        let g = *fractions.grid();
        let geometry_only = [
            (self.flip, "flipping"),
            (self.offset != DVec2::ZERO, "a grid offset"),
            (self.bbox.is_some(), "a grid box"),
            (self.bbox_expand != 0.0, "a box expansion"),
            (
                self.method != vfgrid::Method::Given,
                "a volume-fraction method",
            ),
            (self.grid != GridSpec::Given(g), "a grid size"),
        ];
        if let Some((_, what)) = geometry_only.iter().find(|(set, _)| *set) {
            return Err(Error::Request(format!(
                "{}: {what} does not apply to a volume-fraction grid (it has its own grid and values)",
                self.name
            )));
        }
        if g.len() > self.limits.max_cells {
            return Err(Error::TooManyCells {
                nx: g.nx(),
                ny: g.ny(),
                limit: self.limits.max_cells,
            });
        }
        self.check_memory(g.len())?;
        let frame = Frame::of(&g.bbox());
        let local_grid = vfgrid::Grid::from_origin(
            frame.to_local(g.origin()),
            frame.length_to_local(g.cell_size()),
            g.nx(),
            g.ny(),
        )?;
        Ok(Run {
            polylines: Vec::new(),
            soup: None,
            warnings: Vec::new(),
            fractions,
            frame,
            local_grid,
            diagram: OnceLock::new(),
        })
    }

    /// Refuses a run whose estimated peak memory exceeds the limit.
    fn check_memory(&self, cells: usize) -> Result<(), Error> {
        check_memory(&self.name, cells, self.memory_per_cell, &self.limits)
    }

    /// The grid in the local frame, from the spec in user units.
    fn local_grid(&self, frame: &Frame, soup_box: &vfgrid::BBox) -> Result<vfgrid::Grid, Error> {
        if let GridSpec::Given(g) = self.grid {
            return Ok(vfgrid::Grid::from_origin(
                frame.to_local(g.origin()),
                frame.length_to_local(g.cell_size()),
                g.nx(),
                g.ny(),
            )?);
        }
        let user_box = self.bbox.unwrap_or(*soup_box);
        let bbox = frame
            .box_to_local(&user_box)
            .expanded_by_fraction(self.bbox_expand);
        let smallest = bbox.size().min_element();
        if smallest.is_nan() || smallest <= 0.0 {
            return Err(Error::Request(format!(
                "the grid box [{}, {}, {}, {}] has no area (the geometry lies on a line or a point); give --bbox",
                number(user_box.min.x),
                number(user_box.min.y),
                number(user_box.max.x),
                number(user_box.max.y)
            )));
        }
        let grid = match self.grid {
            GridSpec::Cells { nx, ny } => {
                if nx.saturating_mul(ny) > self.limits.max_cells {
                    return Err(Error::TooManyCells {
                        nx,
                        ny,
                        limit: self.limits.max_cells,
                    });
                }
                vfgrid::Grid::new(bbox, nx, ny)?
            }
            GridSpec::CellSize(h) => {
                let local_h = frame.length_to_local(h);
                // Refuse absurd counts before Grid builds anything.
                let counts = (bbox.size() / local_h).ceil();
                if counts.is_finite() && counts.x * counts.y > self.limits.max_cells as f64 {
                    return Err(Error::TooManyCells {
                        nx: counts.x as usize,
                        ny: counts.y as usize,
                        limit: self.limits.max_cells,
                    });
                }
                vfgrid::Grid::from_cell_size(bbox, local_h).map_err(|e| {
                    // Name the user's cell size, not the local one.
                    match e.kind() {
                        vfgrid::ErrorKind::BadCellSize { .. } => Error::Request(format!(
                            "cell size {} x {} is not finite and positive",
                            h.x, h.y
                        )),
                        _ => Error::Grid(e),
                    }
                })?
            }
            GridSpec::Given(_) => unreachable!("handled above"),
        };
        Ok(grid.shifted(frame.length_to_local(self.offset)))
    }
}

/// Refuses a run of `cells` cells at `per_cell` bytes each whose estimate exceeds
/// [`Limits::max_memory`], naming `name` and the option that raises the limit.
pub(crate) fn check_memory(
    name: &str,
    cells: usize,
    per_cell: u64,
    limits: &Limits,
) -> Result<(), Error> {
    let needed = (cells as u128) * (per_cell as u128);
    if needed > limits.max_memory as u128 {
        let gib = |b: u128| format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64);
        return Err(Error::OverLimit {
            what: format!("{name}: {cells} cells"),
            needed: format!("{} ({per_cell} bytes per cell)", gib(needed)),
            limit: gib(limits.max_memory as u128),
            option: "--max-memory",
        });
    }
    Ok(())
}

/// A number for a message or a report line: as typed for everyday magnitudes, in exponent
/// form beyond (and for infinities and NaN as Rust prints them), so that 1e308 or a cell
/// of 2.5e-301 is not three hundred digits.
pub fn number(x: f64) -> String {
    if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// Checks that `t` is a threshold a user can ask for: a number in `(0, 1]`.
pub fn check_threshold(t: f64) -> Result<f64, Error> {
    let (lo, hi) = dualcomplex::THRESHOLDS;
    if t > lo && t <= hi {
        Ok(t)
    } else {
        Err(Error::BadThreshold(t))
    }
}

impl Run {
    /// The persistence diagram of the fractions clamped to `[0, 1]`, in volume-fraction
    /// units; computed on the first call (by union-find), then kept.
    pub fn diagram(&self) -> Result<&dualcomplex::VfDiagram, Error> {
        if let Some(d) = self.diagram.get() {
            return Ok(d);
        }
        let d = dualcomplex::persistence(&self.fractions)?;
        Ok(self.diagram.get_or_init(|| d))
    }

    /// True when the diagram has been computed.
    pub fn has_diagram(&self) -> bool {
        self.diagram.get().is_some()
    }

    /// The grid in the local frame (the soup's coordinates).
    pub fn local_grid(&self) -> &vfgrid::Grid {
        &self.local_grid
    }

    /// The cells retained at threshold `t` (`fraction >= t`); `t` must be in `(0, 1]`.
    pub fn retained(&self, t: f64) -> Result<BitVec, Error> {
        let t = check_threshold(t)?;
        Ok(self.fractions.values().iter().map(|&v| v >= t).collect())
    }

    /// `[b0, b1]` of the cells retained at `t`, by labelling them (no diagram needed):
    /// components 8-connected, holes the void regions that do not reach the border.
    pub fn betti_of_cells(&self, t: f64) -> Result<[usize; 2], Error> {
        let mask = self.retained(t)?;
        Ok(quadout::defects::cell_betti(self.fractions.grid(), &mask)?)
    }

    /// Where raw fractions leave `[0, 1]` (overlaps above 1, reversed pieces below 0).
    pub fn out_of_range(&self) -> vfgrid::OutOfRange {
        self.fractions.out_of_range()
    }
}
