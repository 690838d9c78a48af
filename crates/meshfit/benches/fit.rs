//! Fitted against staircase meshes on the same grid, in the same run.
//!
//! Per fixture and grid:
//! - `staircase/<case>`: exact volume fractions, then `quadout::build_mesh` at the threshold
//!   (what `vfmesh mesh --stair` does after reading the input, less the diagram);
//! - `fit/<case>`: the same, then `SoupInterface::new` and `meshfit::fit` (no Hausdorff
//!   measurement, which is a report, not the fit);
//! - `extract/<case>` and `fit_only/<case>`: the mesh steps alone, from given fractions.
//!
//! `MESHFIT_BENCH_FULL=1` adds messy Chesapeake on 1024² cells (the size; each fit
//! takes seconds).

use std::hint::black_box;
use std::path::Path;

use bitvec::vec::BitVec;
use criterion::{Criterion, criterion_main};
use glam::DVec2;
use meshfit::{FitOptions, SoupInterface};
use quadout::DefectOptions;
use vfgrid::{Grid, Method, VolumeFractions};
use winding::Soup;

struct Case {
    name: String,
    soup: Soup,
    grid: Grid,
}

fn case(file: &str, nx: usize, ny: usize) -> Case {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(file);
    let text = std::fs::read_to_string(&path).expect("fixture");
    let lines: Vec<Vec<DVec2>> = winding::text::parse_polylines(&text).expect("parse");
    let (soup, _) = Soup::from_polylines(&lines).expect("soup");
    let grid = Grid::new(soup.bbox(), nx, ny).expect("grid");
    let stem = file.trim_end_matches(".txt");
    Case {
        name: format!("{stem}/{nx}x{ny}"),
        soup,
        grid,
    }
}

fn staircase(c: &Case) -> (VolumeFractions, quadout::QuadMesh) {
    let vf = VolumeFractions::compute(&c.soup, &c.grid, Method::Exact).expect("fractions");
    let mask: BitVec = vf.values().iter().map(|&f| f >= 0.5).collect();
    let (mesh, _) =
        quadout::build_mesh(&c.grid, &mask, Some(vf.values()), &DefectOptions::default())
            .expect("mesh");
    (vf, mesh)
}

fn options() -> FitOptions {
    FitOptions {
        hausdorff: false,
        ..FitOptions::default()
    }
}

fn bench(cr: &mut Criterion) {
    let mut cases = vec![
        case("glyphs_sans_clean.txt", 240, 60),
        case("chesapeake_lite_messy.txt", 512, 512),
    ];
    if std::env::var("MESHFIT_BENCH_FULL").as_deref() == Ok("1") {
        cases.push(case("chesapeake_messy.txt", 1024, 1024));
    }
    let mut group = cr.benchmark_group("meshfit");
    group.sample_size(10);
    for c in &cases {
        group.bench_function(format!("staircase/{}", c.name), |b| {
            b.iter(|| black_box(staircase(c)))
        });
        group.bench_function(format!("fit/{}", c.name), |b| {
            b.iter(|| {
                let (_, mesh) = staircase(c);
                let iface = SoupInterface::new(&c.soup, &c.grid);
                black_box(meshfit::fit(&mesh, &iface, &options()).expect("fit"))
            })
        });
        let (vf, mesh) = staircase(c);
        let mask: BitVec = vf.values().iter().map(|&f| f >= 0.5).collect();
        group.bench_function(format!("extract/{}", c.name), |b| {
            b.iter(|| {
                black_box(
                    quadout::build_mesh(
                        &c.grid,
                        &mask,
                        Some(vf.values()),
                        &DefectOptions::default(),
                    )
                    .expect("mesh"),
                )
            })
        });
        group.bench_function(format!("fit_only/{}", c.name), |b| {
            b.iter(|| {
                let iface = SoupInterface::new(&c.soup, &c.grid);
                black_box(meshfit::fit(&mesh, &iface, &options()).expect("fit"))
            })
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
