//! The benchmark fields, shared by this crate's benches and memory example (one definition,
//! so BENCHMARKS.md's numbers describe one input), and a reader for `.npy` files.
//!
//! All three live on the unit square, cell centres at `((i + ½)/side, (j + ½)/side)`, and are
//! deterministic (xorshift from a fixed seed), in the recipe of the project's numpy
//! generator (`gen.py`; same construction, not the same random numbers):
//! - `smooth`: 24 Gaussian bumps of variance 0.0025 at random centres, normalised to max 1.
//! - `noisy`: `smooth` plus N(0, 0.05) per cell, clipped to [0, 1] (the input of issue 10).
//! - `uniform`: uniform noise in [0, 1) (the worst case for union-find).

/// The `side × side` field `kind`, row-major.
pub fn field(kind: &str, side: usize) -> Result<Vec<f64>, String> {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut unit = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    match kind {
        "uniform" => Ok((0..side * side).map(|_| unit()).collect()),
        "smooth" | "noisy" => {
            let centres: Vec<(f64, f64)> = (0..24).map(|_| (unit(), unit())).collect();
            let at = |c: usize| ((c % side) as f64 + 0.5, (c / side) as f64 + 0.5);
            let h = 1.0 / side as f64;
            let mut f: Vec<f64> = (0..side * side)
                .map(|c| {
                    let (x, y) = (at(c).0 * h, at(c).1 * h);
                    centres
                        .iter()
                        .map(|&(cx, cy)| {
                            (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * 0.0025)).exp()
                        })
                        .sum()
                })
                .collect();
            let max = f.iter().copied().fold(f64::MIN, f64::max);
            for v in &mut f {
                *v /= max;
            }
            if kind == "noisy" {
                for v in &mut f {
                    // Box–Muller; `1 - unit()` is in (0, 1], so the log is finite.
                    let (u1, u2) = (1.0 - unit(), unit());
                    let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                    *v = (*v + 0.05 * z).clamp(0.0, 1.0);
                }
            }
            Ok(f)
        }
        _ => Err(format!("unknown field {kind:?}: noisy, smooth or uniform")),
    }
}

/// A 2D little-endian `f64` array in C order from a `.npy` file (format versions 1–3):
/// `(nx, ny, values)` with `nx` the number of columns (the last axis). Reads in chunks, so
/// that the peak memory is the array alone.
#[allow(dead_code)] // the benches use only `field`
pub fn read_npy(path: &std::path::Path) -> Result<(usize, usize, Vec<f64>), String> {
    use std::io::Read;
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    let bad = |why: &str| {
        format!(
            "{}: not a 2D little-endian f64 .npy ({why})",
            path.display()
        )
    };
    let mut file = std::io::BufReader::new(std::fs::File::open(path).map_err(io)?);
    let mut magic = [0u8; 8];
    file.read_exact(&mut magic).map_err(io)?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err(bad("no magic"));
    }
    let len = if magic[6] == 1 {
        let mut l = [0u8; 2];
        file.read_exact(&mut l).map_err(io)?;
        u16::from_le_bytes(l) as usize
    } else {
        let mut l = [0u8; 4];
        file.read_exact(&mut l).map_err(io)?;
        u32::from_le_bytes(l) as usize
    };
    let mut header = vec![0u8; len];
    file.read_exact(&mut header).map_err(io)?;
    let header = String::from_utf8(header).map_err(|_| bad("header"))?;
    if !header.contains("'<f8'") || !header.contains("'fortran_order': False") {
        return Err(bad("dtype or order"));
    }
    let shape = header
        .split("'shape':")
        .nth(1)
        .and_then(|s| Some(&s[s.find('(')? + 1..s.find(')')?]))
        .ok_or_else(|| bad("no shape"))?;
    let dims: Vec<usize> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().map_err(|_| bad("shape")))
        .collect::<Result<_, _>>()?;
    let &[ny, nx] = dims.as_slice() else {
        return Err(bad("not 2D"));
    };
    let mut values = Vec::with_capacity(nx * ny);
    let mut chunk = vec![0u8; 1 << 20];
    while values.len() < nx * ny {
        let want = ((nx * ny - values.len()) * 8).min(chunk.len());
        file.read_exact(&mut chunk[..want]).map_err(io)?;
        values.extend(
            chunk[..want]
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])),
        );
    }
    Ok((nx, ny, values))
}
