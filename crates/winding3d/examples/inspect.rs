//! Reads an STL or OBJ file and prints what `Soup` found: the `inspect` report.
//!
//! `cargo run -p winding3d --release --example inspect -- part.stl`
use std::process::ExitCode;

use winding3d::{Soup, io};

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: inspect FILE.stl|FILE.obj");
        return ExitCode::from(2);
    };
    let read = std::fs::read(&path)
        .map_err(|e| e.to_string())
        .and_then(|bytes| {
            if path.to_ascii_lowercase().ends_with(".obj") {
                io::read_obj(&String::from_utf8_lossy(&bytes)).map_err(|e| e.to_string())
            } else {
                io::read_stl(&bytes).map_err(|e| e.to_string())
            }
        });
    let list = match read {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    let (soup, warnings) = match Soup::from_triangles(&list.triangles) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    let r = soup.report();
    println!(
        "{path}: {:?}, {} triangles ({} kept), {} vertices",
        list.format, r.triangles_in, r.triangles, r.vertices
    );
    println!(
        "orientation: {:?}, signed volume {:.6e}, area {:.6e}",
        r.orientation(),
        r.signed_volume,
        r.area
    );
    println!(
        "components: {}, non-manifold edges: {}",
        r.components, r.non_manifold_edges
    );
    println!(
        "boundary: {} edges in {} loops",
        r.boundary_edges,
        r.loops.len()
    );
    for (k, l) in r.loops.iter().enumerate().take(20) {
        println!("  loop {k}: {} edges, length {:.6e}", l.edges, l.length);
    }
    println!("flipped: {:?}", r.flipped);
    println!("duplicated: {:?}", r.duplicated);
    for w in &warnings {
        println!("warning: {w}");
    }
    ExitCode::SUCCESS
}
