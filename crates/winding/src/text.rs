//! The plain-text segment-soup format: one polyline per line.
//!
//! Each line holds `x0 y0 x1 y1 …` separated by whitespace; a closed ring repeats its first
//! point at the end. Blank lines and lines starting with `#` are skipped. Values must be
//! finite numbers and come in pairs.

use glam::DVec2;

/// Why a line of text is not a polyline.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct ParseError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong, e.g. `value 3 ("1e400") is not finite`.
    pub message: String,
}

/// Parses the text format into polylines (see the module docs).
///
/// ```
/// let lines = winding::text::parse_polylines("0 0 1 0 1 1 0 0\n# a comment\n2 2 3 3\n")?;
/// assert_eq!(lines.len(), 2);
/// assert_eq!(lines[1][1], glam::DVec2::new(3.0, 3.0));
/// # Ok::<(), winding::text::ParseError>(())
/// ```
pub fn parse_polylines(text: &str) -> Result<Vec<Vec<DVec2>>, ParseError> {
    let mut polylines = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let error = |message: String| ParseError {
            line: number + 1,
            message,
        };
        let mut values = Vec::new();
        for (k, token) in line.split_whitespace().enumerate() {
            let v: f64 = token
                .parse()
                .map_err(|_| error(format!("value {} ({token:?}) is not a number", k + 1)))?;
            if !v.is_finite() {
                return Err(error(format!("value {} ({token}) is not finite", k + 1)));
            }
            values.push(v);
        }
        if values.len() % 2 == 1 {
            return Err(error(format!(
                "{} values: coordinates come in x y pairs",
                values.len()
            )));
        }
        polylines.push(
            values
                .chunks_exact(2)
                .map(|c| DVec2::new(c[0], c[1]))
                .collect(),
        );
    }
    Ok(polylines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_line_and_value() {
        let err = parse_polylines("0 0 1 1\n\n0 0 nan 1\n").unwrap_err();
        assert_eq!(err.to_string(), "line 3: value 3 (nan) is not finite");
        let err = parse_polylines("0 0 x 1\n").unwrap_err();
        assert_eq!(err.to_string(), "line 1: value 3 (\"x\") is not a number");
        let err = parse_polylines("0 0 1\n").unwrap_err();
        assert_eq!(err.line, 1);
    }
}
