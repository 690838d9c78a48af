//! The guarantees, checked on every mesh returned: elements strictly convex and counter-
//! clockwise, the boundary embedded (no two boundary edges meet except consecutive ones at
//! their shared node, pinch wedges apart, no component inside another's material).
//!
//! Together these make the mesh an embedding of its cell complex: with every element
//! positively oriented, the number of elements covering a point is the winding number of
//! the boundary about it, which is 0 or 1 when the loops are disjoint simple curves, each
//! component's holes inside its outer loop and no component inside another's material.

use glam::DVec2;
use rayon::prelude::*;

use crate::index::SegmentIndex;
use crate::interface::soup::orient;
use crate::smooth::sj;
use crate::topology::Work;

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

/// Checks `work` at positions `pos`: the elements `elements` (all when `None`) and the whole
/// boundary. `cell` sizes the bucket grid of the edge test.
pub(crate) fn check(work: &Work, pos: &[DVec2], cell: f64, elements: Option<&[u32]>) -> Problems {
    let corners = |e: usize| work.quads[e].map(|v| pos[v as usize]);
    let bad_elements: Vec<u32> = match elements {
        Some(list) => list
            .par_iter()
            .copied()
            .filter(|&e| !element_ok(corners(e as usize)))
            .collect(),
        None => (0..work.quads.len())
            .into_par_iter()
            .filter(|&e| !element_ok(corners(e)))
            .map(|e| e as u32)
            .collect(),
    };
    let edges = work.boundary_edges();
    let crossing_edges = edge_crossings(&edges, pos, cell);
    let bad_pinches = pinch_overlaps(work, pos);
    let nested = nested_components(work, pos);
    Problems {
        bad_elements,
        crossing_edges,
        bad_pinches,
        nested,
    }
}

fn edge_crossings(edges: &[[u32; 2]], pos: &[DVec2], cell: f64) -> Vec<([u32; 2], [u32; 2])> {
    if edges.is_empty() {
        return Vec::new();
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
    let nx = (((hi.x - lo.x) / cell).ceil() as usize).clamp(1, 4096);
    let ny = (((hi.y - lo.y) / cell).ceil() as usize).clamp(1, 4096);
    let bucket = DVec2::new((hi.x - lo.x) / nx as f64, (hi.y - lo.y) / ny as f64);
    let index = SegmentIndex::new(
        edges
            .iter()
            .map(|e| (pos[e[0] as usize], pos[e[1] as usize])),
        lo,
        bucket,
        nx,
        ny,
    );
    (0..edges.len())
        .into_par_iter()
        .map(|i| {
            let [a, b] = edges[i];
            let (pa, pb) = (pos[a as usize], pos[b as usize]);
            let mut near = Vec::new();
            index.query(pa.min(pb), pa.max(pb), &mut near);
            let mut found = Vec::new();
            for &j in &near {
                let j = j as usize;
                if j <= i {
                    continue;
                }
                let [c, d] = edges[j];
                let (pc, pd) = (pos[c as usize], pos[d as usize]);
                let shared = [a, b].iter().filter(|v| **v == c || **v == d).count();
                let bad = match shared {
                    0 => segments_meet(pa, pb, pc, pd),
                    1 => {
                        // Meeting at the shared node is fine; overlapping along a line is not.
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
                };
                if bad {
                    found.push((edges[i], edges[j]));
                }
            }
            found
        })
        .flatten()
        .collect()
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

/// Boundary edges of one component lying inside another component's material.
fn nested_components(work: &Work, pos: &[DVec2]) -> Vec<[u32; 2]> {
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
    // Loops per component, with their boxes.
    let mut comp_loops: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    let mut loop_edges: Vec<Vec<[u32; 2]>> = Vec::with_capacity(work.loops.len());
    for (k, l) in work.loops.iter().enumerate() {
        let edges: Vec<[u32; 2]> = l
            .sides
            .iter()
            .map(|s| {
                let q = work.quads[s.element as usize];
                [q[s.side as usize], q[(s.side as usize + 1) % 4]]
            })
            .collect();
        let c = find(&mut parent, edges[0][0]);
        comp_loops.entry(c).or_default().push(k);
        loop_edges.push(edges);
    }
    let bbox = |edges: &[[u32; 2]]| {
        edges
            .iter()
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), e| {
                (lo.min(pos[e[0] as usize]), hi.max(pos[e[0] as usize]))
            })
    };
    let comps: Vec<(Vec<usize>, (DVec2, DVec2))> = comp_loops
        .into_values()
        .map(|ls| {
            let b = ls
                .iter()
                .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &k| {
                    let (l2, h2) = bbox(&loop_edges[k]);
                    (lo.min(l2), hi.max(h2))
                });
            (ls, b)
        })
        .collect();
    if comps.len() < 2 {
        return Vec::new();
    }
    (0..comps.len())
        .into_par_iter()
        .filter_map(|c| {
            let edge = loop_edges[comps[c].0[0]][0];
            let m = 0.5 * (pos[edge[0] as usize] + pos[edge[1] as usize]);
            for (d, (loops, (lo, hi))) in comps.iter().enumerate() {
                if d == c || m.x < lo.x || m.y < lo.y || m.x > hi.x || m.y > hi.y {
                    continue;
                }
                let mut wn = 0i64;
                for &k in loops {
                    for e in &loop_edges[k] {
                        let (p, q) = (pos[e[0] as usize], pos[e[1] as usize]);
                        if p.y <= m.y {
                            if q.y > m.y && orient(p, q, m) > 0.0 {
                                wn += 1;
                            }
                        } else if q.y <= m.y && orient(p, q, m) < 0.0 {
                            wn -= 1;
                        }
                    }
                }
                if wn != 0 {
                    return Some(edge);
                }
            }
            None
        })
        .collect()
}

/// `[b0, b1]` of the cell complex of `quads` on `n` nodes, as `QuadMesh::betti` defines them
/// (components of the node graph; `b1 = b0 − (V − E + F)` over used nodes, distinct edges
/// and quads), with sorted edge keys instead of a hash set.
pub(crate) fn betti(quads: &[[u32; 4]], n: usize) -> [usize; 2] {
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut parent: Vec<u32> = (0..n as u32).collect();
    let mut used = vec![false; n];
    let mut edges: Vec<u64> = Vec::with_capacity(4 * quads.len());
    for q in quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            used[a as usize] = true;
            edges.push((a.min(b) as u64) << 32 | a.max(b) as u64);
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
    }
    edges.par_sort_unstable();
    edges.dedup();
    let vertices = used.iter().filter(|&&u| u).count();
    let b0 = (0..n as u32)
        .filter(|&v| used[v as usize] && find(&mut parent, v) == v)
        .count();
    let euler = vertices as i64 - edges.len() as i64 + quads.len() as i64;
    [b0, (b0 as i64 - euler).max(0) as usize]
}
