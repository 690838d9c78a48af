//! Tables of one voxel's closed cube: its 26 neighbours, its 8 vertices and 12 edges, and
//! which neighbours each of them touches.
//!
//! A neighbour at offset `(dx, dy, dz) ∈ {−1, 0, 1}³` has *position* `(dx + 1) + 3 (dy + 1)
//! + 9 (dz + 1)` (13 is the voxel itself); a set of neighbours is a 27-bit mask. Vertex `v`
//! of the cube is the corner `x + (v & 1, v >> 1 & 1, v >> 2 & 1)`; edge `(d, t)` has base
//! vertex `d` (axis bits, bit `t` clear) and type `t`.

/// Position of the voxel itself.
pub(crate) const CENTRE: u32 = 13;

/// Position of offset `(dx, dy, dz)`.
const fn position(dx: i32, dy: i32, dz: i32) -> u32 {
    ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1)) as u32
}

/// Mask of the voxels `x + d − δ` for `δ ⊆ free` (the voxels incident to the cell of base
/// vertex `x + d` whose type is the complement of `free`), without the voxel itself.
const fn incident(d: u32, free: u32) -> u32 {
    let mut mask = 0u32;
    let mut delta = 0u32;
    while delta < 8 {
        if delta & !free == 0 {
            let dx = (d & 1) as i32 - (delta & 1) as i32;
            let dy = (d >> 1 & 1) as i32 - (delta >> 1 & 1) as i32;
            let dz = (d >> 2 & 1) as i32 - (delta >> 2 & 1) as i32;
            mask |= 1 << position(dx, dy, dz);
        }
        delta += 1;
    }
    mask & !(1 << CENTRE)
}

/// For each cube vertex, the neighbours that touch it.
pub(crate) const VERTEX: [u32; 8] = {
    let mut out = [0u32; 8];
    let mut v = 0;
    while v < 8 {
        out[v] = incident(v as u32, 7);
        v += 1;
    }
    out
};

/// One edge of the cube.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edge {
    /// Base vertex bits.
    pub d: u32,
    /// Type (1, 2 or 4).
    pub t: u32,
    /// Its two vertices.
    pub a: u8,
    pub b: u8,
    /// The neighbours that touch it.
    pub touch: u32,
}

/// The 12 edges of the cube in filtration order within the voxel: by `(d, t)`.
pub(crate) const EDGES: [Edge; 12] = {
    let mut out = [Edge {
        d: 0,
        t: 0,
        a: 0,
        b: 0,
        touch: 0,
    }; 12];
    let mut k = 0;
    let mut d = 0u32;
    while d < 8 {
        let mut u = 0;
        while u < 3 {
            let t = 1u32 << u;
            if d & t == 0 {
                out[k] = Edge {
                    d,
                    t,
                    a: d as u8,
                    b: (d | t) as u8,
                    touch: incident(d, !t & 7),
                };
                k += 1;
            }
            u += 1;
        }
        d += 1;
    }
    out
};

/// The 26 neighbours as (position, offset `(dx, dy, dz)`).
pub(crate) const NEIGHBOURS: [(u32, [i32; 3]); 26] = {
    let mut out = [(0u32, [0i32; 3]); 26];
    let mut k = 0;
    let mut dz = -1;
    while dz <= 1 {
        let mut dy = -1;
        while dy <= 1 {
            let mut dx = -1;
            while dx <= 1 {
                if !(dx == 0 && dy == 0 && dz == 0) {
                    out[k] = (position(dx, dy, dz), [dx, dy, dz]);
                    k += 1;
                }
                dx += 1;
            }
            dy += 1;
        }
        dz += 1;
    }
    out
};

/// The cells of a closed cube in key order: `(δ, t)` for `δ ∩ t = ∅`, by (dimension, δ, t).
pub(crate) const CELLS: [(u8, u8); 27] = {
    let mut out = [(0u8, 0u8); 27];
    let mut k = 0;
    let mut dim = 0;
    while dim <= 3 {
        let mut d = 0u8;
        while d < 8 {
            let mut t = 0u8;
            while t < 8 {
                if d & t == 0 && t.count_ones() == dim {
                    out[k] = (d, t);
                    k += 1;
                }
                t += 1;
            }
            d += 1;
        }
        dim += 1;
    }
    out
};

/// `CODE[δ * 8 + t]`: the position of `(δ, t)` in [`CELLS`] (`u8::MAX` when `δ ∩ t ≠ ∅`).
pub(crate) const CODE: [u8; 64] = {
    let mut out = [u8::MAX; 64];
    let mut k = 0;
    while k < 27 {
        let (d, t) = CELLS[k];
        out[d as usize * 8 + t as usize] = k as u8;
        k += 1;
    }
    out
};

/// `TOUCH[δ * 8 + t]`: the neighbours incident to the cube's cell `(δ, t)` (base vertex
/// `x + δ`, type `t`). The cell enters with the voxel iff none of them entered before it.
pub(crate) const TOUCH: [u32; 64] = {
    let mut out = [0u32; 64];
    let mut d = 0u32;
    while d < 8 {
        let mut t = 0u32;
        while t < 8 {
            if d & t == 0 {
                out[(d * 8 + t) as usize] = incident(d, !t & 7);
            }
            t += 1;
        }
        d += 1;
    }
    out
};

/// True when the cube's cell `(δ, t)` enters with the voxel, given its earlier neighbours.
#[inline]
pub(crate) fn enters(earlier: u32, d: u32, t: u32) -> bool {
    earlier & TOUCH[(d * 8 + t) as usize] == 0
}

/// `OLDEST[δ * 8 + t]` for an edge `(δ, t)` of the cube: the older (smaller code) of the
/// two faces of the cube that contain it, `(δ & !u, t | u)` for the axes `u ∉ t`.
///
/// When the edge enters with the voxel, so do both (their incident voxels are among the
/// edge's), while its two other cofaces have no incident voxel but later ones: this face is
/// the edge's oldest coface.
const OLDEST: [(u8, u8); 64] = {
    let mut out = [(0u8, 0u8); 64];
    let mut k = 0;
    while k < 12 {
        let (d, t) = (EDGES[k].d, EDGES[k].t);
        let mut best = (u8::MAX, u8::MAX);
        let mut code = u8::MAX;
        let mut u = 0;
        while u < 3 {
            let a = 1u32 << u;
            if t & a == 0 {
                let (fd, fs) = (d & !a, t | a);
                let c = CODE[(fd * 8 + fs) as usize];
                if c < code {
                    code = c;
                    best = (fd as u8, fs as u8);
                }
            }
            u += 1;
        }
        out[(d * 8 + t) as usize] = best;
        k += 1;
    }
    out
};

/// The edges of face `(δ, s)` of the cube, in the order of `Cubes::edges_of`.
#[inline]
pub(crate) fn face_edges(d: u32, s: u32) -> [(u32, u32); 4] {
    let lo = s & s.wrapping_neg();
    let hi = s ^ lo;
    [(d, hi), (d | lo, hi), (d, lo), (d | hi, lo)]
}

/// The edge with which the cube's face `(δ, s)`, entering with the voxel, forms an apparent
/// pair (the face's youngest edge, whose oldest coface it is), and its number in
/// [`face_edges`]; `None` when there is none.
///
/// The youngest edge of the face is the one of largest code among those entering with the
/// voxel (the others entered earlier); if none enters with it, the youngest is an earlier
/// voxel's edge, whose oldest coface is that voxel's, so there is no apparent pair.
#[inline]
pub(crate) fn apparent_edge(earlier: u32, d: u32, s: u32) -> Option<(u32, u32, usize)> {
    let mut best: Option<(u32, u32, usize)> = None;
    let mut code = 0u8;
    for (k, (ed, et)) in face_edges(d, s).into_iter().enumerate() {
        if enters(earlier, ed, et) {
            let c = CODE[(ed * 8 + et) as usize];
            if best.is_none() || c > code {
                code = c;
                best = Some((ed, et, k));
            }
        }
    }
    let (ed, et, k) = best?;
    (OLDEST[(ed * 8 + et) as usize] == (d as u8, s as u8)).then_some((ed, et, k))
}

/// The face `(δ, s)` of the cube with which the cube's edge `(δ, t)`, entering with the
/// voxel, forms an apparent pair, if any.
#[inline]
pub(crate) fn apparent_face(earlier: u32, d: u32, t: u32) -> Option<(u32, u32)> {
    let (fd, fs) = OLDEST[(d * 8 + t) as usize];
    let (fd, fs) = (fd as u32, fs as u32);
    match apparent_edge(earlier, fd, fs) {
        Some((ed, et, _)) if (ed, et) == (d, t) => Some((fd, fs)),
        _ => None,
    }
}

/// Positions with x = 0, x = 2, y = 0, y = 2.
const X0: u32 = mask_where(0, 0);
const X2: u32 = mask_where(0, 2);
const Y0: u32 = mask_where(1, 0);
const Y2: u32 = mask_where(1, 2);
const ALL: u32 = (1 << 27) - 1;

/// Positions whose coordinate on `axis` (0: x, 1: y, 2: z) is `v`.
const fn mask_where(axis: u32, v: u32) -> u32 {
    let mut m = 0u32;
    let mut q = 0u32;
    while q < 27 {
        let c = [q % 3, q / 3 % 3, q / 9];
        if c[axis as usize] == v {
            m |= 1 << q;
        }
        q += 1;
    }
    m
}

/// The positions 26-adjacent to a position of `m`, and `m` itself.
#[inline]
fn dilate(m: u32) -> u32 {
    // Mask after every shift: a bit pushed past position 26 must not come back down.
    let m = m | (m << 1 & ALL & !X0) | (m >> 1 & !X2);
    let m = m | (m << 3 & ALL & !Y0) | (m >> 3 & !Y2);
    (m | m << 9 | m >> 9) & ALL
}

/// The components of `set` (a mask of positions) under 26-adjacency within the 3 × 3 × 3
/// block, each as a mask, by repeated dilation (a flood fill of bits). Returns how many.
#[inline]
pub(crate) fn components(set: u32, out: &mut [u32; 26]) -> usize {
    let mut rest = set;
    let mut n = 0;
    while rest != 0 {
        let mut c = rest & rest.wrapping_neg();
        loop {
            let next = dilate(c) & set;
            if next == c {
                break;
            }
            c = next;
        }
        out[n] = c;
        n += 1;
        rest &= !c;
    }
    n
}

/// Which of the entering edges of a voxel are positive (create a 1-cycle), as bits of
/// [`EDGES`], given the mask `earlier` of its neighbours that entered before it and, for each
/// of those, the root of its component just before the voxel enters.
///
/// Replays the cell-level union-find of the voxel's entering edges exactly: an old vertex
/// (touched by an earlier neighbour) starts in that neighbour's component, a new vertex
/// alone; the entering edges (touched by no earlier neighbour) come in filtration order, and
/// one whose ends are already connected is positive, otherwise it merges them (negative:
/// an H0 death, possibly of zero persistence).
#[inline]
pub(crate) fn positive_edges(earlier: u32, roots: &[u32; 27]) -> u16 {
    let mut lab = [0u32; 8];
    for v in 0..8 {
        let m = earlier & VERTEX[v];
        lab[v] = if m == 0 {
            u32::MAX - v as u32
        } else {
            roots[m.trailing_zeros() as usize]
        };
    }
    let mut comp = [0u8; 8];
    for v in 0..8 {
        comp[v] = v as u8;
        for u in 0..v {
            if lab[u] == lab[v] {
                comp[v] = comp[u];
                break;
            }
        }
    }
    let mut mask = 0u16;
    for (i, e) in EDGES.iter().enumerate() {
        if earlier & e.touch != 0 {
            continue; // entered with an earlier voxel
        }
        let (ca, cb) = (comp[e.a as usize], comp[e.b as usize]);
        if ca == cb {
            mask |= 1 << i;
        } else {
            for c in comp.iter_mut() {
                if *c == cb {
                    *c = ca;
                }
            }
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_consistent() {
        // Each vertex touches 7 neighbours, each edge 3; edges sorted by (d, t).
        assert!(VERTEX.iter().all(|m| m.count_ones() == 7));
        assert!(EDGES.iter().all(|e| e.touch.count_ones() == 3));
        for w in EDGES.windows(2) {
            assert!((w[0].d << 3 | w[0].t) < (w[1].d << 3 | w[1].t));
        }
        // The corner neighbour (-1, -1, -1) touches only vertex 0.
        let corner = 1 << position(-1, -1, -1);
        assert_eq!(VERTEX.iter().filter(|&&m| m & corner != 0).count(), 1);
        assert_eq!(NEIGHBOURS.iter().filter(|n| n.0 == CENTRE).count(), 0);
    }

    #[test]
    fn components_by_bit_flood() {
        let mut out = [0u32; 26];
        // Two opposite corners: apart. Add the centre of the block's edge between... no:
        // corners (0,0,0) and (2,2,2) are apart; with (1,1,1) (the centre) they join, but
        // the centre is never in a neighbour mask, so use (1,1,0) and (2,2,1) as a bridge.
        let p = |x: i32, y: i32, z: i32| 1u32 << position(x - 1, y - 1, z - 1);
        assert_eq!(components(p(0, 0, 0) | p(2, 2, 2), &mut out), 2);
        assert_eq!(
            components(p(0, 0, 0) | p(1, 1, 0) | p(2, 2, 1) | p(2, 2, 2), &mut out),
            1
        );
        assert_eq!(out[0].count_ones(), 4);
        // A ring around the centre in the middle plane: one component.
        let ring = p(0, 0, 1)
            | p(1, 0, 1)
            | p(2, 0, 1)
            | p(2, 1, 1)
            | p(2, 2, 1)
            | p(1, 2, 1)
            | p(0, 2, 1)
            | p(0, 1, 1);
        assert_eq!(components(ring, &mut out), 1);
        // Face neighbours only: the six are pairwise not 26-adjacent? (1,0,1) and (0,1,1)
        // share an edge, so they are; top and bottom are apart from each other.
        assert_eq!(components(p(1, 1, 0) | p(1, 1, 2), &mut out), 2);
        // Brute force over a few hundred random masks: components are disjoint, cover the
        // set, and no two are adjacent.
        let mut s = 12345u64;
        for _ in 0..500 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let set = (s as u32) & ALL & !(1 << CENTRE);
            let n = components(set, &mut out);
            let union = out[..n].iter().fold(0, |a, &c| a | c);
            assert_eq!(union, set);
            for a in 0..n {
                for b in 0..n {
                    if a != b {
                        assert_eq!(out[a] & out[b], 0);
                        assert_eq!(dilate(out[a]) & out[b], 0);
                    }
                }
            }
        }
    }

    #[test]
    fn an_isolated_voxel_has_five_positive_edges() {
        // 8 new vertices joined by 12 edges: a spanning tree of 7, and 5 close cycles.
        let m = positive_edges(0, &[0; 27]);
        assert_eq!(m.count_ones(), 5);
    }

    #[test]
    fn a_voxel_bridging_one_component_twice_makes_a_cycle() {
        // Two earlier face neighbours on opposite sides, in the same component: the voxel's
        // four edges between them (along x) are entering; one of them closes the loop.
        let (l, r) = (position(-1, 0, 0), position(1, 0, 0));
        let mut roots = [0u32; 27];
        roots[l as usize] = 5;
        roots[r as usize] = 5;
        let same = positive_edges(1 << l | 1 << r, &roots);
        roots[r as usize] = 6;
        let apart = positive_edges(1 << l | 1 << r, &roots);
        assert_eq!(same.count_ones(), apart.count_ones() + 1);
    }
}
