//! Direct against fast winding-number evaluation on the messy Chesapeake fixture.
//!
//! `cargo xtask bench winding` (or `cargo bench -p winding`). `VFMESH_BENCH_N` sets the grid
//! of query points (default 1024, so 1024² points).
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use winding::{Soup, SoupOptions, Weld};

fn load(name: &str) -> Soup {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(name);
    let text = std::fs::read_to_string(path).expect("fixture present");
    let lines = winding::text::parse_polylines(&text).expect("a valid fixture");
    Soup::from_polylines(&lines).expect("valid fixture").0
}

fn points(soup: &Soup, n: usize) -> Vec<DVec2> {
    let b = soup.bbox();
    let h = b.size() / n as f64;
    (0..n * n)
        .map(|k| b.min + DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * h)
        .collect()
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("VFMESH_BENCH_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1024);
    let soup = load("chesapeake_messy.txt");
    let pts = points(&soup, n);
    let mut group = c.benchmark_group("winding");
    group.sample_size(10);
    group.bench_function(format!("fast/chesapeake_messy/{n}"), |b| {
        b.iter(|| black_box(soup.winding_numbers(&pts)))
    });
    // The direct sum is O(points × segments): time a 1/256 subset and scale in the report.
    let subset: Vec<DVec2> = pts.iter().step_by(256).copied().collect();
    group.bench_function(format!("direct/chesapeake_messy/{n}/every256th"), |b| {
        b.iter(|| {
            black_box(
                subset
                    .iter()
                    .map(|&p| soup.winding_number_direct(p))
                    .sum::<f64>(),
            )
        })
    });
    // 100k separate segments: 200k open ends, the chord tree's case.
    let mut state = 99u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let lines: Vec<Vec<DVec2>> = (0..100_000)
        .map(|_| {
            let a = DVec2::new(next() * 100.0, next() * 100.0);
            vec![a, a + DVec2::new(next() - 0.5, next() - 0.5)]
        })
        .collect();
    let scattered = Soup::from_polylines_with(&lines, &SoupOptions { weld: Weld::None })
        .expect("finite")
        .0;
    let few = points(&scattered, 64);
    group.bench_function("fast/scattered_100k/64", |b| {
        b.iter(|| black_box(scattered.winding_numbers(&few)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
