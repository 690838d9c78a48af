//! Douglas–Peucker simplification of the input curves for drawing.

use glam::DVec2;

/// `points` simplified by Douglas–Peucker: every dropped point lies within `tolerance` of
/// the segment between the kept points around it. The first and last points are kept, so a
/// closed ring stays closed.
///
/// # Tolerance
/// Absolute, in the units of `points`. The report passes a fraction of a cell (default a
/// quarter of the smaller cell side, [`crate::ReportOptions::curve_tolerance`]) in cell
/// units: below what the views can show. Cost `O(n log n)` typical, `O(n²)` worst case.
pub fn douglas_peucker(points: &[DVec2], tolerance: f64) -> Vec<DVec2> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let tol_sq = tolerance * tolerance;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (p0, p1) = (points[a], points[b]);
        let mut far = (0.0, a);
        for (k, &p) in points.iter().enumerate().take(b).skip(a + 1) {
            let d = distance_sq_to_segment(p, p0, p1);
            if d > far.0 {
                far = (d, k);
            }
        }
        if far.0 > tol_sq {
            keep[far.1] = true;
            stack.push((a, far.1));
            stack.push((far.1, b));
        }
    }
    points
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect()
}

/// Squared distance from `p` to the segment `p0 p1` (to `p0` when the segment has no length).
fn distance_sq_to_segment(p: DVec2, p0: DVec2, p1: DVec2) -> f64 {
    let d = p1 - p0;
    let len_sq = d.length_squared();
    if len_sq == 0.0 {
        return p.distance_squared(p0);
    }
    let s = ((p - p0).dot(d) / len_sq).clamp(0.0, 1.0);
    p.distance_squared(p0 + s * d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_corners_drops_collinear_and_small_wiggles() {
        let pts: Vec<DVec2> = [
            (0.0, 0.0),
            (1.0, 0.01),
            (2.0, 0.0),
            (2.0, 2.0),
            (1.0, 2.0),
            (0.0, 2.0),
            (0.0, 0.0),
        ]
        .iter()
        .map(|&(x, y)| DVec2::new(x, y))
        .collect();
        let s = douglas_peucker(&pts, 0.1);
        let want: Vec<DVec2> = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.0, 0.0)]
            .iter()
            .map(|&(x, y)| DVec2::new(x, y))
            .collect();
        assert_eq!(s, want);
        // A tolerance below the wiggle keeps it.
        assert_eq!(douglas_peucker(&pts, 0.001).len(), 6);
    }

    #[test]
    fn every_dropped_point_is_within_tolerance() {
        // A sampled sine: check the defining property rather than a fixed answer.
        let pts: Vec<DVec2> = (0..400)
            .map(|k| {
                let x = k as f64 * 0.05;
                DVec2::new(x, x.sin())
            })
            .collect();
        let tol = 0.02;
        let s = douglas_peucker(&pts, tol);
        assert!(s.len() < pts.len() / 4, "{} points kept", s.len());
        for p in &pts {
            let d = s
                .windows(2)
                .map(|w| distance_sq_to_segment(*p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d.sqrt() <= tol + 1e-12, "{p} is {d} away");
        }
    }
}
