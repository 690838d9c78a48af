//! The plain-text segment-soup format: one polyline per line.
//!
//! Each line holds `x0 y0 x1 y1 …` separated by whitespace; a closed ring repeats its first
//! point at the end. Blank lines and lines starting with `#` are skipped. Values must be
//! finite numbers and come in pairs. Lines end with `\n`, `\r\n` or a lone `\r` (old Mac
//! files, which would otherwise join every ring into one); a leading UTF-8 byte-order mark
//! is skipped.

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
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut polylines = Vec::new();
    // `\r\n` splits into a line and an empty one: blank, skipped, but it would shift the
    // numbering, so `\r\n` is read as one break and a lone `\r` as another.
    let lines = text.split('\n').flat_map(|l| {
        let l = l.strip_suffix('\r').unwrap_or(l);
        l.split('\r')
    });
    for (number, line) in lines.enumerate() {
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
            let v: f64 = token.parse().map_err(|_| {
                error(format!(
                    "value {} ({:?}) is not a number",
                    k + 1,
                    clip(token)
                ))
            })?;
            if !v.is_finite() {
                return Err(error(format!(
                    "value {} ({}) is not finite",
                    k + 1,
                    clip(token)
                )));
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

/// At most 40 characters of a token, so that an error never echoes megabytes of input.
fn clip(token: &str) -> String {
    match token.char_indices().nth(40) {
        Some((k, _)) => format!("{}… ({} bytes)", &token[..k], token.len()),
        None => token.to_string(),
    }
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

    #[test]
    fn every_line_ending_separates_rings() {
        let rings = "0 0 1 0 1 1 0 0";
        for sep in ["\n", "\r\n", "\r"] {
            let text = format!("{rings}{sep}{rings}{sep}{sep}# note{sep}{rings}{sep}");
            assert_eq!(parse_polylines(&text).unwrap().len(), 3, "{sep:?}");
            let bad = format!("{rings}{sep}{sep}0 0 x 1{sep}");
            assert_eq!(parse_polylines(&bad).unwrap_err().line, 3, "{sep:?}");
        }
    }

    #[test]
    fn a_byte_order_mark_is_skipped() {
        assert_eq!(
            parse_polylines("\u{feff}0 0 1 0 1 1 0 0\n").unwrap().len(),
            1
        );
    }

    #[test]
    fn a_huge_token_is_not_echoed_whole() {
        let token = "9".repeat(1_000_000) + "x";
        let err = parse_polylines(&format!("0 0 {token} 1\n")).unwrap_err();
        assert!(err.message.len() < 200, "{}", err.message.len());
        assert!(err.message.contains("1000001 bytes"), "{}", err.message);
    }
}
