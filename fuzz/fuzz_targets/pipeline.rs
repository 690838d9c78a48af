//! The whole pipeline on arbitrary small soups and grids: volume fractions, the diagram,
//! a mesh at a threshold, the summary. Never a panic; the diagram's Betti numbers at the
//! threshold equal those found by labelling the retained cells, and the mesh's own.
#![no_main]
use libfuzzer_sys::fuzz_target;
use vfmesh::{GridSpec, MeshRequest, Pipeline};

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let (head, body) = data.split_at(4);
    let nx = 1 + head[0] as usize % 24;
    let ny = 1 + head[1] as usize % 24;
    let t = (1 + head[2] as usize) as f64 / 256.0;
    let flip = head[3] & 1 == 1;
    // Coordinates from pairs of bytes in [-8, 8], polylines split at 0xFF bytes.
    let mut polylines = Vec::new();
    for chunk in body.split(|&b| b == 0xFF) {
        let line: Vec<glam::DVec2> = chunk
            .chunks_exact(2)
            .map(|c| glam::DVec2::new(c[0] as f64 / 16.0 - 8.0, c[1] as f64 / 16.0 - 8.0))
            .collect();
        if line.len() >= 2 {
            polylines.push(line);
        }
    }
    let Ok(run) = Pipeline::new(polylines, GridSpec::Cells { nx, ny })
        .flip(flip)
        .run()
    else {
        return;
    };
    let diagram = run.diagram().expect("fractions of a valid run are finite");
    let predicted = diagram.betti(t);
    assert_eq!(predicted, run.betti_of_cells(t).unwrap(), "diagram vs labels at {t}");
    if let Ok(outcome) = run.mesh(&MeshRequest::at(t)) {
        assert_eq!(outcome.mesh_betti, predicted, "mesh vs diagram at {t}");
    }
    run.persistence_summary(&[t]).unwrap();
});
