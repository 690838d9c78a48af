//! The `vfmesh` command line: geometry in, volume fractions, persistence and meshes out.
//!
//! Every command prints a short human summary, or JSON with `--json`. Errors are one line
//! on stderr naming the file and what is wrong, with exit code 2.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, Parser, Subcommand};
use glam::DVec2;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use vfmesh::input::{self, Input, InputFormat};
use vfmesh::{GridSpec, Pipeline, Run, quadout, vfgrid};

/// The bundled default input: the messy Chesapeake Bay (GSHHG, LGPL-3.0; see fixtures/).
const DEMO_INPUT: &str = include_str!("../fixtures/real/chesapeake_lite_messy.txt");

#[derive(Parser)]
#[command(
    name = "vfmesh",
    version,
    about = "Volume-fraction meshing of ugly planar geometry, with the topology chosen by persistent homology"
)]
struct Cli {
    /// No progress output on stderr.
    #[arg(long, short, global = true)]
    quiet: bool,
    /// Print machine-readable JSON instead of the human summary.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs the whole pipeline on the bundled messy Chesapeake Bay.
    Demo {
        /// Output directory.
        #[arg(long, default_value = "vfmesh-demo")]
        out: PathBuf,
        /// Cells per axis.
        #[arg(long, default_value_t = 256)]
        cells: usize,
    },
    /// Describes the geometry: segments, chains, open ends, box, area, orientation.
    Inspect {
        #[command(flatten)]
        source: SourceArgs,
    },
    /// Computes volume fractions and writes them as .npy (+ .npy.json sidecar).
    Fractions {
        #[command(flatten)]
        input: InputArgs,
        /// Output .npy file.
        #[arg(short, long)]
        output: PathBuf,
        /// Also write a picture of the fractions (SVG).
        #[arg(long)]
        svg: Option<PathBuf>,
    },
    /// The persistence diagram, Betti curve and threshold ranges of constant topology.
    Persistence {
        #[command(flatten)]
        input: InputArgs,
        /// Write the diagram JSON here.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Write a picture of the diagram (parameter 1 − fraction) and barcode here.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Thresholds at which to report Betti numbers.
        #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.15])]
        at: Vec<f64>,
    },
    /// Writes the quad mesh of the cells with fraction >= threshold.
    Mesh {
        #[command(flatten)]
        input: InputArgs,
        /// Retain cells with fraction >= this.
        #[arg(long)]
        threshold: Option<f64>,
        /// Choose the widest threshold range with these Betti numbers "B0,B1".
        #[arg(long, conflicts_with = "keep")]
        betti: Option<String>,
        /// With --threshold: keep only the B0 most persistent components and B1 most
        /// persistent holes ("B0,B1"), removing the others.
        #[arg(long, requires = "threshold")]
        keep: Option<String>,
        /// Output mesh: .vtu, .vtk, .msh, .inp, .obj or .exo.
        #[arg(short, long)]
        output: PathBuf,
        /// Also write a picture of the retained cells (SVG).
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Pinch points (cells touching only at a corner): keep (non-manifold node), fill
        /// (add the open cell of higher fraction) or split (duplicate the node).
        #[arg(long, default_value = "keep", value_parser = ["keep", "fill", "split"])]
        pinches: String,
        /// Drop components of fewer cells than this (Sculpt's --min_vol_cells).
        #[arg(long, default_value_t = 0)]
        min_cells: usize,
    },
    /// Betti numbers at a threshold over grid sizes and shifts (the note's section 4.2).
    Sweep {
        #[command(flatten)]
        source: SourceArgs,
        /// Cell sizes to try (square cells), e.g. 2,1,0.5.
        #[arg(long, value_delimiter = ',', required = true)]
        cell_sizes: Vec<f64>,
        /// Grid shifts per cell size: offsets k/N of a cell in x and y, k = 0..N.
        #[arg(long, default_value_t = 4)]
        offsets: usize,
        /// Threshold.
        #[arg(long, default_value_t = 0.5)]
        threshold: f64,
        /// Exact fractions unless K samples per axis.
        #[arg(long)]
        samples: Option<usize>,
        /// Write the table as an SVG plot here.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
}

#[derive(Args, Clone)]
struct SourceArgs {
    /// Input: .txt segment soup, .geojson/.json, .svg, or .npy fractions.
    input: PathBuf,
    /// Input format, if the extension does not tell (txt, geojson, svg, npy).
    #[arg(long)]
    format: Option<String>,
    /// SVG curve flattening tolerance, in SVG user units.
    #[arg(long, default_value_t = input::DEFAULT_SVG_TOLERANCE)]
    svg_tolerance: f64,
    /// Reverse every segment (for inputs whose domain winds −1).
    #[arg(long)]
    flip: bool,
}

#[derive(Args, Clone)]
struct InputArgs {
    #[command(flatten)]
    source: SourceArgs,
    /// Grid cells as NXxNY (or N for N x N); default 256 unless --cell-size.
    #[arg(long, conflicts_with = "cell_size")]
    cells: Option<String>,
    /// Cell size "H" or "HX,HY" in input units.
    #[arg(long)]
    cell_size: Option<String>,
    /// Grid box "XMIN,YMIN,XMAX,YMAX" instead of the geometry's bounding box.
    #[arg(long)]
    bbox: Option<String>,
    /// Grow the box by this fraction of its extent on every side (Sculpt's bbox_expand).
    #[arg(long, default_value_t = 0.0)]
    bbox_expand: f64,
    /// Grid shift "DX,DY" in input units.
    #[arg(long)]
    offset: Option<String>,
    /// Exact fractions (the default).
    #[arg(long, conflicts_with = "samples")]
    exact: bool,
    /// Mean of K x K samples per cell instead of exact fractions (the note's method).
    #[arg(long)]
    samples: Option<usize>,
    /// Refuse grids of more cells than this.
    #[arg(long, default_value_t = vfmesh::DEFAULT_MAX_CELLS)]
    max_cells: usize,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("vfmesh: error: {err:#}");
            ExitCode::from(2)
        }
    }
}

/// Progress on stderr for stages that take more than a moment (hidden when not a terminal).
struct Progress(Option<ProgressBar>);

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

    fn clear(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }

    fn stage(&self, msg: &str) {
        if let Some(bar) = &self.0 {
            bar.set_message(msg.to_string());
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.clear();
    }
}

fn run(cli: &Cli) -> anyhow::Result<()> {
    let progress = Progress::new(cli.quiet);
    match &cli.command {
        Command::Demo { out, cells } => demo(out, *cells, &progress),
        Command::Inspect { source } => inspect(source, cli.json),
        Command::Fractions { input, output, svg } => {
            let run = pipeline(input, &progress)?;
            progress.stage("writing");
            write_fractions(&run, output)?;
            if let Some(svg) = svg {
                write_fraction_picture(&run, svg, "volume fractions")?;
            }
            if cli.json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(
                        &json!({"grid": run.grid_info(), "output": output})
                    )?
                );
            } else {
                let g = run.grid_info();
                println!(
                    "wrote {} ({} x {} cells, {})",
                    output.display(),
                    g.cells[0],
                    g.cells[1],
                    g.method
                );
            }
            Ok(())
        }
        Command::Persistence {
            input,
            output,
            svg,
            at,
        } => {
            let run = pipeline(input, &progress)?;
            let report = run.diagram_report();
            if let Some(path) = output {
                quadout::write_atomically(path, |w| {
                    serde_json::to_writer_pretty(&mut *w, &report)
                        .map_err(std::io::Error::other)?;
                    Ok(())
                })?;
            }
            if let Some(path) = svg {
                quadout::write_atomically(path, |w| {
                    w.write_all(vfmesh::report::diagram_svg(&run).as_bytes())?;
                    Ok(())
                })?;
            }
            if cli.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                print_diagram(&run, at);
            }
            Ok(())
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
        } => {
            mesh_format(output)?;
            let (b0b1, keep) = (
                betti.as_deref().map(parse_pair).transpose()?,
                keep.as_deref().map(parse_pair).transpose()?,
            );
            if threshold.is_none() && b0b1.is_none() {
                bail!("mesh needs --threshold T or --betti B0,B1");
            }
            let run = pipeline(input, &progress)?;
            progress.stage("meshing");
            let defects = quadout::DefectOptions {
                pinches: match pinches.as_str() {
                    "fill" => quadout::PinchResolution::Fill,
                    "split" => quadout::PinchResolution::Split,
                    _ => quadout::PinchResolution::Keep,
                },
                min_component_cells: *min_cells,
            };
            mesh(
                &run,
                *threshold,
                b0b1,
                keep,
                &defects,
                output,
                svg.as_deref(),
                cli.json,
            )
        }
        Command::Sweep {
            source,
            cell_sizes,
            offsets,
            threshold,
            samples,
            svg,
        } => sweep(
            source,
            cell_sizes,
            *offsets,
            *threshold,
            *samples,
            svg.as_deref(),
            cli.json,
            &progress,
        ),
    }
}

fn parse_pair(text: &str) -> anyhow::Result<(usize, usize)> {
    let (a, b) = text
        .split_once(',')
        .with_context(|| format!("{text:?}: expected B0,B1"))?;
    Ok((
        a.trim()
            .parse()
            .with_context(|| format!("{a:?} is not a count"))?,
        b.trim()
            .parse()
            .with_context(|| format!("{b:?} is not a count"))?,
    ))
}

fn parse_numbers<const N: usize>(text: &str, what: &str) -> anyhow::Result<[f64; N]> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("{what} {text:?}: not numbers"))?;
    let array: [f64; N] = values.try_into().map_err(|v: Vec<f64>| {
        anyhow::anyhow!("{what} {text:?}: expected {N} numbers, got {}", v.len())
    })?;
    if array.iter().any(|v| !v.is_finite()) {
        bail!("{what} {text:?}: numbers must be finite");
    }
    Ok(array)
}

fn parse_cells(text: &str) -> anyhow::Result<(usize, usize)> {
    let parse = |s: &str| -> anyhow::Result<usize> {
        let n: usize = s
            .trim()
            .parse()
            .with_context(|| format!("--cells: {s:?} is not a count"))?;
        if n == 0 {
            bail!("--cells: a grid needs at least one cell per axis");
        }
        Ok(n)
    };
    match text.split_once(['x', 'X']) {
        Some((a, b)) => Ok((parse(a)?, parse(b)?)),
        None => {
            let n = parse(text)?;
            Ok((n, n))
        }
    }
}

fn read_source(source: &SourceArgs) -> anyhow::Result<Input> {
    let format = match &source.format {
        Some(name) => Some(
            InputFormat::from_name(name)
                .with_context(|| format!("--format {name:?}: use txt, geojson, svg or npy"))?,
        ),
        None => None,
    };
    Ok(input::read_input(
        &source.input,
        format,
        source.svg_tolerance,
    )?)
}

fn pipeline(args: &InputArgs, progress: &Progress) -> anyhow::Result<Run> {
    progress.stage("reading input");
    let name = args.source.input.display().to_string();
    let p = match read_source(&args.source)? {
        Input::Fractions(vf) => Pipeline::from_fractions(vf),
        Input::Geometry(polylines) => {
            let spec = match (&args.cells, &args.cell_size) {
                (_, Some(h)) => {
                    let h: Vec<f64> = h
                        .split(',')
                        .map(|s| s.trim().parse())
                        .collect::<Result<_, _>>()
                        .with_context(|| format!("--cell-size {h:?}: not numbers"))?;
                    match h.as_slice() {
                        [h] => GridSpec::CellSize(DVec2::splat(*h)),
                        [hx, hy] => GridSpec::CellSize(DVec2::new(*hx, *hy)),
                        _ => bail!("--cell-size takes H or HX,HY"),
                    }
                }
                (Some(c), None) => {
                    let (nx, ny) = parse_cells(c)?;
                    if nx.saturating_mul(ny) > args.max_cells {
                        bail!(
                            "a grid of {nx} x {ny} cells exceeds the limit of {} cells (see --max-cells)",
                            args.max_cells
                        );
                    }
                    GridSpec::Cells { nx, ny }
                }
                (None, None) => GridSpec::Cells { nx: 256, ny: 256 },
            };
            let mut p = Pipeline::new(polylines, spec)
                .name(name.clone())
                .flip(args.source.flip)
                .bbox_expand(args.bbox_expand)
                .max_cells(args.max_cells);
            if let Some(k) = args.samples {
                p = p.method(vfgrid::Method::Sampled { k });
            }
            if let Some(offset) = &args.offset {
                let [dx, dy] = parse_numbers::<2>(offset, "--offset")?;
                p = p.offset(DVec2::new(dx, dy));
            }
            if let Some(b) = &args.bbox {
                let [x0, y0, x1, y1] = parse_numbers::<4>(b, "--bbox")?;
                p = p.bbox(Some(vfgrid::BBox::new(
                    DVec2::new(x0, y0),
                    DVec2::new(x1, y1),
                )));
            }
            p
        }
    };
    progress.stage("volume fractions and persistence");
    let run = p.run()?;
    if let Some(soup) = &run.soup {
        if input::orientation_verdict(soup) == input::Orientation::Negative && !args.source.flip {
            eprintln!(
                "vfmesh: warning: {name}: most of the domain winds -1 (reversed orientation?); try --flip"
            );
        }
    }
    Ok(run)
}

fn inspect(source: &SourceArgs, as_json: bool) -> anyhow::Result<()> {
    let polylines = match read_source(source)? {
        Input::Geometry(p) => p,
        Input::Fractions(_) => bail!(
            "{}: inspect describes geometry; this is a fraction grid",
            source.input.display()
        ),
    };
    let (soup, warnings) = vfmesh::winding::Soup::from_polylines(&polylines)?;
    let soup = if source.flip { soup.flipped() } else { soup };
    let s = soup.stats();
    let b = soup.bbox();
    let verdict = input::orientation_verdict(&soup);
    if as_json {
        let value = json!({
            "polylines": s.polylines, "closed_polylines": s.closed_polylines, "segments": s.segments,
            "zero_length_dropped": s.zero_length_dropped, "open_ends_before_weld": s.open_ends_before_weld,
            "open_ends": s.open_ends, "ends_welded": s.ends_welded, "weld_tolerance": s.weld_tolerance,
            "bbox": [b.min.x, b.min.y, b.max.x, b.max.y], "signed_area": s.signed_area,
            "orientation": verdict, "warnings": warnings.len(),
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    println!("{}", source.input.display());
    println!(
        "  polylines {} ({} closed), segments {}, zero-length dropped {}",
        s.polylines, s.closed_polylines, s.segments, s.zero_length_dropped
    );
    println!(
        "  open ends {} before welding, {} after (tolerance {:e}, {} ends moved)",
        s.open_ends_before_weld, s.open_ends, s.weld_tolerance, s.ends_welded
    );
    println!(
        "  bounding box [{}, {}] x [{}, {}]",
        b.min.x, b.max.x, b.min.y, b.max.y
    );
    println!("  signed area {:.6}", s.signed_area);
    println!(
        "  orientation: {}",
        match verdict {
            input::Orientation::Positive => "positive (domain winds +1)",
            input::Orientation::Negative => "NEGATIVE: most of the domain winds -1; use --flip",
            input::Orientation::Undetermined => "undetermined (no enclosed area)",
        }
    );
    Ok(())
}

fn write_fractions(run: &Run, output: &Path) -> anyhow::Result<()> {
    quadout::write_atomically(output, |w| {
        vfgrid::npy::write_npy(w, &run.fractions).map_err(std::io::Error::other)?;
        Ok(())
    })?;
    let sidecar = PathBuf::from(format!("{}.json", output.display()));
    quadout::write_atomically(&sidecar, |w| {
        w.write_all(vfgrid::npy::sidecar_json(&run.fractions).as_bytes())?;
        Ok(())
    })?;
    Ok(())
}

fn write_fraction_picture(run: &Run, path: &Path, title: &str) -> anyhow::Result<()> {
    let options = quadout::svg::SvgOptions {
        title: Some(title.into()),
        ..Default::default()
    };
    quadout::write_atomically(path, |w| {
        quadout::svg::write_fractions(w, &run.fractions, &run.polylines, &options)
    })?;
    Ok(())
}

fn write_cells_picture(
    run: &Run,
    mask: &bitvec::slice::BitSlice,
    path: &Path,
    title: &str,
) -> anyhow::Result<()> {
    let options = quadout::svg::SvgOptions {
        title: Some(title.into()),
        ..Default::default()
    };
    let grid = run.fractions.grid();
    quadout::write_atomically(path, |w| {
        quadout::svg::write_cells(
            w,
            grid,
            mask,
            Some(run.fractions.values()),
            None,
            &run.polylines,
            &options,
        )
    })?;
    Ok(())
}

fn mesh_format(output: &Path) -> anyhow::Result<quadout::Format> {
    let ext = output.extension().and_then(|e| e.to_str()).unwrap_or("");
    quadout::Format::from_extension(ext).with_context(|| {
        format!(
            "{}: unknown mesh format {ext:?} (use .vtu, .vtk, .msh, .inp, .obj or .exo)",
            output.display()
        )
    })
}

#[allow(clippy::too_many_arguments)]
fn mesh(
    run: &Run,
    threshold: Option<f64>,
    betti: Option<(usize, usize)>,
    keep: Option<(usize, usize)>,
    defects: &quadout::DefectOptions,
    output: &Path,
    svg: Option<&Path>,
    as_json: bool,
) -> anyhow::Result<()> {
    let format = mesh_format(output)?;
    let mut notes = Vec::new();
    let mut chosen = None;
    let t = match (threshold, betti) {
        (Some(t), _) => t,
        (None, Some((b0, b1))) => {
            let interval = run.interval_for_betti(b0, b1)?;
            let t = interval.representative_threshold();
            notes.push(format!(
                "chose threshold {t} from the widest range with b0 = {b0}, b1 = {b1}: ({}, {}]",
                interval.above.map_or("-inf".to_string(), |a| a.to_string()),
                interval.at_most
            ));
            chosen = Some(interval);
            t
        }
        (None, None) => bail!("mesh needs --threshold T or --betti B0,B1"),
    };
    if !t.is_finite() {
        bail!("threshold {t} is not a finite number");
    }
    let predicted = run.diagram.betti(t);
    let (mask, keep_report) = match keep {
        Some((b0, b1)) => {
            let (mask, report) = run.keep(b0, b1, t)?;
            (mask, Some(report))
        }
        None => (run.retained(t)?, None),
    };
    let grid = run.fractions.grid();
    let (mesh, defect_report) =
        quadout::build_mesh(grid, &mask, Some(run.fractions.values()), defects)?;
    if mesh.is_empty() {
        bail!("no cell has fraction >= {t}: the mesh would be empty");
    }
    quadout::write_atomically(output, |w| quadout::write_mesh(w, &mesh, format))?;
    if let Some(svg) = svg {
        write_cells_picture(run, &mask, svg, &format!("cells retained at {t}"))?;
    }
    let written = mesh.betti();
    let quality = quadout::quality(&mesh);
    if let Some((b0, b1)) = keep {
        if written != [b0, b1] {
            notes.push(format!(
                "could not reach b0 = {b0}, b1 = {b1} exactly: the mesh has {written:?}"
            ));
        }
    }
    if as_json {
        let value = json!({
            "output": output, "threshold": t, "threshold_convention": ">=", "chosen_interval": chosen,
            "predicted_betti": predicted, "mesh_betti": written, "keep": keep_report,
            "defects": defect_report, "quality": quality, "notes": notes,
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        for n in &notes {
            println!("{n}");
        }
        if let Some(k) = &keep_report {
            println!(
                "kept {} of {} components and {} of {} holes ({} cells removed, {} filled)",
                k.components[1],
                k.components[0],
                k.holes[1],
                k.holes[0],
                k.cells_removed,
                k.cells_filled
            );
        }
        println!(
            "wrote {}: {} nodes, {} elements; predicted b0 = {}, b1 = {} at fraction >= {t}; mesh has b0 = {}, b1 = {}",
            output.display(),
            mesh.num_nodes(),
            mesh.num_elements(),
            predicted[0],
            predicted[1],
            written[0],
            written[1]
        );
        println!("{}", defect_report.to_string().trim_end());
        println!("mesh quality:\n{quality}");
    }
    Ok(())
}

fn print_diagram(run: &Run, at: &[f64]) {
    let intervals = run.diagram.intervals();
    let h0 = intervals.iter().filter(|i| i.dim == 0).count();
    let h1 = intervals.len() - h0;
    println!(
        "persistence: {h0} components and {h1} holes with nonzero persistence ({} + {} zero-length pairs left out)",
        run.diagram.zero_persistence(0),
        run.diagram.zero_persistence(1)
    );
    let mut top: Vec<_> = intervals.iter().collect();
    let persistence =
        |i: &&vfmesh::dualcomplex::VfInterval| i.birth - i.death.unwrap_or(f64::NEG_INFINITY);
    top.sort_by(|a, b| persistence(b).total_cmp(&persistence(a)));
    println!("  most persistent (dim, born at fraction -> dies at fraction, birth cell):");
    for i in top.iter().take(8) {
        let death = i.death.map_or("never".to_string(), |d| format!("{d:.4}"));
        println!(
            "    H{} {:.4} -> {death}  cell {:?}",
            i.dim, i.birth, i.birth_cell
        );
    }
    for &t in at {
        let [b0, b1] = run.diagram.betti(t);
        println!("  fraction >= {t}: b0 = {b0}, b1 = {b1}");
    }
    let [b0, b1] = run.diagram.betti(run.lowest_fraction());
    println!("  all cells: b0 = {b0}, b1 = {b1}");
    let intervals = run.betti_intervals();
    let lowest = run.lowest_fraction();
    let mut widest = intervals.clone();
    widest.sort_by(|a, b| b.width(lowest).total_cmp(&a.width(lowest)));
    println!("  widest threshold ranges of constant (b0, b1):");
    for i in widest.iter().take(5) {
        println!(
            "    ({}, {}]  b0 = {}, b1 = {}",
            i.above.map_or("-inf".to_string(), |a| format!("{a:.4}")),
            format_args!("{:.4}", i.at_most),
            i.b0,
            i.b1
        );
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    source: &SourceArgs,
    cell_sizes: &[f64],
    offsets: usize,
    threshold: f64,
    samples: Option<usize>,
    svg: Option<&Path>,
    as_json: bool,
    progress: &Progress,
) -> anyhow::Result<()> {
    let polylines = match read_source(source)? {
        Input::Geometry(p) => p,
        Input::Fractions(_) => bail!(
            "{}: sweep needs geometry to lay grids over",
            source.input.display()
        ),
    };
    if cell_sizes.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
        bail!("--cell-sizes must be positive numbers");
    }
    let offsets = offsets.max(1);
    let mut rows = Vec::new();
    for &h in cell_sizes {
        let mut per_offset = Vec::new();
        for k in 0..offsets {
            progress.stage(&format!("cell size {h}, offset {k}/{offsets}"));
            let shift = h * k as f64 / offsets as f64;
            // The grid starts one cell before the geometry and moves right by the shift, so
            // every shift covers the whole geometry with a margin of at least one cell.
            let bbox = vfgrid::BBox::from_points(polylines.iter().flatten().copied());
            let padded = vfgrid::BBox::new(bbox.min - DVec2::splat(h), bbox.max + DVec2::splat(h));
            let mut p = Pipeline::new(polylines.clone(), GridSpec::CellSize(DVec2::splat(h)))
                .name(source.input.display().to_string())
                .flip(source.flip)
                .bbox(Some(padded))
                .offset(DVec2::splat(shift - h));
            if let Some(k) = samples {
                p = p.method(vfgrid::Method::Sampled { k });
            }
            let run = p.run()?;
            per_offset.push(run.diagram.betti(threshold));
        }
        rows.push(vfmesh::report::SweepRow::new(h, per_offset));
    }
    let non_monotone = vfmesh::report::non_monotone_under_refinement(&rows);
    if let Some(path) = svg {
        quadout::write_atomically(path, |w| {
            w.write_all(vfmesh::report::sweep_svg(&rows, threshold).as_bytes())?;
            Ok(())
        })?;
    }
    if as_json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &json!({"threshold": threshold, "rows": rows, "non_monotone_under_refinement": non_monotone})
            )?
        );
    } else {
        println!(
            "Betti numbers (b0, b1) at fraction >= {threshold}, grid shifted by k/{offsets} of a cell:"
        );
        for row in &rows {
            let (h, varies) = (row.cell_size, row.offset_dependent);
            let cells: Vec<String> = row
                .betti_by_offset
                .iter()
                .map(|x| format!("({}, {})", x[0], x[1]))
                .collect();
            println!(
                "  h = {h:<10} {}{}",
                cells.join(" "),
                if varies {
                    "   <- depends on the shift"
                } else {
                    ""
                }
            );
        }
        if non_monotone {
            println!("  non-monotone under refinement: the topology goes up and down as h shrinks");
        }
    }
    Ok(())
}

fn demo(out: &Path, cells: usize, progress: &Progress) -> anyhow::Result<()> {
    let start = Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    progress.stage("volume fractions and persistence");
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
    println!(
        "messy Chesapeake Bay: {} polylines, {} segments, {} open ends after welding ({} before)",
        stats.polylines, stats.segments, stats.open_ends, stats.open_ends_before_weld
    );
    println!(
        "grid {} x {} cells of {:.3} x {:.3} km, exact volume fractions",
        grid.nx(),
        grid.ny(),
        grid.cell_size().x,
        grid.cell_size().y
    );
    progress.stage("writing");
    write_fractions(&run, &out.join("fractions.npy"))?;
    write_fraction_picture(
        &run,
        &out.join("fractions.svg"),
        "Chesapeake Bay (messy): exact volume fractions",
    )?;
    quadout::write_atomically(out.join("diagram.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &run.diagram_report())
            .map_err(std::io::Error::other)?;
        Ok(())
    })?;
    quadout::write_atomically(out.join("diagram.svg"), |w| {
        w.write_all(vfmesh::report::diagram_svg(&run).as_bytes())?;
        Ok(())
    })?;
    print_diagram(&run, &[0.5, 0.15]);
    for name in ["mesh.vtu", "mesh.msh"] {
        mesh(
            &run,
            Some(0.5),
            None,
            None,
            &quadout::DefectOptions::default(),
            &out.join(name),
            None,
            false,
        )?;
    }
    let mask = run.retained(0.5)?;
    write_cells_picture(
        &run,
        &mask,
        &out.join("mesh_0.5.svg"),
        "cells with volume fraction >= 0.5",
    )?;
    progress.clear();
    println!(
        "wrote fractions.npy, fractions.svg, diagram.json, diagram.svg, mesh.vtu, mesh.msh, mesh_0.5.svg in {}/ ({:.2} s)",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
