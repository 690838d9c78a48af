//! Writes a fully retained `N × N` grid to files and prints, per format, wall time, MB
//! written, MB/s and the process's peak RSS so far (VmHWM).
//!
//! ```text
//! cargo run --release -p quadout --example bench_write -- 4096 /tmp/out [vtu,exodus,...] [nosync]
//! ```
//! Formats: `vtu`, `vtu_base64`, `exodus`, `vtk`, `vtk_ascii`, `msh`, `inp`, `obj`, and
//! `svg` (a picture of a disc-shaped fraction field on the same grid, with its mask)
//! (default `vtu,exodus`). Extraction is timed separately. Files are written with
//! `write_atomically` (temporary file, fsync, rename); with `nosync` through a plain
//! `BufWriter<File>` instead, as meshio writes, for a like-for-like comparison.

use std::time::Instant;

use bitvec::prelude::*;
use glam::DVec2;
use quadout::{PinchMode, QuadMesh, exodus, vtk, vtu};
use vfgrid::{BBox, Grid};

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(1024), |s| s.parse())?;
    let dir = std::path::PathBuf::from(args.get(2).map_or("/tmp", String::as_str));
    let formats = args.get(3).map_or("vtu,exodus", String::as_str);
    let nosync = args.get(4).is_some_and(|a| a == "nosync");
    std::fs::create_dir_all(&dir)?;

    let t = Instant::now();
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::ONE), n, n)?;
    let mesh = QuadMesh::extract(&grid, &bitvec![1; n * n], PinchMode::Keep)?;
    println!(
        "extract n={n} nodes={} quads={} time={:.3}s peak_rss={:.0}MB",
        mesh.num_nodes(),
        mesh.num_elements(),
        t.elapsed().as_secs_f64(),
        peak_rss_mb()
    );
    for f in formats.split(',') {
        let ext = match f {
            "vtu" | "vtu_base64" => "vtu",
            "exodus" => "exo",
            "vtk" | "vtk_ascii" => "vtk",
            other => other,
        };
        let path = dir.join(format!("bench_{n}_{f}.{ext}"));
        let t = Instant::now();
        let write = |w: &mut dyn std::io::Write| match f {
            "vtu" => vtu::write(w, &mesh, vtu::Encoding::Appended),
            "vtu_base64" => vtu::write(w, &mesh, vtu::Encoding::Base64),
            "exodus" => exodus::write(w, &mesh, &exodus::Options::default()),
            "vtk" => vtk::write(w, &mesh, vtk::Encoding::Binary),
            "vtk_ascii" => vtk::write(w, &mesh, vtk::Encoding::Ascii),
            "msh" => quadout::msh::write(w, &mesh),
            "inp" => quadout::abaqus::write(w, &mesh, &Default::default()),
            "obj" => quadout::obj::write(w, &mesh),
            "svg" => {
                let centre = DVec2::splat(0.5);
                let values: Vec<f64> = (0..n * n)
                    .map(|c| {
                        let (i, j) = grid.cell_coords(c);
                        let r = grid.cell_center(i, j).distance(centre);
                        ((0.4 - r) * n as f64 / 8.0 + 0.5).clamp(0.0, 1.0)
                    })
                    .collect();
                let mask: BitVec = values.iter().map(|&v| v >= 0.5).collect();
                let circle: Vec<DVec2> = (0..=256)
                    .map(|k| {
                        centre + 0.4 * DVec2::from_angle(k as f64 / 256.0 * std::f64::consts::TAU)
                    })
                    .collect();
                quadout::svg::write_cells(
                    w,
                    &grid,
                    &mask,
                    Some(&values),
                    None,
                    &[circle],
                    &quadout::svg::SvgOptions::default(),
                )
            }
            _ => Err(std::io::Error::other(format!("unknown format {f}")).into()),
        };
        if nosync {
            let mut w = std::io::BufWriter::new(std::fs::File::create(&path)?);
            write(&mut w)?;
            std::io::Write::flush(&mut w)?;
        } else {
            quadout::write_atomically(&path, write)?;
        }
        let secs = t.elapsed().as_secs_f64();
        let mb = std::fs::metadata(&path)?.len() as f64 / 1e6;
        println!(
            "write {f}{} n={n} time={secs:.3}s size={mb:.1}MB rate={:.0}MB/s peak_rss={:.0}MB",
            if nosync { " (nosync)" } else { "" },
            mb / secs,
            peak_rss_mb()
        );
    }
    Ok(())
}
