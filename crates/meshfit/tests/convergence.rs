//! A circle and an ellipse as 4096-gons (the polygon is the geometry), at cell sizes from
//! R/8 to R/256: boundary nodes on the polygon to 1e-9 of the cell, the area error falling
//! as h², the minimum scaled Jacobian at least 0.5.

use glam::DVec2;
use meshfit::FitOptions;
use vfgrid::BBox;

use crate::util;

/// Cells per radius, from R/8 to R/256 in steps of √2 (both ends included).
const STEPS: [f64; 11] = [
    8.0, 11.3, 16.0, 22.6, 32.0, 45.3, 64.0, 90.5, 128.0, 181.0, 256.0,
];

fn shapes() -> Vec<(&'static str, Vec<DVec2>, f64)> {
    let r = 1.0;
    vec![
        (
            "circle",
            util::ellipse(DVec2::new(0.1234, -0.0567), r, r, 0.0, 4096),
            r,
        ),
        // The smaller semi-axis is R: the coarsest grid has 8 cells across it.
        (
            "ellipse",
            util::ellipse(DVec2::new(-0.31, 0.27), 1.7 * r, r, 0.5, 4096),
            r,
        ),
    ]
}

#[test]
fn circle_and_ellipse_converge_at_second_order() {
    let options = FitOptions {
        min_quality: 0.5,
        hausdorff: false,
        ..FitOptions::default()
    };
    for (name, ring, r) in shapes() {
        let curves = util::Curves::new(std::slice::from_ref(&ring), r / 64.0);
        let bbox = BBox::from_points(ring.iter().copied());
        let mut errors = Vec::new();
        for cells in STEPS {
            let h = r / cells;
            let case = util::fit_soup(
                std::slice::from_ref(&ring),
                util::grid_over(bbox, h, DVec2::new(0.37, 0.61)),
                0.5,
                &options,
            );
            let report = &case.fitted.report;
            let mesh = &case.fitted.mesh;
            // Every boundary node on the polygon.
            let mut worst = 0.0f64;
            for l in mesh.loops() {
                for &s in &l.sides {
                    let a = mesh.nodes()[mesh.side_nodes(s)[0] as usize];
                    worst = worst.max(curves.distance(a, h));
                }
            }
            let area = util::area(mesh);
            let exact = report.area.exact.unwrap();
            let err = ((area - exact) / exact).abs();
            let min_sj = report.quality.min_scaled_jacobian.unwrap();
            println!(
                "{name} h = R/{cells}: nodes off by {:.2e} h, area error {err:.3e}, min SJ {min_sj:.3}, relaxed {}",
                worst / h,
                report.boundary.relaxed_total
            );
            assert!(
                worst <= 1e-9 * h,
                "{name} R/{cells}: a node is {worst:e} off the curve"
            );
            assert!(min_sj >= 0.5, "{name} R/{cells}: min SJ {min_sj}");
            assert_eq!(report.betti, [1, 0]);
            errors.push((h, err));
        }
        let order = util::loglog_slope(&errors);
        println!("{name}: area error order {order:.3}");
        assert!((1.7..=2.5).contains(&order), "{name}: order {order}");
    }
}
