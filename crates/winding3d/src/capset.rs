//! Alternative cone caps over a soup's boundary loops: the same loops, apexes lifted off the
//! loops' centroids, so that a box that one cap crosses can use a cap that stays clear of it.
//!
//! Any surface bounded by the loops closes the soup, so `w = X_caps − Ω_caps/4π` holds for
//! each cap set with its own crossing count `X_caps`. The box integral of `Ω_caps` is cheap
//! where the caps are far from the box and slow where they cross it (see
//! [`crate::CapIntegrator`]); the choice of cap per box only moves the cost.

use glam::DVec3;

use crate::Soup;
use crate::cap::CapField;
use crate::cellint::CapIntegrator;
use crate::geom::point_triangle_distance;
use crate::soup::collinear;

/// A set of cone caps over a soup's boundary loops, in the soup's local frame.
#[derive(Clone, Debug)]
pub struct CapSet {
    field: CapField,
}

impl CapSet {
    /// The caps' triangles (local frame), oriented to close the soup as the soup's own caps
    /// do.
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.field.tris
    }

    /// The integrator of this set's solid-angle field over boxes.
    pub fn integrator(&self) -> CapIntegrator<'_> {
        CapIntegrator::for_field(&self.field)
    }

    /// `min_T dist(p, T)` over the caps, or infinity when there are none.
    pub fn distance(&self, p: DVec3) -> f64 {
        self.field
            .tris
            .iter()
            .map(|t| point_triangle_distance(t[0], t[1], t[2], p))
            .fold(f64::INFINITY, f64::min)
    }
}

impl Soup {
    /// Cones over the soup's boundary loops with apex `c + lift · r · n` per loop: `c` the
    /// loop's vertex centroid (the soup's own caps, `lift = 0`), `r` the largest distance
    /// from it to a loop vertex, `n` the unit vector area of the loop (for a loop without
    /// one, such as an edge path traversed forth and back, the axis along which the loop is
    /// thinnest). With `lift = ±1` a planar circular loop gets cones of half-angle 45° on
    /// either side: a point on the flat cap at distance `δ` from the loop is `δ / √2` from
    /// one of them.
    pub fn lifted_caps(&self, lift: f64) -> CapSet {
        let mut caps = Vec::new();
        for pts in self.local_loops() {
            let c = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
            let r = pts.iter().map(|p| p.distance(c)).fold(0.0, f64::max);
            let area: DVec3 = (0..pts.len())
                .map(|k| 0.5 * (pts[k] - c).cross(pts[(k + 1) % pts.len()] - c))
                .sum();
            let n = if area.length() > 1e-6 * r * r {
                area.normalize()
            } else {
                let size = crate::BBox3::from_points(pts.iter().copied()).size();
                let mut axis = DVec3::ZERO;
                axis[size.min_position()] = 1.0;
                axis
            };
            let apex = c + lift * r * n;
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                if !collinear(apex, b, a) {
                    caps.push([apex, b, a]);
                }
            }
        }
        CapSet {
            field: CapField::new(&caps),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soup::tests::cube;

    #[test]
    fn lifted_caps_close_the_soup_like_its_own() {
        // A cube missing its top face: the loop is the top square. Any cap over it gives the
        // same winding number once its crossings are counted, so Ω_caps differs between cap
        // sets by 4π exactly where the crossing counts differ.
        let mut tris = cube();
        tris.drain(2..4); // the top face
        let (soup, _) = Soup::from_triangles(&tris).unwrap();
        assert_eq!(soup.report().loops.len(), 1);
        let own = soup.lifted_caps(0.0);
        assert_eq!(own.triangles(), soup.local_caps());
        for lift in [-1.0, 1.0] {
            let lifted = soup.lifted_caps(lift);
            assert_eq!(lifted.triangles().len(), 4);
            // The apex is off the loop's plane by the loop's radius, on either side.
            let apex = lifted.triangles()[0][0];
            let plane = soup.local_caps()[0][0];
            let r = soup.local_loops()[0][0].distance(plane);
            assert!(((apex - plane).length() - r).abs() < 1e-12);
            assert!(lifted.distance(plane) > 0.5 * r);
        }
    }
}
