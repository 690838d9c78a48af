//! The commands on volumetric input (STL, OBJ, 3D `.npy`): the same commands as in 2D,
//! with the 3D pipeline of `vfmesh::volume`. Options are checked here, before reading.

use std::path::Path;

use anyhow::{Context, bail};
use glam::DVec3;
use serde_json::json;
use vfmesh::output::Outputs;
use vfmesh::quadout;
use vfmesh::volume::{self, Grid3Spec, HexRequest, Pipeline3, Run3, ThresholdChoice3};
use vfmesh::{Limits, check_threshold};

use super::args::{Betti, FitArgs, Format, InputArgs, Pinches, SourceArgs};
use super::commands::Progress;
use super::print::Printer;

/// True when `source` is volumetric: a surface (`.stl`, `.obj`, or `--format stl|obj`) or a
/// `.npy` whose header has three dimensions.
pub fn is_volumetric(source: &SourceArgs) -> anyhow::Result<bool> {
    let path = &source.input;
    match source.format {
        Some(Format::Stl | Format::Obj) => return Ok(true),
        Some(Format::Npy) => return Ok(volume::npy_dimensions(path)? == 3),
        Some(_) => return Ok(false),
        None => {}
    }
    if volume::VolumeFormat::surface_of(path).is_some() {
        return Ok(true);
    }
    let is_npy = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("npy"));
    Ok(is_npy && volume::npy_dimensions(path)? == 3)
}

/// The most triangles a surface may have under `limits`: a soup holds about 256 bytes per
/// triangle (corners, welding, edges, caps), checked before anything is allocated for them.
fn max_triangles(limits: &Limits) -> u64 {
    (limits.max_memory / 256).max(1)
}

fn is_surface(source: &SourceArgs) -> bool {
    matches!(source.format, Some(Format::Stl | Format::Obj))
        || volume::VolumeFormat::surface_of(&source.input).is_some()
}

/// Reads the input after checking every option against it, and runs the 3D pipeline for a
/// workflow needing `memory` bytes per voxel.
fn pipeline(args: &InputArgs, progress: &Progress, memory: u64) -> anyhow::Result<Run3> {
    let source = &args.source;
    for (given, option) in [
        (source.svg_tolerance.is_some(), "--svg-tolerance"),
        (source.max_segments.is_some(), "--max-segments"),
    ] {
        if given {
            bail!("{option} applies to SVG input only");
        }
    }
    let limits = super::request::limits(args);
    let path = &source.input;
    let name = path.display().to_string();
    let pipeline = if is_surface(source) {
        if source.labels.is_some() {
            bail!("--labels applies to a 3D .npy segmentation, not to a surface");
        }
        let spec = match (&args.cells, &args.cell_size) {
            (_, Some(h)) => {
                let h: Vec<f64> = h
                    .split(',')
                    .map(|s| s.trim().parse())
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("--cell-size {h:?}: not numbers"))?;
                let h = match h[..] {
                    [h] => DVec3::splat(h),
                    [hx, hy, hz] => DVec3::new(hx, hy, hz),
                    _ => bail!("--cell-size takes H or HX,HY,HZ for a 3D input"),
                };
                if !(h.is_finite() && h.min_element() > 0.0) {
                    bail!("--cell-size {h}: must be positive numbers");
                }
                Grid3Spec::CellSize(h)
            }
            (Some(cells), None) => {
                Grid3Spec::Cells(cells.volumetric().map_err(anyhow::Error::msg)?)
            }
            (None, None) => Grid3Spec::Cells([64; 3]),
        };
        let bbox = match &args.bbox {
            Some(text) => {
                let [x0, y0, z0, x1, y1, z1] = super::request::numbers::<6>(text, "--bbox")?;
                if !(x0 < x1 && y0 < y1 && z0 < z1) {
                    bail!("--bbox {text:?}: needs XMIN < XMAX, YMIN < YMAX and ZMIN < ZMAX");
                }
                Some(vfmesh::vfgrid3d::BBox3::new(
                    DVec3::new(x0, y0, z0),
                    DVec3::new(x1, y1, z1),
                ))
            }
            None => None,
        };
        let bbox_expand = args.bbox_expand.unwrap_or(0.0);
        if !(bbox_expand.is_finite() && bbox_expand > -0.5) {
            bail!("--bbox-expand {bbox_expand}: must be a number above -0.5");
        }
        let offset = match &args.offset {
            Some(text) => DVec3::from(super::request::numbers::<3>(text, "--offset")?),
            None => DVec3::ZERO,
        };
        let method = match args.samples {
            Some(0) => bail!("--samples must be at least 1"),
            Some(k) => vfmesh::vfgrid3d::Method::Sampled { k },
            None => vfmesh::vfgrid3d::Method::Exact,
        };
        progress.stage("reading input");
        let surface = volume::read_surface(path, max_triangles(&limits))?;
        Pipeline3::from_surface(surface, spec)
            .flip(source.flip)
            .bbox(bbox)
            .bbox_expand(bbox_expand)
            .offset(offset)
            .method(method)
    } else {
        let geometry_only = [
            (args.cells.is_some(), "--cells"),
            (args.cell_size.is_some(), "--cell-size"),
            (args.bbox.is_some(), "--bbox"),
            (args.bbox_expand.is_some(), "--bbox-expand"),
            (args.offset.is_some(), "--offset"),
            (args.samples.is_some(), "--samples"),
            (args.exact, "--exact"),
            (source.flip, "--flip"),
        ];
        if let Some((_, option)) = geometry_only.iter().find(|(given, _)| *given) {
            bail!("{option} does not apply to a .npy input: it carries its own grid and fractions");
        }
        let max_cells = limits
            .max_cells
            .min(usize::try_from(limits.max_memory / memory.max(1)).unwrap_or(usize::MAX));
        progress.stage("reading input");
        let fractions = volume::read_volume(path, source.labels.as_deref(), max_cells)?;
        Pipeline3::from_fractions(fractions)
    };
    progress.stage("volume fractions");
    Ok(pipeline
        .name(name)
        .limits(limits)
        .memory_per_cell(memory)
        .run()?)
}

fn outputs_for(source: &SourceArgs) -> Outputs {
    let mut outputs = Outputs::new();
    outputs.protect(&source.input);
    outputs.protect(Path::new(&format!("{}.json", source.input.display())));
    outputs
}

fn out_of_range_line(p: &mut Printer, run: &Run3) -> anyhow::Result<()> {
    let r = run.out_of_range();
    let mut parts = Vec::new();
    if let Some((v, [i, j, k])) = r.max.filter(|_| r.above_one > 0) {
        parts.push(format!(
            "{} cells above 1 (overlapping or duplicated geometry; max {v:.4} at cell [{i}, {j}, {k}])",
            r.above_one
        ));
    }
    if let Some((v, [i, j, k])) = r.min.filter(|_| r.below_zero > 0) {
        parts.push(format!(
            "{} cells below 0 (reversed pieces; min {v:.4} at cell [{i}, {j}, {k}])",
            r.below_zero
        ));
    }
    if parts.is_empty() {
        p.line("  every raw fraction lies in [0, 1]")?;
    } else {
        p.line(format!(
            "  raw fractions outside [0, 1]: {} (clamped for the filtration)",
            parts.join(", ")
        ))?;
    }
    Ok(())
}

/// `inspect`: the surface's report (boundary loops, flipped and duplicated triangles,
/// orientation) and the grid's out-of-range cells.
pub fn inspect(args: &InputArgs, progress: &Progress, p: &mut Printer) -> anyhow::Result<()> {
    let run = pipeline(args, progress, volume::memory::FRACTIONS)?;
    progress.clear();
    let grid = run.grid_info();
    let range = run.out_of_range();
    let (Some(soup), Some(r)) = (&run.soup, run.surface_report()) else {
        if p.json {
            p.json(&json!({"grid": grid, "out_of_range": range}))?;
        } else {
            p.line(args.source.input.display())?;
            p.line(format!(
                "  3D volume-fraction grid of {} x {} x {} cells over [{}, {}] x [{}, {}] x [{}, {}] ({})",
                grid.cells[0], grid.cells[1], grid.cells[2], grid.bbox[0], grid.bbox[3],
                grid.bbox[1], grid.bbox[4], grid.bbox[2], grid.bbox[5], grid.method
            ))?;
            out_of_range_line(p, &run)?;
        }
        return Ok(());
    };
    // From the local report: the verdict compares the volume with the box's, which in
    // user units can overflow or underflow.
    let verdict = soup.report().orientation();
    if p.json {
        p.json(&json!({
            "surface": r, "closed": r.is_closed(), "orientation": verdict,
            "grid": grid, "out_of_range": range,
        }))?;
        return Ok(());
    }
    p.line(args.source.input.display())?;
    p.line(format!(
        "  triangles {} ({} of zero area dropped), vertices {} ({} welded, tolerance {:e})",
        r.triangles_in,
        r.degenerate.len(),
        r.vertices,
        r.vertices_welded,
        r.weld_tolerance
    ))?;
    p.line(format!(
        "  duplicated triangles {} (same orientation: count twice), opposed {} (cancel), flipped {}",
        r.duplicated.len(),
        r.opposed.len(),
        r.flipped.len()
    ))?;
    if !r.flipped.is_empty() {
        let shown: Vec<String> = r.flipped.iter().take(10).map(|t| t.to_string()).collect();
        let more = if r.flipped.len() > 10 { ", ..." } else { "" };
        p.line(format!(
            "    flipped triangles (0-based): {}{more}",
            shown.join(", ")
        ))?;
    }
    p.line(format!(
        "  edge-connected components {}, non-manifold edges {}",
        r.components, r.non_manifold_edges
    ))?;
    if r.is_closed() {
        p.line("  closed: every edge cancels (no boundary loop)")?;
    } else {
        p.line(format!(
            "  open: {} boundary edges in {} loops (capped by cones for the winding number)",
            r.boundary_edges,
            r.loops.len()
        ))?;
        for (k, l) in r.loops.iter().take(10).enumerate() {
            let (lo, hi) = (l.bbox.min, l.bbox.max);
            // One notation for the whole box, chosen by its largest coordinate.
            let scale = lo.abs().max(hi.abs()).max_element();
            let c = |x: f64| fixed_at(x, 4, scale);
            p.line(format!(
                "    loop {k}: {} edges, length {}, box [{}, {}] x [{}, {}] x [{}, {}]",
                l.edges,
                fixed_at(l.length, 6, l.length),
                c(lo.x),
                c(hi.x),
                c(lo.y),
                c(hi.y),
                c(lo.z),
                c(hi.z)
            ))?;
        }
        if r.loops.len() > 10 {
            p.line(format!("    ... and {} more loops", r.loops.len() - 10))?;
        }
    }
    if let Some(b) = r.bbox {
        p.line(format!(
            "  bounding box [{}, {}] x [{}, {}] x [{}, {}]",
            vfmesh::number(b.min.x),
            vfmesh::number(b.max.x),
            vfmesh::number(b.min.y),
            vfmesh::number(b.max.y),
            vfmesh::number(b.min.z),
            vfmesh::number(b.max.z)
        ))?;
    }
    p.line(format!(
        "  signed volume {}, area {}",
        fixed_at(r.signed_volume, 6, r.signed_volume),
        fixed_at(r.area, 6, r.area)
    ))?;
    p.line(format!(
        "  orientation: {}",
        match verdict {
            winding3d_orientation::Positive => "positive (normals outward: inside winds +1)",
            winding3d_orientation::Negative => "NEGATIVE: the surface is inside out; use --flip",
            winding3d_orientation::Undetermined => "undetermined (no enclosed volume)",
        }
    ))?;
    p.line(format!(
        "  on a {} x {} x {} grid ({}):",
        grid.cells[0], grid.cells[1], grid.cells[2], grid.method
    ))?;
    out_of_range_line(p, &run)
}

use vfmesh::winding3d::Orientation as winding3d_orientation;

/// `x` with `digits` decimals, in scientific notation when the magnitude `scale` of the
/// numbers printed with it lies outside `[1e-4, 1e15)` (a surface in metres and one at
/// 1e-300 both print something readable).
fn fixed_at(x: f64, digits: usize, scale: f64) -> String {
    if scale == 0.0 || (1e-4..1e15).contains(&scale.abs()) || !scale.is_finite() {
        format!("{x:.digits$}")
    } else {
        format!("{x:.digits$e}")
    }
}

/// `fractions`: the 3D fractions as `.npy` with the sidecar.
pub fn fractions(
    args: &InputArgs,
    output: &Path,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    if svg.is_some() {
        bail!("--svg pictures a planar grid; for a 3D grid use `vfmesh mesh` and a VTK viewer");
    }
    let run = pipeline(args, progress, volume::memory::FRACTIONS)?;
    progress.stage("writing");
    let mut outputs = outputs_for(&args.source);
    let sidecar = outputs.write_fractions3(output, &run.fractions)?;
    outputs.commit()?;
    progress.clear();
    let g = run.grid_info();
    if p.json {
        p.json(&json!({"grid": g, "output": output, "sidecar": sidecar, "out_of_range": run.out_of_range()}))?;
    } else {
        p.line(format!(
            "wrote {}{} ({} x {} x {} cells, {})",
            output.display(),
            if sidecar {
                " and its .json sidecar"
            } else {
                " (no sidecar: not a file)"
            },
            g.cells[0],
            g.cells[1],
            g.cells[2],
            g.method
        ))?;
        out_of_range_line(p, &run)?;
    }
    Ok(())
}

/// `persistence`: the 3D diagram, its summary, and the whole diagram as `.json`/`.npy`.
pub fn persistence(
    args: &InputArgs,
    output: Option<&Path>,
    svg: Option<&Path>,
    at: &[f64],
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    if svg.is_some() {
        bail!("--svg draws the planar diagram picture; for 3D write the diagram with -o");
    }
    let at = super::request::thresholds(at)?;
    let format = output.map(super::request::diagram_format).transpose()?;
    let run = pipeline(args, progress, volume::memory::PERSISTENCE)?;
    progress.stage("persistence");
    let summary = run.persistence_summary(&at)?;
    if let (Some(path), Some(format)) = (output, format) {
        progress.stage("writing");
        let mut outputs = outputs_for(&args.source);
        outputs.write(path, |w| match format {
            super::request::DiagramFormat::Json => volume::write_diagram_json(w, &run),
            super::request::DiagramFormat::Npy => volume::write_diagram_npy(w, &run),
        })?;
        outputs.commit()?;
    }
    progress.clear();
    if p.json {
        p.json(&summary)?;
        return Ok(());
    }
    let s = &summary;
    p.line(format!(
        "persistence: {} components, {} tunnels and {} cavities with nonzero persistence ({} + {} + {} zero-length pairs left out)",
        s.features[0], s.features[1], s.features[2],
        s.zero_persistence[0], s.zero_persistence[1], s.zero_persistence[2]
    ))?;
    for (t, b) in &s.betti_at {
        p.line(format!(
            "  at threshold {t} (fraction >= {t}): b0 = {}, b1 = {}, b2 = {}",
            b[0], b[1], b[2]
        ))?;
    }
    p.line(format!(
        "  widest threshold ranges of constant topology ({} ranges partition (0, 1]):",
        s.ranges
    ))?;
    for r in &s.widest_ranges {
        p.line(format!(
            "    ({:.4}, {:.4}]: b0 = {}, b1 = {}, b2 = {}",
            r.above, r.at_most, r.b0, r.b1, r.b2
        ))?;
    }
    let names = ["component", "tunnel", "cavity"];
    for iv in &s.most_persistent {
        let death = iv.death.map_or("never".to_string(), |d| format!("{d:.4}"));
        p.line(format!(
            "  {} born at {:.4} (voxel {:?}), dies at {death}",
            names[iv.dim as usize], iv.birth, iv.birth_cell
        ))?;
    }
    Ok(())
}

/// `report`: the interactive 3D HTML page (slices, live (b0, b1, b2), diagram, Betti
/// curve, targets, the `mesh` command), written through the staged outputs so that a failure
/// leaves no half file.
pub fn report(
    args: &InputArgs,
    output: &Path,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let input = args.source.input.display().to_string();
    // A grid given by --cells is checked against the page's limit before anything is read.
    if let Some(cells) = &args.cells {
        let shape = cells.volumetric().map_err(anyhow::Error::msg)?;
        vfmesh::vfreport::volume::check_size(shape, vfmesh::vfreport::MAX_REPORT_VOXELS)
            .with_context(|| input.clone())?;
    }
    let run = pipeline(args, progress, volume::memory::REPORT)?;
    vfmesh::vfreport::volume::check_size(
        run.fractions.grid().counts(),
        vfmesh::vfreport::MAX_REPORT_VOXELS,
    )
    .with_context(|| input.clone())?;
    progress.stage("persistence");
    let diagram = run.diagram()?;
    progress.stage("writing");
    let command = vfmesh::vfreport::MeshCommand::new(input.clone(), args.as_typed());
    let mut outputs = outputs_for(&args.source);
    outputs.write(output, |w| {
        vfmesh::report::write_html_report3(w, &run, &input, command)
    })?;
    outputs.commit()?;
    progress.clear();
    let g = run.grid_info();
    if p.json {
        p.json(&json!({"output": output, "grid": g, "features": diagram.len()}))?;
    } else {
        p.line(format!(
            "wrote {} ({} x {} x {} voxels, {} features; open it in a browser)",
            output.display(),
            g.cells[0],
            g.cells[1],
            g.cells[2],
            diagram.len()
        ))?;
    }
    Ok(())
}

/// The checked request of a 3D `mesh`.
pub fn hex_request(
    threshold: Option<f64>,
    betti: Option<&Betti>,
    keep: Option<&Betti>,
    pinches: Pinches,
    min_cells: usize,
    fit: &FitArgs,
) -> anyhow::Result<HexRequest> {
    if fit.pillow
        || fit.no_pillow
        || fit.refine_boundary
        || fit.no_refine_boundary
        || fit.smooth_iters.is_some()
        || fit.min_quality.is_some()
    {
        bail!(
            "--pillow, --no-pillow, --refine-boundary, --no-refine-boundary, --smooth-iters and --min-quality fit planar meshes; a hex mesh is the voxels themselves (--stair)"
        );
    }
    let triple = |b: &Betti, option: &str| -> anyhow::Result<[usize; 3]> {
        match b.0[..] {
            [b0, b1, b2] => Ok([b0, b1, b2]),
            _ => bail!("{option}: a 3D input needs B0,B1,B2 (components, tunnels, cavities)"),
        }
    };
    let choice = match (threshold, betti) {
        (Some(t), _) => ThresholdChoice3::At(check_threshold(t)?),
        (None, Some(b)) => ThresholdChoice3::Betti(triple(b, "--betti")?),
        (None, None) => bail!("mesh needs --threshold T or --betti B0,B1,B2"),
    };
    Ok(HexRequest {
        choice,
        keep: keep.map(|k| triple(k, "--keep")).transpose()?,
        defects: quadout::HexDefectOptions {
            nonmanifold: match pinches {
                Pinches::Keep => quadout::NonManifoldResolution::Keep,
                Pinches::Fill => quadout::NonManifoldResolution::Fill,
                Pinches::Split => quadout::NonManifoldResolution::Split,
            },
            min_component_voxels: min_cells,
        },
    })
}

/// `mesh`: the hex mesh of the chosen threshold or topology.
pub fn mesh(
    args: &InputArgs,
    request: &HexRequest,
    output: &Path,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    if svg.is_some() {
        bail!("--svg pictures a planar mesh; open the hex mesh in a VTK viewer");
    }
    let format = super::request::mesh_format(output)?;
    if format == quadout::Format::Obj {
        bail!(
            "{}: OBJ holds surfaces, not hexahedra (use .vtu, .vtk, .msh, .inp or .exo)",
            output.display()
        );
    }
    let run = pipeline(args, progress, volume::memory::MESH)?;
    progress.stage("meshing");
    let outcome = run.mesh(request)?;
    progress.stage("writing");
    let mut outputs = outputs_for(&args.source);
    outputs.write(output, |w| {
        Ok(quadout::write_hex_mesh(w, &outcome.mesh, format)?)
    })?;
    outputs.commit()?;
    progress.clear();
    let o = &outcome;
    if p.json {
        p.json(&json!({
            "output": output, "threshold": o.threshold, "threshold_convention": ">=",
            "chosen_interval": o.range, "predicted_betti": o.predicted,
            "mesh_betti": o.mesh_betti, "keep": o.keep, "defects": o.defects,
            "quality": o.quality,
        }))?;
        return Ok(());
    }
    p.line(format!(
        "wrote {}: {} hexahedra, {} nodes, voxels with fraction >= {}",
        output.display(),
        o.mesh.num_elements(),
        o.mesh.num_nodes(),
        o.threshold
    ))?;
    if let Some(r) = &o.range {
        p.line(format!(
            "  threshold chosen in the middle of ({:.4}, {:.4}], the widest range with b0 = {}, b1 = {}, b2 = {}",
            r.above, r.at_most, r.b0, r.b1, r.b2
        ))?;
    }
    let [x, y, z] = o.mesh_betti;
    match o.predicted {
        Some([a, b, c]) => p.line(format!(
            "  Betti numbers: predicted ({a}, {b}, {c}), mesh ({x}, {y}, {z}){}",
            if o.predicted == Some(o.mesh_betti) {
                ""
            } else if o.keep.is_some() {
                " (changed by --keep and the defect handling: see below)"
            } else {
                " (changed by the defect handling: see below)"
            }
        ))?,
        None => p.line(format!("  Betti numbers of the mesh: ({x}, {y}, {z})"))?,
    }
    if let Some(k) = &o.keep {
        p.line(format!(
            "  kept {} of {} components ({} voxels removed) and {} of {} cavities ({} voxels filled)",
            k.components[1], k.components[0], k.voxels_removed, k.cavities[1], k.cavities[0],
            k.voxels_filled
        ))?;
    }
    for line in o.defects.to_string().lines() {
        p.line(format!("  {line}"))?;
    }
    p.line(format!(
        "  quality: min scaled Jacobian {:.3}, {} non-positive",
        o.quality.min_scaled_jacobian.unwrap_or(f64::NAN),
        o.quality.non_positive_jacobians
    ))?;
    Ok(())
}

/// `sweep` on a surface: `[b0, b1, b2]` at the threshold over cubic cell sizes and shifts.
pub fn sweep(
    source: &SourceArgs,
    request: &vfmesh::sweep::SweepRequest,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    if svg.is_some() {
        bail!("--svg plots planar sweeps; for 3D use --json");
    }
    if !is_surface(source) {
        bail!(
            "{}: sweep needs geometry to lay grids over",
            source.input.display()
        );
    }
    if source.labels.is_some() {
        bail!("--labels applies to a 3D .npy segmentation, not to a surface");
    }
    let surface = volume::read_surface(&source.input, max_triangles(&Limits::for_this_machine()))?;
    let name = source.input.display().to_string();
    let rows = volume::sweep3(&surface.soup, &surface.frame, request, &name, |m| {
        progress.stage(m)
    })?;
    progress.clear();
    if p.json {
        p.json(&json!({"threshold": request.threshold, "rows": rows}))?;
        return Ok(());
    }
    p.line(format!(
        "Betti numbers (b0, b1, b2) of the voxels with fraction >= {} by cubic cell size, {} grid shifts each:",
        request.threshold, request.offsets
    ))?;
    for r in &rows {
        let cells: Vec<String> = r
            .betti_by_offset
            .iter()
            .map(|b| format!("({}, {}, {})", b[0], b[1], b[2]))
            .collect();
        p.line(format!(
            "  h = {}: {}{}",
            vfmesh::number(r.cell_size),
            cells.join(" "),
            if r.offset_dependent {
                "  <- depends on the shift"
            } else {
                ""
            }
        ))?;
    }
    Ok(())
}
