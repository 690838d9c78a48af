//! Figure 7: non-convergence under refinement.
//!
//! **One joint.** Material is two triangles standing on the line `y = 0`, touching only at
//! the corner `c = (2/3, 0)`: the left one, `(-2, 0), c, (-2, 8)`, is bounded by the line of
//! slope −3 through `c`; the right one, `c, (4, 0), (4, 4 − 2/3)`, by the line of slope 1.
//! Between them a void wedge opens upwards from `c`, and below `y = 0` is void, so the two
//! blocks can only be joined by the cells at the corner. (Their far edges are grid lines at
//! every level and their columns of material are bottom-anchored, so they add no components
//! of their own.) The grid is the unit grid from `(-2, 0)` refined by halving: `h = 2^-m`.
//! `2/3 = 0.101010…₂`, so at level `m` the corner sits `2/3` of the way along its square's
//! bottom edge for even `m` and `1/3` for odd `m`. Exactly: with the corner at `2h/3` the
//! left triangle fills `∫₀ʰ (2h/3 − y/3) dy = h²/2` of the square and the right one `h²/18`,
//! total `5/9` (blue, retained); at `h/3` they fill `h²/6 + 2h²/9 = 7/18` (red, open). Above
//! the bottom row the gap is wider than a cell, so only the corner square can join them.
//!
//! Deep levels use a *window*: the 9 × 6 cells around the corner square, at the fine cell
//! size. Exact fractions depend on the cell alone, so a window's cells are the whole grid's,
//! and its components are the whole grid's because every join is in the bottom two rows of
//! the window (checked against the whole grid at the levels where that is affordable).
//!
//! **Two joints.** The rectangle `[-3, 6] × [0, 8]` minus a void quadrilateral that touches
//! the bottom edge at `(2/3, 0)` (the joint above, slopes −3 and 1) and the top edge at
//! `(1/3, 8)` (the same joint mirrored in `y`, so with the corner at `1/3` it is red when the
//! bottom one is blue). The two sides of the rectangle are joined by whichever joint is blue.

use anyhow::{Context, ensure};
use glam::DVec2;
use serde_json::json;
use vfgrid::Grid;

use super::pipeline::{self, Measured, Panel, ring, soup};
use super::{Claim, Figure, Params};

const CORNER: f64 = 2.0 / 3.0;
const TOP_CORNER: f64 = 1.0 / 3.0;
const TOP: f64 = 8.0;
/// Levels of the windows.
const LEVELS: u32 = 30;
/// Levels computed on the whole grid as well.
const FULL_LEVELS: u32 = 7;
const BLUE: f64 = 5.0 / 9.0;
const RED: f64 = 7.0 / 18.0;
const TOLERANCE: f64 = 1e-6;

fn left_triangle() -> Vec<DVec2> {
    ring(&[
        DVec2::new(-2.0, 0.0),
        DVec2::new(CORNER, 0.0),
        DVec2::new(-2.0, 3.0 * (CORNER + 2.0)),
    ])
}

fn right_triangle() -> Vec<DVec2> {
    ring(&[
        DVec2::new(CORNER, 0.0),
        DVec2::new(4.0, 0.0),
        DVec2::new(4.0, 4.0 - CORNER),
    ])
}

/// The two sides of the two-joint rectangle.
fn two_joints() -> Vec<Vec<DVec2>> {
    let (x1, x2) = (CORNER, TOP_CORNER);
    // Left boundary of the void: slope −3 up from (x1, 0), slope 3 down from (x2, TOP).
    let yp = (3.0 * (x1 - x2) + TOP) / 2.0;
    let p = DVec2::new(x1 - yp / 3.0, yp);
    // Right boundary: slope 1 up from (x1, 0), slope −1 down from (x2, TOP).
    let yq = (x2 - x1 + TOP) / 2.0;
    let q = DVec2::new(x1 + yq, yq);
    vec![
        ring(&[
            DVec2::new(-3.0, 0.0),
            DVec2::new(x1, 0.0),
            p,
            DVec2::new(x2, TOP),
            DVec2::new(-3.0, TOP),
        ]),
        ring(&[
            DVec2::new(x1, 0.0),
            DVec2::new(6.0, 0.0),
            DVec2::new(6.0, TOP),
            DVec2::new(x2, TOP),
            q,
        ]),
    ]
}

fn block() -> Vec<Vec<DVec2>> {
    vec![ring(&[
        DVec2::new(-3.0, 0.0),
        DVec2::new(6.0, 0.0),
        DVec2::new(6.0, TOP),
        DVec2::new(-3.0, TOP),
    ])]
}

/// Rounded to 6 decimals for summary.json: deep levels carry rounding of order 2^m ulp
/// (the corner is the double nearest 2/3), which must not reach the snapshot.
fn r6(x: f64) -> f64 {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 { 0.0 } else { r }
}

fn h(m: u32) -> f64 {
    1.0 / f64::from(1u32 << m)
}

/// The 9 × 6 window of level `m` around the square whose bottom (or, `top`, top) edge
/// holds the corner at `x`; the corner square is window cell `(4, 0)` (or `(4, 5)`).
fn window(x: f64, m: u32, top: bool) -> anyhow::Result<Grid> {
    let h = h(m);
    let k = (x / h).floor();
    let y0 = if top { TOP - 6.0 * h } else { 0.0 };
    Grid::from_origin(DVec2::new((k - 4.0) * h, y0), DVec2::splat(h), 9, 6).context("window")
}

struct JointLevel {
    m: u32,
    /// Where the corner sits along its square's bottom edge, in cells.
    position: f64,
    left: f64,
    right: f64,
    total: f64,
    b0: usize,
    full_b0: Option<usize>,
}

struct TwoLevel {
    m: u32,
    bottom_b0: usize,
    top_b0: usize,
    bottom_fraction: f64,
    top_fraction: f64,
    /// Measured on the whole grid, with the solid block's, and the diagram.
    full: Option<FullTwo>,
}

struct FullTwo {
    betti: [usize; 2],
    block_betti: [usize; 2],
    /// `(dim, birth, death)` of the two-joint diagram.
    features: Vec<(u8, f64, Option<f64>)>,
    block_features: Vec<(u8, f64, Option<f64>)>,
    /// Cells of the H1 feature's birth, if any: which joint closed the loop.
    hole_birth_cell: Option<[usize; 2]>,
    /// Cell of the finite H0 feature's death: which joint joined the sides first.
    join_cell: Option<[usize; 2]>,
}

impl TwoLevel {
    fn connected(&self) -> (bool, bool) {
        (self.bottom_b0 == 1, self.top_b0 == 1)
    }

    /// Betti numbers implied by the two windows: the sides are joined by each connected joint.
    fn implied(&self) -> [usize; 2] {
        match self.connected() {
            (true, true) => [1, 1],
            (false, false) => [2, 0],
            _ => [1, 0],
        }
    }
}

fn joint_level(
    both: &pipeline::Geometry,
    left: &pipeline::Geometry,
    right: &pipeline::Geometry,
    m: u32,
    params: &Params,
) -> anyhow::Result<(JointLevel, Measured)> {
    let grid = window(CORNER, m, false)?;
    let w = pipeline::measure(both, grid, params.method)?;
    let full_b0 = if m <= FULL_LEVELS {
        let g = Grid::from_origin(DVec2::new(-2.0, 0.0), DVec2::splat(h(m)), 6 << m, 8 << m)
            .context("whole grid")?;
        Some(pipeline::measure(both, g, params.method)?.betti[0])
    } else {
        None
    };
    let k = (CORNER / h(m)).floor();
    Ok((
        JointLevel {
            m,
            position: CORNER / h(m) - k,
            left: pipeline::cell_fraction(left, &grid, 4, 0, params.method)?,
            right: pipeline::cell_fraction(right, &grid, 4, 0, params.method)?,
            total: w.get(4, 0),
            b0: w.betti[0],
            full_b0,
        },
        w,
    ))
}

fn two_level(
    two: &pipeline::Geometry,
    block: &pipeline::Geometry,
    m: u32,
    params: &Params,
) -> anyhow::Result<(TwoLevel, Option<Measured>)> {
    let bottom = pipeline::measure(two, window(CORNER, m, false)?, params.method)?;
    let top = pipeline::measure(two, window(TOP_CORNER, m, true)?, params.method)?;
    let (full, picture) = if m <= FULL_LEVELS {
        let g = Grid::from_origin(DVec2::new(-3.0, 0.0), DVec2::splat(h(m)), 9 << m, 8 << m)
            .context("whole grid")?;
        let f = pipeline::measure(two, g, params.method)?;
        let b = pipeline::measure(block, g, params.method)?;
        let intervals = f.diagram.intervals();
        let full = FullTwo {
            betti: f.betti,
            block_betti: b.betti,
            features: f.diagram.values(),
            block_features: b.diagram.values(),
            hole_birth_cell: intervals.iter().find(|i| i.dim == 1).map(|i| i.birth_cell),
            join_cell: intervals
                .iter()
                .filter(|i| i.dim == 0 && i.death.is_some())
                .max_by(|a, b| a.birth.total_cmp(&b.birth))
                .and_then(|i| i.death_cell),
        };
        (Some(full), Some(f))
    } else {
        (None, None)
    };
    Ok((
        TwoLevel {
            m,
            bottom_b0: bottom.betti[0],
            top_b0: top.betti[0],
            bottom_fraction: bottom.get(4, 0),
            top_fraction: top.get(4, 5),
            full,
        },
        picture,
    ))
}

/// The value of `values` farthest from `want`.
fn worst(values: impl Iterator<Item = f64>, want: f64) -> f64 {
    values.fold(want, |a: f64, b: f64| {
        if (b - want).abs() > (a - want).abs() {
            b
        } else {
            a
        }
    })
}

fn fmt_features(f: &[(u8, f64, Option<f64>)]) -> String {
    f.iter()
        .map(|(d, b, de)| match de {
            Some(x) => format!("H{d} [{:.4}, {:.4})", b, x),
            None => format!("H{d} [{:.4}, -)", b),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn run(params: &Params) -> anyhow::Result<Figure> {
    let (l_ring, r_ring) = (left_triangle(), right_triangle());
    let both = soup(&[l_ring.clone(), r_ring.clone()])?;
    let left = soup(std::slice::from_ref(&l_ring))?;
    let right = soup(std::slice::from_ref(&r_ring))?;
    let mut joint = Vec::new();
    let mut joint_panels: Vec<Panel> = Vec::new();
    let curves = vec![l_ring.clone(), r_ring.clone()];
    for m in 0..=LEVELS {
        let (l, w) = joint_level(&both, &left, &right, m, params)?;
        if m <= 3 || m == 20 {
            joint_panels.push(pipeline::panel(
                &w,
                &curves,
                format!(
                    "m = {m}: corner at {:.3}, fraction {:.4}, b0 = {}",
                    l.position, l.total, l.b0
                ),
                &[],
                450,
            )?);
        }
        joint.push(l);
    }
    let two_rings = two_joints();
    let two = soup(&two_rings)?;
    let block = soup(&block())?;
    let mut twos = Vec::new();
    let mut two_panels = Vec::new();
    for m in 0..=LEVELS {
        let (t, picture) = two_level(&two, &block, m, params)?;
        if let (Some(p), true) = (picture, (2..=3).contains(&m)) {
            let (b, tp) = t.connected();
            two_panels.push(pipeline::panel(
                &p,
                &two_rings,
                format!(
                    "m = {m}: b0 = {}, b1 = {}; joined at the {}",
                    p.betti[0],
                    p.betti[1],
                    match (b, tp) {
                        (true, false) => "bottom",
                        (false, true) => "top",
                        (true, true) => "bottom and top",
                        _ => "nowhere",
                    }
                ),
                &[],
                450,
            )?);
        }
        twos.push(t);
    }

    // Claims, one joint.
    let even = |m: u32| m.is_multiple_of(2);
    let alternates = joint.iter().all(|l| l.b0 == if even(l.m) { 1 } else { 2 });
    let windows_agree = joint.iter().all(|l| l.full_b0.is_none_or(|b| b == l.b0));
    let positions_ok = joint.iter().all(|l| {
        let want = if even(l.m) { 2.0 / 3.0 } else { 1.0 / 3.0 };
        (l.position - want).abs() < TOLERANCE
    });
    let blue_ok = joint.iter().filter(|l| even(l.m)).all(|l| {
        (l.left - 0.5).abs() < TOLERANCE && l.total > 0.5 && (l.total - BLUE).abs() < TOLERANCE
    });
    let red_ok = joint
        .iter()
        .filter(|l| !even(l.m))
        .all(|l| l.total < 0.5 && (l.total - RED).abs() < TOLERANCE);
    let max_dev = |f: &dyn Fn(&JointLevel) -> f64| joint.iter().map(f).fold(0.0, f64::max);
    let left_dev = max_dev(&|l: &JointLevel| {
        if even(l.m) { (l.left - 0.5).abs() } else { 0.0 }
    });
    let blue_dev = max_dev(&|l: &JointLevel| {
        if even(l.m) {
            (l.total - BLUE).abs()
        } else {
            0.0
        }
    });
    let red_dev = max_dev(&|l: &JointLevel| {
        if even(l.m) {
            0.0
        } else {
            (l.total - RED).abs()
        }
    });
    let b0s: String = joint.iter().map(|l| l.b0.to_string()).collect();

    // Two joints.
    let exactly_one = twos.iter().all(|t| {
        let (b, tp) = t.connected();
        b != tp && b == even(t.m)
    });
    let disk = twos.iter().all(|t| t.implied() == [1, 0]);
    let alternating_joint = twos
        .windows(2)
        .all(|w| w[0].connected() != w[1].connected());
    let fulls: Vec<(u32, &FullTwo)> = twos
        .iter()
        .filter_map(|t| t.full.as_ref().map(|f| (t.m, f)))
        .collect();
    let full_match = twos
        .iter()
        .all(|t| t.full.as_ref().is_none_or(|f| f.betti == t.implied()));
    let like_block = fulls.iter().all(|(_, f)| f.betti == f.block_betti);
    let joined: String = twos
        .iter()
        .map(|t| match t.connected() {
            (true, false) => 'B',
            (false, true) => 'T',
            (true, true) => '2',
            _ => '0',
        })
        .collect();
    ensure!(
        !fulls.is_empty(),
        "no whole-grid level for the two-joint variant"
    );
    let first = fulls[0].1;
    let same_diagram = fulls.iter().all(|(_, f)| {
        f.features.len() == first.features.len()
            && f.features.iter().zip(&first.features).all(|(a, b)| {
                a.0 == b.0
                    && (a.1 - b.1).abs() < TOLERANCE
                    && match (a.2, b.2) {
                        (Some(x), Some(y)) => (x - y).abs() < TOLERANCE,
                        (None, None) => true,
                        _ => false,
                    }
            })
    });

    let claims = vec![
        Claim {
            id: "7.1".into(),
            claim: "Under refinement the mesh alternates between one and two connected components ad infinitum".into(),
            measured: format!(
                "components at m = 0..{LEVELS}: {b0s} (window of 9 x 6 cells; equal to the whole grid at m = 0..{FULL_LEVELS}: {})",
                if windows_agree { "yes" } else { "NO" }
            ),
            pass: alternates && windows_agree,
        },
        Claim {
            id: "7.2".into(),
            claim: "The square containing the corner has it 2/3 of the way along its bottom edge (blue), then 1/3 (red), alternately".into(),
            measured: format!(
                "position at even m: {:.9}, at odd m: {:.9} (worst over m = 0..{LEVELS})",
                worst(joint.iter().filter(|l| even(l.m)).map(|l| l.position), 2.0 / 3.0),
                worst(joint.iter().filter(|l| !even(l.m)).map(|l| l.position), 1.0 / 3.0),
            ),
            pass: positions_ok,
        },
        Claim {
            id: "7.3".into(),
            claim: "A blue square is exactly half filled by the left triangle and more than half with the right one; a red square is less than half filled".into(),
            measured: format!(
                "over m = 0..{LEVELS}: blue squares: left share 1/2 and total 5/9 = 1/2 + 1/18, red squares: total 7/18, each within {TOLERANCE:.0e} (deviations in the table below)"
            ),
            pass: blue_ok && red_ok,
        },
        Claim {
            id: "7.4".into(),
            claim: "With two such joints of opposite phase, the sides are always connected by exactly one of them, giving the homology of a disk".into(),
            measured: format!(
                "joined at (B = bottom, T = top) m = 0..{LEVELS}: {joined}; b0, b1 = 1, 0 at every level (whole grid at m = 0..{FULL_LEVELS}: {})",
                fulls
                    .iter()
                    .map(|(m, f)| format!("m={m}: {:?}", f.betti))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            pass: exactly_one && disk && full_match,
        },
        Claim {
            id: "7.5".into(),
            claim: "The homology does not change under refinement, but the local connectivity does".into(),
            measured: format!(
                "[b0, b1] = [1, 0] at every m = 0..{LEVELS}; the joint that joins the sides: {joined}"
            ),
            pass: disk && alternating_joint,
        },
        Claim {
            id: "7.6".into(),
            claim: "Persistent homology would not distinguish this case from a solid block of material".into(),
            measured: format!(
                "Betti numbers at threshold 1/2 equal the solid block's [1, 0] at m = 0..{FULL_LEVELS}: {}",
                if like_block { "yes" } else { "no" }
            ),
            pass: like_block,
        },
    ];

    let mut findings = vec![format!(
        "The whole persistence diagram does tell the two-joint rectangle from a solid block: at \
         every level m = 0..{FULL_LEVELS} it is {} (identical at every level: {}), where the \
         block's is {}. The finite H0 class is the two sides until the blue joint's square \
         enters (fraction 5/9); the H1 class is born when the red joint's square enters \
         (7/18) and closes a loop round the void. Both are born or die above or below 1/2, so \
         at the mesh threshold PH predicts a disk; and since the values repeat at every level, \
         PH cannot see that the joining joint alternates. Only the cells do: the join (death \
         cell of the H0 class) is at {}.",
        fmt_features(&first.features),
        if same_diagram { "yes" } else { "no" },
        fmt_features(&first.block_features),
        fulls
            .iter()
            .map(|(m, f)| format!(
                "m={m}: {}",
                match f.join_cell {
                    Some([_, 0]) => "bottom".to_string(),
                    Some([_, j]) if j + 1 == (8usize << *m) => "top".to_string(),
                    Some(c) => format!("{c:?}"),
                    None => "-".to_string(),
                }
            ))
            .collect::<Vec<_>>()
            .join(", ")
    )];
    findings.push(format!(
        "The corner is the double nearest 2/3, not 2/3, so the blue square's left share is 1/2 \
         only up to rounding that grows as 2^m ulp: {} through m = {LEVELS}, far from moving \
         the 1/2 test.",
        if left_dev < TOLERANCE {
            "below 1e-6"
        } else {
            "ABOVE 1e-6"
        }
    ));
    if twos
        .iter()
        .any(|t| t.full.is_some() && t.full.as_ref().is_some_and(|f| f.hole_birth_cell.is_none()))
    {
        findings.push("At some whole-grid level the two-joint diagram has no H1 class.".into());
    }

    let rows: Vec<Vec<String>> = joint
        .iter()
        .zip(&twos)
        .map(|(l, t)| {
            vec![
                l.m.to_string(),
                format!("2^-{}", l.m),
                format!("{:.6}", l.position),
                format!("{:.12}", l.left),
                format!("{:.12}", l.right),
                format!("{:.12}", l.total),
                if l.total >= 0.5 {
                    "blue (retained)"
                } else {
                    "red (open)"
                }
                .into(),
                l.b0.to_string(),
                l.full_b0.map_or("-".into(), |b| b.to_string()),
                format!("{:.6} / {:.6}", t.bottom_fraction, t.top_fraction),
                match t.connected() {
                    (true, false) => "bottom",
                    (false, true) => "top",
                    (true, true) => "both",
                    _ => "neither",
                }
                .into(),
                format!("{:?}", t.implied()),
                t.full.as_ref().map_or("-".into(), |f| {
                    format!("{:?} / {:?}", f.betti, f.block_betti)
                }),
            ]
        })
        .collect();
    let markdown = format!(
        "Largest deviations over m = 0..{LEVELS}: blue left share from 1/2 {left_dev:.1e}, blue total \
         from 5/9 {blue_dev:.1e}, red total from 7/18 {red_dev:.1e}.\n\n\
         One joint (window of 9 x 6 cells at every level) and two joints:\n\n{}\n",
        pipeline::table(
            &[
                "m",
                "h",
                "corner along edge",
                "left share",
                "right share",
                "corner square",
                "colour",
                "components",
                "whole grid",
                "two joints: bottom / top square",
                "joined at",
                "[b0, b1] from windows",
                "whole grid [b0, b1] / solid block",
            ],
            &rows,
        )
    );
    let data = json!({
        "corner": r6(CORNER),
        "top_corner": r6(TOP_CORNER),
        "levels": joint.iter().zip(&twos).map(|(l, t)| json!({
            "m": l.m,
            "corner_along_edge": r6(l.position),
            "corner_square": {"left": r6(l.left), "right": r6(l.right), "total": r6(l.total)},
            "components": l.b0,
            "components_whole_grid": l.full_b0,
            "two_joints": {
                "bottom_square": r6(t.bottom_fraction),
                "top_square": r6(t.top_fraction),
                "bottom_joined": t.connected().0,
                "top_joined": t.connected().1,
                "betti_from_windows": t.implied(),
                "whole_grid": t.full.as_ref().map(|f| json!({
                    "betti": f.betti,
                    "solid_block_betti": f.block_betti,
                    "diagram": f.features.iter().map(|(d, b, de)| json!([d, r6(*b), de.map(r6)])).collect::<Vec<_>>(),
                    "solid_block_diagram": f.block_features.iter().map(|(d, b, de)| json!([d, r6(*b), de.map(r6)])).collect::<Vec<_>>(),
                })),
            },
        })).collect::<Vec<_>>(),
    });
    Ok(Figure {
        figure: 7,
        title: "non-convergence: two triangles meeting at (2/3, 0)".into(),
        construction: "One joint: triangles (-2,0),(2/3,0),(-2,8) (edge of slope -3 through the \
                       corner) and (2/3,0),(4,0),(4,10/3) (slope 1), void between them and below \
                       y = 0; unit grid from (-2, 0) refined by halving, m = 0..30. Two joints: \
                       [-3,6] x [0,8] minus the void quadrilateral (2/3,0), (9/2,23/6), (1/3,8), \
                       (-5/6,9/2), i.e. the joint at the bottom and its mirror image (corner at \
                       1/3, opposite phase) at the top."
            .into(),
        claims,
        findings,
        data,
        markdown,
        pictures: vec![
            (
                "fig7_joint.svg".into(),
                pipeline::compose(
                    &joint_panels,
                    3,
                    "Figure 7: the corner square alternates blue (5/9) and red (7/18) under refinement",
                ),
            ),
            (
                "fig7_two_joints.svg".into(),
                pipeline::compose(
                    &two_panels,
                    2,
                    "Figure 7, two joints: always a disk, joined alternately at the bottom and the top",
                ),
            ),
        ],
    })
}
