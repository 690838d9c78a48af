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
        /// Choose the threshold in the widest range with these Betti numbers "B0,B1".
        #[arg(long, conflicts_with = "threshold", value_parser = parse_pair)]
        betti: Option<(usize, usize)>,
        /// With --threshold: keep only the B0 most persistent components and B1 most
        /// persistent holes ("B0,B1"), removing the others.
        #[arg(long, requires = "threshold", value_parser = parse_pair)]
        keep: Option<(usize, usize)>,
        /// Output mesh: .vtu, .vtk, .msh, .inp, .obj or .exo.
        #[arg(short, long, value_name = "PATH")]
        output: PathBuf,
        /// Also write a picture of the meshed cells (SVG).
        #[arg(long, value_name = "PATH")]
        svg: Option<PathBuf>,
        /// Pinch points (cells touching only at a corner).
        #[arg(long, value_enum, default_value_t = Pinches::Keep)]
        pinches: Pinches,
        /// Drop components of fewer cells than this (Sculpt's --min_vol_cells).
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
    /// Betti numbers at a threshold over grid sizes and shifts (the note's section 4.2).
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
    #[arg(long, conflicts_with_all = ["pillow", "no_pillow", "smooth_iters", "min_quality"])]
    pub stair: bool,
    /// A layer of elements along the boundary before projecting (the default).
    #[arg(long, conflicts_with = "no_pillow")]
    pub pillow: bool,
    /// No pillow layer.
    #[arg(long)]
    pub no_pillow: bool,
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
    /// Volume fractions (.npy).
    Npy,
}

/// The input file and how to read it.
#[derive(Args, Clone, Debug)]
pub struct SourceArgs {
    /// Input: .txt segment soup, .geojson/.json, .svg, or .npy fractions.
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
    /// Reverse every segment (for inputs whose domain winds −1).
    #[arg(long)]
    pub flip: bool,
}

/// The input and the grid laid over it.
#[derive(Args, Clone, Debug)]
pub struct InputArgs {
    #[command(flatten)]
    pub source: SourceArgs,
    /// Grid cells as NXxNY (or N for N x N) [default: 256].
    #[arg(long, conflicts_with = "cell_size", value_parser = parse_cells, value_name = "NXxNY")]
    pub cells: Option<(usize, usize)>,
    /// Cell size "H" or "HX,HY" in input units.
    #[arg(long, value_name = "H[,HY]", allow_hyphen_values = true)]
    pub cell_size: Option<String>,
    /// Grid box "XMIN,YMIN,XMAX,YMAX" instead of the geometry's bounding box.
    #[arg(long, value_name = "XMIN,YMIN,XMAX,YMAX", allow_hyphen_values = true)]
    pub bbox: Option<String>,
    /// Grow the box by this fraction of its extent on every side (Sculpt's bbox_expand).
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub bbox_expand: Option<f64>,
    /// Grid shift "DX,DY" in input units.
    #[arg(long, value_name = "DX,DY", allow_hyphen_values = true)]
    pub offset: Option<String>,
    /// Exact fractions (the default).
    #[arg(long, conflicts_with = "samples")]
    pub exact: bool,
    /// Mean of K x K samples per cell instead of exact fractions (the note's method).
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

/// `"B0,B1"`.
fn parse_pair(text: &str) -> Result<(usize, usize), String> {
    let (a, b) = text
        .split_once(',')
        .ok_or_else(|| format!("{text:?}: expected B0,B1"))?;
    Ok((parse_count(a, "components")?, parse_count(b, "holes")?))
}

/// `"NXxNY"` or `"N"`.
fn parse_cells(text: &str) -> Result<(usize, usize), String> {
    let (nx, ny) = match text.split_once(['x', 'X']) {
        Some((a, b)) => (parse_count(a, "cells")?, parse_count(b, "cells")?),
        None => {
            let n = parse_count(text, "cells")?;
            (n, n)
        }
    };
    if nx == 0 || ny == 0 {
        return Err("a grid needs at least one cell per axis".into());
    }
    Ok((nx, ny))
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
        push("--cells", self.cells.map(|(nx, ny)| format!("{nx}x{ny}")));
        push("--cell-size", self.cell_size.clone());
        push("--bbox", self.bbox.clone());
        push("--bbox-expand", self.bbox_expand.map(|f| f.to_string()));
        push("--offset", self.offset.clone());
        push("--samples", self.samples.map(|k| k.to_string()));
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
