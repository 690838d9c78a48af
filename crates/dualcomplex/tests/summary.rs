//! The diagram's summaries against brute force: threshold ranges, Betti numbers at many
//! thresholds, the most persistent features, and clamping.

use dualcomplex::{BettiRange, VfDiagram, VfInterval};
use proptest::prelude::*;

use crate::util::{Rng, flood_betti, random_grid};

/// Raw fractions that leave [0, 1] as messy input does: overlaps up to 2, reversed down to -1.
fn messy_grid(rng: &mut Rng, nx: usize, ny: usize, levels: u64) -> Vec<f64> {
    random_grid(rng, nx, ny, levels)
        .into_iter()
        .map(|v| 3.0 * v - 1.0)
        .collect()
}

fn clamped_diagram(nx: usize, ny: usize, f: &[f64]) -> VfDiagram {
    let grid = vfgrid::Grid::from_origin(glam::DVec2::ZERO, glam::DVec2::ONE, nx, ny).unwrap();
    let vf = vfgrid::VolumeFractions::from_values(grid, vfgrid::Method::Given, f.to_vec()).unwrap();
    dualcomplex::persistence(&vf).unwrap()
}

fn check(nx: usize, ny: usize, f: &[f64]) {
    let d = clamped_diagram(nx, ny, f);
    let ranges = d.ranges();
    // The widest ranges by selection are the widest by sorting them all (the highest first
    // among equally wide ones).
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
    // The ranges partition (0, 1], from the top down, each nonempty.
    assert_eq!(ranges[0].at_most, 1.0);
    assert_eq!(ranges.last().unwrap().above, 0.0);
    for w in ranges.windows(2) {
        assert_eq!(w[0].above, w[1].at_most, "{ranges:?}");
    }
    for r in &ranges {
        assert!(r.above < r.at_most, "{r:?}");
        // Constant Betti numbers over the whole range, equal to flood fill on raw values.
        for t in [r.at_most, r.representative_threshold(), r.above.next_up()] {
            assert_eq!(
                [r.b0, r.b1],
                flood_betti(nx, ny, f, t, true),
                "t = {t}, {r:?}"
            );
            assert_eq!([r.b0, r.b1], d.betti(t));
        }
    }
    // Ranges are maximal: neighbours differ. The widest choice is the widest matching one.
    for w in ranges.windows(2) {
        assert_ne!([w[0].b0, w[0].b1], [w[1].b0, w[1].b1], "{ranges:?}");
    }
    for r in &ranges {
        let best = d.widest_range(r.b0, r.b1).unwrap();
        let widest = ranges
            .iter()
            .filter(|q| q.b0 == r.b0 && q.b1 == r.b1)
            .map(BettiRange::width)
            .fold(0.0, f64::max);
        assert_eq!(best.width(), widest);
    }
    // Betti numbers at many thresholds in one pass equal those one at a time.
    let ts: Vec<f64> = ranges
        .iter()
        .map(|r| r.at_most)
        .chain([0.5, 1e-9])
        .collect();
    let many = d.betti_at(&ts);
    for (t, b) in ts.iter().zip(&many) {
        assert_eq!(*b, d.betti(*t));
    }
    // Most persistent by selection = the head of a full stable sort.
    let mut sorted: Vec<VfInterval> = d.intervals();
    sorted.sort_by(|a, b| b.persistence().total_cmp(&a.persistence()));
    for k in [0, 1, 3, sorted.len(), sorted.len() + 2] {
        assert_eq!(
            d.most_persistent(k, None),
            sorted[..k.min(sorted.len())].to_vec()
        );
    }
    for dim in [0u8, 1] {
        let of_dim: Vec<VfInterval> = sorted.iter().filter(|i| i.dim == dim).copied().collect();
        assert_eq!(
            d.most_persistent(4, Some(dim)),
            of_dim[..4.min(of_dim.len())].to_vec()
        );
    }
    // Clamping: every feature lies within [0, 1].
    for iv in d.iter() {
        assert!((0.0..=1.0).contains(&iv.birth), "{iv:?}");
        assert!(iv.death.is_none_or(|x| (0.0..=1.0).contains(&x)), "{iv:?}");
    }
}

proptest! {
    #[test]
    fn summaries_match_brute_force(
        nx in 1usize..=9, ny in 1usize..=9, levels in 0u64..=5, seed in any::<u64>()
    ) {
        let mut rng = Rng::new(seed);
        let f = messy_grid(&mut rng, nx, ny, levels);
        check(nx, ny, &f);
    }
}

#[test]
fn summaries_on_a_larger_grid_with_ties() {
    let mut rng = Rng::new(11);
    check(40, 33, &messy_grid(&mut rng, 40, 33, 4));
}

#[test]
fn an_empty_filtration_in_range_is_one_range_of_nothing() {
    // Every cell at 0 after clamping: no threshold in (0, 1] retains anything.
    let d = clamped_diagram(3, 2, &[-0.5, 0.0, -2.0, 0.0, 0.0, -0.1]);
    assert_eq!(
        d.ranges(),
        vec![BettiRange {
            at_most: 1.0,
            above: 0.0,
            b0: 0,
            b1: 0
        }]
    );
    assert_eq!(d.widest_range(1, 0), None);
}
