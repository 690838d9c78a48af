use phom::column::{BitColumn, Column, VecColumn};
use phom::{BoundaryMatrix, Diagram, reduce};
use proptest::prelude::*;

/// A random filtered 3-complex on `v` vertices: random tetrahedra and triangles with all
/// their faces, values random (with ties) and pushed up so faces never come after cofaces.
fn complex(v: usize, picks: &[(u8, [usize; 4], u8)]) -> BoundaryMatrix {
    use std::collections::BTreeMap;
    // simplex (sorted vertex list) -> value
    let mut val: BTreeMap<Vec<usize>, u8> = BTreeMap::new();
    for &(dim, verts, x) in picks {
        let mut s: Vec<usize> = verts.iter().map(|&a| a % v).collect();
        s.truncate(dim as usize + 1);
        s.sort_unstable();
        s.dedup();
        // all faces
        let k = s.len();
        for mask in 1u32..(1 << k) {
            let f: Vec<usize> = (0..k)
                .filter(|b| mask >> b & 1 == 1)
                .map(|b| s[b])
                .collect();
            let e = val.entry(f).or_insert(x);
            *e = (*e).min(x);
        }
    }
    // make values monotone: a simplex is at least as late as its faces
    let mut keys: Vec<Vec<usize>> = val.keys().cloned().collect();
    keys.sort_by_key(|s| s.len());
    for s in &keys {
        let mut m = val[s];
        if s.len() > 1 {
            for drop in 0..s.len() {
                let mut f = s.clone();
                f.remove(drop);
                m = m.max(val[&f]);
            }
        }
        val.insert(s.clone(), m);
    }
    keys.sort_by_key(|s| (val[s], s.len(), s.clone()));
    let index: BTreeMap<&Vec<usize>, u32> = keys
        .iter()
        .enumerate()
        .map(|(i, s)| (s, i as u32))
        .collect();
    let mut b = BoundaryMatrix::builder();
    for s in &keys {
        let mut faces: Vec<u32> = if s.len() == 1 {
            vec![]
        } else {
            (0..s.len())
                .map(|d| {
                    let mut f = s.clone();
                    f.remove(d);
                    index[&f]
                })
                .collect()
        };
        faces.sort_unstable();
        b.push((s.len() - 1) as u8, &faces, val[s] as f64).unwrap();
    }
    b.build()
}

fn all<C: Column>(m: &BoundaryMatrix) -> [Diagram; 2] {
    [
        Diagram::from_pairing_with_zero(m, &reduce::standard::<C>(m)),
        Diagram::from_pairing_with_zero(m, &reduce::twist::<C>(m)),
    ]
}

proptest! {
    #[test]
    fn reductions_and_columns_agree(
        v in 2usize..12,
        picks in proptest::collection::vec((1u8..=3, any::<[usize; 4]>(), 0u8..6), 1..40),
    ) {
        let m = complex(v, &picks);
        let mut ds = all::<VecColumn>(&m).to_vec();
        ds.extend(all::<BitColumn>(&m));
        for d in &ds[1..] {
            prop_assert_eq!(d, &ds[0]);
        }
        // Every column is a birth, a death or essential, exactly once.
        let p = reduce::twist::<VecColumn>(&m);
        let mut seen = vec![0u8; m.len()];
        for &(b, d) in &p.pairs {
            prop_assert!(b < d);
            prop_assert_eq!(m.dim(b as usize) + 1, m.dim(d as usize));
            seen[b as usize] += 1;
            seen[d as usize] += 1;
        }
        for &e in &p.essential {
            seen[e as usize] += 1;
        }
        prop_assert!(seen.iter().all(|&s| s == 1));
        // Euler characteristic of the whole complex = alternating sum of essential classes.
        let chi: i64 = m.dims().iter().map(|&d| if d % 2 == 0 { 1 } else { -1 }).sum();
        let ess: i64 = p.essential.iter().map(|&e| if m.dim(e as usize).is_multiple_of(2) { 1 } else { -1 }).sum();
        prop_assert_eq!(chi, ess);
        // Diagram without zero-persistence pairs = with them, minus those.
        let d = Diagram::from_pairing(&m, &p);
        let dz = Diagram::from_pairing_with_zero(&m, &p);
        let total_zero: usize = (0..4).map(|k| d.zero_persistence(k)).sum();
        prop_assert_eq!(d.intervals().len() + total_zero, dz.intervals().len());
    }
}

#[test]
fn phat_ascii_round_trips() {
    let m = complex(
        7,
        &[
            (3, [0, 1, 2, 3], 1),
            (2, [3, 4, 5, 0], 2),
            (1, [5, 6, 0, 0], 0),
        ],
    );
    let text = m.to_phat_ascii();
    let back = BoundaryMatrix::from_phat_ascii(&text).unwrap();
    assert_eq!(back.to_phat_ascii(), text);
    assert_eq!(back.dims(), m.dims());
}
