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
    /// do, in the order of the cap tree (not the loops').
    pub fn triangles(&self) -> &[[DVec3; 3]] {
        &self.field.tris
    }

    /// The integrator of this set's solid-angle field over boxes.
    pub fn integrator(&self) -> CapIntegrator<'_> {
        CapIntegrator::for_field(&self.field)
    }

    /// `min(reach, min_T dist(p, T))` over the caps (`reach` when there are none): the cap
    /// tree skips every node whose bounding ball is `reach`, or the nearest triangle found so
    /// far, away from `p`.
    pub fn distance_within(&self, p: DVec3, reach: f64) -> f64 {
        let nodes = &self.field.nodes;
        let mut best = reach;
        let mut stack = if nodes.is_empty() { vec![] } else { vec![0] };
        while let Some(k) = stack.pop() {
            let node = &nodes[k];
            if p.distance(node.center) - node.radius >= best {
                continue;
            }
            match node.children {
                Some((l, r)) => {
                    stack.push(r);
                    stack.push(l);
                }
                None => {
                    let (s, e) = node.range;
                    for t in &self.field.tris[s..e] {
                        best = best.min(point_triangle_distance(t[0], t[1], t[2], p));
                    }
                }
            }
        }
        best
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
            // A loop that encloses (almost) no vector area, such as a path traversed forth
            // and back, has no normal worth the name; any direction closes it as well.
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
        // A cube missing its top face: the loop is the top square.
        let mut tris = cube();
        tris.drain(2..4); // the top face
        let (soup, _) = Soup::from_triangles(&tris).unwrap();
        assert_eq!(soup.report().loops.len(), 1);
        let sorted = |t: &[[DVec3; 3]]| {
            let mut v: Vec<[f64; 9]> = t
                .iter()
                .map(|t| {
                    [t[0], t[1], t[2]]
                        .map(|p| p.to_array())
                        .concat()
                        .try_into()
                        .unwrap()
                })
                .collect();
            v.sort_by(|a, b| a.partial_cmp(b).unwrap());
            v
        };
        assert_eq!(
            sorted(soup.lifted_caps(0.0).triangles()),
            sorted(soup.local_caps())
        );
        let vector_area = |t: &[[DVec3; 3]]| -> DVec3 {
            t.iter()
                .map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[0]))
                .sum()
        };
        let own_area = vector_area(soup.local_caps());
        let centre = soup.local_caps()[0][0];
        let r = soup.local_loops()[0][0].distance(centre);
        for lift in [-1.0, 1.0] {
            let lifted = soup.lifted_caps(lift);
            assert_eq!(lifted.triangles().len(), 4);
            // Same boundary, so the same vector area.
            assert!((vector_area(lifted.triangles()) - own_area).length() < 1e-12);
            // The apex is off the loop's centre by its radius, on the side `lift` says of the
            // loop's vector area (minus the own caps': a cap runs against its loop).
            let apex = lifted.triangles()[0][0];
            let side = (apex - centre).dot(-own_area.normalize());
            assert!((side - lift * r).abs() < 1e-12, "{side}");
            // Soup + lifted caps is closed: its solid angles add up to 4π times an integer.
            for p in [
                DVec3::new(0.1, -0.2, 0.05),
                DVec3::new(0.3, 0.1, 0.45),
                DVec3::new(-0.1, 0.2, 0.9),
                DVec3::new(0.7, 0.6, -0.2),
            ] {
                let caps: f64 = lifted
                    .triangles()
                    .iter()
                    .map(|t| crate::solid_angle(t[0], t[1], t[2], p))
                    .sum();
                let w = soup.winding_number_direct(p + soup.origin());
                let turns = w + caps / (4.0 * std::f64::consts::PI);
                assert!((turns - turns.round()).abs() < 1e-12, "{p}: {turns}");
            }
            assert!(lifted.distance_within(centre, 10.0) > 0.5 * r);
        }
    }

    #[test]
    fn distance_within_is_the_nearest_triangle_up_to_the_reach() {
        // A loop of 40 edges (a wavy ring), so that the cap tree has several levels.
        let ring: Vec<DVec3> = (0..40)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 40.0;
                DVec3::new(a.cos(), a.sin(), 0.2 * (3.0 * a).sin())
            })
            .collect();
        let tris: Vec<[DVec3; 3]> = (0..40)
            .map(|k| [DVec3::new(0.0, 0.0, -1.0), ring[k], ring[(k + 1) % 40]])
            .collect();
        let (soup, _) = Soup::from_triangles(&tris).unwrap();
        for lift in [-1.0, 0.0, 1.0] {
            let caps = soup.lifted_caps(lift);
            for i in 0..200 {
                let p = DVec3::new(
                    (i as f64 * 0.37).sin() * 1.5,
                    (i as f64 * 0.73).cos() * 1.5,
                    (i as f64 * 0.11).sin(),
                );
                let brute = caps
                    .triangles()
                    .iter()
                    .map(|t| point_triangle_distance(t[0], t[1], t[2], p))
                    .fold(f64::INFINITY, f64::min);
                for reach in [0.1, 0.5, 10.0] {
                    assert_eq!(caps.distance_within(p, reach), brute.min(reach));
                }
            }
        }
    }
}
