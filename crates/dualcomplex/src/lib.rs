//! The filtration of a volume-fraction grid as the note builds it: cells ordered by fraction,
//! the dual grid triangulated around centre vertices, every simplex after its faces.
//!
//! This crate turns a grid of volume fractions into filtered complexes for [`phom`] and reads
//! the results back in volume-fraction units: the note's dual complex (section 3, figure 1),
//! the cubical T-construction and the V-construction ([`Construction`]), a union-find fast
//! path for the (identical) diagram of the first two, and representatives of features.
//!
//! # Conventions
//! - Cells are row-major from the bottom row, `j * nx + i` is cell `[i, j]` (as
//!   [`vfgrid::Grid`]). [`persistence`] clamps volume fractions to `[0, 1]` (raw values of
//!   messy input leave it; no threshold in `(0, 1]` can tell); the functions that take a
//!   slice of values use them as they are. NaN is an error.
//! - Thresholds a user can ask for are `(0, 1]` ([`THRESHOLDS`]); [`VfDiagram::ranges`]
//!   partitions exactly that interval into ranges of constant `(b0, b1)`.
//! - [`Ordinals`]: ordinal 1 is the highest fraction, equal fractions share an ordinal. A cell
//!   is *retained* at threshold `t` iff its fraction `>= t`. Internally the filtration value
//!   is the ordinal (or, on the fast path, `−fraction`): both exact, unlike `1 − fraction`.
//! - A feature is born at the fraction where it appears while lowering `t` and dies at a
//!   lower fraction (`birth > death`); the essential component never dies. Pairs of zero
//!   persistence are counted but left out. [`VfDiagram::one_minus`] gives the note's
//!   figure-3 parameter `1 − fraction` for display.
//! - The grid is not padded: outside is void, so the final stage is one component with no
//!   hole (one essential H0 class, no essential H1), as in GUDHI and CubicalRipser.
//! - Results are deterministic and independent of rayon's thread count.
//!
//! # Entry points
//! - [`persistence`] (`&VolumeFractions`) / [`persistence_of`] (`nx, ny, &[f64]`): the
//!   diagram by union-find ([`Method::UnionFind`]); [`persistence_with`] picks a [`Method`]:
//!   a [`Construction`] reduced by twist, or [`Method::UnionFindV`].
//! - [`VfDiagram`]: [`VfDiagram::intervals`] (fractions and cells `[i, j]`),
//!   [`VfDiagram::betti`] at a threshold, [`VfDiagram::betti_curve`],
//!   [`VfDiagram::one_minus`] (figure 3).
//! - [`representative`], [`component_at`], [`hole_at`]: the cells of a feature at a
//!   threshold (corner-connected, as `Note`, `T` and `UnionFind`).
//! - [`Ordinals`] and [`Filtration`] for the boundary matrices themselves; [`reduce`] runs any
//!   `phom` reduction and column type on them; [`text::parse_grid`] reads fixture grids.
//!
//! # Example
//! ```
//! use dualcomplex::{Construction, Method, persistence_with};
//!
//! // A ring of fraction 0.9 around a centre of 0.2, on a 3 × 3 grid.
//! let f = [0.9, 0.9, 0.9, 0.9, 0.2, 0.9, 0.9, 0.9, 0.9];
//! let fast = dualcomplex::persistence_of(3, 3, &f)?;
//! let holes = fast.in_dim(1);
//! assert_eq!((holes[0].birth, holes[0].death), (0.9, Some(0.2)));
//! assert_eq!(fast.betti(0.5), [1, 1]);
//!
//! // The note's dual complex, reduced by the twist algorithm, agrees.
//! let note = persistence_with(3, 3, &f, Method::Reduction(Construction::Note))?;
//! assert_eq!(note.values(), fast.values());
//! # Ok::<(), dualcomplex::Error>(())
//! ```
#![deny(missing_docs)]

mod complex;
mod diagram;
mod diagram3;
mod error;
mod ordinals;
mod sweep;
pub mod text;
mod volume;

pub use complex::{Construction, Filtration};
pub use diagram::{BettiRange, THRESHOLDS, VfDiagram, VfInterval, widest_with};
pub use diagram3::{BettiRange3, VfDiagram3, VfInterval3, widest_with3};
pub use error::{Error, ErrorKind};
pub use ordinals::Ordinals;
pub use volume::{
    CavityVoxels, Construction3, Filtration3, Method3, Representative3, cavity_at, component3_at,
    persistence3, persistence3_of, persistence3_with, reduce3, representative3, tunnel_loop_at,
};

use phom::column::{Column, VecColumn};
use phom::grid2d::{self, Direction};
use phom::{Algorithm, Diagram, Interval};
use rayon::prelude::*;

/// How to compute a diagram.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Method {
    /// Union-find on the grid ([`phom::grid2d`]): the diagram of [`Construction::Note`] and
    /// [`Construction::T`], near-linear after one sort. The default.
    #[default]
    UnionFind,
    /// Build the complex and run the twist reduction with sorted-vector columns.
    Reduction(Construction),
    /// Union-find for the diagram of [`Construction::V`] (edge-connected material,
    /// corner-connected void).
    UnionFindV,
}

/// The diagram (H0 and H1) of a grid of volume fractions by the union-find fast path, the
/// fractions clamped to `[0, 1]` first.
///
/// Raw fractions of messy input leave `[0, 1]` (overlaps wind twice, reversed pieces −1);
/// clamping changes no retained set at a threshold in `(0, 1]`, and drops only features
/// born above 1 or dying below 0, which no such threshold sees. The clamped copy is made
/// only when some value is out of range. [`persistence_of`] takes values as they are.
pub fn persistence(vf: &vfgrid::VolumeFractions) -> Result<VfDiagram, Error> {
    let (nx, ny) = (vf.grid().nx(), vf.grid().ny());
    let values = vf.values();
    if values.par_iter().all(|v| (0.0..=1.0).contains(v)) {
        return persistence_of(nx, ny, values);
    }
    // NaN stays NaN through `clamp`, so the check below still names its cell.
    let clamped: Vec<f64> = values.par_iter().map(|v| v.clamp(0.0, 1.0)).collect();
    persistence_of(nx, ny, &clamped)
}

/// The diagram of `nx × ny` fractions (row-major) by the union-find fast path.
pub fn persistence_of(nx: usize, ny: usize, fractions: &[f64]) -> Result<VfDiagram, Error> {
    persistence_with(nx, ny, fractions, Method::UnionFind)
}

/// The diagram of `nx × ny` fractions by the chosen method.
pub fn persistence_with(
    nx: usize,
    ny: usize,
    fractions: &[f64],
    method: Method,
) -> Result<VfDiagram, Error> {
    match method {
        Method::UnionFind => {
            ordinals::check_shape(nx, ny, fractions, ordinals::UNION_FIND_CELLS)?;
            let d = grid2d::persistence_with(nx, ny, fractions, Direction::Superlevel)
                .map_err(|e| nan_as_fraction(e, fractions))?;
            Ok(VfDiagram::from_negated(nx, d))
        }
        Method::UnionFindV => {
            ordinals::check_grid(nx, ny, fractions, ordinals::UNION_FIND_CELLS)?;
            let d = grid2d::persistence_connected(
                nx,
                ny,
                fractions,
                Direction::Superlevel,
                grid2d::Connectivity::Edges,
            )?;
            Ok(VfDiagram::from_negated(nx, d))
        }
        Method::Reduction(c) => {
            let ord = Ordinals::new(nx, ny, fractions)?;
            let f = Filtration::new(&ord, c)?;
            Ok(reduce::<VecColumn>(&f, &ord, Algorithm::Twist))
        }
    }
}

/// Reduces a filtration with algorithm `alg` and working column `C`, and reads the diagram in
/// fraction units with entering cells as birth and death cells.
pub fn reduce<C: Column>(f: &Filtration, ord: &Ordinals, alg: Algorithm) -> VfDiagram {
    let m = f.matrix();
    let pairing = alg.run::<C>(m);
    let d = Diagram::from_pairing(m, &pairing);
    from_ordinal_diagram(f, ord, &d)
}

/// Converts a diagram of a filtration (ordinal values, column indices) to fraction units and
/// cells.
pub fn from_ordinal_diagram(f: &Filtration, ord: &Ordinals, d: &Diagram) -> VfDiagram {
    let neg = |o: f64| -ord.fraction(o as u32) + 0.0;
    let intervals = d
        .intervals()
        .iter()
        .map(|i| {
            let b = f.entering_cell(i.birth_index() as usize);
            match (i.death(), i.death_index()) {
                (Some(dv), Some(di)) => Interval::finite(
                    i.dim(),
                    neg(i.birth()),
                    neg(dv),
                    b,
                    f.entering_cell(di as usize),
                ),
                _ => Interval::essential(i.dim(), neg(i.birth()), b),
            }
        })
        .collect();
    let zero = (0..d.dims()).map(|k| d.zero_persistence(k as u8)).collect();
    VfDiagram::from_negated(ord.nx(), Diagram::from_intervals(intervals, zero))
}

/// The cells of a hole at a threshold.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HoleCells {
    /// Void cells inside the hole, `[i, j]`, row-major order.
    pub interior: Vec<[usize; 2]>,
    /// Retained cells around it (sharing an edge or a corner with the interior).
    pub boundary: Vec<[usize; 2]>,
}

/// What a feature is made of at a threshold.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Representative {
    /// The retained cells of a component (corner contact connects).
    Component(Vec<[usize; 2]>),
    /// A hole: void cells inside, retained cells around.
    Hole(HoleCells),
}

fn to_ij(nx: usize, cells: &[u32]) -> Vec<[usize; 2]> {
    cells
        .iter()
        .map(|&c| [c as usize % nx, c as usize / nx])
        .collect()
}

fn index_of(nx: usize, ny: usize, [i, j]: [usize; 2]) -> Result<usize, Error> {
    if i >= nx || j >= ny {
        return Err(ErrorKind::CellOutOfRange { i, j, nx, ny }.into());
    }
    Ok(j * nx + i)
}

/// The retained cells (fraction `>= t`) of the component holding `cell` at threshold `t`;
/// empty when `cell` is not retained.
pub fn component_at(
    nx: usize,
    ny: usize,
    fractions: &[f64],
    t: f64,
    cell: [usize; 2],
) -> Result<Vec<[usize; 2]>, Error> {
    let c = index_of(nx, ny, cell)?;
    let cells = grid2d::component(nx, ny, fractions, Direction::Superlevel, t, c)?;
    Ok(to_ij(nx, &cells))
}

/// The hole holding the void cell `cell` at threshold `t`; `None` when `cell` is retained or
/// its void region reaches the grid border.
pub fn hole_at(
    nx: usize,
    ny: usize,
    fractions: &[f64],
    t: f64,
    cell: [usize; 2],
) -> Result<Option<HoleCells>, Error> {
    let c = index_of(nx, ny, cell)?;
    Ok(
        grid2d::hole(nx, ny, fractions, Direction::Superlevel, t, c)?.map(|h| HoleCells {
            interior: to_ij(nx, &h.interior),
            boundary: to_ij(nx, &h.boundary),
        }),
    )
}

/// The cells of feature `iv` (from a diagram of these fractions by [`Method::UnionFind`] or
/// the `Note`/`T` constructions) at threshold `t`, or `None` when it is not alive at `t`
/// (`iv.birth >= t > iv.death` fails).
pub fn representative(
    vf: &vfgrid::VolumeFractions,
    iv: &VfInterval,
    t: f64,
) -> Result<Option<Representative>, Error> {
    if !iv.is_alive_at(t) {
        return Ok(None);
    }
    let (nx, ny) = (vf.grid().nx(), vf.grid().ny());
    match (iv.dim, iv.death_cell) {
        (0, _) => Ok(Some(Representative::Component(component_at(
            nx,
            ny,
            vf.values(),
            t,
            iv.birth_cell,
        )?))),
        (_, Some(d)) => Ok(hole_at(nx, ny, vf.values(), t, d)?.map(Representative::Hole)),
        _ => Ok(None),
    }
}

/// `phom`'s NaN error in this crate's terms (a volume fraction of a cell); other errors pass.
fn nan_as_fraction(e: phom::Error, fractions: &[f64]) -> Error {
    if matches!(e.kind(), phom::ErrorKind::NotANumber { .. })
        && let Err(nan) = ordinals::check_not_nan(fractions)
    {
        return nan;
    }
    e.into()
}
