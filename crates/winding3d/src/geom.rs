//! Boxes, exact predicates and the robust solid angle of a triangle.

use glam::DVec3;

/// An axis-aligned box; empty when `min > max` in some axis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BBox3 {
    /// Lower corner.
    pub min: DVec3,
    /// Upper corner.
    pub max: DVec3,
}

impl BBox3 {
    /// The box with corners `min` and `max`.
    pub fn new(min: DVec3, max: DVec3) -> BBox3 {
        BBox3 { min, max }
    }

    /// The empty box (the identity of [`BBox3::union`]).
    pub fn empty() -> BBox3 {
        BBox3::new(DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY))
    }

    /// The smallest box holding `points` (empty for no points).
    pub fn from_points(points: impl IntoIterator<Item = DVec3>) -> BBox3 {
        points.into_iter().fold(BBox3::empty(), |b, p| b.grown(p))
    }

    /// The box grown to hold `p`.
    pub fn grown(self, p: DVec3) -> BBox3 {
        BBox3::new(self.min.min(p), self.max.max(p))
    }

    /// The smallest box holding both.
    pub fn union(self, o: BBox3) -> BBox3 {
        BBox3::new(self.min.min(o.min), self.max.max(o.max))
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// Centre.
    pub fn center(&self) -> DVec3 {
        0.5 * (self.min + self.max)
    }

    /// Extent `max − min`.
    pub fn size(&self) -> DVec3 {
        self.max - self.min
    }

    /// Length of the diagonal (0 for an empty box).
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.size().length()
        }
    }

    /// True when `p` is in the closed box.
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

#[inline]
fn c3(p: DVec3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// `det[a − d, b − d, c − d]` with its sign exact (Shewchuk's adaptive predicate): positive
/// when `d` is behind the triangle `a, b, c`, i.e. on the side opposite to its normal
/// `(b − a) × (c − a)`; zero when the four points are coplanar.
#[inline]
pub fn orient3d(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Twice the signed area of the planar triangle `(a, b, c)` with exact sign (positive when
/// counter-clockwise).
#[inline]
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    )
}

/// The two coordinates other than `axis` (0 = x, 1 = y, 2 = z), in cyclic order, so that
/// the projection of a triangle along `axis` keeps the orientation of its normal's `axis`
/// component.
#[inline]
pub(crate) fn drop_axis(p: DVec3, axis: usize) -> [f64; 2] {
    match axis {
        0 => [p.y, p.z],
        1 => [p.z, p.x],
        _ => [p.x, p.y],
    }
}

/// True when `p` lies on the closed triangle `(a, b, c)`, decided exactly. Triangles of
/// zero area contain no point.
pub fn on_triangle(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> bool {
    if orient3d(a, b, c, p) != 0.0 {
        return false;
    }
    // Project along the axis where the triangle's projection has the largest (nonzero) area.
    let n = (b - a).cross(c - a);
    let axis = n.abs().max_position();
    let (pa, pb, pc, pp) = (
        drop_axis(a, axis),
        drop_axis(b, axis),
        drop_axis(c, axis),
        drop_axis(p, axis),
    );
    let area = orient2d(pa, pb, pc);
    if area == 0.0 {
        return false;
    }
    let s = area.signum();
    orient2d(pa, pb, pp) * s >= 0.0
        && orient2d(pb, pc, pp) * s >= 0.0
        && orient2d(pc, pa, pp) * s >= 0.0
}

/// The signed solid angle subtended at `p` by the triangle `(a, b, c)`, in `(−2π, 2π]`
/// (Van Oosterom & Strackee 1983): positive when `p` is behind the triangle (opposite to its
/// normal `(b − a) × (c − a)`), so a closed outward surface subtends 4π at inside points.
///
/// # Robustness
/// The numerator's sign comes from the exact [`orient3d`] whenever rounding could flip it,
/// so the branch (±2π just behind or in front of the triangle) agrees with exact crossing
/// tests. Returns 0 when `p` is coplanar with the triangle: 0 is the value off the triangle
/// in its plane and the mean of the two one-sided limits (±2π) on it. Never NaN for finite
/// input.
///
/// Near the triangle's edges and its plane the formula's numerator and denominator are both
/// small and their rounding (about `1e-16` of the product of the distances to the vertices)
/// would decide the result: a point `1e-18` off the plane above an edge would get 0 or ±2π
/// instead of ±π. When both are below 1e-2 of that product they are
/// recomputed in double-double arithmetic (about 32 digits, from the exact differences
/// `a − p`, …), which leaves an error of about `1e-30` of the triangle's size over the
/// distance to its nearest edge.
pub fn solid_angle(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> f64 {
    let (va, vb, vc) = (a - p, b - p, c - p);
    let (la, lb, lc) = (va.length(), vb.length(), vc.length());
    let mut num = va.dot(vb.cross(vc));
    let scale = la * lb * lc;
    let mut den = scale + va.dot(vb) * lc + va.dot(vc) * lb + vb.dot(vc) * la;
    let ill_conditioned =
        num.abs().max(den.abs()) <= ILL_CONDITIONED * scale && scale > 0.0 && scale.is_finite();
    // The float determinant's error is below ~1e-15 of `scale`; a wider margin costs little.
    if ill_conditioned || num.abs() <= NEAR_PLANE * scale || !num.is_finite() {
        let e = orient3d(a, b, c, p);
        if e == 0.0 {
            return 0.0;
        }
        if ill_conditioned {
            (num, den) = dd::solid_angle_terms(a, b, c, p);
        }
        // The exact sign decides the branch.
        if num.signum() != e.signum() || num == 0.0 {
            num = e.signum() * num.abs().max(f64::MIN_POSITIVE);
        }
    }
    2.0 * num.atan2(den)
}

/// Below this fraction of the product of the distances to the vertices, both terms of the
/// solid-angle formula are recomputed in double-double (see [`solid_angle`]).
pub(crate) const ILL_CONDITIONED: f64 = 1e-2;
/// Below this fraction of the same product, the numerator's sign is taken from the exact
/// [`orient3d`] (see [`solid_angle`]).
pub(crate) const NEAR_PLANE: f64 = 1e-12;

/// Double-double arithmetic (a value as an unevaluated sum `hi + lo`, `|lo| <= ulp(hi)/2`;
/// Dekker 1971, with the fused multiply–add for exact products), for the ill-conditioned
/// solid angles.
mod dd {
    use glam::DVec3;

    #[derive(Clone, Copy)]
    struct Dd(f64, f64);

    #[inline]
    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd(s, (a - (s - bb)) + (b - bb))
    }

    #[inline]
    fn add(x: Dd, y: Dd) -> Dd {
        let s = two_sum(x.0, y.0);
        let t = two_sum(x.1, y.1);
        let s = two_sum(s.0, s.1 + t.0);
        two_sum(s.0, s.1 + t.1)
    }

    #[inline]
    fn neg(x: Dd) -> Dd {
        Dd(-x.0, -x.1)
    }

    #[inline]
    fn mul(x: Dd, y: Dd) -> Dd {
        let p = x.0 * y.0;
        let e = x.0.mul_add(y.0, -p);
        two_sum(p, e + (x.0 * y.1 + x.1 * y.0))
    }

    #[inline]
    fn sqrt(x: Dd) -> Dd {
        if x.0 <= 0.0 {
            return Dd(0.0, 0.0);
        }
        // One Newton step from the double root doubles its digits.
        let r = x.0.sqrt();
        let rr = mul(Dd(r, 0.0), Dd(r, 0.0));
        let diff = add(x, neg(rr));
        two_sum(r, diff.0 / (2.0 * r))
    }

    type V = [Dd; 3];

    fn sub(a: DVec3, p: DVec3) -> V {
        [two_sum(a.x, -p.x), two_sum(a.y, -p.y), two_sum(a.z, -p.z)]
    }

    fn dot(u: V, v: V) -> Dd {
        add(add(mul(u[0], v[0]), mul(u[1], v[1])), mul(u[2], v[2]))
    }

    fn cross(u: V, v: V) -> V {
        [
            add(mul(u[1], v[2]), neg(mul(u[2], v[1]))),
            add(mul(u[2], v[0]), neg(mul(u[0], v[2]))),
            add(mul(u[0], v[1]), neg(mul(u[1], v[0]))),
        ]
    }

    /// The numerator and denominator of the solid-angle formula, each to about 32 digits.
    pub(super) fn solid_angle_terms(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> (f64, f64) {
        let (va, vb, vc) = (sub(a, p), sub(b, p), sub(c, p));
        let (la, lb, lc) = (sqrt(dot(va, va)), sqrt(dot(vb, vb)), sqrt(dot(vc, vc)));
        let num = dot(va, cross(vb, vc));
        let den = add(
            add(mul(mul(la, lb), lc), mul(dot(va, vb), lc)),
            add(mul(dot(va, vc), lb), mul(dot(vb, vc), la)),
        );
        (num.0 + num.1, den.0 + den.1)
    }
}

/// Euclidean distance from `p` to the closed triangle `(a, b, c)` (Ericson's closest point).
pub fn point_triangle_distance(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> f64 {
    closest_point_on_triangle(a, b, c, p).distance(p)
}

/// Euclidean distance between the closed triangle `t` and the closed box `b` (0 when they
/// meet): the separating-axis test for contact (the box's three axes, the triangle's normal
/// and the nine cross products of their edges), else the nearest of the feature pairs that
/// hold the closest points of two disjoint convex polytopes: a vertex of either against the
/// other, an edge of the triangle against an edge of the box. Within rounding of the
/// coordinates; used for bounds, where a relative error of 1e-15 does not matter.
pub(crate) fn triangle_box_distance(t: &[DVec3; 3], b: &BBox3) -> f64 {
    let (center, half) = (b.center(), 0.5 * b.size());
    let v = t.map(|p| p - center);
    let edges = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
    let separated_along = |axis: DVec3| {
        let r = half.dot(axis.abs());
        let proj = v.map(|p| p.dot(axis));
        let (lo, hi) = (
            proj[0].min(proj[1]).min(proj[2]),
            proj[0].max(proj[1]).max(proj[2]),
        );
        lo > r || hi < -r
    };
    let mut axes = vec![DVec3::X, DVec3::Y, DVec3::Z, edges[0].cross(edges[1])];
    for e in edges {
        axes.extend([DVec3::X.cross(e), DVec3::Y.cross(e), DVec3::Z.cross(e)]);
    }
    if !axes
        .into_iter()
        .any(|a| a != DVec3::ZERO && separated_along(a))
    {
        return 0.0;
    }
    let corners: Vec<DVec3> = (0..8)
        .map(|k| {
            DVec3::new(
                if k & 1 == 0 { b.min.x } else { b.max.x },
                if k & 2 == 0 { b.min.y } else { b.max.y },
                if k & 4 == 0 { b.min.z } else { b.max.z },
            )
        })
        .collect();
    let mut best = f64::INFINITY;
    for p in t {
        best = best.min(p.clamp(b.min, b.max).distance(*p));
    }
    for &c in &corners {
        best = best.min(point_triangle_distance(t[0], t[1], t[2], c));
    }
    // The box's edges: corner pairs differing in one bit.
    for k in 0..8usize {
        for bit in [1usize, 2, 4] {
            if k & bit == 0 {
                for e in 0..3 {
                    let d = segment_distance(t[e], t[(e + 1) % 3], corners[k], corners[k | bit]);
                    best = best.min(d);
                }
            }
        }
    }
    best
}

/// Euclidean distance between the segments `p0 p1` and `q0 q1` (Ericson's closest points
/// of two segments, degenerate segments as points).
fn segment_distance(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let (s, t) = if a == 0.0 && e == 0.0 {
        (0.0, 0.0)
    } else if a == 0.0 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e == 0.0 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let bb = d1.dot(d2);
            let denom = a * e - bb * bb;
            let s = if denom > 0.0 {
                ((bb * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = (bb * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((bb - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    (p0 + d1 * s).distance(q0 + d2 * t)
}

fn closest_point_on_triangle(a: DVec3, b: DVec3, c: DVec3, p: DVec3) -> DVec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + v * ab;
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + w * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + w * (c - b);
    }
    let denom = va + vb + vc;
    if denom == 0.0 || !denom.is_finite() {
        // Degenerate triangle: nearest of the three edges.
        let seg = |u: DVec3, v: DVec3| {
            let d = v - u;
            let t = if d.length_squared() > 0.0 {
                ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            u + t * d
        };
        let cands = [seg(a, b), seg(b, c), seg(c, a)];
        return cands
            .into_iter()
            .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
            .expect("three candidates");
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {

    #[test]
    fn triangle_box_distance_is_the_nearest_pair_of_points() {
        // Random triangles about a box, from through it to far off: the distance is at
        // most the nearest of dense samples of both, and no sample pair is nearer.
        let mut next = crate::testing::uniform(21);
        let b = BBox3::new(DVec3::new(-1.0, -0.5, -0.1), DVec3::new(1.0, 0.5, 0.1));
        let mut touching = 0;
        for case in 0..300 {
            let spread = [0.5, 2.0, 6.0][case % 3];
            let mut point = || DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 2.0 * spread;
            let t = [point(), point(), point()];
            let d = triangle_box_distance(&t, &b);
            // The triangle densely, the box's surface by its nearest point to each sample
            // (the nearest point of a solid box is the clamp).
            let n = 60;
            let mut sampled = f64::INFINITY;
            for i in 0..=n {
                for j in 0..=(n - i) {
                    let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                    let p = t[0] + u * (t[1] - t[0]) + v * (t[2] - t[0]);
                    sampled = sampled.min(p.clamp(b.min, b.max).distance(p));
                }
            }
            assert!(d <= sampled + 1e-12, "case {case}: {d} > sampled {sampled}");
            // The samples are 1/60 of the triangle apart: the true distance is within that.
            let size = (t[1] - t[0]).length().max((t[2] - t[0]).length());
            assert!(
                d >= sampled - size / 60.0 - 1e-12,
                "case {case}: {d} < sampled {sampled}"
            );
            if d == 0.0 {
                touching += 1;
                assert!(
                    sampled < size / 30.0,
                    "case {case}: contact reported, samples {sampled} off"
                );
            }
        }
        assert!(touching > 20 && touching < 280, "{touching} of 300 touch");
    }

    /// Over an edge of a triangle, at every height from 1e-300 to 1e-3 of its size, the
    /// solid angle is ±π to within the height (it tends to π as the point nears the edge
    /// from in front): the double-double path where the formula is ill-conditioned, the
    /// plain one above.
    #[test]
    fn solid_angle_over_an_edge_at_every_height() {
        let (a, b, c) = (
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.3, 0.7, 0.0),
        );
        // Normal +z: points below (z < 0) see the triangle from behind, angle positive.
        let mid = DVec3::new(0.5, 0.0, 0.0);
        for e in 0..=297i32 {
            let h = 10f64.powi(-e) * 1e-3;
            for (side, want) in [(-1.0, PI), (1.0, -PI)] {
                let p = mid + DVec3::new(0.0, 0.0, side * h);
                let w = solid_angle(a, b, c, p);
                assert!(
                    (w - want).abs() <= 20.0 * h + 1e-13,
                    "height {h:e}, side {side}: {w}"
                );
            }
        }
        assert_eq!(solid_angle(a, b, c, mid), 0.0);
    }

    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn orient3d_is_positive_behind_the_normal() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!(orient3d(a, b, c, DVec3::new(0.2, 0.2, -1.0)) > 0.0);
        assert!(orient3d(a, b, c, DVec3::new(0.2, 0.2, 1.0)) < 0.0);
        assert_eq!(orient3d(a, b, c, DVec3::new(5.0, 7.0, 0.0)), 0.0);
    }

    #[test]
    fn solid_angle_of_an_octant_face_and_branches() {
        // The triangle (X, Y, Z) seen from the origin covers one octant: 4π/8, and the
        // origin is behind its normal (1,1,1).
        let w = solid_angle(DVec3::X, DVec3::Y, DVec3::Z, DVec3::ZERO);
        assert!((w - PI / 2.0).abs() < 1e-15);
        // Just behind / in front of a triangle's interior: ±2π.
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let q = DVec3::new(0.25, 0.25, 0.0);
        let behind = solid_angle(a, b, c, q - 1e-300 * DVec3::Z);
        let front = solid_angle(a, b, c, q + 1e-300 * DVec3::Z);
        assert!((behind - 2.0 * PI).abs() < 1e-12, "{behind}");
        assert!((front + 2.0 * PI).abs() < 1e-12, "{front}");
        assert_eq!(solid_angle(a, b, c, q), 0.0);
        assert_eq!(solid_angle(a, b, c, DVec3::new(3.0, 3.0, 0.0)), 0.0);
        assert_eq!(solid_angle(a, b, c, a), 0.0);
    }

    #[test]
    fn point_on_triangle_is_exact() {
        let (a, b, c) = (
            DVec3::ZERO,
            DVec3::new(1.0, 0.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        );
        assert!(on_triangle(a, b, c, DVec3::new(0.5, 0.0, 0.5)));
        assert!(on_triangle(a, b, c, c));
        assert!(!on_triangle(a, b, c, DVec3::new(0.5, 0.0, 0.5 + 1e-16)));
        assert!(!on_triangle(a, b, c, DVec3::new(1.0, 1.0, 2.0)));
    }

    #[test]
    fn distance_to_triangle() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!((point_triangle_distance(a, b, c, DVec3::new(0.2, 0.2, 3.0)) - 3.0).abs() < 1e-15);
        assert!((point_triangle_distance(a, b, c, DVec3::new(2.0, 0.0, 0.0)) - 1.0).abs() < 1e-15);
    }
}
