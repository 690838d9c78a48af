//! The caps' solid-angle field `Σ_caps Ω_T(p)`: summed directly when the caps are few, by a
//! multipole treecode (Barill et al. 2018, here in exact-degree Cartesian form with a
//! rigorous truncation bound) when they are many.
//!
//! # The expansion
//! For triangles `T` with normals `n_T` (vector areas) within `ρ` of a centre `c`, and
//! `r = p − c` with `|r| > ρ`,
//!
//! `Σ_T Ω_T(p) = Σ_{|β| ≥ 1} M_β a_β(r)`,  `a_β(r) = ∂^β(1/|r|)/β!`,
//! `M_β = Σ_k β_k Q_{k, β−e_k}`,  `Q_{k,α} = (−1)^{|α|} Σ_T ∫_T n_k (x − c)^α dA`,
//!
//! the Taylor expansion of `n · ∇ (1/|p − x|)` in `x − c`. The moments `Q` are integrated
//! exactly (collapsed Gauss rule of sufficient degree) at the leaves and shifted up the tree
//! exactly; `a_β` comes from the recurrence
//! `m|r|² a_β = −(2m − 1) Σ_i r_i a_{β−e_i} − (m − 1) Σ_i a_{β−2e_i}`, `m = |β|`.
//!
//! # Tolerance
//! Keeping the moments of degree `|α| ≤ P` leaves, for `θ = ρ/|r| < 1` and `S = Σ |T|`,
//!
//! `|error| ≤ (S/|r|²) θ^{P+1} ((P + 2) − (P + 1)θ) / (1 − θ)²` radians,
//!
//! because the degree-`n` term of `1/|r − s|` is `|s|^n P_n(cos γ)/|r|^{n+1}`, whose
//! gradient in `s` is at most `n|s|^{n−1}/|r|^{n+1}` (`n²P_n² + (1 − t²)P_n'² ≤ n²`, tested).
//! Each node is used with the smallest `P ≤ 16` that keeps its bound below its share
//! `S_node/S_total` of [`CAP_TOLERANCE`] · 4π; nodes that cannot are opened. The total
//! error of the cap term is therefore at most [`CAP_TOLERANCE`] in winding-number units.

use glam::DVec3;

use crate::BBox3;
use crate::batch::Batch;
use crate::geom::solid_angle;
use crate::quad::triangle_rule;

/// Largest moment degree kept (`M_β` for `|β| ≤ PMAX + 1`).
pub(crate) const PMAX: usize = 16;
/// Caps at most this many are summed directly at points: at `CAP_TOLERANCE` the treecode
/// pays off only from several hundred on (measured with cone caps of 12 triangles: even at
/// 480 caps; 1800 caps, the tree 1.4× faster; 5000, 3×).
pub(crate) const DIRECT_LIMIT: usize = 512;
/// A node's expansion is used only when it has at most this many terms per triangle of the
/// node (one solid angle costs about as much as 10 terms); else its children, or its
/// triangles directly, are cheaper at the same or better accuracy. (Without this rule the
/// tree was 4× slower than the direct sum at 144 caps.)
pub(crate) const TERMS_PER_TRIANGLE: usize = 10;
/// Triangles per tree leaf.
const LEAF: usize = 8;

/// Absolute error bound of the cap term computed by the treecode and by the lattice
/// evaluation's interpolants, in winding-number units.
pub const CAP_TOLERANCE: f64 = 1e-13;

/// Number of multi-indices of degree at most `n` in three variables.
#[inline]
pub(crate) const fn count(n: usize) -> usize {
    (n + 1) * (n + 2) * (n + 3) / 6
}

/// Position of the multi-index `(a, b, c)` in degree order (degree, then `a` descending,
/// then `b` descending).
#[inline]
pub(crate) const fn idx(a: usize, b: usize, c: usize) -> usize {
    let m = a + b + c;
    let k = m - a;
    m * (m + 1) * (m + 2) / 6 + k * (k + 1) / 2 + (k - b)
}

/// Calls `f(a, b, c)` for every multi-index of degree `m`, in [`idx`] order.
#[inline]
pub(crate) fn for_degree(m: usize, mut f: impl FnMut(usize, usize, usize)) {
    for a in (0..=m).rev() {
        let k = m - a;
        for b in (0..=k).rev() {
            f(a, b, k - b);
        }
    }
}

/// The Taylor coefficients `a_β(r) = ∂^β(1/|r|)/β!` for `|β| ≤ n`, in [`idx`] order.
pub(crate) fn taylor_inverse_distance(r: DVec3, n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.resize(count(n), 0.0);
    let f = r.length_squared();
    let inv_f = 1.0 / f;
    out[0] = inv_f.sqrt();
    for m in 1..=n {
        let c1 = (2 * m - 1) as f64;
        let c2 = (m - 1) as f64;
        let scale = -inv_f / m as f64;
        for_degree(m, |a, b, c| {
            let mut s1 = 0.0;
            let mut s2 = 0.0;
            if a > 0 {
                s1 += r.x * out[idx(a - 1, b, c)];
                if a > 1 {
                    s2 += out[idx(a - 2, b, c)];
                }
            }
            if b > 0 {
                s1 += r.y * out[idx(a, b - 1, c)];
                if b > 1 {
                    s2 += out[idx(a, b - 2, c)];
                }
            }
            if c > 0 {
                s1 += r.z * out[idx(a, b, c - 1)];
                if c > 1 {
                    s2 += out[idx(a, b, c - 2)];
                }
            }
            out[idx(a, b, c)] = scale * (c1 * s1 + c2 * s2);
        });
    }
}

/// All monomials `t^α` for `|α| ≤ n`, in [`idx`] order.
pub(crate) fn monomials(t: DVec3, n: usize, out: &mut Vec<f64>) {
    out.clear();
    out.resize(count(n), 0.0);
    out[0] = 1.0;
    for m in 1..=n {
        for_degree(m, |a, b, c| {
            out[idx(a, b, c)] = if a > 0 {
                out[idx(a - 1, b, c)] * t.x
            } else if b > 0 {
                out[idx(a, b - 1, c)] * t.y
            } else {
                out[idx(a, b, c - 1)] * t.z
            };
        });
    }
}

/// The truncation bound of the module documentation, in radians: a cluster of total area
/// `area` within `rho` of its centre, seen from distance `d`, moments up to degree `p`.
/// Infinite when `d <= rho`.
pub fn multipole_bound(area: f64, rho: f64, d: f64, p: usize) -> f64 {
    if d <= rho {
        return f64::INFINITY;
    }
    let theta = rho / d;
    let pf = p as f64;
    area / (d * d) * theta.powi(p as i32 + 1) * ((pf + 2.0) - (pf + 1.0) * theta)
        / ((1.0 - theta) * (1.0 - theta))
}

/// The smallest order `p ≤ PMAX` with `multipole_bound ≤ target` whose expansion has at most
/// [`TERMS_PER_TRIANGLE`] terms per triangle of the node, if any (the bound decreases with
/// `p`: the largest affordable order is tried first, then bisection).
pub(crate) fn cheapest_order(
    area: f64,
    rho: f64,
    d: f64,
    target: f64,
    tris: usize,
) -> Option<usize> {
    let mut hi = (0..=PMAX)
        .rev()
        .find(|&p| count(p + 1) <= TERMS_PER_TRIANGLE * tris)?;
    if multipole_bound(area, rho, d, hi) > target {
        return None;
    }
    let mut lo = 0;
    // Invariant: the bound holds at `hi`; below `lo` it fails.
    while lo < hi {
        let mid = (lo + hi) / 2;
        if multipole_bound(area, rho, d, mid) <= target {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(hi)
}

/// Binomial coefficients `C(n, k)` for `n ≤ PMAX + 1`, row-major with stride `PMAX + 2`.
fn binomials() -> Vec<f64> {
    let s = PMAX + 2;
    let mut t = vec![0.0; s * s];
    for n in 0..s {
        t[n * s] = 1.0;
        for k in 1..=n {
            t[n * s + k] = t[(n - 1) * s + k - 1] + if k < n { t[(n - 1) * s + k] } else { 0.0 };
        }
    }
    t
}

#[derive(Clone, Debug)]
pub(crate) struct Node {
    pub(crate) center: DVec3,
    pub(crate) radius: f64,
    pub(crate) area: f64,
    /// `M_β` for `|β| ≤ PMAX + 1`, in [`idx`] order (`M_0 = 0`).
    pub(crate) moments: Vec<f64>,
    pub(crate) range: (usize, usize),
    pub(crate) children: Option<(usize, usize)>,
}

/// The caps' solid-angle field.
#[derive(Clone, Debug, Default)]
pub(crate) struct CapField {
    pub(crate) tris: Vec<[DVec3; 3]>,
    pub(crate) nodes: Vec<Node>,
    pub(crate) total_area: f64,
    /// The triangles laid out for the direct sum.
    batch: Batch,
}

impl CapField {
    pub(crate) fn new(caps: &[[DVec3; 3]]) -> CapField {
        let mut field = CapField {
            tris: caps.to_vec(),
            nodes: Vec::new(),
            batch: Batch::default(),
            total_area: caps
                .iter()
                .map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length())
                .sum(),
        };
        if !caps.is_empty() {
            let n = field.tris.len();
            field.build(0, n);
        }
        field.batch = Batch::new(&field.tris);
        field
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    fn build(&mut self, start: usize, end: usize) -> usize {
        let slice = &mut self.tris[start..end];
        let bounds = BBox3::from_points(slice.iter().flatten().copied());
        let center = bounds.center();
        let radius = slice
            .iter()
            .flatten()
            .map(|v| v.distance(center))
            .fold(0.0, f64::max);
        let area = slice
            .iter()
            .map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length())
            .sum();
        let index = self.nodes.len();
        self.nodes.push(Node {
            center,
            radius,
            area,
            moments: Vec::new(),
            range: (start, end),
            children: None,
        });
        if end - start > LEAF {
            let axis = bounds.size().max_position();
            let half = (end - start) / 2;
            let key = |t: &[DVec3; 3]| (t[0] + t[1] + t[2])[axis];
            slice.select_nth_unstable_by(half, |a, b| key(a).total_cmp(&key(b)));
            let left = self.build(start, start + half);
            let right = self.build(start + half, end);
            self.nodes[index].children = Some((left, right));
            let moments = self.shifted_sum(&[left, right], center);
            self.nodes[index].moments = moments;
        } else {
            self.nodes[index].moments = leaf_moments(&self.tris[start..end], center);
        }
        index
    }

    /// The children's moments shifted to `center` and added.
    fn shifted_sum(&self, children: &[usize], center: DVec3) -> Vec<f64> {
        let n = PMAX + 1;
        let bin = binomials();
        let s = PMAX + 2;
        let c = |a: usize, b: usize| bin[a * s + b];
        let mut out = vec![0.0; count(n)];
        let mut delta_pow = Vec::new();
        for &ch in children {
            let node = &self.nodes[ch];
            monomials(center - node.center, n, &mut delta_pow);
            for mb in 1..=n {
                for_degree(mb, |a, b, cc| {
                    let m = node.moments[idx(a, b, cc)];
                    if m == 0.0 {
                        return;
                    }
                    for mg in 0..=(n - mb) {
                        for_degree(mg, |x, y, z| {
                            out[idx(a + x, b + y, cc + z)] += m
                                * c(a + x, x)
                                * c(b + y, y)
                                * c(cc + z, z)
                                * delta_pow[idx(x, y, z)];
                        });
                    }
                });
            }
        }
        out
    }

    /// `Σ_caps Ω_T(p)` in radians, `p` in the local frame, within `4π·CAP_TOLERANCE`.
    pub(crate) fn angle_sum(&self, p: DVec3, scratch: &mut Vec<f64>) -> f64 {
        if self.tris.len() <= DIRECT_LIMIT {
            return self.batch.angle_sum(p);
        }
        self.angle_sum_from(p, &[0], scratch)
    }

    /// The part of [`CapField::angle_sum`] from the subtrees at `roots`.
    pub(crate) fn angle_sum_from(&self, p: DVec3, roots: &[usize], scratch: &mut Vec<f64>) -> f64 {
        let budget =
            4.0 * std::f64::consts::PI * CAP_TOLERANCE / self.total_area.max(f64::MIN_POSITIVE);
        let mut total = 0.0;
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k];
            let d = p.distance(node.center);
            if d > node.radius {
                let target = budget * node.area;
                let (s, e) = node.range;
                if let Some(order) = cheapest_order(node.area, node.radius, d, target, e - s) {
                    total += self.eval_node(k, p - node.center, order, scratch);
                    continue;
                }
            }
            match node.children {
                Some((l, r)) => {
                    stack.push(r);
                    stack.push(l);
                }
                None => {
                    let (s, e) = node.range;
                    total += self.tris[s..e]
                        .iter()
                        .map(|t| solid_angle(t[0], t[1], t[2], p))
                        .sum::<f64>();
                }
            }
        }
        total
    }

    /// `Σ_{1 ≤ |β| ≤ order + 1} M_β a_β(r)` for node `k`.
    pub(crate) fn eval_node(
        &self,
        k: usize,
        r: DVec3,
        order: usize,
        scratch: &mut Vec<f64>,
    ) -> f64 {
        let n = order + 1;
        taylor_inverse_distance(r, n, scratch);
        let m = &self.nodes[k].moments[..count(n)];
        m.iter().zip(scratch.iter()).map(|(a, b)| a * b).sum()
    }
}

/// `M_β` of a leaf's triangles about `center`, by an exact collapsed Gauss rule.
fn leaf_moments(tris: &[[DVec3; 3]], center: DVec3) -> Vec<f64> {
    let p = PMAX;
    let rule = triangle_rule(p / 2 + 1);
    let len = count(p);
    let mut q = [vec![0.0; len], vec![0.0; len], vec![0.0; len]];
    let mut mono = Vec::new();
    for t in tris {
        let e1 = t[1] - t[0];
        let e2 = t[2] - t[0];
        let nv = e1.cross(e2); // twice the vector area; the rule's weights sum to ½
        for &(u, v, w) in &rule {
            let s = t[0] + u * e1 + v * e2 - center;
            monomials(-s, p, &mut mono);
            for k in 0..3 {
                let f = w * nv[k];
                for (qa, ma) in q[k].iter_mut().zip(&mono) {
                    *qa += f * ma;
                }
            }
        }
    }
    let mut m = vec![0.0; count(p + 1)];
    for deg in 1..=p + 1 {
        for_degree(deg, |a, b, c| {
            let mut s = 0.0;
            if a > 0 {
                s += a as f64 * q[0][idx(a - 1, b, c)];
            }
            if b > 0 {
                s += b as f64 * q[1][idx(a, b - 1, c)];
            }
            if c > 0 {
                s += c as f64 * q[2][idx(a, b, c - 1)];
            }
            m[idx(a, b, c)] = s;
        });
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::uniform;

    #[test]
    fn indices_are_dense_and_in_degree_order() {
        let mut seen = vec![false; count(12)];
        let mut k = 0;
        for m in 0..=12 {
            for_degree(m, |a, b, c| {
                assert_eq!(idx(a, b, c), k);
                seen[k] = true;
                k += 1;
            });
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn taylor_coefficients_match_finite_differences_and_the_series() {
        // 1/|r + h| = Σ a_β(r) h^β for |h| < |r|.
        let r = DVec3::new(0.7, -1.1, 0.4);
        let h = DVec3::new(0.05, 0.02, -0.04);
        let mut a = Vec::new();
        let mut mono = Vec::new();
        taylor_inverse_distance(r, 24, &mut a);
        monomials(h, 24, &mut mono);
        let series: f64 = a.iter().zip(&mono).map(|(x, y)| x * y).sum();
        assert!((series - 1.0 / (r + h).length()).abs() < 1e-15);
    }

    #[test]
    fn legendre_gradient_inequality_behind_the_bound() {
        // n² P_n(t)² + (1 − t²) P_n'(t)² ≤ n² on [−1, 1].
        for n in 1..=60usize {
            for k in 0..=400 {
                let t = -1.0 + k as f64 / 200.0;
                let (mut p0, mut p1) = (1.0f64, t);
                for j in 2..=n {
                    let p2 = ((2 * j - 1) as f64 * t * p1 - (j - 1) as f64 * p0) / j as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let dp = if (1.0 - t * t).abs() > 0.0 {
                    n as f64 * (p0 - t * p1) / (1.0 - t * t)
                } else {
                    0.0
                };
                let lhs = (n * n) as f64 * p1 * p1 + (1.0 - t * t) * dp * dp;
                assert!(lhs <= (n * n) as f64 * (1.0 + 1e-12), "n {n} t {t}: {lhs}");
            }
        }
    }

    #[test]
    fn treecode_is_within_its_bound_of_the_direct_sum() {
        let mut next = uniform(3);
        let caps: Vec<[DVec3; 3]> = (0..500)
            .map(|_| {
                let c = DVec3::new(next(), next(), next()) * 4.0;
                let d = || DVec3::new(0.0, 0.0, 0.0);
                let _ = d;
                [
                    c,
                    c + DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.3,
                    c + DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.3,
                ]
            })
            .collect();
        let field = CapField::new(&caps);
        assert!(!field.nodes.is_empty());
        let mut scratch = Vec::new();
        let mut worst: f64 = 0.0;
        for _ in 0..300 {
            let p = DVec3::new(next(), next(), next()) * 6.0 - DVec3::ONE;
            let direct: f64 = caps.iter().map(|t| solid_angle(t[0], t[1], t[2], p)).sum();
            let tree = field.angle_sum_from(p, &[0], &mut scratch);
            worst = worst.max((direct - tree).abs());
        }
        let bound = 4.0 * std::f64::consts::PI * CAP_TOLERANCE;
        // Rounding of the direct sum itself adds ~1e-14 for 500 terms.
        assert!(worst <= bound + 1e-13, "{worst} > {bound}");
    }
}
