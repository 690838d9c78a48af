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
/// A corner with a zero-length edge gives 0 (degenerate), not NaN. The value does not depend
/// on the units: where the products of edge lengths would overflow or underflow (a mesh at
/// 1e300 or 1e-300), the edges are scaled to unit length first.
pub fn scaled_jacobian(p: [glam::DVec2; 4]) -> f64 {
    let mut min = f64::INFINITY;
    for k in 0..4 {
        let e1 = p[(k + 1) % 4] - p[k];
        let e2 = p[(k + 3) % 4] - p[k];
        let norm = e1.length() * e2.length();
        let j = if (SAFE_NORM.0..SAFE_NORM.1).contains(&norm) {
            e1.perp_dot(e2) / norm
        } else {
            match (unit3(e1.extend(0.0)), unit3(e2.extend(0.0))) {
                (Some(u1), Some(u2)) => u1.truncate().perp_dot(u2.truncate()),
                _ => 0.0,
            }
        };
        min = min.min(j);
    }
    min
}

/// Products of edge lengths in this range leave the scaled Jacobian's terms (products of
/// up to three coordinates) far from overflow and underflow; outside it, the edges are
/// scaled to unit length first.
const SAFE_NORM: (f64, f64) = (1e-200, 1e200);

/// `e` scaled to unit length without squaring its components (`None` for a zero or
/// non-finite vector).
fn unit3(e: DVec3) -> Option<DVec3> {
    let m = e.abs().max_element();
    (m > 0.0 && m.is_finite()).then(|| {
        let s = e / m;
        s / s.length()
    })
}

/// `|e|`, without overflow or underflow for any finite `e` (the plain square root where the
/// squared length is safely in range, so that ordinary meshes report the same bits).
fn length3(e: DVec3) -> f64 {
    let squared = e.length_squared();
    if (1e-290..1e290).contains(&squared) {
        return squared.sqrt();
    }
    let m = e.abs().max_element();
    if m > 0.0 && m.is_finite() {
        m * (e / m).length()
    } else {
        m
    }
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
/// A corner with a zero-length edge gives 0 (degenerate), not NaN. The value does not depend
/// on the units, as for [`scaled_jacobian`].
pub fn hex_scaled_jacobian(p: [DVec3; 8]) -> f64 {
    let mut min = f64::INFINITY;
    for (c, [a, b, d]) in HEX_CORNER_EDGES.iter().enumerate() {
        let (e1, e2, e3) = (p[*a] - p[c], p[*b] - p[c], p[*d] - p[c]);
        let norm = e1.length() * e2.length() * e3.length();
        let j = if (SAFE_NORM.0..SAFE_NORM.1).contains(&norm) {
            e1.dot(e2.cross(e3)) / norm
        } else {
            match (unit3(e1), unit3(e2), unit3(e3)) {
                (Some(u1), Some(u2), Some(u3)) => u1.dot(u2.cross(u3)),
                _ => 0.0,
            }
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
            .map(|&[a, b]| length3(p[a] - p[b]))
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
            .map(|k| length3((p[k] - p[(k + 1) % 4]).extend(0.0)))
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
    min_edge: f64,
}

impl Tally {
    const EMPTY: Tally = Tally {
        min_sj: f64::INFINITY,
        sum_sj: 0.0,
        bad: 0,
        min_edge: f64::INFINITY,
    };

    /// `figures` gives an element's scaled Jacobian and its shortest edge.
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
                    t.min_edge = t.min_edge.min(edge);
                }
                t
            })
            .collect();
        parts.iter().fold(Tally::EMPTY, |a, b| Tally {
            min_sj: a.min_sj.min(b.min_sj),
            sum_sj: a.sum_sj + b.sum_sj,
            bad: a.bad + b.bad,
            min_edge: a.min_edge.min(b.min_edge),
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
            min_edge_length: some(self.min_edge),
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

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    // Scaled Jacobians have no units: a sheared quad and a twisted hex give the same values
    // (to rounding) at every power-of-two scale from 2^-1000 to 2^1000, through the plain
    // formula's range and both ends where it would overflow or underflow; a zero-length edge
    // stays degenerate at every scale, and edge lengths scale.
    #[test]
    fn scaled_jacobians_do_not_depend_on_the_units() {
        let quad = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.1),
            DVec2::new(1.3, 0.9),
            DVec2::new(0.2, 1.1),
        ];
        let mut hex = crate::HEX_CORNERS.map(|c| DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64));
        hex[6] += DVec3::new(0.3, -0.2, 0.1);
        hex[1] += DVec3::new(0.1, 0.2, -0.05);
        let (q1, h1) = (scaled_jacobian(quad), hex_scaled_jacobian(hex));
        assert!(q1 > 0.0 && q1 < 1.0 && h1 > 0.0 && h1 < 1.0, "{q1} {h1}");
        for k in (-1000..=1000).step_by(25) {
            let s = 2f64.powi(k);
            let q = scaled_jacobian(quad.map(|p| p * s));
            let h = hex_scaled_jacobian(hex.map(|p| p * s));
            assert!(
                (q - q1).abs() <= 1e-14 && (h - h1).abs() <= 1e-14,
                "2^{k}: {q} {h}"
            );
            let mut flat = quad.map(|p| p * s);
            flat[1] = flat[0];
            assert_eq!(scaled_jacobian(flat), 0.0, "2^{k}");
            let e = DVec3::new(3.0, 4.0, 12.0) * s;
            assert!((length3(e) / (13.0 * s) - 1.0).abs() <= 1e-15, "2^{k}");
        }
    }
}
