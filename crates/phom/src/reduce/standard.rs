use crate::BoundaryMatrix;
use crate::column::Column;

use super::{Pairing, Reduced};

/// The standard reduction: each column left to right, adding earlier reduced columns with the
/// same pivot until its pivot is new or it is zero.
///
/// # Examples
/// ```
/// use phom::{BoundaryMatrix, column::VecColumn, reduce};
/// // A filled triangle: vertices 0, 1, 2, edges 3 = {0,1}, 4 = {1,2}, 5 = {0,2}, face 6.
/// let m = BoundaryMatrix::from_phat_ascii("0\n0\n0\n1 0 1\n1 1 2\n1 0 2\n2 3 4 5\n")?;
/// let p = reduce::standard::<VecColumn>(&m);
/// assert_eq!(p.pairs, vec![(1, 3), (2, 4), (5, 6)]);
/// assert_eq!(p.essential, vec![0]);
/// # Ok::<(), phom::Error>(())
/// ```
pub fn standard<C: Column>(m: &BoundaryMatrix) -> Pairing {
    let mut red = Reduced::new(m.len());
    let mut work = C::new(m.len());
    for j in 0..m.len() {
        red.reduce_column(m, j, &mut work);
    }
    red.into_pairing()
}
