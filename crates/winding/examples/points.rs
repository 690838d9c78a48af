//! Winding numbers of a segment-soup text file at the centres of an `N × N` grid of points
//! over its bounding box, timed; optionally written as raw little-endian f64 for comparison.
//!
//! `cargo run --release -p winding --example points -- FILE N [OUT.f64]`

use std::time::Instant;

use glam::DVec2;
use winding::Soup;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: points FILE N [OUT.f64]")?;
    let n: usize = args.next().as_deref().unwrap_or("256").parse()?;
    let out = args.next();
    let text = std::fs::read_to_string(&path)?;
    let lines = winding::text::parse_polylines(&text).map_err(|e| format!("{path}: {e}"))?;
    let (soup, _) = Soup::from_polylines(&lines)?;
    let b = soup.bbox();
    let h = b.size() / n as f64;
    let points: Vec<DVec2> = (0..n * n)
        .map(|k| b.min + DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * h)
        .collect();
    let start = Instant::now();
    let w = soup.winding_numbers(&points);
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "{} points x {} segments: {seconds:.4} s",
        points.len(),
        soup.stats().segments
    );
    if let Some(out) = out {
        let bytes: Vec<u8> = w.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(out, bytes)?;
    }
    Ok(())
}
