use phom::column::{BitColumn, VecColumn};
use phom::{BoundaryMatrix, Diagram, reduce};

/// Betti numbers of the full complex: essential classes per dimension, by every reduction.
fn betti(m: &BoundaryMatrix) -> Vec<usize> {
    let ds = [
        Diagram::from_pairing(m, &reduce::standard::<VecColumn>(m)),
        Diagram::from_pairing(m, &reduce::twist::<VecColumn>(m)),
        Diagram::from_pairing(m, &reduce::standard::<BitColumn>(m)),
        Diagram::from_pairing(m, &reduce::twist::<BitColumn>(m)),
    ];
    for d in &ds[1..] {
        assert_eq!(d, &ds[0]);
    }
    (0..ds[0].dims() as u8)
        .map(|k| ds[0].essential(k).len())
        .collect()
}

/// The matrix of a simplicial complex given by its top simplices (all faces added, ordered
/// by dimension then lexicographically; value = dimension).
fn closure(top: &[Vec<usize>]) -> BoundaryMatrix {
    use std::collections::BTreeSet;
    let mut all: BTreeSet<(usize, Vec<usize>)> = BTreeSet::new();
    for s in top {
        let k = s.len();
        for mask in 1u32..(1 << k) {
            let f: Vec<usize> = (0..k)
                .filter(|b| mask >> b & 1 == 1)
                .map(|b| s[b])
                .collect();
            all.insert((f.len(), f));
        }
    }
    let list: Vec<Vec<usize>> = all.into_iter().map(|(_, s)| s).collect();
    let index = |f: &Vec<usize>| list.iter().position(|s| s == f).unwrap() as u32;
    let mut b = BoundaryMatrix::builder();
    for s in &list {
        let mut faces: Vec<u32> = if s.len() == 1 {
            vec![]
        } else {
            (0..s.len())
                .map(|d| {
                    let mut f = s.clone();
                    f.remove(d);
                    index(&f)
                })
                .collect()
        };
        faces.sort_unstable();
        b.push((s.len() - 1) as u8, &faces, (s.len() - 1) as f64)
            .unwrap();
    }
    b.build()
}

#[test]
fn sphere_has_betti_1_0_1() {
    // Boundary of a tetrahedron.
    let m = closure(&[vec![0, 1, 2], vec![0, 1, 3], vec![0, 2, 3], vec![1, 2, 3]]);
    assert_eq!(betti(&m), vec![1, 0, 1]);
}

#[test]
fn torus_has_betti_1_2_1() {
    // The 7-vertex (Möbius–Császár) torus.
    let tri = [
        [0, 1, 3],
        [1, 2, 4],
        [2, 3, 5],
        [3, 4, 6],
        [4, 5, 0],
        [5, 6, 1],
        [6, 0, 2],
        [0, 3, 2],
        [1, 4, 3],
        [2, 5, 4],
        [3, 6, 5],
        [4, 0, 6],
        [5, 1, 0],
        [6, 2, 1],
    ];
    let top: Vec<Vec<usize>> = tri
        .iter()
        .map(|t| {
            let mut v = t.to_vec();
            v.sort_unstable();
            v
        })
        .collect();
    let m = closure(&top);
    assert_eq!(betti(&m), vec![1, 2, 1]);
}

/// Each PHAT ASCII fixture names its expected Betti numbers in a `# betti:` comment.
#[test]
fn phat_fixtures_have_their_betti_numbers() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "txt") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let want: Vec<usize> = text
            .lines()
            .find_map(|l| l.strip_prefix("# betti:"))
            .expect("a `# betti:` line")
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        let m = BoundaryMatrix::from_phat_ascii(&text).unwrap();
        assert_eq!(betti(&m), want, "{}", path.display());
        n += 1;
    }
    assert!(n > 0, "no fixtures in {}", dir.display());
}
