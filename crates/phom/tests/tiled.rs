//! The tiled union-find against the untiled reference: the exact same `Diagram` (intervals
//! with their cells, zero-persistence counts) on grids of many shapes, with ties, in both
//! directions and both connectivities, and with tile sizes small enough that almost every
//! cell is on a tile's perimeter.

use phom::Diagram;
use phom::grid2d::{self, Connectivity, Direction};
use proptest::prelude::*;

const DIRS: [Direction; 2] = [Direction::Sublevel, Direction::Superlevel];
const CONNS: [Connectivity; 2] = [Connectivity::Corners, Connectivity::Edges];

/// A small deterministic generator (SplitMix64).
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `n` values from `levels` distinct ones (ties when few), or continuous when `levels` is 0.
fn values(n: usize, levels: u64, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            let r = splitmix(&mut s);
            if levels == 0 {
                (r >> 11) as f64 / (1u64 << 53) as f64
            } else {
                (r % levels) as f64
            }
        })
        .collect()
}

/// Every tile size against the reference, both directions and connectivities.
fn check(nx: usize, ny: usize, v: &[f64], tiles: &[(usize, usize)]) {
    for dir in DIRS {
        for conn in CONNS {
            let want = grid2d::persistence_reference(nx, ny, v, dir, conn).unwrap();
            for &(tx, ty) in tiles {
                let got = grid2d::persistence_tiled(nx, ny, v, dir, conn, tx, ty).unwrap();
                assert_same(
                    &got,
                    &want,
                    &format!("{nx}x{ny}, tiles {tx}x{ty}, {dir:?}, {conn:?}"),
                );
            }
        }
    }
    // The default path too.
    let d = grid2d::persistence_connected(nx, ny, v, Direction::Superlevel, Connectivity::Corners);
    let r = grid2d::persistence_reference(nx, ny, v, Direction::Superlevel, Connectivity::Corners);
    assert_same(
        &d.unwrap(),
        &r.unwrap(),
        &format!("{nx}x{ny}, default tiles"),
    );
}

fn assert_same(got: &Diagram, want: &Diagram, what: &str) {
    assert_eq!(got.dims(), want.dims(), "{what}: dims");
    for k in 0..2 {
        assert_eq!(
            got.zero_persistence(k),
            want.zero_persistence(k),
            "{what}: zero-persistence H{k}"
        );
    }
    assert_eq!(
        got.intervals().len(),
        want.intervals().len(),
        "{what}: interval count"
    );
    if let Some((a, b)) = got
        .intervals()
        .iter()
        .zip(want.intervals())
        .find(|(a, b)| a != b)
    {
        panic!("{what}: first difference: got {a:?}, want {b:?}");
    }
    assert_eq!(got, want, "{what}");
}

const SMALL_TILES: [(usize, usize); 8] = [
    (1, 1),
    (2, 2),
    (3, 3),
    (7, 7),
    (1, 3),
    (3, 1),
    (2, 5),
    (4, 3),
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn tiled_matches_the_reference(
        nx in 1usize..=20, ny in 1usize..=20, levels in 0u64..=5, seed in any::<u64>(),
        tx in 1usize..=8, ty in 1usize..=8,
    ) {
        let v = values(nx * ny, levels, seed);
        check(nx, ny, &v, &[(tx, ty), (3, 3)]);
    }
}

#[test]
fn thin_grids() {
    for (nx, ny) in [(1, 1), (1, 2), (2, 1), (1, 40), (40, 1), (2, 33), (33, 2)] {
        for levels in [0, 1, 2, 3] {
            let v = values(nx * ny, levels, (nx * 100 + ny) as u64 + levels);
            check(nx, ny, &v, &SMALL_TILES);
        }
    }
}

#[test]
fn tile_size_edge_cases() {
    // Exactly one tile, one tile plus a cell (each way), sizes not multiples of the tile.
    for t in [1usize, 2, 3, 7] {
        for (nx, ny) in [
            (t, t),
            (t + 1, t),
            (t, t + 1),
            (t + 1, t + 1),
            (3 * t + 2, 2 * t + 1),
        ] {
            for levels in [0, 2, 4] {
                let v = values(nx * ny, levels, (t * 1000 + nx * 10 + ny) as u64);
                check(nx, ny, &v, &[(t, t)]);
            }
        }
    }
}

#[test]
fn constant_grids_and_runs_of_zero_and_one() {
    for (nx, ny) in [(5, 4), (9, 9), (16, 3)] {
        check(nx, ny, &vec![0.5; nx * ny], &SMALL_TILES);
        // Volume fractions: mostly 0 and 1 with a few in between.
        let mut s = (nx * ny) as u64;
        let v: Vec<f64> = (0..nx * ny)
            .map(|_| match splitmix(&mut s) % 8 {
                0..=2 => 0.0,
                3..=5 => 1.0,
                6 => 0.5,
                _ => 0.25,
            })
            .collect();
        check(nx, ny, &v, &SMALL_TILES);
    }
}

#[test]
fn many_tiles_of_noise() {
    // At least 3 tiles per axis with tiles of 16 and 64 cells: uniform noise and a noisy
    // bump field with plateaus at 0 and 1.
    let side = 200;
    let uniform = values(side * side, 0, 1);
    let noise = values(side * side, 0, 2);
    let noisy: Vec<f64> = (0..side * side)
        .map(|c| {
            let (x, y) = (
                (c % side) as f64 / side as f64,
                (c / side) as f64 / side as f64,
            );
            let bump = (-((x - 0.4).powi(2) + (y - 0.6).powi(2)) / 0.02).exp();
            (bump + 0.3 * (noise[c] - 0.5)).clamp(0.0, 1.0)
        })
        .collect();
    for v in [&uniform, &noisy] {
        check(side, side, v, &[(16, 16), (64, 64), (64, 17)]);
    }
}

#[test]
fn default_tiles_on_large_noisy_and_uniform_grids() {
    // 3 × 3 tiles of the default size (and a partial row and column of them).
    let (nx, ny) = (3 * grid2d::TILE + 37, 2 * grid2d::TILE + 101);
    let uniform = values(nx * ny, 0, 11);
    let noise = values(nx * ny, 0, 12);
    let noisy: Vec<f64> = (0..nx * ny)
        .map(|c| {
            let (x, y) = ((c % nx) as f64 / nx as f64, (c / nx) as f64 / ny as f64);
            let bump = (-((x - 0.3).powi(2) + (y - 0.7).powi(2)) / 0.05).exp();
            (bump + 0.4 * (noise[c] - 0.5)).clamp(0.0, 1.0)
        })
        .collect();
    for v in [&uniform, &noisy] {
        for (dir, conn) in [
            (Direction::Superlevel, Connectivity::Corners),
            (Direction::Sublevel, Connectivity::Edges),
        ] {
            let want = grid2d::persistence_reference(nx, ny, v, dir, conn).unwrap();
            let got = grid2d::persistence_connected(nx, ny, v, dir, conn).unwrap();
            assert_same(&got, &want, &format!("{nx}x{ny}, {dir:?}, {conn:?}"));
        }
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    // Many tiles, noise and ties, both connectivities: every thread count gives the same.
    let (nx, ny) = (301, 257);
    let noise = values(nx * ny, 0, 21);
    let ties = values(nx * ny, 3, 22);
    let run = || -> Vec<Diagram> {
        let mut out = Vec::new();
        for v in [&noise, &ties] {
            for (conn, t) in [(Connectivity::Corners, 16), (Connectivity::Edges, 37)] {
                let d = grid2d::persistence_tiled(nx, ny, v, Direction::Superlevel, conn, t, t);
                out.push(d.unwrap());
            }
            out.push(grid2d::persistence_with(nx, ny, v, Direction::Sublevel).unwrap());
        }
        out
    };
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(run);
    for threads in [2, 3, 8] {
        assert_eq!(pool(threads).install(run), one, "{threads} threads");
    }
    let want =
        grid2d::persistence_reference(nx, ny, &noise, Direction::Superlevel, Connectivity::Corners);
    assert_eq!(one[0], want.unwrap());
}

#[test]
fn a_nan_is_an_error_on_the_tiled_path() {
    let mut v = values(40 * 30, 0, 5);
    v[777] = f64::NAN;
    let e = grid2d::persistence_tiled(40, 30, &v, Direction::Sublevel, Connectivity::Corners, 7, 7);
    assert!(matches!(
        e.unwrap_err().kind(),
        phom::ErrorKind::NotANumber { index: 777, .. }
    ));
    let e = grid2d::persistence_tiled(40, 30, &v, Direction::Sublevel, Connectivity::Corners, 0, 7);
    assert!(matches!(
        e.unwrap_err().kind(),
        phom::ErrorKind::EmptyTile { .. }
    ));
}
