//! The cap field on a whole tensor grid of points at once: tiles of 8³ sites share one
//! local expansion of every cap-tree node that is far from the whole tile (one
//! multipole-to-local translation per tile and node, a polynomial per site); the nodes
//! too near a tile go to its eight halves, each with its own expansion of the nodes far from
//! it, and so on down to single sites, where the rest is evaluated directly.
//!
//! # Tolerance
//! A node enters a block's expansion only when [`crate::local_bound`] with the block's
//! radius keeps its error below its share of [`crate::CAP_TOLERANCE`]; nodes near a single
//! site go to the per-site evaluations with their own bounds. The total stays within
//! [`crate::CAP_TOLERANCE`].

use std::f64::consts::PI;

use glam::DVec3;
use rayon::prelude::*;

use crate::cap::{
    CAP_TOLERANCE, CapField, PMAX, TERMS_PER_TRIANGLE, count, for_degree, idx,
    taylor_inverse_distance,
};
use crate::cellint::{CapIntegrator, local_bound};

/// Sites per tile side.
const TILE: usize = 8;
/// Largest local-expansion degree of a tile.
const TILE_PL: usize = 14;

/// The points of a lattice along one axis. (Cell averages over whole grids are
/// [`CapIntegrator::cell_averages_where`]'s.)
#[derive(Clone, Copy, Debug)]
pub(crate) struct Axis<'a>(pub(crate) &'a [f64]);

impl Axis<'_> {
    fn len(&self) -> usize {
        self.0.len()
    }

    /// The extent of site `i`: a point, so the moments below are its monomials.
    fn extent(&self, i: usize) -> (f64, f64) {
        (self.0[i], self.0[i])
    }
}

/// The cheapest `(pm, pl)` with `local_bound ≤ target`, `pl ≤ pl_max`, and its cost (terms).
pub(crate) fn cheapest_orders(
    area: f64,
    rho_s: f64,
    rho_t: f64,
    d: f64,
    target: f64,
    pl_max: usize,
    even_only: bool,
) -> Option<(usize, usize, usize)> {
    if d <= rho_s + rho_t {
        return None;
    }
    let step = if even_only { 2 } else { 1 };
    // Odd degrees average to zero over a box centred at the expansion centre.
    let tail = |pl: usize| if even_only { pl + 1 } else { pl };
    let bound = |pm: usize, pl: usize| local_bound(area, rho_s, rho_t, d, pm, tail(pl));
    // The bound decreases in both orders: if the largest fail, all do.
    let pl_top = pl_max - pl_max % step;
    if bound(PMAX, pl_top) > target {
        return None;
    }
    let mut best: Option<(usize, usize, usize)> = None;
    let mut pm_hi = PMAX;
    for pl in (0..=pl_max).step_by(step) {
        // Higher pl never needs a larger pm: the smallest feasible pm up to the last one,
        // by bisection.
        if bound(pm_hi, pl) > target {
            continue;
        }
        let mut lo = 0;
        while lo < pm_hi {
            let mid = (lo + pm_hi) / 2;
            if bound(mid, pl) <= target {
                pm_hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        let pm = pm_hi;
        let cost = if even_only {
            // far_average: the even γ only.
            let h = pl / 2;
            count(pm + 1) * (h + 1) * (h + 2) * (h + 3) / 6 + 4 * count(pm + 1 + pl)
        } else {
            count(pm + 1) * count(pl) + 4 * count(pm + 1 + pl)
        };
        if best.is_none_or(|b| cost < b.2) {
            best = Some((pm, pl, cost));
        } else {
            break;
        }
    }
    best
}

/// Binomial coefficients `C(n, k)` at `table[n · stride + k]`.
#[derive(Clone, Copy)]
struct Binomials<'a> {
    table: &'a [f64],
    stride: usize,
}

/// `L_γ += Σ_β M_β C(β+γ, γ) a_{β+γ}(r)` for `|γ| ≤ pl`, `|β| ≤ pm + 1`, node `k`.
fn add_local(
    field: &CapField,
    k: usize,
    r: DVec3,
    (pm, pl): (usize, usize),
    binom: Binomials<'_>,
    scratch: &mut Vec<f64>,
    out: &mut [f64],
) {
    let (binom, stride) = (binom.table, binom.stride);
    let node = &field.nodes[k];
    taylor_inverse_distance(r, pm + 1 + pl, scratch);
    let c = |n: usize, k: usize| binom[n * stride + k];
    for mb in 1..=pm + 1 {
        for_degree(mb, |a, b, cc| {
            let m = node.moments[idx(a, b, cc)];
            if m == 0.0 {
                return;
            }
            for mg in 0..=pl {
                for_degree(mg, |x, y, z| {
                    out[idx(x, y, z)] += m
                        * c(a + x, x)
                        * c(b + y, y)
                        * c(cc + z, z)
                        * scratch[idx(a + x, b + y, cc + z)];
                });
            }
        });
    }
}

/// Average over `[lo, hi]` (or the value at `lo = hi`) of `(t − c)^g`, `g = 0..=n`.
fn moments(lo: f64, hi: f64, c: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo - c, hi - c);
    (0..=n)
        .map(|g| {
            if hi > lo {
                let gp = g as i32 + 1;
                (b.powi(gp) - a.powi(gp)) / ((g + 1) as f64 * (b - a))
            } else {
                a.powi(g as i32)
            }
        })
        .collect()
}

impl CapIntegrator<'_> {
    /// The cap field `Σ_caps Ω_T` (radians) at every point of a tensor grid, index
    /// `(k·ny + j)·nx + i`. Parallel over tiles, deterministic.
    pub(crate) fn on_sites(&self, axes: [Axis<'_>; 3]) -> Vec<f64> {
        let n = [axes[0].len(), axes[1].len(), axes[2].len()];
        let mut out = vec![0.0; n[0] * n[1] * n[2]];
        let field = self.field();
        if field.is_empty() || out.is_empty() {
            return out;
        }
        let tiles_per = n.map(|v| v.div_ceil(TILE));
        let tiles: Vec<[usize; 3]> = (0..tiles_per[2])
            .flat_map(|tk| {
                (0..tiles_per[1]).flat_map(move |tj| (0..tiles_per[0]).map(move |ti| [ti, tj, tk]))
            })
            .collect();
        let results: Vec<Vec<f64>> = tiles.par_iter().map(|t| self.tile(&axes, n, *t)).collect();
        for (t, values) in tiles.iter().zip(results) {
            let lo = t.map(|v| v * TILE);
            let hi = [0, 1, 2].map(|a| (lo[a] + TILE).min(n[a]));
            let mut s = 0;
            for k in lo[2]..hi[2] {
                for j in lo[1]..hi[1] {
                    for i in lo[0]..hi[0] {
                        out[(k * n[1] + j) * n[0] + i] = values[s];
                        s += 1;
                    }
                }
            }
        }
        out
    }

    fn tile(&self, axes: &[Axis<'_>; 3], n: [usize; 3], t: [usize; 3]) -> Vec<f64> {
        let lo = t.map(|v| v * TILE);
        let hi = [0, 1, 2].map(|a| (lo[a] + TILE).min(n[a]));
        let size = [0, 1, 2].map(|a| hi[a] - lo[a]);
        let mut values = vec![0.0; size[0] * size[1] * size[2]];
        let tile = Tile {
            axes,
            origin: lo,
            size,
        };
        let mut scratch = Vec::new();
        self.block(&tile, lo, hi, &[0], &mut values, &mut scratch);
        values
    }

    /// Adds the field of the subtrees at `roots` to the sites `lo..hi` of `tile`: the nodes
    /// far from the whole block by one local expansion at its centre, the others by the
    /// block's eight halves in turn (each a smaller block, so more nodes are far from it),
    /// and at a single site by the direct sum.
    fn block(
        &self,
        tile: &Tile<'_>,
        lo: [usize; 3],
        hi: [usize; 3],
        roots: &[usize],
        values: &mut [f64],
        scratch: &mut Vec<f64>,
    ) {
        let field = self.field();
        let axes = tile.axes;
        let at = |i: usize, j: usize, k: usize| {
            let o = tile.origin;
            ((k - o[2]) * tile.size[1] + (j - o[1])) * tile.size[0] + (i - o[0])
        };
        let sites: Vec<(usize, usize, usize)> = (lo[2]..hi[2])
            .flat_map(|k| (lo[1]..hi[1]).flat_map(move |j| (lo[0]..hi[0]).map(move |i| (i, j, k))))
            .collect();
        if (0..3).all(|a| hi[a] - lo[a] == 1) {
            let (i, j, k) = sites[0];
            let (x0, x1) = axes[0].extent(i);
            let (y0, y1) = axes[1].extent(j);
            let (z0, z1) = axes[2].extent(k);
            let b = crate::BBox3::new(DVec3::new(x0, y0, z0), DVec3::new(x1, y1, z1));
            values[at(i, j, k)] += field.angle_sum_from(b.min, roots, scratch);
            return;
        }
        let min = DVec3::new(
            axes[0].extent(lo[0]).0,
            axes[1].extent(lo[1]).0,
            axes[2].extent(lo[2]).0,
        );
        let max = DVec3::new(
            axes[0].extent(hi[0] - 1).1,
            axes[1].extent(hi[1] - 1).1,
            axes[2].extent(hi[2] - 1).1,
        );
        let center = 0.5 * (min + max);
        let rho_t = 0.5 * (max - min).length();
        let budget = 4.0 * PI * CAP_TOLERANCE / field.total_area.max(f64::MIN_POSITIVE);
        let (binom, stride) = self.binomials();
        let mut local = vec![0.0; count(TILE_PL)];
        let mut pl_used = None;
        let mut near: Vec<usize> = Vec::new();
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(k) = stack.pop() {
            let node = &field.nodes[k];
            let d = center.distance(node.center);
            if let Some((pm, pl, _)) = cheapest_orders(
                node.area,
                node.radius,
                rho_t,
                d,
                budget * node.area,
                TILE_PL,
                false,
            ) && count(pm + 1) * count(pl)
                <= TERMS_PER_TRIANGLE * sites.len() * (node.range.1 - node.range.0)
            {
                add_local(
                    field,
                    k,
                    center - node.center,
                    (pm, pl),
                    Binomials {
                        table: binom,
                        stride,
                    },
                    scratch,
                    &mut local,
                );
                pl_used = Some(pl_used.map_or(pl, |u: usize| u.max(pl)));
                continue;
            }
            match node.children {
                Some((l, r)) if node.radius > rho_t => {
                    stack.push(r);
                    stack.push(l);
                }
                _ => near.push(k),
            }
        }
        if let Some(pl_used) = pl_used {
            let mom: [Vec<Vec<f64>>; 3] = [0, 1, 2].map(|a| {
                (lo[a]..hi[a])
                    .map(|i| {
                        let (x0, x1) = axes[a].extent(i);
                        moments(x0, x1, center[a], pl_used)
                    })
                    .collect()
            });
            for &(i, j, k) in &sites {
                let (mx, my, mz) = (&mom[0][i - lo[0]], &mom[1][j - lo[1]], &mom[2][k - lo[2]]);
                let mut v = 0.0;
                for m in 0..=pl_used {
                    for_degree(m, |a, b, c| {
                        v += local[idx(a, b, c)] * mx[a] * my[b] * mz[c]
                    });
                }
                values[at(i, j, k)] += v;
            }
        }
        if near.is_empty() {
            return;
        }
        for (l, h) in octants(lo, hi) {
            self.block(tile, l, h, &near, values, scratch);
        }
    }
}

/// The eight halves of the index box `lo..hi` (fewer along an axis one index wide), the
/// lower half first, z slowest.
pub(crate) fn octants(lo: [usize; 3], hi: [usize; 3]) -> Vec<([usize; 3], [usize; 3])> {
    let halves = |a: usize| {
        let mid = lo[a] + (hi[a] - lo[a]).div_ceil(2);
        if hi[a] - lo[a] > 1 {
            vec![(lo[a], mid), (mid, hi[a])]
        } else {
            vec![(lo[a], hi[a])]
        }
    };
    let mut out = Vec::with_capacity(8);
    for &(z0, z1) in &halves(2) {
        for &(y0, y1) in &halves(1) {
            for &(x0, x1) in &halves(0) {
                out.push(([x0, y0, z0], [x1, y1, z1]));
            }
        }
    }
    out
}

/// A tile of sites being evaluated: its axes, first site and extent.
struct Tile<'a> {
    axes: &'a [Axis<'a>; 3],
    origin: [usize; 3],
    size: [usize; 3],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::solid_angle;

    fn caps(n: usize) -> Vec<[DVec3; 3]> {
        crate::testing::random_triangles(n, 4.0, 0.3)
    }

    #[test]
    fn point_tiles_are_within_the_tolerance_of_the_direct_sum() {
        let caps = caps(600);
        let field = CapField::new(&caps);
        let integ = CapIntegrator::for_field(&field);
        let axis = |n: usize, lo: f64, hi: f64| -> Vec<f64> {
            (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64 + 0.0123)
                .collect()
        };
        let (xs, ys, zs) = (axis(19, -1.0, 5.0), axis(10, -1.5, 5.5), axis(9, -0.5, 4.5));
        let v = integ.on_sites([Axis(&xs), Axis(&ys), Axis(&zs)]);
        let mut worst: f64 = 0.0;
        for (s, value) in v.iter().enumerate() {
            let (i, j, k) = (s % 19, (s / 19) % 10, s / 190);
            let p = DVec3::new(xs[i], ys[j], zs[k]);
            let direct: f64 = caps.iter().map(|t| solid_angle(t[0], t[1], t[2], p)).sum();
            worst = worst.max((value - direct).abs());
        }
        // Rounding of the direct sum itself adds ~1e-14 for 600 terms.
        let bound = 4.0 * PI * CAP_TOLERANCE;
        assert!(worst <= bound + 1e-13, "{worst} > {bound}");
    }
}
