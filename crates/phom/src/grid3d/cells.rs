//! The implicit cubical complex of a voxel array (T-construction): cells named by a base
//! vertex and a type, their filtration keys computed from the voxel ranks on demand.
//!
//! # Frame and cells
//! Arrays are *framed*: one layer of sentinel voxels around the `nx × ny × nz` array, so the
//! framed index of voxel `(i, j, k)` is `((k + 1) * (ny + 2) + j + 1) * (nx + 2) + i + 1`. The
//! grid vertex `(a, b, c)` (`0 <= a <= nx`, …) is named by the framed index of voxel
//! `(a, b, c)`, whose lower corner it is. A cell is `(p, t)`: base vertex `p` and type
//! `t ⊆ {x = 1, y = 2, z = 4}`, spanning `[a, a + t_x] × [b, b + t_y] × [c, c + t_z]`; its
//! dimension is the number of bits of `t`. Its *incident voxels* are `p − δ` for every
//! `δ ⊆ !t` (up to `2^(3 − dim)` of them; sentinels stand for voxels outside the array).
//!
//! # Keys
//! A cell enters with its earliest incident voxel `x = p − δ` (smallest rank; the rank is
//! the position in the order of voxels by `(value, index)`). Its key is the `u64`
//!
//! ```text
//! rank(x) << (5 + PB) | code(δ, t) << PB | p
//! ```
//!
//! where `code` numbers the 27 cells of a closed cube `0..27` in the order (dimension, `δ`,
//! `t`) and `PB` is the number of bits of a framed index. Keys sort as (entering voxel,
//! dimension, canonical index): the base vertices of the cells of one voxel are `x + δ`, and
//! `δ` read as `4 dz + 2 dy + dx` orders them as the row-major vertex index does. `p`, in
//! the low bits, is a function of the rest and changes no comparison; it lets a key be
//! decoded without a lookup. Faces come before cofaces: a face's incident voxels include its
//! coface's, so it enters no later, and with a smaller dimension.

use std::sync::atomic::AtomicU32;

use super::local::{self, CELLS, CODE};

/// No cell (outside the array).
pub(crate) const NONE: u64 = u64::MAX;
/// Rank of a sentinel voxel: never retained.
pub(crate) const SENTINEL: u32 = u32::MAX;
/// Owner of a face that no column has as its pivot (yet).
pub(crate) const FREE: u32 = u32::MAX;
/// Largest slot of a stored column.
pub(crate) const MAX_SLOT: u32 = u32::MAX - 1;

/// Strides of the framed array.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub nx: usize,
    pub ny: usize,
    pub nz: usize,
    /// `nx + 2`.
    pub w: usize,
    /// `(nx + 2) * (ny + 2)`.
    pub plane: usize,
    /// `offs[δ]`: framed offset of the axis bits `δ` (bit 0: x, 1: y, 2: z).
    pub offs: [usize; 8],
}

impl Frame {
    pub fn new(nx: usize, ny: usize, nz: usize) -> Frame {
        let w = nx + 2;
        let plane = w * (ny + 2);
        let mut offs = [0usize; 8];
        for (d, o) in offs.iter_mut().enumerate() {
            *o = (d & 1) + (d >> 1 & 1) * w + (d >> 2 & 1) * plane;
        }
        Frame {
            nx,
            ny,
            nz,
            w,
            plane,
            offs,
        }
    }

    /// Length of a framed array.
    pub fn len(&self) -> usize {
        self.plane * (self.nz + 2)
    }

    /// Framed index of voxel `c` (unframed, `(k * ny + j) * nx + i`).
    #[inline]
    pub fn framed(&self, c: usize) -> usize {
        let (i, r) = (c % self.nx, c / self.nx);
        let (j, k) = (r % self.ny, r / self.ny);
        (k + 1) * self.plane + (j + 1) * self.w + i + 1
    }

    /// Unframed index of framed voxel `p` (not a sentinel).
    #[inline]
    pub fn unframed(&self, p: usize) -> u32 {
        let (i, r) = (p % self.w, p / self.w);
        let (j, k) = (r % (self.ny + 2), r / (self.ny + 2));
        (((k - 1) * self.ny + j - 1) * self.nx + i - 1) as u32
    }

    /// Framed offset of a step of `d ∈ {-1, 0, 1}³`.
    #[inline]
    pub fn step(&self, dx: isize, dy: isize, dz: isize) -> isize {
        dx + dy * self.w as isize + dz * self.plane as isize
    }

    /// Bits of a framed index (of the vertex grid, which is inside the framed array).
    pub fn position_bits(&self) -> u32 {
        usize::BITS - self.len().leading_zeros()
    }
}

/// Key of the cell of base `p` and type `t` entering with the voxel of rank `r` at
/// `p − offs[δ]`, with `pb` position bits.
#[inline]
pub(crate) fn key_of(pb: u32, r: u32, d: u32, t: u32, p: usize) -> u64 {
    (r as u64) << (5 + pb) | (CODE[(d * 8 + t) as usize] as u64) << pb | p as u64
}

/// Index of face type `s` (3, 5 or 6) among the three faces based at a vertex.
#[inline]
fn face_slot(s: u32) -> usize {
    (s as usize - 2) >> 1 // 3 -> 0, 5 -> 1, 6 -> 2
}

/// Per framed voxel: its rank, the mask of its neighbours that entered before it (27 bits,
/// see [`local`]), and the owners of the three faces based at its lower corner (types xy,
/// xz, yz): [`FREE`] or the slot of the stored reduced column whose pivot it is. One record,
/// so that the pivot checks of the reduction find together what they need.
pub(crate) struct Vox {
    pub rank: u32,
    pub earlier: u32,
    pub owner: [AtomicU32; 3],
}

impl Vox {
    pub fn new(rank: u32, earlier: u32) -> Vox {
        Vox {
            rank,
            earlier,
            owner: [FREE; 3].map(AtomicU32::new),
        }
    }
}

/// The complex over the framed records.
pub(crate) struct Cubes<'a> {
    pub f: Frame,
    pub vox: &'a [Vox],
    /// Bits of the position field of a key.
    pb: u32,
}

impl<'a> Cubes<'a> {
    pub fn new(f: Frame, vox: &'a [Vox]) -> Cubes<'a> {
        Cubes {
            f,
            vox,
            pb: f.position_bits(),
        }
    }

    /// Position of a key (its base vertex).
    #[inline]
    pub fn position(&self, key: u64) -> usize {
        (key & ((1 << self.pb) - 1)) as usize
    }

    /// True when keys of an array of `n` voxels in frame `f` fit in 64 bits.
    pub fn fits(f: &Frame, n: usize) -> bool {
        let rb = usize::BITS - n.saturating_sub(1).leading_zeros();
        rb + 5 + f.position_bits() <= 64
    }

    #[inline]
    pub fn rank(&self, v: usize) -> u32 {
        self.vox[v].rank
    }

    /// Key of the cell of base `p` and type `t` entering with the voxel of rank `r` at
    /// `p − offs[δ]`.
    #[inline]
    pub fn make_key(&self, r: u32, d: u32, t: u32, p: usize) -> u64 {
        key_of(self.pb, r, d, t, p)
    }

    /// Key of cell `(p, t)`, `NONE` when it lies outside the array: the definition
    /// [`Cubes::cofaces`] computes faster (and is tested against).
    #[cfg(test)]
    pub fn key(&self, p: usize, t: u32) -> u64 {
        let free = !t & 7;
        let mut best = SENTINEL;
        let mut bd = 0u32;
        // Subsets δ of `free`, largest first.
        let mut d = free;
        loop {
            let r = self.rank(p - self.f.offs[d as usize]);
            if r < best {
                best = r;
                bd = d;
            }
            if d == 0 {
                break;
            }
            d = (d - 1) & free;
        }
        if best == SENTINEL {
            NONE
        } else {
            self.make_key(best, bd, t, p)
        }
    }

    /// Base vertex and type of the cell with key `key`.
    #[inline]
    pub fn cell(&self, key: u64) -> (usize, u32) {
        let code = (key >> self.pb & 31) as usize;
        ((key & ((1 << self.pb) - 1)) as usize, CELLS[code].1 as u32)
    }

    /// Framed voxel with which the cell of key `key` enters.
    #[inline]
    pub fn entering(&self, key: u64) -> u32 {
        let code = (key >> self.pb & 31) as usize;
        let p = (key & ((1 << self.pb) - 1)) as usize;
        (p - self.f.offs[CELLS[code].0 as usize]) as u32
    }

    /// Canonical index `vertex * 8 + type` of the cell of key `key`, the vertex numbered
    /// `(c * (ny + 1) + b) * (nx + 1) + a` on the unframed vertex grid.
    pub fn canonical(&self, key: u64) -> u64 {
        let (p, t) = self.cell(key);
        let (a, r) = (p % self.f.w - 1, p / self.f.w);
        let (b, c) = (r % (self.f.ny + 2) - 1, r / (self.f.ny + 2) - 1);
        (((c * (self.f.ny + 1) + b) * (self.f.nx + 1) + a) * 8) as u64 + t as u64
    }

    /// Keys of the (up to four) faces of dimension 2 containing edge `(p, t)`, `NONE` for
    /// those outside the array. Their incident voxels are the four around the edge, each
    /// shared by two of the faces, so their ranks are read once; a face enters with the
    /// elder (smaller rank) of its two voxels, as in [`Cubes::key`].
    #[inline]
    pub fn cofaces(&self, p: usize, t: u32) -> [u64; 4] {
        // The two axes other than the edge's.
        let (a, b) = match t {
            1 => (2, 4),
            2 => (1, 4),
            _ => (1, 2),
        };
        let offs = &self.f.offs;
        let (pa, pb) = (p - offs[a as usize], p - offs[b as usize]);
        let (r0, ra, rb, rab) = (
            self.rank(p),
            self.rank(pa),
            self.rank(pb),
            self.rank(p - offs[(a | b) as usize]),
        );
        // The face of type `s` based at `q` whose voxels are `q` (rank `r_near`) and
        // `q − offs[d]` (rank `r_far`): keyed by the elder of the two (equal ranks are both
        // outside the array).
        let face = |q: usize, s: u32, d: u32, r_near: u32, r_far: u32| {
            if r_far < r_near {
                self.make_key(r_far, d, s, q)
            } else if r_near != SENTINEL {
                self.make_key(r_near, 0, s, q)
            } else {
                NONE
            }
        };
        [
            face(p, t | a, b, r0, rb),
            face(pa, t | a, b, ra, rab),
            face(p, t | b, a, r0, ra),
            face(pb, t | b, a, rb, rab),
        ]
    }

    /// The owner of face `(p, s)`.
    #[inline]
    pub fn owner(&self, p: usize, s: u32) -> &AtomicU32 {
        &self.vox[p].owner[face_slot(s)]
    }

    /// The edge `(base, type)` with which the face of key `f` forms an apparent pair, if
    /// any: decided from the earlier neighbours of the face's entering voxel
    /// ([`local::apparent_edge`]).
    #[inline]
    pub fn apparent_edge(&self, f: u64) -> Option<(usize, u32)> {
        let (d, s) = CELLS[(f >> self.pb & 31) as usize];
        let p = self.position(f);
        let y = p - self.f.offs[d as usize];
        let (ed, et, _) = local::apparent_edge(self.vox[y].earlier, d as u32, s as u32)?;
        Some((y + self.f.offs[ed as usize], et))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cofaces of every edge, read from the four voxels around it, are the faces keyed
    /// one by one by the definition ([`Cubes::key`]), on grids with ranks in random order.
    #[test]
    fn cofaces_are_the_keyed_faces() {
        for (seed, (nx, ny, nz)) in [
            (1u64, (3, 4, 5)),
            (2, (1, 1, 6)),
            (3, (5, 2, 1)),
            (4, (6, 6, 6)),
        ] {
            let f = Frame::new(nx, ny, nz);
            let n = nx * ny * nz;
            // A permutation of 0..n by a multiplicative step coprime to n.
            let step = (1..)
                .map(|k| (k * 7919 + seed as usize) % n.max(2))
                .find(|&s| s > 0 && gcd(s, n) == 1)
                .unwrap_or(1);
            let mut vox: Vec<Vox> = (0..f.len()).map(|_| Vox::new(SENTINEL, 0)).collect();
            for c in 0..n {
                vox[f.framed(c)].rank = ((c * step) % n) as u32;
            }
            let cubes = Cubes::new(f, &vox);
            let mut checked = 0;
            for p in f.plane + f.w + 1..f.len() - f.plane - f.w - 1 {
                for t in [1u32, 2, 4] {
                    let mut want = [NONE; 4];
                    let mut k = 0;
                    for u in 0..3 {
                        let a = 1 << u;
                        if t & a != 0 {
                            continue;
                        }
                        want[k] = cubes.key(p, t | a);
                        want[k + 1] = cubes.key(p - f.offs[a as usize], t | a);
                        k += 2;
                    }
                    let mut got = cubes.cofaces(p, t);
                    want.sort_unstable();
                    got.sort_unstable();
                    assert_eq!(got, want, "edge ({p}, {t}) of {nx}x{ny}x{nz}");
                    checked += 1;
                }
            }
            assert!(checked > 0);
        }
    }

    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 { a } else { gcd(b, a % b) }
    }
}
