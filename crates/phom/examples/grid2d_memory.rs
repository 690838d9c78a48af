//! Runs the union-find grid path once on one configuration and prints wall time and peak
//! memory (VmHWM from /proc/self/status), for BENCHMARKS.md.
//!
//! ```text
//! cargo run --release -p phom --example grid2d_memory -- <random|smooth> <side> [dump.f64]
//! ```
//!
//! With a third argument, writes the field there (little-endian `f64`, row-major) instead,
//! for running a peer on the same input.

use std::time::Instant;

#[path = "../benches/support/fields.rs"]
mod fields;
use fields::field;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.first().map(String::as_str).unwrap_or("smooth");
    let side: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(1024);
    let values = field(kind, side)?;
    if let Some(path) = args.get(2) {
        // Dump the field (little-endian f64, row-major) for a side-by-side peer run.
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(path, bytes)?;
        println!("wrote {side}x{side} {kind} field to {path}");
        return Ok(());
    }
    let before = peak_kib();
    let cpu0 = cpu_secs();
    let start = Instant::now();
    // Volume-fraction semantics: a larger value enters first (peers get `-values`).
    let d =
        phom::grid2d::persistence_with(side, side, &values, phom::grid2d::Direction::Superlevel)?;
    let secs = start.elapsed().as_secs_f64();
    let cpu = cpu_secs() - cpu0;
    let peak = peak_kib();
    let cells = (side * side) as f64;
    println!(
        "grid2d {kind} {side}x{side}: {secs:.3} s wall, {cpu:.3} s CPU, {} H0 + {} H1 intervals, \
         peak RSS {:.1} MiB = {:.1} bytes/cell (input alone {:.1} MiB before the run)",
        d.in_dim(0).count(),
        d.in_dim(1).count(),
        peak as f64 / 1024.0,
        peak as f64 * 1024.0 / cells,
        before as f64 / 1024.0,
    );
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
