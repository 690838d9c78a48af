//! Solid angles [`LANES`] at a time: many triangles at one point (the triangles' coordinates
//! in lanes, structure of arrays), or one triangle at the points of a line (a row of points,
//! a Gauss–Legendre rule). AVX-512 or AVX2 when the processor has it (`pulp`'s runtime
//! dispatch; eight `f64` lanes fill one AVX-512 register), the
//! same code for the baseline target otherwise.
//!
//! A lane computes the Van Oosterom–Strackee terms and an `atan2` of its own (Cephes'
//! `atan`, within about 2 ulp of the correctly rounded value, no fused operations, so the
//! same value on every target). Whenever the robust [`solid_angle`] would take its careful
//! path (the point near the triangle's plane, its terms ill-conditioned or not finite), the
//! lane's result is discarded and that triangle goes to [`solid_angle`] itself: the batch sum
//! differs from the sum of [`solid_angle`] only by the rounding of `atan2` and of the
//! summation order, and never in a branch (±2π) decided by a sign.

use glam::DVec3;

use crate::geom::{ILL_CONDITIONED, NEAR_PLANE, solid_angle};
use crate::lanes::{LANES, atan2_lanes};

/// Triangles laid out for [`Batch::angle_sum`]: coordinate `c` of vertex `v` of triangle `t`
/// at `coords[3·v + c][t]`, padded to a multiple of [`LANES`] (the padding is not summed).
#[derive(Clone, Debug, Default)]
pub(crate) struct Batch {
    coords: [Vec<f64>; 9],
    tris: Vec<[DVec3; 3]>,
}

impl Batch {
    pub(crate) fn new<'t>(tris: impl IntoIterator<Item = &'t [DVec3; 3]>) -> Batch {
        let mut batch = Batch::default();
        for t in tris {
            for (v, p) in t.iter().enumerate() {
                for c in 0..3 {
                    batch.coords[3 * v + c].push(p[c]);
                }
            }
            batch.tris.push(*t);
        }
        // The last group padded with copies of its first triangle (not summed).
        let n = batch.tris.len();
        let padded = n.div_ceil(LANES) * LANES;
        for column in &mut batch.coords {
            if let Some(&first) = column.get(n - n % LANES) {
                column.resize(padded, first);
            }
        }
        batch
    }

    /// `Σ_t Ω_t(p)`, radians: the sum of [`solid_angle`] over the triangles, up to rounding.
    pub(crate) fn angle_sum(&self, p: DVec3) -> f64 {
        pulp::Arch::new().dispatch(AngleSum { batch: self, p })
    }

    #[inline(always)]
    fn angle_sum_lanes(&self, p: DVec3) -> f64 {
        let n = self.tris.len();
        let mut acc = [0.0; LANES];
        let mut careful = 0.0;
        let c = &self.coords;
        for start in (0..n).step_by(LANES) {
            let lane = |k: usize| -> [f64; LANES] {
                let s = &c[k][start..start + LANES];
                std::array::from_fn(|l| s[l])
            };
            let (ax, ay, az) = (lane(0), lane(1), lane(2));
            let (bx, by, bz) = (lane(3), lane(4), lane(5));
            let (cx, cy, cz) = (lane(6), lane(7), lane(8));
            let v = |q: [f64; LANES], c: f64| q.map(|x| x - c);
            let (angle, flagged) = lane_angles(
                [v(ax, p.x), v(ay, p.y), v(az, p.z)],
                [v(bx, p.x), v(by, p.y), v(bz, p.z)],
                [v(cx, p.x), v(cy, p.y), v(cz, p.z)],
            );
            let live = (n - start).min(LANES);
            for l in 0..live {
                if flagged[l] {
                    let t = &self.tris[start + l];
                    careful += solid_angle(t[0], t[1], t[2], p);
                } else {
                    acc[l] += 2.0 * angle[l];
                }
            }
        }
        acc.iter().sum::<f64>() + careful
    }
}

/// The half solid angles `atan2(num, den)` of [`LANES`] triangle–point pairs, from the
/// vertices relative to the points (`va[c][l]`: coordinate `c` of `a − p` in lane `l`), and
/// which lanes [`solid_angle`] would compute carefully (their angles are to be discarded).
#[inline(always)]
fn lane_angles(
    va: [[f64; LANES]; 3],
    vb: [[f64; LANES]; 3],
    vc: [[f64; LANES]; 3],
) -> ([f64; LANES], [bool; LANES]) {
    let mut num = [0.0; LANES];
    let mut den = [0.0; LANES];
    let mut flagged = [false; LANES];
    for l in 0..LANES {
        let (vax, vay, vaz) = (va[0][l], va[1][l], va[2][l]);
        let (vbx, vby, vbz) = (vb[0][l], vb[1][l], vb[2][l]);
        let (vcx, vcy, vcz) = (vc[0][l], vc[1][l], vc[2][l]);
        // The operations of `solid_angle`, in its order (glam's length, dot, cross).
        let la = (vax * vax + vay * vay + vaz * vaz).sqrt();
        let lb = (vbx * vbx + vby * vby + vbz * vbz).sqrt();
        let lc = (vcx * vcx + vcy * vcy + vcz * vcz).sqrt();
        let (kx, ky, kz) = (
            vby * vcz - vbz * vcy,
            vbz * vcx - vbx * vcz,
            vbx * vcy - vby * vcx,
        );
        let t_num = vax * kx + vay * ky + vaz * kz;
        let scale = la * lb * lc;
        let ab = vax * vbx + vay * vby + vaz * vbz;
        let ac = vax * vcx + vay * vcy + vaz * vcz;
        let bc = vbx * vcx + vby * vcy + vbz * vcz;
        let t_den = scale + ab * lc + ac * lb + bc * la;
        let ill = t_num.abs().max(t_den.abs()) <= ILL_CONDITIONED * scale
            && scale > 0.0
            && scale.is_finite();
        flagged[l] =
            ill || t_num.abs() <= NEAR_PLANE * scale || !t_num.is_finite() || !t_den.is_finite();
        num[l] = t_num;
        den[l] = t_den;
    }
    (atan2_lanes(num, den), flagged)
}

/// `f(i, Ω_t(p_i))` for the points `p_i = base` with coordinate `axis` set to `coord(i)`,
/// `i < n`, in order, [`LANES`] points at a time (a short last group repeats its first point,
/// unused).
#[inline(always)]
fn for_line_angles(
    t: &[DVec3; 3],
    base: DVec3,
    axis: usize,
    (n, coord): (usize, impl Fn(usize) -> f64),
    mut f: impl FnMut(usize, f64),
) {
    for start in (0..n).step_by(LANES) {
        let live = (n - start).min(LANES);
        let along: [f64; LANES] =
            std::array::from_fn(|l| coord(start + if l < live { l } else { 0 }));
        let v = |a: DVec3| {
            let mut d = [
                [a.x - base.x; LANES],
                [a.y - base.y; LANES],
                [a.z - base.z; LANES],
            ];
            d[axis] = along.map(|c| a[axis] - c);
            d
        };
        let (angle, flagged) = lane_angles(v(t[0]), v(t[1]), v(t[2]));
        for l in 0..live {
            let omega = if flagged[l] {
                let mut p = base;
                p[axis] = along[l];
                solid_angle(t[0], t[1], t[2], p)
            } else {
                2.0 * angle[l]
            };
            f(start + l, omega);
        }
    }
}

/// `Σ_i w_i Ω_t(p_i)` over the tensor rule `p = min + (x_i, y_j, z_k) · size` with weights
/// `wx_i wy_j wz_k` (points in lanes, z fastest): the sum of [`solid_angle`] up to rounding,
/// in the same order.
pub(crate) fn tensor_rule_sum(
    t: &[DVec3; 3],
    min: DVec3,
    size: DVec3,
    rule: [(&[f64], &[f64]); 3],
) -> f64 {
    pulp::Arch::new().dispatch(TensorRuleSum { t, min, size, rule })
}

struct TensorRuleSum<'r> {
    t: &'r [DVec3; 3],
    min: DVec3,
    size: DVec3,
    rule: [(&'r [f64], &'r [f64]); 3],
}

impl pulp::WithSimd for TensorRuleSum<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        let TensorRuleSum { t, min, size, rule } = self;
        let [(x, wx), (y, wy), (z, wz)] = rule;
        let zs = (z.len(), |k: usize| min.z + z[k] * size.z);
        let mut total = 0.0;
        for (xi, wi) in x.iter().zip(wx) {
            for (yj, wj) in y.iter().zip(wy) {
                let w_xy = wi * wj;
                let base = min + DVec3::new(*xi, *yj, 0.0) * size;
                for_line_angles(t, base, 2, zs, |k, omega| total += w_xy * wz[k] * omega);
            }
        }
        total
    }
}

/// `Σ_t Ω_t` at every point of the tensor grid `axes` (index `(k·ny + j)·nx + i`): lanes over
/// the triangles (a [`Batch`]) or over the points of each x-row, whichever fills them better.
/// The sum of [`solid_angle`] over the triangles, up to rounding.
pub(crate) fn grid_angle_sums(tris: &[&[DVec3; 3]], axes: [&[f64]; 3]) -> Vec<f64> {
    let [xs, ys, zs] = axes;
    let mut out = vec![0.0; xs.len() * ys.len() * zs.len()];
    if out.is_empty() {
        return out;
    }
    // One dispatch for the whole grid, not one per point or row.
    let lanes_over_triangles = lane_use(tris.len()) >= lane_use(xs.len());
    pulp::Arch::new().dispatch(GridAngles {
        tris,
        axes,
        lanes_over_triangles,
        out: &mut out,
    });
    out
}

/// The share of lanes `n` values keep busy, in groups of [`LANES`].
fn lane_use(n: usize) -> f64 {
    n as f64 / (n.div_ceil(LANES).max(1) * LANES) as f64
}

/// The body of [`grid_angle_sums`]: with lanes over the triangles, a [`Batch`] at each
/// point; else per x-row, `out[i] += Ω_t(xs[i], y, z)` for each triangle in order, points
/// in lanes.
struct GridAngles<'g> {
    tris: &'g [&'g [DVec3; 3]],
    axes: [&'g [f64]; 3],
    lanes_over_triangles: bool,
    out: &'g mut [f64],
}

impl pulp::WithSimd for GridAngles<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let GridAngles {
            tris,
            axes: [xs, ys, zs],
            lanes_over_triangles,
            out,
        } = self;
        let rows = zs.iter().flat_map(|&z| ys.iter().map(move |&y| (y, z)));
        if lanes_over_triangles {
            let batch = Batch::new(tris.iter().copied());
            for (row, (y, z)) in out.chunks_mut(xs.len()).zip(rows) {
                for (v, &x) in row.iter_mut().zip(xs) {
                    *v = batch.angle_sum_lanes(DVec3::new(x, y, z));
                }
            }
        } else {
            for (row, (y, z)) in out.chunks_mut(xs.len()).zip(rows) {
                for t in tris {
                    let line = (xs.len(), |i: usize| xs[i]);
                    for_line_angles(t, DVec3::new(0.0, y, z), 0, line, |i, omega| {
                        row[i] += omega
                    });
                }
            }
        }
    }
}

struct AngleSum<'b> {
    batch: &'b Batch,
    p: DVec3,
}

impl pulp::WithSimd for AngleSum<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        self.batch.angle_sum_lanes(self.p)
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::testing::uniform;

    /// Triangles around, beside, in the plane of and through the point, with remainders
    /// past the lanes: the batch sum equals the sum of the robust solid angles.
    #[test]
    fn batch_sums_equal_the_robust_solid_angles() {
        let tris = crate::testing::random_triangles(203, 2.0, 0.8);
        let mut next = uniform(3);
        let mut points: Vec<DVec3> = (0..300)
            .map(|_| DVec3::new(next(), next(), next()) * 3.0 - DVec3::splat(0.5))
            .collect();
        // On vertices, edges and faces, and a hair off a face.
        for t in tris.iter().take(20) {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            let centroid = (t[0] + t[1] + t[2]) / 3.0;
            points.extend([t[0], 0.5 * (t[1] + t[2]), centroid, centroid + 1e-17 * n]);
        }
        for count in [0, 1, 3, 4, 5, 64, 203] {
            let batch = Batch::new(&tris[..count]);
            for &p in &points {
                let direct: f64 = tris[..count]
                    .iter()
                    .map(|t| solid_angle(t[0], t[1], t[2], p))
                    .sum();
                let got = batch.angle_sum(p);
                // The dispatched (AVX-512 or AVX2 where the processor has it) and the baseline code
                // give the same bits: no fused operations.
                assert_eq!(got.to_bits(), batch.angle_sum_lanes(p).to_bits());
                assert!(
                    (got - direct).abs() <= 1e-15 * (count as f64 + 1.0) * 4.0 * PI,
                    "{count} triangles at {p}: {got} vs {direct}"
                );
            }
        }
    }

    /// Tensor rules of 1 to 9 points per axis (short last lane groups), on boxes far from,
    /// beside and through the triangle: the sum of the robust solid angles, weighted.
    #[test]
    fn tensor_rule_sums_equal_the_weighted_robust_solid_angles() {
        let tris = crate::testing::random_triangles(12, 1.0, 0.8);
        let mut next = uniform(5);
        for t in &tris {
            for _ in 0..8 {
                let min = DVec3::new(next(), next(), next()) * 1.5 - DVec3::splat(0.5);
                let size = DVec3::new(next(), next(), next()) * 0.6 + DVec3::splat(0.01);
                let orders = [
                    1 + (next() * 9.0) as usize,
                    1 + (next() * 9.0) as usize,
                    1 + (next() * 9.0) as usize,
                ];
                let rules: Vec<(Vec<f64>, Vec<f64>)> = orders
                    .iter()
                    .map(|&n| crate::quad::gauss_legendre01(n))
                    .collect();
                let rule = [0, 1, 2].map(|a| (&rules[a].0[..], &rules[a].1[..]));
                let mut want = 0.0;
                for (xi, wi) in rule[0].0.iter().zip(rule[0].1) {
                    for (yj, wj) in rule[1].0.iter().zip(rule[1].1) {
                        for (zk, wk) in rule[2].0.iter().zip(rule[2].1) {
                            let p = min + DVec3::new(*xi, *yj, *zk) * size;
                            want += wi * wj * wk * solid_angle(t[0], t[1], t[2], p);
                        }
                    }
                }
                let got = tensor_rule_sum(t, min, size, rule);
                assert!((got - want).abs() <= 1e-14, "{orders:?}: {got} vs {want}");
            }
        }
    }

    /// Grids from one point to 20 × 3 × 2, with one to 20 triangles (lanes over the points,
    /// then over the triangles), through, beside and far from them, and a grid through a
    /// vertex and an edge's midpoint: the sums of the robust solid angles.
    #[test]
    fn grid_sums_equal_the_robust_solid_angles() {
        let tris = crate::testing::random_triangles(20, 1.0, 0.8);
        let refs: Vec<&[DVec3; 3]> = tris.iter().collect();
        let mut next = uniform(8);
        for count in [1, 2, 7, 8, 9, 20] {
            for n in [1, 2, 5, 8, 9, 20] {
                let xs: Vec<f64> = (0..n)
                    .map(|i| -0.5 + 0.1 * i as f64 + 0.01 * next())
                    .collect();
                let ys = [next() * 1.5 - 0.25, next() * 1.5 - 0.25, next()];
                let zs = [next() * 1.5 - 0.25, next()];
                let got = grid_angle_sums(&refs[..count], [&xs, &ys, &zs]);
                let mut i = 0;
                for &z in &zs {
                    for &y in &ys {
                        for &x in &xs {
                            let want: f64 = tris[..count]
                                .iter()
                                .map(|t| solid_angle(t[0], t[1], t[2], DVec3::new(x, y, z)))
                                .sum();
                            assert!((got[i] - want).abs() <= 1e-14, "{got:?} vs {want}");
                            i += 1;
                        }
                    }
                }
            }
        }
        for t in &tris {
            let mid = 0.5 * (t[1] + t[2]);
            let xs = [t[0].x, mid.x];
            for (y, z, p) in [(t[0].y, t[0].z, t[0]), (mid.y, mid.z, mid)] {
                let got = grid_angle_sums(&[t], [&xs, &[y], &[z]]);
                let want = solid_angle(t[0], t[1], t[2], DVec3::new(p.x, y, z));
                let at = if p == t[0] { 0 } else { 1 };
                assert_eq!(got[at], want, "on the triangle at {p}");
            }
        }
    }
}
