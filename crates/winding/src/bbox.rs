//! Axis-aligned boxes.

use glam::DVec2;

/// A closed axis-aligned box `[min.x, max.x] × [min.y, max.y]`.
///
/// An empty box (no points added yet) has `min > max`; [`BBox::is_empty`] tells.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BBox {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl BBox {
    /// The empty box, the identity of [`BBox::union`].
    pub const EMPTY: BBox = BBox {
        min: DVec2::splat(f64::INFINITY),
        max: DVec2::splat(f64::NEG_INFINITY),
    };

    /// The box with corners `min` and `max` (not reordered).
    pub fn new(min: DVec2, max: DVec2) -> BBox {
        BBox { min, max }
    }

    /// The smallest box holding every point of `points`.
    pub fn from_points(points: impl IntoIterator<Item = DVec2>) -> BBox {
        points.into_iter().fold(BBox::EMPTY, BBox::including)
    }

    /// This box grown to hold `p`.
    pub fn including(self, p: DVec2) -> BBox {
        BBox {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box holding both boxes.
    pub fn union(self, other: BBox) -> BBox {
        BBox {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y)
    }

    /// `max - min`.
    pub fn size(&self) -> DVec2 {
        self.max - self.min
    }

    /// The centre of the box.
    pub fn center(&self) -> DVec2 {
        0.5 * (self.min + self.max)
    }

    /// Length of the diagonal (0 for a point, NaN-free for non-empty boxes).
    pub fn diagonal(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.size().length()
        }
    }

    /// The box grown on every side by `fraction` of its own extent in that axis, as Sculpt's
    /// `bbox_expand` does (0.05 adds 5 % of the width left and right, 5 % of the height top
    /// and bottom). A degenerate axis (zero extent) grows by `fraction` of the other axis'
    /// extent so that the result always has positive area for a non-point box.
    pub fn expanded_by_fraction(&self, fraction: f64) -> BBox {
        let size = self.size();
        let longest = size.x.max(size.y);
        let grow = DVec2::new(
            if size.x > 0.0 { size.x } else { longest },
            if size.y > 0.0 { size.y } else { longest },
        ) * fraction;
        BBox {
            min: self.min - grow,
            max: self.max + grow,
        }
    }

    /// True when `p` lies in the closed box.
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_box_is_identity_of_union() {
        let b = BBox::new(DVec2::new(0.0, 1.0), DVec2::new(2.0, 3.0));
        assert_eq!(BBox::EMPTY.union(b), b);
        assert!(BBox::EMPTY.is_empty());
        assert!(!b.is_empty());
    }

    #[test]
    fn expansion_grows_each_axis_by_its_own_extent() {
        let b = BBox::new(DVec2::ZERO, DVec2::new(10.0, 2.0)).expanded_by_fraction(0.1);
        assert_eq!(b.min, DVec2::new(-1.0, -0.2));
        assert_eq!(b.max, DVec2::new(11.0, 2.2));
    }
}
