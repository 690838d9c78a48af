use quadout::{HexDefectOptions, NonManifoldResolution};

use crate::hexutil;

const OPTIONS: [(&str, HexDefectOptions); 3] = [
    (
        "keep",
        HexDefectOptions {
            nonmanifold: NonManifoldResolution::Keep,
            min_component_voxels: 0,
        },
    ),
    (
        "fill",
        HexDefectOptions {
            nonmanifold: NonManifoldResolution::Fill,
            min_component_voxels: 2,
        },
    ),
    (
        "split",
        HexDefectOptions {
            nonmanifold: NonManifoldResolution::Split,
            min_component_voxels: 0,
        },
    ),
];

#[test]
fn fixtures() {
    insta::glob!("fixtures3d/*.txt", |path| {
        let f = hexutil::load(path);
        for (name, options) in OPTIONS {
            insta::assert_snapshot!(name, hexutil::check(&f, &options));
        }
    });
}

// The Betti numbers of every fixture: from the labelling of the input, from the mesh itself
// and by matrix ranks over Z/2, for every resolution (the CLI checks the first against the
// written mesh; split meshes may differ from the input, by design).
#[test]
fn fixture_betti_numbers() {
    let expected: [(&str, [usize; 3]); 9] = [
        ("single_voxel", [1, 0, 0]),
        ("block_cavity", [1, 0, 1]),
        ("ring", [1, 1, 0]),
        ("edge_pair", [1, 0, 0]),
        ("vertex_pair", [1, 0, 0]),
        ("annulus_vertex", [1, 0, 0]),
        ("checker", [1, 0, 1]),
        ("sealed_edge_cavity", [1, 0, 1]),
        ("speck", [2, 0, 0]),
    ];
    for (name, betti) in expected {
        let f = hexutil::fixture(name);
        assert_eq!(
            quadout::cell_betti3(&f.grid, &f.mask).unwrap(),
            betti,
            "{name}"
        );
        for (mode, options) in OPTIONS {
            let (mesh, _) = hexutil::mesh(&f, &options);
            let ranks = hexutil::betti_by_ranks(&mesh);
            assert_eq!(ranks[3], 0, "{name} {mode}");
            assert_eq!(
                mesh.betti(),
                [ranks[0], ranks[1], ranks[2]],
                "{name} {mode}"
            );
            if mode == "keep" {
                assert_eq!(mesh.betti(), betti, "{name} {mode}");
            }
        }
    }
}
