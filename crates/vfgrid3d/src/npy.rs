//! 3D volume-fraction grids as `.npy` with a JSON sidecar, and segmented images.
//!
//! # Format
//! - The array: float64 (`<f8`), C order, shape `(nz, ny, nx)`; layer `k` is the `k`-th
//!   layer of cells from `zmin` upward, row `j` from `ymin`, column `i` from `xmin` (the
//!   layout of [`crate::Grid3`]). Every value must be finite; raw fractions may leave
//!   `[0, 1]`.
//! - The sidecar `NAME.npy.json`: `{"bbox": [xmin, ymin, zmin, xmax, ymax, zmax],
//!   "cells": [nx, ny, nz], "method": "exact" | "sampled" | "given", "samples": k}`.
//!   A UTF-8 byte-order mark is allowed.
//! - A bare `.npy` without a sidecar is a unit-spaced grid with its lowest corner at the
//!   origin.
//! - Segmented images ([`read_labels`]): an integer or boolean `.npy` of shape
//!   `(nz, ny, nx)`; cells whose label is one of the chosen labels get fraction 1, others 0
//!   (method `given`).
//!
//! The header parser is `vfgrid::npy::read_header` (strict: versions 1 to 3, exactly
//! `descr`, `fortran_order`, `shape`); the data must be exactly as long as the shape says.

use std::io::{Read, Write};

use glam::DVec3;
use serde_json::{Value, json};

use crate::{BBox3, Error, ErrorKind, Grid3, Method, VolumeFractions3};

/// Arrays with more cells than this (2^31) are refused before anything is allocated.
pub const MAX_NPY_CELLS: usize = 1 << 31;

fn format_error(msg: impl Into<String>) -> Error {
    Error::new(ErrorKind::Format(msg.into()))
}

/// Writes the values as a float64 `.npy` array of shape `(nz, ny, nx)`.
pub fn write_npy<W: Write>(out: W, fractions: &VolumeFractions3) -> Result<(), Error> {
    let [nx, ny, nz] = fractions.grid().counts();
    vfgrid::npy::write_f64_array(out, &[nz, ny, nx], fractions.values().iter().copied())?;
    Ok(())
}

/// The sidecar JSON describing the grid geometry and method.
pub fn sidecar_json(fractions: &VolumeFractions3) -> String {
    let g = fractions.grid();
    let b = g.bbox();
    let mut value = json!({
        "bbox": [b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z],
        "cells": g.counts(),
        "method": fractions.method().name(),
    });
    if let Some(k) = fractions.method().samples() {
        value["samples"] = json!(k);
    }
    serde_json::to_string_pretty(&value).expect("a JSON value always serializes")
}

fn check_shape(header: &vfgrid::npy::Header, max_cells: usize) -> Result<[usize; 3], Error> {
    if header.shape.len() != 3 {
        return Err(format_error(format!(
            "array has shape {:?}; a 3D grid has shape (nz, ny, nx)",
            header.shape
        )));
    }
    if header.fortran_order {
        return Err(format_error("array is in Fortran order; expected C order"));
    }
    let cells = header.shape.iter().map(|&d| d as u128).product::<u128>();
    let limit = max_cells.min(MAX_NPY_CELLS) as u128;
    if cells > limit {
        return Err(Error::new(ErrorKind::TooManyCells { cells, limit }));
    }
    if cells == 0 {
        return Err(format_error(format!(
            "array of shape {:?} has no cells",
            header.shape
        )));
    }
    Ok([header.shape[2], header.shape[1], header.shape[0]])
}

fn grid_of(sidecar: Option<&str>, n: [usize; 3]) -> Result<(Grid3, Method), Error> {
    match sidecar {
        None => Ok((
            Grid3::new(
                BBox3::new(
                    DVec3::ZERO,
                    DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64),
                ),
                n[0],
                n[1],
                n[2],
            )?,
            Method::Given,
        )),
        Some(text) => parse_sidecar(text, n),
    }
}

/// Reads a float64 `.npy` array of shape `(nz, ny, nx)` and, if given, its sidecar.
///
/// Errors (never panics) on a file that is not `.npy`, a dtype other than float64, a shape
/// that is not 3-D, Fortran order, truncated data or trailing bytes, a non-finite value (the
/// error names its cell), a sidecar that is not valid JSON or disagrees with the shape.
pub fn read_npy<R: Read>(input: R, sidecar: Option<&str>) -> Result<VolumeFractions3, Error> {
    read_npy_limited(input, sidecar, MAX_NPY_CELLS)
}

/// [`read_npy`] refusing arrays of more than `max_cells` cells, from the header alone.
pub fn read_npy_limited<R: Read>(
    mut input: R,
    sidecar: Option<&str>,
    max_cells: usize,
) -> Result<VolumeFractions3, Error> {
    let header = vfgrid::npy::read_header(&mut input)?;
    let (grid, method) = float_grid_of(&header, sidecar, max_cells)?;
    let values = vfgrid::npy::read_f64_data(&mut input, grid.len())?;
    fractions_of(grid, method, values)
}

/// [`read_npy_limited`] from a file, its values read in parallel
/// ([`vfgrid::npy::read_f64_at`]).
pub fn read_npy_file(
    file: &std::fs::File,
    sidecar: Option<&str>,
    max_cells: usize,
) -> Result<VolumeFractions3, Error> {
    let (header, offset) = vfgrid::npy::read_header_sized(&mut std::io::BufReader::new(file))?;
    let (grid, method) = float_grid_of(&header, sidecar, max_cells)?;
    let values = vfgrid::npy::read_f64_at(file, offset, grid.len())?;
    fractions_of(grid, method, values)
}

/// The grid of a float64 array's checked header and its sidecar.
fn float_grid_of(
    header: &vfgrid::npy::Header,
    sidecar: Option<&str>,
    max_cells: usize,
) -> Result<(Grid3, Method), Error> {
    let n = check_shape(header, max_cells)?;
    if header.descr != "<f8" {
        return Err(format_error(format!(
            "array dtype is {}; expected float64 ('<f8')",
            header.descr
        )));
    }
    grid_of(sidecar, n)
}

/// The fractions, once every value is checked finite.
fn fractions_of(grid: Grid3, method: Method, values: Vec<f64>) -> Result<VolumeFractions3, Error> {
    if let Some(k) = vfgrid::npy::first_non_finite(&values) {
        let (i, j, l) = grid.cell_coords(k);
        return Err(format_error(format!(
            "cell [{i}, {j}, {l}] (array index [{l}, {j}, {i}]) holds {}; fractions must be finite",
            values[k]
        )));
    }
    VolumeFractions3::from_values(grid, method, values)
}

/// Reads a segmented image — an integer or boolean `.npy` of shape `(nz, ny, nx)`
/// (`|b1`, `|i1`, `|u1`, `<i2`, `<u2`, `<i4`, `<u4`, `<i8`, `<u8`) — as fractions: 1 where
/// the label is one of `labels`, 0 elsewhere. The sidecar, if given, places the grid.
pub fn read_labels<R: Read>(
    mut input: R,
    sidecar: Option<&str>,
    labels: &[i64],
) -> Result<VolumeFractions3, Error> {
    let header = vfgrid::npy::read_header(&mut input)?;
    let n = check_shape(&header, MAX_NPY_CELLS)?;
    let (size, signed) = match header.descr.as_str() {
        "|b1" | "|u1" => (1, false),
        "|i1" => (1, true),
        "<i2" => (2, true),
        "<u2" => (2, false),
        "<i4" => (4, true),
        "<u4" => (4, false),
        "<i8" => (8, true),
        "<u8" => (8, false),
        other => {
            return Err(format_error(format!(
                "array dtype is {other}; a segmentation needs integer labels (e.g. '|u1', '<i4')"
            )));
        }
    };
    let (grid, _) = grid_of(sidecar, n)?;
    let cells = grid.len();
    let mut values = Vec::new();
    values
        .try_reserve_exact(cells)
        .map_err(|_| format_error(format!("cannot allocate {cells} values")))?;
    let mut buf = vec![0u8; size * 65536];
    let mut left = cells;
    while left > 0 {
        let take = left.min(65536);
        let bytes = &mut buf[..take * size];
        input.read_exact(bytes).map_err(|e| {
            format_error(format!(
                "label data is truncated or unreadable after {} of {cells} values: {e}",
                cells - left
            ))
        })?;
        for c in bytes.chunks_exact(size) {
            let mut w = [0u8; 8];
            w[..size].copy_from_slice(c);
            if signed && c[size - 1] & 0x80 != 0 {
                w[size..].fill(0xff);
            }
            let label = i64::from_le_bytes(w);
            values.push(if labels.contains(&label) { 1.0 } else { 0.0 });
        }
        left -= take;
    }
    let mut probe = [0u8; 1];
    if input.read(&mut probe)? != 0 {
        return Err(format_error(format!(
            "trailing bytes after the {cells} labels the shape declares"
        )));
    }
    VolumeFractions3::from_values(grid, Method::Given, values)
}

fn parse_sidecar(text: &str, n: [usize; 3]) -> Result<(Grid3, Method), Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text)
        .map_err(|e| format_error(format!("sidecar is not valid JSON: {e}")))?;
    let numbers = |key: &str, len: usize| -> Result<Vec<f64>, Error> {
        let arr = value
            .get(key)
            .and_then(Value::as_array)
            .filter(|a| a.len() == len)
            .ok_or_else(|| {
                format_error(format!(
                    "sidecar needs \"{key}\": an array of {len} numbers"
                ))
            })?;
        arr.iter()
            .map(|v| {
                v.as_f64()
                    .ok_or_else(|| format_error(format!("sidecar \"{key}\" holds a non-number")))
            })
            .collect()
    };
    let b = numbers("bbox", 6)?;
    let cells = numbers("cells", 3)?;
    if cells != [n[0] as f64, n[1] as f64, n[2] as f64] {
        return Err(format_error(format!(
            "sidecar says {} x {} x {} cells but the array has {} x {} x {} (shape (nz, ny, nx) = ({}, {}, {}))",
            cells[0], cells[1], cells[2], n[0], n[1], n[2], n[2], n[1], n[0]
        )));
    }
    let method = match value.get("method").and_then(Value::as_str) {
        Some("exact") => Method::Exact,
        Some("sampled") => Method::Sampled {
            k: value.get("samples").and_then(Value::as_u64).unwrap_or(0) as usize,
        },
        _ => Method::Given,
    };
    let grid = Grid3::new(
        BBox3::new(DVec3::new(b[0], b[1], b[2]), DVec3::new(b[3], b[4], b[5])),
        n[0],
        n[1],
        n[2],
    )?;
    Ok((grid, method))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> VolumeFractions3 {
        let grid = Grid3::new(
            BBox3::new(DVec3::new(-1.0, 2.0, 0.0), DVec3::new(2.0, 4.0, 1.0)),
            3,
            2,
            2,
        )
        .unwrap();
        let values = (0..12).map(|k| k as f64 * 0.125 - 0.25).collect();
        VolumeFractions3::from_values(grid, Method::Exact, values).unwrap()
    }

    fn bytes_of(vf: &VolumeFractions3) -> Vec<u8> {
        let mut bytes = Vec::new();
        write_npy(&mut bytes, vf).unwrap();
        bytes
    }

    #[test]
    fn round_trip_keeps_values_and_geometry() {
        let vf = sample();
        let back = read_npy(&bytes_of(&vf)[..], Some(&sidecar_json(&vf))).unwrap();
        assert_eq!(back, vf);
        let bare = read_npy(&bytes_of(&vf)[..], None).unwrap();
        assert_eq!(
            bare.grid().bbox(),
            BBox3::new(DVec3::ZERO, DVec3::new(3.0, 2.0, 2.0))
        );
    }

    #[test]
    fn malformed_input_is_a_clear_error() {
        let vf = sample();
        let bytes = bytes_of(&vf);
        let e = read_npy(&bytes[..bytes.len() - 8], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let e = read_npy(
            &bytes[..],
            Some(r#"{"bbox": [0,0,0,1,1,1], "cells": [2, 3, 2]}"#),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("sidecar says 2 x 3 x 2 cells"), "{e}");
        let mut flat = Vec::new();
        vfgrid::npy::write_f64_array(&mut flat, &[12], vf.values().iter().copied()).unwrap();
        let e = read_npy(&flat[..], None).unwrap_err().to_string();
        assert!(e.contains("shape (nz, ny, nx)"), "{e}");
        let mut huge = Vec::new();
        let _ =
            vfgrid::npy::write_f64_array(&mut huge, &[100_000, 100_000, 1000], std::iter::empty());
        let e = read_npy(&huge[..], None).unwrap_err().to_string();
        assert!(e.contains("exceeds the limit"), "{e}");
        let mut values = vf.values().to_vec();
        values[7] = f64::NAN;
        let bad = VolumeFractions3::from_values(*vf.grid(), Method::Given, values).unwrap();
        let e = read_npy(&bytes_of(&bad)[..], None).unwrap_err().to_string();
        assert!(e.contains("cell [1, 0, 1]") && e.contains("finite"), "{e}");
    }

    #[test]
    fn labels_become_fractions() {
        // A (2, 1, 3) uint8 array: labels 0 1 2 / 2 5 1.
        let header = "{'descr': '|u1', 'fortran_order': False, 'shape': (2, 1, 3), }";
        let mut h = header.to_string();
        let unpadded = 10 + h.len() + 1;
        h.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
        h.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend_from_slice(&(h.len() as u16).to_le_bytes());
        bytes.extend_from_slice(h.as_bytes());
        bytes.extend_from_slice(&[0, 1, 2, 2, 5, 1]);
        let vf = read_labels(&bytes[..], None, &[1, 5]).unwrap();
        assert_eq!(vf.values(), &[0.0, 1.0, 0.0, 0.0, 1.0, 1.0]);
        assert_eq!(vf.grid().counts(), [3, 1, 2]);
        let e = read_labels(&bytes[..bytes.len() - 1], None, &[1])
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let mut long = bytes.clone();
        long.push(0);
        assert!(
            read_labels(&long[..], None, &[1])
                .unwrap_err()
                .to_string()
                .contains("trailing")
        );
    }
}
