//! Segment soups: validated, welded, with their open ends paired into chords.

use std::collections::HashMap;

use glam::DVec2;

use crate::chords::ChordField;
use crate::{BBox, Error, ErrorKind, Warning};

/// A directed segment from `p0` to `p1`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Segment {
    /// Start point.
    pub p0: DVec2,
    /// End point.
    pub p1: DVec2,
}

impl Segment {
    /// The segment from `p0` to `p1`.
    pub fn new(p0: DVec2, p1: DVec2) -> Segment {
        Segment { p0, p1 }
    }

    /// The same segment, the other way round.
    pub fn reversed(self) -> Segment {
        Segment {
            p0: self.p1,
            p1: self.p0,
        }
    }

    /// Length.
    pub fn length(&self) -> f64 {
        (self.p1 - self.p0).length()
    }

    /// The x where the segment's line meets height `y`: exactly an endpoint's x when `y` is
    /// that endpoint's y, interpolated otherwise. Meaningless for horizontal segments.
    pub fn x_at_y(&self, y: f64) -> f64 {
        if y == self.p0.y {
            self.p0.x
        } else if y == self.p1.y {
            self.p1.x
        } else {
            self.p0.x + (y - self.p0.y) * (self.p1.x - self.p0.x) / (self.p1.y - self.p0.y)
        }
    }

    /// Euclidean distance from `p` to the closed segment (to `p0` for a zero-length one).
    pub fn distance_to(&self, p: DVec2) -> f64 {
        let d = self.p1 - self.p0;
        let len_sq = d.length_squared();
        let t = if len_sq > 0.0 {
            ((p - self.p0).dot(d) / len_sq).clamp(0.0, 1.0)
        } else {
            0.0
        };
        p.distance(self.p0 + t * d)
    }
}

/// How chain ends that nearly coincide are joined before evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Weld {
    /// No welding: only ends that coincide exactly cancel.
    None,
    /// Weld ends closer than `1e-9` of the bounding-box diagonal (the default): far below any
    /// meshing scale, far above the rounding of coordinates stored as text.
    Auto,
    /// Weld ends closer than this absolute distance, in input units.
    Absolute(f64),
}

/// Options for [`Soup::from_polylines_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoupOptions {
    /// End welding; [`Weld::Auto`] by default.
    pub weld: Weld,
}

impl Default for SoupOptions {
    fn default() -> Self {
        SoupOptions { weld: Weld::Auto }
    }
}

/// Counts that describe a soup, for reports.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SoupStats {
    /// Polylines in the input.
    pub polylines: usize,
    /// Polylines whose last vertex equals their first (exactly, before welding).
    pub closed_polylines: usize,
    /// Segments kept (zero-length ones dropped).
    pub segments: usize,
    /// Zero-length segments dropped.
    pub zero_length_dropped: usize,
    /// Net open ends before welding (ends that coincide exactly already cancel).
    pub open_ends_before_weld: usize,
    /// Net open ends after welding: the `K` of the O(K) open-end term.
    pub open_ends: usize,
    /// Chain ends moved by welding.
    pub ends_welded: usize,
    /// The absolute weld tolerance used (0 when welding is off).
    pub weld_tolerance: f64,
    /// Signed area `½ Σ p0 × p1` over all segments: for closed counter-clockwise rings the
    /// enclosed area; for open chains, the area swept from the box centre.
    pub signed_area: f64,
}

/// A planar segment soup, ready for winding-number evaluation.
///
/// Built from polylines in any order and orientation, open or closed; coincident vertices
/// are not required. Internally every coordinate is stored relative to the centre of the
/// soup's bounding box (the *local frame*), so data far from (0, 0) keeps its precision; the
/// public API takes and returns global coordinates.
///
/// # Open ends and chords
/// A vertex where the number of segments arriving differs from the number leaving is an
/// *open end* with weight `in − out`. The ends are paired (+ with −, nearest first) into
/// *chords*. Closing every chord turns the soup into closed loops, whose winding number is
/// an integer crossing count; the chords' subtended angles add back what the closing took.
/// See the crate documentation for the identity.
#[derive(Clone, Debug)]
pub struct Soup {
    origin: DVec2,
    bbox: BBox,
    segments: Vec<Segment>,
    ends: Vec<(DVec2, i32)>,
    chords: Vec<Segment>,
    closed: Vec<Segment>,
    field: ChordField,
    stats: SoupStats,
}

/// Above this many `(+, −)` end pairs, chords come from walking chains instead of a global
/// nearest-pair matching (which is quadratic in the number of ends).
const GREEDY_PAIR_LIMIT: usize = 4_000_000;

impl Soup {
    /// A soup from polylines with default options (see [`SoupOptions`]).
    ///
    /// A polyline is a sequence of vertices; a closed ring repeats its first vertex at the end.
    /// Zero-length segments are dropped with a warning. Non-finite coordinates are an error
    /// naming the polyline and vertex. An empty input is a valid soup (winding 0 everywhere).
    pub fn from_polylines<P: AsRef<[DVec2]>>(
        polylines: &[P],
    ) -> Result<(Soup, Vec<Warning>), Error> {
        Soup::from_polylines_with(polylines, &SoupOptions::default())
    }

    /// A soup from polylines with the given options.
    pub fn from_polylines_with<P: AsRef<[DVec2]>>(
        polylines: &[P],
        options: &SoupOptions,
    ) -> Result<(Soup, Vec<Warning>), Error> {
        let mut warnings = Vec::new();
        for (pi, line) in polylines.iter().enumerate() {
            for (vi, p) in line.as_ref().iter().enumerate() {
                if !p.is_finite() {
                    return Err(Error::new(ErrorKind::NonFinite {
                        polyline: pi,
                        vertex: vi,
                        x: p.x,
                        y: p.y,
                    }));
                }
            }
        }
        let bbox = BBox::from_points(polylines.iter().flat_map(|l| l.as_ref().iter().copied()));
        let origin = if bbox.is_empty() {
            DVec2::ZERO
        } else {
            bbox.center()
        };
        let tolerance = match options.weld {
            Weld::None => 0.0,
            Weld::Auto => 1e-9 * bbox.diagonal(),
            Weld::Absolute(t) if t.is_finite() && t >= 0.0 => t,
            Weld::Absolute(t) => return Err(Error::new(ErrorKind::BadTolerance(t))),
        };

        let mut stats = SoupStats {
            polylines: polylines.len(),
            weld_tolerance: tolerance,
            ..SoupStats::default()
        };
        // Local-frame chains with zero-length segments removed.
        let mut chains: Vec<Vec<DVec2>> = Vec::with_capacity(polylines.len());
        for (pi, line) in polylines.iter().enumerate() {
            let line = line.as_ref();
            if line.len() >= 2 && line[0] == line[line.len() - 1] {
                stats.closed_polylines += 1;
            }
            let mut chain: Vec<DVec2> = Vec::with_capacity(line.len());
            for (vi, &p) in line.iter().enumerate() {
                let local = p - origin;
                if let Some(&last) = chain.last()
                    && last == local
                {
                    stats.zero_length_dropped += 1;
                    warnings.push(Warning::ZeroLengthSegment {
                        polyline: pi,
                        segment: vi - 1,
                    });
                    continue;
                }
                chain.push(local);
            }
            if chain.len() < 2 {
                if !line.is_empty() {
                    warnings.push(Warning::DegeneratePolyline { polyline: pi });
                }
                chain.clear();
            }
            chains.push(chain);
        }

        stats.open_ends_before_weld = net_ends(&chains).len();
        if tolerance > 0.0 {
            let moved = weld_chain_ends(&mut chains, tolerance);
            stats.ends_welded = moved;
            if moved > 0 {
                warnings.push(Warning::Welded {
                    ends_moved: moved,
                    tolerance,
                });
            }
        }
        let ends = net_ends(&chains);
        stats.open_ends = ends.iter().map(|&(_, w)| w.unsigned_abs() as usize).sum();

        let mut segments = Vec::new();
        for chain in &chains {
            for w in chain.windows(2) {
                if w[0] != w[1] {
                    segments.push(Segment::new(w[0], w[1]));
                }
            }
        }
        stats.segments = segments.len();
        stats.signed_area = 0.5 * segments.iter().map(|s| s.p0.perp_dot(s.p1)).sum::<f64>();

        let chords = pair_ends(&ends, &chains);
        Ok((
            Soup::assemble(origin, bbox, segments, ends, chords, stats),
            warnings,
        ))
    }

    fn assemble(
        origin: DVec2,
        bbox: BBox,
        segments: Vec<Segment>,
        ends: Vec<(DVec2, i32)>,
        chords: Vec<Segment>,
        stats: SoupStats,
    ) -> Soup {
        let mut closed = segments.clone();
        closed.extend(chords.iter().map(|c| c.reversed()));
        let field = ChordField::new(&chords);
        Soup {
            origin,
            bbox,
            segments,
            ends,
            chords,
            closed,
            field,
            stats,
        }
    }

    /// The soup with every segment reversed (winding numbers change sign).
    pub fn flipped(&self) -> Soup {
        let reverse = |v: &[Segment]| v.iter().map(|s| s.reversed()).collect::<Vec<_>>();
        let ends = self.ends.iter().map(|&(p, w)| (p, -w)).collect();
        let mut stats = self.stats.clone();
        stats.signed_area = -stats.signed_area;
        Soup::assemble(
            self.origin,
            self.bbox,
            reverse(&self.segments),
            ends,
            reverse(&self.chords),
            stats,
        )
    }

    /// Segments plus the reversed chords, in the local frame: closed loops whose winding
    /// number is an integer crossing count.
    pub fn local_closed_loops(&self) -> &[Segment] {
        &self.closed
    }

    pub(crate) fn chord_field(&self) -> &ChordField {
        &self.field
    }

    /// The bounding box of the input vertices, in global coordinates.
    pub fn bbox(&self) -> BBox {
        self.bbox
    }

    /// The origin of the local frame (the bounding-box centre), in global coordinates.
    pub fn origin(&self) -> DVec2 {
        self.origin
    }

    /// Segments in the local frame (add [`Soup::origin`] for global coordinates).
    pub fn local_segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Chords pairing the open ends, in the local frame, each from a `−` end (a chain start)
    /// to a `+` end (a chain end).
    pub fn local_chords(&self) -> &[Segment] {
        &self.chords
    }

    /// Net open ends in the local frame with their weights (`+1` for a chain end, `−1` for a
    /// chain start; larger magnitudes where several chains end at one point).
    pub fn local_open_ends(&self) -> &[(DVec2, i32)] {
        &self.ends
    }

    /// Counts for reports.
    pub fn stats(&self) -> &SoupStats {
        &self.stats
    }

    /// True when the soup has no segment.
    pub fn is_empty(&self) -> bool {
        self.segments.is_empty()
    }

    /// Converts a global point to the local frame.
    pub fn to_local(&self, p: DVec2) -> DVec2 {
        p - self.origin
    }
}

/// Net ends of the chains: vertices where arrivals and departures differ, keyed by exact bits.
fn net_ends(chains: &[Vec<DVec2>]) -> Vec<(DVec2, i32)> {
    let mut weight: HashMap<(u64, u64), (DVec2, i32, usize)> = HashMap::new();
    let mut order = 0usize;
    for chain in chains.iter().filter(|c| c.len() >= 2) {
        for (p, w) in [(chain[0], -1), (chain[chain.len() - 1], 1)] {
            let entry = weight.entry(key(p)).or_insert_with(|| {
                order += 1;
                (p, 0, order)
            });
            entry.1 += w;
        }
    }
    let mut ends: Vec<(DVec2, i32, usize)> =
        weight.into_values().filter(|&(_, w, _)| w != 0).collect();
    ends.sort_by_key(|e| e.2);
    ends.into_iter().map(|(p, w, _)| (p, w)).collect()
}

fn key(p: DVec2) -> (u64, u64) {
    // +0.0 and -0.0 are the same point.
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}

/// Moves chain ends within `tolerance` of an earlier end onto it; returns how many moved.
fn weld_chain_ends(chains: &mut [Vec<DVec2>], tolerance: f64) -> usize {
    if tolerance.is_nan() || tolerance <= 0.0 {
        return 0; // a zero tolerance welds nothing (and would make every cell index infinite)
    }
    // Cell indices saturate for coordinates far beyond the tolerance (`as` saturates), so
    // neighbours are looked up with saturating steps.
    let cell_of = |p: DVec2| -> (i64, i64) {
        (
            (p.x / tolerance).floor() as i64,
            (p.y / tolerance).floor() as i64,
        )
    };
    let mut representatives: HashMap<(i64, i64), Vec<DVec2>> = HashMap::new();
    let mut moved = 0;
    let tol_sq = tolerance * tolerance;
    for chain in chains.iter_mut().filter(|c| c.len() >= 2) {
        let last = chain.len() - 1;
        for idx in [0, last] {
            let p = chain[idx];
            let (cx, cy) = cell_of(p);
            let mut found = None;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    let cell = (cx.saturating_add(dx), cy.saturating_add(dy));
                    if let Some(reps) = representatives.get(&cell) {
                        for &r in reps {
                            if r.distance_squared(p) <= tol_sq {
                                found = Some(r);
                                break 'search;
                            }
                        }
                    }
                }
            }
            match found {
                Some(r) if r != p => {
                    chain[idx] = r;
                    moved += 1;
                }
                Some(_) => {}
                None => representatives.entry((cx, cy)).or_default().push(p),
            }
        }
    }
    moved
}

/// Pairs `−` ends with `+` ends into chords `−  →  +`.
///
/// Few ends: greedy matching by increasing distance over all pairs (so a gap's two ends pair
/// with each other). Many ends: walk each chain from a start to wherever it stops.
fn pair_ends(ends: &[(DVec2, i32)], chains: &[Vec<DVec2>]) -> Vec<Segment> {
    let minus: Vec<(DVec2, i32)> = ends.iter().filter(|e| e.1 < 0).copied().collect();
    let plus: Vec<(DVec2, i32)> = ends.iter().filter(|e| e.1 > 0).copied().collect();
    if minus.is_empty() {
        return Vec::new();
    }
    if minus.len().saturating_mul(plus.len()) <= GREEDY_PAIR_LIMIT {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(minus.len() * plus.len());
        for (i, m) in minus.iter().enumerate() {
            for (j, p) in plus.iter().enumerate() {
                pairs.push((m.0.distance_squared(p.0), i, j));
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
        let mut left_minus: Vec<i32> = minus.iter().map(|e| -e.1).collect();
        let mut left_plus: Vec<i32> = plus.iter().map(|e| e.1).collect();
        let mut chords = Vec::new();
        for (_, i, j) in pairs {
            let n = left_minus[i].min(left_plus[j]);
            for _ in 0..n {
                chords.push(Segment::new(minus[i].0, plus[j].0));
            }
            left_minus[i] -= n;
            left_plus[j] -= n;
        }
        return chords;
    }
    chain_walk_chords(chains)
}

/// Decomposes the chain graph (vertices = chain ends, edges = chains) into paths and cycles;
/// each path gives one chord from its start to its end.
fn chain_walk_chords(chains: &[Vec<DVec2>]) -> Vec<Segment> {
    let mut outgoing: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
    let mut balance: HashMap<(u64, u64), i64> = HashMap::new();
    let live: Vec<usize> = (0..chains.len())
        .filter(|&c| chains[c].len() >= 2)
        .collect();
    for &c in live.iter().rev() {
        let (a, b) = (chains[c][0], chains[c][chains[c].len() - 1]);
        outgoing.entry(key(a)).or_default().push(c);
        *balance.entry(key(a)).or_default() += 1;
        *balance.entry(key(b)).or_default() -= 1;
    }
    let mut chords = Vec::new();
    for &c in &live {
        let start = chains[c][0];
        while balance.get(&key(start)).copied().unwrap_or(0) > 0 {
            let mut at = start;
            loop {
                let next = outgoing.get_mut(&key(at)).and_then(|v| v.pop());
                match next {
                    Some(e) => {
                        *balance.entry(key(at)).or_default() -= 1;
                        at = chains[e][chains[e].len() - 1];
                        *balance.entry(key(at)).or_default() += 1;
                    }
                    None => break,
                }
            }
            if at == start {
                break;
            }
            chords.push(Segment::new(start, at));
        }
    }
    chords
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    #[test]
    fn closed_ring_has_no_open_ends() {
        let ring = vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 0.0)];
        let (soup, warnings) = Soup::from_polylines(&[ring]).unwrap();
        assert!(warnings.is_empty());
        assert_eq!(soup.stats().open_ends, 0);
        assert!(soup.local_chords().is_empty());
        assert!((soup.stats().signed_area - 0.5).abs() < 1e-15);
    }

    #[test]
    fn split_ring_ends_cancel_exactly() {
        let a = vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)];
        let b = vec![v(1.0, 1.0), v(0.0, 1.0), v(0.0, 0.0)];
        let (soup, _) = Soup::from_polylines(&[b, a]).unwrap();
        assert_eq!(soup.stats().open_ends, 0);
    }

    #[test]
    fn gap_ends_pair_with_each_other() {
        let a = vec![
            v(0.1, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.0, 0.1),
        ];
        let (soup, _) = Soup::from_polylines(&[a]).unwrap();
        assert_eq!(soup.stats().open_ends, 2);
        let chord = soup.local_chords()[0];
        assert!((chord.length() - 0.02f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn welding_joins_near_ends_and_reports_it() {
        let a = vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0)];
        let b = vec![v(1.0, 1.0 + 1e-12), v(0.0, 1.0), v(0.0, 0.0)];
        let (soup, warnings) = Soup::from_polylines(&[a.clone(), b.clone()]).unwrap();
        assert_eq!(soup.stats().open_ends_before_weld, 2);
        assert_eq!(soup.stats().open_ends, 0);
        assert!(matches!(warnings[0], Warning::Welded { ends_moved: 1, .. }));
        let opts = SoupOptions { weld: Weld::None };
        let (unwelded, _) = Soup::from_polylines_with(&[a, b], &opts).unwrap();
        assert_eq!(unwelded.stats().open_ends, 2);
    }

    #[test]
    fn zero_length_segments_are_dropped_with_a_warning() {
        let a = vec![v(0.0, 0.0), v(0.0, 0.0), v(1.0, 0.0)];
        let (soup, warnings) = Soup::from_polylines(&[a]).unwrap();
        assert_eq!(soup.local_segments().len(), 1);
        assert_eq!(
            warnings,
            vec![Warning::ZeroLengthSegment {
                polyline: 0,
                segment: 0
            }]
        );
    }

    #[test]
    fn non_finite_input_names_polyline_and_vertex() {
        let a = vec![v(0.0, 0.0), v(1.0, 0.0)];
        let b = vec![v(0.0, 0.0), v(f64::NAN, 0.0)];
        let err = Soup::from_polylines(&[a, b]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "polyline 1, vertex 1: coordinate (NaN, 0) is not finite"
        );
    }

    #[test]
    fn chain_walk_gives_one_chord_per_path() {
        let chains = vec![
            vec![v(0.0, 0.0), v(1.0, 0.0)],
            vec![v(1.0, 0.0), v(2.0, 0.0)],
            vec![v(5.0, 5.0), v(6.0, 5.0)],
        ];
        let mut chords = chain_walk_chords(&chains);
        chords.sort_by(|a, b| a.p0.x.total_cmp(&b.p0.x));
        assert_eq!(
            chords,
            vec![
                Segment::new(v(0.0, 0.0), v(2.0, 0.0)),
                Segment::new(v(5.0, 5.0), v(6.0, 5.0))
            ]
        );
    }

    // Found by the `text` fuzz target: cell indices of ends near 1e308 saturated, and the
    // neighbour lookup overflowed.
    #[test]
    fn welding_coordinates_near_the_largest_double_does_not_overflow() {
        let line = vec![v(1e308, 18.0), v(1e308, 1.0)];
        let (soup, _) = Soup::from_polylines(&[line]).unwrap();
        assert_eq!(soup.stats().open_ends, 2);
        let same = vec![v(3.0, 3.0), v(3.0, 3.0)];
        let (soup, _) = Soup::from_polylines(&[same]).unwrap();
        assert!(soup.is_empty());
    }
}
