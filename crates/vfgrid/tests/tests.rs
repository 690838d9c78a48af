//! Tests of `vfgrid`: exact fractions against independent computations.

use glam::DVec2;
use proptest::prelude::*;
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::{Soup, SoupOptions, Weld};

/// Relative agreement of exact fractions with an independent clipped-area computation.
const CLIPPED_AREA_AGREEMENT: f64 = 1e-12;

/// Signed area of a ring clipped to a box (Sutherland–Hodgman, independent of `winding`).
fn clipped_area(ring: &[DVec2], b: &BBox) -> f64 {
    let mut poly: Vec<DVec2> = ring[..ring.len() - 1].to_vec();
    type Inside = fn(DVec2, &BBox) -> bool;
    let edges: [(Inside, usize, bool); 4] = [
        (|p, b| p.x >= b.min.x, 0, false),
        (|p, b| p.x <= b.max.x, 0, true),
        (|p, b| p.y >= b.min.y, 1, false),
        (|p, b| p.y <= b.max.y, 1, true),
    ];
    for (inside, axis, is_max) in edges {
        let bound = match (axis, is_max) {
            (0, false) => b.min.x,
            (0, true) => b.max.x,
            (_, false) => b.min.y,
            (_, true) => b.max.y,
        };
        let mut out = Vec::new();
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            let (pin, qin) = (inside(p, b), inside(q, b));
            let cut = || {
                let (pa, qa) = if axis == 0 { (p.x, q.x) } else { (p.y, q.y) };
                let t = (bound - pa) / (qa - pa);
                p + t * (q - p)
            };
            if pin {
                out.push(p);
                if !qin {
                    out.push(cut());
                }
            } else if qin {
                out.push(cut());
            }
        }
        poly = out;
        if poly.is_empty() {
            return 0.0;
        }
    }
    0.5 * (0..poly.len())
        .map(|k| poly[k].perp_dot(poly[(k + 1) % poly.len()]))
        .sum::<f64>()
}

fn ring_strategy() -> impl Strategy<Value = Vec<DVec2>> {
    // Star-shaped rings around a random centre (possibly self-touching when radii vary).
    (3usize..12, -1.0f64..1.0, -1.0f64..1.0, any::<bool>()).prop_flat_map(|(n, cx, cy, ccw)| {
        prop::collection::vec(0.2f64..2.0, n).prop_map(move |radii| {
            let mut ring: Vec<DVec2> = radii
                .iter()
                .enumerate()
                .map(|(k, &r)| {
                    let a = std::f64::consts::TAU * k as f64 / radii.len() as f64;
                    DVec2::new(cx + r * a.cos(), cy + r * a.sin())
                })
                .collect();
            if !ccw {
                ring.reverse();
            }
            ring.push(ring[0]);
            ring
        })
    })
}

fn grid_strategy() -> impl Strategy<Value = Grid> {
    (
        1usize..9,
        1usize..9,
        0.1f64..1.0,
        0.1f64..1.0,
        -0.5f64..0.5,
        -0.5f64..0.5,
    )
        .prop_map(|(nx, ny, hx, hy, ox, oy)| {
            Grid::from_origin(DVec2::new(-2.5 + ox, -2.5 + oy), DVec2::new(hx, hy), nx, ny).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]

    #[test]
    fn exact_fractions_of_closed_rings_equal_clipped_areas(
        rings in prop::collection::vec(ring_strategy(), 1..3),
        grid in grid_strategy(),
    ) {
        let (soup, _) = Soup::from_polylines(&rings).unwrap();
        let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                let cell = grid.cell_bbox(i, j);
                let want: f64 =
                    rings.iter().map(|r| clipped_area(r, &cell)).sum::<f64>() / grid.cell_area();
                let got = vf.get(i, j);
                prop_assert!(
                    (got - want).abs() <= CLIPPED_AREA_AGREEMENT * want.abs().max(1.0),
                    "cell ({}, {}): exact {} vs clipped {}", i, j, got, want
                );
            }
        }
    }
}

#[test]
fn fractions_times_cell_area_sum_to_the_polygon_area() {
    let ring: Vec<DVec2> = (0..=37)
        .map(|k| {
            let a = std::f64::consts::TAU * (k % 37) as f64 / 37.0;
            let r = 1.0 + 0.3 * (5.0 * a).sin();
            DVec2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let (soup, _) = Soup::from_polylines(&[ring]).unwrap();
    let grid = Grid::new(BBox::new(DVec2::splat(-1.5), DVec2::splat(1.5)), 37, 23).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    let total: f64 = vf.values().iter().sum::<f64>() * grid.cell_area();
    assert!((total - soup.stats().signed_area).abs() < 1e-12 * soup.stats().signed_area);
}

fn open_soup() -> Soup {
    // A square with three gaps, one overlap and a stray open chain.
    let lines = vec![
        vec![
            DVec2::new(0.1, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 0.9),
        ],
        vec![
            DVec2::new(2.0, 1.2),
            DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0),
        ],
        vec![DVec2::new(0.0, 2.1), DVec2::new(0.0, 0.05)],
        vec![DVec2::new(0.5, 1.0), DVec2::new(1.5, 1.3)],
    ];
    Soup::from_polylines_with(&lines, &SoupOptions { weld: Weld::None })
        .unwrap()
        .0
}

#[test]
fn exact_fractions_of_open_soups_match_fine_quadrature_of_the_direct_sum() {
    let soup = open_soup();
    let grid = Grid::new(BBox::new(DVec2::splat(-0.35), DVec2::splat(2.45)), 7, 7).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    // Midpoint quadrature of the direct winding number, 80 × 80 per cell. The integrand jumps
    // across segments, so the quadrature error is O(h_sample): a loose independent check.
    let n = 80;
    for j in 0..grid.ny() {
        for i in 0..grid.nx() {
            let cell = grid.cell_bbox(i, j);
            let h = cell.size() / n as f64;
            let mut sum = 0.0;
            for a in 0..n {
                for b in 0..n {
                    let p = cell.min + DVec2::new((a as f64 + 0.5) * h.x, (b as f64 + 0.5) * h.y);
                    sum += soup.winding_number_direct(p);
                }
            }
            let numeric = sum / (n * n) as f64;
            assert!(
                (vf.get(i, j) - numeric).abs() < 5e-3,
                "cell ({i}, {j}): exact {} vs quadrature {numeric}",
                vf.get(i, j)
            );
        }
    }
}

#[test]
fn sampled_fractions_converge_to_exact_ones() {
    let soup = open_soup();
    let grid = Grid::new(BBox::new(DVec2::splat(-0.35), DVec2::splat(2.45)), 7, 7).unwrap();
    let exact = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    let max_error = |k: usize| {
        let s = VolumeFractions::compute(&soup, &grid, Method::Sampled { k }).unwrap();
        s.values()
            .iter()
            .zip(exact.values())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let errors: Vec<f64> = [2, 8, 32, 128].iter().map(|&k| max_error(k)).collect();
    for w in errors.windows(2) {
        assert!(w[1] < w[0], "sampling error does not shrink: {errors:?}");
    }
    assert!(errors[3] < 0.01, "{errors:?}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let soup = open_soup();
    let grid = Grid::new(BBox::new(DVec2::splat(-0.35), DVec2::splat(2.45)), 64, 48).unwrap();
    for method in [Method::Exact, Method::Sampled { k: 3 }] {
        let many = VolumeFractions::compute(&soup, &grid, method).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| VolumeFractions::compute(&soup, &grid, method).unwrap());
        assert!(
            many.values()
                .iter()
                .zip(one.values())
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}

#[test]
fn messy_chesapeake_runs_at_1024_squared_cells() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/real/chesapeake_lite_messy.txt"),
    )
    .unwrap();
    let lines = winding::text::parse_polylines(&text).unwrap();
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let grid = Grid::new(soup.bbox(), 1024, 1024).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    assert!(vf.values().iter().all(|v| v.is_finite()));
    // The water is about 40 % of the box; overlaps and gaps move it by little.
    let water = vf.values().iter().sum::<f64>() * grid.cell_area();
    let box_area = grid.bbox().size().x * grid.bbox().size().y;
    assert!(
        water > 0.2 * box_area && water < 0.8 * box_area,
        "{water} of {box_area}"
    );
    // Open ends make the winding number fractional everywhere, but far from every gap the
    // chord term is small: most cells are within 1 % of 0 or 1.
    let near_integer = vf
        .values()
        .iter()
        .filter(|v| (*v - v.round()).abs() < 1e-2)
        .count();
    assert!(near_integer > vf.values().len() / 2);
}

#[test]
fn tiled_chord_expansions_match_per_cell_closed_forms() {
    // Large enough for tiles far from every chord (local expansions), anisotropic cells.
    let soup = open_soup();
    let grid = Grid::new(
        BBox::new(DVec2::new(-3.0, -2.0), DVec2::new(5.0, 4.0)),
        200,
        130,
    )
    .unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    let integrator = winding::ChordIntegrator::new(&soup, grid.cell_size());
    let o = soup.origin();
    let mut worst: f64 = 0.0;
    for j in 0..grid.ny() {
        for i in 0..grid.nx() {
            let b = grid.cell_bbox(i, j);
            let local = BBox::new(b.min - o, b.max - o);
            let crossing: f64 = soup
                .local_closed_loops()
                .iter()
                .map(|s| winding::integrals::crossing_area(s, &local))
                .sum();
            let chord = integrator.integral(&local) / std::f64::consts::TAU;
            let want = (crossing + chord) / (local.size().x * local.size().y);
            worst = worst.max((vf.get(i, j) - want).abs());
        }
    }
    assert!(worst < 1e-12, "largest difference {worst:e}");
}
