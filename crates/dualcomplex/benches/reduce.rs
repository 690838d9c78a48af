//! Building and reducing the filtered complexes of smooth grids.
//!
//! `cargo bench -p dualcomplex --bench reduce -- --sample-size 10`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dualcomplex::{Construction, Filtration, Ordinals};
use phom::column::{BitColumn, Column, VecColumn};
use phom::reduce;

#[path = "support/fields.rs"]
mod fields;
use fields::field;

fn twist<C: Column>(c: &mut Criterion, con: Construction, side: usize) {
    let f = field("smooth", side).expect("a known field");
    let ord = Ordinals::new(side, side, &f).unwrap();
    let fil = Filtration::new(&ord, con).unwrap();
    let name = format!("reduce/twist/{}/{}/{side}", C::NAME, con.name());
    c.bench_function(&name, |b| {
        b.iter(|| reduce::twist::<C>(black_box(fil.matrix())))
    });
}

fn build(c: &mut Criterion, con: Construction, side: usize) {
    let f = field("smooth", side).expect("a known field");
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
