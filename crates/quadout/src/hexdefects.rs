//! Defects of voxel meshes, found with locations and resolved by rule: non-manifold edges
//! and vertices, and small components; and the Betti numbers of the retained voxels.
//!
//! # Conventions
//! - Retained voxels are closed cubes: voxels sharing a face, an edge *or only a corner*
//!   belong to one component (26-connectivity), as in `phom` and in GUDHI's and
//!   CubicalRipser's T-construction. Void voxels are open: they connect only through faces
//!   (6-connectivity), the dual rule. The grid is not padded: void voxels on its border
//!   reach the outside.
//! - The block of grid node `(i, j, k)` is the 2 × 2 × 2 voxels around it, `(i − 1 + dx,
//!   j − 1 + dy, k − 1 + dz)` for `dx, dy, dz ∈ {0, 1}`; positions outside the grid are void.
//!   Two voxels of a block are face-connected when they differ in one of `dx, dy, dz`.
//! - A **non-manifold edge** is an interior grid edge where exactly two of the four voxels
//!   around it are retained and they are diagonal to each other (they share only the edge).
//! - A **non-manifold vertex** is a grid node whose block holds retained voxels that fall
//!   into more than one face-connected group, or void voxels (outside positions included)
//!   that fall into more than one face-connected group. This is exactly the rule that the
//!   union of the closed cubes is not a 3-manifold with boundary at the node: the link of
//!   the node is the octahedron, one triangle per voxel, and the retained triangles form a
//!   disc (or the whole sphere) if and only if both sides are edge-connected. Both ends of a
//!   non-manifold edge are non-manifold vertices; so is a node where two voxels touch only
//!   at the corner, and a node whose six retained voxels leave two opposite voxels void
//!   (the link is an annulus).

use std::collections::VecDeque;

use bitvec::prelude::{BitSlice, BitVec};

use crate::defects::SmallComponent;
use crate::error::{Error, check_len};
use crate::hex::{HexMesh, NonManifoldMode, VoxelGrid};

const NONE: u32 = u32::MAX;

/// The face-connected groups of the set positions of a 2 × 2 × 2 block occupancy.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Groups {
    /// Number of groups.
    pub count: u8,
    /// Group of each position (numbered in order of each group's lowest position), `0xFF`
    /// for unset positions.
    pub of: [u8; 8],
}

const fn groups_of(occ: u8) -> Groups {
    let mut of = [0xFFu8; 8];
    let mut count = 0u8;
    let mut b = 0;
    while b < 8 {
        if occ & (1 << b) != 0 && of[b] == 0xFF {
            let mut stack = [0usize; 8];
            let mut top = 1;
            stack[0] = b;
            of[b] = count;
            while top > 0 {
                top -= 1;
                let c = stack[top];
                let mut axis = 0;
                while axis < 3 {
                    let n = c ^ (1 << axis);
                    if occ & (1 << n) != 0 && of[n] == 0xFF {
                        of[n] = count;
                        stack[top] = n;
                        top += 1;
                    }
                    axis += 1;
                }
            }
            count += 1;
        }
        b += 1;
    }
    Groups { count, of }
}

/// [`Groups`] of every occupancy.
pub(crate) const GROUPS: [Groups; 256] = {
    let mut t = [Groups {
        count: 0,
        of: [0xFF; 8],
    }; 256];
    let mut o = 0;
    while o < 256 {
        t[o] = groups_of(o as u8);
        o += 1;
    }
    t
};

/// A grid axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Axis {
    /// Along x (`i`).
    X,
    /// Along y (`j`).
    Y,
    /// Along z (`k`).
    Z,
}

impl Axis {
    const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    fn index(self) -> usize {
        self as usize
    }
}

/// A non-manifold edge: two retained voxels that share only the grid edge from `node` to
/// `node + 1` along `axis`, the other two voxels around it void.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NonManifoldEdge {
    /// The lower end of the edge, grid node `[i, j, k]`.
    pub node: [usize; 3],
    /// The direction of the edge.
    pub axis: Axis,
    /// The two retained voxels (voxel indices), ascending.
    pub voxels: [usize; 2],
}

/// A non-manifold vertex (see the [module docs](self) for the rule).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NonManifoldVertex {
    /// The grid node `[i, j, k]`.
    pub node: [usize; 3],
    /// Face-connected groups of the retained voxels of its block.
    pub retained_groups: u8,
    /// Face-connected groups of the void voxels of its block (outside positions included).
    pub void_groups: u8,
}

/// The non-manifold edges and vertices of a mask.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NonManifold {
    /// Edges, ordered by lower node (grid-node order), then axis x, y, z.
    pub edges: Vec<NonManifoldEdge>,
    /// Vertices, in grid-node order.
    pub vertices: Vec<NonManifoldVertex>,
}

impl NonManifold {
    /// True when there is neither a non-manifold edge nor a non-manifold vertex.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty() && self.vertices.is_empty()
    }
}

/// A voxel added to resolve a defect at a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilledVoxel {
    /// The grid node `[i, j, k]` whose defect it resolved (or began to).
    pub node: [usize; 3],
    /// The voxel added (voxel index).
    pub voxel: usize,
}

/// What to do with non-manifold edges and vertices (the 3D counterpart of
/// [`PinchResolution`](crate::PinchResolution)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NonManifoldResolution {
    /// Leave them and report them: the mesh is non-manifold there.
    #[default]
    Keep,
    /// Add void voxels until no non-manifold edge or vertex remains.
    ///
    /// # The rule
    /// Non-manifold vertices are processed in grid-node order, then the corners of each
    /// added voxel are queued for a re-check (first in, first out). At a node: if one of the
    /// six grid edges at it is non-manifold (checked along x, y, z, the edge ending at the
    /// node before the one starting there), one of that edge's two void voxels is added;
    /// otherwise one of the void voxels of the node's block that share a face with a
    /// retained voxel of the block. Of the candidates, the one with the higher volume
    /// fraction is added; on a tie, or without fractions, the one with the smaller voxel
    /// index. The result is deterministic, and the work is linear in the number of voxels.
    ///
    /// # Termination
    /// Every step adds a voxel and none is removed, so there are at most as many steps as
    /// void voxels; every non-manifold node has a candidate (an in-grid void voxel next to a
    /// retained one), so the loop only stops when none is left.
    Fill,
    /// Duplicate nodes per face-connected group of the voxels around them
    /// ([`NonManifoldMode::Split`]), so the mesh is manifold.
    ///
    /// Copies cannot separate voxels that are face-connected through others around the
    /// node: a non-manifold edge whose two voxels are joined at both its ends (the edge stays
    /// shared), or a node whose link stays non-disc (six voxels leaving two opposite ones
    /// void: an annulus). There the defect is filled first, by the rule of
    /// [`Fill`](Self::Fill) (an edge's void voxel first), until every node's copies have disc
    /// links; those voxels are reported in [`HexDefectReport::split_fallback`]. Every other
    /// defect is split, and the mesh has no non-manifold edge or vertex.
    Split,
}

/// How [`resolve_hex_defects`] treats defects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HexDefectOptions {
    /// What to do with non-manifold edges and vertices.
    pub nonmanifold: NonManifoldResolution,
    /// Components (26-connected) of fewer voxels than this are dropped (Sculpt's
    /// `--min_vol_cells`, automesh's `--defeature`); 0 or 1 keeps every component.
    pub min_component_voxels: usize,
}

/// Defects found in the input mask and what was done about them, with locations.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HexDefectReport {
    /// Non-manifold edges of the input mask.
    pub edges_found: Vec<NonManifoldEdge>,
    /// Non-manifold vertices of the input mask.
    pub vertices_found: Vec<NonManifoldVertex>,
    /// Components of the input mask smaller than the limit, in order of their first voxel
    /// (`cells` holds voxel indices).
    pub small_components_found: Vec<SmallComponent>,
    /// Components dropped (all those found).
    pub components_dropped: usize,
    /// Voxels dropped with them.
    pub voxels_dropped: usize,
    /// Voxels added by [`NonManifoldResolution::Fill`], in the order added.
    pub filled: Vec<FilledVoxel>,
    /// Voxels added by [`NonManifoldResolution::Split`] where copies could not make the
    /// mesh manifold, in the order added.
    pub split_fallback: Vec<FilledVoxel>,
    /// Non-manifold edges made manifold by node copies.
    pub edges_split: Vec<NonManifoldEdge>,
    /// Non-manifold vertices made manifold by node copies.
    pub vertices_split: Vec<NonManifoldVertex>,
    /// Non-manifold edges left in the mesh ([`NonManifoldResolution::Keep`]).
    pub edges_kept: Vec<NonManifoldEdge>,
    /// Non-manifold vertices left in the mesh.
    pub vertices_kept: Vec<NonManifoldVertex>,
}

impl std::fmt::Display for HexDefectReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "non-manifold edges: {} found, {} split, {} kept",
            self.edges_found.len(),
            self.edges_split.len(),
            self.edges_kept.len()
        )?;
        writeln!(
            f,
            "non-manifold vertices: {} found, {} split, {} kept",
            self.vertices_found.len(),
            self.vertices_split.len(),
            self.vertices_kept.len()
        )?;
        writeln!(
            f,
            "voxels filled: {} (fill), {} (split fallback)",
            self.filled.len(),
            self.split_fallback.len()
        )?;
        write!(
            f,
            "small components: {} found, {} dropped ({} voxels)",
            self.small_components_found.len(),
            self.components_dropped,
            self.voxels_dropped
        )
    }
}

/// A mask after resolution, with the mode extraction must use and the report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HexResolved {
    /// The retained voxels after dropping and filling.
    pub mask: BitVec,
    /// [`NonManifoldMode::Split`] when defects are to be split, else `Keep`.
    pub mode: NonManifoldMode,
    /// What was found and done.
    pub report: HexDefectReport,
}

impl HexResolved {
    /// The mesh of the resolved mask.
    pub fn extract(&self, grid: &VoxelGrid) -> Result<HexMesh, Error> {
        HexMesh::from_voxels(grid, &self.mask, self.mode)
    }
}

/// Union-find over voxel indices; the root of a set is its smallest member.
struct Dsu(Vec<u32>);

impl Dsu {
    fn new(n: usize) -> Dsu {
        Dsu((0..n as u32).collect())
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let up = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = up;
            x = up;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb) as usize] = ra.min(rb);
        }
    }

    /// Labels of the members (`member[v]`), numbered from 0 in order of each set's first
    /// voxel, `u32::MAX` elsewhere; and the number of labels.
    fn labels(&mut self, member: impl Fn(usize) -> bool) -> (Vec<u32>, usize) {
        let n = self.0.len();
        let mut labels = vec![NONE; n];
        let mut count = 0u32;
        for v in 0..n {
            if !member(v) {
                continue;
            }
            let r = self.find(v as u32) as usize;
            labels[v] = if r == v {
                count += 1;
                count - 1
            } else {
                labels[r]
            };
        }
        (labels, count as usize)
    }
}

/// The void regions of the complement of a mesh.
pub(crate) struct Regions {
    /// Region of every void voxel, `u32::MAX` for retained voxels; numbered from 0 in order
    /// of their first voxel.
    pub labels: Vec<u32>,
    /// Per region: true when it reaches the grid border (it is the outside).
    pub reaches_border: Vec<bool>,
}

/// The void regions of `mask`: void voxels joined through faces (6-connected), and all the
/// void voxels of the block of every grid node in `split_nodes` (grid-node indices) joined
/// together (at a split node the mesh has a slit the void passes through).
pub(crate) fn complement_regions(
    grid: &VoxelGrid,
    mask: &BitSlice,
    split_nodes: &[u32],
) -> Regions {
    let [nx, ny, nz] = grid.dims();
    let mut dsu = Dsu::new(grid.len());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let v = grid.voxel_index(i, j, k);
                if mask[v] {
                    continue;
                }
                if i > 0 && !mask[v - 1] {
                    dsu.union(v as u32, v as u32 - 1);
                }
                if j > 0 && !mask[v - nx] {
                    dsu.union(v as u32, (v - nx) as u32);
                }
                if k > 0 && !mask[v - nx * ny] {
                    dsu.union(v as u32, (v - nx * ny) as u32);
                }
            }
        }
    }
    for &g in split_nodes {
        let [i, j, k] = grid.node_coords(g as usize);
        let mut first = None;
        for b in 0..8 {
            let q = [
                i as isize - 1 + (b & 1) as isize,
                j as isize - 1 + ((b >> 1) & 1) as isize,
                k as isize - 1 + (b >> 2) as isize,
            ];
            if !in_grid(grid, q) {
                continue;
            }
            let w = grid.voxel_index(q[0] as usize, q[1] as usize, q[2] as usize) as u32;
            if mask[w as usize] {
                continue;
            }
            match first {
                None => first = Some(w),
                Some(f) => dsu.union(f, w),
            }
        }
    }
    let (labels, count) = dsu.labels(|v| !mask[v]);
    let mut reaches_border = vec![false; count];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let v = grid.voxel_index(i, j, k);
                let on_border =
                    i == 0 || j == 0 || k == 0 || i + 1 == nx || j + 1 == ny || k + 1 == nz;
                if on_border && labels[v] != NONE {
                    reaches_border[labels[v] as usize] = true;
                }
            }
        }
    }
    Regions {
        labels,
        reaches_border,
    }
}

fn in_grid(grid: &VoxelGrid, q: [isize; 3]) -> bool {
    q.iter()
        .zip(grid.dims())
        .all(|(&x, n)| x >= 0 && (x as usize) < n)
}

/// The component of every voxel (26-connected, see the [module docs](self)): `u32::MAX`
/// for voxels not retained, else components numbered from 0 in order of their first voxel.
/// Returns the labels and the number of components.
pub fn hex_component_labels(grid: &VoxelGrid, mask: &BitSlice) -> Result<(Vec<u32>, usize), Error> {
    check_len("mask", grid.len(), mask.len())?;
    let [nx, ny, nz] = grid.dims();
    let mut dsu = Dsu::new(grid.len());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let v = grid.voxel_index(i, j, k);
                if !mask[v] {
                    continue;
                }
                // The 13 neighbours that come earlier in voxel order.
                for dk in -1isize..=0 {
                    for dj in -1isize..=1 {
                        for di in -1isize..=1 {
                            if dk == 0 && (dj > 0 || (dj == 0 && di >= 0)) {
                                continue;
                            }
                            let q = [i as isize + di, j as isize + dj, k as isize + dk];
                            if grid.retained(mask, q[0], q[1], q[2]) {
                                let w =
                                    grid.voxel_index(q[0] as usize, q[1] as usize, q[2] as usize);
                                dsu.union(v as u32, w as u32);
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(dsu.labels(|v| mask[v]))
}

/// The components of `mask` (26-connected) with fewer than `min_voxels` voxels, in order of
/// their first voxel.
pub fn find_small_hex_components(
    grid: &VoxelGrid,
    mask: &BitSlice,
    min_voxels: usize,
) -> Result<Vec<SmallComponent>, Error> {
    let (labels, count) = hex_component_labels(grid, mask)?;
    let mut sizes = vec![0usize; count];
    for &l in labels.iter().filter(|&&l| l != NONE) {
        sizes[l as usize] += 1;
    }
    let mut slot = vec![NONE; count];
    let mut out: Vec<SmallComponent> = Vec::new();
    for (l, &size) in sizes.iter().enumerate() {
        if size < min_voxels {
            slot[l] = out.len() as u32;
            out.push(SmallComponent {
                cells: Vec::with_capacity(size),
            });
        }
    }
    for (v, &l) in labels.iter().enumerate() {
        if l != NONE && slot[l as usize] != NONE {
            out[slot[l as usize] as usize].cells.push(v);
        }
    }
    Ok(out)
}

/// What [`keep_features3`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KeepReport3 {
    /// Components (26-connected) present / kept.
    pub components: [usize; 2],
    /// Cavities (enclosed void regions, 6-connected) present after removing components /
    /// kept.
    pub cavities: [usize; 2],
    /// Voxels removed with the dropped components.
    pub voxels_removed: usize,
    /// Voxels added to fill the dropped cavities.
    pub voxels_filled: usize,
}

/// Keeps only chosen features of `mask` (the 3D [`keep_features`](crate::keep_features)):
/// the components holding the first `b0` voxels of `component_seeds`, and, of what is left,
/// the cavities holding the first `b2` distinct cavities among `cavity_seeds`; the other
/// components are removed and the other cavities filled.
///
/// Seeds come ranked by the caller (most persistent first): a component's seed is one of its
/// retained voxels, a cavity's seed one of its void voxels. Seeds that are not retained, or
/// void voxels outside every cavity after the removal, are skipped. Tunnels are not chosen
/// here: removing a component removes its tunnels, filling a cavity creates or removes
/// none, so the caller counts them afterwards ([`cell_betti3`]). `O(voxels)`.
pub fn keep_features3(
    grid: &VoxelGrid,
    mask: &mut BitSlice,
    component_seeds: &[usize],
    cavity_seeds: &[usize],
    b0: usize,
    b2: usize,
) -> Result<KeepReport3, Error> {
    let (labels, count) = hex_component_labels(grid, mask)?;
    let mut kept = vec![false; count];
    let mut kept_count = 0;
    for &seed in component_seeds {
        if kept_count == b0 {
            break;
        }
        if let Some(&label) = labels.get(seed).filter(|&&l| l != NONE)
            && !std::mem::replace(&mut kept[label as usize], true)
        {
            kept_count += 1;
        }
    }
    let mut voxels_removed = 0;
    for (v, &label) in labels.iter().enumerate() {
        if label != NONE && !kept[label as usize] {
            mask.set(v, false);
            voxels_removed += 1;
        }
    }
    drop(labels);
    let regions = complement_regions(grid, mask, &[]);
    let present = regions.reaches_border.iter().filter(|&&b| !b).count();
    let mut chosen = vec![false; regions.reaches_border.len()];
    let mut kept_cavities = 0;
    for &seed in cavity_seeds {
        if kept_cavities == b2 {
            break;
        }
        if let Some(&r) = regions.labels.get(seed).filter(|&&r| r != NONE)
            && !regions.reaches_border[r as usize]
            && !std::mem::replace(&mut chosen[r as usize], true)
        {
            kept_cavities += 1;
        }
    }
    let mut voxels_filled = 0;
    for (v, &r) in regions.labels.iter().enumerate() {
        if r != NONE && !regions.reaches_border[r as usize] && !chosen[r as usize] {
            mask.set(v, true);
            voxels_filled += 1;
        }
    }
    Ok(KeepReport3 {
        components: [count, kept_count],
        cavities: [present, kept_cavities],
        voxels_removed,
        voxels_filled,
    })
}

/// `[b0, b1, b2]` of the retained voxels of `mask` as the union of their closed cubes, by
/// labelling: `b0` the 26-connected components, `b2` the enclosed void regions (6-connected,
/// not reaching the grid border), and `b1 = b0 + b2 − χ` with the Euler characteristic
/// `χ = V − E + F − C` of the grid vertices, edges, faces and voxels the cubes hold. `O(voxels)`;
/// the numbers a persistence diagram predicts at the threshold that retained `mask`,
/// computed without it.
pub fn cell_betti3(grid: &VoxelGrid, mask: &BitSlice) -> Result<[usize; 3], Error> {
    let (_, b0) = hex_component_labels(grid, mask)?;
    let b2 = complement_regions(grid, mask, &[])
        .reaches_border
        .iter()
        .filter(|&&b| !b)
        .count();
    let n = grid.dims();
    let (mut v, mut e, mut f) = (0i64, 0i64, 0i64);
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let p = [i as isize, j as isize, k as isize];
                let held = |q: [isize; 3]| grid.retained(mask, q[0], q[1], q[2]);
                if grid.block(mask, i, j, k) != 0 {
                    v += 1;
                }
                for a in 0..3 {
                    let (u, w) = ((a + 1) % 3, (a + 2) % 3);
                    if (p[a] as usize) < n[a] {
                        let edge = (0..4).any(|t| {
                            let mut q = p;
                            q[u] -= t & 1;
                            q[w] -= t >> 1;
                            held(q)
                        });
                        e += i64::from(edge);
                    }
                    if (p[u] as usize) < n[u] && (p[w] as usize) < n[w] {
                        let mut below = p;
                        below[a] -= 1;
                        f += i64::from(held(p) || held(below));
                    }
                }
            }
        }
    }
    let c = mask.count_ones() as i64;
    let euler = v - e + f - c;
    let b1 = b0 as i64 + b2 as i64 - euler;
    debug_assert!(b1 >= 0, "b1 = {b1}");
    Ok([b0, b1.max(0) as usize, b2])
}

/// The two void voxels around the grid edge from `p` along `a` when it is non-manifold,
/// with the two retained ones: `Some((retained, void))`, each ascending.
fn edge_defect(
    grid: &VoxelGrid,
    mask: &BitSlice,
    p: [usize; 3],
    a: usize,
) -> Option<([usize; 2], [usize; 2])> {
    let n = grid.dims();
    let (u, w) = ((a + 1) % 3, (a + 2) % 3);
    if p[a] >= n[a] || p[u] == 0 || p[w] == 0 || p[u] >= n[u] || p[w] >= n[w] {
        return None;
    }
    // The voxels at (du, dw) = (1, 1), (0, 1), (1, 0), (0, 0) below p in u and w.
    let at = |du: usize, dw: usize| {
        let mut q = p;
        q[u] -= du;
        q[w] -= dw;
        grid.voxel_index(q[0], q[1], q[2])
    };
    let (v11, v01, v10, v00) = (at(1, 1), at(0, 1), at(1, 0), at(0, 0));
    let sorted = |x: usize, y: usize| [x.min(y), x.max(y)];
    match (mask[v11], mask[v00], mask[v01], mask[v10]) {
        (true, true, false, false) => Some((sorted(v11, v00), sorted(v01, v10))),
        (false, false, true, true) => Some((sorted(v01, v10), sorted(v11, v00))),
        _ => None,
    }
}

fn vertex_defect(grid: &VoxelGrid, mask: &BitSlice, p: [usize; 3]) -> Option<NonManifoldVertex> {
    let occ = grid.block(mask, p[0], p[1], p[2]);
    if occ == 0 || occ == 0xFF {
        return None;
    }
    let (r, v) = (GROUPS[occ as usize].count, GROUPS[!occ as usize].count);
    (r > 1 || v > 1).then_some(NonManifoldVertex {
        node: p,
        retained_groups: r,
        void_groups: v,
    })
}

/// The non-manifold edges and vertices of `mask` (see the [module docs](self)).
pub fn find_nonmanifold(grid: &VoxelGrid, mask: &BitSlice) -> Result<NonManifold, Error> {
    check_len("mask", grid.len(), mask.len())?;
    let n = grid.dims();
    let mut out = NonManifold::default();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                let p = [i, j, k];
                let Some(vertex) = vertex_defect(grid, mask, p) else {
                    continue;
                };
                out.vertices.push(vertex);
                // A non-manifold edge's lower end is a non-manifold vertex.
                for axis in Axis::ALL {
                    if let Some((voxels, _)) = edge_defect(grid, mask, p, axis.index()) {
                        out.edges.push(NonManifoldEdge {
                            node: p,
                            axis,
                            voxels,
                        });
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The position of voxel `q` in the block of node `p`.
fn position(p: [usize; 3], q: [usize; 3]) -> usize {
    (0..3).map(|c| (q[c] + 1 - p[c]) << c).sum()
}

/// The copy (group) voxel `q` uses at node `p` when nodes are split.
fn copy_at(grid: &VoxelGrid, mask: &BitSlice, p: [usize; 3], q: [usize; 3]) -> u8 {
    GROUPS[grid.block(mask, p[0], p[1], p[2]) as usize].of[position(p, q)]
}

/// The six grid edges at `p` as (lower node, axis): along x, y, z, the edge ending at `p`
/// before the one starting there.
fn edges_at(p: [usize; 3]) -> impl Iterator<Item = ([usize; 3], usize)> {
    (0..3).flat_map(move |a| {
        let mut lower = p;
        let below = (p[a] > 0).then(|| {
            lower[a] -= 1;
            (lower, a)
        });
        below.into_iter().chain(std::iter::once((p, a)))
    })
}

/// True when the non-manifold edge from `s` along `a` keeps its two voxels joined at both
/// ends after splitting: copies cannot separate them.
fn edge_unsplittable(
    grid: &VoxelGrid,
    mask: &BitSlice,
    s: [usize; 3],
    a: usize,
    r: [usize; 2],
) -> bool {
    let mut t = s;
    t[a] += 1;
    let (q0, q1) = (grid.voxel_coords(r[0]), grid.voxel_coords(r[1]));
    copy_at(grid, mask, s, q0) == copy_at(grid, mask, s, q1)
        && copy_at(grid, mask, t, q0) == copy_at(grid, mask, t, q1)
}

/// True when some copy of node `p` would have a link that is not a disc after splitting
/// (see [`NonManifoldResolution::Split`]): its Euler characteristic `V − E + F`, with `F`
/// its voxels, `E` their distinct faces at `p` and `V` their distinct edges at `p` (an edge
/// is shared when the voxels use the same copy at its other end), is not 1.
fn unsplittable(grid: &VoxelGrid, mask: &BitSlice, p: [usize; 3]) -> bool {
    if vertex_defect(grid, mask, p).is_none() {
        // A manifold vertex has one group with a disc link, and copies at its neighbours
        // cannot change that (voxels sharing a face share their edges).
        return false;
    }
    let n = grid.dims();
    let occ = grid.block(mask, p[0], p[1], p[2]);
    let groups = GROUPS[occ as usize];
    // The other end of each of the six half-edges, and its groups.
    let mut ends = [None; 6];
    for a in 0..3 {
        if p[a] > 0 {
            let mut q = p;
            q[a] -= 1;
            ends[2 * a] = Some(GROUPS[grid.block(mask, q[0], q[1], q[2]) as usize]);
        }
        if p[a] < n[a] {
            let mut q = p;
            q[a] += 1;
            ends[2 * a + 1] = Some(GROUPS[grid.block(mask, q[0], q[1], q[2]) as usize]);
        }
    }
    (0..groups.count).any(|g| {
        let members: Vec<usize> = (0..8).filter(|&b| groups.of[b] == g).collect();
        let f = members.len() as i32;
        let pairs = members
            .iter()
            .map(|&b| {
                (0..3)
                    .filter(|&a| b < b ^ (1 << a) && groups.of[b ^ (1 << a)] == g)
                    .count()
            })
            .sum::<usize>() as i32;
        let e = 3 * f - pairs;
        let mut v = 0i32;
        for a in 0..3 {
            for dir in 0..2 {
                let Some(end) = ends[2 * a + dir] else {
                    continue;
                };
                let mut seen = 0u8;
                for &b in &members {
                    if (b >> a) & 1 == dir {
                        seen |= 1 << end.of[b ^ (1 << a)];
                    }
                }
                v += seen.count_ones() as i32;
            }
        }
        v - e + f != 1
    })
}

/// The voxel to add at defective node `p`: a void voxel of a qualifying incident edge
/// (`edge_ok`) if there is one, else a void voxel of the block next to a retained one; the
/// higher fraction wins, then the smaller index.
fn choose(
    grid: &VoxelGrid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    p: [usize; 3],
    edge_ok: impl Fn([usize; 3], usize, [usize; 2]) -> bool,
) -> Option<usize> {
    let best = |cands: &mut dyn Iterator<Item = usize>| {
        let mut best: Option<usize> = None;
        for c in cands {
            best = match (best, fractions) {
                (None, _) => Some(c),
                (Some(b), Some(f)) if f[c] > f[b] || (f[c] == f[b] && c < b) => Some(c),
                (Some(b), None) if c < b => Some(c),
                (b, _) => b,
            };
        }
        best
    };
    for (s, a) in edges_at(p) {
        if let Some((retained, void)) = edge_defect(grid, mask, s, a)
            && edge_ok(s, a, retained)
        {
            return best(&mut void.into_iter());
        }
    }
    let occ = grid.block(mask, p[0], p[1], p[2]);
    let mut cands = (0..8).filter_map(|b: usize| {
        let q = [
            p[0] as isize - 1 + (b & 1) as isize,
            p[1] as isize - 1 + ((b >> 1) & 1) as isize,
            p[2] as isize - 1 + (b >> 2) as isize,
        ];
        let next_to_retained = (0..3).any(|a| occ & (1 << (b ^ (1 << a))) != 0);
        (occ & (1 << b) == 0 && in_grid(grid, q) && next_to_retained)
            .then(|| grid.voxel_index(q[0] as usize, q[1] as usize, q[2] as usize))
    });
    best(&mut cands)
}

/// Adds voxels at nodes where `defective` holds until it holds nowhere (see
/// [`NonManifoldResolution::Fill`] for the order). `reach`: after adding voxel `(i, j, k)`,
/// the nodes `i + 1 − reach ..= i + reach` (per axis) are re-checked.
fn fill_until(
    grid: &VoxelGrid,
    mask: &mut BitVec,
    fractions: Option<&[f64]>,
    defective: impl Fn(&BitSlice, [usize; 3]) -> bool,
    edge_ok: impl Fn(&BitSlice, [usize; 3], usize, [usize; 2]) -> bool,
    reach: usize,
) -> Vec<FilledVoxel> {
    let n = grid.dims();
    let mut queue = VecDeque::new();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                if defective(mask, [i, j, k]) {
                    queue.push_back([i, j, k]);
                }
            }
        }
    }
    let mut filled = Vec::new();
    while let Some(p) = queue.pop_front() {
        if !defective(mask, p) {
            continue;
        }
        let voxel = choose(grid, mask, fractions, p, |s, a, r| edge_ok(mask, s, a, r))
            .expect("a non-manifold node has a void voxel next to a retained one");
        debug_assert!(!mask[voxel]);
        mask.set(voxel, true);
        filled.push(FilledVoxel { node: p, voxel });
        let c = grid.voxel_coords(voxel);
        let range = |a: usize| (c[a] + 1).saturating_sub(reach)..=(c[a] + reach).min(n[a]);
        for k in range(2) {
            for j in range(1) {
                for i in range(0) {
                    if defective(mask, [i, j, k]) {
                        queue.push_back([i, j, k]);
                    }
                }
            }
        }
    }
    filled
}

/// Finds the defects of `mask` and resolves them as `options` say: first drops small
/// components, then fills non-manifold edges and vertices, or marks them for splitting
/// (filling where splitting cannot help). `fractions` (one per voxel) choose the voxel to
/// fill.
///
/// Errors when `mask` or `fractions` does not have one entry per voxel.
pub fn resolve_hex_defects(
    grid: &VoxelGrid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    options: &HexDefectOptions,
) -> Result<HexResolved, Error> {
    check_len("mask", grid.len(), mask.len())?;
    if let Some(f) = fractions {
        check_len("fractions", grid.len(), f.len())?;
    }
    let found = find_nonmanifold(grid, mask)?;
    let mut report = HexDefectReport {
        edges_found: found.edges,
        vertices_found: found.vertices,
        ..HexDefectReport::default()
    };
    let mut out = mask.to_bitvec();
    if options.min_component_voxels > 1 {
        report.small_components_found =
            find_small_hex_components(grid, mask, options.min_component_voxels)?;
        for comp in &report.small_components_found {
            for &v in &comp.cells {
                out.set(v, false);
            }
            report.voxels_dropped += comp.cells.len();
        }
        report.components_dropped = report.small_components_found.len();
    }
    let mut mode = NonManifoldMode::Keep;
    match options.nonmanifold {
        NonManifoldResolution::Keep => {
            let left = find_nonmanifold(grid, &out)?;
            report.edges_kept = left.edges;
            report.vertices_kept = left.vertices;
        }
        NonManifoldResolution::Fill => {
            report.filled = fill_until(
                grid,
                &mut out,
                fractions,
                |m, p| vertex_defect(grid, m, p).is_some(),
                |_, _, _, _| true,
                1,
            );
        }
        NonManifoldResolution::Split => {
            report.split_fallback = fill_until(
                grid,
                &mut out,
                fractions,
                |m, p| unsplittable(grid, m, p),
                |m, s, a, r| edge_unsplittable(grid, m, s, a, r),
                2,
            );
            let left = find_nonmanifold(grid, &out)?;
            report.edges_split = left.edges;
            report.vertices_split = left.vertices;
            mode = NonManifoldMode::Split;
        }
    }
    Ok(HexResolved {
        mask: out,
        mode,
        report,
    })
}

/// Resolves defects, extracts the mesh and, when `fractions` are given, attaches them as the
/// cell field `volume_fraction`.
pub fn build_hex_mesh(
    grid: &VoxelGrid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    options: &HexDefectOptions,
) -> Result<(HexMesh, HexDefectReport), Error> {
    let resolved = resolve_hex_defects(grid, mask, fractions, options)?;
    let mut mesh = resolved.extract(grid)?;
    if let Some(f) = fractions {
        mesh.add_cell_field("volume_fraction", f)?;
    }
    Ok((mesh, resolved.report))
}
