use bitvec::prelude::*;
use glam::DVec3;
use quadout::{
    ErrorKind, Format, HexDefectOptions, HexMesh, NonManifoldMode, NonManifoldResolution,
    VoxelGrid, hexdefects,
};

use crate::hexutil;

const EPS: f64 = 1e-12;

fn grid(nx: usize, ny: usize, nz: usize) -> VoxelGrid {
    VoxelGrid::new(DVec3::ZERO, DVec3::ONE, nx, ny, nz).unwrap()
}

#[test]
fn bad_grids_and_masks_are_refused() {
    let bad = |origin: DVec3, cell: DVec3, n: [usize; 3]| {
        let err = VoxelGrid::new(origin, cell, n[0], n[1], n[2]).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::InvalidGrid(_)), "{err}");
    };
    bad(DVec3::NAN, DVec3::ONE, [1, 1, 1]);
    bad(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), [1, 1, 1]);
    bad(DVec3::ZERO, DVec3::ONE, [1, 0, 1]);
    let err = VoxelGrid::new(DVec3::ZERO, DVec3::ONE, 2000, 2000, 2000).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::TooLarge { .. }));
    let err = HexMesh::extract(
        DVec3::ZERO,
        DVec3::ONE,
        2,
        2,
        2,
        &bitvec![1; 7],
        NonManifoldMode::Keep,
    )
    .unwrap_err();
    assert!(matches!(
        err.kind(),
        ErrorKind::LengthMismatch {
            expected: 8,
            found: 7,
            ..
        }
    ));
}

// Positions, node order and the Exodus side numbering on one voxel of a grid off the origin.
#[test]
fn one_voxel_has_vtk_node_order_and_exodus_sides() {
    let origin = DVec3::new(-1.0, 2.0, 0.5);
    let cell = DVec3::new(0.5, 2.0, 4.0);
    let mask = bitvec![0, 0, 0, 1]; // voxel (1, 1, 0) of a 2 × 2 × 1 grid
    let mesh = HexMesh::extract(origin, cell, 2, 2, 1, &mask, NonManifoldMode::Keep).unwrap();
    let p = mesh.hexes()[0].map(|v| mesh.nodes()[v as usize] - origin);
    let want = quadout::HEX_CORNERS
        .map(|[a, b, c]| DVec3::new(1.0 + a as f64, 1.0 + b as f64, c as f64) * cell);
    assert_eq!(p, want);
    assert_eq!(mesh.element_voxels(), [3]);
    // Side s + 1 of Exodus: its outward normal, by the right-hand rule on its nodes.
    let normals = [
        DVec3::NEG_Y,
        DVec3::X,
        DVec3::Y,
        DVec3::NEG_X,
        DVec3::NEG_Z,
        DVec3::Z,
    ];
    assert_eq!(mesh.boundary_faces().len(), 6);
    for &f in mesh.boundary_faces() {
        let q = mesh.face_nodes(f).map(|v| mesh.nodes()[v as usize]);
        let n = (q[1] - q[0]).cross(q[2] - q[1]).normalize();
        assert!(
            (n - normals[f.side as usize]).length() < EPS,
            "side {}",
            f.side + 1
        );
    }
    let q = quadout::hex_quality(&mesh);
    assert!((q.min_scaled_jacobian.unwrap() - 1.0).abs() < EPS);
    assert!((q.min_edge_length.unwrap() - 0.5).abs() < EPS);
}

#[test]
fn scaled_jacobian_of_sheared_and_inverted_hexes() {
    let unit = quadout::HEX_CORNERS.map(|[a, b, c]| DVec3::new(a as f64, b as f64, c as f64));
    assert!((quadout::hex_scaled_jacobian(unit) - 1.0).abs() < EPS);
    // Shear the top face by 1 in x: the corners see 45° between vertical and the base.
    let mut sheared = unit;
    for p in &mut sheared[4..] {
        p.x += 1.0;
    }
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!((quadout::hex_scaled_jacobian(sheared) - s).abs() < EPS);
    // Swap top and bottom: inside out.
    let mut inverted = unit;
    inverted.rotate_left(4);
    assert!((quadout::hex_scaled_jacobian(inverted) + 1.0).abs() < EPS);
    // A collapsed edge is degenerate, not NaN.
    let mut collapsed = unit;
    collapsed[1] = collapsed[0];
    assert_eq!(quadout::hex_scaled_jacobian(collapsed), 0.0);
    // The report follows moved nodes.
    let mut mesh =
        HexMesh::from_voxels(&grid(1, 1, 1), &bitvec![1], NonManifoldMode::Keep).unwrap();
    for v in 4..8 {
        mesh.nodes_mut()[v].x += 1.0;
    }
    let q = quadout::hex_quality(&mesh);
    assert!((q.min_scaled_jacobian.unwrap() - s).abs() < EPS);
}

// Two voxels sharing an edge: kept, they share its two nodes; split, they share nothing.
#[test]
fn split_separates_voxels_sharing_an_edge() {
    let f = hexutil::fixture("edge_pair");
    let keep = HexMesh::from_voxels(&f.grid, &f.mask, NonManifoldMode::Keep).unwrap();
    let split = HexMesh::from_voxels(&f.grid, &f.mask, NonManifoldMode::Split).unwrap();
    assert_eq!((keep.num_nodes(), split.num_nodes()), (14, 16));
    assert_eq!(keep.betti(), [1, 0, 0]);
    assert_eq!(split.betti(), [2, 0, 0]);
    let shared = |m: &HexMesh| {
        let [a, b] = [m.hexes()[0], m.hexes()[1]];
        a.iter().filter(|v| b.contains(v)).count()
    };
    assert_eq!((shared(&keep), shared(&split)), (2, 0));
    assert!(!hexutil::nonmanifold_places(&keep).is_empty());
    assert!(hexutil::nonmanifold_places(&split).is_empty());
}

// See the fixture: the edge's two voxels are face-connected at both ends, so copies cannot
// separate them; split fills, reports it, and the mesh is manifold.
#[test]
fn split_falls_back_to_filling_where_copies_cannot_help() {
    for name in ["sealed_edge_cavity", "annulus_vertex"] {
        let f = hexutil::fixture(name);
        let options = HexDefectOptions {
            nonmanifold: NonManifoldResolution::Split,
            min_component_voxels: 0,
        };
        let (mesh, report) = hexutil::mesh(&f, &options);
        assert!(!report.split_fallback.is_empty(), "{name}");
        assert_eq!(
            mesh.num_elements(),
            f.mask.count_ones() + report.split_fallback.len()
        );
        assert!(hexutil::nonmanifold_places(&mesh).is_empty(), "{name}");
        // Kept, the same mask is not manifold.
        let keep = HexMesh::from_voxels(&f.grid, &f.mask, NonManifoldMode::Keep).unwrap();
        assert!(!hexutil::nonmanifold_places(&keep).is_empty(), "{name}");
    }
}

#[test]
fn fill_takes_the_void_voxel_with_the_higher_fraction() {
    let f = hexutil::fixture("edge_pair");
    // Voxels 0 (0, 0, 0) and 3 (1, 1, 0) retained; 1 and 2 open.
    let options = HexDefectOptions {
        nonmanifold: NonManifoldResolution::Fill,
        min_component_voxels: 0,
    };
    let by_fraction = |fr: [f64; 4]| {
        let r = quadout::resolve_hex_defects(&f.grid, &f.mask, Some(&fr), &options).unwrap();
        assert_eq!(r.report.filled.len(), 1);
        r.report.filled[0].voxel
    };
    assert_eq!(by_fraction([1.0, 0.2, 0.4, 1.0]), 2);
    assert_eq!(by_fraction([1.0, 0.4, 0.2, 1.0]), 1);
    assert_eq!(by_fraction([1.0, 0.3, 0.3, 1.0]), 1);
}

#[test]
fn small_components_are_dropped_with_locations() {
    let f = hexutil::fixture("speck");
    let options = HexDefectOptions {
        nonmanifold: NonManifoldResolution::Keep,
        min_component_voxels: 2,
    };
    let r = quadout::resolve_hex_defects(&f.grid, &f.mask, None, &options).unwrap();
    assert_eq!(r.report.components_dropped, 1);
    assert_eq!(
        r.report.small_components_found[0].cells,
        vec![f.grid.voxel_index(3, 3, 1)]
    );
    assert_eq!(r.mask.count_ones(), 8);
    // Voxels touching at a corner are one component (26-connectivity).
    let pair = hexutil::fixture("vertex_pair");
    assert!(
        hexdefects::find_small_hex_components(&pair.grid, &pair.mask, 2)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn cavity_side_sets_face_the_cavity() {
    let f = hexutil::fixture("block_cavity");
    let mesh = HexMesh::from_voxels(&f.grid, &f.mask, NonManifoldMode::Keep).unwrap();
    let sets = mesh.side_sets();
    let names: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["outer", "cavity_1"]);
    assert_eq!((sets[0].sides.len(), sets[1].sides.len()), (54, 6));
    // Each cavity face's outward normal points into the centre voxel.
    let centre = DVec3::splat(1.5);
    for &s in &sets[1].sides {
        let q = mesh.face_nodes(s).map(|v| mesh.nodes()[v as usize]);
        let mid = (q[0] + q[1] + q[2] + q[3]) / 4.0;
        let n = (q[1] - q[0]).cross(q[2] - q[1]);
        assert!(n.dot(centre - mid) > 0.0);
    }
    let node_sets = mesh.node_sets();
    assert_eq!(node_sets[1].nodes.len(), 8);
}

#[test]
fn empty_mesh_and_obj() {
    let g = grid(2, 2, 2);
    let mesh = HexMesh::from_voxels(&g, &bitvec![0; 8], NonManifoldMode::Keep).unwrap();
    assert!(mesh.is_empty());
    assert_eq!(mesh.betti(), [0, 0, 0]);
    assert!(mesh.side_sets().is_empty());
    let err = quadout::write_hex_mesh(Vec::new(), &mesh, Format::Exodus).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::EmptyMesh { .. }));
    for f in [
        Format::VtkAscii,
        Format::VtkBinary,
        Format::Vtu,
        Format::Msh,
        Format::Abaqus,
    ] {
        quadout::write_hex_mesh(Vec::new(), &mesh, f).unwrap();
    }
    let one =
        HexMesh::from_voxels(&g, &bitvec![1, 0, 0, 0, 0, 0, 0, 0], NonManifoldMode::Keep).unwrap();
    let err = quadout::write_hex_mesh(Vec::new(), &one, Format::Obj).unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::Unsupported { format: "OBJ", .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .starts_with("OBJ cannot hold volume elements"),
        "{err}"
    );
    let mut obj = Vec::new();
    quadout::obj::write_hex_boundary(&mut obj, &one).unwrap();
    let text = String::from_utf8(obj).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 6);
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), 8);
}

#[test]
fn hex_writers_stream_into_any_write() {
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
    let g = grid(16, 16, 16);
    let mesh = HexMesh::from_voxels(&g, &bitvec![1; g.len()], NonManifoldMode::Keep).unwrap();
    for f in Format::ALL.into_iter().filter(|&f| f != Format::Obj) {
        let err = quadout::write_hex_mesh(Failing(100), &mesh, f).unwrap_err();
        assert!(matches!(err.kind(), ErrorKind::Io(_)), "{f:?}");
    }
}

#[test]
fn integer_fields_beyond_32_bits_are_refused_by_vtk_legacy() {
    let mut mesh =
        HexMesh::from_voxels(&grid(1, 1, 1), &bitvec![1], NonManifoldMode::Keep).unwrap();
    mesh.add_cell_field_i64("label", &[1 << 40]).unwrap();
    let err = quadout::write_hex_mesh(Vec::new(), &mesh, Format::VtkBinary).unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::ValueOutOfRange { .. }));
    quadout::write_hex_mesh(Vec::new(), &mesh, Format::Vtu).unwrap();
    let err = mesh.add_cell_field("label", &[1.0]).unwrap_err();
    assert!(matches!(
        err.kind(),
        ErrorKind::BadName { .. } | ErrorKind::DuplicateName { .. }
    ));
}

// A checkerboard is all non-manifold edges and vertices; filling iterates until none is
// left and only adds the voxels it reports.
#[test]
fn filling_a_checkerboard_leaves_no_defect() {
    let g = grid(6, 6, 6);
    let mask: BitVec = (0..g.len())
        .map(|v| g.voxel_coords(v).iter().sum::<usize>() % 2 == 0)
        .collect();
    let found = hexdefects::find_nonmanifold(&g, &mask).unwrap();
    assert!(found.edges.len() > 50 && found.vertices.len() > 50);
    let options = HexDefectOptions {
        nonmanifold: NonManifoldResolution::Fill,
        min_component_voxels: 0,
    };
    let r = quadout::resolve_hex_defects(&g, &mask, None, &options).unwrap();
    assert!(
        hexdefects::find_nonmanifold(&g, &r.mask)
            .unwrap()
            .is_empty()
    );
    assert_eq!(
        r.mask.count_ones() - mask.count_ones(),
        r.report.filled.len()
    );
    let mesh = r.extract(&g).unwrap();
    assert!(hexutil::nonmanifold_places(&mesh).is_empty());
}

// The hex defect report is part of the machine-readable record of a run (feature `serde`).
#[cfg(feature = "serde")]
#[test]
fn hex_reports_serialize() {
    let f = hexutil::fixture("sealed_edge_cavity");
    let options = HexDefectOptions {
        nonmanifold: NonManifoldResolution::Split,
        min_component_voxels: 2,
    };
    let (mesh, report) = hexutil::mesh(&f, &options);
    insta::assert_yaml_snapshot!("sealed_edge_cavity_hex_defect_report", report);
    insta::assert_yaml_snapshot!("sealed_edge_cavity_hex_quality", quadout::hex_quality(&mesh), {
        ".min_scaled_jacobian" => insta::rounded_redaction(6),
        ".avg_scaled_jacobian" => insta::rounded_redaction(6),
        ".min_edge_length" => insta::rounded_redaction(6),
    });
}

// keep_features3: a hollow 5³ box (a cavity) with a tunnel-free tube beside it and a lone
// voxel; keeping one component and no cavity leaves the box, filled.
#[test]
fn keep_features3_drops_components_and_fills_cavities() {
    let g = grid(9, 5, 5);
    let mut mask = bitvec![0; g.len()];
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                let shell = [i, j, k].iter().any(|&x| x == 0 || x == 4);
                if shell || (i, j, k) == (2, 2, 2) {
                    // The centre voxel makes the cavity a hollow shell around a core.
                    mask.set(g.voxel_index(i, j, k), true);
                }
            }
        }
    }
    mask.set(g.voxel_index(8, 4, 4), true);
    assert_eq!(quadout::cell_betti3(&g, &mask).unwrap(), [3, 0, 1]);
    let centre = g.voxel_index(2, 2, 2);
    let cavity_voxel = g.voxel_index(1, 1, 1);
    let mut kept = mask.clone();
    // Seeds ranked: the box first, then the lone voxel; the box's cavity.
    let report = quadout::keep_features3(
        &g,
        &mut kept,
        &[g.voxel_index(0, 0, 0), centre],
        &[cavity_voxel],
        1,
        0,
    )
    .unwrap();
    assert_eq!(report.components, [3, 1]);
    assert_eq!(report.cavities, [1, 0]);
    assert_eq!(report.voxels_removed, 2);
    // The core went with the dropped components, so the cavity is the whole 3³ interior.
    assert_eq!(report.voxels_filled, 27);
    assert_eq!(quadout::cell_betti3(&g, &kept).unwrap(), [1, 0, 0]);
    // Keeping the cavity leaves it; a seed outside every cavity is skipped.
    let mut kept = mask.clone();
    let report = quadout::keep_features3(
        &g,
        &mut kept,
        &[0],
        &[g.voxel_index(7, 0, 0), cavity_voxel],
        1,
        1,
    )
    .unwrap();
    assert_eq!(report.cavities, [1, 1]);
    assert_eq!(quadout::cell_betti3(&g, &kept).unwrap(), [1, 0, 1]);
}
