//! Runs the union-find grid path once on one configuration and prints wall time, CPU time
//! and peak memory (VmHWM from /proc/self/status), for BENCHMARKS.md.
//!
//! ```text
//! cargo run --release -p phom --example grid2d_memory -- \
//!     <noisy|smooth|uniform|FILE.npy> [side] [tiled|reference|compare] [dump.f64]
//! ```
//!
//! `FILE.npy` is a 2D little-endian `f64` array in C order (as `numpy.save` writes it); its
//! shape gives the side. `reference` runs the untiled single-pass union-find instead of the
//! default tiled one; `compare` runs both and fails unless their diagrams are identical.
//! `GRID2D_TILE=side` sets the tile side (tuning); `GRID2D_DUMP=path` writes the finite
//! pairs as `dim birth death` lines. With a fourth argument, writes the field there
//! (little-endian `f64`, row-major) instead, for running a peer on the same input.

use std::time::Instant;

#[path = "../benches/support/fields.rs"]
mod fields;
use fields::{field, read_npy};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.first().map(String::as_str).unwrap_or("smooth");
    let (nx, ny, values) = if kind.ends_with(".npy") {
        read_npy(std::path::Path::new(kind))?
    } else {
        let side: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(1024);
        (side, side, field(kind, side)?)
    };
    let which = args.get(2).map(String::as_str).unwrap_or("tiled");
    if let Some(path) = args.get(3) {
        // Dump the field (little-endian f64, row-major) for a side-by-side peer run.
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(path, bytes)?;
        println!("wrote {nx}x{ny} {kind} field to {path}");
        return Ok(());
    }
    let before = peak_kib();
    let cpu0 = cpu_secs();
    let start = Instant::now();
    // Volume-fraction semantics: a larger value enters first (peers get `-values`).
    let dir = phom::grid2d::Direction::Superlevel;
    let d = match which {
        "reference" => phom::grid2d::persistence_reference(
            nx,
            ny,
            &values,
            dir,
            phom::grid2d::Connectivity::Corners,
        )?,
        "tiled" => match std::env::var("GRID2D_TILE") {
            // Tile side, for tuning.
            Ok(t) => {
                let t: usize = t.parse()?;
                let conn = phom::grid2d::Connectivity::Corners;
                phom::grid2d::persistence_tiled(nx, ny, &values, dir, conn, t, t)?
            }
            Err(_) => phom::grid2d::persistence_with(nx, ny, &values, dir)?,
        },
        "compare" => {
            // Both paths on the same input: the diagrams must be identical.
            let conn = phom::grid2d::Connectivity::Corners;
            let tiled = phom::grid2d::persistence_with(nx, ny, &values, dir)?;
            let reference = phom::grid2d::persistence_reference(nx, ny, &values, dir, conn)?;
            if tiled != reference {
                return Err("the tiled and reference diagrams differ".into());
            }
            println!("tiled == reference ({} intervals)", tiled.intervals().len());
            tiled
        }
        other => {
            return Err(format!("unknown path {other:?}: tiled, reference or compare").into());
        }
    };
    let secs = start.elapsed().as_secs_f64();
    let cpu = cpu_secs() - cpu0;
    let peak = peak_kib();
    let cells = (nx * ny) as f64;
    println!(
        "grid2d {which} {kind} {nx}x{ny}: {secs:.3} s wall, {cpu:.3} s CPU, \
         {} H0 + {} H1 intervals, {} + {} zero-persistence, peak RSS {:.1} MiB = {:.1} \
         bytes/cell (input alone {:.1} MiB before the run)",
        d.in_dim(0).count(),
        d.in_dim(1).count(),
        d.zero_persistence(0),
        d.zero_persistence(1),
        peak as f64 / 1024.0,
        peak as f64 * 1024.0 / cells,
        before as f64 / 1024.0,
    );
    if std::env::var_os("GRID2D_DUMP").is_some() {
        // Finite pairs as `dim birth death` lines, for comparing with a peer.
        use std::io::Write;
        let path = std::env::var("GRID2D_DUMP")?;
        let mut out = std::io::BufWriter::new(std::fs::File::create(&path)?);
        for iv in d.intervals() {
            if let Some(death) = iv.death() {
                writeln!(out, "{} {:e} {:e}", iv.dim(), iv.birth(), death)?;
            }
        }
    }
    Ok(())
}

fn peak_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// User + system CPU time of this process so far, from /proc/self/stat (clock ticks of
/// 1/100 s), so that runs on a shared machine can be compared.
fn cpu_secs() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let rest = &s[s.rfind(')')? + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
            Some(ticks / 100.0)
        })
        .unwrap_or(0.0)
}
