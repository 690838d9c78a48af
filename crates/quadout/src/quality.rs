//! The quality report of a mesh, in the shape Sculpt prints.

use glam::DVec3;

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
    let mut min_sj = f64::INFINITY;
    let mut sum_sj = 0.0;
    let mut bad = 0;
    let mut min_edge_sq = f64::INFINITY;
    for h in mesh.hexes() {
        let p = h.map(|n| nodes[n as usize]);
        let sj = hex_scaled_jacobian(p);
        min_sj = min_sj.min(sj);
        sum_sj += sj;
        if sj <= 0.0 {
            bad += 1;
        }
        for [a, b] in crate::hex::HEX_EDGES {
            min_edge_sq = min_edge_sq.min(p[a].distance_squared(p[b]));
        }
    }
    let n = mesh.num_elements();
    let sets = mesh.side_sets().len();
    let some = |x: f64| (n > 0).then_some(x);
    QualityReport {
        nodes: mesh.num_nodes(),
        elements: n,
        blocks: usize::from(n > 0),
        node_sets: sets,
        side_sets: sets,
        min_scaled_jacobian: some(min_sj),
        avg_scaled_jacobian: some(sum_sj / n.max(1) as f64),
        non_positive_jacobians: bad,
        min_edge_length: some(min_edge_sq.sqrt()),
    }
}

/// The quality report of `mesh`.
pub fn quality(mesh: &QuadMesh) -> QualityReport {
    let nodes = mesh.nodes();
    let mut min_sj = f64::INFINITY;
    let mut sum_sj = 0.0;
    let mut bad = 0;
    let mut min_edge_sq = f64::INFINITY;
    for q in mesh.quads() {
        let p = q.map(|n| nodes[n as usize]);
        let sj = scaled_jacobian(p);
        min_sj = min_sj.min(sj);
        sum_sj += sj;
        if sj <= 0.0 {
            bad += 1;
        }
        for k in 0..4 {
            min_edge_sq = min_edge_sq.min(p[k].distance_squared(p[(k + 1) % 4]));
        }
    }
    let n = mesh.num_elements();
    let sets = mesh.side_sets().len();
    let some = |x: f64| (n > 0).then_some(x);
    QualityReport {
        nodes: mesh.num_nodes(),
        elements: n,
        blocks: usize::from(n > 0),
        node_sets: sets,
        side_sets: sets,
        min_scaled_jacobian: some(min_sj),
        avg_scaled_jacobian: some(sum_sj / n.max(1) as f64),
        non_positive_jacobians: bad,
        min_edge_length: some(min_edge_sq.sqrt()),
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
