//! The summed solid angle of many triangles at one point, four triangles at a time: the
//! triangles' coordinates in lanes (structure of arrays), AVX2 and FMA when the processor has
//! them, the same code for the baseline target otherwise.
//!
//! A lane computes the Van Oosterom–Strackee terms and an `atan2` of its own (Cephes'
//! `atan`, within about 2 ulp of the correctly rounded value, no fused operations, so the
//! same value on every target). Whenever the robust [`solid_angle`] would take its careful
//! path (the point near the triangle's plane, its terms ill-conditioned or not finite), the
//! lane's result is discarded and that triangle goes to [`solid_angle`] itself: the batch sum
//! differs from the sum of [`solid_angle`] only by the rounding of `atan2` and of the
//! summation order, and never in a branch (±2π) decided by a sign.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use glam::DVec3;

use crate::geom::{ILL_CONDITIONED, NEAR_PLANE, solid_angle};

/// Triangles per lane group.
const LANES: usize = 4;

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
            batch.push(t);
        }
        batch
    }

    pub(crate) fn push(&mut self, t: &[DVec3; 3]) {
        for (v, p) in t.iter().enumerate() {
            for c in 0..3 {
                self.coords[3 * v + c].push(p[c]);
            }
        }
        self.tris.push(*t);
    }

    /// `Σ_t Ω_t(p)`, radians: the sum of [`solid_angle`] over the triangles, up to rounding.
    pub(crate) fn angle_sum(&self, p: DVec3) -> f64 {
        pulp::Arch::new().dispatch(AngleSum { batch: self, p })
    }

    #[inline(always)]
    fn angle_sum_lanes(&self, p: DVec3) -> f64 {
        let n = self.tris.len();
        let full = n - n % LANES;
        let mut acc = [0.0; LANES];
        let mut careful = 0.0;
        let c = &self.coords;
        for start in (0..full).step_by(LANES) {
            let lane = |k: usize| -> [f64; LANES] {
                let s = &c[k][start..start + LANES];
                [s[0], s[1], s[2], s[3]]
            };
            let (ax, ay, az) = (lane(0), lane(1), lane(2));
            let (bx, by, bz) = (lane(3), lane(4), lane(5));
            let (cx, cy, cz) = (lane(6), lane(7), lane(8));
            let mut num = [0.0; LANES];
            let mut den = [0.0; LANES];
            let mut flagged = [false; LANES];
            for l in 0..LANES {
                let (vax, vay, vaz) = (ax[l] - p.x, ay[l] - p.y, az[l] - p.z);
                let (vbx, vby, vbz) = (bx[l] - p.x, by[l] - p.y, bz[l] - p.z);
                let (vcx, vcy, vcz) = (cx[l] - p.x, cy[l] - p.y, cz[l] - p.z);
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
                flagged[l] = ill
                    || t_num.abs() <= NEAR_PLANE * scale
                    || !t_num.is_finite()
                    || !t_den.is_finite();
                num[l] = t_num;
                den[l] = t_den;
            }
            let angle = atan2_lanes(num, den);
            for l in 0..LANES {
                if flagged[l] {
                    let t = &self.tris[start + l];
                    careful += solid_angle(t[0], t[1], t[2], p);
                } else {
                    acc[l] += 2.0 * angle[l];
                }
            }
        }
        let rest: f64 = self.tris[full..]
            .iter()
            .map(|t| solid_angle(t[0], t[1], t[2], p))
            .sum();
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + careful + rest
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

/// `atan2(y, x)` per lane for finite `x`, `y`, not both zero: Cephes' `atan` of the smaller
/// over the larger magnitude (its rational approximation on `[0, 0.66]`, reduced by π/4
/// above), then the octant and the quadrant.
#[inline(always)]
fn atan2_lanes(y: [f64; LANES], x: [f64; LANES]) -> [f64; LANES] {
    const P: [f64; 5] = [
        -8.750_608_600_031_904e-1,
        -1.615_753_718_733_365e1,
        -7.500_855_792_314_705e1,
        -1.228_866_684_490_136_2e2,
        -6.485_021_904_942_025e1,
    ];
    const Q: [f64; 5] = [
        2.485_846_490_142_306_4e1,
        1.650_270_098_316_988_6e2,
        4.328_810_604_912_903e2,
        4.853_903_996_359_137e2,
        1.945_506_571_482_614e2,
    ];
    // π/2 less its double value (and half of it for π/4, twice for π).
    const MOREBITS: f64 = 6.123_233_995_736_766e-17;
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        let (ax, ay) = (x[l].abs(), y[l].abs());
        let swap = ay > ax;
        let (small, large) = if swap { (ax, ay) } else { (ay, ax) };
        let t = small / large;
        let reduce = t > 0.66;
        let u = if reduce { (t - 1.0) / (t + 1.0) } else { t };
        let z = u * u;
        let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
        let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
        let atan_u = u * (z * p / q) + u;
        let mut r = if reduce {
            FRAC_PI_4 + (atan_u + 0.5 * MOREBITS)
        } else {
            atan_u
        };
        if swap {
            r = FRAC_PI_2 - r + MOREBITS;
        }
        if x[l] < 0.0 {
            r = PI - r + 2.0 * MOREBITS;
        }
        out[l] = if y[l] < 0.0 { -r } else { r };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::uniform;

    /// Every octant, the axes, the diagonals, and magnitudes from 1e-300 to 1e300.
    #[test]
    fn atan2_lanes_is_within_two_ulp_of_libm() {
        let mut next = uniform(7);
        let mut worst: f64 = 0.0;
        let mut cases: Vec<(f64, f64)> = vec![
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (1.0, -1.0),
            (-1.0, -1.0),
            (1e-300, 1.0),
            (1.0, 1e-300),
            (-1e300, 1e-300),
            (0.66, 1.0),
            (1.0, 0.66),
        ];
        for _ in 0..200_000 {
            let e = 10f64.powf(12.0 * (next() - 0.5));
            let (y, x) = (2.0 * next() - 1.0, (2.0 * next() - 1.0) * e);
            cases.push((y, x));
        }
        for (y, x) in cases {
            let got = atan2_lanes([y; LANES], [x; LANES])[0];
            let want = y.atan2(x);
            let ulp = want.abs().max(f64::MIN_POSITIVE) * f64::EPSILON;
            worst = worst.max((got - want).abs() / ulp);
            assert!(
                (got - want).abs() <= 2.0 * ulp,
                "atan2({y}, {x}): {got} vs {want}"
            );
        }
        assert!(
            worst > 0.0,
            "never differs: the test would not see an error"
        );
    }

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
                assert!(
                    (got - direct).abs() <= 1e-15 * (count as f64 + 1.0) * 4.0 * PI,
                    "{count} triangles at {p}: {got} vs {direct}"
                );
            }
        }
    }
}
