//! Reports of small fits as snapshots: a ring with a hole, two squares meeting at a corner
//! (a kept pinch point, and the same split), the letter A from the glyphs.

use glam::DVec2;
use meshfit::{FitOptions, SoupInterface};
use quadout::{DefectOptions, PinchResolution};
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::Soup;

use crate::util;

fn report(polylines: &[Vec<DVec2>], grid: Grid, pinches: PinchResolution) -> String {
    let (soup, _) = Soup::from_polylines(polylines).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    let mask: bitvec::vec::BitVec = vf.values().iter().map(|&f| f >= 0.5).collect();
    let defects = DefectOptions {
        pinches,
        min_component_cells: 0,
    };
    let (stair, found) = quadout::build_mesh(&grid, &mask, Some(vf.values()), &defects).unwrap();
    let iface = SoupInterface::new(&soup, &grid);
    let options = FitOptions {
        exact_area: Some(vf.values().iter().sum::<f64>() * grid.cell_area()),
        ..FitOptions::default()
    };
    let fitted = meshfit::fit(&stair, &iface, &options).unwrap();
    format!(
        "{found}\nstaircase: {} nodes, {} elements\n{}",
        stair.num_nodes(),
        stair.num_elements(),
        fitted.report
    )
}

#[test]
fn ring_with_a_hole() {
    let ring = vec![
        util::ellipse(DVec2::ZERO, 1.0, 1.0, 0.0, 1024),
        util::ellipse(DVec2::new(0.1, 0.05), 0.45, 0.45, 0.0, 1024)
            .into_iter()
            .rev()
            .collect(),
    ];
    let grid = util::grid_over(
        BBox::from_points(ring[0].iter().copied()),
        0.125,
        DVec2::new(0.3, 0.6),
    );
    insta::assert_snapshot!(report(&ring, grid, PinchResolution::Keep));
}

fn squares() -> Vec<Vec<DVec2>> {
    let sq = |x: f64, y: f64| {
        vec![
            DVec2::new(x, y),
            DVec2::new(x + 1.0, y),
            DVec2::new(x + 1.0, y + 1.0),
            DVec2::new(x, y + 1.0),
            DVec2::new(x, y),
        ]
    };
    vec![sq(0.0, 0.0), sq(1.0, 1.0)]
}

#[test]
fn squares_meeting_at_a_kept_pinch() {
    let grid = Grid::new(BBox::new(DVec2::splat(-0.5), DVec2::splat(2.5)), 12, 12).unwrap();
    insta::assert_snapshot!(report(&squares(), grid, PinchResolution::Keep));
}

#[test]
fn squares_meeting_at_a_split_pinch() {
    let grid = Grid::new(BBox::new(DVec2::splat(-0.5), DVec2::splat(2.5)), 12, 12).unwrap();
    insta::assert_snapshot!(report(&squares(), grid, PinchResolution::Split));
}

#[test]
fn letter_a() {
    // The first two rings of the glyphs file: the A and its counter.
    let glyphs = util::read_polylines(&util::fixture("glyphs_sans_clean.txt"));
    let a = glyphs[..2].to_vec();
    let grid = Grid::new(
        BBox::new(DVec2::new(0.0, -2.0), DVec2::new(70.0, 76.0)),
        35,
        39,
    )
    .unwrap();
    insta::assert_snapshot!(report(&a, grid, PinchResolution::Keep));
}

// With the `serde` feature the report and options serialize (the CLI's `--json`).
#[cfg(feature = "serde")]
#[test]
fn report_serializes() {
    let ring = vec![util::ellipse(DVec2::ZERO, 1.0, 1.0, 0.0, 512)];
    let grid = util::grid_over(
        BBox::from_points(ring[0].iter().copied()),
        0.25,
        DVec2::new(0.3, 0.6),
    );
    let case = util::fit_soup(&ring, grid, 0.5, &FitOptions::default());
    let json = serde_json::to_value(&case.fitted.report).unwrap();
    assert_eq!(json["betti"], serde_json::json!([1, 0]));
    assert!(json["quality"]["min_scaled_jacobian"].as_f64().unwrap() > 0.5);
    let options: FitOptions =
        serde_json::from_value(serde_json::to_value(FitOptions::default()).unwrap()).unwrap();
    assert_eq!(options, FitOptions::default());
}
