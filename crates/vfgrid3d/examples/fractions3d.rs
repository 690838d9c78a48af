//! Exact (or sampled) volume fractions of every solid fixture, or of the files given, on an
//! N³ grid over each soup's bounding box (5 % margin), timed; optionally writes `.npy`.
//!
//! `cargo run -p vfgrid3d --release --example fractions3d -- [--cells N] [--sampled K] [--out DIR] [--torus NU NV] [FILES...]`
//!
//! `--torus NU NV` adds a generated closed torus (radii 1 and 0.4) of `2·NU·NV` triangles:
//! `--torus 316 158` has 99 856. `--holes H` (before it) punches `H` holes of 3 × 3 quads
//! into the tori that follow: an open soup, with cone caps.
use std::path::PathBuf;
use std::time::Instant;

use glam::DVec3;
use vfgrid3d::{Grid3, Method, VolumeFractions3, npy};
use winding3d::{BBox3, Soup, io};

fn cpu_seconds() -> f64 {
    // utime + stime of this process, from /proc (Linux); 0 elsewhere.
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let f: Vec<&str> = s.rsplit(')').next()?.split_whitespace().collect();
            let t: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
            Some(t / 100.0)
        })
        .unwrap_or(0.0)
}

/// A torus (radii 1 and 0.4), `2·nu·nv` triangles, outward normals, with `holes` patches of
/// 3 × 3 quads left out (spread around it; the same as winding3d's `peers` example).
fn torus(nu: usize, nv: usize, holes: usize) -> Vec<[DVec3; 3]> {
    let removed = |i: usize, j: usize| {
        (0..holes).any(|h| {
            let (ci, cj) = (h * nu / holes.max(1), (h * 7 * nv / 13) % nv);
            (i + nu - ci) % nu < 3 && (j + nv - cj) % nv < 3
        })
    };
    let p = |i: usize, j: usize| {
        let a = (i % nu) as f64 * std::f64::consts::TAU / nu as f64;
        let b = (j % nv) as f64 * std::f64::consts::TAU / nv as f64;
        let r = 1.0 + 0.4 * b.cos();
        DVec3::new(r * a.cos(), r * a.sin(), 0.4 * b.sin())
    };
    let mut t = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            if removed(i, j) {
                continue;
            }
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    t
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut n = 256usize;
    let mut method = Method::Exact;
    let mut out: Option<PathBuf> = None;
    let mut files = Vec::new();
    let mut tori = Vec::new();
    let mut holes = 0usize;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--cells" => n = args.next().ok_or("--cells N")?.parse()?,
            "--sampled" => {
                method = Method::Sampled {
                    k: args.next().ok_or("--sampled K")?.parse()?,
                }
            }
            "--out" => out = Some(args.next().ok_or("--out DIR")?.into()),
            "--holes" => holes = args.next().ok_or("--holes H")?.parse()?,
            "--torus" => {
                let nu: usize = args.next().ok_or("--torus NU NV")?.parse()?;
                let nv: usize = args.next().ok_or("--torus NU NV")?.parse()?;
                tori.push((nu, nv, holes));
            }
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() && tori.is_empty() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/solid");
        for name in ["torus", "nested_spheres", "thin_plate", "trefoil"] {
            files.push(dir.join(format!("{name}.stl")));
            files.push(dir.join(format!("{name}_messy.stl")));
        }
        files.push(dir.join("torus.obj"));
    }
    let mut inputs: Vec<(PathBuf, Vec<[DVec3; 3]>)> = tori
        .iter()
        .map(|&(nu, nv, h)| {
            let name = format!("torus_{nu}x{nv}_{h}_holes");
            (PathBuf::from(name), torus(nu, nv, h))
        })
        .collect();
    for path in files {
        let bytes = std::fs::read(&path)?;
        let list = if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
        {
            io::read_obj(&String::from_utf8_lossy(&bytes))?
        } else {
            io::read_stl(&bytes)?
        };
        inputs.push((path, list.triangles));
    }
    for (path, triangles) in inputs {
        let (soup, _) = Soup::from_triangles(&triangles)?;
        let b = soup.bbox();
        let m = 0.05 * b.size();
        let grid = Grid3::new(BBox3::new(b.min - m, b.max + m), n, n, n)?;
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let vf = VolumeFractions3::compute(&soup, &grid, method)?;
        let (wall, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - c0);
        let total: f64 = vf.values().iter().sum::<f64>() * grid.cell_volume();
        let r = vf.out_of_range();
        println!(
            "{}: {} triangles, {} loops, {} cap triangles; {n}^3 {method}: {wall:.2} s wall, {cpu:.2} s CPU; volume {total:.6} (soup {:.6}); {} cells > 1, {} < 0",
            path.file_name().unwrap_or_default().to_string_lossy(),
            soup.len(),
            soup.report().loops.len(),
            soup.local_caps().len(),
            soup.report().signed_volume,
            r.above_one,
            r.below_zero
        );
        if let Some(dir) = &out {
            let stem = path
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .to_string();
            let file = dir.join(format!("{stem}.npy"));
            npy::write_npy(std::io::BufWriter::new(std::fs::File::create(&file)?), &vf)?;
            std::fs::write(dir.join(format!("{stem}.npy.json")), npy::sidecar_json(&vf))?;
        }
    }
    Ok(())
}
