//! Triangle soups: validated, welded, inspected (duplicates, flips, boundary loops) and
//! closed by cone caps over their boundary loops.

use std::collections::HashMap;

use glam::DVec3;

use crate::cap::CapField;
use crate::eval::CrossingIndex;
use crate::geom::orient2d;
use crate::{BBox3, Error, ErrorKind, Warning};

/// How vertices that nearly coincide are joined before the boundary is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weld {
    /// Only vertices with identical coordinates are one vertex.
    None,
    /// Weld vertices closer than `1e-9` of the bounding-box diagonal (the default): far
    /// below any meshing scale, far above the rounding of coordinates stored as f32 text.
    Auto,
    /// Weld vertices closer than this absolute distance, in input units.
    Absolute(f64),
}

/// Options for [`Soup::from_triangles_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoupOptions {
    /// Vertex welding; [`Weld::Auto`] by default.
    pub weld: Weld,
}

impl Default for SoupOptions {
    fn default() -> Self {
        SoupOptions { weld: Weld::Auto }
    }
}

/// One closed loop of the soup's boundary (the edges whose net multiplicity is nonzero).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoundaryLoop {
    /// Edges in the loop (an edge of multiplicity 2 is walked twice).
    pub edges: usize,
    /// Total length, in input units.
    pub length: f64,
    /// Bounding box of the loop, in input coordinates.
    pub bbox: BBox3,
}

/// A verdict on the orientation of a soup, from its signed volume `(1/6) Σ a · (b × c)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Orientation {
    /// The enclosed volume is positive: normals point outward, inside winds +1.
    Positive,
    /// The enclosed volume is negative: the surface is probably inside out.
    Negative,
    /// No enclosed volume to speak of (open sheets, cancelling shells, nothing).
    Undetermined,
}

/// What [`Soup`] found in its input, for `inspect`-style reports.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SoupReport {
    /// Triangles in the input.
    pub triangles_in: usize,
    /// Triangles kept (zero-area ones dropped).
    pub triangles: usize,
    /// Input indices of the zero-area triangles dropped.
    pub degenerate: Vec<usize>,
    /// Distinct vertices after welding.
    pub vertices: usize,
    /// Vertices moved by welding.
    pub vertices_welded: usize,
    /// The absolute weld tolerance used (0 when welding is off).
    pub weld_tolerance: f64,
    /// `(first, repeat)` input indices of triangles repeated with the same orientation.
    pub duplicated: Vec<(usize, usize)>,
    /// `(first, other)` input indices of triangles repeated with opposite orientation.
    pub opposed: Vec<(usize, usize)>,
    /// Input indices of triangles oriented against the majority of their edge-connected
    /// component.
    pub flipped: Vec<usize>,
    /// Edges shared by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edge-connected components (through edges shared by exactly two triangles).
    pub components: usize,
    /// Boundary edges counted with multiplicity (0 for a closed surface).
    pub boundary_edges: usize,
    /// The boundary loops, longest first.
    pub loops: Vec<BoundaryLoop>,
    /// Signed enclosed volume (exact for closed surfaces; for open ones the volume swept
    /// from the box centre).
    pub signed_volume: f64,
    /// Total area of the kept triangles.
    pub area: f64,
    /// Bounding box of the input, in input coordinates.
    pub bbox: Option<BBox3>,
}

impl SoupReport {
    /// True when every edge cancels (no boundary loop).
    pub fn is_closed(&self) -> bool {
        self.boundary_edges == 0
    }

    /// True when no triangle is flipped against its neighbours.
    pub fn is_consistently_oriented(&self) -> bool {
        self.flipped.is_empty()
    }

    /// The orientation verdict: negative when the signed volume is below `−1e-9` of the box
    /// volume, positive above `1e-9`, undetermined in between.
    pub fn orientation(&self) -> Orientation {
        let Some(b) = self.bbox else {
            return Orientation::Undetermined;
        };
        let s = b.size();
        let box_volume = s.x * s.y * s.z;
        if self.signed_volume > 1e-9 * box_volume {
            Orientation::Positive
        } else if self.signed_volume < -1e-9 * box_volume {
            Orientation::Negative
        } else {
            Orientation::Undetermined
        }
    }
}

/// A triangle of the closed surface used for crossing counts: soup triangles plus caps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tri {
    pub(crate) p: [DVec3; 3],
    pub(crate) cap: bool,
}

/// A triangle soup, ready for winding-number evaluation.
///
/// Built from triangles in any order and orientation, with holes, overlaps, duplicates and
/// flipped patches. Coordinates are stored relative to the centre of the bounding box (the
/// *local frame*); the public API takes and returns global coordinates.
///
/// # Boundary and caps
/// Each directed edge `u → v` of a triangle counts `+1` for `u → v`; edges whose counts do
/// not cancel are the *boundary* (a 1-cycle: at every vertex as many boundary edges arrive
/// as leave), split into closed loops. Each loop `v0 → v1 → … → v0` is capped by the cone
/// of triangles `(apex, v(i+1), vi)` with the apex at the loop's vertex centroid, so soup +
/// caps is closed and its winding number an exact crossing count; the caps' solid angle is
/// taken back (see the crate documentation).
#[derive(Clone, Debug)]
pub struct Soup {
    origin: DVec3,
    bbox: BBox3,
    vertices: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    input_index: Vec<u32>,
    loops: Vec<Vec<u32>>,
    caps: Vec<[DVec3; 3]>,
    closed: Vec<Tri>,
    cap_field: CapField,
    crossings: CrossingIndex,
    report: SoupReport,
}

impl Soup {
    /// A soup from triangles with default options (see [`SoupOptions`]).
    ///
    /// Non-finite coordinates are an error naming the triangle and vertex; zero-area
    /// triangles are dropped with a warning; duplicated, opposed and flipped triangles and
    /// non-manifold edges are reported as warnings. An empty input is a valid soup (winding
    /// 0 everywhere).
    ///
    /// # Range
    /// The orientation tests, areas, volumes and the weld tolerance multiply coordinates
    /// (three at a time for volumes), so they must stay far from the ends of the `f64`
    /// range: a soup of about unit size is exact, while one at 1e160 or 1e-160 overflows or
    /// underflows (zero-area verdicts, NaN fractions). Map extreme inputs into a
    /// power-of-two frame first, as `vfmesh`'s `read_surface` does: power-of-two scaling
    /// is exact and changes no winding number or fraction.
    pub fn from_triangles(triangles: &[[DVec3; 3]]) -> Result<(Soup, Vec<Warning>), Error> {
        Soup::from_triangles_with(triangles, &SoupOptions::default())
    }

    /// A soup from triangles with the given options.
    pub fn from_triangles_with(
        triangles: &[[DVec3; 3]],
        options: &SoupOptions,
    ) -> Result<(Soup, Vec<Warning>), Error> {
        for (t, tri) in triangles.iter().enumerate() {
            for (v, p) in tri.iter().enumerate() {
                if !p.is_finite() {
                    return Err(Error::new(ErrorKind::NonFinite {
                        location: format!("triangle {t}, vertex {v}"),
                        value: *p,
                    }));
                }
            }
        }
        let bbox = BBox3::from_points(triangles.iter().flatten().copied());
        let origin = if bbox.is_empty() {
            DVec3::ZERO
        } else {
            bbox.center()
        };
        let tolerance = match options.weld {
            Weld::None => 0.0,
            Weld::Auto => 1e-9 * bbox.diagonal(),
            Weld::Absolute(t) if t.is_finite() && t >= 0.0 => t,
            Weld::Absolute(t) => return Err(Error::new(ErrorKind::BadTolerance(t))),
        };
        let mut warnings = Vec::new();
        let mut report = SoupReport {
            triangles_in: triangles.len(),
            weld_tolerance: tolerance,
            bbox: (!bbox.is_empty()).then_some(bbox),
            ..SoupReport::default()
        };

        // Vertices: exact identity first, then welding within the tolerance.
        let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
        let mut vertices: Vec<DVec3> = Vec::new();
        let mut corner_ids: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
        for tri in triangles {
            let mut c = [0u32; 3];
            for (k, p) in tri.iter().enumerate() {
                let local = *p - origin;
                let key = [
                    (local.x + 0.0).to_bits(),
                    (local.y + 0.0).to_bits(),
                    (local.z + 0.0).to_bits(),
                ];
                c[k] = *ids.entry(key).or_insert_with(|| {
                    vertices.push(local);
                    (vertices.len() - 1) as u32
                });
            }
            corner_ids.push(c);
        }
        let remap = weld(&vertices, tolerance);
        let moved = remap
            .iter()
            .enumerate()
            .filter(|&(i, &r)| r as usize != i)
            .count();
        report.vertices_welded = moved;
        if moved > 0 {
            warnings.push(Warning::Welded {
                vertices_moved: moved,
                tolerance,
            });
        }
        // Compact the vertex list to the representatives.
        let mut compact = vec![u32::MAX; vertices.len()];
        let mut kept_vertices = Vec::new();
        for (i, &r) in remap.iter().enumerate() {
            if r as usize == i {
                compact[i] = kept_vertices.len() as u32;
                kept_vertices.push(vertices[i]);
            }
        }
        let vertex_of = |i: u32| compact[remap[i as usize] as usize];

        // Triangles: drop the degenerate ones (repeated vertex or collinear corners, exactly).
        let mut kept: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
        let mut input_index = Vec::with_capacity(triangles.len());
        for (t, c) in corner_ids.iter().enumerate() {
            let v = [vertex_of(c[0]), vertex_of(c[1]), vertex_of(c[2])];
            let p = v.map(|i| kept_vertices[i as usize]);
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || collinear(p[0], p[1], p[2]) {
                report.degenerate.push(t);
                continue;
            }
            kept.push(v);
            input_index.push(t as u32);
        }
        if !report.degenerate.is_empty() {
            warnings.push(Warning::DegenerateTriangles {
                triangles: report.degenerate.clone(),
            });
        }
        report.triangles = kept.len();
        report.vertices = kept_vertices.len();

        inspect(&kept, &input_index, &mut report);
        if !report.duplicated.is_empty() {
            warnings.push(Warning::DuplicateTriangles {
                pairs: report.duplicated.clone(),
            });
        }
        if !report.opposed.is_empty() {
            warnings.push(Warning::OpposedTriangles {
                pairs: report.opposed.clone(),
            });
        }
        if !report.flipped.is_empty() {
            warnings.push(Warning::FlippedTriangles {
                triangles: report.flipped.clone(),
            });
        }
        if report.non_manifold_edges > 0 {
            warnings.push(Warning::NonManifoldEdges {
                edges: report.non_manifold_edges,
            });
        }

        let loops = boundary_loops(&kept);
        report.boundary_edges = loops.iter().map(|l| l.len()).sum();
        let mut infos: Vec<BoundaryLoop> = loops
            .iter()
            .map(|l| {
                let pts: Vec<DVec3> = l.iter().map(|&i| kept_vertices[i as usize]).collect();
                let length = (0..pts.len())
                    .map(|k| pts[k].distance(pts[(k + 1) % pts.len()]))
                    .sum();
                BoundaryLoop {
                    edges: l.len(),
                    length,
                    bbox: BBox3::from_points(pts.iter().map(|&p| p + origin)),
                }
            })
            .collect();
        infos.sort_by(|a, b| b.length.total_cmp(&a.length));
        report.loops = infos;
        let mut volume = 0.0;
        let mut area = 0.0;
        for t in &kept {
            let [a, b, c] = t.map(|i| kept_vertices[i as usize]);
            volume += a.dot(b.cross(c));
            area += 0.5 * (b - a).cross(c - a).length();
        }
        report.signed_volume = volume / 6.0;
        report.area = area;

        let caps = cone_caps(&loops, &kept_vertices);
        Ok((
            Soup::assemble(
                origin,
                bbox,
                kept_vertices,
                kept,
                input_index,
                loops,
                caps,
                report,
            ),
            warnings,
        ))
    }

    #[allow(
        clippy::too_many_arguments,
        reason = "private constructor of all parts"
    )]
    fn assemble(
        origin: DVec3,
        bbox: BBox3,
        vertices: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
        input_index: Vec<u32>,
        loops: Vec<Vec<u32>>,
        caps: Vec<[DVec3; 3]>,
        report: SoupReport,
    ) -> Soup {
        let mut closed: Vec<Tri> = triangles
            .iter()
            .map(|t| Tri {
                p: t.map(|i| vertices[i as usize]),
                cap: false,
            })
            .collect();
        closed.extend(caps.iter().map(|&p| Tri { p, cap: true }));
        let cap_field = CapField::new(&caps);
        let crossings = CrossingIndex::new(&closed);
        Soup {
            origin,
            bbox,
            vertices,
            triangles,
            input_index,
            loops,
            caps,
            closed,
            cap_field,
            crossings,
            report,
        }
    }

    /// The soup with every triangle reversed (winding numbers change sign).
    pub fn flipped(&self) -> Soup {
        let triangles: Vec<[u32; 3]> = self.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let loops: Vec<Vec<u32>> = self
            .loops
            .iter()
            .map(|l| l.iter().rev().copied().collect())
            .collect();
        let caps = self.caps.iter().map(|c| [c[0], c[2], c[1]]).collect();
        let mut report = self.report.clone();
        report.signed_volume = -report.signed_volume;
        Soup::assemble(
            self.origin,
            self.bbox,
            self.vertices.clone(),
            triangles,
            self.input_index.clone(),
            loops,
            caps,
            report,
        )
    }

    /// The report of what was found in the input.
    pub fn report(&self) -> &SoupReport {
        &self.report
    }

    /// The bounding box of the input vertices, in global coordinates.
    pub fn bbox(&self) -> BBox3 {
        self.bbox
    }

    /// The origin of the local frame (the bounding-box centre), in global coordinates.
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// Converts a global point to the local frame.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        p - self.origin
    }

    /// Number of triangles kept.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when the soup has no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Kept triangles in the local frame (add [`Soup::origin`] for global coordinates).
    pub fn local_triangles(&self) -> impl ExactSizeIterator<Item = [DVec3; 3]> + '_ {
        self.triangles
            .iter()
            .map(|t| t.map(|i| self.vertices[i as usize]))
    }

    /// The input index of each kept triangle.
    pub fn input_indices(&self) -> &[u32] {
        &self.input_index
    }

    /// The cap triangles in the local frame (their orientation closes the soup).
    pub fn local_caps(&self) -> &[[DVec3; 3]] {
        &self.caps
    }

    /// Boundary loops as vertex positions in the local frame, each `v0 → v1 → … → v0`
    /// (the closing edge implied).
    pub fn local_loops(&self) -> Vec<Vec<DVec3>> {
        self.loops
            .iter()
            .map(|l| l.iter().map(|&i| self.vertices[i as usize]).collect())
            .collect()
    }

    pub(crate) fn closed(&self) -> &[Tri] {
        &self.closed
    }

    pub(crate) fn cap_field(&self) -> &CapField {
        &self.cap_field
    }

    pub(crate) fn crossing_index(&self) -> &CrossingIndex {
        &self.crossings
    }
}

/// Exact collinearity of three points: every coordinate-plane projection has zero area.
pub(crate) fn collinear(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let p = |v: DVec3, k: usize| crate::geom::drop_axis(v, k);
    (0..3).all(|k| orient2d(p(a, k), p(b, k), p(c, k)) == 0.0)
}

/// For each vertex, the index of the vertex it is welded onto (itself for representatives):
/// a vertex within `tolerance` of an earlier representative moves onto it.
fn weld(vertices: &[DVec3], tolerance: f64) -> Vec<u32> {
    let mut remap: Vec<u32> = (0..vertices.len() as u32).collect();
    if tolerance.is_nan() || tolerance <= 0.0 {
        return remap;
    }
    let cell_of = |p: DVec3| -> [i64; 3] {
        [
            (p.x / tolerance).floor() as i64,
            (p.y / tolerance).floor() as i64,
            (p.z / tolerance).floor() as i64,
        ]
    };
    let mut reps: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let tol_sq = tolerance * tolerance;
    for (i, &p) in vertices.iter().enumerate() {
        let c = cell_of(p);
        let mut found = None;
        'search: for dx in -1..=1i64 {
            for dy in -1..=1i64 {
                for dz in -1..=1i64 {
                    let cell = [
                        c[0].saturating_add(dx),
                        c[1].saturating_add(dy),
                        c[2].saturating_add(dz),
                    ];
                    if let Some(list) = reps.get(&cell) {
                        for &r in list {
                            if vertices[r as usize].distance_squared(p) <= tol_sq {
                                found = Some(r);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        match found {
            Some(r) => remap[i] = r,
            None => reps.entry(c).or_default().push(i as u32),
        }
    }
    remap
}

fn edge_key(u: u32, v: u32) -> (u32, u32, bool) {
    if u < v { (u, v, true) } else { (v, u, false) }
}

/// Duplicates, opposed pairs, non-manifold edges, components and flipped triangles.
fn inspect(tris: &[[u32; 3]], input: &[u32], report: &mut SoupReport) {
    // Same vertex set: duplicates (same cyclic order) or opposed (reversed).
    let mut by_set: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (k, t) in tris.iter().enumerate() {
        let mut s = *t;
        s.sort_unstable();
        by_set.entry(s).or_default().push(k);
    }
    let mut groups: Vec<&Vec<usize>> = by_set.values().filter(|g| g.len() > 1).collect();
    groups.sort_by_key(|g| g[0]);
    let rotation_of = |t: [u32; 3]| {
        // Canonical rotation starting at the smallest index.
        let m = (0..3).min_by_key(|&i| t[i]).expect("three");
        [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
    };
    for g in groups {
        let first = rotation_of(tris[g[0]]);
        for &k in &g[1..] {
            let pair = (input[g[0]] as usize, input[k] as usize);
            if rotation_of(tris[k]) == first {
                report.duplicated.push(pair);
            } else {
                report.opposed.push(pair);
            }
        }
    }
    // Edge incidences.
    let mut edges: HashMap<(u32, u32), Vec<(u32, bool)>> = HashMap::new();
    for (k, t) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b, fwd) = edge_key(t[e], t[(e + 1) % 3]);
            edges.entry((a, b)).or_default().push((k as u32, fwd));
        }
    }
    let mut adjacency: Vec<Vec<(u32, bool)>> = vec![Vec::new(); tris.len()];
    let mut keys: Vec<&(u32, u32)> = edges.keys().collect();
    keys.sort_unstable();
    for key in keys {
        let inc = &edges[key];
        if inc.len() > 2 {
            report.non_manifold_edges += 1;
        } else if inc.len() == 2 {
            // Consistent neighbours traverse the edge in opposite directions.
            let same = inc[0].1 == inc[1].1;
            adjacency[inc[0].0 as usize].push((inc[1].0, same));
            adjacency[inc[1].0 as usize].push((inc[0].0, same));
        }
    }
    // Two-colour each component by relative orientation; the minority is flipped.
    let mut parity = vec![u8::MAX; tris.len()];
    for root in 0..tris.len() {
        if parity[root] != u8::MAX {
            continue;
        }
        report.components += 1;
        let mut members = vec![root];
        parity[root] = 0;
        let mut stack = vec![root];
        while let Some(t) = stack.pop() {
            for &(n, flip) in &adjacency[t] {
                let n = n as usize;
                if parity[n] == u8::MAX {
                    parity[n] = parity[t] ^ flip as u8;
                    members.push(n);
                    stack.push(n);
                }
            }
        }
        let ones = members.iter().filter(|&&m| parity[m] == 1).count();
        let minority = if ones * 2 > members.len() {
            0
        } else if ones * 2 < members.len() {
            1
        } else {
            // A tie: the class without the component's first triangle.
            1 - parity[*members.iter().min().expect("non-empty")]
        };
        for &m in &members {
            if parity[m] == minority {
                report.flipped.push(input[m] as usize);
            }
        }
    }
    report.flipped.sort_unstable();
}

/// The boundary 1-cycle split into closed loops of vertex indices.
fn boundary_loops(tris: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut net: HashMap<(u32, u32), i64> = HashMap::new();
    for t in tris {
        for e in 0..3 {
            let (a, b, fwd) = edge_key(t[e], t[(e + 1) % 3]);
            *net.entry((a, b)).or_default() += if fwd { 1 } else { -1 };
        }
    }
    let mut half: Vec<(u32, u32)> = Vec::new();
    for (&(a, b), &m) in &net {
        let (u, v) = if m > 0 { (a, b) } else { (b, a) };
        for _ in 0..m.unsigned_abs() {
            half.push((u, v));
        }
    }
    half.sort_unstable();
    // Outgoing half-edges per vertex, consumed from the back (so in ascending order).
    let mut outgoing: HashMap<u32, Vec<u32>> = HashMap::new();
    for &(u, v) in half.iter().rev() {
        outgoing.entry(u).or_default().push(v);
    }
    let mut loops = Vec::new();
    for &(u0, _) in &half {
        while outgoing.get(&u0).is_some_and(|o| !o.is_empty()) {
            let mut lp = vec![u0];
            let mut at = u0;
            loop {
                let next = outgoing
                    .get_mut(&at)
                    .and_then(|o| o.pop())
                    .expect("a boundary cycle leaves every vertex it enters");
                if next == u0 {
                    break;
                }
                lp.push(next);
                at = next;
            }
            loops.push(lp);
        }
    }
    loops
}

/// Cone caps `(apex, v(i+1), vi)` over each loop, apex at the loop's vertex centroid;
/// exactly degenerate cap triangles are left out (they subtend no angle and are never
/// crossed).
fn cone_caps(loops: &[Vec<u32>], vertices: &[DVec3]) -> Vec<[DVec3; 3]> {
    let mut caps = Vec::new();
    for l in loops {
        let pts: Vec<DVec3> = l.iter().map(|&i| vertices[i as usize]).collect();
        let apex = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            if !collinear(apex, b, a) {
                caps.push([apex, b, a]);
            }
        }
    }
    caps
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The unit cube as 12 outward triangles.
    pub(crate) fn cube() -> Vec<[DVec3; 3]> {
        let v = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let quads = [
            [v(0., 0., 0.), v(0., 1., 0.), v(1., 1., 0.), v(1., 0., 0.)], // z = 0, normal −z
            [v(0., 0., 1.), v(1., 0., 1.), v(1., 1., 1.), v(0., 1., 1.)], // z = 1
            [v(0., 0., 0.), v(1., 0., 0.), v(1., 0., 1.), v(0., 0., 1.)], // y = 0
            [v(0., 1., 0.), v(0., 1., 1.), v(1., 1., 1.), v(1., 1., 0.)], // y = 1
            [v(0., 0., 0.), v(0., 0., 1.), v(0., 1., 1.), v(0., 1., 0.)], // x = 0
            [v(1., 0., 0.), v(1., 1., 0.), v(1., 1., 1.), v(1., 0., 1.)], // x = 1
        ];
        quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect()
    }

    #[test]
    fn closed_cube_is_closed_positive_and_consistent() {
        let (soup, warnings) = Soup::from_triangles(&cube()).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        let r = soup.report();
        assert!(r.is_closed() && r.is_consistently_oriented());
        assert_eq!(r.components, 1);
        assert!((r.signed_volume - 1.0).abs() < 1e-15);
        assert_eq!(r.orientation(), Orientation::Positive);
        assert!(soup.local_caps().is_empty());
    }

    #[test]
    fn missing_face_gives_one_loop_of_four_edges() {
        let mut t = cube();
        t.drain(2..4); // the top face
        let (soup, _) = Soup::from_triangles(&t).unwrap();
        let r = soup.report();
        assert_eq!(r.boundary_edges, 4);
        assert_eq!(r.loops.len(), 1);
        assert!((r.loops[0].length - 4.0).abs() < 1e-15);
        assert_eq!(soup.local_caps().len(), 4);
    }

    #[test]
    fn a_flipped_triangle_is_found_and_leaves_a_double_loop() {
        let mut t = cube();
        t[5] = [t[5][0], t[5][2], t[5][1]];
        let (soup, warnings) = Soup::from_triangles(&t).unwrap();
        let r = soup.report();
        assert_eq!(r.flipped, vec![5]);
        // Its three edges now have multiplicity 2: one loop walked over 6 edges.
        assert_eq!(r.boundary_edges, 6);
        assert_eq!(
            warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
            vec!["1 triangles oriented against their neighbours: 5"]
        );
    }

    #[test]
    fn duplicated_opposed_and_degenerate_triangles_are_reported() {
        let mut t = cube();
        t.push(t[0]); // duplicate
        t.push([t[1][0], t[1][2], t[1][1]]); // opposed copy
        t.push([DVec3::ZERO, DVec3::X, DVec3::new(2.0, 0.0, 0.0)]); // collinear
        let (soup, warnings) = Soup::from_triangles(&t).unwrap();
        let r = soup.report();
        assert_eq!(r.degenerate, vec![14]);
        assert_eq!(r.duplicated, vec![(0, 12)]);
        assert_eq!(r.opposed, vec![(1, 13)]);
        assert!(r.flipped.is_empty(), "{:?}", r.flipped);
        assert!(r.non_manifold_edges > 0);
        assert_eq!(warnings.len(), 4, "{warnings:?}");
    }

    #[test]
    fn welding_joins_near_vertices_and_reports_it() {
        let mut t = cube();
        t[0][0].x += 1e-12;
        let (soup, warnings) = Soup::from_triangles(&t).unwrap();
        assert!(soup.report().is_closed());
        assert!(matches!(
            warnings[0],
            Warning::Welded {
                vertices_moved: 1,
                ..
            }
        ));
        let (open, _) = Soup::from_triangles_with(&t, &SoupOptions { weld: Weld::None }).unwrap();
        assert!(!open.report().is_closed());
    }

    #[test]
    fn non_finite_names_triangle_and_vertex() {
        let mut t = cube();
        t[3][2].y = f64::NAN;
        let e = Soup::from_triangles(&t).unwrap_err().to_string();
        assert_eq!(
            e,
            "triangle 3, vertex 2: coordinate (0, NaN, 1) is not finite"
        );
    }
}
