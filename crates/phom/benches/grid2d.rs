//! The union-find grid path on random and smooth grids.
//!
//! `cargo bench -p phom --bench grid2d -- --sample-size 10`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "support/fields.rs"]
mod fields;
use fields::field;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid2d");
    g.sample_size(10);
    for side in [1024, 4096] {
        for kind in ["random", "smooth"] {
            let f = field(kind, side).expect("a known field");
            g.bench_function(format!("unionfind/{kind}/{side}"), |b| {
                b.iter(|| phom::grid2d::persistence(side, side, black_box(&f)).unwrap())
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
