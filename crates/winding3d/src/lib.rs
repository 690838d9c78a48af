//! Generalized winding numbers of triangle soups (Jacobson et al. 2013), so that "inside" is
//! defined for surfaces with holes, overlaps, duplicated and flipped triangles.
//!
//! # Conventions
//! - Triangles `(a, b, c)` are oriented by their normal `(b − a) × (c − a)`; a closed
//!   surface with outward normals winds `+1` inside and 0 outside.
//! - The winding number at `p` is `(1/4π) Σ Ω_T(p)`, the signed solid angles subtended by the
//!   triangles (Van Oosterom–Strackee). Integer away from the boundary of an open soup,
//!   fractional near it; overlaps and duplicates push it past 1, inside-out shells below 0.
//!   Nothing is clamped.
//! - On the surface it is the mean of the one-sided limits: ½ on a face of a closed
//!   surface, the interior dihedral angle / 2π on an edge, the interior solid angle / 4π at
//!   a vertex. Never NaN.
//! - Coordinates are stored relative to the centre of the soup's bounding box.
//!
//! # The fast exact form
//! The boundary of the soup as a 2-chain — edges whose triangles' directions do not cancel,
//! with their net multiplicity — is a 1-cycle, split into closed loops. Capping each loop
//! with a cone (apex at its centroid) makes soup + caps closed, and the winding number of a
//! closed surface is the signed count of its crossings by any ray. So
//!
//! `w(p) = crossings of soup + caps by the ray p + t·x̂, t > 0 − Ω_caps(p)/4π`:
//!
//! an integer decided by exact predicates ([`orient3d`], and a symbolic perturbation for
//! rays through edges and vertices), minus the caps' solid angle, which costs O(boundary
//! edges) per point, or less with a multipole treecode when the boundary is very long (over
//! 512 cap triangles; see [`CAP_TOLERANCE`]). On a lattice, blocks of points share tensor
//! Chebyshev interpolants of the cap triangles far from them. A closed soup costs a
//! crossing count alone.
//!
//! # Tolerance
//! The crossing count is exact. The cap term is summed exactly (up to rounding) when there
//! are at most 512 cap triangles, else within [`CAP_TOLERANCE`] (an a-priori bound, see
//! `cap.rs`); on a lattice it is within [`CAP_TOLERANCE`] by the interpolants' a-priori
//! bound (`blocks.rs`). The direct sum and the fast form agree within `1e-12` except within about
//! `1e-4` of the soup's edges, where the solid angle of a triangle is itself ill-conditioned
//! (it varies like an angle around the edge, so a rounding `ε` of the point moves it by
//! about `ε/distance`).
//!
//! # Example
//! ```
//! use glam::DVec3;
//! use winding3d::Soup;
//!
//! // A unit tetrahedron missing one face: still "mostly inside" at its centroid.
//! let (o, x, y, z) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
//! let tris = [[o, y, x], [o, x, z], [o, z, y]]; // the face (x, y, z) is missing
//! let (soup, warnings) = Soup::from_triangles(&tris)?;
//! assert!(warnings.is_empty());
//! assert_eq!(soup.report().loops.len(), 1);
//! let c = DVec3::splat(0.25);
//! let (fast, direct) = (soup.winding_number(c), soup.winding_number_direct(c));
//! const AGREEMENT: f64 = 1e-12;
//! assert!((fast - direct).abs() < AGREEMENT);
//! assert!(fast > 0.5 && fast < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod batch;
mod blocks;
mod cap;
mod capset;
mod cellint;
mod error;
mod eval;
mod geom;
pub mod io;
mod lanes;
mod quad;
mod soup;

pub use cap::{CAP_TOLERANCE, multipole_bound};
pub use capset::CapSet;
pub use cellint::{CapIntegrator, local_bound};
pub use error::{Error, ErrorKind, Warning};
pub use eval::Lattice;
pub use geom::{BBox3, on_triangle, orient2d, orient3d, point_triangle_distance, solid_angle};
pub use soup::{BoundaryLoop, Orientation, Soup, SoupOptions, SoupReport, Weld};

#[cfg(test)]
pub(crate) mod testing {
    /// A deterministic stream of uniform numbers in `[0, 1)` (a 64-bit LCG's top 53 bits),
    /// for tests that sample a domain the same way on every run.
    pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// `n` triangles with a corner uniform in `[0, spread)³` and the other two within
    /// `size/2` of it along each axis (the same for every call).
    pub(crate) fn random_triangles(n: usize, spread: f64, size: f64) -> Vec<[glam::DVec3; 3]> {
        use glam::DVec3;
        let mut next = uniform(11);
        (0..n)
            .map(|_| {
                let c = DVec3::new(next(), next(), next()) * spread;
                let mut d = || DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * size;
                [c, c + d(), c + d()]
            })
            .collect()
    }
}
