//! Projection where a kept cell sticks out of the material by more than half its width:
//! the convex corners of its outer side project along their diagonals past each other, and
//! the side would fold. A slab with one rectangular bump on cells twice as tall as wide,
//! over the whole range of bump heights that keeps the bump's cell and makes it stick out
//! (fraction from 0.51 to 0.99) and bump widths (from just over the cell to just under
//! the width at which its neighbours would be kept).

use glam::DVec2;
use meshfit::FitOptions;
use vfgrid::{BBox, Grid};

use crate::util;

/// The slab `[0, 10] × [0, 2]` and the bump `[5 − a, 6 + a] × [2, 2 + s]`, one closed ring.
fn slab_with_bump(a: f64, s: f64) -> Vec<DVec2> {
    [
        (0.0, 0.0),
        (10.0, 0.0),
        (10.0, 2.0),
        (6.0 + a, 2.0),
        (6.0 + a, 2.0 + s),
        (5.0 - a, 2.0 + s),
        (5.0 - a, 2.0),
        (0.0, 2.0),
        (0.0, 0.0),
    ]
    .map(|(x, y)| DVec2::new(x, y))
    .to_vec()
}

#[test]
fn a_cell_sticking_out_by_more_than_half_its_width_keeps_its_side_on_the_interface() {
    // Cells 1 wide and 2 tall over [−1, 11] × [−2, 6]: the bump's cell is [5, 6] × [2, 4],
    // its fraction s / 2 (kept for s >= 1), its neighbours' a·s / 2 < 0.5 (not kept).
    let grid = Grid::new(
        BBox::new(DVec2::new(-1.0, -2.0), DVec2::new(11.0, 6.0)),
        12,
        4,
    )
    .unwrap();
    let options = FitOptions::default();
    let mut failures = Vec::new();
    for a in [0.05, 0.2, 0.35, 0.45] {
        for k in 1..=49 {
            let s = 1.0 + 0.02 * k as f64 - 0.01;
            let ring = slab_with_bump(a, s);
            let case = util::fit_soup(&[ring], grid, 0.5, &options);
            let report = &case.fitted.report;
            let b = &report.boundary;
            // Every boundary node on the interface (none relaxed, none unprojected), the
            // bump's top side among them: the outer side moved down onto y = 2 + s.
            let top = case
                .fitted
                .mesh
                .nodes()
                .iter()
                .filter(|p| (p.y - (2.0 + s)).abs() < 1e-9 && p.x > 5.0 - a - 1e-9)
                .filter(|p| p.x < 6.0 + a + 1e-9)
                .count();
            if b.relaxed_total > 0 || !b.unprojected.is_empty() || b.max_distance > 1e-9 || top < 4
            {
                failures.push(format!(
                    "a = {a}, s = {s:.2}: {} relaxed, {} unprojected, max distance {:.2e}, \
                     {top} nodes on the bump's top",
                    b.relaxed_total,
                    b.unprojected.len(),
                    b.max_distance
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
