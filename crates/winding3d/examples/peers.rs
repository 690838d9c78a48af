//! Fast exact winding numbers of a finely tessellated torus (closed, or with holes punched)
//! on an N³ lattice, timed, checked against the direct sum on a sample of the points, and
//! written out for `peers/igl_winding.py` (libigl on the same mesh and points).
//!
//! `cargo run -p winding3d --release --example peers -- [--nu 316] [--nv 158] [--holes 0]
//! [--lattice 64] [--direct 2000] [--out DIR]`
//!
//! `--nu 316 --nv 158` gives 99 856 triangles. `--holes H` removes `H` patches of 3 × 3
//! quads (an open soup: boundary loops, cone caps, the cap term). With `--out DIR` it writes
//! raw little-endian arrays: `V.f64` (vertices, 3 per row), `F.i64` (triangles), `Q.f64`
//! (points), `fast.f64` (our fast winding numbers at every point), `sample.i64` and
//! `direct.f64` (the sampled points' indices and our direct sums).
use std::path::PathBuf;
use std::time::Instant;

use glam::DVec3;
use winding3d::{Lattice, Soup};

fn torus(nu: usize, nv: usize, holes: usize) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let (big, small) = (1.0, 0.4);
    let mut v = Vec::with_capacity(nu * nv);
    for i in 0..nu {
        let a = i as f64 * std::f64::consts::TAU / nu as f64;
        for j in 0..nv {
            let b = j as f64 * std::f64::consts::TAU / nv as f64;
            let rr = big + small * b.cos();
            v.push(DVec3::new(rr * a.cos(), rr * a.sin(), small * b.sin()));
        }
    }
    let id = |i: usize, j: usize| (i % nu) * nv + (j % nv);
    let removed = |i: usize, j: usize| {
        (0..holes).any(|h| {
            // Patches spread around the torus, away from each other.
            let (ci, cj) = (h * nu / holes.max(1), (h * 7 * nv / 13) % nv);
            (i + nu - ci) % nu < 3 && (j + nv - cj) % nv < 3
        })
    };
    let mut f = Vec::with_capacity(2 * nu * nv);
    for i in 0..nu {
        for j in 0..nv {
            if removed(i, j) {
                continue;
            }
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            // Outward normals.
            f.push([a, b, c]);
            f.push([a, c, d]);
        }
    }
    (v, f)
}

fn write_f64(path: PathBuf, values: impl IntoIterator<Item = f64>) -> std::io::Result<()> {
    let bytes: Vec<u8> = values.into_iter().flat_map(f64::to_le_bytes).collect();
    std::fs::write(path, bytes)
}

fn write_i64(path: PathBuf, values: impl IntoIterator<Item = i64>) -> std::io::Result<()> {
    let bytes: Vec<u8> = values.into_iter().flat_map(i64::to_le_bytes).collect();
    std::fs::write(path, bytes)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut nu, mut nv, mut holes, mut n, mut direct_count) = (316, 158, 0, 64, 2000);
    let mut out: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--nu" => nu = value()?.parse()?,
            "--nv" => nv = value()?.parse()?,
            "--holes" => holes = value()?.parse()?,
            "--lattice" => n = value()?.parse()?,
            "--direct" => direct_count = value()?.parse()?,
            "--out" => out = Some(value()?.into()),
            _ => return Err(format!("unknown argument {a}").into()),
        }
    }
    let (verts, faces) = torus(nu, nv, holes);
    let tris: Vec<[DVec3; 3]> = faces
        .iter()
        .map(|f| [verts[f[0]], verts[f[1]], verts[f[2]]])
        .collect();
    let t0 = Instant::now();
    let (soup, _) = Soup::from_triangles(&tris)?;
    let build = t0.elapsed().as_secs_f64();
    let b = soup.bbox();
    let m = 0.05 * b.size();
    let (lo, hi) = (b.min - m, b.max + m);
    let lattice = Lattice {
        origin: lo,
        step: (hi - lo) / (n.max(2) - 1) as f64,
        n: [n, n, n],
    };
    let mut points = Vec::with_capacity(lattice.len());
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                points.push(lattice.point(i, j, k));
            }
        }
    }
    let t1 = Instant::now();
    let on_lattice = soup.winding_numbers_on_lattice(&lattice);
    let lattice_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let fast = soup.winding_numbers(&points);
    let points_s = t2.elapsed().as_secs_f64();
    // A deterministic sample for the direct sum (every point would take hours).
    let stride = (points.len() / direct_count.max(1)).max(1);
    let sample: Vec<usize> = (0..points.len())
        .step_by(stride)
        .take(direct_count)
        .collect();
    let t3 = Instant::now();
    let direct: Vec<f64> = sample
        .iter()
        .map(|&s| soup.winding_number_direct(points[s]))
        .collect();
    let direct_s = t3.elapsed().as_secs_f64();
    let err = |v: &[f64]| {
        sample
            .iter()
            .zip(&direct)
            .map(|(&s, d)| (v[s] - d).abs())
            .fold(0.0, f64::max)
    };
    let us = |s: f64, count: usize| 1e6 * s / count as f64;
    println!(
        "torus {nu}×{nv}, {holes} holes: {} triangles, {} loops, {} cap triangles; soup built in {build:.3} s",
        soup.len(),
        soup.report().loops.len(),
        soup.local_caps().len()
    );
    println!(
        "{n}³ = {} points, {} rayon threads",
        points.len(),
        rayon::current_num_threads()
    );
    println!(
        "ours fast, lattice API: {lattice_s:.3} s ({:.3} µs/point); max |fast − direct| on {} points: {:.2e}",
        us(lattice_s, points.len()),
        sample.len(),
        err(&on_lattice)
    );
    println!(
        "ours fast, point API:   {points_s:.3} s ({:.3} µs/point); max |fast − direct|: {:.2e}",
        us(points_s, points.len()),
        err(&fast)
    );
    println!(
        "ours direct (one thread): {direct_s:.3} s for {} points ({:.1} µs/point)",
        sample.len(),
        us(direct_s, sample.len())
    );
    if let Some(dir) = out {
        std::fs::create_dir_all(&dir)?;
        write_f64(dir.join("V.f64"), verts.iter().flat_map(|v| v.to_array()))?;
        write_i64(
            dir.join("F.i64"),
            faces.iter().flat_map(|f| f.map(|i| i as i64)),
        )?;
        write_f64(dir.join("Q.f64"), points.iter().flat_map(|p| p.to_array()))?;
        write_f64(dir.join("fast.f64"), fast.iter().copied())?;
        write_i64(dir.join("sample.i64"), sample.iter().map(|&s| s as i64))?;
        write_f64(dir.join("direct.f64"), direct.iter().copied())?;
        println!("wrote {}", dir.display());
    }
    Ok(())
}
