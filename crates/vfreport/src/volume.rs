//! The volumetric report: one self-contained page for a 3D grid of volume fractions and its
//! diagram ([`dualcomplex::VfDiagram3`]: components, tunnels, cavities).
//!
//! [`write_html3`] embeds every voxel's clamped fraction, the diagram, the threshold ranges
//! of constant `(b0, b1, b2)` and the initial threshold in the format of [`crate::embed`]
//! (the same `<script>` elements, shuffle, zlib and base64, read back by
//! [`Embedded3::from_html`]). The page (`assets/report3d.{html,css,js}`, with the decoder
//! and colour map `assets/shared.js` it shares with the planar page) shows slices of the field along x, y or
//! z with the voxels retained at the threshold marked, the live `(b0, b1, b2)`, the diagram
//! (H0, H1, H2) and the 3D Betti curve; a diagram point jumps the slice to the feature's birth
//! voxel, a target `(b0, b1, b2)` to the widest range giving it, and the page prints the
//! `vfmesh mesh … --threshold T` command.
//!
//! # Conventions
//! - **One definition.** The diagram is [`dualcomplex::persistence3`]'s (of the fractions
//!   clamped to `[0, 1]`; checked at every birth and death voxel, so another diagram is
//!   refused with [`ErrorKind::DiagramMismatch3`]), the ranges are
//!   [`VfDiagram3::ranges`] as written, and a target goes to
//!   [`VfDiagram3::widest_range`]'s range (of equally wide ones the highest) at its
//!   [`representative_threshold`](dualcomplex::BettiRange3::representative_threshold), as
//!   `vfmesh mesh --betti B0,B1,B2` chooses it. The page computes no range of its own.
//! - **Thresholds** are in `(0, 1]`; a voxel is retained at `t` iff its clamped fraction
//!   `>= t`. The live `(b0, b1, b2)` counts the features of each dimension with
//!   `birth >= t` and (`death` essential or `t > death`), in `f64` on the embedded values:
//!   [`VfDiagram3::betti`] exactly (`phom`'s `is_alive_at` on the negated values, and negation
//!   is exact).
//! - **Voxels** are `[i, j, k]` with index `(k * ny + j) * nx + i` (as
//!   [`dualcomplex::persistence3`] and `vfgrid3d`); a slice along z shows `i` to the right
//!   and `j` up, along y `i` right and `k` up, along x `j` right and `k` up.
//! - **Size.** Every voxel is embedded, up to [`Report3Options::max_voxels`] (default
//!   [`MAX_REPORT_VOXELS`], 256³); a larger grid is refused ([`ErrorKind::TooManyVoxels`])
//!   rather than shown downsampled, since a block summary would show other voxels than those
//!   `vfmesh mesh` retains.
//!
//! # Format (`Meta3::format` 1)
//! The JSON part is [`Meta3`] (`kind: "volume"`). Arrays: `fractions` (`f64`, clamped, per
//! voxel in index order); `defects` (`u8` per voxel, bit 1: raw fraction above 1, bit 2:
//! below 0; only when there are any); the diagram in the order of
//! [`VfDiagram3::intervals`] as `dim` (`u8`), `birth`, `death` (`f64`, NaN for the essential
//! component), `birth_cell`, `death_cell` (`u32` voxel indices, `u32::MAX` for none); the
//! ranges from the highest down as `range_at_most`, `range_above` (`f64`, a partition of
//! `(0, 1]`), `range_b0`, `range_b1`, `range_b2` (`u32`); `scalars` (`f64`): the initial
//! threshold.

use std::collections::BTreeMap;
use std::io::Write;

use dualcomplex::{BettiRange3, VfDiagram3};
use serde::{Deserialize, Serialize};
use vfgrid3d::VolumeFractions3;

use crate::embed::{self, Array, ArrayInfo, CommandParts, Defects, EmbeddedData};
use crate::html::{self, NO_CELL, bad_option};
use crate::{Error, ErrorKind, MeshCommand};

const TEMPLATE: &str = include_str!("../assets/report3d.html");
const CSS: &str = include_str!("../assets/report.css");
const CSS3: &str = include_str!("../assets/report3d.css");
const JS: &str = include_str!("../assets/report3d.js");

/// The format version written in [`Meta3::format`].
pub const FORMAT3: u32 = 1;

/// The most voxels a 3D report embeds by default: 256³ (2²⁴). Each costs 8 bytes in the
/// page's memory and, compressed, from a fraction of a byte (voxels all inside or outside)
/// to about 6 bytes (fractional ones) in the file.
pub const MAX_REPORT_VOXELS: usize = 1 << 24;

/// What a 3D report shows: the fractions, their diagram, and optionally a title and the
/// command line that made the grid.
#[derive(Clone, Debug)]
pub struct ReportInput3<'a> {
    fractions: &'a VolumeFractions3,
    diagram: &'a VfDiagram3,
    title: Option<String>,
    command: Option<MeshCommand>,
}

impl<'a> ReportInput3<'a> {
    /// A report of `fractions` (raw or clamped) and `diagram`, their diagram by
    /// [`dualcomplex::persistence3`] (that of the fractions clamped to `[0, 1]`).
    pub fn new(fractions: &'a VolumeFractions3, diagram: &'a VfDiagram3) -> Self {
        ReportInput3 {
            fractions,
            diagram,
            title: None,
            command: None,
        }
    }

    /// The page's title (the input's name, say).
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The command line pieces for the page's `vfmesh mesh …` line.
    pub fn command(mut self, command: MeshCommand) -> Self {
        self.command = Some(command);
        self
    }
}

/// How a 3D report is made.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Report3Options {
    /// Largest grid embedded, in voxels. Default [`MAX_REPORT_VOXELS`] (256³); at most
    /// `u32::MAX` (voxel indices are `u32`).
    pub max_voxels: usize,
    /// The threshold the page opens at, in `(0, 1]`. Default 0.5.
    pub initial_threshold: f64,
}

impl Default for Report3Options {
    fn default() -> Self {
        Report3Options {
            max_voxels: MAX_REPORT_VOXELS,
            initial_threshold: 0.5,
        }
    }
}

/// Everything the 3D page knows besides the typed arrays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct Meta3 {
    /// Format version, [`FORMAT3`].
    pub format: u32,
    /// Always `"volume"` (a planar report's JSON part has no such field).
    pub kind: String,
    /// Title shown on the page.
    pub title: String,
    /// `[nx, ny, nz]`.
    pub shape: [usize; 3],
    /// The grid's box `[xmin, ymin, zmin, xmax, ymax, zmax]`.
    pub bbox: [f64; 6],
    /// Features of nonzero persistence per dimension `[components, tunnels, cavities]`.
    pub features: [usize; 3],
    /// Zero-persistence pairs left out of the diagram, per dimension.
    pub zero_persistence: [usize; 3],
    /// Number of threshold ranges (arrays `range_*`).
    pub ranges: usize,
    /// Raw fractions outside `[0, 1]`.
    pub defects: Defects,
    /// The `vfmesh mesh` command around the threshold, when known.
    pub command: Option<CommandParts>,
    /// The embedding limit the page was written under ([`Report3Options::max_voxels`]).
    pub max_voxels: usize,
    /// The arrays present: name → (element type, length).
    pub arrays: BTreeMap<String, ArrayInfo>,
}

/// A 3D report's data read back from its HTML ([`Embedded3::from_html`]).
pub type Embedded3 = EmbeddedData<Meta3>;

impl Embedded3 {
    /// Reads the data of a report written by [`write_html3`]; a planar report is refused.
    pub fn from_html(html: &str) -> Result<Embedded3, Error> {
        let data = embed::read_data(html, |m: &Meta3| &m.arrays)?;
        if data.meta.kind != "volume" {
            return Err(ErrorKind::Malformed(format!(
                "kind {:?}, not a volumetric report",
                data.meta.kind
            ))
            .into());
        }
        Ok(data)
    }

    /// The threshold ranges (arrays `range_*`), from the highest down: as written,
    /// [`VfDiagram3::ranges`] of the report's diagram.
    pub fn ranges(&self) -> Result<Vec<BettiRange3>, Error> {
        let bad = || {
            Error::new(ErrorKind::Malformed(
                "range arrays missing or of unequal length".into(),
            ))
        };
        let at_most = self.f64s("range_at_most").ok_or_else(bad)?;
        let above = self.f64s("range_above").ok_or_else(bad)?;
        let b = [
            self.u32s("range_b0").ok_or_else(bad)?,
            self.u32s("range_b1").ok_or_else(bad)?,
            self.u32s("range_b2").ok_or_else(bad)?,
        ];
        if [above.len(), b[0].len(), b[1].len(), b[2].len()] != [at_most.len(); 4] {
            return Err(bad());
        }
        Ok((0..at_most.len())
            .map(|r| BettiRange3 {
                at_most: at_most[r],
                above: above[r],
                b0: b[0][r] as usize,
                b1: b[1][r] as usize,
                b2: b[2][r] as usize,
            })
            .collect())
    }
}

/// Ok when a grid of `shape` fits in a report embedding at most `max_voxels` voxels
/// ([`Report3Options::max_voxels`]); otherwise [`ErrorKind::TooManyVoxels`]. For callers
/// that know the grid before computing anything.
pub fn check_size(shape: [usize; 3], max_voxels: usize) -> Result<(), Error> {
    let voxels = shape
        .iter()
        .try_fold(1usize, |n, &m| n.checked_mul(m))
        .unwrap_or(usize::MAX);
    if voxels > max_voxels {
        return Err(ErrorKind::TooManyVoxels {
            shape,
            voxels,
            limit: max_voxels,
        }
        .into());
    }
    Ok(())
}

fn check_options(o: &Report3Options) -> Result<(), Error> {
    if o.max_voxels == 0 || o.max_voxels > u32::MAX as usize {
        return Err(bad_option(
            "max_voxels",
            format!("{} is not in [1, {}]", o.max_voxels, u32::MAX),
        ));
    }
    if !(o.initial_threshold > 0.0 && o.initial_threshold <= 1.0) {
        return Err(bad_option(
            "initial_threshold",
            format!("{} is not in (0, 1]", o.initial_threshold),
        ));
    }
    Ok(())
}

/// Writes the 3D report of `input` as one self-contained HTML file.
///
/// Errors, before anything is written, when the grid has more voxels than
/// [`Report3Options::max_voxels`], when a fraction is NaN, when the diagram is not that of
/// the clamped fractions, or when an option is out of range; and when writing fails.
pub fn write_html3(
    mut w: impl Write,
    input: &ReportInput3,
    options: &Report3Options,
) -> Result<(), Error> {
    check_options(options)?;
    let grid = input.fractions.grid();
    let shape = grid.counts();
    let [nx, ny, nz] = shape;
    check_size(shape, options.max_voxels)?;
    if input.diagram.shape() != shape {
        return Err(ErrorKind::ShapeMismatch {
            diagram: input.diagram.shape(),
            fractions: shape,
        }
        .into());
    }
    let raw = input.fractions.values();
    let ijk = |c: usize| [c % nx, c / nx % ny, c / nx / ny];
    // As `dualcomplex::persistence3` clamps them, `-0.0` written `0.0`.
    let clamped: Vec<f64> = raw
        .iter()
        .enumerate()
        .map(|(c, &v)| {
            if v.is_nan() {
                Err(Error::from(ErrorKind::NotANumber3 { voxel: ijk(c) }))
            } else {
                Ok(v.clamp(0.0, 1.0) + 0.0)
            }
        })
        .collect::<Result<_, _>>()?;

    let (codes, defects) = html::defects_of(raw);

    // The diagram must be that of the clamped fractions: every birth and death is the
    // clamped fraction of its voxel.
    let index = |[i, j, k]: [usize; 3]| (k * ny + j) * nx + i;
    let mut dims = Vec::with_capacity(input.diagram.len());
    let mut births = Vec::with_capacity(input.diagram.len());
    let mut deaths = Vec::with_capacity(input.diagram.len());
    let mut birth_cells = Vec::with_capacity(input.diagram.len());
    let mut death_cells = Vec::with_capacity(input.diagram.len());
    let mut features = [0usize; 3];
    for (feature, iv) in input.diagram.iter().enumerate() {
        let checks = [
            ("birth", Some(iv.birth), Some(iv.birth_cell)),
            ("death", iv.death, iv.death_cell),
        ];
        for (what, value, cell) in checks {
            let (Some(found), Some(voxel)) = (value, cell) else {
                continue;
            };
            let inside = voxel[0] < nx && voxel[1] < ny && voxel[2] < nz;
            let expected = if inside {
                clamped[index(voxel)]
            } else {
                f64::NAN
            };
            if found != expected {
                return Err(ErrorKind::DiagramMismatch3 {
                    feature,
                    dim: iv.dim,
                    what,
                    found,
                    expected,
                    voxel,
                }
                .into());
            }
        }
        if let Some(n) = features.get_mut(iv.dim as usize) {
            *n += 1;
        }
        dims.push(iv.dim);
        births.push(iv.birth);
        deaths.push(iv.death.unwrap_or(f64::NAN));
        // In range: checked above, and voxels < max_voxels <= u32::MAX.
        birth_cells.push(index(iv.birth_cell) as u32);
        death_cells.push(iv.death_cell.map_or(NO_CELL, |c| index(c) as u32));
    }

    let mut arrays = BTreeMap::new();
    arrays.insert("fractions".to_string(), Array::F64(clamped));
    if defects.above_one + defects.below_zero > 0 {
        arrays.insert("defects".to_string(), Array::U8(codes));
    }
    arrays.insert("dim".to_string(), Array::U8(dims));
    arrays.insert("birth".to_string(), Array::F64(births));
    arrays.insert("death".to_string(), Array::F64(deaths));
    arrays.insert("birth_cell".to_string(), Array::U32(birth_cells));
    arrays.insert("death_cell".to_string(), Array::U32(death_cells));

    // The ranges `vfmesh mesh --betti B0,B1,B2` chooses from, as the library writes them.
    let ranges = input.diagram.ranges();
    html::insert_ranges(
        &mut arrays,
        ranges.iter().map(|r| (r.at_most, r.above, r.betti())),
        options.initial_threshold,
    );

    let b = grid.bbox();
    let title = input
        .title
        .clone()
        .unwrap_or_else(|| "vfmesh report".into());
    let meta = Meta3 {
        format: FORMAT3,
        kind: "volume".into(),
        title: title.clone(),
        shape,
        bbox: [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z],
        features,
        zero_persistence: [0u8, 1, 2].map(|d| input.diagram.zero_persistence(d)),
        ranges: ranges.len(),
        defects,
        command: input.command.as_ref().map(|c| CommandParts {
            prefix: c.prefix(),
            suffix: c.suffix(),
        }),
        max_voxels: options.max_voxels,
        arrays: embed::array_infos(&arrays),
    };

    html::write_page(
        &mut w,
        TEMPLATE,
        &title,
        &format!("{CSS}\n{CSS3}"),
        JS,
        &meta,
        &arrays,
    )
}
