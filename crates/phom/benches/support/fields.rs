//! The benchmark fields, shared by this crate's benches and memory example (one definition,
//! so BENCHMARKS.md's numbers describe one input): `random` is uniform noise in [0, 1);
//! `smooth` is `0.5 + 0.2 sin(3x) cos(2y) + 0.15 sin(7x + 5y) + 0.1 cos(13y − 11x)` over one
//! period plus 0.2 % uniform noise. Deterministic (xorshift from a fixed seed).

/// The `side × side` field `kind`, row-major.
pub fn field(kind: &str, side: usize) -> Result<Vec<f64>, String> {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut noise = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    let w = std::f64::consts::TAU / side as f64;
    match kind {
        "random" => Ok((0..side * side).map(|_| noise()).collect()),
        "smooth" => Ok((0..side * side)
            .map(|c| {
                let (x, y) = ((c % side) as f64 * w, (c / side) as f64 * w);
                0.5 + 0.2 * (3.0 * x).sin() * (2.0 * y).cos()
                    + 0.15 * (7.0 * x + 5.0 * y).sin()
                    + 0.1 * (13.0 * y - 11.0 * x).cos()
                    + 0.002 * noise()
            })
            .collect()),
        _ => Err(format!("unknown field {kind:?}: random or smooth")),
    }
}
