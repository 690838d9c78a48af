//! Volumetric data: a triangle soup (STL, OBJ) or a 3D grid (`.npy` fractions, segmented
//! labels) → 3D volume fractions → diagram (components, tunnels, cavities) → hex mesh.
//!
//! The 3D counterpart of [`crate::Pipeline`], wiring [`winding3d`], [`vfgrid3d`],
//! [`dualcomplex`]'s 3D filtration and [`quadout`]'s hex meshes.
//!
//! # Conventions
//! - Triangles are oriented by `(b − a) × (c − a)`; a closed surface with outward normals
//!   winds `+1` inside. Raw fractions may leave `[0, 1]` and are written as they are; the
//!   diagram and every threshold choice use them clamped, and a threshold is in `(0, 1]`:
//!   a voxel is retained when its fraction is `>= t`.
//! - Topology is that of the union of the retained closed voxels (the T-construction):
//!   voxels touching at a face, an edge or a corner are connected. A hex mesh whose
//!   non-manifold edges and vertices are kept ([`quadout::NonManifoldResolution::Keep`],
//!   the default) shares nodes there, so its Betti numbers are the diagram's; filling or
//!   splitting them may change the topology, and [`HexOutcome`] reports both.
//!
//! # Example
//! ```
//! use glam::DVec3;
//! use vfmesh::volume::{Grid3Spec, HexRequest, Pipeline3};
//! use vfmesh::winding3d::Soup;
//!
//! // An axis-aligned cube [0.5, 3.5]³, outward normals, on a 4 × 4 × 4 grid of [0, 4]³.
//! let corner = |i: usize| DVec3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64) * 3.0 + 0.5;
//! let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
//! let triangles: Vec<[DVec3; 3]> = quads
//!     .iter()
//!     .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
//!     .map(|t| t.map(corner))
//!     .collect();
//! let (soup, _) = Soup::from_triangles(&triangles)?;
//! let run = Pipeline3::new(soup, Grid3Spec::Cells([4, 4, 4]))
//!     .bbox(Some(vfmesh::vfgrid3d::BBox3::new(DVec3::ZERO, DVec3::splat(4.0))))
//!     .run()?;
//! // Corner voxels are 1/8 inside, edge voxels 1/4, face voxels 1/2, the core 1.
//! assert_eq!(run.diagram()?.betti(0.5), [1, 0, 0]);
//! let outcome = run.mesh(&HexRequest::at(0.5))?;
//! assert_eq!(outcome.mesh.num_elements(), 64 - 8 - 24); // no corners, no edges
//! assert_eq!(outcome.mesh_betti, [1, 0, 0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::Path;
use std::sync::OnceLock;

use bitvec::vec::BitVec;
use glam::DVec3;
use vfgrid3d::{BBox3, Grid3, Method, VolumeFractions3};
use winding3d::Soup;

use crate::{Error, Frame3, Limits, check_threshold, number};

/// Bytes per voxel that each 3D workflow needs at its peak, with a margin: the estimates
/// checked against [`Limits::max_memory`].
pub mod memory {
    /// Volume fractions (values and per-column buffers; 12 measured at 256³).
    pub const FRACTIONS: u64 = 24;
    /// Fractions and the persistence diagram of a noisy field, H1 columns included (67
    /// measured at 256³, 71 at 512³).
    pub const PERSISTENCE: u64 = 96;
    /// Fractions, masks and a hex mesh before writing (104 measured at 256³ with 30 % of
    /// the voxels retained).
    pub const MESH: u64 = 160;
    /// Fractions, the diagram and the HTML report's copies of every voxel (clamped,
    /// little-endian, shuffled, compressed, base64: about 40 bytes): estimated from
    /// [`PERSISTENCE`], not measured.
    pub const REPORT: u64 = 160;
}

/// A surface read from a file, as a soup.
#[derive(Debug)]
pub struct Surface {
    /// The soup (welded, degenerate triangles dropped; see its report), in the local
    /// coordinates of `frame`.
    pub soup: Soup,
    /// The similarity from the file's coordinates to the soup's: the soup is built at about
    /// unit size, so that any finite input of positive extent works (see [`Frame3`]).
    pub frame: Frame3,
    /// What the soup found: duplicated, opposed and flipped triangles, boundary loops.
    pub warnings: Vec<winding3d::Warning>,
    /// The format detected.
    pub format: winding3d::io::Format,
}

/// The 3D input formats, chosen from the file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeFormat {
    /// STL, binary or ASCII (`.stl`).
    Stl,
    /// Wavefront OBJ, faces triangulated as fans (`.obj`).
    Obj,
    /// A 3D `.npy` grid: float64 fractions, or integer labels with a label choice.
    Npy,
}

impl VolumeFormat {
    /// The surface format of a path's extension (`stl`, `obj`); `.npy` is not decided by its
    /// name alone (see [`npy_dimensions`]).
    pub fn surface_of(path: &Path) -> Option<VolumeFormat> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "stl" => Some(VolumeFormat::Stl),
            "obj" => Some(VolumeFormat::Obj),
            _ => None,
        }
    }
}

fn read_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |err| Error::Read {
        path: path.to_path_buf(),
        err,
    }
}

fn invalid(path: &Path, message: impl std::fmt::Display) -> Error {
    Error::Invalid {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Reads an STL or OBJ file as a soup, refusing more than `max_triangles` triangles before
/// they are allocated. Errors name the file and the facet, line or vertex.
pub fn read_surface(path: &Path, max_triangles: u64) -> Result<Surface, Error> {
    let format = VolumeFormat::surface_of(path)
        .ok_or_else(|| invalid(path, "not a surface file (use .stl or .obj)"))?;
    let limits = winding3d::io::ReadLimits { max_triangles };
    let bytes = std::fs::read(path).map_err(read_error(path))?;
    let list = match format {
        VolumeFormat::Obj => {
            let text = std::str::from_utf8(&bytes).map_err(|e| {
                invalid(
                    path,
                    format_args!("not UTF-8 text (byte {})", e.valid_up_to()),
                )
            })?;
            winding3d::io::read_obj_limited(text, &limits)
        }
        _ => winding3d::io::read_stl_limited(&bytes, &limits),
    }
    .map_err(|e| invalid(path, e))?;
    let frame = Frame3::of_points(list.triangles.iter().flatten().copied());
    let local: Vec<[DVec3; 3]> = list
        .triangles
        .iter()
        .map(|t| t.map(|p| frame.to_local(p)))
        .collect();
    let (soup, mut warnings) = Soup::from_triangles(&local).map_err(|e| invalid(path, e))?;
    for w in &mut warnings {
        if let winding3d::Warning::Welded { tolerance, .. } = w {
            *tolerance = frame.length_to_user(*tolerance);
        }
    }
    if soup.is_empty() {
        return Err(invalid(
            path,
            if list.triangles.is_empty() {
                "no triangles: the surface is empty".to_string()
            } else {
                format!(
                    "all {} triangles have zero area",
                    soup.report().triangles_in
                )
            },
        ));
    }
    Ok(Surface {
        soup,
        frame,
        warnings,
        format: list.format,
    })
}

/// The number of dimensions of an `.npy` array, from its header (2 for a 2D fraction grid,
/// 3 for a volume).
pub fn npy_dimensions(path: &Path) -> Result<usize, Error> {
    let file = std::fs::File::open(path).map_err(read_error(path))?;
    let mut reader = std::io::BufReader::new(file);
    let header = vfgrid::npy::read_header(&mut reader).map_err(|e| invalid(path, e))?;
    Ok(header.shape.len())
}

/// Reads a 3D `.npy` grid and its sidecar `PATH.json` (if present): float64 fractions, or
/// with `labels`, an integer segmentation whose chosen labels get fraction 1. Arrays of more
/// than `max_cells` voxels are refused from the header.
pub fn read_volume(
    path: &Path,
    labels: Option<&[i64]>,
    max_cells: usize,
) -> Result<VolumeFractions3, Error> {
    let file = std::fs::File::open(path).map_err(read_error(path))?;
    let sidecar = crate::input::read_sidecar(path)?;
    match labels {
        Some(labels) => vfgrid3d::npy::read_labels(
            std::io::BufReader::with_capacity(1 << 20, file),
            sidecar.as_deref(),
            labels,
        ),
        None => vfgrid3d::npy::read_npy_file(&file, sidecar.as_deref(), max_cells),
    }
    .map_err(|e| invalid(path, e))
}

/// How the 3D grid is laid over the soup's bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grid3Spec {
    /// `[nx, ny, nz]` cells over the box.
    Cells([usize; 3]),
    /// Cells of this size, as many as cover the box.
    CellSize(DVec3),
    /// Exactly this grid; box, expansion and offset options do not apply.
    Given(Grid3),
}

#[derive(Debug)]
enum Source3 {
    Surface(Box<Soup>),
    Fractions(VolumeFractions3),
}

/// The 3D pipeline's settings, builder style.
#[derive(Debug)]
pub struct Pipeline3 {
    source: Source3,
    frame: Frame3,
    grid: Grid3Spec,
    method: Method,
    bbox: Option<BBox3>,
    bbox_expand: f64,
    offset: DVec3,
    flip: bool,
    name: String,
    limits: Limits,
    memory_per_cell: u64,
}

/// Everything the 3D pipeline computed. The diagram is computed when first asked for.
#[derive(Debug)]
pub struct Run3 {
    /// The soup (`None` when the input was a grid), in the local coordinates of `frame`.
    pub soup: Option<Soup>,
    /// The similarity from user coordinates to the soup's (the identity for a grid input
    /// or a soup given in user units). The fractions' grid is in user units.
    pub frame: Frame3,
    /// Raw volume fractions.
    pub fractions: VolumeFractions3,
    diagram: OnceLock<dualcomplex::VfDiagram3>,
}

impl Pipeline3 {
    /// A pipeline over `soup` on the grid `grid`, exact fractions, no box expansion; the
    /// soup's coordinates are the user's. (A [`Surface`] from [`read_surface`] holds its
    /// soup in a local frame: give it to [`Pipeline3::from_surface`] instead.)
    pub fn new(soup: Soup, grid: Grid3Spec) -> Pipeline3 {
        Pipeline3::with_source(Source3::Surface(Box::new(soup)), grid, Method::Exact)
    }

    /// A pipeline over a surface read by [`read_surface`]: its soup is in the local frame
    /// the surface carries; the grid options and the results are in the file's units.
    pub fn from_surface(surface: Surface, grid: Grid3Spec) -> Pipeline3 {
        let mut p = Pipeline3::new(surface.soup, grid);
        p.frame = surface.frame;
        p
    }

    /// A pipeline over fractions computed elsewhere.
    pub fn from_fractions(fractions: VolumeFractions3) -> Pipeline3 {
        let grid = Grid3Spec::Given(*fractions.grid());
        Pipeline3::with_source(Source3::Fractions(fractions), grid, Method::Given)
    }

    fn with_source(source: Source3, grid: Grid3Spec, method: Method) -> Pipeline3 {
        Pipeline3 {
            source,
            frame: Frame3::IDENTITY,
            grid,
            method,
            bbox: None,
            bbox_expand: 0.0,
            offset: DVec3::ZERO,
            flip: false,
            name: "input".into(),
            limits: Limits::DEFAULT,
            memory_per_cell: memory::FRACTIONS,
        }
    }

    /// The grid spec (overrides the one given at construction).
    pub fn grid(mut self, grid: Grid3Spec) -> Pipeline3 {
        self.grid = grid;
        self
    }

    /// Lay the grid over `bbox` instead of the soup's bounding box.
    pub fn bbox(mut self, bbox: Option<BBox3>) -> Pipeline3 {
        self.bbox = bbox;
        self
    }

    /// Exact or sampled fractions.
    pub fn method(mut self, method: Method) -> Pipeline3 {
        self.method = method;
        self
    }

    /// Grow the box by this fraction of its extent on every side.
    pub fn bbox_expand(mut self, fraction: f64) -> Pipeline3 {
        self.bbox_expand = fraction;
        self
    }

    /// Shift the grid by `offset` (input units).
    pub fn offset(mut self, offset: DVec3) -> Pipeline3 {
        self.offset = offset;
        self
    }

    /// Reverse every triangle (for surfaces whose normals point inward).
    pub fn flip(mut self, flip: bool) -> Pipeline3 {
        self.flip = flip;
        self
    }

    /// Limits checked before any work starts.
    pub fn limits(mut self, limits: Limits) -> Pipeline3 {
        self.limits = limits;
        self
    }

    /// Bytes per voxel the caller's workflow needs at its peak (see [`memory`]), checked
    /// against [`Limits::max_memory`].
    pub fn memory_per_cell(mut self, bytes: u64) -> Pipeline3 {
        self.memory_per_cell = bytes;
        self
    }

    /// The name of the input in messages.
    pub fn name(mut self, name: impl Into<String>) -> Pipeline3 {
        self.name = name.into();
        self
    }

    /// Runs soup → grid → fractions. The diagram follows on the first call of
    /// [`Run3::diagram`].
    pub fn run(self) -> Result<Run3, Error> {
        match self.source {
            Source3::Fractions(ref vf) => {
                let g = *vf.grid();
                let geometry_only = [
                    (self.flip, "flipping"),
                    (self.offset != DVec3::ZERO, "a grid offset"),
                    (self.bbox.is_some(), "a grid box"),
                    (self.bbox_expand != 0.0, "a box expansion"),
                    (self.method != Method::Given, "a volume-fraction method"),
                    (self.grid != Grid3Spec::Given(g), "a grid size"),
                ];
                if let Some((_, what)) = geometry_only.iter().find(|(set, _)| *set) {
                    return Err(Error::Request(format!(
                        "{}: {what} does not apply to a volume-fraction grid (it has its own grid and values)",
                        self.name
                    )));
                }
                self.check_size(g.counts())?;
                let Source3::Fractions(fractions) = self.source else {
                    unreachable!("matched above")
                };
                Ok(Run3 {
                    soup: None,
                    frame: Frame3::IDENTITY,
                    fractions,
                    diagram: OnceLock::new(),
                })
            }
            Source3::Surface(_) => self.run_on_surface(),
        }
    }

    fn run_on_surface(self) -> Result<Run3, Error> {
        let grid = self.grid_of().map_err(|e| match e {
            Error::Request(m) => Error::Request(format!(
                "{}: the grid (from --cells, --cell-size, --bbox, --bbox-expand, --offset): {m}",
                self.name
            )),
            other => other,
        })?;
        self.check_size(grid.counts())?;
        if let Method::Sampled { k } = self.method {
            let evaluations = (grid.len() as u128) * (k as u128).pow(3);
            if evaluations > self.limits.max_samples as u128 {
                return Err(Error::OverLimit {
                    what: format!(
                        "sampling {k} x {k} x {k} points in each of {} cells",
                        grid.len()
                    ),
                    needed: format!("{evaluations} winding-number evaluations"),
                    limit: format!("{}", self.limits.max_samples),
                    option: "--max-samples",
                });
            }
        }
        let Source3::Surface(soup) = self.source else {
            unreachable!("run() dispatches")
        };
        let soup = if self.flip { soup.flipped() } else { *soup };
        let fractions = VolumeFractions3::compute(&soup, &grid, self.method)
            .map_err(|e| Error::Request(format!("{}: {e}", self.name)))?;
        let named = |e: Error| match e {
            Error::Unrepresentable(m) => Error::Unrepresentable(format!("{}: {m}", self.name)),
            other => other,
        };
        // Never expected (the frame keeps the crates' arithmetic in range), but a value that
        // is not a number would pass every range check and be written as a fraction.
        if let Some(k) = fractions.values().iter().position(|v| !v.is_finite()) {
            let (i, j, kk) = grid.cell_coords(k);
            return Err(Error::Unrepresentable(format!(
                "{}: the fraction of cell ({i}, {j}, {kk}) came out {} (not a finite number); \
                 nothing was written",
                self.name,
                fractions.values()[k]
            )));
        }
        let user_grid = self.frame.grid_to_user(&grid).map_err(named)?;
        let method = fractions.method();
        let fractions = VolumeFractions3::from_values(user_grid, method, fractions.into_values())
            .map_err(|e| Error::Request(format!("{}: {e}", self.name)))?;
        Ok(Run3 {
            soup: Some(soup),
            frame: self.frame,
            fractions,
            diagram: OnceLock::new(),
        })
    }

    fn soup_box(&self) -> BBox3 {
        match &self.source {
            Source3::Surface(soup) => soup.bbox(),
            Source3::Fractions(vf) => vf.grid().bbox(),
        }
    }

    /// The grid from the spec (in user units) in the soup's local frame.
    fn grid_of(&self) -> Result<Grid3, Error> {
        let frame = &self.frame;
        if let Grid3Spec::Given(g) = self.grid {
            return frame.grid_to_local(&g);
        }
        let b = match self.bbox {
            Some(user) => {
                let local = frame.box_to_local(&user);
                if !(local.min.is_finite() && local.max.is_finite()) {
                    return Err(Error::Request(format!(
                        "the grid box [{}, {}, {}, {}, {}, {}] is beyond the range of double \
                         precision at the surface's scale (2^{} units); give a box nearer its size",
                        number(user.min.x),
                        number(user.min.y),
                        number(user.min.z),
                        number(user.max.x),
                        number(user.max.y),
                        number(user.max.z),
                        frame.exponent()
                    )));
                }
                local
            }
            None => self.soup_box(),
        };
        let pad = b.size() * self.bbox_expand;
        let bbox = BBox3::new(b.min - pad, b.max + pad);
        let size = bbox.size();
        if !(bbox.min.is_finite() && bbox.max.is_finite()) || size.min_element() <= 0.0 {
            let b = frame.box_to_user(&b);
            return Err(Error::Request(format!(
                "the grid box [{}, {}, {}, {}, {}, {}] has no volume (the surface is flat); give --bbox",
                number(b.min.x),
                number(b.min.y),
                number(b.min.z),
                number(b.max.x),
                number(b.max.y),
                number(b.max.z)
            )));
        }
        let grid = match self.grid {
            Grid3Spec::Cells(n) => {
                self.check_size(n)?;
                Grid3::new(bbox, n[0], n[1], n[2])
            }
            Grid3Spec::CellSize(user_h) => {
                if !(user_h.is_finite() && user_h.min_element() > 0.0) {
                    return Err(Error::Request(format!(
                        "cell size {} x {} x {} is not finite and positive",
                        user_h.x, user_h.y, user_h.z
                    )));
                }
                let h = frame.length_to_local(user_h);
                if !h.is_finite() {
                    return Err(Error::Request(format!(
                        "cell size {} x {} x {} is beyond the range of double precision at the \
                         surface's scale (2^{} units)",
                        user_h.x,
                        user_h.y,
                        user_h.z,
                        frame.exponent()
                    )));
                }
                let counts = (size / h).ceil();
                if counts.x * counts.y * counts.z > self.limits.max_cells as f64 {
                    return Err(Error::TooManyCells3 {
                        n: [counts.x, counts.y, counts.z]
                            .map(|c| c.min(usize::MAX as f64) as usize),
                        limit: self.limits.max_cells,
                    });
                }
                Grid3::from_cell_size(bbox, h)
            }
            Grid3Spec::Given(_) => unreachable!("handled above"),
        }
        .map_err(|e| Error::Request(e.to_string()))?;
        let offset = frame.length_to_local(self.offset);
        let shifted = grid.shifted(offset);
        if !(offset.is_finite() && shifted.bbox().min.is_finite() && shifted.bbox().max.is_finite())
        {
            return Err(Error::Request(format!(
                "--offset {} {} {} is beyond the range of double precision at the surface's \
                 scale (2^{} units)",
                self.offset.x,
                self.offset.y,
                self.offset.z,
                frame.exponent()
            )));
        }
        Ok(shifted)
    }

    /// Refuses a grid over the cell limit or whose estimated peak memory exceeds the limit.
    fn check_size(&self, n: [usize; 3]) -> Result<(), Error> {
        let cells = n.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
        let cells = match cells {
            Some(c) if c <= self.limits.max_cells => c,
            _ => {
                return Err(Error::TooManyCells3 {
                    n,
                    limit: self.limits.max_cells,
                });
            }
        };
        crate::check_memory(&self.name, cells, self.memory_per_cell, &self.limits)
    }
}

/// How the threshold of a hex mesh is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThresholdChoice3 {
    /// This threshold, in `(0, 1]`.
    At(f64),
    /// The middle of the widest threshold range with these Betti numbers `[b0, b1, b2]`.
    Betti([usize; 3]),
}

/// What to mesh: a threshold choice, optionally keeping only the most persistent
/// components and cavities, and what to do with defects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HexRequest {
    /// The threshold.
    pub choice: ThresholdChoice3,
    /// Keep only the `b0` most persistent components and `b2` most persistent cavities;
    /// the tunnels left must then number at most `b1` (they cannot be removed by deleting
    /// or filling voxels without changing the others, so the request fails otherwise).
    pub keep: Option<[usize; 3]>,
    /// Non-manifold edges and vertices, small components.
    pub defects: quadout::HexDefectOptions,
}

impl HexRequest {
    /// Mesh the voxels with fraction `>= t`.
    pub fn at(t: f64) -> HexRequest {
        HexRequest {
            choice: ThresholdChoice3::At(t),
            keep: None,
            defects: quadout::HexDefectOptions::default(),
        }
    }

    /// Mesh at the widest threshold range with Betti numbers `betti`.
    pub fn with_betti(betti: [usize; 3]) -> HexRequest {
        HexRequest {
            choice: ThresholdChoice3::Betti(betti),
            ..HexRequest::at(0.5)
        }
    }

    /// Also keep only the most persistent features (see [`HexRequest::keep`]).
    pub fn keeping(mut self, betti: [usize; 3]) -> HexRequest {
        self.keep = Some(betti);
        self
    }

    /// Defect handling.
    pub fn defects(mut self, defects: quadout::HexDefectOptions) -> HexRequest {
        self.defects = defects;
        self
    }
}

/// A hex mesh and how it was made.
#[derive(Debug)]
pub struct HexOutcome {
    /// The mesh, with the cell field `volume_fraction`.
    pub mesh: quadout::HexMesh,
    /// The threshold used (`fraction >= threshold` retained, before `keep` and defects).
    pub threshold: f64,
    /// The range the threshold was chosen from, for a Betti target.
    pub range: Option<dualcomplex::BettiRange3>,
    /// `[b0, b1, b2]` the diagram predicts at the threshold (before `keep` and defects),
    /// when the diagram was computed (a Betti target or `keep` needs it; a run may have it
    /// already); otherwise `None`, so that a mesh at a given threshold costs no persistence.
    pub predicted: Option<[usize; 3]>,
    /// `[b0, b1, b2]` of the mesh itself.
    pub mesh_betti: [usize; 3],
    /// What `keep` did.
    pub keep: Option<quadout::KeepReport3>,
    /// Defects found and what was done.
    pub defects: quadout::HexDefectReport,
    /// Scaled Jacobians and sizes.
    pub quality: quadout::QualityReport,
}

impl Run3 {
    /// The diagram (H0, H1, H2) of the fractions clamped to `[0, 1]`; computed on the
    /// first call, then kept.
    pub fn diagram(&self) -> Result<&dualcomplex::VfDiagram3, Error> {
        if let Some(d) = self.diagram.get() {
            return Ok(d);
        }
        let g = self.fractions.grid();
        let d = dualcomplex::persistence3(g.counts(), self.fractions.values())?;
        Ok(self.diagram.get_or_init(|| d))
    }

    /// True when the diagram has been computed.
    pub fn has_diagram(&self) -> bool {
        self.diagram.get().is_some()
    }

    /// The voxels retained at `t` (`fraction >= t`); `t` must be in `(0, 1]`.
    pub fn retained(&self, t: f64) -> Result<BitVec, Error> {
        let t = check_threshold(t)?;
        Ok(self.fractions.values().iter().map(|&v| v >= t).collect())
    }

    /// The hex-mesh grid of the fraction grid.
    pub fn voxel_grid(&self) -> Result<quadout::VoxelGrid, Error> {
        let g = self.fractions.grid();
        let [nx, ny, nz] = g.counts();
        Ok(quadout::VoxelGrid::new(
            g.origin(),
            g.cell_size(),
            nx,
            ny,
            nz,
        )?)
    }

    /// `[b0, b1, b2]` of the voxels retained at `t`, by labelling them and the Euler
    /// characteristic (no diagram needed).
    pub fn betti_of_cells(&self, t: f64) -> Result<[usize; 3], Error> {
        let mask = self.retained(t)?;
        Ok(quadout::cell_betti3(&self.voxel_grid()?, &mask)?)
    }

    /// The soup's report in user units (`None` for a grid input): lengths, boxes, area,
    /// volume and the weld tolerance taken back from the local frame.
    pub fn surface_report(&self) -> Option<winding3d::SoupReport> {
        let f = &self.frame;
        self.soup.as_ref().map(|soup| {
            let mut r = soup.report().clone();
            for l in &mut r.loops {
                l.length = f.length_to_user(l.length);
                l.bbox = f.box_to_user(&l.bbox);
            }
            r.weld_tolerance = f.length_to_user(r.weld_tolerance);
            r.signed_volume = f.volume_to_user(r.signed_volume);
            r.area = f.area_to_user(r.area);
            r.bbox = r.bbox.map(|b| f.box_to_user(&b));
            r
        })
    }

    /// Where raw fractions leave `[0, 1]`.
    pub fn out_of_range(&self) -> vfgrid3d::OutOfRange3 {
        self.fractions.out_of_range()
    }

    /// The widest range of thresholds with Betti numbers `betti`, or an error listing the
    /// achievable ones.
    pub fn choose_threshold(&self, betti: [usize; 3]) -> Result<dualcomplex::BettiRange3, Error> {
        let d = self.diagram()?;
        d.widest_range(betti[0], betti[1], betti[2]).ok_or_else(|| {
            let mut seen: Vec<[usize; 3]> = Vec::new();
            d.for_each_range(|r| {
                if !seen.contains(&r.betti()) {
                    seen.push(r.betti());
                }
            });
            seen.sort_unstable();
            let shown: Vec<String> = seen
                .iter()
                .take(40)
                .map(|b| format!("({}, {}, {})", b[0], b[1], b[2]))
                .collect();
            let more = if seen.len() > 40 { ", ..." } else { "" };
            Error::Unachievable3 {
                betti,
                achievable: format!("{}{more}", shown.join(", ")),
            }
        })
    }

    /// The hex mesh `request` asks for.
    pub fn mesh(&self, request: &HexRequest) -> Result<HexOutcome, Error> {
        let (threshold, range) = match request.choice {
            ThresholdChoice3::At(t) => (check_threshold(t)?, None),
            ThresholdChoice3::Betti(b) => {
                let r = self.choose_threshold(b)?;
                (r.representative_threshold(), Some(r))
            }
        };
        let grid = self.voxel_grid()?;
        let mut mask = self.retained(threshold)?;
        if mask.not_any() {
            return Err(Error::EmptyMesh(threshold));
        }
        let predicted = match range {
            Some(r) => Some(r.betti()),
            None if request.keep.is_some() || self.has_diagram() => {
                Some(self.diagram()?.betti(threshold))
            }
            None => None,
        };
        let keep = match request.keep {
            None => None,
            Some(want) => {
                let d = self.diagram()?;
                let alive = |dim: u8| {
                    let mut v: Vec<_> = d
                        .iter()
                        .filter(|i| i.dim == dim && i.is_alive_at(threshold))
                        .collect();
                    // Most persistent first; ties by birth voxel, for determinism.
                    v.sort_by(|a, b| {
                        b.persistence()
                            .total_cmp(&a.persistence())
                            .then(a.birth_cell.cmp(&b.birth_cell))
                    });
                    v
                };
                let index = |c: [usize; 3]| grid.voxel_index(c[0], c[1], c[2]);
                let components: Vec<usize> = alive(0).iter().map(|i| index(i.birth_cell)).collect();
                let cavities: Vec<usize> = alive(2)
                    .iter()
                    .filter_map(|i| i.death_cell.map(index))
                    .collect();
                let report = quadout::keep_features3(
                    &grid,
                    &mut mask,
                    &components,
                    &cavities,
                    want[0],
                    want[2],
                )?;
                let now = quadout::cell_betti3(&grid, &mask)?;
                if now[1] > want[1] {
                    return Err(Error::Request(format!(
                        "--keep {},{},{}: {} tunnels remain after keeping {} components and {} cavities; tunnels cannot be removed by --keep (choose a threshold with --betti)",
                        want[0], want[1], want[2], now[1], now[0], now[2]
                    )));
                }
                Some(report)
            }
        };
        let values = self.fractions.values();
        let (mut mesh, defects) =
            quadout::build_hex_mesh(&grid, &mask, Some(values), &request.defects)?;
        if mesh.is_empty() {
            return Err(Error::EmptyMesh(threshold));
        }
        let mesh_betti = mesh.betti();
        let quality = quadout::hex_quality(&mesh);
        // The voxel each element came from, for analysts tracing elements back to the grid.
        let voxel: Vec<i64> = (0..grid.len() as i64).collect();
        mesh.add_cell_field_i64("voxel", &voxel)?;
        Ok(HexOutcome {
            mesh,
            threshold,
            range,
            predicted,
            mesh_betti,
            keep,
            defects,
            quality,
        })
    }
}

/// The grid of a run, for reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GridInfo3 {
    /// `[nx, ny, nz]`.
    pub cells: [usize; 3],
    /// `[xmin, ymin, zmin, xmax, ymax, zmax]`.
    pub bbox: [f64; 6],
    /// `exact`, `sampled k x k x k` or `given`.
    pub method: String,
}

/// What `persistence` reports of a 3D run: feature counts, Betti numbers at chosen
/// thresholds, the widest ranges of constant topology and the most persistent features.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PersistenceSummary3 {
    /// The grid.
    pub grid: GridInfo3,
    /// `>=`: a voxel is retained when its fraction is at least the threshold.
    pub threshold_convention: &'static str,
    /// Features with nonzero persistence per dimension (components, tunnels, cavities).
    pub features: [usize; 3],
    /// Zero-length pairs per dimension (left out of the counts).
    pub zero_persistence: [usize; 3],
    /// `(t, [b0, b1, b2])` at each threshold asked for.
    pub betti_at: Vec<(f64, [usize; 3])>,
    /// The widest threshold ranges of constant Betti numbers, widest first (at most 8).
    pub widest_ranges: Vec<dualcomplex::BettiRange3>,
    /// Ranges in all (they partition (0, 1]).
    pub ranges: usize,
    /// The most persistent features of each dimension (at most 5 each).
    pub most_persistent: Vec<dualcomplex::VfInterval3>,
}

impl Run3 {
    /// The grid, for reports.
    pub fn grid_info(&self) -> GridInfo3 {
        let g = self.fractions.grid();
        let b = g.bbox();
        GridInfo3 {
            cells: g.counts(),
            bbox: [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z],
            method: self.fractions.method().to_string(),
        }
    }

    /// The summary `persistence` prints, with Betti numbers at each of `at`.
    pub fn persistence_summary(&self, at: &[f64]) -> Result<PersistenceSummary3, Error> {
        let d = self.diagram()?;
        for &t in at {
            check_threshold(t)?;
        }
        let zero = [0u8, 1, 2].map(|k| d.zero_persistence(k));
        // The widest ranges by selection, never a sort of all of them (a noisy field has
        // millions); ties by the higher threshold. The rest runs beside the sweep.
        const WIDEST: usize = 8;
        let ((ranges, count), (betti_at, most_persistent)) = rayon::join(
            || rayon::join(|| d.widest_ranges(WIDEST), || d.range_count()),
            || {
                let most_persistent: Vec<_> = (0u8..3)
                    .flat_map(|k| d.most_persistent(5, Some(k)))
                    .collect();
                (d.betti_at(at), most_persistent)
            },
        );
        let features = [0u8, 1, 2].map(|k| d.inner().dim_slice(k).len());
        Ok(PersistenceSummary3 {
            grid: self.grid_info(),
            threshold_convention: ">=",
            features,
            zero_persistence: zero,
            betti_at: at.iter().copied().zip(betti_at).collect(),
            widest_ranges: ranges,
            ranges: count,
            most_persistent,
        })
    }
}

/// The pairs of a diagram, serialized one by one (a noisy 256³ field has millions).
struct Pairs3<'a>(&'a dualcomplex::VfDiagram3);

impl serde::Serialize for Pairs3<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.0.len()))?;
        for iv in self.0.iter() {
            seq.serialize_element(&iv)?;
        }
        seq.end()
    }
}

/// Writes the whole 3D diagram as JSON: `{"grid", "threshold_convention": ">=", "pairs":
/// [{"dim", "birth", "death" (null: never), "birth_cell": [i, j, k], "death_cell"}],
/// "zero_persistence": [z0, z1, z2]}`, streaming.
pub fn write_diagram_json(w: &mut dyn std::io::Write, run: &Run3) -> Result<(), Error> {
    let d = run.diagram()?;
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        grid: GridInfo3,
        threshold_convention: &'static str,
        pairs: Pairs3<'a>,
        zero_persistence: [usize; 3],
    }
    let doc = Doc {
        grid: run.grid_info(),
        threshold_convention: ">=",
        pairs: Pairs3(d),
        zero_persistence: [0u8, 1, 2].map(|k| d.zero_persistence(k)),
    };
    serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::from)?;
    w.write_all(b"\n")?;
    Ok(())
}

/// Writes the whole 3D diagram as a float64 `.npy` of shape `(pairs, 9)`: dim, birth,
/// death (`-inf`: never), the birth voxel `i, j, k`, the death voxel `i, j, k` (`-1`: none).
pub fn write_diagram_npy(w: &mut dyn std::io::Write, run: &Run3) -> Result<(), Error> {
    let d = run.diagram()?;
    let values = d.iter().flat_map(|iv| {
        let death = iv.death_cell.map_or([-1.0; 3], |c| c.map(|x| x as f64));
        let birth = iv.birth_cell.map(|x| x as f64);
        [
            f64::from(iv.dim),
            iv.birth,
            iv.death.unwrap_or(f64::NEG_INFINITY),
            birth[0],
            birth[1],
            birth[2],
            death[0],
            death[1],
            death[2],
        ]
    });
    vfgrid::npy::write_f64_array(w, &[d.len(), 9], values)?;
    Ok(())
}

/// One cell size of a 3D sweep: `[b0, b1, b2]` at the threshold for every grid shift.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SweepRow3 {
    /// Cell size (cubic cells).
    pub cell_size: f64,
    /// `[b0, b1, b2]` per shift, shift `k/N` of a cell along x, y and z for `k = 0..N`.
    pub betti_by_offset: Vec<[usize; 3]>,
    /// True when the shifts disagree.
    pub offset_dependent: bool,
}

/// The note's section 4.2 in 3D: the Betti numbers of the voxels retained at the request's
/// threshold over cubic cell sizes and grid shifts (each grid starts at `min − 2h + shift`
/// on every axis and reaches `max + h`, so every shift leaves a cell of margin), to see
/// whether topology converges under refinement. `progress` hears about each grid first.
/// The soup is in the local coordinates of `frame` (as [`read_surface`] gives it; the
/// identity for a soup in user units), the request's cell sizes in user units.
pub fn sweep3(
    soup: &Soup,
    frame: &Frame3,
    request: &crate::sweep::SweepRequest,
    name: &str,
    mut progress: impl FnMut(&str),
) -> Result<Vec<SweepRow3>, Error> {
    let threshold = request.check()?;
    let method = match request.method {
        vfgrid::Method::Sampled { k } => Method::Sampled { k },
        _ => Method::Exact,
    };
    let bbox = soup.bbox();
    // Cell sizes are in user units, the soup in its local frame.
    let local = |h: f64| frame.length_to_local(DVec3::splat(h)).x;
    request.check_total_cells(|h| {
        let size = bbox.size() / local(h) + DVec3::splat(3.0);
        (size.x.ceil() * size.y.ceil() * size.z.ceil()) as u128
    })?;
    let soup = if request.flip {
        soup.flipped()
    } else {
        soup.clone()
    };
    let mut rows = Vec::with_capacity(request.cell_sizes.len());
    for &user_h in &request.cell_sizes {
        let h = local(user_h);
        let mut per_offset = Vec::with_capacity(request.offsets);
        for k in 0..request.offsets {
            progress(&format!(
                "cell size {user_h}, offset {k}/{}",
                request.offsets
            ));
            let shift = h * k as f64 / request.offsets as f64;
            let origin = bbox.min - DVec3::splat(2.0 * h - shift);
            let count = |lo: f64, hi: f64| (((hi + h - lo) / h).ceil() as usize).max(1);
            let n = [
                count(origin.x, bbox.max.x),
                count(origin.y, bbox.max.y),
                count(origin.z, bbox.max.z),
            ];
            let grid = Grid3::from_origin(origin, DVec3::splat(h), n)
                .map_err(|e| Error::Request(format!("{name}: {e}")))?;
            let run = Pipeline3::new(soup.clone(), Grid3Spec::Given(grid))
                .name(name)
                .method(method)
                .limits(request.limits)
                .run()?;
            per_offset.push(run.betti_of_cells(threshold)?);
        }
        let offset_dependent = per_offset.windows(2).any(|w| w[0] != w[1]);
        rows.push(SweepRow3 {
            cell_size: user_h,
            betti_by_offset: per_offset,
            offset_dependent,
        });
    }
    Ok(rows)
}
