//! Voxel fixtures, the `check` helper the data-driven hex tests call, and independent
//! references: homology over Z/2 by matrix ranks and a mesh-level manifold check, both from
//! the mesh's connectivity alone (hash maps, nothing shared with the crate's code).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;
use std::path::Path;

use bitvec::prelude::*;
use glam::DVec3;
use quadout::{HexDefectOptions, HexDefectReport, HexMesh, VoxelGrid, hexdefects};

/// A voxel fixture: its grid (voxel size 1, origin 0) and mask.
pub struct Fixture {
    pub name: String,
    pub grid: VoxelGrid,
    pub mask: BitVec,
}

/// Parses a voxel drawing (see `fixtures3d/README.md`). Panics with the name and line on a
/// bad fixture: fixtures are ours.
pub fn parse(name: &str, text: &str) -> Fixture {
    let mut layers: Vec<Vec<&str>> = vec![Vec::new()];
    for line in text.lines().filter(|l| !l.starts_with("# ")) {
        let line = line.trim();
        if line.is_empty() {
            if !layers.last().unwrap().is_empty() {
                layers.push(Vec::new());
            }
        } else {
            layers.last_mut().unwrap().push(line);
        }
    }
    if layers.last().unwrap().is_empty() {
        layers.pop();
    }
    let nz = layers.len();
    let ny = layers[0].len();
    let nx = layers[0][0].len();
    let grid = VoxelGrid::new(DVec3::ZERO, DVec3::ONE, nx, ny, nz).expect("fixture grid");
    let mut mask = bitvec![0; grid.len()];
    for (k, rows) in layers.iter().enumerate() {
        assert_eq!(rows.len(), ny, "{name}: layer {k} has {} rows", rows.len());
        for (line, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), nx, "{name}: layer {k} row {line}");
            let j = ny - 1 - line;
            for (i, c) in row.chars().enumerate() {
                match c {
                    '#' => mask.set(grid.voxel_index(i, j, k), true),
                    '.' => {}
                    _ => panic!("{name}: layer {k} line {line}: unexpected {c:?}"),
                }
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

pub fn fixture(name: &str) -> Fixture {
    load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/fixtures3d/{name}.txt")))
}

/// Deterministic fractions: retained voxels in [0.55, 0.95], others in [0.05, 0.45].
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
/// node field `node_z` (the node's z, to check node data round trips).
pub fn mesh(f: &Fixture, options: &HexDefectOptions) -> (HexMesh, HexDefectReport) {
    let vf = fractions(f);
    let (mut mesh, report) =
        quadout::build_hex_mesh(&f.grid, &f.mask, Some(&vf), options).expect("mesh");
    let (labels, _) = hexdefects::hex_component_labels(&f.grid, &f.mask).expect("labels");
    let comp: Vec<i64> = labels
        .iter()
        .map(|&l| if l == u32::MAX { -1 } else { l as i64 })
        .collect();
    mesh.add_cell_field_i64("component", &comp).expect("field");
    let zs: Vec<f64> = (0..f.grid.num_grid_nodes())
        .map(|g| {
            let [i, j, k] = f.grid.node_coords(g);
            f.grid.node(i, j, k).z
        })
        .collect();
    mesh.add_node_field("node_z", &zs).expect("field");
    (mesh, report)
}

/// Everything extraction, defect resolution, Betti numbers and quality say about a fixture.
pub fn check(f: &Fixture, options: &HexDefectOptions) -> String {
    let (mesh, report) = mesh(f, options);
    let mut out = String::new();
    let [nx, ny, nz] = f.grid.dims();
    writeln!(out, "fixture {} ({nx} x {ny} x {nz} voxels)", f.name).unwrap();
    writeln!(out, "options {options:?}").unwrap();
    writeln!(out, "{report}").unwrap();
    for e in &report.edges_found {
        writeln!(
            out,
            "  non-manifold edge {:?} from {:?}, voxels {:?}",
            e.axis, e.node, e.voxels
        )
        .unwrap();
    }
    for v in &report.vertices_found {
        writeln!(
            out,
            "  non-manifold vertex {:?}: {} retained groups, {} void groups",
            v.node, v.retained_groups, v.void_groups
        )
        .unwrap();
    }
    for c in &report.small_components_found {
        writeln!(out, "  small component of voxels {:?}", c.cells).unwrap();
    }
    for v in report.filled.iter().chain(&report.split_fallback) {
        writeln!(out, "  filled voxel {} at node {:?}", v.voxel, v.node).unwrap();
    }
    writeln!(
        out,
        "betti of the input (labelling) {:?}, of the mesh {:?}",
        quadout::cell_betti3(&f.grid, &f.mask).unwrap(),
        mesh.betti()
    )
    .unwrap();
    writeln!(
        out,
        "nodes {} elements {}",
        mesh.num_nodes(),
        mesh.num_elements()
    )
    .unwrap();
    for (e, h) in mesh.hexes().iter().enumerate() {
        writeln!(
            out,
            "  element {e} voxel {} nodes {h:?}",
            mesh.element_voxels()[e]
        )
        .unwrap();
    }
    for s in mesh.side_sets() {
        let faces: Vec<(u32, u8)> = s.sides.iter().map(|f| (f.element, f.side + 1)).collect();
        writeln!(out, "side set {} ({} faces) {faces:?}", s.name, faces.len()).unwrap();
    }
    for s in mesh.node_sets() {
        writeln!(out, "node set {} {:?}", s.name, s.nodes).unwrap();
    }
    writeln!(out, "{}", quadout::hex_quality(&mesh)).unwrap();
    out
}

/// The cells of a hex mesh as a complex, from its connectivity only.
struct Complex {
    vertices: Vec<u32>,
    edges: Vec<[u32; 2]>,
    faces: Vec<[u32; 4]>,
}

const EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 0],
    [4, 5],
    [5, 6],
    [6, 7],
    [7, 4],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];
const FACES: [[usize; 4]; 6] = [
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [0, 4, 7, 3],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

fn edge_key(a: u32, b: u32) -> [u32; 2] {
    [a.min(b), a.max(b)]
}

fn face_key(h: &[u32; 8], f: [usize; 4]) -> [u32; 4] {
    let mut q = f.map(|c| h[c]);
    q.sort_unstable();
    q
}

fn complex(mesh: &HexMesh) -> Complex {
    let mut vertices = BTreeSet::new();
    let mut edges = BTreeSet::new();
    let mut faces = BTreeSet::new();
    for h in mesh.hexes() {
        vertices.extend(h.iter().copied());
        for [a, b] in EDGES {
            edges.insert(edge_key(h[a], h[b]));
        }
        for f in FACES {
            faces.insert(face_key(h, f));
        }
    }
    Complex {
        vertices: vertices.into_iter().collect(),
        edges: edges.into_iter().collect(),
        faces: faces.into_iter().collect(),
    }
}

/// Rank over Z/2 of the matrix whose columns are `cols` (row indices of the ones).
fn rank(cols: Vec<Vec<usize>>, rows: usize) -> usize {
    let words = rows.div_ceil(64);
    let mut pivots: BTreeMap<usize, Vec<u64>> = BTreeMap::new();
    let mut rank = 0;
    for col in cols {
        let mut v = vec![0u64; words];
        for r in col {
            v[r / 64] ^= 1 << (r % 64);
        }
        while let Some(top) = (0..words).rev().find(|&w| v[w] != 0) {
            let bit = top * 64 + 63 - v[top].leading_zeros() as usize;
            match pivots.get(&bit) {
                Some(p) => {
                    for (x, y) in v.iter_mut().zip(p) {
                        *x ^= y;
                    }
                }
                None => {
                    pivots.insert(bit, v);
                    rank += 1;
                    break;
                }
            }
        }
    }
    rank
}

/// `[b0, b1, b2, b3]` of the mesh over Z/2, by ranks of the boundary matrices.
pub fn betti_by_ranks(mesh: &HexMesh) -> [usize; 4] {
    let c = complex(mesh);
    let vid: BTreeMap<u32, usize> = c
        .vertices
        .iter()
        .enumerate()
        .map(|(k, &v)| (v, k))
        .collect();
    let eid: BTreeMap<[u32; 2], usize> = c.edges.iter().enumerate().map(|(k, &e)| (e, k)).collect();
    let fid: BTreeMap<[u32; 4], usize> = c.faces.iter().enumerate().map(|(k, &f)| (f, k)).collect();
    let d1: Vec<Vec<usize>> = c
        .edges
        .iter()
        .map(|e| vec![vid[&e[0]], vid[&e[1]]])
        .collect();
    // A face's four edges: those of a hex face, by its sorted nodes in cyclic order.
    let mut face_edges: BTreeMap<[u32; 4], Vec<usize>> = BTreeMap::new();
    let mut d3 = Vec::new();
    for h in mesh.hexes() {
        let mut col = Vec::new();
        for f in FACES {
            let key = face_key(h, f);
            col.push(fid[&key]);
            face_edges.entry(key).or_insert_with(|| {
                (0..4)
                    .map(|k| eid[&edge_key(h[f[k]], h[f[(k + 1) % 4]])])
                    .collect()
            });
        }
        d3.push(col);
    }
    let d2: Vec<Vec<usize>> = c.faces.iter().map(|f| face_edges[f].clone()).collect();
    let (nv, ne, nf, nc) = (
        c.vertices.len(),
        c.edges.len(),
        c.faces.len(),
        mesh.num_elements(),
    );
    let (r1, r2, r3) = (rank(d1, nv), rank(d2, ne), rank(d3, nf));
    [nv - r1, ne - r1 - r2, nf - r2 - r3, nc - r3]
}

/// The places where the mesh, from its connectivity alone, is not a 3-manifold with
/// boundary: edges whose hexes are not face-connected around them, and nodes whose link
/// (one triangle per hex, its corners the hex's edges at the node, its sides the hex's
/// faces at the node) is not a disc or a sphere. Empty when the mesh is manifold.
pub fn nonmanifold_places(mesh: &HexMesh) -> Vec<String> {
    let mut bad = Vec::new();
    // Hexes around each edge, and the faces they share there.
    let mut around: BTreeMap<[u32; 2], Vec<usize>> = BTreeMap::new();
    let mut at_node: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (e, h) in mesh.hexes().iter().enumerate() {
        for [a, b] in EDGES {
            around.entry(edge_key(h[a], h[b])).or_default().push(e);
        }
        for &v in h {
            at_node.entry(v).or_default().push(e);
        }
    }
    let faces_of = |e: usize| -> BTreeSet<[u32; 4]> {
        let h = &mesh.hexes()[e];
        FACES.iter().map(|&f| face_key(h, f)).collect()
    };
    let connected = |items: &[usize], joined: &dyn Fn(usize, usize) -> bool| {
        let mut seen = vec![false; items.len()];
        let mut stack = vec![0];
        seen[0] = true;
        while let Some(x) = stack.pop() {
            for y in 0..items.len() {
                if !seen[y] && joined(items[x], items[y]) {
                    seen[y] = true;
                    stack.push(y);
                }
            }
        }
        seen.iter().all(|&s| s)
    };
    for (edge, hexes) in &around {
        let shares = |a: usize, b: usize| {
            faces_of(a)
                .intersection(&faces_of(b))
                .any(|f| f.contains(&edge[0]) && f.contains(&edge[1]))
        };
        if !connected(hexes, &shares) {
            bad.push(format!("edge {edge:?} (hexes {hexes:?})"));
        }
    }
    for (&v, hexes) in &at_node {
        // Link of v: vertices = edges at v, edges = faces at v, triangles = hexes.
        let mut link_v = BTreeSet::new();
        let mut link_e: BTreeMap<[u32; 4], usize> = BTreeMap::new();
        for &e in hexes {
            let h = &mesh.hexes()[e];
            for [a, b] in EDGES {
                if h[a] == v || h[b] == v {
                    link_v.insert(edge_key(h[a], h[b]));
                }
            }
            for f in FACES {
                let key = face_key(h, f);
                if key.contains(&v) {
                    *link_e.entry(key).or_default() += 1;
                }
            }
        }
        let shares = |a: usize, b: usize| {
            faces_of(a)
                .intersection(&faces_of(b))
                .any(|f| f.contains(&v))
        };
        let chi = link_v.len() as i64 - link_e.len() as i64 + hexes.len() as i64;
        let closed = link_e.values().all(|&n| n == 2);
        let ok = connected(hexes, &shares) && chi == if closed { 2 } else { 1 };
        if !ok {
            bad.push(format!("node {v} (link chi {chi}, closed {closed})"));
        }
    }
    bad
}
