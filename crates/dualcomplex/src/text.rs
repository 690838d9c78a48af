//! Grids as text: the fixture format.
//!
//! One grid row per line, **top row first** (as the grid is drawn, y up), values separated by
//! whitespace; `#` starts a comment line; blank lines are skipped. Every row has the same
//! number of values. `.` is shorthand for `0` and `#`-free single characters `0`–`9` may be
//! written without spaces when a row has no whitespace (`"0990"` is `0 0.9 0.9 0`), which
//! keeps small fixtures drawable: digit `d` is the fraction `d / 9`, so `9` is 1.

use crate::{Error, ErrorKind};

/// A grid read from text: `(nx, ny, fractions)` with fractions row-major from the bottom row.
pub fn parse_grid(text: &str) -> Result<(usize, usize, Vec<f64>), Error> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let err = |m: String| Error::new(ErrorKind::Parse(m)).with_line(no + 1);
        let row: Vec<f64> = if line.split_whitespace().count() == 1 && line.len() > 1 {
            line.chars()
                .map(|ch| match ch {
                    '.' => Ok(0.0),
                    '0'..='9' => Ok(f64::from(ch as u8 - b'0') / 9.0),
                    _ => Err(err(format!("bad cell character {ch:?}"))),
                })
                .collect::<Result<_, _>>()?
        } else {
            line.split_whitespace()
                .map(|w| {
                    w.parse::<f64>()
                        .map_err(|e| err(format!("bad number {w:?}: {e}")))
                })
                .collect::<Result<_, _>>()?
        };
        if let Some(first) = rows.first()
            && first.len() != row.len()
        {
            return Err(err(format!(
                "row has {} values, the first row has {}",
                row.len(),
                first.len()
            )));
        }
        rows.push(row);
    }
    let ny = rows.len();
    let nx = rows.first().map_or(0, Vec::len);
    if nx == 0 {
        return Err(ErrorKind::ShapeMismatch { nx, ny, found: 0 }.into());
    }
    let mut values = Vec::with_capacity(nx * ny);
    for row in rows.iter().rev() {
        values.extend_from_slice(row);
    }
    Ok((nx, ny, values))
}
