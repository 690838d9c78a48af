//! Projection where kept cells stick out of the material by more than half their width:
//! the convex corners of their outer side project along their diagonals past each other,
//! and the outer side would fold. A slab with one rectangular bump, over the whole range of
//! bump heights that keeps the bump's cells and makes them stick out (fraction from just
//! over 0.5 to just under 1) and of bump widths (from just over the cells to just under the
//! width at which their neighbours would be kept):
//! - one cell wide, on cells twice as tall as wide (one side folds);
//! - two cells wide, on cells four times as tall as wide (both of the outer sides fold
//!   once the top moves down by more than a cell width: two folded sides in a row).

use glam::DVec2;
use meshfit::FitOptions;
use vfgrid::{BBox, Grid};

use crate::util;

/// The slab `[0, 10] × [bottom, 2]` and the bump `[5 − a, 5 + w + a] × [2, 2 + s]`, one
/// closed ring.
fn slab_with_bump(bottom: f64, w: f64, a: f64, s: f64) -> Vec<DVec2> {
    [
        (0.0, bottom),
        (10.0, bottom),
        (10.0, 2.0),
        (5.0 + w + a, 2.0),
        (5.0 + w + a, 2.0 + s),
        (5.0 - a, 2.0 + s),
        (5.0 - a, 2.0),
        (0.0, 2.0),
        (0.0, bottom),
    ]
    .map(|(x, y)| DVec2::new(x, y))
    .to_vec()
}

/// Fits the bump of `w` cells 1 wide and `hy` tall (the row above the slab's top, y = 2)
/// for every `a` and fraction `s / hy` in (0.5, 1), and lists the cases where a boundary
/// node is relaxed or unprojected, off the interface, or the bump's top has fewer than
/// the `w + 1` nodes of the cells' outer sides on it (more where the sides are split).
fn failures(w: usize, hy: f64) -> Vec<String> {
    // Cells over [−1, 11] × [2 − 2 hy, 2 + hy]: the slab's row is [2 − hy, 2], the bump's
    // [2, 2 + hy]; the slab's cells are kept (fraction 3/4), the bump's (s / hy >= 1/2) and
    // not their neighbours (a·s / hy < 1/2).
    let grid = Grid::new(
        BBox::new(DVec2::new(-1.0, 2.0 - 2.0 * hy), DVec2::new(11.0, 2.0 + hy)),
        12,
        3,
    )
    .unwrap();
    let bottom = 2.0 - 0.75 * hy;
    let options = FitOptions::default();
    let mut out = Vec::new();
    for a in [0.05, 0.2, 0.35, 0.45] {
        for k in 0..49 {
            let s = hy * (0.51 + 0.01 * k as f64);
            let ring = slab_with_bump(bottom, w as f64, a, s);
            let case = util::fit_soup(&[ring], grid, 0.5, &options);
            let b = &case.fitted.report.boundary;
            let top = case
                .fitted
                .mesh
                .nodes()
                .iter()
                .filter(|p| (p.y - (2.0 + s)).abs() < 1e-9)
                .filter(|p| p.x > 5.0 - a - 1e-9 && p.x < 5.0 + w as f64 + a + 1e-9)
                .count();
            if b.relaxed_total > 0
                || !b.unprojected.is_empty()
                || b.max_distance > 1e-9
                || top < w + 1
            {
                out.push(format!(
                    "{w} cell(s) {hy} tall, a = {a}, s = {s:.2}: {} relaxed, {} unprojected, \
                     max distance {:.2e}, {top} nodes on the bump's top",
                    b.relaxed_total,
                    b.unprojected.len(),
                    b.max_distance
                ));
            }
        }
    }
    out
}

#[test]
fn a_cell_sticking_out_by_more_than_half_its_width_keeps_its_side_on_the_interface() {
    let failures = failures(1, 2.0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn two_cells_whose_outer_sides_both_fold_keep_them_on_the_interface() {
    let failures = failures(2, 4.0);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
