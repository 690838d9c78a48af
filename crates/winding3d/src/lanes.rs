//! Elementary functions of eight lanes at once, in plain arithmetic the compiler vectorizes
//! (no fused operations, so the same values on every target): Cephes' `atan` and `log`
//! (Moshier), within 2 ulp of the correctly rounded values.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Values per lane group.
pub(crate) const LANES: usize = 8;

/// `atan2(y, x)` per lane for finite `x`, `y`, not both zero: Cephes' `atan` of the smaller
/// over the larger magnitude (its rational approximation on `[0, 0.66]`, reduced by π/4
/// above), then the octant and the quadrant.
#[inline(always)]
pub(crate) fn atan2_lanes(y: [f64; LANES], x: [f64; LANES]) -> [f64; LANES] {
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
        // t = small/large; above 0.66, atan t = π/4 + atan((t − 1)/(t + 1)), one division
        // either way.
        let reduce = small > 0.66 * large;
        let u = if reduce {
            (small - large) / (small + large)
        } else {
            small / large
        };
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

/// `ln(x)` per lane for normal positive finite `x` (other lanes get `x.ln()`): Cephes' `log`,
/// `x = m·2^e` with `m` in `[√½, √2)`, `ln(1 + z)` by its rational approximation on
/// `z = m − 1`, and `e ln 2` in two parts.
#[inline(always)]
pub(crate) fn ln_lanes(x: [f64; LANES]) -> [f64; LANES] {
    const P: [f64; 6] = [
        1.018_756_638_045_809_3e-4,
        4.974_949_949_767_47e-1,
        4.705_791_198_788_817e0,
        1.449_892_253_416_109_3e1,
        1.793_686_785_078_198_2e1,
        7.708_387_337_558_854e0,
    ];
    const Q: [f64; 5] = [
        1.128_735_871_891_674_5e1,
        4.522_791_458_375_322e1,
        8.298_752_669_127_766e1,
        7.115_447_506_185_639e1,
        2.312_516_201_267_653_4e1,
    ];
    // ln 2 = C1 + C2, C1 with few bits so that e·C1 is exact.
    const C1: f64 = 0.693_359_375;
    const C2: f64 = -2.121_944_400_546_905_8e-4;
    const SQRT_HALF: f64 = std::f64::consts::FRAC_1_SQRT_2;
    const MANTISSA: u64 = 0x000f_ffff_ffff_ffff;
    const HALF_EXPONENT: u64 = 0x3fe0_0000_0000_0000;
    // 2^52 as a double: or-ing small integers into its mantissa gives them exactly.
    const TWO_52: u64 = 0x4330_0000_0000_0000;
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        let bits = x[l].to_bits();
        let biased = f64::from_bits(TWO_52 | (bits >> 52)) - f64::from_bits(TWO_52);
        let m = f64::from_bits((bits & MANTISSA) | HALF_EXPONENT);
        // x = m·2^(biased − 1022), m in [½, 1).
        let low = m < SQRT_HALF;
        let e = biased - if low { 1023.0 } else { 1022.0 };
        let z = if low { (m + m) - 1.0 } else { m - 1.0 };
        let zz = z * z;
        let p = ((((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4]) * z + P[5];
        let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
        let mut y = z * (zz * p / q);
        y += e * C2;
        y -= 0.5 * zz;
        out[l] = (z + y) + e * C1;
    }
    // Apart, so that the loop above has no call in it and stays vectorized.
    for l in 0..LANES {
        if !(x[l] >= f64::MIN_POSITIVE && x[l] < f64::INFINITY) {
            out[l] = x[l].ln();
        }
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

    /// Magnitudes from 1e-300 to 1e300, near 1 (where ln is small), at √½, powers of two,
    /// and the edges (0, subnormal, infinite): within 2 ulp of libm (1 ulp of the result
    /// where it is near 0 counts as 1e-16 absolute).
    #[test]
    fn ln_lanes_is_within_two_ulp_of_libm() {
        let mut next = uniform(9);
        let mut cases: Vec<f64> = vec![
            1.0,
            2.0,
            0.5,
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::SQRT_2,
            1.0 + f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
            f64::MIN_POSITIVE,
            f64::MAX,
        ];
        for _ in 0..200_000 {
            cases.push(10f64.powf(600.0 * (next() - 0.5)));
            cases.push(1.0 + (next() - 0.5) * 1e-3);
            cases.push(0.5 + next() * 1.5);
        }
        let mut worst: f64 = 0.0;
        for x in cases {
            let got = ln_lanes([x; LANES])[0];
            let want = x.ln();
            let ulp = want.abs().max(1.0) * f64::EPSILON;
            worst = worst.max((got - want).abs() / ulp);
            assert!((got - want).abs() <= 2.0 * ulp, "ln({x}): {got} vs {want}");
        }
        assert!(
            worst > 0.0,
            "never differs: the test would not see an error"
        );
        for x in [0.0, 1e-310, f64::INFINITY, -1.0] {
            let (got, want) = (ln_lanes([x; LANES])[0], x.ln());
            assert!(
                got == want || (got.is_nan() && want.is_nan()),
                "ln({x}): {got} vs {want}"
            );
        }
    }
}
