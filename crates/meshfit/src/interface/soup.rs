//! The level set `w = ½` of the generalized winding number of a segment soup.

use std::f64::consts::TAU;

use glam::DVec2;
use vfgrid::Grid;
use winding::{ChordIntegrator, Segment, Soup};

use super::{Corner, Crossing, Interface, scan_crossings};
use crate::index::SegmentIndex;

/// Exact orientation of `p` against the line `a → b`: positive left, negative right, zero
/// on the line (Shewchuk's adaptive predicate).
pub(crate) fn orient(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: p.x, y: p.y },
    )
}

/// Margin around the grid that the index and the reference rows cover, in cell diagonals
/// (rounded up to whole cells on each axis): paths from the grid out to two diagonals (the
/// Hausdorff reach) stay inside, on the exact path.
const MARGIN_DIAGONALS: f64 = 4.0;

/// The interface `w = ½` of a soup's generalized winding number `w`, prepared for the cells
/// of a grid: level `w − ½`, positive inside.
///
/// # Method
/// `w(p) = N(p) + A(p)/2π`, with `N` the integer winding number of the closed loops
/// *soup + reversed chords* and `A` the angle the chords subtend (the identity of the
/// `winding` crate). `N` is taken from a table of the loops' crossings of horizontal
/// reference lines through the cell centres (exact half-open counting, as in
/// `Soup::winding_numbers_on_row`) and carried from the reference line to `p` by the signed
/// crossings of the vertical path between them, each decided by orient2d; `A` is evaluated
/// at `p` (`ChordIntegrator::angle_sum`). A soup without open ends has `A = 0` and an exact
/// integer `w` off the curve.
///
/// Along a path `a → b` the crossings of loop segments split the path into pieces. On a
/// soup segment `w` jumps by ±1 (the multiplicity, for duplicated edges); on a chord the
/// jump of `N` cancels the jump of `A`. A sign change of `w − ½` *at a jump* is the exact
/// intersection of the path with that soup segment (computed on the segment, so the point
/// lies on it to rounding); a sign change *inside a piece* (only where chords make `w`
/// vary continuously) is bracketed by steps within which the level provably keeps its sign
/// (a Lipschitz bound from the distances to the open ends; steps never shorter than 1/64 of
/// a cell) and refined by Illinois: two sign changes closer than 1/64 of a cell (only right
/// at an open end) can be missed. On a
/// chord `w` is continuous, and a sign change across it is a crossing at the chord (the
/// level set of a straight gap is its chord).
///
/// # Tolerance
/// A crossing on a soup segment is within a few ulps of the segment (relative to the soup's
/// extent from its box centre); a smooth root is within `1e-13 (hx + hy)` of the level set
/// along the path. Paths are perturbed by `1e-10 (hx + hy)` when they pass exactly through
/// a soup vertex; the point found still lies on the segment it crosses.
///
/// # Robustness
/// The on-curve value is the mean of the one-sided limits (½ on an edge of a clean ring, as
/// `winding` defines it), so a point exactly on the interface is a crossing at `t = 0`.
/// Paths that leave the grid box grown by 4 cell diagonals, or stay degenerate under three
/// perturbations, fall back to sampling the level at 64 points along the path with
/// bisection: correct for sign changes the samples see, and slow (each evaluation scans
/// the soup). An empty soup has no interface (level −½ everywhere).
pub struct SoupInterface<'s> {
    soup: &'s Soup,
    origin: DVec2,
    loops: Vec<Segment>,
    soup_segments: usize,
    chords: Option<ChordIntegrator<'s>>,
    chord_bound: Option<ChordBound>,
    index: SegmentIndex,
    rows: Rows,
    cell: DVec2,
    region: (DVec2, DVec2),
    corners: Vec<Corner>,
}

/// Why a walk could not decide: the path or its start meets the curve exactly.
struct Degenerate;

impl<'s> SoupInterface<'s> {
    /// Prepares the interface of `soup` for the cells of `grid`: a bucket index of the
    /// soup's segments and chords over the grid box grown by four cell diagonals, the
    /// reference crossing table, a table bounding the chord term, and the corners at the
    /// scale of one cell.
    ///
    /// Costs one pass over the segments per reference row they span plus sorting each
    /// row's crossings; memory is linear in the grid's cells and the crossings.
    pub fn new(soup: &'s Soup, grid: &Grid) -> SoupInterface<'s> {
        let origin = soup.origin();
        let cell = grid.cell_size();
        let margin = (MARGIN_DIAGONALS * cell.length() / cell).ceil();
        let lo = grid.origin() - origin - margin * cell;
        let nx = grid.nx() + 2 * margin.x as usize;
        let ny = grid.ny() + 2 * margin.y as usize;
        let hi = lo + cell * DVec2::new(nx as f64, ny as f64);
        let mut loops: Vec<Segment> = soup.local_segments().to_vec();
        let soup_segments = loops.len();
        loops.extend(soup.local_chords().iter().map(|c| c.reversed()));
        // Buckets of at most 4M cells: coarser than a cell on very large grids.
        let factor = ((nx * ny) as f64 / 4.0e6).sqrt().ceil().max(1.0);
        let (bx, by) = (
            (nx as f64 / factor).ceil() as usize,
            (ny as f64 / factor).ceil() as usize,
        );
        let bcell = DVec2::new((hi.x - lo.x) / bx as f64, (hi.y - lo.y) / by as f64);
        let index = SegmentIndex::new(loops.iter().map(|s| (s.p0, s.p1)), lo, bcell, bx, by);
        let rows = Rows::new(&loops, lo.y, cell.y, ny);
        let chords = (!soup.local_chords().is_empty()).then(|| ChordIntegrator::new(soup, cell));
        let chord_bound = chords
            .is_some()
            .then(|| ChordBound::new(soup.local_chords(), lo, hi, cell));
        let mut iface = SoupInterface {
            soup,
            origin,
            loops,
            soup_segments,
            chords,
            chord_bound,
            index,
            rows,
            cell,
            region: (lo, hi),
            corners: Vec::new(),
        };
        iface.corners = iface.find_corners(((cell.x * cell.x + cell.y * cell.y) / 2.0).sqrt());
        iface
    }

    /// The soup.
    pub fn soup(&self) -> &Soup {
        self.soup
    }

    fn chord_angle(&self, p: DVec2) -> f64 {
        self.chords.as_ref().map_or(0.0, |c| c.angle_sum(p))
    }

    fn inside_region(&self, p: DVec2) -> bool {
        let (lo, hi) = self.region;
        p.x > lo.x && p.y > lo.y && p.x < hi.x && p.y < hi.y
    }

    /// `(N, A)` at a local point: the loops' integer winding number and the chord angle, or
    /// `None` when the point or its path to the reference row meets the curve exactly.
    fn state(&self, p: DVec2) -> Option<(i64, f64)> {
        Some((self.winding_n(p)?, self.chord_angle(p)))
    }

    /// `N` alone (see [`SoupInterface::state`]).
    fn winding_n(&self, p: DVec2) -> Option<i64> {
        if !self.inside_region(p) {
            return None;
        }
        let r = self.rows.nearest(p.y);
        let q = DVec2::new(p.x, self.rows.y(r));
        let n_q = self.rows.count_right_of(r, q.x, &self.loops)?;
        let d = self.signed_crossings(q, p)?;
        Some(n_q as i64 + d)
    }

    /// True when the chord term cannot bring the level to zero anywhere in the local box
    /// `[lo, hi]`: `|A| / 2π < 0.45` there ([`ChordBound`]), so the level has the sign of
    /// `N − ½` and is at least 0.05 away from zero.
    fn chords_far(&self, lo: DVec2, hi: DVec2) -> bool {
        self.chord_bound.as_ref().is_none_or(|b| b.far(lo, hi))
    }

    /// Signed crossings of the loops by the path `q → p` (+1 entering a loop's left side),
    /// `None` when the path touches a loop segment other than by a proper crossing.
    fn signed_crossings(&self, q: DVec2, p: DVec2) -> Option<i64> {
        if q == p {
            return Some(0);
        }
        SCRATCH.with_borrow_mut(|near| {
            self.index.query(q.min(p), q.max(p), near);
            let mut sum = 0i64;
            for &k in near.iter() {
                let s = &self.loops[k as usize];
                match classify(s, q, p) {
                    Hit::None => {}
                    Hit::Proper { sign, .. } => sum += sign as i64,
                    Hit::Degenerate => return None,
                }
            }
            Some(sum)
        })
    }

    /// `w − ½` at a local point, with the perturbed and global fallbacks.
    fn level_local(&self, p: DVec2) -> f64 {
        if let Some((n, a)) = self.state(p) {
            return n as f64 + a / TAU - 0.5;
        }
        let eps = 1e-10 * (self.cell.x + self.cell.y);
        for u in PERTURB {
            if let (Some((n1, a1)), Some((n2, a2))) =
                (self.state(p + eps * u), self.state(p - eps * u))
            {
                return 0.5 * ((n1 + n2) as f64 + (a1 + a2) / TAU) - 0.5;
            }
        }
        self.soup.winding_number(p + self.origin) - 0.5
    }

    /// A number with the sign of the level at a local point (and zero exactly where it is):
    /// `N − ½` where the chord term cannot change the sign, else the level.
    fn level_sign_local(&self, p: DVec2) -> f64 {
        if self.chords_far(p, p)
            && let Some(n) = self.winding_n(p)
        {
            return n as f64 - 0.5;
        }
        self.level_local(p)
    }

    /// The exact walk along the local path `a → b`.
    /// The walk, with `N` at `a` (and the chord angle there, if evaluated) when the caller
    /// has it: the same walk without computing them again.
    fn walk(
        &self,
        a: DVec2,
        b: DVec2,
        first_only: bool,
        out: &mut Vec<Crossing>,
        known: Option<(i64, Option<f64>)>,
    ) -> Result<(), Degenerate> {
        out.clear();
        // Far from every open end the chord term cannot reach ½: the level is `N − ½` up to
        // a term that never changes its sign, so the walk is exact with `N` alone (no roots
        // inside a piece, no chord angles evaluated).
        let smooth = self.chords.is_some() && !self.chords_far(a.min(b), a.max(b));
        let state = match known {
            Some((n, angle)) if smooth => Some((n, angle.unwrap_or_else(|| self.chord_angle(a)))),
            Some((n, _)) => Some((n, 0.0)),
            None if smooth => self.state(a),
            None => self.winding_n(a).map(|n| (n, 0.0)),
        };
        let Some((mut n, a_angle)) = state else {
            if self.level_local(a) == 0.0 {
                out.push(Crossing {
                    point: a + self.origin,
                    t: 0.0,
                    piece: self.segment_through(a),
                });
                if first_only {
                    return Ok(());
                }
            }
            return Err(Degenerate);
        };
        let mut events: Vec<(f64, i32, u32, f64)> = Vec::new();
        SCRATCH.with_borrow_mut(|near| {
            self.index.query(a.min(b), a.max(b), near);
            for &k in near.iter() {
                let s = &self.loops[k as usize];
                match classify(s, a, b) {
                    Hit::None => {}
                    Hit::Proper { sign, t, u } => events.push((t, sign, k, u)),
                    Hit::Degenerate => return Err(Degenerate),
                }
            }
            Ok(())
        })?;
        events.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.cmp(&y.2)));
        let at = |t: f64| a + t * (b - a);
        let g_a = n as f64 + a_angle / TAU - 0.5;
        if g_a == 0.0 {
            out.push(Crossing {
                point: a + self.origin,
                t: 0.0,
                piece: None,
            });
            if first_only {
                return Ok(());
            }
        }
        let tol = 1e-13 * (self.cell.x + self.cell.y) / (b - a).length().max(f64::MIN_POSITIVE);
        let differs = |x: f64, y: f64| x != 0.0 && y != 0.0 && (x > 0.0) != (y > 0.0);
        // Pieces between consecutive events: `w` is continuous inside each (N fixed, the
        // chord angle smooth), so it is evaluated just inside the piece's ends, never on a
        // segment or chord itself.
        let mut g_end = g_a;
        for piece in 0..=events.len() {
            let t_lo = if piece == 0 { 0.0 } else { events[piece - 1].0 };
            let t_hi = events.get(piece).map_or(1.0, |e| e.0);
            let eta = 1e-12 * (t_hi - t_lo);
            let g_lo = if piece == 0 {
                g_a
            } else {
                let (t, sign, k, u) = events[piece - 1];
                n += sign as i64;
                let g_lo = if smooth {
                    n as f64 + self.chord_angle(at(t_lo + eta)) / TAU - 0.5
                } else {
                    n as f64 - 0.5
                };
                // A jump across ½ on a soup segment: the crossing is on the segment. On a
                // chord `w` is continuous, but the level set of a straight gap runs along the
                // chord itself (it subtends π from every point on it): a sign change between
                // the two sides is a crossing at the chord.
                if g_lo == 0.0 || differs(g_end, g_lo) {
                    let s = &self.loops[k as usize];
                    let on_soup = (k as usize) < self.soup_segments;
                    out.push(Crossing {
                        point: s.p0 + u * (s.p1 - s.p0) + self.origin,
                        t,
                        piece: on_soup.then(|| (s.p0 + self.origin, s.p1 + self.origin)),
                    });
                    if first_only {
                        return Ok(());
                    }
                }
                g_lo
            };
            g_end = g_lo;
            if smooth && t_hi > t_lo {
                // Stepped so that no root can lie inside a step (see `safe_step`), each
                // sign change refined.
                let t_start = if piece == 0 { 0.0 } else { t_lo + eta };
                let t_end = if piece == events.len() {
                    1.0
                } else {
                    t_hi - eta
                };
                let length = (b - a).length();
                let g = |t: f64| n as f64 + self.chord_angle(at(t)) / TAU - 0.5;
                let (mut t0, mut g0) = (t_start, g_lo);
                let floor = self.cell.min_element() / 64.0;
                for _ in 0..100_000 {
                    if t0 >= t_end {
                        break;
                    }
                    let ds = self.safe_step(at(t0), g0).max(floor);
                    let t1 = (t0 + ds / length).min(t_end);
                    let g1 = g(t1);
                    if differs(g0, g1) {
                        let root = super::illinois(g, t0, t1, g0, g1, tol);
                        out.push(Crossing {
                            point: at(root) + self.origin,
                            t: root,
                            piece: None,
                        });
                        if first_only {
                            return Ok(());
                        }
                    }
                    if g1 != 0.0 {
                        (t0, g0) = (t1, g1);
                    } else {
                        t0 = t1;
                    }
                }
                g_end = g0;
            }
        }
        Ok(())
    }

    /// A step length from `p` (local) within which the level, `g` at `p`, cannot reach
    /// zero with `N` fixed: the chord angle of an open end at distance `r` changes by at most
    /// `1/r` per unit length, so with every end at least half its distance away within the
    /// step, `|Δg| <= 2 Σ 1/(2π r) · step`; the step keeps that below `|g|` and below half the
    /// distance to the nearest end. Infinite without open ends.
    fn safe_step(&self, p: DVec2, g: f64) -> f64 {
        let mut lip = 0.0;
        let mut rmin = f64::INFINITY;
        for &(q, w) in self.soup.local_open_ends() {
            let r = q.distance(p);
            rmin = rmin.min(r);
            lip += w.unsigned_abs() as f64 / r.max(f64::MIN_POSITIVE);
        }
        if lip == 0.0 {
            return f64::INFINITY;
        }
        let lip = lip / TAU;
        (0.5 * rmin).min(0.5 * g.abs() / lip)
    }

    /// A soup segment through the local point `p` (exactly), if any.
    fn segment_through(&self, p: DVec2) -> Option<(DVec2, DVec2)> {
        let mut near = Vec::new();
        self.index.query(p, p, &mut near);
        near.iter()
            .filter(|&&k| (k as usize) < self.soup_segments)
            .map(|&k| &self.loops[k as usize])
            .find(|s| on_segment(s, p))
            .map(|s| (s.p0 + self.origin, s.p1 + self.origin))
    }

    /// Corners at scale `h`: vertices of a chain (one segment in, one out) where the chain
    /// turns by the largest angle between the points `h/2` before and after along it, within
    /// a distance `h/2` of any other such vertex, and which separate `w > ½` from `w < ½`.
    fn find_corners(&self, h: f64) -> Vec<Corner> {
        let segs = &self.loops[..self.soup_segments];
        if segs.is_empty() {
            return Vec::new();
        }
        // Chains: a segment's successor is the one segment starting where it ends, when it is
        // the only one ending there (and likewise backwards); vertices by their exact bits.
        let key = |p: DVec2| (p.x.to_bits(), p.y.to_bits());
        let sorted = |end: fn(&Segment) -> DVec2| {
            let mut v: Vec<((u64, u64), u32)> = segs
                .iter()
                .enumerate()
                .map(|(k, s)| (key(end(s)), k as u32))
                .collect();
            v.sort_unstable();
            v
        };
        let outgoing = sorted(|s| s.p0);
        let incoming = sorted(|s| s.p1);
        let unique = |m: &[((u64, u64), u32)], p: DVec2| {
            let key = key(p);
            let lo = m.partition_point(|x| x.0 < key);
            (lo < m.len() && m[lo].0 == key && (lo + 1 == m.len() || m[lo + 1].0 != key))
                .then(|| m[lo].1 as usize)
        };
        let succ_of: Vec<u32> = (0..segs.len())
            .map(|k| {
                let p = segs[k].p1;
                unique(&incoming, p)
                    .and(unique(&outgoing, p))
                    .map_or(u32::MAX, |x| x as u32)
            })
            .collect();
        let pred_of: Vec<u32> = (0..segs.len())
            .map(|k| {
                let p = segs[k].p0;
                unique(&outgoing, p)
                    .and(unique(&incoming, p))
                    .map_or(u32::MAX, |x| x as u32)
            })
            .collect();
        drop((outgoing, incoming));
        let succ = |k: usize| (succ_of[k] != u32::MAX).then(|| succ_of[k] as usize);
        let pred = |k: usize| (pred_of[k] != u32::MAX).then(|| pred_of[k] as usize);
        let half = 0.5 * h;
        // The point at arc length `half` from the vertex `segs[k].p1` backwards (through
        // segment k first) or forwards (through its successor first).
        let walk = |mut k: usize, forward: bool| -> Option<DVec2> {
            let mut left = half;
            for _ in 0..10_000 {
                let s = &segs[k];
                let len = s.length();
                if len >= left {
                    let t = left / len;
                    return Some(if forward {
                        s.p0 + t * (s.p1 - s.p0)
                    } else {
                        s.p1 + t * (s.p0 - s.p1)
                    });
                }
                left -= len;
                k = if forward { succ(k)? } else { pred(k)? };
            }
            None
        };
        let mut candidates: Vec<(DVec2, f64, usize, f64)> = Vec::new();
        for k in 0..segs.len() {
            let Some(next) = succ(k) else { continue };
            let v = segs[k].p1;
            let (Some(before), Some(after)) = (walk(k, false), walk(next, true)) else {
                continue;
            };
            let (d1, d2) = (v - before, after - v);
            let turn = d1.perp_dot(d2).atan2(d1.dot(d2)).abs().to_degrees();
            if turn >= MIN_CORNER_DEGREES {
                // The sector left of before -> v -> after: from (after - v) counter-clockwise
                // to (before - v).
                let (f, b) = (after - v, before - v);
                let mut left = f.perp_dot(b).atan2(f.dot(b));
                if left < 0.0 {
                    left += std::f64::consts::TAU;
                }
                candidates.push((v, turn, k, left));
            }
        }
        // Non-maximum suppression within half a cell, then the interface test.
        let cell_of = |p: DVec2| ((p.x / half).floor() as i64, (p.y / half).floor() as i64);
        let mut buckets: Vec<((i64, i64), usize)> = candidates
            .iter()
            .enumerate()
            .map(|(c, &(p, _, _, _))| (cell_of(p), c))
            .collect();
        buckets.sort_unstable();
        let bucket = |cell: (i64, i64)| {
            let lo = buckets.partition_point(|x| x.0 < cell);
            buckets[lo..]
                .iter()
                .take_while(move |x| x.0 == cell)
                .map(|x| x.1)
        };
        let mut corners = Vec::new();
        for (c, &(p, turn, k, left)) in candidates.iter().enumerate() {
            let (bi, bj) = cell_of(p);
            let beaten = (-1..=1).any(|di| {
                (-1..=1).any(|dj| {
                    bucket((bi + di, bj + dj)).any(|o| {
                        let (q, t, _, _) = candidates[o];
                        o != c && q.distance(p) <= half && (t > turn || (t == turn && o < c))
                    })
                })
            });
            if beaten {
                continue;
            }
            // On the interface: w − ½ changes sign across the vertex along the bisector;
            // the material is on the side where it is positive.
            let Some(next) = succ(k) else { continue };
            let (f, b) = (segs[next].p1 - p, segs[k].p0 - p);
            let mut local = f.perp_dot(b).atan2(f.dot(b));
            if local < 0.0 {
                local += std::f64::consts::TAU;
            }
            let bis = DVec2::from_angle(0.5 * local).rotate(f.normalize_or_zero());
            let eta = 1e-6 * h;
            let (g1, g2) = (
                self.level_sign_local(p + eta * bis),
                self.level_sign_local(p - eta * bis),
            );
            if (g1 > 0.0) != (g2 > 0.0) && g1 != 0.0 && g2 != 0.0 {
                let material = if g1 > 0.0 {
                    left
                } else {
                    std::f64::consts::TAU - left
                };
                corners.push(Corner {
                    point: p + self.origin,
                    turn_degrees: turn,
                    material_degrees: material.to_degrees(),
                });
            }
        }
        corners
    }
}

thread_local! {
    /// The segment list of an index query, kept per thread (the queries are the hot loop of
    /// fitting; the list is cleared by every query).
    static SCRATCH: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
    /// The crossings of a projection.
    static CROSSINGS: std::cell::RefCell<Vec<Crossing>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Upper bounds of the chord term `|A| / 2π` over the tiles of a grid over the indexed
/// region: a chord of length `L` at distance at least `d` from every point of a tile
/// subtends at most `min(π, L / d)` there (`|dθ| <= ds / r`), the distance being taken to
/// the chord's box (a lower bound). Where a box's bound is below [`ChordBound::FAR`], the
/// level `N + A/2π − ½` has the sign of `N − ½` (an integer minus a half) with a margin of
/// 0.05 that no rounding of `A` comes near.
struct ChordBound {
    origin: DVec2,
    tile: DVec2,
    nx: usize,
    ny: usize,
    bound: Vec<f64>,
}

impl ChordBound {
    const FAR: f64 = 0.45;
    /// At most this many tiles per axis, and tiles × chords at most `WORK`.
    const MAX_TILES: usize = 256;
    const WORK: usize = 1 << 22;

    fn new(chords: &[Segment], lo: DVec2, hi: DVec2, cell: DVec2) -> ChordBound {
        let per_axis = ((Self::WORK / chords.len().max(1)) as f64).sqrt() as usize;
        let cells = ((hi - lo) / cell).ceil();
        let nx = per_axis
            .clamp(1, Self::MAX_TILES)
            .min(cells.x.max(1.0) as usize);
        let ny = per_axis
            .clamp(1, Self::MAX_TILES)
            .min(cells.y.max(1.0) as usize);
        let tile = (hi - lo) / DVec2::new(nx as f64, ny as f64);
        let boxes: Vec<(DVec2, DVec2, f64)> = chords
            .iter()
            .map(|c| (c.p0.min(c.p1), c.p0.max(c.p1), c.p0.distance(c.p1)))
            .collect();
        let mut bound = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let t0 = lo + tile * DVec2::new(i as f64, j as f64);
                let t1 = t0 + tile;
                let mut sum = 0.0;
                for &(c0, c1, len) in &boxes {
                    let gap = (c0 - t1).max(t0 - c1).max(DVec2::ZERO);
                    let d = gap.length();
                    sum += if d > 0.0 {
                        (len / d).min(std::f64::consts::PI)
                    } else {
                        std::f64::consts::PI
                    };
                }
                bound[j * nx + i] = sum / TAU;
            }
        }
        ChordBound {
            origin: lo,
            tile,
            nx,
            ny,
            bound,
        }
    }

    /// True when every tile the box `[lo, hi]` meets (widened by a relative 1e-9 of a tile)
    /// bounds the chord term below [`ChordBound::FAR`]. Boxes reaching outside the tiles
    /// are never far.
    fn far(&self, lo: DVec2, hi: DVec2) -> bool {
        let a = (lo - self.origin) / self.tile - DVec2::splat(1e-9);
        let b = (hi - self.origin) / self.tile + DVec2::splat(1e-9);
        if !(a.x >= 0.0 && a.y >= 0.0 && b.x < self.nx as f64 && b.y < self.ny as f64) {
            return false;
        }
        let (i0, j0, i1, j1) = (a.x as usize, a.y as usize, b.x as usize, b.y as usize);
        (j0..=j1).all(|j| (i0..=i1).all(|i| self.bound[j * self.nx + i] < Self::FAR))
    }
}

/// Corners turning less than this are not kept at all (the option filters further).
const MIN_CORNER_DEGREES: f64 = 10.0;

/// Directions of the perturbations tried at degenerate points (unit, generic).
const PERTURB: [DVec2; 3] = [
    DVec2::new(0.6, 0.8),
    DVec2::new(-0.8, 0.6),
    DVec2::new(0.28, -0.96),
];

/// How a loop segment meets a path.
enum Hit {
    None,
    /// A proper crossing at path parameter `t` and segment parameter `u`; `sign` +1 when the
    /// path enters the segment's left side.
    Proper {
        sign: i32,
        t: f64,
        u: f64,
    },
    /// Touching, through a vertex, collinear overlap, or an end of the path on the segment.
    Degenerate,
}

fn classify(s: &Segment, a: DVec2, b: DVec2) -> Hit {
    let oa = orient(s.p0, s.p1, a);
    let ob = orient(s.p0, s.p1, b);
    if (oa > 0.0 && ob > 0.0) || (oa < 0.0 && ob < 0.0) {
        return Hit::None;
    }
    let o0 = orient(a, b, s.p0);
    let o1 = orient(a, b, s.p1);
    if (o0 > 0.0 && o1 > 0.0) || (o0 < 0.0 && o1 < 0.0) {
        return Hit::None;
    }
    if oa == 0.0 || ob == 0.0 || o0 == 0.0 || o1 == 0.0 {
        // Some zero and not separated: they may touch. Collinear but disjoint pieces are
        // also reported here; the caller perturbs, which is always safe.
        return Hit::Degenerate;
    }
    Hit::Proper {
        sign: if oa < 0.0 { 1 } else { -1 },
        t: (oa / (oa - ob)).clamp(0.0, 1.0),
        u: (o0 / (o0 - o1)).clamp(0.0, 1.0),
    }
}

fn on_segment(s: &Segment, p: DVec2) -> bool {
    orient(s.p0, s.p1, p) == 0.0
        && p.x >= s.p0.x.min(s.p1.x)
        && p.x <= s.p0.x.max(s.p1.x)
        && p.y >= s.p0.y.min(s.p1.y)
        && p.y <= s.p0.y.max(s.p1.y)
}

impl SoupInterface<'_> {
    /// [`Interface::crossings`], with `N` at `a` (and the chord angle, if evaluated) given
    /// for the exact walk from `a` when the caller has them.
    fn crossings_from(
        &self,
        a: DVec2,
        b: DVec2,
        first_only: bool,
        out: &mut Vec<Crossing>,
        known: Option<(i64, Option<f64>)>,
    ) {
        let (la, lb) = (a - self.origin, b - self.origin);
        let inside = self.inside_region(la) && self.inside_region(lb);
        let exact_start = |out: &mut Vec<Crossing>| {
            // A crossing at the start is the start itself, not its round trip to the frame.
            for c in out.iter_mut().filter(|c| c.t == 0.0) {
                c.point = a;
            }
        };
        if inside {
            if self.walk(la, lb, first_only, out, known).is_ok() {
                exact_start(out);
                return;
            }
            if first_only && out.first().is_some_and(|c| c.t == 0.0) {
                exact_start(out);
                return;
            }
            let eps = 1e-10 * (self.cell.x + self.cell.y);
            for u in PERTURB {
                let (pa, pb) = (la + eps * u, lb + eps * u);
                if self.inside_region(pa)
                    && self.inside_region(pb)
                    && self.walk(pa, pb, first_only, out, None).is_ok()
                {
                    return;
                }
            }
        }
        let tol = 1e-13 * (self.cell.x + self.cell.y) / (b - a).length().max(f64::MIN_POSITIVE);
        scan_crossings(|p| self.level(p), a, b, first_only, 64, tol, out);
    }
}

impl Interface for SoupInterface<'_> {
    fn level(&self, p: DVec2) -> f64 {
        self.level_local(p - self.origin)
    }

    fn crossings(&self, a: DVec2, b: DVec2, first_only: bool, out: &mut Vec<Crossing>) {
        self.crossings_from(a, b, first_only, out, None);
    }

    /// The side of `p` from `N` there (and the chord angle only near open ends, where it can
    /// change the sign), then the walk from `p` with that `N`: the provided method's answer
    /// with one winding count instead of two.
    fn project_along(&self, p: DVec2, n: DVec2, reach: f64) -> Option<DVec2> {
        let l = p - self.origin;
        let Some(wn) = self.winding_n(l) else {
            return super::project_along_by_level(self, p, n, reach);
        };
        let angle = (!self.chords_far(l, l)).then(|| self.chord_angle(l));
        let g = wn as f64 + angle.map_or(0.0, |a| a / TAU) - 0.5;
        if g == 0.0 {
            return Some(p);
        }
        let b = if g > 0.0 {
            p + reach * n
        } else {
            p - reach * n
        };
        CROSSINGS.with_borrow_mut(|out| {
            self.crossings_from(p, b, true, out, Some((wn, angle)));
            out.first().map(|c| c.point)
        })
    }

    /// `N` at `p` counted once for all the walks from `p` (the chord angle there only where
    /// a walk needs it): the provided method's answers.
    fn first_crossings(&self, p: DVec2, ends: &[DVec2], out: &mut [Option<Crossing>]) {
        assert_eq!(ends.len(), out.len(), "one answer per path");
        let known = self.winding_n(p - self.origin).map(|n| (n, None));
        CROSSINGS.with_borrow_mut(|found| {
            for (o, &b) in out.iter_mut().zip(ends) {
                self.crossings_from(p, b, true, found, known);
                *o = found.first().copied();
            }
        });
    }

    fn corners(&self, min_turn_degrees: f64) -> Vec<Corner> {
        self.corners
            .iter()
            .filter(|c| c.turn_degrees >= min_turn_degrees)
            .copied()
            .collect()
    }
}

/// The crossings of the loops with horizontal reference lines `y_r = y0 + (r + ½) hy`.
struct Rows {
    y0: f64,
    hy: f64,
    /// Per row: `(x, sign, segment)` sorted by x.
    crossings: Vec<Vec<(f64, i32, u32)>>,
    /// Per row: `suffix[k]` = sum of signs of `crossings[k..]`.
    suffix: Vec<Vec<i32>>,
    /// Per row: the largest error bound of an approximate crossing x.
    band: Vec<f64>,
    /// Per row: x-intervals where a query lies on the curve (vertices and horizontal
    /// segments on the row), sorted by start.
    touching: Vec<Vec<(f64, f64)>>,
}

impl Rows {
    fn new(loops: &[Segment], y0: f64, hy: f64, rows: usize) -> Rows {
        let mut crossings = vec![Vec::new(); rows];
        let mut touching = vec![Vec::new(); rows];
        let mut band = vec![0.0f64; rows];
        let y_of = |r: usize| y0 + (r as f64 + 0.5) * hy;
        for (k, s) in loops.iter().enumerate() {
            let (ylo, yhi) = (s.p0.y.min(s.p1.y), s.p0.y.max(s.p1.y));
            let r0 = ((ylo - y0) / hy - 0.5).floor().max(0.0);
            let r1 = ((yhi - y0) / hy - 0.5).ceil();
            if !(r0.is_finite() && r1.is_finite()) || r1 < 0.0 {
                continue;
            }
            let (r0, r1) = (r0 as usize, (r1 as usize).min(rows.saturating_sub(1)));
            for r in r0..=r1 {
                let y = y_of(r);
                let above0 = s.p0.y >= y;
                let above1 = s.p1.y >= y;
                if s.p0.y == y {
                    touching[r].push((s.p0.x, s.p0.x));
                }
                if s.p1.y == y {
                    touching[r].push((s.p1.x, s.p1.x));
                }
                if s.p0.y == y && s.p1.y == y {
                    touching[r].push((s.p0.x.min(s.p1.x), s.p0.x.max(s.p1.x)));
                }
                if above0 != above1 {
                    let t = (y - s.p0.y) / (s.p1.y - s.p0.y);
                    let x = s.p0.x + t * (s.p1.x - s.p0.x);
                    let scale = s.p0.x.abs() + s.p1.x.abs() + (s.p1.x - s.p0.x).abs();
                    band[r] = band[r].max(16.0 * f64::EPSILON * scale + f64::MIN_POSITIVE);
                    crossings[r].push((x, if above1 { 1 } else { -1 }, k as u32));
                }
            }
        }
        let mut suffix = Vec::with_capacity(rows);
        for r in 0..rows {
            crossings[r].sort_by(|a, b| a.0.total_cmp(&b.0));
            let c = &crossings[r];
            let mut s = vec![0i32; c.len() + 1];
            for k in (0..c.len()).rev() {
                s[k] = s[k + 1] + c[k].1;
            }
            suffix.push(s);
            touching[r].sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        Rows {
            y0,
            hy,
            crossings,
            suffix,
            band,
            touching,
        }
    }

    fn y(&self, r: usize) -> f64 {
        self.y0 + (r as f64 + 0.5) * self.hy
    }

    fn nearest(&self, y: f64) -> usize {
        let r = ((y - self.y0) / self.hy - 0.5).round();
        (r.max(0.0) as usize).min(self.crossings.len().saturating_sub(1))
    }

    /// Signed crossings right of `x` on row `r`, or `None` when `(x, y_r)` is on the curve.
    fn count_right_of(&self, r: usize, x: f64, loops: &[Segment]) -> Option<i32> {
        let row = &self.crossings[r];
        let band = self.band[r];
        let lo = row.partition_point(|c| c.0 < x - band);
        let hi = row.partition_point(|c| c.0 <= x + band);
        let mut count = self.suffix[r][hi];
        let p = DVec2::new(x, self.y(r));
        for &(_, sign, k) in &row[lo..hi] {
            let s = &loops[k as usize];
            let o = orient(s.p0, s.p1, p);
            if o == 0.0 {
                return None;
            }
            if o * sign as f64 > 0.0 {
                count += sign;
            }
        }
        let t = &self.touching[r];
        let end = t.partition_point(|iv| iv.0 <= x);
        if t[..end].iter().any(|iv| iv.1 >= x) {
            return None;
        }
        Some(count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vfgrid::BBox;

    // Where the table calls a box far from the open ends, the chord term there is below the
    // bound (the direct sum of the chords' angles) and the level has the sign of `N − ½`;
    // the table calls most of the box far and the points next to a chord near.
    #[test]
    fn the_chord_bound_holds_where_it_is_used() {
        // Arcs of three circles with gaps (open chains), one crossing another.
        let arc = |c: DVec2, r: f64, from: f64, to: f64| -> Vec<DVec2> {
            (0..=64)
                .map(|k| c + r * DVec2::from_angle(from + (to - from) * k as f64 / 64.0))
                .collect()
        };
        let lines = vec![
            arc(DVec2::new(0.0, 0.0), 1.0, 0.3, 6.0),
            arc(DVec2::new(1.2, 0.4), 0.6, -2.0, 3.5),
            arc(DVec2::new(-0.8, -0.9), 0.4, 1.0, 6.9),
        ];
        let (soup, _) = Soup::from_polylines(&lines).unwrap();
        assert!(!soup.local_chords().is_empty());
        let grid = Grid::new(
            BBox::new(DVec2::new(-1.6, -1.6), DVec2::new(2.0, 1.4)),
            48,
            40,
        )
        .unwrap();
        let iface = SoupInterface::new(&soup, &grid);
        let chords: Vec<Segment> = soup.local_chords().to_vec();
        let (lo, hi) = iface.region;
        let (mut far, mut total) = (0, 0);
        for k in 0..20_000 {
            let f = DVec2::new((k as f64 * 0.618_034) % 1.0, (k as f64 * 0.414_214) % 1.0);
            let p = lo + f * (hi - lo);
            total += 1;
            if !iface.chords_far(p, p) {
                continue;
            }
            far += 1;
            let sum: f64 = chords
                .iter()
                .map(|c| {
                    let (a, b) = (c.p0 - p, c.p1 - p);
                    a.perp_dot(b).atan2(a.dot(b)).abs()
                })
                .sum();
            assert!(sum / TAU < ChordBound::FAR, "{p}: {sum}");
            if let Some(n) = iface.winding_n(p) {
                let g = iface.level_local(p);
                assert_eq!(g > 0.0, n > 0, "{p}: level {g}, N {n}");
                assert!(g.abs() >= 0.05, "{p}: level {g}");
            }
        }
        assert!(far > total / 2, "{far} of {total} points far");
        for c in &chords {
            let m = 0.5 * (c.p0 + c.p1);
            assert!(!iface.chords_far(m, m), "the middle of a chord is near");
        }
    }

    // The shared walk start gives each path's first crossing exactly as a walk of its own,
    // from points anywhere: on the curve (vertices and segments), near the open ends, outside
    // the region.
    #[test]
    fn first_crossings_are_the_crossings_of_each_path() {
        let arc = |c: DVec2, r: f64, from: f64, to: f64| -> Vec<DVec2> {
            (0..=40)
                .map(|k| c + r * DVec2::from_angle(from + (to - from) * k as f64 / 40.0))
                .collect()
        };
        let lines = vec![
            arc(DVec2::new(0.0, 0.0), 1.0, 0.3, 6.0),
            arc(DVec2::new(1.2, 0.4), 0.6, -2.0, 3.5),
            vec![
                DVec2::new(-1.0, -1.2),
                DVec2::new(1.0, -1.2),
                DVec2::new(0.0, -0.2),
            ],
        ];
        let (soup, _) = Soup::from_polylines(&lines).unwrap();
        let grid = Grid::new(
            BBox::new(DVec2::new(-1.6, -1.6), DVec2::new(2.0, 1.4)),
            36,
            30,
        )
        .unwrap();
        let iface = SoupInterface::new(&soup, &grid);
        let reach = 0.3;
        let mut points: Vec<DVec2> = lines.iter().flatten().copied().collect();
        points.extend(lines[0].windows(2).map(|w| w[0].lerp(w[1], 0.37)));
        points.extend((0..400).map(|k| {
            let f = DVec2::new((k as f64 * 0.618_034) % 1.0, (k as f64 * 0.414_214) % 1.0);
            DVec2::new(-1.8, -1.8) + f * DVec2::new(4.0, 3.4)
        }));
        let mut out = [None; 6];
        for (k, &p) in points.iter().enumerate() {
            let ends: Vec<DVec2> = (0..6)
                .map(|d| p + reach * DVec2::from_angle(0.4 * k as f64 + d as f64 * 1.1))
                .collect();
            iface.first_crossings(p, &ends, &mut out);
            for (d, &b) in ends.iter().enumerate() {
                assert_eq!(out[d], iface.crossing(p, b), "point {k} ({p}), path {d}");
            }
        }
    }
}
