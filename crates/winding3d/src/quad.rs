//! Gauss–Legendre rules.

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[0, 1]` (exact for
/// polynomials of degree `2n − 1`), by Newton's method on the Legendre recurrence; nodes
/// accurate to a few ulps for `n ≤ 100`.
pub(crate) fn gauss_legendre01(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        // Initial guess (Tricomi), then Newton.
        let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * t * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            if n == 1 {
                p1 = t;
                p0 = 1.0;
            }
            dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
            let dt = p1 / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        let weight = 2.0 / ((1.0 - t * t) * dp * dp);
        x[i] = 0.5 * (1.0 - t);
        x[n - 1 - i] = 0.5 * (1.0 + t);
        w[i] = 0.5 * weight;
        w[n - 1 - i] = 0.5 * weight;
    }
    if n == 1 {
        x[0] = 0.5;
        w[0] = 1.0;
    }
    (x, w)
}

/// A rule on the unit triangle `{u, v ≥ 0, u + v ≤ 1}` (area ½) from the collapsed square:
/// `n²` points, exact for polynomials of degree `2n − 2`.
pub(crate) fn triangle_rule(n: usize) -> Vec<(f64, f64, f64)> {
    let (x, w) = gauss_legendre01(n);
    let mut rule = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let u = x[i];
            let v = x[j] * (1.0 - u);
            rule.push((u, v, w[i] * w[j] * (1.0 - u)));
        }
    }
    rule
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_integrate_polynomials_exactly() {
        for n in 1..=20 {
            let (x, w) = gauss_legendre01(n);
            for d in 0..2 * n {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
                    "n {n} d {d}: {q}"
                );
            }
        }
        // ∫ u^a v^b over the unit triangle = a! b! / (a + b + 2)!.
        let fact = |k: u32| (1..=k).map(f64::from).product::<f64>();
        let rule = triangle_rule(6);
        for a in 0..6u32 {
            for b in 0..(11 - a).min(6) {
                let q: f64 = rule
                    .iter()
                    .map(|&(u, v, w)| w * u.powi(a as i32) * v.powi(b as i32))
                    .sum();
                let exact = fact(a) * fact(b) / fact(a + b + 2);
                assert!((q - exact).abs() < 1e-15, "{a} {b}");
            }
        }
    }
}
