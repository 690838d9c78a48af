//! Alternative cone caps over a soup's boundary loops: the same loops, apexes lifted off the
//! loops' centroids, so that a box that one cap crosses can use a cap that stays clear of it.
//!
//! Any surface bounded by the loops closes the soup, so `w = X_caps − Ω_caps/4π` holds for
//! each cap set with its own crossing count `X_caps`. The box integral of `Ω_caps` is cheap
//! where the caps are far from the box and slow where they cross it (see
//! [`crate::CapIntegrator`]); the choice of cap per box only moves the cost.

use glam::DVec3;
use rayon::prelude::*;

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

    /// The cells between the planes `planes` (local frame, index `(k·ny + j)·nx + i`) whose
    /// centre is within `reach` of a cap, with that distance, by cell index. Blocks of cells
    /// are split in eight while their centre is within `reach` plus their half-diagonal of
    /// a cap, so the work follows the caps' surface, not their bounding boxes (a cone over a
    /// long loop can fill a box of the grid's size). Parallel over blocks of 8³ cells.
    pub fn cells_near(&self, planes: [&[f64]; 3], reach: f64) -> Vec<(usize, f64)> {
        const BLOCK: usize = 8;
        let n = planes.map(|p| p.len().saturating_sub(1));
        if n.contains(&0) {
            return Vec::new();
        }
        let per = n.map(|v| v.div_ceil(BLOCK));
        let mut cells: Vec<(usize, f64)> = (0..per[0] * per[1] * per[2])
            .into_par_iter()
            .flat_map_iter(|t| {
                let at = [t % per[0], (t / per[0]) % per[1], t / (per[0] * per[1])];
                let lo = at.map(|v| v * BLOCK);
                let hi = [0, 1, 2].map(|a| (lo[a] + BLOCK).min(n[a]));
                let mut out = Vec::new();
                self.descend(planes, n, reach, lo, hi, &mut out);
                out
            })
            .collect();
        cells.par_sort_unstable_by_key(|c| c.0);
        cells
    }

    fn descend(
        &self,
        planes: [&[f64]; 3],
        n: [usize; 3],
        reach: f64,
        lo: [usize; 3],
        hi: [usize; 3],
        out: &mut Vec<(usize, f64)>,
    ) {
        let corner =
            |at: [usize; 3]| DVec3::new(planes[0][at[0]], planes[1][at[1]], planes[2][at[2]]);
        let (min, max) = (corner(lo), corner(hi));
        let spread = 0.5 * min.distance(max);
        let d = self.distance_within(0.5 * (min + max), reach + spread);
        if d >= reach + spread {
            return;
        }
        if (0..3).all(|a| hi[a] - lo[a] == 1) {
            if d < reach {
                out.push(((lo[2] * n[1] + lo[1]) * n[0] + lo[0], d));
            }
            return;
        }
        for (l, h) in octants(lo, hi) {
            self.descend(planes, n, reach, l, h, out);
        }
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
        if lift == 0.0 {
            // The soup's own caps: their field (tree and moments) is built already.
            return CapSet {
                field: self.cap_field().clone(),
            };
        }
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

/// The eight halves of the index box `lo..hi` (fewer along an axis one index wide), the
/// lower half first, z slowest.
pub(crate) fn octants(lo: [usize; 3], hi: [usize; 3]) -> Vec<([usize; 3], [usize; 3])> {
    let halves = |a: usize| {
        let mid = lo[a] + (hi[a] - lo[a]).div_ceil(2);
        if hi[a] - lo[a] > 1 {
            vec![(lo[a], mid), (mid, hi[a])]
        } else {
            vec![(lo[a], hi[a])]
        }
    };
    let mut out = Vec::with_capacity(8);
    for &(z0, z1) in &halves(2) {
        for &(y0, y1) in &halves(1) {
            for &(x0, x1) in &halves(0) {
                out.push(([x0, y0, z0], [x1, y1, z1]));
            }
        }
    }
    out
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
            // The cells near the caps: every cell centre within reach, and no other, on a
            // grid of 19 × 13 × 11 cells (blocks of 8³ cells and their halves, cut short).
            let planes = |n: usize, lo: f64, hi: f64| -> Vec<f64> {
                (0..=n)
                    .map(|i| lo + (hi - lo) * i as f64 / n as f64)
                    .collect()
            };
            let (xs, ys, zs) = (
                planes(19, -1.6, 1.7),
                planes(13, -1.5, 1.4),
                planes(11, -1.2, 0.9),
            );
            let reach = 0.3;
            let near = caps.cells_near([&xs, &ys, &zs], reach);
            let mut expected = Vec::new();
            for k in 0..11 {
                for j in 0..13 {
                    for i in 0..19 {
                        let c = 0.5
                            * DVec3::new(xs[i] + xs[i + 1], ys[j] + ys[j + 1], zs[k] + zs[k + 1]);
                        let d = caps.distance_within(c, reach);
                        if d < reach {
                            expected.push(((k * 13 + j) * 19 + i, d));
                        }
                    }
                }
            }
            assert!(expected.len() > 50 && expected.len() < 19 * 13 * 11 / 2);
            assert_eq!(near.len(), expected.len());
            for (a, b) in near.iter().zip(&expected) {
                assert_eq!(a.0, b.0);
                assert!((a.1 - b.1).abs() < 1e-15, "{a:?} {b:?}");
            }
        }
    }
}
