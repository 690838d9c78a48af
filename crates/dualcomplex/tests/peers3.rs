//! GUDHI's `CubicalComplex` and CubicalRipser on 3D arrays of `−fraction` (sublevel, exact)
//! must give our finite pairs and essential classes: the T-construction
//! (`top_dimensional_cells=`, `computePH_T`) against the fast path, the V-construction
//! (`vertices=`, `computePH`) against the reduction of [`Construction3::V`]. Both peers drop
//! zero-length pairs, as we do; CubicalRipser's essential death is DBL_MAX.

use std::process::Command;

use dualcomplex::{Construction3, Method3};

use crate::util::Rng;
use crate::util3::{random_array, random_shape};

const SCRIPT: &str = r#"
import sys
import numpy as np
import gudhi
import cripser
for line in open(sys.argv[1]):
    w = line.split()
    g, nx, ny, nz = int(w[0]), int(w[1]), int(w[2]), int(w[3])
    f = np.array([float(x) for x in w[4:]], dtype=np.float64).reshape(nz, ny, nx)
    for name, top in (("gt", True), ("gv", False)):
        cc = gudhi.CubicalComplex(top_dimensional_cells=-f) if top else gudhi.CubicalComplex(vertices=-f)
        cc.compute_persistence(homology_coeff_field=2)
        for dim in (0, 1, 2):
            for b, d in cc.persistence_intervals_in_dimension(dim):
                print(g, name, dim, repr(float(b) + 0.0), repr(float(d) + 0.0))
    for name, ph in (("ct", cripser.computePH_T(-f, maxdim=2)), ("cv", cripser.computePH(-f, maxdim=2))):
        for row in ph:
            d = float(row[2]) + 0.0
            d = float("inf") if d >= 1e308 else d
            print(g, name, int(row[0]), repr(float(row[1]) + 0.0), repr(d))
"#;

fn peers_required() -> bool {
    std::env::var("VFMESH_REQUIRE_PEERS").is_ok_and(|v| v == "1")
}

type Values = Vec<(u8, f64, Option<f64>)>;

fn sorted(mut v: Values) -> Values {
    v.sort_by(|a, b| {
        a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(
            a.2.unwrap_or(f64::INFINITY)
                .total_cmp(&b.2.unwrap_or(f64::INFINITY)),
        )
    });
    v
}

#[test]
fn gudhi_and_cubical_ripser_agree_in_3d() {
    let mut rng = Rng::new(2025);
    let mut arrays: Vec<([usize; 3], Vec<f64>)> = Vec::new();
    for g in 0..300usize {
        let shape = random_shape(&mut rng, if g % 10 == 0 { 16 } else { 8 });
        let levels = [0, 2, 3, 5, 1, 4][g % 6];
        arrays.push((
            shape,
            random_array(&mut rng, shape.iter().product(), levels),
        ));
    }
    // Constant arrays, and a smooth field with a little noise.
    for shape in [[1, 1, 1], [3, 1, 4], [5, 5, 5]] {
        arrays.push((shape, vec![0.5; shape.iter().product()]));
    }
    let smooth: Vec<f64> = (0..20 * 18 * 16)
        .map(|c| {
            let (x, y, z) = (
                (c % 20) as f64 / 3.0,
                (c / 20 % 18) as f64 / 2.5,
                (c / 360) as f64 / 2.0,
            );
            0.5 + 0.3 * x.sin() * y.cos() * z.sin() + 0.02 * rng.unit()
        })
        .collect();
    arrays.push(([20, 18, 16], smooth));
    let dir = std::env::temp_dir().join(format!("vfmesh-peers3-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("arrays.txt");
    let mut text = String::new();
    for (g, (s, f)) in arrays.iter().enumerate() {
        text.push_str(&format!("{g} {} {} {}", s[0], s[1], s[2]));
        for v in f {
            text.push_str(&format!(" {v:?}"));
        }
        text.push('\n');
    }
    std::fs::write(&input, text).unwrap();
    let out = Command::new("python3")
        .arg("-c")
        .arg(SCRIPT)
        .arg(&input)
        .output();
    let _ = std::fs::remove_dir_all(&dir);
    let out = match out {
        Ok(o) if o.status.success() => o,
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            if peers_required() {
                panic!("VFMESH_REQUIRE_PEERS=1 but python3 + gudhi + cripser failed: {why}");
            }
            eprintln!(
                "\n********\nSKIPPED the 3D GUDHI/CubicalRipser cross-check: python3 with gudhi, \
                 cripser and numpy is not available ({why}).\nInstall with `pip install gudhi \
                 cripser numpy`; CI sets VFMESH_REQUIRE_PEERS=1 and fails instead.\n********\n"
            );
            return;
        }
    };
    let names = ["gt", "gv", "ct", "cv"];
    let mut theirs: Vec<[Values; 4]> = vec![Default::default(); arrays.len()];
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let g: usize = w[0].parse().unwrap();
        let m = names.iter().position(|&n| n == w[1]).unwrap();
        let dim: u8 = w[2].parse().unwrap();
        let b: f64 = w[3].parse().unwrap();
        let d: f64 = w[4].parse().unwrap();
        theirs[g][m].push((dim, b, d.is_finite().then_some(d)));
    }
    let total: usize = theirs.iter().flatten().map(Vec::len).sum();
    assert!(
        total >= 4 * arrays.len(),
        "the peers printed too few intervals"
    );
    let mut features = [0usize; 3];
    for (g, (shape, f)) in arrays.iter().enumerate() {
        let t = dualcomplex::persistence3_of(*shape, f)
            .unwrap()
            .inner()
            .values();
        let v = dualcomplex::persistence3_with(*shape, f, Method3::Reduction(Construction3::V))
            .unwrap()
            .inner()
            .values();
        for (dim, _, _) in &t {
            features[*dim as usize] += 1;
        }
        let (t, v) = (sorted(t), sorted(v));
        for (m, ours) in [(0, &t), (1, &v), (2, &t), (3, &v)] {
            assert_eq!(
                ours,
                &sorted(theirs[g][m].clone()),
                "array {g} ({shape:?}) against {}: {f:?}",
                names[m]
            );
        }
    }
    // The arrays exercise every dimension.
    assert!(features.iter().all(|&c| c > 50), "{features:?}");
}
