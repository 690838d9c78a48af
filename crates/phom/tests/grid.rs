//! `grid2d` against the twist reduction of the cubical complex of the same grid, built here
//! without `dualcomplex`: squares are cells, edges and vertices take the smallest value of
//! the squares they bound.

use phom::column::VecColumn;
use phom::grid2d::{self, Direction};
use phom::{BoundaryMatrix, Diagram, reduce};
use proptest::prelude::*;

fn cubical(nx: usize, ny: usize, v: &[f64]) -> BoundaryMatrix {
    // Canonical ids: nodes, horizontal edges, vertical edges, squares.
    let node = |a: usize, b: usize| b * (nx + 1) + a;
    let nodes = (nx + 1) * (ny + 1);
    let hedge = |a: usize, b: usize| nodes + b * nx + a;
    let hs = nx * (ny + 1);
    let vedge = |a: usize, b: usize| nodes + hs + b * (nx + 1) + a;
    let vs = (nx + 1) * ny;
    let square = |i: usize, j: usize| nodes + hs + vs + j * nx + i;
    let total = nodes + hs + vs + nx * ny;
    let mut value = vec![f64::INFINITY; total];
    let mut dim = vec![0u8; total];
    let mut faces: Vec<Vec<usize>> = vec![Vec::new(); total];
    for j in 0..ny {
        for i in 0..nx {
            let s = square(i, j);
            let x = v[j * nx + i];
            value[s] = x;
            dim[s] = 2;
            faces[s] = vec![hedge(i, j), hedge(i, j + 1), vedge(i, j), vedge(i + 1, j)];
            for e in [hedge(i, j), hedge(i, j + 1), vedge(i, j), vedge(i + 1, j)] {
                value[e] = value[e].min(x);
                dim[e] = 1;
            }
            for n in [
                node(i, j),
                node(i + 1, j),
                node(i, j + 1),
                node(i + 1, j + 1),
            ] {
                value[n] = value[n].min(x);
            }
        }
    }
    for b in 0..=ny {
        for a in 0..nx {
            faces[hedge(a, b)] = vec![node(a, b), node(a + 1, b)];
        }
    }
    for b in 0..ny {
        for a in 0..=nx {
            faces[vedge(a, b)] = vec![node(a, b), node(a, b + 1)];
        }
    }
    let mut ids: Vec<usize> = (0..total).collect();
    ids.sort_by(|&a, &b| {
        value[a]
            .total_cmp(&value[b])
            .then(dim[a].cmp(&dim[b]))
            .then(a.cmp(&b))
    });
    let mut pos = vec![0u32; total];
    for (p, &id) in ids.iter().enumerate() {
        pos[id] = p as u32;
    }
    let mut m = BoundaryMatrix::builder();
    for &id in &ids {
        let mut f: Vec<u32> = faces[id].iter().map(|&x| pos[x]).collect();
        f.sort_unstable();
        m.push(dim[id], &f, value[id]).unwrap();
    }
    m.build()
}

fn check(nx: usize, ny: usize, v: &[f64]) {
    let m = cubical(nx, ny, v);
    let red = Diagram::from_pairing(&m, &reduce::twist::<VecColumn>(&m));
    let fast = grid2d::persistence(nx, ny, v).unwrap();
    let dims01 = |d: &Diagram| -> Vec<_> { d.values().into_iter().filter(|x| x.0 < 2).collect() };
    assert_eq!(dims01(&fast), dims01(&red), "{nx} x {ny}: {v:?}");
    // Superlevel is the sublevel of the negated values.
    let neg: Vec<f64> = v.iter().map(|x| -x).collect();
    let sup = grid2d::persistence_with(nx, ny, v, Direction::Superlevel).unwrap();
    assert_eq!(sup, grid2d::persistence(nx, ny, &neg).unwrap());
}

proptest! {
    #[test]
    fn grid2d_matches_the_cubical_reduction(
        nx in 1usize..=8, ny in 1usize..=8, levels in 1u32..=6,
        raw in proptest::collection::vec(0u32..1000, 64),
    ) {
        let v: Vec<f64> = raw[..nx * ny].iter().map(|&r| (r % levels) as f64).collect();
        check(nx, ny, &v);
    }
}

#[test]
fn constant_and_thin_grids() {
    for (nx, ny) in [(1, 1), (1, 7), (7, 1), (5, 4)] {
        check(nx, ny, &vec![0.0; nx * ny]);
        let ramp: Vec<f64> = (0..nx * ny).map(|k| (k * 7 % 5) as f64).collect();
        check(nx, ny, &ramp);
    }
}
