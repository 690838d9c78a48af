//! The guarantees, checked on every mesh returned: elements strictly convex and counter-
//! clockwise, the boundary embedded (no two boundary edges meet except consecutive ones at
//! their shared node, nor pass within [`BOUNDARY_CLEARANCE`] cell sizes of each other;
//! pinch wedges apart, no component inside another's material).
//!
//! Together these make the mesh an embedding of its cell complex: with every element
//! positively oriented, the number of elements covering a point is the winding number of
//! the boundary about it, which is 0 or 1 when the loops are disjoint simple curves, each
//! component's holes inside its outer loop and no component inside another's material.

use glam::DVec2;
use rayon::prelude::*;

use crate::index::{SegmentIndex, bucket_grid};
use crate::interface::soup::orient;
use crate::report::point_segment_distance;
use crate::smooth::sj;
use crate::topology::{Incidences, Work};

/// What is wrong with a mesh: each entry names where.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Problems {
    /// Elements with a corner that is not strictly convex (exact orientation) or a scaled
    /// Jacobian that is not positive.
    pub bad_elements: Vec<u32>,
    /// Pairs of boundary edges (node pairs) that meet where they must not.
    pub crossing_edges: Vec<([u32; 2], [u32; 2])>,
    /// Pinch nodes whose two wedges overlap.
    pub bad_pinches: Vec<u32>,
    /// Boundary edges of a component that lie inside another component's material.
    pub nested: Vec<[u32; 2]>,
}

impl Problems {
    pub(crate) fn is_empty(&self) -> bool {
        self.bad_elements.is_empty()
            && self.crossing_edges.is_empty()
            && self.bad_pinches.is_empty()
            && self.nested.is_empty()
    }
}

/// True when every corner of `p` turns left (exact orientation) and the scaled Jacobian is
/// positive.
pub(crate) fn element_ok(p: [DVec2; 4]) -> bool {
    (0..4).all(|k| orient(p[(k + 3) & 3], p[k], p[(k + 1) & 3]) > 0.0) && sj(p) > 0.0
}

fn on_closed_segment(a: DVec2, b: DVec2, p: DVec2) -> bool {
    p.x >= a.x.min(b.x) && p.x <= a.x.max(b.x) && p.y >= a.y.min(b.y) && p.y <= a.y.max(b.y)
}

/// True when the closed segments `ab` and `cd` share a point (exact).
pub(crate) fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    let opposite = |x: f64, y: f64| (x > 0.0 && y < 0.0) || (x < 0.0 && y > 0.0);
    if opposite(o1, o2) && opposite(o3, o4) {
        return true;
    }
    (o1 == 0.0 && on_closed_segment(a, b, c))
        || (o2 == 0.0 && on_closed_segment(a, b, d))
        || (o3 == 0.0 && on_closed_segment(c, d, a))
        || (o4 == 0.0 && on_closed_segment(c, d, b))
}

/// The guarantees of a mesh whose connectivity is fixed and whose nodes move: checked
/// once in full, then incrementally (only what the nodes that moved since the last check can
/// have changed), with the same answers as a full check each time.
///
/// Elements are those of a fixed list (the ones that can change); boundary edges meet only
/// if one of them moved or they met before; the component structure (which loops belong
/// together) is computed once.
pub(crate) struct Checker<'a> {
    work: &'a Work,
    incid: &'a Incidences,
    cell: f64,
    /// The quality floor of [`Checker::check`]'s second list.
    floor: f64,
    /// The elements checked, ascending.
    elements: &'a [u32],
    /// Every node of those elements, ascending, with its position at the last check.
    watch: Vec<u32>,
    last: Vec<DVec2>,
    edges: Vec<[u32; 2]>,
    /// `(node, edge)` for both ends of every boundary edge, sorted.
    node_edges: Vec<(u32, u32)>,
    comps: &'a Components,
    bad: Vec<u32>,
    poor: Vec<u32>,
    crossing: Vec<(u32, u32)>,
    buckets: EdgeBuckets,
    checked: bool,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(
        work: &'a Work,
        incid: &'a Incidences,
        cell: f64,
        floor: f64,
        elements: &'a [u32],
        comps: &'a Components,
    ) -> Checker<'a> {
        let mut watch: Vec<u32> = elements
            .iter()
            .flat_map(|&e| work.quads[e as usize])
            .collect();
        watch.par_sort_unstable();
        watch.dedup();
        let edges = work.boundary_edges();
        let mut node_edges: Vec<(u32, u32)> = edges
            .iter()
            .enumerate()
            .flat_map(|(k, e)| [(e[0], k as u32), (e[1], k as u32)])
            .collect();
        node_edges.sort_unstable();
        Checker {
            work,
            incid,
            cell,
            floor,
            elements,
            last: vec![DVec2::NAN; watch.len()],
            watch,
            comps,
            edges,
            node_edges,
            bad: Vec::new(),
            poor: Vec::new(),
            crossing: Vec::new(),
            buckets: EdgeBuckets::new(),
            checked: false,
        }
    }

    /// The problems at `pos` among the checked elements and the whole boundary, and the
    /// checked elements whose scaled Jacobian is below the floor (ascending).
    pub(crate) fn check(&mut self, pos: &[DVec2]) -> (Problems, Vec<u32>) {
        let corners = |e: u32| self.work.quads[e as usize].map(|v| pos[v as usize]);
        let floor = self.floor;
        let dirty: Vec<u32> = self
            .watch
            .iter()
            .zip(&mut self.last)
            .filter_map(|(&v, last)| {
                let p = pos[v as usize];
                // Bitwise, so that a first check sees every node (NaN never equals).
                (p.x.to_bits() != last.x.to_bits() || p.y.to_bits() != last.y.to_bits()).then(
                    || {
                        *last = p;
                        v
                    },
                )
            })
            .collect();
        let test = |list: &[u32]| -> (Vec<u32>, Vec<u32>) {
            let verdicts: Vec<(u32, bool, bool)> = list
                .par_iter()
                .with_min_len(1024)
                .filter_map(|&e| {
                    let c = corners(e);
                    let (ok, q) = (element_ok(c), sj(c));
                    (!ok || q < floor).then_some((e, !ok, q < floor))
                })
                .collect();
            (
                verdicts.iter().filter(|x| x.1).map(|x| x.0).collect(),
                verdicts.iter().filter(|x| x.2).map(|x| x.0).collect(),
            )
        };
        let dirty_edges: Vec<u32>;
        if self.checked {
            // Elements around the nodes that moved, among those checked.
            let mut around: Vec<u32> = dirty
                .iter()
                .flat_map(|&v| self.incid.get(v).map(|(e, _)| e))
                .filter(|e| self.elements.binary_search(e).is_ok())
                .collect();
            around.sort_unstable();
            around.dedup();
            let (bad, poor) = test(&around);
            let keep = |old: &[u32], new: Vec<u32>| -> Vec<u32> {
                let mut out: Vec<u32> = old
                    .iter()
                    .copied()
                    .filter(|e| around.binary_search(e).is_err())
                    .chain(new)
                    .collect();
                out.sort_unstable();
                out
            };
            self.bad = keep(&self.bad, bad);
            self.poor = keep(&self.poor, poor);
            let mut de: Vec<u32> = dirty
                .iter()
                .flat_map(|&v| {
                    let lo = self.node_edges.partition_point(|x| x.0 < v);
                    self.node_edges[lo..]
                        .iter()
                        .take_while(move |x| x.0 == v)
                        .map(|x| x.1)
                })
                .collect();
            de.sort_unstable();
            de.dedup();
            dirty_edges = de;
        } else {
            (self.bad, self.poor) = test(self.elements);
            dirty_edges = (0..self.edges.len() as u32).collect();
        }
        self.buckets
            .update(&self.edges, pos, self.cell, &dirty_edges);
        let index = Some(&self.buckets);
        let gap = BOUNDARY_CLEARANCE * self.cell;
        let found = edge_crossings(&self.edges, pos, index, &dirty_edges, gap);
        if self.checked {
            let is_dirty = |k: u32| dirty_edges.binary_search(&k).is_ok();
            self.crossing.retain(|&(i, j)| !is_dirty(i) && !is_dirty(j));
            self.crossing.extend(found);
            self.crossing.sort_unstable();
            self.crossing.dedup();
        } else {
            self.crossing = found;
        }
        self.checked = true;
        let problems = Problems {
            bad_elements: self.bad.clone(),
            crossing_edges: self
                .crossing
                .iter()
                .map(|&(i, j)| (self.edges[i as usize], self.edges[j as usize]))
                .collect(),
            bad_pinches: pinch_overlaps(self.work, pos),
            nested: self.comps.nested(&self.edges, pos, index),
        };
        (problems, self.poor.clone())
    }
}

/// Checks `work` at positions `pos` in full: every element and the whole boundary. Returns
/// the problems and every element's scaled Jacobian and signed area.
pub(crate) fn check_all(
    work: &Work,
    pos: &[DVec2],
    cell: f64,
    comps: &Components,
) -> (Problems, Vec<f64>, Vec<f64>) {
    let (ok, (sjs, areas)): (Vec<bool>, (Vec<f64>, Vec<f64>)) = work
        .quads
        .par_iter()
        .with_min_len(4096)
        .map(|q| {
            let c = q.map(|v| pos[v as usize]);
            let area = 0.5 * (0..4).map(|k| c[k].perp_dot(c[(k + 1) % 4])).sum::<f64>();
            (element_ok(c), (sj(c), area))
        })
        .collect();
    let bad_elements = ok
        .iter()
        .enumerate()
        .filter(|(_, ok)| !**ok)
        .map(|(e, _)| e as u32)
        .collect();
    drop(ok);
    let edges = work.boundary_edges();
    let index = edge_index(&edges, pos, cell);
    let all: Vec<u32> = (0..edges.len() as u32).collect();
    let gap = BOUNDARY_CLEARANCE * cell;
    let crossing_edges = edge_crossings(&edges, pos, index.as_ref(), &all, gap)
        .into_iter()
        .map(|(i, j)| (edges[i as usize], edges[j as usize]))
        .collect();
    let problems = Problems {
        bad_elements,
        crossing_edges,
        bad_pinches: pinch_overlaps(work, pos),
        nested: comps.nested(&edges, pos, index.as_ref()),
    };
    (problems, sjs, areas)
}

/// Which boundary edges may meet a box: candidates, each once, ascending (a superset of
/// the edges that meet it where they are now).
pub(crate) trait EdgeQuery {
    fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>);
    /// An x right of every edge: a horizontal ray from any edge to there meets every edge
    /// to its right.
    fn right_of_all(&self) -> f64;
}

impl EdgeQuery for SegmentIndex {
    fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        SegmentIndex::query(self, lo, hi, out);
    }

    fn right_of_all(&self) -> f64 {
        self.upper_corner().x
    }
}

/// The boundary edges bucketed where they were at the last rebuild, and the edges that moved
/// since bucketed where they are now, afresh at every update: a query of both sees every
/// edge where it is, without bucketing them all each round of relaxation (only a few move).
/// Rebuilt in full once more than an eighth of the edges have moved.
struct EdgeBuckets {
    built: Option<SegmentIndex>,
    /// Edges moved since the rebuild, ascending; `fresh` lists them by position in this.
    moved: Vec<u32>,
    fresh: Option<SegmentIndex>,
}

impl EdgeBuckets {
    fn new() -> EdgeBuckets {
        EdgeBuckets {
            built: None,
            moved: Vec::new(),
            fresh: None,
        }
    }

    /// Brings the buckets to `pos`, where the edges `dirty` (ascending) moved since the last
    /// update (all of them at the first).
    fn update(&mut self, edges: &[[u32; 2]], pos: &[DVec2], cell: f64, dirty: &[u32]) {
        let mut moved = Vec::with_capacity(self.moved.len() + dirty.len());
        moved.extend_from_slice(&self.moved);
        moved.extend_from_slice(dirty);
        moved.sort_unstable();
        moved.dedup();
        if self.built.is_none() || 8 * moved.len() > edges.len() {
            self.built = edge_index(edges, pos, cell);
            self.moved.clear();
            self.fresh = None;
            return;
        }
        let subset: Vec<[u32; 2]> = moved.iter().map(|&k| edges[k as usize]).collect();
        self.fresh = edge_index(&subset, pos, cell);
        self.moved = moved;
    }
}

impl EdgeQuery for EdgeBuckets {
    fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        if let Some(built) = &self.built {
            built.query(lo, hi, out);
        }
        if let Some(fresh) = &self.fresh {
            let mut extra = Vec::new();
            fresh.query(lo, hi, &mut extra);
            if !extra.is_empty() {
                out.extend(extra.iter().map(|&k| self.moved[k as usize]));
                out.sort_unstable();
                out.dedup();
            }
        }
    }

    fn right_of_all(&self) -> f64 {
        let x =
            |i: &Option<SegmentIndex>| i.as_ref().map_or(f64::NEG_INFINITY, |i| i.upper_corner().x);
        x(&self.built).max(x(&self.fresh))
    }
}

/// The bucket index of the boundary edges at `pos` (`None` without edges), over their box
/// grown by a cell, with buckets of about `cell` or coarser ([`bucket_grid`]).
fn edge_index(edges: &[[u32; 2]], pos: &[DVec2], cell: f64) -> Option<SegmentIndex> {
    if edges.is_empty() {
        return None;
    }
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    for e in edges {
        for &v in e {
            lo = lo.min(pos[v as usize]);
            hi = hi.max(pos[v as usize]);
        }
    }
    let cell = cell.max(1e-300);
    let lo = lo - DVec2::splat(cell);
    let hi = hi + DVec2::splat(cell);
    let (bucket, nx, ny) = bucket_grid(lo, hi, cell, edges.len());
    Some(SegmentIndex::new(
        edges
            .iter()
            .map(|e| (pos[e[0] as usize], pos[e[1] as usize])),
        lo,
        bucket,
        nx,
        ny,
    ))
}

/// Boundary edges that share no node and pass closer than this many cell sizes count as
/// meeting. Exact predicates alone let a node sit on another boundary edge to rounding: two
/// sides of a thin part projected onto one input segment, their nodes interleaved along it.
/// The boundary then touches itself, whatever sign the rounding gives the orientation.
pub(crate) const BOUNDARY_CLEARANCE: f64 = 1e-6;

/// True when the closed segments `ab` and `cd` meet (exact) or pass closer than `gap`.
fn segments_within(a: DVec2, b: DVec2, c: DVec2, d: DVec2, gap: f64) -> bool {
    if segments_meet(a, b, c, d) {
        return true;
    }
    // Most candidate pairs from the index are far apart: their boxes say so.
    let (lo1, hi1, lo2, hi2) = (a.min(b), a.max(b), c.min(d), c.max(d));
    if (lo2 - hi1).max_element() >= gap || (lo1 - hi2).max_element() >= gap {
        return false;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
        < gap
}

/// True when boundary edges `e` and `f` (node pairs) meet where they must not: anywhere,
/// or closer than `gap`, when they share no node; along a line when they share one (meeting
/// at it is fine); always when they share both.
fn edges_meet(e: [u32; 2], f: [u32; 2], pos: &[DVec2], gap: f64) -> bool {
    let [a, b] = e;
    let [c, d] = f;
    let (pa, pb) = (pos[a as usize], pos[b as usize]);
    let (pc, pd) = (pos[c as usize], pos[d as usize]);
    let shared = [a, b].iter().filter(|v| **v == c || **v == d).count();
    match shared {
        0 => segments_within(pa, pb, pc, pd, gap),
        1 => {
            let (s, x, y) = if a == c {
                (pa, pb, pd)
            } else if a == d {
                (pa, pb, pc)
            } else if b == c {
                (pb, pa, pd)
            } else {
                (pb, pa, pc)
            };
            orient(s, x, y) == 0.0 && (x - s).dot(y - s) > 0.0
        }
        _ => true,
    }
}

/// The pairs `(i, j)`, `i < j`, of boundary edges that meet where they must not, among the
/// pairs with an edge in `of` (ascending), sorted.
fn edge_crossings(
    edges: &[[u32; 2]],
    pos: &[DVec2],
    index: Option<&(impl EdgeQuery + Sync)>,
    of: &[u32],
    gap: f64,
) -> Vec<(u32, u32)> {
    let Some(index) = index else {
        return Vec::new();
    };
    let in_of = |k: u32| of.binary_search(&k).is_ok();
    let mut found: Vec<(u32, u32)> = of
        .par_iter()
        .with_min_len(256)
        .map_init(Vec::new, |near, &i| {
            let [a, b] = edges[i as usize];
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            index.query(
                pa.min(pb) - DVec2::splat(gap),
                pa.max(pb) + DVec2::splat(gap),
                near,
            );
            let mut out = Vec::new();
            for &j in near.iter() {
                // Each pair once: from its smaller edge when both are listed.
                if j == i || (j < i && in_of(j)) {
                    continue;
                }
                let (lo, hi) = (i.min(j), i.max(j));
                if edges_meet(edges[lo as usize], edges[hi as usize], pos, gap) {
                    out.push((lo, hi));
                }
            }
            out
        })
        .flatten()
        .collect();
    found.sort_unstable();
    found
}

/// The two wedges at each kept pinch node must not overlap: going counter-clockwise from
/// the first wedge's outgoing edge, its incoming edge, then the other wedge's outgoing and
/// incoming edges.
fn pinch_overlaps(work: &Work, pos: &[DVec2]) -> Vec<u32> {
    work.pinch_wedges
        .iter()
        .filter(|(v, w)| {
            if w.len() != 2 {
                return true;
            }
            let c = pos[*v as usize];
            let base = pos[w[0].1 as usize] - c;
            let angle = |u: u32| {
                let d = pos[u as usize] - c;
                let a = base.perp_dot(d).atan2(base.dot(d));
                if a < 0.0 {
                    a + std::f64::consts::TAU
                } else {
                    a
                }
            };
            let (in1, out2, in2) = (angle(w[0].0), angle(w[1].1), angle(w[1].0));
            !(0.0 < in1 && in1 < out2 && out2 < in2)
        })
        .map(|(v, _)| *v)
        .collect()
}

/// The loops of each connected component of the mesh (components of its node graph, found
/// once: the connectivity does not change).
pub(crate) struct Components {
    /// Per component, in order of its smallest node: the edge ranges (into the boundary
    /// edges, loop by loop) of its loops.
    loops: Vec<Vec<std::ops::Range<usize>>>,
    /// Per boundary edge: its component.
    of_edge: Vec<u32>,
}

impl Components {
    pub(crate) fn new(work: &Work) -> Components {
        let edges = work.boundary_edges();
        let n = work.num_nodes();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(p: &mut [u32], mut x: u32) -> u32 {
            while p[x as usize] != x {
                p[x as usize] = p[p[x as usize] as usize];
                x = p[x as usize];
            }
            x
        }
        for q in &work.quads {
            for k in 1..4 {
                let (a, b) = (find(&mut parent, q[0]), find(&mut parent, q[k]));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        let mut by_root: std::collections::BTreeMap<u32, Vec<std::ops::Range<usize>>> =
            Default::default();
        let mut first = 0;
        for l in &work.loops {
            let range = first..first + l.sides.len();
            first = range.end;
            let c = find(&mut parent, edges[range.start][0]);
            by_root.entry(c).or_default().push(range);
        }
        let loops: Vec<Vec<std::ops::Range<usize>>> = by_root.into_values().collect();
        let mut of_edge = vec![0u32; edges.len()];
        for (c, ranges) in loops.iter().enumerate() {
            for r in ranges {
                of_edge[r.clone()].fill(c as u32);
            }
        }
        Components { loops, of_edge }
    }

    /// Boundary edges of one component lying inside another component's material: for each
    /// component, the midpoint of its first edge against the winding number of every other
    /// component whose box holds it. The winding numbers count the edges that cross the
    /// horizontal ray to the right of the point (Sunday's rule), found through `index`.
    fn nested(
        &self,
        edges: &[[u32; 2]],
        pos: &[DVec2],
        index: Option<&(impl EdgeQuery + Sync)>,
    ) -> Vec<[u32; 2]> {
        let (Some(index), true) = (index, self.loops.len() >= 2) else {
            return Vec::new();
        };
        let boxes: Vec<(DVec2, DVec2)> = self
            .loops
            .iter()
            .map(|ranges| {
                ranges
                    .iter()
                    .flat_map(|r| &edges[r.clone()])
                    .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), e| {
                        (lo.min(pos[e[0] as usize]), hi.max(pos[e[0] as usize]))
                    })
            })
            .collect();
        let far = index.right_of_all();
        (0..self.loops.len())
            .into_par_iter()
            .filter_map(|c| {
                let edge = edges[self.loops[c][0].start];
                let m = 0.5 * (pos[edge[0] as usize] + pos[edge[1] as usize]);
                let holds = |d: usize| {
                    let (lo, hi) = boxes[d];
                    d != c && m.x >= lo.x && m.y >= lo.y && m.x <= hi.x && m.y <= hi.y
                };
                if !(0..self.loops.len()).any(holds) {
                    return None;
                }
                let mut near = Vec::new();
                index.query(m, DVec2::new(far, m.y), &mut near);
                let mut wn = vec![0i64; self.loops.len()];
                for &k in &near {
                    let d = self.of_edge[k as usize] as usize;
                    if !holds(d) {
                        continue;
                    }
                    let e = edges[k as usize];
                    let (p, q) = (pos[e[0] as usize], pos[e[1] as usize]);
                    if p.y <= m.y {
                        if q.y > m.y && orient(p, q, m) > 0.0 {
                            wn[d] += 1;
                        }
                    } else if q.y <= m.y && orient(p, q, m) < 0.0 {
                        wn[d] -= 1;
                    }
                }
                wn.iter().any(|&w| w != 0).then_some(edge)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::picture_mesh;
    use crate::topology::{BoundaryInfo, Work};
    use quadout::PinchMode;

    /// A ring with walls three cells thick and an island in its hole, a bar with a kept
    /// pinch, and a lone cell that the test moves into the ring's wall and back.
    const PICTURE: &[&str] = &[
        "....................",
        ".##########.........",
        ".##########...##....",
        ".###....###...##....",
        ".###.##.###.....#...",
        ".###.##.###.....#...",
        ".###....###...###...",
        ".##########.........",
        ".##########.........",
        "....................",
        "..#.................",
        "....................",
    ];

    /// The guarantees checked the slow way: every element, every pair of boundary edges,
    /// the winding number of every edge of the other components.
    fn brute_force(work: &Work, pos: &[DVec2], cell: f64, floor: f64) -> (Problems, Vec<u32>) {
        let corners = |e: usize| work.quads[e].map(|v| pos[v as usize]);
        let bad_elements = (0..work.quads.len())
            .filter(|&e| !element_ok(corners(e)))
            .map(|e| e as u32)
            .collect();
        let poor = (0..work.quads.len())
            .filter(|&e| sj(corners(e)) < floor)
            .map(|e| e as u32)
            .collect();
        let edges = work.boundary_edges();
        let mut crossing_edges = Vec::new();
        for i in 0..edges.len() {
            for j in i + 1..edges.len() {
                if edges_meet(edges[i], edges[j], pos, BOUNDARY_CLEARANCE * cell) {
                    crossing_edges.push((edges[i], edges[j]));
                }
            }
        }
        let comps = Components::new(work);
        let mut nested = Vec::new();
        for c in 0..comps.loops.len() {
            let edge = edges[comps.loops[c][0].start];
            let m = 0.5 * (pos[edge[0] as usize] + pos[edge[1] as usize]);
            let mut inside = false;
            for d in (0..comps.loops.len()).filter(|&d| d != c) {
                let of_d: Vec<[u32; 2]> = comps.loops[d]
                    .iter()
                    .flat_map(|r| edges[r.clone()].iter().copied())
                    .collect();
                let (lo, hi) = of_d
                    .iter()
                    .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), e| {
                        (lo.min(pos[e[0] as usize]), hi.max(pos[e[0] as usize]))
                    });
                if m.x < lo.x || m.y < lo.y || m.x > hi.x || m.y > hi.y {
                    continue;
                }
                let mut wn = 0;
                for e in &of_d {
                    let (p, q) = (pos[e[0] as usize], pos[e[1] as usize]);
                    if p.y <= m.y {
                        if q.y > m.y && orient(p, q, m) > 0.0 {
                            wn += 1;
                        }
                    } else if q.y <= m.y && orient(p, q, m) < 0.0 {
                        wn -= 1;
                    }
                }
                inside |= wn != 0;
            }
            if inside {
                nested.push(edge);
            }
        }
        let problems = Problems {
            bad_elements,
            crossing_edges,
            bad_pinches: pinch_overlaps(work, pos),
            nested,
        };
        (problems, poor)
    }

    // Incremental checks of a mesh whose nodes move at random (tangles, crossing edges,
    // overlapping pinch wedges, a component moved into another's material and back) give
    // what checking everything from scratch gives, every time.
    #[test]
    fn incremental_checks_agree_with_brute_force() {
        let mesh = picture_mesh(PICTURE, PinchMode::Keep);
        let info = BoundaryInfo::new(&mesh);
        let work = Work::new(&mesh, info, true, 0.8);
        assert_eq!(work.pinch_wedges.len(), 1, "the picture has one kept pinch");
        let incid = work.incidences();
        let comps = Components::new(&work);
        assert_eq!(comps.loops.len(), 4);
        let elements: Vec<u32> = (0..work.quads.len() as u32).collect();
        let floor = 0.3;
        let mut checker = Checker::new(&work, &incid, 1.0, floor, &elements, &comps);
        // The lone cell: the nodes in the bottom grid rows.
        let row = |v: usize| work.node_grid[v] as usize / (mesh.grid().nx() + 1);
        let lone: Vec<usize> = (0..work.num_nodes()).filter(|&v| row(v) <= 2).collect();
        assert!(!lone.is_empty());
        let mut pos = work.safe.clone();
        let mut next = crate::topology::tests::uniform(0x9e37_79b9_7f4a_7c15u64);
        let boundary = work.boundary_edges();
        let near_pinch: Vec<u32> = work.pinch_wedges[0]
            .1
            .iter()
            .flat_map(|&(a, b)| [a, b])
            .collect();
        let mut seen = [false; 4];
        for round in 0..400 {
            if round == 100 || round == 200 {
                let lift = DVec2::new(0.0, if round == 100 { 4.0 } else { -4.0 });
                for &v in &lone {
                    pos[v] += lift;
                }
            } else {
                for _ in 0..1 + round % 4 {
                    // Mostly boundary nodes (the pinch's neighbours among them), moved far.
                    let v = if next() < 0.7 {
                        let e = boundary[(next() * boundary.len() as f64) as usize];
                        e[(next() * 2.0) as usize] as usize
                    } else if next() < 0.3 {
                        near_pinch[(next() * near_pinch.len() as f64) as usize] as usize
                    } else {
                        (next() * work.num_nodes() as f64) as usize
                    };
                    if next() < 0.3 {
                        pos[v] = work.safe[v];
                    } else {
                        pos[v] += 1.5 * DVec2::new(next() - 0.5, next() - 0.5);
                    }
                }
            }
            let (got, poor) = checker.check(&pos);
            let (want, want_poor) = brute_force(&work, &pos, 1.0, floor);
            assert_eq!(got, want, "round {round}");
            assert_eq!(poor, want_poor, "round {round}");
            let (all, sjs, _) = check_all(&work, &pos, 1.0, &comps);
            assert_eq!(all, want, "round {round}");
            for (e, q) in sjs.iter().enumerate() {
                assert_eq!(*q, sj(work.quads[e].map(|v| pos[v as usize])));
            }
            seen[0] |= !want.bad_elements.is_empty();
            seen[1] |= !want.crossing_edges.is_empty();
            seen[2] |= !want.bad_pinches.is_empty();
            seen[3] |= !want.nested.is_empty();
        }
        assert_eq!(seen, [true; 4], "every kind of problem occurred");
    }

    // The buckets of moving edges find every edge that meets a box where the edge is now:
    // a few edges move each round (the fresh buckets), sometimes many (a rebuild), some far
    // outside the region first bucketed.
    #[test]
    fn moving_edge_buckets_find_every_edge_where_it_is() {
        let mut next = crate::topology::tests::uniform(0x2545_f491_4f6c_dd1du64);
        let nodes = 300;
        let mut pos: Vec<DVec2> = (0..nodes)
            .map(|_| DVec2::new(10.0 * next(), 10.0 * next()))
            .collect();
        // Short edges between nearby node numbers, a few long ones.
        let edges: Vec<[u32; 2]> = (0..nodes as u32 - 3)
            .map(|v| [v, v + 1 + (v % 3)])
            .collect();
        let node_edges = |v: usize| -> Vec<u32> {
            (0..edges.len() as u32)
                .filter(|&k| edges[k as usize].contains(&(v as u32)))
                .collect()
        };
        let mut buckets = EdgeBuckets::new();
        let all: Vec<u32> = (0..edges.len() as u32).collect();
        buckets.update(&edges, &pos, 0.5, &all);
        let (mut rebuilt, mut fresh) = (0, 0);
        let mut out = Vec::new();
        for round in 0..300 {
            let count = if round % 50 == 49 { 120 } else { 1 + round % 5 };
            let mut dirty = Vec::new();
            for _ in 0..count {
                let v = (next() * nodes as f64) as usize;
                pos[v] = if next() < 0.2 {
                    DVec2::new(30.0 * next() - 10.0, 30.0 * next() - 10.0)
                } else {
                    pos[v] + DVec2::new(next() - 0.5, next() - 0.5)
                };
                dirty.extend(node_edges(v));
            }
            dirty.sort_unstable();
            dirty.dedup();
            buckets.update(&edges, &pos, 0.5, &dirty);
            if buckets.moved.is_empty() {
                rebuilt += 1;
            } else {
                fresh += 1;
            }
            for _ in 0..40 {
                let lo = DVec2::new(24.0 * next() - 7.0, 24.0 * next() - 7.0);
                let hi = lo + DVec2::new(3.0 * next(), 3.0 * next());
                buckets.query(lo, hi, &mut out);
                assert!(out.windows(2).all(|w| w[0] < w[1]), "ascending, each once");
                for (k, e) in edges.iter().enumerate() {
                    let (a, b) = (pos[e[0] as usize], pos[e[1] as usize]);
                    if segment_meets_box(a, b, lo, hi) {
                        assert!(out.contains(&(k as u32)), "round {round}: edge {k} missed");
                    }
                }
            }
        }
        assert!(
            rebuilt > 3 && fresh > 100,
            "{rebuilt} rebuilds, {fresh} fresh updates"
        );
    }

    /// True when the closed segment `ab` meets the closed box `[lo, hi]` (Liang–Barsky).
    fn segment_meets_box(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> bool {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-d.x, a.x - lo.x),
            (d.x, hi.x - a.x),
            (-d.y, a.y - lo.y),
            (d.y, hi.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        t0 <= t1
    }
}
