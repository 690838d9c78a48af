//! Shapes, fixtures and the measurements the data-driven tests share. The helpers here are
//! the only code that calls the library besides the tests' own assertions.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use bitvec::vec::BitVec;
use glam::DVec2;
use meshfit::{FitOptions, Fitted, SoupInterface};
use quadout::{DefectOptions, QuadMesh};
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::Soup;

/// The repository's `fixtures/real` directory.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(name)
}

pub fn read_polylines(path: &Path) -> Vec<Vec<DVec2>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    winding::text::parse_polylines(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// An ellipse of semi-axes `a`, `b` centred at `c`, rotated by `angle`, as a closed
/// counter-clockwise polygon of `n` vertices.
pub fn ellipse(c: DVec2, a: f64, b: f64, angle: f64, n: usize) -> Vec<DVec2> {
    let rot = DVec2::from_angle(angle);
    (0..=n)
        .map(|k| {
            let t = (k % n) as f64 * std::f64::consts::TAU / n as f64;
            c + rot.rotate(DVec2::new(a * t.cos(), b * t.sin()))
        })
        .collect()
}

/// Everything one fit needs and gives.
pub struct Case {
    pub soup: Soup,
    pub grid: Grid,
    pub fractions: VolumeFractions,
    pub staircase: QuadMesh,
    pub fitted: Fitted,
}

/// Fits the cells with fraction `>= t` of `polylines` on `grid`, with exact fractions, the
/// default defect options (pinches kept) and `options` (the exact area filled in).
pub fn fit_soup(polylines: &[Vec<DVec2>], grid: Grid, t: f64, options: &FitOptions) -> Case {
    let (soup, _) = Soup::from_polylines(polylines).expect("soup");
    let fractions = VolumeFractions::compute(&soup, &grid, Method::Exact).expect("fractions");
    let mask: BitVec = fractions.values().iter().map(|&f| f >= t).collect();
    let (staircase, _) = quadout::build_mesh(
        &grid,
        &mask,
        Some(fractions.values()),
        &DefectOptions::default(),
    )
    .expect("staircase");
    let exact = fractions.values().iter().sum::<f64>() * grid.cell_area();
    let options = FitOptions {
        exact_area: Some(exact),
        ..options.clone()
    };
    let fitted = {
        let interface = SoupInterface::new(&soup, &grid);
        meshfit::fit(&staircase, &interface, &options).expect("fit")
    };
    Case {
        soup,
        grid,
        fractions,
        staircase,
        fitted,
    }
}

/// A square grid of cell size `h` over `bbox` grown by two cells, shifted by `shift` cells.
pub fn grid_over(bbox: BBox, h: f64, shift: DVec2) -> Grid {
    let pad = DVec2::splat(2.0 * h);
    let lo = bbox.min - pad + shift * h;
    let size = bbox.size() + 2.0 * pad;
    let (nx, ny) = ((size.x / h).ceil() as usize, (size.y / h).ceil() as usize);
    Grid::from_origin(lo, DVec2::splat(h), nx, ny).expect("grid")
}

/// Distance from `p` to the nearest segment of `curves`, through a bucket grid.
pub struct Curves {
    segs: Vec<(DVec2, DVec2)>,
    lo: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<u32>>,
}

impl Curves {
    pub fn new(curves: &[Vec<DVec2>], cell: f64) -> Curves {
        let segs: Vec<(DVec2, DVec2)> = curves
            .iter()
            .flat_map(|c| c.windows(2).map(|w| (w[0], w[1])))
            .filter(|(a, b)| a != b)
            .collect();
        let bb = BBox::from_points(segs.iter().flat_map(|s| [s.0, s.1]));
        let lo = bb.min - DVec2::splat(cell);
        let nx = ((bb.size().x + 2.0 * cell) / cell).ceil() as usize + 1;
        let ny = ((bb.size().y + 2.0 * cell) / cell).ceil() as usize + 1;
        let mut buckets = vec![Vec::new(); nx * ny];
        for (k, s) in segs.iter().enumerate() {
            let a = ((s.0.min(s.1) - lo) / cell).floor();
            let b = ((s.0.max(s.1) - lo) / cell).floor();
            for j in a.y as usize..=(b.y as usize).min(ny - 1) {
                for i in a.x as usize..=(b.x as usize).min(nx - 1) {
                    buckets[j * nx + i].push(k as u32);
                }
            }
        }
        Curves {
            segs,
            lo,
            cell,
            nx,
            ny,
            buckets,
        }
    }

    /// The distance to the curves, searched up to `limit` (beyond: `limit`).
    pub fn distance(&self, p: DVec2, limit: f64) -> f64 {
        let r = (limit / self.cell).ceil() as isize;
        let c = ((p - self.lo) / self.cell).floor();
        let mut best = limit;
        for j in (c.y as isize - r).max(0)..=(c.y as isize + r).min(self.ny as isize - 1) {
            for i in (c.x as isize - r).max(0)..=(c.x as isize + r).min(self.nx as isize - 1) {
                for &k in &self.buckets[j as usize * self.nx + i as usize] {
                    let (a, b) = self.segs[k as usize];
                    let d = b - a;
                    let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
                    best = best.min(p.distance(a + t * d));
                }
            }
        }
        best
    }
}

/// Distances from the mesh boundary (every boundary node and every boundary edge's
/// midpoint) to `curves`, searched up to `limit`.
pub fn boundary_distances(mesh: &QuadMesh, curves: &Curves, limit: f64) -> Vec<f64> {
    let mut out = Vec::new();
    for l in mesh.loops() {
        for &s in &l.sides {
            let [a, b] = mesh.side_nodes(s).map(|v| mesh.nodes()[v as usize]);
            out.push(curves.distance(a, limit));
            out.push(curves.distance(0.5 * (a + b), limit));
        }
    }
    out
}

/// The `q`-quantile (nearest rank) of `values`.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}

/// The mesh's area: the sum of its elements' signed areas.
pub fn area(mesh: &QuadMesh) -> f64 {
    mesh.quads()
        .iter()
        .map(|q| {
            let c = q.map(|v| mesh.nodes()[v as usize]);
            0.5 * (0..4).map(|k| c[k].perp_dot(c[(k + 1) % 4])).sum::<f64>()
        })
        .sum()
}

/// Least-squares slope of `ln y` against `ln x`.
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x.ln(), b + y.ln()));
    let (mx, my) = (sx / n, sy / n);
    let (mut num, mut den) = (0.0, 0.0);
    for &(x, y) in points {
        num += (x.ln() - mx) * (y.ln() - my);
        den += (x.ln() - mx).powi(2);
    }
    num / den
}

/// The threshold the CLI's `--betti B0,B1` picks: the middle of the widest range of
/// thresholds over which the diagram of `fractions` has Betti numbers `target` (the last
/// range reaching down to the lowest fraction takes its top). `None` when no range has them.
pub fn threshold_for_betti(fractions: &VolumeFractions, target: [usize; 2]) -> Option<f64> {
    let diagram = dualcomplex::persistence(fractions).expect("persistence");
    let curve = diagram.betti_curve();
    let lowest = fractions
        .values()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    (0..curve.len())
        .filter(|&k| curve[k].1 == target)
        .map(|k| {
            let top = curve[k].0;
            let below = curve.get(k + 1).map(|c| c.0);
            let width = top - below.unwrap_or(lowest);
            let t = below.map_or(top, |b| 0.5 * (b + top));
            (width, t)
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, t)| t)
}

/// Geometry measured against a clean reference: the 99th percentile and the maximum of the
/// boundary's distance to the clean curves (nodes and edge midpoints, in units of `h`), and
/// the relative area error against the clean area.
pub struct Fidelity {
    pub p99: f64,
    pub max: f64,
    pub area_error: f64,
    /// The share of the samples within 0.15 h of the clean curves (the bound).
    pub within: f64,
}

pub fn fidelity(mesh: &QuadMesh, clean: &Curves, clean_area: f64, h: f64) -> Fidelity {
    let d = boundary_distances(mesh, clean, 4.0 * h);
    Fidelity {
        p99: quantile(&d, 0.99) / h,
        max: d.iter().copied().fold(0.0, f64::max) / h,
        area_error: (area(mesh) - clean_area) / clean_area,
        within: d.iter().filter(|&&x| x <= 0.15 * h).count() as f64 / d.len() as f64,
    }
}

/// One to three random star-shaped rings around the origin (radius up to 1.7), some with
/// a gap (an open chain), overlapping each other at times.
pub fn rings() -> impl proptest::strategy::Strategy<Value = Vec<Vec<DVec2>>> {
    use proptest::prelude::*;
    prop::collection::vec(
        (
            -1.0f64..1.0,
            -1.0f64..1.0,
            0.3f64..1.2,
            prop::collection::vec(0.6f64..1.4, 5..20),
            any::<bool>(),
        ),
        1..4,
    )
    .prop_map(|rings| {
        rings
            .into_iter()
            .map(|(cx, cy, r, radii, gap)| {
                let n = radii.len();
                let mut pts: Vec<DVec2> = (0..=n)
                    .map(|k| {
                        let a = (k % n) as f64 * std::f64::consts::TAU / n as f64;
                        DVec2::new(cx, cy) + DVec2::from_angle(a) * r * radii[k % n]
                    })
                    .collect();
                if gap {
                    pts.pop();
                }
                pts
            })
            .collect()
    })
}
