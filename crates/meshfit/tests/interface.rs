//! The interfaces against independent computations: the soup's level against the direct
//! winding-number sum, its crossings against dense sampling of the direct sum, the
//! fraction reconstruction's order on a circle, corners on shapes with known corners.

use glam::DVec2;
use meshfit::{FractionInterface, Interface, SoupInterface};
use proptest::prelude::*;
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::Soup;

use crate::util;

/// Checks `iface` on the path `a → b` against the direct sum sampled at `k + 1` points:
/// every sample interval whose ends differ in sign holds a crossing, and every crossing on
/// a straight piece lies on it.
fn check_path(soup: &Soup, iface: &SoupInterface, a: DVec2, b: DVec2, k: usize, h: f64) {
    let mut out = Vec::new();
    iface.crossings(a, b, false, &mut out);
    let level = |p: DVec2| soup.winding_number_direct(p) - 0.5;
    let mut prev = level(a);
    for s in 1..=k {
        let (t0, t1) = ((s - 1) as f64 / k as f64, s as f64 / k as f64);
        let g = level(a + t1 * (b - a));
        if prev != 0.0 && g != 0.0 && (g > 0.0) != (prev > 0.0) {
            assert!(
                out.iter().any(|c| c.t >= t0 - 1e-9 && c.t <= t1 + 1e-9),
                "sign change in [{t0}, {t1}] of {a} -> {b} missed: {out:?}"
            );
        }
        prev = g;
    }
    for c in &out {
        if let Some((p0, p1)) = c.piece {
            let d = winding::Segment::new(p0, p1).distance_to(c.point);
            assert!(d <= 1e-12 * h, "crossing {c:?} is {d:e} off its piece");
        }
        assert!(c.point.distance(a + c.t * (b - a)) <= 1e-9 * h);
    }
}

#[test]
fn crossings_of_messy_chesapeake_match_the_direct_sum() {
    let lines = util::read_polylines(&util::fixture("chesapeake_lite_messy.txt"));
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let grid = Grid::new(soup.bbox(), 128, 128).unwrap();
    let iface = SoupInterface::new(&soup, &grid);
    let h = grid.cell_size().min_element();
    // Paths of two cells along and across the grid and diagonally, all over the box,
    // sampled at 1/40 of their length.
    let bb = soup.bbox();
    for k in 0..300 {
        let f = DVec2::new((k as f64 * 0.618_034) % 1.0, (k as f64 * 0.414_214) % 1.0);
        let a = bb.min + f * bb.size();
        let dir = DVec2::from_angle(k as f64 * 0.7);
        check_path(&soup, &iface, a, a + 2.0 * h * dir, 40, h);
    }
}

// The soup's projection (one winding count for the side and the walk) is the provided
// method's answer: the level's side, then the first crossing that way.
#[test]
fn projection_is_the_level_and_the_first_crossing() {
    let lines = util::read_polylines(&util::fixture("chesapeake_lite_messy.txt"));
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let grid = Grid::new(soup.bbox(), 128, 128).unwrap();
    let iface = SoupInterface::new(&soup, &grid);
    let h = grid.cell_size().length();
    let by_level = |p: DVec2, n: DVec2, reach: f64| {
        let g = iface.level(p);
        if g == 0.0 {
            return Some(p);
        }
        let b = if g > 0.0 {
            p + reach * n
        } else {
            p - reach * n
        };
        iface.crossing(p, b).map(|c| c.point)
    };
    let bb = soup.bbox();
    let mut found = 0;
    // Points all over the box, and near the open ends (where the chords count).
    let ends: Vec<DVec2> = soup
        .local_open_ends()
        .iter()
        .map(|&(q, _)| q + soup.origin())
        .collect();
    for k in 0..4000 {
        let f = DVec2::new((k as f64 * 0.618_034) % 1.0, (k as f64 * 0.414_214) % 1.0);
        let p = if k % 2 == 0 {
            bb.min + f * bb.size()
        } else {
            ends[k % ends.len()] + 2.0 * h * (f - DVec2::splat(0.5))
        };
        let n = DVec2::from_angle(k as f64 * 0.7);
        let got = iface.project_along(p, n, h);
        assert_eq!(got, by_level(p, n, h), "{p} along {n}");
        found += usize::from(got.is_some());
    }
    assert!(found > 500, "{found} projections found");
}

#[test]
fn level_is_the_winding_number_minus_a_half() {
    let lines = util::read_polylines(&util::fixture("chesapeake_lite_messy.txt"));
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let grid = Grid::new(soup.bbox(), 64, 64).unwrap();
    let iface = SoupInterface::new(&soup, &grid);
    let bb = soup.bbox();
    for k in 0..2000 {
        let f = DVec2::new((k as f64 * 0.754_877) % 1.0, (k as f64 * 0.569_840) % 1.0);
        let p = bb.min + f * bb.size();
        let direct = soup.winding_number_direct(p) - 0.5;
        let got = iface.level(p);
        assert!((got - direct).abs() < 1e-9, "{p}: {got} vs {direct}");
    }
}

#[test]
fn on_an_edge_of_a_clean_ring_the_level_is_zero_and_a_crossing() {
    let square = vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(2.0, 2.0),
        DVec2::new(0.0, 2.0),
        DVec2::new(0.0, 0.0),
    ];
    let (soup, _) = Soup::from_polylines(&[square]).unwrap();
    let grid = Grid::new(BBox::new(DVec2::splat(-1.0), DVec2::splat(3.0)), 8, 8).unwrap();
    let iface = SoupInterface::new(&soup, &grid);
    for p in [
        DVec2::new(1.0, 0.0),
        DVec2::new(2.0, 0.7),
        DVec2::new(0.3, 2.0),
    ] {
        assert_eq!(iface.level(p), 0.0);
        let c = iface.crossing(p, p + DVec2::new(0.1, 0.3)).unwrap();
        assert_eq!((c.point, c.t), (p, 0.0));
    }
    // A path along an edge, exactly on it: still decided, by perturbation.
    let c = iface
        .crossing(DVec2::new(0.5, 1.0), DVec2::new(0.5, -1.0))
        .unwrap();
    assert!((c.point - DVec2::new(0.5, 0.0)).length() < 1e-9);
    // The corners, turning by 90 degrees, material 90 degrees.
    let corners = iface.corners(40.0);
    assert_eq!(corners.len(), 4, "{corners:?}");
    for c in corners {
        assert!((c.turn_degrees - 90.0).abs() < 1e-9 && (c.material_degrees - 90.0).abs() < 1e-9);
    }
}

#[test]
fn a_circle_has_no_corners_and_a_rotated_star_has_its_own() {
    let grid = Grid::new(BBox::new(DVec2::splat(-2.0), DVec2::splat(2.0)), 32, 32).unwrap();
    let circle = util::ellipse(DVec2::ZERO, 1.0, 1.0, 0.0, 2048);
    let (soup, _) = Soup::from_polylines(&[circle]).unwrap();
    assert!(SoupInterface::new(&soup, &grid).corners(10.0).is_empty());
    // A five-pointed star: 5 convex tips (36 degrees) and 5 reflex corners (252 degrees).
    let star: Vec<DVec2> = (0..=10)
        .map(|k| {
            let r = if k % 2 == 0 { 1.5 } else { 0.6 };
            DVec2::from_angle(0.3 + (k % 10) as f64 * std::f64::consts::TAU / 10.0) * r
        })
        .collect();
    let (soup, _) = Soup::from_polylines(&[star]).unwrap();
    let corners = SoupInterface::new(&soup, &grid).corners(40.0);
    assert_eq!(corners.len(), 10, "{corners:?}");
    let convex = corners
        .iter()
        .filter(|c| c.material_degrees < 180.0)
        .count();
    assert_eq!(convex, 5);
}

// The fraction reconstruction: boundary nodes of meshes fitted to it land on the circle to
// O(h²).
#[test]
fn fraction_interface_is_second_order_on_a_circle() {
    let r = 1.0;
    let ring = util::ellipse(DVec2::new(0.0123, 0.0456), r, r, 0.0, 8192);
    let (soup, _) = Soup::from_polylines(std::slice::from_ref(&ring)).unwrap();
    let mut errors = Vec::new();
    for cells in [8.0, 16.0, 32.0, 64.0, 128.0] {
        let h = r / cells;
        let grid = util::grid_over(soup.bbox(), h, DVec2::new(0.3, 0.7));
        let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
        let iface = FractionInterface::new(&vf);
        let mut worst: f64 = 0.0;
        let mut out = Vec::new();
        // Crossings of the grid lines near the circle against the exact circle.
        for k in 0..400 {
            let angle = k as f64 * 0.0157;
            let dir = DVec2::from_angle(angle);
            let centre = DVec2::new(0.0123, 0.0456);
            iface.crossings(
                centre + dir * (r - 1.5 * h),
                centre + dir * (r + 1.5 * h),
                false,
                &mut out,
            );
            assert_eq!(out.len(), 1, "R/{cells}: {out:?}");
            worst = worst.max((out[0].point.distance(centre) - r).abs());
        }
        println!(
            "fractions R/{cells}: max radial error {:.3e} ({:.4} h)",
            worst,
            worst / h
        );
        errors.push((h, worst));
    }
    let order = util::loglog_slope(&errors);
    println!("fraction interface order {order:.3}");
    assert!(order >= 1.7, "order {order}");
}

#[test]
fn fraction_interface_reproduces_a_straight_line() {
    // Half-plane below the line through (0.3, 0.2) at 23 degrees, clipped to a big square.
    let dir = DVec2::from_angle(23f64.to_radians());
    let p = DVec2::new(0.3, 0.2);
    let big = 50.0;
    let poly = vec![
        p - big * dir,
        p - big * dir - big * dir.perp(),
        p + big * dir - big * dir.perp(),
        p + big * dir,
        p - big * dir,
    ];
    let (soup, _) = Soup::from_polylines(&[poly]).unwrap();
    let grid = Grid::new(BBox::new(DVec2::splat(-2.0), DVec2::splat(2.0)), 20, 20).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    let iface = FractionInterface::new(&vf);
    for k in 0..50 {
        let q = p + dir * (k as f64 * 0.05 - 1.2);
        let c = iface
            .crossing(q - 0.15 * dir.perp(), q + 0.15 * dir.perp())
            .unwrap();
        let off = (c.point - p).perp_dot(dir).abs();
        assert!(off < 1e-9, "{q}: {off:e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    // Random rings with gaps and overlaps: every crossing found is where the direct sum
    // changes sign, and no sign change between samples is missed.
    #[test]
    fn crossings_agree_with_the_direct_sum(rings in util::rings(), seed in 0u64..1000) {
        let (soup, _) = Soup::from_polylines(&rings).unwrap();
        let grid = Grid::new(BBox::new(DVec2::splat(-3.0), DVec2::splat(3.0)), 24, 24).unwrap();
        let iface = SoupInterface::new(&soup, &grid);
        let h = 0.25;
        for k in 0..20 {
            let s = (seed * 31 + k) as f64;
            let a = DVec2::new((s * 0.618_034) % 1.0, (s * 0.414_214) % 1.0) * 5.0 - DVec2::splat(2.5);
            let b = a + DVec2::from_angle(s * 1.3) * 0.6;
            check_path(&soup, &iface, a, b, 60, h);
        }
    }
}
