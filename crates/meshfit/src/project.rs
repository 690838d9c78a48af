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
/// along its outward normal first, then along the normal turned by ±45°, each within
/// `radius` of the node. The nearest point found wins.
/// Nodes added on split sides (a refined boundary) are left for [`project_chords`].
pub(crate) fn project(work: &Work, iface: &impl Interface, radius: f64) -> Targets {
    let nodes: Vec<u32> = (0..work.staircase_nodes as u32)
        .filter(|&v| work.role[v as usize] == Role::Boundary)
        .collect();
    let targets: Vec<Target> = nodes
        .par_iter()
        .map(|&v| {
            if work.chord_ends(v).is_some() {
                return Target::None;
            }
            let v = v as usize;
            let (prev, next) = (work.prev[v], work.next[v]);
            if prev == NONE || next == NONE {
                return Target::None;
            }
            let p = work.pos[v];
            let normal = outward_normal(&work.pos, prev, v as u32, next);
            if let Some(t) = iface.project_along(p, normal, radius) {
                return Target::Projected(t);
            }
            let mut best: Option<DVec2> = None;
            for angle in [std::f64::consts::FRAC_PI_4, -std::f64::consts::FRAC_PI_4] {
                let d = DVec2::from_angle(angle).rotate(normal);
                if let Some(t) = iface.project_along(p, d, radius)
                    && best.is_none_or(|b| t.distance(p) < b.distance(p))
                {
                    best = Some(t);
                }
            }
            best.map_or(Target::Unprojected, Target::Projected)
        })
        .collect();
    Targets { nodes, targets }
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
