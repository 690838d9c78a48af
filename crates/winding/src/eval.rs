//! Evaluation: the direct sum (the reference) and the fast crossing-plus-chords form.

use std::f64::consts::TAU;

use glam::DVec2;
use rayon::prelude::*;

use crate::soup::{Segment, Soup};

/// Exact orientation of `p` against the directed line `s.p0 → s.p1`: positive when `p` is to
/// the left, negative to the right, zero on the line (Shewchuk's adaptive predicate).
pub(crate) fn orient(s: &Segment, p: DVec2) -> f64 {
    robust::orient2d(
        robust::Coord {
            x: s.p0.x,
            y: s.p0.y,
        },
        robust::Coord {
            x: s.p1.x,
            y: s.p1.y,
        },
        robust::Coord { x: p.x, y: p.y },
    )
}

/// True when `p` lies on the closed segment `s` (exactly).
pub(crate) fn on_segment(s: &Segment, p: DVec2) -> bool {
    orient(s, p) == 0.0
        && p.x >= s.p0.x.min(s.p1.x)
        && p.x <= s.p0.x.max(s.p1.x)
        && p.y >= s.p0.y.min(s.p1.y)
        && p.y <= s.p0.y.max(s.p1.y)
}

/// Signed angle in `(−π, π]` subtended at `p` by the segment `s`, with the sign decided by the
/// exact predicate where rounding could flip it (`p` near the segment's line behind it).
/// Returns 0 when `p` lies on the segment.
pub(crate) fn subtended_angle(s: &Segment, p: DVec2) -> f64 {
    let a = s.p0 - p;
    let b = s.p1 - p;
    let mut cross = a.perp_dot(b);
    let dot = a.dot(b);
    if dot < 0.0 && cross.abs() <= 1e-10 * (-dot) {
        let o = orient(s, p);
        if o == 0.0 {
            return 0.0;
        }
        cross = o.signum() * cross.abs().max(f64::MIN_POSITIVE);
    } else if cross == 0.0 && dot >= 0.0 {
        // On the segment's line, outside it or at an endpoint: zero angle either way.
        return 0.0;
    }
    cross.atan2(dot)
}

/// The crossings of one horizontal line `y = const` (local frame) by the closed loops
/// (segments plus closing chords), sorted by x, with what is needed to count them exactly.
pub(crate) struct RowCrossings<'s> {
    /// `(approximate crossing x, sign, segment)` sorted by x; sign +1 upward, −1 downward.
    crossings: Vec<(f64, i32, &'s Segment)>,
    /// `suffix[k]` = sum of signs of `crossings[k..]`.
    suffix: Vec<i32>,
    /// Largest error bound of an approximate crossing x in this row.
    band: f64,
    /// x-intervals of the row where a query lies on a segment that the crossing rule does not
    /// see (horizontal segments on the row, vertices on the row), sorted by start.
    touching: Vec<(f64, f64)>,
    y: f64,
}

impl<'s> RowCrossings<'s> {
    pub(crate) fn new(closed: &'s [Segment], y: f64) -> RowCrossings<'s> {
        let mut crossings = Vec::new();
        let mut touching = Vec::new();
        let mut band: f64 = 0.0;
        for s in closed {
            let above0 = s.p0.y >= y;
            let above1 = s.p1.y >= y;
            if s.p0.y == y {
                touching.push((s.p0.x, s.p0.x));
            }
            if s.p1.y == y {
                touching.push((s.p1.x, s.p1.x));
            }
            if s.p0.y == y && s.p1.y == y {
                touching.push((s.p0.x.min(s.p1.x), s.p0.x.max(s.p1.x)));
            }
            if above0 != above1 {
                let t = (y - s.p0.y) / (s.p1.y - s.p0.y);
                let x = s.p0.x + t * (s.p1.x - s.p0.x);
                let scale = s.p0.x.abs() + s.p1.x.abs() + (s.p1.x - s.p0.x).abs();
                band = band.max(16.0 * f64::EPSILON * scale + f64::MIN_POSITIVE);
                crossings.push((x, if above1 { 1 } else { -1 }, s));
            }
        }
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut suffix = vec![0i32; crossings.len() + 1];
        for k in (0..crossings.len()).rev() {
            suffix[k] = suffix[k + 1] + crossings[k].1;
        }
        touching.sort_by(|a, b| a.0.total_cmp(&b.0));
        RowCrossings {
            crossings,
            suffix,
            band,
            touching,
            y,
        }
    }

    /// Signed number of loop crossings right of `x` on this row, or `None` when `(x, y)` lies
    /// on a segment (the caller then uses the direct sum).
    pub(crate) fn count_right_of(&self, x: f64) -> Option<i32> {
        let lo = self.crossings.partition_point(|c| c.0 < x - self.band);
        let hi = self.crossings.partition_point(|c| c.0 <= x + self.band);
        let mut count = self.suffix[hi];
        let p = DVec2::new(x, self.y);
        for &(_, sign, s) in &self.crossings[lo..hi] {
            let o = orient(s, p);
            if o == 0.0 {
                return None;
            }
            if o * sign as f64 > 0.0 {
                count += sign;
            }
        }
        if self.touches(x) {
            return None;
        }
        Some(count)
    }

    fn touches(&self, x: f64) -> bool {
        // Intervals are few per row; a scan of those starting at or before x suffices.
        let end = self.touching.partition_point(|t| t.0 <= x);
        self.touching[..end].iter().any(|t| t.1 >= x)
    }
}

impl Soup {
    /// The generalized winding number at `p` by the direct sum of signed subtended angles
    /// over every segment, divided by 2π (Jacobson et al. 2013). O(segments): the reference.
    ///
    /// # Robustness
    /// On the curve itself the value is defined as the mean of the limits on either side: a
    /// segment through `p` contributes 0, so a point on an edge of a closed ring gets ½ and
    /// a point at a vertex with interior angle β gets β/2π. The test "on the segment" is
    /// exact (orientation predicate). Never NaN.
    pub fn winding_number_direct(&self, p: DVec2) -> f64 {
        let p = self.to_local(p);
        self.direct_local(p)
    }

    pub(crate) fn direct_local(&self, p: DVec2) -> f64 {
        self.local_segments()
            .iter()
            .map(|s| {
                if on_segment(s, p) {
                    0.0
                } else {
                    subtended_angle(s, p)
                }
            })
            .sum::<f64>()
            / TAU
    }

    /// The winding number at `p`, by the fast form (see [`Soup::winding_numbers_on_row`]).
    ///
    /// One point still scans every segment to find the crossings of its row; evaluate many
    /// points with [`Soup::winding_numbers`] (or by rows), which shares that scan per row.
    pub fn winding_number(&self, p: DVec2) -> f64 {
        let mut out = [0.0];
        self.winding_numbers_on_row(p.y, &[p.x], &mut out);
        out[0]
    }

    /// Winding numbers at the points `(x, y)` for every `x` in `xs`, written to `out`.
    ///
    /// With the branch cut of every angle along the ray from the query point towards +x, the
    /// winding number is the signed count of loop crossings right of the point (integer,
    /// decided by exact predicates, half-open rule: a vertex on the ray counts as above it)
    /// plus the angles subtended by the chords that pair the open ends, over 2π. A closed
    /// soup costs a crossing count; a soup with K open ends adds O(K) per point, or
    /// O(log K) with the chord tree when K is large (see [`crate::chords`] for its error bound).
    ///
    /// Points on the curve get the direct sum's value (the two-sided mean), never NaN.
    ///
    /// # Panics
    /// If `out.len() != xs.len()`.
    pub fn winding_numbers_on_row(&self, y: f64, xs: &[f64], out: &mut [f64]) {
        assert_eq!(xs.len(), out.len(), "one output per query");
        let yl = y - self.origin().y;
        let row = RowCrossings::new(self.local_closed_loops(), yl);
        let field = self.chord_field();
        for (x, w) in xs.iter().zip(out.iter_mut()) {
            let p = DVec2::new(x - self.origin().x, yl);
            *w = match row.count_right_of(p.x) {
                Some(count) => count as f64 + field.angle_sum(p) / TAU,
                None => self.direct_local(p),
            };
        }
    }

    /// Winding numbers at many points, in parallel over rows of equal y. The result does not
    /// depend on the number of threads (each row is computed the same way, in order).
    pub fn winding_numbers(&self, points: &[DVec2]) -> Vec<f64> {
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| points[a].y.total_cmp(&points[b].y));
        let mut rows: Vec<&[usize]> = Vec::new();
        let mut start = 0;
        for k in 1..=order.len() {
            if k == order.len() || points[order[k]].y != points[order[start]].y {
                rows.push(&order[start..k]);
                start = k;
            }
        }
        let per_row: Vec<Vec<f64>> = rows
            .par_iter()
            .map(|idx| {
                let xs: Vec<f64> = idx.iter().map(|&i| points[i].x).collect();
                let mut out = vec![0.0; xs.len()];
                self.winding_numbers_on_row(points[idx[0]].y, &xs, &mut out);
                out
            })
            .collect();
        let mut result = vec![0.0; points.len()];
        for (idx, values) in rows.iter().zip(per_row) {
            for (&i, w) in idx.iter().zip(values) {
                result[i] = w;
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    fn square() -> Vec<DVec2> {
        vec![
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 2.0),
            v(0.0, 2.0),
            v(0.0, 0.0),
        ]
    }

    #[test]
    fn closed_square_inside_outside_and_on() {
        let (soup, _) = Soup::from_polylines(&[square()]).unwrap();
        assert!((soup.winding_number_direct(v(1.0, 1.0)) - 1.0).abs() < 1e-15);
        assert_eq!(soup.winding_number(v(1.0, 1.0)), 1.0);
        assert_eq!(soup.winding_number(v(3.0, 1.0)), 0.0);
        // On an edge: ½; at a corner of interior angle π/2: ¼.
        assert!((soup.winding_number(v(2.0, 1.0)) - 0.5).abs() < 1e-15);
        assert!((soup.winding_number(v(0.0, 0.0)) - 0.25).abs() < 1e-15);
        assert!((soup.winding_number(v(1.0, 2.0)) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn rows_through_vertices_count_each_crossing_once() {
        let diamond = vec![
            v(0.0, -1.0),
            v(1.0, 0.0),
            v(0.0, 1.0),
            v(-1.0, 0.0),
            v(0.0, -1.0),
        ];
        let (soup, _) = Soup::from_polylines(&[diamond]).unwrap();
        let xs = [-2.0, -0.5, 0.0, 0.5, 2.0];
        let mut out = [0.0; 5];
        soup.winding_numbers_on_row(0.0, &xs, &mut out);
        assert_eq!(out, [0.0, 1.0, 1.0, 1.0, 0.0]);
    }

    #[test]
    fn open_chain_matches_direct_sum() {
        let open = vec![v(0.0, 0.0), v(2.0, 0.0), v(2.0, 2.0), v(0.0, 2.0)];
        let (soup, _) = Soup::from_polylines(&[open]).unwrap();
        for p in [
            v(1.0, 1.0),
            v(-1.0, 1.0),
            v(0.0, 1.0),
            v(1.0, 3.0),
            v(-0.5, 0.0),
        ] {
            let fast = soup.winding_number(p);
            let direct = soup.winding_number_direct(p);
            assert!((fast - direct).abs() < 1e-14, "{p}: {fast} vs {direct}");
        }
        // Between the open ends the value is fractional: inside a broken square.
        let mid = soup.winding_number(v(1.0, 1.0));
        assert!((mid - 0.75).abs() < 1e-14);
    }
}
