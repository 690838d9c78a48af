//! Data-driven and property tests of `winding`: the fast form against the direct sum.

use glam::DVec2;
use proptest::prelude::*;
use winding::{Soup, SoupOptions, Weld};

/// Tolerance of fast against direct evaluation, in winding-number units.
const AGREEMENT: f64 = 1e-12;

fn check_agreement(soup: &Soup, points: &[DVec2]) {
    let fast = soup.winding_numbers(points);
    for (p, w) in points.iter().zip(fast) {
        let direct = soup.winding_number_direct(*p);
        assert!(
            (w - direct).abs() <= AGREEMENT,
            "at {p}: fast {w} vs direct {direct}"
        );
        assert!(w.is_finite());
    }
}

fn polyline() -> impl Strategy<Value = Vec<DVec2>> {
    (2usize..8, any::<bool>()).prop_flat_map(|(n, closed)| {
        prop::collection::vec((-4i32..=4, -4i32..=4), n).prop_map(move |pts| {
            // Quarter-unit lattice coordinates: many exact ties on rows and vertices.
            let mut line: Vec<DVec2> = pts
                .iter()
                .map(|&(x, y)| DVec2::new(x as f64 * 0.25, y as f64 * 0.25))
                .collect();
            if closed {
                line.push(line[0]);
            }
            line
        })
    })
}

fn query_points() -> impl Strategy<Value = Vec<DVec2>> {
    prop::collection::vec(
        prop_oneof![
            // On the lattice: on rows through vertices, often on the curve itself.
            ((-5i32..=5), (-5i32..=5))
                .prop_map(|(x, y)| DVec2::new(x as f64 * 0.25, y as f64 * 0.25)),
            ((-1.2f64..1.2), (-1.2f64..1.2)).prop_map(|(x, y)| DVec2::new(x, y)),
        ],
        1..24,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn fast_equals_direct_on_random_soups(
        lines in prop::collection::vec(polyline(), 1..6),
        points in query_points(),
        weld in any::<bool>(),
    ) {
        let options = SoupOptions { weld: if weld { Weld::Absolute(0.3) } else { Weld::None } };
        let (soup, _) = Soup::from_polylines_with(&lines, &options).unwrap();
        check_agreement(&soup, &points);
    }
}

#[test]
fn flipping_negates_the_winding_number() {
    let ring = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(3.0, 0.0),
        DVec2::new(3.0, 1.0),
        DVec2::new(0.5, 2.0),
    ];
    let (soup, _) = Soup::from_polylines(&[ring]).unwrap();
    let flipped = soup.flipped();
    for p in [
        DVec2::new(1.0, 0.5),
        DVec2::new(-1.0, 3.0),
        DVec2::new(2.0, 1.2),
    ] {
        assert!((soup.winding_number(p) + flipped.winding_number(p)).abs() < AGREEMENT);
    }
}

#[test]
fn many_open_ends_use_the_tree_and_still_agree() {
    // 3000 separate segments: every segment is its own chain, 6000 open ends.
    let mut state = 12345u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let lines: Vec<Vec<DVec2>> = (0..3000)
        .map(|_| {
            let a = DVec2::new(next() * 10.0, next() * 10.0);
            vec![a, a + DVec2::new(next() - 0.5, next() - 0.5) * 0.3]
        })
        .collect();
    let (soup, _) = Soup::from_polylines_with(&lines, &SoupOptions { weld: Weld::None }).unwrap();
    assert_eq!(soup.stats().open_ends, 6000);
    let points: Vec<DVec2> = (0..300)
        .map(|k| {
            DVec2::new(
                (k as f64 * 0.731) % 11.0 - 0.5,
                (k as f64 * 0.377) % 11.0 - 0.5,
            )
        })
        .collect();
    check_agreement(&soup, &points);
}

#[test]
fn far_from_the_origin_precision_is_kept() {
    let o = DVec2::new(1e9, -3e9);
    let ring: Vec<DVec2> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)]
        .iter()
        .map(|&(x, y)| o + DVec2::new(x, y))
        .collect();
    let (soup, _) = Soup::from_polylines(&[ring]).unwrap();
    assert_eq!(soup.winding_number(o + DVec2::new(0.5, 0.5)), 1.0);
    assert_eq!(soup.winding_number(o + DVec2::new(1.5, 0.5)), 0.0);
}

#[test]
fn messy_chesapeake_probes_have_the_intended_inside() {
    let soup = load_soup("chesapeake_lite_messy.txt");
    let probes = std::fs::read_to_string(fixture("chesapeake_lite_probes.csv")).unwrap();
    let mut points = Vec::new();
    let mut expected = Vec::new();
    for line in probes.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|t| t.parse().unwrap()).collect();
        points.push(DVec2::new(f[0], f[1]));
        expected.push(f[2]);
    }
    let w = soup.winding_numbers(&points);
    for ((p, got), want) in points.iter().zip(&w).zip(&expected) {
        // Messy data: near gaps the value is fractional; probes are >= 0.5 km from the shore.
        assert!((got - want).abs() < 0.5, "probe {p}: {got} vs {want}");
    }
    check_agreement(&soup, &points[..20]);
}

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(name)
}

fn load_soup(name: &str) -> Soup {
    let text = std::fs::read_to_string(fixture(name)).unwrap();
    let lines = winding::text::parse_polylines(&text).unwrap();
    Soup::from_polylines(&lines).unwrap().0
}
