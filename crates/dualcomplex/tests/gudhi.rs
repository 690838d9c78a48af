//! GUDHI's `CubicalComplex(top_dimensional_cells=−fraction)` (the T-construction, sublevel of
//! `−fraction`, exact) must give our finite pairs and essential classes.

use std::process::Command;

use crate::util::{Rng, random_grid};

const SCRIPT: &str = r#"
import sys
import numpy as np
import gudhi
for line in open(sys.argv[1]):
    w = line.split()
    g, nx, ny = int(w[0]), int(w[1]), int(w[2])
    f = np.array([float(x) for x in w[3:]], dtype=np.float64).reshape(ny, nx)
    cc = gudhi.CubicalComplex(top_dimensional_cells=-f)
    cc.compute_persistence(homology_coeff_field=2)
    for dim in (0, 1):
        for b, d in cc.persistence_intervals_in_dimension(dim):
            print(g, dim, repr(float(b)), repr(float(d)))
"#;

#[test]
fn gudhi_cubical_complex_agrees() {
    let mut rng = Rng::new(2024);
    let mut grids = Vec::new();
    for g in 0..60usize {
        let (nx, ny) = match g % 6 {
            0 => (1 + rng.below(12) as usize, 1),
            1 => (1, 1 + rng.below(12) as usize),
            _ => (1 + rng.below(20) as usize, 1 + rng.below(16) as usize),
        };
        let levels = [0, 2, 3, 5, 1][g % 5];
        grids.push((nx, ny, random_grid(&mut rng, nx, ny, levels)));
    }
    // Two larger ones: noise, and a smooth field with a little noise.
    grids.push((128, 96, random_grid(&mut rng, 128, 96, 0)));
    let smooth: Vec<f64> = (0..160 * 150)
        .map(|c| {
            let (x, y) = ((c % 160) as f64 / 9.0, (c / 160) as f64 / 7.0);
            0.5 + 0.3 * x.sin() * y.cos() + 0.01 * rng.unit()
        })
        .collect();
    grids.push((160, 150, smooth));
    let dir = std::env::temp_dir().join(format!("vfmesh-gudhi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("grids.txt");
    let mut text = String::new();
    for (g, (nx, ny, f)) in grids.iter().enumerate() {
        text.push_str(&format!("{g} {nx} {ny}"));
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
            peers::missing("python3 with gudhi and numpy", &why);
            return;
        }
    };
    let mut theirs: Vec<Vec<(u8, f64, Option<f64>)>> = vec![Vec::new(); grids.len()];
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let g: usize = w[0].parse().unwrap();
        let dim: u8 = w[1].parse().unwrap();
        let b: f64 = w[2].parse().unwrap();
        let d: f64 = w[3].parse().unwrap();
        theirs[g].push((dim, b, d.is_finite().then_some(d)));
    }
    assert!(
        theirs.iter().map(Vec::len).sum::<usize>() >= grids.len(),
        "GUDHI printed no intervals"
    );
    let key = |a: &(u8, f64, Option<f64>), b: &(u8, f64, Option<f64>)| {
        a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(
            a.2.unwrap_or(f64::INFINITY)
                .total_cmp(&b.2.unwrap_or(f64::INFINITY)),
        )
    };
    for (g, (nx, ny, f)) in grids.iter().enumerate() {
        let ours = dualcomplex::persistence_of(*nx, *ny, f).unwrap();
        let mut ours: Vec<(u8, f64, Option<f64>)> = ours.inner().values();
        // GUDHI drops zero-length pairs by default, as we do.
        let mut t = theirs[g].clone();
        ours.sort_by(key);
        t.sort_by(key);
        assert_eq!(ours, t, "grid {g} ({nx} x {ny}): {f:?}");
    }
}
