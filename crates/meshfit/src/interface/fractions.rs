//! The interface reconstructed from volume fractions alone (an `.npy` input).

use glam::DVec2;
use vfgrid::{Grid, VolumeFractions};

use super::{Corner, Crossing, Interface, scan_crossings};

/// Fractions closer than this to 0 or 1 are treated as empty or full.
const MIXED_EPS: f64 = 1e-9;

/// The interface of a grid of volume fractions, reconstructed without the geometry.
///
/// # Method
/// 1. **ELVIRA** (Pilliod & Puckett, *J. Comput. Phys.* 199, 2004) in every mixed cell
///    (`1e-9 < f < 1 − 1e-9`, fractions clamped to `[0, 1]`): six candidate normals from the
///    backward, central and forward differences of the column sums and of the row sums of
///    the 3 × 3 block around the cell; for each, the line with that normal cutting the cell
///    at exactly its fraction (PLIC, solved by bisection on the half-plane clip); the
///    candidate whose line reproduces the block's fractions best (least squares) wins.
///    Cells outside the grid take the value of the nearest cell.
/// 2. **Node values**: at every grid node, the mean over its mixed neighbour cells of the
///    signed distance (positive inside) from the node to their lines; a node with no mixed
///    neighbour gets `(mean fraction − ½) · 2 min(hx, hy)` (± one cell, 0 on a grid-aligned
///    interface).
/// 3. **Level**: the bilinear interpolant of the node values; the interface is its zero set
///    (the 0 iso-line, an arc of a hyperbola in each cell), continuous across cells.
///
/// ELVIRA reproduces straight interfaces exactly and is second order on smooth ones
/// (position error O(h²)); a signed distance evaluated within one cell diagonal of an
/// O(h²)-accurate line keeps O(h²), and so does its bilinear interpolant. The tests measure
/// the order on a circle.
///
/// # Tolerance
/// Crossings are the roots of the level's restriction to the path in each cell (a
/// quadratic in the path parameter), in closed form: exact to rounding for the
/// reconstruction. Against the true interface the error is the reconstruction's, O(h²).
///
/// # Robustness
/// Raw fractions above 1 (overlaps) or below 0 are clamped before reconstruction. Points
/// outside the grid take the level of the nearest point of the grid box; paths leaving the
/// box are scanned at 64 points with bisection. There are no corners: a reconstruction from
/// fractions does not resolve sharp features, so [`Interface::corners`] is empty.
#[derive(Clone, Debug)]
pub struct FractionInterface {
    grid: Grid,
    phi: Vec<f64>,
}

/// A reconstructed line in a cell: material where `n · (x − c) >= rho`.
#[derive(Clone, Copy, Debug)]
struct Line {
    n: DVec2,
    rho: f64,
    c: DVec2,
}

impl Line {
    fn distance(&self, p: DVec2) -> f64 {
        self.n.dot(p - self.c) - self.rho
    }
}

/// Area of the rectangle of half-size `half` centred at the origin on the side
/// `n · x >= rho`.
fn clipped_area(half: DVec2, n: DVec2, rho: f64) -> f64 {
    let rect = [
        DVec2::new(-half.x, -half.y),
        DVec2::new(half.x, -half.y),
        DVec2::new(half.x, half.y),
        DVec2::new(-half.x, half.y),
    ];
    let mut poly: [DVec2; 8] = [DVec2::ZERO; 8];
    let mut len = 0;
    for k in 0..4 {
        let (p, q) = (rect[k], rect[(k + 1) % 4]);
        let (dp, dq) = (n.dot(p) - rho, n.dot(q) - rho);
        if dp >= 0.0 {
            poly[len] = p;
            len += 1;
        }
        if (dp >= 0.0) != (dq >= 0.0) {
            poly[len] = p + (q - p) * (dp / (dp - dq));
            len += 1;
        }
    }
    let mut area2 = 0.0;
    for k in 0..len {
        area2 += poly[k].perp_dot(poly[(k + 1) % len]);
    }
    0.5 * area2.abs()
}

/// The `rho` for which the rectangle's part with `n · x >= rho` has area `area`.
fn plic_rho(half: DVec2, n: DVec2, area: f64) -> f64 {
    let reach = n.x.abs() * half.x + n.y.abs() * half.y;
    let (mut lo, mut hi) = (-reach, reach);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if clipped_area(half, n, mid) > area {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * reach {
            break;
        }
    }
    0.5 * (lo + hi)
}

impl FractionInterface {
    /// Reconstructs the interface of `fractions` (see the type's `# Method`). Linear in the
    /// number of cells; each mixed cell costs six PLIC solves.
    pub fn new(fractions: &VolumeFractions) -> FractionInterface {
        let grid = *fractions.grid();
        let (nx, ny) = (grid.nx(), grid.ny());
        let h = grid.cell_size();
        let half = 0.5 * h;
        let area = grid.cell_area();
        let f = |i: isize, j: isize| {
            let i = i.clamp(0, nx as isize - 1) as usize;
            let j = j.clamp(0, ny as isize - 1) as usize;
            let v = fractions.values()[j * nx + i];
            if v.is_finite() {
                v.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let mixed = |v: f64| v > MIXED_EPS && v < 1.0 - MIXED_EPS;
        let mut lines: Vec<Option<Line>> = vec![None; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let fc = f(i as isize, j as isize);
                if !mixed(fc) {
                    continue;
                }
                let (ii, jj) = (i as isize, j as isize);
                let col = |c: isize| (-1..=1).map(|r| f(ii + c, jj + r)).sum::<f64>() * h.y;
                let row = |r: isize| (-1..=1).map(|c| f(ii + c, jj + r)).sum::<f64>() * h.x;
                let (c_m, c_0, c_p) = (col(-1), col(0), col(1));
                let (r_m, r_0, r_p) = (row(-1), row(0), row(1));
                let s_a = if r_p >= r_m { 1.0 } else { -1.0 };
                let s_b = if c_p >= c_m { 1.0 } else { -1.0 };
                let candidates = [
                    DVec2::new((c_p - c_0) / h.x, s_a),
                    DVec2::new((c_p - c_m) / (2.0 * h.x), s_a),
                    DVec2::new((c_0 - c_m) / h.x, s_a),
                    DVec2::new(s_b, (r_p - r_0) / h.y),
                    DVec2::new(s_b, (r_p - r_m) / (2.0 * h.y)),
                    DVec2::new(s_b, (r_0 - r_m) / h.y),
                ];
                let centre = grid.cell_center(i, j);
                let mut best: Option<(f64, Line)> = None;
                for n in candidates {
                    let n = n.normalize_or_zero();
                    if n == DVec2::ZERO {
                        continue;
                    }
                    let rho = plic_rho(half, n, fc * area);
                    let mut err = 0.0;
                    for dj in -1isize..=1 {
                        for di in -1isize..=1 {
                            let (ci, cj) = (ii + di, jj + dj);
                            if ci < 0 || cj < 0 || ci >= nx as isize || cj >= ny as isize {
                                continue;
                            }
                            // The neighbour's centre is offset by (di hx, dj hy).
                            let off = DVec2::new(di as f64 * h.x, dj as f64 * h.y);
                            let g = clipped_area(half, n, rho - n.dot(off)) / area;
                            err += (g - f(ci, cj)).powi(2);
                        }
                    }
                    if best.is_none_or(|(e, _)| err < e) {
                        best = Some((err, Line { n, rho, c: centre }));
                    }
                }
                lines[j * nx + i] = best.map(|(_, l)| l);
            }
        }
        let hmin = h.x.min(h.y);
        let mut phi = vec![0.0; (nx + 1) * (ny + 1)];
        for j in 0..=ny {
            for i in 0..=nx {
                let p = grid.node(i, j);
                let (mut sum, mut count, mut fsum, mut fcount) = (0.0, 0usize, 0.0, 0usize);
                for (ci, cj) in [
                    (i.wrapping_sub(1), j.wrapping_sub(1)),
                    (i, j.wrapping_sub(1)),
                    (i.wrapping_sub(1), j),
                    (i, j),
                ] {
                    if ci >= nx || cj >= ny {
                        continue;
                    }
                    fsum += f(ci as isize, cj as isize);
                    fcount += 1;
                    if let Some(l) = lines[cj * nx + ci] {
                        sum += l.distance(p);
                        count += 1;
                    }
                }
                phi[j * (nx + 1) + i] = if count > 0 {
                    sum / count as f64
                } else {
                    (fsum / fcount.max(1) as f64 - 0.5) * 2.0 * hmin
                };
            }
        }
        FractionInterface { grid, phi }
    }

    /// The node values (signed distances, positive inside), `phi[j * (nx + 1) + i]`.
    pub fn node_values(&self) -> &[f64] {
        &self.phi
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Cell `(i, j)` holding `p` (clamped) and `p`'s coordinates in it, in `[0, 1]²`.
    fn locate(&self, p: DVec2) -> (usize, usize, DVec2) {
        let (nx, ny) = (self.grid.nx(), self.grid.ny());
        let u = (p - self.grid.origin()) / self.grid.cell_size();
        let u = DVec2::new(u.x.clamp(0.0, nx as f64), u.y.clamp(0.0, ny as f64));
        let i = (u.x.floor() as usize).min(nx - 1);
        let j = (u.y.floor() as usize).min(ny - 1);
        (i, j, u - DVec2::new(i as f64, j as f64))
    }

    fn bilinear(&self, i: usize, j: usize, s: DVec2) -> f64 {
        let w = self.grid.nx() + 1;
        let v00 = self.phi[j * w + i];
        let v10 = self.phi[j * w + i + 1];
        let v01 = self.phi[(j + 1) * w + i];
        let v11 = self.phi[(j + 1) * w + i + 1];
        let (x, y) = (s.x, s.y);
        v00 * (1.0 - x) * (1.0 - y) + v10 * x * (1.0 - y) + v01 * (1.0 - x) * y + v11 * x * y
    }

    fn inside_grid(&self, p: DVec2) -> bool {
        let b = self.grid.bbox();
        p.x >= b.min.x && p.y >= b.min.y && p.x <= b.max.x && p.y <= b.max.y
    }
}

impl Interface for FractionInterface {
    fn level(&self, p: DVec2) -> f64 {
        let (i, j, s) = self.locate(p);
        self.bilinear(i, j, s)
    }

    fn crossings(&self, a: DVec2, b: DVec2, first_only: bool, out: &mut Vec<Crossing>) {
        out.clear();
        if !(self.inside_grid(a) && self.inside_grid(b)) {
            let tol = 1e-13;
            return scan_crossings(|p| self.level(p), a, b, first_only, 64, tol, out);
        }
        let origin = self.grid.origin();
        let h = self.grid.cell_size();
        let (ua, ub) = ((a - origin) / h, (b - origin) / h);
        // Parameters where the path crosses grid lines.
        let mut ts = vec![0.0, 1.0];
        for (p, q) in [(ua.x, ub.x), (ua.y, ub.y)] {
            if p != q {
                let (lo, hi) = (p.min(q), p.max(q));
                let mut k = lo.floor() + 1.0;
                while k < hi {
                    ts.push((k - p) / (q - p));
                    k += 1.0;
                }
            }
        }
        ts.sort_by(f64::total_cmp);
        ts.dedup();
        let at = |t: f64| a + t * (b - a);
        let g0 = self.level(a);
        if g0 == 0.0 {
            out.push(Crossing {
                point: a,
                t: 0.0,
                piece: None,
            });
            if first_only {
                return;
            }
        }
        let mut sign_prev = g0;
        for w in ts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t1 <= t0 {
                continue;
            }
            let (i, j, _) = self.locate(at(0.5 * (t0 + t1)));
            let cell_level = |t: f64| {
                let u = (at(t) - origin) / h - DVec2::new(i as f64, j as f64);
                self.bilinear(i, j, u)
            };
            // Exactly quadratic in t within the cell: fit through three points.
            let tm = 0.5 * (t0 + t1);
            let (f0, fm, f1) = (cell_level(t0), cell_level(tm), cell_level(t1));
            let d = t1 - t0;
            // g(s) = c0 + c1 s + c2 s², s = (t − t0) / d in [0, 1].
            let c0 = f0;
            let c2 = 2.0 * (f1 - 2.0 * fm + f0);
            let c1 = f1 - f0 - c2;
            let mut roots: Vec<f64> = Vec::with_capacity(2);
            if c2.abs() <= 1e-14 * (c1.abs() + c0.abs()) {
                if c1 != 0.0 {
                    roots.push(-c0 / c1);
                }
            } else {
                let disc = c1 * c1 - 4.0 * c2 * c0;
                if disc >= 0.0 {
                    let sq = disc.sqrt();
                    let qq = -0.5 * (c1 + c1.signum() * sq);
                    if qq != 0.0 {
                        roots.push(qq / c2);
                        roots.push(c0 / qq);
                    } else {
                        roots.push(0.0);
                    }
                }
            }
            roots.retain(|s| *s > 0.0 && *s <= 1.0);
            roots.sort_by(f64::total_cmp);
            let g = |s: f64| c0 + s * (c1 + s * c2);
            // The sign is constant between consecutive roots: test it in the middle.
            for (k, &s) in roots.iter().enumerate() {
                let next = roots.get(k + 1).copied().unwrap_or(1.0);
                let after = if next > s { g(0.5 * (s + next)) } else { g(s) };
                let changed =
                    after != 0.0 && (sign_prev == 0.0 || (after > 0.0) != (sign_prev > 0.0));
                if changed && sign_prev != 0.0 {
                    out.push(Crossing {
                        point: at(t0 + s * d),
                        t: t0 + s * d,
                        piece: None,
                    });
                    if first_only {
                        return;
                    }
                }
                if after != 0.0 {
                    sign_prev = after;
                }
            }
            let end = g(1.0);
            if end != 0.0 {
                sign_prev = end;
            }
        }
    }

    fn corners(&self, _min_turn_degrees: f64) -> Vec<Corner> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plic_inverts_the_clip_area() {
        let half = DVec2::new(0.5, 0.25);
        for k in 0..40 {
            let a = k as f64 * 0.157;
            let n = DVec2::new(a.cos(), a.sin());
            for frac in [1e-6, 0.1, 0.37, 0.5, 0.81, 1.0 - 1e-6] {
                let area = frac * 0.5;
                let rho = plic_rho(half, n, area);
                assert!((clipped_area(half, n, rho) - area).abs() < 1e-12);
            }
        }
    }
}
