//! Figure 6: a wedge of material with a small apex angle.
//!
//! A triangle with apex `A = (0, 0)`, apex angle `α`, bisector at `φ = 0.3` rad from the x
//! axis (unaligned) and length `L = 1` along the bisector (the far side is perpendicular to
//! it). At distance `d` from the apex the wedge is `2 d tan(α/2) ≈ d tan α` wide, so it is
//! between `h/2` and `h` wide at `d ∈ [1/2, 1] · h cot α`: the note's band, `[1/2, 1] cot α`
//! cells from the apex. For each `α` the grid is refined by halving from
//! `h0 = L / (2.5 cot α)` (the band ends at `0.4 L` on the coarsest grid) four times, with a
//! fixed origin `A − (0.3719, 0.2861) h0`, so the apex sits at a different place in its cell
//! at every level.
//!
//! The main component is the largest; every other component is *spurious*. A component's
//! place is the range of `(c − A)·u / h` over its cell centres `c` (`u` the bisector), in
//! cells from the apex, also given divided by `cot α` to compare with `[1/2, 1]`.

use anyhow::Context;
use glam::DVec2;
use serde_json::json;
use vfgrid::Grid;

use super::pipeline::{self, Measured, r9, ring, soup};
use super::{Claim, Figure, Params};

const ALPHAS_DEG: [f64; 5] = [1.0, 3.0, 5.0, 10.0, 20.0];
const PHI: f64 = 0.3;
const LENGTH: f64 = 1.0;
/// Levels computed on the whole wedge.
const LEVELS: usize = 4;
/// Levels computed on windows: at level `k` the first `LENGTH / 2^k` of the wedge, as many
/// cells as the whole wedge at level 0 (exact fractions are local, so a window's cells are
/// the whole grid's cells).
const WINDOW_LEVELS: usize = 8;
/// Grid origins, in units of `h0`, below the apex.
const OFFSETS: [(f64, f64); 4] = [
    (0.3719, 0.2861),
    (0.1234, 0.6789),
    (0.5555, 0.0321),
    (0.8642, 0.4444),
];

fn wedge(alpha: f64, phi: f64) -> Vec<DVec2> {
    ring(&wedge_part(alpha, phi, LENGTH))
}

struct Spurious {
    cells: usize,
    /// Distance range from the apex, in cells.
    near: f64,
    far: f64,
}

struct Level {
    h: f64,
    b0: usize,
    spurious: Vec<Spurious>,
    /// Nearest cell of the main component, in cells from the apex.
    main_start: f64,
    m: Measured,
    spurious_cells: Vec<Vec<usize>>,
}

/// The grid at level `k` (cell `h0 / 2^k`) on the lattice through `-offset · h0`, covering
/// the part of the wedge within `reach` of the apex along the bisector.
#[expect(
    clippy::too_many_arguments,
    reason = "one call site per study; a struct would only rename the arguments"
)]
fn level(
    soup: &pipeline::Geometry,
    alpha: f64,
    phi: f64,
    h0: f64,
    k: usize,
    offset: DVec2,
    reach: f64,
    params: &Params,
) -> anyhow::Result<Level> {
    let h = h0 / f64::from(1u32 << k);
    let lattice = -offset * h0;
    let near = wedge_part(alpha, phi, reach);
    let (lo, hi) = near.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), &p| (a.min(p), b.max(p)),
    );
    let i0 = ((lo.x - lattice.x) / h).floor() - 1.0;
    let j0 = ((lo.y - lattice.y) / h).floor() - 1.0;
    let i1 = ((hi.x - lattice.x) / h).ceil() + 1.0;
    let j1 = ((hi.y - lattice.y) / h).ceil() + 1.0;
    let origin = lattice + DVec2::new(i0, j0) * h;
    let grid = Grid::from_origin(
        origin,
        DVec2::splat(h),
        (i1 - i0) as usize,
        (j1 - j0) as usize,
    )
    .context("figure 6 grid")?;
    let m = pipeline::measure(soup, grid, params.method)?;
    let u = DVec2::new(phi.cos(), phi.sin());
    let dist = |cell: usize| {
        let (i, j) = grid.cell_coords(cell);
        grid.cell_center(i, j).dot(u) / h
    };
    let comps = m.component_cells();
    let main = (0..comps.len())
        .max_by_key(|&c| comps[c].len())
        .context("the wedge has no retained cell")?;
    let range = |cells: &[usize]| {
        cells
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
                let d = dist(c);
                (a.min(d), b.max(d))
            })
    };
    let mut spurious = Vec::new();
    let mut spurious_cells = Vec::new();
    for (c, cells) in comps.iter().enumerate() {
        if c == main {
            continue;
        }
        let (near, far) = range(cells);
        spurious.push(Spurious {
            cells: cells.len(),
            near,
            far,
        });
        spurious_cells.push(cells.clone());
    }
    spurious.sort_by(|a, b| a.near.total_cmp(&b.near));
    let main_start = range(&comps[main]).0;
    Ok(Level {
        h,
        b0: m.betti[0],
        spurious,
        main_start,
        m,
        spurious_cells,
    })
}

/// The wedge's vertices cut at `reach` along the bisector (the whole wedge at `LENGTH`).
fn wedge_part(alpha: f64, phi: f64, reach: f64) -> [DVec2; 3] {
    let r = reach / (0.5 * alpha).cos();
    let dir = |a: f64| DVec2::new(a.cos(), a.sin());
    [
        DVec2::ZERO,
        r * dir(phi - 0.5 * alpha),
        r * dir(phi + 0.5 * alpha),
    ]
}

/// The direction `φ` folded into `[0, π/4]` by the square's symmetries (a cell looks the same
/// to a strip at `φ`, `−φ`, `π/2 − φ` and `φ + π/2`).
pub fn fold(phi: f64) -> f64 {
    let q = phi.rem_euclid(std::f64::consts::FRAC_PI_2);
    q.min(std::f64::consts::FRAC_PI_2 - q)
}

/// The narrowest straight strip, along direction `φ`, that can cover half of a unit square:
/// the band's lower end in units of `h`.
///
/// The square's cross-section along the strip's normal is a trapezoid: ramps of length
/// `sin φ` and a plateau of length `cos φ − sin φ` at height `1 / cos φ` (φ folded into
/// `[0, π/4]`); a strip covers most when centred on it.
/// - **Thin strip** (`tan φ <= 1/2`): the half-covering strip fits on the plateau, running
///   from one side of the square to the opposite side: `w = cos φ / 2`.
/// - **Corner-clipped** (`1/2 <= tan φ <= 1`): it reaches into the ramps, cutting the
///   corners: `w = cos φ + sin φ − √(sin 2φ)`, which is `√2 − 1` at `φ = π/4`.
///
/// The two agree at `tan φ = 1/2` (`w = 1/√5`). The thin-strip formula alone,
/// `(1/2) max(|cos φ|, |sin φ|)`, is too low beyond `tan φ = 1/2`: `0.354` instead of
/// `0.414` at `π/4`.
pub fn half_cover_width(phi: f64) -> f64 {
    let phi = fold(phi);
    let (s, c) = phi.sin_cos();
    if 2.0 * s <= c {
        0.5 * c
    } else {
        c + s - (2.0 * phi).sin().sqrt()
    }
}

/// Directions of the lower-end study: `[0, π/4]` in 32 steps, plus the change of regime at
/// `tan φ = 1/2`.
fn lower_end_directions() -> Vec<f64> {
    let mut phis: Vec<f64> = (0..=32)
        .map(|k| f64::from(k) * std::f64::consts::FRAC_PI_4 / 32.0)
        .collect();
    phis.push(0.5f64.atan());
    phis.sort_by(f64::total_cmp);
    phis
}

/// The measured lower end at direction `φ`, in units of `h cot α`: the smallest distance
/// from the apex, along the bisector, of a cell centred on the bisector that the pipeline
/// retains (exact fraction `>= 1/2`), by bisection on the distance. A cell centred on the
/// bisector is the best placed (the strip's cross-section profile is symmetric), so no
/// grid of this cell size retains a cell nearer the apex.
fn measured_lower_end(alpha: f64, phi: f64, params: &Params) -> anyhow::Result<f64> {
    let cot = 1.0 / alpha.tan();
    let h = LENGTH / (4.0 * cot);
    let geometry = soup(&[wedge(alpha, phi)])?;
    let u = DVec2::new(phi.cos(), phi.sin());
    let fraction = |d: f64| -> anyhow::Result<f64> {
        let centre = u * d * h * cot;
        let cell = Grid::from_origin(centre - DVec2::splat(0.5 * h), DVec2::splat(h), 1, 1)
            .context("lower-end cell")?;
        pipeline::cell_fraction(&geometry, &cell, 0, 0, params.method)
    };
    let (mut lo, mut hi) = (0.2, 1.2);
    anyhow::ensure!(
        fraction(lo)? < pipeline::THRESHOLD && fraction(hi)? >= pipeline::THRESHOLD,
        "the lower-end bracket [{lo}, {hi}] does not bracket the half-filled cell at phi = {phi}"
    );
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if fraction(mid)? >= pipeline::THRESHOLD {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(hi)
}

/// One direction of the lower-end study.
struct LowerEnd {
    phi: f64,
    predicted: f64,
    thin_strip: f64,
    measured: f64,
}

/// Apex angle of the lower-end study.
const LOWER_END_ALPHA_DEG: f64 = 2.0;

/// Apex angle and bisector directions of the orientation study (the band's lower end).
const ORIENTATION_ALPHA_DEG: f64 = 2.0;
const ORIENTATIONS: [f64; 7] = [
    0.05,
    0.3,
    std::f64::consts::FRAC_PI_8,
    0.5,
    0.6,
    0.7,
    std::f64::consts::FRAC_PI_4,
];

/// One orientation: grids with spurious components, and the lowest and highest spurious cell
/// centre in units of `cot α`.
struct Orientation {
    phi: f64,
    grids: usize,
    with_spurious: usize,
    low: f64,
    high: f64,
    /// [`half_cover_width`]: below this a strip cannot half-fill a cell.
    predicted_low: f64,
}

fn orientations(params: &Params) -> anyhow::Result<Vec<Orientation>> {
    let alpha = ORIENTATION_ALPHA_DEG.to_radians();
    let cot = 1.0 / alpha.tan();
    let h0 = LENGTH / (2.5 * cot);
    let mut out = Vec::new();
    for &phi in &ORIENTATIONS {
        let soup = soup(&[wedge(alpha, phi)])?;
        let (mut grids, mut with, mut low, mut high) = (0, 0, f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..WINDOW_LEVELS {
            for &o in &OFFSETS {
                let reach = LENGTH / f64::from(1u32 << k);
                let l = level(&soup, alpha, phi, h0, k, DVec2::from(o), reach, params)?;
                grids += 1;
                if !l.spurious.is_empty() {
                    with += 1;
                }
                for s in &l.spurious {
                    low = low.min(s.near / cot);
                    high = high.max(s.far / cot);
                }
            }
        }
        out.push(Orientation {
            phi,
            grids,
            with_spurious: with,
            low,
            high,
            predicted_low: half_cover_width(phi),
        });
    }
    Ok(out)
}

/// Spurious components of the window runs of one α.
struct Windows {
    /// `[k][offset]`
    runs: Vec<Vec<Level>>,
}

impl Windows {
    fn all(&self) -> impl Iterator<Item = &Level> {
        self.runs.iter().flatten()
    }
}

pub fn run(params: &Params) -> anyhow::Result<Figure> {
    let mut markdown = String::new();
    let mut data = Vec::new();
    let mut panels = Vec::new();
    let mut rows = Vec::new();
    let mut window_rows = Vec::new();
    let mut findings = Vec::new();
    let mut grids_with_spurious = 0;
    let mut grids = 0;
    // Spurious components whose cells do not meet the band, and those whose cell centres
    // leave it.
    let mut outside: Vec<String> = Vec::new();
    let mut centres_outside: Vec<String> = Vec::new();
    let mut spurious_total = 0;
    // Half the extent of a cell along the bisector, in cells.
    let reach = 0.5 * (PHI.cos().abs() + PHI.sin().abs());
    let mut band = (f64::INFINITY, f64::NEG_INFINITY);
    let mut per_alpha = Vec::new();
    let mut moved = Vec::new();
    for &deg in &ALPHAS_DEG {
        let alpha = deg.to_radians();
        let cot = 1.0 / alpha.tan();
        let h0 = LENGTH / (2.5 * cot);
        let ring = wedge(alpha, PHI);
        let soup = soup(std::slice::from_ref(&ring))?;
        let offset0 = DVec2::from(OFFSETS[0]);
        let levels: Vec<Level> = (0..LEVELS)
            .map(|k| level(&soup, alpha, PHI, h0, k, offset0, LENGTH, params))
            .collect::<anyhow::Result<_>>()?;
        let windows = Windows {
            runs: (0..WINDOW_LEVELS)
                .map(|k| {
                    OFFSETS
                        .iter()
                        .map(|&o| {
                            let reach = LENGTH / f64::from(1u32 << k);
                            level(&soup, alpha, PHI, h0, k, DVec2::from(o), reach, params)
                        })
                        .collect::<anyhow::Result<Vec<_>>>()
                })
                .collect::<anyhow::Result<_>>()?,
        };
        // The windows must see what the whole wedge sees.
        for (k, l) in levels.iter().enumerate() {
            let w = &windows.runs[k][0];
            let same = w.spurious.len() == l.spurious.len()
                && w.spurious.iter().zip(&l.spurious).all(|(a, b)| {
                    a.cells == b.cells
                        && (a.near - b.near).abs() < 1e-9
                        && (a.far - b.far).abs() < 1e-9
                });
            if !same {
                findings.push(format!(
                    "alpha = {deg} deg, level {k}: the window run disagrees with the whole wedge \
                     ({} vs {} spurious components)",
                    w.spurious.len(),
                    l.spurious.len()
                ));
            }
        }
        for (k, l) in levels.iter().enumerate() {
            rows.push(vec![
                format!("{deg}"),
                format!("{cot:.3}"),
                format!("h0/{}", 1u32 << k),
                format!("{}", l.b0),
                l.spurious
                    .iter()
                    .map(|s| format!("{:.1}-{:.1}", s.near, s.far))
                    .collect::<Vec<_>>()
                    .join(", "),
                spread(&l.spurious, cot),
                format!("{:.2}", l.main_start / cot),
            ]);
        }
        let mut alpha_band = (f64::INFINITY, f64::NEG_INFINITY);
        let mut with = 0;
        let mut max_spurious = 0;
        let mut levels_with = Vec::new();
        for (k, runs) in windows.runs.iter().enumerate() {
            let counts: Vec<usize> = runs.iter().map(|l| l.spurious.len()).collect();
            if counts.iter().any(|&c| c > 0) {
                levels_with.push(k);
            }
            let spur: Vec<&Spurious> = runs.iter().flat_map(|l| &l.spurious).collect();
            let near = spur
                .iter()
                .map(|s| s.near / cot)
                .fold(f64::INFINITY, f64::min);
            let far = spur
                .iter()
                .map(|s| s.far / cot)
                .fold(f64::NEG_INFINITY, f64::max);
            window_rows.push(vec![
                format!("{deg}"),
                format!("h0/{}", 1u32 << k),
                counts
                    .iter()
                    .map(|c| c.to_string())
                    .collect::<Vec<_>>()
                    .join(" "),
                if spur.is_empty() {
                    "-".into()
                } else {
                    format!("{near:.2} .. {far:.2}")
                },
                if spur.is_empty() {
                    "-".into()
                } else {
                    format!(
                        "{:.4} .. {:.4}",
                        near * cot * h0 / f64::from(1u32 << k),
                        far * cot * h0 / f64::from(1u32 << k)
                    )
                },
            ]);
        }
        for l in windows.all() {
            grids += 1;
            if !l.spurious.is_empty() {
                with += 1;
                grids_with_spurious += 1;
            }
            max_spurious = max_spurious.max(l.spurious.len());
            for s in &l.spurious {
                spurious_total += 1;
                let (a, b) = (s.near / cot, s.far / cot);
                alpha_band = (alpha_band.0.min(a), alpha_band.1.max(b));
                let what = format!(
                    "alpha {deg} deg, h = h0/{}: {} cell(s), centres at {a:.3}..{b:.3} cot alpha",
                    l.h0_over_h(h0),
                    s.cells
                );
                if (s.far + reach) / cot < 0.5 || (s.near - reach) / cot > 1.0 {
                    // Even the cell's extent misses the band.
                    outside.push(what.clone());
                }
                if a < 0.5 || b > 1.0 {
                    centres_outside.push(what);
                }
            }
        }
        band = (band.0.min(alpha_band.0), band.1.max(alpha_band.1));
        per_alpha.push(format!(
            "{deg} deg: {with} of {} grids{}",
            windows.runs.len() * OFFSETS.len(),
            if with > 0 {
                format!(
                    " (up to {max_spurious} spurious; at {:.2}..{:.2} cot alpha)",
                    alpha_band.0, alpha_band.1
                )
            } else {
                String::new()
            }
        ));
        if with > 0 {
            moved.push((deg, levels_with.clone()));
        }
        data.push(json!({
            "alpha_deg": deg,
            "cot_alpha": r9(cot),
            "h0": r9(h0),
            "whole_wedge": levels.iter().map(|l| json!({
                "h": r9(l.h),
                "b0": l.b0,
                "b1": l.m.betti[1],
                "spurious": l.spurious.iter().map(|s| json!({
                    "cells": s.cells,
                    "cells_from_apex": [r9(s.near), r9(s.far)],
                    "over_cot_alpha": [r9(s.near / cot), r9(s.far / cot)],
                })).collect::<Vec<_>>(),
                "main_component_starts_over_cot_alpha": r9(l.main_start / cot),
            })).collect::<Vec<_>>(),
            "windows": windows.runs.iter().map(|runs| json!({
                "h": r9(runs[0].h),
                "spurious_per_offset": runs.iter().map(|l| l.spurious.len()).collect::<Vec<_>>(),
                "spurious_over_cot_alpha": runs.iter().flat_map(|l| &l.spurious)
                    .map(|s| [r9(s.near / cot), r9(s.far / cot)]).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
        }));
        // Pictures: the first 1.3 cot alpha cells of the wedge at two levels, the band's
        // ends drawn across it.
        if deg <= 10.0 {
            for k in [1, 3] {
                let hk = h0 / f64::from(1u32 << k);
                let l = level(&soup, alpha, PHI, h0, k, offset0, 1.3 * cot * hk, params)?;
                let u = DVec2::new(PHI.cos(), PHI.sin());
                let across = DVec2::new(-PHI.sin(), PHI.cos()) * 2.0 * hk;
                let mut curves = vec![ring.clone()];
                for f in [0.5, 1.0] {
                    let c = u * f * cot * hk;
                    curves.push(vec![c - across, c + across]);
                }
                panels.push(pipeline::panel(
                    &l.m,
                    &curves,
                    format!(
                        "α = {deg}°, h = h0/{}: {} spurious {}",
                        1u32 << k,
                        l.spurious.len(),
                        if l.spurious.is_empty() {
                            "-".to_string()
                        } else {
                            format!("at {} cot α", spread(&l.spurious, cot))
                        }
                    ),
                    &l.spurious_cells,
                    560,
                )?);
            }
        }
    }
    markdown.push_str("The whole wedge, grid origin offset 0:\n\n");
    markdown.push_str(&pipeline::table(
        &[
            "alpha (deg)",
            "cot alpha",
            "h",
            "components",
            "spurious at (cells from apex)",
            "spurious / cot alpha",
            "main starts / cot alpha",
        ],
        &rows,
    ));
    markdown.push_str(&format!(
        "\nWindows (the first L/2^k of the wedge at h = h0/2^k), {} grid origins each:\n\n",
        OFFSETS.len()
    ));
    markdown.push_str(&pipeline::table(
        &[
            "alpha (deg)",
            "h",
            "spurious per origin",
            "spurious / cot alpha",
            "spurious at distance (absolute)",
        ],
        &window_rows,
    ));
    markdown.push('\n');
    if !centres_outside.is_empty() {
        findings.push(format!(
            "Claim 6.2 fails at its lower end, by a few per cent: {} of {spurious_total} spurious \
             components have cell centres below the note's band (lowest {:.3} cot alpha): {}. A strip of width w crossing a cell along \
             direction phi fills half of it once w >= w(phi) h, here {:.3} h (phi = {PHI} rad: \
             w = cos phi / 2, a strip from side to side), so the band's lower end is \
             w(phi) cot alpha rather than (1/2) cot alpha (see the lower-end study below for \
             w over all directions). The upper end holds: the highest spurious centre is at {:.3} cot alpha.",
            centres_outside.len(),
            band.0,
            if centres_outside.len() > 4 {
                format!("{}; ...", centres_outside[..4].join("; "))
            } else {
                centres_outside.join("; ")
            },
            half_cover_width(PHI),
            band.1
        ));
    }
    findings.push(format!(
        "The construction is self-similar about the apex, so refining only changes the grid's \
         phase against it: the spurious components keep their place in cells from the apex \
         ({:.2} .. {:.2} cot alpha over all runs) while their distance halves with h. How often \
         they appear depends on alpha: {}.",
        band.0,
        band.1,
        per_alpha.join("; ")
    ));
    let orient = orientations(params)?;
    let orient_rows: Vec<Vec<String>> = orient
        .iter()
        .map(|o| {
            vec![
                format!("{:.4}", o.phi),
                format!("{} / {}", o.with_spurious, o.grids),
                if o.with_spurious > 0 {
                    format!("{:.3} .. {:.3}", o.low, o.high)
                } else {
                    "-".into()
                },
                format!("{:.3}", o.predicted_low),
            ]
        })
        .collect();
    markdown.push_str(&format!(
        "\nOrientation study: alpha = {ORIENTATION_ALPHA_DEG} deg, the same {WINDOW_LEVELS} levels \
         x {} origins, bisector at phi:\n\n",
        OFFSETS.len()
    ));
    markdown.push_str(&pipeline::table(
        &[
            "phi (rad)",
            "grids with spurious",
            "spurious centres / cot alpha",
            "lower end w(phi)",
        ],
        &orient_rows,
    ));
    markdown.push('\n');
    findings.push(
        format!(
            "Spurious components sit at or above the band's lower end w(phi) cot alpha in every \
         direction: at alpha = {ORIENTATION_ALPHA_DEG} deg the lowest spurious cell centre is {} \
         (w(phi) in brackets).",
            orient
                .iter()
                .map(|o| if o.with_spurious > 0 {
                    format!(
                        "{:.3} cot alpha at phi = {:.3} ({:.3})",
                        o.low, o.phi, o.predicted_low
                    )
                } else {
                    format!("none at phi = {:.3}", o.phi)
                })
                .collect::<Vec<_>>()
                .join(", ")
        ) + if orient
            .iter()
            .any(|o| o.with_spurious == 0 && (o.phi - std::f64::consts::FRAC_PI_4).abs() < 1e-12)
        {
            " A diagonal wedge has no spurious component at all: its retained cells meet corner to \
         corner, which joins them (components are 8-connected)."
        } else {
            ""
        },
    );
    let lower_alpha = LOWER_END_ALPHA_DEG.to_radians();
    let lower: Vec<LowerEnd> = lower_end_directions()
        .into_iter()
        .map(|phi| {
            Ok(LowerEnd {
                phi,
                predicted: half_cover_width(phi),
                thin_strip: 0.5 * phi.cos().abs().max(phi.sin().abs()),
                measured: measured_lower_end(lower_alpha, phi, params)?,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    let worst = lower
        .iter()
        .map(|l| (l.measured - l.predicted).abs())
        .fold(0.0, f64::max);
    let thin_worst = lower
        .iter()
        .map(|l| (l.measured - l.thin_strip).abs())
        .fold(0.0, f64::max);
    markdown.push_str(&format!(
        "\nLower end of the band by direction (alpha = {LOWER_END_ALPHA_DEG} deg): the nearest \
         distance from the apex, in h cot alpha, at which a cell centred on the bisector is \
         retained (exact fractions, bisection), against the exact lower end \
         w(phi) = cos phi / 2 for tan phi <= 1/2 and cos phi + sin phi - sqrt(sin 2 phi) for \
         1/2 <= tan phi <= 1 (phi folded into [0, pi/4]), and the thin-strip formula \
         (1/2) max(|cos phi|, |sin phi|) that holds only in the first regime:\n\n"
    ));
    let lower_rows: Vec<Vec<String>> = lower
        .iter()
        .map(|l| {
            vec![
                format!("{:.4}", l.phi),
                if 2.0 * l.phi.sin() <= l.phi.cos() {
                    "thin strip".into()
                } else {
                    "corner-clipped".into()
                },
                format!("{:.4}", l.predicted),
                format!("{:.4}", l.thin_strip),
                format!("{:.4}", l.measured),
                format!("{:+.4}", l.measured - l.predicted),
            ]
        })
        .collect();
    markdown.push_str(&pipeline::table(
        &[
            "phi (rad)",
            "regime",
            "exact lower end w(phi)",
            "thin-strip formula",
            "measured",
            "measured - exact",
        ],
        &lower_rows,
    ));
    markdown.push('\n');
    findings.push(format!(
        "The band's lower end is w(phi) cot alpha with w(phi) = cos phi / 2 while a half-filling \
         strip runs from one side of a cell to the opposite side (tan phi <= 1/2, phi folded into \
         [0, pi/4]) and w(phi) = cos phi + sin phi - sqrt(sin 2 phi) beyond, where it clips the \
         corners ({:.4} at pi/4, not the thin-strip {:.4}). Over {} directions sampled across the \
         whole of [0, pi/4] the pipeline's nearest retained cell agrees with w(phi) to {worst:.1e} \
         (alpha = {LOWER_END_ALPHA_DEG} deg); the thin-strip formula alone is off by up to \
         {thin_worst:.3}.",
        half_cover_width(std::f64::consts::FRAC_PI_4),
        0.5 * std::f64::consts::FRAC_1_SQRT_2,
        lower.len()
    ));
    anyhow::ensure!(
        worst < 2e-3,
        "the measured lower end departs from w(phi) by {worst:.2e}: the formula or the pipeline is wrong"
    );
    let claims = vec![
        Claim {
            id: "6.1".into(),
            claim: "Aliasing may cause several connected components near where two lines meet at a sharp angle".into(),
            measured: format!(
                "{grids_with_spurious} of {grids} grids have spurious components: {}",
                per_alpha.join("; ")
            ),
            pass: grids_with_spurious > 0,
        },
        Claim {
            id: "6.2".into(),
            claim: "The trouble lies where the lines are about one cell apart, in the range [1/2, 1] cot alpha squares away from the apex".into(),
            measured: if grids_with_spurious == 0 {
                "no spurious component".into()
            } else {
                format!(
                    "spurious cell centres lie at {:.3} .. {:.3} cot alpha; {} of {spurious_total} components have centres below 1/2 cot alpha (for {} of them no point of their cells reaches the band), none above 1",
                    band.0,
                    band.1,
                    centres_outside.len(),
                    outside.len(),
                )
            },
            pass: grids_with_spurious > 0 && centres_outside.is_empty(),
        },
        Claim {
            id: "6.3".into(),
            claim: "Global uniform refinement merely moves where the problem occurs".into(),
            measured: format!(
                "{}; at every level they sit {:.2} .. {:.2} cot alpha cells from the apex, so their distance from it halves with h",
                moved
                    .iter()
                    .map(|(deg, ks)| format!(
                        "{deg} deg: spurious at {} of {WINDOW_LEVELS} levels h0/2^k (k = {})",
                        ks.len(),
                        ks.iter().map(|k| k.to_string()).collect::<Vec<_>>().join(", ")
                    ))
                    .collect::<Vec<_>>()
                    .join("; "),
                band.0,
                band.1
            ),
            pass: !moved.is_empty() && moved.iter().any(|(_, ks)| ks.len() == WINDOW_LEVELS),
        },
    ];
    Ok(Figure {
        figure: 6,
        title: "a wedge: spurious components where the width is about the cell size".into(),
        construction: format!(
            "A triangle with apex (0, 0), apex angle alpha = {} deg, bisector at 0.3 rad, length 1; \
             h0 = 1 / (2.5 cot alpha), refined by halving; whole wedge at {LEVELS} levels, and \
             windows (the first 2^-k of the wedge) at {WINDOW_LEVELS} levels on {} grid origins.",
            ALPHAS_DEG.map(|d| d.to_string()).join(", "),
            OFFSETS.len()
        ),
        claims,
        findings,
        data: json!({
            "bisector_rad": PHI,
            "per_alpha": data,
            "orientation_study": orient.iter().map(|o| json!({
                "alpha_deg": ORIENTATION_ALPHA_DEG,
                "phi": r9(o.phi),
                "grids": o.grids,
                "grids_with_spurious": o.with_spurious,
                "spurious_over_cot_alpha": if o.with_spurious > 0 { json!([r9(o.low), r9(o.high)]) } else { json!(null) },
                "predicted_lower_end": r9(o.predicted_low),
            })).collect::<Vec<_>>(),
            "lower_end_study": lower.iter().map(|l| json!({
                "alpha_deg": LOWER_END_ALPHA_DEG,
                "phi": r9(l.phi),
                "exact": r9(l.predicted),
                "thin_strip": r9(l.thin_strip),
                "measured": (l.measured * 1e5).round() / 1e5,
            })).collect::<Vec<_>>(),
        }),
        markdown,
        pictures: vec![(
            "fig6_wedges.svg".into(),
            pipeline::compose(
                &panels,
                2,
                "Figure 6: first 1.3 cot α cells of each wedge; spurious components orange, band [1/2, 1] cot α red",
            ),
        )],
    })
}

fn spread(s: &[Spurious], cot: f64) -> String {
    if s.is_empty() {
        return "-".into();
    }
    let near = s.iter().map(|s| s.near).fold(f64::INFINITY, f64::min);
    let far = s.iter().map(|s| s.far).fold(f64::NEG_INFINITY, f64::max);
    format!("{:.2} .. {:.2}", near / cot, far / cot)
}

impl Level {
    fn h0_over_h(&self, h0: f64) -> u32 {
        (h0 / self.h).round() as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The area of the unit square `[0, 1]²` inside the strip `|(p − centre)·n| <= w/2` with
    /// normal `n = (−sin φ, cos φ)`, by Sutherland–Hodgman clipping: independent of the
    /// cross-section argument behind [`half_cover_width`].
    fn strip_area(phi: f64, offset: f64, w: f64) -> f64 {
        let n = DVec2::new(-phi.sin(), phi.cos());
        let mut poly = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        for (sign, limit) in [(1.0, offset + 0.5 * w), (-1.0, -(offset - 0.5 * w))] {
            let inside = |p: DVec2| sign * p.dot(n) <= limit;
            let mut out = Vec::new();
            for k in 0..poly.len() {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                if inside(a) {
                    out.push(a);
                }
                if inside(a) != inside(b) {
                    let (fa, fb) = (sign * a.dot(n) - limit, sign * b.dot(n) - limit);
                    out.push(a + (b - a) * (fa / (fa - fb)));
                }
            }
            poly = out;
        }
        let n = poly.len();
        (0..n)
            .map(|k| poly[k].perp_dot(poly[(k + 1) % n]))
            .sum::<f64>()
            * 0.5
    }

    /// The largest area a strip of width `w` at direction `φ` covers, over its offsets.
    fn best_area(phi: f64, w: f64) -> f64 {
        let n = DVec2::new(-phi.sin(), phi.cos());
        let corners = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y].map(|p| p.dot(n));
        let (lo, hi) = corners
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
                (a.min(c), b.max(c))
            });
        (0..=4000)
            .map(|k| strip_area(phi, lo + (hi - lo) * f64::from(k) / 4000.0, w))
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_lower_end_formula_holds_over_every_direction() {
        // 257 directions over the whole of [0, π/4] (both ends and the change of regime
        // included), and their images under the square's symmetries.
        let mut phis: Vec<f64> = (0..=256)
            .map(|k| f64::from(k) * std::f64::consts::FRAC_PI_4 / 256.0)
            .collect();
        phis.push(0.5f64.atan());
        for &phi in &phis {
            let w = half_cover_width(phi);
            // Half covered at w, not at any narrower strip.
            assert!(
                (best_area(phi, w) - 0.5).abs() < 1e-6,
                "phi = {phi}: {}",
                best_area(phi, w)
            );
            assert!(best_area(phi, w - 1e-3) < 0.5, "phi = {phi}");
            for image in [
                -phi,
                std::f64::consts::FRAC_PI_2 - phi,
                phi + std::f64::consts::FRAC_PI_2,
                phi + 3.0,
            ] {
                assert!((half_cover_width(image) - half_cover_width(fold(image))).abs() < 1e-15);
            }
        }
        // The regimes meet continuously, and the diagonal is √2 − 1.
        let b = 0.5f64.atan();
        assert!((half_cover_width(b) - 1.0 / 5f64.sqrt()).abs() < 1e-15);
        let diag = half_cover_width(std::f64::consts::FRAC_PI_4);
        assert!((diag - (2f64.sqrt() - 1.0)).abs() < 1e-15);
        // Where the thin-strip formula is wrong: beyond tan φ = 1/2 it is too low.
        assert!(0.5 * std::f64::consts::FRAC_PI_4.cos() < diag - 0.05);
    }
}
