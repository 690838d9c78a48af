//! The 3D diagram: the fast path against every reduction of the T-construction, Betti
//! numbers against flood fill, summaries, representatives, thread counts.

use dualcomplex::{
    BettiRange3, Construction3, Filtration3, Method3, Representative3, VfDiagram3, VfInterval3,
};
use phom::Algorithm;
use phom::column::{BitColumn, Column, VecColumn};
use proptest::prelude::*;

use crate::util::{Rng, thresholds};
use crate::util3::{flood_betti3, random_array, random_shape};

fn run<C: Column>(f: &Filtration3, shape: [usize; 3], alg: Algorithm) -> (String, VfDiagram3) {
    (
        format!("{}/{}/{}", f.construction().name(), alg.name(), C::NAME),
        dualcomplex::reduce3::<C>(f, shape, alg),
    )
}

/// Every reduction of the T-construction equals the fast path, cells and zero-persistence
/// counts included (both order the cells by the same total order of voxels, ties by index).
fn check(shape: [usize; 3], f: &[f64]) {
    let fast = dualcomplex::persistence3_of(shape, f).unwrap();
    let fil = Filtration3::new(shape, f, Construction3::T).unwrap();
    for alg in [Algorithm::Standard, Algorithm::Twist] {
        for (name, d) in [
            run::<VecColumn>(&fil, shape, alg),
            run::<BitColumn>(&fil, shape, alg),
        ] {
            assert_eq!(d, fast, "{name} on {shape:?}: {f:?}");
        }
    }
    assert_eq!(fast.betti(f64::NEG_INFINITY), [1, 0, 0]);
    assert_eq!(fast.inner().essential(0).len(), 1);
}

fn array() -> impl Strategy<Value = ([usize; 3], Vec<f64>)> {
    (1usize..=6, 1usize..=6, 1usize..=6, 0u64..=4).prop_flat_map(|(nx, ny, nz, levels)| {
        let cell = if levels == 0 {
            (-0.1f64..1.1).boxed()
        } else {
            (0..levels)
                .prop_map(move |k| k as f64 / levels as f64)
                .boxed()
        };
        (
            Just([nx, ny, nz]),
            proptest::collection::vec(cell, nx * ny * nz),
        )
    })
}

proptest! {
    #[test]
    fn fast_path_equals_every_reduction((shape, f) in array()) {
        check(shape, &f);
    }

    #[test]
    fn betti_numbers_match_flood_fill((shape, f) in array()) {
        check_flood(shape, &f);
    }
}

#[test]
fn thin_constant_and_larger_arrays() {
    let mut rng = Rng::new(5);
    for shape in [
        [1, 1, 1],
        [1, 1, 9],
        [1, 7, 1],
        [8, 1, 1],
        [1, 6, 7],
        [5, 1, 6],
        [6, 7, 1],
    ] {
        let n = shape.iter().product();
        for levels in [0, 1, 2, 3] {
            let f = random_array(&mut rng, n, levels);
            check(shape, &f);
            check_flood(shape, &f);
        }
        for v in [0.0, 1.0, 0.5, -0.0, 1.3] {
            let f = vec![v; n];
            check(shape, &f);
            let d = dualcomplex::persistence3_of(shape, &f).unwrap();
            assert_eq!(d.values(), vec![(0, v + 0.0, None)]);
        }
    }
    for (shape, levels) in [([12, 10, 9], 0), ([11, 12, 10], 3), ([16, 16, 3], 5)] {
        let f = random_array(&mut rng, shape.iter().product(), levels);
        check(shape, &f);
        check_flood(shape, &f);
    }
}

/// Betti numbers at every threshold: the fast path (T) and the V-construction's reduction
/// against flood fill and the Euler characteristic.
fn check_flood(shape: [usize; 3], f: &[f64]) {
    let fast = dualcomplex::persistence3_of(shape, f).unwrap();
    let v = dualcomplex::persistence3_with(shape, f, Method3::Reduction(Construction3::V)).unwrap();
    let mut ts = thresholds(f);
    ts.push(f64::INFINITY); // nothing retained
    for &t in &ts {
        assert_eq!(
            fast.betti(t),
            flood_betti3(shape, f, t, true),
            "T at t = {t} on {shape:?} {f:?}"
        );
        assert_eq!(
            v.betti(t),
            flood_betti3(shape, f, t, false),
            "V at t = {t} on {shape:?} {f:?}"
        );
    }
    for (t, b) in fast.betti_curve() {
        assert_eq!(b, fast.betti(t));
    }
}

/// Corner contact connects in T, not in V: two voxels touching at a corner; a ring of 8
/// voxels in a 3 × 3 × 1 array is a tunnel in both; a hollow 3 × 3 × 3 cube is a cavity.
#[test]
fn known_shapes() {
    let mut corner = vec![0.0; 8];
    corner[0] = 1.0;
    corner[7] = 1.0;
    let t = dualcomplex::persistence3_of([2, 2, 2], &corner).unwrap();
    let v =
        dualcomplex::persistence3_with([2, 2, 2], &corner, Method3::Reduction(Construction3::V))
            .unwrap();
    assert_eq!((t.betti(1.0), v.betti(1.0)), ([1, 0, 0], [2, 0, 0]));
    let mut ring = vec![1.0; 9];
    ring[4] = 0.25;
    let d = dualcomplex::persistence3_of([3, 3, 1], &ring).unwrap();
    assert_eq!(d.betti(0.5), [1, 1, 0]);
    let tunnel = d.in_dim(1)[0];
    assert_eq!(
        (tunnel.birth, tunnel.death, tunnel.death_cell),
        (1.0, Some(0.25), Some([1, 1, 0]))
    );
    let mut hollow = vec![0.9; 27];
    hollow[13] = 0.1;
    let d = dualcomplex::persistence3_of([3, 3, 3], &hollow).unwrap();
    assert_eq!(d.betti(0.5), [1, 0, 1]);
    assert_eq!(d.in_dim(2)[0].death_cell, Some([1, 1, 1]));
    // Clamped: out-of-range fractions behave as 0 and 1.
    let raw: Vec<f64> = hollow
        .iter()
        .map(|&x| if x > 0.5 { 1.7 } else { -0.3 })
        .collect();
    let d = dualcomplex::persistence3([3, 3, 3], &raw).unwrap();
    assert_eq!(d.values(), vec![(0, 1.0, None), (2, 1.0, Some(0.0))]);
}

/// Ranges partition (0, 1] into maximal ranges of constant Betti numbers, equal to flood
/// fill inside each; most persistent by selection equals a stable sort.
fn check_summary(shape: [usize; 3], raw: &[f64]) {
    let d = dualcomplex::persistence3(shape, raw).unwrap();
    let ranges = d.ranges();
    let mut sorted = ranges.clone();
    sorted.sort_by(|a, b| {
        b.width()
            .total_cmp(&a.width())
            .then(b.at_most.total_cmp(&a.at_most))
    });
    for k in [1, 5, ranges.len() + 1] {
        let want = sorted[..k.min(sorted.len())].to_vec();
        assert_eq!(d.widest_ranges(k), want);
    }
    assert_eq!(d.range_count(), ranges.len());
    assert_eq!(ranges[0].at_most, 1.0);
    assert_eq!(ranges.last().unwrap().above, 0.0);
    for w in ranges.windows(2) {
        assert_eq!(w[0].above, w[1].at_most);
        assert_ne!(w[0].betti(), w[1].betti(), "{ranges:?}");
    }
    for r in &ranges {
        assert!(r.above < r.at_most, "{r:?}");
        for t in [r.at_most, r.representative_threshold(), r.above.next_up()] {
            assert_eq!(
                r.betti(),
                flood_betti3(shape, raw, t, true),
                "t = {t}, {r:?}"
            );
            assert_eq!(r.betti(), d.betti(t));
        }
        let best = d.widest_range(r.b0, r.b1, r.b2).unwrap();
        let widest = ranges
            .iter()
            .filter(|q| q.betti() == r.betti())
            .map(BettiRange3::width)
            .fold(0.0, f64::max);
        assert_eq!(best.width(), widest);
    }
    let ts: Vec<f64> = ranges
        .iter()
        .map(|r| r.at_most)
        .chain([0.5, 1e-9])
        .collect();
    for (t, b) in ts.iter().zip(d.betti_at(&ts)) {
        assert_eq!(b, d.betti(*t));
    }
    let mut sorted: Vec<VfInterval3> = d.intervals();
    sorted.sort_by(|a, b| b.persistence().total_cmp(&a.persistence()));
    for k in [0, 1, 3, sorted.len(), sorted.len() + 2] {
        assert_eq!(
            d.most_persistent(k, None),
            sorted[..k.min(sorted.len())].to_vec()
        );
    }
    for dim in [0u8, 1, 2] {
        let of_dim: Vec<VfInterval3> = sorted.iter().filter(|i| i.dim == dim).copied().collect();
        assert_eq!(
            d.most_persistent(4, Some(dim)),
            of_dim[..4.min(of_dim.len())].to_vec()
        );
    }
    for iv in d.iter() {
        assert!((0.0..=1.0).contains(&iv.birth), "{iv:?}");
        assert!(iv.death.is_none_or(|x| (0.0..=1.0).contains(&x)), "{iv:?}");
    }
}

proptest! {
    #[test]
    fn summaries_match_brute_force(seed in any::<u64>(), levels in 0u64..=4) {
        let mut rng = Rng::new(seed);
        let shape = random_shape(&mut rng, 6);
        // Raw fractions leave [0, 1] as messy input does.
        let raw: Vec<f64> = random_array(&mut rng, shape.iter().product(), levels)
            .into_iter()
            .map(|v| 3.0 * v - 1.0)
            .collect();
        check_summary(shape, &raw);
    }
}

#[test]
fn an_empty_filtration_in_range_is_one_range_of_nothing() {
    let d = dualcomplex::persistence3([2, 1, 2], &[-0.5, 0.0, -2.0, 0.0]).unwrap();
    assert_eq!(
        d.ranges(),
        vec![BettiRange3 {
            at_most: 1.0,
            above: 0.0,
            b0: 0,
            b1: 0,
            b2: 0
        }]
    );
    assert_eq!(d.widest_range(1, 0, 0), None);
}

/// At every threshold, the representatives of the alive components and cavities are
/// disjoint and as many as the Betti numbers, each holding the voxel that names it; a
/// tunnel's loop is closed, its voxels touch in turn and were retained before its birth.
fn check_representatives(shape: [usize; 3], f: &[f64]) {
    let [nx, ny, _] = shape;
    let n: usize = shape.iter().product();
    let d = dualcomplex::persistence3_of(shape, f).unwrap();
    let idx = |[i, j, k]: [usize; 3]| (k * ny + j) * nx + i;
    let touch = |a: [usize; 3], b: [usize; 3]| (0..3).all(|u| a[u].abs_diff(b[u]) <= 1) && a != b;
    for t in thresholds(f) {
        let mut seen = [vec![false; n], vec![false; n]];
        let mut count = [0usize; 3];
        for iv in d.intervals() {
            match dualcomplex::representative3(shape, f, &iv, t).unwrap() {
                None => assert!(
                    !iv.is_alive_at(t),
                    "{iv:?} alive at {t} without a representative"
                ),
                Some(Representative3::Component(cells)) => {
                    assert!(cells.contains(&iv.birth_cell));
                    count[0] += 1;
                    for c in cells {
                        assert!(!std::mem::replace(&mut seen[0][idx(c)], true));
                    }
                }
                Some(Representative3::Tunnel {
                    birth,
                    death,
                    cycle,
                }) => {
                    count[1] += 1;
                    assert_eq!(
                        (Some(birth), Some(death)),
                        (Some(iv.birth_cell), iv.death_cell)
                    );
                    assert!(cycle.len() >= 3, "{cycle:?}");
                    assert_eq!(cycle[0], birth);
                    for w in cycle.windows(2) {
                        assert!(touch(w[0], w[1]), "{cycle:?}");
                    }
                    assert!(touch(cycle[cycle.len() - 1], birth), "{cycle:?}");
                    for &c in &cycle[1..] {
                        let (a, b) = (f[idx(c)], f[idx(birth)]);
                        assert!(
                            a > b || (a == b && idx(c) < idx(birth)),
                            "{c:?} after {birth:?}"
                        );
                    }
                }
                Some(Representative3::Cavity(h)) => {
                    assert!(h.interior.contains(&iv.death_cell.unwrap()));
                    count[2] += 1;
                    for c in h.interior {
                        assert!(!std::mem::replace(&mut seen[1][idx(c)], true));
                    }
                }
            }
        }
        assert_eq!(count, d.betti(t), "t = {t}");
    }
}

proptest! {
    #[test]
    fn representatives_are_disjoint_and_counted(seed in any::<u64>(), levels in 0u64..=4) {
        let mut rng = Rng::new(seed);
        let shape = random_shape(&mut rng, 6);
        let f = random_array(&mut rng, shape.iter().product(), levels);
        check_representatives(shape, &f);
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let mut rng = Rng::new(17);
    // Large enough for several blocks of the reduction and chunks of the sort.
    let a = random_array(&mut rng, 70 * 64 * 60, 0);
    let b = random_array(&mut rng, 40 * 50 * 45, 5);
    let compute = || {
        (
            dualcomplex::persistence3_of([70, 64, 60], &a).unwrap(),
            dualcomplex::persistence3_of([40, 50, 45], &b).unwrap(),
        )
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
