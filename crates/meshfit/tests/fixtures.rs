//! The real fixtures: the glyphs at the topology of the clean text, chosen from the diagram
//! as `--betti` does, and messy Chesapeake at threshold 0.5. Quality floor 0.3, the Betti
//! numbers chosen, the boundary near the *clean* curves, the area near the clean area.

use glam::DVec2;
use meshfit::FitOptions;
use vfgrid::{Grid, Method, VolumeFractions};
use winding::Soup;

use crate::util;

fn options() -> FitOptions {
    FitOptions {
        min_quality: 0.3,
        hausdorff: true,
        ..FitOptions::default()
    }
}

/// The clean glyphs' Betti numbers at 0.5 on a fine grid (h = 0.25 units, strokes are about
/// 13 units wide): the topology the text has.
fn glyph_topology(lines: &[Vec<DVec2>]) -> [usize; 2] {
    let (soup, _) = Soup::from_polylines(lines).unwrap();
    let grid = Grid::new(soup.bbox(), 1850, 380).unwrap();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
    dualcomplex::persistence(&vf).unwrap().betti(0.5)
}

// The glyphs on grids from 160 x 40 (cells of 2.9 x 2.4 units, strokes about five cells
// wide) to 480 x 120, each at the threshold --betti chooses for the clean topology (0.5
// there), and on 120 x 30 (the pipeline tests' grid), where the widest range with the
// clean topology is around 0.33: cells a third full are kept, the hole wedges of & @ g %
// close up in the staircase and the fitted boundary must leave them (a weaker area bound
// below).
#[test]
fn glyphs_at_the_clean_topology() {
    let path = util::fixture("glyphs_sans_clean.txt");
    let lines = util::read_polylines(&path);
    let target = glyph_topology(&lines);
    assert_eq!(
        target,
        [8, 8],
        "A g 8 & @ %: 8 components (% has 3), 8 holes"
    );
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let clean_area = soup.stats().signed_area;
    let mut failures = Vec::new();
    for (nx, ny) in [(120, 30), (160, 40), (240, 60), (480, 120)] {
        let coarse = nx == 120;
        let grid = Grid::new(soup.bbox(), nx, ny).unwrap();
        let h = grid.cell_size().min_element();
        let vf = VolumeFractions::compute(&soup, &grid, Method::Exact).unwrap();
        let t = util::threshold_for_betti(&vf, target).expect("the clean topology is achievable");
        let case = util::fit_soup(&lines, grid, t, &options());
        let report = &case.fitted.report;
        let curves = util::Curves::new(&lines, h);
        let fitted = util::fidelity(&case.fitted.mesh, &curves, clean_area, h);
        let stair = util::fidelity(&case.staircase, &curves, clean_area, h);
        let min_sj = report.quality.min_scaled_jacobian.unwrap();
        println!(
            "glyphs {nx}x{ny} at t = {t:.4}: min SJ {min_sj:.3}, p99 {:.3} h (staircase {:.3} h), \
             area {:+.3}% (staircase {:+.3}%), relaxed {}, Hausdorff {:.3} h",
            fitted.p99,
            stair.p99,
            100.0 * fitted.area_error,
            100.0 * stair.area_error,
            report.boundary.relaxed_total,
            report.hausdorff.as_ref().unwrap().distance / h,
        );
        assert_eq!(report.betti, target);
        assert_eq!(case.fitted.mesh.betti(), target);
        // Relaxation converged locally (the fallback to the safe mesh would pass the rest).
        assert!(!report.fell_back, "{nx}x{ny}: fell back to the safe mesh");
        if min_sj < 0.3 {
            failures.push(format!("{nx}x{ny}: min SJ {min_sj}"));
        }
        // The 0.15 h everywhere (the boundary refinement reaches it on 120 x 30 too);
        // the area within 0.3 % but on the coarse grid, whose threshold keeps cells a third
        // full.
        let (p99_bound, area_bound) = if coarse { (0.15, 0.01) } else { (0.15, 0.003) };
        if fitted.p99 > p99_bound {
            failures.push(format!("{nx}x{ny}: p99 {} h", fitted.p99));
        }
        if fitted.area_error.abs() > area_bound {
            failures.push(format!("{nx}x{ny}: area error {}", fitted.area_error));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Messy Chesapeake at threshold 0.5 against the clean coastline. `n` cells per axis over
/// the box (cells of 150/n x 325/n km, so h below is the smaller side).
fn chesapeake(messy: &str, clean: &str, n: usize) -> (util::Fidelity, util::Fidelity, f64) {
    let lines = util::read_polylines(&util::fixture(messy));
    let clean_lines = util::read_polylines(&util::fixture(clean));
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let (clean_soup, _) = Soup::from_polylines(&clean_lines).unwrap();
    let grid = Grid::new(soup.bbox(), n, n).unwrap();
    let h = grid.cell_size().min_element();
    let case = util::fit_soup(&lines, grid, 0.5, &options());
    let report = &case.fitted.report;
    let curves = util::Curves::new(&clean_lines, h);
    let area = clean_soup.stats().signed_area;
    let fitted = util::fidelity(&case.fitted.mesh, &curves, area, h);
    let stair = util::fidelity(&case.staircase, &curves, area, h);
    let min_sj = report.quality.min_scaled_jacobian.unwrap();
    println!(
        "{messy} {n}x{n}: min SJ {min_sj:.3}, Betti {:?}, p99 {:.3} h (staircase {:.3} h), \
         {:.1}% within 0.15 h (staircase {:.1}%), \
         area {:+.3}% (staircase {:+.3}%), relaxed {} of {} boundary nodes",
        report.betti,
        fitted.p99,
        stair.p99,
        100.0 * fitted.within,
        100.0 * stair.within,
        100.0 * fitted.area_error,
        100.0 * stair.area_error,
        report.boundary.relaxed_total,
        report.boundary.nodes,
    );
    assert_eq!(report.betti, case.staircase.betti());
    assert!(min_sj >= 0.3, "min SJ {min_sj}");
    assert!(!report.fell_back, "fell back to the safe mesh");
    (fitted, stair, min_sj)
}

// CI size: the simplified coastline on 256² cells.
#[test]
fn chesapeake_lite_messy() {
    let (fitted, stair, _) = chesapeake(
        "chesapeake_lite_messy.txt",
        "chesapeake_lite_clean.txt",
        256,
    );
    // Closer to the clean coast than the staircase, area within 0.3 %. The 0.15 h target
    // at the 99th percentile is not met (see the crate README): 90.9 % of the samples are
    // within it and the p99 is 0.54 of the staircase's (guards, measured 2026-12-24 after
    // the projection's unfolding, the corner range and the search's stop at the goal;
    // 86.6 % and 0.68 before them, 78 % without the boundary refinement).
    assert!(
        fitted.p99 < 0.65 * stair.p99,
        "{} vs {}",
        fitted.p99,
        stair.p99
    );
    assert!(
        fitted.area_error.abs() <= 0.003,
        "area {}",
        fitted.area_error
    );
    assert!(fitted.within >= 0.88, "{} within 0.15 h", fitted.within);
}

// The target size: the full coastline on 1024² cells. Slow in the debug profile:
// `cargo test --release -p meshfit -- --ignored`.
#[test]
#[ignore]
fn chesapeake_messy_1024() {
    let (fitted, stair, _) = chesapeake("chesapeake_messy.txt", "chesapeake_clean.txt", 1024);
    // p99 0.519 h against the staircase's 1.061 h (2026-12-24; 0.681 h that morning).
    assert!(
        fitted.p99 < 0.6 * stair.p99,
        "{} vs {}",
        fitted.p99,
        stair.p99
    );
    assert!(
        fitted.area_error.abs() <= 0.003,
        "area {}",
        fitted.area_error
    );
    // 95.9 % within 0.15 h (2026-12-24; 94.2 % that morning, 87.3 % without the boundary
    // refinement).
    assert!(fitted.within >= 0.95, "{} within 0.15 h", fitted.within);
}
