//! The guarantees on random inputs, checked independently of the library's own checks:
//! every element convex and counter-clockwise, the Betti numbers of the cells, a simple
//! boundary (brute force over all pairs of boundary edges), side and node sets and fields
//! carried over, and the same mesh for any number of threads.

use bitvec::vec::BitVec;
use glam::DVec2;
use meshfit::{FitOptions, Fitted, SoupInterface};
use proptest::prelude::*;
use quadout::{DefectOptions, FieldData, PinchResolution, QuadMesh};
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::Soup;

use crate::util;

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let (d1, d2) = (cross(a, b, c), cross(a, b, d));
    let (d3, d4) = (cross(c, d, a), cross(c, d, b));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(a, b, c))
        || (d2 == 0.0 && on(a, b, d))
        || (d3 == 0.0 && on(c, d, a))
        || (d4 == 0.0 && on(c, d, b))
}

/// Every property a fitted mesh must have, against the staircase it came from.
fn check(staircase: &QuadMesh, fitted: &Fitted, fractions: &[f64]) {
    let refined_sides = fitted.report.refined_sides;
    let fitted = &fitted.mesh;
    let nodes = fitted.nodes();
    for (e, q) in fitted.quads().iter().enumerate() {
        let p = q.map(|v| nodes[v as usize]);
        for k in 0..4 {
            assert!(
                cross(p[k], p[(k + 1) % 4], p[(k + 3) % 4]) > 0.0,
                "element {e}: corner {k}"
            );
        }
        assert!(quadout::scaled_jacobian(p) > 0.0, "element {e}");
    }
    assert_eq!(fitted.betti(), staircase.betti());
    // Boundary edges meet only consecutive ones, at their shared node; no two distinct nodes
    // on the boundary coincide unless they are one pinch node.
    let edges: Vec<[u32; 2]> = fitted
        .loops()
        .iter()
        .flat_map(|l| l.sides.iter().map(|&s| fitted.side_nodes(s)))
        .collect();
    for i in 0..edges.len() {
        for j in i + 1..edges.len() {
            let (e, f) = (edges[i], edges[j]);
            let shared = e.iter().filter(|v| f.contains(v)).count();
            let [a, b] = e.map(|v| nodes[v as usize]);
            let [c, d] = f.map(|v| nodes[v as usize]);
            if shared == 0 {
                assert!(
                    !segments_touch(a, b, c, d),
                    "boundary edges {e:?} and {f:?} meet: {a} {b} {c} {d}"
                );
            }
        }
    }
    // Sets: same names in the same order, the same sizes but for the sides split in three
    // (each two more).
    let names = |m: &QuadMesh| {
        m.side_sets()
            .into_iter()
            .map(|s| (s.name, s.sides.len()))
            .collect::<Vec<_>>()
    };
    let (got, want) = (names(fitted), names(staircase));
    assert_eq!(got.len(), want.len());
    let mut added = 0;
    for ((name, n), (want_name, m)) in got.iter().zip(&want) {
        assert_eq!(name, want_name);
        assert!(
            n >= m && (n - m) % 2 == 0,
            "side set {name}: {n} sides from {m}"
        );
        added += n - m;
    }
    assert_eq!(added, 2 * refined_sides);
    let node_names = |m: &QuadMesh| {
        m.node_sets()
            .into_iter()
            .map(|s| s.name)
            .collect::<Vec<_>>()
    };
    assert_eq!(node_names(fitted), node_names(staircase));
    // The volume fraction of every element is its cell's.
    let vf = fitted
        .cell_fields()
        .iter()
        .find(|f| f.name == "volume_fraction")
        .expect("field");
    let FieldData::F64(values) = &vf.data else {
        panic!("f64 field")
    };
    for (e, &c) in fitted.element_cells().iter().enumerate() {
        assert_eq!(values[e], fractions[c as usize]);
    }
}

fn staircase(
    soup: &Soup,
    grid: &Grid,
    t: f64,
    pinches: PinchResolution,
) -> (QuadMesh, VolumeFractions) {
    let vf = VolumeFractions::compute(soup, grid, Method::Exact).unwrap();
    let mask: BitVec = vf.values().iter().map(|&f| f >= t).collect();
    let defects = DefectOptions {
        pinches,
        min_component_cells: 0,
    };
    let (mesh, _) = quadout::build_mesh(grid, &mask, Some(vf.values()), &defects).unwrap();
    (mesh, vf)
}

/// The property tests' grid: `(n + 1)²` cells of side `5/n` over [−2.5, 2.5]², shifted
/// down-left by `shift` cells.
fn shifted_grid(n: usize, shift: (f64, f64)) -> Grid {
    let h = 5.0 / n as f64;
    Grid::from_origin(
        DVec2::new(-2.5, -2.5) - DVec2::new(shift.0, shift.1) * h,
        DVec2::splat(h),
        n + 1,
        n + 1,
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn fitted_meshes_keep_every_guarantee(
        rings in util::rings(),
        n in 6usize..30,
        shift in (0.0f64..1.0, 0.0f64..1.0),
        t in 0.25f64..0.75,
        pinches in prop_oneof![
            Just(PinchResolution::Keep),
            Just(PinchResolution::Split),
            Just(PinchResolution::Fill)
        ],
        pillow in any::<bool>(),
        refine_boundary in any::<bool>(),
    ) {
        let (soup, _) = Soup::from_polylines(&rings).unwrap();
        let grid = shifted_grid(n, shift);
        let (stair, vf) = staircase(&soup, &grid, t, pinches);
        prop_assume!(!stair.is_empty());
        let iface = SoupInterface::new(&soup, &grid);
        let options =
            FitOptions { pillow, refine_boundary, hausdorff: false, ..FitOptions::default() };
        let fitted = meshfit::fit(&stair, &iface, &options).unwrap();
        check(&stair, &fitted, vf.values());
        prop_assert_eq!(fitted.report.quality.non_positive, 0);
        if !refine_boundary {
            prop_assert_eq!(fitted.report.refined_sides, 0);
        }
        if pillow {
            // One pillow element per boundary side, a split side being three.
            let sides = stair.loops().iter().map(|l| l.sides.len()).sum::<usize>();
            prop_assert_eq!(fitted.report.pillow_elements, sides + 2 * fitted.report.refined_sides);
        }
    }
}

// A case the property test found in CI (2026-12-23): two overlapping rings, the second
// open, on a 25 × 25 grid; the fitted boundary crossed itself.
#[test]
fn overlapping_rings_keep_a_simple_boundary() {
    let rings: Vec<Vec<DVec2>> = vec![
        vec![
            DVec2::new(0.8575254538672603, 0.7401763532032047),
            DVec2::new(0.9740204977596938, 1.5809148573032639),
            DVec2::new(0.13328199365963464, 1.2980080397235607),
            DVec2::new(-0.5893765018247632, 1.4628348486876028),
            DVec2::new(-1.0120787088174379, 0.7401763532032049),
            DVec2::new(-0.6831115216630357, -0.07621716211946528),
            DVec2::new(0.13328199365963442, -0.3574233635420664),
            DVec2::new(0.8526878319322855, 0.020770514930553485),
        ],
        vec![
            DVec2::new(1.2886878383565794, 0.42679028730482815),
            DVec2::new(0.6441747645837272, 0.6503389189993117),
            DVec2::new(1.0960261850698554, 1.3647537967481476),
            DVec2::new(0.34296728595228276, 0.9807477835087122),
            DVec2::new(0.1334420194303746, 1.1424192720673312),
            DVec2::new(-0.2506473311777689, 1.5436590450001755),
            DVec2::new(-0.7329564700781734, 1.4862749768656456),
            DVec2::new(-0.7486411046949701, 0.9318938929447012),
            DVec2::new(-0.7181231091994571, 0.5735793890968053),
            DVec2::new(-1.0599672487957243, 0.21609944106080708),
            DVec2::new(-0.7414453275239372, -0.07385788174062724),
            DVec2::new(-0.30945890176355567, -0.07189298988302328),
            DVec2::new(-0.25057210252679035, -0.6898140691077823),
            DVec2::new(0.1648555067849129, -0.6278442150312915),
            DVec2::new(0.5079245880074807, -0.4584461296541077),
            DVec2::new(0.7328542183701285, -0.18009822945730947),
            DVec2::new(0.6441747645837272, 0.20324165561034452),
            DVec2::new(1.2886878383565794, 0.42679028730482815),
        ],
    ];
    let (soup, _) = Soup::from_polylines(&rings).unwrap();
    let (n, shift, t) = (
        24,
        (0.8823466286995975, 0.35405863528179304),
        0.4363138415410345,
    );
    let grid = shifted_grid(n, shift);
    let (stair, vf) = staircase(&soup, &grid, t, PinchResolution::Keep);
    let iface = SoupInterface::new(&soup, &grid);
    let options = FitOptions {
        pillow: false,
        hausdorff: false,
        ..FitOptions::default()
    };
    let fitted = meshfit::fit(&stair, &iface, &options).unwrap();
    check(&stair, &fitted, vf.values());
}

// The same mesh, bit for bit, with one thread and with three.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let lines = util::read_polylines(&util::fixture("chesapeake_lite_messy.txt"));
    let (soup, _) = Soup::from_polylines(&lines).unwrap();
    let grid = Grid::new(soup.bbox(), 96, 96).unwrap();
    let (stair, _) = staircase(&soup, &grid, 0.5, PinchResolution::Keep);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let iface = SoupInterface::new(&soup, &grid);
            meshfit::fit(&stair, &iface, &FitOptions::default()).unwrap()
        })
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.mesh, three.mesh);
    assert_eq!(one.report, three.report);
}

// A fraction grid without geometry (an .npy input) fits the same way.
#[test]
fn fraction_interface_fits_with_the_guarantees() {
    let ring = util::ellipse(DVec2::new(0.1, -0.2), 1.3, 0.8, 0.4, 2048);
    let (soup, _) = Soup::from_polylines(&[ring]).unwrap();
    let grid = util::grid_over(
        BBox::from_points([DVec2::splat(-1.5), DVec2::splat(1.5)]),
        0.1,
        DVec2::new(0.2, 0.4),
    );
    let (stair, vf) = staircase(&soup, &grid, 0.5, PinchResolution::Keep);
    let iface = meshfit::FractionInterface::new(&vf);
    let fitted = meshfit::fit(&stair, &iface, &FitOptions::default()).unwrap();
    check(&stair, &fitted, vf.values());
    assert!(fitted.report.quality.min_scaled_jacobian.unwrap() >= 0.5);
    assert!(fitted.report.boundary.max_distance < 1e-9);
}
