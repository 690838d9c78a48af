//! Persistence of a 3D array of volume fractions: the union of closed retained voxel cubes
//! (fraction `>= t`) by the fast path ([`phom::grid3d`]), or a constructed filtration
//! ([`Construction3`]) reduced by a `phom` reduction, read back in fraction units.
//!
//! # Conventions
//! - Voxel `(i, j, k)` of an `[nx, ny, nz]` array has index `(k * ny + j) * nx + i` (the
//!   C-order layout of a numpy array of shape `(nz, ny, nx)`).
//! - The total order of voxels is by fraction, highest first, ties by index; a cell of a
//!   construction enters with one voxel (its *entering voxel*) and cells sort by (entering
//!   voxel, dimension, canonical index), so faces come before cofaces. The filtration value
//!   of a column is `−fraction` of its entering voxel (exact).
//! - Diagrams are in voxel terms: a pair of cells is a pair of voxels; pairs of cells that
//!   enter with the same voxel are no feature and are dropped; pairs of distinct voxels of
//!   equal fraction are counted as zero persistence. So every method gives the same
//!   [`VfDiagram3`], zero-persistence counts included.
//!
//! # Constructions
//! - [`Construction3::T`], the cubical T-construction: the voxels are the 3-cells of the
//!   cubical complex of the grid of `(nx + 1) (ny + 1) (nz + 1)` vertices; every vertex,
//!   edge and face takes the fraction of its earliest incident voxel. Voxels touching at a
//!   face, an edge or a corner are connected (26-neighbourhood; void is 6-connected): the
//!   union of closed cubes, as `cripser.computePH_T` and GUDHI's
//!   `CubicalComplex(top_dimensional_cells=…)`.
//! - [`Construction3::V`], the V-construction: the voxels are the *vertices* of the cubical
//!   complex of the voxel centres; an edge joins two voxels sharing a face, a square four
//!   voxels around a grid edge, a cube eight voxels around a grid vertex, and every cell
//!   takes the fraction of its *latest* voxel. Only voxels sharing a face are connected
//!   (6-neighbourhood; void is 26-connected), so an edge or corner contact is a cut; this is
//!   `cripser.computePH` (its default) and GUDHI's `CubicalComplex(vertices=…)`.
//! - Neither is padded: outside the array is void, so the last stage has one component and
//!   no tunnel or cavity (one essential H0 class).

use phom::column::{Column, VecColumn};
use phom::grid2d::Direction;
use phom::{Algorithm, BoundaryMatrix, Diagram, Interval, grid3d};
use rayon::prelude::*;

use crate::diagram3::{VfDiagram3, VfInterval3};
use crate::{Error, ErrorKind};

/// Which filtered complex to build from a 3D array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Construction3 {
    /// The cubical T-construction: voxels are cubes, lower cells take the earliest incident
    /// voxel (26-connected material). The diagram of [`Method3::UnionFind`].
    #[default]
    T,
    /// The V-construction: voxels are vertices, higher cells take their latest voxel
    /// (6-connected material).
    V,
}

impl Construction3 {
    /// Short name used in benchmark ids and test messages.
    pub fn name(self) -> &'static str {
        match self {
            Construction3::T => "t3",
            Construction3::V => "v3",
        }
    }
}

/// How to compute the diagram of a 3D array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Method3 {
    /// The fast path ([`phom::grid3d`]): the diagram of [`Construction3::T`] by union-find
    /// (H0, H2) and cohomology on the implicit cubical complex (H1). The default.
    #[default]
    UnionFind,
    /// Build the complex and run the twist reduction with sorted-vector columns (the
    /// reference; memory grows with about 8 cells and 16 faces per voxel).
    Reduction(Construction3),
}

/// Voxels of an array whose complex is built (8 cells per voxel must have `u32` indices).
const COMPLEX_VOXELS: usize = u32::MAX as usize / 16;

fn check(shape: [usize; 3], fractions: &[f64], limit: usize) -> Result<(), Error> {
    let [nx, ny, nz] = shape;
    let n = nx.checked_mul(ny).and_then(|a| a.checked_mul(nz));
    if nx == 0 || ny == 0 || nz == 0 || n != Some(fractions.len()) {
        return Err(ErrorKind::ShapeMismatch3 {
            nx,
            ny,
            nz,
            found: fractions.len(),
        }
        .into());
    }
    if fractions.len() >= limit {
        return Err(ErrorKind::TooLarge {
            len: fractions.len(),
            limit,
        }
        .into());
    }
    if let Some(cell) = phom::first_nan(fractions) {
        return Err(ErrorKind::NotANumber { cell }.into());
    }
    Ok(())
}

/// A filtered complex of a 3D array: the boundary matrix in filtration order (values are
/// `−fraction`) and, for each column, its entering voxel.
///
/// # Order
/// Cells sort by (rank of the entering voxel, dimension, canonical index), the rank being
/// the position of the voxel in the order by (fraction descending, index). The canonical
/// index is `vertex * 8 + type`, the type a set of axes (x = 1, y = 2, z = 4) along which
/// the cell extends from its base vertex: for `T` the vertex `(a, b, c)` of the grid of
/// corners, numbered `(c * (ny + 1) + b) * (nx + 1) + a`; for `V` the voxel.
#[derive(Clone, Debug, PartialEq)]
pub struct Filtration3 {
    construction: Construction3,
    matrix: BoundaryMatrix,
    cells: Vec<u32>,
}

impl Filtration3 {
    /// Builds the complex `c` of an `[nx, ny, nz]` array of fractions.
    ///
    /// Errors when the count is not `nx * ny * nz` (or zero), a fraction is NaN, or the
    /// complex would exceed `u32` indices.
    pub fn new(shape: [usize; 3], fractions: &[f64], c: Construction3) -> Result<Self, Error> {
        check(shape, fractions, COMPLEX_VOXELS)?;
        let [nx, ny, nz] = shape;
        let n = fractions.len();
        let neg = |v: f64| -v + 0.0;
        let mut by_rank: Vec<u32> = (0..n as u32).collect();
        by_rank.par_sort_unstable_by(|&a, &b| {
            neg(fractions[a as usize])
                .total_cmp(&neg(fractions[b as usize]))
                .then(a.cmp(&b))
        });
        let mut rank = vec![0u32; n];
        for (r, &c) in by_rank.iter().enumerate() {
            rank[c as usize] = r as u32;
        }
        // The base points of the cells (vertices for T, voxels for V) and their extent.
        let (bx, by, bz) = match c {
            Construction3::T => (nx + 1, ny + 1, nz + 1),
            Construction3::V => (nx, ny, nz),
        };
        let voxel = |i: isize, j: isize, k: isize| -> Option<usize> {
            (i >= 0
                && j >= 0
                && k >= 0
                && (i as usize) < nx
                && (j as usize) < ny
                && (k as usize) < nz)
                .then(|| (k as usize * ny + j as usize) * nx + i as usize)
        };
        // Entering voxel of the cell (base point, type), or None when it is not a cell.
        let entering = |id: usize| -> Option<u32> {
            let (b, t) = (id / 8, id % 8);
            let p = [
                (b % bx) as isize,
                (b / bx % by) as isize,
                (b / bx / by) as isize,
            ];
            let mut best: Option<u32> = None;
            for d in 0..8usize {
                let q = match c {
                    // T: incident voxels p − δ for δ ⊆ !t.
                    Construction3::T if d & t == 0 => [
                        p[0] - (d & 1) as isize,
                        p[1] - (d >> 1 & 1) as isize,
                        p[2] - (d >> 2 & 1) as isize,
                    ],
                    // V: the cell's voxels p + δ for δ ⊆ t, all of which must exist.
                    Construction3::V if d & !t == 0 => [
                        p[0] + (d & 1) as isize,
                        p[1] + (d >> 1 & 1) as isize,
                        p[2] + (d >> 2 & 1) as isize,
                    ],
                    _ => continue,
                };
                match (voxel(q[0], q[1], q[2]), c) {
                    (Some(v), _) => {
                        let v = v as u32;
                        let take = match (best, c) {
                            (None, _) => true,
                            (Some(w), Construction3::T) => rank[v as usize] < rank[w as usize],
                            (Some(w), Construction3::V) => rank[v as usize] > rank[w as usize],
                        };
                        if take {
                            best = Some(v);
                        }
                    }
                    (None, Construction3::V) => return None,
                    (None, Construction3::T) => {}
                }
            }
            if c == Construction3::T {
                // A T-cell must lie within the box: along its axes, p < n.
                let dims = [nx as isize, ny as isize, nz as isize];
                if (0..3).any(|u| t >> u & 1 == 1 && p[u] >= dims[u]) {
                    return None;
                }
            }
            best
        };
        let total = bx * by * bz * 8;
        // (rank, dim, id) of every cell, sorted; the key packs them into a u64 (rank < 2^28,
        // id < 2^34 below COMPLEX_VOXELS).
        let mut keys: Vec<u64> = (0..total)
            .into_par_iter()
            .filter_map(|id| {
                let x = entering(id)?;
                let dim = (id % 8).count_ones() as u64;
                Some((rank[x as usize] as u64) << 36 | dim << 34 | id as u64)
            })
            .collect();
        if keys.len() > phom::matrix::MAX_COLUMNS {
            return Err(ErrorKind::TooLarge {
                len: keys.len(),
                limit: phom::matrix::MAX_COLUMNS,
            }
            .into());
        }
        keys.par_sort_unstable();
        let id_of = |k: u64| (k & ((1 << 34) - 1)) as usize;
        let pos: std::collections::HashMap<usize, u32> = keys
            .iter()
            .enumerate()
            .map(|(p, &k)| (id_of(k), p as u32))
            .collect();
        let mut dims = Vec::with_capacity(keys.len());
        let mut offsets = Vec::with_capacity(keys.len() + 1);
        offsets.push(0usize);
        let mut rows = Vec::new();
        let mut values = Vec::with_capacity(keys.len());
        let mut cells = Vec::with_capacity(keys.len());
        for &k in &keys {
            let id = id_of(k);
            let (b, t) = (id / 8, id % 8);
            let mut faces = Vec::with_capacity(6);
            for u in 0..3 {
                if t >> u & 1 == 1 {
                    let step = [1, bx, bx * by][u];
                    let tt = t ^ (1 << u);
                    faces.push(pos[&(b * 8 + tt)]);
                    faces.push(pos[&((b + step) * 8 + tt)]);
                }
            }
            faces.sort_unstable();
            rows.extend_from_slice(&faces);
            offsets.push(rows.len());
            dims.push((k >> 34 & 3) as u8);
            let x = by_rank[(k >> 36) as usize];
            values.push(neg(fractions[x as usize]));
            cells.push(x);
        }
        let matrix = BoundaryMatrix::new(dims, offsets, rows, values)?;
        Ok(Filtration3 {
            construction: c,
            matrix,
            cells,
        })
    }

    /// Which construction this is.
    pub fn construction(&self) -> Construction3 {
        self.construction
    }

    /// The boundary matrix; filtration values are `−fraction`.
    pub fn matrix(&self) -> &BoundaryMatrix {
        &self.matrix
    }

    /// The voxel (linear index) with which column `k` enters.
    pub fn entering_cell(&self, k: usize) -> u32 {
        self.cells[k]
    }

    /// Entering voxels of all columns.
    pub fn entering_cells(&self) -> &[u32] {
        &self.cells
    }
}

/// The diagram (H0, H1, H2) of an array of volume fractions by the fast path, the fractions
/// clamped to `[0, 1]` first (see [`crate::persistence`]: clamping changes no retained set
/// at a threshold in `(0, 1]`). The clamped copy is made only when some value is out of
/// range. [`persistence3_of`] takes values as they are.
pub fn persistence3(shape: [usize; 3], fractions: &[f64]) -> Result<VfDiagram3, Error> {
    if fractions.par_iter().all(|v| (0.0..=1.0).contains(v)) {
        return persistence3_of(shape, fractions);
    }
    // NaN stays NaN through `clamp`, so the check still names its voxel.
    let clamped: Vec<f64> = fractions.par_iter().map(|v| v.clamp(0.0, 1.0)).collect();
    persistence3_of(shape, &clamped)
}

/// The diagram of an `[nx, ny, nz]` array of fractions (as they are) by the fast path.
pub fn persistence3_of(shape: [usize; 3], fractions: &[f64]) -> Result<VfDiagram3, Error> {
    persistence3_with(shape, fractions, Method3::UnionFind)
}

/// The diagram of an `[nx, ny, nz]` array of fractions by the chosen method.
pub fn persistence3_with(
    shape: [usize; 3],
    fractions: &[f64],
    method: Method3,
) -> Result<VfDiagram3, Error> {
    match method {
        Method3::UnionFind => {
            check(shape, fractions, u32::MAX as usize)?;
            let d = grid3d::persistence_with(shape, fractions, Direction::Superlevel)?;
            Ok(VfDiagram3::from_negated(shape, d))
        }
        Method3::Reduction(c) => {
            let f = Filtration3::new(shape, fractions, c)?;
            Ok(reduce3::<VecColumn>(&f, shape, Algorithm::Twist))
        }
    }
}

/// Reduces a 3D filtration with algorithm `alg` and working column `C` and reads the
/// diagram in voxel terms (see the module conventions).
pub fn reduce3<C: Column>(f: &Filtration3, shape: [usize; 3], alg: Algorithm) -> VfDiagram3 {
    let m = f.matrix();
    let pairing = alg.run::<C>(m);
    let mut zero = vec![0usize; 3];
    let mut intervals = Vec::new();
    for &(b, d) in &pairing.pairs {
        let (xb, xd) = (f.entering_cell(b as usize), f.entering_cell(d as usize));
        if xb == xd {
            continue;
        }
        let dim = m.dim(b as usize);
        let (vb, vd) = (m.value(b as usize), m.value(d as usize));
        if vb == vd {
            zero[dim as usize] += 1;
        } else {
            intervals.push(Interval::finite(dim, vb, vd, xb, xd));
        }
    }
    for &e in &pairing.essential {
        let (dim, v) = (m.dim(e as usize), m.value(e as usize));
        intervals.push(Interval::essential(dim, v, f.entering_cell(e as usize)));
    }
    VfDiagram3::from_negated(shape, Diagram::from_intervals(intervals, zero))
}

/// The voxels of a cavity at a threshold.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CavityVoxels {
    /// Void voxels inside the cavity, `[i, j, k]`, in index order.
    pub interior: Vec<[usize; 3]>,
    /// Retained voxels around it (sharing a face, an edge or a corner with the interior).
    pub boundary: Vec<[usize; 3]>,
}

/// What a feature of a 3D array is made of at a threshold.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Representative3 {
    /// The retained voxels of a component (face, edge or corner contact connects).
    Component(Vec<[usize; 3]>),
    /// A tunnel: the voxel whose retention creates it, the voxel whose retention fills it,
    /// and a loop of voxels round it when it appears (from the birth voxel through voxels
    /// retained before it, back to it; consecutive voxels touch).
    Tunnel {
        /// Voxel whose retention creates the tunnel.
        birth: [usize; 3],
        /// Voxel whose retention fills it.
        death: [usize; 3],
        /// The loop through `birth`.
        cycle: Vec<[usize; 3]>,
    },
    /// A cavity: void voxels inside, retained voxels around.
    Cavity(CavityVoxels),
}

fn to_ijk([nx, ny, _]: [usize; 3], cells: &[u32]) -> Vec<[usize; 3]> {
    cells
        .iter()
        .map(|&c| {
            let c = c as usize;
            [c % nx, c / nx % ny, c / nx / ny]
        })
        .collect()
}

fn index_of([nx, ny, nz]: [usize; 3], [i, j, k]: [usize; 3]) -> Result<usize, Error> {
    if i >= nx || j >= ny || k >= nz {
        return Err(ErrorKind::VoxelOutOfRange {
            i,
            j,
            k,
            nx,
            ny,
            nz,
        }
        .into());
    }
    Ok((k * ny + j) * nx + i)
}

/// The retained voxels (fraction `>= t`) of the component holding `voxel` at threshold `t`;
/// empty when `voxel` is not retained.
pub fn component3_at(
    shape: [usize; 3],
    fractions: &[f64],
    t: f64,
    voxel: [usize; 3],
) -> Result<Vec<[usize; 3]>, Error> {
    let c = index_of(shape, voxel)?;
    let cells = grid3d::component(shape, fractions, Direction::Superlevel, t, c)?;
    Ok(to_ijk(shape, &cells))
}

/// The cavity holding the void voxel `voxel` at threshold `t`; `None` when `voxel` is
/// retained or its void region reaches the border of the array.
pub fn cavity_at(
    shape: [usize; 3],
    fractions: &[f64],
    t: f64,
    voxel: [usize; 3],
) -> Result<Option<CavityVoxels>, Error> {
    let c = index_of(shape, voxel)?;
    Ok(
        grid3d::cavity(shape, fractions, Direction::Superlevel, t, c)?.map(|h| CavityVoxels {
            interior: to_ijk(shape, &h.interior),
            boundary: to_ijk(shape, &h.boundary),
        }),
    )
}

/// A loop of voxels round a tunnel born at voxel `birth` ([`phom::grid3d::tunnel_loop`]):
/// from `birth` through voxels retained before it and back; `None` when `birth` closes no
/// loop.
pub fn tunnel_loop_at(
    shape: [usize; 3],
    fractions: &[f64],
    birth: [usize; 3],
) -> Result<Option<Vec<[usize; 3]>>, Error> {
    let c = index_of(shape, birth)?;
    Ok(
        grid3d::tunnel_loop(shape, fractions, Direction::Superlevel, c)?
            .map(|cells| to_ijk(shape, &cells)),
    )
}

/// The voxels of feature `iv` (from a diagram of these fractions by [`Method3::UnionFind`]
/// or [`Construction3::T`]) at threshold `t`, or `None` when it is not alive at `t`
/// (`iv.birth >= t > iv.death` fails).
///
/// A component is its voxels at `t`, a cavity its void and boundary voxels at `t`; a
/// tunnel is given by its birth and death voxels and the loop that closes at its birth
/// (which does not depend on `t`).
pub fn representative3(
    shape: [usize; 3],
    fractions: &[f64],
    iv: &VfInterval3,
    t: f64,
) -> Result<Option<Representative3>, Error> {
    if !iv.is_alive_at(t) {
        return Ok(None);
    }
    match (iv.dim, iv.death_cell) {
        (0, _) => Ok(Some(Representative3::Component(component3_at(
            shape,
            fractions,
            t,
            iv.birth_cell,
        )?))),
        (1, Some(death)) => {
            let cycle = tunnel_loop_at(shape, fractions, iv.birth_cell)?.unwrap_or_default();
            Ok(Some(Representative3::Tunnel {
                birth: iv.birth_cell,
                death,
                cycle,
            }))
        }
        (2, Some(d)) => Ok(cavity_at(shape, fractions, t, d)?.map(Representative3::Cavity)),
        _ => Ok(None),
    }
}
