//! Defects that solvers and Sculpt care about, found with locations and resolved by rule:
//! pinch points (non-manifold nodes) and small components.
//!
//! # Conventions
//! Components are those of the union of the closed squares of the retained cells: cells
//! sharing a side *or only a corner* belong to one component (8-connectivity), as in `phom`
//! and in GUDHI and CubicalRipser's T-construction. A pinch point is an interior grid node
//! `(i, j)` where exactly two of the four cells around it are retained and they are
//! diagonal to each other.

use std::collections::VecDeque;

use bitvec::prelude::{BitSlice, BitVec};
use vfgrid::Grid;

use crate::error::{Error, check_len};
use crate::mesh::{PinchMode, QuadMesh};

const NONE: u32 = u32::MAX;

/// A non-manifold node: two retained cells that touch only at the grid node `node`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pinch {
    /// The grid node `(i, j)`.
    pub node: (usize, usize),
    /// The two retained cells (cell indices), ascending.
    pub cells: [usize; 2],
}

/// A connected component of fewer cells than the limit.
#[derive(Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SmallComponent {
    /// Its cells (cell indices), ascending.
    pub cells: Vec<usize>,
}

/// A cell added to close a pinch point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FilledCell {
    /// The pinch point `(i, j)` it closed.
    pub node: (usize, usize),
    /// The cell added (cell index).
    pub cell: usize,
}

/// What to do with pinch points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum PinchResolution {
    /// Leave them: the mesh is non-manifold there.
    #[default]
    Keep,
    /// Add one of the two open cells at each pinch point, repeating until none remain (a
    /// filled cell can make new pinch points at its other corners).
    ///
    /// The cell added is the one with the higher volume fraction when fractions are given;
    /// on a tie, or without fractions, the one with the smaller cell index. Pinch points are
    /// processed first in row-major node order, then the corners of each filled cell are
    /// queued for a re-check (first in, first out), so the result is deterministic and the
    /// work linear in the number of cells.
    Fill,
    /// Duplicate the node at extraction so the mesh is manifold ([`PinchMode::Split`]).
    Split,
}

/// How [`resolve_defects`] treats defects.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DefectOptions {
    /// What to do with pinch points.
    pub pinches: PinchResolution,
    /// Components of fewer cells than this are dropped (Sculpt's `--min_vol_cells`); 0 or 1
    /// keeps every component.
    pub min_component_cells: usize,
}

/// Defects found in the input mask and what was done about them, with locations.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DefectReport {
    /// Pinch points of the input mask, in row-major node order. Those inside dropped small
    /// components are listed here only, so `pinches_found` can exceed filled + split + kept.
    pub pinches_found: Vec<Pinch>,
    /// Components of the input mask smaller than the limit, in order of their first cell.
    pub small_components_found: Vec<SmallComponent>,
    /// Components dropped (all those found).
    pub components_dropped: usize,
    /// Cells dropped with them.
    pub cells_dropped: usize,
    /// Cells added to close pinch points, in the order added.
    pub pinches_filled: Vec<FilledCell>,
    /// Pinch points whose node is duplicated at extraction.
    pub pinches_split: Vec<Pinch>,
    /// Pinch points left in the mesh (non-manifold nodes).
    pub pinches_kept: Vec<Pinch>,
}

impl std::fmt::Display for DefectReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "pinch points: {} found, {} filled, {} split, {} kept",
            self.pinches_found.len(),
            self.pinches_filled.len(),
            self.pinches_split.len(),
            self.pinches_kept.len()
        )?;
        write!(
            f,
            "small components: {} found, {} dropped ({} cells)",
            self.small_components_found.len(),
            self.components_dropped,
            self.cells_dropped
        )
    }
}

/// A mask after resolution, with the pinch mode extraction must use and the report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Resolved {
    /// The retained cells after dropping and filling.
    pub mask: BitVec,
    /// [`PinchMode::Split`] when pinch points are to be split, else [`PinchMode::Keep`].
    pub pinch_mode: PinchMode,
    /// What was found and done.
    pub report: DefectReport,
}

impl Resolved {
    /// The mesh of the resolved mask.
    pub fn extract(&self, grid: &Grid) -> Result<QuadMesh, Error> {
        QuadMesh::extract(grid, &self.mask, self.pinch_mode)
    }
}

fn pinch_at(grid: &Grid, mask: &BitSlice, i: usize, j: usize) -> Option<Pinch> {
    if i == 0 || j == 0 || i >= grid.nx() || j >= grid.ny() {
        return None;
    }
    let nx = grid.nx();
    let (sw, se, nw, ne) = (
        (j - 1) * nx + i - 1,
        (j - 1) * nx + i,
        j * nx + i - 1,
        j * nx + i,
    );
    let (a, b, c, d) = (mask[sw], mask[se], mask[nw], mask[ne]);
    if a && d && !b && !c {
        Some(Pinch {
            node: (i, j),
            cells: [sw, ne],
        })
    } else if b && c && !a && !d {
        Some(Pinch {
            node: (i, j),
            cells: [se, nw],
        })
    } else {
        None
    }
}

/// The pinch points of `mask`, in row-major node order.
pub fn find_pinches(grid: &Grid, mask: &BitSlice) -> Result<Vec<Pinch>, Error> {
    check_len("mask", grid.len(), mask.len())?;
    let mut out = Vec::new();
    for j in 1..grid.ny() {
        for i in 1..grid.nx() {
            if let Some(p) = pinch_at(grid, mask, i, j) {
                out.push(p);
            }
        }
    }
    Ok(out)
}

/// The void regions of `mask`: cells that are not retained, 4-connected through void cells
/// (the dual of the retained cells' 8-connectivity). Labels are numbered from 0 in order of
/// their first cell, `u32::MAX` for retained cells; `reaches_border[label]` is true when the
/// region touches the grid border, i.e. joins the outside (the grid is not padded). The
/// other regions are the holes of the retained cells.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VoidRegions {
    /// Region of every cell, `u32::MAX` for retained cells.
    pub labels: Vec<u32>,
    /// Per region: true when it touches the grid border (it is outside, not a hole).
    pub reaches_border: Vec<bool>,
}

impl VoidRegions {
    /// Labels the void regions of `mask` by flood fill: `O(cells)`.
    pub fn of(grid: &Grid, mask: &BitSlice) -> Result<VoidRegions, Error> {
        check_len("mask", grid.len(), mask.len())?;
        let (nx, ny) = (grid.nx(), grid.ny());
        let mut labels = vec![NONE; grid.len()];
        let mut reaches_border = Vec::new();
        let mut stack = Vec::new();
        for start in mask.iter_zeros() {
            if labels[start] != NONE {
                continue;
            }
            let label = reaches_border.len() as u32;
            let mut border = false;
            labels[start] = label;
            stack.push(start);
            while let Some(c) = stack.pop() {
                let (i, j) = (c % nx, c / nx);
                border |= i == 0 || j == 0 || i + 1 == nx || j + 1 == ny;
                let mut visit = |n: usize| {
                    if !mask[n] && labels[n] == NONE {
                        labels[n] = label;
                        stack.push(n);
                    }
                };
                if i > 0 {
                    visit(c - 1);
                }
                if i + 1 < nx {
                    visit(c + 1);
                }
                if j > 0 {
                    visit(c - nx);
                }
                if j + 1 < ny {
                    visit(c + nx);
                }
            }
            reaches_border.push(border);
        }
        Ok(VoidRegions {
            labels,
            reaches_border,
        })
    }

    /// The hole holding void cell `cell`, `None` when `cell` is retained or outside.
    pub fn hole_of(&self, cell: usize) -> Option<u32> {
        let label = *self.labels.get(cell)?;
        (label != NONE && !self.reaches_border[label as usize]).then_some(label)
    }

    /// Retains every cell of the holes not in `keep` (hole labels); returns how many cells
    /// were filled.
    fn fill_except(&self, mask: &mut BitSlice, keep: &[u32]) -> usize {
        let mut kept = vec![false; self.reaches_border.len()];
        for &h in keep {
            kept[h as usize] = true;
        }
        let mut filled = 0;
        for (c, &label) in self.labels.iter().enumerate() {
            if label != NONE && !self.reaches_border[label as usize] && !kept[label as usize] {
                mask.set(c, true);
                filled += 1;
            }
        }
        filled
    }
}

/// Fills every hole of `mask` except those holding one of the void cells `keep`: the void
/// cells that are neither reachable from outside the grid (4-connected, through void cells;
/// the grid is not padded, so void cells on its border reach the outside) nor in the same
/// hole as a `keep` cell become retained. Returns how many cells were filled. Filling a hole
/// never joins two components: the retained cells around a 4-connected void region are
/// 8-connected.
pub fn fill_holes_except(grid: &Grid, mask: &mut BitSlice, keep: &[usize]) -> Result<usize, Error> {
    let regions = VoidRegions::of(grid, mask)?;
    let keep: Vec<u32> = keep.iter().filter_map(|&c| regions.hole_of(c)).collect();
    Ok(regions.fill_except(mask, &keep))
}

/// `[b0, b1]` of the retained cells of `mask` as the union of their closed squares, by
/// labelling: `b0` the 8-connected components, `b1` the void regions (4-connected) that do
/// not reach the grid border. `O(cells)`; the numbers a persistence diagram predicts at the
/// threshold that retained `mask`, computed without it.
pub fn cell_betti(grid: &Grid, mask: &BitSlice) -> Result<[usize; 2], Error> {
    let (_, components) = component_labels(grid, mask)?;
    let holes = VoidRegions::of(grid, mask)?
        .reaches_border
        .iter()
        .filter(|&&b| !b)
        .count();
    Ok([components, holes])
}

/// What [`keep_features`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KeepReport {
    /// Components present / kept.
    pub components: [usize; 2],
    /// Holes present after removing components / kept.
    pub holes: [usize; 2],
    /// Cells removed with the dropped components.
    pub cells_removed: usize,
    /// Cells added to fill the dropped holes.
    pub cells_filled: usize,
}

/// Keeps only chosen features of `mask`: the components holding the first `b0` cells of
/// `component_seeds`, and, of what is left, the holes holding the first `b1` distinct holes
/// among `hole_seeds`; the other components are removed and the other holes filled.
///
/// Seeds come ranked by the caller (most persistent first): a component's seed is one of its
/// retained cells (its birth cell), a hole's seed one of its void cells (its death cell).
/// Seeds that are not retained, or void cells outside every hole after the removal, are
/// skipped. `O(cells)`: components and holes are each labelled once.
pub fn keep_features(
    grid: &Grid,
    mask: &mut BitSlice,
    component_seeds: &[usize],
    hole_seeds: &[usize],
    b0: usize,
    b1: usize,
) -> Result<KeepReport, Error> {
    let (labels, count) = component_labels(grid, mask)?;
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
    let mut cells_removed = 0;
    for (c, &label) in labels.iter().enumerate() {
        if label != NONE && !kept[label as usize] {
            mask.set(c, false);
            cells_removed += 1;
        }
    }
    drop(labels);
    let regions = VoidRegions::of(grid, mask)?;
    let holes_present = regions.reaches_border.iter().filter(|&&b| !b).count();
    let mut keep: Vec<u32> = Vec::new();
    let mut chosen = vec![false; regions.reaches_border.len()];
    for &seed in hole_seeds {
        if keep.len() == b1 {
            break;
        }
        if let Some(h) = regions.hole_of(seed)
            && !std::mem::replace(&mut chosen[h as usize], true)
        {
            keep.push(h);
        }
    }
    let cells_filled = regions.fill_except(mask, &keep);
    Ok(KeepReport {
        components: [count, kept_count],
        holes: [holes_present, keep.len()],
        cells_removed,
        cells_filled,
    })
}

/// The component of every cell (8-connected, see the [module docs](self)): `u32::MAX` for
/// cells not retained, else components numbered from 0 in order of their first cell. Returns
/// the labels and the number of components.
pub fn component_labels(grid: &Grid, mask: &BitSlice) -> Result<(Vec<u32>, usize), Error> {
    check_len("mask", grid.len(), mask.len())?;
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut labels = vec![NONE; grid.len()];
    let mut count = 0u32;
    let mut stack = Vec::new();
    for start in mask.iter_ones() {
        if labels[start] != NONE {
            continue;
        }
        labels[start] = count;
        stack.push(start);
        while let Some(c) = stack.pop() {
            let (i, j) = (c % nx, c / nx);
            for dj in -1isize..=1 {
                for di in -1isize..=1 {
                    let (ii, jj) = (i as isize + di, j as isize + dj);
                    if ii < 0 || jj < 0 || ii as usize >= nx || jj as usize >= ny {
                        continue;
                    }
                    let n = jj as usize * nx + ii as usize;
                    if mask[n] && labels[n] == NONE {
                        labels[n] = count;
                        stack.push(n);
                    }
                }
            }
        }
        count += 1;
    }
    Ok((labels, count as usize))
}

/// The components of `mask` with fewer than `min_cells` cells, in order of their first cell.
pub fn find_small_components(
    grid: &Grid,
    mask: &BitSlice,
    min_cells: usize,
) -> Result<Vec<SmallComponent>, Error> {
    let (labels, count) = component_labels(grid, mask)?;
    let mut sizes = vec![0usize; count];
    for &l in labels.iter().filter(|&&l| l != NONE) {
        sizes[l as usize] += 1;
    }
    // Slot of each small component in the output, in label order (= order of first cell).
    let mut slot = vec![NONE; count];
    let mut out: Vec<SmallComponent> = Vec::new();
    for (l, &size) in sizes.iter().enumerate() {
        if size < min_cells {
            slot[l] = out.len() as u32;
            out.push(SmallComponent {
                cells: Vec::with_capacity(size),
            });
        }
    }
    for (cell, &l) in labels.iter().enumerate() {
        if l != NONE && slot[l as usize] != NONE {
            out[slot[l as usize] as usize].cells.push(cell);
        }
    }
    Ok(out)
}

/// Finds the defects of `mask` and resolves them as `options` say: first drops small
/// components, then fills pinch points (see [`PinchResolution::Fill`] for the rule) or marks
/// them for splitting. `fractions` (one per cell) choose the cell to fill.
///
/// Errors when `mask` or `fractions` does not have one entry per cell.
pub fn resolve_defects(
    grid: &Grid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    options: &DefectOptions,
) -> Result<Resolved, Error> {
    check_len("mask", grid.len(), mask.len())?;
    if let Some(f) = fractions {
        check_len("fractions", grid.len(), f.len())?;
    }
    let mut report = DefectReport {
        pinches_found: find_pinches(grid, mask)?,
        ..DefectReport::default()
    };
    let mut out = mask.to_bitvec();
    if options.min_component_cells > 1 {
        report.small_components_found =
            find_small_components(grid, mask, options.min_component_cells)?;
        for comp in &report.small_components_found {
            for &c in &comp.cells {
                out.set(c, false);
            }
            report.cells_dropped += comp.cells.len();
        }
        report.components_dropped = report.small_components_found.len();
    }
    let mut pinch_mode = PinchMode::Keep;
    match options.pinches {
        PinchResolution::Keep => report.pinches_kept = find_pinches(grid, &out)?,
        PinchResolution::Split => {
            report.pinches_split = find_pinches(grid, &out)?;
            pinch_mode = PinchMode::Split;
        }
        PinchResolution::Fill => {
            report.pinches_filled = fill_pinches(grid, &mut out, fractions)?;
        }
    }
    Ok(Resolved {
        mask: out,
        pinch_mode,
        report,
    })
}

fn fill_pinches(
    grid: &Grid,
    mask: &mut BitVec,
    fractions: Option<&[f64]>,
) -> Result<Vec<FilledCell>, Error> {
    let nx = grid.nx();
    let mut queue: VecDeque<(usize, usize)> = find_pinches(grid, mask)?
        .into_iter()
        .map(|p| p.node)
        .collect();
    let mut filled = Vec::new();
    while let Some((i, j)) = queue.pop_front() {
        let Some(p) = pinch_at(grid, mask, i, j) else {
            continue;
        };
        // The two open cells are the other diagonal.
        let open = if p.cells[0] == (j - 1) * nx + i - 1 {
            [(j - 1) * nx + i, j * nx + i - 1]
        } else {
            [(j - 1) * nx + i - 1, j * nx + i]
        };
        let cell = match fractions {
            Some(f) if f[open[1]] > f[open[0]] => open[1],
            _ => open[0],
        };
        mask.set(cell, true);
        filled.push(FilledCell { node: p.node, cell });
        let (ci, cj) = grid.cell_coords(cell);
        for (ni, nj) in [(ci, cj), (ci + 1, cj), (ci, cj + 1), (ci + 1, cj + 1)] {
            if pinch_at(grid, mask, ni, nj).is_some() {
                queue.push_back((ni, nj));
            }
        }
    }
    Ok(filled)
}

/// Resolves defects, extracts the mesh and, when `fractions` are given, attaches them as the
/// cell field `volume_fraction`.
pub fn build_mesh(
    grid: &Grid,
    mask: &BitSlice,
    fractions: Option<&[f64]>,
    options: &DefectOptions,
) -> Result<(QuadMesh, DefectReport), Error> {
    let resolved = resolve_defects(grid, mask, fractions, options)?;
    let mut mesh = resolved.extract(grid)?;
    if let Some(f) = fractions {
        mesh.add_cell_field("volume_fraction", f)?;
    }
    Ok((mesh, resolved.report))
}
