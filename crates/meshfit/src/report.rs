//! What fitting did and how good the result is, per mesh.

use glam::DVec2;
use rayon::prelude::*;

use crate::index::{SegmentIndex, bucket_grid};
use crate::interface::Interface;

/// Element quality of a fitted mesh.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Quality {
    /// The smallest scaled Jacobian of any element (`None` for an empty mesh).
    pub min_scaled_jacobian: Option<f64>,
    /// The mean over elements of each element's scaled Jacobian.
    pub avg_scaled_jacobian: Option<f64>,
    /// Elements whose scaled Jacobian is below 0.2.
    pub below_0_2: usize,
    /// Elements whose scaled Jacobian is below 0.5.
    pub below_0_5: usize,
    /// Elements whose scaled Jacobian is not positive: 0 in every mesh returned.
    pub non_positive: usize,
}

impl Quality {
    /// The quality of elements with these scaled Jacobians.
    pub fn of(sjs: &[f64]) -> Quality {
        let n = sjs.len();
        let min = sjs.iter().copied().fold(f64::INFINITY, f64::min);
        let sum: f64 = sjs.iter().sum();
        Quality {
            min_scaled_jacobian: (n > 0).then_some(min),
            avg_scaled_jacobian: (n > 0).then_some(sum / n as f64),
            below_0_2: sjs.iter().filter(|&&q| q < 0.2).count(),
            below_0_5: sjs.iter().filter(|&&q| q < 0.5).count(),
            non_positive: sjs.iter().filter(|&&q| q <= 0.0).count(),
        }
    }
}

/// An element below the quality floor: where and by how much.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Shortfall {
    /// Element id (0-based) in the fitted mesh.
    pub element: u32,
    /// The element's centroid (mean of its corners).
    pub centroid: DVec2,
    /// Its scaled Jacobian.
    pub scaled_jacobian: f64,
    /// `floor − scaled_jacobian`.
    pub short_by: f64,
}

/// A boundary node that is not on the interface, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NodeNote {
    /// Node id (0-based) in the fitted mesh.
    pub node: u32,
    /// Where it is.
    pub position: DVec2,
    /// Its distance to the interface, `None` when no interface lies within the search
    /// reach.
    pub distance: Option<f64>,
}

/// Where the boundary nodes went and how close they are to the interface.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoundaryReport {
    /// Boundary nodes (nodes on the loops).
    pub nodes: usize,
    /// Nodes put on the interface by projection (and left there by smoothing).
    pub projected: usize,
    /// Nodes put exactly on a corner of the interface.
    pub on_corners: usize,
    /// Corners of the interface near the boundary that no node took (two corners closer
    /// than a cell compete for one node), at most `max_listed` of them.
    pub corners_missed: Vec<DVec2>,
    /// Nodes with no interface within the projection radius: left at their grid position.
    pub unprojected: Vec<NodeNote>,
    /// Kept pinch nodes: fixed at their grid position, so both wedges keep meeting there.
    pub pinches: usize,
    /// Nodes moved back toward their grid position to keep the guarantees (listed up to
    /// `max_listed`).
    pub relaxed: Vec<NodeNote>,
    /// Number of relaxed nodes (the list may be shorter).
    pub relaxed_total: usize,
    /// The largest distance from a boundary node to the interface (nodes with an interface
    /// within reach).
    pub max_distance: f64,
    /// The root mean square of those distances.
    pub rms_distance: f64,
}

/// The Hausdorff distance between the mesh boundary and the interface, sampled.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Hausdorff {
    /// Largest distance from a sample of the mesh boundary to the interface (every boundary
    /// node and edge midpoint, the interface searched along the edge's normal).
    pub mesh_to_interface: f64,
    /// Largest distance from a sample of the interface to the mesh boundary (interface
    /// points found by root finding along four horizontal and four vertical lines through
    /// every grid cell within one cell of the staircase boundary).
    pub interface_to_mesh: f64,
    /// The larger of the two.
    pub distance: f64,
    /// Boundary samples taken.
    pub mesh_samples: usize,
    /// Interface samples found.
    pub interface_samples: usize,
    /// Samples with nothing within `reach` (their distance counts as `reach`: a lower bound).
    pub saturated: usize,
    /// The search reach: two cell diagonals.
    pub reach: f64,
}

/// The area of the mesh against the exact area inside.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AreaReport {
    /// The mesh's area (sum of element areas).
    pub mesh: f64,
    /// The exact area inside, as given (the sum of fractions times the cell area).
    pub exact: Option<f64>,
    /// `(mesh − exact) / exact`.
    pub relative_error: Option<f64>,
}

/// Everything [`fit`](crate::fit) reports about one fitted mesh.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitReport {
    /// Whether a pillow layer was inserted.
    pub pillow: bool,
    /// Boundary sides of the cells split in three (`FitOptions::refine_boundary`; 0 without).
    pub refined_sides: usize,
    /// Nodes of the fitted mesh.
    pub nodes: usize,
    /// Elements of the fitted mesh.
    pub elements: usize,
    /// Of which pillow elements.
    pub pillow_elements: usize,
    /// Element quality.
    pub quality: Quality,
    /// The quality floor (`FitOptions::min_quality`).
    pub target: f64,
    /// Elements below the floor, worst first (up to `max_listed`): where and by how much.
    pub shortfalls: Vec<Shortfall>,
    /// Number of elements below the floor.
    pub shortfalls_total: usize,
    /// The boundary nodes.
    pub boundary: BoundaryReport,
    /// Mesh boundary against interface (`None` unless `FitOptions::hausdorff`).
    pub hausdorff: Option<Hausdorff>,
    /// Area.
    pub area: AreaReport,
    /// `[b0, b1]` of the fitted mesh (from its node graph and Euler characteristic): equal
    /// to those of the cells it was fitted to.
    pub betti: [usize; 2],
    /// Optimisation passes made.
    pub smoothing_passes: usize,
    /// Relaxation rounds needed to meet the guarantees (0 when the smoothed mesh met them).
    pub relax_rounds: usize,
    /// True when the relaxation fell back to the fully relaxed mesh (the pillowed staircase, refined or not).
    pub fell_back: bool,
}

impl std::fmt::Display for FitReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let opt = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |v| format!("{v:.6}"));
        let q = &self.quality;
        writeln!(
            f,
            "  Fitted mesh:          {} nodes, {} elements ({} pillow)",
            self.nodes, self.elements, self.pillow_elements
        )?;
        if self.refined_sides > 0 {
            writeln!(
                f,
                "  Boundary refinement:  {} cell sides split in three",
                self.refined_sides
            )?;
        }
        writeln!(f, "  Min Scaled Jacobian:  {}", opt(q.min_scaled_jacobian))?;
        writeln!(f, "  Avg Scaled Jacobian:  {}", opt(q.avg_scaled_jacobian))?;
        writeln!(
            f,
            "  SJ < 0.2 / < 0.5:     {} / {}",
            q.below_0_2, q.below_0_5
        )?;
        writeln!(
            f,
            "  Below floor {:.3}:    {}{}",
            self.target,
            self.shortfalls_total,
            self.shortfalls.first().map_or(String::new(), |s| format!(
                " (worst: element {} at ({:.6}, {:.6}), SJ {:.4}, short by {:.4})",
                s.element, s.centroid.x, s.centroid.y, s.scaled_jacobian, s.short_by
            ))
        )?;
        let b = &self.boundary;
        writeln!(
            f,
            "  Boundary nodes:       {} ({} projected, {} on corners, {} unprojected, {} pinches, {} relaxed)",
            b.nodes,
            b.projected,
            b.on_corners,
            b.unprojected.len(),
            b.pinches,
            b.relaxed_total
        )?;
        writeln!(
            f,
            "  Node to interface:    max {:.3e}, rms {:.3e}",
            b.max_distance, b.rms_distance
        )?;
        if let Some(h) = &self.hausdorff {
            writeln!(
                f,
                "  Hausdorff:            {:.3e} (mesh->interface {:.3e}, interface->mesh {:.3e})",
                h.distance, h.mesh_to_interface, h.interface_to_mesh
            )?;
        }
        match (self.area.exact, self.area.relative_error) {
            (Some(exact), Some(err)) => writeln!(
                f,
                "  Area:                 {:.6} (exact {:.6}, error {:+.3e})",
                self.area.mesh, exact, err
            )?,
            _ => writeln!(f, "  Area:                 {:.6}", self.area.mesh)?,
        }
        write!(
            f,
            "  Betti numbers:        b0 = {}, b1 = {}",
            self.betti[0], self.betti[1]
        )
    }
}

/// Distance from `p` to the closed segment `ab`.
pub(crate) fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let len_sq = d.length_squared();
    let t = if len_sq > 0.0 {
        ((p - a).dot(d) / len_sq).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * d)
}

/// Distance from `p` to the interface found along `±n` within `reach` (when neither crosses
/// it, along `n` turned by ±45° and ±90°): the nearest crossing, or the distance to the
/// straight piece it lies on when that is smaller. An upper bound on the Euclidean
/// distance; exact when the nearest interface point lies on that piece or along a direction
/// tried. `None` when no direction crosses the interface within `reach`.
///
/// The paths grow in stages ([`REACH_STAGES`] of `reach`), each stage tried only when the
/// shorter paths cross nothing: a walk costs what the segments near its path cost, and most
/// points are far closer to the interface than `reach`. A crossing found in a stage is the
/// first along that direction at any longer reach; a direction that crosses only beyond the
/// stage is not looked at, so its piece cannot lower the answer.
pub(crate) fn distance_along(
    iface: &(impl Interface + ?Sized),
    p: DVec2,
    n: DVec2,
    reach: f64,
) -> Option<f64> {
    let d45 = DVec2::from_angle(std::f64::consts::FRAC_PI_4);
    let tries: [&[DVec2]; 2] = [
        &[n, -n],
        &[
            d45.rotate(n),
            -d45.rotate(n),
            d45.rotate(-n.perp()),
            -d45.rotate(-n.perp()),
            n.perp(),
            -n.perp(),
        ],
    ];
    for dirs in tries {
        for stage in REACH_STAGES {
            if let Some(d) = nearest_along(iface, p, dirs, stage * reach) {
                return Some(d);
            }
        }
    }
    None
}

/// The fractions of the reach [`distance_along`] tries in turn.
const REACH_STAGES: [f64; 3] = [1.0 / 32.0, 0.25, 1.0];

/// The nearest of the first crossings of the paths from `p` along `dirs` within `reach`
/// (each lowered to the distance to its straight piece when that is smaller).
fn nearest_along(
    iface: &(impl Interface + ?Sized),
    p: DVec2,
    dirs: &[DVec2],
    reach: f64,
) -> Option<f64> {
    let mut ends = [DVec2::ZERO; 6];
    for (end, &dir) in ends.iter_mut().zip(dirs) {
        *end = p + reach * dir;
    }
    let mut out = [None; 6];
    let out = &mut out[..dirs.len()];
    iface.first_crossings(p, &ends[..dirs.len()], out);
    out.iter()
        .flatten()
        .map(|c| {
            let d = c.point.distance(p);
            c.piece
                .map_or(d, |(a, b)| d.min(point_segment_distance(p, a, b)))
        })
        .reduce(f64::min)
}

/// The sampled Hausdorff distance between the boundary edges `edges` (positions `pos`) and
/// the interface near the cells `band` of `grid` (cell indices, ascending).
///
/// The interface samples are the crossings of four horizontal and four vertical lines
/// through every band cell; each line is walked once over every run of consecutive band
/// cells it passes (the same points as cell by cell, with one walk per run). A sample's
/// distance to the mesh boundary is looked for first among the edges within a cell of it:
/// an edge outside that box is farther than the box's half width, so when the nearest
/// edge found is closer, it is the nearest within the reach.
pub(crate) fn hausdorff(
    iface: &(impl Interface + ?Sized),
    pos: &[DVec2],
    edges: &[[u32; 2]],
    grid: &vfgrid::Grid,
    band: &[usize],
    reach: f64,
    cell: f64,
) -> Hausdorff {
    // Each edge's first node and its midpoint (where a chord of a curve is farthest from
    // it); the last node is the next edge's first.
    const EDGE_SAMPLES: usize = 2;
    let mesh_d: Vec<f64> = edges
        .par_iter()
        .flat_map_iter(|e| {
            let (a, b) = (pos[e[0] as usize], pos[e[1] as usize]);
            let d = b - a;
            let n = DVec2::new(d.y, -d.x).normalize_or_zero();
            (0..EDGE_SAMPLES).map(move |k| {
                let p = a + d * (k as f64 / EDGE_SAMPLES as f64);
                distance_along(iface, p, n, reach).unwrap_or(f64::INFINITY)
            })
        })
        .collect();
    // Interface samples along four lines each way through every band cell, walked over runs
    // of consecutive band cells: rows of the band for the horizontal lines, columns for the
    // vertical ones.
    const LINES: usize = 4;
    let nx = grid.nx();
    let mut runs: Vec<(bool, usize, usize, usize)> = Vec::new();
    let mut run_of = |horizontal: bool, cells: &mut dyn Iterator<Item = (usize, usize)>| {
        let mut current: Option<(usize, usize, usize)> = None;
        for (line, at) in cells {
            current = match current {
                Some((l, from, to)) if l == line && to + 1 == at => Some((l, from, at)),
                Some((l, from, to)) => {
                    runs.push((horizontal, l, from, to));
                    Some((line, at, at))
                }
                None => Some((line, at, at)),
            };
        }
        if let Some((l, from, to)) = current {
            runs.push((horizontal, l, from, to));
        }
    };
    run_of(true, &mut band.iter().map(|&c| (c / nx, c % nx)));
    let mut by_column: Vec<(usize, usize)> = band.iter().map(|&c| (c % nx, c / nx)).collect();
    by_column.sort_unstable();
    run_of(false, &mut by_column.into_iter());
    let samples: Vec<DVec2> = runs
        .par_iter()
        .flat_map_iter(|&(horizontal, line, from, to)| {
            let mut pts = Vec::new();
            let mut out = Vec::new();
            let (lo, hi) = if horizontal {
                (grid.cell_bbox(from, line), grid.cell_bbox(to, line))
            } else {
                (grid.cell_bbox(line, from), grid.cell_bbox(line, to))
            };
            for k in 0..LINES {
                let f = (k as f64 + 0.5) / LINES as f64;
                let (a, b) = if horizontal {
                    let y = lo.min.y + f * (lo.max.y - lo.min.y);
                    (DVec2::new(lo.min.x, y), DVec2::new(hi.max.x, y))
                } else {
                    let x = lo.min.x + f * (lo.max.x - lo.min.x);
                    (DVec2::new(x, lo.min.y), DVec2::new(x, hi.max.y))
                };
                iface.crossings(a, b, false, &mut out);
                pts.extend(out.iter().map(|c| c.point));
            }
            pts
        })
        .collect();
    let interface_d: Vec<f64> = if edges.is_empty() {
        vec![f64::INFINITY; samples.len()]
    } else {
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for e in edges {
            for &v in e {
                lo = lo.min(pos[v as usize]);
                hi = hi.max(pos[v as usize]);
            }
        }
        for &p in &samples {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let lo = lo - DVec2::splat(reach);
        let hi = hi + DVec2::splat(reach);
        let (size, nx, ny) = bucket_grid(lo, hi, cell, edges.len());
        let index = SegmentIndex::new(
            edges
                .iter()
                .map(|e| (pos[e[0] as usize], pos[e[1] as usize])),
            lo,
            size,
            nx,
            ny,
        );
        let first = cell.min(reach);
        samples
            .par_iter()
            .map_init(Vec::new, |near, &p| {
                let mut nearest = |r: f64| {
                    index.query(p - DVec2::splat(r), p + DVec2::splat(r), near);
                    near.iter()
                        .map(|&k| {
                            let e = edges[k as usize];
                            point_segment_distance(p, pos[e[0] as usize], pos[e[1] as usize])
                        })
                        .filter(|&d| d <= reach)
                        .fold(f64::INFINITY, f64::min)
                };
                let d = nearest(first);
                if d <= first { d } else { nearest(reach) }
            })
            .collect()
    };
    let saturated = mesh_d
        .iter()
        .chain(&interface_d)
        .filter(|d| d.is_infinite())
        .count();
    let cap = |d: f64| if d.is_finite() { d } else { reach };
    let m2i = mesh_d.iter().map(|&d| cap(d)).fold(0.0, f64::max);
    let i2m = interface_d.iter().map(|&d| cap(d)).fold(0.0, f64::max);
    Hausdorff {
        mesh_to_interface: m2i,
        interface_to_mesh: i2m,
        distance: m2i.max(i2m),
        mesh_samples: mesh_d.len(),
        interface_samples: samples.len(),
        saturated,
        reach,
    }
}
