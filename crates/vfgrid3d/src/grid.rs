//! The background grid: an axis-aligned box split into `nx × ny × nz` equal cells.

use glam::DVec3;
use winding3d::{BBox3, Lattice};

use crate::{Error, ErrorKind};

/// Cells at most this many (2^32) in one grid.
pub const MAX_CELLS: u128 = 1 << 32;

/// An axis-aligned regular grid of `nx × ny × nz` cells of size `hx × hy × hz` (anisotropic
/// allowed).
///
/// # Conventions
/// - Cell `(i, j, k)` is the `i`-th from `xmin`, `j`-th from `ymin`, `k`-th from `zmin` (z
///   up); its linear index is `(k·ny + j)·nx + i`, the layout of a C-order numpy array of
///   shape `(nz, ny, nx)` whose first layer is the bottom one.
/// - Cell `(i, j, k)` covers the closed box from node `(i, j, k)` to node `(i+1, j+1, k+1)`;
///   nodes are computed from the origin each time, never accumulated.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Grid3 {
    origin: DVec3,
    cell: DVec3,
    n: [usize; 3],
}

fn check_box(bbox: &BBox3) -> Result<(), Error> {
    let s = bbox.size();
    if !(bbox.min.is_finite() && bbox.max.is_finite() && s.x > 0.0 && s.y > 0.0 && s.z > 0.0) {
        return Err(Error::new(ErrorKind::BadBox { bbox: *bbox }));
    }
    Ok(())
}

fn check_counts(n: [usize; 3]) -> Result<(), Error> {
    if n.contains(&0) {
        return Err(Error::new(ErrorKind::EmptyGrid {
            nx: n[0],
            ny: n[1],
            nz: n[2],
        }));
    }
    let cells = n.iter().map(|&v| v as u128).product::<u128>();
    if cells > MAX_CELLS {
        return Err(Error::new(ErrorKind::TooManyCells {
            cells,
            limit: MAX_CELLS,
        }));
    }
    Ok(())
}

impl Grid3 {
    /// `nx × ny × nz` cells exactly covering `bbox`.
    pub fn new(bbox: BBox3, nx: usize, ny: usize, nz: usize) -> Result<Grid3, Error> {
        check_box(&bbox)?;
        check_counts([nx, ny, nz])?;
        let s = bbox.size();
        Grid3::from_origin(
            bbox.min,
            DVec3::new(s.x / nx as f64, s.y / ny as f64, s.z / nz as f64),
            [nx, ny, nz],
        )
    }

    /// A grid of cells of size `cell` whose lowest corner is `origin`.
    pub fn from_origin(origin: DVec3, cell: DVec3, n: [usize; 3]) -> Result<Grid3, Error> {
        if !origin.is_finite() || !cell.is_finite() || cell.min_element() <= 0.0 {
            return Err(Error::new(ErrorKind::BadCellSize { cell }));
        }
        check_counts(n)?;
        Ok(Grid3 { origin, cell, n })
    }

    /// Cells of size `cell` covering `bbox`: `nx = ceil(width / hx)` (at least one), and
    /// likewise in y and z; the lowest corner stays at `bbox.min`.
    ///
    /// # Tolerance
    /// A count within `1e-9` (relative) of an integer is rounded to it.
    pub fn from_cell_size(bbox: BBox3, cell: DVec3) -> Result<Grid3, Error> {
        check_box(&bbox)?;
        if !cell.is_finite() || cell.min_element() <= 0.0 {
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
                    limit: MAX_CELLS,
                }));
            }
            Ok((n as usize).max(1))
        };
        let s = bbox.size();
        Grid3::from_origin(
            bbox.min,
            cell,
            [
                count(s.x, cell.x)?,
                count(s.y, cell.y)?,
                count(s.z, cell.z)?,
            ],
        )
    }

    /// The same grid moved by `offset`.
    pub fn shifted(self, offset: DVec3) -> Grid3 {
        Grid3 {
            origin: self.origin + offset,
            ..self
        }
    }

    /// The grid refined by an integer factor along each axis.
    pub fn refined(self, factor: usize) -> Result<Grid3, Error> {
        let f = factor.max(1);
        Grid3::from_origin(self.origin, self.cell / f as f64, self.n.map(|v| v * f))
    }

    /// Cells along x.
    pub fn nx(&self) -> usize {
        self.n[0]
    }

    /// Cells along y.
    pub fn ny(&self) -> usize {
        self.n[1]
    }

    /// Cells along z.
    pub fn nz(&self) -> usize {
        self.n[2]
    }

    /// `[nx, ny, nz]`.
    pub fn counts(&self) -> [usize; 3] {
        self.n
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Never true: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Cell size `(hx, hy, hz)`.
    pub fn cell_size(&self) -> DVec3 {
        self.cell
    }

    /// Volume of one cell.
    pub fn cell_volume(&self) -> f64 {
        self.cell.x * self.cell.y * self.cell.z
    }

    /// The lowest corner.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// The box the grid covers.
    pub fn bbox(&self) -> BBox3 {
        BBox3::new(self.origin, self.node(self.n[0], self.n[1], self.n[2]))
    }

    /// Node `(i, j, k)`.
    pub fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + DVec3::new(i as f64, j as f64, k as f64) * self.cell
    }

    /// The coordinate of grid plane `i` along `axis` (0 = x, 1 = y, 2 = z).
    pub fn line(&self, axis: usize, i: usize) -> f64 {
        self.origin[axis] + i as f64 * self.cell[axis]
    }

    /// Linear index `(k·ny + j)·nx + i`.
    pub fn cell_index(&self, i: usize, j: usize, k: usize) -> usize {
        debug_assert!(i < self.n[0] && j < self.n[1] && k < self.n[2]);
        (k * self.n[1] + j) * self.n[0] + i
    }

    /// `(i, j, k)` of a linear index.
    pub fn cell_coords(&self, index: usize) -> (usize, usize, usize) {
        let (nx, ny) = (self.n[0], self.n[1]);
        (index % nx, (index / nx) % ny, index / (nx * ny))
    }

    /// The closed box of cell `(i, j, k)`.
    pub fn cell_bbox(&self, i: usize, j: usize, k: usize) -> BBox3 {
        BBox3::new(self.node(i, j, k), self.node(i + 1, j + 1, k + 1))
    }

    /// Centre of cell `(i, j, k)`.
    pub fn cell_center(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * self.cell
    }

    /// The lattice of cell centres (for `Soup::winding_numbers_on_lattice`).
    pub fn centers(&self) -> Lattice {
        Lattice {
            origin: self.origin + 0.5 * self.cell,
            step: self.cell,
            n: self.n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(x: f64, y: f64, z: f64) -> BBox3 {
        BBox3::new(DVec3::ZERO, DVec3::new(x, y, z))
    }

    #[test]
    fn indices_are_x_fastest_from_the_bottom() {
        let g = Grid3::new(unit(3.0, 2.0, 4.0), 3, 2, 4).unwrap();
        assert_eq!(g.cell_index(2, 1, 3), (3 * 2 + 1) * 3 + 2);
        assert_eq!(g.cell_coords(23), (2, 1, 3));
        assert_eq!(
            g.cell_bbox(2, 1, 3),
            BBox3::new(DVec3::new(2.0, 1.0, 3.0), DVec3::new(3.0, 2.0, 4.0))
        );
        assert_eq!(g.centers().point(2, 1, 3), g.cell_center(2, 1, 3));
    }

    #[test]
    fn sizes_counts_and_errors() {
        let g = Grid3::from_cell_size(unit(10.0, 1.0, 0.9), DVec3::new(0.1, 0.3, 0.3)).unwrap();
        assert_eq!(g.counts(), [100, 4, 3]);
        assert!(Grid3::new(unit(1.0, 1.0, 0.0), 2, 2, 2).is_err());
        assert!(Grid3::new(unit(1.0, 1.0, 1.0), 2, 0, 2).is_err());
        assert!(Grid3::new(unit(1.0, 1.0, 1.0), 1 << 20, 1 << 20, 2).is_err());
        assert!(Grid3::from_cell_size(unit(1.0, 1.0, 1.0), DVec3::new(0.1, -1.0, 0.1)).is_err());
        let s = Grid3::new(unit(2.0, 2.0, 2.0), 2, 2, 2)
            .unwrap()
            .shifted(DVec3::splat(0.25));
        assert_eq!(s.node(0, 0, 0), DVec3::splat(0.25));
    }
}
