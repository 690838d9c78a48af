//! Connectivity of the mesh being fitted: boundary structure, wedges, pillowing.

use glam::DVec2;
use quadout::{BoundaryLoop, QuadMesh, Side};

pub(crate) const NONE: u32 = u32::MAX;

/// Compressed rows: `items[start[k]..start[k + 1]]` for key `k`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Csr<T> {
    pub start: Vec<u32>,
    pub items: Vec<T>,
}

impl<T: Copy> Csr<T> {
    pub(crate) fn get(&self, k: u32) -> &[T] {
        let (s, e) = (self.start[k as usize], self.start[k as usize + 1]);
        &self.items[s as usize..e as usize]
    }
}

/// Node → `(element, corner)` incidences in compressed rows, each row in element order,
/// packed as `element << 2 | corner`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Incidences {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Incidences {
    /// The incidences of the nodes `keep` accepts (the other rows empty), by counting sort
    /// over the elements: linear, no pairs materialised.
    pub(crate) fn new(quads: &[[u32; 4]], nodes: usize, keep: impl Fn(u32) -> bool) -> Incidences {
        assert!(
            quads.len() < 1 << 30,
            "more elements than incidences can index"
        );
        let mut start = vec![0u32; nodes + 1];
        for q in quads {
            for &v in q {
                if keep(v) {
                    start[v as usize + 1] += 1;
                }
            }
        }
        for v in 0..nodes {
            start[v + 1] += start[v];
        }
        let mut fill = start[..nodes].to_vec();
        let mut items = vec![0u32; start[nodes] as usize];
        for (e, q) in quads.iter().enumerate() {
            for (k, &v) in q.iter().enumerate() {
                if keep(v) {
                    let slot = &mut fill[v as usize];
                    items[*slot as usize] = (e as u32) << 2 | k as u32;
                    *slot += 1;
                }
            }
        }
        Incidences { start, items }
    }

    /// The `(element, corner)` pairs at node `v`, in element order.
    #[inline]
    pub(crate) fn get(&self, v: u32) -> impl ExactSizeIterator<Item = (u32, u8)> + Clone + '_ {
        let (s, e) = (self.start[v as usize], self.start[v as usize + 1]);
        self.items[s as usize..e as usize]
            .iter()
            .map(|&x| (x >> 2, (x & 3) as u8))
    }
}

/// What a node of the fitted mesh is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Role {
    /// On a boundary loop, once (a manifold boundary node).
    Boundary,
    /// On a boundary loop twice: a kept pinch point, fixed where it is.
    Pinch,
    /// The pillow copy of a boundary node (one per wedge).
    Copy,
    /// Anything else.
    Interior,
}

/// The boundary of a staircase mesh as node sequences.
pub(crate) struct BoundaryInfo {
    /// Per node: how many times it appears on the loops (0 interior, 1 boundary, 2 pinch).
    pub visits: Vec<u8>,
    /// Per boundary node visited once: previous and next node along its loop.
    pub prev: Vec<u32>,
    pub next: Vec<u32>,
}

impl BoundaryInfo {
    pub(crate) fn new(mesh: &QuadMesh) -> BoundaryInfo {
        let n = mesh.num_nodes();
        let mut visits = vec![0u8; n];
        let mut prev = vec![NONE; n];
        let mut next = vec![NONE; n];
        for l in mesh.loops() {
            let len = l.sides.len();
            for (k, &side) in l.sides.iter().enumerate() {
                let [a, b] = mesh.side_nodes(side);
                let [_, c] = mesh.side_nodes(l.sides[(k + 1) % len]);
                visits[b as usize] = visits[b as usize].saturating_add(1);
                prev[b as usize] = a;
                next[b as usize] = c;
            }
        }
        for v in 0..n {
            if visits[v] != 1 {
                prev[v] = NONE;
                next[v] = NONE;
            }
        }
        BoundaryInfo { visits, prev, next }
    }
}

/// The mesh being fitted: connectivity and provenance fixed, positions moving.
pub(crate) struct Work {
    pub pos: Vec<DVec2>,
    /// Where each node goes when relaxed fully: the staircase (pillow copies inset).
    pub safe: Vec<DVec2>,
    pub node_grid: Vec<u32>,
    pub quads: Vec<[u32; 4]>,
    pub elem_cell: Vec<u32>,
    pub loops: Vec<BoundaryLoop>,
    pub role: Vec<Role>,
    /// For copies: the boundary node copied; else `NONE`.
    pub copy_of: Vec<u32>,
    /// Per node of the staircase that is a boundary node: previous/next along the loop.
    pub prev: Vec<u32>,
    pub next: Vec<u32>,
    /// Number of nodes of the staircase (copies come after).
    pub staircase_nodes: usize,
    /// Number of staircase elements (pillow elements come after).
    pub staircase_elements: usize,
    /// Kept pinch nodes with each wedge's `(incoming from, outgoing to)` boundary neighbours.
    pub pinch_wedges: Vec<(u32, Vec<(u32, u32)>)>,
    /// The nodes a boundary refinement added on split sides, by node (empty without).
    pub chords: Vec<crate::refine::Chord>,
}

/// Offset of a pillow copy from its boundary node in the fully relaxed (safe) mesh, in
/// units of `Work::new`'s `inset` (the smaller cell side, a third of it for a refined mesh):
/// small enough (< 1/4) that every staircase element with inset corners stays convex.
pub(crate) const SAFE_INSET: f64 = 0.2;
/// Offset of the two copies of a split pinch node into their own cells in the safe mesh.
pub(crate) const SAFE_SPLIT: f64 = 0.04;

/// The items in a vector with room for `room` more.
fn with_room<T>(room: usize, items: impl ExactSizeIterator<Item = T>) -> Vec<T> {
    let mut v = Vec::with_capacity(items.len() + room);
    v.extend(items);
    v
}

impl Work {
    /// The working mesh of `mesh` (a staircase, or one refined along its boundary) with one
    /// layer of pillow elements along every loop when `pillow`, else the mesh itself.
    /// Positions start at the safe positions. `inset` is the length the safe offsets
    /// ([`SAFE_INSET`], [`SAFE_SPLIT`]) are measured in: the smaller cell side, a third of it
    /// for a refined mesh (whose smallest elements are a third of a cell).
    pub(crate) fn new(mesh: &QuadMesh, info: BoundaryInfo, pillow: bool, inset: f64) -> Work {
        let n0 = mesh.num_nodes();
        let m0 = mesh.num_elements();
        let quads0 = mesh.quads();
        let node_pos = |v: usize| mesh.nodes()[v];
        // Node -> (element, corner) incidences of the boundary nodes (the fans need no more).
        let incid = Incidences::new(quads0, n0, |v| info.visits[v as usize] > 0);
        // Split pinch copies: consecutive nodes on one grid node at one position (the nodes a
        // boundary refinement adds share their corner's grid node, never its position).
        let mut split = vec![false; n0];
        for v in 1..n0 {
            if mesh.node_grid_indices()[v] == mesh.node_grid_indices()[v - 1]
                && mesh.nodes()[v] == mesh.nodes()[v - 1]
            {
                split[v] = true;
                split[v - 1] = true;
            }
        }
        // Fans of each boundary node: element groups around it connected through edges at
        // it. fan_label[i] is the fan of the incidence incid.items[i] (a boundary corner).
        let mut fan_label: Vec<u8> = vec![0; incid.items.len()];
        let mut fans_at: Vec<u8> = vec![0; n0];
        for v in 0..n0 {
            if info.visits[v] == 0 {
                continue;
            }
            let inc: Vec<(u32, u8)> = incid.get(v as u32).collect();
            let mut parent: Vec<usize> = (0..inc.len()).collect();
            fn find(p: &mut [usize], mut x: usize) -> usize {
                while p[x] != x {
                    p[x] = p[p[x]];
                    x = p[x];
                }
                x
            }
            let others = |&(e, k): &(u32, u8)| {
                let q = quads0[e as usize];
                [q[(k as usize + 1) % 4], q[(k as usize + 3) % 4]]
            };
            for a in 0..inc.len() {
                for b in a + 1..inc.len() {
                    let (oa, ob) = (others(&inc[a]), others(&inc[b]));
                    if oa.iter().any(|u| ob.contains(u)) {
                        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                        if ra != rb {
                            parent[ra.max(rb)] = ra.min(rb);
                        }
                    }
                }
            }
            let mut label = vec![u8::MAX; inc.len()];
            let mut count = 0u8;
            let row = incid.start[v] as usize;
            for a in 0..inc.len() {
                let r = find(&mut parent, a);
                if label[r] == u8::MAX {
                    label[r] = count;
                    count += 1;
                }
                label[a] = label[r];
                fan_label[row + a] = label[a];
            }
            fans_at[v] = count;
        }
        // The fan of element e's corner k at boundary node v.
        let fan_of_corner = |v: u32, e: u32, k: u8| -> u8 {
            let row = incid.start[v as usize] as usize;
            let at = incid
                .get(v)
                .position(|x| x == (e, k))
                .expect("a corner at a boundary node is one of its incidences");
            fan_label[row + at]
        };
        // Each fan's incoming and outgoing boundary sides at its node: the element edges at
        // the node (from the fan's elements) that are boundary sides.
        let mut boundary_sides: Vec<(u32, u32)> = Vec::new();
        for l in mesh.loops() {
            for &s in &l.sides {
                let [a, b] = mesh.side_nodes(s);
                boundary_sides.push((a, b));
            }
        }
        boundary_sides.sort_unstable();
        let is_boundary_side = |a: u32, b: u32| boundary_sides.binary_search(&(a, b)).is_ok();
        let fan_sides = |v: usize, fan: u8| -> Option<(u32, u32)> {
            let (mut inc, mut out) = (None, None);
            let row = incid.start[v] as usize;
            for (at, (e, k)) in incid.get(v as u32).enumerate() {
                if fan_label[row + at] != fan {
                    continue;
                }
                let q = quads0[e as usize];
                let (a, w) = (q[(k as usize + 3) % 4], q[(k as usize + 1) % 4]);
                if is_boundary_side(a, v as u32) {
                    inc = Some(a);
                }
                if is_boundary_side(v as u32, w) {
                    out = Some(w);
                }
            }
            Some((inc?, out?))
        };
        let bisector = |v: usize, a: u32, w: u32| -> DVec2 {
            let d1 = (node_pos(a as usize) - node_pos(v)).normalize_or_zero();
            let d2 = (node_pos(w as usize) - node_pos(v)).normalize_or_zero();
            // Material sector: from d2 counter-clockwise to d1.
            let mut ang = d2.perp_dot(d1).atan2(d2.dot(d1));
            if ang <= 0.0 {
                ang += std::f64::consts::TAU;
            }
            DVec2::from_angle(0.5 * ang).rotate(d2)
        };
        let fan_bisector = |v: usize, fan: u8| -> DVec2 {
            fan_sides(v, fan).map_or(DVec2::ZERO, |(a, w)| bisector(v, a, w))
        };
        let mut pinch_wedges = Vec::new();
        for v in 0..n0 {
            if fans_at[v] >= 2 {
                let wedges: Vec<(u32, u32)> =
                    (0..fans_at[v]).filter_map(|f| fan_sides(v, f)).collect();
                pinch_wedges.push((v as u32, wedges));
            }
        }
        // Room for the pillow copies and elements (one of each per fan and per loop side).
        let (copies, sides) = if pillow {
            let copies = fans_at.iter().map(|&f| f as usize).sum::<usize>();
            (
                copies,
                mesh.loops().iter().map(|l| l.sides.len()).sum::<usize>(),
            )
        } else {
            (0, 0)
        };
        let mut safe: Vec<DVec2> = with_room(copies, (0..n0).map(node_pos));
        for v in 0..n0 {
            if split[v] && fans_at[v] == 1 {
                safe[v] += SAFE_SPLIT * inset * fan_bisector(v, 0);
            }
        }
        let mut role: Vec<Role> = with_room(
            copies,
            info.visits.iter().map(|&visits| match visits {
                0 => Role::Interior,
                1 => Role::Boundary,
                _ => Role::Pinch,
            }),
        );
        let mut node_grid = with_room(copies, mesh.node_grid_indices().iter().copied());
        let mut copy_of = with_room(copies, std::iter::repeat_n(NONE, n0));
        let mut quads: Vec<[u32; 4]> = with_room(sides, quads0.iter().copied());
        let mut elem_cell = with_room(sides, mesh.element_cells().iter().copied());
        let mut loops = mesh.loops().to_vec();
        if pillow {
            // Copy ids: first_copy[v] + fan.
            let mut first_copy = vec![NONE; n0];
            let mut next_id = n0 as u32;
            for v in 0..n0 {
                if fans_at[v] > 0 {
                    first_copy[v] = next_id;
                    for f in 0..fans_at[v] {
                        safe.push(node_pos(v) + SAFE_INSET * inset * fan_bisector(v, f));
                        node_grid.push(mesh.node_grid_indices()[v]);
                        role.push(Role::Copy);
                        copy_of.push(v as u32);
                    }
                    next_id += fans_at[v] as u32;
                }
            }
            let copy = |v: u32, e: usize, k: usize| -> u32 {
                first_copy[v as usize] + fan_of_corner(v, e as u32, k as u8) as u32
            };
            // The elements at each boundary node take its copies, fan by fan.
            for v in 0..n0 {
                if fans_at[v] == 0 {
                    continue;
                }
                let row = incid.start[v] as usize;
                for (at, (e, k)) in incid.get(v as u32).enumerate() {
                    quads[e as usize][k as usize] = first_copy[v] + fan_label[row + at] as u32;
                }
            }
            for l in &mut loops {
                for side in &mut l.sides {
                    let e = side.element as usize;
                    let s = side.side as usize;
                    let q0 = quads0[e];
                    let (a, b) = (q0[s], q0[(s + 1) % 4]);
                    let new = [a, b, copy(b, e, (s + 1) % 4), copy(a, e, s)];
                    *side = Side {
                        element: quads.len() as u32,
                        side: 0,
                    };
                    quads.push(new);
                    elem_cell.push(mesh.element_cells()[e]);
                }
            }
        }
        let pos = safe.clone();
        Work {
            pos,
            safe,
            node_grid,
            quads,
            elem_cell,
            loops,
            role,
            copy_of,
            prev: info.prev,
            next: info.next,
            staircase_nodes: n0,
            staircase_elements: m0,
            pinch_wedges,
            chords: Vec::new(),
        }
    }

    /// The chord of node `v` if a boundary refinement added it on a split side.
    fn chord(&self, v: u32) -> Option<crate::refine::Chord> {
        self.chords
            .binary_search_by_key(&v, |c| c.0)
            .ok()
            .map(|k| self.chords[k])
    }

    /// The ends of the split side node `v` was added on, if it was.
    pub(crate) fn chord_ends(&self, v: u32) -> Option<[u32; 2]> {
        self.chord(v).map(|c| c.1)
    }

    /// Where node `v` relaxes to at positions `pos`: a node added on a split side goes to
    /// its place on the chord between the side's two ends (where the unrefined mesh would
    /// have its boundary), any other node (pillow copies included: letting the copies of
    /// chord nodes follow the chord relaxed more nodes on Chesapeake, 6 938 against 6 675)
    /// to its safe position. The chord is taken relative to the ends' safe positions, so it
    /// is exactly the safe position once both ends are home: the fully relaxed mesh is the
    /// safe one either way.
    pub(crate) fn home(&self, v: u32, pos: &[DVec2]) -> DVec2 {
        let safe = &self.safe;
        match self.chord(v) {
            Some((_, [a, b], t)) => {
                let (a, b) = (a as usize, b as usize);
                safe[v as usize] + (pos[a] - safe[a]).lerp(pos[b] - safe[b], t)
            }
            None => safe[v as usize],
        }
    }

    pub(crate) fn num_nodes(&self) -> usize {
        self.safe.len()
    }

    /// Node -> (element, corner) incidences of every node.
    pub(crate) fn incidences(&self) -> Incidences {
        Incidences::new(&self.quads, self.num_nodes(), |_| true)
    }

    /// Edge neighbours (ascending, each once) of the nodes `nodes` (ascending); the rows of
    /// the other nodes are empty.
    pub(crate) fn neighbours(&self, incid: &Incidences, nodes: &[u32]) -> Csr<u32> {
        let n = self.num_nodes();
        let mut start = vec![0u32; n + 1];
        let mut items: Vec<u32> = Vec::with_capacity(4 * nodes.len());
        let mut row: Vec<u32> = Vec::new();
        let mut next = 0usize;
        for &v in nodes {
            row.clear();
            for (e, k) in incid.get(v) {
                let q = self.quads[e as usize];
                row.push(q[(k as usize + 1) & 3]);
                row.push(q[(k as usize + 3) & 3]);
            }
            row.sort_unstable();
            row.dedup();
            items.extend_from_slice(&row);
            let before = start[next];
            start[next + 1..=v as usize].fill(before);
            start[v as usize + 1] = items.len() as u32;
            next = v as usize + 1;
        }
        let last = start[next];
        start[next + 1..].fill(last);
        Csr { start, items }
    }

    /// Graph distance of every node from the boundary loops (0 on them), up to `limit`
    /// (nodes farther get `limit + 1`), by breadth-first search from the loops through the
    /// incidences; and the nodes reached (ring at most `limit`), ascending.
    pub(crate) fn rings(&self, incid: &Incidences, limit: u8) -> (Vec<u8>, Vec<u32>) {
        assert!(limit < u8::MAX);
        let mut ring = vec![limit + 1; self.num_nodes()];
        let mut frontier: Vec<u32> = Vec::new();
        for l in &self.loops {
            for &s in &l.sides {
                let q = self.quads[s.element as usize];
                let a = q[s.side as usize];
                if ring[a as usize] != 0 {
                    ring[a as usize] = 0;
                    frontier.push(a);
                }
            }
        }
        let mut reached = frontier.clone();
        for d in 1..=limit {
            let mut next = Vec::new();
            for &v in &frontier {
                for (e, k) in incid.get(v) {
                    let q = self.quads[e as usize];
                    for u in [q[(k as usize + 1) & 3], q[(k as usize + 3) & 3]] {
                        if ring[u as usize] > d {
                            ring[u as usize] = d;
                            next.push(u);
                        }
                    }
                }
            }
            reached.extend_from_slice(&next);
            frontier = next;
        }
        reached.sort_unstable();
        (ring, reached)
    }

    /// The corners of element `e` at the current positions.
    pub(crate) fn corners(&self, e: usize) -> [DVec2; 4] {
        self.quads[e].map(|v| self.pos[v as usize])
    }

    /// Boundary edges as node pairs, loop by loop.
    pub(crate) fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let mut out = Vec::new();
        for l in &self.loops {
            for &s in &l.sides {
                let q = self.quads[s.element as usize];
                out.push([q[s.side as usize], q[(s.side as usize + 1) % 4]]);
            }
        }
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use bitvec::vec::BitVec;
    use quadout::PinchMode;
    use vfgrid::{BBox, Grid};

    /// Uniform numbers in `[0, 1)` from a xorshift generator started at `seed` (the unit
    /// tests' random cases, the same on every run).
    pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A staircase of several components from a picture (`#` retained, rows top down): a
    /// ring with an island in its hole, a pinch, a bar.
    pub(crate) fn picture_mesh(rows: &[&str], pinches: PinchMode) -> QuadMesh {
        let (nx, ny) = (rows[0].len(), rows.len());
        let grid = Grid::new(
            BBox::new(DVec2::ZERO, DVec2::new(nx as f64, 0.8 * ny as f64)),
            nx,
            ny,
        )
        .unwrap();
        let mut mask: BitVec = BitVec::repeat(false, nx * ny);
        for (r, row) in rows.iter().enumerate() {
            for (i, c) in row.chars().enumerate() {
                mask.set((ny - 1 - r) * nx + i, c == '#');
            }
        }
        QuadMesh::extract(&grid, &mask, pinches).unwrap()
    }

    pub(crate) const PICTURE: &[&str] = &[
        "..............",
        ".#######......",
        ".#.....#..##..",
        ".#.##..#..##..",
        ".#.##..#....#.",
        ".#.....#....#.",
        ".#######..###.",
        "..............",
        "...####.......",
        "..............",
    ];

    /// The home of a node added on a split side is on the chord of its side's ends, and
    /// exactly its safe position when the ends are home.
    #[test]
    fn homes_follow_the_chords_and_end_at_the_safe_mesh() {
        for pinches in [PinchMode::Keep, PinchMode::Split] {
            let mesh = picture_mesh(PICTURE, pinches);
            let inset = 0.8 / 3.0;
            let refined = crate::refine::refine_boundary(&mesh, SAFE_INSET * inset).unwrap();
            let info = BoundaryInfo::new(&refined.mesh);
            let mut work = Work::new(&refined.mesh, info, true, inset);
            work.chords = refined.chords.clone();
            assert!(!work.chords.is_empty());
            for v in 0..work.num_nodes() as u32 {
                assert_eq!(work.home(v, &work.safe), work.safe[v as usize], "node {v}");
            }
            // Move every staircase node; the chord nodes' homes follow their ends.
            let mut pos = work.safe.clone();
            for (k, p) in pos.iter_mut().enumerate().take(mesh.num_nodes()) {
                *p += DVec2::new(0.01 * k as f64, -0.02 * (k % 7) as f64);
            }
            for &(v, [a, b], t) in &work.chords {
                let shift = |u: u32| pos[u as usize] - work.safe[u as usize];
                let want = work.safe[v as usize] + shift(a).lerp(shift(b), t);
                assert_eq!(work.home(v, &pos), want);
                // On the chord of the moved ends, to rounding, but for the offset of a split
                // pinch end's safe position.
                let on = pos[a as usize].lerp(pos[b as usize], t);
                let offset =
                    work.safe[v as usize] - work.safe[a as usize].lerp(work.safe[b as usize], t);
                assert!(work.home(v, &pos).distance(on + offset) < 1e-12);
                if pinches == PinchMode::Keep {
                    assert!(offset.length() < 1e-12);
                }
            }
            // Every other node's home is its safe position, wherever the nodes are.
            for v in 0..work.num_nodes() as u32 {
                if work.chord_ends(v).is_none() {
                    assert_eq!(work.home(v, &pos), work.safe[v as usize]);
                }
            }
        }
    }

    #[test]
    fn incidences_neighbours_and_rings_agree_with_brute_force() {
        for pinches in [PinchMode::Keep, PinchMode::Split] {
            for pillow in [false, true] {
                let mesh = picture_mesh(PICTURE, pinches);
                let info = BoundaryInfo::new(&mesh);
                let work = Work::new(&mesh, info, pillow, 0.8);
                let n = work.num_nodes();
                let incid = work.incidences();
                for v in 0..n as u32 {
                    let want: Vec<(u32, u8)> = work
                        .quads
                        .iter()
                        .enumerate()
                        .flat_map(|(e, q)| {
                            (0..4)
                                .filter(move |&k| q[k] == v)
                                .map(move |k| (e as u32, k as u8))
                        })
                        .collect();
                    assert_eq!(incid.get(v).collect::<Vec<_>>(), want, "node {v}");
                }
                let mut adjacent: Vec<Vec<u32>> = vec![Vec::new(); n];
                for q in &work.quads {
                    for k in 0..4 {
                        adjacent[q[k] as usize].push(q[(k + 1) % 4]);
                        adjacent[q[(k + 1) % 4] as usize].push(q[k]);
                    }
                }
                for a in &mut adjacent {
                    a.sort_unstable();
                    a.dedup();
                }
                // Rings by repeated relaxation of distances.
                let mut dist = vec![u32::MAX; n];
                for e in work.boundary_edges() {
                    dist[e[0] as usize] = 0;
                }
                for _ in 0..n {
                    for v in 0..n {
                        for &u in &adjacent[v] {
                            if dist[u as usize] != u32::MAX {
                                dist[v] = dist[v].min(dist[u as usize] + 1);
                            }
                        }
                    }
                }
                let limit = 2u8;
                let (ring, reached) = work.rings(&incid, limit);
                for v in 0..n {
                    assert_eq!(ring[v] as u32, dist[v].min(limit as u32 + 1), "node {v}");
                }
                let want: Vec<u32> = (0..n as u32)
                    .filter(|&v| dist[v as usize] <= limit as u32)
                    .collect();
                assert_eq!(reached, want);
                let nbrs = work.neighbours(&incid, &reached);
                for v in 0..n as u32 {
                    let expected: &[u32] = if reached.contains(&v) {
                        &adjacent[v as usize]
                    } else {
                        &[]
                    };
                    assert_eq!(nbrs.get(v), expected, "node {v}");
                }
            }
        }
    }
}
