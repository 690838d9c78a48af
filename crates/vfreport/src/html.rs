//! Assembling the page: the data ([`crate::embed`]) into the template
//! (`assets/report.html`, with `report.css` and `report.js` inlined).

use std::collections::BTreeMap;
use std::io::Write;

use glam::DVec2;
use vfgrid::VolumeFractions;

use crate::embed::{self, Array, CommandParts, Defects, FORMAT, Meta};
use crate::simplify::douglas_peucker;
use crate::{Error, ErrorKind, ReportInput, ReportOptions};

const TEMPLATE: &str = include_str!("../assets/report.html");
const CSS: &str = include_str!("../assets/report.css");
const JS: &str = include_str!("../assets/report.js");
/// Decoding and colours, shared with the 3D page.
pub(crate) const SHARED_JS: &str = include_str!("../assets/shared.js");

/// Marks a missing cell index in `death_cell`.
pub(crate) const NO_CELL: u32 = u32::MAX;

pub(crate) fn bad_option(name: &'static str, message: impl Into<String>) -> Error {
    ErrorKind::BadOption {
        name,
        message: message.into(),
    }
    .into()
}

fn check_options(o: &ReportOptions) -> Result<(), Error> {
    if !(o.curve_tolerance.is_finite() && o.curve_tolerance >= 0.0) {
        return Err(bad_option(
            "curve_tolerance",
            "must be a finite number >= 0",
        ));
    }
    if o.max_view_side == 0 {
        return Err(bad_option("max_view_side", "must be at least 1"));
    }
    if o.max_exact_cells == 0 {
        return Err(bad_option("max_exact_cells", "must be at least 1"));
    }
    if !(o.initial_threshold > 0.0 && o.initial_threshold <= 1.0) {
        return Err(bad_option(
            "initial_threshold",
            format!("{} is not in (0, 1]", o.initial_threshold),
        ));
    }
    Ok(())
}

/// The fractions clamped to `[0, 1]` (as `dualcomplex::persistence` clamps them; `-0.0`
/// written `0.0`), for the drawn field and the diagram check; NaN is an error naming the
/// cell.
fn clamp_fractions(fractions: &VolumeFractions) -> Result<Vec<f64>, Error> {
    let nx = fractions.grid().nx();
    fractions
        .values()
        .iter()
        .enumerate()
        .map(|(c, &v)| {
            if v.is_nan() {
                Err(ErrorKind::NotANumber {
                    i: c % nx,
                    j: c / nx,
                }
                .into())
            } else {
                Ok(v.clamp(0.0, 1.0) + 0.0)
            }
        })
        .collect()
}

/// Minimal HTML text escaping.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Per `block × block` block of an `nx × ny` grid (row-major blocks, partial at the far
/// edges): `f(cells of the block)`.
fn per_block<T>(
    nx: usize,
    ny: usize,
    block: usize,
    mut f: impl FnMut(&mut dyn Iterator<Item = usize>) -> T,
) -> Vec<T> {
    let (bx, by) = (nx.div_ceil(block), ny.div_ceil(block));
    let mut out = Vec::with_capacity(bx * by);
    for jb in 0..by {
        for ib in 0..bx {
            let (i0, j0) = (ib * block, jb * block);
            let (i1, j1) = ((i0 + block).min(nx), (j0 + block).min(ny));
            let mut cells = (j0..j1).flat_map(|j| (i0..i1).map(move |i| j * nx + i));
            out.push(f(&mut cells));
        }
    }
    out
}

pub(crate) fn write(
    mut w: impl Write,
    input: &ReportInput,
    options: &ReportOptions,
) -> Result<(), Error> {
    check_options(options)?;
    let grid = input.fractions.grid();
    let (nx, ny) = (grid.nx(), grid.ny());
    let raw = input.fractions.values();
    let clamped = clamp_fractions(input.fractions)?;

    // Input defects: raw fractions outside [0, 1].
    let (codes, defects) = defects_of(raw);

    // The diagram must be that of the clamped fractions.
    let intervals = input.diagram.intervals();
    for (k, iv) in intervals.iter().enumerate() {
        let cells = [
            ("birth", Some(iv.birth), Some(iv.birth_cell)),
            ("death", iv.death, iv.death_cell),
        ];
        for (what, value, cell) in cells {
            let (Some(value), Some([i, j])) = (value, cell) else {
                continue;
            };
            let expected = if i < nx && j < ny {
                clamped[j * nx + i]
            } else {
                f64::NAN
            };
            if value != expected {
                return Err(ErrorKind::DiagramMismatch {
                    feature: k,
                    dim: iv.dim,
                    what,
                    found: value,
                    expected,
                    i,
                    j,
                }
                .into());
            }
        }
    }

    let side = nx.max(ny);
    let block = side.div_ceil(options.max_view_side).max(1);
    let exact = nx * ny <= options.max_exact_cells;
    let mut arrays = BTreeMap::new();
    if exact {
        arrays.insert("fractions".to_string(), Array::F64(clamped.clone()));
        if defects.above_one + defects.below_zero > 0 {
            arrays.insert("defects".to_string(), Array::U8(codes));
        }
    } else {
        let max = per_block(nx, ny, block, &mut |cells: &mut dyn Iterator<
            Item = usize,
        >| {
            cells.map(|c| clamped[c]).fold(f64::NEG_INFINITY, f64::max)
        });
        let mean = per_block(nx, ny, block, &mut |cells: &mut dyn Iterator<
            Item = usize,
        >| {
            let (s, n) = cells.fold((0.0, 0usize), |(s, n), c| (s + clamped[c], n + 1));
            s / n as f64
        });
        arrays.insert("block_max".to_string(), Array::F64(max));
        arrays.insert("block_mean".to_string(), Array::F64(mean));
        if defects.above_one + defects.below_zero > 0 {
            let any = per_block(nx, ny, block, &mut |cells: &mut dyn Iterator<
                Item = usize,
            >| {
                cells.fold(0u8, |a, c| a | codes[c])
            });
            arrays.insert("defects".to_string(), Array::U8(any));
        }
    }

    // The diagram, in `intervals()` order.
    let index = |[i, j]: [usize; 2]| (j * nx + i) as u32;
    arrays.insert(
        "dim".to_string(),
        Array::U8(intervals.iter().map(|i| i.dim).collect()),
    );
    arrays.insert(
        "birth".to_string(),
        Array::F64(intervals.iter().map(|i| i.birth).collect()),
    );
    arrays.insert(
        "death".to_string(),
        Array::F64(
            intervals
                .iter()
                .map(|i| i.death.unwrap_or(f64::NAN))
                .collect(),
        ),
    );
    arrays.insert(
        "birth_cell".to_string(),
        Array::U32(intervals.iter().map(|i| index(i.birth_cell)).collect()),
    );
    arrays.insert(
        "death_cell".to_string(),
        Array::U32(
            intervals
                .iter()
                .map(|i| i.death_cell.map_or(NO_CELL, index))
                .collect(),
        ),
    );

    // Curves in cell units from the grid origin, simplified.
    let (origin, cell) = (grid.origin(), grid.cell_size());
    let mut lens = Vec::new();
    let mut xy = Vec::new();
    let mut given = 0;
    for line in input.polylines {
        let pts: Vec<DVec2> = line
            .iter()
            .filter(|p| p.is_finite())
            .map(|&p| (p - origin) / cell)
            .collect();
        given += line.len();
        if pts.len() < 2 {
            continue;
        }
        let kept = douglas_peucker(&pts, options.curve_tolerance);
        lens.push(kept.len() as u32);
        xy.extend(kept.iter().flat_map(|p| [p.x as f32, p.y as f32]));
    }
    let drawn = xy.len() / 2;
    arrays.insert("curve_len".to_string(), Array::U32(lens));
    arrays.insert("curve_xy".to_string(), Array::F32(xy));

    // The threshold ranges (the partition of (0, 1] that `vfmesh mesh --betti` chooses
    // from) and the initial threshold.
    let ranges = input.diagram.ranges();
    insert_ranges(
        &mut arrays,
        ranges.iter().map(|r| (r.at_most, r.above, [r.b0, r.b1])),
        options.initial_threshold,
    );

    let b = grid.bbox();
    let title = input
        .title
        .clone()
        .unwrap_or_else(|| "vfmesh report".into());
    let meta = Meta {
        format: FORMAT,
        title: title.clone(),
        nx,
        ny,
        bbox: [b.min.x, b.min.y, b.max.x, b.max.y],
        exact,
        block,
        view: [nx.div_ceil(block), ny.div_ceil(block)],
        ranges: ranges.len(),
        zero_persistence: [
            input.diagram.zero_persistence(0),
            input.diagram.zero_persistence(1),
        ],
        defects,
        curve_tolerance: options.curve_tolerance,
        curve_points: [given, drawn],
        command: input.command.as_ref().map(|c| CommandParts {
            prefix: c.prefix(),
            suffix: c.suffix(),
        }),
        barcode_features: options.barcode_features,
        arrays: embed::array_infos(&arrays),
    };

    write_page(&mut w, TEMPLATE, &title, CSS, JS, &meta, &arrays)
}

/// The defect code of each raw fraction (bit 1: above 1, bit 2: below 0, as the `defects`
/// array) and their counts and extremes.
pub(crate) fn defects_of(raw: &[f64]) -> (Vec<u8>, Defects) {
    let codes: Vec<u8> = raw
        .iter()
        .map(|&v| u8::from(v > 1.0) | (u8::from(v < 0.0) << 1))
        .collect();
    let finite = |v: f64| v.is_finite().then_some(v);
    let defects = Defects {
        above_one: codes.iter().filter(|&&c| c & 1 != 0).count(),
        below_zero: codes.iter().filter(|&&c| c & 2 != 0).count(),
        max_raw: finite(raw.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
        min_raw: finite(raw.iter().copied().fold(f64::INFINITY, f64::min)),
    };
    (codes, defects)
}

/// Adds the threshold ranges `(at_most, above, betti)` as the arrays `range_at_most`,
/// `range_above` and `range_b0`, `range_b1`, … (counts beyond `u32` saturate), and
/// `scalars`: the initial threshold. The same layout on both pages.
pub(crate) fn insert_ranges<const D: usize>(
    arrays: &mut BTreeMap<String, Array>,
    ranges: impl Iterator<Item = (f64, f64, [usize; D])>,
    initial_threshold: f64,
) {
    let (mut at_most, mut above) = (Vec::new(), Vec::new());
    let mut betti: [Vec<u32>; D] = std::array::from_fn(|_| Vec::new());
    for (hi, lo, b) in ranges {
        at_most.push(hi);
        above.push(lo);
        for (column, x) in betti.iter_mut().zip(b) {
            column.push(u32::try_from(x).unwrap_or(u32::MAX));
        }
    }
    arrays.insert("range_at_most".to_string(), Array::F64(at_most));
    arrays.insert("range_above".to_string(), Array::F64(above));
    for (d, column) in betti.into_iter().enumerate() {
        arrays.insert(format!("range_b{d}"), Array::U32(column));
    }
    arrays.insert("scalars".to_string(), Array::F64(vec![initial_threshold]));
}

/// Writes a page: `template` with its title, style and scripts filled in, the data
/// embedded at its `{{DATA}}` marker.
pub(crate) fn write_page(
    mut w: impl Write,
    template: &str,
    title: &str,
    css: &str,
    js: &str,
    meta: &impl serde::Serialize,
    arrays: &BTreeMap<String, Array>,
) -> Result<(), Error> {
    let (head, rest) = split(template, "{{DATA}}");
    let head = head
        .replace("{{TITLE}}", &escape(title))
        .replace("{{CSS}}", css);
    w.write_all(head.as_bytes())?;
    embed::write_data(&mut w, meta, arrays)?;
    w.write_all(
        rest.replace("{{SHARED_JS}}", SHARED_JS)
            .replace("{{JS}}", js)
            .as_bytes(),
    )?;
    w.flush()?;
    Ok(())
}

/// `template` split at its one `marker`.
pub(crate) fn split<'a>(template: &'a str, marker: &str) -> (&'a str, &'a str) {
    template
        .split_once(marker)
        .expect("the template has a {{DATA}} marker")
}
