//! What the user typed, as clap parses it: no validation beyond syntax (that is
//! [`super::request`]'s job), no defaults that hide whether an option was given.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "vfmesh",
    version,
    about = "Volume-fraction meshing of ugly planar geometry, with the topology chosen by persistent homology",
    after_help = LIMITS_HELP
)]
pub struct Cli {
    /// No progress output on stderr.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Print the summary as JSON instead of text.
    #[arg(long, global = true)]
    pub json: bool,
    /// Worker threads (default: one per core); results are identical for any count.
    #[arg(long, global = true, value_name = "N")]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

/// The limits every command checks before it starts (also in the README).
pub const LIMITS_HELP: &str = "\
Limits (checked before any work starts; raise them with the options named):
  grid cells                 2^30 (--max-cells); an .npy input is held to the same limit
  memory                     the memory available at start (--max-memory), against each
                             command's estimate: 16 (fractions), 64 (persistence), 64 (mesh)
                             or 64 (report) bytes per cell
  sampled evaluations        2^32 cells x k^2 (--max-samples)
  SVG flattened segments     2^24, estimated before flattening (--max-segments)
  sweep                      4096 offsets per cell size, 64 x --max-cells cells in all";

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Runs the whole pipeline on the bundled messy Chesapeake Bay.
    Demo {
        /// Output directory.
        #[arg(long, default_value = "vfmesh-demo")]
        out: PathBuf,
        /// Cells per axis.
        #[arg(long, default_value_t = 256)]
        cells: usize,
    },
    /// Describes the geometry (segments, chains, open ends, box, area, orientation) and the
    /// cells where its volume fractions leave [0, 1].
    Inspect {
        #[command(flatten)]
        input: InputArgs,
    },
    /// Computes volume fractions and writes them as .npy (+ .npy.json sidecar).
    Fractions {
        #[command(flatten)]
        input: InputArgs,
        /// Output .npy file ("-" for standard output, without the sidecar).
        #[arg(short, long, value_name = "PATH")]
        output: PathBuf,
        /// Also write a picture of the fractions (SVG); out-of-range cells are outlined.
        #[arg(long, value_name = "PATH")]
        svg: Option<PathBuf>,
    },
    /// The persistence diagram, Betti numbers and threshold ranges of constant topology.
    Persistence {
        #[command(flatten)]
        input: InputArgs,
        /// Write the whole diagram: .json (streamed) or .npy (one row per pair).
        #[arg(short, long, value_name = "PATH")]
        output: Option<PathBuf>,
        /// Write a picture of the diagram (parameter 1 − fraction), barcode and Betti curve.
        #[arg(long, value_name = "PATH")]
        svg: Option<PathBuf>,
        /// Thresholds in (0, 1] at which to report Betti numbers.
        #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.15], allow_hyphen_values = true)]
        at: Vec<f64>,
    },
    /// Writes the quad mesh of the cells with fraction >= threshold.
    Mesh {
        #[command(flatten)]
        input: InputArgs,
        /// Retain cells with fraction >= this (in (0, 1]).
        #[arg(long, allow_hyphen_values = true, required_unless_present = "betti")]
        threshold: Option<f64>,
        /// Choose the threshold in the widest range with these Betti numbers: "B0,B1" in 2D,
        /// "B0,B1,B2" (components, tunnels, cavities) in 3D.
        #[arg(long, conflicts_with = "threshold", value_parser = parse_betti, value_name = "B0,B1[,B2]")]
        betti: Option<Betti>,
        /// With --threshold: keep only the B0 most persistent components and B1 most
        /// persistent holes ("B0,B1"), removing the others; in 3D "B0,B1,B2" keeps
        /// components and cavities (tunnels left must be at most B1).
        #[arg(long, requires = "threshold", value_parser = parse_betti, value_name = "B0,B1[,B2]")]
        keep: Option<Betti>,
        /// Output mesh: .vtu, .vtk, .msh, .inp, .obj or .exo (hex meshes: all but .obj).
        #[arg(short, long, value_name = "PATH")]
        output: PathBuf,
        /// Also write a picture of the meshed cells (SVG).
        #[arg(long, value_name = "PATH")]
        svg: Option<PathBuf>,
        /// Pinch points (cells touching only at a corner); in 3D, non-manifold edges and
        /// vertices (voxels touching only along an edge or at a corner).
        #[arg(long, value_enum, default_value_t = Pinches::Keep)]
        pinches: Pinches,
        /// Drop components of fewer cells (voxels) than this (Sculpt's --min_vol_cells).
        #[arg(long, default_value_t = 0, value_name = "N")]
        min_cells: usize,
        #[command(flatten)]
        fit: FitArgs,
    },
    /// One self-contained HTML file to see the filtration and choose the topology.
    Report {
        #[command(flatten)]
        input: InputArgs,
        /// Output .html file.
        #[arg(short, long, value_name = "PATH")]
        output: PathBuf,
    },
    /// Betti numbers at a threshold over grid sizes and shifts (the note's section 4.2); for
    /// a surface, cubic cells shifted along the diagonal.
    Sweep {
        #[command(flatten)]
        source: SourceArgs,
        /// Cell sizes to try (square cells), e.g. 2,1,0.5.
        #[arg(
            long,
            value_delimiter = ',',
            required = true,
            allow_hyphen_values = true
        )]
        cell_sizes: Vec<f64>,
        /// Grid shifts per cell size: offsets k/N of a cell in x and y, k = 0..N (1 to 4096).
        #[arg(long, default_value_t = 4, value_name = "N")]
        offsets: usize,
        /// Threshold in (0, 1].
        #[arg(long, default_value_t = 0.5, allow_hyphen_values = true)]
        threshold: f64,
        /// Exact fractions unless K samples per axis.
        #[arg(long, value_name = "K")]
        samples: Option<usize>,
        /// Refuse any one grid of more cells than this.
        #[arg(long, value_name = "N")]
        max_cells: Option<usize>,
        /// Refuse sampling of more winding-number evaluations than this per grid.
        #[arg(long, value_name = "N")]
        max_samples: Option<u64>,
        /// Write the table as an SVG plot here.
        #[arg(long, value_name = "PATH")]
        svg: Option<PathBuf>,
    },
}

/// How the mesh is fitted to the geometry (Sculpt's conventions).
#[derive(Args, Clone, Debug)]
pub struct FitArgs {
    /// Write the staircase of cells, not fitted to the geometry.
    #[arg(long, conflicts_with_all = [
        "pillow", "no_pillow", "refine_boundary", "no_refine_boundary", "smooth_iters", "min_quality"
    ])]
    pub stair: bool,
    /// A layer of elements along the boundary before projecting (the default).
    #[arg(long, conflicts_with = "no_pillow")]
    pub pillow: bool,
    /// No pillow layer.
    #[arg(long)]
    pub no_pillow: bool,
    /// Split every boundary side of the cells in three, so the boundary has a node every
    /// third of a cell side (the default).
    #[arg(long, conflicts_with = "no_refine_boundary")]
    pub refine_boundary: bool,
    /// One boundary node per cell side (faster, coarser).
    #[arg(long)]
    pub no_refine_boundary: bool,
    /// Smoothing passes at most [default: 30].
    #[arg(long, value_name = "N")]
    pub smooth_iters: Option<usize>,
    /// The guaranteed scaled-Jacobian floor, in (-1, 1] [default: 0.3].
    #[arg(long, value_name = "SJ", allow_hyphen_values = true)]
    pub min_quality: Option<f64>,
}

/// What to do at pinch points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Pinches {
    /// Leave them: a non-manifold node.
    Keep,
    /// Add the open cell of higher fraction.
    Fill,
    /// Duplicate the node.
    Split,
}

/// Input formats by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Segment soup text.
    Txt,
    /// GeoJSON.
    Geojson,
    /// SVG.
    Svg,
    /// Volume fractions (.npy), 2D or 3D.
    Npy,
    /// STL surface (binary or ASCII).
    Stl,
    /// Wavefront OBJ surface.
    Obj,
}

/// The input file and how to read it.
#[derive(Args, Clone, Debug)]
pub struct SourceArgs {
    /// Input: .txt segment soup, .geojson/.json, .svg, .npy fractions (2D or 3D), or an
    /// .stl/.obj surface (3D).
    pub input: PathBuf,
    /// Input format, if the extension does not tell.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// SVG curve flattening tolerance, in SVG user units [default: 0.01].
    #[arg(long, value_name = "TOL")]
    pub svg_tolerance: Option<f64>,
    /// Refuse SVG input whose flattening needs more segments than this [default: 2^24].
    #[arg(long, value_name = "N")]
    pub max_segments: Option<u64>,
    /// Reverse every segment or triangle (for inputs whose domain winds −1).
    #[arg(long)]
    pub flip: bool,
    /// A 3D .npy of integer labels (a segmentation): these labels get fraction 1, others 0.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "L1,L2,...",
        allow_hyphen_values = true
    )]
    pub labels: Option<Vec<i64>>,
}

/// The input and the grid laid over it.
#[derive(Args, Clone, Debug)]
pub struct InputArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Grid cells as NXxNY, NXxNYxNZ for 3D input, or N for N per axis [default: 256 in 2D,
    /// 64 in 3D].
    #[arg(long, conflicts_with = "cell_size", value_parser = parse_cells, value_name = "NXxNY[xNZ]")]
    pub cells: Option<Cells>,
    /// Cell size "H", "HX,HY" or (3D) "HX,HY,HZ" in input units.
    #[arg(long, value_name = "H[,HY[,HZ]]", allow_hyphen_values = true)]
    pub cell_size: Option<String>,
    /// Grid box "XMIN,YMIN,XMAX,YMAX" (3D: "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX") instead of the
    /// geometry's bounding box.
    #[arg(
        long,
        value_name = "XMIN,YMIN,[ZMIN,]XMAX,YMAX[,ZMAX]",
        allow_hyphen_values = true
    )]
    pub bbox: Option<String>,
    /// Grow the box by this fraction of its extent on every side (Sculpt's bbox_expand).
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub bbox_expand: Option<f64>,
    /// Grid shift "DX,DY" (3D: "DX,DY,DZ") in input units.
    #[arg(long, value_name = "DX,DY[,DZ]", allow_hyphen_values = true)]
    pub offset: Option<String>,
    /// Exact fractions (the default).
    #[arg(long, conflicts_with = "samples")]
    pub exact: bool,
    /// Mean of K x K (3D: K x K x K) samples per cell instead of exact fractions (the
    /// note's method).
    #[arg(long, value_name = "K")]
    pub samples: Option<usize>,
    /// Refuse grids of more cells than this [default: 2^30].
    #[arg(long, value_name = "N")]
    pub max_cells: Option<usize>,
    /// Refuse sampling of more winding-number evaluations than this [default: 2^32].
    #[arg(long, value_name = "N")]
    pub max_samples: Option<u64>,
    /// Refuse runs whose estimated peak memory exceeds this, e.g. 8G or 512M [default: the
    /// memory available when the command starts].
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_memory: Option<u64>,
}

fn parse_count(s: &str, what: &str) -> Result<usize, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a count of {what}"))
}

/// Betti numbers as typed: `"B0,B1"` (2D) or `"B0,B1,B2"` (3D).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Betti(pub Vec<usize>);

fn parse_betti(text: &str) -> Result<Betti, String> {
    let names = ["components", "holes or tunnels", "cavities"];
    let parts: Vec<&str> = text.split(',').collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(format!("{text:?}: expected B0,B1 (2D) or B0,B1,B2 (3D)"));
    }
    parts
        .iter()
        .zip(names)
        .map(|(p, what)| parse_count(p, what))
        .collect::<Result<_, _>>()
        .map(Betti)
}

/// Cells per axis as typed: `"N"` (every axis), `"NXxNY"` or `"NXxNYxNZ"`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cells(pub Vec<usize>);

impl Cells {
    /// The 2D counts, or an error for a 3D triple.
    pub fn planar(&self) -> Result<(usize, usize), String> {
        match self.0[..] {
            [n] => Ok((n, n)),
            [nx, ny] => Ok((nx, ny)),
            _ => Err(format!(
                "--cells {}: three counts are for 3D input (.stl, .obj, a 3D .npy)",
                self
            )),
        }
    }

    /// The 3D counts, or an error for a 2D pair.
    pub fn volumetric(&self) -> Result<[usize; 3], String> {
        match self.0[..] {
            [n] => Ok([n; 3]),
            [nx, ny, nz] => Ok([nx, ny, nz]),
            _ => Err(format!(
                "--cells {}: a 3D input needs NXxNYxNZ (or N for N x N x N)",
                self
            )),
        }
    }
}

impl std::fmt::Display for Cells {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self.0.iter().map(|n| n.to_string()).collect();
        f.write_str(&parts.join("x"))
    }
}

fn parse_cells(text: &str) -> Result<Cells, String> {
    let counts: Vec<usize> = text
        .split(['x', 'X'])
        .map(|p| parse_count(p, "cells"))
        .collect::<Result<_, _>>()?;
    if counts.len() > 3 {
        return Err(format!("{text:?}: expected N, NXxNY or NXxNYxNZ"));
    }
    if counts.contains(&0) {
        return Err("a grid needs at least one cell per axis".into());
    }
    Ok(Cells(counts))
}

impl InputArgs {
    /// The input and grid options as the user gave them (for commands that print a command
    /// line remaking the same grid): every option that changes the fractions, in a fixed
    /// order, values as typed.
    pub fn as_typed(&self) -> Vec<String> {
        let mut out = Vec::new();
        let mut push = |name: &str, value: Option<String>| {
            if let Some(v) = value {
                out.push(name.to_string());
                out.push(v);
            }
        };
        push(
            "--format",
            self.source.format.map(|f| {
                f.to_possible_value()
                    .map(|v| v.get_name().to_string())
                    .unwrap_or_default()
            }),
        );
        push(
            "--svg-tolerance",
            self.source.svg_tolerance.map(|t| t.to_string()),
        );
        push("--cells", self.cells.as_ref().map(|c| c.to_string()));
        push("--cell-size", self.cell_size.clone());
        push("--bbox", self.bbox.clone());
        push("--bbox-expand", self.bbox_expand.map(|f| f.to_string()));
        push("--offset", self.offset.clone());
        push("--samples", self.samples.map(|k| k.to_string()));
        push(
            "--labels",
            self.source.labels.as_ref().map(|labels| {
                labels
                    .iter()
                    .map(i64::to_string)
                    .collect::<Vec<_>>()
                    .join(",")
            }),
        );
        if self.source.flip {
            out.push("--flip".into());
        }
        out
    }
}

/// `"8G"`, `"512M"`, `"100K"` or a byte count.
fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let (digits, unit) = match t.char_indices().find(|(_, c)| c.is_ascii_alphabetic()) {
        Some((k, _)) => (&t[..k], t[k..].to_ascii_uppercase()),
        None => (t, String::new()),
    };
    let value: f64 = digits
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a size (e.g. 8G, 512M)"))?;
    let scale = match unit.trim_end_matches(['B', 'I']) {
        "" => 1u64,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return Err(format!("{text:?}: unknown unit (use K, M, G or T)")),
    };
    if !(value.is_finite() && value >= 0.0) {
        return Err(format!("{text:?} is not a size"));
    }
    Ok((value * scale as f64) as u64)
}
