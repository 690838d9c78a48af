//! Generalized winding numbers of planar segment soups (Jacobson et al. 2013), so that
//! "inside" is defined for open chains, gaps, overlaps and duplicated edges.
//!
//! # Conventions
//! - y up; counter-clockwise rings wind `+1` (the area enclosed by a CCW ring is positive).
//! - The winding number at `p` is `(1/2π) Σ ω_s(p)`, the signed angles subtended by the
//!   segments. It is an integer away from open ends, fractional near them; overlaps and
//!   duplicated edges can push it past 1, reversed rings below 0. Nothing is clamped.
//! - On the curve itself it is the mean of the one-sided limits: ½ on an edge of a closed
//!   ring, β/2π at a vertex of interior angle β. Never NaN.
//! - Coordinates are stored relative to the centre of the soup's bounding box, so data far
//!   from the origin keeps its precision.
//!
//! # The fast form
//! With every angle's branch cut along the ray from `p` towards +x, the angle subtended by a
//! segment `a → b` is `φ(b) − φ(a) + 2π c`, with `φ(q)` the angle of `q − p` in `[0, 2π)`
//! and `c = ±1` when the segment crosses the ray upwards or downwards (half-open at vertices:
//! a vertex on the ray counts as above it). Along a chain the `φ` of interior vertices
//! telescope away, so the winding number is a signed crossing count plus `(1/2π) Σ ±φ(q)`
//! over the *open ends* `q` only. Pairing the `−` ends with the `+` ends into chords `a → b`
//! makes this `W(p) = crossings of (soup + reversed chords)(p) + (1/2π) Σ ω_chord(p)`: an
//! integer decided by exact predicates, plus a smooth, bounded chord term. A closed soup
//! costs a crossing count; `K` open ends cost O(K) per point, or O(log K) with a multipole
//! tree when `K` is large (see [`Soup::winding_numbers_on_row`]).
//!
//! # Example
//! ```
//! use glam::DVec2;
//! use winding::Soup;
//!
//! // A unit square with a gap in its left edge: still "inside" in the middle.
//! let square = vec![
//!     DVec2::new(0.0, 0.4), DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0),
//!     DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0), DVec2::new(0.0, 0.6),
//! ];
//! let (soup, warnings) = Soup::from_polylines(&[square])?;
//! assert!(warnings.is_empty());
//! let w = soup.winding_number(DVec2::new(0.5, 0.5));
//! assert!((w - soup.winding_number_direct(DVec2::new(0.5, 0.5))).abs() < 1e-12);
//! assert!(w > 0.9 && w < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod bbox;
pub mod chords;
mod error;
mod eval;
pub mod integrals;
mod soup;
pub mod text;

pub use bbox::BBox;
pub use error::{Error, ErrorKind, Warning};
pub use soup::{Segment, Soup, SoupOptions, SoupStats, Weld};

/// Closed-form rectangle integral of the chord term of a soup: `∫∫_rect Σ ω_chord(p) dp`
/// (radians × area), `rect` in the soup's local frame. Far chords use a Taylor-moment series,
/// near ones the closed form; with many chords a multipole tree. See [`integrals`].
pub struct ChordIntegrator<'s> {
    field: &'s chords::ChordField,
    cell_size: glam::DVec2,
    moments: Vec<f64>,
}

impl<'s> ChordIntegrator<'s> {
    /// Prepares the chord term of `soup` for rectangles of size `cell_size`.
    pub fn new(soup: &'s Soup, cell_size: glam::DVec2) -> ChordIntegrator<'s> {
        ChordIntegrator {
            field: soup.chord_field(),
            cell_size,
            moments: chords::rect_moments(0.5 * cell_size),
        }
    }

    /// True when the soup has no open ends (the chord term is zero).
    pub fn is_empty(&self) -> bool {
        self.field.is_empty()
    }

    /// `∫∫_rect Σ ω_chord(p) dp` for `rect` in the local frame.
    ///
    /// # Panics
    /// In debug builds, when `rect` is not of the size given to [`ChordIntegrator::new`]
    /// (relative tolerance 1e-9).
    pub fn integral(&self, rect: &BBox) -> f64 {
        debug_assert!(
            (rect.size() - self.cell_size).abs().max_element()
                <= 1e-9 * self.cell_size.max_element(),
            "rectangle size differs from the integrator's cell size"
        );
        self.field.angle_integral(rect, &self.moments)
    }

    /// `Σ ω_chord(p)` at a point of the local frame.
    pub fn angle_sum(&self, p: glam::DVec2) -> f64 {
        self.field.angle_sum(p)
    }
}
