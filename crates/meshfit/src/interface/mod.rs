//! The material interface the mesh is fitted to: the zero set of a *level* function that
//! is positive inside the material and negative outside.
//!
//! Two interfaces are provided:
//! - [`SoupInterface`]: the level set `w = ½` of the generalized winding number `w` of a
//!   segment soup (level `w − ½`), located by exact segment intersection where `w` jumps
//!   across ½ and by bracketed root finding where it varies smoothly (near open ends);
//! - [`FractionInterface`]: for a grid of volume fractions without geometry (an `.npy`
//!   input), the interface reconstructed from the fractions by ELVIRA (second order on
//!   smooth interfaces), as the zero set of the bilinear interpolant of signed distances at
//!   the grid nodes.
//!
//! Both answer the same questions ([`Interface`]): the level at a point, the crossings of a
//! straight path, and the sharp corners.

mod fractions;
pub(crate) mod soup;

pub use fractions::FractionInterface;
pub use soup::SoupInterface;

use glam::DVec2;

/// A point where the level changes sign along a straight path `a → b`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Crossing {
    /// The point, on the interface (see each interface's `# Tolerance`).
    pub point: DVec2,
    /// Its parameter along the path: `point ≈ a + t (b − a)`, `0 <= t <= 1`.
    pub t: f64,
    /// The straight piece of the interface the point lies on, `(p0, p1)`, where the
    /// interface is a segment there (a soup segment across which the winding number jumps
    /// over ½); `None` where the level varies smoothly (near open ends of a soup, or a
    /// reconstructed interface).
    pub piece: Option<(DVec2, DVec2)>,
}

/// A sharp corner of the interface: where it turns by more than some angle at the scale of
/// a grid cell.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Corner {
    /// The corner point, exactly a vertex of the interface.
    pub point: DVec2,
    /// How much the interface turns there, in degrees (0 straight, 180 a cusp), measured
    /// between the points half a cell before and after it along the curve.
    pub turn_degrees: f64,
    /// The angle of the material sector at the corner, in degrees, between the same points
    /// (below 180 a convex corner of the material, above 180 a reflex one).
    pub material_degrees: f64,
}

/// A material interface: the zero set of a level function, positive inside.
///
/// Implementations are `Sync`: the smoothing queries them from several threads (results do
/// not depend on the thread count; every query is a pure function of its arguments).
pub trait Interface: Sync {
    /// The level at `p`: positive inside the material, negative outside, zero on the
    /// interface.
    fn level(&self, p: DVec2) -> f64;

    /// The crossings of the path `a → b` in order of `t`: every point where the sign of the
    /// level differs from its sign just before (a zero level at `a` itself is a crossing at
    /// `t = 0`). With `first_only`, stops after the first. Clears `out` first.
    fn crossings(&self, a: DVec2, b: DVec2, first_only: bool, out: &mut Vec<Crossing>);

    /// The first crossing of `a → b`, if any.
    fn crossing(&self, a: DVec2, b: DVec2) -> Option<Crossing> {
        let mut out = Vec::with_capacity(1);
        self.crossings(a, b, true, &mut out);
        out.first().copied()
    }

    /// The first crossing of each path `p → ends[k]` into `out[k]` (`None` where the path
    /// crosses nothing): [`Interface::crossing`] of each. `out` is as long as `ends`.
    ///
    /// Provided; an implementation may answer the same faster by sharing the work at `p`.
    fn first_crossings(&self, p: DVec2, ends: &[DVec2], out: &mut [Option<Crossing>]) {
        assert_eq!(ends.len(), out.len(), "one answer per path");
        for (o, &b) in out.iter_mut().zip(ends) {
            *o = self.crossing(p, b);
        }
    }

    /// The interface point on the line through `p` along the unit vector `n` nearest `p` in
    /// the right orientation (moving along `+n` crosses from inside to outside): from a
    /// point inside, the first crossing along `+n`; from a point outside, the first along
    /// `−n`; `p` itself when it is on the interface. Searched up to `reach`.
    ///
    /// Provided from [`Interface::level`] and [`Interface::crossing`]; an implementation
    /// may answer the same faster (the fitting projects boundary nodes many times).
    fn project_along(&self, p: DVec2, n: DVec2, reach: f64) -> Option<DVec2> {
        project_along_by_level(self, p, n, reach)
    }

    /// The sharp corners of the interface at the scale the interface was prepared for, each
    /// with its turning angle; corners turning by less than `min_turn_degrees` are left out.
    fn corners(&self, min_turn_degrees: f64) -> Vec<Corner>;
}

/// [`Interface::project_along`] from the level at `p` and the first crossing.
pub(crate) fn project_along_by_level<I: Interface + ?Sized>(
    iface: &I,
    p: DVec2,
    n: DVec2,
    reach: f64,
) -> Option<DVec2> {
    let g = iface.level(p);
    if g == 0.0 {
        return Some(p);
    }
    if g > 0.0 {
        iface.crossing(p, p + reach * n).map(|c| c.point)
    } else {
        iface.crossing(p, p - reach * n).map(|c| c.point)
    }
}

/// Illinois (modified regula falsi) on a continuous `g` over `[t0, t1]` with `g(t0)` and
/// `g(t1)` of opposite signs (`g0`, `g1` given): the root to `tol` in `t`, with a bisection
/// step whenever the secant step stalls. At most 200 evaluations.
pub(crate) fn illinois(
    mut g: impl FnMut(f64) -> f64,
    mut t0: f64,
    mut t1: f64,
    mut g0: f64,
    mut g1: f64,
    tol: f64,
) -> f64 {
    let mut side = 0i32;
    for _ in 0..200 {
        if (t1 - t0).abs() <= tol {
            break;
        }
        let mut t = (t0 * g1 - t1 * g0) / (g1 - g0);
        let span = t1 - t0;
        if !t.is_finite() || t <= t0 + 0.01 * span || t >= t1 - 0.01 * span {
            t = 0.5 * (t0 + t1);
        }
        let gt = g(t);
        if gt == 0.0 {
            return t;
        }
        if (gt > 0.0) == (g0 > 0.0) {
            t0 = t;
            g0 = gt;
            if side == -1 {
                g1 *= 0.5;
            }
            side = -1;
        } else {
            t1 = t;
            g1 = gt;
            if side == 1 {
                g0 *= 0.5;
            }
            side = 1;
        }
    }
    // The end of the bracket on the far side of the sign change: a point whose level has
    // already changed sign (the caller asked where the sign first differs).
    t1
}

/// The slow, generic path: the level sampled at `samples + 1` points along `a → b`, each
/// sign change refined by bisection on `level` to `tol` in `t`. Used only where an
/// interface's exact method does not apply (paths leaving its indexed region, or points
/// exactly on its vertices in every perturbed direction tried).
pub(crate) fn scan_crossings(
    level: impl Fn(DVec2) -> f64,
    a: DVec2,
    b: DVec2,
    first_only: bool,
    samples: usize,
    tol: f64,
    out: &mut Vec<Crossing>,
) {
    out.clear();
    let at = |t: f64| a + t * (b - a);
    let mut t_prev = 0.0;
    let mut g_prev = level(a);
    if g_prev == 0.0 {
        out.push(Crossing {
            point: a,
            t: 0.0,
            piece: None,
        });
        if first_only {
            return;
        }
    }
    for k in 1..=samples {
        let t = k as f64 / samples as f64;
        let g = level(at(t));
        if g_prev != 0.0 && (g > 0.0) != (g_prev > 0.0) {
            let root = illinois(|s| level(at(s)), t_prev, t, g_prev, g, tol);
            out.push(Crossing {
                point: at(root),
                t: root,
                piece: None,
            });
            if first_only {
                return;
            }
        }
        t_prev = t;
        g_prev = g;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_roots_of_smooth_and_stiff_functions() {
        const TOL: f64 = 1e-13;
        for (g, root) in [
            (
                Box::new(|t: f64| t * t - 0.3) as Box<dyn Fn(f64) -> f64>,
                0.3f64.sqrt(),
            ),
            (Box::new(|t: f64| (t - 0.123).powi(3)), 0.123),
            (Box::new(|t: f64| (40.0 * (t - 0.7)).tanh()), 0.7),
            (Box::new(|t: f64| if t < 0.25 { -1.0 } else { 1.0 }), 0.25),
        ] {
            let t = illinois(&g, 0.0, 1.0, g(0.0), g(1.0), TOL);
            assert!((t - root).abs() <= 2.0 * TOL, "{t} vs {root}");
        }
    }
}
