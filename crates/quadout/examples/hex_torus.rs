//! Writes the hex mesh of a voxelised torus as VTU, with its volume fractions: the input of
//! `docs/render_hex.py`, which renders `docs/hex_torus.png`.
//!
//! `cargo run -p quadout --example hex_torus -- OUT.vtu [N]` (N voxels across, default 24).

use bitvec::prelude::*;
use glam::DVec3;
use quadout::{HexDefectOptions, NonManifoldResolution, VoxelGrid};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: hex_torus OUT.vtu [N]")?;
    let n: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(24);
    // A torus of radii 1 and 0.42 around the z axis, in [-1.5, 1.5]² × [-0.6, 0.6].
    let (big, small) = (1.0, 0.42);
    let cell = DVec3::splat(3.0 / n as f64);
    let nz = (1.2 / cell.z).ceil() as usize;
    let origin = DVec3::new(-1.5, -1.5, -0.5 * nz as f64 * cell.z);
    let grid = VoxelGrid::new(origin, cell, n, n, nz)?;
    // Volume fraction of each voxel, by 4³ samples.
    let s = 4;
    let mut fractions = vec![0.0; grid.len()];
    for (v, f) in fractions.iter_mut().enumerate() {
        let [i, j, k] = grid.voxel_coords(v);
        let lo = grid.node(i, j, k);
        let mut inside = 0;
        for a in 0..s * s * s {
            let t = DVec3::new((a % s) as f64, ((a / s) % s) as f64, (a / (s * s)) as f64);
            let p = lo + (t + 0.5) / s as f64 * cell;
            let q = (p.x.hypot(p.y) - big).hypot(p.z);
            inside += usize::from(q < small);
        }
        *f = inside as f64 / (s * s * s) as f64;
    }
    let mask: BitVec = fractions.iter().map(|&f| f >= 0.5).collect();
    let options = HexDefectOptions {
        nonmanifold: NonManifoldResolution::Fill,
        min_component_voxels: 8,
    };
    let (mesh, report) = quadout::build_hex_mesh(&grid, &mask, Some(&fractions), &options)?;
    println!("{report}");
    println!("betti {:?}", mesh.betti());
    println!("{}", quadout::hex_quality(&mesh));
    quadout::write_atomically(&out, |w| {
        quadout::vtu::write_hex(w, &mesh, quadout::vtu::Encoding::Appended)
    })?;
    Ok(())
}
