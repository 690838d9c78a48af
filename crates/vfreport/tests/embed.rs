//! The embedded data decoded back in Rust against what the library computed.

use dualcomplex::{BettiRange, VfDiagram};
use glam::DVec2;
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use vfreport::{Embedded, ErrorKind, ReportInput, ReportOptions};

use crate::util::{Case, clamp};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Everything in the page's data, checked against the case.
fn check_exact(case: &Case, html: &str) {
    let data = Embedded::from_html(html).expect("reads back");
    let m = &data.meta;
    assert_eq!((m.nx, m.ny), (case.nx(), case.ny()));
    assert!(m.exact);
    assert_eq!(bits(data.f64s("fractions").unwrap()), bits(&case.clamped));

    let iv = case.diagram.intervals();
    let nx = case.nx();
    let index = |[i, j]: [usize; 2]| (j * nx + i) as u32;
    assert_eq!(
        data.u8s("dim").unwrap(),
        iv.iter().map(|i| i.dim).collect::<Vec<_>>()
    );
    assert_eq!(
        bits(data.f64s("birth").unwrap()),
        bits(&iv.iter().map(|i| i.birth).collect::<Vec<_>>())
    );
    let deaths = data.f64s("death").unwrap();
    for (d, i) in deaths.iter().zip(&iv) {
        match i.death {
            Some(x) => assert_eq!(d.to_bits(), x.to_bits()),
            None => assert!(d.is_nan()),
        }
    }
    assert_eq!(
        data.u32s("birth_cell").unwrap(),
        iv.iter().map(|i| index(i.birth_cell)).collect::<Vec<_>>()
    );
    assert_eq!(
        data.u32s("death_cell").unwrap(),
        iv.iter()
            .map(|i| i.death_cell.map_or(u32::MAX, index))
            .collect::<Vec<_>>()
    );

    check_ranges(&case.diagram, &data);
    assert_eq!(
        data.initial_threshold(),
        Some(ReportOptions::default().initial_threshold)
    );

    // Defects: raw values outside [0, 1], per cell.
    let raw = case.fractions.values();
    assert_eq!(
        m.defects.above_one,
        raw.iter().filter(|&&v| v > 1.0).count()
    );
    assert_eq!(
        m.defects.below_zero,
        raw.iter().filter(|&&v| v < 0.0).count()
    );
    if let Some(codes) = data.u8s("defects") {
        for (c, (&code, &v)) in codes.iter().zip(raw).enumerate() {
            assert_eq!(
                code,
                u8::from(v > 1.0) | (u8::from(v < 0.0) << 1),
                "cell {c}"
            );
        }
    } else {
        assert_eq!(m.defects.above_one + m.defects.below_zero, 0);
    }

    // Curves: simplified, every kept point is an input point (in cell units, f32), ends kept.
    let lens = data.u32s("curve_len").unwrap();
    let xy = data.f32s("curve_xy").unwrap();
    assert_eq!(
        lens.iter().map(|&l| l as usize).sum::<usize>() * 2,
        xy.len()
    );
    assert_eq!(m.curve_points[1] * 2, xy.len());
    assert!(
        m.curve_points[1] < m.curve_points[0],
        "simplification dropped nothing"
    );
    let g = case.fractions.grid();
    let to_cells = |p: DVec2| (p - g.origin()) / g.cell_size();
    let mut at = 0;
    for (line, &len) in case.polylines.iter().filter(|l| l.len() >= 2).zip(lens) {
        let pts: Vec<[f32; 2]> = line
            .iter()
            .map(|&p| to_cells(p))
            .map(|p| [p.x as f32, p.y as f32])
            .collect();
        let kept: Vec<[f32; 2]> = (0..len as usize)
            .map(|k| [xy[2 * (at + k)], xy[2 * (at + k) + 1]])
            .collect();
        assert_eq!(kept.first(), pts.first());
        assert_eq!(kept.last(), pts.last());
        assert!(kept.iter().all(|p| pts.contains(p)));
        at += len as usize;
    }
}

/// The embedded ranges are `diagram.ranges()`, bit for bit, and partition `(0, 1]` into
/// maximal ranges of constant `(b0, b1)` that are `VfDiagram::betti` inside.
fn check_ranges(diagram: &VfDiagram, data: &Embedded) {
    let ranges = data.ranges().expect("range arrays");
    let want = diagram.ranges();
    let key = |r: &BettiRange| (r.at_most.to_bits(), r.above.to_bits(), r.b0, r.b1);
    assert_eq!(
        ranges.iter().map(key).collect::<Vec<_>>(),
        want.iter().map(key).collect::<Vec<_>>()
    );
    assert_eq!(data.meta.ranges, ranges.len());

    // A partition of (0, 1], from the top down, into nonempty maximal ranges.
    let (lo, hi) = dualcomplex::THRESHOLDS;
    assert_eq!(ranges.first().map(|r| r.at_most), Some(hi));
    assert_eq!(ranges.last().map(|r| r.above), Some(lo));
    for r in &ranges {
        assert!(r.above < r.at_most, "empty range {r:?}");
    }
    for w in ranges.windows(2) {
        assert_eq!(w[0].above.to_bits(), w[1].at_most.to_bits(), "{w:?}");
        assert_ne!((w[0].b0, w[0].b1), (w[1].b0, w[1].b1), "not maximal: {w:?}");
    }
    // Constant (b0, b1), VfDiagram::betti's, at both ends and the midpoint.
    for r in &ranges {
        for t in [r.at_most, r.representative_threshold(), r.above.next_up()] {
            assert_eq!(diagram.betti(t), [r.b0, r.b1], "{r:?} at {t}");
        }
    }
}

#[test]
fn embedded_ranges_are_the_diagrams_ranges_and_partition_0_1() {
    let reports = |vf: &VolumeFractions, options: &ReportOptions| {
        let diagram = dualcomplex::persistence(vf).unwrap();
        let mut html = Vec::new();
        vfreport::write_html(&mut html, &ReportInput::new(vf, &diagram), options).unwrap();
        let data = Embedded::from_html(std::str::from_utf8(&html).unwrap()).unwrap();
        check_ranges(&diagram, &data);
        data.ranges().unwrap()
    };
    // Fixtures, exact and block-summarised, and the ring with out-of-range raw values.
    let mut blocks = ReportOptions::default();
    blocks.max_exact_cells = 1000;
    blocks.max_view_side = 16;
    for (file, nx, ny) in [
        ("glyphs_sans_clean.txt", 96, 24),
        ("chesapeake_lite_messy.txt", 100, 70),
    ] {
        let case = Case::new(file, nx, ny);
        for o in [&ReportOptions::default(), &blocks] {
            assert!(reports(&case.fractions, o).len() > 2, "{file}");
        }
    }
    let ring = reports(&ring(), &ReportOptions::default());
    assert_eq!(ring.len(), 3);
    // Uniform grids: one range, the whole of (0, 1].
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::new(3.0, 2.0)), 3, 2).unwrap();
    for (v, b) in [(0.0, (0, 0)), (1.0, (1, 0)), (1.7, (1, 0)), (-0.3, (0, 0))] {
        let vf = VolumeFractions::from_values(grid, Method::Given, vec![v; 6]).unwrap();
        let r = reports(&vf, &ReportOptions::default());
        assert_eq!(r.len(), 1, "{v}");
        assert_eq!(
            (r[0].at_most, r[0].above, (r[0].b0, r[0].b1)),
            (1.0, 0.0, b)
        );
    }
}

#[test]
fn glyphs_data_decodes_to_the_library_values() {
    let case = Case::new("glyphs_sans_clean.txt", 192, 48);
    check_exact(&case, &case.html(&ReportOptions::default()));
}

#[test]
fn messy_chesapeake_data_decodes_to_the_library_values() {
    let case = Case::new("chesapeake_lite_messy.txt", 128, 128);
    assert!(
        case.fractions.values().iter().any(|&v| v > 1.0),
        "the messy input overlaps"
    );
    let html = case.html(&ReportOptions::default());
    check_exact(&case, &html);
    assert!(Embedded::from_html(&html).unwrap().u8s("defects").is_some());
}

#[test]
fn large_grids_embed_block_maxima_and_means() {
    let case = Case::new("chesapeake_lite_messy.txt", 100, 70);
    let mut o = ReportOptions::default();
    o.max_exact_cells = 1000;
    o.max_view_side = 16; // blocks of 7 x 7 cells, partial at the far edges
    let data = Embedded::from_html(&case.html(&o)).unwrap();
    assert!(!data.meta.exact);
    assert_eq!((data.meta.block, data.meta.view), (7, [15, 10]));
    assert!(data.f64s("fractions").is_none());
    let (max, mean) = (
        data.f64s("block_max").unwrap(),
        data.f64s("block_mean").unwrap(),
    );
    for jb in 0..10 {
        for ib in 0..15 {
            let cells: Vec<f64> = (jb * 7..(jb * 7 + 7).min(70))
                .flat_map(|j| (ib * 7..(ib * 7 + 7).min(100)).map(move |i| j * 100 + i))
                .map(|c| case.clamped[c])
                .collect();
            let b = jb * 15 + ib;
            assert_eq!(
                max[b],
                cells.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            );
            let want = cells.iter().sum::<f64>() / cells.len() as f64;
            assert!(
                (mean[b] - want).abs() <= 1e-12,
                "block {b}: {} vs {want}",
                mean[b]
            );
        }
    }
    // The diagram is still embedded whole: (b0, b1) stay exact.
    assert_eq!(
        data.f64s("birth").unwrap().len(),
        case.diagram.intervals().len()
    );
}

/// A ring with an overlapping cell (1.5) and a reversed one (−0.25) on a 4 × 3 grid.
fn ring() -> VolumeFractions {
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::new(4.0, 3.0)), 4, 3).unwrap();
    #[rustfmt::skip]
    let raw = vec![
        0.9, 1.5, 0.9, -0.25,
        0.9, 0.2, 0.9, 0.0,
        0.9, 0.9, 0.7, 0.0,
    ];
    VolumeFractions::from_values(grid, Method::Given, raw).unwrap()
}

#[test]
fn small_report_meta_snapshot() {
    let vf = ring();
    let diagram = dualcomplex::persistence(&vf).unwrap();
    let polylines = vec![vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(3.0, 0.0),
        DVec2::new(3.0, 3.0),
        DVec2::new(0.0, 0.0),
    ]];
    let input = ReportInput::new(&vf, &diagram)
        .polylines(&polylines)
        .title("ring </script>")
        .command(vfreport::MeshCommand::new("ring.txt", ["--cells", "4x3"]));
    let mut html = Vec::new();
    vfreport::write_html(&mut html, &input, &ReportOptions::default()).unwrap();
    let html = String::from_utf8(html).unwrap();
    let data = Embedded::from_html(&html).unwrap();
    insta::assert_yaml_snapshot!("ring_meta", data.meta);
    // The numbers the page computes with, decoded.
    let mut text = String::new();
    let (dim, birth, death) = (
        data.u8s("dim").unwrap(),
        data.f64s("birth").unwrap(),
        data.f64s("death").unwrap(),
    );
    let (bc, dc) = (
        data.u32s("birth_cell").unwrap(),
        data.u32s("death_cell").unwrap(),
    );
    for k in 0..dim.len() {
        text += &format!(
            "H{} birth {} (cell {}) death {} (cell {})\n",
            dim[k], birth[k], bc[k], death[k], dc[k] as i64
        );
    }
    for r in data.ranges().unwrap() {
        text += &format!(
            "({}, {}] b0 = {} b1 = {} -> t = {}\n",
            r.above,
            r.at_most,
            r.b0,
            r.b1,
            r.representative_threshold()
        );
    }
    text += &format!("initial threshold {}\n", data.initial_threshold().unwrap());
    insta::assert_snapshot!("ring_numbers", text);
    assert_eq!(data.f64s("fractions").unwrap()[1], 1.0);
    assert_eq!(data.f64s("fractions").unwrap()[3], 0.0);
    assert_eq!(
        data.u8s("defects").unwrap(),
        &[0, 1, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0]
    );
}

#[test]
fn a_diagram_of_raw_fractions_is_refused() {
    let vf = ring();
    let (nx, ny) = (vf.grid().nx(), vf.grid().ny());
    let raw_diagram = dualcomplex::persistence_of(nx, ny, vf.values()).unwrap();
    let input = ReportInput::new(&vf, &raw_diagram);
    let err = vfreport::write_html(Vec::new(), &input, &ReportOptions::default()).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::DiagramMismatch {
                what: "birth",
                found: 1.5,
                expected: 1.0,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string().contains("dualcomplex::persistence"),
        "{err}"
    );
    // The diagram of the clamped values (what dualcomplex::persistence computes) is taken.
    let of_clamped = dualcomplex::persistence_of(nx, ny, &clamp(vf.values())).unwrap();
    let input = ReportInput::new(&vf, &of_clamped);
    vfreport::write_html(Vec::new(), &input, &ReportOptions::default()).unwrap();
}

#[test]
fn bad_options_and_nan_are_errors() {
    let vf = ring();
    let diagram = dualcomplex::persistence(&vf).unwrap();
    let input = ReportInput::new(&vf, &diagram);
    for t in [0.0, -0.5, 1.5, f64::NAN] {
        let mut o = ReportOptions::default();
        o.initial_threshold = t;
        let err = vfreport::write_html(Vec::new(), &input, &o).unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ErrorKind::BadOption {
                    name: "initial_threshold",
                    ..
                }
            ),
            "{err}"
        );
    }
    let mut o = ReportOptions::default();
    o.curve_tolerance = f64::INFINITY;
    assert!(vfreport::write_html(Vec::new(), &input, &o).is_err());

    let mut raw = vf.values().to_vec();
    raw[5] = f64::NAN;
    let nan = VolumeFractions::from_values(*vf.grid(), Method::Given, raw).unwrap();
    let input = ReportInput::new(&nan, &diagram);
    let err = vfreport::write_html(Vec::new(), &input, &ReportOptions::default()).unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::NotANumber { i: 1, j: 1 }),
        "{err}"
    );
    assert_eq!(err.to_string(), "volume fraction of cell (1, 1) is NaN");
}

#[test]
fn malformed_html_is_an_error_not_a_panic() {
    for html in [
        "",
        "<html></html>",
        "<script type=\"application/json\" id=\"vf-meta\">{</script>",
    ] {
        assert!(matches!(
            Embedded::from_html(html).unwrap_err().kind(),
            ErrorKind::Malformed(_)
        ));
    }
}
