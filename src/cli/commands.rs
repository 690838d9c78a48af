//! The commands: each reads its input, runs the library, stages its outputs, commits them
//! together, then prints. No logic here that the library lacks.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use vfmesh::input::{self, Input, InputFormat};
use vfmesh::output::Outputs;
use vfmesh::report::{self, OutOfRangeInfo};
use vfmesh::{GridSpec, MeshRequest, Pipeline, Run, plot, quadout, sweep};

use super::args::{Cli, Command, InputArgs, SourceArgs};
use super::print::{self, Printer};
use super::request::{self, DiagramFormat, Source};
use super::volume;

/// The bundled default input: the messy Chesapeake Bay (GSHHG, LGPL-3.0; see fixtures/).
const DEMO_INPUT: &str = include_str!("../../fixtures/real/chesapeake_lite_messy.txt");

/// Progress on stderr for stages that take more than a moment (hidden when not a terminal).
pub struct Progress(Option<ProgressBar>);

impl Progress {
    fn new(quiet: bool) -> Progress {
        if quiet {
            return Progress(None);
        }
        let bar = ProgressBar::new_spinner();
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} ({elapsed})").expect("valid template"),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
        Progress(Some(bar))
    }

    pub(super) fn stage(&self, msg: &str) {
        if let Some(bar) = &self.0 {
            bar.set_message(msg.to_string());
        }
    }

    pub(super) fn clear(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.clear();
    }
}

/// True when `path` is standard output.
fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Runs the command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    if let Some(n) = cli.threads {
        if n == 0 {
            bail!("--threads must be at least 1");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("cannot set up the worker threads")?;
    }
    let progress = Progress::new(cli.quiet);
    let stdout_taken = match &cli.command {
        Command::Fractions { output, .. } => is_stdout(output),
        Command::Persistence { output, .. } => output.as_deref().is_some_and(is_stdout),
        Command::Mesh { output, .. } => is_stdout(output),
        _ => false,
    };
    let mut printer = Printer::new(cli.json, stdout_taken);
    let result = match cli.command {
        Command::Demo { out, cells } => demo(&out, cells, &progress, &mut printer),
        Command::Inspect { input } if volume::is_volumetric(&input.source)? => {
            volume::inspect(&input, &progress, &mut printer)
        }
        Command::Inspect { input } => inspect(&input, &progress, &mut printer),
        Command::Fractions { input, output, svg } if volume::is_volumetric(&input.source)? => {
            volume::fractions(&input, &output, svg.as_deref(), &progress, &mut printer)
        }
        Command::Fractions { input, output, svg } => {
            fractions(&input, &output, svg.as_deref(), &progress, &mut printer)
        }
        Command::Persistence {
            input,
            output,
            svg,
            at,
        } if volume::is_volumetric(&input.source)? => volume::persistence(
            &input,
            output.as_deref(),
            svg.as_deref(),
            &at,
            &progress,
            &mut printer,
        ),
        Command::Persistence {
            input,
            output,
            svg,
            at,
        } => persistence(
            &input,
            output.as_deref(),
            svg.as_deref(),
            &at,
            &progress,
            &mut printer,
        ),
        Command::Mesh {
            input,
            threshold,
            betti,
            keep,
            output,
            svg,
            pinches,
            min_cells,
            fit,
        } if volume::is_volumetric(&input.source)? => {
            let request = volume::hex_request(
                threshold,
                betti.as_ref(),
                keep.as_ref(),
                pinches,
                min_cells,
                &fit,
            )?;
            volume::mesh(
                &input,
                &request,
                &output,
                svg.as_deref(),
                &progress,
                &mut printer,
            )
        }
        Command::Mesh {
            input,
            threshold,
            betti,
            keep,
            output,
            svg,
            pinches,
            min_cells,
            fit,
        } => {
            let request = request::mesh_request(
                threshold,
                betti.as_ref(),
                keep.as_ref(),
                pinches,
                min_cells,
                &fit,
            )?;
            mesh(
                &input,
                &request,
                &output,
                svg.as_deref(),
                &progress,
                &mut printer,
            )
        }
        Command::Report { input, output } if volume::is_volumetric(&input.source)? => {
            volume::report(&input, &output, &progress, &mut printer)
        }
        Command::Report { input, output } => report(&input, &output, &progress, &mut printer),
        Command::Sweep {
            source,
            cell_sizes,
            offsets,
            threshold,
            samples,
            max_cells,
            max_samples,
            svg,
        } => {
            let mut limits = vfmesh::Limits::DEFAULT;
            if let Some(n) = max_cells {
                limits.max_cells = n;
            }
            if let Some(n) = max_samples {
                limits.max_samples = n;
            }
            let method = match samples {
                Some(0) => bail!("--samples must be at least 1"),
                Some(k) => vfmesh::vfgrid::Method::Sampled { k },
                None => vfmesh::vfgrid::Method::Exact,
            };
            let request = sweep::SweepRequest {
                cell_sizes,
                offsets,
                threshold: vfmesh::check_threshold(threshold).context("--threshold")?,
                method,
                flip: source.flip,
                limits,
            };
            if volume::is_volumetric(&source)? {
                volume::sweep(&source, &request, svg.as_deref(), &progress, &mut printer)
            } else {
                sweep_command(&source, &request, svg.as_deref(), &progress, &mut printer)
            }
        }
    };
    progress.clear();
    result?;
    printer.finish()?;
    Ok(())
}

/// Reads the input after checking every option against it, and runs the pipeline.
/// Reads the input after checking every option against it, and runs the pipeline for a
/// workflow needing `memory` bytes per cell (see `vfmesh::memory`).
fn pipeline(args: &InputArgs, progress: &Progress, memory: u64) -> anyhow::Result<(Run, Source)> {
    let mut source = request::source(&args.source, args.max_cells)?;
    let plan = request::grid(args, source.format)?;
    // A fraction grid's header is checked against the memory limit too, before its data is
    // read.
    let limits = plan.limits();
    source.read.max_cells = source
        .read
        .max_cells
        .min(usize::try_from(limits.max_memory / memory.max(1)).unwrap_or(usize::MAX));
    progress.stage("reading input");
    let input = input::read_input(&source.path, Some(source.format), &source.read).map_err(
        |e| match e {
            vfmesh::Error::Grid(g)
                if matches!(g.kind(), vfmesh::vfgrid::ErrorKind::TooManyCells { .. }) =>
            {
                anyhow::anyhow!(
                    "{g} (--max-cells, or --max-memory over the {memory} bytes a cell needs here)"
                )
            }
            other => other.into(),
        },
    )?;
    progress.stage("volume fractions");
    let run = plan.pipeline(input, &source, memory).run()?;
    warn_orientation(&run, &source);
    Ok((run, source))
}

fn warn_orientation(run: &Run, source: &Source) {
    if let Some(soup) = &run.soup
        && input::orientation_verdict(soup) == input::Orientation::Negative
        && !source.flip
    {
        eprintln!(
            "vfmesh: warning: {}: most of the domain winds -1 (reversed orientation?); try --flip",
            source.path.display()
        );
    }
}

/// Outputs of a command that reads `source`: its input (and a `.npy`'s sidecar) protected.
fn outputs_for(source: &Source) -> Outputs {
    let mut outputs = Outputs::new();
    outputs.protect(&source.path);
    if source.format == InputFormat::Npy {
        outputs.protect(Path::new(&format!("{}.json", source.path.display())));
    }
    outputs
}

fn svg_options(title: &str, mark_out_of_range: bool) -> quadout::svg::SvgOptions {
    quadout::svg::SvgOptions {
        title: Some(title.into()),
        mark_out_of_range,
        ..Default::default()
    }
}

fn write_fraction_svg(
    outputs: &mut Outputs,
    run: &Run,
    path: &Path,
    title: &str,
) -> anyhow::Result<()> {
    let options = svg_options(title, true);
    outputs.write(path, |w| {
        Ok(quadout::svg::write_fractions(
            w,
            &run.fractions,
            &run.polylines,
            &options,
        )?)
    })?;
    Ok(())
}

fn write_cells_svg(
    outputs: &mut Outputs,
    run: &Run,
    mask: &bitvec::slice::BitSlice,
    path: &Path,
    title: &str,
) -> anyhow::Result<()> {
    let options = svg_options(title, false);
    outputs.write(path, |w| {
        Ok(quadout::svg::write_cells(
            w,
            run.fractions.grid(),
            mask,
            Some(run.fractions.values()),
            None,
            &run.polylines,
            &options,
        )?)
    })?;
    Ok(())
}

/// The picture of a mesh: the fitted mesh over the input curves, or the staircase's cells.
fn write_mesh_svg(
    outputs: &mut Outputs,
    run: &Run,
    outcome: &vfmesh::MeshOutcome,
    path: &Path,
) -> anyhow::Result<()> {
    if outcome.fit.is_none() {
        let title = format!("cells meshed at fraction >= {}", outcome.threshold);
        return write_cells_svg(outputs, run, &outcome.mask, path, &title);
    }
    let options = quadout::svg::MeshSvgOptions {
        title: Some(format!(
            "mesh fitted to the geometry, cells at fraction >= {}",
            outcome.threshold
        )),
        highlight_below: Some(0.3),
        ..Default::default()
    };
    outputs.write(path, |w| {
        Ok(quadout::svg::write_mesh(
            w,
            &outcome.mesh,
            &run.polylines,
            &options,
        )?)
    })?;
    Ok(())
}

fn inspect(args: &InputArgs, progress: &Progress, p: &mut Printer) -> anyhow::Result<()> {
    let (run, source) = pipeline(args, progress, vfmesh::memory::FRACTIONS)?;
    let grid = run.grid_info();
    let range: OutOfRangeInfo = run.out_of_range().into();
    let Some(soup) = &run.soup else {
        if p.json {
            p.json(&json!({"grid": grid, "out_of_range": range}))?;
        } else {
            p.line(source.path.display())?;
            p.line(format!(
                "  volume-fraction grid of {} x {} cells over [{}, {}] x [{}, {}] ({})",
                grid.cells[0],
                grid.cells[1],
                grid.bbox[0],
                grid.bbox[2],
                grid.bbox[1],
                grid.bbox[3],
                grid.method
            ))?;
            print::out_of_range(p, &range)?;
        }
        return Ok(());
    };
    let s = soup.stats();
    let f = run.frame;
    let b = vfmesh::vfgrid::BBox::from_points(run.polylines.iter().flatten().copied());
    let weld_tolerance = f.length_to_user(s.weld_tolerance);
    let signed_area = f.area_to_user(s.signed_area);
    let verdict = input::orientation_verdict(soup);
    if p.json {
        p.json(&json!({
            "polylines": s.polylines, "closed_polylines": s.closed_polylines, "segments": s.segments,
            "zero_length_dropped": s.zero_length_dropped, "open_ends_before_weld": s.open_ends_before_weld,
            "open_ends": s.open_ends, "ends_welded": s.ends_welded, "weld_tolerance": weld_tolerance,
            "bbox": [b.min.x, b.min.y, b.max.x, b.max.y], "signed_area": signed_area,
            "orientation": verdict, "warnings": run.warnings.len(),
            "grid": grid, "out_of_range": range,
        }))?;
        return Ok(());
    }
    p.line(source.path.display())?;
    p.line(format!(
        "  polylines {} ({} closed), segments {}, zero-length dropped {}",
        s.polylines, s.closed_polylines, s.segments, s.zero_length_dropped
    ))?;
    p.line(format!(
        "  open ends {} before welding, {} after (tolerance {:e}, {} ends moved)",
        s.open_ends_before_weld, s.open_ends, weld_tolerance, s.ends_welded
    ))?;
    p.line(format!(
        "  bounding box [{}, {}] x [{}, {}]",
        b.min.x, b.max.x, b.min.y, b.max.y
    ))?;
    p.line(format!("  signed area {signed_area:.6}"))?;
    p.line(format!(
        "  orientation: {}",
        match verdict {
            input::Orientation::Positive => "positive (domain winds +1)",
            input::Orientation::Negative => "NEGATIVE: most of the domain winds -1; use --flip",
            input::Orientation::Undetermined => "undetermined (no enclosed area)",
        }
    ))?;
    p.line(format!(
        "  on a {} x {} grid ({}):",
        grid.cells[0], grid.cells[1], grid.method
    ))?;
    if range.above_one == 0 && range.below_zero == 0 {
        p.line("  every raw fraction lies in [0, 1]")?;
    }
    Ok(print::out_of_range(p, &range)?)
}

fn fractions(
    args: &InputArgs,
    output: &Path,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let (run, source) = pipeline(args, progress, vfmesh::memory::FRACTIONS)?;
    progress.stage("writing");
    let mut outputs = outputs_for(&source);
    let sidecar = outputs.write_fractions(output, &run.fractions)?;
    if let Some(svg) = svg {
        write_fraction_svg(&mut outputs, &run, svg, "volume fractions")?;
    }
    outputs.commit()?;
    progress.clear();
    let g = run.grid_info();
    let range: OutOfRangeInfo = run.out_of_range().into();
    if p.json {
        p.json(&json!({"grid": g, "output": output, "sidecar": sidecar, "out_of_range": range}))?;
    } else {
        p.line(format!(
            "wrote {}{} ({} x {} cells, {})",
            output.display(),
            if sidecar {
                " and its .json sidecar"
            } else {
                " (no sidecar: not a file)"
            },
            g.cells[0],
            g.cells[1],
            run.fractions.method()
        ))?;
        print::out_of_range(p, &range)?;
    }
    Ok(())
}

fn persistence(
    args: &InputArgs,
    output: Option<&Path>,
    svg: Option<&Path>,
    at: &[f64],
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let at = request::thresholds(at)?;
    let format = output.map(request::diagram_format).transpose()?;
    let (run, source) = pipeline(args, progress, vfmesh::memory::PERSISTENCE)?;
    progress.stage("persistence");
    let summary = run.persistence_summary(&at)?;
    progress.stage("writing");
    let mut outputs = outputs_for(&source);
    if let (Some(path), Some(format)) = (output, format) {
        outputs.write(path, |w| match format {
            DiagramFormat::Json => report::write_diagram_json(w, &run),
            DiagramFormat::Npy => report::write_diagram_npy(w, &run),
        })?;
    }
    if let Some(path) = svg {
        let picture = plot::diagram_svg(run.diagram()?);
        outputs.write(path, |w| Ok(w.write_all(picture.as_bytes())?))?;
    }
    outputs.commit()?;
    progress.clear();
    if p.json {
        p.json(&summary)?;
    } else {
        print::persistence(p, &summary)?;
    }
    Ok(())
}

fn mesh(
    args: &InputArgs,
    request: &MeshRequest,
    output: &Path,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let format = request::mesh_format(output)?;
    let (run, source) = pipeline(args, progress, vfmesh::memory::MESH)?;
    progress.stage("meshing");
    let outcome = run.mesh(request)?;
    progress.stage("writing");
    let mut outputs = outputs_for(&source);
    outputs.write(output, |w| {
        Ok(quadout::write_mesh(w, &outcome.mesh, format)?)
    })?;
    if let Some(svg) = svg {
        let title = format!("cells meshed at fraction >= {}", outcome.threshold);
        write_cells_svg(&mut outputs, &run, &outcome.mask, svg, &title)?;
    }
    outputs.commit()?;
    progress.clear();
    print_mesh(p, output, &outcome)
}

fn print_mesh(p: &mut Printer, output: &Path, o: &vfmesh::MeshOutcome) -> anyhow::Result<()> {
    if p.json {
        p.json(&json!({
            "output": output, "threshold": o.threshold, "threshold_convention": ">=",
            "chosen_interval": o.chosen_range, "predicted_betti": o.predicted_betti,
            "mesh_betti": o.mesh_betti, "keep": o.keep, "defects": o.defects,
            "quality": o.quality, "fit": o.fit, "notes": o.notes,
        }))?;
    } else {
        print::mesh(p, &[output], o)?;
    }
    Ok(())
}

fn report(
    args: &InputArgs,
    output: &Path,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let (run, source) = pipeline(args, progress, vfmesh::memory::REPORT)?;
    progress.stage("persistence");
    run.diagram()?;
    progress.stage("writing");
    let name = source.path.display().to_string();
    let command = vfmesh::vfreport::MeshCommand::new(name.clone(), args.as_typed());
    let mut outputs = outputs_for(&source);
    outputs.write(output, |w| {
        report::write_html_report(w, &run, &name, command)
    })?;
    outputs.commit()?;
    progress.clear();
    let g = run.grid_info();
    if p.json {
        p.json(&json!({"output": output, "grid": g}))?;
    } else {
        p.line(format!(
            "wrote {} ({} x {} cells; open it in a browser)",
            output.display(),
            g.cells[0],
            g.cells[1]
        ))?;
    }
    Ok(())
}

fn sweep_command(
    source_args: &SourceArgs,
    request: &sweep::SweepRequest,
    svg: Option<&Path>,
    progress: &Progress,
    p: &mut Printer,
) -> anyhow::Result<()> {
    let source = request::source(source_args, Some(request.limits.max_cells))?;
    let polylines = match input::read_input(&source.path, Some(source.format), &source.read)? {
        Input::Geometry(polylines) => polylines,
        Input::Fractions(_) => bail!(
            "{}: sweep needs geometry to lay grids over",
            source.path.display()
        ),
    };
    let name = source.path.display().to_string();
    let rows = sweep::sweep(&polylines, request, &name, |m| progress.stage(m))?;
    let non_monotone = sweep::non_monotone_under_refinement(&rows);
    let mut outputs = outputs_for(&source);
    if let Some(path) = svg {
        let picture = plot::sweep_svg(&rows, request.threshold);
        outputs.write(path, |w| Ok(w.write_all(picture.as_bytes())?))?;
    }
    outputs.commit()?;
    progress.clear();
    if p.json {
        p.json(&json!({
            "threshold": request.threshold, "rows": rows,
            "non_monotone_under_refinement": non_monotone,
        }))?;
    } else {
        print::sweep(p, &rows, request.threshold, request.offsets, non_monotone)?;
    }
    Ok(())
}

fn demo(out: &Path, cells: usize, progress: &Progress, p: &mut Printer) -> anyhow::Result<()> {
    let start = Instant::now();
    if cells == 0 {
        bail!("--cells must be at least 1");
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    progress.stage("volume fractions");
    let polylines = vfmesh::parse_soup_text(DEMO_INPUT, "chesapeake_lite_messy.txt")?;
    let run = Pipeline::new(
        polylines,
        GridSpec::Cells {
            nx: cells,
            ny: cells,
        },
    )
    .name("chesapeake_lite_messy.txt")
    .run()?;
    let soup = run.soup.as_ref().context("the demo input is geometry")?;
    let stats = soup.stats();
    let grid = run.fractions.grid();
    progress.stage("persistence");
    let summary = run.persistence_summary(&[0.5, 0.15])?;
    progress.stage("meshing");
    let mesh = run.mesh(&MeshRequest::at(0.5))?;
    progress.stage("writing");
    let mut outputs = Outputs::new();
    outputs.write_fractions(&out.join("fractions.npy"), &run.fractions)?;
    write_fraction_svg(
        &mut outputs,
        &run,
        &out.join("fractions.svg"),
        "Chesapeake Bay (messy): exact volume fractions",
    )?;
    outputs.write(&out.join("diagram.json"), |w| {
        report::write_diagram_json(w, &run)
    })?;
    let picture = plot::diagram_svg(run.diagram()?);
    outputs.write(&out.join("diagram.svg"), |w| {
        Ok(w.write_all(picture.as_bytes())?)
    })?;
    for (name, format) in [
        ("mesh.vtu", quadout::Format::Vtu),
        ("mesh.msh", quadout::Format::Msh),
    ] {
        outputs.write(&out.join(name), |w| {
            Ok(quadout::write_mesh(w, &mesh.mesh, format)?)
        })?;
    }
    write_cells_svg(
        &mut outputs,
        &run,
        &mesh.mask,
        &out.join("mesh_0.5.svg"),
        "cells with volume fraction >= 0.5",
    )?;
    write_mesh_svg(&mut outputs, &run, &mesh, &out.join("mesh_fitted.svg"))?;
    let command = vfmesh::vfreport::MeshCommand::new(
        "fixtures/real/chesapeake_lite_messy.txt",
        ["--cells".to_string(), format!("{cells}x{cells}")],
    );
    outputs.write(&out.join("report.html"), |w| {
        report::write_html_report(w, &run, "Chesapeake Bay (messy)", command)
    })?;
    let written = outputs.commit()?;
    progress.clear();
    if p.json {
        p.json(&json!({"persistence": summary, "written": written}))?;
        return Ok(());
    }
    p.line(format!(
        "messy Chesapeake Bay: {} polylines, {} segments, {} open ends after welding ({} before)",
        stats.polylines, stats.segments, stats.open_ends, stats.open_ends_before_weld
    ))?;
    p.line(format!(
        "grid {} x {} cells of {:.3} x {:.3} km, exact volume fractions",
        grid.nx(),
        grid.ny(),
        grid.cell_size().x,
        grid.cell_size().y
    ))?;
    print::persistence(p, &summary)?;
    print::mesh(p, &[&out.join("mesh.vtu"), &out.join("mesh.msh")], &mesh)?;
    p.line(format!(
        "wrote {} in {}/ ({:.2} s)",
        written
            .iter()
            .filter_map(|w| w.file_name())
            .map(|n| n.to_string_lossy())
            .collect::<Vec<_>>()
            .join(", "),
        out.display(),
        start.elapsed().as_secs_f64()
    ))?;
    Ok(())
}
