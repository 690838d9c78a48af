//! Cell averages of a cap field over a whole grid, or its values at the points of a lattice,
//! by blocks of cells (or points) that share tensor Chebyshev interpolants of the field of the
//! triangles far from them.
//!
//! Away from its triangles the caps' solid-angle field is harmonic, hence analytic: on a
//! block of cells that a group of cap triangles stays clear of, the group's field is
//! interpolated in tensor Chebyshev points (second kind, orders per axis chosen from an
//! a-priori bound), and the interpolant is averaged over every cell of the block exactly.
//! One interpolant of `px·py·pz` point values serves all the block's cells, where a rule per
//! cell needs its own points; a block is split in two across its longest side while some
//! triangle is too near for an interpolant of order at most [`P_MAX`], or nearer ones are
//! cheaper in its halves. What reaches a single cell goes to the per-cell integral
//! ([`CapIntegrator::triangle_average`]), which handles triangles touching the cell.
//!
//! Points of a lattice are the centres of cells bounded by the midpoints between them: the
//! same blocks, the interpolant evaluated at each point instead of averaged, and a triangle
//! too near a block for an interpolant summed at each of its points (`batch.rs`).
//!
//! # Tolerance
//! For a triangle of area `A`, `f` its field, analytic with `|f| ≤ M_a(ρ)` where coordinate
//! `a` is complex in the Bernstein ellipse `E_ρ` of the block's interval and the others real
//! in the block: the interpolant in `p` points has `‖f − I_a f‖ ≤ 4 M ρ^{1−p}/(ρ − 1)`
//! (Trefethen, *ATAP*, Thm. 8.2), and the tensor interpolant `I_x I_y I_z` errs by at most
//! `E_x + Λ E_y + Λ² E_z`, `Λ ≤ (2/π) ln(P_MAX) + 1` the Lebesgue constant of [`P_MAX`]
//! points. `M` is the bound of the per-cell rules (`area (d + t)/(d² − t²)^{3/2}`, `t` the
//! imaginary half-axis, `d` the triangle's distance from the block less the ellipse's reach
//! beyond it, or from the block's centre less the grown half-diagonal, whichever is larger
//! ([`Clearance`]; a cap-tree node's from its bounding ball). The
//! orders meet `budget · A` per triangle, the same share of [`crate::CAP_TOLERANCE`] the
//! per-cell rules get, and a cell's average of the interpolant errs by no more than its
//! maximum, as does its value at a point. The averages of the interpolant are exact: a
//! Gauss–Legendre rule of degree at least `p − 1` per cell, of the Lagrange basis in
//! barycentric form.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use glam::DVec3;
use rayon::prelude::*;

use crate::BBox3;
use crate::batch::grid_angle_sums;
use crate::cap::CAP_TOLERANCE;
use crate::cellint::{
    CapIntegrator, Clearance, Q_FAR, RHOS, ellipse_bound, fewest_points, gl_orders, tri_area,
};
use crate::geom::{point_triangle_distance, solid_angle, triangle_box_distance};

/// The per-cell rule is Gauss–Legendre only for triangles farther than this many cell
/// half-diagonals from the cell's centre (as in [`CapIntegrator::triangle_average`]).
const GL_CLEARANCE: f64 = 1.1;
/// What a cell's own rule costs beyond its points, in solid-angle evaluations (the loop
/// over cells and the rule's setup).
const CELL_OVERHEAD: f64 = 2.0;
/// What a triangle summed at each site of a block costs beyond its evaluations.
const SITE_OVERHEAD: f64 = 0.25;

/// The widest gap between consecutive planes.
fn widest_gap(planes: &[f64]) -> f64 {
    planes.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
}

/// Fewest Chebyshev points per axis (a linear interpolant).
const P_MIN: usize = 2;
/// Most Chebyshev points per axis.
const P_MAX: usize = 16;
/// Top blocks span about this many of the grid's longest cell sides along every axis (so
/// that blocks are about cubes for anisotropic cells).
const TOP: f64 = 16.0;
/// Top blocks wanted at least, for the parallel split.
const MIN_TOPS: usize = 64;

/// A source of field: a node of the cap tree (all its triangles) or one triangle.
#[derive(Clone, Copy, Debug)]
enum Source {
    Node(usize),
    Tri(usize),
}

/// The cell values of one top block, `(k·my + j)·mx + i` from its lowest cell.
struct BlockValues<'a> {
    lo: [usize; 3],
    m: [usize; 3],
    values: Vec<f64>,
    kept: Vec<bool>,
    planes: [&'a [f64]; 3],
    /// `None`: the values are cell averages. `Some`: they are point values at these sites,
    /// one per cell along each axis, each inside its cell.
    sites: Option<[&'a [f64]; 3]>,
    /// Cell values that some interpolant contributed to, counted once per interpolant (for
    /// the tests: the interpolants are used).
    interpolated: usize,
}

impl BlockValues<'_> {
    fn at(&self, i: usize, j: usize, k: usize) -> usize {
        ((k - self.lo[2]) * self.m[1] + (j - self.lo[1])) * self.m[0] + (i - self.lo[0])
    }

    fn any_kept(&self, lo: [usize; 3], hi: [usize; 3]) -> bool {
        (lo[2]..hi[2])
            .any(|k| (lo[1]..hi[1]).any(|j| (lo[0]..hi[0]).any(|i| self.kept[self.at(i, j, k)])))
    }

    fn site(&self, i: usize, j: usize, k: usize) -> Option<DVec3> {
        self.sites.map(|x| DVec3::new(x[0][i], x[1][j], x[2][k]))
    }

    fn cell(&self, i: usize, j: usize, k: usize) -> BBox3 {
        let p = self.planes;
        BBox3::new(
            DVec3::new(p[0][i], p[1][j], p[2][k]),
            DVec3::new(p[0][i + 1], p[1][j + 1], p[2][k + 1]),
        )
    }
}

impl CapIntegrator<'_> {
    /// The box average (radians) of the cap field over every cell between `planes` (local
    /// frame, index `(k·ny + j)·nx + i`) with `keep(cell)`; the others are 0. A kept cell's
    /// value does not depend on which others are kept. Parallel over top blocks, the same
    /// for any number of threads.
    pub(crate) fn cell_averages_where(
        &self,
        planes: [&[f64]; 3],
        keep: &(dyn Fn(usize) -> bool + Sync),
    ) -> Vec<f64> {
        self.by_blocks(planes, None, keep).0
    }

    /// The cap field (radians) at every point of the tensor lattice `sites` (local frame,
    /// strictly increasing coordinates per axis, index `(k·ny + j)·nx + i`), within
    /// `4π ·` [`CAP_TOLERANCE`] of the direct sum. The same blocks as the cell averages, on
    /// the cells around the sites (bounded by the midpoints between them); a block's
    /// interpolant is evaluated at its sites, and a triangle near a few sites is summed at
    /// each. `None` when the sites of an axis are not strictly increasing with their
    /// midpoints strictly between them (coincident, backwards, or a few ulps apart).
    pub(crate) fn values_at_sites(&self, sites: [&[f64]; 3]) -> Option<Vec<f64>> {
        let planes = site_planes(sites)?;
        let planes = [&planes[0][..], &planes[1][..], &planes[2][..]];
        Some(self.by_blocks(planes, Some(sites), &|_| true).0)
    }

    /// The values of both, and how many values came from an interpolant (counted once per
    /// interpolant).
    fn by_blocks(
        &self,
        planes: [&[f64]; 3],
        sites: Option<[&[f64]; 3]>,
        keep: &(dyn Fn(usize) -> bool + Sync),
    ) -> (Vec<f64>, usize) {
        let n = planes.map(|p| p.len().saturating_sub(1));
        let mut out = vec![0.0; n[0] * n[1] * n[2]];
        if self.field().is_empty() || out.is_empty() {
            return (out, 0);
        }
        let h = planes.map(widest_gap);
        let longest = h.iter().copied().fold(0.0, f64::max);
        let mut size = [0, 1, 2].map(|a| {
            let cells = if h[a] > 0.0 {
                TOP * longest / h[a]
            } else {
                TOP
            };
            (cells.round() as usize).clamp(1, 8 * TOP as usize)
        });
        // Small grids: smaller top blocks, so that the threads have work to share.
        while [0, 1, 2]
            .map(|a| n[a].div_ceil(size[a]))
            .iter()
            .product::<usize>()
            < MIN_TOPS
            && size.iter().any(|&s| s > 1)
        {
            size = size.map(|s| s.div_ceil(2));
        }
        let per = [0, 1, 2].map(|a| n[a].div_ceil(size[a]));
        let tops: Vec<[usize; 3]> = (0..per[0] * per[1] * per[2])
            .map(|t| [t % per[0], (t / per[0]) % per[1], t / (per[0] * per[1])])
            .collect();
        let results: Vec<BlockValues<'_>> = tops
            .par_iter()
            .map(|t| {
                let lo = [0, 1, 2].map(|a| t[a] * size[a]);
                let hi = [0, 1, 2].map(|a| (lo[a] + size[a]).min(n[a]));
                let m = [0, 1, 2].map(|a| hi[a] - lo[a]);
                let mut kept = Vec::with_capacity(m[0] * m[1] * m[2]);
                for k in lo[2]..hi[2] {
                    for j in lo[1]..hi[1] {
                        for i in lo[0]..hi[0] {
                            kept.push(keep((k * n[1] + j) * n[0] + i));
                        }
                    }
                }
                let mut block = BlockValues {
                    lo,
                    m,
                    values: vec![0.0; kept.len()],
                    kept,
                    planes,
                    sites,
                    interpolated: 0,
                };
                if block.kept.contains(&true) {
                    self.add_block(&mut block, lo, hi, vec![Source::Node(0)]);
                }
                block
            })
            .collect();
        let mut interpolated = 0;
        for b in results {
            interpolated += b.interpolated;
            for k in 0..b.m[2] {
                for j in 0..b.m[1] {
                    for i in 0..b.m[0] {
                        let s = (k * b.m[1] + j) * b.m[0] + i;
                        if b.kept[s] {
                            let (gi, gj, gk) = (b.lo[0] + i, b.lo[1] + j, b.lo[2] + k);
                            out[(gk * n[1] + gj) * n[0] + gi] = b.values[s];
                        }
                    }
                }
            }
        }
        (out, interpolated)
    }

    /// Adds the field of `sources` averaged over the cells `lo..hi` of `vals`.
    fn add_block(
        &self,
        vals: &mut BlockValues<'_>,
        lo: [usize; 3],
        hi: [usize; 3],
        sources: Vec<Source>,
    ) {
        if sources.is_empty() || !vals.any_kept(lo, hi) {
            return;
        }
        let field = self.field();
        let budget = 4.0 * PI * CAP_TOLERANCE / field.total_area.max(f64::MIN_POSITIVE);
        let p = vals.planes;
        let bmin = DVec3::new(p[0][lo[0]], p[1][lo[1]], p[2][lo[2]]);
        let bmax = DVec3::new(p[0][hi[0]], p[1][hi[1]], p[2][hi[2]]);
        let (center, half) = (0.5 * (bmin + bmax), 0.5 * (bmax - bmin));
        let block = BBox3::new(bmin, bmax);
        let m = [0, 1, 2].map(|a| hi[a] - lo[a]);
        if m == [1, 1, 1] {
            let cell = vals.cell(lo[0], lo[1], lo[2]);
            let site = vals.site(lo[0], lo[1], lo[2]);
            let mut total = 0.0;
            self.for_triangles(&sources, |t| {
                let tri = &field.tris[t];
                total += match site {
                    Some(x) => solid_angle(tri[0], tri[1], tri[2], x),
                    None => self.triangle_average(tri, &cell, budget * tri_area(tri)),
                };
            });
            let s = vals.at(lo[0], lo[1], lo[2]);
            vals.values[s] += total;
            return;
        }
        // The halves: across the longest side that has more than one cell.
        let split = (0..3)
            .filter(|&a| m[a] > 1)
            .max_by(|&a, &b| half[a].total_cmp(&half[b]))
            .expect("a block of more than one cell");
        let mid = lo[split] + m[split] / 2;
        let mut half_child = half;
        half_child[split] =
            0.5 * (p[split][hi[split]] - p[split][mid]).max(p[split][mid] - p[split][lo[split]]);
        let child_offset = half[split] - half_child[split];
        let cells = (m[0] * m[1] * m[2]) as f64;
        // The largest cell's half-widths, and how far a cell's centre can be from the block's.
        let cell_half = 0.5
            * DVec3::new(
                widest_gap(&p[0][lo[0]..=hi[0]]),
                widest_gap(&p[1][lo[1]..=hi[1]]),
                widest_gap(&p[2][lo[2]..=hi[2]]),
            );
        let cell_offset = (half - cell_half).max(DVec3::ZERO).length();

        let mut groups: BTreeMap<[usize; 3], Vec<Source>> = BTreeMap::new();
        let mut passed = Vec::new();
        let mut at_cells = Vec::new();
        let mut stack: Vec<Source> = sources.into_iter().rev().collect();
        while let Some(src) = stack.pop() {
            let (area, dist, boxed) = match src {
                Source::Node(k) => {
                    let node = &field.nodes[k];
                    let to_box = node.center.clamp(bmin, bmax).distance(node.center);
                    (
                        node.area,
                        center.distance(node.center) - node.radius,
                        to_box - node.radius,
                    )
                }
                Source::Tri(t) => {
                    let tri = &field.tris[t];
                    (
                        tri_area(tri),
                        point_triangle_distance(tri[0], tri[1], tri[2], center),
                        triangle_box_distance(tri, &block),
                    )
                }
            };
            let target = budget * area;
            // The halves and the cells are inside the block: as far from the source at least.
            let clear = |centre: f64| Clearance { centre, boxed };
            let here = cheb_orders(area, clear(dist), half, target);
            let below = cheb_orders(area, clear(dist - child_offset), half_child, target);
            let cost = |p: Option<[usize; 3]>, times: f64| {
                p.map_or(f64::INFINITY, |q| times * (q[0] * q[1] * q[2]) as f64)
            };
            let (cost_here, cost_below) = (cost(here, 1.0), cost(below, 2.0));
            // One Gauss–Legendre rule for all the block's cells, its orders from the nearest
            // a cell centre can be (as the per-cell rule would choose them, only for the
            // nearest cell), plus the per-cell bookkeeping.
            // (At sites: the solid angle at each, one evaluation, wherever the triangle is; the
            // orders are then unused.)
            let dist_cells = dist - cell_offset;
            let at_cells_orders = match src {
                Source::Tri(_) if vals.sites.is_some() => Some([1, 1, 1]),
                Source::Tri(_) if dist_cells > GL_CLEARANCE * cell_half.length() => {
                    gl_orders(area, clear(dist_cells), cell_half, target, Q_FAR)
                }
                _ => None,
            };
            let overhead = if vals.sites.is_some() {
                SITE_OVERHEAD
            } else {
                CELL_OVERHEAD
            };
            let cost_cells = at_cells_orders.map_or(f64::INFINITY, |q| {
                cells * ((q[0] * q[1] * q[2]) as f64 + overhead)
            });
            match (here, src) {
                (Some(q), _) if cost_here <= cost_below && cost_here <= cost_cells => {
                    groups.entry(q).or_default().push(src);
                }
                (None, Source::Node(k)) => match field.nodes[k].children {
                    Some((l, r)) => {
                        stack.push(Source::Node(r));
                        stack.push(Source::Node(l));
                    }
                    None => {
                        let (s, e) = field.nodes[k].range;
                        stack.extend((s..e).rev().map(Source::Tri));
                    }
                },
                (_, Source::Tri(t)) if cost_cells < cost_below => {
                    at_cells.push((t, at_cells_orders.expect("a finite cost has orders")));
                }
                _ => passed.push(src),
            }
        }
        for (q, group) in &groups {
            self.add_interpolant(vals, lo, hi, center, half, *q, group);
        }
        if !at_cells.is_empty() {
            match vals.sites {
                Some(sites) => {
                    let tris: Vec<_> = at_cells.iter().map(|&(t, _)| &field.tris[t]).collect();
                    let sums = grid_angle_sums(&tris, [0, 1, 2].map(|a| &sites[a][lo[a]..hi[a]]));
                    for (row, k) in sums.chunks(m[0] * m[1]).zip(lo[2]..hi[2]) {
                        for (row, j) in row.chunks(m[0]).zip(lo[1]..hi[1]) {
                            let s0 = vals.at(lo[0], j, k);
                            for (v, r) in vals.values[s0..s0 + m[0]].iter_mut().zip(row) {
                                *v += r;
                            }
                        }
                    }
                }
                None => {
                    for k in lo[2]..hi[2] {
                        for j in lo[1]..hi[1] {
                            for i in lo[0]..hi[0] {
                                let s = vals.at(i, j, k);
                                if !vals.kept[s] {
                                    continue;
                                }
                                let cell = vals.cell(i, j, k);
                                let total: f64 = at_cells
                                    .iter()
                                    .map(|&(t, q)| self.gl_average(&field.tris[t], &cell, q))
                                    .sum();
                                vals.values[s] += total;
                            }
                        }
                    }
                }
            }
        }
        if !passed.is_empty() {
            let (mut hi_low, mut lo_high) = (hi, lo);
            hi_low[split] = mid;
            lo_high[split] = mid;
            self.add_block(vals, lo, hi_low, passed.clone());
            self.add_block(vals, lo_high, hi, passed);
        }
    }

    /// Calls `f` with every triangle of `sources`, in order.
    fn for_triangles(&self, sources: &[Source], mut f: impl FnMut(usize)) {
        for src in sources {
            match *src {
                Source::Tri(t) => f(t),
                Source::Node(k) => {
                    let (s, e) = self.field().nodes[k].range;
                    (s..e).for_each(&mut f);
                }
            }
        }
    }

    /// Adds to the cells `lo..hi` the averages of the tensor interpolant in `q` Chebyshev
    /// points of the field of `group` over the block `center ± half`.
    #[allow(clippy::too_many_arguments)]
    fn add_interpolant(
        &self,
        vals: &mut BlockValues<'_>,
        lo: [usize; 3],
        hi: [usize; 3],
        center: DVec3,
        half: DVec3,
        q: [usize; 3],
        group: &[Source],
    ) {
        let nodes = q.map(chebyshev_points);
        let at = |a: usize, j: usize| center[a] + half[a] * nodes[a][j];
        let field = self.field();
        let mut tris = Vec::new();
        self.for_triangles(group, |t| tris.push(&field.tris[t]));
        let points: [Vec<f64>; 3] = [0, 1, 2].map(|a| (0..q[a]).map(|j| at(a, j)).collect());
        let f = grid_angle_sums(&tris, [&points[0], &points[1], &points[2]]);
        let m = [0, 1, 2].map(|a| hi[a] - lo[a]);
        vals.interpolated += m[0] * m[1] * m[2];
        let p = vals.planes;
        let weights: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
            if let Some(x) = vals.sites {
                let us: Vec<f64> = (lo[a]..hi[a])
                    .map(|i| (x[a][i] - center[a]) / half[a])
                    .collect();
                return point_weights(&nodes[a], &us);
            }
            let cells: Vec<(f64, f64)> = (lo[a]..hi[a])
                .map(|i| {
                    (
                        (p[a][i] - center[a]) / half[a],
                        (p[a][i + 1] - center[a]) / half[a],
                    )
                })
                .collect();
            self.cell_weights(&nodes[a], &cells)
        });
        // Contract one axis at a time: x, then y, then z.
        let (px, py, pz) = (q[0], q[1], q[2]);
        let mut g1 = vec![0.0; pz * py * m[0]];
        for cb in 0..pz * py {
            for i in 0..m[0] {
                let w = &weights[0][i * px..(i + 1) * px];
                g1[cb * m[0] + i] = w
                    .iter()
                    .zip(&f[cb * px..(cb + 1) * px])
                    .map(|(w, v)| w * v)
                    .sum();
            }
        }
        let mut g2 = vec![0.0; pz * m[1] * m[0]];
        for c in 0..pz {
            for j in 0..m[1] {
                let w = &weights[1][j * py..(j + 1) * py];
                let row = &mut g2[(c * m[1] + j) * m[0]..(c * m[1] + j + 1) * m[0]];
                for (b, wb) in w.iter().enumerate() {
                    let src = &g1[(c * py + b) * m[0]..(c * py + b + 1) * m[0]];
                    for (o, v) in row.iter_mut().zip(src) {
                        *o += wb * v;
                    }
                }
            }
        }
        for k in 0..m[2] {
            let w = &weights[2][k * pz..(k + 1) * pz];
            for j in 0..m[1] {
                let s0 = vals.at(lo[0], lo[1] + j, lo[2] + k);
                for (c, wc) in w.iter().enumerate() {
                    let src = &g2[(c * m[1] + j) * m[0]..(c * m[1] + j + 1) * m[0]];
                    for (o, v) in vals.values[s0..s0 + m[0]].iter_mut().zip(src) {
                        *o += wc * v;
                    }
                }
            }
        }
    }

    /// `w[i·p + j]`: the average over cell `i` (`[u0, u1]` in `[−1, 1]`) of the Lagrange
    /// basis polynomial of node `j`, by a Gauss–Legendre rule exact for its degree.
    fn cell_weights(&self, nodes: &[f64], cells: &[(f64, f64)]) -> Vec<f64> {
        let p = nodes.len();
        let (gx, gw) = &self.gl[p / 2 + 1];
        let lambda = barycentric_weights(p);
        let mut w = vec![0.0; cells.len() * p];
        let mut basis = vec![0.0; p];
        for (i, &(u0, u1)) in cells.iter().enumerate() {
            for (x, wt) in gx.iter().zip(gw) {
                let u = u0 + x * (u1 - u0);
                lagrange_basis(nodes, &lambda, u, &mut basis);
                for j in 0..p {
                    w[i * p + j] += wt * basis[j];
                }
            }
        }
        w
    }
}

/// The barycentric weights of the Chebyshev points of the second kind.
fn barycentric_weights(p: usize) -> Vec<f64> {
    (0..p)
        .map(|j| {
            let s = if j % 2 == 0 { 1.0 } else { -1.0 };
            if j == 0 || j == p - 1 { 0.5 * s } else { s }
        })
        .collect()
}

/// The Lagrange basis of `nodes` (Chebyshev points of the second kind) at `u`, in
/// barycentric form (exactly the unit vector at a node).
fn lagrange_basis(nodes: &[f64], lambda: &[f64], u: f64, basis: &mut [f64]) {
    match nodes.iter().position(|&v| v == u) {
        Some(hit) => basis
            .iter_mut()
            .enumerate()
            .for_each(|(j, b)| *b = f64::from(j == hit)),
        None => {
            let mut sum = 0.0;
            for j in 0..nodes.len() {
                basis[j] = lambda[j] / (u - nodes[j]);
                sum += basis[j];
            }
            basis.iter_mut().for_each(|b| *b /= sum);
        }
    }
}

/// `w[i·p + j]`: the Lagrange basis polynomial of node `j` at `us[i]`.
fn point_weights(nodes: &[f64], us: &[f64]) -> Vec<f64> {
    let p = nodes.len();
    let lambda = barycentric_weights(p);
    let mut w = vec![0.0; us.len() * p];
    for (i, &u) in us.iter().enumerate() {
        lagrange_basis(nodes, &lambda, u, &mut w[i * p..(i + 1) * p]);
    }
    w
}

/// The planes of the cells around `sites` (see [`CapIntegrator::values_at_sites`]): the
/// midpoints between them, half a step beyond the ends; a single site gets a cell as wide as
/// the widest step elsewhere (or 1). `None` unless every site lies strictly inside its cell.
fn site_planes(sites: [&[f64]; 3]) -> Option<[Vec<f64>; 3]> {
    let steps: Vec<f64> = sites
        .iter()
        .flat_map(|x| x.windows(2).map(|w| w[1] - w[0]))
        .collect();
    if !steps.iter().all(|s| s.is_finite()) {
        return None;
    }
    let widest = steps.iter().copied().fold(0.0, f64::max);
    let planes = sites.map(|x| {
        let first = if x.len() > 1 {
            x[1] - x[0]
        } else if widest > 0.0 {
            widest
        } else {
            1.0
        };
        let last = if x.len() > 1 {
            x[x.len() - 1] - x[x.len() - 2]
        } else {
            first
        };
        let mut p = Vec::with_capacity(x.len() + 1);
        p.extend(x.first().map(|&x0| x0 - 0.5 * first));
        p.extend(x.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        p.extend(x.last().map(|&xn| xn + 0.5 * last));
        p
    });
    let well_spaced = sites.iter().zip(&planes).all(|(x, p)| {
        x.iter()
            .enumerate()
            .all(|(i, &xi)| p[i] < xi && xi < p[i + 1])
    });
    well_spaced.then_some(planes)
}

/// The `p` Chebyshev points of the second kind on `[−1, 1]`, `cos(jπ/(p − 1))`.
fn chebyshev_points(p: usize) -> Vec<f64> {
    (0..p)
        .map(|j| (PI * j as f64 / (p - 1) as f64).cos())
        .collect()
}

/// Lebesgue constant bound of [`P_MAX`] Chebyshev points of the second kind.
fn lebesgue() -> f64 {
    2.0 / PI * (P_MAX as f64).ln() + 1.0
}

/// Chebyshev orders per axis, each in `P_MIN..=P_MAX`, with the fewest points `px·py·pz`
/// whose interpolation bound (see the module documentation) for a triangle or cluster of
/// area `area` at clearance `clear` from a block of half-widths `half` is at most `target`;
/// `None` when no orders up to [`P_MAX`] meet it.
fn cheb_orders(area: f64, clear: Clearance, half: DVec3, target: f64) -> Option<[usize; 3]> {
    let scaled = target / (lebesgue() * lebesgue());
    let mut err = [[f64::INFINITY; P_MAX + 1]; 3];
    for (axis, row) in err.iter_mut().enumerate() {
        let coef = RHOS.map(|rho| cheb_factor(area, clear, half, axis, rho));
        for (p, e) in row.iter_mut().enumerate().skip(P_MIN) {
            *e = coef
                .iter()
                .zip(&RHOS)
                .filter_map(|(c, rho)| c.map(|c| c * rho.powi(1 - p as i32)))
                .fold(f64::INFINITY, f64::min);
        }
    }
    fewest_points(|axis, p| err[axis][p], P_MIN, P_MAX, scaled)
}

/// `4 M/(ρ − 1)` for one axis and ellipse, if the ellipse stays clear of the triangle.
fn cheb_factor(area: f64, clear: Clearance, half: DVec3, axis: usize, rho: f64) -> Option<f64> {
    ellipse_bound(area, clear, half, axis, rho).map(|m| 4.0 * m / (rho - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cap::CapField;
    use crate::testing::uniform;

    use crate::testing::random_triangles as caps;

    fn planes(n: usize, lo: f64, h: f64) -> Vec<f64> {
        (0..=n).map(|i| lo + h * i as f64).collect()
    }

    fn cell(p: [&[f64]; 3], s: usize) -> BBox3 {
        let n = p.map(|v| v.len() - 1);
        let (i, j, k) = (s % n[0], (s / n[0]) % n[1], s / (n[0] * n[1]));
        BBox3::new(
            DVec3::new(p[0][i], p[1][j], p[2][k]),
            DVec3::new(p[0][i + 1], p[1][j + 1], p[2][k + 1]),
        )
    }

    #[test]
    fn block_averages_agree_with_single_box_integrals() {
        // Cells cut by caps, beside them and far from them, thin in z (the blocks split
        // across x and y first), and enough of them for interpolants at several levels.
        let caps = caps(60, 2.0, 0.4);
        let field = CapField::new(&caps);
        let integ = CapIntegrator::for_field(&field);
        let (xs, ys, zs) = (
            planes(24, -1.0, 0.2),
            planes(10, -0.5, 0.3),
            planes(6, 0.3, 0.07),
        );
        let p = [&xs[..], &ys[..], &zs[..]];
        // Every 7th cell by the single-box path (the cut ones are slow).
        let keep = |s: usize| s.is_multiple_of(7);
        let v = integ.cell_averages_where(p, &keep);
        let mut compared = 0;
        for (s, value) in v.iter().enumerate() {
            if !keep(s) {
                assert_eq!(*value, 0.0, "cell {s}");
                continue;
            }
            let b = cell(p, s);
            let vol = b.size().x * b.size().y * b.size().z;
            let single = integ.box_integral(&b) / vol;
            // Both within 4π·CAP_TOLERANCE of the truth, plus each near triangle's 1e-12.
            assert!(
                (value - single).abs() <= 2.0 * 4.0 * PI * (CAP_TOLERANCE + 1e-12),
                "cell {s}: {value} vs {single}"
            );
            compared += 1;
        }
        assert!(compared > 200);
    }

    /// Every site against the direct sum: few and many caps (the tree's nodes as sources),
    /// sites through the caps, beside them and far from them, axes of one site, thin and
    /// stretched blocks.
    #[test]
    fn site_values_agree_with_the_direct_sum_at_every_site() {
        let axis = |n: usize, lo: f64, step: f64| -> Vec<f64> {
            (0..n).map(|i| lo + step * i as f64).collect()
        };
        let mut interpolated = 0;
        let cases = [
            (
                60,
                [
                    axis(40, -1.0, 0.1),
                    axis(12, -0.5, 0.25),
                    axis(7, 0.3, 0.04),
                ],
            ),
            (
                600,
                [
                    axis(19, -1.0, 0.33),
                    axis(10, -1.5, 0.7),
                    axis(9, -0.5, 0.6),
                ],
            ),
            (
                60,
                [axis(1, 0.7, 1.0), axis(30, -0.5, 0.1), axis(25, -0.4, 0.11)],
            ),
            (
                60,
                [axis(1, 0.7, 1.0), axis(1, 0.5, 1.0), axis(200, -1.0, 0.02)],
            ),
            (
                60,
                [axis(20, 5.0, 0.1), axis(20, -1.0, 0.1), axis(20, 0.0, 0.1)],
            ),
        ];
        for (count, sites) in cases {
            let caps = caps(count, 2.0, 0.3);
            let field = CapField::new(&caps);
            let integ = CapIntegrator::for_field(&field);
            let s = [&sites[0][..], &sites[1][..], &sites[2][..]];
            let v = integ.values_at_sites(s).expect("well-spaced sites");
            let n = sites.clone().map(|x| x.len());
            interpolated += sites_interpolated(&integ, s);
            assert_eq!(v.len(), n[0] * n[1] * n[2]);
            let mut worst: f64 = 0.0;
            for (i, value) in v.iter().enumerate() {
                let (a, b, c) = (i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1]));
                let p = DVec3::new(sites[0][a], sites[1][b], sites[2][c]);
                let direct: f64 = caps.iter().map(|t| solid_angle(t[0], t[1], t[2], p)).sum();
                worst = worst.max((value - direct).abs());
            }
            // The a-priori bound, and the rounding of sums of up to 600 terms.
            let bound = 4.0 * PI * CAP_TOLERANCE;
            assert!(
                worst <= bound + 1e-13,
                "{count} caps, {n:?} sites: {worst} > {bound}"
            );
        }
        assert!(
            interpolated > 10_000,
            "{interpolated} values by interpolants"
        );
    }

    /// How many site values an interpolant contributed to.
    fn sites_interpolated(integ: &CapIntegrator<'_>, sites: [&[f64]; 3]) -> usize {
        let planes = site_planes(sites).expect("well-spaced sites");
        integ
            .by_blocks([&planes[0], &planes[1], &planes[2]], Some(sites), &|_| true)
            .1
    }

    #[test]
    fn sites_that_coincide_are_refused() {
        let caps = caps(10, 2.0, 0.3);
        let field = CapField::new(&caps);
        let integ = CapIntegrator::for_field(&field);
        let (xs, ys, zs) = ([0.0, 0.0, 1.0], [0.0, 1.0], [0.5]);
        assert!(integ.values_at_sites([&xs, &ys, &zs]).is_none());
        let backwards = [1.0, 0.0];
        assert!(integ.values_at_sites([&backwards, &ys, &zs]).is_none());
    }

    #[test]
    fn kept_values_do_not_depend_on_the_mask() {
        let caps = caps(40, 2.0, 0.3);
        let field = CapField::new(&caps);
        let integ = CapIntegrator::for_field(&field);
        let (xs, ys, zs) = (
            planes(20, 2.5, 0.1),
            planes(12, 2.6, 0.12),
            planes(9, 2.4, 0.1),
        );
        let p = [&xs[..], &ys[..], &zs[..]];
        let all = integ.cell_averages_where(p, &|_| true);
        let keep = |s: usize| s % 5 == 2 && s % 20 < 12;
        let some = integ.cell_averages_where(p, &keep);
        for (s, (a, b)) in all.iter().zip(&some).enumerate() {
            if keep(s) {
                assert_eq!(a.to_bits(), b.to_bits(), "cell {s}");
            } else {
                assert_eq!(*b, 0.0, "cell {s}");
            }
        }
    }

    /// The tensor interpolant in `q` Chebyshev points of `f` on `center ± half`, at `x`.
    fn interpolate(
        f: &impl Fn(DVec3) -> f64,
        center: DVec3,
        half: DVec3,
        q: [usize; 3],
        x: DVec3,
    ) -> f64 {
        let nodes = q.map(chebyshev_points);
        let basis = |a: usize| -> Vec<f64> {
            let u = (x[a] - center[a]) / half[a];
            let p = nodes[a].len();
            let mut b: Vec<f64> = (0..p)
                .map(|j| {
                    let lam = if j % 2 == 0 { 1.0 } else { -1.0 }
                        * if j == 0 || j == p - 1 { 0.5 } else { 1.0 };
                    lam / (u - nodes[a][j])
                })
                .collect();
            let sum: f64 = b.iter().sum();
            b.iter_mut().for_each(|v| *v /= sum);
            b
        };
        let (bx, by, bz) = (basis(0), basis(1), basis(2));
        let mut v = 0.0;
        for (c, wz) in bz.iter().enumerate() {
            for (b, wy) in by.iter().enumerate() {
                for (a, wx) in bx.iter().enumerate() {
                    let node = center + half * DVec3::new(nodes[0][a], nodes[1][b], nodes[2][c]);
                    v += wx * wy * wz * f(node);
                }
            }
        }
        v
    }

    #[test]
    fn chebyshev_orders_reach_their_target_over_the_whole_range() {
        // Triangles from the nearest distance at which orders exist to far away, blocks
        // from cubes to slabs 1:8, targets from 1e-4 to 1e-13 radians: the interpolant's
        // largest error at sample points of the block stays within the target.
        let mut next = uniform(7);
        let mut cases = 0;
        let mut tightest: f64 = 0.0;
        for _ in 0..400 {
            let half = DVec3::new(0.5 + next(), 0.5 + next(), 0.5 + next())
                * DVec3::new(1.0, 1.0, if next() < 0.5 { 0.125 } else { 1.0 });
            let dir = DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            let size = 0.2 + 3.0 * next();
            let target = 10f64.powf(-4.0 - 9.0 * next());
            // The nearest distance with orders, found by bisection, then up to 8× farther.
            let tri_at = |d: f64| {
                let c = dir * (d + half.length());
                let e1 = dir.any_orthonormal_vector();
                let e2 = dir.cross(e1);
                [c, c + size * e1, c + size * (0.5 * e1 + e2)]
            };
            let block = BBox3::new(-half, half);
            let orders = |t: &[DVec3; 3]| {
                let clear = Clearance {
                    centre: point_triangle_distance(t[0], t[1], t[2], DVec3::ZERO),
                    boxed: triangle_box_distance(t, &block),
                };
                cheb_orders(tri_area(t), clear, half, target)
            };
            let (mut lo, mut hi) = (0.0, 64.0 * half.length());
            if orders(&tri_at(hi)).is_none() {
                continue;
            }
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if orders(&tri_at(mid)).is_some() {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            let d = hi * (1.0 + 7.0 * next() * next());
            let t = tri_at(d);
            let q = orders(&t).expect("orders beyond the nearest distance");
            let f = |x: DVec3| solid_angle(t[0], t[1], t[2], x);
            let mut worst: f64 = 0.0;
            for s in 0..60 {
                // Corners, face centres and random points.
                let u = if s < 8 {
                    DVec3::new(
                        [-1.0, 1.0][s & 1],
                        [-1.0, 1.0][(s >> 1) & 1],
                        [-1.0, 1.0][s >> 2],
                    )
                } else {
                    DVec3::new(2.0 * next() - 1.0, 2.0 * next() - 1.0, 2.0 * next() - 1.0)
                };
                let x = half * u * 0.999_999;
                worst = worst.max((interpolate(&f, DVec3::ZERO, half, q, x) - f(x)).abs());
            }
            assert!(
                worst <= target + 1e-14,
                "error {worst} > target {target} at orders {q:?}"
            );
            tightest = tightest.max(worst / target);
            cases += 1;
        }
        assert!(cases > 300, "{cases} cases");
        // The bound is not vacuous: somewhere it is within four orders of the error (the
        // Lebesgue constants and the ellipse bound on |f| cost about three).
        assert!(tightest > 1e-4, "the bound is loose everywhere: {tightest}");
    }

    #[test]
    fn cell_weights_average_polynomials_exactly() {
        let field = CapField::new(&caps(1, 1.0, 1.0));
        let integ = CapIntegrator::for_field(&field);
        for p in P_MIN..=P_MAX {
            let nodes = chebyshev_points(p);
            // x^(p−1), whose average over [a, b] is (b^p − a^p)/(p (b − a)).
            let values: Vec<f64> = nodes.iter().map(|x| x.powi(p as i32 - 1)).collect();
            let cells = [(-1.0, -0.3), (-0.3, 0.25), (0.25, 1.0), (0.1, 0.1 + 1e-3)];
            let w = integ.cell_weights(&nodes, &cells);
            for (i, &(a, b)) in cells.iter().enumerate() {
                let got: f64 = (0..p).map(|j| w[i * p + j] * values[j]).sum();
                let exact = (b.powi(p as i32) - a.powi(p as i32)) / (p as f64 * (b - a));
                assert!(
                    (got - exact).abs() < 1e-13,
                    "p = {p}, cell {i}: {got} vs {exact}"
                );
            }
        }
    }
}
