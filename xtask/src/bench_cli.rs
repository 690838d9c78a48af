//! `cargo xtask bench cli`: the commands as users run them, timed as processes on fixed
//! inputs, side by side with the peers on the same arrays, in one run.
//!
//! For each size (`--sizes`, default 1024,4096; 16384 with `--sizes 1024,4096,16384`):
//! - `vfmesh persistence F.npy -q` on the noisy, smooth and uniform fields of
//!   `xtask/peers/cli_peers.py`, and `-o diagram.npy`, against CubicalRipser's
//!   `computePH_T(1 - f, maxdim=1)` and GUDHI's `CubicalComplex` (GUDHI up to 4096²,
//!   CubicalRipser up to 4096²: at 16384² it needs about 50 GB), whose pairs are compared
//!   with vfmesh's (identical or the run fails);
//! - `vfmesh fractions`, `vfmesh mesh --threshold 0.5 -o m.vtu` (fitted, with and without
//!   `--no-refine-boundary`, up to 4096²) and
//!   `mesh --stair` of the messy Chesapeake text; at 4096² `mesh --stair` to every format
//!   against meshio writing the same mesh;
//! - `vfmesh sweep` of the messy Chesapeake lite.
//!
//! With `--volumes 64,128,256` (sides of cubes; `--volumes-only` skips the planar runs):
//! - `vfmesh persistence F.npy -q` (and `-o diagram.npy`) on a noisy 3D field against
//!   CubicalRipser's `computePH_T(1 - f, maxdim=2)` up to 256³ (pairs compared) and GUDHI up to 128³;
//! - `vfmesh fractions torus.stl --cells N` and `vfmesh mesh torus.stl --cells N --betti
//!   1,1,0 -o m.exo` on the torus fixture, and up to 64³ `vfmesh fractions torus_messy.stl
//!   --cells N` on its messy version (an open surface, whose cap integrals cost minutes
//!   beyond: 4.5 at 256³ on the project's machine).
//!
//! vfmesh is timed whole (process start to exit, reading included) by GNU time, with its
//! peak RSS; peers are timed around the call alone, with their process's peak RSS. Runs
//! alternate vfmesh and peer; the median of `--repeat` runs (default 3; 1 at 16384²) is
//! reported. Results: a table on stdout, `target/bench-cli/results.json`, and fitted growth
//! exponents (time and memory against cells, least squares in log-log).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail, ensure};
use serde::Serialize;
use serde_json::Value;

/// One measurement.
#[derive(Clone, Debug, Serialize)]
struct Row {
    /// What ran, as a user would type it (paths shortened).
    what: String,
    /// `vfmesh`, or the peer's name.
    who: String,
    /// Cells per axis.
    side: usize,
    /// Axes: 2 for planar grids, 3 for volumes.
    dims: u32,
    /// Median wall seconds.
    seconds: f64,
    /// All runs' seconds.
    runs: Vec<f64>,
    /// Peak RSS, MB (median run).
    peak_mb: f64,
    /// Peak RSS per cell, bytes.
    bytes_per_cell: f64,
    /// For peers: vfmesh's median on the same input over the peer's (> 1: vfmesh is faster).
    #[serde(skip_serializing_if = "Option::is_none")]
    speedup: Option<f64>,
    /// For persistence peers: whether the diagrams are identical.
    #[serde(skip_serializing_if = "Option::is_none")]
    identical: Option<bool>,
}

struct Bench {
    root: PathBuf,
    dir: PathBuf,
    vfmesh: PathBuf,
    repeat: usize,
    rows: Vec<Row>,
    /// Axes of the inputs being measured (2, then 3 for `--volumes`).
    dims: u32,
}

const USAGE: &str = "cargo xtask bench cli [--sizes 1024,4096[,16384]] [--repeat N] [--no-gudhi] [--volumes 64,128,256[,512]] [--volumes-only]";

pub fn run(args: &[String], root: &Path) -> anyhow::Result<()> {
    let mut sizes = vec![1024usize, 4096];
    let mut repeat = 3;
    let mut gudhi = true;
    let mut volumes: Vec<usize> = Vec::new();
    let mut planar = true;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--sizes" => {
                sizes = it
                    .next()
                    .context(USAGE)?
                    .split(',')
                    .map(|s| s.trim().parse().context("--sizes takes counts"))
                    .collect::<anyhow::Result<_>>()?;
            }
            "--repeat" => repeat = it.next().context(USAGE)?.parse().context(USAGE)?,
            "--no-gudhi" => gudhi = false,
            "--volumes" => {
                volumes = it
                    .next()
                    .context(USAGE)?
                    .split(',')
                    .map(|s| s.trim().parse().context("--volumes takes counts"))
                    .collect::<anyhow::Result<_>>()?;
            }
            "--volumes-only" => planar = false,
            other => bail!("unknown option {other:?}; usage: {USAGE}"),
        }
    }
    ensure!(
        Command::new("/usr/bin/time").arg("true").output().is_ok(),
        "GNU time (/usr/bin/time) is needed for peak memory: apt-get install time"
    );
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(root)
        .args(["build", "--release", "--bin", "vfmesh"])
        .status()?;
    ensure!(status.success(), "cargo build --release failed");
    let dir = root.join("target/bench-cli");
    std::fs::create_dir_all(&dir)?;
    let mut b = Bench {
        root: root.to_path_buf(),
        vfmesh: root.join("target/release/vfmesh"),
        dir,
        repeat,
        rows: Vec::new(),
        dims: 2,
    };
    if !planar {
        b.volumes(&volumes, gudhi)?;
        return b.report(&sizes);
    }
    for &n in &sizes {
        let repeat = if n > 4096 { 1 } else { b.repeat };
        for kind in ["noisy", "smooth", "uniform"] {
            let field = b.field(kind, n)?;
            let f = field.display().to_string();
            let ours = b.dir.join(format!("{kind}{n}.diagram.npy"));
            let summary = b.time_vfmesh(
                &format!("persistence {kind}{n}.npy -q"),
                &["persistence", &f, "-q"],
                n,
                repeat,
            )?;
            b.time_vfmesh(
                &format!("persistence {kind}{n}.npy -q -o diagram.npy"),
                &["persistence", &f, "-q", "-o", &ours.display().to_string()],
                n,
                repeat,
            )?;
            if n <= 4096 {
                b.peer("cripser", &field, Some(&ours), n, summary, repeat)?;
            }
            if gudhi && n <= 4096 && kind != "uniform" {
                b.peer("gudhi", &field, Some(&ours), n, summary, 1)?;
            }
        }
        let messy = root
            .join("fixtures/real/chesapeake_messy.txt")
            .display()
            .to_string();
        let cells = n.to_string();
        let npy = b.dir.join("messy.npy").display().to_string();
        b.time_vfmesh(
            &format!("fractions chesapeake_messy.txt --cells {n} -o f.npy"),
            &["fractions", &messy, "--cells", &cells, "-o", &npy, "-q"],
            n,
            repeat,
        )?;
        let formats: &[&str] = if n == 4096 {
            &["vtu", "vtk", "msh", "inp", "obj", "exo"]
        } else {
            &["vtu"]
        };
        if n <= 4096 {
            // The default mesh, fitted to the geometry (issue 12: at most 3× the staircase),
            // and the same without the boundary refinement (one node per cell side).
            let out = b.dir.join(format!("fitted{n}.vtu")).display().to_string();
            for extra in [None, Some("--no-refine-boundary")] {
                let mut args = vec![
                    "mesh",
                    &messy,
                    "--cells",
                    &cells,
                    "--threshold",
                    "0.5",
                    "-o",
                    &out,
                    "-q",
                ];
                args.extend(extra);
                let flag = extra.map_or(String::new(), |f| format!(" {f}"));
                b.time_vfmesh(
                    &format!(
                        "mesh chesapeake_messy.txt --cells {n} --threshold 0.5{flag} -o m.vtu (fitted)"
                    ),
                    &args,
                    n,
                    repeat,
                )?;
            }
        }
        for ext in formats {
            let out = b.dir.join(format!("m{n}.{ext}")).display().to_string();
            let ours = b.time_vfmesh(
                &format!(
                    "mesh chesapeake_messy.txt --cells {n} --threshold 0.5 --stair -o m.{ext}"
                ),
                &[
                    "mesh",
                    &messy,
                    "--cells",
                    &cells,
                    "--threshold",
                    "0.5",
                    "--stair",
                    "-o",
                    &out,
                    "-q",
                ],
                n,
                repeat,
            )?;
            if n == 4096 {
                let vtu = b.dir.join(format!("m{n}.vtu"));
                b.meshio(&vtu, ext, n, ours)?;
            }
        }
    }
    let lite = root
        .join("fixtures/real/chesapeake_lite_messy.txt")
        .display()
        .to_string();
    b.time_vfmesh(
        "sweep chesapeake_lite_messy.txt --cell-sizes 4,2,1,0.5 --offsets 4",
        &[
            "sweep",
            &lite,
            "--cell-sizes",
            "4,2,1,0.5",
            "--offsets",
            "4",
            "-q",
        ],
        0,
        b.repeat,
    )?;
    b.volumes(&volumes, gudhi)?;
    b.report(&sizes)
}

/// Largest side at which the exact fractions of the messy (open) torus are timed.
const OPEN_SURFACE_LIMIT: usize = 64;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

impl Bench {
    /// The 3D measurements (see the module docs).
    fn volumes(&mut self, sides: &[usize], gudhi: bool) -> anyhow::Result<()> {
        self.dims = 3;
        let solid = |name: &str| {
            self.root
                .join("fixtures/solid")
                .join(name)
                .display()
                .to_string()
        };
        let (torus, torus_messy) = (solid("torus.stl"), solid("torus_messy.stl"));
        for &n in sides {
            let repeat = if n > 256 { 1 } else { self.repeat };
            let field = self.field("noisy3d", n)?;
            let f = field.display().to_string();
            let ours = self.dir.join(format!("noisy3d{n}.diagram.npy"));
            let summary = self.time_vfmesh(
                &format!("persistence noisy3d{n}.npy -q"),
                &["persistence", &f, "-q"],
                n,
                repeat,
            )?;
            self.time_vfmesh(
                &format!("persistence noisy3d{n}.npy -q -o diagram.npy"),
                &["persistence", &f, "-q", "-o", &ours.display().to_string()],
                n,
                repeat,
            )?;
            if n <= 256 {
                self.peer("cripser3", &field, Some(&ours), n, summary, repeat)?;
            }
            if gudhi && n <= 128 {
                self.peer("gudhi", &field, Some(&ours), n, summary, 1)?;
            }
            let cells = n.to_string();
            let npy = self.dir.join("torus3d.npy").display().to_string();
            self.time_vfmesh(
                &format!("fractions torus.stl --cells {n} -o f.npy"),
                &["fractions", &torus, "--cells", &cells, "-o", &npy, "-q"],
                n,
                repeat,
            )?;
            if n <= OPEN_SURFACE_LIMIT {
                self.time_vfmesh(
                    &format!("fractions torus_messy.stl --cells {n} -o f.npy"),
                    &[
                        "fractions",
                        &torus_messy,
                        "--cells",
                        &cells,
                        "-o",
                        &npy,
                        "-q",
                    ],
                    n,
                    repeat,
                )?;
            }
            let exo = self.dir.join(format!("torus{n}.exo")).display().to_string();
            self.time_vfmesh(
                &format!("mesh torus.stl --cells {n} --betti 1,1,0 -o m.exo"),
                &[
                    "mesh", &torus, "--cells", &cells, "--betti", "1,1,0", "-o", &exo, "-q",
                ],
                n,
                repeat,
            )?;
        }
        self.dims = 2;
        Ok(())
    }

    fn field(&self, kind: &str, n: usize) -> anyhow::Result<PathBuf> {
        let path = self.dir.join(format!("{kind}{n}.npy"));
        if !path.exists() {
            eprintln!("generating {}", path.display());
            let status = Command::new("python3")
                .arg(self.root.join("xtask/peers/cli_peers.py"))
                .args(["field", kind, &n.to_string()])
                .arg(&path)
                .status()
                .context("python3 with numpy is needed for the fields")?;
            ensure!(status.success(), "generating {kind} {n} failed");
        }
        Ok(path)
    }

    /// Times `vfmesh ARGS` `repeat` times with GNU time; returns the median seconds.
    fn time_vfmesh(
        &mut self,
        what: &str,
        args: &[&str],
        side: usize,
        repeat: usize,
    ) -> anyhow::Result<f64> {
        let mut runs = Vec::new();
        let mut peaks = Vec::new();
        for _ in 0..repeat {
            let out = Command::new("/usr/bin/time")
                .args(["-f", "BENCH %e %M"])
                .arg(&self.vfmesh)
                .args(args)
                .output()?;
            let stderr = String::from_utf8_lossy(&out.stderr);
            ensure!(out.status.success(), "vfmesh {what} failed: {stderr}");
            let line = stderr
                .lines()
                .find_map(|l| l.strip_prefix("BENCH "))
                .context("no timing from GNU time")?;
            let mut parts = line.split_whitespace();
            let secs: f64 = parts.next().context("seconds")?.parse()?;
            let kb: f64 = parts.next().context("rss")?.parse()?;
            runs.push(secs);
            peaks.push(kb / 1024.0);
        }
        let seconds = median(&mut runs.clone());
        let peak_mb = median(&mut peaks);
        eprintln!("vfmesh {what}: {seconds:.3} s, {peak_mb:.0} MB");
        self.push(Row {
            what: what.into(),
            who: "vfmesh".into(),
            side,
            dims: self.dims,
            seconds,
            runs,
            peak_mb,
            bytes_per_cell: per_cell(peak_mb, side, self.dims),
            speedup: None,
            identical: None,
        });
        Ok(seconds)
    }

    fn python(&self, args: &[&str]) -> anyhow::Result<Value> {
        let out = Command::new("python3")
            .arg(self.root.join("xtask/peers/cli_peers.py"))
            .args(args)
            .output()?;
        ensure!(
            out.status.success(),
            "peer {args:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text.lines().last().context("peer printed nothing")?;
        Ok(serde_json::from_str(line)?)
    }

    fn peer(
        &mut self,
        which: &str,
        field: &Path,
        ours: Option<&Path>,
        side: usize,
        ours_seconds: f64,
        repeat: usize,
    ) -> anyhow::Result<()> {
        let f = field.display().to_string();
        let mut args = vec![which, f.as_str()];
        let o = ours.map(|p| p.display().to_string());
        if let Some(o) = &o {
            args.push(o);
        }
        let mut runs = Vec::new();
        let mut last = Value::Null;
        for _ in 0..repeat {
            last = self.python(&args)?;
            runs.push(last["seconds"].as_f64().context("seconds")?);
        }
        let seconds = median(&mut runs.clone());
        let identical = last["identical"].as_bool();
        ensure!(
            identical != Some(false),
            "{which} disagrees with vfmesh on {}: {last}",
            field.display()
        );
        let peak_mb = last["peak_mb"].as_f64().unwrap_or(0.0);
        let name = last["peer"].as_str().unwrap_or(which).to_string();
        eprintln!(
            "{name} on {}: {seconds:.3} s, {peak_mb:.0} MB; identical: {identical:?}",
            field.file_name().unwrap_or_default().to_string_lossy()
        );
        self.push(Row {
            what: format!(
                "{name} on {}",
                field.file_name().unwrap_or_default().to_string_lossy()
            ),
            who: name,
            side,
            dims: self.dims,
            seconds,
            runs,
            peak_mb,
            bytes_per_cell: per_cell(peak_mb, side, self.dims),
            speedup: Some(seconds / ours_seconds),
            identical,
        });
        Ok(())
    }

    fn meshio(&mut self, vtu: &Path, ext: &str, side: usize, ours: f64) -> anyhow::Result<()> {
        let v = self.python(&["meshio", &vtu.display().to_string(), ext])?;
        let seconds = v["seconds"].as_f64().context("seconds")?;
        let peak_mb = v["peak_mb"].as_f64().unwrap_or(0.0);
        eprintln!("meshio write {ext}: {seconds:.3} s, {peak_mb:.0} MB");
        self.push(Row {
            what: format!("meshio write .{ext} of the same mesh"),
            who: "meshio".into(),
            side,
            dims: self.dims,
            seconds,
            runs: vec![seconds],
            peak_mb,
            bytes_per_cell: per_cell(peak_mb, side, self.dims),
            speedup: Some(seconds / ours),
            identical: None,
        });
        Ok(())
    }

    /// Pushes a row and saves every row so far to `results.partial.json`, so that a run
    /// that fails late (a full disk, a refused size) keeps what it measured.
    fn push(&mut self, row: Row) {
        self.rows.push(row);
        let path = self.dir.join("results.partial.json");
        if let Ok(text) = serde_json::to_string_pretty(&self.rows) {
            let _ = std::fs::write(path, text);
        }
    }

    fn report(&self, sizes: &[usize]) -> anyhow::Result<()> {
        println!("| what the user runs | side | median s | peak MB | B/cell | peer / vfmesh |");
        println!("|---|---|---|---|---|---|");
        for r in &self.rows {
            println!(
                "| {}{} | {} | {:.3} | {:.0} | {:.1} | {} |",
                r.what,
                match r.identical {
                    Some(true) => " (pairs identical)",
                    _ => "",
                },
                if r.dims == 3 {
                    format!("{}³", r.side)
                } else {
                    format!("{}²", r.side)
                },
                r.seconds,
                r.peak_mb,
                r.bytes_per_cell,
                r.speedup.map_or(String::new(), |s| format!("{s:.1}×"))
            );
        }
        // Growth: for each vfmesh command measured at several sizes, the least-squares slope
        // of log(time) and log(memory) against log(cells).
        let mut growth = Vec::new();
        let mut whats: Vec<String> = self
            .rows
            .iter()
            .filter(|r| r.who == "vfmesh" && r.side > 0)
            .map(|r| generic(&r.what, r.side))
            .collect();
        whats.sort();
        whats.dedup();
        println!("\n| command | cells | seconds | peak MB | time exponent | memory exponent |");
        println!("|---|---|---|---|---|---|");
        for w in &whats {
            let pts: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.who == "vfmesh" && r.side > 0 && generic(&r.what, r.side) == *w)
                .collect();
            if pts.len() < 2 {
                continue;
            }
            let fit = |f: &dyn Fn(&Row) -> f64| {
                slope(
                    &pts.iter()
                        .map(|r| (((r.side as f64).powi(r.dims as i32)).ln(), f(r).ln()))
                        .collect::<Vec<_>>(),
                )
            };
            let (te, me) = (fit(&|r| r.seconds), fit(&|r| r.peak_mb));
            println!(
                "| {w} | {} | {} | {} | {te:.2} | {me:.2} |",
                pts.iter()
                    .map(|r| format!("{}{}", r.side, if r.dims == 3 { "³" } else { "²" }))
                    .collect::<Vec<_>>()
                    .join(", "),
                pts.iter()
                    .map(|r| format!("{:.3}", r.seconds))
                    .collect::<Vec<_>>()
                    .join(", "),
                pts.iter()
                    .map(|r| format!("{:.0}", r.peak_mb))
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            growth.push(serde_json::json!({
                "command": w, "time_exponent": te, "memory_exponent": me,
            }));
        }
        let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        let results = serde_json::json!({
            "sizes": sizes,
            "machine": {
                "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
                "loadavg_at_end": load.trim(),
            },
            "rows": self.rows,
            "growth": growth,
        });
        let path = self.dir.join("results.json");
        std::fs::write(&path, serde_json::to_string_pretty(&results)?)?;
        println!("\nload average at the end: {}", load.trim());
        println!("wrote {}", path.display());
        Ok(())
    }
}

/// `what` with its size taken out, so that one command's rows at several sizes group.
fn generic(what: &str, side: usize) -> String {
    what.replace(&side.to_string(), "N")
}

fn per_cell(mb: f64, side: usize, dims: u32) -> f64 {
    if side == 0 {
        0.0
    } else {
        mb * 1024.0 * 1024.0 / (side as f64).powi(dims as i32)
    }
}

/// Least-squares slope of `y` against `x`.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    num / den
}
