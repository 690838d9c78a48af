//! Properties of extraction and defect resolution on random masks (proptest, seeded by
//! proptest's own deterministic runner).

use bitvec::prelude::*;
use glam::DVec2;
use proptest::prelude::*;
use quadout::{DefectOptions, LoopKind, PinchMode, PinchResolution, QuadMesh, defects};
use vfgrid::{BBox, Grid};

fn grid(nx: usize, ny: usize) -> Grid {
    Grid::new(
        BBox::new(DVec2::ZERO, DVec2::new(nx as f64, ny as f64)),
        nx,
        ny,
    )
    .unwrap()
}

fn masks() -> impl Strategy<Value = (usize, usize, BitVec)> {
    (1usize..10, 1usize..10).prop_flat_map(|(nx, ny)| {
        proptest::collection::vec(any::<bool>(), nx * ny)
            .prop_map(move |v| (nx, ny, v.into_iter().collect::<BitVec>()))
    })
}

/// Holes of the union of closed squares: 4-connected groups of open cells that do not touch
/// the grid's edge (the grid is not padded: outside it is the unbounded outside).
fn count_holes(nx: usize, ny: usize, mask: &BitSlice) -> usize {
    let mut seen = vec![false; nx * ny];
    let mut holes = 0;
    for start in 0..nx * ny {
        if mask[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut bounded = true;
        while let Some(c) = stack.pop() {
            let (i, j) = (c % nx, c / nx);
            if i == 0 || j == 0 || i == nx - 1 || j == ny - 1 {
                bounded = false;
            }
            let mut push = |n: usize| {
                if !mask[n] && !seen[n] {
                    seen[n] = true;
                    stack.push(n);
                }
            };
            if i > 0 {
                push(c - 1);
            }
            if i + 1 < nx {
                push(c + 1);
            }
            if j > 0 {
                push(c - nx);
            }
            if j + 1 < ny {
                push(c + nx);
            }
        }
        holes += usize::from(bounded);
    }
    holes
}

fn check_loops(mesh: &QuadMesh) -> Result<(), TestCaseError> {
    let mut area2 = 0.0;
    for l in mesh.loops() {
        for (k, &s) in l.sides.iter().enumerate() {
            let next = l.sides[(k + 1) % l.sides.len()];
            prop_assert_eq!(mesh.side_nodes(s)[1], mesh.side_nodes(next)[0]);
            let [a, b] = mesh.side_nodes(s).map(|v| mesh.nodes()[v as usize]);
            area2 += a.perp_dot(b);
        }
    }
    // The loops bound exactly the retained cells (unit area each).
    prop_assert!((area2 / 2.0 - mesh.num_elements() as f64).abs() < 1e-9);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn loops_count_components_and_holes((nx, ny, mask) in masks()) {
        let g = grid(nx, ny);
        let mesh = QuadMesh::extract(&g, &mask, PinchMode::Keep).unwrap();
        check_loops(&mesh)?;
        let (_, components) = defects::component_labels(&g, &mask).unwrap();
        let outer = mesh.loops().iter().filter(|l| l.kind == LoopKind::Outer).count();
        let holes = mesh.loops().len() - outer;
        prop_assert_eq!((outer, holes), (components, count_holes(nx, ny, &mask)));
        // The Betti numbers from the mesh alone (node graph and Euler characteristic) agree.
        prop_assert_eq!(mesh.betti(), [components, count_holes(nx, ny, &mask)]);
        // Quads are counter-clockwise unit squares.
        let q = quadout::quality(&mesh);
        if !mesh.is_empty() {
            prop_assert!((q.min_scaled_jacobian.unwrap() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn split_meshes_are_manifold((nx, ny, mask) in masks()) {
        let g = grid(nx, ny);
        let keep = QuadMesh::extract(&g, &mask, PinchMode::Keep).unwrap();
        let mesh = QuadMesh::extract(&g, &mask, PinchMode::Split).unwrap();
        check_loops(&mesh)?;
        let pinches = defects::find_pinches(&g, &mask).unwrap().len();
        prop_assert_eq!(mesh.num_nodes(), keep.num_nodes() + pinches);
        // Elements sharing a node also share a side, or are joined through the others at
        // that node: no node is a corner-only contact of exactly two elements.
        let mut at: Vec<Vec<usize>> = vec![Vec::new(); mesh.num_nodes()];
        for (e, q) in mesh.quads().iter().enumerate() {
            for &v in q {
                at[v as usize].push(e);
            }
        }
        for elems in at.iter().filter(|e| e.len() == 2) {
            let (a, b) = (mesh.quads()[elems[0]], mesh.quads()[elems[1]]);
            let shared = a.iter().filter(|v| b.contains(v)).count();
            prop_assert_eq!(shared, 2);
        }
        // Every loop is simple: no node twice.
        for l in mesh.loops() {
            let mut nodes: Vec<u32> = l.sides.iter().map(|&s| mesh.side_nodes(s)[0]).collect();
            nodes.sort_unstable();
            let n = nodes.len();
            nodes.dedup();
            prop_assert_eq!(nodes.len(), n);
        }
    }

    #[test]
    fn fill_and_drop_leave_no_defect((nx, ny, mask) in masks(), min in 0usize..5) {
        let g = grid(nx, ny);
        let options = DefectOptions { pinches: PinchResolution::Fill, min_component_cells: min };
        let r = quadout::resolve_defects(&g, &mask, None, &options).unwrap();
        prop_assert!(defects::find_pinches(&g, &r.mask).unwrap().is_empty());
        // Every dropped cell was reported; every added cell was reported.
        let dropped: usize = r.report.small_components_found.iter().map(|c| c.cells.len()).sum();
        prop_assert_eq!(dropped, r.report.cells_dropped);
        prop_assert_eq!(
            r.mask.count_ones(),
            mask.count_ones() - dropped + r.report.pinches_filled.len()
        );
        // Filling only grows components, so none is small unless it was left small by
        // dropping nothing (min <= 1).
        if min > 1 {
            prop_assert!(defects::find_small_components(&g, &r.mask, min).unwrap().is_empty());
        }
    }
}
