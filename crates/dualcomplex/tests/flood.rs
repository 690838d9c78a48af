use dualcomplex::{Construction, Method};
use proptest::prelude::*;

use crate::util::{Rng, euler, flood_betti, random_grid, thresholds};

fn check(nx: usize, ny: usize, f: &[f64]) {
    let fast = dualcomplex::persistence_of(nx, ny, f).unwrap();
    let v = dualcomplex::persistence_with(nx, ny, f, Method::Reduction(Construction::V)).unwrap();
    let vuf = dualcomplex::persistence_with(nx, ny, f, Method::UnionFindV).unwrap();
    let mut ts = thresholds(f);
    ts.push(f64::INFINITY); // nothing retained
    for &t in &ts {
        let b = fast.betti(t);
        assert_eq!(b, flood_betti(nx, ny, f, t, true), "t = {t} on {f:?}");
        assert_eq!(b[0] as i64 - b[1] as i64, euler(nx, ny, f, t), "t = {t}");
        assert_eq!(v.betti(t), flood_betti(nx, ny, f, t, false), "V at t = {t}");
        assert_eq!(vuf.betti(t), v.betti(t), "V union-find at t = {t}");
    }
    // The Betti curve agrees with betti() at each of its thresholds.
    for (t, b) in fast.betti_curve() {
        assert_eq!(b, fast.betti(t));
    }
}

proptest! {
    #[test]
    fn betti_numbers_match_flood_fill(
        nx in 1usize..=10, ny in 1usize..=10, levels in 0u64..=5, seed in any::<u64>()
    ) {
        let mut rng = Rng::new(seed);
        let f = random_grid(&mut rng, nx, ny, levels);
        check(nx, ny, &f);
    }
}

#[test]
fn betti_numbers_match_flood_fill_on_a_larger_grid() {
    let mut rng = Rng::new(3);
    check(45, 37, &random_grid(&mut rng, 45, 37, 6));
}

/// At every threshold, the alive features' representatives are disjoint, and there are as
/// many as the Betti numbers; each holds the cells that name it.
fn check_representatives(nx: usize, ny: usize, f: &[f64]) {
    use dualcomplex::Representative;
    let grid = vfgrid::Grid::from_origin(glam::DVec2::ZERO, glam::DVec2::ONE, nx, ny).unwrap();
    let vf = vfgrid::VolumeFractions::from_values(grid, vfgrid::Method::Given, f.to_vec()).unwrap();
    let d = dualcomplex::persistence(&vf).unwrap();
    for t in thresholds(f) {
        let mut seen = [vec![false; nx * ny], vec![false; nx * ny]];
        let mut count = [0usize; 2];
        for iv in d.intervals() {
            match dualcomplex::representative(&vf, &iv, t).unwrap() {
                None => assert!(!(iv.birth >= t && iv.death.is_none_or(|x| t > x))),
                Some(Representative::Component(cells)) => {
                    assert!(cells.contains(&iv.birth_cell));
                    count[0] += 1;
                    for [i, j] in cells {
                        assert!(!std::mem::replace(&mut seen[0][j * nx + i], true));
                    }
                }
                Some(Representative::Hole(h)) => {
                    assert!(h.interior.contains(&iv.death_cell.unwrap()));
                    count[1] += 1;
                    for [i, j] in h.interior {
                        assert!(!std::mem::replace(&mut seen[1][j * nx + i], true));
                    }
                }
            }
        }
        assert_eq!(count, d.betti(t), "t = {t}");
    }
}

proptest! {
    #[test]
    fn representatives_are_disjoint_and_counted(
        nx in 1usize..=9, ny in 1usize..=9, levels in 0u64..=4, seed in any::<u64>()
    ) {
        let mut rng = Rng::new(seed);
        let f = random_grid(&mut rng, nx, ny, levels);
        check_representatives(nx, ny, &f);
    }
}
