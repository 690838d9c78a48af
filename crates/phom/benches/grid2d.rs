//! The union-find grid path on random and smooth grids.
//!
//! `cargo bench -p phom --bench grid2d -- --sample-size 10`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

/// `random` (uniform noise) or `smooth` (a few waves plus 0.2 % noise), as the
/// `grid2d_memory` example.
fn field(kind: &str, side: usize) -> Vec<f64> {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut noise = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let w = std::f64::consts::TAU / side as f64;
    (0..side * side)
        .map(|c| {
            if kind == "random" {
                return noise();
            }
            let (x, y) = ((c % side) as f64 * w, (c / side) as f64 * w);
            0.5 + 0.2 * (3.0 * x).sin() * (2.0 * y).cos()
                + 0.15 * (7.0 * x + 5.0 * y).sin()
                + 0.1 * (13.0 * y - 11.0 * x).cos()
                + 0.002 * noise()
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("grid2d");
    g.sample_size(10);
    for side in [1024, 4096] {
        for kind in ["random", "smooth"] {
            let f = field(kind, side);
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
