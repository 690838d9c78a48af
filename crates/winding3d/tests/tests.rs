//! Data-driven and property tests of `winding3d`: the fast form against the direct sum, the
//! on-surface convention, the treecode bound, lattices and determinism.

use glam::DVec3;
use proptest::prelude::*;
use winding3d::{Lattice, Soup, SoupOptions, Weld, point_triangle_distance};

/// Tolerance of fast against direct evaluation, in winding-number units.
const AGREEMENT: f64 = 1e-12;

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// The unit cube `[0, 1]³` shifted by `o` and scaled by `s`, 12 outward triangles.
fn cube(o: DVec3, s: f64) -> Vec<[DVec3; 3]> {
    let q = |a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]| {
        let f = |p: [f64; 3]| o + s * DVec3::from_array(p);
        [[f(a), f(b), f(c)], [f(a), f(c), f(d)]]
    };
    [
        q([0., 0., 0.], [0., 1., 0.], [1., 1., 0.], [1., 0., 0.]),
        q([0., 0., 1.], [1., 0., 1.], [1., 1., 1.], [0., 1., 1.]),
        q([0., 0., 0.], [1., 0., 0.], [1., 0., 1.], [0., 0., 1.]),
        q([0., 1., 0.], [0., 1., 1.], [1., 1., 1.], [1., 1., 0.]),
        q([0., 0., 0.], [0., 0., 1.], [0., 1., 1.], [0., 1., 0.]),
        q([1., 0., 0.], [1., 1., 0.], [1., 1., 1.], [1., 0., 1.]),
    ]
    .concat()
}

/// Distance from `p` to the nearest triangle edge of the soup (the direct sum's conditioning).
fn edge_distance(tris: &[[DVec3; 3]], p: DVec3) -> f64 {
    let seg = |a: DVec3, b: DVec3| {
        let d = b - a;
        let t = ((p - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        p.distance(a + t * d)
    };
    tris.iter()
        .flat_map(|t| [seg(t[0], t[1]), seg(t[1], t[2]), seg(t[2], t[0])])
        .fold(f64::INFINITY, f64::min)
}

fn check_agreement(tris: &[[DVec3; 3]], soup: &Soup, points: &[DVec3]) {
    check_values(tris, soup, points, &soup.winding_numbers(points));
}

/// `fast[i]` is the winding number at `points[i]`, within the agreement of the direct sum.
fn check_values(tris: &[[DVec3; 3]], soup: &Soup, points: &[DVec3], fast: &[f64]) {
    for (p, &w) in points.iter().zip(fast) {
        assert!(w.is_finite(), "{p}: {w}");
        let direct = soup.winding_number_direct(*p);
        // Near an edge a triangle's solid angle varies like an angle around it: rounding of
        // the point (~1e-16 of the coordinates) moves it by ~1e-16/distance per triangle.
        let d = edge_distance(tris, *p);
        let allowance = if d > 0.0 {
            1e-15 * tris.len() as f64 / d
        } else {
            0.0
        };
        assert!(
            (w - direct).abs() <= AGREEMENT + allowance,
            "at {p}: fast {w} vs direct {direct} (edge distance {d:e})"
        );
    }
}

/// Lattice-coordinate closed boxes with triangles removed, flipped or duplicated: open
/// boundaries, double-multiplicity loops, exact ties on rays through edges and vertices.
fn messy_soup() -> impl Strategy<Value = Vec<[DVec3; 3]>> {
    (
        prop::collection::vec(((-2i32..=2), (-2i32..=2), (-2i32..=2), (1i32..=3)), 1..4),
        prop::collection::vec((0usize..36, 0u8..4), 0..6),
    )
        .prop_map(|(boxes, edits)| {
            let mut tris: Vec<[DVec3; 3]> = boxes
                .iter()
                .flat_map(|&(x, y, z, s)| {
                    cube(v(x as f64, y as f64, z as f64) * 0.5, s as f64 * 0.5)
                })
                .collect();
            let mut removed = Vec::new();
            for (k, what) in edits {
                let k = k % tris.len();
                match what {
                    0 => removed.push(k),
                    1 => tris[k] = [tris[k][0], tris[k][2], tris[k][1]],
                    2 => {
                        let t = tris[k];
                        tris.push(t)
                    }
                    _ => {
                        // An odd extra triangle (open, skew).
                        let t = tris[k];
                        tris.push([t[0], t[1], t[2] + v(0.25, 0.5, -0.25)]);
                    }
                }
            }
            removed.sort_unstable();
            removed.dedup();
            for k in removed.into_iter().rev() {
                tris.remove(k);
            }
            tris
        })
}

fn query_points() -> impl Strategy<Value = Vec<DVec3>> {
    prop::collection::vec(
        prop_oneof![
            // On the quarter lattice: on faces, edges, vertices and rays through them.
            ((-8i32..=10), (-8i32..=10), (-8i32..=10))
                .prop_map(|(x, y, z)| v(x as f64, y as f64, z as f64) * 0.25),
            ((-2.2f64..2.7), (-2.2f64..2.7), (-2.2f64..2.7)).prop_map(|(x, y, z)| v(x, y, z)),
        ],
        1..24,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn fast_equals_direct_on_messy_lattice_soups(tris in messy_soup(), points in query_points()) {
        let (soup, _) = Soup::from_triangles_with(&tris, &SoupOptions { weld: Weld::None }).unwrap();
        check_agreement(&tris, &soup, &points);
    }

    /// The lattice form, whose cap term comes from interpolants of the far cap triangles:
    /// lattices from one point to a few hundred, thin or stretched along any axis, their
    /// points on the soup's quarter lattice or off it.
    #[test]
    fn lattice_equals_direct_on_messy_lattice_soups(
        tris in messy_soup(),
        origin in ((-12i32..=0), (-12i32..=0), (-12i32..=0)),
        off in 0f64..1.0,
        steps in ((1i32..=6), (1i32..=6), (1i32..=6)),
        n in ((1usize..=12), (1usize..=12), (1usize..=12)),
    ) {
        let (soup, _) = Soup::from_triangles_with(&tris, &SoupOptions { weld: Weld::None }).unwrap();
        let lattice = Lattice {
            origin: v(origin.0 as f64, origin.1 as f64, origin.2 as f64) * 0.25 + DVec3::splat(off * 0.1),
            step: v(steps.0 as f64, steps.1 as f64, steps.2 as f64) * 0.125,
            n: [n.0, n.1, n.2],
        };
        let mut points = Vec::new();
        for k in 0..lattice.n[2] {
            for j in 0..lattice.n[1] {
                for i in 0..lattice.n[0] {
                    points.push(lattice.point(i, j, k));
                }
            }
        }
        check_values(&tris, &soup, &points, &soup.winding_numbers_on_lattice(&lattice));
    }

    #[test]
    fn fast_equals_direct_near_the_surface(tris in messy_soup(), picks in prop::collection::vec((0usize..1000, 0.05f64..0.9, 0.05f64..0.9, -8f64..-2.0), 1..16)) {
        let (soup, _) = Soup::from_triangles(&tris).unwrap();
        // Points just off a triangle's interior, 1e-8 to 1e-2 away, on either side.
        let points: Vec<DVec3> = picks.iter().map(|&(k, u, w, e)| {
            let t = tris[k % tris.len()];
            let (u, w) = if u + w > 0.95 { (u * 0.5, w * 0.5) } else { (u, w) };
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            let side = if k % 2 == 0 { 1.0 } else { -1.0 };
            t[0] + u * (t[1] - t[0]) + w * (t[2] - t[0]) + side * 10f64.powf(e) * n
        }).collect();
        check_agreement(&tris, &soup, &points);
    }

    #[test]
    fn fast_equals_direct_on_random_triangle_soups(seed in any::<u64>(), n in 1usize..40) {
        let mut s = seed;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let tris: Vec<[DVec3; 3]> = (0..n).map(|_| {
            let c = v(next(), next(), next()) * 2.0;
            [c, c + v(next() - 0.5, next() - 0.5, next() - 0.5), c + v(next() - 0.5, next() - 0.5, next() - 0.5)]
        }).collect();
        let (soup, _) = Soup::from_triangles(&tris).unwrap();
        let points: Vec<DVec3> = (0..20).map(|_| v(next(), next(), next()) * 3.0 - DVec3::splat(0.5)).collect();
        check_agreement(&tris, &soup, &points);
    }
}

#[test]
fn closed_cube_inside_outside_and_on_the_surface() {
    let (soup, _) = Soup::from_triangles(&cube(DVec3::ZERO, 1.0)).unwrap();
    let cases = [
        (v(0.5, 0.5, 0.5), 1.0),
        (v(1.5, 0.5, 0.5), 0.0),
        (v(0.5, 0.5, 1.0), 0.5),   // on a face
        (v(0.5, 0.0, 0.0), 0.25),  // on an edge: dihedral π/2 over 2π
        (v(0.0, 0.0, 0.0), 0.125), // at a vertex: octant over 4π
        (v(0.25, 0.25, 0.0), 0.5), // on a face diagonal (an edge between coplanar triangles)
        (v(-1.0, 0.0, 0.0), 0.0),  // on the ray through an edge
        (v(-1.0, 0.5, 0.5), 0.0),
        (v(0.5, 1.0, 0.5), 0.5),
    ];
    for (p, want) in cases {
        let fast = soup.winding_number(p);
        let direct = soup.winding_number_direct(p);
        assert!((fast - want).abs() < 1e-14, "{p}: fast {fast}, want {want}");
        assert!(
            (direct - want).abs() < 1e-14,
            "{p}: direct {direct}, want {want}"
        );
    }
}

#[test]
fn flipping_negates_the_winding_number() {
    let mut tris = cube(DVec3::ZERO, 1.0);
    tris.truncate(10);
    let (soup, _) = Soup::from_triangles(&tris).unwrap();
    let flipped = soup.flipped();
    for p in [v(0.5, 0.5, 0.5), v(0.2, 0.7, 1.3), v(2.0, -1.0, 0.5)] {
        assert!((soup.winding_number(p) + flipped.winding_number(p)).abs() < AGREEMENT);
    }
}

/// A sphere of `n × 2n` quads (latitude-longitude) with every `hole`-th quad removed.
fn holey_sphere(n: usize, hole: usize) -> Vec<[DVec3; 3]> {
    let pt = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        let ph = std::f64::consts::PI * j as f64 / n as f64;
        v(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())
    };
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..2 * n {
            if hole > 0 && (i * 2 * n + j) % hole == 3 && i > 0 && i + 1 < n {
                continue;
            }
            let (a, b, c, d) = (pt(i, j), pt(i + 1, j), pt(i + 1, j + 1), pt(i, j + 1));
            if i > 0 {
                tris.push([a, b, d]);
            }
            if i + 1 < n {
                tris.push([b, c, d]);
            }
        }
    }
    tris
}

#[test]
fn many_holes_still_agree() {
    // (The treecode and the lattice tiles, used past 512 caps, are tested in cap.rs and
    // tiles.rs with the tree forced.)
    let tris = holey_sphere(24, 7);
    let (soup, _) = Soup::from_triangles(&tris).unwrap();
    assert!(soup.local_caps().len() > 32, "{}", soup.local_caps().len());
    let points: Vec<DVec3> = (0..400)
        .map(|k| {
            let t = k as f64;
            v(
                (t * 0.731).sin() * 1.3,
                (t * 0.377).cos() * 1.3,
                (t * 0.123).sin() * 1.3,
            )
        })
        .collect();
    check_agreement(&tris, &soup, &points);
}

#[test]
fn lattice_evaluation_matches_point_evaluation() {
    let tris = holey_sphere(12, 9);
    let (soup, _) = Soup::from_triangles(&tris).unwrap();
    let lattice = Lattice {
        origin: v(-1.05, -1.1, -1.15),
        step: v(0.1, 0.11, 0.115),
        n: [22, 20, 21],
    };
    let grid = soup.winding_numbers_on_lattice(&lattice);
    let mut points = Vec::new();
    for k in 0..lattice.n[2] {
        for j in 0..lattice.n[1] {
            for i in 0..lattice.n[0] {
                points.push(lattice.point(i, j, k));
            }
        }
    }
    // The lattice's cap term is interpolated where the caps are far: the same within the
    // cap tolerance (in winding units), not bit for bit.
    let pointwise = soup.winding_numbers(&points);
    let worst = grid
        .iter()
        .zip(&pointwise)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 2.0 * winding3d::CAP_TOLERANCE, "{worst}");
    check_values(&tris, &soup, &points, &grid);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let tris = holey_sphere(16, 5);
    let (soup, _) = Soup::from_triangles(&tris).unwrap();
    let lattice = Lattice {
        origin: v(-1.2, -1.2, -1.2),
        step: DVec3::splat(0.1),
        n: [25, 25, 25],
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| soup.winding_numbers_on_lattice(&lattice))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

#[test]
fn far_from_the_origin_precision_is_kept() {
    let tris = cube(v(1e9, -3e9, 5e8), 1.0);
    let (soup, _) = Soup::from_triangles(&tris).unwrap();
    assert_eq!(
        soup.winding_number(v(1e9 + 0.5, -3e9 + 0.5, 5e8 + 0.5)),
        1.0
    );
    assert_eq!(
        soup.winding_number(v(1e9 + 1.5, -3e9 + 0.5, 5e8 + 0.5)),
        0.0
    );
}

#[test]
fn an_empty_soup_winds_zero() {
    let (soup, w) = Soup::from_triangles(&[]).unwrap();
    assert!(w.is_empty() && soup.is_empty());
    assert_eq!(soup.winding_number(DVec3::ONE), 0.0);
    assert_eq!(soup.winding_number_direct(DVec3::ONE), 0.0);
}

#[test]
fn point_triangle_distance_is_euclidean() {
    let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
    assert!(
        (point_triangle_distance(t[0], t[1], t[2], v(-1.0, -1.0, 0.0)) - 2f64.sqrt()).abs() < 1e-15
    );
}

/// A lattice point 1e-18 from three cap triangles (the cone's apex, a rounded centroid,
/// leaves the cap that close to the lattice) right over a spoke: each triangle's solid angle
/// there is about ±π, which plain double arithmetic got as 0 or ±2π (fast off by ½). Found
/// by `fast_equals_direct_on_messy_lattice_soups`.
#[test]
fn fast_equals_direct_a_hair_off_a_cap_spoke() {
    let v = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
    let tris = vec![
        [v(1., 0., 0.5), v(2., 1., 0.5), v(2., 0., 0.5)],
        [v(1., 0., 1.5), v(2., 0., 1.5), v(2., 1., 1.5)],
        [v(1., 0., 1.5), v(2., 1., 1.5), v(1., 1., 1.5)],
        [v(1., 0., 0.5), v(2., 0., 0.5), v(2., 0., 1.5)],
        [v(1., 0., 0.5), v(2., 0., 1.5), v(1., 0., 1.5)],
        [v(1., 1., 0.5), v(2., 1., 1.5), v(2., 1., 0.5)],
        [v(1., 0., 0.5), v(1., 0., 1.5), v(1., 1., 1.5)],
        [v(2., 0., 0.5), v(2., 1., 0.5), v(2., 1., 1.5)],
        [v(2., 0., 0.5), v(2., 1., 1.5), v(2., 0., 1.5)],
        [v(1., 0., 0.5), v(1., 1., 0.5), v(2.25, 1.5, 0.25)],
    ];
    let (soup, _) = Soup::from_triangles_with(&tris, &SoupOptions { weld: Weld::None }).unwrap();
    let points: Vec<DVec3> = (0..=12).map(|k| v(k as f64 * 0.25, 0.5, 0.75)).collect();
    check_agreement(&tris, &soup, &points);
}
