//! Building and reducing the filtered complexes of smooth grids.
//!
//! `cargo bench -p dualcomplex --bench reduce -- --sample-size 10`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dualcomplex::{Construction, Filtration, Ordinals};
use phom::column::{BitColumn, Column, VecColumn};
use phom::reduce;

/// A few waves plus 0.2 % noise, as the `reduce_memory` example's `smooth`.
fn field(side: usize) -> Vec<f64> {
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
            let (x, y) = ((c % side) as f64 * w, (c / side) as f64 * w);
            0.5 + 0.2 * (3.0 * x).sin() * (2.0 * y).cos()
                + 0.15 * (7.0 * x + 5.0 * y).sin()
                + 0.1 * (13.0 * y - 11.0 * x).cos()
                + 0.002 * noise()
        })
        .collect()
}

fn twist<C: Column>(c: &mut Criterion, con: Construction, side: usize) {
    let f = field(side);
    let ord = Ordinals::new(side, side, &f).unwrap();
    let fil = Filtration::new(&ord, con).unwrap();
    let name = format!("reduce/twist/{}/{}/{side}", C::NAME, con.name());
    c.bench_function(&name, |b| {
        b.iter(|| reduce::twist::<C>(black_box(fil.matrix())))
    });
}

fn build(c: &mut Criterion, con: Construction, side: usize) {
    let f = field(side);
    let ord = Ordinals::new(side, side, &f).unwrap();
    c.bench_function(&format!("build/{}/{side}", con.name()), |b| {
        b.iter(|| Filtration::new(black_box(&ord), con).unwrap())
    });
}

fn bench(c: &mut Criterion) {
    twist::<VecColumn>(c, Construction::T, 1024);
    twist::<BitColumn>(c, Construction::T, 1024);
    twist::<VecColumn>(c, Construction::Note, 512);
    twist::<VecColumn>(c, Construction::Note, 1024);
    build(c, Construction::T, 1024);
    build(c, Construction::Note, 1024);
}

// `criterion_group!` makes an undocumented `pub fn`; a private module keeps `missing_docs` quiet.
mod group {
    use super::*;
    criterion_group! {
        name = benches;
        config = Criterion::default().sample_size(10);
        targets = bench
    }
}
criterion_main!(group::benches);
