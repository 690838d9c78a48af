//! Projection of boundary nodes onto the interface, and corners kept.

use glam::DVec2;
use rayon::prelude::*;

use crate::interface::{Corner, Interface};
use crate::topology::{NONE, Role, Work};

/// Where a boundary node ended up after projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Target {
    /// Not a boundary node, or one that stays (pinch).
    None,
    /// On the interface.
    Projected(DVec2),
    /// Exactly on a corner of the interface.
    Corner(DVec2),
    /// No interface within the radius: stays at its staircase position.
    Unprojected,
    /// A node on a split side that found no interface: stays on its side's chord, here.
    OnChord(DVec2),
}

/// The outward unit normal of the boundary at node `v` from its loop neighbours (the mean
/// of the two sides' right normals, the material being on the left), at positions `pos`.
pub(crate) fn outward_normal(pos: &[DVec2], prev: u32, v: u32, next: u32) -> DVec2 {
    let p = pos[v as usize];
    let d1 = (p - pos[prev as usize]).normalize_or_zero();
    let d2 = (pos[next as usize] - p).normalize_or_zero();
    let right = |d: DVec2| DVec2::new(d.y, -d.x);
    let n = (right(d1) + right(d2)).normalize_or_zero();
    if n == DVec2::ZERO {
        // A cusp: the two sides fold back; the direction away from the sides.
        (-(d2 - d1)).normalize_or_zero()
    } else {
        n
    }
}

/// The targets of the boundary nodes (the others have [`Target::None`]), by node.
pub(crate) struct Targets {
    /// The boundary nodes, ascending.
    nodes: Vec<u32>,
    targets: Vec<Target>,
}

impl Targets {
    /// The target of node `v`.
    pub(crate) fn get(&self, v: u32) -> Target {
        self.nodes
            .binary_search(&v)
            .map_or(Target::None, |k| self.targets[k])
    }

    /// Boundary nodes and their targets, by node.
    pub(crate) fn iter(&self) -> impl Iterator<Item = (u32, Target)> + '_ {
        self.nodes.iter().copied().zip(self.targets.iter().copied())
    }

    fn set(&mut self, v: u32, t: Target) {
        let k = self
            .nodes
            .binary_search(&v)
            .expect("only boundary nodes have targets");
        self.targets[k] = t;
    }
}

/// Projects every boundary node of `work` (positions = staircase) onto the interface:
/// along its outward normal first, else the nearer of the points along the normal turned
/// by ±45°, each within `radius` of the node.
/// Nodes added on split sides (a refined boundary) are left for [`project_chords`].
///
/// Then every staircase side is kept from folding: where the targets of a side's two ends
/// run against the side (the convex corners of a cell that sticks out by more than half
/// its width project along their diagonals past each other), the ends take other
/// directions of the three (nearest pair first) that leave it and the sides next to it
/// running forward (those that did), or stay unprojected when no pair does.
pub(crate) fn project(work: &Work, iface: &impl Interface, radius: f64) -> Targets {
    let nodes: Vec<u32> = (0..work.staircase_nodes as u32)
        .filter(|&v| work.role[v as usize] == Role::Boundary)
        .collect();
    // Per node: the interface along the normal and along the normal turned by ±45°.
    let candidates: Vec<[Option<DVec2>; 3]> = nodes
        .par_iter()
        .map(|&v| {
            if !has_own_target(work, v) {
                return [None; 3];
            }
            let k = v as usize;
            let p = work.pos[k];
            let normal = outward_normal(&work.pos, work.prev[k], v, work.next[k]);
            [
                0.0,
                std::f64::consts::FRAC_PI_4,
                -std::f64::consts::FRAC_PI_4,
            ]
            .map(|angle| iface.project_along(p, DVec2::from_angle(angle).rotate(normal), radius))
        })
        .collect();
    let first_choice = |c: &[Option<DVec2>; 3], p: DVec2| -> Option<DVec2> {
        c[0].or_else(|| {
            [c[1], c[2]]
                .into_iter()
                .flatten()
                .min_by(|a, b| a.distance(p).total_cmp(&b.distance(p)))
        })
    };
    let mut chosen: Vec<Option<DVec2>> = nodes
        .iter()
        .zip(&candidates)
        .map(|(&v, c)| first_choice(c, work.pos[v as usize]))
        .collect();
    unfold_sides(work, &nodes, &candidates, &mut chosen);
    let targets = nodes
        .iter()
        .zip(&chosen)
        .map(|(&v, t)| match t {
            _ if !has_own_target(work, v) => Target::None,
            Some(p) => Target::Projected(*p),
            None => Target::Unprojected,
        })
        .collect();
    Targets { nodes, targets }
}

/// True for a boundary node that [`project`] projects: not one added on a split side, and
/// with loop neighbours.
fn has_own_target(work: &Work, v: u32) -> bool {
    let k = v as usize;
    work.chord_ends(v).is_none() && work.prev[k] != NONE && work.next[k] != NONE
}

/// The staircase node after `v` along its loop (past the nodes a refinement added on the
/// side), or `None` at an open end.
fn next_staircase_node(work: &Work, v: u32) -> Option<u32> {
    let mut w = work.next[v as usize];
    // A split side has two added nodes; a guard against a malformed loop all the same.
    for _ in 0..4 {
        if w == NONE {
            return None;
        }
        if work.chord_ends(w).is_none() {
            return Some(w);
        }
        w = work.next[w as usize];
    }
    None
}

/// The unfolding of [`project`]: `chosen[k]` is the target of `nodes[k]` (`None`:
/// unprojected), `candidates[k]` its three directions' points.
fn unfold_sides(
    work: &Work,
    nodes: &[u32],
    candidates: &[[Option<DVec2>; 3]],
    chosen: &mut [Option<DVec2>],
) {
    let index = |v: u32| nodes.binary_search(&v).ok();
    // Sides by their first end, in node order (deterministic); each side once.
    let sides: Vec<(usize, usize)> = nodes
        .iter()
        .enumerate()
        .filter_map(|(ka, &a)| {
            if candidates[ka].iter().all(Option::is_none) {
                return None;
            }
            let b = next_staircase_node(work, a)?;
            let kb = index(b)?;
            Some((ka, kb))
        })
        .collect();
    let before: Vec<Option<usize>> = {
        let mut before = vec![None; nodes.len()];
        for &(ka, kb) in &sides {
            before[kb] = Some(ka);
        }
        before
    };
    let after: Vec<Option<usize>> = {
        let mut after = vec![None; nodes.len()];
        for &(ka, kb) in &sides {
            after[ka] = Some(kb);
        }
        after
    };
    let at = |k: usize, t: Option<DVec2>| t.unwrap_or(work.pos[nodes[k] as usize]);
    // A side `ka -> kb` runs forward when its ends' places keep its direction (or meet:
    // ends on one point, at a corner of the interface, are left to the smoothing).
    let forward = |ka: usize, pa: DVec2, kb: usize, pb: DVec2| {
        let side = work.pos[nodes[kb] as usize] - work.pos[nodes[ka] as usize];
        (pb - pa).dot(side) >= 0.0
    };
    for &(ka, kb) in &sides {
        let (pa, pb) = (at(ka, chosen[ka]), at(kb, chosen[kb]));
        if forward(ka, pa, kb, pb) {
            continue;
        }
        // The neighbouring sides' far ends, as they are.
        let left = before[ka].map(|k| (k, at(k, chosen[k])));
        let right = after[kb].map(|k| (k, at(k, chosen[k])));
        let options = |k: usize| {
            let mut o: Vec<Option<DVec2>> =
                candidates[k].iter().copied().flatten().map(Some).collect();
            o.push(None);
            o
        };
        let (sa, sb) = (work.pos[nodes[ka] as usize], work.pos[nodes[kb] as usize]);
        // Fewest unprojected ends first, then the least distance moved.
        let cost = |t: Option<DVec2>, s: DVec2| t.map_or((1, 0.0), |t| (0, t.distance(s)));
        type Pair = [Option<DVec2>; 2];
        let mut best: Option<((u8, f64), Pair)> = None;
        for ta in options(ka) {
            for tb in options(kb) {
                let (qa, qb) = (at(ka, ta), at(kb, tb));
                // A neighbouring side that runs backwards already (two folded sides in a
                // row: a protruding cell whose outer side collapses) does not hold the
                // pair back; one running forward must keep doing so.
                let ok = forward(ka, qa, kb, qb)
                    && left.is_none_or(|(k, p)| forward(k, p, ka, qa) || !forward(k, p, ka, pa))
                    && right.is_none_or(|(k, p)| forward(kb, qb, k, p) || !forward(kb, pb, k, p));
                if !ok {
                    continue;
                }
                let ((ua, da), (ub, db)) = (cost(ta, sa), cost(tb, sb));
                let c = (ua + ub, da + db);
                if best.is_none_or(|b| c.0 < b.0.0 || c.0 == b.0.0 && c.1 < b.0.1) {
                    best = Some((c, [ta, tb]));
                }
            }
        }
        if let Some((_, [ta, tb])) = best {
            chosen[ka] = ta;
            chosen[kb] = tb;
        }
    }
}

/// Projects the nodes added on split sides (a refined boundary), once the other boundary
/// nodes have their targets (before corners are kept, which may take these nodes too):
/// each starts from its place on the chord
/// between where the side's two ends went and is projected along the chord's normal (so
/// the nodes of a side stay in order along it, as the ends do), within `radius` of its own
/// staircase position. One that finds no interface stays on the chord
/// ([`Target::OnChord`]). Corners are kept afterwards and may move an end, and with it the
/// chord its nodes were projected from.
pub(crate) fn project_chords(
    work: &Work,
    targets: &mut Targets,
    iface: &impl Interface,
    radius: f64,
) {
    let at = |v: u32| match targets.get(v) {
        Target::Projected(p) | Target::Corner(p) | Target::OnChord(p) => p,
        _ => work.pos[v as usize],
    };
    let found: Vec<(u32, Target)> = work
        .chords
        .par_iter()
        .map(|&(v, [a, b], t)| {
            let (pa, pb) = (at(a), at(b));
            let start = pa.lerp(pb, t);
            let d = pb - pa;
            let normal = DVec2::new(d.y, -d.x).normalize_or_zero();
            let staircase = work.pos[v as usize];
            let target = iface
                .project_along(start, normal, radius)
                .filter(|p| p.distance(staircase) <= radius)
                .map_or(Target::OnChord(start), Target::Projected);
            (v, target)
        })
        .collect();
    for (v, t) in found {
        targets.set(v, t);
    }
}

/// Puts the corners of the interface on boundary nodes: each corner goes to the boundary
/// node whose projected position is nearest to it, among nodes within `radius` of the
/// corner at their staircase position and `reach` of it at their projected position; each
/// node takes at most one corner, nearest pairs first (ties by corner, then node order).
/// Returns how many corners were kept and the corners near the boundary (with at least one
/// candidate node) left without one.
pub(crate) fn snap_corners(
    work: &Work,
    targets: &mut Targets,
    corners: &[Corner],
    radius: f64,
    reach: f64,
) -> (usize, Vec<Corner>) {
    if corners.is_empty() {
        return (0, Vec::new());
    }
    // Bucket boundary nodes by their projected position.
    let cell = reach.max(1e-300);
    let mut buckets: std::collections::HashMap<(i64, i64), Vec<u32>> =
        std::collections::HashMap::new();
    let key = |p: DVec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    for (v, t) in targets.iter() {
        if let Target::Projected(p) = t {
            buckets.entry(key(p)).or_default().push(v);
        }
    }
    let mut pairs: Vec<(f64, usize, u32)> = Vec::new();
    for (c, corner) in corners.iter().enumerate() {
        let (bi, bj) = key(corner.point);
        for di in -1..=1 {
            for dj in -1..=1 {
                let Some(list) = buckets.get(&(bi + di, bj + dj)) else {
                    continue;
                };
                for &v in list {
                    let Target::Projected(p) = targets.get(v) else {
                        continue;
                    };
                    let d = p.distance(corner.point);
                    if d <= reach && work.pos[v as usize].distance(corner.point) <= radius {
                        pairs.push((d, c, v));
                    }
                }
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut corner_used = vec![false; corners.len()];
    let mut near = vec![false; corners.len()];
    for &(_, c, _) in &pairs {
        near[c] = true;
    }
    let mut kept = 0;
    for (_, c, v) in pairs {
        if corner_used[c] || !matches!(targets.get(v), Target::Projected(_)) {
            continue;
        }
        corner_used[c] = true;
        targets.set(v, Target::Corner(corners[c].point));
        kept += 1;
    }
    let missed = (0..corners.len())
        .filter(|&c| near[c] && !corner_used[c])
        .map(|c| corners[c])
        .collect();
    (kept, missed)
}
