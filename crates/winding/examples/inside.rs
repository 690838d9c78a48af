//! Winding numbers of a broken square: inside is still inside.
//!
//! `cargo run -p winding --example inside`

use glam::DVec2;
use winding::Soup;

fn main() -> Result<(), winding::Error> {
    // A square drawn as two open pieces with a gap in the left edge, plus a stray duplicate.
    let pieces = vec![
        vec![
            DVec2::new(0.0, 0.3),
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
        ],
        vec![
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, 0.7),
        ],
        vec![DVec2::new(1.0, 0.2), DVec2::new(1.0, 0.8)],
    ];
    let (soup, warnings) = Soup::from_polylines(&pieces)?;
    for w in &warnings {
        println!("warning: {w}");
    }
    println!(
        "{} segments, {} open ends",
        soup.stats().segments,
        soup.stats().open_ends
    );
    for p in [
        DVec2::new(0.5, 0.5),
        DVec2::new(-0.2, 0.5),
        DVec2::new(1.5, 0.5),
        DVec2::new(0.05, 0.5),
    ] {
        println!(
            "w({:>5.2}, {:>4.2}) = {:.4}",
            p.x,
            p.y,
            soup.winding_number(p)
        );
    }
    Ok(())
}
