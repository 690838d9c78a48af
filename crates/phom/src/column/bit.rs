use bitvec::prelude::*;

use super::Column;

/// A column as a 64-ary tree of bit sets over all rows (PHAT's bit-tree pivot column):
/// level 0 holds one bit per row, each higher level one bit per non-zero word below it.
///
/// Flipping an entry touches at most one word per level; the pivot walks down from the
/// single top word. Memory: about `capacity / 8` bytes, allocated once.
#[derive(Clone, Debug)]
pub struct BitColumn {
    levels: Vec<BitVec<u64, Lsb0>>,
}

impl BitColumn {
    fn flip(&mut self, row: u32) {
        let mut i = row as usize;
        for level in self.levels.iter_mut() {
            let words = level.as_raw_mut_slice();
            let (w, b) = (i / 64, i % 64);
            let before = words[w];
            words[w] ^= 1u64 << b;
            if (before == 0) == (words[w] == 0) {
                return;
            }
            i = w;
        }
    }
}

impl Column for BitColumn {
    const NAME: &'static str = "bitcol";

    fn new(capacity: usize) -> Self {
        let mut levels = Vec::new();
        let mut bits = capacity.max(1);
        loop {
            levels.push(BitVec::repeat(false, bits));
            if bits <= 64 {
                break;
            }
            bits = bits.div_ceil(64);
        }
        BitColumn { levels }
    }

    fn load(&mut self, entries: &[u32]) {
        while let Some(p) = self.pivot() {
            self.flip(p);
        }
        self.add(entries);
    }

    fn add(&mut self, entries: &[u32]) {
        for &r in entries {
            self.flip(r);
        }
    }

    fn pivot(&self) -> Option<u32> {
        let mut idx = 0usize;
        for level in self.levels.iter().rev() {
            let word = level.as_raw_slice()[idx];
            if word == 0 {
                return None;
            }
            idx = idx * 64 + (63 - word.leading_zeros() as usize);
        }
        Some(idx as u32)
    }

    fn drain_sorted(&mut self, out: &mut Vec<u32>) {
        let start = out.len();
        while let Some(p) = self.pivot() {
            out.push(p);
            self.flip(p);
        }
        out[start..].reverse();
    }
}
