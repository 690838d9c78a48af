//! The fitting driver: pillow, project, smooth, check, relax, report.

use glam::DVec2;
use quadout::{FieldData, MeshParts, QuadMesh};
use rayon::prelude::*;

use std::collections::BTreeMap;

use crate::check::{Checker, Components, Problems};
use crate::error::{Error, ErrorKind};
use crate::interface::Interface;
use crate::project::{self, Target, outward_normal};
use crate::report::{
    AreaReport, BoundaryReport, FitReport, NodeNote, Quality, Shortfall, distance_along, hausdorff,
};
use crate::smooth::{Motion, Smoother, sj};
use crate::topology::{BoundaryInfo, NONE, Role, SAFE_INSET, Work};

/// Options of [`fit`]. The defaults are what `vfmesh mesh` uses.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitOptions {
    /// Insert one layer of elements along every boundary loop before projecting (Sculpt's
    /// pillowing, `-p`), so that cells with two or three boundary sides get interior nodes.
    /// Default `true`.
    pub pillow: bool,
    /// Split every boundary side of the cells in three before pillowing (all-quad templates
    /// inside the boundary cells), so that the fitted boundary has a node every third of a
    /// cell side and follows the interface between the cells' corners. Cells whose template
    /// would have an element below a scaled Jacobian of 0.35 (with the pillow's insets)
    /// stay whole. About twice the elements along the boundary and twice the fitting time;
    /// on the glyphs the 99th percentile of the boundary's distance to the curves falls from
    /// 0.14 h to 0.007 h. Default `true`.
    pub refine_boundary: bool,
    /// At most this many optimisation passes (each over every node near an element below
    /// the target). Default 30.
    pub smooth_iters: usize,
    /// The quality floor (Sculpt's guaranteed quality, `--min-quality`): where smoothing
    /// leaves an element below this scaled Jacobian, the boundary nodes around it move back
    /// toward their staircase positions until it is not (fidelity gives way to quality).
    /// Guaranteed when the fully relaxed mesh meets it (the pillowed staircase, 0.66; with
    /// the boundary refinement its templates are kept at 0.35 or more with the pillow's
    /// insets where the boundary runs straight or turns convexly at a cell's corners, the
    /// cases the templates model; 0.46 on messy Chesapeake at 1024²);
    /// elements still below are reported ([`FitReport::shortfalls`]). In `(−1, 1]`.
    /// Default 0.3.
    pub min_quality: f64,
    /// The optimisation target: nodes around elements below it are optimised, until every
    /// element reaches it or [`FitOptions::smooth_iters`] passes. In `(−1, 1]`; at least
    /// `min_quality` is used. Default 0.5.
    pub target_quality: f64,
    /// Corners of the interface turning by more than this many degrees at the scale of a
    /// cell get a node exactly on them. `180` or more keeps no corner. Default 40.
    pub feature_angle: f64,
    /// The exact area inside (the sum of the fractions times the cell area), for the area
    /// error of the report. Default `None`.
    pub exact_area: Option<f64>,
    /// Measure the Hausdorff distance between mesh boundary and interface (sampled; about
    /// as costly as the fit itself). Default `true`.
    pub hausdorff: bool,
    /// Lists in the report (shortfalls, relaxed nodes, missed corners) keep at most this
    /// many entries; counts are always complete. Default 100.
    pub max_listed: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            pillow: true,
            refine_boundary: true,
            smooth_iters: 30,
            min_quality: 0.3,
            target_quality: 0.5,
            feature_angle: 40.0,
            exact_area: None,
            hausdorff: true,
            max_listed: 100,
        }
    }
}

impl FitOptions {
    fn validate(&self) -> Result<(), Error> {
        let bad = |name, value, reason| {
            Err(Error::new(ErrorKind::BadOption {
                name,
                value,
                reason,
            }))
        };
        if !(self.min_quality > -1.0 && self.min_quality <= 1.0) {
            return bad("min_quality", self.min_quality, "must be in (-1, 1]");
        }
        if !(self.target_quality > -1.0 && self.target_quality <= 1.0) {
            return bad("target_quality", self.target_quality, "must be in (-1, 1]");
        }
        if !(self.feature_angle.is_finite() && self.feature_angle >= 0.0) {
            return bad(
                "feature_angle",
                self.feature_angle,
                "must be a finite, non-negative number of degrees",
            );
        }
        if let Some(a) = self.exact_area
            && !a.is_finite()
        {
            return bad("exact_area", a, "must be finite");
        }
        Ok(())
    }
}

/// A fitted mesh and its report.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The mesh: every element strictly convex and counter-clockwise, the boundary
    /// embedded, the Betti numbers those of the cells.
    pub mesh: QuadMesh,
    /// What was done and how good the result is.
    pub report: FitReport,
}

/// Corners are kept only where the material's angle lies in this range (degrees): a node
/// on a corner of material angle θ is shared by two pillow elements of angle about θ/2 each,
/// whose scaled Jacobian is at most sin(θ/2): 0.64 at the ends of the range, room above the
/// target 0.5 for the smoothing to move the nodes around the corner. (At 35° to 325°, where
/// sin(θ/2) is the 0.3 floor itself, those elements often ended below it and their corners
/// relaxed: on messy Chesapeake at 1024² the narrower range relaxes 4 447 boundary nodes
/// against 4 923, and on the glyphs 22 to 40 against 25 to 65.)
const CORNER_MATERIAL_DEGREES: (f64, f64) = (80.0, 280.0);

/// Graph rings around the boundary whose nodes the smoothing moves.
const BAND: u8 = 3;
/// Plain Laplacian passes of the interior with the boundary held, then smart passes with
/// boundary nodes sliding.
const LAPLACE_PASSES: usize = 6;
const SLIDE_PASSES: usize = 3;
/// Relaxation: rounds of stepwise relaxation (then as many rounds sending whole
/// neighbourhoods home, then the full fallback), and the step toward the safe position.
const RELAX_ROUNDS: usize = 30;
const RELAX_STEP: f64 = 0.25;
/// Optimisation passes after each relaxation round.
const RELAX_PASSES: usize = 3;

/// Fits `staircase` (the mesh of retained cells, [`QuadMesh::extract`] or
/// [`quadout::build_mesh`], any pinch mode) to `interface`.
///
/// 0. **Refine** (with [`FitOptions::refine_boundary`]): every boundary side of a cell is
///    split in three by an all-quad template inside the cell (chosen by which of its sides
///    are on the boundary), the template's interior nodes placed for the best worst scaled
///    Jacobian in the cell's shape; a cell whose template stays below 0.35 is left whole.
///    The steps below then work on this mesh; the nodes added on a split side are projected
///    after the others, from their place on the chord between where the side's ends went,
///    along the chord's normal, and relax toward that chord (where the unrefined side would
///    be).
/// 1. **Pillow** (with [`FitOptions::pillow`]): every boundary node gets one copy per
///    wedge of elements around it (two at a kept pinch point, one at each copy of a split
///    one); the elements use the copies, and each boundary side `a → b` gets a new element
///    `[a, b, b', a']`. The loops, side sets and node sets move to the new layer, on the
///    original nodes.
/// 2. **Project** each boundary node onto the interface along its outward normal (the mean
///    of its two sides' normals), else along the normal turned by ±45°: the nearest point
///    of the right orientation within one cell diagonal `|(hx, hy)|` of its grid position
///    (never farther, so no node jumps to a far piece of curve). Nodes with none stay.
///    Where the two ends of a cell side would pass each other (the convex corners of a cell
///    sticking out by more than half its width, projected along their diagonals), the ends
///    take the nearest pair of the three directions that keeps the side and its neighbours
///    running forward. Kept pinch nodes stay where they are.
/// 3. **Corners**: each corner of the interface turning by more than
///    [`FitOptions::feature_angle`] at the scale of a cell, where the material's angle is
///    between 80° and 280°, goes to the nearest projected boundary node (within half a
///    diagonal of it, one corner per node) and stays there.
/// 4. **Smooth**: Laplacian passes of the interior nodes within three rings of the boundary
///    (boundary held), then smart Laplacian passes with boundary nodes sliding along the
///    interface (moved along the tangent, then back onto the interface along the normal,
///    always within the radius), then local optimisation raising the worst scaled Jacobian
///    around each node, until every element reaches [`FitOptions::target_quality`] or
///    [`FitOptions::smooth_iters`] passes. Coloured Gauss–Seidel: deterministic for any
///    thread count.
/// 5. **Check and relax**: every element strictly convex and counter-clockwise (exact
///    orientation of each corner, scaled Jacobian > 0) and at least
///    [`FitOptions::min_quality`], no two boundary edges meeting except consecutive ones at
///    their node, pinch wedges apart, no component inside another. The boundary nodes of
///    each offending element (when all are home, all its nodes, and the boundary nodes
///    around it) move back toward their staircase positions in steps of a quarter, the
///    free nodes around them re-optimised, for up to thirty rounds; then whole
///    neighbourhoods go home at once for up to thirty more; then, if ever needed, every
///    node (the pillowed staircase, refined or not, valid by construction). Every element is checked once
///    more at the end, and the Betti numbers compared with the staircase's.
///
/// Cell and node fields of `staircase` are carried over by provenance (a pillow element
/// takes the value of the element it was built on, a copy that of its node).
///
/// # Errors
/// A bad option, or (never expected) a fully relaxed mesh that still fails a guarantee.
pub fn fit<I: Interface>(
    staircase: &QuadMesh,
    interface: &I,
    options: &FitOptions,
) -> Result<Fitted, Error> {
    options.validate()?;
    // On a worker of the current pool: a parallel loop entered from outside the pool waits
    // for a wake-up each time, and the smoothing runs hundreds of small ones.
    rayon::scope(|_| fit_in_pool(staircase, interface, options))
}

fn fit_in_pool<I: Interface>(
    staircase: &QuadMesh,
    interface: &I,
    options: &FitOptions,
) -> Result<Fitted, Error> {
    let grid = *staircase.grid();
    let h = grid.cell_size();
    let radius = h.length();
    let cell = h.x.max(h.y);
    // The safe offsets of a refined mesh are a third as large, as its smallest elements are
    // (for every cell, split or not: one scale keeps the pillow uniform).
    let inset = h.x.min(h.y) / if options.refine_boundary { 3.0 } else { 1.0 };
    let refined = if options.refine_boundary {
        let pillow_inset = if options.pillow {
            SAFE_INSET * inset
        } else {
            0.0
        };
        Some(crate::refine::refine_boundary(staircase, pillow_inset)?)
    } else {
        None
    };
    let refined_sides = refined.as_ref().map_or(0, |r| r.split_sides());
    let base = refined.as_ref().map_or(staircase, |r| &r.mesh);
    // The staircase's Betti numbers (the fitted mesh must have them) alongside the working
    // mesh: both are serial passes over the whole mesh.
    let (mut work, expected) = rayon::join(
        || Work::new(base, BoundaryInfo::new(base), options.pillow, inset),
        || staircase.betti(),
    );
    if let Some(r) = refined {
        work.chords = r.chords;
    }
    let n0 = work.staircase_nodes;
    let n = work.num_nodes();

    let mut targets = project::project(&work, interface, radius);
    let corners: Vec<_> = if options.feature_angle < 180.0 {
        interface
            .corners(options.feature_angle)
            .into_iter()
            .filter(|c| {
                c.material_degrees >= CORNER_MATERIAL_DEGREES.0
                    && c.material_degrees <= CORNER_MATERIAL_DEGREES.1
            })
            .collect()
    } else {
        Vec::new()
    };
    // The nodes on split sides first, so that corners can take them too.
    project::project_chords(&work, &mut targets, interface, radius);
    let (_, missed) = project::snap_corners(&work, &mut targets, &corners, radius, 0.5 * radius);
    // The working positions start at the safe ones (the staircase, copies inset).
    let mut pos = std::mem::take(&mut work.pos);
    for (v, t) in targets.iter() {
        if let Target::Projected(p) | Target::Corner(p) | Target::OnChord(p) = t {
            pos[v as usize] = p;
        }
    }
    for c in n0..n {
        let v = work.copy_of[c] as usize;
        pos[c] = pos[v] + (work.safe[c] - work.safe[v]);
    }

    // The band: everything below happens within BAND + 1 rings of the loops. Nodes farther
    // are interior grid nodes that never move, and elements without a node that moves or
    // lies on the boundary are grid cells at their grid positions (valid by construction;
    // the final check still looks at every element).
    let incid = work.incidences();
    let (ring, near) = work.rings(&incid, BAND + 1);
    let nbrs = work.neighbours(&incid, &near);
    let mut motion = vec![Motion::Fixed; n];
    for &v in &near {
        motion[v as usize] = match work.role[v as usize] {
            Role::Boundary => match targets.get(v) {
                Target::Projected(_) => Motion::Slide,
                _ => Motion::Fixed,
            },
            Role::Pinch => Motion::Fixed,
            Role::Copy => Motion::Free,
            Role::Interior if ring[v as usize] <= BAND => Motion::Free,
            Role::Interior => Motion::Fixed,
        };
    }
    drop(ring);
    let moving: Vec<u32> = near
        .iter()
        .copied()
        .filter(|&v| motion[v as usize] != Motion::Fixed)
        .collect();
    // Elements that can change: those with a node that is not a fixed interior node.
    let touched: Vec<u32> = {
        let mut t: Vec<u32> = near
            .iter()
            .copied()
            .filter(|&v| {
                motion[v as usize] != Motion::Fixed || work.role[v as usize] != Role::Interior
            })
            .flat_map(|v| incid.get(v).map(|(e, _)| e))
            .collect();
        t.par_sort_unstable();
        t.dedup();
        t
    };
    let goal = options.target_quality.max(options.min_quality);
    // The floor relaxation enforces: the option, unless the fully relaxed mesh itself is
    // below it (then that mesh's own minimum, so relaxation always terminates). Elements
    // that cannot change are grid cells (scaled Jacobian 1) and do not lower it.
    let safe_min = touched
        .par_iter()
        .map(|&e| sj(work.quads[e as usize].map(|v| work.safe[v as usize])))
        .reduce(|| f64::INFINITY, f64::min);
    let floor = options.min_quality.min(safe_min - 1e-9);
    let reach = 0.5 * radius;
    let held: Vec<Motion> = motion
        .iter()
        .map(|&m| if m == Motion::Slide { Motion::Fixed } else { m })
        .collect();
    let (classes, colour) = crate::smooth::colour_classes(&work, &incid, &moving);
    let colouring = (classes.as_slice(), colour.as_slice());
    let smoother = Smoother::new(
        &work, &incid, &nbrs, &held, colouring, interface, radius, reach,
    );
    smoother.laplacian(&mut pos, LAPLACE_PASSES, false, goal);
    let smoother = Smoother::new(
        &work, &incid, &nbrs, &motion, colouring, interface, radius, reach,
    );
    smoother.laplacian(&mut pos, SLIDE_PASSES, true, goal);
    let passes = smoother.optimise(&mut pos, options.smooth_iters, goal);

    // Check, and relax where needed: boundary nodes of (and around) offending elements and
    // edges move back toward their staircase positions a quarter at a time; the free nodes
    // are re-optimised around them with the boundary held.
    // Where smoothing left the nodes of the band (the others are at their safe positions).
    let fitted: Vec<DVec2> = near.iter().map(|&v| pos[v as usize]).collect();
    let fitted_at = |v: u32| {
        near.binary_search(&v)
            .map_or(work.safe[v as usize], |k| fitted[k])
    };
    // Per relaxed node: how far home it is (in (0, 1]) and where smoothing left it.
    let mut relaxed: BTreeMap<u32, (f64, DVec2)> = BTreeMap::new();
    let alpha =
        |relaxed: &BTreeMap<u32, (f64, DVec2)>, v: u32| relaxed.get(&v).map_or(0.0, |r| r.0);
    let comps = Components::new(&work);
    let mut checker = Checker::new(&work, &incid, cell, floor, &touched, &comps);
    // The free nodes that have not gone home: held, less those relaxed fully.
    let mut frozen = held.clone();
    let mut rounds = 0;
    let mut fell_back = false;
    let is_boundary = |v: u32| work.role[v as usize] == Role::Boundary;
    loop {
        let (problems, poor) = checker.check(&pos);
        if problems.is_empty() && poor.is_empty() {
            break;
        }
        if rounds == 2 * RELAX_ROUNDS {
            pos.clone_from(&work.safe);
            for (k, &v) in near.iter().enumerate() {
                if work.safe[v as usize] != fitted[k] {
                    relaxed.insert(v, (1.0, fitted[k]));
                }
            }
            fell_back = true;
            break;
        }
        rounds += 1;
        // Per offending element: its boundary nodes not yet home move a step back; when
        // none is left, all its nodes go home (its safe shape is valid and above the floor)
        // and the boundary nodes of the elements around it move a step back. After
        // RELAX_ROUNDS rounds, offending elements and those around them go home at once.
        let mut relax: Vec<u32> = Vec::new();
        let mut home: Vec<u32> = Vec::new();
        let mut offending = problems.bad_elements.clone();
        offending.extend_from_slice(&poor);
        offending.sort_unstable();
        offending.dedup();
        let hard = rounds > RELAX_ROUNDS;
        for &e in &offending {
            let q = work.quads[e as usize];
            let own: Vec<u32> = q
                .iter()
                .copied()
                .filter(|&u| is_boundary(u) && alpha(&relaxed, u) < 1.0)
                .collect();
            if !own.is_empty() && !hard {
                relax.extend(own);
                continue;
            }
            home.extend_from_slice(&q);
            for &v in &q {
                // A node on a split side is home on the chord of the side's ends: those move
                // back too, or the chord (and the element) would never reach the safe mesh.
                if let Some([a, b]) = work.chord_ends(v) {
                    if hard {
                        home.extend([a, b]);
                    } else {
                        relax.extend([a, b].into_iter().filter(|&u| is_boundary(u)));
                    }
                }
                for (f, _) in incid.get(v) {
                    let around = work.quads[f as usize];
                    if hard {
                        home.extend_from_slice(&around);
                        // Their chord nodes go to chords whose ends go home with them.
                        home.extend(around.iter().filter_map(|&u| work.chord_ends(u)).flatten());
                    } else {
                        relax.extend(around.iter().copied().filter(|&u| is_boundary(u)));
                    }
                }
            }
        }
        for (a, b) in &problems.crossing_edges {
            relax.extend(a.iter().chain(b).copied().filter(|&u| is_boundary(u)));
        }
        relax.extend(
            problems
                .bad_pinches
                .iter()
                .flat_map(|&v| nbrs.get(v).to_vec())
                .filter(|&u| is_boundary(u)),
        );
        for e in &problems.nested {
            relax.extend(e.iter().copied().filter(|&u| is_boundary(u)));
        }
        relax.sort_unstable();
        relax.dedup();
        let mut set_alpha = |v: u32, to: &dyn Fn(f64) -> f64| {
            let r = relaxed.entry(v).or_insert_with(|| (0.0, fitted_at(v)));
            r.0 = to(r.0);
            if r.0 >= 1.0 {
                frozen[v as usize] = Motion::Fixed;
            }
        };
        for &v in &home {
            set_alpha(v, &|_| 1.0);
        }
        for &v in &relax {
            set_alpha(v, &|a| (a + RELAX_STEP).min(1.0));
        }
        // In node order: the ends of a split side (staircase nodes) come before the nodes
        // added on it, whose home is on the chord between the ends' new positions.
        for (&v, &(a, f)) in &relaxed {
            pos[v as usize] = f.lerp(work.home(v, &pos), a);
        }
        // Re-optimise the free nodes, boundary held: from a tangle the search raises the
        // worst element around each node; a valid neighbourhood never becomes invalid.
        let s = Smoother::new(
            &work, &incid, &nbrs, &frozen, colouring, interface, radius, reach,
        );
        s.laplacian_untangle(&mut pos, &offending);
        // Only around the offending elements (two rings of elements).
        let mut start: Vec<u32> = Vec::new();
        for &e in &offending {
            for &v in &work.quads[e as usize] {
                for (f, _) in incid.get(v) {
                    for &u in &work.quads[f as usize] {
                        start.extend(nbrs.get(u).iter().copied());
                    }
                }
            }
        }
        start.sort_unstable();
        start.dedup();
        s.optimise_from(&mut pos, RELAX_PASSES, goal, Some(&start));
    }
    drop(checker);
    // Every element and the whole boundary, once more.
    let (problems, sjs, areas) = crate::check::check_all(&work, &pos, cell, &comps);
    if !problems.is_empty() {
        return Err(Error::new(ErrorKind::GuaranteeFailed(describe(&problems))));
    }
    drop((
        nbrs, incid, motion, held, frozen, classes, colour, fitted, touched, near,
    ));
    work.pos = pos;

    let mut shortfalls: Vec<Shortfall> = sjs
        .iter()
        .enumerate()
        .filter(|(_, q)| **q < options.min_quality)
        .map(|(e, &q)| {
            let c = work.corners(e);
            Shortfall {
                element: e as u32,
                centroid: 0.25 * (c[0] + c[1] + c[2] + c[3]),
                scaled_jacobian: q,
                short_by: options.min_quality - q,
            }
        })
        .collect();
    let shortfalls_total = shortfalls.len();
    shortfalls.sort_by(|a, b| {
        a.scaled_jacobian
            .total_cmp(&b.scaled_jacobian)
            .then(a.element.cmp(&b.element))
    });
    shortfalls.truncate(options.max_listed);

    let boundary = boundary_report(
        &work,
        &targets,
        |v| alpha(&relaxed, v),
        interface,
        radius,
        &missed,
        options,
    );
    drop(targets);
    // Summed in element order (a parallel sum would depend on the thread count).
    let area: f64 = areas.iter().sum();
    drop(areas);
    let pillow_elements = work.quads.len() - work.staircase_elements;
    // The Hausdorff distance (parallel) alongside the output mesh and its Betti numbers
    // (serial): the distance needs only the boundary edges, with their own copy of the
    // endpoints.
    let hausdorff_input = options.hausdorff.then(|| {
        let edges = work.boundary_edges();
        let ends: Vec<DVec2> = edges
            .iter()
            .flat_map(|e| [work.pos[e[0] as usize], work.pos[e[1] as usize]])
            .collect();
        let edges: Vec<[u32; 2]> = (0..edges.len() as u32)
            .map(|k| [2 * k, 2 * k + 1])
            .collect();
        (ends, edges)
    });
    let Work {
        pos,
        node_grid,
        quads,
        elem_cell,
        loops,
        ..
    } = work;
    let (hausdorff, mesh) = rayon::join(
        || {
            hausdorff_input.map(|(ends, edges)| {
                let band = band_cells(staircase);
                hausdorff(interface, &ends, &edges, &grid, &band, 2.0 * radius, cell)
            })
        },
        || -> Result<QuadMesh, Error> {
            let mut mesh = QuadMesh::from_parts(MeshParts {
                grid,
                nodes: pos,
                node_grid,
                quads,
                element_cells: elem_cell,
                loops,
            })?;
            carry_fields(staircase, &mut mesh)?;
            mesh.betti();
            Ok(mesh)
        },
    );
    let mesh = mesh?;
    let betti = mesh.betti();
    if betti != expected {
        return Err(Error::new(ErrorKind::GuaranteeFailed(format!(
            "Betti numbers {betti:?} differ from the cells' {expected:?}"
        ))));
    }
    let report = FitReport {
        pillow: options.pillow,
        refined_sides,
        nodes: mesh.num_nodes(),
        elements: mesh.num_elements(),
        pillow_elements,
        quality: Quality::of(&sjs),
        target: options.min_quality,
        shortfalls,
        shortfalls_total,
        boundary,
        hausdorff,
        area: AreaReport {
            mesh: area,
            exact: options.exact_area,
            relative_error: options
                .exact_area
                .filter(|&a| a != 0.0)
                .map(|a| (area - a) / a),
        },
        betti,
        smoothing_passes: passes,
        relax_rounds: rounds,
        fell_back,
    };
    Ok(Fitted { mesh, report })
}

fn describe(p: &Problems) -> String {
    format!(
        "{} invalid elements (first {:?}), {} meeting boundary edge pairs, {} overlapping pinch wedges, {} nested components",
        p.bad_elements.len(),
        p.bad_elements.first(),
        p.crossing_edges.len(),
        p.bad_pinches.len(),
        p.nested.len()
    )
}

fn boundary_report<I: Interface>(
    work: &Work,
    targets: &project::Targets,
    alpha: impl Fn(u32) -> f64,
    iface: &I,
    radius: f64,
    missed: &[crate::interface::Corner],
    options: &FitOptions,
) -> BoundaryReport {
    let n0 = work.staircase_nodes;
    let on_loop: Vec<u32> = (0..n0 as u32)
        .filter(|&v| matches!(work.role[v as usize], Role::Boundary | Role::Pinch))
        .collect();
    let distances: Vec<Option<f64>> = on_loop
        .par_iter()
        .map(|&v| {
            let (prev, next) = (work.prev[v as usize], work.next[v as usize]);
            if prev == NONE || next == NONE {
                return None;
            }
            let n = outward_normal(&work.pos, prev, v, next);
            distance_along(iface, work.pos[v as usize], n, radius)
        })
        .collect();
    let mut projected = 0;
    let mut on_corners = 0;
    let mut unprojected = Vec::new();
    let mut relaxed = Vec::new();
    let mut relaxed_total = 0;
    let mut pinches = 0;
    for (k, &v) in on_loop.iter().enumerate() {
        let note = NodeNote {
            node: v,
            position: work.pos[v as usize],
            distance: distances[k],
        };
        if work.role[v as usize] == Role::Pinch {
            pinches += 1;
        } else if alpha(v) > 0.0 {
            relaxed_total += 1;
            if relaxed.len() < options.max_listed {
                relaxed.push(note);
            }
        } else {
            match targets.get(v) {
                Target::Projected(_) => projected += 1,
                Target::Corner(_) => on_corners += 1,
                Target::Unprojected | Target::OnChord(_) => {
                    if unprojected.len() < options.max_listed {
                        unprojected.push(note);
                    }
                }
                Target::None => {}
            }
        }
    }
    let found: Vec<f64> = distances.iter().flatten().copied().collect();
    let max_distance = found.iter().copied().fold(0.0, f64::max);
    let rms_distance = if found.is_empty() {
        0.0
    } else {
        (found.iter().map(|d| d * d).sum::<f64>() / found.len() as f64).sqrt()
    };
    BoundaryReport {
        nodes: on_loop.len(),
        projected,
        on_corners,
        corners_missed: missed
            .iter()
            .take(options.max_listed)
            .map(|c| c.point)
            .collect(),
        unprojected,
        pinches,
        relaxed,
        relaxed_total,
        max_distance,
        rms_distance,
    }
}

/// The grid cells within one cell of the staircase boundary, ascending.
fn band_cells(staircase: &QuadMesh) -> Vec<usize> {
    let grid = staircase.grid();
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut cells: Vec<usize> = Vec::new();
    for l in staircase.loops() {
        for s in &l.sides {
            let c = staircase.element_cells()[s.element as usize] as usize;
            let (i, j) = grid.cell_coords(c);
            for dj in -1isize..=1 {
                for di in -1isize..=1 {
                    let (ci, cj) = (i as isize + di, j as isize + dj);
                    if ci >= 0 && cj >= 0 && (ci as usize) < nx && (cj as usize) < ny {
                        cells.push(cj as usize * nx + ci as usize);
                    }
                }
            }
        }
    }
    cells.par_sort_unstable();
    cells.dedup();
    cells
}

/// The staircase's cell and node fields on the fitted mesh, by provenance.
fn carry_fields(staircase: &QuadMesh, mesh: &mut QuadMesh) -> Result<(), Error> {
    let grid = staircase.grid();
    let cells = staircase.element_cells();
    for f in staircase.cell_fields() {
        match &f.data {
            FieldData::F64(v) => {
                let mut per_cell = vec![0.0; grid.len()];
                for (e, &c) in cells.iter().enumerate() {
                    per_cell[c as usize] = v[e];
                }
                mesh.add_cell_field(&f.name, &per_cell)?;
            }
            FieldData::I64(v) => {
                let mut per_cell = vec![0i64; grid.len()];
                for (e, &c) in cells.iter().enumerate() {
                    per_cell[c as usize] = v[e];
                }
                mesh.add_cell_field_i64(&f.name, &per_cell)?;
            }
        }
    }
    let nodes = staircase.node_grid_indices();
    let grid_nodes = (grid.nx() + 1) * (grid.ny() + 1);
    for f in staircase.node_fields() {
        match &f.data {
            FieldData::F64(v) => {
                let mut per_node = vec![0.0; grid_nodes];
                for (k, &g) in nodes.iter().enumerate() {
                    per_node[g as usize] = v[k];
                }
                mesh.add_node_field(&f.name, &per_node)?;
            }
            FieldData::I64(v) => {
                let mut per_node = vec![0i64; grid_nodes];
                for (k, &g) in nodes.iter().enumerate() {
                    per_node[g as usize] = v[k];
                }
                mesh.add_node_field_i64(&f.name, &per_node)?;
            }
        }
    }
    Ok(())
}
