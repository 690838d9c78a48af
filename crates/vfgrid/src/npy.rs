//! Volume-fraction grids as `.npy` (numpy's format) with a JSON sidecar for the geometry.
//!
//! # Format
//! - The array: float64 (`<f8`), C order, shape `(ny, nx)`; row `j` is the `j`-th row of cells
//!   from `ymin` upward, column `i` the `i`-th from `xmin` (the layout of [`crate::Grid`]).
//! - The sidecar `NAME.npy.json`: `{"bbox": [xmin, ymin, xmax, ymax], "cells": [nx, ny],
//!   "method": "exact" | "sampled" | "given", "samples": k}` (`samples` only for sampled).
//! - A bare `.npy` without a sidecar is a unit-spaced grid with its lower-left corner at the
//!   origin.
//!
//! This crate reads and writes streams; the caller opens files (and should write through a
//! temporary file and rename).

use std::io::{Read, Write};

use glam::DVec2;
use npyz::WriterBuilder;
use serde_json::{Value, json};

use crate::{BBox, Error, ErrorKind, Grid, Method, VolumeFractions};

/// Arrays with more cells than this (2^30, 8 GiB of float64) are refused.
pub const MAX_NPY_CELLS: usize = 1 << 30;

fn format_error(msg: impl Into<String>) -> Error {
    Error::new(ErrorKind::Format(msg.into()))
}

/// Writes the values as a float64 `.npy` array of shape `(ny, nx)`.
pub fn write_npy<W: Write>(out: W, fractions: &VolumeFractions) -> Result<(), Error> {
    let grid = fractions.grid();
    let mut writer = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[grid.ny() as u64, grid.nx() as u64])
        .writer(out)
        .begin_nd()?;
    writer.extend(fractions.values().iter().copied())?;
    writer.finish()?;
    Ok(())
}

/// The sidecar JSON describing the grid geometry and method.
pub fn sidecar_json(fractions: &VolumeFractions) -> String {
    let grid = fractions.grid();
    let b = grid.bbox();
    let mut value = json!({
        "bbox": [b.min.x, b.min.y, b.max.x, b.max.y],
        "cells": [grid.nx(), grid.ny()],
        "method": fractions.method().name(),
    });
    if let Method::Sampled { k } = fractions.method() {
        value["samples"] = json!(k);
    }
    serde_json::to_string_pretty(&value).expect("a JSON value always serializes")
}

/// Reads a `.npy` array of shape `(ny, nx)` and, if given, its sidecar JSON text.
///
/// Errors (never panics) on a file that is not `.npy`, a dtype other than float64, a shape
/// that is not 2-D, Fortran order, a sidecar that is not valid JSON or disagrees with the
/// array's shape, or non-finite geometry.
pub fn read_npy<R: Read>(input: R, sidecar: Option<&str>) -> Result<VolumeFractions, Error> {
    let npy = npyz::NpyFile::new(input)
        .map_err(|e| format_error(format!("not a readable .npy file: {e}")))?;
    let shape = npy.shape().to_vec();
    if shape.len() != 2 {
        return Err(format_error(format!(
            "array has shape {shape:?}; a volume-fraction grid has shape (ny, nx)"
        )));
    }
    if npy.order() != npyz::Order::C {
        return Err(format_error("array is in Fortran order; expected C order"));
    }
    let dtype = npy.dtype();
    if dtype != npyz::DType::new_scalar("<f8".parse().expect("a valid type string")) {
        return Err(format_error(format!(
            "array dtype is {}; expected float64 ('<f8')",
            dtype.descr()
        )));
    }
    let (ny, nx) = (shape[0] as usize, shape[1] as usize);
    // A header can claim any shape; refuse absurd ones before allocating for them.
    let cells = (ny as u128) * (nx as u128);
    if cells > MAX_NPY_CELLS as u128 {
        return Err(Error::new(ErrorKind::TooManyCells {
            cells,
            limit: MAX_NPY_CELLS as u128,
        }));
    }
    let values: Vec<f64> = npy
        .into_vec()
        .map_err(|e| format_error(format!("array data is truncated or unreadable: {e}")))?;
    let (grid, method) = match sidecar {
        None => (
            Grid::new(
                BBox::new(DVec2::ZERO, DVec2::new(nx as f64, ny as f64)),
                nx,
                ny,
            )?,
            Method::Given,
        ),
        Some(text) => parse_sidecar(text, nx, ny)?,
    };
    VolumeFractions::from_values(grid, method, values)
}

fn parse_sidecar(text: &str, nx: usize, ny: usize) -> Result<(Grid, Method), Error> {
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
    let b = numbers("bbox", 4)?;
    let cells = numbers("cells", 2)?;
    if cells[0] != nx as f64 || cells[1] != ny as f64 {
        return Err(format_error(format!(
            "sidecar says {} x {} cells but the array has {nx} x {ny}",
            cells[0], cells[1]
        )));
    }
    let method = match value.get("method").and_then(Value::as_str) {
        Some("exact") => Method::Exact,
        Some("sampled") => Method::Sampled {
            k: value.get("samples").and_then(Value::as_u64).unwrap_or(0) as usize,
        },
        _ => Method::Given,
    };
    let grid = Grid::new(
        BBox::new(DVec2::new(b[0], b[1]), DVec2::new(b[2], b[3])),
        nx,
        ny,
    )?;
    Ok((grid, method))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> VolumeFractions {
        let grid = Grid::new(BBox::new(DVec2::new(-1.0, 2.0), DVec2::new(2.0, 4.0)), 3, 2).unwrap();
        VolumeFractions::from_values(grid, Method::Exact, vec![0.0, 0.25, 0.5, 0.75, 1.0, 1.25])
            .unwrap()
    }

    #[test]
    fn round_trip_keeps_values_and_geometry() {
        let vf = sample();
        let mut bytes = Vec::new();
        write_npy(&mut bytes, &vf).unwrap();
        let back = read_npy(&bytes[..], Some(&sidecar_json(&vf))).unwrap();
        assert_eq!(back, vf);
    }

    #[test]
    fn bare_npy_is_a_unit_grid() {
        let mut bytes = Vec::new();
        write_npy(&mut bytes, &sample()).unwrap();
        let back = read_npy(&bytes[..], None).unwrap();
        assert_eq!(
            back.grid().bbox(),
            BBox::new(DVec2::ZERO, DVec2::new(3.0, 2.0))
        );
        assert_eq!(back.method(), Method::Given);
    }

    #[test]
    fn malformed_input_is_a_clear_error() {
        let err = read_npy(&b"not numpy"[..], None).unwrap_err();
        assert!(
            err.to_string().starts_with("not a readable .npy file"),
            "{err}"
        );
        let mut bytes = Vec::new();
        write_npy(&mut bytes, &sample()).unwrap();
        let err = read_npy(&bytes[..bytes.len() - 8], None).unwrap_err();
        assert!(err.to_string().contains("truncated"), "{err}");
        let err = read_npy(
            &bytes[..],
            Some(r#"{"bbox": [0, 0, 1, 1], "cells": [4, 2]}"#),
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("sidecar says 4 x 2 cells"),
            "{err}"
        );
        let err = read_npy(&bytes[..], Some("{")).unwrap_err();
        assert!(err.to_string().contains("not valid JSON"), "{err}");
        // A header claiming 10^12 cells is refused before any allocation.
        let mut huge = Vec::new();
        npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(&[1_000_000, 1_000_000])
            .writer(&mut huge)
            .begin_nd()
            .unwrap();
        let err = read_npy(&huge[..], None).unwrap_err();
        assert!(err.to_string().contains("exceeds the limit"), "{err}");
    }
}
