//! What the user typed, turned into library requests: every check on the arguments happens
//! here, once, before any input is read (ripgrep's "hiargs"). Options that do not apply to
//! the input are refused, not ignored.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use glam::DVec2;
use vfmesh::input::{InputFormat, ReadOptions};
use vfmesh::{GridSpec, Limits, MeshRequest, Pipeline, ThresholdChoice, check_threshold, vfgrid};

use super::args::{Betti, FitArgs, Format, InputArgs, Pinches, SourceArgs};

/// A validated input: where, which format, how to read it.
pub struct Source {
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: InputFormat,
    /// Reading options.
    pub read: ReadOptions,
    /// Reverse every segment.
    pub flip: bool,
}

/// A validated grid request (geometry inputs), or none for a fraction grid.
pub struct GridPlan {
    spec: Option<GridSpec>,
    bbox: Option<vfgrid::BBox>,
    bbox_expand: f64,
    offset: DVec2,
    method: vfgrid::Method,
    limits: Limits,
}

fn format_of(path: &Path, format: Option<Format>) -> anyhow::Result<InputFormat> {
    let chosen = match format {
        Some(Format::Txt) => Some(InputFormat::Text),
        Some(Format::Geojson) => Some(InputFormat::GeoJson),
        Some(Format::Svg) => Some(InputFormat::Svg),
        Some(Format::Npy) => Some(InputFormat::Npy),
        // The command dispatches surfaces to the 3D path before any 2D reading.
        Some(Format::Stl | Format::Obj) => bail!("{}: a surface is 3D input", path.display()),
        None => None,
    };
    chosen
        .or_else(|| InputFormat::from_path(path))
        .with_context(|| {
            format!(
                "{}: unknown input format (use .txt, .geojson, .json, .svg, .npy or --format)",
                path.display()
            )
        })
}

/// The input options, checked against the input's format.
pub fn source(args: &SourceArgs, max_cells: Option<usize>) -> anyhow::Result<Source> {
    let format = format_of(&args.input, args.format)?;
    let mut read = ReadOptions::default();
    if format != InputFormat::Svg {
        for (given, option) in [
            (args.svg_tolerance.is_some(), "--svg-tolerance"),
            (args.max_segments.is_some(), "--max-segments"),
        ] {
            if given {
                bail!("{option} applies to SVG input only");
            }
        }
    }
    if let Some(t) = args.svg_tolerance {
        if !(t.is_finite() && t > 0.0) {
            bail!("--svg-tolerance {t}: must be a positive number");
        }
        read.svg_tolerance = t;
    }
    if let Some(n) = args.max_segments {
        read.max_segments = n;
    }
    read.max_cells = max_cells.unwrap_or(read.max_cells);
    if args.labels.is_some() {
        bail!("--labels applies to a 3D .npy segmentation only");
    }
    if format == InputFormat::Npy && args.flip {
        bail!("--flip does not apply to a .npy input: it holds volume fractions, not curves");
    }
    Ok(Source {
        path: args.input.clone(),
        format,
        read,
        flip: args.flip,
    })
}

/// `N` finite numbers separated by commas.
pub(super) fn numbers<const N: usize>(text: &str, option: &str) -> anyhow::Result<[f64; N]> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{option} {text:?}: not numbers"))?;
    let found = values.len();
    let array: [f64; N] = values
        .try_into()
        .map_err(|_| anyhow::anyhow!("{option} {text:?}: expected {N} numbers, got {found}"))?;
    if array.iter().any(|v| !v.is_finite()) {
        bail!("{option} {text:?}: numbers must be finite");
    }
    Ok(array)
}

/// This machine's limits, with `--max-memory`, `--max-cells` and `--max-samples` applied.
pub fn limits(args: &InputArgs) -> Limits {
    let mut limits = Limits::for_this_machine();
    if let Some(bytes) = args.max_memory {
        limits.max_memory = bytes;
    }
    if let Some(n) = args.max_cells {
        limits.max_cells = n;
    }
    if let Some(n) = args.max_samples {
        limits.max_samples = n;
    }
    limits
}

/// The grid options, checked against the input's format.
pub fn grid(args: &InputArgs, format: InputFormat) -> anyhow::Result<GridPlan> {
    let limits = limits(args);
    if format == InputFormat::Npy {
        let geometry_only = [
            (args.cells.is_some(), "--cells"),
            (args.cell_size.is_some(), "--cell-size"),
            (args.bbox.is_some(), "--bbox"),
            (args.bbox_expand.is_some(), "--bbox-expand"),
            (args.offset.is_some(), "--offset"),
            (args.samples.is_some(), "--samples"),
            (args.exact, "--exact"),
        ];
        if let Some((_, option)) = geometry_only.iter().find(|(given, _)| *given) {
            bail!("{option} does not apply to a .npy input: it carries its own grid and fractions");
        }
        return Ok(GridPlan {
            spec: None,
            bbox: None,
            bbox_expand: 0.0,
            offset: DVec2::ZERO,
            method: vfgrid::Method::Given,
            limits,
        });
    }
    let spec = match (&args.cells, &args.cell_size) {
        (_, Some(h)) => {
            let h: Vec<f64> = h
                .split(',')
                .map(|s| s.trim().parse())
                .collect::<Result<_, _>>()
                .with_context(|| format!("--cell-size {h:?}: not numbers"))?;
            let h = match h.as_slice() {
                [h] => DVec2::splat(*h),
                [hx, hy] => DVec2::new(*hx, *hy),
                _ => bail!("--cell-size takes H or HX,HY"),
            };
            if !(h.is_finite() && h.min_element() > 0.0) {
                bail!("--cell-size {} x {}: must be positive numbers", h.x, h.y);
            }
            GridSpec::CellSize(h)
        }
        (Some(cells), None) => {
            let (nx, ny) = &cells.planar().map_err(anyhow::Error::msg)?;
            if nx.saturating_mul(*ny) > limits.max_cells {
                bail!(
                    "--cells {nx}x{ny}: {} cells exceed the limit of {} (see --max-cells)",
                    nx.saturating_mul(*ny),
                    limits.max_cells
                );
            }
            GridSpec::Cells { nx: *nx, ny: *ny }
        }
        (None, None) => GridSpec::Cells { nx: 256, ny: 256 },
    };
    let bbox = match &args.bbox {
        Some(text) => {
            let [x0, y0, x1, y1] = numbers::<4>(text, "--bbox")?;
            if !(x0 < x1 && y0 < y1) {
                bail!("--bbox {text:?}: needs XMIN < XMAX and YMIN < YMAX");
            }
            Some(vfgrid::BBox::new(DVec2::new(x0, y0), DVec2::new(x1, y1)))
        }
        None => None,
    };
    let bbox_expand = args.bbox_expand.unwrap_or(0.0);
    if !(bbox_expand.is_finite() && bbox_expand > -0.5) {
        bail!("--bbox-expand {bbox_expand}: must be a number above -0.5");
    }
    let offset = match &args.offset {
        Some(text) => {
            let [dx, dy] = numbers::<2>(text, "--offset")?;
            DVec2::new(dx, dy)
        }
        None => DVec2::ZERO,
    };
    let method = match args.samples {
        Some(0) => bail!("--samples must be at least 1"),
        Some(k) => vfgrid::Method::Sampled { k },
        None => vfgrid::Method::Exact,
    };
    Ok(GridPlan {
        spec: Some(spec),
        bbox,
        bbox_expand,
        offset,
        method,
        limits,
    })
}

impl GridPlan {
    /// The pipeline over what the input held.
    /// The limits the grid is held to.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// The pipeline over what the input held, for a workflow needing `memory_per_cell`.
    pub fn pipeline(
        &self,
        input: vfmesh::input::Input,
        source: &Source,
        memory_per_cell: u64,
    ) -> Pipeline {
        let name = source.path.display().to_string();
        match (input, self.spec) {
            (vfmesh::input::Input::Fractions(vf), _) => Pipeline::from_fractions(vf),
            (vfmesh::input::Input::Geometry(polylines), spec) => Pipeline::new(
                polylines,
                spec.unwrap_or(GridSpec::Cells { nx: 256, ny: 256 }),
            )
            .flip(source.flip)
            .bbox(self.bbox)
            .bbox_expand(self.bbox_expand)
            .offset(self.offset)
            .method(self.method),
        }
        .name(name)
        .limits(self.limits)
        .memory_per_cell(memory_per_cell)
    }
}

/// The threshold choice of `mesh`, checked.
pub fn mesh_request(
    threshold: Option<f64>,
    betti: Option<&Betti>,
    keep: Option<&Betti>,
    pinches: Pinches,
    min_cells: usize,
    fit: &FitArgs,
) -> anyhow::Result<MeshRequest> {
    let choice = match (threshold, betti) {
        (Some(t), _) => ThresholdChoice::Threshold(check_threshold(t)?),
        (None, Some(b)) => {
            let [b0, b1] = planar_betti(b, "--betti")?;
            ThresholdChoice::Betti { b0, b1 }
        }
        (None, None) => bail!("mesh needs --threshold T or --betti B0,B1"),
    };
    let defects = vfmesh::quadout::DefectOptions {
        pinches: match pinches {
            Pinches::Keep => vfmesh::quadout::PinchResolution::Keep,
            Pinches::Fill => vfmesh::quadout::PinchResolution::Fill,
            Pinches::Split => vfmesh::quadout::PinchResolution::Split,
        },
        min_component_cells: min_cells,
    };
    let fit = if fit.stair {
        None
    } else {
        let mut options = vfmesh::meshfit::FitOptions {
            pillow: !fit.no_pillow,
            ..Default::default()
        };
        if fit.refine_boundary || fit.no_refine_boundary {
            options.refine_boundary = fit.refine_boundary;
        }
        if let Some(n) = fit.smooth_iters {
            options.smooth_iters = n;
        }
        if let Some(q) = fit.min_quality {
            if !(q > -1.0 && q <= 1.0) {
                bail!("--min-quality {q}: a scaled Jacobian in (-1, 1]");
            }
            options.min_quality = q;
            options.target_quality = options.target_quality.max(q);
        }
        Some(options)
    };
    Ok(MeshRequest {
        choice,
        keep: keep.map(|k| planar_betti(k, "--keep")).transpose()?,
        defects,
        fit,
    })
}

fn planar_betti(b: &Betti, option: &str) -> anyhow::Result<[usize; 2]> {
    match b.0[..] {
        [b0, b1] => Ok([b0, b1]),
        _ => bail!(
            "{option} {}: three numbers are for 3D input; a planar mesh has B0,B1",
            b.0.iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(",")
        ),
    }
}

/// Thresholds for `--at`, each in (0, 1].
pub fn thresholds(at: &[f64]) -> anyhow::Result<Vec<f64>> {
    at.iter()
        .map(|&t| check_threshold(t).with_context(|| "--at".to_string()))
        .collect()
}

/// The mesh format from the output's extension.
pub fn mesh_format(output: &Path) -> anyhow::Result<vfmesh::quadout::Format> {
    let ext = output.extension().and_then(|e| e.to_str()).unwrap_or("");
    vfmesh::quadout::Format::from_extension(ext).with_context(|| {
        format!(
            "{}: unknown mesh format {ext:?} (use .vtu, .vtk, .msh, .inp, .obj or .exo)",
            output.display()
        )
    })
}

/// How `persistence -o` writes the diagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiagramFormat {
    /// Streamed JSON.
    Json,
    /// A float64 `.npy` array, one row per pair.
    Npy,
}

/// The diagram format from the output's extension.
pub fn diagram_format(output: &Path) -> anyhow::Result<DiagramFormat> {
    match output.extension().and_then(|e| e.to_str()) {
        Some("json") => Ok(DiagramFormat::Json),
        Some("npy") => Ok(DiagramFormat::Npy),
        _ if output.as_os_str() == "-" => Ok(DiagramFormat::Json),
        other => bail!(
            "{}: unknown diagram format {:?} (use .json or .npy)",
            output.display(),
            other.unwrap_or("")
        ),
    }
}
