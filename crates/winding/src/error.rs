//! Typed errors and warnings of `winding`.

/// An error from building a soup: only non-finite input is an error; messy geometry is not.
#[derive(Debug, thiserror::Error)]
#[error("{kind}")]
pub struct Error {
    // Not `#[source]`: the message above already shows the kind, and an error chain
    // printer would show it twice.
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when a coordinate is NaN or infinite.
    #[error("polyline {polyline}, vertex {vertex}: coordinate ({x}, {y}) is not finite")]
    NonFinite {
        /// 0-based index of the polyline in the input.
        polyline: usize,
        /// 0-based index of the vertex in the polyline.
        vertex: usize,
        /// The x coordinate as given.
        x: f64,
        /// The y coordinate as given.
        y: f64,
    },
    /// Occurs when a weld tolerance is negative or not finite.
    #[error("weld tolerance {0} is not finite and non-negative")]
    BadTolerance(f64),
}

impl Error {
    pub(crate) fn new(kind: ErrorKind) -> Error {
        Error { kind }
    }

    /// What went wrong.
    pub fn kind(&self) -> &ErrorKind {
        &self.kind
    }
}

/// Something in the input that was repaired or is worth knowing, but is not an error.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A segment of zero length was dropped.
    ZeroLengthSegment {
        /// 0-based polyline index.
        polyline: usize,
        /// 0-based index of the segment in the polyline.
        segment: usize,
    },
    /// A polyline had fewer than two distinct vertices and contributes nothing.
    DegeneratePolyline {
        /// 0-based polyline index.
        polyline: usize,
    },
    /// Chain ends closer than the weld tolerance were moved onto one point.
    Welded {
        /// How many ends moved.
        ends_moved: usize,
        /// The tolerance used (absolute, in input units).
        tolerance: f64,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::ZeroLengthSegment { polyline, segment } => {
                write!(
                    f,
                    "polyline {polyline}, segment {segment}: zero length, dropped"
                )
            }
            Warning::DegeneratePolyline { polyline } => {
                write!(
                    f,
                    "polyline {polyline}: fewer than two distinct vertices, ignored"
                )
            }
            Warning::Welded {
                ends_moved,
                tolerance,
            } => write!(f, "welded {ends_moved} chain ends within {tolerance:e}"),
        }
    }
}
