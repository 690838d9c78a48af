//! Exact and sampled volume fractions of the messy Chesapeake fixture.
//!
//! `cargo xtask bench vfgrid` (or `cargo bench -p vfgrid`). `VFMESH_BENCH_SIZES` lists grid
//! sizes (default `1024,4096`).
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use vfgrid::{Grid, Method, VolumeFractions};
use winding::Soup;

fn load(name: &str) -> Soup {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(name);
    let text = std::fs::read_to_string(path).expect("fixture present");
    let lines = winding::text::parse_polylines(&text).expect("a valid fixture");
    Soup::from_polylines(&lines).expect("valid fixture").0
}

fn bench(c: &mut Criterion) {
    let sizes: Vec<usize> = std::env::var("VFMESH_BENCH_SIZES")
        .unwrap_or_else(|_| "1024,4096".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let mut group = c.benchmark_group("vfgrid");
    group.sample_size(10);
    for name in ["chesapeake_messy", "chesapeake_clean"] {
        let soup = load(&format!("{name}.txt"));
        for &n in &sizes {
            let grid = Grid::new(soup.bbox(), n, n).expect("valid grid");
            group.bench_function(format!("exact/{name}/{n}"), |b| {
                b.iter(|| black_box(VolumeFractions::compute(&soup, &grid, Method::Exact)))
            });
        }
    }
    let soup = load("chesapeake_messy.txt");
    let grid = Grid::new(soup.bbox(), 1024, 1024).expect("valid grid");
    group.bench_function("sampled4/chesapeake_messy/1024", |b| {
        b.iter(|| {
            black_box(VolumeFractions::compute(
                &soup,
                &grid,
                Method::Sampled { k: 4 },
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
