//! A uniform bucket grid over segments: the local queries of the interface (which soup
//! segments does this short path cross?) and of the checks (which boundary edges are near
//! this one?) without scanning everything.

use glam::DVec2;

/// Segments bucketed by the cells of a uniform grid they pass through, in compressed rows
/// (`start[b]..start[b + 1]` indexes `items` for bucket `b = row * nx + col`).
///
/// A segment is listed in every bucket its closed extent meets within the indexed region
/// (rows exactly, columns within each row from the segment's x-range over that row's band,
/// widened by a relative 1e-9 of a bucket against rounding); parts outside the region are
/// not indexed, so queries must stay inside the region.
#[derive(Clone, Debug)]
pub(crate) struct SegmentIndex {
    origin: DVec2,
    cell: DVec2,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

/// A bucket grid over the box `[lo, hi]` for `items` segments of about `cell` length:
/// buckets of about `cell`, coarser where that would give more than `4 · items` buckets (a
/// curve's segments fill few of them, and every bucket costs memory and a pass), at most
/// 4096 per axis. Returns the bucket size and counts.
pub(crate) fn bucket_grid(lo: DVec2, hi: DVec2, cell: f64, items: usize) -> (DVec2, usize, usize) {
    let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
    let budget = (4 * items).max(1024) as f64;
    let cell = cell.max((size.x * size.y / budget).sqrt()).max(1e-300);
    let nx = ((size.x / cell).ceil() as usize).clamp(1, 4096);
    let ny = ((size.y / cell).ceil() as usize).clamp(1, 4096);
    (DVec2::new(size.x / nx as f64, size.y / ny as f64), nx, ny)
}

impl SegmentIndex {
    /// Indexes `segments` (`(p0, p1)` pairs) over the region `origin + [0, nx·cell.x] ×
    /// [0, ny·cell.y]`.
    pub(crate) fn new(
        segments: impl Iterator<Item = (DVec2, DVec2)> + Clone,
        origin: DVec2,
        cell: DVec2,
        nx: usize,
        ny: usize,
    ) -> SegmentIndex {
        let mut index = SegmentIndex {
            origin,
            cell,
            nx: nx.max(1),
            ny: ny.max(1),
            start: Vec::new(),
            items: Vec::new(),
        };
        let buckets = index.nx * index.ny;
        let mut count = vec![0u32; buckets + 1];
        for (p0, p1) in segments.clone() {
            index.for_each_bucket(p0, p1, |b| count[b + 1] += 1);
        }
        for b in 0..buckets {
            count[b + 1] += count[b];
        }
        let mut fill = count.clone();
        let mut items = vec![0u32; count[buckets] as usize];
        for (k, (p0, p1)) in segments.enumerate() {
            index.for_each_bucket(p0, p1, |b| {
                items[fill[b] as usize] = k as u32;
                fill[b] += 1;
            });
        }
        index.start = count;
        index.items = items;
        index
    }

    fn for_each_bucket(&self, p0: DVec2, p1: DVec2, mut f: impl FnMut(usize)) {
        let a = (p0 - self.origin) / self.cell;
        let b = (p1 - self.origin) / self.cell;
        if !(a.is_finite() && b.is_finite()) {
            return;
        }
        const PAD: f64 = 1e-9;
        let (ylo, yhi) = (a.y.min(b.y) - PAD, a.y.max(b.y) + PAD);
        let (r0, r1) = (ylo.floor(), yhi.floor());
        if r1 < 0.0 || r0 >= self.ny as f64 {
            return;
        }
        let r0 = r0.max(0.0) as usize;
        let r1 = (r1 as usize).min(self.ny - 1);
        for r in r0..=r1 {
            // The segment's x-range over the band [r, r + 1] (in bucket units).
            let (band_lo, band_hi) = (r as f64 - PAD, r as f64 + 1.0 + PAD);
            let (xlo, xhi) = if a.y == b.y {
                (a.x.min(b.x), a.x.max(b.x))
            } else {
                let x_at = |y: f64| {
                    let t = ((y - a.y) / (b.y - a.y)).clamp(0.0, 1.0);
                    a.x + t * (b.x - a.x)
                };
                let (u, v) = (x_at(band_lo), x_at(band_hi));
                (u.min(v), u.max(v))
            };
            let (c0, c1) = ((xlo - PAD).floor(), (xhi + PAD).floor());
            if c1 < 0.0 || c0 >= self.nx as f64 {
                continue;
            }
            let c0 = c0.max(0.0) as usize;
            let c1 = (c1 as usize).min(self.nx - 1);
            for c in c0..=c1 {
                f(r * self.nx + c);
            }
        }
    }

    /// The upper corner of the indexed region.
    pub(crate) fn upper_corner(&self) -> DVec2 {
        self.origin + self.cell * DVec2::new(self.nx as f64, self.ny as f64)
    }

    /// The segments listed in the buckets that the closed box `[lo, hi]` meets, each once,
    /// ascending, appended to `out` (which is cleared first).
    pub(crate) fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let a = (lo - self.origin) / self.cell;
        let b = (hi - self.origin) / self.cell;
        let clamp = |v: f64, n: usize| (v.floor().max(0.0) as usize).min(n - 1);
        let (c0, c1) = (clamp(a.x - 1e-9, self.nx), clamp(b.x + 1e-9, self.nx));
        let (r0, r1) = (clamp(a.y - 1e-9, self.ny), clamp(b.y + 1e-9, self.ny));
        for r in r0..=r1 {
            for c in c0..=c1 {
                let bucket = r * self.nx + c;
                let (s, e) = (self.start[bucket] as usize, self.start[bucket + 1] as usize);
                out.extend_from_slice(&self.items[s..e]);
            }
        }
        if r1 > r0 || c1 > c0 {
            out.sort_unstable();
            out.dedup();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_finds_every_segment_that_meets_the_box() {
        // A fan of segments of all slopes against brute force over random boxes.
        let mut segs = Vec::new();
        for k in 0..200 {
            let a = k as f64 * 0.173;
            let p0 = DVec2::new(5.0 + 3.0 * a.cos(), 5.0 + 2.0 * (1.3 * a).sin());
            let p1 = p0 + DVec2::new((2.1 * a).cos(), (0.7 * a).sin()) * (0.3 + (k % 7) as f64);
            segs.push((p0, p1));
        }
        segs.push((DVec2::new(1.0, 4.0), DVec2::new(9.0, 4.0)));
        segs.push((DVec2::new(4.0, 1.0), DVec2::new(4.0, 9.0)));
        let index = SegmentIndex::new(segs.iter().copied(), DVec2::ZERO, DVec2::splat(0.5), 20, 20);
        let mut out = Vec::new();
        for q in 0..300 {
            let c = DVec2::new((q as f64 * 0.37) % 9.5, (q as f64 * 0.61) % 9.5);
            let (lo, hi) = (c, c + DVec2::new(0.2, 0.35));
            index.query(lo, hi, &mut out);
            for (k, &(p0, p1)) in segs.iter().enumerate() {
                if meets_box(p0, p1, lo, hi) {
                    assert!(
                        out.contains(&(k as u32)),
                        "segment {k} missed for box {lo} {hi}"
                    );
                }
            }
        }
    }

    /// Exact enough for the test: the segment sampled densely.
    fn meets_box(p0: DVec2, p1: DVec2, lo: DVec2, hi: DVec2) -> bool {
        (0..=2000).any(|k| {
            let p = p0.lerp(p1, k as f64 / 2000.0);
            p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y
        })
    }
}
