//! Fixture loading and the one `check` helper the data-driven tests call.

use std::path::Path;

use bitvec::prelude::*;
use glam::DVec2;
use quadout::{DefectOptions, DefectReport, QuadMesh, defects};
use vfgrid::{BBox, Grid};

/// A fixture: its grid (cell size 1, origin 0) and mask.
pub struct Fixture {
    pub name: String,
    pub grid: Grid,
    pub mask: BitVec,
}

/// Parses a mask drawing (see `fixtures/README.md`). Panics with the path and line on a bad
/// fixture: fixtures are ours.
pub fn parse(name: &str, text: &str) -> Fixture {
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("# ") && !l.trim().is_empty())
        .map(str::trim)
        .collect();
    let ny = rows.len();
    let nx = rows[0].len();
    let grid = Grid::new(
        BBox::new(DVec2::ZERO, DVec2::new(nx as f64, ny as f64)),
        nx,
        ny,
    )
    .expect("fixture grid");
    let mut mask = bitvec![0; nx * ny];
    for (line, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), nx, "{name}: row {line} has {} cells", row.len());
        let j = ny - 1 - line;
        for (i, c) in row.chars().enumerate() {
            match c {
                '#' => mask.set(j * nx + i, true),
                '.' => {}
                _ => panic!("{name}: line {line}: unexpected {c:?}"),
            }
        }
    }
    Fixture {
        name: name.to_string(),
        grid,
        mask,
    }
}

pub fn load(path: &Path) -> Fixture {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse(&path.file_stem().unwrap().to_string_lossy(), &text)
}

/// Deterministic fractions: retained cells in [0.55, 0.95], others in [0.05, 0.45].
pub fn fractions(f: &Fixture) -> Vec<f64> {
    (0..f.grid.len())
        .map(|c| {
            let wobble = ((c * 7 + 3) % 9) as f64 * 0.05;
            if f.mask[c] {
                0.55 + wobble
            } else {
                0.05 + wobble
            }
        })
        .collect()
}

/// A mesh with the fields the pipeline attaches: `volume_fraction`, `component`, and the
/// node field `node_x` (the node's x, to check node data round trips).
pub fn mesh(f: &Fixture, options: &DefectOptions) -> (QuadMesh, DefectReport) {
    let vf = fractions(f);
    let (mut mesh, report) =
        quadout::build_mesh(&f.grid, &f.mask, Some(&vf), options).expect("mesh");
    let (labels, _) = defects::component_labels(&f.grid, &f.mask).expect("labels");
    let comp: Vec<i64> = labels
        .iter()
        .map(|&l| if l == u32::MAX { -1 } else { l as i64 })
        .collect();
    mesh.add_cell_field_i64("component", &comp).expect("field");
    let w = f.grid.nx() + 1;
    let xs: Vec<f64> = (0..w * (f.grid.ny() + 1))
        .map(|g| f.grid.node(g % w, g / w).x)
        .collect();
    mesh.add_node_field("node_x", &xs).expect("field");
    (mesh, report)
}

/// Everything extraction, defect resolution and quality say about a fixture, as text.
pub fn check(f: &Fixture, options: &DefectOptions) -> String {
    let (mesh, report) = mesh(f, options);
    let mut out = String::new();
    use std::fmt::Write;
    writeln!(
        out,
        "fixture {} ({} x {} cells)",
        f.name,
        f.grid.nx(),
        f.grid.ny()
    )
    .unwrap();
    writeln!(out, "options {options:?}").unwrap();
    writeln!(out, "{report}").unwrap();
    for p in &report.pinches_found {
        writeln!(
            out,
            "  pinch at node {:?} between cells {:?}",
            p.node, p.cells
        )
        .unwrap();
    }
    for c in &report.small_components_found {
        writeln!(out, "  small component of cells {:?}", c.cells).unwrap();
    }
    for c in &report.pinches_filled {
        writeln!(out, "  filled cell {} at node {:?}", c.cell, c.node).unwrap();
    }
    writeln!(
        out,
        "nodes {} elements {}",
        mesh.num_nodes(),
        mesh.num_elements()
    )
    .unwrap();
    for (e, q) in mesh.quads().iter().enumerate() {
        writeln!(
            out,
            "  element {e} cell {} nodes {q:?}",
            mesh.element_cells()[e]
        )
        .unwrap();
    }
    for l in mesh.loops() {
        let nodes: Vec<(usize, usize)> = l
            .sides
            .iter()
            .map(|&s| mesh.node_grid_coords(mesh.side_nodes(s)[0]))
            .collect();
        writeln!(out, "loop {:?} through grid nodes {nodes:?}", l.kind).unwrap();
    }
    for s in mesh.node_sets() {
        writeln!(out, "node set {} {:?}", s.name, s.nodes).unwrap();
    }
    writeln!(out, "{}", quadout::quality(&mesh)).unwrap();
    out
}
