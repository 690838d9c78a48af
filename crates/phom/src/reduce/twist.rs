use crate::BoundaryMatrix;
use crate::column::Column;

use super::{Pairing, Reduced};

/// The twist reduction (clearing): dimensions from the highest down, each left to right; once
/// a column of dimension `d` has pivot `r`, column `r` (dimension `d − 1`) is a birth and
/// reduces to zero, so it is skipped.
///
/// # Examples
/// ```
/// use phom::{BoundaryMatrix, column::BitColumn, reduce};
/// let m = BoundaryMatrix::from_phat_ascii("0\n0\n0\n1 0 1\n1 1 2\n1 0 2\n2 3 4 5\n")?;
/// let p = reduce::twist::<BitColumn>(&m);
/// assert_eq!(p.pairs, vec![(1, 3), (2, 4), (5, 6)]);
/// assert_eq!(p.essential, vec![0]);
/// # Ok::<(), phom::Error>(())
/// ```
pub fn twist<C: Column>(m: &BoundaryMatrix) -> Pairing {
    let mut red = Reduced::new(m.len());
    let mut work = C::new(m.len());
    let dims = m.dims();
    for d in (1..=m.max_dim()).rev() {
        for j in 0..m.len() {
            if dims[j] != d || red.is_pivot(j) {
                continue;
            }
            red.reduce_column(m, j, &mut work);
        }
    }
    red.into_pairing()
}
