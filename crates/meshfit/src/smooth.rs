//! Smoothing: Laplacian, then local optimisation of the minimum scaled Jacobian, boundary
//! nodes sliding on the interface. Coloured Gauss–Seidel: nodes of one colour share no
//! element, so each colour is updated in parallel from the same state and the result does
//! not depend on the number of threads.

use std::f64::consts::FRAC_1_SQRT_2;

use glam::DVec2;
use rayon::prelude::*;

use crate::interface::Interface;
use crate::project::outward_normal;
use crate::topology::{Csr, Incidences, NONE, Work};

/// Compass search: at most this many steps per node and call, and a move counts only when
/// it raises the worst scaled Jacobian around the node by this much.
const MAX_STEPS: usize = 12;
/// Nodes per parallel task: below this a colour is updated on the calling thread without
/// entering rayon at all (its task overhead dominates small colours).
const MIN_CHUNK: usize = 256;
const MIN_GAIN: f64 = 1e-3;
/// The search stops when its step falls below this fraction of the node's mean edge.
const MIN_STEP: f64 = 1e-3;

/// Free nodes stay within this many cell diagonals of their staircase position.
pub(crate) const FREE_LIMIT: f64 = 1.5;

/// How a node may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Motion {
    /// Stays.
    Fixed,
    /// Anywhere (interior nodes and pillow copies near the boundary).
    Free,
    /// Along the interface (boundary nodes on it).
    Slide,
}

/// The scaled Jacobian of a quad (`quadout::scaled_jacobian`), inlined for the hot loop.
#[inline]
pub(crate) fn sj(p: [DVec2; 4]) -> f64 {
    let mut min = f64::INFINITY;
    for k in 0..4 {
        let e1 = p[(k + 1) & 3] - p[k];
        let e2 = p[(k + 3) & 3] - p[k];
        let norm = (e1.length_squared() * e2.length_squared()).sqrt();
        let j = if norm > 0.0 {
            e1.perp_dot(e2) / norm
        } else {
            0.0
        };
        min = min.min(j);
    }
    min
}

/// Greedy colouring in node order of the nodes `moving` (ascending): two nodes sharing an
/// element get different colours. Returns the classes, each ascending (valid for any
/// subset), and every node's colour (`u32::MAX` for the others).
pub(crate) fn colour_classes(
    work: &Work,
    incid: &Incidences,
    moving: &[u32],
) -> (Vec<Vec<u32>>, Vec<u32>) {
    let n = work.num_nodes();
    let mut colour = vec![u32::MAX; n];
    let mut classes: Vec<Vec<u32>> = Vec::new();
    let mut used: Vec<u32> = Vec::new();
    for &v in moving {
        used.clear();
        for (e, _) in incid.get(v) {
            for &u in &work.quads[e as usize] {
                let c = colour[u as usize];
                if c != u32::MAX {
                    used.push(c);
                }
            }
        }
        let mut c = 0u32;
        while used.contains(&c) {
            c += 1;
        }
        colour[v as usize] = c;
        if classes.len() <= c as usize {
            classes.resize(c as usize + 1, Vec::new());
        }
        classes[c as usize].push(v);
    }
    (classes, colour)
}

/// `f` of every node of `nodes`, in order, on the calling thread when there are few of them,
/// else in parallel; `None`s dropped.
fn map_nodes<T: Send>(nodes: &[u32], f: impl Fn(u32) -> Option<T> + Sync) -> Vec<T> {
    if nodes.len() < MIN_CHUNK {
        nodes.iter().filter_map(|&v| f(v)).collect()
    } else {
        nodes
            .par_iter()
            .with_min_len(MIN_CHUNK)
            .filter_map(|&v| f(v))
            .collect()
    }
}

/// The other corners of an element around a node being moved, for the quality of the
/// element with the node anywhere: the corners after (`a`) and before (`b`) it and the
/// opposite one (`c`), the edges at `a` and `b` that do not move with the node and their
/// squared lengths, and the scaled Jacobian of the opposite corner (which does not move).
#[derive(Clone, Copy)]
struct Fan {
    a: DVec2,
    b: DVec2,
    ca: DVec2,
    ca_sq: f64,
    cb: DVec2,
    cb_sq: f64,
    at_c: f64,
}

impl Fan {
    fn new(p: [DVec2; 4], k: usize) -> Fan {
        let (a, c, b) = (p[(k + 1) & 3], p[(k + 2) & 3], p[(k + 3) & 3]);
        let (ca, cb) = (c - a, c - b);
        Fan {
            a,
            b,
            ca,
            ca_sq: ca.length_squared(),
            cb,
            cb_sq: cb.length_squared(),
            at_c: corner_sj(b - c, a - c),
        }
    }

    /// The element's scaled Jacobian with the node at `p`: [`sj`] of the element, the same
    /// operations on the same numbers (so the same value to the bit).
    #[inline]
    fn quality(&self, p: DVec2) -> f64 {
        let pa = p - self.a;
        let pb = p - self.b;
        let (pa_sq, pb_sq) = (pa.length_squared(), pb.length_squared());
        // Corner at the node: edges a − p = −pa and b − p = −pb (negation is exact).
        let at_p = corner_sj_sq(pa.perp_dot(pb), pa_sq, pb_sq);
        // Corner at a: edges c − a and p − a; corner at b: p − b and c − b.
        let at_a = corner_sj_sq(self.ca.perp_dot(pa), self.ca_sq, pa_sq);
        let at_b = corner_sj_sq(pb.perp_dot(self.cb), pb_sq, self.cb_sq);
        // In corner order k, k + 1, k + 2, k + 3 as `sj` takes its minimum.
        at_p.min(at_a).min(self.at_c).min(at_b)
    }
}

#[inline]
fn corner_sj(e1: DVec2, e2: DVec2) -> f64 {
    corner_sj_sq(e1.perp_dot(e2), e1.length_squared(), e2.length_squared())
}

#[inline]
fn corner_sj_sq(cross: f64, l1_sq: f64, l2_sq: f64) -> f64 {
    let norm = (l1_sq * l2_sq).sqrt();
    if norm > 0.0 { cross / norm } else { 0.0 }
}

/// Where a compass search starts, its length scale (the first step is a fifth of it, the
/// last at least [`MIN_STEP`] of it) and the quality at which it stops.
#[derive(Clone, Copy)]
struct Search {
    start: DVec2,
    scale: f64,
    goal: f64,
}

/// Fans of a node held on the stack up to this valence.
const FANS: usize = 12;

pub(crate) struct Smoother<'a, I: Interface> {
    pub work: &'a Work,
    pub incid: &'a Incidences,
    pub nbrs: &'a Csr<u32>,
    pub motion: &'a [Motion],
    pub iface: &'a I,
    /// Boundary nodes stay within this distance of their staircase position.
    pub radius: f64,
    /// How far along the normal a sliding node looks for the interface.
    pub reach: f64,
    /// A colouring of a superset of the moving nodes ([`colour_classes`]).
    classes: &'a [Vec<u32>],
    colour: &'a [u32],
}

impl<'a, I: Interface> Smoother<'a, I> {
    /// A smoother moving the nodes `motion` lets move, in colours taken from `classes` and
    /// `colour` (a colouring of a superset of them).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        work: &'a Work,
        incid: &'a Incidences,
        nbrs: &'a Csr<u32>,
        motion: &'a [Motion],
        (classes, colour): (&'a [Vec<u32>], &'a [u32]),
        iface: &'a I,
        radius: f64,
        reach: f64,
    ) -> Smoother<'a, I> {
        Smoother {
            work,
            incid,
            nbrs,
            motion,
            iface,
            radius,
            reach,
            classes,
            colour,
        }
    }

    fn moves(&self, v: u32) -> bool {
        self.motion[v as usize] != Motion::Fixed
    }

    /// The moving nodes of `nodes` (ascending) by colour, each list ascending, in colour
    /// order: the order the classes visit them.
    fn by_colour(&self, nodes: &[u32]) -> Vec<Vec<u32>> {
        debug_assert!(nodes.windows(2).all(|w| w[0] < w[1]), "nodes not ascending");
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); self.classes.len()];
        for &v in nodes {
            if self.moves(v) {
                let c = self.colour[v as usize];
                debug_assert!(c != u32::MAX, "a moving node without a colour");
                lists[c as usize].push(v);
            }
        }
        lists
    }

    /// The worst scaled Jacobian of the elements around `v` with `v` at `p`.
    fn local_quality(&self, pos: &[DVec2], v: u32, p: DVec2) -> f64 {
        let mut q = f64::INFINITY;
        for (e, k) in self.incid.get(v) {
            let mut c = self.work.quads[e as usize].map(|u| pos[u as usize]);
            c[k as usize] = p;
            q = q.min(sj(c));
        }
        q
    }

    /// True when an element around `v` with `v` at `p` has a scaled Jacobian below `t`
    /// (their worst is below `t`, found without evaluating them all).
    fn below(&self, pos: &[DVec2], v: u32, p: DVec2, t: f64) -> bool {
        self.incid.get(v).any(|(e, k)| {
            let mut c = self.work.quads[e as usize].map(|u| pos[u as usize]);
            c[k as usize] = p;
            sj(c) < t
        })
    }

    /// The worst scaled Jacobian of the elements around `v` as they are.
    pub(crate) fn quality_at(&self, pos: &[DVec2], v: u32) -> f64 {
        self.local_quality(pos, v, pos[v as usize])
    }

    /// `p` moved onto the interface (a sliding node), or `None` when it leaves the radius or
    /// no interface is near.
    fn onto_interface(&self, pos: &[DVec2], v: u32, p: DVec2) -> Option<DVec2> {
        let (prev, next) = (self.work.prev[v as usize], self.work.next[v as usize]);
        if prev == NONE || next == NONE {
            return None;
        }
        let n = outward_normal(&[pos[prev as usize], p, pos[next as usize]], 0, 1, 2);
        let q = self.iface.project_along(p, n, self.reach)?;
        (q.distance(self.work.safe[v as usize]) <= self.radius).then_some(q)
    }

    fn laplace_target(&self, pos: &[DVec2], v: u32) -> Option<DVec2> {
        match self.motion[v as usize] {
            Motion::Fixed => None,
            Motion::Free => {
                let nb = self.nbrs.get(v);
                if nb.is_empty() {
                    return None;
                }
                let sum: DVec2 = nb.iter().map(|&u| pos[u as usize]).sum();
                let p = sum / nb.len() as f64;
                (p.distance(self.work.safe[v as usize]) <= FREE_LIMIT * self.radius).then_some(p)
            }
            Motion::Slide => {
                let (prev, next) = (self.work.prev[v as usize], self.work.next[v as usize]);
                let p = pos[v as usize];
                let mid = 0.5 * (pos[prev as usize] + pos[next as usize]);
                let t = (pos[next as usize] - pos[prev as usize]).normalize_or_zero();
                // Move along the tangent only, then back onto the interface.
                let x = p + t * t.dot(mid - p);
                self.onto_interface(pos, v, x)
            }
        }
    }

    /// Plain Laplacian passes (boundary nodes along the interface), each over every colour.
    /// With `smart`, a move is taken only when it does not lower the worst scaled Jacobian
    /// around the node below the smaller of its current value and `goal`.
    pub(crate) fn laplacian(&self, pos: &mut [DVec2], passes: usize, smart: bool, goal: f64) {
        let classes: Vec<Vec<u32>> = self
            .classes
            .iter()
            .map(|c| c.iter().copied().filter(|&v| self.moves(v)).collect())
            .collect();
        for _ in 0..passes {
            for class in &classes {
                let snapshot: &[DVec2] = pos;
                let moves = map_nodes(class, |v| {
                    let p = self.laplace_target(snapshot, v)?;
                    // Refused when below `t = min(before, goal)`: never when nothing is below
                    // `goal` (t <= goal), so the quality before is needed only otherwise.
                    if smart && self.below(snapshot, v, p, goal) {
                        let t = self.quality_at(snapshot, v).min(goal);
                        if t == goal || self.below(snapshot, v, p, t) {
                            return None;
                        }
                    }
                    Some((v, p))
                });
                for (v, p) in moves {
                    pos[v as usize] = p;
                }
            }
        }
    }

    /// Three plain Laplacian passes over the free nodes of the elements `bad` and of the
    /// elements around them: a tangle left by the optimisation is often undone by averaging.
    pub(crate) fn laplacian_untangle(&self, pos: &mut [DVec2], bad: &[u32]) {
        let mut set: Vec<u32> = Vec::new();
        for &e in bad {
            for &v in &self.work.quads[e as usize] {
                for (f, _) in self.incid.get(v) {
                    set.extend_from_slice(&self.work.quads[f as usize]);
                }
            }
        }
        set.sort_unstable();
        set.dedup();
        set.retain(|&v| self.motion[v as usize] == Motion::Free);
        let lists = self.by_colour(&set);
        for _ in 0..3 {
            for list in &lists {
                let snapshot: &[DVec2] = pos;
                let moves: Vec<(u32, DVec2)> = list
                    .iter()
                    .filter_map(|&v| self.laplace_target(snapshot, v).map(|p| (v, p)))
                    .collect();
                for (v, p) in moves {
                    pos[v as usize] = p;
                }
            }
        }
    }

    /// A compass search from `pos[v]` raising the worst scaled Jacobian around `v`: the best
    /// of eight directions (two along the interface for a sliding node) at the current step,
    /// the step halving when none helps, until a step brings the worst to `goal` (the
    /// passes optimise only nodes below it; going on costs steps and gains little: stopping
    /// took Chesapeake's optimisation at 1024² from 0.51 s to 0.42 s, with 27 fewer nodes
    /// relaxed). (Gradient steps on the minimum were tried: they stall at its kinks and
    /// leave more nodes to relax.)
    ///
    /// A candidate is taken when it beats the best so far by 1e-12; the elements around the
    /// node are evaluated from the [`Fan`]s of the node, the limiting element first, and a
    /// candidate is dropped as soon as one element is no better than that (the same
    /// decisions as evaluating them all).
    fn optimise_node(&self, pos: &[DVec2], v: u32, goal: f64) -> Option<DVec2> {
        let motion = self.motion[v as usize];
        if motion == Motion::Fixed {
            return None;
        }
        let start = pos[v as usize];
        let nb = self.nbrs.get(v);
        if nb.is_empty() {
            return None;
        }
        let mean = nb
            .iter()
            .map(|&u| pos[u as usize].distance(start))
            .sum::<f64>()
            / nb.len() as f64;
        let scale = mean.min(self.radius);
        if scale.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let search = Search { start, scale, goal };
        let incid = self.incid.get(v);
        if incid.len() > FANS {
            return self
                .optimise_node_with(pos, v, motion, search, |c, _| self.local_quality(pos, v, c));
        }
        let mut fans = [Fan::new([DVec2::ZERO; 4], 0); FANS];
        let count = incid.len();
        for (slot, (e, k)) in fans.iter_mut().zip(incid) {
            *slot = Fan::new(
                self.work.quads[e as usize].map(|u| pos[u as usize]),
                k as usize,
            );
        }
        let fans = &mut fans[..count];
        // The limiting element first: most candidates fail there.
        if let Some(worst) =
            (0..count).min_by(|&i, &j| fans[i].quality(start).total_cmp(&fans[j].quality(start)))
        {
            fans.swap(0, worst);
        }
        let fans = &*fans;
        self.optimise_node_with(pos, v, motion, search, |c, cut| {
            let mut q = f64::INFINITY;
            for f in fans {
                q = q.min(f.quality(c));
                if q <= cut {
                    break;
                }
            }
            q
        })
    }

    /// The compass search of [`Smoother::optimise_node`] with `quality(c, cut)`: the worst
    /// scaled Jacobian around the node at `c`, or any value at most `cut` when that is.
    fn optimise_node_with(
        &self,
        pos: &[DVec2],
        v: u32,
        motion: Motion,
        Search { start, scale, goal }: Search,
        quality: impl Fn(DVec2, f64) -> f64,
    ) -> Option<DVec2> {
        let home = self.work.safe[v as usize];
        let limit = FREE_LIMIT * self.radius;
        let mut best_p = start;
        let mut best_q = quality(start, f64::NEG_INFINITY);
        let mut step = 0.2 * scale;
        const DIRS: [DVec2; 8] = [
            DVec2::new(1.0, 0.0),
            DVec2::new(-1.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, -1.0),
            DVec2::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2),
            DVec2::new(-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
            DVec2::new(FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
            DVec2::new(-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
        ];
        let mut moved = false;
        let start_q = best_q;
        let ok = |c: DVec2| c.distance(home) <= limit;
        let try_candidate = |c: DVec2, best_p: &mut DVec2, best_q: &mut f64| -> bool {
            if !ok(c) {
                return false;
            }
            let cut = *best_q + 1e-12;
            let q = quality(c, cut);
            if q > cut {
                *best_q = q;
                *best_p = c;
                true
            } else {
                false
            }
        };
        for _ in 0..MAX_STEPS {
            let mut improved = false;
            match motion {
                Motion::Free => {
                    let from = best_p;
                    for d in DIRS {
                        improved |= try_candidate(from + step * d, &mut best_p, &mut best_q);
                    }
                }
                Motion::Slide => {
                    let (prev, next) = (self.work.prev[v as usize], self.work.next[v as usize]);
                    let t = (pos[next as usize] - pos[prev as usize]).normalize_or_zero();
                    let from = best_p;
                    for x in [from + step * t, from - step * t] {
                        if let Some(c) = self.onto_interface(pos, v, x) {
                            improved |= try_candidate(c, &mut best_p, &mut best_q);
                        }
                    }
                }
                Motion::Fixed => {}
            }
            if improved {
                moved = true;
                if best_q >= goal {
                    break;
                }
            } else {
                step *= 0.5;
                if step < MIN_STEP * scale {
                    break;
                }
            }
        }
        (moved && best_q > start_q + MIN_GAIN).then_some(best_p)
    }

    /// Optimisation passes over the nodes around elements whose scaled Jacobian is below
    /// `goal`, until none is, a pass moves nothing, or `passes` are done. After the first
    /// pass only nodes sharing an element with a node that moved are tried again (the
    /// search is deterministic, so an unchanged neighbourhood gives no move). Returns the
    /// number of passes made.
    pub(crate) fn optimise(&self, pos: &mut [DVec2], passes: usize, goal: f64) -> usize {
        self.optimise_from(pos, passes, goal, None)
    }

    /// [`Smoother::optimise`] starting from the nodes `start` only (ascending; all when
    /// `None`). Each pass visits its nodes colour by colour, so its cost is that of the
    /// nodes tried, not of the mesh.
    pub(crate) fn optimise_from(
        &self,
        pos: &mut [DVec2],
        passes: usize,
        goal: f64,
        start: Option<&[u32]>,
    ) -> usize {
        let mut lists: Vec<Vec<u32>> = match start {
            None => self
                .classes
                .iter()
                .map(|c| c.iter().copied().filter(|&v| self.moves(v)).collect())
                .collect(),
            Some(list) => self.by_colour(list),
        };
        let mut done = 0;
        let mut moved: Vec<u32> = Vec::new();
        let mut next: Vec<u32> = Vec::new();
        for _ in 0..passes {
            done += 1;
            moved.clear();
            for list in &lists {
                let snapshot: &[DVec2] = pos;
                let moves = map_nodes(list, |v| {
                    if !self.below(snapshot, v, snapshot[v as usize], goal) {
                        return None;
                    }
                    self.optimise_node(snapshot, v, goal).map(|p| (v, p))
                });
                for (v, p) in moves {
                    pos[v as usize] = p;
                    moved.push(v);
                }
            }
            if moved.is_empty() {
                break;
            }
            next.clear();
            for &v in &moved {
                for (e, _) in self.incid.get(v) {
                    next.extend_from_slice(&self.work.quads[e as usize]);
                }
            }
            next.sort_unstable();
            next.dedup();
            lists = self.by_colour(&next);
        }
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The fans give the scaled Jacobian of the element exactly (the same operations on the
    // same numbers), for the node at any corner and anywhere (convex, reflex, folded and
    // degenerate shapes).
    #[test]
    fn fan_quality_is_the_scaled_jacobian_to_the_bit() {
        let mut uniform = crate::topology::tests::uniform(0x2545_f491_4f6c_dd1du64);
        let mut next = || uniform() * 4.0 - 2.0;
        for case in 0..20_000 {
            let mut p = [
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                DVec2::new(1.0, 1.0),
                DVec2::new(0.0, 1.0),
            ];
            for c in &mut p {
                *c += 0.4 * DVec2::new(next(), next());
            }
            if case % 50 == 0 {
                p[2] = p[1];
            }
            let k = case % 4;
            let at = DVec2::new(next(), next());
            let fan = Fan::new(p, k);
            let mut moved = p;
            moved[k] = at;
            // Equal as numbers (a minimum of zeros may keep either sign).
            assert_eq!(fan.quality(at), sj(moved), "{p:?} corner {k} at {at}");
            assert_eq!(fan.quality(p[k]), sj(p));
        }
    }
}
