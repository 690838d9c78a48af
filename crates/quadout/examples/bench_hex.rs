//! Times each stage of the hex pipeline on an `N × N × N` blobby mask (a sum of sines
//! thresholded, with cavities, tunnels and non-manifold spots): defect resolution (keep,
//! fill, split), extraction, Betti numbers (labelling and mesh), quality, and writing VTU
//! and Exodus II into `io::sink()`.
//!
//! `cargo run --release -p quadout --example bench_hex -- [N]` (default 128).

use std::time::Instant;

use bitvec::prelude::*;
use glam::DVec3;
use quadout::{Format, HexDefectOptions, NonManifoldResolution, VoxelGrid};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(128);
    let grid = VoxelGrid::new(DVec3::ZERO, DVec3::splat(1.0 / n as f64), n, n, n)?;
    let fractions: Vec<f64> = (0..grid.len())
        .map(|v| {
            let [i, j, k] = grid.voxel_coords(v).map(|x| x as f64 * 12.0 / n as f64);
            let s = i.sin() * j.cos() + (0.7 * i + 1.3 * j - k).sin() * 0.6 + 0.3 * k.cos();
            (0.5 + 0.5 * s).clamp(0.0, 1.0)
        })
        .collect();
    let mask: BitVec = fractions.iter().map(|&f| f > 0.55).collect();
    println!("{n}³ voxels, {} retained", mask.count_ones());
    let time = |what: &str, t: Instant| println!("{what:>24}: {:8.3} s", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let betti = quadout::cell_betti3(&grid, &mask)?;
    time("cell_betti3", t);
    println!("{:>24}  {betti:?}", "");
    for nonmanifold in [
        NonManifoldResolution::Keep,
        NonManifoldResolution::Fill,
        NonManifoldResolution::Split,
    ] {
        let options = HexDefectOptions {
            nonmanifold,
            min_component_voxels: 8,
        };
        let t = Instant::now();
        let r = quadout::resolve_hex_defects(&grid, &mask, Some(&fractions), &options)?;
        time(&format!("resolve {nonmanifold:?}"), t);
        let t = Instant::now();
        let mesh = r.extract(&grid)?;
        time(&format!("extract {:?}", r.mode), t);
        println!(
            "{:>24}  {} nodes, {} hexes, {} boundary faces, {} filled",
            "",
            mesh.num_nodes(),
            mesh.num_elements(),
            mesh.boundary_faces().len(),
            r.report.filled.len() + r.report.split_fallback.len()
        );
        let t = Instant::now();
        let b = mesh.betti();
        time("HexMesh::betti", t);
        println!("{:>24}  {b:?}", "");
        let t = Instant::now();
        let q = quadout::hex_quality(&mesh);
        time("hex_quality", t);
        assert_eq!(q.non_positive_jacobians, 0);
        for format in [Format::Vtu, Format::Exodus] {
            let t = Instant::now();
            quadout::write_hex_mesh(std::io::sink(), &mesh, format)?;
            time(&format!("write {format:?}"), t);
        }
    }
    Ok(())
}
