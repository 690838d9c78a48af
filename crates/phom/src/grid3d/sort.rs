//! Voxels sorted by (signed value, index): the total order of the filtration.
//!
//! The order is the 2D path's ([`crate::grid2d::sort::sorted_cells`]): an exact LSD radix
//! sort of `u64` keys (index in the low bits, order-preserving value bits above), ties in
//! index order. A voxel array is a flat array of values, so nothing here is 3D.

use crate::grid2d::Direction;

/// The value as it is ordered: sublevel `v`, superlevel `−v` (−0.0 taken as +0.0).
#[inline]
pub(crate) fn signed(dir: Direction, v: f64) -> f64 {
    dir.signed(v)
}

pub(crate) use crate::grid2d::sort::sorted_cells as sorted;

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
