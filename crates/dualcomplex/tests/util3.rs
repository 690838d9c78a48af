//! Helpers for the 3D tests: seeded arrays, flood fill and the Euler characteristic.

use crate::util::Rng;

/// A random array of `n` fractions with `levels` distinct values (0 = continuous), in
/// `[-0.1, 1.1]` so that raw out-of-range fractions are exercised too.
pub fn random_array(rng: &mut Rng, n: usize, levels: u64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            if levels == 0 {
                rng.unit() * 1.2 - 0.1
            } else {
                rng.below(levels) as f64 / levels as f64
            }
        })
        .collect()
}

/// A random shape with sides in `1..=max`, thin in one or two directions one time in
/// three.
pub fn random_shape(rng: &mut Rng, max: usize) -> [usize; 3] {
    let mut s = [0usize; 3].map(|_| 1 + rng.below(max as u64) as usize);
    match rng.below(6) {
        0 => s[rng.below(3) as usize] = 1,
        1 => {
            let keep = rng.below(3) as usize;
            for (u, x) in s.iter_mut().enumerate() {
                if u != keep {
                    *x = 1;
                }
            }
        }
        _ => {}
    }
    s
}

fn coords([nx, ny, _]: [usize; 3], c: usize) -> [isize; 3] {
    [
        (c % nx) as isize,
        (c / nx % ny) as isize,
        (c / nx / ny) as isize,
    ]
}

fn index([nx, ny, nz]: [usize; 3], p: [isize; 3]) -> Option<usize> {
    (p.iter().all(|&x| x >= 0)
        && (p[0] as usize) < nx
        && (p[1] as usize) < ny
        && (p[2] as usize) < nz)
        .then(|| (p[2] as usize * ny + p[1] as usize) * nx + p[0] as usize)
}

/// Components of the voxels with `keep[c] == want`, 26-connected when `all`, else
/// 6-connected, not counting those that touch the border when `skip_border`.
fn count(shape: [usize; 3], keep: &[bool], want: bool, all: bool, skip_border: bool) -> usize {
    let n = keep.len();
    let mut seen = vec![false; n];
    let mut comps = 0;
    for s in 0..n {
        if seen[s] || keep[s] != want {
            continue;
        }
        let mut stack = vec![s];
        seen[s] = true;
        let mut border = false;
        while let Some(c) = stack.pop() {
            let p = coords(shape, c);
            border |= (0..3).any(|u| p[u] == 0 || p[u] == shape[u] as isize - 1);
            for dz in -1..=1isize {
                for dy in -1..=1isize {
                    for dx in -1..=1isize {
                        let off = (dx != 0) as u8 + (dy != 0) as u8 + (dz != 0) as u8;
                        if off == 0 || (!all && off > 1) {
                            continue;
                        }
                        if let Some(d) = index(shape, [p[0] + dx, p[1] + dy, p[2] + dz])
                            && !seen[d]
                            && keep[d] == want
                        {
                            seen[d] = true;
                            stack.push(d);
                        }
                    }
                }
            }
        }
        if !(skip_border && border) {
            comps += 1;
        }
    }
    comps
}

/// Euler characteristic of the retained set: for the T-construction (`corners`) the union
/// of closed retained cubes (V − E + F − C over the cells of the grid incident to a retained
/// voxel), for the V-construction the complex of retained voxel centres.
pub fn euler(shape: [usize; 3], keep: &[bool], corners: bool) -> i64 {
    let [nx, ny, nz] = shape;
    let r = |p: [isize; 3]| index(shape, p).is_some_and(|c| keep[c]);
    let mut chi = 0i64;
    if corners {
        for c in 0..=nz as isize {
            for b in 0..=ny as isize {
                for a in 0..=nx as isize {
                    for t in 0..8usize {
                        let p = [a, b, c];
                        if (0..3).any(|u| t >> u & 1 == 1 && p[u] >= shape[u] as isize) {
                            continue;
                        }
                        // Incident voxels p - δ for δ ⊆ !t.
                        let present = (0..8usize).filter(|d| d & t == 0).any(|d| {
                            r([
                                a - (d & 1) as isize,
                                b - (d >> 1 & 1) as isize,
                                c - (d >> 2 & 1) as isize,
                            ])
                        });
                        if present {
                            chi += if t.count_ones() % 2 == 0 { 1 } else { -1 };
                        }
                    }
                }
            }
        }
    } else {
        for c in 0..nz as isize {
            for b in 0..ny as isize {
                for a in 0..nx as isize {
                    for t in 0..8usize {
                        let all = (0..8usize).filter(|d| d & !t == 0).all(|d| {
                            r([
                                a + (d & 1) as isize,
                                b + (d >> 1 & 1) as isize,
                                c + (d >> 2 & 1) as isize,
                            ])
                        });
                        if all {
                            chi += if t.count_ones() % 2 == 0 { 1 } else { -1 };
                        }
                    }
                }
            }
        }
    }
    chi
}

/// `[b0, b1, b2]` of the voxels with fraction `>= t` by flood fill and the Euler
/// characteristic: b0 retained components, b2 void components that do not touch the border
/// (connectivities swapped between the T- and V-constructions), b1 = b0 + b2 − χ.
pub fn flood_betti3(shape: [usize; 3], f: &[f64], t: f64, corners: bool) -> [usize; 3] {
    let keep: Vec<bool> = f.iter().map(|&v| v >= t).collect();
    let b0 = count(shape, &keep, true, corners, false);
    let b2 = count(shape, &keep, false, !corners, true);
    let chi = euler(shape, &keep, corners);
    let b1 = b0 as i64 + b2 as i64 - chi;
    assert!(b1 >= 0, "negative b1 at t = {t}");
    [b0, b1 as usize, b2]
}
