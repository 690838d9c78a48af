//! Builds one filtered complex of a test grid, reduces it, and prints the wall time of each
//! step and the peak memory (VmHWM), for BENCHMARKS.md.
//!
//! ```text
//! cargo run --release -p dualcomplex --example reduce_memory -- \
//!     <note|tcubical|vdual|unionfind> <side> [random|smooth] [twist|standard] [veccol|bitcol]
//! ```

use std::time::Instant;

use dualcomplex::{Construction, Filtration, Ordinals};
use phom::column::{BitColumn, VecColumn};
use phom::{Algorithm, Diagram};

#[path = "../benches/support/fields.rs"]
mod fields;
use fields::field;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, default: &'static str| args.get(k).map(String::as_str).unwrap_or(default);
    let side: usize = arg(1, "512").parse()?;
    let field_kind = arg(2, "smooth");
    let f = field(field_kind, side)?;
    let cells = (side * side) as f64;
    let t0 = Instant::now();
    if arg(0, "note") == "unionfind" {
        let d = dualcomplex::persistence_of(side, side, &f)?;
        let secs = t0.elapsed().as_secs_f64();
        report(
            &format!("unionfind {field_kind} {side}"),
            secs,
            0.0,
            d.intervals().len(),
            cells,
        );
        return Ok(());
    }
    let c = match arg(0, "note") {
        "note" => Construction::Note,
        "tcubical" => Construction::T,
        "vdual" => Construction::V,
        other => return Err(format!("unknown construction {other:?}").into()),
    };
    let alg = match arg(3, "twist") {
        "twist" => Algorithm::Twist,
        "standard" => Algorithm::Standard,
        other => return Err(format!("unknown algorithm {other:?}").into()),
    };
    let ord = Ordinals::new(side, side, &f)?;
    let fil = Filtration::new(&ord, c)?;
    let build = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let m = fil.matrix();
    let pairing = match arg(4, "veccol") {
        "veccol" => alg.run::<VecColumn>(m),
        "bitcol" => alg.run::<BitColumn>(m),
        other => return Err(format!("unknown column {other:?}").into()),
    };
    let reduce = t1.elapsed().as_secs_f64();
    let d = Diagram::from_pairing(m, &pairing);
    println!("{} columns, {} entries", m.len(), m.nnz());
    report(
        &format!(
            "{} {field_kind} {side} {} {}",
            c.name(),
            alg.name(),
            arg(4, "veccol")
        ),
        reduce,
        build,
        d.intervals().len(),
        cells,
    );
    Ok(())
}

fn report(what: &str, secs: f64, build: f64, intervals: usize, cells: f64) {
    let peak = peak_kib();
    println!(
        "{what}: reduce {secs:.3} s (build {build:.3} s), {intervals} intervals, \
         peak RSS {:.1} MiB = {:.1} bytes/cell",
        peak as f64 / 1024.0,
        peak as f64 * 1024.0 / cells
    );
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
