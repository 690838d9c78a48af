//! Closed-form integrals over axis-aligned rectangles, the pieces of exact volume fractions.
//!
//! With the branch cut of every angle along the ray from the query point towards +x, the
//! winding number is a crossing count plus angles at the open ends (see the crate docs), so
//! its integral over a rectangle is a sum of two kinds of term, both in closed form here:
//! [`crossing_area`] for each segment and [`angle_integral`] for each open end.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::BBox;
use crate::chords;
use crate::soup::Segment;

/// The Taylor moments `avg((x + i y)^n)` of a rectangle of a given size, shared by every
/// rectangle of that size (the cells of a grid).
#[derive(Clone, Debug, PartialEq)]
pub struct CellMoments {
    size: DVec2,
    moments: Vec<f64>,
}

impl CellMoments {
    /// Moments of a `size.x × size.y` rectangle, orders 0 to 16 (odd ones are zero).
    pub fn new(size: DVec2) -> CellMoments {
        CellMoments {
            size,
            moments: chords::rect_moments(0.5 * size),
        }
    }

    /// `avg((x + i y)^n)` over the rectangle centred at 0; zero for odd `n` and past order 16.
    pub fn moment(&self, n: usize) -> f64 {
        self.moments.get(n).copied().unwrap_or(0.0)
    }

    /// The rectangle size these moments describe.
    pub fn size(&self) -> DVec2 {
        self.size
    }
}

/// `∫∫_rect ω(p) dp`, the angle subtended by chord `c` integrated over `rect` (radians ×
/// area): a Taylor-moment series (error below 1e-13 rad) when the chord is at least five
/// half-diagonals from the rectangle's centre, the closed form
/// `angle_integral(b) − angle_integral(a) + 2π · crossing_area` otherwise.
/// `moments` must be those of `rect`'s size.
pub fn chord_angle_integral(c: &Segment, rect: &BBox, moments: &CellMoments) -> f64 {
    let size = rect.size();
    chords::chord_integral(
        c,
        rect,
        rect.center(),
        (0.5 * size).length(),
        size.x * size.y,
        &moments.moments,
    )
}

/// Signed area of the points `p` of `rect` whose ray towards +x crosses segment `s`:
/// `+area` for an upward segment, `−area` for a downward one.
///
/// These are the points with `p.y` in the segment's y-span and `p` left of the segment.
/// Summed over the segments of closed rings this is the area of the rings' interior in
/// `rect`, with multiplicity (the clipped area of polygon ∩ rect for a simple ring).
///
/// # Robustness
/// Exact up to rounding of a few operations per piece; horizontal segments give 0.
pub fn crossing_area(s: &Segment, rect: &BBox) -> f64 {
    let (lo, hi, sign) = if s.p1.y > s.p0.y {
        (s.p0, s.p1, 1.0)
    } else if s.p1.y < s.p0.y {
        (s.p1, s.p0, -1.0)
    } else {
        return 0.0;
    };
    let ya = lo.y.max(rect.min.y);
    let yb = hi.y.min(rect.max.y);
    if ya >= yb {
        return 0.0;
    }
    let x_at = |y: f64| s.x_at_y(y);
    let width = rect.max.x - rect.min.x;
    sign * clamped_linear_integral(x_at(ya) - rect.min.x, x_at(yb) - rect.min.x, yb - ya, width)
}

/// `∫_0^len clamp(f(t), 0, width) dt` for `f` linear from `f0` at 0 to `f1` at `len`.
pub(crate) fn clamped_linear_integral(f0: f64, f1: f64, len: f64, width: f64) -> f64 {
    if f0 == f1 {
        return len * f0.clamp(0.0, width);
    }
    // Breakpoints where f crosses 0 and width, as fractions of len.
    let t_at = |v: f64| ((v - f0) / (f1 - f0)).clamp(0.0, 1.0);
    let mut ts = [0.0, t_at(0.0), t_at(width), 1.0];
    ts.sort_by(f64::total_cmp);
    let mut total = 0.0;
    for w in ts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        if t1 <= t0 {
            continue;
        }
        let mid = f0 + 0.5 * (t0 + t1) * (f1 - f0);
        let piece = if mid <= 0.0 {
            0.0
        } else if mid >= width {
            width
        } else {
            // Linear and unclamped on this piece: the midpoint value is its mean.
            mid
        };
        total += piece * (t1 - t0) * len;
    }
    total
}

/// `∫∫_rect φ_q(p) dp`, where `φ_q(p)` is the angle of `q − p` in `[0, 2π)` with its cut
/// along the ray from `p` towards +x (so `φ_q` jumps on the horizontal ray leftwards from `q`).
///
/// With `u = q.x − p.x`, `v = q.y − p.y` the integrand is `θ(u, v)` and the antiderivative
/// is `G(u, v) = u v θ + (v² − u²)/4 · ln(u² + v²)`; the rectangle is split at `q`'s lines so
/// that each piece lies in one closed quadrant, where `θ` has a continuous branch.
///
/// # Robustness
/// Exact in exact arithmetic. The four-corner combination cancels when `q` is far from a
/// small rectangle (relative error about `ε (d/h)²`), which is why far cells use the series
/// of [`crate::chords`] instead.
pub fn angle_integral(q: DVec2, rect: &BBox) -> f64 {
    // Ranges in (u, v): u ∈ [q.x − x1, q.x − x0], v ∈ [q.y − y1, q.y − y0].
    let (u0, u1) = (q.x - rect.max.x, q.x - rect.min.x);
    let (v0, v1) = (q.y - rect.max.y, q.y - rect.min.y);
    let mut total = 0.0;
    for (ua, ub) in split_at_zero(u0, u1) {
        for (va, vb) in split_at_zero(v0, v1) {
            let lower = vb <= 0.0;
            let g = |u: f64, v: f64| antiderivative(u, v, lower);
            total += g(ub, vb) - g(ua, vb) - g(ub, va) + g(ua, va);
        }
    }
    total
}

fn split_at_zero(a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> {
    let pieces = if a < 0.0 && b > 0.0 {
        [(a, 0.0), (0.0, b)]
    } else {
        [(a, b), (0.0, 0.0)]
    };
    let count = if a < 0.0 && b > 0.0 { 2 } else { 1 };
    pieces.into_iter().take(count).filter(|(a, b)| b > a)
}

/// `G(u, v)` with the branch of `θ` continuous on the closed upper (`v ≥ 0`) or lower
/// (`v ≤ 0`) half plane: on `v = 0` the lower branch takes the limit from below.
fn antiderivative(u: f64, v: f64, lower: bool) -> f64 {
    let r_sq = u * u + v * v;
    if r_sq == 0.0 {
        return 0.0;
    }
    let theta = if lower {
        let t = (if v == 0.0 { -0.0 } else { v }).atan2(u);
        t + TAU
    } else {
        let t = (if v == 0.0 { 0.0 } else { v }).atan2(u);
        if t < 0.0 { t + TAU } else { t }
    };
    debug_assert!((0.0..=TAU).contains(&theta) && (lower || theta <= PI));
    u * v * theta + 0.25 * (v * v - u * u) * r_sq.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> BBox {
        BBox::new(DVec2::new(x0, y0), DVec2::new(x1, y1))
    }

    /// Midpoint rule on an n × n grid of the cut angle.
    fn numeric_angle_integral(q: DVec2, r: &BBox, n: usize) -> f64 {
        let h = r.size() / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let p = r.min + DVec2::new((i as f64 + 0.5) * h.x, (j as f64 + 0.5) * h.y);
                let d = q - p;
                let mut t = d.y.atan2(d.x);
                if t < 0.0 {
                    t += TAU;
                }
                sum += t;
            }
        }
        sum * h.x * h.y
    }

    #[test]
    fn angle_integral_matches_quadrature_in_every_position() {
        let r = rect(0.0, 0.0, 1.0, 0.5);
        for q in [
            DVec2::new(2.0, 0.25), // right, cut through the rectangle
            DVec2::new(-1.0, 0.25),
            DVec2::new(0.5, 2.0),
            DVec2::new(0.5, -1.0),
            DVec2::new(0.3, 0.2), // inside
            DVec2::new(1.0, 0.5), // at a corner
            DVec2::new(0.5, 0.0), // on an edge
        ] {
            let exact = angle_integral(q, &r);
            let numeric = numeric_angle_integral(q, &r, 2000);
            assert!((exact - numeric).abs() < 2e-4, "{q}: {exact} vs {numeric}");
        }
    }

    #[test]
    fn crossing_areas_of_a_closed_triangle_give_its_clipped_area() {
        let tri = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(0.0, 2.0),
        ];
        let segs: Vec<Segment> = (0..3)
            .map(|k| Segment::new(tri[k], tri[(k + 1) % 3]))
            .collect();
        let area = |r: &BBox| segs.iter().map(|s| crossing_area(s, r)).sum::<f64>();
        assert!((area(&rect(0.0, 0.0, 1.0, 1.0)) - 1.0).abs() < 1e-15);
        assert!((area(&rect(1.0, 0.0, 2.0, 1.0)) - 0.5).abs() < 1e-15);
        assert!((area(&rect(1.0, 1.0, 2.0, 2.0))).abs() < 1e-15);
        assert!((area(&rect(-1.0, -1.0, 3.0, 3.0)) - 2.0).abs() < 1e-15);
    }

    #[test]
    fn clamped_linear_integral_handles_every_crossing() {
        assert_eq!(clamped_linear_integral(-1.0, 3.0, 4.0, 2.0), 4.0);
        assert_eq!(clamped_linear_integral(0.5, 0.5, 2.0, 1.0), 1.0);
        assert_eq!(clamped_linear_integral(5.0, 5.0, 2.0, 1.0), 2.0);
    }
}
