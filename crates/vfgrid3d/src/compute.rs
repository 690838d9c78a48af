//! Computing 3D volume fractions of a soup on a grid.

use glam::DVec3;
use rayon::prelude::*;
use winding3d::{BBox3, CapSet, Lattice, Soup};

use crate::{Error, ErrorKind, Grid3, Method, VolumeFractions3};

const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;

impl VolumeFractions3 {
    /// The volume fraction of every cell of `grid` for `soup`, by `method`.
    ///
    /// - [`Method::Exact`]: `(1/|cell|) ∫_cell w(p) dp` with `w = X − Ω_caps/4π`, where `X`
    ///   counts the triangles of soup + caps above `p` (signed by the sign of their normal's
    ///   z). The crossing part is integrated exactly: per triangle and cell column, the
    ///   signed volume between the triangle and `z = −∞`, clipped to each cell (the
    ///   triangle is clipped by the column's four planes, then by each cell's z-planes; the
    ///   volume under a planar polygon is its projected area times its mean height), cells
    ///   entirely below a triangle through a difference array. For closed soups this is the
    ///   volume of surface ∩ cell with multiplicity. The cap part is
    ///   [`winding3d::CapIntegrator::grid_integrals`] (the cell integrals of
    ///   [`winding3d::CapIntegrator::box_integral`], blocks of cells sharing interpolants of
    ///   the caps far from them; bounds as there). Any surface bounded by the loops closes the soup, so
    ///   a cell near the soup's own cone caps uses the cap set ([`Soup::lifted_caps`]) whose
    ///   triangles stay farthest from it, with that set's crossing part: where a cap
    ///   crosses a cell its integral is slow, where it passes at a few cell sizes it is
    ///   cheap. Only cells near a boundary loop, which every cap reaches, keep a slow one.
    /// - [`Method::Sampled`]: the mean winding number at the centres of a `k × k × k` split
    ///   of each cell (fast exact point evaluation).
    ///
    /// Parallel; the values do not depend on the number of threads.
    pub fn compute(soup: &Soup, grid: &Grid3, method: Method) -> Result<VolumeFractions3, Error> {
        let values = match method {
            Method::Exact => exact(soup, grid),
            Method::Sampled { k } if k >= 1 => sampled(soup, grid, k),
            Method::Sampled { .. } => return Err(Error::new(ErrorKind::NoSamples)),
            Method::Given => {
                return Err(Error::new(ErrorKind::Format(
                    "Method::Given names values from elsewhere; it cannot be computed".into(),
                )));
            }
        };
        VolumeFractions3::from_values(*grid, method, values)
    }
}

/// Grid planes in the soup's local frame, computed once from the grid's own positions so
/// that a plane shared by two cells is the same number in both.
struct LocalPlanes {
    p: [Vec<f64>; 3],
}

impl LocalPlanes {
    fn new(soup: &Soup, grid: &Grid3) -> LocalPlanes {
        let o = soup.origin();
        let axis = |a: usize| {
            (0..=grid.counts()[a])
                .map(|i| grid.line(a, i) - o[a])
                .collect()
        };
        LocalPlanes {
            p: [axis(0), axis(1), axis(2)],
        }
    }

    fn cell_count(&self) -> usize {
        self.p.iter().map(|p| p.len() - 1).product()
    }

    /// The cell of index `(k·ny + j)·nx + i`.
    fn cell_at(&self, c: usize) -> BBox3 {
        let (nx, ny) = (self.p[0].len() - 1, self.p[1].len() - 1);
        self.cell(c % nx, (c / nx) % ny, c / (nx * ny))
    }

    fn cell(&self, i: usize, j: usize, k: usize) -> BBox3 {
        BBox3::new(
            DVec3::new(self.p[0][i], self.p[1][j], self.p[2][k]),
            DVec3::new(self.p[0][i + 1], self.p[1][j + 1], self.p[2][k + 1]),
        )
    }
}

fn exact(soup: &Soup, grid: &Grid3) -> Vec<f64> {
    exact_choosing(soup, grid, choose_caps)
}

/// Which cap set each cell integrates (see [`choose_caps`]): an index into the sets given.
type CapChoice = fn(&[CapSet], &LocalPlanes) -> Vec<u8>;

/// [`exact`] with the cap set of each cell given by `choose`: the values are the same for
/// any choice (within the cap tolerance); only the cost depends on it.
fn exact_choosing(soup: &Soup, grid: &Grid3, choose: CapChoice) -> Vec<f64> {
    let planes = LocalPlanes::new(soup, grid);
    let tris: Vec<[DVec3; 3]> = soup
        .local_triangles()
        .chain(soup.local_caps().iter().copied())
        .collect();
    let mut values = column_volumes(&tris, &planes);
    let mut cap = vec![0.0; values.len()];
    if !soup.local_caps().is_empty() {
        let [xs, ys, zs] = &planes.p;
        let sets: Vec<CapSet> = std::iter::once(0.0)
            .chain(LIFTS)
            .map(|l| soup.lifted_caps(l))
            .collect();
        let choice = choose(&sets, &planes);
        cap = soup
            .cap_integrator()
            .grid_integrals_where(xs, ys, zs, &|c| choice[c] == 0);
        for (s, set) in sets.iter().enumerate().skip(1) {
            let id = s as u8;
            if !choice.contains(&id) {
                continue;
            }
            // The crossing part changes by this set's caps minus the soup's own.
            let change: Vec<[DVec3; 3]> = set
                .triangles()
                .iter()
                .copied()
                .chain(soup.local_caps().iter().map(|t| [t[0], t[2], t[1]]))
                .collect();
            let crossing = column_volumes(&change, &planes);
            let integrals = set
                .integrator()
                .grid_integrals_where(xs, ys, zs, &|c| choice[c] == id);
            for (c, &chosen) in choice.iter().enumerate() {
                if chosen == id {
                    values[c] += crossing[c];
                    cap[c] = integrals[c];
                }
            }
        }
    }
    let [nx, ny, _] = grid.counts();
    values.par_chunks_mut(nx).enumerate().for_each(|(r, row)| {
        let (j, k) = (r % ny, r / ny);
        for (i, v) in row.iter_mut().enumerate() {
            let s = planes.cell(i, j, k).size();
            *v = snap((*v - cap[r * nx + i] / FOUR_PI) / (s.x * s.y * s.z));
        }
    });
    values
}

/// Lifts of the cap sets that cells near the soup's own caps may use instead
/// ([`Soup::lifted_caps`]): cones on either side of each loop.
const LIFTS: [f64; 2] = [1.0, -1.0];
// Cap sets are numbered by a byte per cell.
const _: () = assert!(LIFTS.len() < u8::MAX as usize);

/// Cells whose centre is within this many half-diagonals of a cap look for a cap set
/// farther away; beyond it a cap costs little (a Gauss–Legendre rule of low order or a far
/// expansion, see [`winding3d::CapIntegrator`]).
const CLEARANCE: f64 = 4.0;

/// For every cell, the cap set whose triangles stay farthest from its centre (in units of
/// its half-diagonal, up to [`CLEARANCE`]): the index in `sets`, whose first is the soup's
/// own caps; ties to the lowest. Only the cost of the cell's cap integral depends on it.
fn choose_caps(sets: &[CapSet], planes: &LocalPlanes) -> Vec<u8> {
    let mut choice = vec![0u8; planes.cell_count()];
    let Some((own, others)) = sets.split_first() else {
        return choice;
    };
    let half = 0.5 * planes.cell(0, 0, 0).size().length();
    let reach = CLEARANCE * half;
    let [xs, ys, zs] = &planes.p;
    for (cell, own_distance) in own.cells_near([xs, ys, zs], reach) {
        let centre = planes.cell_at(cell).center();
        let mut best = own_distance;
        for (s, set) in others.iter().enumerate() {
            let d = set.distance_within(centre, reach);
            if d > best {
                best = d;
                choice[cell] = (s + 1) as u8;
            }
        }
    }
    choice
}

/// Exact fractions within this of an integer are that integer (see [`snap`]).
pub(crate) const SNAP: f64 = 1e-12;

/// Rounds a fraction within [`SNAP`] of an integer to it. A cell inside a closed surface
/// sums the clipped volumes of every triangle over its column, which cancel to exactly one
/// cell volume only in exact arithmetic: left alone, the rounding residue (about 1e-16)
/// would order the interior cells by noise and fill the diagram with features of
/// persistence 1e-16. The residue is far below the method's stated accuracy, and so is the
/// change.
fn snap(v: f64) -> f64 {
    let r = v.round();
    if (v - r).abs() <= SNAP { r } else { v }
}

/// Monotone index of the slab of `planes` holding `v` (clamped to `0..planes.len() − 1`).
fn slab(planes: &[f64], v: f64) -> usize {
    planes[1..]
        .partition_point(|&p| p <= v)
        .min(planes.len() - 2)
}

/// `Σ_T sign(n_z) · vol(cell ∩ below T)` for every cell (index `(k·ny + j)·nx + i`),
/// parallel over rows of columns `j`.
fn column_volumes(tris: &[[DVec3; 3]], planes: &LocalPlanes) -> Vec<f64> {
    let (xs, ys, zs) = (&planes.p[0], &planes.p[1], &planes.p[2]);
    let (nx, ny, nz) = (xs.len() - 1, ys.len() - 1, zs.len() - 1);
    // Triangles by the rows of columns their y-extent meets.
    let mut by_row: Vec<Vec<u32>> = vec![Vec::new(); ny];
    for (t, tri) in tris.iter().enumerate() {
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        if n.z == 0.0 {
            continue;
        }
        let (lo, hi) = (
            tri[0].y.min(tri[1].y).min(tri[2].y),
            tri[0].y.max(tri[1].y).max(tri[2].y),
        );
        let xlo = tri[0].x.min(tri[1].x).min(tri[2].x);
        if hi <= ys[0] || lo >= ys[ny] || xlo >= xs[nx] {
            continue;
        }
        for row in &mut by_row[slab(ys, lo)..=slab(ys, hi)] {
            row.push(t as u32);
        }
    }
    let slabs: Vec<Vec<f64>> = (0..ny)
        .into_par_iter()
        .map(|j| {
            // vol[k * nx + i], and full[i * (nz + 1) + k]: cells below k in column i get it.
            let mut vol = vec![0.0; nz * nx];
            let mut full = vec![0.0; nx * (nz + 1)];
            let (y0, y1) = (ys[j], ys[j + 1]);
            for &t in &by_row[j] {
                let tri = tris[t as usize];
                let strip = clip(&clip(&tri, 1, y0, true), 1, y1, false);
                if strip.len() < 3 {
                    continue;
                }
                let (lo, hi) = strip
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                        (a.min(p.x), b.max(p.x))
                    });
                if hi <= xs[0] {
                    // Wholly left of the grid: but columns to the right see nothing of it.
                    continue;
                }
                for i in slab(xs, lo)..=slab(xs, hi) {
                    let poly = clip(&clip(&strip, 0, xs[i], true), 0, xs[i + 1], false);
                    if poly.len() < 3 {
                        continue;
                    }
                    add_column(
                        &poly,
                        zs,
                        &mut vol[i..],
                        nx,
                        &mut full[i * (nz + 1)..(i + 1) * (nz + 1)],
                    );
                }
            }
            for i in 0..nx {
                let f = &full[i * (nz + 1)..(i + 1) * (nz + 1)];
                let mut area = 0.0;
                for k in (0..nz).rev() {
                    area += f[k + 1];
                    vol[k * nx + i] += area * (zs[k + 1] - zs[k]);
                }
            }
            vol
        })
        .collect();
    let mut values = vec![0.0; nx * ny * nz];
    for (j, s) in slabs.into_iter().enumerate() {
        for k in 0..nz {
            let dst = (k * ny + j) * nx;
            values[dst..dst + nx].copy_from_slice(&s[k * nx..(k + 1) * nx]);
        }
    }
    values
}

/// The part of a convex polygon on one side of the plane `x[axis] = plane`: `above` keeps
/// `x[axis] >= plane`, else `x[axis] <= plane`. Cut points are placed exactly on the plane.
fn clip(poly: &[DVec3], axis: usize, plane: f64, above: bool) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(poly.len() + 1);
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
            let mut x = p + (q - p) * (dp / (dp - dq));
            x[axis] = plane;
            out.push(x);
        }
    }
    out
}

/// `∫ max(z − z0, 0)` over the xy-projection of a planar polygon, signed by its projected
/// orientation: the fan's projected areas times mean heights.
fn volume_above(poly: &[DVec3], z0: f64) -> f64 {
    let part = clip(poly, 2, z0, true);
    if part.len() < 3 {
        return 0.0;
    }
    let a = part[0];
    let mut v = 0.0;
    for k in 1..part.len() - 1 {
        let (b, c) = (part[k], part[k + 1]);
        let area = 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
        v += area * ((a.z + b.z + c.z) / 3.0 - z0);
    }
    v
}

/// Adds one clipped piece (within a column) to the column's cells: `vol[k * nx]` for cells
/// the piece passes through, `full[k']` for the cells wholly below it.
fn add_column(poly: &[DVec3], zs: &[f64], vol: &mut [f64], nx: usize, full: &mut [f64]) {
    let nz = zs.len() - 1;
    let (zmin, zmax) = poly
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.z), b.max(p.z))
        });
    if zmax <= zs[0] {
        return;
    }
    let a = poly[0];
    let mut area = 0.0;
    for k in 1..poly.len() - 1 {
        let (b, c) = (poly[k], poly[k + 1]);
        area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    }
    // Cells k with zs[k + 1] <= zmin are wholly below the piece.
    let first = zs[1..].partition_point(|&z| z <= zmin).min(nz);
    full[first] += area;
    if first >= nz {
        return;
    }
    let last = slab(zs, zmax);
    let mut above = volume_above(poly, zs[first]);
    for k in first..=last {
        let next = volume_above(poly, zs[k + 1]);
        vol[k * nx] += above - next;
        above = next;
    }
}

/// Most winding-number samples evaluated at once by [`sampled`] (32 MB of values).
const SLAB_SAMPLES: usize = 1 << 22;

fn sampled(soup: &Soup, grid: &Grid3, k: usize) -> Vec<f64> {
    let [nx, ny, nz] = grid.counts();
    let h = grid.cell_size();
    let mut values = vec![0.0; grid.len()];
    let weight = 1.0 / (k * k * k) as f64;
    // Slabs of whole layers of cells, as thick as `SLAB_SAMPLES` allows: the lattice
    // evaluation shares its interpolants over blocks of samples, which thin slabs cut short.
    let per_layer = (nx * k * ny * k * k).max(1);
    let layers = (SLAB_SAMPLES / per_layer).clamp(1, nz.max(1));
    for kz0 in (0..nz).step_by(layers) {
        let kz1 = (kz0 + layers).min(nz);
        let lattice = Lattice {
            origin: grid.node(0, 0, kz0) + 0.5 * h / k as f64,
            step: h / k as f64,
            n: [nx * k, ny * k, (kz1 - kz0) * k],
        };
        let w = soup.winding_numbers_on_lattice(&lattice);
        let slab = &mut values[kz0 * nx * ny..kz1 * nx * ny];
        for (s, value) in w.iter().enumerate() {
            let i = s % (nx * k);
            let j = (s / (nx * k)) % (ny * k);
            let l = s / (nx * k * ny * k);
            slab[((l / k) * ny + j / k) * nx + i / k] += value;
        }
        for v in slab.iter_mut() {
            *v *= weight;
        }
    }
    values
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube without its top face (its loop, the top square, capped by a cone).
    fn open_top_cube() -> Vec<[DVec3; 3]> {
        let v = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let quads = [
            [v(0., 0., 0.), v(0., 1., 0.), v(1., 1., 0.), v(1., 0., 0.)],
            [v(0., 0., 0.), v(1., 0., 0.), v(1., 0., 1.), v(0., 0., 1.)],
            [v(0., 1., 0.), v(0., 1., 1.), v(1., 1., 1.), v(1., 1., 0.)],
            [v(0., 0., 0.), v(0., 0., 1.), v(0., 1., 1.), v(0., 1., 0.)],
            [v(1., 0., 0.), v(1., 1., 0.), v(1., 1., 1.), v(1., 0., 1.)],
        ];
        quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect()
    }

    // A notched tetrahedron whose open loop lies in the grid's bottom plane: its cone cap's
    // apex (the loop's centroid) comes out one ulp above that plane at some scales (0.7)
    // and exactly in it at others (1). Each cell's cap integral split the nearly flat cap by
    // the cell's faces; the corners in the face plane made a second, flat part, and the cap
    // counted twice there (0.023 off in a bottom cell). The fractions are those of the unit
    // shape at every scale, and those of sampling.
    #[test]
    fn a_cap_one_ulp_off_a_cell_face_counts_once() {
        let corners = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.25, 0.25, 0.0],
        ];
        let faces = [[0, 2, 4], [2, 1, 4], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let fractions = |scale: f64| {
            let tris: Vec<[DVec3; 3]> = faces
                .iter()
                .map(|f| f.map(|v| DVec3::from(corners[v]) * scale))
                .collect();
            let (soup, _) = Soup::from_triangles(&tris).unwrap();
            let grid = Grid3::new(BBox3::new(DVec3::ZERO, DVec3::splat(scale)), 6, 6, 6).unwrap();
            let apex_z = soup.local_caps()[0][0].z + soup.origin().z;
            (exact(&soup, &grid), soup, grid, apex_z)
        };
        let (unit, ..) = fractions(1.0);
        let (scaled, soup, grid, apex_z) = fractions(0.7);
        assert!(
            apex_z != 0.0,
            "the case: the apex off the plane ({apex_z:e})"
        );
        for (c, (a, b)) in unit.iter().zip(&scaled).enumerate() {
            assert!(
                (a - b).abs() <= 1e-10,
                "cell {c}: {a} at scale 1, {b} at 0.7"
            );
        }
        // The bottom cell over the loop against 40³ midpoint samples.
        let b = grid.cell_bbox(1, 1, 0);
        let n = 40;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let f = (DVec3::new(i as f64, j as f64, k as f64) + 0.5) / n as f64;
                    sum += soup.winding_number(b.min + f * b.size());
                }
            }
        }
        let sampled = sum / (n * n * n) as f64;
        let c = grid.cell_index(1, 1, 0);
        assert!(
            (scaled[c] - sampled).abs() <= 1e-6,
            "{} vs sampled {sampled}",
            scaled[c]
        );
    }

    #[test]
    fn the_fractions_do_not_depend_on_the_cap_each_cell_uses() {
        // Cells crossed by the flat cap (z = 1, inside the cells) near its centre take a
        // lifted cone instead; forcing any one cap set on every cell gives the same values.
        let (soup, _) = Soup::from_triangles(&open_top_cube()).unwrap();
        let grid = Grid3::new(
            BBox3::new(DVec3::new(-0.3, -0.2, 0.55), DVec3::new(1.3, 1.25, 1.4)),
            6,
            5,
            3,
        )
        .unwrap();
        let planes = LocalPlanes::new(&soup, &grid);
        let sets: Vec<CapSet> = [0.0, 1.0, -1.0]
            .iter()
            .map(|&l| soup.lifted_caps(l))
            .collect();
        let choice = choose_caps(&sets, &planes);
        for id in 0..3 {
            assert!(choice.contains(&id), "set {id} unused: {choice:?}");
        }
        // The choice is the farthest set (by brute force over the triangles), among the
        // cells near the own caps.
        let reach = CLEARANCE * 0.5 * planes.cell(0, 0, 0).size().length();
        for (c, &chosen) in choice.iter().enumerate() {
            let centre = planes.cell_at(c).center();
            let clearance: Vec<f64> = sets
                .iter()
                .map(|set| {
                    set.triangles()
                        .iter()
                        .map(|t| winding3d::point_triangle_distance(t[0], t[1], t[2], centre))
                        .fold(reach, f64::min)
                })
                .collect();
            let best = (0..3).fold(0, |b, s| if clearance[s] > clearance[b] { s } else { b });
            let expected = if clearance[0] < reach { best } else { 0 };
            assert_eq!(chosen as usize, expected, "cell {c}: {clearance:?}");
        }
        let chosen = exact(&soup, &grid);
        let forced: [CapChoice; 3] = [
            |_, p| vec![0; p.cell_count()],
            |_, p| vec![1; p.cell_count()],
            |_, p| vec![2; p.cell_count()],
        ];
        for (set, force) in forced.into_iter().enumerate() {
            let values = exact_choosing(&soup, &grid, force);
            let worst = values
                .iter()
                .zip(&chosen)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst < 1e-11, "cap set {set}: {worst}");
        }
        // And they are the cell averages of the winding number (fractional inside the open
        // box too): against 32³ midpoint samples per cell, whose error where a face of the
        // box crosses a cell is up to 1/(2·32).
        let sampled = sampled(&soup, &grid, 32);
        let off = sampled
            .iter()
            .zip(&chosen)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(off < 0.5 / 32.0 + 1e-3, "exact against sampled: {off}");
    }

    #[test]
    fn a_sloped_triangle_column_volume_is_exact() {
        // The plane z = x over the unit square, as two triangles with upward normals, on a
        // 1 × 1 × 2 grid of [0,1] × [0,1] × [0,1]: cell 0 (z in [0, ½]) holds the part of the
        // wedge below the plane z = x: ∫∫ clamp(x, 0, ½) = ½ − ⅛ = 3/8.
        let planes = LocalPlanes {
            p: [vec![0.0, 1.0], vec![0.0, 1.0], vec![0.0, 0.5, 1.0]],
        };
        let v = |x: f64, y: f64| DVec3::new(x, y, x);
        let tris = [
            [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)],
            [v(0.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)],
        ];
        let vol = column_volumes(&tris, &planes);
        assert!((vol[0] - 0.375).abs() < 1e-15, "{vol:?}");
        assert!((vol[1] - 0.125).abs() < 1e-15, "{vol:?}");
    }
}
