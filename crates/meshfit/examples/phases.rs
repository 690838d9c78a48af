//! Times the steps of fitting a segment-soup fixture (exact fractions, the staircase at a
//! threshold, the interface, the fit) and prints a hash of the fitted mesh (node bits and
//! elements) with the fit report: two builds fit the same mesh when the outputs agree.
//!
//! ```text
//! cargo run --release -p meshfit --example phases -- fixtures/real/chesapeake_messy.txt 4096
//! ```
//!
//! Arguments: the `.txt` soup, the cells along x, optionally the cells along y (default the
//! same) and the threshold (default 0.5).

use std::hash::{Hash, Hasher};
use std::time::Instant;

use meshfit::{FitOptions, SoupInterface};
use quadout::DefectOptions;
use vfgrid::{Grid, Method, VolumeFractions};
use winding::Soup;

fn main() {
    let mut args = std::env::args().skip(1);
    let usage = "usage: phases SOUP.txt NX [NY] [THRESHOLD]";
    let path = args.next().expect(usage);
    let nx: usize = args.next().expect(usage).parse().expect(usage);
    let ny: usize = args.next().map_or(nx, |a| a.parse().expect(usage));
    let threshold: f64 = args.next().map_or(0.5, |a| a.parse().expect(usage));

    let text = std::fs::read_to_string(&path).expect("readable soup");
    let lines = winding::text::parse_polylines(&text).expect("a segment soup");
    let (soup, _) = Soup::from_polylines(&lines).expect("a soup of the polylines");
    let grid = Grid::new(soup.bbox(), nx, ny).expect("a grid");

    let t0 = Instant::now();
    let fractions = VolumeFractions::compute(&soup, &grid, Method::Exact).expect("fractions");
    let t1 = Instant::now();
    let mask: bitvec::vec::BitVec = fractions.values().iter().map(|&f| f >= threshold).collect();
    let (staircase, _) = quadout::build_mesh(
        &grid,
        &mask,
        Some(fractions.values()),
        &DefectOptions::default(),
    )
    .expect("a staircase");
    let t2 = Instant::now();
    let interface = SoupInterface::new(&soup, &grid);
    let t3 = Instant::now();
    let options = FitOptions {
        exact_area: Some(fractions.values().iter().sum::<f64>() * grid.cell_area()),
        ..FitOptions::default()
    };
    let fitted = meshfit::fit(&staircase, &interface, &options).expect("a fitted mesh");
    let t4 = Instant::now();
    let s = |a: Instant, b: Instant| (b - a).as_secs_f64();
    eprintln!(
        "fractions {:.3} s, staircase {:.3} s, interface {:.3} s, fit {:.3} s",
        s(t0, t1),
        s(t1, t2),
        s(t2, t3),
        s(t3, t4)
    );

    let mut hash = std::collections::hash_map::DefaultHasher::new();
    for p in fitted.mesh.nodes() {
        p.x.to_bits().hash(&mut hash);
        p.y.to_bits().hash(&mut hash);
    }
    fitted.mesh.quads().hash(&mut hash);
    println!("mesh hash {:016x}", hash.finish());
    println!("{}", fitted.report);
}
