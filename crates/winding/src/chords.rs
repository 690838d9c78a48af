//! The chord term: the sum of angles subtended by the chords that pair the open ends.
//!
//! Few chords are summed directly. Many chords (thousands of genuinely open ends) are put in
//! a tree of clusters, each with a far-field (multipole) expansion as in Barill et al. 2018:
//! for a cluster with centre `c` and radius `r` (every chord endpoint within `r` of `c`),
//! and `w = p − c` with `|w| > r`,
//!
//! `Σ ω_i(p) = Im Σ_{m=1}^{∞} A_m / w^m`,   `A_m = −Σ_i ((b_i − c)^m − (a_i − c)^m) / m`,
//!
//! which is exact (principal logarithms, no branch cut: a chord's subtended angle is the
//! principal argument of `(b − p)/(a − p)`). The tree uses the expansion when `r ≤ θ |w|`.
//!
//! # Tolerance
//! With `θ = 0.4` and `P = 32` terms, the truncation error of one cluster is at most
//! `2 n θ^{P+1} / ((P+1)(1 − θ))` radians for its `n` chords: below `1e-14` radians per chord,
//! so `1.6e-15 · K` in winding-number units for `K` chords. Cell averages use the same tree
//! with the rectangle's Taylor moments, truncated at order 16 (error below `1e-13` rad per
//! chord); cells near a chord use the closed form.

use std::f64::consts::TAU;

use glam::DVec2;

use crate::BBox;
use crate::eval::subtended_angle;
use crate::integrals::{angle_integral, crossing_area};
use crate::soup::Segment;

/// Chords at most this many are summed directly.
const DIRECT_LIMIT: usize = 48;
/// Chords per tree leaf.
const LEAF_SIZE: usize = 16;
/// Expansion order.
const ORDER: usize = 32;
/// Opening ratio `r / |w|` below which a cluster's expansion is used.
const THETA: f64 = 0.4;
/// Taylor order of cell averages of a far chord or cluster.
const MOMENT_ORDER: usize = 16;
/// A chord counts as far from a cell when its distance from the cell centre exceeds this
/// many half-diagonals.
const FAR_CELLS: f64 = 5.0;
/// Series are summed until the next term's bound falls below this (relative to the first).
const SERIES_CUTOFF: f64 = 1e-16;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct C64 {
    re: f64,
    im: f64,
}

impl C64 {
    fn new(re: f64, im: f64) -> C64 {
        C64 { re, im }
    }
    fn from(v: DVec2) -> C64 {
        C64::new(v.x, v.y)
    }
    fn mul(self, o: C64) -> C64 {
        C64::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }
    fn scale(self, s: f64) -> C64 {
        C64::new(self.re * s, self.im * s)
    }
    fn abs_sq(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn inv(self) -> C64 {
        let d = self.re * self.re + self.im * self.im;
        C64::new(self.re / d, -self.im / d)
    }
}

#[derive(Clone, Debug)]
struct Node {
    center: DVec2,
    radius: f64,
    coeffs: Vec<C64>,
    range: (usize, usize),
    children: Option<(usize, usize)>,
}

/// The chord term of a soup: `Σ ω_i(p)` over its chords, at points or averaged over boxes.
#[derive(Clone, Debug)]
pub(crate) struct ChordField {
    chords: Vec<Segment>,
    nodes: Vec<Node>,
}

impl ChordField {
    pub(crate) fn new(chords: &[Segment]) -> ChordField {
        let mut field = ChordField {
            chords: chords.to_vec(),
            nodes: Vec::new(),
        };
        if chords.len() > DIRECT_LIMIT {
            let n = field.chords.len();
            field.build(0, n);
        }
        field
    }

    fn build(&mut self, start: usize, end: usize) -> usize {
        let slice = &mut self.chords[start..end];
        let mid_of = |s: &Segment| 0.5 * (s.p0 + s.p1);
        let bounds = BBox::from_points(slice.iter().flat_map(|s| [s.p0, s.p1]));
        let center = bounds.center();
        let radius = slice
            .iter()
            .map(|s| s.p0.distance(center).max(s.p1.distance(center)))
            .fold(0.0, f64::max);
        let mut coeffs = vec![C64::default(); ORDER];
        for s in slice.iter() {
            let a = C64::from(s.p0 - center);
            let b = C64::from(s.p1 - center);
            let (mut am, mut bm) = (a, b);
            for (m, coeff) in coeffs.iter_mut().enumerate() {
                let k = (m + 1) as f64;
                *coeff = coeff.sub(bm.sub(am).scale(1.0 / k));
                am = am.mul(a);
                bm = bm.mul(b);
            }
        }
        let index = self.nodes.len();
        self.nodes.push(Node {
            center,
            radius,
            coeffs,
            range: (start, end),
            children: None,
        });
        if end - start > LEAF_SIZE {
            let size = bounds.size();
            let slice = &mut self.chords[start..end];
            let half = slice.len() / 2;
            if size.x >= size.y {
                slice.select_nth_unstable_by(half, |a, b| mid_of(a).x.total_cmp(&mid_of(b).x));
            } else {
                slice.select_nth_unstable_by(half, |a, b| mid_of(a).y.total_cmp(&mid_of(b).y));
            }
            let left = self.build(start, start + half);
            let right = self.build(start + half, end);
            self.nodes[index].children = Some((left, right));
        }
        index
    }

    /// `Σ ω_i(p)` in radians, `p` in the local frame.
    pub(crate) fn angle_sum(&self, p: DVec2) -> f64 {
        if self.nodes.is_empty() {
            return self.chords.iter().map(|c| subtended_angle(c, p)).sum();
        }
        let mut total = 0.0;
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let w = p - node.center;
            let dist = w.length();
            if node.radius <= THETA * dist {
                total += eval_multipole(&node.coeffs, C64::from(w).inv());
            } else if let Some((l, r)) = node.children {
                stack.push(r);
                stack.push(l);
            } else {
                let (s, e) = node.range;
                total += self.chords[s..e]
                    .iter()
                    .map(|c| subtended_angle(c, p))
                    .sum::<f64>();
            }
        }
        total
    }

    /// `∫∫_rect Σ ω_i(p) dp` in radians × area, `rect` in the local frame.
    /// `moments` are [`rect_moments`] of the rectangle's half size.
    pub(crate) fn angle_integral(&self, rect: &BBox, moments: &[f64]) -> f64 {
        let z0 = rect.center();
        let rho = (0.5 * rect.size()).length();
        let area = rect.size().x * rect.size().y;
        if self.nodes.is_empty() {
            return self
                .chords
                .iter()
                .map(|c| chord_integral(c, rect, z0, rho, area, moments))
                .sum();
        }
        let mut total = 0.0;
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            let w = z0 - node.center;
            let dist = w.length();
            if node.radius + FAR_CELLS * rho <= dist && node.radius <= THETA * dist {
                total += area * multipole_average(&node.coeffs, C64::from(w), moments);
            } else if let Some((l, r)) = node.children {
                stack.push(r);
                stack.push(l);
            } else {
                let (s, e) = node.range;
                total += self.chords[s..e]
                    .iter()
                    .map(|c| chord_integral(c, rect, z0, rho, area, moments))
                    .sum::<f64>();
            }
        }
        total
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.chords.is_empty()
    }
}

/// `Im Σ A_m z^m` (z = 1/w) by Horner's rule.
fn eval_multipole(coeffs: &[C64], z: C64) -> f64 {
    let mut acc = C64::default();
    for c in coeffs.iter().rev() {
        acc = acc.mul(z).add(*c);
    }
    acc.mul(z).im
}

/// `avg over the rectangle of (x + i y)^n`, n = 0..=MOMENT_ORDER (zero for odd n).
pub(crate) fn rect_moments(half: DVec2) -> Vec<f64> {
    let mut moments = vec![0.0; MOMENT_ORDER + 1];
    // avg x^j over [−a, a] = a^j / (j + 1) for even j, 0 for odd j.
    let avg_pow = |a: f64, j: usize| -> f64 {
        if j % 2 == 1 {
            0.0
        } else {
            a.powi(j as i32) / (j as f64 + 1.0)
        }
    };
    for (n, moment) in moments.iter_mut().enumerate().step_by(2) {
        let mut sum = 0.0;
        let mut binom = 1.0;
        for k in 0..=n {
            if k % 2 == 0 {
                // i^k = ±1 for even k.
                let sign = if k % 4 == 0 { 1.0 } else { -1.0 };
                sum += sign * binom * avg_pow(half.x, n - k) * avg_pow(half.y, k);
            }
            binom = binom * (n - k) as f64 / (k + 1) as f64;
        }
        *moment = sum;
    }
    moments
}

/// Average of `Im Σ_m A_m (w0 + ζ)^{-m}` over the rectangle `ζ ∈ [−a, a] × [−b, b]`:
/// `Σ_m A_m w0^{-m} Σ_{n even} C(m+n−1, n) μ_n w0^{-n}`.
fn multipole_average(coeffs: &[C64], w0: C64, moments: &[f64]) -> f64 {
    let z = w0.inv();
    let z2 = z.mul(z);
    let mut total = C64::default();
    let mut zm = z;
    for (m1, a) in coeffs.iter().enumerate() {
        let m = (m1 + 1) as f64;
        // Σ_{n even} C(m+n−1, n) μ_n z^n
        let mut inner = C64::new(moments[0], 0.0);
        let mut zn = C64::new(1.0, 0.0);
        let mut binom = 1.0; // C(m+n−1, n) for n = 0
        for n in (2..=MOMENT_ORDER).step_by(2) {
            let nf = n as f64;
            binom *= (m + nf - 2.0) / (nf - 1.0) * (m + nf - 1.0) / nf;
            zn = zn.mul(z2);
            inner = inner.add(zn.scale(binom * moments[n]));
        }
        total = total.add(a.mul(zm).mul(inner));
        zm = zm.mul(z);
    }
    total.im
}

/// `∫∫_rect ω(p) dp` for one chord: the Taylor-moment series when the chord is far from the
/// rectangle, the closed form otherwise.
pub(crate) fn chord_integral(
    c: &Segment,
    rect: &BBox,
    z0: DVec2,
    rho: f64,
    area: f64,
    moments: &[f64],
) -> f64 {
    if c.distance_to(z0) >= FAR_CELLS * rho {
        // avg ω = ω(z0) − Im Σ_{n even ≥ 2} (μ_n / n) ((z0 − b)^{−n} − (z0 − a)^{−n}),
        // terms dropped once below SERIES_CUTOFF of the leading magnitude.
        let zb = C64::from(z0 - c.p1).inv();
        let za = C64::from(z0 - c.p0).inv();
        let (zb2, za2) = (zb.mul(zb), za.mul(za));
        let ratio_sq = (rho * rho) * zb2.abs_sq().sqrt().max(za2.abs_sq().sqrt());
        let (mut pb, mut pa) = (C64::new(1.0, 0.0), C64::new(1.0, 0.0));
        let mut correction = 0.0;
        let mut bound = 1.0;
        for n in (2..=MOMENT_ORDER).step_by(2) {
            pb = pb.mul(zb2);
            pa = pa.mul(za2);
            correction += moments[n] / n as f64 * pb.sub(pa).im;
            bound *= ratio_sq;
            if bound < SERIES_CUTOFF {
                break;
            }
        }
        area * (far_subtended_angle(c, z0) - correction)
    } else {
        exact_chord_integral(c, rect)
    }
}

/// The subtended angle at a point far from a chord: `Im log((z − b)/(z − a)) =
/// −2 Im atanh(β / w)` with `w = z − (a + b)/2`, `β = (b − a)/2`, summed as the odd series
/// `−2 Σ (β/w)^m / m` when `|β/w| ≤ ¼` (a few multiplications instead of an `atan2`).
fn far_subtended_angle(c: &Segment, z: DVec2) -> f64 {
    let mid = 0.5 * (c.p0 + c.p1);
    let q = C64::from(0.5 * (c.p1 - c.p0)).mul(C64::from(z - mid).inv());
    let q2 = q.mul(q);
    let t2 = q2.abs_sq().sqrt();
    if t2 > 1.0 / 16.0 {
        return subtended_angle(c, z);
    }
    let mut term = q;
    let mut sum = C64::default();
    let mut magnitude = t2.sqrt();
    let mut m = 1.0;
    while magnitude / m >= SERIES_CUTOFF * 1e-3 {
        sum = sum.add(term.scale(1.0 / m));
        term = term.mul(q2);
        magnitude *= t2;
        m += 2.0;
    }
    -2.0 * sum.im
}

/// `∫∫_rect ω(p) dp` in closed form: `ω = φ_b − φ_a + 2π · crossing`, where `φ_q(p)` is the
/// angle of `q − p` in `[0, 2π)` with its cut along the ray from `p` towards +x.
pub(crate) fn exact_chord_integral(c: &Segment, rect: &BBox) -> f64 {
    angle_integral(c.p1, rect) - angle_integral(c.p0, rect) + TAU * crossing_area(c, rect)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chords(n: usize, seed: u64) -> Vec<Segment> {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let a = DVec2::new(next() * 10.0, next() * 10.0);
                let d = DVec2::new(next() - 0.5, next() - 0.5) * 0.4;
                Segment::new(a, a + d)
            })
            .collect()
    }

    #[test]
    fn tree_matches_direct_sum_of_angles() {
        let cs = chords(2000, 7);
        let field = ChordField::new(&cs);
        assert!(!field.nodes.is_empty());
        for k in 0..200 {
            let p = DVec2::new(
                (k as f64 * 0.37) % 12.0 - 1.0,
                (k as f64 * 0.73) % 12.0 - 1.0,
            );
            let direct: f64 = cs.iter().map(|c| subtended_angle(c, p)).sum();
            let tree = field.angle_sum(p);
            assert!((direct - tree).abs() < 1e-11, "{p}: {direct} vs {tree}");
        }
    }

    #[test]
    fn far_series_matches_closed_form_cell_integral() {
        let c = Segment::new(DVec2::new(0.3, 0.1), DVec2::new(1.1, 0.7));
        for &(x, y) in &[(4.0, 0.0), (-3.0, 2.5), (0.5, -4.0), (10.0, 10.0)] {
            let rect = BBox::new(DVec2::new(x, y), DVec2::new(x + 0.5, y + 0.25));
            let z0 = rect.center();
            let half = 0.5 * rect.size();
            let area = 0.125;
            let moments = rect_moments(half);
            let series = chord_integral(&c, &rect, z0, half.length(), area, &moments);
            let exact = exact_chord_integral(&c, &rect);
            assert!(
                (series - exact).abs() < 1e-13,
                "{x},{y}: {series} vs {exact}"
            );
        }
    }

    #[test]
    fn tree_cell_integrals_match_per_chord_closed_form() {
        let cs = chords(300, 11);
        let field = ChordField::new(&cs);
        for k in 0..40 {
            let x = (k as f64 * 1.37) % 14.0 - 2.0;
            let y = (k as f64 * 0.91) % 14.0 - 2.0;
            let rect = BBox::new(DVec2::new(x, y), DVec2::new(x + 0.2, y + 0.3));
            let exact: f64 = cs.iter().map(|c| exact_chord_integral(c, &rect)).sum();
            let fast = field.angle_integral(&rect, &rect_moments(0.5 * rect.size()));
            assert!((exact - fast).abs() < 1e-11, "{x},{y}: {exact} vs {fast}");
        }
    }
}
