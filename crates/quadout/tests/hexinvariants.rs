//! Properties of hex extraction and defect resolution on random voxel masks (proptest, with
//! its deterministic runner), checked against independent references in `hexutil`.

use bitvec::prelude::*;
use glam::DVec3;
use proptest::prelude::*;
use quadout::{
    HexDefectOptions, HexMesh, NonManifoldMode, NonManifoldResolution, VoxelGrid, hexdefects,
};

use crate::hexutil;

fn masks() -> impl Strategy<Value = (VoxelGrid, BitVec)> {
    (1usize..6, 1usize..6, 1usize..5).prop_flat_map(|(nx, ny, nz)| {
        (
            proptest::collection::vec(any::<bool>(), nx * ny * nz),
            0.2f64..0.8,
        )
            .prop_map(move |(v, _)| {
                let g = VoxelGrid::new(DVec3::ZERO, DVec3::ONE, nx, ny, nz).unwrap();
                (g, v.into_iter().collect::<BitVec>())
            })
    })
}

/// Random fractions in [0, 1] from a seed, for the fill choice.
fn fractions(n: usize, seed: u64) -> Vec<f64> {
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    // The mesh's own Betti numbers (node graph, Euler characteristic, cavities) equal the
    // labelling of the input for kept meshes, and the ranks over Z/2 for every mode.
    #[test]
    fn betti_numbers_agree((g, mask) in masks()) {
        let labelled = quadout::cell_betti3(&g, &mask).unwrap();
        let keep = HexMesh::from_voxels(&g, &mask, NonManifoldMode::Keep).unwrap();
        let ranks = hexutil::betti_by_ranks(&keep);
        prop_assert_eq!(keep.betti(), labelled);
        prop_assert_eq!([ranks[0], ranks[1], ranks[2]], labelled);
        prop_assert_eq!(ranks[3], 0);
        // Euler characteristic: V − E + F − C = b0 − b1 + b2.
        let split = HexMesh::from_voxels(&g, &mask, NonManifoldMode::Split).unwrap();
        let ranks = hexutil::betti_by_ranks(&split);
        prop_assert_eq!(split.betti(), [ranks[0], ranks[1], ranks[2]]);
        // Side sets: one cavity set per enclosed region the mesh has.
        prop_assert_eq!(keep.num_cavities(), labelled[2]);
        prop_assert_eq!(split.num_cavities(), split.betti()[2]);
        // Every boundary face is in exactly one side set.
        let faces: usize = split.side_sets().iter().map(|s| s.sides.len()).sum();
        prop_assert_eq!(faces, split.boundary_faces().len());
    }

    // The voxel rule for non-manifold vertices and edges is exactly where the kept mesh,
    // checked from its connectivity alone, is not a manifold.
    #[test]
    fn the_voxel_rule_is_the_mesh_rule((g, mask) in masks()) {
        let keep = HexMesh::from_voxels(&g, &mask, NonManifoldMode::Keep).unwrap();
        let found = hexdefects::find_nonmanifold(&g, &mask).unwrap();
        let places = hexutil::nonmanifold_places(&keep);
        prop_assert_eq!(found.is_empty(), places.is_empty(), "{:?} vs {:?}", found, places);
        let bad_nodes = places.iter().filter(|p| p.starts_with("node")).count();
        let bad_edges = places.len() - bad_nodes;
        prop_assert_eq!((found.vertices.len(), found.edges.len()), (bad_nodes, bad_edges));
    }

    // Fill leaves no defect; split leaves a manifold mesh, filling only where it reports.
    #[test]
    fn resolution_leaves_no_defect((g, mask) in masks(), seed in any::<u64>(), min in 0usize..4) {
        let f = fractions(g.len(), seed);
        for nonmanifold in [NonManifoldResolution::Fill, NonManifoldResolution::Split] {
            let options = HexDefectOptions { nonmanifold, min_component_voxels: min };
            let r = quadout::resolve_hex_defects(&g, &mask, Some(&f), &options).unwrap();
            let dropped: usize = r.report.small_components_found.iter().map(|c| c.cells.len()).sum();
            let added = r.report.filled.len() + r.report.split_fallback.len();
            prop_assert_eq!(r.mask.count_ones(), mask.count_ones() - dropped + added);
            for v in r.report.filled.iter().chain(&r.report.split_fallback) {
                prop_assert!(r.mask[v.voxel] && !mask[v.voxel]);
            }
            let mesh = r.extract(&g).unwrap();
            let places = hexutil::nonmanifold_places(&mesh);
            prop_assert!(places.is_empty(), "{:?}: {:?}", nonmanifold, places);
            if nonmanifold == NonManifoldResolution::Fill {
                prop_assert!(hexdefects::find_nonmanifold(&g, &r.mask).unwrap().is_empty());
            }
            if min > 1 {
                prop_assert!(hexdefects::find_small_hex_components(&g, &r.mask, min).unwrap().is_empty());
            }
        }
    }
}
