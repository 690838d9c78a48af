//! The union-find grid path, tiled (the default) against the untiled reference, on the
//! noisy, smooth and uniform fields (superlevel, as volume fractions are filtered).
//!
//! `cargo bench -p phom --bench grid2d -- --sample-size 10`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use phom::grid2d::{self, Connectivity, Direction};

#[path = "support/fields.rs"]
mod fields;
use fields::field;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid2d");
    g.sample_size(10);
    let dir = Direction::Superlevel;
    for side in [1024, 4096] {
        for kind in ["noisy", "smooth", "uniform"] {
            let f = field(kind, side).expect("a known field");
            g.bench_function(format!("tiled/{kind}/{side}"), |b| {
                b.iter(|| grid2d::persistence_with(side, side, black_box(&f), dir).unwrap())
            });
            g.bench_function(format!("reference/{kind}/{side}"), |b| {
                b.iter(|| {
                    let conn = Connectivity::Corners;
                    grid2d::persistence_reference(side, side, black_box(&f), dir, conn).unwrap()
                })
            });
        }
    }
    g.finish();
}

// `criterion_group!` makes an undocumented `pub fn`; a private module keeps `missing_docs` quiet.
mod group {
    use super::*;
    criterion_group!(benches, bench);
}
criterion_main!(group::benches);
