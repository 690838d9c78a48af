//! Evaluation: the direct solid-angle sum (the reference) and the fast form, an exact
//! crossing count of soup + caps along +x minus the caps' solid angle.

use std::f64::consts::PI;

use glam::DVec3;
use rayon::prelude::*;

use crate::BBox3;
use crate::geom::{on_triangle, orient2d, orient3d, solid_angle};
use crate::soup::{Soup, Tri};

const FOUR_PI: f64 = 4.0 * PI;

/// A regular lattice of points `origin + (i·step.x, j·step.y, k·step.z)`, `0 ≤ i < n[0]`
/// etc., indexed `(k·n[1] + j)·n[0] + i` (x fastest, z slowest: the layout of a numpy array
/// of shape `(nz, ny, nx)`). Grid-cell centres are the natural example.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// The point `(0, 0, 0)`, in global coordinates.
    pub origin: DVec3,
    /// Spacing along each axis.
    pub step: DVec3,
    /// Points along each axis.
    pub n: [usize; 3],
}

impl Lattice {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// True when the lattice has no point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The point `(i, j, k)`.
    pub fn point(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + DVec3::new(i as f64, j as f64, k as f64) * self.step
    }
}

/// The exact sign-only perturbation of a query point by `(0, ε, ε²)` in `(y, z)`: the sign
/// of `orient2d(u, v, p + (ε, ε²))` when `orient2d(u, v, p) = 0`.
#[inline]
fn sos(u: [f64; 2], v: [f64; 2]) -> f64 {
    if v[1] != u[1] {
        if u[1] > v[1] { 1.0 } else { -1.0 }
    } else if v[0] > u[0] {
        1.0
    } else if v[0] < u[0] {
        -1.0
    } else {
        0.0
    }
}

/// How a line parallel to x at `(y, z)` meets a triangle of soup + caps.
enum Meet {
    /// The perturbed line crosses the triangle's interior at about `x`.
    Cross {
        x: f64,
        band: f64,
        sign: i8,
        strict: bool,
    },
    /// The line touches the closed triangle without crossing it (through its boundary, or
    /// within it when it is parallel to x), somewhere in `[lo, hi]`.
    Touch { lo: f64, hi: f64 },
    /// No contact.
    Miss,
}

fn meet(t: &Tri, y: f64, z: f64) -> Meet {
    let [a, b, c] = t.p;
    let q = [y, z];
    let (pa, pb, pc) = ([a.y, a.z], [b.y, b.z], [c.y, c.z]);
    let area = orient2d(pa, pb, pc);
    let (lo_x, hi_x) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
    if area == 0.0 {
        // Parallel to x: the line can only touch it, when (y, z) is on its projection.
        let on =
            orient2d(pa, pb, q) == 0.0 && orient2d(pb, pc, q) == 0.0 && orient2d(pc, pa, q) == 0.0;
        return if on {
            Meet::Touch { lo: lo_x, hi: hi_x }
        } else {
            Meet::Miss
        };
    }
    let s = area.signum();
    let e = [
        orient2d(pa, pb, q) * s,
        orient2d(pb, pc, q) * s,
        orient2d(pc, pa, q) * s,
    ];
    if e.iter().any(|&v| v < 0.0) {
        return Meet::Miss;
    }
    let strict = e.iter().all(|&v| v > 0.0);
    let perturbed = strict || {
        let edges = [(pa, pb), (pb, pc), (pc, pa)];
        (0..3).all(|k| e[k] > 0.0 || sos(edges[k].0, edges[k].1) * s > 0.0)
    };
    let n = (b - a).cross(c - a);
    let x = a.x - (n.y * (y - a.y) + n.z * (z - a.z)) / n.x;
    let x = x.clamp(lo_x, hi_x);
    let band = 64.0
        * f64::EPSILON
        * (lo_x.abs().max(hi_x.abs()) + (hi_x - lo_x) * (n.length() / n.x.abs()))
        + f64::MIN_POSITIVE;
    if perturbed {
        Meet::Cross {
            x,
            band,
            sign: s as i8,
            strict,
        }
    } else {
        Meet::Touch {
            lo: x - band,
            hi: x + band,
        }
    }
}

/// What a row found at a query point.
enum RowValue {
    /// Twice the signed crossing count of soup + caps to the right (halves come from points
    /// in the interior of a cap triangle, which count ½).
    Count2(i64),
    /// The point lies on the soup or on a cap's boundary: use the direct sum.
    OnSurface,
}

/// The triangles of soup + caps met by one line parallel to x (local frame).
struct RowCrossings<'s> {
    /// `(x, band, sign, triangle)` sorted by x.
    cross: Vec<(f64, f64, i8, bool, &'s Tri)>,
    suffix: Vec<i64>,
    band: f64,
    touch: Vec<(f64, f64, &'s Tri)>,
    y: f64,
    z: f64,
}

impl<'s> RowCrossings<'s> {
    fn new(closed: &'s [Tri], candidates: impl Iterator<Item = u32>, y: f64, z: f64) -> Self {
        let mut cross = Vec::new();
        let mut touch = Vec::new();
        let mut band: f64 = 0.0;
        for k in candidates {
            let t = &closed[k as usize];
            match meet(t, y, z) {
                Meet::Cross {
                    x,
                    band: b,
                    sign,
                    strict,
                } => {
                    band = band.max(b);
                    cross.push((x, b, sign, strict, t));
                }
                Meet::Touch { lo, hi } => touch.push((lo, hi, t)),
                Meet::Miss => {}
            }
        }
        cross.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut suffix = vec![0i64; cross.len() + 1];
        for k in (0..cross.len()).rev() {
            suffix[k] = suffix[k + 1] + 2 * cross[k].2 as i64;
        }
        touch.sort_by(|a, b| a.0.total_cmp(&b.0));
        RowCrossings {
            cross,
            suffix,
            band,
            touch,
            y,
            z,
        }
    }

    fn value_at(&self, x: f64) -> RowValue {
        let p = DVec3::new(x, self.y, self.z);
        let lo = self.cross.partition_point(|c| c.0 < x - self.band);
        let hi = self.cross.partition_point(|c| c.0 <= x + self.band);
        let mut count = self.suffix[hi];
        for &(_, _, sign, strict, t) in &self.cross[lo..hi] {
            let o = orient3d(t.p[0], t.p[1], t.p[2], p);
            if o == 0.0 {
                if t.cap && strict {
                    // Inside a cap triangle: the mean of the two sides (its Ω is taken as 0).
                    count += sign as i64;
                    continue;
                }
                return RowValue::OnSurface;
            }
            if o * sign as f64 > 0.0 {
                count += 2 * sign as i64;
            }
        }
        let end = self.touch.partition_point(|t| t.0 <= x);
        for &(_, hi, t) in &self.touch[..end] {
            if hi >= x && on_triangle(t.p[0], t.p[1], t.p[2], p) {
                return RowValue::OnSurface;
            }
        }
        RowValue::Count2(count)
    }
}

/// Triangles of soup + caps binned by their (y, z) extent, for finding the triangles a line
/// parallel to x can meet.
#[derive(Clone, Debug, Default)]
pub(crate) struct CrossingIndex {
    lo: [f64; 2],
    inv: [f64; 2],
    n: [usize; 2],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl CrossingIndex {
    pub(crate) fn new(closed: &[Tri]) -> CrossingIndex {
        if closed.is_empty() {
            return CrossingIndex::default();
        }
        let b = BBox3::from_points(closed.iter().flat_map(|t| t.p));
        let side = ((closed.len() as f64).sqrt().ceil() as usize).clamp(1, 2048);
        let size = b.size();
        let inv = [
            if size.y > 0.0 {
                side as f64 / size.y
            } else {
                0.0
            },
            if size.z > 0.0 {
                side as f64 / size.z
            } else {
                0.0
            },
        ];
        let mut index = CrossingIndex {
            lo: [b.min.y, b.min.z],
            inv,
            n: [side, side],
            start: Vec::new(),
            items: Vec::new(),
        };
        let ranges: Vec<[usize; 4]> = closed
            .iter()
            .map(|t| {
                let (ymin, ymax) = (
                    t.p[0].y.min(t.p[1].y).min(t.p[2].y),
                    t.p[0].y.max(t.p[1].y).max(t.p[2].y),
                );
                let (zmin, zmax) = (
                    t.p[0].z.min(t.p[1].z).min(t.p[2].z),
                    t.p[0].z.max(t.p[1].z).max(t.p[2].z),
                );
                [
                    index.bin(0, ymin),
                    index.bin(0, ymax),
                    index.bin(1, zmin),
                    index.bin(1, zmax),
                ]
            })
            .collect();
        let mut counts = vec![0u32; side * side + 1];
        for r in &ranges {
            for j in r[0]..=r[1] {
                for k in r[2]..=r[3] {
                    counts[k * side + j + 1] += 1;
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[side * side] as usize];
        for (t, r) in ranges.iter().enumerate() {
            for j in r[0]..=r[1] {
                for k in r[2]..=r[3] {
                    let slot = &mut fill[k * side + j];
                    items[*slot as usize] = t as u32;
                    *slot += 1;
                }
            }
        }
        index.start = counts;
        index.items = items;
        index
    }

    /// Monotone bin of a coordinate along axis 0 (y) or 1 (z).
    #[inline]
    fn bin(&self, axis: usize, v: f64) -> usize {
        let f = ((v - self.lo[axis]) * self.inv[axis]).floor();
        if f.is_nan() || f < 0.0 {
            0
        } else {
            (f as usize).min(self.n[axis] - 1)
        }
    }

    /// Triangles whose (y, z) box may contain `(y, z)`.
    pub(crate) fn candidates(&self, y: f64, z: f64) -> impl Iterator<Item = u32> + '_ {
        let range = if self.start.is_empty() {
            0..0
        } else {
            let cell = self.bin(1, z) * self.n[0] + self.bin(0, y);
            self.start[cell] as usize..self.start[cell + 1] as usize
        };
        self.items[range].iter().copied()
    }
}

impl Soup {
    /// The generalized winding number at `p` by the direct sum of signed solid angles over
    /// every triangle, divided by 4π (Jacobson et al. 2013). O(triangles): the reference.
    ///
    /// # Robustness
    /// On the surface the value is the mean of the limits from either side: a triangle
    /// through `p` contributes 0, so a point on a face of a closed surface gets ½, on an edge
    /// the interior dihedral angle over 2π, at a vertex the interior solid angle over 4π.
    /// Never NaN.
    pub fn winding_number_direct(&self, p: DVec3) -> f64 {
        self.direct_local(self.to_local(p))
    }

    pub(crate) fn direct_local(&self, p: DVec3) -> f64 {
        self.local_triangles()
            .map(|t| solid_angle(t[0], t[1], t[2], p))
            .sum::<f64>()
            / FOUR_PI
    }

    /// The winding number at `p` by the fast form (see [`Soup::winding_numbers`]).
    pub fn winding_number(&self, p: DVec3) -> f64 {
        let mut scratch = Vec::new();
        let q = self.to_local(p);
        let row = RowCrossings::new(
            self.closed(),
            self.crossing_index().candidates(q.y, q.z),
            q.y,
            q.z,
        );
        self.value(&row, q, &mut scratch)
    }

    fn value(&self, row: &RowCrossings<'_>, q: DVec3, scratch: &mut Vec<f64>) -> f64 {
        match row.value_at(q.x) {
            RowValue::Count2(c) => {
                let caps = if self.cap_field().is_empty() {
                    0.0
                } else {
                    self.cap_field().angle_sum(q, scratch)
                };
                0.5 * c as f64 - caps / FOUR_PI
            }
            RowValue::OnSurface => self.direct_local(q),
        }
    }

    /// Winding numbers at many points, in parallel over lines of equal `(y, z)`.
    ///
    /// Each value is the signed count of crossings of soup + caps by the ray from the point
    /// towards +x — an integer decided by exact predicates (`orient3d`, and `orient2d` with
    /// a symbolic perturbation of the point by `(0, ε, ε²)` in `(y, z)` for rays through
    /// edges and vertices, consistent between the triangles sharing them) — minus the
    /// caps' solid angle over 4π (within [`crate::CAP_TOLERANCE`]). Points on the soup get
    /// the direct sum's value (the two-sided mean); points inside a cap triangle count it ½
    /// and take its solid angle as 0, the mean of its two sides. Never NaN. The result does
    /// not depend on the number of threads.
    pub fn winding_numbers(&self, points: &[DVec3]) -> Vec<f64> {
        let local: Vec<DVec3> = points.iter().map(|&p| self.to_local(p)).collect();
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| {
            local[a]
                .z
                .total_cmp(&local[b].z)
                .then(local[a].y.total_cmp(&local[b].y))
        });
        let mut rows: Vec<&[usize]> = Vec::new();
        let mut start = 0;
        for k in 1..=order.len() {
            if k == order.len()
                || local[order[k]].y != local[order[start]].y
                || local[order[k]].z != local[order[start]].z
            {
                rows.push(&order[start..k]);
                start = k;
            }
        }
        let per_row: Vec<Vec<f64>> = rows
            .par_iter()
            .map(|idx| {
                let q0 = local[idx[0]];
                let row = RowCrossings::new(
                    self.closed(),
                    self.crossing_index().candidates(q0.y, q0.z),
                    q0.y,
                    q0.z,
                );
                let mut scratch = Vec::new();
                idx.iter()
                    .map(|&i| self.value(&row, local[i], &mut scratch))
                    .collect()
            })
            .collect();
        let mut out = vec![0.0; points.len()];
        for (idx, values) in rows.iter().zip(per_row) {
            for (&i, w) in idx.iter().zip(values) {
                out[i] = w;
            }
        }
        out
    }

    /// Winding numbers at every point of a lattice, in the lattice's index order, rows in
    /// parallel (see [`Soup::winding_numbers`] for the method and conventions). The crossing
    /// count is the same; the cap term comes from blocks of points that share tensor
    /// Chebyshev interpolants of the cap triangles far from them (orders from an a-priori
    /// bound), with the nearer triangles summed at each point: within 4π ·
    /// [`crate::CAP_TOLERANCE`] radians of the direct sum, so within `CAP_TOLERANCE` of
    /// [`Soup::winding_numbers`] but not bit-identical to it. Deterministic for any number
    /// of threads.
    pub fn winding_numbers_on_lattice(&self, lattice: &Lattice) -> Vec<f64> {
        let [nx, ny, nz] = lattice.n;
        let mut out = vec![0.0; lattice.len()];
        if out.is_empty() {
            return out;
        }
        let o = self.origin();
        let axis = |a: usize, n: usize| -> Vec<f64> {
            (0..n)
                .map(|i| lattice.origin[a] + i as f64 * lattice.step[a] - o[a])
                .collect()
        };
        let (xs, ys, zs) = (axis(0, nx), axis(1, ny), axis(2, nz));
        // The cap term of every point at once: blocks of points share interpolants of the
        // caps far from them (`blocks.rs`). A lattice whose points coincide or run backwards
        // along an axis takes the direct sum per point instead.
        let caps: Option<Vec<f64>> = if self.cap_field().is_empty() {
            None
        } else {
            crate::cellint::CapIntegrator::for_field(self.cap_field())
                .values_at_sites([&xs, &ys, &zs])
        };
        out.par_chunks_mut(nx).enumerate().for_each(|(r, row_out)| {
            let (j, k) = (r % ny, r / ny);
            let (y, z) = (ys[j], zs[k]);
            let row =
                RowCrossings::new(self.closed(), self.crossing_index().candidates(y, z), y, z);
            let mut scratch = Vec::new();
            for (i, (w, &x)) in row_out.iter_mut().zip(&xs).enumerate() {
                let q = DVec3::new(x, y, z);
                *w = match row.value_at(x) {
                    RowValue::Count2(c) => {
                        let cap = match &caps {
                            Some(v) => v[r * nx + i],
                            None if self.cap_field().is_empty() => 0.0,
                            None => self.cap_field().angle_sum(q, &mut scratch),
                        };
                        0.5 * c as f64 - cap / FOUR_PI
                    }
                    RowValue::OnSurface => self.direct_local(q),
                };
            }
        });
        out
    }

    /// The caps' solid angle at `p` over 4π (the amount the fast form subtracts from the
    /// crossing count), within [`crate::CAP_TOLERANCE`].
    pub fn cap_term(&self, p: DVec3) -> f64 {
        let mut scratch = Vec::new();
        self.cap_field().angle_sum(self.to_local(p), &mut scratch) / FOUR_PI
    }
}
