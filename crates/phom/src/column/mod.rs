//! Z/2 column representations for the reduction's working column.
//!
//! A reduction keeps every finished column as a compact sorted `u32` slice and edits one
//! *working column* at a time: it loads a boundary, adds finished columns to it until its
//! pivot (largest row) is new, then drains it back to a sorted slice. [`Column`] is that
//! working column; the representations trade memory for the cost of an addition:
//!
//! - [`VecColumn`]: a sorted `Vec<u32>`; an addition is a merge, linear in both lengths.
//!   Best when columns stay short (grids: 2 to 4 entries, short chains).
//! - [`BitColumn`]: a 64-ary bit tree over all rows (bitvec-backed), as PHAT's
//!   `bit_tree_pivot_column`: an addition costs a few word operations per added entry,
//!   whatever the column's length; the pivot is found in `log64(rows)` steps. Best for long
//!   columns (large holes). It allocates `rows / 8` bytes once.

mod bit;
mod vec;

pub use bit::BitColumn;
pub use vec::VecColumn;

/// The working column of a reduction over Z/2.
///
/// Entries are row indices below the capacity given to [`Column::new`]. Sets are passed in and
/// out as strictly increasing slices.
pub trait Column {
    /// Short name used in benchmark ids, e.g. `"veccol"`.
    const NAME: &'static str;

    /// An empty column for rows below `capacity`.
    fn new(capacity: usize) -> Self;

    /// Replaces the contents with `entries` (strictly increasing).
    fn load(&mut self, entries: &[u32]);

    /// Adds `entries` (strictly increasing) over Z/2: the symmetric difference.
    fn add(&mut self, entries: &[u32]);

    /// The largest entry, `None` when the column is zero.
    fn pivot(&self) -> Option<u32>;

    /// Appends the entries to `out` in increasing order and leaves the column zero.
    fn drain_sorted(&mut self, out: &mut Vec<u32>);

    /// True when the column is zero.
    fn is_zero(&self) -> bool {
        self.pivot().is_none()
    }
}
