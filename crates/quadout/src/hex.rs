//! The HEX8 mesh of the retained voxels of a 3D grid: extraction, boundary faces, side and
//! node sets, fields and the mesh's own Betti numbers.
//!
//! See the [crate docs](crate#three-dimensions-hex8-meshes-of-voxels) for the conventions
//! (voxel and node indexing, HEX8 node order, side numbering).

use bitvec::slice::BitSlice;
use glam::DVec3;

use crate::error::{Error, ErrorKind, check_len};
use crate::hexdefects::{GROUPS, complement_regions};
use crate::mesh::push_gathered;
use crate::mesh::{Field, FieldData, NodeSet, Side, SideSet};

/// Marks "no node here" in the node maps.
const NONE: u32 = u32::MAX;

/// The offset `(a, b, c)` of each HEX8 corner from the voxel's lowest corner, in VTK and
/// Exodus order: the bottom face counter-clockwise seen from above (+z), then the top face.
pub const HEX_CORNERS: [[usize; 3]; 8] = [
    [0, 0, 0],
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 0, 1],
    [1, 1, 1],
    [0, 1, 1],
];

/// The local nodes (0-based) of each local face `0..6`, ordered so the normal by the
/// right-hand rule points out of the element. Local face `s` is Exodus side `s + 1`: 1 = nodes
/// 1, 2, 6, 5 (−y), 2 = 2, 3, 7, 6 (+x), 3 = 3, 4, 8, 7 (+y), 4 = 1, 5, 8, 4 (−x), 5 = 1, 4,
/// 3, 2 (−z), 6 = 5, 6, 7, 8 (+z), in 1-based node numbers.
pub const HEX_FACES: [[usize; 4]; 6] = [
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [0, 4, 7, 3],
    [0, 3, 2, 1],
    [4, 5, 6, 7],
];

/// The outward direction of each local face, `(axis, +1 or −1)`.
pub(crate) const FACE_DIR: [(usize, isize); 6] =
    [(1, -1), (0, 1), (1, 1), (0, -1), (2, -1), (2, 1)];

/// The 12 edges of a hex, as pairs of local nodes.
pub(crate) const HEX_EDGES: [[usize; 2]; 12] = [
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

/// A 3D grid of `nx × ny × nz` box-shaped voxels: where it is and how it is numbered.
///
/// Voxel `(i, j, k)` spans `origin + cell * (i, j, k)` to `origin + cell * (i + 1, j + 1,
/// k + 1)` and has index `(k * ny + j) * nx + i` (z up, rows from the bottom); grid node
/// `(i, j, k)` (`0 ≤ i ≤ nx`, ...) sits at `origin + cell * (i, j, k)` and has index
/// `(k * (ny + 1) + j) * (nx + 1) + i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoxelGrid {
    origin: DVec3,
    cell: DVec3,
    n: [usize; 3],
}

impl VoxelGrid {
    /// A grid, validated: `origin` finite, every component of `cell` finite and positive,
    /// every count at least 1, and fewer than 2^32 grid nodes (ids and provenance are 32-bit).
    pub fn new(
        origin: DVec3,
        cell: DVec3,
        nx: usize,
        ny: usize,
        nz: usize,
    ) -> Result<VoxelGrid, Error> {
        let bad = |what: String| Err(Error::new(ErrorKind::InvalidGrid(what)));
        if !origin.is_finite() {
            return bad(format!("origin {origin} is not finite"));
        }
        if !(cell.is_finite() && cell.min_element() > 0.0) {
            return bad(format!("cell size {cell} is not finite and positive"));
        }
        if nx == 0 || ny == 0 || nz == 0 {
            return bad(format!(
                "{nx} x {ny} x {nz} voxels: every count must be at least 1"
            ));
        }
        let nodes = (nx as u128 + 1) * (ny as u128 + 1) * (nz as u128 + 1);
        let limit = u32::MAX as u128;
        if nodes > limit {
            return Err(Error::new(ErrorKind::TooLarge { nodes, limit }));
        }
        Ok(VoxelGrid {
            origin,
            cell,
            n: [nx, ny, nz],
        })
    }

    /// The lowest corner of voxel `(0, 0, 0)`.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// The size of one voxel.
    pub fn cell(&self) -> DVec3 {
        self.cell
    }

    /// Voxels along x.
    pub fn nx(&self) -> usize {
        self.n[0]
    }

    /// Voxels along y.
    pub fn ny(&self) -> usize {
        self.n[1]
    }

    /// Voxels along z.
    pub fn nz(&self) -> usize {
        self.n[2]
    }

    /// `[nx, ny, nz]`.
    pub fn dims(&self) -> [usize; 3] {
        self.n
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Always false: a grid has at least one voxel.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of grid nodes, `(nx + 1)(ny + 1)(nz + 1)`.
    pub fn num_grid_nodes(&self) -> usize {
        (self.n[0] + 1) * (self.n[1] + 1) * (self.n[2] + 1)
    }

    /// The index `(k * ny + j) * nx + i` of voxel `(i, j, k)`.
    pub fn voxel_index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }

    /// The `[i, j, k]` of voxel `index`.
    pub fn voxel_coords(&self, index: usize) -> [usize; 3] {
        let [nx, ny, _] = self.n;
        [index % nx, (index / nx) % ny, index / (nx * ny)]
    }

    /// The index `(k * (ny + 1) + j) * (nx + 1) + i` of grid node `(i, j, k)`.
    pub fn node_index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * (self.n[1] + 1) + j) * (self.n[0] + 1) + i
    }

    /// The `[i, j, k]` of grid node `index`.
    pub fn node_coords(&self, index: usize) -> [usize; 3] {
        let (w, h) = (self.n[0] + 1, self.n[1] + 1);
        [index % w, (index / w) % h, index / (w * h)]
    }

    /// The position of grid node `(i, j, k)`: `origin + cell * (i, j, k)`.
    pub fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + self.cell * DVec3::new(i as f64, j as f64, k as f64)
    }

    /// True when voxel `(i, j, k)` (signed, so neighbours outside the grid can be asked
    /// about) lies in the grid and its bit in `mask` is set.
    #[inline]
    pub(crate) fn retained(&self, mask: &BitSlice, i: isize, j: isize, k: isize) -> bool {
        let [nx, ny, nz] = self.n;
        i >= 0
            && j >= 0
            && k >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && (k as usize) < nz
            && mask[self.voxel_index(i as usize, j as usize, k as usize)]
    }

    /// The occupancy of the 2 × 2 × 2 voxels around grid node `(i, j, k)`: bit
    /// `dx + 2 dy + 4 dz` is set when voxel `(i − 1 + dx, j − 1 + dy, k − 1 + dz)` is in the
    /// grid and retained.
    #[inline]
    pub(crate) fn block(&self, mask: &BitSlice, i: usize, j: usize, k: usize) -> u8 {
        let mut occ = 0u8;
        for b in 0..8 {
            let (dx, dy, dz) = (b & 1, (b >> 1) & 1, b >> 2);
            if self.retained(
                mask,
                i as isize - 1 + dx as isize,
                j as isize - 1 + dy as isize,
                k as isize - 1 + dz as isize,
            ) {
                occ |= 1 << b;
            }
        }
        occ
    }
}

/// What extraction does at a non-manifold edge or vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NonManifoldMode {
    /// Voxels share every grid node they touch: the mesh is the union of the closed cubes,
    /// non-manifold where voxels touch only along an edge or at a corner.
    #[default]
    Keep,
    /// Each grid node gets one copy per face-connected group of the retained voxels around
    /// it (at most four), in order of each group's lowest voxel index; each voxel uses the
    /// copy of its group. Voxels touching only along an edge or at a corner then share no
    /// node there. Where voxels are joined around a node both ways (a non-manifold edge whose
    /// two voxels are face-connected through others at both ends; six voxels around a node
    /// whose two void voxels are opposite), copies cannot help: see
    /// [`NonManifoldResolution::Split`](crate::hexdefects::NonManifoldResolution::Split),
    /// which fills those first.
    Split,
}

/// The HEX8 mesh of the retained voxels of a [`VoxelGrid`].
///
/// # Conventions
/// - Nodes are the grid nodes used by at least one retained voxel, in grid-node order
///   (`(k * (ny + 1) + j) * (nx + 1) + i`); the copies of a node split by
///   [`NonManifoldMode::Split`] follow each other.
/// - Elements are the retained voxels in voxel order (`(k * ny + j) * nx + i`). Element `e`
///   of voxel `(i, j, k)` has the nodes of [`HEX_CORNERS`] in order: `(i, j, k), (i+1, j, k),
///   (i+1, j+1, k), (i, j+1, k)` (bottom, counter-clockwise seen from above), then the same
///   four at `k + 1`: VTK's `VTK_HEXAHEDRON`, Exodus's and Gmsh's HEX8 and Abaqus's C3D8 order.
/// - Boundary faces are the element faces whose neighbouring voxel is not retained or lies
///   outside the grid, as [`Side`]s with the local face `side` in `0..6` of [`HEX_FACES`]
///   (Exodus side `side + 1`), in element order then face order.
/// - Side sets: `outer`, the faces bounding the void connected to the outside of the grid,
///   then `cavity_1`, `cavity_2`, ... one per enclosed void region (void voxels connected
///   through faces, 6-connected, not reaching the grid border), numbered in order of their
///   lowest voxel. After [`NonManifoldMode::Split`] the void also connects through the slit
///   at every split node (all void voxels around a node with two or more copies join), so
///   a cavity sealed only along an edge or at a corner opens: the sets follow the mesh.
///   Node sets have the same names and hold the nodes of those faces, ascending.
#[derive(Clone, Debug, PartialEq)]
pub struct HexMesh {
    grid: VoxelGrid,
    nodes: Vec<DVec3>,
    node_grid: Vec<u32>,
    hexes: Vec<[u32; 8]>,
    elem_voxel: Vec<u32>,
    faces: Vec<Side>,
    /// Per boundary face: 0 for `outer`, `k` for `cavity_k`.
    face_set: Vec<u32>,
    cavities: usize,
    cell_fields: Vec<Field>,
    node_fields: Vec<Field>,
}

impl HexMesh {
    /// The mesh of the voxels whose bit in `mask` is set (`mask[(k * ny + j) * nx + i]` for
    /// voxel `(i, j, k)`) of the grid of `nx × ny × nz` voxels of size `cell` whose lowest
    /// corner is `origin`, with non-manifold edges and vertices kept or split.
    ///
    /// Errors when the grid is invalid (see [`VoxelGrid::new`]), `mask` does not have one bit
    /// per voxel, or the mesh would have 2^31 nodes or more. An empty mask gives an empty
    /// mesh.
    pub fn extract(
        origin: DVec3,
        cell: DVec3,
        nx: usize,
        ny: usize,
        nz: usize,
        mask: &BitSlice,
        mode: NonManifoldMode,
    ) -> Result<HexMesh, Error> {
        let grid = VoxelGrid::new(origin, cell, nx, ny, nz)?;
        HexMesh::from_voxels(&grid, mask, mode)
    }

    /// [`HexMesh::extract`] on a grid already validated.
    ///
    /// Runs in time linear in the number of voxels; besides the output it keeps two layers
    /// of node ids and one 32-bit label per voxel (the void regions behind the side sets).
    pub fn from_voxels(
        grid: &VoxelGrid,
        mask: &BitSlice,
        mode: NonManifoldMode,
    ) -> Result<HexMesh, Error> {
        check_len("mask", grid.len(), mask.len())?;
        let [nx, ny, nz] = grid.dims();
        let split = mode == NonManifoldMode::Split;
        let layer = (nx + 1) * (ny + 1);
        // Per grid node of the previous and current node layers: first node id and the
        // block occupancy (which copy each voxel uses).
        let mut prev: Vec<(u32, u8)> = vec![(NONE, 0); layer];
        let mut cur: Vec<(u32, u8)> = vec![(NONE, 0); layer];
        let mut nodes = Vec::new();
        let mut node_grid = Vec::new();
        let mut hexes = Vec::new();
        let mut elem_voxel = Vec::new();
        let mut split_nodes: Vec<u32> = Vec::new();
        let limit = i32::MAX as u128;
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    let occ = grid.block(mask, i, j, k);
                    cur[j * (nx + 1) + i] = if occ == 0 {
                        (NONE, 0)
                    } else {
                        let copies = if split { GROUPS[occ as usize].count } else { 1 };
                        let id = nodes.len();
                        if (id + copies as usize) as u128 > limit {
                            return Err(Error::new(ErrorKind::TooLarge {
                                nodes: (id + copies as usize) as u128,
                                limit,
                            }));
                        }
                        let g = grid.node_index(i, j, k) as u32;
                        let p = grid.node(i, j, k);
                        for _ in 0..copies {
                            nodes.push(p);
                            node_grid.push(g);
                        }
                        if copies > 1 {
                            split_nodes.push(g);
                        }
                        (id as u32, occ)
                    };
                }
            }
            if k > 0 {
                let kk = k - 1;
                for j in 0..ny {
                    for i in 0..nx {
                        let v = grid.voxel_index(i, j, kk);
                        if !mask[v] {
                            continue;
                        }
                        let hex = HEX_CORNERS.map(|[a, b, c]| {
                            let from = if c == 0 { &prev } else { &cur };
                            let (base, occ) = from[(j + b) * (nx + 1) + i + a];
                            let pos = (1 - a) + 2 * (1 - b) + 4 * (1 - c);
                            let copy = if split {
                                GROUPS[occ as usize].of[pos] as u32
                            } else {
                                0
                            };
                            base + copy
                        });
                        hexes.push(hex);
                        elem_voxel.push(v as u32);
                    }
                }
            }
            std::mem::swap(&mut prev, &mut cur);
        }
        let mut mesh = HexMesh {
            grid: *grid,
            nodes,
            node_grid,
            hexes,
            elem_voxel,
            faces: Vec::new(),
            face_set: Vec::new(),
            cavities: 0,
            cell_fields: Vec::new(),
            node_fields: Vec::new(),
        };
        mesh.find_boundary(mask, &split_nodes);
        Ok(mesh)
    }

    /// Boundary faces and the void region each one faces.
    fn find_boundary(&mut self, mask: &BitSlice, split_nodes: &[u32]) {
        let regions = complement_regions(&self.grid, mask, split_nodes);
        // Cavity number of each void region: 0 when it reaches the border.
        let mut cavity = vec![0u32; regions.reaches_border.len()];
        let mut count = 0;
        for (l, &border) in regions.reaches_border.iter().enumerate() {
            if !border {
                count += 1;
                cavity[l] = count;
            }
        }
        self.cavities = count as usize;
        for (e, &v) in self.elem_voxel.iter().enumerate() {
            let [i, j, k] = self.grid.voxel_coords(v as usize).map(|x| x as isize);
            for (s, &(axis, step)) in FACE_DIR.iter().enumerate() {
                let mut q = [i, j, k];
                q[axis] += step;
                if self.grid.retained(mask, q[0], q[1], q[2]) {
                    continue;
                }
                let inside = q
                    .iter()
                    .zip(self.grid.dims())
                    .all(|(&x, n)| x >= 0 && (x as usize) < n);
                let set = if inside {
                    let w = self
                        .grid
                        .voxel_index(q[0] as usize, q[1] as usize, q[2] as usize);
                    cavity[regions.labels[w] as usize]
                } else {
                    0
                };
                self.faces.push(Side {
                    element: e as u32,
                    side: s as u8,
                });
                self.face_set.push(set);
            }
        }
    }

    /// The grid the mesh came from.
    pub fn grid(&self) -> &VoxelGrid {
        &self.grid
    }

    /// Node positions (0-based ids).
    pub fn nodes(&self) -> &[DVec3] {
        &self.nodes
    }

    /// Node positions, to move them (smoothing); [`hex_quality`](crate::hex_quality) reads
    /// the moved positions. Connectivity and sets do not change.
    pub fn nodes_mut(&mut self) -> &mut [DVec3] {
        &mut self.nodes
    }

    /// Element connectivity, 0-based node ids, in [`HEX_CORNERS`] order.
    pub fn hexes(&self) -> &[[u32; 8]] {
        &self.hexes
    }

    /// Number of nodes.
    pub fn num_nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Number of elements.
    pub fn num_elements(&self) -> usize {
        self.hexes.len()
    }

    /// True when the mesh has no elements.
    pub fn is_empty(&self) -> bool {
        self.hexes.is_empty()
    }

    /// The voxel index of each element.
    pub fn element_voxels(&self) -> &[u32] {
        &self.elem_voxel
    }

    /// The grid node index of each node.
    pub fn node_grid_indices(&self) -> &[u32] {
        &self.node_grid
    }

    /// The grid node `[i, j, k]` of node `node`.
    pub fn node_grid_coords(&self, node: u32) -> [usize; 3] {
        self.grid
            .node_coords(self.node_grid[node as usize] as usize)
    }

    /// The four nodes of a face (local face `side.side` of [`HEX_FACES`]), ordered so their
    /// normal points out of the element.
    pub fn face_nodes(&self, side: Side) -> [u32; 4] {
        let h = &self.hexes[side.element as usize];
        HEX_FACES[side.side as usize].map(|c| h[c])
    }

    /// Every boundary face, in element order then local face order.
    pub fn boundary_faces(&self) -> &[Side] {
        &self.faces
    }

    /// Number of enclosed void regions (the `cavity_<k>` side sets).
    pub fn num_cavities(&self) -> usize {
        self.cavities
    }

    /// Side sets: `outer` (present when the mesh is not empty), then `cavity_1`, ...,
    /// `cavity_<n>`, each with its faces in element order.
    pub fn side_sets(&self) -> Vec<SideSet> {
        let mut sets: Vec<Vec<Side>> = vec![Vec::new(); self.cavities + 1];
        for (&f, &s) in self.faces.iter().zip(&self.face_set) {
            sets[s as usize].push(f);
        }
        sets.into_iter()
            .enumerate()
            .filter(|(k, sides)| *k > 0 || !sides.is_empty())
            .map(|(k, sides)| SideSet {
                name: if k == 0 {
                    "outer".to_string()
                } else {
                    format!("cavity_{k}")
                },
                sides,
            })
            .collect()
    }

    /// Node sets: the nodes of each of [`side_sets`](Self::side_sets), same names and order.
    pub fn node_sets(&self) -> Vec<NodeSet> {
        crate::mesh::node_sets_of(self.side_sets(), |side| self.face_nodes(side))
    }

    /// Fields on elements, in the order they were added.
    pub fn cell_fields(&self) -> &[Field] {
        &self.cell_fields
    }

    /// Fields on nodes, in the order they were added.
    pub fn node_fields(&self) -> &[Field] {
        &self.node_fields
    }

    /// Adds a floating-point element field from per-voxel values (`per_voxel[(k * ny + j) *
    /// nx + i]`, e.g. volume fractions); only retained voxels' values are kept.
    pub fn add_cell_field(&mut self, name: &str, per_voxel: &[f64]) -> Result<(), Error> {
        let source = (&self.elem_voxel[..], per_voxel, self.grid.len());
        push_gathered(&mut self.cell_fields, name, true, source, FieldData::F64)
    }

    /// Adds an integer element field from per-voxel values (labels, component ids).
    pub fn add_cell_field_i64(&mut self, name: &str, per_voxel: &[i64]) -> Result<(), Error> {
        let source = (&self.elem_voxel[..], per_voxel, self.grid.len());
        push_gathered(&mut self.cell_fields, name, true, source, FieldData::I64)
    }

    /// Adds a floating-point node field from per-grid-node values (indexed as
    /// [`VoxelGrid::node_index`]); every copy of a split node gets the same value.
    pub fn add_node_field(&mut self, name: &str, per_node: &[f64]) -> Result<(), Error> {
        let source = (&self.node_grid[..], per_node, self.grid.num_grid_nodes());
        push_gathered(&mut self.node_fields, name, false, source, FieldData::F64)
    }

    /// Adds an integer node field from per-grid-node values.
    pub fn add_node_field_i64(&mut self, name: &str, per_node: &[i64]) -> Result<(), Error> {
        let source = (&self.node_grid[..], per_node, self.grid.num_grid_nodes());
        push_gathered(&mut self.node_fields, name, false, source, FieldData::I64)
    }

    /// `[b0, b1, b2]` of the mesh as a cell complex, from the mesh alone:
    /// - `b0`: the components of its node graph;
    /// - `b2`: the enclosed void regions of the complement of its elements' voxels (void
    ///   voxels joined through faces, and through every grid node the mesh holds more than
    ///   once: a split node is a slit the void passes through);
    /// - `b1 = b0 + b2 − χ`, with the Euler characteristic `χ = V − E + F − C` of its
    ///   distinct nodes, edges, faces and hexes (edges and faces told apart by their node
    ///   ids, counted by compressed rows without hashing).
    ///
    /// A kept non-manifold edge or vertex joins its voxels; a split one does not. Independent
    /// of any persistence computation, so it checks what a diagram predicts.
    pub fn betti(&self) -> [usize; 3] {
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
        for h in &self.hexes {
            for &v in h {
                used[v as usize] = true;
                let (ra, rb) = (find(&mut parent, h[0]), find(&mut parent, v));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
            }
        }
        let b0 = (0..n as u32)
            .filter(|&v| used[v as usize] && find(&mut parent, v) == v)
            .count();
        let vertices = used.iter().filter(|&&u| u).count();
        let edges = self.count_distinct(|h, out| {
            for [a, b] in HEX_EDGES {
                let (lo, hi) = (h[a].min(h[b]), h[a].max(h[b]));
                out(lo, [hi, 0, 0]);
            }
        });
        let faces = self.count_distinct(|h, out| {
            for f in HEX_FACES {
                let mut q = f.map(|c| h[c]);
                q.sort_unstable();
                out(q[0], [q[1], q[2], q[3]]);
            }
        });
        let euler = vertices as i64 - edges as i64 + faces as i64 - self.num_elements() as i64;
        // Cavities from the mesh's own voxels and node copies.
        let mut mask = bitvec::vec::BitVec::repeat(false, self.grid.len());
        for &v in &self.elem_voxel {
            mask.set(v as usize, true);
        }
        let split: Vec<u32> = self
            .node_grid
            .windows(2)
            .filter(|w| w[0] == w[1])
            .map(|w| w[0])
            .collect();
        let b2 = complement_regions(&self.grid, &mask, &split)
            .reaches_border
            .iter()
            .filter(|&&b| !b)
            .count();
        let b1 = b0 as i64 + b2 as i64 - euler;
        debug_assert!(b1 >= 0, "b1 = {b1} < 0");
        [b0, b1.max(0) as usize, b2]
    }

    /// Distinct keys among those `emit` gives for each hex, as `(smallest node, the rest)`,
    /// without hashing: keys are listed in compressed rows by their smallest node, and each
    /// node's short row is sorted and deduplicated.
    fn count_distinct(&self, emit: impl Fn(&[u32; 8], &mut dyn FnMut(u32, [u32; 3]))) -> usize {
        let n = self.num_nodes();
        let mut start = vec![0u32; n + 1];
        for h in &self.hexes {
            emit(h, &mut |lo, _| start[lo as usize + 1] += 1);
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut rest = vec![[0u32; 3]; start[n] as usize];
        for h in &self.hexes {
            emit(h, &mut |lo, r| {
                rest[fill[lo as usize] as usize] = r;
                fill[lo as usize] += 1;
            });
        }
        (0..n)
            .map(|v| {
                let row = &mut rest[start[v] as usize..start[v + 1] as usize];
                row.sort_unstable();
                row.iter()
                    .enumerate()
                    .filter(|&(k, x)| k == 0 || row[k - 1] != *x)
                    .count()
            })
            .sum()
    }

    /// The smallest box holding every node, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.nodes.first()?;
        Some(
            self.nodes
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }
}
