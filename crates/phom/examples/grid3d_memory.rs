//! Runs the 3D fast path once on an array read from a raw file (little-endian `f64`, index
//! `(k * ny + j) * nx + i`, a cube of side `n`) and prints wall time, CPU time, peak memory
//! and the reduction's counters, for BENCHMARKS.md.
//!
//! ```text
//! cargo run --release -p phom --example grid3d_memory -- <field.f64> <n> [sub|super] [pairs.txt]
//! ```
//!
//! The default is superlevel (volume-fraction semantics; the peers get `1 − f` or `−f`).
//! With a fourth argument, writes `dim birth death` per interval there (the values in the
//! sublevel convention of the diagram), to compare with a peer's output.

use std::io::Write;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or("usage: grid3d_memory <field.f64> <n> [sub|super]")?;
    let n: usize = args.get(1).ok_or("missing n")?.parse()?;
    let dir = match args.get(2).map(String::as_str) {
        Some("sub") => phom::grid2d::Direction::Sublevel,
        _ => phom::grid2d::Direction::Superlevel,
    };
    let bytes = std::fs::read(path)?;
    if bytes.len() != n * n * n * 8 {
        return Err(format!("{path}: {} bytes, expected {}", bytes.len(), n * n * n * 8).into());
    }
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    drop(bytes);
    let before = peak_kib();
    let cpu0 = cpu_secs();
    let start = Instant::now();
    let (d, stats) = phom::grid3d::persistence_stats([n, n, n], &values, dir)?;
    let secs = start.elapsed().as_secs_f64();
    let cpu = cpu_secs() - cpu0;
    let peak = peak_kib();
    let voxels = (n * n * n) as f64;
    println!(
        "grid3d {n}^3: {secs:.2} s wall, {cpu:.2} s CPU, intervals [{}, {}, {}], zero [{}, {}, {}], \
         peak RSS {:.0} MiB = {:.1} bytes/voxel (input alone {:.0} MiB before the run)",
        d.in_dim(0).count(),
        d.in_dim(1).count(),
        d.in_dim(2).count(),
        d.zero_persistence(0),
        d.zero_persistence(1),
        d.zero_persistence(2),
        peak as f64 / 1024.0,
        peak as f64 * 1024.0 / voxels,
        before as f64 / 1024.0,
    );
    let mut last = 0.0;
    for (phase, at) in &stats.seconds {
        println!("  {phase:<32} {:6.2} s", at - last);
        last = *at;
    }
    println!(
        "  positive edges {}, apparent {}, columns {}, additions parallel {:?} serial {:?} \
         (all, stored), stored entries {}",
        stats.positive,
        stats.apparent,
        stats.columns,
        stats.parallel_additions,
        stats.serial_additions,
        stats.stored
    );
    if let Some(out) = args.get(3) {
        let mut w = std::io::BufWriter::new(std::fs::File::create(out)?);
        for iv in d.intervals() {
            let death = iv.death().map_or("inf".to_string(), |x| format!("{x:?}"));
            writeln!(w, "{} {:?} {}", iv.dim(), iv.birth(), death)?;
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

/// User + system CPU time of this process so far, from /proc/self/stat (1/100 s ticks).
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
