//! The frame the pipeline computes in, so that any finite input of positive extent works.
//!
//! Coordinates a user can type span the whole `f64` range: a coastline in metres near the
//! origin, a part at 1e-300, data offset by 1e16, a box spanning ±1e308. The crates compute
//! with products and differences of coordinates, which underflow, overflow or lose every
//! digit at such extremes. The facade therefore maps the input into a *local frame* before
//! computing: `local = (p − centre) · 2^−k`, with `2^k` the power of two just above the input
//! box's half extent and `centre` a whole number of such units near the box's middle (zero
//! when the box is near the origin), so the local box lies within a few units of the origin.
//! Volume fractions, persistence and mesh topology do not change under this similarity, and
//! the map is exact (see [`Frame::of`]). Results go back to user units at the end
//! ([`Frame::grid_to_user`]), which is refused when the user-unit grid cannot be represented
//! (cells finer than the coordinates' resolution, or a grid wider than the largest double).

use glam::{DVec2, DVec3};
use vfgrid::{BBox, Grid};
use vfgrid3d::{BBox3, Grid3};

use crate::Error;

/// The similarity between user coordinates and the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Centre of the input, user units.
    centre: DVec2,
    /// The frame's unit is `2^exp` user units.
    exp: i32,
}

/// `x · 2^exp` without intermediate overflow or underflow of the factor.
fn scale_pow2(mut x: f64, mut exp: i32) -> f64 {
    // 2^±1000 are normal numbers; step in chunks of them.
    while exp > 1000 {
        x *= 2f64.powi(1000);
        exp -= 1000;
    }
    while exp < -1000 {
        x *= 2f64.powi(-1000);
        exp += 1000;
    }
    x * 2f64.powi(exp)
}

/// The exponent of a frame's unit: that of the power of two just above `extent` (the
/// larger half extent of the box; 0 for a point or a box beyond the range).
fn unit_exponent(extent: f64) -> i32 {
    if extent > 0.0 && extent.is_finite() {
        extent.log2().floor() as i32 + 1
    } else {
        0
    }
}

/// A box whose middle lies more than this many units from the origin is centred.
const CENTRED_BEYOND: f64 = 16.0;

/// Refuses cells of `h` user units along `axis` at coordinates up to `reach`: they need 256
/// units in the last place of the largest coordinate, or of the smallest subnormal when the
/// coordinates themselves are that small, for every grid line to be a distinct number.
fn check_resolution(h: f64, reach: f64, axis: &str) -> Result<(), Error> {
    if h < (reach * 2f64.powi(-44)).max(f64::from_bits(1) * 256.0) {
        return Err(Error::Unrepresentable(format!(
            "cells of {h:e} in {axis} at coordinates up to {reach:e} cannot be told apart in \
             double precision; translate the input nearer the origin or use larger cells"
        )));
    }
    Ok(())
}

impl Frame {
    /// The identity frame (centre 0, unit 1).
    pub const IDENTITY: Frame = Frame {
        centre: DVec2::ZERO,
        exp: 0,
    };

    /// The frame of a box of finite corners: unit the power of two just above its larger
    /// half extent (1 for a point); centred on it when the box lies far from the origin (more
    /// than 16 units away), else not translated at all. Computed without overflow for any
    /// finite box.
    ///
    /// # Exactness
    /// The centre is a whole number of units, so [`Frame::to_local`] is exact for every point
    /// of the box: the subtraction is exact (both terms are multiples of the point's last
    /// bit, and the difference is small) and the scaling is by a power of two. A box near the
    /// origin is only scaled, so every later rounding is the untransformed one, scaled.
    pub fn of(bbox: &BBox) -> Frame {
        // Halves first: (max − min) of two finite numbers can overflow, their halves cannot.
        let half = bbox.max * 0.5 - bbox.min * 0.5;
        let middle = bbox.min * 0.5 + bbox.max * 0.5;
        let extent = half.x.max(half.y);
        let exp = unit_exponent(extent);
        let in_units = DVec2::new(scale_pow2(middle.x, -exp), scale_pow2(middle.y, -exp));
        let centre = if in_units.abs().max_element() <= CENTRED_BEYOND {
            DVec2::ZERO
        } else {
            DVec2::new(
                scale_pow2(in_units.x.round(), exp),
                scale_pow2(in_units.y.round(), exp),
            )
        };
        Frame { centre, exp }
    }

    /// The user-unit length of one local unit, `2^exp`, as an exponent.
    pub fn exponent(&self) -> i32 {
        self.exp
    }

    /// A user point in the local frame.
    pub fn to_local(&self, p: DVec2) -> DVec2 {
        // Scale before subtracting: p and centre are finite, their scaled values cannot
        // overflow, and their difference is the local coordinate.
        DVec2::new(
            scale_pow2(p.x, -self.exp) - scale_pow2(self.centre.x, -self.exp),
            scale_pow2(p.y, -self.exp) - scale_pow2(self.centre.y, -self.exp),
        )
    }

    /// A user length (or vector) in local units.
    pub fn length_to_local(&self, v: DVec2) -> DVec2 {
        DVec2::new(scale_pow2(v.x, -self.exp), scale_pow2(v.y, -self.exp))
    }

    /// A local length in user units.
    pub fn length_to_user(&self, l: f64) -> f64 {
        scale_pow2(l, self.exp)
    }

    /// A local area in user units.
    pub fn area_to_user(&self, a: f64) -> f64 {
        scale_pow2(scale_pow2(a, self.exp), self.exp)
    }

    /// A local point in user coordinates (may be infinite when it lies beyond `f64`).
    pub fn to_user(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            scale_pow2(p.x, self.exp) + self.centre.x,
            scale_pow2(p.y, self.exp) + self.centre.y,
        )
    }

    /// A user box in the local frame.
    pub fn box_to_local(&self, b: &BBox) -> BBox {
        BBox::new(self.to_local(b.min), self.to_local(b.max))
    }

    /// The user-unit grid of a local grid, or an error naming the problem when user
    /// coordinates cannot hold it: every grid line must be a distinct finite number, which
    /// needs cells of at least 2^−44 of the largest coordinate (256 of its last bits: 44 of the 52 bits of a double
    /// for position, the rest for the cell) and the whole grid within the range of `f64`.
    pub fn grid_to_user(&self, local: &Grid) -> Result<Grid, Error> {
        let origin = self.to_user(local.origin());
        let cell = DVec2::new(
            scale_pow2(local.cell_size().x, self.exp),
            scale_pow2(local.cell_size().y, self.exp),
        );
        let far = origin + cell * DVec2::new(local.nx() as f64, local.ny() as f64);
        if !(origin.is_finite() && far.is_finite() && cell.is_finite()) {
            return Err(Error::Unrepresentable(format!(
                "the grid spans [{:e}, {:e}] x [{:e}, {:e}], beyond the range of double precision",
                origin.x, far.x, origin.y, far.y
            )));
        }
        let reach = origin.abs().max(far.abs());
        for (h, r, axis) in [(cell.x, reach.x, "x"), (cell.y, reach.y, "y")] {
            check_resolution(h, r, axis)?;
        }
        Grid::from_origin(origin, cell, local.nx(), local.ny()).map_err(Error::Grid)
    }
}

/// [`Frame`] for surfaces and 3D grids: the same similarity, `local = (p − centre) · 2^−k`
/// with `2^k` the power of two just above the larger half extent of the input box, and the
/// same exactness (see [`Frame::of`]). [`crate::volume::read_surface`] builds the soup in
/// it, so the crates' products and orientation tests see coordinates of about unit size
/// whatever the file's units (1e-300 or 1e300 work as 1 does); the grid and the reports go
/// back to user units at the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame3 {
    /// Centre of the input, user units.
    centre: DVec3,
    /// The frame's unit is `2^exp` user units.
    exp: i32,
}

fn scale3(v: DVec3, exp: i32) -> DVec3 {
    DVec3::new(
        scale_pow2(v.x, exp),
        scale_pow2(v.y, exp),
        scale_pow2(v.z, exp),
    )
}

impl Frame3 {
    /// The identity frame (centre 0, unit 1).
    pub const IDENTITY: Frame3 = Frame3 {
        centre: DVec3::ZERO,
        exp: 0,
    };

    /// The frame of a box of finite corners, as [`Frame::of`] in 3D.
    pub fn of(bbox: &BBox3) -> Frame3 {
        let half = bbox.max * 0.5 - bbox.min * 0.5;
        let middle = bbox.min * 0.5 + bbox.max * 0.5;
        let extent = half.max_element();
        let exp = unit_exponent(extent);
        let in_units = scale3(middle, -exp);
        let centre = if in_units.abs().max_element() <= CENTRED_BEYOND {
            DVec3::ZERO
        } else {
            scale3(in_units.round(), exp)
        };
        Frame3 { centre, exp }
    }

    /// The frame of the points' bounding box (the identity when there are none).
    pub fn of_points(points: impl IntoIterator<Item = DVec3>) -> Frame3 {
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for p in points {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if lo.is_finite() && hi.is_finite() {
            Frame3::of(&BBox3::new(lo, hi))
        } else {
            Frame3::IDENTITY
        }
    }

    /// The user-unit length of one local unit, `2^exp`, as an exponent.
    pub fn exponent(&self) -> i32 {
        self.exp
    }

    /// A user point in the local frame (exact for the points of the frame's box, but for
    /// coordinates so much smaller than the box that their scaled value underflows).
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        scale3(p, -self.exp) - scale3(self.centre, -self.exp)
    }

    /// A user length (or vector) in local units.
    pub fn length_to_local(&self, v: DVec3) -> DVec3 {
        scale3(v, -self.exp)
    }

    /// A user box in the local frame.
    pub fn box_to_local(&self, b: &BBox3) -> BBox3 {
        BBox3::new(self.to_local(b.min), self.to_local(b.max))
    }

    /// A local point in user coordinates (may be infinite when it lies beyond `f64`).
    pub fn to_user(&self, p: DVec3) -> DVec3 {
        scale3(p, self.exp) + self.centre
    }

    /// A local box in user coordinates.
    pub fn box_to_user(&self, b: &BBox3) -> BBox3 {
        BBox3::new(self.to_user(b.min), self.to_user(b.max))
    }

    /// A local length in user units.
    pub fn length_to_user(&self, l: f64) -> f64 {
        scale_pow2(l, self.exp)
    }

    /// A local area in user units.
    pub fn area_to_user(&self, a: f64) -> f64 {
        scale_pow2(scale_pow2(a, self.exp), self.exp)
    }

    /// A local volume in user units.
    pub fn volume_to_user(&self, v: f64) -> f64 {
        scale_pow2(self.area_to_user(v), self.exp)
    }

    /// A user grid in the local frame (same counts).
    pub fn grid_to_local(&self, user: &Grid3) -> Result<Grid3, Error> {
        Grid3::from_origin(
            self.to_local(user.origin()),
            self.length_to_local(user.cell_size()),
            user.counts(),
        )
        .map_err(|e| Error::Request(e.to_string()))
    }

    /// The user-unit grid of a local grid, or an error naming the problem when user
    /// coordinates cannot hold it (as [`Frame::grid_to_user`]).
    pub fn grid_to_user(&self, local: &Grid3) -> Result<Grid3, Error> {
        let origin = self.to_user(local.origin());
        let cell = scale3(local.cell_size(), self.exp);
        let n = local.counts();
        let far = origin + cell * DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
        if !(origin.is_finite() && far.is_finite() && cell.is_finite()) {
            return Err(Error::Unrepresentable(format!(
                "the grid spans [{:e}, {:e}] x [{:e}, {:e}] x [{:e}, {:e}], beyond the range of \
                 double precision",
                origin.x, far.x, origin.y, far.y, origin.z, far.z
            )));
        }
        let reach = origin.abs().max(far.abs());
        for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
            check_resolution(cell[axis], reach[axis], name)?;
        }
        Grid3::from_origin(origin, cell, n).map_err(|e| Error::Request(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Boxes over the whole double range map to about the unit box, exactly (a round trip
    // gives back every corner); lengths, areas and volumes scale by the unit's powers.
    #[test]
    fn the_3d_frame_maps_any_finite_box_to_about_the_unit_box() {
        for (lo, hi) in [
            (DVec3::ZERO, DVec3::new(4.0, 2.0, 1.0)),
            (DVec3::splat(-1e308), DVec3::splat(1e308)),
            (DVec3::splat(1e-300), DVec3::new(3e-300, 2e-300, 5e-300)),
            (DVec3::splat(0.0), DVec3::splat(f64::from_bits(64))),
            (DVec3::splat(1e16), DVec3::splat(1e16 + 64.0)),
            (
                DVec3::splat(1.6e308),
                DVec3::new(1.7e308, 1.75e308, 1.65e308),
            ),
        ] {
            let f = Frame3::of(&BBox3::new(lo, hi));
            for p in [lo, hi, 0.5 * lo + 0.5 * hi] {
                let q = f.to_local(p);
                assert!(q.abs().max_element() <= 18.0 && q.is_finite(), "{p} -> {q}");
                if (hi - lo).is_finite() && (p == lo || p == hi) {
                    assert_eq!(f.to_user(q), p, "exact round trip of {p}");
                }
            }
            let q = f.to_local(hi) - f.to_local(lo);
            assert!(
                q.max_element() >= 1.0 && q.max_element() <= 2.0,
                "{lo}..{hi} -> {q}"
            );
        }
        let f = Frame3::of(&BBox3::new(DVec3::ZERO, DVec3::splat(3e-300)));
        let unit = 2f64.powi(f.exponent());
        assert_eq!(f.length_to_user(1.5), 1.5 * unit);
        assert_eq!(f.area_to_user(1.5), 1.5 * unit * unit);
        assert_eq!(f.volume_to_user(2.0), 0.0, "below the smallest subnormal");
        assert_eq!(Frame3::of_points([]), Frame3::IDENTITY);
    }

    #[test]
    fn the_frame_maps_any_finite_box_to_about_the_unit_box() {
        for (lo, hi) in [
            (DVec2::new(0.0, 0.0), DVec2::new(4.0, 4.0)),
            (DVec2::splat(-1e308), DVec2::splat(1e308)),
            (DVec2::splat(1e-300), DVec2::splat(3e-300)),
            (DVec2::new(1e16, 1e16), DVec2::new(1e16 + 64.0, 1e16 + 64.0)),
            (DVec2::new(1.6e308, 1.6e308), DVec2::new(1.7e308, 1.75e308)),
        ] {
            let f = Frame::of(&BBox::new(lo, hi));
            for p in [lo, hi] {
                let q = f.to_local(p);
                assert!(q.abs().max_element() <= 18.0 && q.is_finite(), "{p} -> {q}");
                if (hi - lo).is_finite() {
                    assert_eq!(f.to_user(q), p, "exact round trip of {p}");
                }
            }
            let q = f.to_local(hi) - f.to_local(lo);
            assert!(q.max_element() >= 1.0, "{lo}..{hi} -> extent {q}");
        }
    }

    #[test]
    fn a_power_of_two_scale_round_trips_exactly() {
        let f = Frame::of(&BBox::new(DVec2::ZERO, DVec2::new(3.0, 1.0)));
        for p in [DVec2::new(0.5, 0.25), DVec2::new(3.0, 1.0), DVec2::ZERO] {
            assert_eq!(f.to_user(f.to_local(p)), p);
        }
    }
}
