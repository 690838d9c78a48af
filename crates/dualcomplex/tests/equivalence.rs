use dualcomplex::{Construction, Filtration, Method, Ordinals};
use phom::Algorithm;
use phom::column::VecColumn;
use proptest::prelude::*;

use crate::util::{Rng, all_corner_connected, random_grid, run};

/// Checks that every method gives the same diagram: values always, and birth/death cells too
/// when all fractions are distinct (with ties, which of the tied cells is named may differ).
fn check(nx: usize, ny: usize, f: &[f64]) {
    let all = all_corner_connected(nx, ny, f);
    let (name0, d0) = &all[0];
    let distinct = crate::util::thresholds(f).len() == f.len();
    let b = d0.betti(f64::NEG_INFINITY);
    assert_eq!(b, [1, 0], "final stage is one component, no hole");
    assert_eq!(d0.inner().essential(0).len(), 1);
    assert!(d0.inner().essential(1).is_empty());
    for (name, d) in &all[1..] {
        assert_eq!(
            d.values(),
            d0.values(),
            "{name} vs {name0} on {nx} x {ny} grid {f:?}"
        );
        if distinct {
            assert_eq!(
                d.intervals(),
                d0.intervals(),
                "{name} vs {name0} (cells) on {nx} x {ny} grid {f:?}"
            );
        }
    }
}

fn grid() -> impl Strategy<Value = (usize, usize, Vec<f64>)> {
    (1usize..=9, 1usize..=9, 0u64..=4).prop_flat_map(|(nx, ny, levels)| {
        let cell = if levels == 0 {
            (-0.1f64..1.1).boxed()
        } else {
            (0..levels)
                .prop_map(move |k| k as f64 / levels as f64)
                .boxed()
        };
        (Just(nx), Just(ny), proptest::collection::vec(cell, nx * ny))
    })
}

/// The V-construction: union-find (edge-connected) against every reduction of its complex.
fn check_v(nx: usize, ny: usize, f: &[f64]) {
    use phom::column::BitColumn;
    let uf = dualcomplex::persistence_with(nx, ny, f, Method::UnionFindV).unwrap();
    let ord = Ordinals::new(nx, ny, f).unwrap();
    let fil = Filtration::new(&ord, Construction::V).unwrap();
    let distinct = crate::util::thresholds(f).len() == f.len();
    for alg in [Algorithm::Standard, Algorithm::Twist] {
        for (name, d) in [
            run::<VecColumn>(&fil, &ord, alg),
            run::<BitColumn>(&fil, &ord, alg),
        ] {
            assert_eq!(d.values(), uf.values(), "{name} on {nx} x {ny} grid {f:?}");
            if distinct {
                assert_eq!(d.intervals(), uf.intervals(), "{name} (cells) on {f:?}");
            }
        }
    }
}

proptest! {
    #[test]
    fn v_construction_union_find_agrees((nx, ny, f) in grid()) {
        check_v(nx, ny, &f);
    }

    // 256 cases by default; PROPTEST_CASES=5000 for a heavy run.
    #[test]
    fn all_methods_agree_on_random_grids((nx, ny, f) in grid()) {
        check(nx, ny, &f);
    }

    #[test]
    fn all_methods_agree_on_lines(n in 1usize..=40, levels in 0u64..=3, seed in any::<u64>()) {
        let mut rng = Rng::new(seed);
        let f = random_grid(&mut rng, n, 1, levels);
        check(n, 1, &f);
        check(1, n, &f);
    }
}

#[test]
fn constant_empty_and_full_grids() {
    for (nx, ny) in [(1, 1), (1, 5), (5, 1), (4, 3), (7, 7)] {
        for v in [0.0, 1.0, 0.5, -0.0, 1.3] {
            let f = vec![v; nx * ny];
            check(nx, ny, &f);
            let d = dualcomplex::persistence_of(nx, ny, &f).unwrap();
            assert_eq!(d.values(), vec![(0, v + 0.0, None)]);
        }
    }
}

#[test]
fn larger_seeded_grids_agree() {
    let mut rng = Rng::new(7);
    for (nx, ny, levels) in [(40, 30, 0), (33, 41, 3), (50, 50, 8), (64, 2, 2)] {
        let f = random_grid(&mut rng, nx, ny, levels);
        check(nx, ny, &f);
    }
}

/// The V-construction is not corner-connected: on a pinch point it differs from the note's.
#[test]
fn v_construction_cuts_pinch_points() {
    // Two cells touching at a corner.
    let f = [1.0, 0.0, 0.0, 1.0];
    let note = dualcomplex::persistence_with(2, 2, &f, Method::Reduction(Construction::Note));
    let v = dualcomplex::persistence_with(2, 2, &f, Method::Reduction(Construction::V));
    assert_eq!(note.unwrap().betti(1.0), [1, 0]);
    assert_eq!(v.unwrap().betti(1.0), [2, 0]);
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let mut rng = Rng::new(11);
    // Large enough for several chunks of the parallel radix sort (2^16 cells each).
    let f = random_grid(&mut rng, 700, 400, 0);
    let h = random_grid(&mut rng, 500, 300, 7);
    let g = random_grid(&mut rng, 60, 50, 4);
    let compute = || {
        let uf = dualcomplex::persistence_of(700, 400, &f).unwrap();
        let ties = dualcomplex::persistence_of(500, 300, &h).unwrap();
        let ord = Ordinals::new(60, 50, &g).unwrap();
        let fil = Filtration::new(&ord, Construction::Note).unwrap();
        let red = run::<VecColumn>(&fil, &ord, Algorithm::Twist).1;
        (uf, ties, ord, red)
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(compute);
    let many = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(compute);
    assert_eq!(one, many);
    assert_eq!(one, compute());
}

/// More cells than one chunk of the parallel radix sort: union-find against the twist
/// reduction of the T-construction.
#[test]
fn multi_chunk_grid_agrees_with_the_reduction() {
    use phom::column::BitColumn;
    let mut rng = Rng::new(99);
    for (nx, ny, levels) in [(300, 250, 0), (290, 260, 9)] {
        let f = random_grid(&mut rng, nx, ny, levels);
        let uf = dualcomplex::persistence_of(nx, ny, &f).unwrap();
        let ord = Ordinals::new(nx, ny, &f).unwrap();
        let fil = Filtration::new(&ord, Construction::T).unwrap();
        let (_, red) = run::<BitColumn>(&fil, &ord, Algorithm::Twist);
        assert_eq!(uf.values(), red.values());
        if levels == 0 {
            assert_eq!(uf.intervals(), red.intervals());
        }
    }
}
