//! Box integrals of the caps' solid-angle field, `∫_box Σ_caps Ω_T(p) dp`: the cap part of
//! exact volume fractions.
//!
//! - Far nodes of the cap tree: the local (Taylor) expansion of their multipole field at the
//!   box centre, averaged over the box exactly (odd powers average to zero), with the
//!   a-priori bound [`local_bound`].
//! - Near triangles, not too near: a tensor Gauss–Legendre rule on the box, its order per
//!   axis chosen from the analyticity bound of the triangle's field in complexified
//!   Bernstein ellipses (Trefethen, *Approximation Theory and Approximation Practice*, Thm.
//!   19.3), the fewest points that meet it (a thin cell needs few across).
//! - Triangles for which no orders up to 16 meet that bound (touching or near the box): the
//!   parts of the triangle outside the box grown 4 times (about its centre) by Gauss–Legendre
//!   again, shell by shell (grown 4, 8, 16, … times), each piece with its own bounded order;
//!   the part inside by the exchanged integral `∫_box Ω_T = ∫_T n · g(x) dA`,
//!   `g(x) = ∫_box (x − p)/|x − p|³ dp` (the closed-form field of a uniform box, continuous
//!   everywhere), by adaptive subdivision of the triangle with an estimated error. (Farther
//!   out the closed form loses digits to the cancellation between the box's corners: at
//!   about 10× the box it no longer reaches the target.)
//!
//! # Tolerance
//! Far and Gauss–Legendre parts of triangles that are not near: each contribution's a-priori
//! bound stays below its share of [`crate::CAP_TOLERANCE`] (winding units × box volume), so
//! their sum is within it. Each near triangle adds at most `1e-12` (winding units × box
//! volume; `ADAPTIVE_TARGET`): half of it a-priori (its Gauss–Legendre shells), half
//! estimated (difference of a rule on a piece and on its four children, summed). The
//! estimate stops at the rounding of the box field (its terms' magnitudes × 8ε) if that is
//! larger, and after 4000 rule applications: where a box edge runs nearly along the
//! triangle (a near-singular line, resolved only by fine subdivision all along it) the
//! budget can run out first, and then the achieved error is the estimate's, not the
//! target's (in the tests, additivity over sub-boxes still holds to `1e-10` radians).

use std::f64::consts::PI;

use glam::DVec3;

use crate::cap::{
    CAP_TOLERANCE, CapField, PMAX, count, for_degree, idx, multipole_bound, taylor_inverse_distance,
};
use crate::geom::{point_triangle_distance, triangle_box_distance};
use crate::lanes::{LANES, atan2_lanes, ln_lanes};
use crate::quad::{gauss_legendre01, triangle_rule};
use crate::{BBox3, Soup};

/// Largest even local-expansion degree used for box averages.
const PL_MAX: usize = 12;
/// Row length of the binomial table (covers the far averages' degrees, up to
/// `PMAX + 1 + PL_MAX`).
const BINOM_STRIDE: usize = PMAX + PL_MAX + 2;
/// Parts of a near triangle outside the box grown this many times (about its centre) are
/// integrated by Gauss–Legendre on the box, not exchanged: beyond it the closed-form box
/// field loses too many digits to the cancellation between the corners.
const NEAR: f64 = 4.0;
/// Relative rounding of the closed-form box field against the magnitude of its terms.
const ROUNDING: f64 = 8.0 * f64::EPSILON;
/// Largest Gauss–Legendre order per axis: for triangles not near the box, and for the
/// parts of near ones outside it grown NEAR times.
pub(crate) const Q_FAR: usize = 16;
/// Target per near triangle and cell, in winding units: half for its Gauss–Legendre shells
/// (a-priori), half for the exchanged integral (estimated).
const ADAPTIVE_TARGET: f64 = 1e-12;
/// Points of the triangle rule of the adaptive exchanged integral: 8² (exact to degree 14).
/// The integrand is analytic on each piece except at its corners, so a high order needs
/// far fewer pieces than the 4² rule did (messy torus at 24³: 31 s → 19 s in one A/B run),
/// and is more accurate where the budget below used to run out (thin_plate_messy's 6³ cells
/// are the mean of their 12³ halves to 2e-11, against 4e-10).
const TRIANGLE_RULE: usize = 8;
/// Rule applications allowed per triangle in the adaptive exchanged integral (64 box-field
/// evaluations each).
const ADAPTIVE_BUDGET: usize = 4000;

/// The bound of a local expansion of degree `pl` built from moments of degree `pm`, for a
/// cluster (area `area`, radius `rho_s`) at distance `d` from the centre of targets within
/// `rho_t`, in radians: `M_ρ x^{pl+1}((2pl + 3) − (2pl + 1)x)/(1 − x)² + E_M (1 + x)/(1 − x)²`
/// with `x = rho_t/ρ`, `M_ρ = area/(d − rho_s − ρ)²` and `E_M` the multipole bound at
/// distance `d − ρ`, minimised over a few radii `ρ` between `rho_t` and `d − rho_s`. (The
/// degree-`n` part of a function harmonic in a ball of radius `ρ` is at most `(2n + 1)
/// (|h|/ρ)^n` times its maximum on the sphere, by the Poisson integral.)
pub fn local_bound(area: f64, rho_s: f64, rho_t: f64, d: f64, pm: usize, pl: usize) -> f64 {
    if d <= rho_s + rho_t {
        return f64::INFINITY;
    }
    let mut best = f64::INFINITY;
    for lam in [0.2, 0.35, 0.5, 0.65, 0.8] {
        let rho = rho_t + lam * (d - rho_s - rho_t);
        let x = rho_t / rho;
        let gap = d - rho_s - rho;
        let m = area / (gap * gap);
        let plf = pl as f64;
        let tail = x.powi(pl as i32 + 1) * ((2.0 * plf + 3.0) - (2.0 * plf + 1.0) * x);
        let e1 = m * tail / ((1.0 - x) * (1.0 - x));
        let e2 = multipole_bound(area, rho_s, d - rho, pm) * (1.0 + x) / ((1.0 - x) * (1.0 - x));
        best = best.min(e1 + e2);
    }
    best
}

/// `∫_box Ω_caps(p) dp` for boxes of a soup's local frame (see [`Soup::cap_integrator`]).
///
/// # Tolerance
/// Far cap-tree nodes (local expansions) and cap triangles away from the box
/// (Gauss–Legendre on the box) have a-priori bounds that add up to at most
/// [`crate::CAP_TOLERANCE`] (winding units × box volume). Each cap triangle touching or near
/// the box adds at most `1e-12` more: half a-priori (Gauss–Legendre on its parts beyond 4× the
/// box), half estimated (the adaptive exchanged integral of the rest; the estimate is capped
/// by 4000 rule applications, which can run out where a box edge runs nearly along the
/// triangle).
pub struct CapIntegrator<'s> {
    field: &'s CapField,
    binom: Vec<f64>,
    pub(crate) gl: Vec<(Vec<f64>, Vec<f64>)>,
    tri_rule: Vec<(f64, f64, f64)>,
}

impl Soup {
    /// The integrator of the cap term over boxes (the cap part of exact volume fractions).
    pub fn cap_integrator(&self) -> CapIntegrator<'_> {
        CapIntegrator::for_field(self.cap_field())
    }
}

impl<'s> CapIntegrator<'s> {
    pub(crate) fn for_field(field: &'s CapField) -> CapIntegrator<'s> {
        let s = BINOM_STRIDE;
        let mut binom = vec![0.0; s * s];
        for n in 0..s {
            binom[n * s] = 1.0;
            for k in 1..=n {
                binom[n * s + k] =
                    binom[(n - 1) * s + k - 1] + if k < n { binom[(n - 1) * s + k] } else { 0.0 };
            }
        }
        CapIntegrator {
            field,
            binom,
            gl: (0..=Q_FAR)
                .map(|q| {
                    if q == 0 {
                        (vec![], vec![])
                    } else {
                        gauss_legendre01(q)
                    }
                })
                .collect(),
            tri_rule: triangle_rule(TRIANGLE_RULE),
        }
    }
}

impl CapIntegrator<'_> {
    /// True when the soup is closed (the cap term is zero).
    pub fn is_empty(&self) -> bool {
        self.field.is_empty()
    }

    /// `∫_box Σ_caps Ω_T(p) dp` in radians × volume, `b` in the soup's local frame, within
    /// `4π · CAP_TOLERANCE · volume` for the a-priori parts (see the module documentation).
    pub fn box_integral(&self, b: &BBox3) -> f64 {
        if self.field.is_empty() {
            return 0.0;
        }
        let vol = b.size().x * b.size().y * b.size().z;
        let mut scratch = Vec::new();
        self.box_average(b, &mut scratch) * vol
    }

    /// `∫_cell Σ_caps Ω_T` (radians × volume) for every cell between the given planes
    /// (local frame), index `(k·ny + j)·nx + i`: blocks of cells share tensor Chebyshev
    /// interpolants of the triangles far from them (`blocks.rs`), single cells take the
    /// rest as [`Self::box_integral`] does, within the same tolerance.
    /// Parallel, and the same for any number of threads.
    pub fn grid_integrals(&self, xs: &[f64], ys: &[f64], zs: &[f64]) -> Vec<f64> {
        self.grid_integrals_where(xs, ys, zs, &|_| true)
    }

    /// [`Self::grid_integrals`] for the cells `c` with `keep(c)` only; the others are 0 and
    /// cost nothing beyond the test (blocks without a kept cell are skipped). A kept cell's
    /// value does not depend on which others are kept.
    pub fn grid_integrals_where(
        &self,
        xs: &[f64],
        ys: &[f64],
        zs: &[f64],
        keep: &(dyn Fn(usize) -> bool + Sync),
    ) -> Vec<f64> {
        let mut v = self.cell_averages_where([xs, ys, zs], keep);
        let (nx, ny) = (xs.len() - 1, ys.len() - 1);
        for (s, value) in v.iter_mut().enumerate() {
            let (i, j, k) = (s % nx, (s / nx) % ny, s / (nx * ny));
            *value *= (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j]) * (zs[k + 1] - zs[k]);
        }
        v
    }

    pub(crate) fn field(&self) -> &CapField {
        self.field
    }

    /// The box average (radians) of the cap field, from the root of the cap tree down.
    fn box_average(&self, b: &BBox3, scratch: &mut Vec<f64>) -> f64 {
        let budget = 4.0 * PI * CAP_TOLERANCE / self.field.total_area.max(f64::MIN_POSITIVE);
        let center = b.center();
        let half = 0.5 * b.size();
        let rho_t = half.length();
        let mut total = 0.0;
        let mut stack = vec![0];
        while let Some(k) = stack.pop() {
            let node = &self.field.nodes[k];
            let d = center.distance(node.center);
            if let Some((pm, pl, _)) = cheapest_orders(
                node.area,
                node.radius,
                rho_t,
                d,
                budget * node.area,
                PL_MAX,
                true,
            ) {
                total += self.far_average(k, center - node.center, half, pm, pl, scratch);
                continue;
            }
            match node.children {
                Some((l, r)) => {
                    stack.push(r);
                    stack.push(l);
                }
                None => {
                    let (s, e) = node.range;
                    for t in &self.field.tris[s..e] {
                        total += self.triangle_average(t, b, budget * tri_area(t));
                    }
                }
            }
        }
        total
    }

    /// Box average of node `k`'s multipole field: `Σ_β M_β Σ_{γ even} C(β+γ, γ)
    /// a_{β+γ}(r) μ_γ`, `μ_γ = Π h_i^{γ_i}/(γ_i + 1)`.
    fn far_average(
        &self,
        k: usize,
        r: DVec3,
        half: DVec3,
        pm: usize,
        pl: usize,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let node = &self.field.nodes[k];
        taylor_inverse_distance(r, pm + 1 + pl, scratch);
        let s = BINOM_STRIDE;
        let c = |n: usize, k: usize| self.binom[n * s + k];
        // Averages of x^g over [−h, h] (even g): h^g/(g + 1).
        let mu_axis = |h: f64| -> [f64; PL_MAX + 1] {
            let mut m = [0.0; PL_MAX + 1];
            let mut p = 1.0;
            for (g, v) in m.iter_mut().enumerate() {
                *v = p / (g as f64 + 1.0);
                p *= h;
            }
            m
        };
        let (mx, my, mz) = (mu_axis(half.x), mu_axis(half.y), mu_axis(half.z));
        let mut total = 0.0;
        for mb in 1..=pm + 1 {
            for_degree(mb, |a, b, cc| {
                let m = node.moments[idx(a, b, cc)];
                if m == 0.0 {
                    return;
                }
                let mut inner = 0.0;
                for gx in (0..=pl).step_by(2) {
                    for gy in (0..=pl - gx).step_by(2) {
                        for gz in (0..=pl - gx - gy).step_by(2) {
                            inner += c(a + gx, gx)
                                * c(b + gy, gy)
                                * c(cc + gz, gz)
                                * scratch[idx(a + gx, b + gy, cc + gz)]
                                * mx[gx]
                                * my[gy]
                                * mz[gz];
                        }
                    }
                }
                total += m * inner;
            });
        }
        total
    }

    /// Box average of one triangle's solid angle: Gauss–Legendre when orders `≤ Q_FAR` per
    /// axis meet `target`; else (the triangle touches or is near the box) the parts of it
    /// outside the box grown [`NEAR`] times by Gauss–Legendre, shell by shell, and the rest
    /// by the exchanged integral, within `4π · ADAPTIVE_TARGET` together.
    pub(crate) fn triangle_average(&self, t: &[DVec3; 3], b: &BBox3, target: f64) -> f64 {
        let center = b.center();
        let half = 0.5 * b.size();
        let dist_c = point_triangle_distance(t[0], t[1], t[2], center);
        let area = tri_area(t);
        if dist_c > 1.1 * half.length()
            && let Some(q) = gl_orders(
                area,
                Clearance {
                    centre: dist_c,
                    boxed: triangle_box_distance(t, b),
                },
                half,
                target,
                Q_FAR,
            )
        {
            return self.gl_average(t, b, q);
        }
        let vol = b.size().x * b.size().y * b.size().z;
        let n = (t[1] - t[0]).cross(t[2] - t[0]); // twice the vector area
        // Half the target goes to the parts of the triangle outside the box grown NEAR times:
        // Gauss–Legendre on the box, shell by shell (grown 2×, 4×, … more), each sub-triangle
        // with its own a-priori order — there the exchanged integrand would lose digits to
        // the cancellation between the box corners. The other half to the exchanged integral
        // of the rest.
        let tol = 4.0 * PI * ADAPTIVE_TARGET; // box-average radians
        let mut far_sum = 0.0;
        let mut near = Vec::new();
        let mut rest = vec![vec![t[0], t[1], t[2]]];
        let reach = t
            .iter()
            .map(|v| (*v - center).abs() / half.max(DVec3::splat(f64::MIN_POSITIVE)))
            .fold(0.0, |m: f64, v| m.max(v.max_element()));
        let mut k = NEAR;
        for _ in 0..60 {
            if k >= reach {
                break;
            }
            k *= 2.0;
        }
        // Shells from the outside in: `k` halves down to NEAR.
        while !rest.is_empty() {
            let shell = BBox3::new(center - k * half, center + k * half);
            let mut inner = Vec::new();
            for poly in rest.drain(..) {
                for piece in split_by_box(poly, &shell) {
                    let c = piece.iter().copied().sum::<DVec3>() / piece.len() as f64;
                    if (0..3).all(|a| c[a] >= shell.min[a] && c[a] <= shell.max[a]) {
                        inner.push(piece);
                        continue;
                    }
                    for s in fan(&piece) {
                        let a = tri_area(&s);
                        let d = point_triangle_distance(s[0], s[1], s[2], center);
                        let clear = Clearance {
                            centre: d,
                            boxed: triangle_box_distance(&s, b),
                        };
                        match gl_orders(a, clear, half, 0.5 * tol * a / area, Q_FAR) {
                            Some(q) => far_sum += self.gl_average(&s, b, q),
                            None => near.push(s.to_vec()),
                        }
                    }
                }
            }
            if k <= NEAR {
                near.extend(inner);
                break;
            }
            rest = inner;
            k *= 0.5;
        }
        if near.is_empty() {
            return far_sum;
        }
        let f = |x: DVec3| {
            let (g, mag) = box_field(b, x);
            (n.dot(g), n.length() * mag)
        };
        // Split by the box's six face planes: on each piece the box field is analytic inside,
        // singular only at piece corners where box edges pierce it.
        let tris: Vec<[DVec3; 3]> = near
            .into_iter()
            .flat_map(|poly| split_by_box(poly, b))
            .flat_map(|poly| fan(&poly))
            .collect();
        far_sum + self.adaptive(&tris, &f, n.length(), 0.5 * tol * vol) / vol
    }

    /// The `qx·qy·qz`-point Gauss–Legendre box average of `t`'s solid angle (`q = [qx, qy,
    /// qz]`, orders per axis).
    pub(crate) fn gl_average(&self, t: &[DVec3; 3], b: &BBox3, q: [usize; 3]) -> f64 {
        let rule = q.map(|n| (&self.gl[n].0[..], &self.gl[n].1[..]));
        crate::batch::tensor_rule_sum(t, b.min, b.size(), rule)
    }

    /// `∫` of `f` over sub-triangles of a triangle whose doubled area is `scale`, in the
    /// triangle's unit parameters (`f` carries the doubled vector area): globally adaptive,
    /// always splitting the piece with the largest estimated error (a rule on the piece
    /// against the rule on its four midpoint children) until the estimates add up to `tol`
    /// or the evaluation budget is spent.
    fn adaptive(
        &self,
        pieces: &[[DVec3; 3]],
        f: &impl Fn(DVec3) -> (f64, f64),
        scale: f64,
        tol: f64,
    ) -> f64 {
        // (value, rounding magnitude) of the rule on a piece.
        let rule = |t: &[DVec3; 3]| -> (f64, f64) {
            let [a, b, c] = *t;
            let jac = (b - a).cross(c - a).length() / scale;
            let (mut v, mut m) = (0.0, 0.0);
            for &(u, vv, w) in &self.tri_rule {
                let (fv, fm) = f(a + u * (b - a) + vv * (c - a));
                v += w * fv;
                m += w * fm;
            }
            (v * jac, m * jac)
        };
        let children = |t: &[DVec3; 3]| {
            let [a, b, c] = *t;
            let (ab, bc, ca) = (0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a));
            [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        };
        let mut work: Vec<Piece> = Vec::new();
        let mut evals = 0usize;
        let assess = |t: [DVec3; 3], whole: f64, evals: &mut usize| {
            let kids = children(&t);
            let r = [
                rule(&kids[0]),
                rule(&kids[1]),
                rule(&kids[2]),
                rule(&kids[3]),
            ];
            *evals += 4;
            let v = r.map(|x| x.0);
            let sum: f64 = v.iter().sum();
            let noise = ROUNDING * r.iter().map(|x| x.1).sum::<f64>();
            ((sum - whole).abs(), sum, t, v, noise)
        };
        for t in pieces {
            let whole = rule(t).0;
            work.push(assess(*t, whole, &mut evals));
        }
        while evals < ADAPTIVE_BUDGET {
            let err: f64 = work.iter().map(|w| w.0).sum();
            // Differences below the rounding of the box field (both rules') are noise.
            let noise: f64 = work.iter().map(|w| w.4).sum();
            if err <= tol.max(2.0 * noise) {
                break;
            }
            let (k, _) = work
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.0.total_cmp(&b.1.0))
                .expect("non-empty");
            let (_, _, t, v, _) = work.swap_remove(k);
            for (kid, value) in children(&t).into_iter().zip(v) {
                work.push(assess(kid, value, &mut evals));
            }
        }
        work.iter().map(|w| w.1).sum()
    }
}

/// A piece of the adaptive exchanged integral: (error estimate, refined value, the piece,
/// its children's values, rounding estimate).
type Piece = (f64, f64, [DVec3; 3], [f64; 4], f64);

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

/// Gauss–Legendre orders per axis, `[qx, qy, qz]` each at most `q_max`, whose per-axis
/// error bounds (the terms of [`gl_bound`], one per axis: the tensor rule's error is at most
/// the sum of its one-dimensional rules' errors, their weights being positive and summing to
/// one) add up to at most `target`, with the fewest points `qx·qy·qz` (ties: the first in
/// the order x, then y, then z ascending). `None` when no orders up to `q_max` meet it. A
/// thin box needs fewer points across than along: the error of each axis scales with its
/// half-width over the distance.
pub(crate) fn gl_orders(
    area: f64,
    clear: Clearance,
    half: DVec3,
    target: f64,
    q_max: usize,
) -> Option<[usize; 3]> {
    let q_max = q_max.min(Q_FAR);
    // err[axis][q − 1]: the axis's bound at order q, the best of the ellipses.
    let mut err = [[f64::INFINITY; Q_FAR]; 3];
    for (axis, row) in err.iter_mut().enumerate() {
        let coef = RHOS.map(|rho| gl_factor(area, clear, half, axis, rho).unwrap_or(f64::INFINITY));
        let mut pow = [1.0f64; RHOS.len()]; // ρ^{−2q}
        for e in row.iter_mut().take(q_max) {
            for (p, rho) in pow.iter_mut().zip(&RHOS) {
                *p /= rho * rho;
            }
            *e = coef
                .iter()
                .zip(&pow)
                .map(|(c, p)| c * p)
                .fold(f64::INFINITY, f64::min);
        }
    }
    fewest_points(|axis, q| err[axis][q - 1], 1, q_max, target)
}

/// The orders `[ox, oy, oz]`, each in `lo..=hi`, whose errors `err(axis, order)` (each
/// decreasing in its order) add up to at most `target`, with the fewest points `ox·oy·oz`
/// (ties: the first in the order x, then y, then z ascending); `None` when not even the
/// highest orders meet it, or the range is empty.
pub(crate) fn fewest_points(
    err: impl Fn(usize, usize) -> f64,
    lo: usize,
    hi: usize,
    target: f64,
) -> Option<[usize; 3]> {
    if lo > hi || (0..3).map(|axis| err(axis, hi)).sum::<f64>() > target {
        return None;
    }
    let mut best: Option<([usize; 3], usize)> = None;
    for ox in lo..=hi {
        let ex = err(0, ox);
        if ex > target || best.is_some_and(|(_, n)| ox * lo * lo >= n) {
            continue;
        }
        for oy in lo..=hi {
            let exy = ex + err(1, oy);
            if exy > target || best.is_some_and(|(_, n)| ox * oy * lo >= n) {
                continue;
            }
            if let Some(oz) = (lo..=hi).find(|&o| exy + err(2, o) <= target)
                && best.is_none_or(|(_, n)| ox * oy * oz < n)
            {
                best = Some(([ox, oy, oz], ox * oy * oz));
            }
        }
    }
    best.map(|(o, _)| o)
}

/// Radii of the Bernstein ellipses tried by `gl_bound`.
pub(crate) const RHOS: [f64; 9] = [1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0];

/// What is known of how far a triangle is from a box (half-widths `half`), for the
/// analyticity bounds: its distance from the box's centre, and from the box itself
/// (`−∞` when not computed). Both give lower bounds on its distance from the box grown
/// along one axis; the larger counts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Clearance {
    /// Distance from the box's centre.
    pub(crate) centre: f64,
    /// Distance from the closed box (see `geom::triangle_box_distance`).
    pub(crate) boxed: f64,
}

impl Clearance {
    /// Only the distance from the centre is known.
    #[cfg(test)]
    pub(crate) fn from_centre(centre: f64) -> Clearance {
        Clearance {
            centre,
            boxed: f64::NEG_INFINITY,
        }
    }

    /// A lower bound on the distance to the box grown by `ext` on both sides along `axis`:
    /// its points are within the grown half-diagonal of the centre, and within `ext` of
    /// the box.
    pub(crate) fn gap(self, half: DVec3, axis: usize, ext: f64) -> f64 {
        let mut reach = half;
        reach[axis] += ext;
        (self.centre - reach.length()).max(self.boxed - ext)
    }
}

/// `M = area (d + t)/(d² − t²)^{3/2}`, a bound on the solid angle of a triangle (or set of
/// triangles) of area `area` where coordinate `axis` is complex in the Bernstein ellipse
/// `E_ρ` of the box's interval (imaginary part up to `t`, real part reaching `ext` beyond the
/// box) and the others are real in the box, `d` the clearance's lower bound on the distance
/// from the triangles to those real parts; `None` when the ellipse may reach them (`d ≤
/// t`). (`|(y − x)·(y − x)| ≥ |y − Re x|² − t²` bounds the kernel `n·(y − x)/|y − x|³`.)
pub(crate) fn ellipse_bound(
    area: f64,
    clear: Clearance,
    half: DVec3,
    axis: usize,
    rho: f64,
) -> Option<f64> {
    let h = half[axis];
    let ext = h * (0.5 * (rho + 1.0 / rho) - 1.0);
    let t = h * 0.5 * (rho - 1.0 / rho);
    let d = clear.gap(half, axis, ext);
    if d <= t {
        return None;
    }
    Some(area * (d + t) / (d * d - t * t).powf(1.5))
}

/// `(32/15) M ρ²/(ρ² − 1)` of `gl_bound` for one axis and ellipse, if it applies.
fn gl_factor(area: f64, clear: Clearance, half: DVec3, axis: usize, rho: f64) -> Option<f64> {
    ellipse_bound(area, clear, half, axis, rho)
        .map(|m| 32.0 / 15.0 * m * rho * rho / (rho * rho - 1.0))
}

/// A convex polygon cut by the six face planes of `b`.
fn split_by_box(poly: Vec<DVec3>, b: &BBox3) -> Vec<Vec<DVec3>> {
    let mut pieces = vec![poly];
    for axis in 0..3 {
        for plane in [b.min[axis], b.max[axis]] {
            pieces = pieces
                .into_iter()
                .flat_map(|poly| split(&poly, axis, plane))
                .collect();
        }
    }
    pieces
}

/// A convex polygon as a fan of non-degenerate triangles (orientation kept).
fn fan(poly: &[DVec3]) -> Vec<[DVec3; 3]> {
    (1..poly.len() - 1)
        .map(|k| [poly[0], poly[k], poly[k + 1]])
        .filter(|[a, b, c]| (*b - *a).cross(*c - *a).length() > 0.0)
        .collect()
}

/// The parts of a convex polygon below and above the plane `x[axis] = plane` (empty parts
/// and parts of fewer than three vertices left out), which cover it once. The points in
/// the plane (corners there and cut points) belong to both parts: a polygon across the
/// plane has two, the ends of its cut. More means the polygon is so nearly parallel to the
/// plane that its corners in the plane, off one line by rounding, span an area the two
/// parts would both count (a cone cap whose apex rounds one ulp off a cell face, split by
/// the other faces first); such a polygon stays one part, as does one lying in the plane
/// (a cap triangle in a box face) or touching it from one side only.
fn split(poly: &[DVec3], axis: usize, plane: f64) -> Vec<Vec<DVec3>> {
    let strictly_below = poly.iter().any(|p| p[axis] < plane);
    let strictly_above = poly.iter().any(|p| p[axis] > plane);
    if !(strictly_below && strictly_above) {
        return vec![poly.to_vec()];
    }
    let mut below = Vec::new();
    let mut above = Vec::new();
    let mut shared = 0;
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (dp, dq) = (p[axis] - plane, q[axis] - plane);
        if dp <= 0.0 {
            below.push(p);
        }
        if dp >= 0.0 {
            above.push(p);
        }
        if dp == 0.0 {
            shared += 1;
        }
        if (dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0) {
            let mut x = p + (q - p) * (dp / (dp - dq));
            x[axis] = plane;
            below.push(x);
            above.push(x);
            shared += 1;
        }
    }
    if shared > 2 {
        return vec![poly.to_vec()];
    }
    [below, above]
        .into_iter()
        .filter(|v| v.len() >= 3)
        .collect()
}

pub(crate) fn tri_area(t: &[DVec3; 3]) -> f64 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()
}

/// Error bound (radians) of the Gauss–Legendre box average of a triangle's solid angle with
/// `q[axis]` points along each axis, for a triangle of area `area` at distance `dist_c` from
/// the centre of a box of half-widths `half`: the sum over axes of `(32/15) M ρ^{2−2q}/(ρ² −
/// 1)` (Trefethen's Thm. 19.3 for the average over an interval, whose `n + 1` points are
/// our `q`) with `M` the bound `area (d + t)/(d² − t²)^{3/2}` of the field for points whose
/// coordinate along that axis is complex in the Bernstein ellipse `E_ρ` (imaginary part `t`,
/// the real box extended to distance `d` from the triangle), `ρ` chosen per axis. (The
/// reference for [`gl_orders`], which computes the same.)
#[cfg(test)]
fn gl_bound(area: f64, dist_c: f64, half: DVec3, q: [usize; 3]) -> f64 {
    (0..3)
        .map(|axis| {
            RHOS.iter()
                .filter_map(|&rho| {
                    gl_factor(area, Clearance::from_centre(dist_c), half, axis, rho)
                        .map(|m| m * rho.powi(-2 * q[axis] as i32))
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum()
}

/// `g(x) = ∫_box (x − p)/|x − p|³ dp`, the field of a uniform box (the classical closed form
/// for a rectangular prism: for each corner, `Y ln(Z + r) + Z ln(Y + r) − X atan(YZ/(Xr))`
/// and its cyclic versions, with alternating signs).
pub(crate) fn box_field(b: &BBox3, x: DVec3) -> (DVec3, f64) {
    pulp::Arch::new().dispatch(BoxField { b, x })
}

// One lane per corner of the box.
const _: () = assert!(LANES == 8);

struct BoxField<'b> {
    b: &'b BBox3,
    x: DVec3,
}

impl pulp::WithSimd for BoxField<'_> {
    type Output = (DVec3, f64);

    /// The eight corners in lanes, summed in their order (`x` slowest, `z` fastest).
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> (DVec3, f64) {
        let BoxField { b, x } = self;
        let corner = |l: usize| {
            let pick = |bit: usize, lo: f64, hi: f64| if l & bit == 0 { lo } else { hi };
            DVec3::new(
                pick(4, b.min.x, b.max.x),
                pick(2, b.min.y, b.max.y),
                pick(1, b.min.z, b.max.z),
            ) - x
        };
        let corners: [DVec3; LANES] = std::array::from_fn(corner);
        let (px, py, pz) = (
            corners.map(|c| c.x),
            corners.map(|c| c.y),
            corners.map(|c| c.z),
        );
        let r: [f64; LANES] =
            std::array::from_fn(|l| (px[l] * px[l] + py[l] * py[l] + pz[l] * pz[l]).sqrt());
        let rest = |u: &[f64; LANES], v: &[f64; LANES]| -> [f64; LANES] {
            std::array::from_fn(|l| u[l] * u[l] + v[l] * v[l])
        };
        let (lx, ly, lz) = (
            log_plus_lanes(px, r, rest(&py, &pz)),
            log_plus_lanes(py, r, rest(&px, &pz)),
            log_plus_lanes(pz, r, rest(&px, &py)),
        );
        let (ax, ay, az) = (
            u_atan_lanes(px, py, pz, r),
            u_atan_lanes(py, pz, px, r),
            u_atan_lanes(pz, px, py, r),
        );
        let term = |c1: f64, l1: f64, c2: f64, l2: f64| {
            (if c1 == 0.0 { 0.0 } else { c1 * l1 }) + (if c2 == 0.0 { 0.0 } else { c2 * l2 })
        };
        let mut g = DVec3::ZERO;
        let mut mag = 0.0;
        for l in 0..LANES {
            // Inclusion–exclusion over the corners, with the sign that makes g point away
            // from the box far from it (checked against brute force in the tests).
            let s = if l.count_ones() % 2 == 1 { 1.0 } else { -1.0 };
            let c = DVec3::new(
                term(py[l], lz[l], pz[l], ly[l]) - ax[l],
                term(pz[l], lx[l], px[l], lz[l]) - ay[l],
                term(px[l], ly[l], py[l], lx[l]) - az[l],
            );
            g += s * c;
            mag += r[l] * (1.0 + lx[l].abs() + ly[l].abs() + lz[l].abs());
        }
        (g, mag)
    }
}

/// `ln(u + r)` per lane, `r = |(u, v, w)|`, `rest = v² + w²`, without cancellation for
/// `u < 0`.
#[inline(always)]
fn log_plus_lanes(u: [f64; LANES], r: [f64; LANES], rest: [f64; LANES]) -> [f64; LANES] {
    let arg: [f64; LANES] = std::array::from_fn(|l| {
        if u[l] >= 0.0 {
            u[l] + r[l]
        } else if rest[l] > 0.0 {
            rest[l] / (r[l] - u[l])
        } else {
            1.0
        }
    });
    let ln = ln_lanes(arg);
    std::array::from_fn(|l| {
        if u[l] >= 0.0 || rest[l] > 0.0 {
            ln[l]
        } else {
            0.0 // only ever multiplied by a zero coefficient
        }
    })
}

/// `u · atan(v w/(u r))` per lane, 0 where `u` or `r` is 0.
#[inline(always)]
fn u_atan_lanes(
    u: [f64; LANES],
    v: [f64; LANES],
    w: [f64; LANES],
    r: [f64; LANES],
) -> [f64; LANES] {
    let zero = |l: usize| u[l] == 0.0 || r[l] == 0.0;
    let q: [f64; LANES] = std::array::from_fn(|l| {
        if zero(l) {
            0.0
        } else {
            v[l] * w[l] / (u[l] * r[l])
        }
    });
    let angle = atan2_lanes(q, [1.0; LANES]);
    std::array::from_fn(|l| if zero(l) { 0.0 } else { u[l] * angle[l] })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::solid_angle;

    /// The field of a box, one corner at a time in scalar arithmetic with libm (the lanes'
    /// reference).
    fn box_field_scalar(b: &BBox3, x: DVec3) -> (DVec3, f64) {
        let mut g = DVec3::ZERO;
        let mut mag = 0.0;
        for (i, cx) in [b.min.x, b.max.x].into_iter().enumerate() {
            for (j, cy) in [b.min.y, b.max.y].into_iter().enumerate() {
                for (k, cz) in [b.min.z, b.max.z].into_iter().enumerate() {
                    // Inclusion–exclusion over the corners, with the sign that makes g point away
                    // from the box far from it (checked against brute force in the tests).
                    let s = if (i + j + k) % 2 == 1 { 1.0 } else { -1.0 };
                    let (px, py, pz) = (cx - x.x, cy - x.y, cz - x.z);
                    let r = (px * px + py * py + pz * pz).sqrt();
                    let lx = log_plus(px, r, py * py + pz * pz);
                    let ly = log_plus(py, r, px * px + pz * pz);
                    let lz = log_plus(pz, r, px * px + py * py);
                    let at = |u: f64, v: f64, w: f64| {
                        if u == 0.0 || r == 0.0 {
                            0.0
                        } else {
                            u * (v * w / (u * r)).atan()
                        }
                    };
                    let term = |c1: f64, l1: f64, c2: f64, l2: f64| {
                        (if c1 == 0.0 { 0.0 } else { c1 * l1 })
                            + (if c2 == 0.0 { 0.0 } else { c2 * l2 })
                    };
                    let c = DVec3::new(
                        term(py, lz, pz, ly) - at(px, py, pz),
                        term(pz, lx, px, lz) - at(py, pz, px),
                        term(px, ly, py, lx) - at(pz, px, py),
                    );
                    g += s * c;
                    mag += r * (1.0 + lx.abs() + ly.abs() + lz.abs());
                }
            }
        }
        (g, mag)
    }

    /// `ln(u + r)` with `r = |(u, v, w)|`, `rest = v² + w²`, without cancellation for `u < 0`.
    fn log_plus(u: f64, r: f64, rest: f64) -> f64 {
        if u >= 0.0 {
            (u + r).ln()
        } else if rest > 0.0 {
            (rest / (r - u)).ln()
        } else {
            0.0 // only ever multiplied by a zero coefficient
        }
    }

    /// Points far from, near, on the faces, edges and corners of, and inside boxes of
    /// several shapes: the lanes' field within rounding of the scalar one.
    #[test]
    fn box_field_lanes_agree_with_the_scalar_field() {
        let mut next = crate::testing::uniform(21);
        for _ in 0..200 {
            let min = DVec3::new(next(), next(), next()) - DVec3::splat(0.5);
            let size = DVec3::new(next(), next(), next()) * 2.0 + DVec3::splat(1e-3);
            let b = BBox3::new(min, min + size);
            let mut points: Vec<DVec3> = (0..20)
                .map(|_| min + DVec3::new(next(), next(), next()) * size * 3.0 - size)
                .collect();
            points.extend([
                b.min,
                b.max,
                DVec3::new(b.min.x, b.max.y, b.min.z),
                b.center(),
            ]);
            points.push(DVec3::new(b.min.x, b.center().y, b.center().z));
            points.push(DVec3::new(b.min.x, b.min.y, b.center().z));
            points.push(b.center() + DVec3::new(100.0 * size.x, 0.0, 0.0));
            for x in points {
                let (g, mag) = box_field(&b, x);
                // The dispatched and the baseline code give the same bits.
                let (g_base, mag_base) =
                    pulp::WithSimd::with_simd(BoxField { b: &b, x }, pulp::Scalar::new());
                assert_eq!(g, g_base);
                assert!(mag.to_bits() == mag_base.to_bits() || mag.is_nan());
                let (want, want_mag) = box_field_scalar(&b, x);
                // At a corner `mag` is NaN in both (0 · ∞ there) and `g` finite: its terms are
                // about the distances to the other corners.
                let scale = if want_mag.is_finite() {
                    want_mag
                } else {
                    8.0 * (b.max - b.min).length()
                };
                let tol = 1e-14 * scale.max(f64::MIN_POSITIVE);
                assert!(
                    (g - want).abs().max_element() <= tol,
                    "{b:?} at {x}: {g} vs {want}"
                );
                assert!(
                    (mag - want_mag).abs() <= tol || (mag.is_nan() && want_mag.is_nan()),
                    "{mag} vs {want_mag}"
                );
            }
        }
    }

    /// `∫_box Ω_T` by a brute-force 24³ Gauss rule, for a triangle well away from the box.
    fn brute(t: &[DVec3; 3], b: &BBox3) -> f64 {
        brute_average(t, b, 24) * b.size().x * b.size().y * b.size().z
    }

    /// The box average of `Ω_T` by an `n³`-point Gauss rule.
    fn brute_average(t: &[DVec3; 3], b: &BBox3, n: usize) -> f64 {
        let (x, w) = gauss_legendre01(n);
        let mut s = 0.0;
        for (xi, wi) in x.iter().zip(&w) {
            for (yj, wj) in x.iter().zip(&w) {
                for (zk, wk) in x.iter().zip(&w) {
                    let p = b.min + DVec3::new(*xi, *yj, *zk) * b.size();
                    s += wi * wj * wk * solid_angle(t[0], t[1], t[2], p);
                }
            }
        }
        s
    }

    /// The order triple up to `q_max` with the fewest points whose bound meets `target`, by
    /// trying them all (ties: the first in x, y, z ascending order, as `gl_orders`).
    fn cheapest_by_search(
        area: f64,
        dist: f64,
        half: DVec3,
        target: f64,
        q_max: usize,
    ) -> Option<[usize; 3]> {
        let mut best: Option<([usize; 3], usize)> = None;
        for qx in 1..=q_max {
            for qy in 1..=q_max {
                for qz in 1..=q_max {
                    let n = qx * qy * qz;
                    if gl_bound(area, dist, half, [qx, qy, qz]) <= target
                        && best.is_none_or(|(_, m)| n < m)
                    {
                        best = Some(([qx, qy, qz], n));
                    }
                }
            }
        }
        best.map(|(q, _)| q)
    }

    // The parts of splits cover the polygon once: their areas add up to its area for
    // triangles across the plane, touching it at a corner or an edge, lying in it, and
    // nearly in it (corners in the plane, one a tiny height off: a cone cap whose apex
    // rounds one ulp off a cell face), split by a plane of x and then of z.
    #[test]
    fn split_parts_cover_the_polygon_once() {
        let poly_area = |p: &[DVec3]| -> f64 { fan(p).iter().map(tri_area).sum() };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for case in 0..4000 {
            let mut t = [0; 3].map(|_| DVec3::new(next(), next(), next()));
            let plane = 0.1;
            // Corners in the plane, and the others across it, on one side, or a hair off.
            let on = case % 4;
            for v in t.iter_mut().take(on) {
                v.z = plane;
            }
            if case % 3 == 0 {
                for v in t.iter_mut().skip(on) {
                    v.z = plane + 1e-17 * next().signum();
                }
            }
            let whole = poly_area(&t);
            // Across a plane of x first (as the box's faces split in turn): its cut points
            // round into the z plane, so the pieces can have several corners there.
            let x_cut = 0.5 * next();
            let parts: Vec<Vec<DVec3>> = split(&t, 0, x_cut)
                .into_iter()
                .flat_map(|p| split(&p, 2, plane))
                .collect();
            let sum: f64 = parts.iter().map(|p| poly_area(p)).sum();
            assert!(
                (sum - whole).abs() <= 1e-12 * whole.max(1e-300),
                "{t:?}: parts {sum} of {whole}"
            );
            if case % 4 == 0 && case % 3 != 0 {
                // Corners off the plane on both sides (most cases): a real cut, two parts
                // per piece across it, even for triangles a thousandth as wide as long.
                let thin = [t[0], t[1], t[0] + 1e-3 * (t[2] - t[0])];
                let across = thin.iter().any(|v| v.z < plane) && thin.iter().any(|v| v.z > plane);
                if across {
                    assert_eq!(split(&thin, 2, plane).len(), 2, "{thin:?}");
                }
            }
            // Each part on one side, but for rounding: a polygon left whole lies in the
            // plane to within its corners' last bits.
            for p in &parts {
                let off = |below: bool| {
                    p.iter()
                        .map(|v| if below { v.z - plane } else { plane - v.z })
                        .fold(0.0, f64::max)
                };
                assert!(off(true).min(off(false)) <= 1e-15, "{t:?}: part {p:?}");
            }
        }
    }

    // The orders meet the bound with the fewest points, over distances from touching to far,
    // cubic and thin boxes (thin along each axis), and tight and loose targets.
    #[test]
    fn gl_orders_follow_the_bound() {
        for half in [
            DVec3::new(0.1, 0.13, 0.08),
            DVec3::new(0.1, 0.1, 0.01),
            DVec3::new(0.02, 0.1, 0.1),
            DVec3::new(0.1, 0.005, 0.1),
        ] {
            for k in 0..60 {
                let dist = half.length() * (1.0 + 0.1 * k as f64);
                for (area, target) in [(0.01, 1e-14), (1e-4, 1e-17), (0.3, 1e-9)] {
                    let got = gl_orders(area, Clearance::from_centre(dist), half, target, Q_FAR);
                    let want = cheapest_by_search(area, dist, half, target, Q_FAR);
                    assert_eq!(got, want, "{half} {dist} {area}");
                    if let Some(q) = got {
                        assert!(gl_bound(area, dist, half, q) <= target, "{half} {dist}");
                    }
                }
            }
        }
    }

    // The rule with the chosen orders is within its target of a far finer rule, for
    // triangles from 1.25 to 9.5 half-diagonals away (the nearest need the near path at these
    // targets), facing every way, on cubic and thin boxes, at two targets.
    #[test]
    fn gl_orders_reach_their_target() {
        let field = CapField::new(&[]);
        let integ = CapIntegrator::for_field(&field);
        let (mut used, mut thin_across, mut high) = (0, false, false);
        for (bi, size) in [DVec3::new(0.2, 0.26, 0.16), DVec3::new(0.2, 0.2, 0.02)]
            .into_iter()
            .enumerate()
        {
            let b = BBox3::new(DVec3::ZERO, size);
            let half = 0.5 * size;
            for k in 0..12 {
                let dir = DVec3::new(
                    (k as f64 * 1.3).cos(),
                    (k as f64 * 1.3).sin(),
                    0.4 * (k as f64 - 5.5) / 5.5,
                )
                .normalize();
                let c = b.center() + dir * half.length() * (1.25 + 0.75 * k as f64);
                let e1 = dir.any_orthonormal_vector() * 0.08;
                let e2 = dir.cross(e1).normalize() * 0.05 + dir * 0.02;
                let t = [c, c + e1, c + e2];
                let dist = point_triangle_distance(t[0], t[1], t[2], b.center());
                if dist <= 1.1 * half.length() {
                    continue;
                }
                let want = brute_average(&t, &b, 48);
                for target in [1e-13, 1e-15] {
                    let clear = Clearance {
                        centre: dist,
                        boxed: triangle_box_distance(&t, &b),
                    };
                    let Some(q) = gl_orders(tri_area(&t), clear, half, target, Q_FAR) else {
                        continue;
                    };
                    used += 1;
                    thin_across |= bi == 1 && q[2] < q[0];
                    high |= q.iter().any(|&o| o > 8);
                    let got = integ.gl_average(&t, &b, q);
                    assert!(
                        (got - want).abs() <= target,
                        "box {bi}, k {k}, {q:?}: {got} vs {want}"
                    );
                }
            }
        }
        // Orders above the old isotropic limit of 8, and fewer across the thin box.
        assert!(
            used >= 24 && thin_across && high,
            "{used} {thin_across} {high}"
        );
    }

    #[test]
    fn exchanged_integral_matches_brute_force_away_from_the_box() {
        let b = BBox3::new(DVec3::new(0.1, -0.2, 0.3), DVec3::new(0.5, 0.1, 0.9));
        let t = [
            DVec3::new(1.2, 0.0, 0.0),
            DVec3::new(1.5, 0.8, 0.4),
            DVec3::new(1.0, 0.3, 1.2),
        ];
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        let rule = triangle_rule(12);
        let ex: f64 = rule
            .iter()
            .map(|&(u, v, w)| {
                w * n.dot(box_field(&b, t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0])).0)
            })
            .sum();
        let bf = brute(&t, &b);
        assert!((ex - bf).abs() < 1e-11 * bf.abs(), "{ex} vs {bf}");
    }

    /// A flat fan (an octagon of radius 0.4 around `c`) in the plane `x[axis] = c[axis]`.
    fn flat_fan(c: DVec3, axis: usize) -> Vec<[DVec3; 3]> {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let ring = |t: f64| {
            let mut p = c;
            p[u] += 0.4 * t.cos();
            p[v] += 0.4 * t.sin();
            p
        };
        (0..8)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 8.0;
                let b = (k + 1) as f64 * std::f64::consts::TAU / 8.0;
                [c, ring(a), ring(b)]
            })
            .collect()
    }

    #[test]
    fn a_polygon_in_the_cutting_plane_is_one_part() {
        let tri = vec![
            DVec3::new(0.0, 0.0, 0.5),
            DVec3::new(1.0, 0.0, 0.5),
            DVec3::new(0.0, 1.0, 0.5),
        ];
        assert_eq!(split(&tri, 2, 0.5), vec![tri.clone()]);
        assert_eq!(split(&tri, 2, 0.4).len(), 1);
        assert_eq!(split(&tri, 0, 0.5).len(), 2);
        let b = BBox3::new(DVec3::splat(0.0), DVec3::new(1.0, 1.0, 0.5));
        assert_eq!(split_by_box(tri.clone(), &b).len(), 1);
    }

    // A cap lying in a face of the box (an open surface's boundary loop in a grid plane, as
    // in thin_plate_messy at its top cells) once counted twice: the box integral is the limit
    // of boxes whose face approaches the plane, and boxes on the two sides add up. Every
    // axis, both faces, boxes narrower than, straddling and wider than the fan.
    #[test]
    fn a_cap_in_a_box_face_counts_once() {
        for axis in 0..3 {
            let c = DVec3::new(0.1, -0.2, 0.3);
            let fan = flat_fan(c, axis);
            let field = CapField::new(&fan);
            let integ = CapIntegrator::for_field(&field);
            for (offset, width, depth) in [
                (0.0, 0.2, 0.01),
                (0.3, 0.3, 0.05),
                (0.1, 1.2, 0.2),
                (0.55, 0.2, 0.02),
            ] {
                let mut lo = c - DVec3::splat(0.5 * width);
                let mut hi = c + DVec3::splat(0.5 * width);
                lo += DVec3::splat(offset);
                hi += DVec3::splat(offset);
                let (mut below, mut above) = (BBox3::new(lo, hi), BBox3::new(lo, hi));
                below.min[axis] = c[axis] - depth;
                below.max[axis] = c[axis];
                above.min[axis] = c[axis];
                above.max[axis] = c[axis] + depth;
                let mut both = below;
                both.max[axis] = above.max[axis];
                let (b, a, w) = (
                    integ.box_integral(&below),
                    integ.box_integral(&above),
                    integ.box_integral(&both),
                );
                let vol = |x: &BBox3| x.size().x * x.size().y * x.size().z;
                assert!(
                    (b + a - w).abs() <= 1e-9 * vol(&both),
                    "axis {axis}, {offset} {width} {depth}: {b} + {a} vs {w}"
                );
                let mut nearly = below;
                nearly.max[axis] = c[axis] - 1e-9 * depth;
                let n = integ.box_integral(&nearly);
                assert!(
                    (b - n).abs() <= 1e-6 * vol(&below),
                    "axis {axis}, {offset} {width} {depth}: {b} vs {n} a hair below"
                );
            }
        }
    }

    #[test]
    fn box_integrals_match_brute_force_near_and_far() {
        // A small cap-like fan and boxes at several distances, including cut by it.
        let fan: Vec<[DVec3; 3]> = (0..40)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 40.0;
                let b = (k + 1) as f64 * std::f64::consts::TAU / 40.0;
                let ring = |t: f64| DVec3::new(t.cos(), t.sin(), 0.3 * (3.0 * t).sin()) * 0.4;
                [DVec3::new(0.0, 0.0, 0.05), ring(b), ring(a)]
            })
            .collect();
        let field = CapField::new(&fan);
        assert!(!field.nodes.is_empty());
        let integ = CapIntegrator::for_field(&field);
        for (c, h) in [
            (DVec3::new(3.0, 0.5, -1.0), 0.2),
            (DVec3::new(1.0, 0.2, 0.1), 0.15),
            (DVec3::new(0.6, 0.0, 0.0), 0.1),
            (DVec3::new(0.1, 0.1, 0.0), 0.1),
        ] {
            let b = BBox3::new(
                c - DVec3::splat(h),
                c + DVec3::splat(h) * DVec3::new(1.0, 1.3, 0.8),
            );
            let got = integ.box_integral(&b);
            let want: f64 = fan.iter().map(|t| brute(t, &b)).sum();
            let vol = b.size().x * b.size().y * b.size().z;
            if c.length() > 0.9 {
                assert!((got - want).abs() <= 1e-12 * vol, "{c}: {got} vs {want}");
            } else {
                // Brute force is poor across the fan; check additivity over the eight
                // half-size boxes instead (different near/far decisions) and brute force
                // loosely.
                let (lo, mid, hi) = (b.min, b.center(), b.max);
                let mut parts = 0.0;
                for i in 0..8 {
                    let pick = |bit: usize, k: usize| {
                        if i >> bit & 1 == 0 {
                            (lo[k], mid[k])
                        } else {
                            (mid[k], hi[k])
                        }
                    };
                    let (x, y, z) = (pick(0, 0), pick(1, 1), pick(2, 2));
                    parts += integ.box_integral(&BBox3::new(
                        DVec3::new(x.0, y.0, z.0),
                        DVec3::new(x.1, y.1, z.1),
                    ));
                }
                assert!(
                    (got - parts).abs() <= 1e-10 * vol,
                    "{c}: {got} vs {parts} (parts)"
                );
                assert!((got - want).abs() <= 1e-3 * vol, "{c}: {got} vs {want}");
            }
        }
    }
}
