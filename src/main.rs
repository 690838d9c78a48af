//! The `vfmesh` command line: geometry in, volume fractions, persistence and meshes out.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, Parser, Subcommand};
use glam::DVec2;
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
    /// Computes volume fractions and writes them as .npy (+ .npy.json sidecar).
    Fractions {
        #[command(flatten)]
        input: InputArgs,
        /// Output .npy file.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Prints the persistence diagram and Betti numbers at thresholds.
    Persistence {
        #[command(flatten)]
        input: InputArgs,
        /// Thresholds at which to report Betti numbers.
        #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.15])]
        at: Vec<f64>,
    },
    /// Writes the quad mesh of the cells with fraction >= threshold.
    Mesh {
        #[command(flatten)]
        input: InputArgs,
        /// Retain cells with fraction >= this.
        #[arg(long, default_value_t = 0.5)]
        threshold: f64,
        /// Output mesh: .vtu, .vtk, .msh, .inp, .obj or .exo.
        #[arg(short, long)]
        output: PathBuf,
    },
}

#[derive(Args)]
struct InputArgs {
    /// Segment-soup text file (one polyline per line: x0 y0 x1 y1 ...).
    input: PathBuf,
    /// Grid cells as NXxNY (or N for N x N).
    #[arg(long, default_value = "256")]
    cells: String,
    /// Mean of K x K samples per cell instead of exact fractions.
    #[arg(long)]
    samples: Option<usize>,
    /// Grid shift "DX,DY" in input units.
    #[arg(long)]
    offset: Option<String>,
    /// Reverse every segment.
    #[arg(long)]
    flip: bool,
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("vfmesh: error: {err:#}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Demo { out, cells } => demo(&out, cells),
        Command::Fractions { input, output } => {
            let run = pipeline(&input)?;
            write_fractions(&run, &output)?;
            println!("wrote {}", output.display());
            Ok(())
        }
        Command::Persistence { input, at } => {
            let run = pipeline(&input)?;
            print_diagram(&run, &at);
            Ok(())
        }
        Command::Mesh {
            input,
            threshold,
            output,
        } => {
            mesh_format(&output)?;
            let run = pipeline(&input)?;
            write_mesh(&run, threshold, &output)
        }
    }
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

/// Grids above this many cells are refused before any allocation.
const MAX_CELLS: usize = 1 << 28;

fn pipeline(args: &InputArgs) -> anyhow::Result<Run> {
    let (nx, ny) = parse_cells(&args.cells)?;
    if nx.saturating_mul(ny) > MAX_CELLS {
        bail!("a grid of {nx} x {ny} cells exceeds the limit of {MAX_CELLS} cells");
    }
    let polylines = vfmesh::read_soup_text(&args.input)?;
    let mut p = Pipeline::new(polylines, GridSpec::Cells { nx, ny })
        .name(args.input.display().to_string())
        .flip(args.flip);
    if let Some(k) = args.samples {
        p = p.method(vfgrid::Method::Sampled { k });
    }
    if let Some(offset) = &args.offset {
        let (a, b) = offset.split_once(',').context("--offset takes DX,DY")?;
        p = p.offset(DVec2::new(a.trim().parse()?, b.trim().parse()?));
    }
    Ok(p.run()?)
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

fn mesh_format(output: &Path) -> anyhow::Result<quadout::Format> {
    let ext = output.extension().and_then(|e| e.to_str()).unwrap_or("");
    quadout::Format::from_extension(ext).with_context(|| {
        format!(
            "{}: unknown mesh format {ext:?} (use .vtu, .vtk, .msh, .inp, .obj or .exo)",
            output.display()
        )
    })
}

fn write_mesh(run: &Run, threshold: f64, output: &Path) -> anyhow::Result<()> {
    let format = mesh_format(output)?;
    let mesh = run.mesh_at(threshold)?;
    quadout::write_atomically(output, |w| quadout::write_mesh(w, &mesh, format))?;
    let q = quadout::quality(&mesh);
    println!(
        "wrote {} ({} nodes, {} elements, min scaled Jacobian {:.3})",
        output.display(),
        mesh.num_nodes(),
        mesh.num_elements(),
        q.min_scaled_jacobian.unwrap_or(f64::NAN)
    );
    Ok(())
}

fn print_diagram(run: &Run, at: &[f64]) {
    let intervals = run.diagram.intervals();
    let h0 = intervals.iter().filter(|i| i.dim == 0).count();
    let h1 = intervals.len() - h0;
    println!("persistence: {h0} components and {h1} holes with nonzero persistence");
    let mut top: Vec<_> = intervals.iter().collect();
    top.sort_by(|a, b| {
        let pa = a.birth - a.death.unwrap_or(f64::NEG_INFINITY);
        let pb = b.birth - b.death.unwrap_or(f64::NEG_INFINITY);
        pb.total_cmp(&pa)
    });
    println!("  most persistent (dim, born at fraction, dies at fraction, birth cell):");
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
    let min = run
        .fractions
        .values()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let [b0, b1] = run.diagram.betti(min);
    println!("  all cells: b0 = {b0}, b1 = {b1}");
}

fn demo(out: &Path, cells: usize) -> anyhow::Result<()> {
    let start = Instant::now();
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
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
    let stats = run.soup.stats();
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
    let npy = out.join("fractions.npy");
    write_fractions(&run, &npy)?;
    let picture = out.join("fractions.svg");
    let options = quadout::svg::SvgOptions {
        title: Some("Chesapeake Bay (messy): exact volume fractions".into()),
        ..Default::default()
    };
    quadout::write_atomically(&picture, |w| {
        quadout::svg::write_fractions(w, &run.fractions, &run.polylines, &options)
    })?;
    print_diagram(&run, &[0.5, 0.15]);
    write_mesh(&run, 0.5, &out.join("mesh.vtu"))?;
    write_mesh(&run, 0.5, &out.join("mesh.msh"))?;
    let mask = run.retained(0.5)?;
    let cells_picture = out.join("mesh_0.5.svg");
    let options = quadout::svg::SvgOptions {
        title: Some("cells with volume fraction >= 0.5".into()),
        ..Default::default()
    };
    quadout::write_atomically(&cells_picture, |w| {
        quadout::svg::write_cells(
            w,
            grid,
            &mask,
            Some(run.fractions.values()),
            None,
            &run.polylines,
            &options,
        )
    })?;
    println!(
        "wrote {}, {}, {} in {}/ ({:.2} s)",
        npy.file_name().unwrap_or_default().to_string_lossy(),
        picture.file_name().unwrap_or_default().to_string_lossy(),
        cells_picture
            .file_name()
            .unwrap_or_default()
            .to_string_lossy(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
