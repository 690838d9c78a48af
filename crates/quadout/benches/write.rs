//! Writing a fully retained `N × N` grid as binary VTU and as Exodus II, into `io::sink()`
//! (encoding cost only; `examples/bench_write.rs` measures real files).
//!
//! `N` comes from `QUADOUT_BENCH_N` (default 1024: 1M quads; 4096 is the 16.8M-quad case).

use std::hint::black_box;

use bitvec::prelude::*;
use criterion::{Criterion, Throughput, criterion_main};
use glam::DVec2;
use quadout::{Format, PinchMode, QuadMesh};
use vfgrid::{BBox, Grid};

fn full_mesh(n: usize) -> QuadMesh {
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::ONE), n, n).expect("grid");
    QuadMesh::extract(&grid, &bitvec![1; n * n], PinchMode::Keep).expect("mesh")
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("QUADOUT_BENCH_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1024);
    let mesh = full_mesh(n);
    let mut group = c.benchmark_group("write");
    group.sample_size(10);
    group.throughput(Throughput::Elements(mesh.num_elements() as u64));
    group.bench_function(format!("extract/{n}"), |b| {
        b.iter(|| black_box(full_mesh(n)))
    });
    for (name, format) in [("vtu", Format::Vtu), ("exodus", Format::Exodus)] {
        group.bench_function(format!("{name}/{n}"), |b| {
            b.iter(|| quadout::write_mesh(std::io::sink(), black_box(&mesh), format).unwrap())
        });
    }
    group.finish();
}

// criterion_group! makes an undocumented `pub fn`; inside a private module it needs no doc.
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
