use dualcomplex::{Construction, Method};
use proptest::prelude::*;

use crate::util::{Rng, euler, flood_betti, random_grid, thresholds};

fn check(nx: usize, ny: usize, f: &[f64]) {
    let fast = dualcomplex::persistence_of(nx, ny, f).unwrap();
    let v = dualcomplex::persistence_with(nx, ny, f, Method::Reduction(Construction::V)).unwrap();
    let mut ts = thresholds(f);
    ts.push(f64::INFINITY); // nothing retained
    for &t in &ts {
        let b = fast.betti(t);
        assert_eq!(b, flood_betti(nx, ny, f, t, true), "t = {t} on {f:?}");
        assert_eq!(b[0] as i64 - b[1] as i64, euler(nx, ny, f, t), "t = {t}");
        assert_eq!(v.betti(t), flood_betti(nx, ny, f, t, false), "V at t = {t}");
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
