//! The three filtered complexes of a grid, emitted as `phom` boundary matrices.

use phom::BoundaryMatrix;
use rayon::prelude::*;

use crate::{Error, ErrorKind, Ordinals};

/// Which filtered complex to build from a grid.
///
/// `Note` and `T` are homotopy equivalent at every threshold to the union of the closed
/// retained squares (corner contact connects) and give identical diagrams; `V` does not let
/// corner contact connect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
#[non_exhaustive]
pub enum Construction {
    /// The note's dual complex (section 3, figure 1): a vertex per cell, an edge per pair of
    /// cells sharing a grid edge, and around each interior grid node a centre vertex valued
    /// by the *smallest* ordinal of its 4 cells, 4 centre–cell edges and 4 triangles
    /// (centre, a, b) for consecutive cells a, b. Grid-boundary nodes get nothing.
    #[default]
    Note,
    /// The cubical T-construction: squares are the cells; grid edges and grid nodes take the
    /// smallest ordinal of the squares they bound. Fewer cells, same diagram as `Note`.
    T,
    /// The V-construction: the note's complex with the centre valued by the *largest* ordinal
    /// of its 4 cells, so cells touching only at a corner are not connected (4-neighbourhood)
    /// and pinch points act as cuts.
    V,
}

impl Construction {
    /// Short name used in benchmark ids and snapshots.
    pub fn name(self) -> &'static str {
        match self {
            Construction::Note => "note",
            Construction::T => "tcubical",
            Construction::V => "vdual",
        }
    }

    /// Every construction.
    pub const ALL: [Construction; 3] = [Construction::Note, Construction::T, Construction::V];
}

/// A filtered complex of a grid: the boundary matrix in filtration order (values are
/// ordinals) and, for each column, the *entering cell*, the grid cell whose ordinal the
/// simplex takes.
///
/// # Order
/// Simplices are sorted by (ordinal, dimension, canonical index), so faces always precede
/// cofaces; the canonical index numbers cell vertices by cell index before centre vertices,
/// then edges (horizontal, vertical, centre), then triangles (or, for `T`, grid nodes, edges,
/// squares), each row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Filtration {
    construction: Construction,
    matrix: BoundaryMatrix,
    cells: Vec<u32>,
}

impl Filtration {
    /// Builds the complex `c` of an ordered grid.
    ///
    /// Errors only when the complex would exceed `u32` indices.
    pub fn new(ord: &Ordinals, c: Construction) -> Result<Filtration, Error> {
        match c {
            Construction::Note => emit(ord, c, &Dual { ord, v: false }),
            Construction::V => emit(ord, c, &Dual { ord, v: true }),
            Construction::T => emit(ord, c, &Cubical { ord }),
        }
    }

    /// Which construction this is.
    pub fn construction(&self) -> Construction {
        self.construction
    }

    /// The boundary matrix; filtration values are ordinals (1 = highest fraction).
    pub fn matrix(&self) -> &BoundaryMatrix {
        &self.matrix
    }

    /// The grid cell (linear index) whose ordinal column `k` takes.
    pub fn entering_cell(&self, k: usize) -> u32 {
        self.cells[k]
    }

    /// Entering cells of all columns.
    pub fn entering_cells(&self) -> &[u32] {
        &self.cells
    }
}

/// A complex described by canonical simplex ids.
trait Simplices {
    fn count(&self) -> usize;
    /// (ordinal, dimension, entering cell) of simplex `id`.
    fn key(&self, id: usize) -> (u32, u8, u32);
    /// Writes the faces of `id` (canonical ids) and returns how many.
    fn faces(&self, id: usize, out: &mut [u32; 4]) -> usize;
    /// Number of faces of a simplex (or cube) of dimension `dim`.
    fn face_count(&self, dim: u8) -> usize;
}

/// The later of two cells in the total order (ordinal, index).
#[inline]
fn later(ord: &[u32], a: u32, b: u32) -> u32 {
    if (ord[a as usize], a) > (ord[b as usize], b) {
        a
    } else {
        b
    }
}

#[inline]
fn earlier(ord: &[u32], a: u32, b: u32) -> u32 {
    if (ord[a as usize], a) < (ord[b as usize], b) {
        a
    } else {
        b
    }
}

struct Dual<'a> {
    ord: &'a Ordinals,
    /// V-construction: the centre takes the largest ordinal.
    v: bool,
}

impl Dual<'_> {
    fn sizes(&self) -> [usize; 7] {
        let (nx, ny) = (self.ord.nx(), self.ord.ny());
        let n = nx * ny;
        let ni = (nx - 1) * (ny - 1);
        let nh = (nx - 1) * ny;
        let nv = nx * (ny - 1);
        // starts of: centres, h-edges, v-edges, centre edges, triangles, end
        let c = n;
        let h = c + ni;
        let v = h + nh;
        let ce = v + nv;
        let t = ce + 4 * ni;
        let end = t + 4 * ni;
        [n, c, h, v, ce, t, end]
    }

    /// The 4 cells around centre `k`, counter-clockwise from the south-west.
    #[inline]
    fn around(&self, k: usize) -> [u32; 4] {
        let nx = self.ord.nx();
        let (a, b) = (k % (nx - 1) + 1, k / (nx - 1) + 1);
        let sw = ((b - 1) * nx + a - 1) as u32;
        let se = sw + 1;
        let ne = se + nx as u32;
        let nw = sw + nx as u32;
        [sw, se, ne, nw]
    }

    /// The cell that gives centre `k` its value.
    #[inline]
    fn centre_cell(&self, k: usize) -> u32 {
        let o = self.ord.ordinals();
        let [a, b, c, d] = self.around(k);
        if self.v {
            later(o, later(o, a, b), later(o, c, d))
        } else {
            earlier(o, earlier(o, a, b), earlier(o, c, d))
        }
    }
}

impl Simplices for Dual<'_> {
    fn face_count(&self, dim: u8) -> usize {
        [0, 2, 3][dim as usize]
    }

    fn count(&self) -> usize {
        self.sizes()[6]
    }

    fn key(&self, id: usize) -> (u32, u8, u32) {
        let [_, c, h, v, ce, t, _] = self.sizes();
        let o = self.ord.ordinals();
        let nx = self.ord.nx();
        let cell_key = |dim: u8, cell: u32| (o[cell as usize], dim, cell);
        if id < c {
            cell_key(0, id as u32)
        } else if id < h {
            cell_key(0, self.centre_cell(id - c))
        } else if id < v {
            let e = id - h;
            let (i, j) = (e % (nx - 1), e / (nx - 1));
            let a = (j * nx + i) as u32;
            cell_key(1, later(o, a, a + 1))
        } else if id < ce {
            let a = (id - v) as u32;
            cell_key(1, later(o, a, a + nx as u32))
        } else if id < t {
            let (k, q) = ((id - ce) / 4, (id - ce) % 4);
            let cell = self.around(k)[q];
            let cc = self.centre_cell(k);
            cell_key(1, if self.v { cc } else { later(o, cell, cc) })
        } else {
            let (k, q) = ((id - t) / 4, (id - t) % 4);
            let r = self.around(k);
            let cc = self.centre_cell(k);
            let m = later(o, r[q], r[(q + 1) % 4]);
            cell_key(2, if self.v { cc } else { later(o, m, cc) })
        }
    }

    fn faces(&self, id: usize, out: &mut [u32; 4]) -> usize {
        let [_, c, h, v, ce, t, _] = self.sizes();
        let nx = self.ord.nx();
        if id < h {
            0
        } else if id < v {
            let e = id - h;
            let (i, j) = (e % (nx - 1), e / (nx - 1));
            let a = (j * nx + i) as u32;
            *out = [a, a + 1, 0, 0];
            2
        } else if id < ce {
            let a = (id - v) as u32;
            *out = [a, a + nx as u32, 0, 0];
            2
        } else if id < t {
            let (k, q) = ((id - ce) / 4, (id - ce) % 4);
            *out = [(c + k) as u32, self.around(k)[q], 0, 0];
            2
        } else {
            let (k, q) = ((id - t) / 4, (id - t) % 4);
            let (a, b) = (k % (nx - 1) + 1, k / (nx - 1) + 1);
            // Cell-cell edges around node (a, b), from cell q to cell q + 1.
            let hid = |i: usize, j: usize| (h + j * (nx - 1) + i) as u32;
            let vid = |i: usize, j: usize| (v + j * nx + i) as u32;
            let between = [
                hid(a - 1, b - 1), // sw - se
                vid(a, b - 1),     // se - ne
                hid(a - 1, b),     // ne - nw
                vid(a - 1, b - 1), // nw - sw
            ];
            let cedge = |q: usize| (ce + 4 * k + q) as u32;
            *out = [cedge(q), cedge((q + 1) % 4), between[q], 0];
            3
        }
    }
}

struct Cubical<'a> {
    ord: &'a Ordinals,
}

impl Cubical<'_> {
    fn sizes(&self) -> [usize; 4] {
        let (nx, ny) = (self.ord.nx(), self.ord.ny());
        let nodes = (nx + 1) * (ny + 1);
        let h = nodes; // horizontal grid edges: nx * (ny + 1)
        let v = h + nx * (ny + 1); // vertical grid edges: (nx + 1) * ny
        let s = v + (nx + 1) * ny;
        [h, v, s, s + nx * ny]
    }

    /// The earliest of the cells `(i, j)` in the given ranges (inclusive, clipped to the grid).
    #[inline]
    fn earliest(&self, i0: isize, i1: isize, j0: isize, j1: isize) -> u32 {
        let (nx, ny) = (self.ord.nx() as isize, self.ord.ny() as isize);
        let o = self.ord.ordinals();
        let mut best = u32::MAX;
        for j in j0.max(0)..=j1.min(ny - 1) {
            for i in i0.max(0)..=i1.min(nx - 1) {
                let c = (j * nx + i) as u32;
                best = if best == u32::MAX {
                    c
                } else {
                    earlier(o, best, c)
                };
            }
        }
        best
    }
}

impl Simplices for Cubical<'_> {
    fn face_count(&self, dim: u8) -> usize {
        [0, 2, 4][dim as usize]
    }

    fn count(&self) -> usize {
        self.sizes()[3]
    }

    fn key(&self, id: usize) -> (u32, u8, u32) {
        let [h, v, s, _] = self.sizes();
        let nx = self.ord.nx();
        let o = self.ord.ordinals();
        let (dim, cell) = if id < h {
            let (a, b) = ((id % (nx + 1)) as isize, (id / (nx + 1)) as isize);
            (0, self.earliest(a - 1, a, b - 1, b))
        } else if id < v {
            let e = id - h;
            let (a, b) = ((e % nx) as isize, (e / nx) as isize);
            (1, self.earliest(a, a, b - 1, b))
        } else if id < s {
            let e = id - v;
            let (a, b) = ((e % (nx + 1)) as isize, (e / (nx + 1)) as isize);
            (1, self.earliest(a - 1, a, b, b))
        } else {
            (2, (id - s) as u32)
        };
        (o[cell as usize], dim, cell)
    }

    fn faces(&self, id: usize, out: &mut [u32; 4]) -> usize {
        let [h, v, s, _] = self.sizes();
        let nx = self.ord.nx();
        let node = |a: usize, b: usize| (b * (nx + 1) + a) as u32;
        if id < h {
            0
        } else if id < v {
            let e = id - h;
            let (a, b) = (e % nx, e / nx);
            *out = [node(a, b), node(a + 1, b), 0, 0];
            2
        } else if id < s {
            let e = id - v;
            let (a, b) = (e % (nx + 1), e / (nx + 1));
            *out = [node(a, b), node(a, b + 1), 0, 0];
            2
        } else {
            let c = id - s;
            let (i, j) = (c % nx, c / nx);
            let hid = |a: usize, b: usize| (h + b * nx + a) as u32;
            let vid = |a: usize, b: usize| (v + b * (nx + 1) + a) as u32;
            *out = [hid(i, j), hid(i, j + 1), vid(i, j), vid(i + 1, j)];
            4
        }
    }
}

/// Sorts the simplices by (ordinal, dimension, id) with one counting sort and emits the
/// boundary matrix in that order. Keys and columns are computed in parallel; the result does
/// not depend on the thread count.
fn emit(ord: &Ordinals, c: Construction, s: &(impl Simplices + Sync)) -> Result<Filtration, Error> {
    let n = s.count();
    if n > phom::matrix::MAX_COLUMNS {
        return Err(ErrorKind::TooLarge {
            len: n,
            limit: phom::matrix::MAX_COLUMNS,
        }
        .into());
    }
    let levels = ord.levels().len();
    // (bucket = 3 (ordinal - 1) + dim, entering cell) per canonical id.
    let keys: Vec<(u32, u32)> = (0..n)
        .into_par_iter()
        .map(|id| {
            let (o, d, cell) = s.key(id);
            ((o - 1) * 3 + d as u32, cell)
        })
        .collect();
    let mut start = vec![0u32; 3 * levels + 1];
    for &(b, _) in &keys {
        start[b as usize + 1] += 1;
    }
    for b in 1..start.len() {
        start[b] += start[b - 1];
    }
    let mut pos = vec![0u32; n];
    let mut inv = vec![0u32; n];
    for (id, &(b, _)) in keys.iter().enumerate() {
        let p = &mut start[b as usize];
        pos[id] = *p;
        inv[*p as usize] = id as u32;
        *p += 1;
    }
    drop(start);
    let dims: Vec<u8> = inv
        .par_iter()
        .map(|&id| (keys[id as usize].0 % 3) as u8)
        .collect();
    let values: Vec<f64> = inv
        .par_iter()
        .map(|&id| (keys[id as usize].0 / 3 + 1) as f64)
        .collect();
    let cells: Vec<u32> = inv.par_iter().map(|&id| keys[id as usize].1).collect();
    drop(keys);
    let rows: Vec<u32> = inv
        .par_iter()
        .flat_map_iter(|&id| {
            let mut f = [0u32; 4];
            let k = s.faces(id as usize, &mut f);
            let faces = &mut f[..k];
            for x in faces.iter_mut() {
                *x = pos[*x as usize];
            }
            faces.sort_unstable();
            f.into_iter().take(k)
        })
        .collect();
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0usize);
    let mut total = 0usize;
    for &d in &dims {
        total += s.face_count(d);
        offsets.push(total);
    }
    drop(pos);
    drop(inv);
    let matrix = BoundaryMatrix::new(dims, offsets, rows, values)?;
    Ok(Filtration {
        construction: c,
        matrix,
        cells,
    })
}
