//! The quad mesh of the retained cells of a grid: extraction, fields and boundary sets.

use bitvec::slice::BitSlice;
use glam::DVec2;
use vfgrid::Grid;

use crate::error::{Error, ErrorKind, check_len, check_name};

/// Marks "no node here" in the node maps.
const NONE: u32 = u32::MAX;

/// What extraction does at a pinch point (a grid node where exactly two retained cells meet,
/// diagonally, so the node is non-manifold).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum PinchMode {
    /// Both cells share the node: the mesh is non-manifold there.
    #[default]
    Keep,
    /// The node is duplicated, one copy per cell, so the mesh is manifold. The copy used by
    /// the lower cell (the one with the smaller cell index) comes first in the numbering.
    Split,
}

/// One side of one element: `side` is the local side `0..4`, from local node `side` to local
/// node `(side + 1) % 4`. For a grid cell: 0 bottom, 1 right, 2 top, 3 left. Exodus II and
/// Abaqus number the same sides `side + 1` (S1..S4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Side {
    /// Element id (0-based, cell order).
    pub element: u32,
    /// Local side `0..4`.
    pub side: u8,
}

/// Whether a boundary loop bounds the material from outside or a hole in it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum LoopKind {
    /// Counter-clockwise, positive area: the outside of a component.
    Outer,
    /// Clockwise, negative area: a hole.
    Hole,
}

/// A closed loop of boundary sides, oriented with the material on the left: outer loops run
/// counter-clockwise and hole loops clockwise (y up). Each side ends where the next starts.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoundaryLoop {
    /// Outer or hole.
    pub kind: LoopKind,
    /// The sides in order around the loop.
    pub sides: Vec<Side>,
}

/// A named set of element sides (an Exodus side set, an Abaqus `*SURFACE`, a Gmsh physical
/// curve group).
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SideSet {
    /// `outer` or `hole_<k>` (k from 1).
    pub name: String,
    /// The sides, in loop order.
    pub sides: Vec<Side>,
}

/// A named set of nodes: the nodes of a [`SideSet`], ascending.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NodeSet {
    /// Same name as the side set.
    pub name: String,
    /// Node ids (0-based), ascending, without repeats.
    pub nodes: Vec<u32>,
}

/// Values of a field, one per element or one per node.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FieldData {
    /// Floating-point values.
    F64(Vec<f64>),
    /// Integer values (component ids, labels).
    I64(Vec<i64>),
}

impl FieldData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            FieldData::F64(v) => v.len(),
            FieldData::I64(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `k` as `f64` (integers convert exactly up to 2^53).
    pub fn get_f64(&self, k: usize) -> f64 {
        match self {
            FieldData::F64(v) => v[k],
            FieldData::I64(v) => v[k] as f64,
        }
    }
}

/// A named field on the elements or nodes of a mesh.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Field {
    /// 1 to 32 ASCII letters, digits or `_`.
    pub name: String,
    /// One value per element (cell fields) or per node (node fields).
    pub data: FieldData,
}

impl Field {
    pub(crate) fn new(name: &str, data: FieldData) -> Field {
        Field {
            name: name.to_string(),
            data,
        }
    }
}

/// Everything a [`QuadMesh`] is made of, for meshes built outside [`QuadMesh::extract`] (a
/// fitted mesh whose nodes have moved and whose boundary layer adds elements that are not
/// grid cells). See [`QuadMesh::from_parts`] for the invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshParts {
    /// The grid the mesh was built on: fields given per grid cell or node are gathered
    /// through the provenance below.
    pub grid: Grid,
    /// Node positions.
    pub nodes: Vec<DVec2>,
    /// Per node, the grid node (`j * (nx + 1) + i`) it came from.
    pub node_grid: Vec<u32>,
    /// Element connectivity, counter-clockwise (y up).
    pub quads: Vec<[u32; 4]>,
    /// Per element, the grid cell (`j * nx + i`) it came from.
    pub element_cells: Vec<u32>,
    /// The boundary loops, material on the left.
    pub loops: Vec<BoundaryLoop>,
}

/// The quad mesh of the retained cells of a [`Grid`].
///
/// # Conventions
/// - Nodes are the grid nodes used by at least one retained cell, numbered in row-major grid
///   node order (`j * (nx + 1) + i`, rows from the bottom); a node split at a pinch point
///   ([`PinchMode::Split`]) is followed directly by its second copy.
/// - Elements are the retained cells in cell order (`j * nx + i`). Element `e` of cell `(i, j)`
///   has nodes `[(i, j), (i+1, j), (i+1, j+1), (i, j+1)]`: counter-clockwise with y up.
/// - Ids are 0-based here; writers add 1 where the format is 1-based (MSH, INP, OBJ, Exodus).
/// - The boundary is the set of element sides whose neighbour across is not retained (or
///   outside the grid), chained into [`BoundaryLoop`]s. Where loops meet at a kept pinch point
///   the chain turns right, so loops follow the boundary of the union of closed squares (the
///   convention of `phom`: cells touching at a corner are connected); such a loop visits the
///   pinch node twice. After [`PinchMode::Split`] every loop is simple.
#[derive(Clone, Debug, PartialEq)]
pub struct QuadMesh {
    grid: Grid,
    nodes: Vec<DVec2>,
    node_grid: Vec<u32>,
    quads: Vec<[u32; 4]>,
    elem_cell: Vec<u32>,
    loops: Vec<BoundaryLoop>,
    cell_fields: Vec<Field>,
    node_fields: Vec<Field>,
    /// [`QuadMesh::betti`], once computed (the elements never change after construction).
    betti: BettiCache,
}

/// A computed value that is not part of the mesh: every two caches are equal.
#[derive(Clone, Debug, Default)]
struct BettiCache(std::sync::OnceLock<[usize; 2]>);

impl PartialEq for BettiCache {
    fn eq(&self, _: &BettiCache) -> bool {
        true
    }
}

/// Row `row` of an `nx × ny` cell mask as flags into `flags`, padded by a dropped cell at
/// each end (flag `i + 1` is cell `i`); a row outside the grid is all dropped.
fn row_flags(mask: &BitSlice, nx: usize, ny: usize, row: Option<usize>, flags: &mut Vec<bool>) {
    flags.clear();
    flags.push(false);
    match row {
        Some(r) if r < ny => flags.extend(mask[r * nx..(r + 1) * nx].iter().by_vals()),
        _ => flags.resize(nx + 1, false),
    }
    flags.push(false);
}

impl QuadMesh {
    /// The mesh of the cells of `grid` whose bit in `mask` is set (`mask[j * nx + i]` for cell
    /// `(i, j)`), with pinch points kept or split.
    ///
    /// Errors when `mask.len() != grid.len()` or the grid has 2^31 nodes or more. An empty
    /// mask gives an empty mesh (no nodes, no elements).
    ///
    /// Runs in time linear in the number of cells and keeps two rows of node ids besides the
    /// output.
    pub fn extract(grid: &Grid, mask: &BitSlice, pinches: PinchMode) -> Result<QuadMesh, Error> {
        check_len("mask", grid.len(), mask.len())?;
        let (nx, ny) = (grid.nx(), grid.ny());
        let grid_nodes = (nx as u128 + 1) * (ny as u128 + 1);
        let limit = (u32::MAX / 2) as u128;
        if grid_nodes > limit {
            return Err(Error::new(ErrorKind::TooLarge {
                nodes: grid_nodes,
                limit,
            }));
        }
        let split = pinches == PinchMode::Split;
        // The cell rows below and above the current node row, as plain flags (a bit lookup
        // per corner per node was most of the cost).
        let mut below = vec![false; nx + 2];
        let mut above = vec![false; nx + 2];
        // Sized up front: growing these by doubling copied (and page-faulted) each of them
        // several times over on a 4096² grid. A cell has 4 nodes (a split pinch point is the
        // only second copy of one), so the node bound is loose but only reserves address
        // space; the excess is returned below.
        let cells = mask.count_ones();
        let node_bound = (4 * cells).min(grid_nodes as usize) + if split { cells } else { 0 };
        let mut nodes = Vec::with_capacity(node_bound);
        let mut node_grid = Vec::with_capacity(node_bound);
        let mut quads = Vec::with_capacity(cells);
        let mut elem_cell = Vec::with_capacity(cells);
        // Node ids of the previous and current node rows: [copy for the cell below, copy for
        // the cell above]; the two differ only at a split pinch point.
        let mut prev = vec![[NONE; 2]; nx + 1];
        let mut cur = vec![[NONE; 2]; nx + 1];
        for j in 0..=ny {
            std::mem::swap(&mut below, &mut above);
            row_flags(mask, nx, ny, Some(j), &mut above);
            for i in 0..=nx {
                // Flag k + 1 is cell k of its row.
                let (sw, se, nw, ne) = (below[i], below[i + 1], above[i], above[i + 1]);
                cur[i] = if !(sw || se || nw || ne) {
                    [NONE; 2]
                } else {
                    let id = nodes.len() as u32;
                    let g = (j * (nx + 1) + i) as u32;
                    nodes.push(grid.node(i, j));
                    node_grid.push(g);
                    let pinch = (sw && ne && !se && !nw) || (se && nw && !sw && !ne);
                    if split && pinch {
                        nodes.push(grid.node(i, j));
                        node_grid.push(g);
                        [id, id + 1]
                    } else {
                        [id, id]
                    }
                };
            }
            if j > 0 {
                let row = j - 1;
                for i in 0..nx {
                    if below[i + 1] {
                        // Bottom corners use the copy for the cell above them (index 1), top
                        // corners the copy for the cell below them (index 0).
                        quads.push([prev[i][1], prev[i + 1][1], cur[i + 1][0], cur[i][0]]);
                        elem_cell.push((row * nx + i) as u32);
                    }
                }
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        nodes.shrink_to_fit();
        node_grid.shrink_to_fit();
        let mut mesh = QuadMesh {
            grid: *grid,
            nodes,
            node_grid,
            quads,
            elem_cell,
            loops: Vec::new(),
            cell_fields: Vec::new(),
            node_fields: Vec::new(),
            betti: BettiCache::default(),
        };
        mesh.loops = mesh.trace_loops(mask);
        Ok(mesh)
    }

    /// A mesh from its parts, validated, with no fields yet. Unlike [`QuadMesh::extract`]
    /// the nodes need not be grid nodes nor the elements grid cells: provenance (the grid
    /// node of each node, the grid cell of each element) is what lets
    /// [`add_cell_field`](Self::add_cell_field) and the other field methods take per-grid
    /// values, so an element added along the boundary names the cell it was built from.
    ///
    /// # Invariants (checked; the first one broken is the error)
    /// - one provenance entry per node and per element, each in range of the grid;
    /// - fewer than 2^31 nodes; every node finite;
    /// - every quad has four distinct node ids in range and positive signed area
    ///   (counter-clockwise, y up; convexity is not required);
    /// - no directed edge is used twice (elements do not overlap along an edge);
    /// - each loop is non-empty and closed (each side ends where the next one starts, the
    ///   last where the first starts), its sides are element sides (`side < 4`), and its
    ///   kind matches the sign of its area (outer positive, hole negative);
    /// - the loops hold every boundary side (a side whose reversed edge no element has)
    ///   exactly once, and nothing else.
    ///
    /// Runs in O(m log m) for m elements (one sort of the directed edges).
    pub fn from_parts(parts: MeshParts) -> Result<QuadMesh, Error> {
        let MeshParts {
            grid,
            nodes,
            node_grid,
            quads,
            element_cells,
            loops,
        } = parts;
        let bad = |what: String| Err(Error::new(ErrorKind::InvalidParts(what)));
        let limit = (u32::MAX / 2) as u128;
        if nodes.len() as u128 > limit {
            return Err(Error::new(ErrorKind::TooLarge {
                nodes: nodes.len() as u128,
                limit,
            }));
        }
        check_len("node provenance", nodes.len(), node_grid.len())?;
        check_len("element provenance", quads.len(), element_cells.len())?;
        let grid_nodes = (grid.nx() + 1) * (grid.ny() + 1);
        for (k, p) in nodes.iter().enumerate() {
            if !p.is_finite() {
                return bad(format!("node {k} is not finite ({}, {})", p.x, p.y));
            }
            if node_grid[k] as usize >= grid_nodes {
                return bad(format!(
                    "node {k} comes from grid node {} of {grid_nodes}",
                    node_grid[k]
                ));
            }
        }
        let n = nodes.len() as u32;
        for (e, q) in quads.iter().enumerate() {
            if element_cells[e] as usize >= grid.len() {
                return bad(format!(
                    "element {e} comes from cell {} of {}",
                    element_cells[e],
                    grid.len()
                ));
            }
            if q.iter().any(|&v| v >= n) {
                return bad(format!("element {e} has a node id out of range: {q:?}"));
            }
            if (0..4).any(|a| (a + 1..4).any(|b| q[a] == q[b])) {
                return bad(format!("element {e} repeats a node: {q:?}"));
            }
            let p = q.map(|v| nodes[v as usize]);
            let area2: f64 = (0..4).map(|k| p[k].perp_dot(p[(k + 1) % 4])).sum();
            // Written so that NaN is refused too.
            if area2.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return bad(format!(
                    "element {e} is not counter-clockwise (signed area {})",
                    0.5 * area2
                ));
            }
        }
        // Directed edges by their first node (compressed rows of sides `element * 4 + s`),
        // each row sorted by the second node, then by side: the order of the keys
        // `a << 32 | b` with their sides, without sorting them all.
        let m4 = 4 * quads.len();
        let side_to = |side: u32| quads[side as usize / 4][(side as usize % 4 + 1) % 4];
        let mut start = vec![0u32; n as usize + 1];
        for q in &quads {
            for &v in q {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..n as usize {
            start[v + 1] += start[v];
        }
        let mut fill = start[..n as usize].to_vec();
        let mut sides = vec![0u32; m4];
        for (e, q) in quads.iter().enumerate() {
            for (s, &v) in q.iter().enumerate() {
                sides[fill[v as usize] as usize] = (4 * e + s) as u32;
                fill[v as usize] += 1;
            }
        }
        drop(fill);
        for a in 0..n {
            let r = &mut sides[start[a as usize] as usize..start[a as usize + 1] as usize];
            r.sort_unstable_by_key(|&side| (side_to(side), side));
            for w in r.windows(2) {
                if side_to(w[0]) == side_to(w[1]) {
                    return bad(format!(
                        "edge {a} -> {} is used by elements {} and {} in the same direction",
                        side_to(w[0]),
                        w[0] / 4,
                        w[1] / 4
                    ));
                }
            }
        }
        let row = |a: u32| &sides[start[a as usize] as usize..start[a as usize + 1] as usize];
        let has = |a: u32, b: u32| row(a).iter().any(|&side| side_to(side) == b);
        let boundary_count = (0..n)
            .map(|a| {
                row(a)
                    .iter()
                    .filter(|&&side| !has(side_to(side), a))
                    .count()
            })
            .sum::<usize>();
        let mut seen = vec![false; 4 * quads.len()];
        let mut seen_count = 0;
        let m = quads.len() as u32;
        for (k, l) in loops.iter().enumerate() {
            if l.sides.is_empty() {
                return bad(format!("loop {k} is empty"));
            }
            let mut area2 = 0.0;
            for (t, &side) in l.sides.iter().enumerate() {
                if side.element >= m || side.side >= 4 {
                    return bad(format!(
                        "loop {k} names a side that does not exist: {side:?}"
                    ));
                }
                let q = quads[side.element as usize];
                let (a, b) = (q[side.side as usize], q[(side.side as usize + 1) % 4]);
                if has(b, a) {
                    return bad(format!("loop {k} holds the interior side {side:?}"));
                }
                let slot = 4 * side.element as usize + side.side as usize;
                if seen[slot] {
                    return bad(format!("side {side:?} is in the loops twice"));
                }
                seen[slot] = true;
                seen_count += 1;
                let next = l.sides[(t + 1) % l.sides.len()];
                if next.element >= m || next.side >= 4 {
                    return bad(format!(
                        "loop {k} names a side that does not exist: {next:?}"
                    ));
                }
                let start = quads[next.element as usize][next.side as usize];
                if start != b {
                    return bad(format!(
                        "loop {k} is not closed: side {t} ends at node {b}, the next starts at {start}"
                    ));
                }
                area2 += nodes[a as usize].perp_dot(nodes[b as usize]);
            }
            let ok = match l.kind {
                LoopKind::Outer => area2 > 0.0,
                LoopKind::Hole => area2 < 0.0,
            };
            if !ok {
                let kind = match l.kind {
                    LoopKind::Outer => "an outer loop",
                    LoopKind::Hole => "a hole loop",
                };
                return bad(format!(
                    "loop {k} is {kind} but its signed area is {}",
                    0.5 * area2
                ));
            }
        }
        if seen_count != boundary_count {
            return bad(format!(
                "the loops hold {seen_count} sides but the mesh has {boundary_count} boundary sides"
            ));
        }
        Ok(QuadMesh {
            grid,
            nodes,
            node_grid,
            quads,
            elem_cell: element_cells,
            loops,
            cell_fields: Vec::new(),
            node_fields: Vec::new(),
            betti: BettiCache::default(),
        })
    }

    fn trace_loops(&self, mask: &BitSlice) -> Vec<BoundaryLoop> {
        let (nx, ny) = (self.grid.nx(), self.grid.ny());
        // The rows below, at and above the element's, as flags (the elements come row by row,
        // so each row is read once).
        let (mut below, mut here, mut above) = (Vec::new(), Vec::new(), Vec::new());
        let mut row = usize::MAX;
        let mut edges: Vec<Side> = Vec::new();
        for (e, &cell) in self.elem_cell.iter().enumerate() {
            let (i, j) = self.grid.cell_coords(cell as usize);
            if j != row {
                row = j;
                row_flags(mask, nx, ny, j.checked_sub(1), &mut below);
                row_flags(mask, nx, ny, Some(j), &mut here);
                row_flags(mask, nx, ny, Some(j + 1), &mut above);
            }
            // Sides 0 to 3: bottom, right, top, left.
            let open = [!below[i + 1], !here[i + 2], !above[i + 1], !here[i]];
            for (s, _) in open.iter().enumerate().filter(|(_, o)| **o) {
                edges.push(Side {
                    element: e as u32,
                    side: s as u8,
                });
            }
        }
        // Outgoing boundary edges per node: at most two (a kept pinch point).
        let mut outgoing = vec![[NONE; 2]; self.nodes.len()];
        for (k, side) in edges.iter().enumerate() {
            let from = self.side_nodes(*side)[0] as usize;
            let slot = usize::from(outgoing[from][0] != NONE);
            outgoing[from][slot] = k as u32;
        }
        let mut visited = vec![false; edges.len()];
        let mut loops = Vec::new();
        for start in 0..edges.len() {
            if visited[start] {
                continue;
            }
            let mut sides = Vec::new();
            let mut area2: i64 = 0;
            let mut k = start;
            loop {
                visited[k] = true;
                let side = edges[k];
                sides.push(side);
                let [a, b] = self.side_nodes(side);
                let (ai, aj) = self.node_grid_coords(a);
                let (bi, bj) = self.node_grid_coords(b);
                area2 += ai as i64 * bj as i64 - bi as i64 * aj as i64;
                let [first, second] = outgoing[b as usize];
                let next = if second == NONE {
                    first
                } else {
                    // A kept pinch point: take the right turn.
                    let right = (side.side + 3) % 4;
                    if edges[first as usize].side == right {
                        first
                    } else {
                        second
                    }
                } as usize;
                if next == start {
                    break;
                }
                debug_assert!(!visited[next], "boundary edges form closed loops");
                k = next;
            }
            let kind = if area2 > 0 {
                LoopKind::Outer
            } else {
                LoopKind::Hole
            };
            loops.push(BoundaryLoop { kind, sides });
        }
        loops
    }

    /// The grid the mesh came from.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Node positions (0-based ids).
    pub fn nodes(&self) -> &[DVec2] {
        &self.nodes
    }

    /// Node positions, to move them (snapping, smoothing). Connectivity does not change;
    /// [`quality`](crate::quality()) reads the moved positions.
    pub fn nodes_mut(&mut self) -> &mut [DVec2] {
        &mut self.nodes
    }

    /// Element connectivity, 0-based node ids, counter-clockwise.
    pub fn quads(&self) -> &[[u32; 4]] {
        &self.quads
    }

    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Number of elements.
    pub fn num_elements(&self) -> usize {
        self.quads.len()
    }

    /// True when the mesh has no elements.
    pub fn is_empty(&self) -> bool {
        self.quads.is_empty()
    }

    /// The grid cell index of each element.
    pub fn element_cells(&self) -> &[u32] {
        &self.elem_cell
    }

    /// The grid node index (`j * (nx + 1) + i`) of each node.
    pub fn node_grid_indices(&self) -> &[u32] {
        &self.node_grid
    }

    /// The grid node `(i, j)` of node `node`.
    pub fn node_grid_coords(&self, node: u32) -> (usize, usize) {
        let g = self.node_grid[node as usize] as usize;
        let w = self.grid.nx() + 1;
        (g % w, g / w)
    }

    /// The two nodes of a side, in the side's direction.
    pub fn side_nodes(&self, side: Side) -> [u32; 2] {
        let q = self.quads[side.element as usize];
        let s = side.side as usize;
        [q[s], q[(s + 1) % 4]]
    }

    /// The boundary loops: each starts at the first boundary side in element order not in an
    /// earlier loop, so the order is stable.
    pub fn loops(&self) -> &[BoundaryLoop] {
        &self.loops
    }

    /// Side sets: `outer` (the sides of every outer loop, present when the mesh is not empty),
    /// then `hole_1`, `hole_2`, ... one per hole loop in loop order.
    pub fn side_sets(&self) -> Vec<SideSet> {
        let mut outer = Vec::new();
        let mut holes = Vec::new();
        for l in &self.loops {
            match l.kind {
                LoopKind::Outer => outer.extend_from_slice(&l.sides),
                LoopKind::Hole => holes.push(l.sides.clone()),
            }
        }
        let mut sets = Vec::new();
        if !outer.is_empty() {
            sets.push(SideSet {
                name: "outer".to_string(),
                sides: outer,
            });
        }
        for (k, sides) in holes.into_iter().enumerate() {
            sets.push(SideSet {
                name: format!("hole_{}", k + 1),
                sides,
            });
        }
        sets
    }

    /// Node sets: the nodes of each of [`side_sets`](Self::side_sets), same names and order.
    pub fn node_sets(&self) -> Vec<NodeSet> {
        node_sets_of(self.side_sets(), |side| self.side_nodes(side))
    }

    /// Fields on elements, in the order they were added.
    pub fn cell_fields(&self) -> &[Field] {
        &self.cell_fields
    }

    /// Fields on nodes, in the order they were added.
    pub fn node_fields(&self) -> &[Field] {
        &self.node_fields
    }

    /// Adds a floating-point element field from per-grid-cell values (`per_cell[j * nx + i]`,
    /// e.g. [`vfgrid::VolumeFractions::values`]); only retained cells' values are kept.
    pub fn add_cell_field(&mut self, name: &str, per_cell: &[f64]) -> Result<(), Error> {
        let source = (&self.elem_cell[..], per_cell, self.grid.len());
        push_gathered(&mut self.cell_fields, name, true, source, FieldData::F64)
    }

    /// Adds an integer element field from per-grid-cell values (component ids from `phom`).
    pub fn add_cell_field_i64(&mut self, name: &str, per_cell: &[i64]) -> Result<(), Error> {
        let source = (&self.elem_cell[..], per_cell, self.grid.len());
        push_gathered(&mut self.cell_fields, name, true, source, FieldData::I64)
    }

    /// Adds a floating-point node field from per-grid-node values
    /// (`per_node[j * (nx + 1) + i]`); both copies of a split node get the same value.
    pub fn add_node_field(&mut self, name: &str, per_node: &[f64]) -> Result<(), Error> {
        let source = (&self.node_grid[..], per_node, self.grid_nodes());
        push_gathered(&mut self.node_fields, name, false, source, FieldData::F64)
    }

    /// Adds an integer node field from per-grid-node values.
    pub fn add_node_field_i64(&mut self, name: &str, per_node: &[i64]) -> Result<(), Error> {
        let source = (&self.node_grid[..], per_node, self.grid_nodes());
        push_gathered(&mut self.node_fields, name, false, source, FieldData::I64)
    }

    fn grid_nodes(&self) -> usize {
        (self.grid.nx() + 1) * (self.grid.ny() + 1)
    }

    /// `[b0, b1]` of the mesh as a cell complex, from the mesh alone: `b0` the components of
    /// its node graph, `b1 = b0 − χ` with the Euler characteristic `χ = V − E + F` of the
    /// used nodes, distinct edges and quads. A kept pinch node joins its two cells; a split
    /// one does not. Independent of any persistence computation, so it checks predictions.
    /// Computed once per mesh (the elements never change; moving nodes does not matter).
    pub fn betti(&self) -> [usize; 2] {
        *self.betti.0.get_or_init(|| self.compute_betti())
    }

    fn compute_betti(&self) -> [usize; 2] {
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        let n = self.num_nodes();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        let mut used = vec![false; n];
        // Distinct undirected edges, without hashing: each edge is listed at its smaller node
        // (compressed rows), each node's short list sorted and deduplicated. The rows are
        // counted in the same pass as the unions.
        let mut start = vec![0u32; n + 1];
        // The corners of a quad are connected: three unions per quad, the smaller root
        // kept (the roots of a mesh numbered row by row then stay near the front).
        for q in self.quads() {
            used[q[0] as usize] = true;
            let mut ra = find(&mut parent, q[0]);
            for k in 1..4 {
                used[q[k] as usize] = true;
                let rb = find(&mut parent, q[k]);
                if ra != rb {
                    let root = ra.min(rb);
                    parent[ra.max(rb) as usize] = root;
                    ra = root;
                }
            }
            for k in 0..4 {
                start[q[k].min(q[(k + 1) % 4]) as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        // Filled from the end of each row: `start[v + 1]` moves back to the row's start.
        let mut other = vec![0u32; start[n] as usize];
        for q in self.quads() {
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                let (lo, hi) = (a.min(b) as usize, a.max(b));
                start[lo + 1] -= 1;
                other[start[lo + 1] as usize] = hi;
            }
        }
        // Now start[v + 1] is where row v begins, and row v ends where row v + 1 begins.
        let total = other.len();
        let mut edges = 0usize;
        for v in 0..n {
            let s = start[v + 1] as usize;
            let e = if v + 2 <= n {
                start[v + 2] as usize
            } else {
                total
            };
            let row = &mut other[s..e];
            row.sort_unstable();
            edges += row
                .iter()
                .enumerate()
                .filter(|&(k, &x)| k == 0 || row[k - 1] != x)
                .count();
        }
        let vertices = used.iter().filter(|&&u| u).count();
        let b0 = (0..n as u32)
            .filter(|&v| used[v as usize] && find(&mut parent, v) == v)
            .count();
        let euler = vertices as i64 - edges as i64 + self.num_elements() as i64;
        [b0, (b0 as i64 - euler).max(0) as usize]
    }

    /// The smallest box holding every node, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(DVec2, DVec2)> {
        let first = *self.nodes.first()?;
        Some(
            self.nodes
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }
}

/// `values[index[k]]` for every `k`: per-grid values picked for the mesh's elements or nodes.
pub(crate) fn gather<T: Copy>(index: &[u32], values: &[T]) -> Vec<T> {
    index.iter().map(|&k| values[k as usize]).collect()
}

/// Adds the field `name` to `fields`: `values` per grid cell or node (`expected` of them),
/// gathered through `index` (each element's or node's grid cell or node), wrapped by `wrap`.
/// `cell` says which kind the field is, for messages.
pub(crate) fn push_gathered<T: Copy>(
    fields: &mut Vec<Field>,
    name: &str,
    cell: bool,
    (index, values, expected): (&[u32], &[T], usize),
    wrap: fn(Vec<T>) -> FieldData,
) -> Result<(), Error> {
    check_new_field(fields, name, cell, values.len(), expected)?;
    fields.push(Field::new(name, wrap(gather(index, values))));
    Ok(())
}

/// Refuses a new field whose name is invalid or already among `existing`, or whose values
/// do not number `expected` (`cell`: an element field, else a node field).
pub(crate) fn check_new_field(
    existing: &[Field],
    name: &str,
    cell: bool,
    found: usize,
    expected: usize,
) -> Result<(), Error> {
    check_name(name)?;
    let what = if cell { "cell field" } else { "node field" };
    if existing.iter().any(|f| f.name == name) {
        return Err(Error::new(ErrorKind::DuplicateName {
            name: name.to_string(),
        }));
    }
    check_len(format!("{what} {name}"), expected, found)
}

/// The node sets of `side_sets`: each set's nodes (`nodes_of` a side), sorted, without
/// repeats; same names and order.
pub(crate) fn node_sets_of<const N: usize>(
    side_sets: Vec<SideSet>,
    nodes_of: impl Fn(Side) -> [u32; N],
) -> Vec<NodeSet> {
    side_sets
        .into_iter()
        .map(|s| {
            let mut nodes: Vec<u32> = s.sides.iter().flat_map(|&side| nodes_of(side)).collect();
            nodes.sort_unstable();
            nodes.dedup();
            NodeSet {
                name: s.name,
                nodes,
            }
        })
        .collect()
}
