//! Project tasks, run as `cargo xtask TASK` from any directory (see matklad/cargo-xtask).

use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, bail};

mod bench_cli;
mod repro;

const HELP: &str = "\
cargo xtask TASK

tasks:
  bench [CRATE...]   criterion benchmarks of the named crates (default: all), release build;
                     medians land in target/criterion/ and on stdout
  bench peers        libigl winding numbers and shapely clipped areas side by side with
                     vfmesh on the same points and cells (needs: pip install libigl shapely)
  bench cli [--sizes 1024,4096[,16384]] [--repeat N] [--no-gudhi]
                     the commands as processes on fixed inputs, beside CubicalRipser, GUDHI
                     and meshio on the same arrays; target/bench-cli/results.json (needs:
                     pip install cripser gudhi meshio netCDF4; apt-get install time)
  ci                 what CI runs after its installs: fmt check, clippy -D warnings,
                     cargo test --workspace, repro-counterexamples --expect-fail 6.2
  repro-counterexamples [--out DIR] [--samples K] [--expect-fail IDS]
                     the note's figures 4-7 (section 4.2) measured on the real pipeline:
                     target/repro/REPORT.md, summary.json, SVGs; fails if a claim fails
  help               this text
";

fn main() -> std::process::ExitCode {
    match run_task() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            // One line, as the CLI prints errors: no backtrace, whatever RUST_BACKTRACE says.
            eprintln!("xtask: error: {}", format!("{err:#}").replace('\n', " "));
            std::process::ExitCode::FAILURE
        }
    }
}

fn run_task() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help") | Some("--help") | Some("-h") => {
            print!("{HELP}");
            Ok(())
        }
        Some("bench") => bench(&args[1..]),
        Some("ci") => ci(),
        Some("repro-counterexamples") => repro::run(&args[1..], &project_root()),
        Some(other) => bail!("unknown task `{other}` (`cargo xtask help` lists the tasks)"),
    }
}

const BENCHED: [&str; 6] = [
    "winding",
    "vfgrid",
    "phom",
    "dualcomplex",
    "quadout",
    "meshfit",
];

fn bench(crates: &[String]) -> anyhow::Result<()> {
    let chosen: Vec<&str> = if crates.is_empty() {
        BENCHED.to_vec()
    } else {
        crates.iter().map(String::as_str).collect()
    };
    if chosen == ["peers"] {
        return peers();
    }
    if chosen.first() == Some(&"cli") {
        return bench_cli::run(&crates[1..], &project_root());
    }
    for name in &chosen {
        if !BENCHED.contains(name) {
            bail!("no benchmarks for `{name}`; known: {}", BENCHED.join(", "));
        }
        run(cargo().args(["bench", "-p", name]))?;
    }
    Ok(())
}

/// libigl and shapely against vfmesh on `chesapeake_lite_clean` at 256²: the commands of
/// BENCHMARKS.md's side-by-side table.
fn peers() -> anyhow::Result<()> {
    let root = project_root();
    let soup = root.join("fixtures/real/chesapeake_lite_clean.txt");
    let out = root.join("target/peers");
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let (w, vf) = (out.join("winding.f64"), out.join("fractions.npy"));
    run(cargo()
        .args([
            "run",
            "--release",
            "-p",
            "winding",
            "--example",
            "points",
            "--",
        ])
        .arg(&soup)
        .arg("256")
        .arg(&w))?;
    run(cargo()
        .args([
            "run",
            "--release",
            "--",
            "fractions",
            "--quiet",
            "--cells",
            "256",
            "-o",
        ])
        .arg(&vf)
        .arg(&soup))?;
    run(Command::new("python3")
        .arg(root.join("xtask/peers/winding_peers.py"))
        .arg(&soup)
        .arg("256")
        .arg(&w)
        .arg(&vf))
}

fn ci() -> anyhow::Result<()> {
    run(cargo().args(["fmt", "--all", "--", "--check"]))?;
    run(cargo().args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]))?;
    run(cargo().args(["test", "--workspace"]))?;
    repro::run(&["--expect-fail".into(), "6.2".into()], &project_root())
}

fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(project_root());
    cmd
}

fn run(cmd: &mut Command) -> anyhow::Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {cmd:?}"))?;
    if !status.success() {
        bail!("{cmd:?} failed with {status}");
    }
    Ok(())
}

/// The workspace root, so tasks behave the same from any directory.
fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}
