//! The mesh workflow: from a threshold or a target topology to a checked quad mesh.

use bitvec::vec::BitVec;
use dualcomplex::{BettiRange, VfInterval};

use crate::{Error, Run, check_threshold};

/// How the threshold is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThresholdChoice {
    /// This threshold, in `(0, 1]`.
    Threshold(f64),
    /// The middle of the widest threshold range in `(0, 1]` whose retained cells have these
    /// Betti numbers.
    Betti {
        /// Components.
        b0: usize,
        /// Holes.
        b1: usize,
    },
}

/// What to mesh: a threshold choice, optionally keeping only the most persistent features,
/// how to treat defects (pinch points, small components), and whether to fit the mesh to
/// the geometry (the default, as Sculpt does) or leave the staircase of cells.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshRequest {
    /// The threshold, or the topology to choose it by.
    pub choice: ThresholdChoice,
    /// Keep only the `[b0, b1]` most persistent components and holes alive at the threshold:
    /// the other components' cells are removed and the other holes filled.
    pub keep: Option<[usize; 2]>,
    /// Pinch points and small components.
    pub defects: quadout::DefectOptions,
    /// Fit the mesh to the geometry with these options (`None`: the staircase of cells,
    /// Sculpt's `--stair`).
    pub fit: Option<meshfit::FitOptions>,
}

impl MeshRequest {
    /// The cells with fraction `>= t`, defects left as they are, fitted to the geometry.
    pub fn at(t: f64) -> MeshRequest {
        MeshRequest {
            choice: ThresholdChoice::Threshold(t),
            keep: None,
            defects: quadout::DefectOptions::default(),
            fit: Some(meshfit::FitOptions::default()),
        }
    }

    /// The staircase of cells, not fitted.
    pub fn staircase(mut self) -> MeshRequest {
        self.fit = None;
        self
    }

    /// Fitted with these options.
    pub fn fitted(mut self, options: meshfit::FitOptions) -> MeshRequest {
        self.fit = Some(options);
        self
    }

    /// The cells of the widest threshold range with Betti numbers `(b0, b1)`, fitted.
    pub fn with_betti(b0: usize, b1: usize) -> MeshRequest {
        MeshRequest {
            choice: ThresholdChoice::Betti { b0, b1 },
            ..MeshRequest::at(0.5)
        }
    }

    /// Also keep only the `b0` most persistent components and `b1` most persistent holes.
    pub fn keeping(mut self, b0: usize, b1: usize) -> MeshRequest {
        self.keep = Some([b0, b1]);
        self
    }

    /// Defect handling.
    pub fn defects(mut self, defects: quadout::DefectOptions) -> MeshRequest {
        self.defects = defects;
        self
    }
}

/// A mesh and everything known about it.
#[derive(Clone, Debug)]
pub struct MeshOutcome {
    /// The threshold used (`fraction >= threshold` retained, before `keep` and defects).
    pub threshold: f64,
    /// The range the threshold was chosen from, for a Betti target.
    pub chosen_range: Option<BettiRange>,
    /// `[b0, b1]` the diagram predicts at the threshold, when the diagram was computed (a
    /// Betti target or `keep` needs it; a run may have it already); otherwise `None`.
    pub predicted_betti: Option<[usize; 2]>,
    /// `[b0, b1]` of the mesh itself (its node graph and Euler characteristic).
    pub mesh_betti: [usize; 2],
    /// The mesh, with the cell field `volume_fraction`.
    pub mesh: quadout::QuadMesh,
    /// The cells meshed (after `keep` and defects).
    pub mask: BitVec,
    /// What `keep` did.
    pub keep: Option<quadout::KeepReport>,
    /// Defects found and resolved.
    pub defects: quadout::DefectReport,
    /// Sculpt's quality figures.
    pub quality: quadout::QualityReport,
    /// What fitting did and how close the mesh is to the interface (user units); `None` for
    /// a staircase.
    pub fit: Option<meshfit::FitReport>,
    /// Things the user should know (how the threshold was chosen, a target not reached).
    pub notes: Vec<String>,
}

impl Run {
    /// The threshold for `choice`, and the range it came from for a Betti target.
    pub fn choose_threshold(
        &self,
        choice: ThresholdChoice,
    ) -> Result<(f64, Option<BettiRange>), Error> {
        match choice {
            ThresholdChoice::Threshold(t) => Ok((check_threshold(t)?, None)),
            ThresholdChoice::Betti { b0, b1 } => {
                let ranges = self.diagram()?.ranges();
                match dualcomplex::widest_with(&ranges, b0, b1) {
                    Some(r) => Ok((r.representative_threshold(), Some(r))),
                    None => Err(unachievable(&ranges, b0, b1)),
                }
            }
        }
    }

    /// Builds the mesh `request` asks for, with its checks and reports. The diagram is
    /// computed only when the request needs it (a Betti target or `keep`).
    pub fn mesh(&self, request: &MeshRequest) -> Result<MeshOutcome, Error> {
        let (t, chosen_range) = self.choose_threshold(request.choice)?;
        let mut notes = Vec::new();
        if let Some(r) = &chosen_range {
            notes.push(format!(
                "chose threshold {t} from the widest range with b0 = {}, b1 = {}: ({}, {}]",
                r.b0, r.b1, r.above, r.at_most
            ));
        }
        let mut mask = self.retained(t)?;
        let needs_diagram = chosen_range.is_some() || request.keep.is_some();
        let predicted_betti = if needs_diagram || self.has_diagram() {
            Some(self.diagram()?.betti(t))
        } else {
            None
        };
        let grid = self.fractions.grid();
        let keep = match request.keep {
            Some([b0, b1]) => {
                let diagram = self.diagram()?;
                let ranked = |dim: u8| -> Vec<VfInterval> {
                    let mut alive: Vec<VfInterval> = diagram
                        .iter()
                        .filter(|i| i.dim == dim && i.is_alive_at(t))
                        .collect();
                    alive.sort_by(|a, b| b.persistence().total_cmp(&a.persistence()));
                    alive
                };
                let index = |[i, j]: [usize; 2]| grid.cell_index(i, j);
                let components: Vec<usize> =
                    ranked(0).iter().map(|c| index(c.birth_cell)).collect();
                let holes: Vec<usize> = ranked(1)
                    .iter()
                    .filter_map(|h| h.death_cell.map(index))
                    .collect();
                Some(quadout::keep_features(
                    grid,
                    &mut mask,
                    &components,
                    &holes,
                    b0,
                    b1,
                )?)
            }
            None => None,
        };
        let resolved =
            quadout::resolve_defects(grid, &mask, Some(self.fractions.values()), &request.defects)?;
        let (mesh, fit) = self.mesh_of(&resolved, request.fit.as_ref(), t)?;
        // Independent reads of the mesh, each a pass over every element.
        let (mesh_betti, quality) = rayon::join(|| mesh.betti(), || quadout::quality(&mesh));
        if let Some([b0, b1]) = request.keep
            && mesh_betti != [b0, b1]
        {
            notes.push(format!(
                "could not reach b0 = {b0}, b1 = {b1} exactly: the mesh has b0 = {}, b1 = {}",
                mesh_betti[0], mesh_betti[1]
            ));
        }
        Ok(MeshOutcome {
            threshold: t,
            chosen_range,
            predicted_betti,
            mesh_betti,
            mesh,
            mask: resolved.mask,
            keep,
            defects: resolved.report,
            quality,
            fit,
            notes,
        })
    }

    /// The mesh of the resolved cells: the staircase, or fitted to the interface. Fitting
    /// happens where the soup lives (the local frame, see [`crate::frame`]), then nodes and
    /// the report's lengths go back to user units; a fraction grid is fitted to the interface
    /// reconstructed from its fractions, in its own units.
    fn mesh_of(
        &self,
        resolved: &quadout::Resolved,
        fit: Option<&meshfit::FitOptions>,
        t: f64,
    ) -> Result<(quadout::QuadMesh, Option<meshfit::FitReport>), Error> {
        let values = self.fractions.values();
        let Some(options) = fit else {
            let mut mesh = resolved.extract(self.fractions.grid())?;
            if mesh.is_empty() {
                return Err(Error::EmptyMesh(t));
            }
            mesh.add_cell_field("volume_fraction", values)?;
            return Ok((mesh, None));
        };
        let (grid, frame) = match &self.soup {
            Some(_) => (self.local_grid, self.frame),
            None => (*self.fractions.grid(), crate::Frame::IDENTITY),
        };
        let mut staircase = resolved.extract(&grid)?;
        if staircase.is_empty() {
            return Err(Error::EmptyMesh(t));
        }
        staircase.add_cell_field("volume_fraction", values)?;
        // The exact area inside: the integral of the winding number, the raw fractions'
        // sum times the cell area.
        let options = meshfit::FitOptions {
            exact_area: Some(values.iter().sum::<f64>() * grid.cell_area()),
            ..options.clone()
        };
        let fitted = match &self.soup {
            Some(soup) => meshfit::fit(
                &staircase,
                &meshfit::SoupInterface::new(soup, &grid),
                &options,
            )?,
            None => meshfit::fit(
                &staircase,
                &meshfit::FractionInterface::new(&self.fractions),
                &options,
            )?,
        };
        let (mut mesh, mut report) = (fitted.mesh, fitted.report);
        if frame != crate::Frame::IDENTITY {
            for p in mesh.nodes_mut() {
                *p = frame.to_user(*p);
            }
            report_to_user(&mut report, &frame);
        }
        Ok((mesh, Some(report)))
    }
}

/// The lengths, areas and positions of a fit report, from the local frame to user units.
fn report_to_user(r: &mut meshfit::FitReport, frame: &crate::Frame) {
    let length = |l: &mut f64| *l = frame.length_to_user(*l);
    for s in &mut r.shortfalls {
        s.centroid = frame.to_user(s.centroid);
    }
    let b = &mut r.boundary;
    for p in &mut b.corners_missed {
        *p = frame.to_user(*p);
    }
    for n in b.unprojected.iter_mut().chain(b.relaxed.iter_mut()) {
        n.position = frame.to_user(n.position);
        if let Some(d) = &mut n.distance {
            length(d);
        }
    }
    length(&mut b.max_distance);
    length(&mut b.rms_distance);
    if let Some(h) = &mut r.hausdorff {
        length(&mut h.mesh_to_interface);
        length(&mut h.interface_to_mesh);
        length(&mut h.distance);
        length(&mut h.reach);
    }
    r.area.mesh = frame.area_to_user(r.area.mesh);
    if let Some(a) = &mut r.area.exact {
        *a = frame.area_to_user(*a);
    }
}

/// The error for a Betti target no threshold reaches, listing what is reachable.
fn unachievable(ranges: &[BettiRange], b0: usize, b1: usize) -> Error {
    let mut pairs: Vec<(usize, usize)> = ranges.iter().map(|r| (r.b0, r.b1)).collect();
    pairs.sort_unstable();
    pairs.dedup();
    const SHOWN: usize = 40;
    let mut achievable: Vec<String> = pairs
        .iter()
        .take(SHOWN)
        .map(|(a, b)| format!("({a}, {b})"))
        .collect();
    if pairs.len() > SHOWN {
        achievable.push(format!("… {} more", pairs.len() - SHOWN));
    }
    Error::Unachievable {
        b0,
        b1,
        achievable: achievable.join(", "),
    }
}
