//! The quality report of a mesh, in the shape Sculpt prints.

use glam::DVec3;
use rayon::prelude::*;

use crate::hex::HexMesh;
use crate::mesh::QuadMesh;

/// Counts and element quality of a mesh, as Sculpt prints them after meshing.
///
/// Computed from the node positions, so it stays right after nodes move
/// ([`QuadMesh::nodes_mut`]).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct QualityReport {
    /// Nodes.
    pub nodes: usize,
    /// Elements.
    pub elements: usize,
    /// Element blocks: 1, or 0 for an empty mesh.
    pub blocks: usize,
    /// Node sets written (one per side set).
    pub node_sets: usize,
    /// Side sets written (`outer` and one per hole, or per cavity for a hex mesh).
    pub side_sets: usize,
    /// The smallest scaled Jacobian of any element (`None` for an empty mesh).
    pub min_scaled_jacobian: Option<f64>,
    /// The mean over elements of each element's scaled Jacobian.
    pub avg_scaled_jacobian: Option<f64>,
    /// Elements whose scaled Jacobian is not positive (inverted or degenerate).
    pub non_positive_jacobians: usize,
    /// The shortest element edge.
    pub min_edge_length: Option<f64>,
}

/// The scaled Jacobian of a quad with corners `p` (counter-clockwise): the smallest over the
/// four corners of `cross(e1, e2) / (|e1| |e2|)`, where `e1` and `e2` run from the corner to
/// its next and previous corner. 1 for a rectangle, negative at a reflex or inverted corner.
///
/// # Robustness
/// A corner with a zero-length edge gives 0 (degenerate), not NaN.
pub fn scaled_jacobian(p: [glam::DVec2; 4]) -> f64 {
    let mut min = f64::INFINITY;
    for k in 0..4 {
        let e1 = p[(k + 1) % 4] - p[k];
        let e2 = p[(k + 3) % 4] - p[k];
        let norm = e1.length() * e2.length();
        let j = if norm > 0.0 {
            e1.perp_dot(e2) / norm
        } else {
            0.0
        };
        min = min.min(j);
    }
    min
}

/// For each HEX8 corner, its three neighbours along the element's edges, ordered so their
/// triple product is positive in an undistorted element (right-handed).
const HEX_CORNER_EDGES: [[usize; 3]; 8] = [
    [1, 3, 4],
    [2, 0, 5],
    [3, 1, 6],
    [0, 2, 7],
    [7, 5, 0],
    [4, 6, 1],
    [5, 7, 2],
    [6, 4, 3],
];

/// The scaled Jacobian of a hex with corners `p` in HEX8 order (see
/// [`HEX_CORNERS`](crate::HEX_CORNERS)): the smallest over the eight corners of
/// `e1 · (e2 × e3) / (|e1| |e2| |e3|)`, where `e1`, `e2`, `e3` run from the corner along its
/// three edges in right-handed order. 1 for a box, negative at an inverted corner. (Verdict's
/// `hex_scaled_jacobian` also takes the element's centre; for hexes whose corners are all
/// positive the two differ only for strongly twisted elements.)
///
/// # Robustness
/// A corner with a zero-length edge gives 0 (degenerate), not NaN.
pub fn hex_scaled_jacobian(p: [DVec3; 8]) -> f64 {
    let mut min = f64::INFINITY;
    for (c, [a, b, d]) in HEX_CORNER_EDGES.iter().enumerate() {
        let (e1, e2, e3) = (p[*a] - p[c], p[*b] - p[c], p[*d] - p[c]);
        let norm = e1.length() * e2.length() * e3.length();
        let j = if norm > 0.0 {
            e1.dot(e2.cross(e3)) / norm
        } else {
            0.0
        };
        min = min.min(j);
    }
    min
}

/// The quality report of a hex mesh: the same figures as [`quality()`], with
/// [`hex_scaled_jacobian`] per element and the 12 edges of each hex.
pub fn hex_quality(mesh: &HexMesh) -> QualityReport {
    let nodes = mesh.nodes();
    let tally = Tally::of(mesh.hexes(), |h| {
        let p = h.map(|n| nodes[n as usize]);
        let edge = crate::hex::HEX_EDGES
            .iter()
            .map(|&[a, b]| p[a].distance_squared(p[b]))
            .fold(f64::INFINITY, f64::min);
        (hex_scaled_jacobian(p), edge)
    });
    tally.report(
        mesh.num_nodes(),
        mesh.num_elements(),
        mesh.side_sets().len(),
    )
}

/// The quality report of `mesh`.
pub fn quality(mesh: &QuadMesh) -> QualityReport {
    let nodes = mesh.nodes();
    let tally = Tally::of(mesh.quads(), |q| {
        let p = q.map(|n| nodes[n as usize]);
        let edge = (0..4)
            .map(|k| p[k].distance_squared(p[(k + 1) % 4]))
            .fold(f64::INFINITY, f64::min);
        (scaled_jacobian(p), edge)
    });
    tally.report(
        mesh.num_nodes(),
        mesh.num_elements(),
        mesh.side_sets().len(),
    )
}

/// The element figures of a quality report, gathered over fixed chunks of elements in
/// parallel and combined in chunk order: the same sums for any number of threads.
#[derive(Clone, Copy)]
struct Tally {
    min_sj: f64,
    sum_sj: f64,
    bad: usize,
    min_edge_sq: f64,
}

impl Tally {
    const EMPTY: Tally = Tally {
        min_sj: f64::INFINITY,
        sum_sj: 0.0,
        bad: 0,
        min_edge_sq: f64::INFINITY,
    };

    /// `figures` gives an element's scaled Jacobian and its shortest squared edge.
    fn of<E: Sync>(elements: &[E], figures: impl Fn(&E) -> (f64, f64) + Sync) -> Tally {
        const CHUNK: usize = 1 << 14;
        let parts: Vec<Tally> = elements
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut t = Tally::EMPTY;
                for e in chunk {
                    let (sj, edge) = figures(e);
                    t.min_sj = t.min_sj.min(sj);
                    t.sum_sj += sj;
                    t.bad += usize::from(sj <= 0.0);
                    t.min_edge_sq = t.min_edge_sq.min(edge);
                }
                t
            })
            .collect();
        parts.iter().fold(Tally::EMPTY, |a, b| Tally {
            min_sj: a.min_sj.min(b.min_sj),
            sum_sj: a.sum_sj + b.sum_sj,
            bad: a.bad + b.bad,
            min_edge_sq: a.min_edge_sq.min(b.min_edge_sq),
        })
    }

    fn report(&self, nodes: usize, elements: usize, sets: usize) -> QualityReport {
        let some = |x: f64| (elements > 0).then_some(x);
        QualityReport {
            nodes,
            elements,
            blocks: usize::from(elements > 0),
            node_sets: sets,
            side_sets: sets,
            min_scaled_jacobian: some(self.min_sj),
            avg_scaled_jacobian: some(self.sum_sj / elements.max(1) as f64),
            non_positive_jacobians: self.bad,
            min_edge_length: some(self.min_edge_sq.sqrt()),
        }
    }
}

impl std::fmt::Display for QualityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let opt = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |v| format!("{v:.6}"));
        writeln!(f, "  Nodes:               {}", self.nodes)?;
        writeln!(f, "  Elements:            {}", self.elements)?;
        writeln!(f, "  Blocks:              {}", self.blocks)?;
        writeln!(f, "  Node Sets:           {}", self.node_sets)?;
        writeln!(f, "  Side Sets:           {}", self.side_sets)?;
        writeln!(
            f,
            "  Min Scaled Jacobian: {}",
            opt(self.min_scaled_jacobian)
        )?;
        writeln!(
            f,
            "  Avg Scaled Jacobian: {}",
            opt(self.avg_scaled_jacobian)
        )?;
        writeln!(f, "  Bad Elements (SJ<=0): {}", self.non_positive_jacobians)?;
        write!(f, "  Min Edge Length:     {}", opt(self.min_edge_length))
    }
}
