//! The quality report of a mesh, in the shape Sculpt prints.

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
    /// Side sets written (`outer` and one per hole).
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
