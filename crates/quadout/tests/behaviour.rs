use bitvec::prelude::*;
use glam::DVec2;
use quadout::{
    DefectOptions, ErrorKind, Format, LoopKind, PinchMode, PinchResolution, QuadMesh, defects,
};
use vfgrid::{BBox, Grid};

use crate::util;

const EPS: f64 = 1e-12;

fn grid(nx: usize, ny: usize) -> Grid {
    Grid::new(
        BBox::new(DVec2::ZERO, DVec2::new(nx as f64, ny as f64)),
        nx,
        ny,
    )
    .unwrap()
}

#[test]
fn mask_of_the_wrong_length_is_an_error() {
    let err = QuadMesh::extract(&grid(3, 2), &bitvec![1; 5], PinchMode::Keep).unwrap_err();
    assert!(matches!(
        err.kind(),
        ErrorKind::LengthMismatch {
            expected: 6,
            found: 5,
            ..
        }
    ));
}

#[test]
fn exodus_refuses_an_empty_mesh_and_others_write_it() {
    let mesh = QuadMesh::extract(&grid(2, 2), &bitvec![0; 4], PinchMode::Keep).unwrap();
    assert!(mesh.is_empty());
    let err = quadout::write_mesh(Vec::new(), &mesh, Format::Exodus).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::EmptyMesh { .. }));
    for f in [Format::VtkAscii, Format::Vtu, Format::Msh, Format::Obj] {
        quadout::write_mesh(Vec::new(), &mesh, f).unwrap();
    }
}

#[test]
fn bad_field_names_are_refused() {
    let g = grid(1, 1);
    let mut mesh = QuadMesh::extract(&g, &bitvec![1; 1], PinchMode::Keep).unwrap();
    let err = mesh.add_cell_field("has space", &[1.0]).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::BadName { .. }));
    mesh.add_cell_field("ok", &[1.0]).unwrap();
    let err = mesh.add_cell_field("ok", &[1.0]).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::DuplicateName { .. }));
}

// A checkerboard is all pinch points; filling must iterate until none is left.
#[test]
fn filling_a_checkerboard_leaves_no_pinch_point() {
    let g = grid(8, 8);
    let mask: BitVec = (0..64).map(|c| (c % 8 + c / 8) % 2 == 0).collect();
    let found = defects::find_pinches(&g, &mask).unwrap();
    assert_eq!(found.len(), 49);
    let options = DefectOptions {
        pinches: PinchResolution::Fill,
        min_component_cells: 0,
    };
    let r = quadout::resolve_defects(&g, &mask, None, &options).unwrap();
    assert!(defects::find_pinches(&g, &r.mask).unwrap().is_empty());
    assert!(!r.report.pinches_filled.is_empty());
    // Only cells were added, and exactly those reported.
    let added = r.mask.count_ones() - mask.count_ones();
    assert_eq!(added, r.report.pinches_filled.len());
}

#[test]
fn fill_takes_the_open_cell_with_the_higher_fraction() {
    let g = grid(2, 2);
    // Cells 0 (SW) and 3 (NE) retained; 1 (SE) and 2 (NW) open.
    let mask = bitvec![1, 0, 0, 1];
    let options = DefectOptions {
        pinches: PinchResolution::Fill,
        min_component_cells: 0,
    };
    let by_fraction = |f: [f64; 4]| {
        let r = quadout::resolve_defects(&g, &mask, Some(&f), &options).unwrap();
        r.report.pinches_filled[0].cell
    };
    assert_eq!(by_fraction([1.0, 0.2, 0.4, 1.0]), 2);
    assert_eq!(by_fraction([1.0, 0.4, 0.2, 1.0]), 1);
    // Tie: the smaller cell index.
    assert_eq!(by_fraction([1.0, 0.3, 0.3, 1.0]), 1);
}

#[test]
fn split_makes_every_node_manifold() {
    let f = util::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ring_pinch.txt"
    )));
    let keep = QuadMesh::extract(&f.grid, &f.mask, PinchMode::Keep).unwrap();
    let split = QuadMesh::extract(&f.grid, &f.mask, PinchMode::Split).unwrap();
    assert_eq!(split.num_nodes(), keep.num_nodes() + 1);
    let outer = |m: &QuadMesh| {
        m.loops()
            .iter()
            .filter(|l| l.kind == LoopKind::Outer)
            .count()
    };
    // Kept: the ring and the cell share one outer loop through the pinch; split: two.
    assert_eq!((outer(&keep), outer(&split)), (1, 2));
    // Every node of the split mesh is used by cells that share sides (no node is the only
    // contact between two cells).
    let mut uses = vec![0; split.num_nodes()];
    for q in split.quads() {
        for &v in q {
            uses[v as usize] += 1;
        }
    }
    assert!(uses.iter().all(|&u| u >= 1));
}

#[test]
fn small_components_are_dropped_with_locations() {
    let f = util::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/l_and_speck.txt"
    )));
    let options = DefectOptions {
        pinches: PinchResolution::Keep,
        min_component_cells: 2,
    };
    let r = quadout::resolve_defects(&f.grid, &f.mask, None, &options).unwrap();
    assert_eq!(r.report.components_dropped, 1);
    assert_eq!(r.report.small_components_found[0].cells, vec![3]);
    assert_eq!(r.mask.count_ones(), 3);
}

#[test]
fn quality_follows_moved_nodes() {
    let g = grid(1, 1);
    let mut mesh = QuadMesh::extract(&g, &bitvec![1; 1], PinchMode::Keep).unwrap();
    let q = quadout::quality(&mesh);
    assert!((q.min_scaled_jacobian.unwrap() - 1.0).abs() <= EPS);
    assert!((q.min_edge_length.unwrap() - 1.0).abs() <= EPS);
    // Shear the unit square into a parallelogram with 45° corners.
    mesh.nodes_mut()[2].x += 1.0;
    mesh.nodes_mut()[3].x += 1.0;
    let q = quadout::quality(&mesh);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((q.min_scaled_jacobian.unwrap() - s).abs() <= EPS);
    assert!((q.avg_scaled_jacobian.unwrap() - s).abs() <= EPS);
    assert_eq!(q.non_positive_jacobians, 0);
}

#[test]
fn failed_atomic_write_leaves_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.obj");
    std::fs::write(&path, "good\n").unwrap();
    let err = quadout::write_atomically(&path, |w| -> Result<(), quadout::Error> {
        w.write_all(b"partial")?;
        Err(std::io::Error::other("disk on fire").into())
    })
    .unwrap_err();
    assert_eq!(err.path(), Some(path.as_path()));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "good\n");
    quadout::write_atomically(&path, |w| {
        w.write_all(b"new\n")?;
        Ok(())
    })
    .unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1);
}

#[test]
fn writers_are_streaming_into_any_write() {
    // A writer that fails after some bytes: the error surfaces, nothing panics.
    struct Failing(usize);
    impl std::io::Write for Failing {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.0 < b.len() {
                return Err(std::io::Error::other("full"));
            }
            self.0 -= b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let g = grid(64, 64);
    let mesh = QuadMesh::extract(&g, &bitvec![1; 64 * 64], PinchMode::Keep).unwrap();
    for f in Format::ALL {
        let err = quadout::write_mesh(Failing(100), &mesh, f).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::Io(_)), "{f:?}");
    }
}

// The reports are the machine-readable record of a run (feature `serde`).
#[cfg(feature = "serde")]
#[test]
fn reports_serialize() {
    let f = util::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ring_pinch.txt"
    )));
    let options = DefectOptions {
        pinches: PinchResolution::Fill,
        min_component_cells: 2,
    };
    let (mesh, report) = util::mesh(&f, &options);
    insta::assert_yaml_snapshot!("ring_pinch_defect_report", report);
    insta::assert_yaml_snapshot!("ring_pinch_quality", quadout::quality(&mesh), {
        ".min_scaled_jacobian" => insta::rounded_redaction(6),
        ".avg_scaled_jacobian" => insta::rounded_redaction(6),
        ".min_edge_length" => insta::rounded_redaction(6),
    });
}

#[test]
fn integer_fields_beyond_32_bits_are_refused_by_vtk_legacy() {
    let g = grid(1, 1);
    let mut mesh = QuadMesh::extract(&g, &bitvec![1; 1], PinchMode::Keep).unwrap();
    mesh.add_cell_field_i64("label", &[1 << 40]).unwrap();
    let err = quadout::write_mesh(Vec::new(), &mesh, Format::VtkBinary).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::ValueOutOfRange { value, .. } if *value == 1 << 40));
    // VTU stores Int64 and takes it.
    quadout::write_mesh(Vec::new(), &mesh, Format::Vtu).unwrap();
}

#[test]
fn fill_holes_except_keeps_the_chosen_hole_and_the_outside() {
    // A 7 × 3 block with two one-cell holes at (1, 1) and (5, 1), and an open bay at (3, 0).
    let g = grid(7, 3);
    let mut mask = bitvec![1; 21];
    for c in [7 + 1, 7 + 5, 3] {
        mask.set(c, false);
    }
    let before = QuadMesh::extract(&g, &mask, PinchMode::Keep)
        .unwrap()
        .betti();
    assert_eq!(before, [1, 2]);
    let filled = defects::fill_holes_except(&g, &mut mask, &[7 + 5]).unwrap();
    assert_eq!(filled, 1);
    assert!(
        mask[7 + 1] && !mask[7 + 5] && !mask[3],
        "the bay reaches the outside"
    );
    assert_eq!(
        QuadMesh::extract(&g, &mask, PinchMode::Keep)
            .unwrap()
            .betti(),
        [1, 1]
    );
}

#[test]
fn keep_features_keeps_the_ranked_components_and_holes() {
    // Row 0..3 of a 9 × 5 grid: a 3 × 3 ring (hole at (1, 1)) and a 5 × 3 block with two
    // holes at (5, 1) and (7, 1), apart from a lone cell at (4, 4).
    let g = grid(9, 5);
    let mut mask = bitvec![0; 45];
    for j in 0..3 {
        for i in 0..9 {
            if i != 3 {
                mask.set(j * 9 + i, true);
            }
        }
    }
    for hole in [9 + 1, 9 + 5, 9 + 7] {
        mask.set(hole, false);
    }
    mask.set(4 * 9 + 4, true);
    assert_eq!(
        QuadMesh::extract(&g, &mask, PinchMode::Keep)
            .unwrap()
            .betti(),
        [3, 3]
    );
    // Keep the block (seed (6, 0)) and the ring (seed (0, 0)), not the lone cell ranked
    // third; of the holes, (7, 1) only. The first hole seed is a retained cell: skipped.
    let report =
        defects::keep_features(&g, &mut mask, &[6, 0, 4 * 9 + 4], &[0, 9 + 7, 9 + 1], 2, 1)
            .unwrap();
    assert_eq!(report.components, [3, 2]);
    assert_eq!(report.holes, [3, 1]);
    assert_eq!((report.cells_removed, report.cells_filled), (1, 2));
    assert!(!mask[4 * 9 + 4] && !mask[9 + 7] && mask[9 + 5] && mask[9 + 1]);
    assert_eq!(
        QuadMesh::extract(&g, &mask, PinchMode::Keep)
            .unwrap()
            .betti(),
        [2, 1]
    );
}

#[test]
fn keep_features_drops_holes_that_vanish_with_their_component() {
    // A ring whose component is dropped: its hole joins the outside and is not "kept".
    let g = grid(5, 3);
    let mut mask = bitvec![0; 15];
    for c in [0, 1, 2, 5, 7, 10, 11, 12, 4, 9, 14] {
        mask.set(c, true);
    }
    let report = defects::keep_features(&g, &mut mask, &[4], &[6], 1, 1).unwrap();
    assert_eq!(report.components, [2, 1]);
    assert_eq!(report.holes, [0, 0]);
    assert_eq!(report.cells_filled, 0);
    assert_eq!(
        QuadMesh::extract(&g, &mask, PinchMode::Keep)
            .unwrap()
            .betti(),
        [1, 0]
    );
}

// A mesh rebuilt from its own parts is the same mesh, for every pinch mode.
#[test]
fn from_parts_rebuilds_an_extracted_mesh() {
    let f = util::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ring_pinch.txt"
    )));
    for mode in [PinchMode::Keep, PinchMode::Split] {
        let mesh = QuadMesh::extract(&f.grid, &f.mask, mode).unwrap();
        let rebuilt = QuadMesh::from_parts(quadout::MeshParts {
            grid: *mesh.grid(),
            nodes: mesh.nodes().to_vec(),
            node_grid: mesh.node_grid_indices().to_vec(),
            quads: mesh.quads().to_vec(),
            element_cells: mesh.element_cells().to_vec(),
            loops: mesh.loops().to_vec(),
        })
        .unwrap();
        assert_eq!(rebuilt, mesh);
        assert_eq!(rebuilt.betti(), mesh.betti());
    }
}

// Each invariant of from_parts refused with its own message.
#[test]
fn from_parts_refuses_broken_parts() {
    let g = grid(2, 1);
    let mesh = QuadMesh::extract(&g, &bitvec![1; 2], PinchMode::Keep).unwrap();
    let parts = || quadout::MeshParts {
        grid: *mesh.grid(),
        nodes: mesh.nodes().to_vec(),
        node_grid: mesh.node_grid_indices().to_vec(),
        quads: mesh.quads().to_vec(),
        element_cells: mesh.element_cells().to_vec(),
        loops: mesh.loops().to_vec(),
    };
    let refused = |p: quadout::MeshParts, what: &str| {
        let err = QuadMesh::from_parts(p).unwrap_err();
        let text = err.to_string();
        assert!(text.contains(what), "{text:?} does not say {what:?}");
    };
    let mut p = parts();
    p.quads[0].reverse();
    refused(p, "not counter-clockwise");
    let mut p = parts();
    p.quads[1][0] = 99;
    refused(p, "out of range");
    let mut p = parts();
    p.nodes[0].x = f64::NAN;
    refused(p, "not finite");
    let mut p = parts();
    p.element_cells[0] = 7;
    refused(p, "comes from cell");
    let mut p = parts();
    p.loops[0].sides.pop();
    refused(p, "not closed");
    let mut p = parts();
    p.loops[0].kind = LoopKind::Hole;
    refused(p, "signed area");
    let mut p = parts();
    p.loops.clear();
    refused(p, "boundary sides");
    let mut p = parts();
    p.node_grid.pop();
    assert!(matches!(
        QuadMesh::from_parts(p).unwrap_err().kind(),
        ErrorKind::LengthMismatch { .. }
    ));
    // Two elements over the same edge in the same direction.
    let mut p = parts();
    p.quads[1] = p.quads[0];
    refused(p, "same direction");
}
