use dualcomplex::{Construction, Filtration, Method, Ordinals, VfDiagram};
use phom::Algorithm;
use phom::column::{BitColumn, Column, VecColumn};

/// A tiny seeded generator (xorshift64*), so tests need no clock and no extra crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random `nx × ny` grid with `levels` distinct values (0 = continuous), fractions in
/// `[-0.1, 1.1]` so that raw out-of-range fractions are exercised too.
pub fn random_grid(rng: &mut Rng, nx: usize, ny: usize, levels: u64) -> Vec<f64> {
    (0..nx * ny)
        .map(|_| {
            if levels == 0 {
                rng.unit() * 1.2 - 0.1
            } else {
                rng.below(levels) as f64 / levels as f64
            }
        })
        .collect()
}

/// Every way this crate can compute the diagram of the union of closed retained squares.
pub fn all_corner_connected(nx: usize, ny: usize, f: &[f64]) -> Vec<(String, VfDiagram)> {
    let mut out = vec![(
        "union-find".to_string(),
        dualcomplex::persistence_with(nx, ny, f, Method::UnionFind).unwrap(),
    )];
    let ord = Ordinals::new(nx, ny, f).unwrap();
    for c in [Construction::Note, Construction::T] {
        let fil = Filtration::new(&ord, c).unwrap();
        for alg in [Algorithm::Standard, Algorithm::Twist] {
            out.push(run::<VecColumn>(&fil, &ord, alg));
            out.push(run::<BitColumn>(&fil, &ord, alg));
        }
    }
    out
}

pub fn run<C: Column>(fil: &Filtration, ord: &Ordinals, alg: Algorithm) -> (String, VfDiagram) {
    (
        format!("{}/{}/{}", fil.construction().name(), alg.name(), C::NAME),
        dualcomplex::reduce::<C>(fil, ord, alg),
    )
}

/// Betti numbers of the retained set at `t` by flood fill: retained components (8-connected
/// when `corners`, else 4-connected) and holes = void components (4-connected when
/// `corners`, else 8-connected) that do not touch the grid border.
pub fn flood_betti(nx: usize, ny: usize, f: &[f64], t: f64, corners: bool) -> [usize; 2] {
    let retained: Vec<bool> = f.iter().map(|&v| v >= t).collect();
    let count = |want: bool, eight: bool, skip_border: bool| {
        let mut seen = vec![false; nx * ny];
        let mut comps = 0;
        for s in 0..nx * ny {
            if seen[s] || retained[s] != want {
                continue;
            }
            let mut stack = vec![s];
            seen[s] = true;
            let mut border = false;
            while let Some(c) = stack.pop() {
                let (i, j) = ((c % nx) as isize, (c / nx) as isize);
                border |= i == 0 || j == 0 || i == nx as isize - 1 || j == ny as isize - 1;
                for dj in -1..=1isize {
                    for di in -1..=1isize {
                        if (di == 0 && dj == 0) || (!eight && di != 0 && dj != 0) {
                            continue;
                        }
                        let (a, b) = (i + di, j + dj);
                        if a < 0 || b < 0 || a >= nx as isize || b >= ny as isize {
                            continue;
                        }
                        let d = b as usize * nx + a as usize;
                        if !seen[d] && retained[d] == want {
                            seen[d] = true;
                            stack.push(d);
                        }
                    }
                }
            }
            if !(skip_border && border) {
                comps += 1;
            }
        }
        comps
    };
    [count(true, corners, false), count(false, !corners, true)]
}

/// V − E + F of the union of the closed retained squares at `t`.
pub fn euler(nx: usize, ny: usize, f: &[f64], t: f64) -> i64 {
    let r = |i: isize, j: isize| {
        i >= 0
            && j >= 0
            && i < nx as isize
            && j < ny as isize
            && f[j as usize * nx + i as usize] >= t
    };
    let (mut v, mut e, mut faces) = (0i64, 0i64, 0i64);
    for b in 0..=ny as isize {
        for a in 0..=nx as isize {
            if r(a - 1, b - 1) || r(a, b - 1) || r(a - 1, b) || r(a, b) {
                v += 1;
            }
            if a < nx as isize && (r(a, b - 1) || r(a, b)) {
                e += 1; // horizontal edge from node (a, b)
            }
            if b < ny as isize && (r(a - 1, b) || r(a, b)) {
                e += 1; // vertical edge from node (a, b)
            }
            if a < nx as isize && b < ny as isize && r(a, b) {
                faces += 1;
            }
        }
    }
    v - e + faces
}

/// The distinct fractions of a grid, decreasing (every threshold where the stage changes).
pub fn thresholds(f: &[f64]) -> Vec<f64> {
    let mut t: Vec<f64> = f.iter().map(|v| v + 0.0).collect();
    t.sort_by(|a, b| b.total_cmp(a));
    t.dedup();
    t
}
