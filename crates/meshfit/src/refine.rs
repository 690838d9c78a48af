//! Boundary refinement: every boundary side of the staircase split in three by an all-quad
//! template inside its cell, so the fitted boundary has a node every third of a cell side.
//!
//! A side can only be split in an odd number of parts inside one quad (a quad mesh of a
//! polygon needs an even number of sides), and three is the smallest that helps. Only
//! boundary sides are split, so every template meets its neighbours on whole, unsplit
//! sides and the mesh stays conforming without transition elements. Which sides of a cell
//! are on the boundary picks the template (up to rotation):
//!
//! | boundary sides | template | elements |
//! |---|---|---|
//! | one | the side in three, two interior nodes halfway up | 4 |
//! | two adjacent | a corner square of a third, two interior nodes | 5 |
//! | two opposite | three strips across | 3 |
//! | three | two rows of thirds, the one-side template on top | 10 |
//! | four | the cell in 3 × 3 | 9 |
//!
//! A cell whose template would have an element below [`REFINE_MIN_QUALITY`] in the cell's
//! shape (a one-side template on a side much longer than the cell is deep) stays whole.

use glam::DVec2;
use quadout::{BoundaryLoop, MeshParts, QuadMesh, Side};

use crate::error::Error;
use crate::smooth::sj;

/// Cells whose template has an element below this scaled Jacobian (in the staircase cell)
/// are not refined. The fitted templates reach at least 0.44 in square cells (see the
/// tests for other shapes).
pub(crate) const REFINE_MIN_QUALITY: f64 = 0.35;

/// Interior template points stay this far (in units of the cell's shorter side) from
/// every other point of the template.
const MIN_GAP: f64 = 0.1;

/// Template coordinates: doubled thirds of the cell, `(0, 0)` to `(6, 6)`, the split side
/// (or the first of them) at the bottom, corners counter-clockwise from the bottom left.
type P = (u8, u8);

const ONE: &[[P; 4]] = &[
    [(0, 0), (2, 0), (2, 3), (0, 6)],
    [(2, 0), (4, 0), (4, 3), (2, 3)],
    [(4, 0), (6, 0), (6, 6), (4, 3)],
    [(0, 6), (2, 3), (4, 3), (6, 6)],
];
/// Bottom and left split (they meet at corner 0): a corner square, and two interior
/// nodes (five elements; the six-element block of thirds reaches only 0.447).
const ADJACENT: &[[P; 4]] = &[
    [(0, 0), (2, 0), (2, 2), (0, 2)],
    [(2, 0), (4, 0), (4, 3), (2, 2)],
    [(4, 0), (6, 0), (6, 6), (4, 3)],
    [(0, 2), (2, 2), (4, 3), (0, 4)],
    [(0, 4), (4, 3), (6, 6), (0, 6)],
];
/// Bottom and top split.
const OPPOSITE: &[[P; 4]] = &[
    [(0, 0), (2, 0), (2, 6), (0, 6)],
    [(2, 0), (4, 0), (4, 6), (2, 6)],
    [(4, 0), (6, 0), (6, 6), (4, 6)],
];
/// Bottom, right and left split; the top whole.
const THREE: &[[P; 4]] = &[
    [(0, 0), (2, 0), (2, 2), (0, 2)],
    [(2, 0), (4, 0), (4, 2), (2, 2)],
    [(4, 0), (6, 0), (6, 2), (4, 2)],
    [(0, 2), (2, 2), (2, 4), (0, 4)],
    [(2, 2), (4, 2), (4, 4), (2, 4)],
    [(4, 2), (6, 2), (6, 4), (4, 4)],
    [(0, 4), (2, 4), (2, 5), (0, 6)],
    [(2, 4), (4, 4), (4, 5), (2, 5)],
    [(4, 4), (6, 4), (6, 6), (4, 5)],
    [(0, 6), (2, 5), (4, 5), (6, 6)],
];
const FOUR: &[[P; 4]] = &[
    [(0, 0), (2, 0), (2, 2), (0, 2)],
    [(2, 0), (4, 0), (4, 2), (2, 2)],
    [(4, 0), (6, 0), (6, 2), (4, 2)],
    [(0, 2), (2, 2), (2, 4), (0, 4)],
    [(2, 2), (4, 2), (4, 4), (2, 4)],
    [(4, 2), (6, 2), (6, 4), (4, 4)],
    [(0, 4), (2, 4), (2, 6), (0, 6)],
    [(2, 4), (4, 4), (4, 6), (2, 6)],
    [(4, 4), (6, 4), (6, 6), (4, 6)],
];

/// The template for the split sides `mask` (bit `k` for side `k`, already rotated), or
/// `None` when `mask` is not one of the canonical patterns.
fn template(mask: u8) -> Option<&'static [[P; 4]]> {
    match mask {
        0b0001 => Some(ONE),
        0b1001 => Some(ADJACENT),
        0b0101 => Some(OPPOSITE),
        0b1011 => Some(THREE),
        0b1111 => Some(FOUR),
        _ => None,
    }
}

/// The rotation `r` (canonical side `k` is the element's side `(k + r) % 4`) that brings the
/// boundary sides `mask` of an element to a canonical pattern, with the pattern.
fn oriented(mask: u8) -> Option<(usize, u8)> {
    (0..4).find_map(|r| {
        let rotated = (0..4).fold(0u8, |m, k| m | ((mask >> ((k + r) % 4)) & 1) << k);
        template(rotated).map(|_| (r, rotated))
    })
}

/// The template points along canonical side `k`, from its first corner to its second.
fn side_points(k: usize) -> [P; 4] {
    match k {
        0 => [(0, 0), (2, 0), (4, 0), (6, 0)],
        1 => [(6, 0), (6, 2), (6, 4), (6, 6)],
        2 => [(6, 6), (4, 6), (2, 6), (0, 6)],
        _ => [(0, 6), (0, 4), (0, 2), (0, 0)],
    }
}

const CORNERS: [P; 4] = [(0, 0), (6, 0), (6, 6), (0, 6)];

/// Where the safe mesh puts the pillow copy of template point `p` (split sides `mask`),
/// relative to the point, in the template's frame: `inset` along the inward unit bisector
/// of the split sides it lies on (the boundary's bisector where the boundary runs straight
/// on, or turns convexly at a corner of the cell; a reflex turn into a neighbouring cell is
/// not modelled, so the quality with insets is that of the common cases).
fn inset_offset((u, v): P, mask: u8, inset: f64) -> DVec2 {
    let on = [v == 0, u == 6, v == 6, u == 0];
    let inward = [DVec2::Y, DVec2::NEG_X, DVec2::NEG_Y, DVec2::X];
    (0..4)
        .filter(|&k| on[k] && mask >> k & 1 == 1)
        .map(|k| inward[k])
        .sum::<DVec2>()
        .normalize_or_zero()
        * inset
}

/// A template fitted to one cell shape: its points (in units of the cell, `[0, 1]²`, the
/// four corners first), its elements as point indices, and its worst scaled Jacobian.
struct Shaped {
    /// The pattern's points, in the order of `points`.
    keys: Vec<P>,
    /// The cell's sides along the template's bottom, then up.
    size: DVec2,
    points: Vec<DVec2>,
    elements: Vec<[usize; 4]>,
    quality: f64,
}

impl Shaped {
    /// `pattern` on a cell of sides `size` (along the template's bottom, then up): the
    /// interior points (off the cell's sides) moved by a deterministic pattern search that
    /// raises the elements' scaled Jacobians worst first, from the pattern's own positions.
    fn new(pattern: &'static [[P; 4]], mask: u8, size: DVec2, inset: f64) -> Shaped {
        let mut keys: Vec<P> = CORNERS.to_vec();
        for q in pattern {
            for &p in q {
                if !keys.contains(&p) {
                    keys.push(p);
                }
            }
        }
        let elements: Vec<[usize; 4]> = pattern
            .iter()
            .map(|q| q.map(|p| keys.iter().position(|&k| k == p).expect("listed")))
            .collect();
        let points: Vec<DVec2> = keys
            .iter()
            .map(|&(u, v)| DVec2::new(u as f64, v as f64) / 6.0)
            .collect();
        let free: Vec<usize> = (0..keys.len())
            .filter(|&k| !matches!(keys[k], (0 | 6, _) | (_, 0 | 6)))
            .collect();
        let offsets: Vec<DVec2> = keys.iter().map(|&p| inset_offset(p, mask, inset)).collect();
        // The elements' scaled Jacobians with and without the insets, worst first: compared
        // in that order, so that raising one of two equally bad elements counts as progress.
        let qualities = |points: &[DVec2]| {
            let mut q: Vec<f64> = Vec::with_capacity(2 * elements.len());
            for shift in [false, true] {
                q.extend(elements.iter().map(|e| {
                    sj(e.map(|k| points[k] * size + if shift { offsets[k] } else { DVec2::ZERO }))
                }));
            }
            q.sort_by(f64::total_cmp);
            q
        };
        let better = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .find(|(x, y)| (*x - *y).abs() > 1e-12)
                .is_some_and(|(x, y)| x > y)
        };
        let short = size.min_element();
        // Two searches from the pattern's positions, each keeping the better result: by the
        // worst element alone, and worst first (which moves one of two equally bad
        // elements, but can stop short of where the first gets).
        let mut best_points = points.clone();
        let mut best = qualities(&points);
        for lexicographic in [false, true] {
            let mut pts = points.clone();
            let mut current = qualities(&pts);
            let mut step = 1.0 / 12.0;
            while step > 1e-3 {
                let mut moved = false;
                for &k in &free {
                    for d in [DVec2::X, DVec2::NEG_X, DVec2::Y, DVec2::NEG_Y] {
                        let keep = pts[k];
                        let to = keep + step * d;
                        // Inside the cell and apart from the other points: a scaled
                        // Jacobian does not see an edge shrinking to nothing.
                        let apart = (0..pts.len())
                            .all(|j| j == k || ((pts[j] - to) * size).length() >= MIN_GAP * short);
                        if !(to.cmpgt(DVec2::ZERO).all() && to.cmplt(DVec2::ONE).all() && apart) {
                            continue;
                        }
                        pts[k] = to;
                        let q = qualities(&pts);
                        let gain = if lexicographic {
                            better(&q, &current)
                        } else {
                            q[0] > current[0] + 1e-12
                        };
                        if gain {
                            current = q;
                            moved = true;
                        } else {
                            pts[k] = keep;
                        }
                    }
                }
                if !moved {
                    step *= 0.5;
                }
            }
            if better(&current, &best) {
                best = current;
                best_points = pts;
            }
        }
        let points = best_points;
        let quality = best[0];
        Shaped {
            keys,
            size,
            points,
            elements,
            quality,
        }
    }

    /// The index of template point `p` of the pattern.
    fn index(&self, p: P) -> usize {
        self.keys
            .iter()
            .position(|&k| k == p)
            .expect("a point of the pattern")
    }
}

/// A node added on a split side: `(node, [a, b], t)`, at `a + t (b − a)` on the side `a → b`.
pub(crate) type Chord = (u32, [u32; 2], f64);

/// A staircase refined along its boundary.
pub(crate) struct Refined {
    pub mesh: QuadMesh,
    /// The nodes added on the split sides (two per side), by node.
    pub chords: Vec<Chord>,
}

impl Refined {
    /// Boundary sides split in three.
    pub(crate) fn split_sides(&self) -> usize {
        self.chords.len() / 2
    }
}

/// The staircase `mesh` with its boundary sides split in three by the templates of the
/// module documentation.
///
/// Node and element numbering: the mesh's nodes keep their ids, new nodes follow (element
/// by element); each refined element's first template element keeps the element's id, the
/// others follow. A new node comes from the grid node of its cell's nearest corner (in the
/// template), every template element from the cell of its element. The loops are the same
/// curves, with the split sides in order.
pub(crate) fn refine_boundary(mesh: &QuadMesh, inset: f64) -> Result<Refined, Error> {
    let quads0 = mesh.quads();
    let mut boundary_mask = vec![0u8; quads0.len()];
    for l in mesh.loops() {
        for s in &l.sides {
            boundary_mask[s.element as usize] |= 1 << s.side;
        }
    }
    let size = mesh.grid().cell_size();
    // The templates fitted to the cell, by pattern and by whether the pattern's bottom runs
    // along x (even rotations) or y.
    let mut shaped: Vec<(u8, usize, Shaped)> = Vec::new();
    let mut nodes = mesh.nodes().to_vec();
    let mut node_grid = mesh.node_grid_indices().to_vec();
    let mut quads = quads0.to_vec();
    let mut element_cells = mesh.element_cells().to_vec();
    // Per refined element and side: the sub-sides along it (in order), as (element, side).
    let mut split: Vec<(u32, u8, [Side; 3])> = Vec::new();
    let mut ids: Vec<u32> = Vec::new();
    let mut chords: Vec<Chord> = Vec::new();
    for (e, &mask) in boundary_mask.iter().enumerate() {
        if mask == 0 {
            continue;
        }
        let (r, pattern) = oriented(mask).expect("every set of sides has a pattern");
        let at_shape = match shaped.iter().position(|s| s.0 == pattern && s.1 == r % 2) {
            Some(k) => k,
            None => {
                let tpl = template(pattern).expect("a canonical pattern");
                let along = if r % 2 == 0 {
                    size
                } else {
                    DVec2::new(size.y, size.x)
                };
                shaped.push((pattern, r % 2, Shaped::new(tpl, pattern, along, inset)));
                shaped.len() - 1
            }
        };
        let tpl = &shaped[at_shape].2;
        if tpl.quality < REFINE_MIN_QUALITY {
            continue;
        }
        let q = quads0[e];
        let corner_ids: [u32; 4] = std::array::from_fn(|k| q[(k + r) % 4]);
        let corner_pos = corner_ids.map(|v| nodes[v as usize]);
        // Template points to node ids: corners are the element's, the rest new.
        ids.clear();
        ids.extend_from_slice(&corner_ids);
        for p in &tpl.points[4..] {
            ids.push(nodes.len() as u32);
            let bottom = corner_pos[0].lerp(corner_pos[1], p.x);
            let top = corner_pos[3].lerp(corner_pos[2], p.x);
            nodes.push(bottom.lerp(top, p.y));
            let nearest = (0..4)
                .min_by(|&a, &b| {
                    let d = |k: usize| ((tpl.points[k] - *p) * tpl.size).length_squared();
                    d(a).total_cmp(&d(b))
                })
                .expect("four corners");
            node_grid.push(node_grid[corner_ids[nearest] as usize]);
        }
        let mut elements: Vec<u32> = Vec::with_capacity(tpl.elements.len());
        for (t, quad) in tpl.elements.iter().enumerate() {
            let ids4 = quad.map(|k| ids[k]);
            if t == 0 {
                quads[e] = ids4;
                elements.push(e as u32);
            } else {
                elements.push(quads.len() as u32);
                quads.push(ids4);
                element_cells.push(element_cells[e]);
            }
        }
        // The sub-sides of each split boundary side, found as the template's directed edges.
        let find_side = |a: P, b: P| -> Side {
            let (a, b) = (tpl.index(a), tpl.index(b));
            tpl.elements
                .iter()
                .enumerate()
                .find_map(|(t, quad)| {
                    (0..4)
                        .find(|&k| quad[k] == a && quad[(k + 1) % 4] == b)
                        .map(|k| Side {
                            element: elements[t],
                            side: k as u8,
                        })
                })
                .expect("a template covers its cell's sides")
        };
        for k in 0..4 {
            let side = ((k + r) % 4) as u8;
            if mask >> side & 1 == 0 {
                continue;
            }
            let pts = side_points(k);
            split.push((
                e as u32,
                side,
                [0, 1, 2].map(|i| find_side(pts[i], pts[i + 1])),
            ));
            let ends = [ids[tpl.index(pts[0])], ids[tpl.index(pts[3])]];
            chords.push((ids[tpl.index(pts[1])], ends, 1.0 / 3.0));
            chords.push((ids[tpl.index(pts[2])], ends, 2.0 / 3.0));
        }
    }
    chords.sort_unstable_by_key(|c| c.0);
    split.sort_unstable_by_key(|&(e, s, _)| (e, s));
    let loops: Vec<BoundaryLoop> = mesh
        .loops()
        .iter()
        .map(|l| {
            let mut sides = Vec::with_capacity(l.sides.len());
            for s in &l.sides {
                match split.binary_search_by_key(&(s.element, s.side), |&(e, k, _)| (e, k)) {
                    Ok(k) => sides.extend_from_slice(&split[k].2),
                    Err(_) => sides.push(*s),
                }
            }
            BoundaryLoop {
                kind: l.kind,
                sides,
            }
        })
        .collect();
    let refined = QuadMesh::from_parts(MeshParts {
        grid: *mesh.grid(),
        nodes,
        node_grid,
        quads,
        element_cells,
        loops,
    })?;
    Ok(Refined {
        mesh: refined,
        chords,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::{PICTURE, picture_mesh};
    use bitvec::vec::BitVec;
    use quadout::PinchMode;
    use vfgrid::{BBox, Grid};

    /// The pillow inset of a refined mesh (see `fit`): a fifth of a third of the shorter side.
    fn test_inset(size: DVec2) -> f64 {
        crate::topology::SAFE_INSET * size.min_element() / 3.0
    }

    /// Every template, in every rotation, fitted to cells of aspect ratios from 1/8 to 8:
    /// each element strictly convex and counter-clockwise, the elements tiling the cell
    /// (areas sum to it), the fitted quality the true worst scaled Jacobian and no worse than
    /// the pattern's own positions, every side split exactly where the pattern says.
    #[test]
    fn templates_tile_their_cell_with_convex_elements() {
        for mask in [0b0001, 0b1001, 0b0101, 0b1011, 0b1111] {
            let tpl = template(mask).unwrap();
            for r in 0..4 {
                let element_mask = (0..4).fold(0u8, |m, k| m | ((mask >> k) & 1) << ((k + r) % 4));
                let (found_r, found) = oriented(element_mask).expect("a pattern");
                assert_eq!(found, mask, "mask {element_mask:04b}");
                // Whether the rotation puts the pattern on the right sides is checked by
                // geometry in `refined_staircases_keep_their_curves_and_topology`.
                let _ = found_r;
            }
            for aspect in (-24..=24).map(|k| 2f64.powf(k as f64 / 8.0)) {
                let size = DVec2::new(aspect, 1.0);
                let inset = test_inset(size);
                let shaped = Shaped::new(tpl, mask, size, inset);
                // The worst element of a placement of the points, with and without the
                // split sides' points inset (the safe mesh with its pillow copies).
                let worst_of = |at: &dyn Fn(P) -> DVec2| {
                    let mut worst = f64::INFINITY;
                    for quad in tpl {
                        for shift in [false, true] {
                            let c = quad.map(|q| {
                                at(q) * size
                                    + if shift {
                                        inset_offset(q, mask, inset)
                                    } else {
                                        DVec2::ZERO
                                    }
                            });
                            worst = worst.min(sj(c));
                        }
                    }
                    worst
                };
                let own = worst_of(&|q| DVec2::new(q.0 as f64, q.1 as f64) / 6.0);
                let fitted = worst_of(&|q| shaped.points[shaped.index(q)]);
                assert_eq!(fitted, shaped.quality, "{mask:04b} at {aspect}");
                assert!(
                    own <= shaped.quality + 1e-12,
                    "{mask:04b} at {aspect}: {} < {own}",
                    shaped.quality
                );
                let mut area = 0.0;
                for quad in &shaped.elements {
                    let c = quad.map(|k| shaped.points[k] * size);
                    for k in 0..4 {
                        let (a, b, d) = (c[(k + 3) % 4], c[k], c[(k + 1) % 4]);
                        assert!((b - a).perp_dot(d - b) > 0.0, "{quad:?} at aspect {aspect}");
                    }
                    area += 0.5 * (0..4).map(|k| c[k].perp_dot(c[(k + 1) % 4])).sum::<f64>();
                }
                assert!(
                    (area - aspect).abs() <= 1e-12 * aspect,
                    "area {area} of {aspect}"
                );
                // Points on the cell's sides stay where the pattern puts them.
                for (k, q) in tpl.iter().flatten().enumerate() {
                    let p = shaped.points[shaped.index(*q)];
                    if matches!(q, (0 | 6, _) | (_, 0 | 6)) {
                        assert_eq!(p, DVec2::new(q.0 as f64, q.1 as f64) / 6.0, "point {k}");
                    }
                }
            }
            // Each side: split in three where the pattern splits it, else one edge.
            for k in 0..4 {
                let pts = side_points(k);
                let has = |a: P, b: P| {
                    tpl.iter()
                        .any(|q| (0..4).any(|i| q[i] == a && q[(i + 1) % 4] == b))
                };
                if mask >> k & 1 == 1 {
                    assert!(
                        (0..3).all(|i| has(pts[i], pts[i + 1])),
                        "side {k} of {mask:04b}"
                    );
                } else {
                    assert!(
                        has(CORNERS[k], CORNERS[(k + 1) % 4]),
                        "side {k} of {mask:04b}"
                    );
                }
            }
        }
    }

    /// What the fitted templates reach over the aspect ratios (printed with `--nocapture`).
    #[test]
    fn fitted_template_quality_by_aspect() {
        for mask in [0b0001u8, 0b1001, 0b0101, 0b1011, 0b1111] {
            let line: Vec<String> = [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
                .iter()
                .map(|&a| {
                    let size = DVec2::new(a, 1.0);
                    let shaped = Shaped::new(template(mask).unwrap(), mask, size, test_inset(size));
                    format!("{a}: {:.3}", shaped.quality)
                })
                .collect();
            println!("{mask:04b}  {}", line.join(", "));
        }
        // In square cells every template stays above the refinement bound.
        for mask in [0b0001u8, 0b1001, 0b0101, 0b1011, 0b1111] {
            let square = Shaped::new(
                template(mask).unwrap(),
                mask,
                DVec2::ONE,
                test_inset(DVec2::ONE),
            );
            assert!(square.quality >= 0.44, "{mask:04b}: {}", square.quality);
        }
    }

    /// The refined picture meshes (every pattern occurs: bars, corners, single cells,
    /// pinches kept and split) are valid meshes (`from_parts` checks loops and orientation)
    /// with the staircase's Betti numbers, its area, a loop per staircase loop of the same
    /// curve, and each split side three equal thirds.
    #[test]
    fn refined_staircases_keep_their_curves_and_topology() {
        for pinches in [PinchMode::Keep, PinchMode::Split] {
            let mesh = picture_mesh(PICTURE, pinches);
            let result = refine_boundary(&mesh, test_inset(mesh.grid().cell_size())).unwrap();
            let split = result.split_sides();
            let Refined {
                mesh: refined,
                chords,
            } = result;
            assert_eq!(refined.betti(), mesh.betti());
            let area = |m: &QuadMesh| -> f64 {
                m.quads()
                    .iter()
                    .map(|q| {
                        let c = q.map(|v| m.nodes()[v as usize]);
                        0.5 * (0..4).map(|k| c[k].perp_dot(c[(k + 1) % 4])).sum::<f64>()
                    })
                    .sum()
            };
            assert!((area(&refined) - area(&mesh)).abs() < 1e-9);
            let sides: usize = mesh.loops().iter().map(|l| l.sides.len()).sum();
            assert_eq!(split, sides, "every side of the picture is split");
            assert_eq!(chords.len(), 2 * sides, "two nodes added on every side");
            assert_eq!(refined.loops().len(), mesh.loops().len());
            for (l, r) in mesh.loops().iter().zip(refined.loops()) {
                assert_eq!(r.sides.len(), 3 * l.sides.len());
                assert_eq!(r.kind, l.kind);
                for (t, s) in l.sides.iter().enumerate() {
                    let [a, b] = mesh.side_nodes(*s).map(|v| mesh.nodes()[v as usize]);
                    for i in 0..3 {
                        let [c, d] = refined
                            .side_nodes(r.sides[3 * t + i])
                            .map(|v| refined.nodes()[v as usize]);
                        let want = [a.lerp(b, i as f64 / 3.0), a.lerp(b, (i + 1) as f64 / 3.0)];
                        assert!(c.distance(want[0]) < 1e-12 && d.distance(want[1]) < 1e-12);
                    }
                    // The two new nodes of the side know where on it they are.
                    for i in 1..3 {
                        let v = refined.side_nodes(r.sides[3 * t + i])[0];
                        let k = chords.binary_search_by_key(&v, |c| c.0).unwrap();
                        let (_, ends, at) = chords[k];
                        assert_eq!(ends, mesh.side_nodes(*s));
                        assert!((at - i as f64 / 3.0).abs() < 1e-15);
                    }
                }
            }
        }
    }

    /// A one-side template on a side much longer than its cell is deep would have elements
    /// below the bound: such cells stay whole, the others are refined, and the mesh is valid.
    /// Along x and along y (the template turned a quarter).
    #[test]
    fn long_thin_cells_stay_whole() {
        for (aspect, middle_refined) in [(2.0, true), (8.0, false)] {
            for along_y in [false, true] {
                // Two rows of four cells `aspect` long and 1 deep, all retained (or two
                // columns of four, turned): the middle cells of each row have one boundary
                // side, along their long side.
                let (size, nx, ny) = if along_y {
                    (DVec2::new(2.0, 4.0 * aspect), 2, 4)
                } else {
                    (DVec2::new(4.0 * aspect, 2.0), 4, 2)
                };
                let grid = Grid::new(BBox::new(DVec2::ZERO, size), nx, ny).unwrap();
                let mask: BitVec = BitVec::repeat(true, 8);
                let mesh = QuadMesh::extract(&grid, &mask, PinchMode::Keep).unwrap();
                let refined = refine_boundary(&mesh, test_inset(mesh.grid().cell_size()))
                    .unwrap()
                    .mesh;
                assert_eq!(refined.betti(), [1, 0]);
                let middle: [usize; 4] = if along_y { [2, 3, 4, 5] } else { [1, 2, 5, 6] };
                for e in middle {
                    let whole = refined.quads()[e] == mesh.quads()[e];
                    assert_eq!(whole, !middle_refined, "element {e} at aspect {aspect}");
                }
                for q in refined.quads() {
                    let q = sj(q.map(|v| refined.nodes()[v as usize]));
                    assert!(q >= REFINE_MIN_QUALITY, "{q} at aspect {aspect}");
                }
            }
        }
    }
}
