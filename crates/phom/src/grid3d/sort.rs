//! Voxels sorted by (signed value, index): the total order of the filtration.
//!
//! The same exact LSD radix sort as the 2D path (kept separate so the two can evolve apart):
//! `u64` keys hold the voxel index in the low `b` bits (`b` = bits needed for `n` voxels) and
//! the top `64 − b` order-preserving bits of the signed value above it. A stable radix sort
//! on the value part keeps equal parts in index order; the rare runs of equal parts whose
//! full values differ are re-sorted by full value. A few `O(n)` passes, 16 bytes per voxel
//! while it runs.

use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

use crate::grid2d::Direction;

/// The value as it is ordered: sublevel `v`, superlevel `−v`; `+ 0.0` maps −0.0 to +0.0 so
/// that equal values get equal keys. Negation is exact.
#[inline]
pub(crate) fn signed(dir: Direction, v: f64) -> f64 {
    match dir {
        Direction::Sublevel => v + 0.0,
        Direction::Superlevel => -v + 0.0,
    }
}

/// Maps an f64 (not NaN, not −0.0) to a u64 with the same order.
#[inline]
fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// Voxel indices sorted by (signed value, index).
pub(crate) fn sorted(values: &[f64], dir: Direction) -> Vec<u32> {
    let b = (usize::BITS - values.len().saturating_sub(1).leading_zeros()).max(1);
    let low = (1u64 << b) - 1;
    let full = |i: u32| ordered_bits(signed(dir, values[i as usize]));
    let keys: Vec<u64> = values
        .par_iter()
        .enumerate()
        .map(|(i, &v)| (ordered_bits(signed(dir, v)) & !low) | i as u64)
        .collect();
    let mut keys = radix_sort_above(keys, b);
    keys.par_chunk_by_mut(|x, y| x >> b == y >> b)
        .for_each(|run| {
            if run.len() < 2 {
                return;
            }
            let first = full((run[0] & low) as u32);
            if run.iter().any(|&k| full((k & low) as u32) != first) {
                // Indices are increasing within the run, so ties stay in index order.
                run.sort_by_cached_key(|&k| (full((k & low) as u32), k & low));
            }
        });
    keys.into_par_iter().map(|k| (k & low) as u32).collect()
}

/// Stable LSD radix sort of `keys` by their bits from `from` up (11-bit digits; a digit that
/// is the same for all keys is skipped). Histograms and scatters run in parallel over fixed
/// chunks, each writing its own disjoint ranges: the result is the unique stable order
/// whatever the thread count.
fn radix_sort_above(keys: Vec<u64>, from: u32) -> Vec<u64> {
    const BITS: u32 = 11;
    const RADIX: usize = 1 << BITS;
    const CHUNK: usize = 1 << 16;
    let n = keys.len();
    let digits: Vec<(u32, u32)> = (from..64)
        .step_by(BITS as usize)
        .map(|shift| (shift, BITS.min(64 - shift)))
        .collect();
    let mut src: Vec<AtomicU64> = keys.into_par_iter().map(AtomicU64::new).collect();
    let mut dst: Vec<AtomicU64> = (0..n).into_par_iter().map(|_| AtomicU64::new(0)).collect();
    for &(shift, bits) in &digits {
        let digit = |k: u64| ((k >> shift) & ((1 << bits) - 1)) as usize;
        let hist: Vec<Vec<usize>> = src
            .par_chunks(CHUNK)
            .map(|c| {
                let mut h = vec![0usize; RADIX];
                for k in c {
                    h[digit(k.load(Relaxed))] += 1;
                }
                h
            })
            .collect();
        let mut total = vec![0usize; RADIX];
        for h in &hist {
            for (t, &x) in total.iter_mut().zip(h) {
                *t += x;
            }
        }
        if total.contains(&n) {
            continue; // every key has this digit
        }
        let mut starts = hist;
        let mut base = 0usize;
        for r in 0..RADIX {
            for h in starts.iter_mut() {
                let count = h[r];
                h[r] = base;
                base += count;
            }
        }
        src.par_chunks(CHUNK)
            .zip(starts.into_par_iter())
            .for_each(|(c, mut at)| {
                for k in c {
                    let k = k.load(Relaxed);
                    let d = digit(k);
                    dst[at[d]].store(k, Relaxed);
                    at[d] += 1;
                }
            });
        std::mem::swap(&mut src, &mut dst);
    }
    drop(dst);
    src.into_par_iter().map(AtomicU64::into_inner).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn splitmix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    #[test]
    fn radix_sort_matches_a_comparison_sort() {
        let mut state = 3;
        for &n in &[1usize, 2, 5, 1000, 70_000, 150_001] {
            let values: Vec<f64> = (0..n)
                .map(|_| {
                    let r = splitmix(&mut state);
                    match r % 5 {
                        0 => 0.5,
                        1 => 0.5f64.next_up(),
                        2 => -0.0,
                        3 => f64::NEG_INFINITY,
                        _ => (r >> 11) as f64 / (1u64 << 53) as f64,
                    }
                })
                .collect();
            for dir in [Direction::Sublevel, Direction::Superlevel] {
                let mut want: Vec<u32> = (0..n as u32).collect();
                want.sort_by(|&a, &b| {
                    signed(dir, values[a as usize])
                        .total_cmp(&signed(dir, values[b as usize]))
                        .then(a.cmp(&b))
                });
                assert_eq!(sorted(&values, dir), want, "n = {n}, {dir:?}");
            }
        }
    }
}
