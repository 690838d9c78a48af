//! Exact volume fractions of a segment-soup text file (one polyline per line, `x0 y0 x1 y1 …`)
//! on an `N × N` grid over its bounding box, with timing.
//!
//! `cargo run --release -p vfgrid --example fractions -- fixtures/real/chesapeake_messy.txt 1024`

use std::time::Instant;

use vfgrid::{Grid, Method, VolumeFractions};
use winding::Soup;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: fractions FILE [N] [exact|K]")?;
    let n: usize = args.next().as_deref().unwrap_or("256").parse()?;
    let method = match args.next().as_deref() {
        None | Some("exact") => Method::Exact,
        Some(k) => Method::Sampled { k: k.parse()? },
    };
    let text = std::fs::read_to_string(&path)?;
    let lines = winding::text::parse_polylines(&text).map_err(|e| format!("{path}: {e}"))?;
    let (soup, _) = Soup::from_polylines(&lines)?;
    let grid = Grid::new(soup.bbox(), n, n)?;
    let start = Instant::now();
    let vf = VolumeFractions::compute(&soup, &grid, method)?;
    let seconds = start.elapsed().as_secs_f64();
    let inside = vf.values().iter().filter(|&&v| v >= 0.5).count();
    println!(
        "{n}x{n} cells, {} segments, {} open ends: {seconds:.3} s, {inside} cells >= 0.5",
        soup.stats().segments,
        soup.stats().open_ends
    );
    Ok(())
}
