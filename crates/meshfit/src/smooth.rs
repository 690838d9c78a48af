//! Smoothing: Laplacian, then local optimisation of the minimum scaled Jacobian, boundary
//! nodes sliding on the interface. Coloured Gauss–Seidel: nodes of one colour share no
//! element, so each colour is updated in parallel from the same state and the result does
//! not depend on the number of threads.

use std::f64::consts::FRAC_1_SQRT_2;

use glam::DVec2;
use rayon::prelude::*;

use crate::interface::Interface;
use crate::project::{outward_normal, project_along};
use crate::topology::{Csr, NONE, Work};

/// Compass search: at most this many steps per node and call, and a move counts only when
/// it raises the worst scaled Jacobian around the node by this much.
const MAX_STEPS: usize = 12;
/// Nodes per parallel task: below this a colour is updated on one thread (rayon's task
/// overhead dominates small colours).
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

/// Greedy colouring in node order of the nodes `moving` marks: two nodes sharing an
/// element get different colours. The classes, each ascending, stay valid for any subset.
pub(crate) fn colour_classes(
    work: &Work,
    incid: &Csr<(u32, u8)>,
    moving: &[bool],
) -> Vec<Vec<u32>> {
    let n = work.num_nodes();
    let mut colour = vec![u32::MAX; n];
    let mut classes: Vec<Vec<u32>> = Vec::new();
    let mut used: Vec<u32> = Vec::new();
    for v in 0..n {
        if !moving[v] {
            continue;
        }
        used.clear();
        for &(e, _) in incid.get(v as u32) {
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
        colour[v] = c;
        if classes.len() <= c as usize {
            classes.resize(c as usize + 1, Vec::new());
        }
        classes[c as usize].push(v as u32);
    }
    classes
}

pub(crate) struct Smoother<'a, I: Interface> {
    pub work: &'a Work,
    pub incid: &'a Csr<(u32, u8)>,
    pub nbrs: &'a Csr<u32>,
    pub motion: Vec<Motion>,
    pub iface: &'a I,
    /// Boundary nodes stay within this distance of their staircase position.
    pub radius: f64,
    /// How far along the normal a sliding node looks for the interface.
    pub reach: f64,
    /// The moving nodes of each colour.
    classes: Vec<Vec<u32>>,
}

impl<'a, I: Interface> Smoother<'a, I> {
    /// A smoother moving the nodes `motion` lets move, in colours taken from `classes` (a
    /// colouring of a superset of them).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        work: &'a Work,
        incid: &'a Csr<(u32, u8)>,
        nbrs: &'a Csr<u32>,
        motion: Vec<Motion>,
        classes: &[Vec<u32>],
        iface: &'a I,
        radius: f64,
        reach: f64,
    ) -> Smoother<'a, I> {
        let classes = classes
            .iter()
            .map(|c| {
                c.iter()
                    .copied()
                    .filter(|&v| motion[v as usize] != Motion::Fixed)
                    .collect::<Vec<u32>>()
            })
            .filter(|c| !c.is_empty())
            .collect();
        Smoother {
            work,
            incid,
            nbrs,
            motion,
            iface,
            radius,
            reach,
            classes,
        }
    }

    /// The worst scaled Jacobian of the elements around `v` with `v` at `p`.
    fn local_quality(&self, pos: &[DVec2], v: u32, p: DVec2) -> f64 {
        let mut q = f64::INFINITY;
        for &(e, k) in self.incid.get(v) {
            let mut c = self.work.quads[e as usize].map(|u| pos[u as usize]);
            c[k as usize] = p;
            q = q.min(sj(c));
        }
        q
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
        let q = project_along(self.iface, p, n, self.reach)?;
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
        for _ in 0..passes {
            for class in &self.classes {
                let snapshot: &[DVec2] = pos;
                let moves: Vec<(u32, DVec2)> = class
                    .par_iter()
                    .with_min_len(MIN_CHUNK)
                    .filter_map(|&v| {
                        let p = self.laplace_target(snapshot, v)?;
                        if smart {
                            let before = self.quality_at(snapshot, v);
                            let after = self.local_quality(snapshot, v, p);
                            if after < before.min(goal) {
                                return None;
                            }
                        }
                        Some((v, p))
                    })
                    .collect();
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
                for &(f, _) in self.incid.get(v) {
                    set.extend_from_slice(&self.work.quads[f as usize]);
                }
            }
        }
        set.sort_unstable();
        set.dedup();
        set.retain(|&v| self.motion[v as usize] == Motion::Free);
        for _ in 0..3 {
            for class in &self.classes {
                let snapshot: &[DVec2] = pos;
                let moves: Vec<(u32, DVec2)> = class
                    .iter()
                    .filter(|v| set.binary_search(v).is_ok())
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
    /// the step halving when none helps. (Gradient steps on the minimum were tried: they
    /// stall at its kinks and leave more nodes to relax.)
    fn optimise_node(&self, pos: &[DVec2], v: u32) -> Option<DVec2> {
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
        let home = self.work.safe[v as usize];
        let limit = FREE_LIMIT * self.radius;
        let mut best_p = start;
        let mut best_q = self.local_quality(pos, v, start);
        let mut step = 0.2 * scale;
        let dirs: &[DVec2] = &[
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
        for _ in 0..MAX_STEPS {
            let mut improved = false;
            {
                let candidates: Vec<DVec2> = match motion {
                    Motion::Free => dirs.iter().map(|&d| best_p + step * d).collect(),
                    Motion::Slide => {
                        let (prev, next) = (self.work.prev[v as usize], self.work.next[v as usize]);
                        let t = (pos[next as usize] - pos[prev as usize]).normalize_or_zero();
                        [best_p + step * t, best_p - step * t]
                            .into_iter()
                            .filter_map(|x| self.onto_interface(pos, v, x))
                            .collect()
                    }
                    Motion::Fixed => Vec::new(),
                };
                for c in candidates {
                    if !ok(c) {
                        continue;
                    }
                    let q = self.local_quality(pos, v, c);
                    if q > best_q + 1e-12 {
                        best_q = q;
                        best_p = c;
                        improved = true;
                    }
                }
            }
            if improved {
                moved = true;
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

    /// [`Smoother::optimise`] starting from the nodes `start` only (all when `None`).
    pub(crate) fn optimise_from(
        &self,
        pos: &mut [DVec2],
        passes: usize,
        goal: f64,
        start: Option<&[u32]>,
    ) -> usize {
        let n = pos.len();
        let mut active = match start {
            None => vec![true; n],
            Some(list) => {
                let mut a = vec![false; n];
                for &v in list {
                    a[v as usize] = true;
                }
                a
            }
        };
        let mut done = 0;
        for _ in 0..passes {
            done += 1;
            let mut moved: Vec<u32> = Vec::new();
            for class in &self.classes {
                let snapshot: &[DVec2] = pos;
                let moves: Vec<(u32, DVec2)> = class
                    .par_iter()
                    .with_min_len(MIN_CHUNK)
                    .filter(|&&v| active[v as usize] && self.quality_at(snapshot, v) < goal)
                    .filter_map(|&v| self.optimise_node(snapshot, v).map(|p| (v, p)))
                    .collect();
                for (v, p) in moves {
                    pos[v as usize] = p;
                    moved.push(v);
                }
            }
            if moved.is_empty() {
                break;
            }
            active.iter_mut().for_each(|a| *a = false);
            for &v in &moved {
                for &(e, _) in self.incid.get(v) {
                    for &u in &self.work.quads[e as usize] {
                        active[u as usize] = true;
                    }
                }
            }
        }
        done
    }
}
