//! The background grid: an axis-aligned box split into `nx × ny` equal cells.

use glam::DVec2;
use winding::BBox;

use crate::{Error, ErrorKind};

/// An axis-aligned regular grid of `nx × ny` cells of size `hx × hy` (anisotropic allowed).
///
/// # Conventions
/// - Cell `(i, j)` is the `i`-th column from `xmin` and the `j`-th row from `ymin` (y up).
///   Its linear index is `j * nx + i` (row-major, rows from the bottom), the layout of a
///   numpy array of shape `(ny, nx)` whose row 0 is the bottom row.
/// - Cell `(i, j)` covers the closed box `[xmin + i·hx, xmin + (i+1)·hx] × [ymin + j·hy,
///   ymin + (j+1)·hy]`; corners are computed from the origin each time, never accumulated,
///   so no drift builds up across a large grid.
/// - Grid nodes are `(i, j)` with `0 <= i <= nx`, `0 <= j <= ny`, index `j * (nx + 1) + i`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Grid {
    origin: DVec2,
    cell: DVec2,
    nx: usize,
    ny: usize,
}

impl Grid {
    /// `nx × ny` cells exactly covering `bbox`.
    ///
    /// Errors when a count is zero, the box is not finite, or it has no area.
    pub fn new(bbox: BBox, nx: usize, ny: usize) -> Result<Grid, Error> {
        check_box(&bbox)?;
        if nx == 0 || ny == 0 {
            return Err(Error::new(ErrorKind::EmptyGrid { nx, ny }));
        }
        let size = bbox.size();
        Grid::from_origin(
            bbox.min,
            DVec2::new(size.x / nx as f64, size.y / ny as f64),
            nx,
            ny,
        )
    }

    /// A grid of cells of size `cell` whose lower-left corner is `origin`.
    pub fn from_origin(origin: DVec2, cell: DVec2, nx: usize, ny: usize) -> Result<Grid, Error> {
        if !origin.is_finite() || !cell.is_finite() || cell.x <= 0.0 || cell.y <= 0.0 {
            return Err(Error::new(ErrorKind::BadCellSize { cell }));
        }
        if nx == 0 || ny == 0 {
            return Err(Error::new(ErrorKind::EmptyGrid { nx, ny }));
        }
        Ok(Grid {
            origin,
            cell,
            nx,
            ny,
        })
    }

    /// Cells of size `cell` (`hx`, `hy`) covering `bbox`: `nx = ceil(width / hx)` (at least one)
    /// and likewise `ny`. The lower-left corner stays at `bbox.min`; the grid extends past
    /// `bbox.max` by less than one cell where the size does not divide the extent.
    ///
    /// # Tolerance
    /// A count within `1e-9` (relative) of an integer is rounded to it, so that a width of 10
    /// with `hx = 0.1` gives 100 cells, not 101.
    pub fn from_cell_size(bbox: BBox, cell: DVec2) -> Result<Grid, Error> {
        check_box(&bbox)?;
        if !cell.is_finite() || cell.x <= 0.0 || cell.y <= 0.0 {
            return Err(Error::new(ErrorKind::BadCellSize { cell }));
        }
        let count = |extent: f64, h: f64| -> Result<usize, Error> {
            let exact = extent / h;
            let rounded = exact.round();
            let n = if (exact - rounded).abs() <= 1e-9 * rounded.max(1.0) {
                rounded
            } else {
                exact.ceil()
            };
            if n > (u32::MAX as f64) {
                return Err(Error::new(ErrorKind::TooManyCells {
                    cells: n as u128,
                    limit: u32::MAX as u128,
                }));
            }
            Ok((n as usize).max(1))
        };
        let size = bbox.size();
        Grid::from_origin(
            bbox.min,
            cell,
            count(size.x, cell.x)?,
            count(size.y, cell.y)?,
        )
    }

    /// The same grid moved by `offset` (the refinement studies shift grids against the
    /// geometry). Counts and cell size do not change.
    pub fn shifted(self, offset: DVec2) -> Grid {
        Grid {
            origin: self.origin + offset,
            ..self
        }
    }

    /// The grid refined by an integer factor in each axis.
    pub fn refined(self, factor: usize) -> Result<Grid, Error> {
        let f = factor.max(1);
        Grid::from_origin(self.origin, self.cell / f as f64, self.nx * f, self.ny * f)
    }

    /// Number of cell columns.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Number of cell rows.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Number of cells, `nx * ny`.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Never true: a grid has at least one cell. Present for API symmetry with `len`.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Cell size `(hx, hy)`.
    pub fn cell_size(&self) -> DVec2 {
        self.cell
    }

    /// Area of one cell, `hx * hy`.
    pub fn cell_area(&self) -> f64 {
        self.cell.x * self.cell.y
    }

    /// Lower-left corner of the grid.
    pub fn origin(&self) -> DVec2 {
        self.origin
    }

    /// The box the grid covers.
    pub fn bbox(&self) -> BBox {
        BBox::new(self.origin, self.node(self.nx, self.ny))
    }

    /// Position of grid node `(i, j)`, `0 <= i <= nx`, `0 <= j <= ny`.
    pub fn node(&self, i: usize, j: usize) -> DVec2 {
        self.origin + DVec2::new(i as f64 * self.cell.x, j as f64 * self.cell.y)
    }

    /// x of the vertical grid line `i`.
    pub fn x_line(&self, i: usize) -> f64 {
        self.origin.x + i as f64 * self.cell.x
    }

    /// y of the horizontal grid line `j`.
    pub fn y_line(&self, j: usize) -> f64 {
        self.origin.y + j as f64 * self.cell.y
    }

    /// Linear index `j * nx + i` of cell `(i, j)`.
    pub fn cell_index(&self, i: usize, j: usize) -> usize {
        debug_assert!(i < self.nx && j < self.ny);
        j * self.nx + i
    }

    /// `(i, j)` of the cell with linear index `index`.
    pub fn cell_coords(&self, index: usize) -> (usize, usize) {
        (index % self.nx, index / self.nx)
    }

    /// The closed box of cell `(i, j)`.
    pub fn cell_bbox(&self, i: usize, j: usize) -> BBox {
        BBox::new(self.node(i, j), self.node(i + 1, j + 1))
    }

    /// Centre of cell `(i, j)`.
    pub fn cell_center(&self, i: usize, j: usize) -> DVec2 {
        self.origin
            + DVec2::new(
                (i as f64 + 0.5) * self.cell.x,
                (j as f64 + 0.5) * self.cell.y,
            )
    }
}

fn check_box(bbox: &BBox) -> Result<(), Error> {
    let size = bbox.size();
    if !(bbox.min.is_finite() && bbox.max.is_finite() && size.x > 0.0 && size.y > 0.0) {
        return Err(Error::new(ErrorKind::BadBox { bbox: *bbox }));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box(w: f64, h: f64) -> BBox {
        BBox::new(DVec2::ZERO, DVec2::new(w, h))
    }

    #[test]
    fn indices_are_row_major_from_the_bottom() {
        let g = Grid::new(unit_box(3.0, 2.0), 3, 2).unwrap();
        assert_eq!(g.cell_index(2, 1), 5);
        assert_eq!(g.cell_coords(5), (2, 1));
        assert_eq!(
            g.cell_bbox(2, 1),
            BBox::new(DVec2::new(2.0, 1.0), DVec2::new(3.0, 2.0))
        );
    }

    #[test]
    fn cell_size_that_divides_the_extent_gives_exact_counts() {
        let g = Grid::from_cell_size(unit_box(10.0, 1.0), DVec2::new(0.1, 0.3)).unwrap();
        assert_eq!((g.nx(), g.ny()), (100, 4));
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        assert!(Grid::new(unit_box(1.0, 0.0), 2, 2).is_err());
        assert!(Grid::new(unit_box(1.0, 1.0), 0, 2).is_err());
        assert!(Grid::from_cell_size(unit_box(1.0, 1.0), DVec2::new(0.0, 1.0)).is_err());
        let nan = BBox::new(DVec2::new(f64::NAN, 0.0), DVec2::ONE);
        assert!(Grid::new(nan, 1, 1).is_err());
    }

    #[test]
    fn shift_moves_the_origin_only() {
        let g = Grid::new(unit_box(2.0, 2.0), 2, 2)
            .unwrap()
            .shifted(DVec2::new(0.25, 0.0));
        assert_eq!(g.node(0, 0), DVec2::new(0.25, 0.0));
        assert_eq!(g.cell_size(), DVec2::ONE);
    }
}
