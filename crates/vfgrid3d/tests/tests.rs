//! Tests of `vfgrid3d` against independent computations: exact fractions of closed surfaces
//! against clipped volumes by the divergence theorem (2D exact areas from `vfgrid` on the
//! cell faces), sampled → exact as `k` grows on messy surfaces, determinism.

use glam::DVec3;
use vfgrid3d::{Grid3, Method, VolumeFractions3};
use winding3d::{BBox3, Soup};

/// The largest absolute difference between two equally long value lists.
fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// A torus (major radius `big`, minor `small`) of `nu × nv` quads, outward, tilted.
fn torus(nu: usize, nv: usize, big: f64, small: f64) -> Vec<[DVec3; 3]> {
    let (ca, sa) = (0.3f64.cos(), 0.3f64.sin());
    let p = |i: usize, j: usize| {
        let u = std::f64::consts::TAU * i as f64 / nu as f64;
        let w = std::f64::consts::TAU * j as f64 / nv as f64;
        let q = v(
            (big + small * w.cos()) * u.cos(),
            (big + small * w.cos()) * u.sin(),
            small * w.sin(),
        );
        v(q.x, ca * q.y - sa * q.z, sa * q.y + ca * q.z) + v(0.013, -0.021, 0.007)
    };
    let mut t = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            t.push([a, b, c]);
            t.push([a, c, d]);
        }
    }
    t
}

/// A UV sphere, outward (or inward with `inward`).
fn sphere(c: DVec3, r: f64, n: usize, inward: bool) -> Vec<[DVec3; 3]> {
    let p = |i: usize, j: usize| {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        let ph = std::f64::consts::PI * j as f64 / n as f64;
        // Exact poles, so that the mesh is closed without welding.
        let (s, co) = if i == 0 {
            (0.0, 1.0)
        } else if i == n {
            (0.0, -1.0)
        } else {
            (th.sin(), th.cos())
        };
        let ph = if j == 2 * n { 0.0 } else { ph };
        c + r * v(s * ph.cos(), s * ph.sin(), co)
    };
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..2 * n {
            let (a, b, cc, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if i > 0 {
                t.push([a, b, d]);
            }
            if i + 1 < n {
                t.push([b, cc, d]);
            }
        }
    }
    if inward {
        for tri in &mut t {
            tri.swap(1, 2);
        }
    }
    t
}

/// `vol(M ∩ B)` for a closed outward mesh `M`, independently of `vfgrid3d`: the divergence
/// theorem with `F = (p − q)/3`, `q` the box's lowest corner, gives the clipped triangles'
/// `(a − q) · (vector area)` plus, on the three faces not through `q`, the face's distance
/// from `q` times the area of the face inside `M` — that area from `vfgrid`'s exact 2D
/// fractions of the mesh's cross-section by the face plane.
fn clipped_volume(mesh: &[[DVec3; 3]], b: &BBox3) -> f64 {
    let q = b.min;
    let mut total = 0.0;
    for t in mesh {
        let mut poly = t.to_vec();
        for axis in 0..3 {
            poly = clip(&poly, axis, b.min[axis], true);
            poly = clip(&poly, axis, b.max[axis], false);
        }
        if poly.len() < 3 {
            continue;
        }
        let mut area = DVec3::ZERO;
        for k in 1..poly.len() - 1 {
            area += 0.5 * (poly[k] - poly[0]).cross(poly[k + 1] - poly[0]);
        }
        total += (poly[0] - q).dot(area);
    }
    for axis in 0..3 {
        let (bb, cc) = ((axis + 1) % 3, (axis + 2) % 3);
        let plane = b.max[axis];
        let mut lines = Vec::new();
        let e = DVec3::from_array({
            let mut a = [0.0; 3];
            a[axis] = 1.0;
            a
        });
        for t in mesh {
            let n = (t[1] - t[0]).cross(t[2] - t[0]);
            let mut pts = Vec::new();
            for k in 0..3 {
                // The crossing of an edge, computed the same way from both of its triangles.
                let (u, w) = if key(t[k]) < key(t[(k + 1) % 3]) {
                    (t[k], t[(k + 1) % 3])
                } else {
                    (t[(k + 1) % 3], t[k])
                };
                let (du, dw) = (u[axis] - plane, w[axis] - plane);
                if (du < 0.0) != (dw < 0.0) {
                    let x = u + (w - u) * (du / (du - dw));
                    pts.push(glam::DVec2::new(x[bb], x[cc]));
                }
            }
            if pts.len() == 2 {
                let dir = e.cross(n);
                let tangent = glam::DVec2::new(dir[bb], dir[cc]);
                if (pts[1] - pts[0]).dot(tangent) < 0.0 {
                    pts.swap(0, 1);
                }
                lines.push(pts);
            }
        }
        let (soup, _) = winding::Soup::from_polylines(&lines).expect("finite");
        let rect = vfgrid::BBox::new(
            glam::DVec2::new(b.min[bb], b.min[cc]),
            glam::DVec2::new(b.max[bb], b.max[cc]),
        );
        let grid = vfgrid::Grid::new(rect, 1, 1).expect("a box");
        let frac = vfgrid::VolumeFractions::compute(&soup, &grid, vfgrid::Method::Exact)
            .expect("computes")
            .values()[0];
        let face_area = rect.size().x * rect.size().y;
        total += (plane - q[axis]) * frac * face_area;
    }
    total / 3.0
}

fn key(p: DVec3) -> (u64, u64, u64) {
    (p.x.to_bits(), p.y.to_bits(), p.z.to_bits())
}

fn clip(poly: &[DVec3], axis: usize, plane: f64, above: bool) -> Vec<DVec3> {
    let mut out = Vec::new();
    let side = |p: &DVec3| {
        if above {
            p[axis] - plane
        } else {
            plane - p[axis]
        }
    };
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (dp, dq) = (side(&p), side(&q));
        if dp >= 0.0 {
            out.push(p);
        }
        if (dp > 0.0 && dq < 0.0) || (dp < 0.0 && dq > 0.0) {
            out.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    out
}

fn check_against_clipped_volumes(mesh: &[[DVec3; 3]], grid: &Grid3) {
    let (soup, warnings) = Soup::from_triangles(mesh).unwrap();
    assert!(soup.report().is_closed(), "{warnings:?}");
    let vf = VolumeFractions3::compute(&soup, grid, Method::Exact).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..grid.nz() {
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                let b = grid.cell_bbox(i, j, k);
                let want = clipped_volume(mesh, &b) / grid.cell_volume();
                worst = worst.max((vf.get(i, j, k) - want).abs());
            }
        }
    }
    assert!(worst <= 1e-12, "worst cell differs by {worst:e}");
}

#[test]
fn exact_fractions_of_a_torus_equal_clipped_volumes() {
    let mesh = torus(40, 16, 1.0, 0.35);
    let grid = Grid3::new(BBox3::new(v(-1.5, -1.5, -0.9), v(1.5, 1.5, 0.9)), 9, 8, 7).unwrap();
    check_against_clipped_volumes(&mesh, &grid);
    // Shifted and anisotropic.
    check_against_clipped_volumes(&mesh, &grid.shifted(v(0.0371, -0.113, 0.05)));
}

// A scanned surface (the Stanford bunny of fixtures/solid, 3 674 triangles of uneven
// sizes at every angle, none aligned with the grid).
#[test]
fn exact_fractions_of_the_bunny_equal_clipped_volumes() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/solid/bunny.stl"
    );
    let list = winding3d::io::read_stl(&std::fs::read(path).unwrap()).unwrap();
    let grid = Grid3::new(BBox3::new(v(-5.1, -0.2, -3.9), v(5.1, 9.8, 3.9)), 10, 9, 8).unwrap();
    check_against_clipped_volumes(&list.triangles, &grid.shifted(v(0.0123, -0.0456, 0.0789)));
}

#[test]
fn exact_fractions_of_nested_spheres_with_a_cavity_equal_clipped_volumes() {
    let mut mesh = sphere(v(0.01, 0.02, -0.03), 1.0, 14, false);
    mesh.extend(sphere(v(0.1, -0.05, 0.0), 0.5, 10, true));
    let grid = Grid3::new(BBox3::new(v(-1.1, -1.2, -1.05), v(1.2, 1.1, 1.1)), 7, 6, 8).unwrap();
    check_against_clipped_volumes(&mesh, &grid);
}

#[test]
fn total_volume_of_a_closed_surface_is_its_enclosed_volume() {
    let mesh = torus(60, 20, 1.0, 0.3);
    let (soup, _) = Soup::from_triangles(&mesh).unwrap();
    let grid = Grid3::new(
        BBox3::new(v(-1.6, -1.6, -1.0), v(1.6, 1.6, 1.0)),
        23,
        19,
        17,
    )
    .unwrap();
    let vf = VolumeFractions3::compute(&soup, &grid, Method::Exact).unwrap();
    let total: f64 = vf.values().iter().sum::<f64>() * grid.cell_volume();
    assert!(
        (total - soup.report().signed_volume).abs() < 1e-12,
        "{total} vs {}",
        soup.report().signed_volume
    );
    // Raw values: rounding may leave a full cell at 1 + 1e-16, never more.
    let r = vf.out_of_range();
    assert!(
        r.max.is_none_or(|m| m.0 < 1.0 + 1e-13) && r.min.is_none_or(|m| m.0 > -1e-13),
        "{r:?}"
    );
}

/// A torus with holes punched, a patch duplicated and a patch flipped.
fn messy_torus() -> Vec<[DVec3; 3]> {
    let mut t = torus(24, 10, 1.0, 0.4);
    for k in [7usize, 8, 9, 100, 101, 250, 251, 252, 253] {
        t[k] = [DVec3::ZERO; 3]; // removed below
    }
    for k in 300..306 {
        t.push(t[k]);
    }
    for k in 400..406 {
        t[k].swap(1, 2);
    }
    t.retain(|tri| tri[0] != tri[1]);
    t
}

#[test]
fn sampled_fractions_converge_to_exact_on_a_messy_surface() {
    let mesh = messy_torus();
    let (soup, _) = Soup::from_triangles(&mesh).unwrap();
    assert!(!soup.report().is_closed());
    let grid = Grid3::new(BBox3::new(v(-1.5, -1.5, -0.8), v(1.5, 1.5, 0.8)), 10, 10, 6).unwrap();
    let exact = VolumeFractions3::compute(&soup, &grid, Method::Exact).unwrap();
    let mut errors = Vec::new();
    for k in [2usize, 4, 8, 16] {
        let s = VolumeFractions3::compute(&soup, &grid, Method::Sampled { k }).unwrap();
        let mean: f64 = s
            .values()
            .iter()
            .zip(exact.values())
            .map(|(a, b)| (a - b).abs())
            .sum::<f64>()
            / grid.len() as f64;
        errors.push(mean);
    }
    // Midpoint sampling of a function with jumps across surfaces: error ~ 1/k per cut cell
    // (often better, by cancellation). Fit the exponent over k = 2..16.
    let slope = (errors[0].ln() - errors[3].ln()) / (16f64.ln() - 2f64.ln());
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(slope > 0.9, "convergence exponent {slope} ({errors:?})");
}

#[test]
fn exact_fractions_of_an_open_surface_match_a_fine_sampling_of_its_cells() {
    // Cells away from the surface are smooth: a 12³ sampling per cell is accurate there.
    let mesh = messy_torus();
    let (soup, _) = Soup::from_triangles(&mesh).unwrap();
    let grid = Grid3::new(BBox3::new(v(-1.5, -1.5, -0.8), v(1.5, 1.5, 0.8)), 6, 6, 4).unwrap();
    let exact = VolumeFractions3::compute(&soup, &grid, Method::Exact).unwrap();
    let sampled = VolumeFractions3::compute(&soup, &grid, Method::Sampled { k: 24 }).unwrap();
    let worst = max_difference(exact.values(), sampled.values());
    assert!(worst < 0.02, "{worst}");
}

/// The unit cube without its top face: an open surface whose boundary loop (and so its cone
/// cap) lies in the plane z = 1.
fn open_top_cube(n: usize) -> Vec<[DVec3; 3]> {
    let mut t = Vec::new();
    let q = |a: DVec3, b: DVec3, c: DVec3, d: DVec3, t: &mut Vec<[DVec3; 3]>| {
        t.push([a, b, c]);
        t.push([a, c, d]);
    };
    let h = 1.0 / n as f64;
    for i in 0..n {
        for j in 0..n {
            let (x0, x1, y0, y1) = (
                i as f64 * h,
                (i + 1) as f64 * h,
                j as f64 * h,
                (j + 1) as f64 * h,
            );
            // bottom (outward −z), and the four sides (outward), in strips.
            q(
                v(x0, y0, 0.0),
                v(x0, y1, 0.0),
                v(x1, y1, 0.0),
                v(x1, y0, 0.0),
                &mut t,
            );
            q(
                v(x0, 0.0, y0),
                v(x1, 0.0, y0),
                v(x1, 0.0, y1),
                v(x0, 0.0, y1),
                &mut t,
            );
            q(
                v(x0, 1.0, y0),
                v(x0, 1.0, y1),
                v(x1, 1.0, y1),
                v(x1, 1.0, y0),
                &mut t,
            );
            q(
                v(0.0, x0, y0),
                v(0.0, x0, y1),
                v(0.0, x1, y1),
                v(0.0, x1, y0),
                &mut t,
            );
            q(
                v(1.0, x0, y0),
                v(1.0, x1, y0),
                v(1.0, x1, y1),
                v(1.0, x0, y1),
                &mut t,
            );
        }
    }
    t
}

// An open surface whose cap lies in a grid plane: the cells below that plane carry the cap
// in their top face. It was once counted twice there (fractions off by 0.5 on
// thin_plate_messy's top layer). Cells are the mean of their eight halves, and near a fine
// sampling.
#[test]
fn a_cap_in_a_grid_plane_is_counted_once() {
    let (soup, _) = Soup::from_triangles(&open_top_cube(3)).unwrap();
    assert!(!soup.report().is_closed());
    let b = BBox3::new(v(-0.25, -0.25, 0.4), v(1.25, 1.25, 1.0));
    let coarse = Grid3::new(b, 3, 3, 2).unwrap();
    let fine = Grid3::new(b, 6, 6, 4).unwrap();
    let c = VolumeFractions3::compute(&soup, &coarse, Method::Exact).unwrap();
    let f = VolumeFractions3::compute(&soup, &fine, Method::Exact).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..2 {
        for j in 0..3 {
            for i in 0..3 {
                let mean: f64 = (0..8)
                    .map(|n| {
                        let (di, dj, dk) = (n & 1, (n >> 1) & 1, n >> 2);
                        f.values()[((2 * k + dk) * 6 + 2 * j + dj) * 6 + 2 * i + di] / 8.0
                    })
                    .sum();
                worst = worst.max((mean - c.values()[(k * 3 + j) * 3 + i]).abs());
            }
        }
    }
    assert!(
        worst < 1e-8,
        "coarse cell against the mean of its halves: {worst}"
    );
    let sampled = VolumeFractions3::compute(&soup, &coarse, Method::Sampled { k: 16 }).unwrap();
    let off = max_difference(c.values(), sampled.values());
    assert!(off < 0.02, "exact against 16³ samples: {off}");
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let mesh = messy_torus();
    let (soup, _) = Soup::from_triangles(&mesh).unwrap();
    // 2 × 2 × 1 tiles of the cap field (8³ cells each), rows of columns in parallel: enough
    // to split the work between threads, small enough for CI.
    let grid = Grid3::new(BBox3::new(v(-1.5, -1.5, -0.8), v(1.5, 1.5, 0.8)), 10, 9, 4).unwrap();
    let run = |threads: usize, m: Method| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| VolumeFractions3::compute(&soup, &grid, m).unwrap())
    };
    for m in [Method::Exact, Method::Sampled { k: 3 }] {
        let one = run(1, m);
        assert_eq!(one, run(2, m));
        assert_eq!(one, run(4, m));
    }
}

// Cells wholly inside or outside a closed surface are exactly 1 and 0 (rounding residue
// snapped), and cut cells are left as computed: every value is an integer or at least
// 1e-12 away from one, over grids at many shifts and sizes.
#[test]
fn interior_cells_are_exactly_one_and_cut_cells_keep_their_value() {
    let mesh = torus(48, 20, 1.0, 0.4);
    let (soup, _) = Soup::from_triangles(&mesh).unwrap();
    for (n, shift) in [(8, 0.0), (13, 0.0123), (21, -0.31), (32, 0.007)] {
        let grid = Grid3::new(
            BBox3::new(v(-1.5, -1.5, -0.5), v(1.5, 1.5, 0.5)),
            n,
            n,
            n / 2 + 1,
        )
        .unwrap()
        .shifted(v(shift, -shift, 0.5 * shift));
        let vf = VolumeFractions3::compute(&soup, &grid, Method::Exact).unwrap();
        let (mut ones, mut cut) = (0, 0);
        for &f in vf.values() {
            let gap = (f - f.round()).abs();
            assert!(gap == 0.0 || gap > 1e-12, "{f}");
            ones += usize::from(f == 1.0);
            cut += usize::from(gap > 0.0);
        }
        assert!(
            ones > 0 && cut > 0,
            "n = {n}: {ones} interior, {cut} cut cells"
        );
    }
}

/// A tetrahedron with one triangle of its base (z = 0, a fan around (¼, ¼, 0)) left out: its
/// boundary loop lies in the plane of the grid's bottom face.
fn notched_tetrahedron() -> Vec<[DVec3; 3]> {
    let p = [
        v(0.0, 0.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.0, 1.0, 0.0),
        v(0.0, 0.0, 1.0),
        v(0.25, 0.25, 0.0),
    ];
    [[0, 2, 4], [2, 1, 4], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
        .iter()
        .map(|f| f.map(|k| p[k]))
        .collect()
}

// Fractions have no units: the same shape and grid scaled by any factor give the same
// values, within the cap quadrature's accuracy (its orders follow bounds in absolute
// units, so even powers of two differ in the last digits; other factors also move the
// vertices, and so the caps' apexes, by their rounding, off the planes they lay in). Open
// surfaces whose loops lie in grid planes, over factors from 1e-5 to 2^30. (A cap one ulp
// off a cell face was counted twice: 0.023 off at 0.7.)
#[test]
fn exact_fractions_do_not_depend_on_the_units() {
    for (name, mesh) in [
        ("notched tetrahedron", notched_tetrahedron()),
        ("open-top cube", open_top_cube(2)),
    ] {
        let at = |s: f64| {
            let scaled: Vec<[DVec3; 3]> = mesh.iter().map(|t| t.map(|p| p * s)).collect();
            let (soup, _) = Soup::from_triangles(&scaled).unwrap();
            let grid = Grid3::new(BBox3::new(DVec3::ZERO, DVec3::splat(s)), 4, 4, 4).unwrap();
            VolumeFractions3::compute(&soup, &grid, Method::Exact)
                .unwrap()
                .into_values()
        };
        let unit = at(1.0);
        for s in [0.7, 0.3, 1e-5, 2f64.powi(30)] {
            let worst = max_difference(&unit, &at(s));
            assert!(worst <= 1e-9, "{name} at scale {s:e}: {worst:e}");
        }
    }
}
