//! The 3D report's embedded data decoded back against the library: fractions, diagram and
//! ranges as `dualcomplex` computes them, and the page's live-Betti rule equal to
//! `VfDiagram3::betti` at every threshold that matters (range edges, births, deaths and
//! their neighbouring doubles) on the solid fixtures; errors leave nothing written.

use dualcomplex::{BettiRange3, VfDiagram3, widest_with3};
use vfgrid3d::{BBox3, Grid3, Method, VolumeFractions3};
use vfreport::{Embedded3, ErrorKind, Report3Options, ReportInput3};

use crate::util::Case3;

/// The page's rule (assets/report3d.js `bettiAt`), on the embedded arrays: per dimension the
/// features with `birth >= t` and (NaN death or `t > death`).
fn page_betti(data: &Embedded3, t: f64) -> [usize; 3] {
    let (dim, birth, death) = (
        data.u8s("dim").unwrap(),
        data.f64s("birth").unwrap(),
        data.f64s("death").unwrap(),
    );
    let mut b = [0usize; 3];
    for k in 0..dim.len() {
        if dim[k] <= 2 && birth[k] >= t && (death[k].is_nan() || t > death[k]) {
            b[dim[k] as usize] += 1;
        }
    }
    b
}

/// The page's range lookup (`rangeIndexAt`): bisection over the partition.
fn page_range(ranges: &[BettiRange3], t: f64) -> Option<usize> {
    let (mut lo, mut hi) = (0, ranges.len());
    while lo < hi {
        let m = (lo + hi) / 2;
        if t > ranges[m].above {
            hi = m;
        } else {
            lo = m + 1;
        }
    }
    (lo < ranges.len() && t <= ranges[lo].at_most).then_some(lo)
}

fn next_up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

/// Thresholds across (0, 1]: an even grid, every range edge and midpoint, every birth and
/// death, and the doubles either side of each.
fn thresholds(diagram: &VfDiagram3) -> Vec<f64> {
    let mut ts: Vec<f64> = (1..=1000).map(|k| k as f64 / 1000.0).collect();
    ts.extend([f64::MIN_POSITIVE, 5e-324, 1e-300, 0.999_999_999_999_999_9]);
    for r in diagram.ranges() {
        ts.extend([r.at_most, r.above, r.representative_threshold()]);
    }
    for iv in diagram.iter() {
        ts.push(iv.birth);
        ts.extend(iv.death);
    }
    let edges: Vec<f64> = ts.clone();
    for x in edges {
        if x > 0.0 {
            ts.extend([next_up(x), next_down(x)]);
        }
    }
    ts.retain(|&t| t > 0.0 && t <= 1.0);
    ts.sort_by(f64::total_cmp);
    ts.dedup();
    ts
}

fn check_case(case: &Case3) -> Embedded3 {
    let html = case.html(&Report3Options::default());
    let data = Embedded3::from_html(&html).expect("the page's data decode");
    assert_eq!(data.meta.kind, "volume");
    assert_eq!(data.meta.shape, case.shape());

    // Fractions: every voxel, clamped, bit for bit.
    let f = data.f64s("fractions").expect("fractions");
    assert_eq!(f.len(), case.clamped.len());
    assert!(
        f.iter()
            .zip(&case.clamped)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );

    // The diagram, in intervals() order.
    let iv = case.diagram.intervals();
    let (dim, birth, death) = (
        data.u8s("dim").unwrap(),
        data.f64s("birth").unwrap(),
        data.f64s("death").unwrap(),
    );
    let (bcell, dcell) = (
        data.u32s("birth_cell").unwrap(),
        data.u32s("death_cell").unwrap(),
    );
    assert_eq!(dim.len(), iv.len());
    for (k, i) in iv.iter().enumerate() {
        assert_eq!(dim[k], i.dim);
        assert_eq!(birth[k].to_bits(), i.birth.to_bits());
        match i.death {
            Some(d) => assert_eq!(death[k].to_bits(), d.to_bits()),
            None => assert!(death[k].is_nan()),
        }
        assert_eq!(bcell[k] as usize, case.index(i.birth_cell));
        assert_eq!(
            dcell[k],
            i.death_cell.map_or(u32::MAX, |c| case.index(c) as u32)
        );
    }

    // The ranges: exactly VfDiagram3::ranges, a partition of (0, 1] from the top down.
    let ranges = data.ranges().unwrap();
    assert_eq!(ranges, case.diagram.ranges());
    assert_eq!(ranges.first().map(|r| r.at_most), Some(1.0));
    assert_eq!(ranges.last().map(|r| r.above), Some(0.0));
    for w in ranges.windows(2) {
        assert_eq!(w[0].above, w[1].at_most);
        assert_ne!(w[0].betti(), w[1].betti());
    }

    // The live rule and the range lookup against VfDiagram3::betti.
    let ts = thresholds(&case.diagram);
    assert!(ts.len() > 1000, "{} thresholds", ts.len());
    let library = case.diagram.betti_at(&ts);
    for (&t, &want) in ts.iter().zip(&library) {
        assert_eq!(page_betti(&data, t), want, "{}: t = {t:e}", case.name);
        let r = page_range(&ranges, t).unwrap_or_else(|| panic!("no range holds {t:e}"));
        assert_eq!(ranges[r].betti(), want, "{}: range of t = {t:e}", case.name);
    }

    // Targets: the widest range of each achievable triple, as `vfmesh mesh --betti`.
    for r in &ranges {
        assert_eq!(
            widest_with3(&ranges, r.b0, r.b1, r.b2),
            case.diagram.widest_range(r.b0, r.b1, r.b2)
        );
    }
    assert_eq!(data.initial_threshold(), Some(0.5));
    let command = data.meta.command.as_ref().expect("command");
    assert_eq!(
        format!("{}0.5{}", command.prefix, command.suffix),
        case.command.render(0.5)
    );
    data
}

#[test]
fn the_torus_page_holds_its_tunnel() {
    let case = Case3::new("torus.stl", [32, 32, 32]);
    check_case(&case);
    let torus = case
        .diagram
        .widest_range(1, 1, 0)
        .expect("the torus has (1, 1, 0) over a range");
    assert!(torus.width() > 0.3, "{torus:?}");
}

/// The messy torus (punched holes, duplicated and flipped patches) sampled: dozens of
/// features and ranges, raw fractions outside [0, 1] clamped, the tunnel over a wide range.
#[test]
fn the_messy_torus_page_holds_every_range() {
    let case = Case3::sampled("torus_messy.stl", [32, 32, 8], 3);
    let data = check_case(&case);
    let ranges = data.ranges().unwrap();
    assert!(ranges.len() > 20, "{} ranges", ranges.len());
    assert!(ranges.iter().any(|r| r.b2 > 0), "no cavity anywhere");
    let r = case.diagram.widest_range(1, 1, 0).expect("(1, 1, 0)");
    assert!(r.width() > 0.5, "{r:?}");
}

#[test]
fn the_nested_spheres_page_holds_its_cavity() {
    let case = Case3::new("nested_spheres.stl", [32, 32, 32]);
    let data = check_case(&case);
    assert!(
        data.ranges().unwrap().iter().any(|r| r.b2 == 1),
        "no range with a cavity"
    );
    assert_eq!(data.meta.features[2], case.diagram.in_dim(2).len());
    assert!(data.meta.features[2] >= 1);
}

/// A 4 × 3 × 2 grid of given values.
fn small(values: Vec<f64>) -> VolumeFractions3 {
    let grid = Grid3::new(
        BBox3::new(glam::DVec3::ZERO, glam::DVec3::new(4.0, 3.0, 2.0)),
        4,
        3,
        2,
    )
    .unwrap();
    VolumeFractions3::from_values(grid, Method::Given, values).unwrap()
}

#[test]
fn bad_3d_input_is_a_typed_error_and_writes_nothing() {
    let values: Vec<f64> = (0..24).map(|k| (k % 5) as f64 / 4.0).collect();
    let good = small(values.clone());
    let diagram = dualcomplex::persistence3([4, 3, 2], good.values()).unwrap();
    let write = |vf: &VolumeFractions3, d: &VfDiagram3, o: &Report3Options| {
        let mut out = Vec::new();
        let r = vfreport::write_html3(&mut out, &ReportInput3::new(vf, d), o);
        (r, out)
    };

    // Above the voxel limit: refused before a byte is written.
    let mut options = Report3Options::default();
    options.max_voxels = 23;
    let (r, out) = write(&good, &diagram, &options);
    let err = r.expect_err("24 voxels above a limit of 23");
    assert!(matches!(
        err.kind(),
        ErrorKind::TooManyVoxels {
            voxels: 24,
            limit: 23,
            ..
        }
    ));
    assert!(err.to_string().contains("4x3x2"), "{err}");
    assert!(out.is_empty());

    // NaN names its voxel.
    let mut nan = values.clone();
    nan[23] = f64::NAN; // voxel [3, 2, 1]: (1 * 3 + 2) * 4 + 3
    let (r, out) = write(&small(nan), &diagram, &Report3Options::default());
    assert!(matches!(
        r.unwrap_err().kind(),
        ErrorKind::NotANumber3 { voxel: [3, 2, 1] }
    ));
    assert!(out.is_empty());

    // Another grid's diagram.
    let shifted: Vec<f64> = values.iter().map(|v| v * 0.5).collect();
    let (r, out) = write(&small(shifted), &diagram, &Report3Options::default());
    assert!(matches!(
        r.unwrap_err().kind(),
        ErrorKind::DiagramMismatch3 { .. }
    ));
    assert!(out.is_empty());
    let other = dualcomplex::persistence3([2, 3, 4], good.values()).unwrap();
    let (r, _) = write(&good, &other, &Report3Options::default());
    assert!(matches!(
        r.unwrap_err().kind(),
        ErrorKind::ShapeMismatch { .. }
    ));

    // Options.
    let mut options = Report3Options::default();
    options.initial_threshold = 0.0;
    let (r, _) = write(&good, &diagram, &options);
    assert!(matches!(r.unwrap_err().kind(), ErrorKind::BadOption { .. }));

    // A planar page is not a 3D one, and the other way round.
    let (r, out) = write(&good, &diagram, &Report3Options::default());
    r.unwrap();
    let html = String::from_utf8(out).unwrap();
    assert!(vfreport::Embedded::from_html(&html).is_err());
    let planar = crate::util::Case::new("glyphs_sans_clean.txt", 24, 6).html(&Default::default());
    assert!(Embedded3::from_html(&planar).is_err());
}
