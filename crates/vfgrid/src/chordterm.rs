//! The chord term of exact fractions on a whole grid, by a quadtree of tiles with local
//! (Taylor) expansions.
//!
//! The chord term `Ω(p) = Σ ω_i(p)` is the imaginary part of `F(z) = Σ log((b_i − z)/(a_i −
//! z))`, analytic away from the chords. For a tile whose centre `z_t` is at least `FAR` tile
//! half-diagonals from a chord, that chord enters the tile's local expansion
//! `Σ_n c_n (z − z_t)^n`, `c_n = −(1/n)((b − z_t)^{−n} − (a − z_t)^{−n})`; expansions are
//! shifted down the tree, and at the leaves averaged over each cell exactly with the cell's
//! Taylor moments (`avg P = Σ_k μ_k/k! P^{(k)}`). Chords near a leaf are integrated per cell
//! by [`winding::integrals::chord_angle_integral`].
//!
//! # Tolerance
//! With `FAR = 5` and order 20, the truncation error is below `2·5^{−21}/(21·0.8) ≈ 3e-16`
//! radians per chord and cell; shifting and averaging a polynomial are exact up to rounding.
//! At a leaf, the trailing terms of the averaged polynomial whose sizes over the leaf add up
//! to at most `ε/2 ≈ 1.1e-16` radians are dropped (most leaves are far from every chord, and
//! need about half of the 21 terms): at most that much more per cell.

use std::f64::consts::TAU;

use glam::DVec2;
use num_complex::Complex64;
use winding::integrals::{CellMoments, chord_angle_integral};
use winding::{BBox, Segment};

const ORDER: usize = 20;
const FAR: f64 = 5.0;
/// Terms of a leaf's averaged expansion that add up to at most this (radians) over the leaf
/// are not evaluated: half an ulp of the angles themselves (a few radians).
const TAIL: f64 = f64::EPSILON / 2.0;
/// Tiles of at most this many cells per side are leaves.
const LEAF: usize = 8;
/// Rows of cells per parallel band, and the side of the root tiles.
pub(crate) const ROOT: usize = 64;

/// Adds `∫∫_cell Ω / 2π` to every cell of a band of rows `j0..j0 + band.len() / nx`.
pub(crate) fn add_chord_term_to_band(
    chords: &[Segment],
    xs: &[f64],
    ys: &[f64],
    j0: usize,
    band: &mut [f64],
    moments: &CellMoments,
) {
    let nx = xs.len() - 1;
    let rows = band.len() / nx;
    let all: Vec<u32> = (0..chords.len() as u32).collect();
    let mut i0 = 0;
    while i0 < nx {
        let tile = Tile {
            i0,
            i1: (i0 + ROOT).min(nx),
            j0,
            j1: j0 + rows,
        };
        let mut ctx = Context {
            chords,
            xs,
            ys,
            j0,
            nx,
            band: &mut *band,
            moments,
        };
        ctx.visit(tile, &all, None);
        i0 += ROOT;
    }
}

#[derive(Clone, Copy)]
struct Tile {
    i0: usize,
    i1: usize,
    j0: usize,
    j1: usize,
}

struct Context<'a> {
    chords: &'a [Segment],
    xs: &'a [f64],
    ys: &'a [f64],
    j0: usize,
    nx: usize,
    band: &'a mut [f64],
    moments: &'a CellMoments,
}

impl Context<'_> {
    fn bounds(&self, t: Tile) -> BBox {
        BBox::new(
            DVec2::new(self.xs[t.i0], self.ys[t.j0]),
            DVec2::new(self.xs[t.i1], self.ys[t.j1]),
        )
    }

    fn visit(&mut self, tile: Tile, near: &[u32], parent: Option<(DVec2, &[Complex64])>) {
        let b = self.bounds(tile);
        let centre = b.center();
        let radius = (0.5 * b.size()).length();
        let mut poly: Option<Vec<Complex64>> = parent.map(|(from, coeffs)| {
            let mut c = coeffs.to_vec();
            taylor_shift(&mut c, to_complex(centre - from));
            c
        });
        let mut still_near = Vec::new();
        for &k in near {
            let chord = &self.chords[k as usize];
            if chord.distance_to(centre) >= FAR * radius {
                let coeffs = poly.get_or_insert_with(|| vec![Complex64::new(0.0, 0.0); ORDER + 1]);
                add_local_expansion(coeffs, chord, centre);
            } else {
                still_near.push(k);
            }
        }
        if still_near.is_empty() && poly.is_none() {
            return;
        }
        let (w, h) = (tile.i1 - tile.i0, tile.j1 - tile.j0);
        if w <= LEAF && h <= LEAF {
            self.leaf(tile, centre, radius, &still_near, poly.as_deref());
            return;
        }
        let im = if w > LEAF { tile.i0 + w / 2 } else { tile.i1 };
        let jm = if h > LEAF { tile.j0 + h / 2 } else { tile.j1 };
        let parent = poly.as_deref().map(|c| (centre, c));
        for (i0, i1) in [(tile.i0, im), (im, tile.i1)] {
            for (j0, j1) in [(tile.j0, jm), (jm, tile.j1)] {
                if i1 > i0 && j1 > j0 {
                    self.visit(Tile { i0, i1, j0, j1 }, &still_near, parent);
                }
            }
        }
    }

    /// `reach`: the leaf's half-diagonal, the farthest a cell centre is from `centre`.
    fn leaf(
        &mut self,
        tile: Tile,
        centre: DVec2,
        reach: f64,
        near: &[u32],
        poly: Option<&[Complex64]>,
    ) {
        let averaged = poly.map(|c| {
            let mut q = cell_average_operator(c, self.moments);
            q.truncate(needed_terms(&q, reach));
            q
        });
        for j in tile.j0..tile.j1 {
            for i in tile.i0..tile.i1 {
                let cell = BBox::new(
                    DVec2::new(self.xs[i], self.ys[j]),
                    DVec2::new(self.xs[i + 1], self.ys[j + 1]),
                );
                let area = cell.size().x * cell.size().y;
                let mut integral = 0.0;
                if let Some(q) = &averaged {
                    integral += area * horner(q, to_complex(cell.center() - centre)).im;
                }
                for &k in near {
                    integral += chord_angle_integral(&self.chords[k as usize], &cell, self.moments);
                }
                self.band[(j - self.j0) * self.nx + i] += integral / TAU;
            }
        }
    }
}

fn to_complex(v: DVec2) -> Complex64 {
    Complex64::new(v.x, v.y)
}

/// Adds the Taylor expansion of `log((b − z)/(a − z))` about `z_t` (imaginary constant term
/// only: the real constant never reaches `Im`).
fn add_local_expansion(coeffs: &mut [Complex64], chord: &Segment, zt: DVec2) {
    let a = chord.p0 - zt;
    let b = chord.p1 - zt;
    coeffs[0] += Complex64::new(0.0, a.perp_dot(b).atan2(a.dot(b)));
    let ia = to_complex(a).inv();
    let ib = to_complex(b).inv();
    let (mut pa, mut pb) = (ia, ib);
    for (n, c) in coeffs.iter_mut().enumerate().skip(1) {
        *c -= (pb - pa) / n as f64;
        pa *= ia;
        pb *= ib;
    }
}

/// Rewrites `Σ c_n w^n` as a polynomial in `w' = w − delta` (classical Horner shift).
fn taylor_shift(c: &mut [Complex64], delta: Complex64) {
    let n = c.len() - 1;
    for i in 0..n {
        for j in (i..n).rev() {
            let next = c[j + 1];
            c[j] += delta * next;
        }
    }
}

/// `q_m = Σ_{k even} μ_k C(m+k, k) c_{m+k}`: the polynomial whose value at a cell centre is
/// the cell average of `Σ c_n w^n`.
fn cell_average_operator(c: &[Complex64], moments: &CellMoments) -> Vec<Complex64> {
    let n = c.len() - 1;
    (0..=n)
        .map(|m| {
            let mut q = c[m];
            let mut binom = 1.0; // C(m + k, k), k = 0
            let mut k = 2;
            while m + k <= n {
                binom *= ((m + k - 1) * (m + k)) as f64 / ((k - 1) * k) as f64;
                q += c[m + k] * (moments.moment(k) * binom);
                k += 2;
            }
            q
        })
        .collect()
}

/// How many leading terms of `q` to evaluate within `reach` of its centre: the dropped ones
/// add up to at most [`TAIL`] there (`Σ |q_n| reach^n` over them). Far from every chord the
/// terms fall off fast, and a leaf needs about half of them.
fn needed_terms(q: &[Complex64], reach: f64) -> usize {
    let mut tail = 0.0;
    for n in (1..q.len()).rev() {
        tail += q[n].norm() * reach.powi(n as i32);
        if tail > TAIL {
            return n + 1;
        }
    }
    1
}

fn horner(c: &[Complex64], w: Complex64) -> Complex64 {
    c.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &x| acc * w + x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taylor_shift_matches_re_expansion() {
        let c = vec![
            Complex64::new(1.0, 2.0),
            Complex64::new(-0.5, 0.25),
            Complex64::new(0.125, -1.0),
        ];
        let delta = Complex64::new(0.3, -0.7);
        let mut shifted = c.clone();
        taylor_shift(&mut shifted, delta);
        for w in [Complex64::new(0.1, 0.2), Complex64::new(-1.0, 0.5)] {
            let direct = horner(&c, w + delta);
            let via = horner(&shifted, w);
            assert!((direct - via).norm() < 1e-14);
        }
    }

    #[test]
    fn truncated_leaves_stay_within_the_tail_bound_everywhere_on_the_leaf() {
        // Coefficients decaying like a chord's expansion at distance `d` from the centre,
        // for every ratio reach/d from a far chord to the nearest a leaf admits (1/FAR).
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut unit = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for step in 0..=40 {
            let ratio = (1.0 / FAR) * (step as f64 / 40.0).max(1e-3);
            let reach = 0.7;
            let d = reach / ratio;
            let q: Vec<Complex64> = (0..=ORDER)
                .map(|n| {
                    let size = if n == 0 {
                        3.0
                    } else {
                        2.0 / (n as f64 * d.powi(n as i32))
                    };
                    let angle = TAU * unit();
                    Complex64::from_polar(size, angle)
                })
                .collect();
            let keep = needed_terms(&q, reach);
            assert!((1..=ORDER + 1).contains(&keep));
            // The bound, and that it is tight: one term fewer would exceed it.
            let size = |n: usize| q[n].norm() * reach.powi(n as i32);
            let dropped: f64 = (keep..=ORDER).map(size).sum();
            assert!(dropped <= TAIL, "ratio {ratio}: dropped {dropped}");
            if keep > 1 {
                assert!(
                    dropped + size(keep - 1) > TAIL,
                    "ratio {ratio}: kept too many"
                );
            }
            // Values anywhere within reach, its rim included, move by at most the bound
            // (and the rounding of a value of size about 3).
            for k in 0..64 {
                let r = reach * if k % 8 == 0 { 1.0 } else { unit() };
                let w = Complex64::from_polar(r, TAU * unit());
                let full = horner(&q, w).im;
                let cut = horner(&q[..keep], w).im;
                assert!(
                    (full - cut).abs() <= TAIL + 8.0 * f64::EPSILON,
                    "ratio {ratio}"
                );
            }
        }
    }
}
