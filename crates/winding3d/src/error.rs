//! Typed errors and warnings of `winding3d`.

use glam::DVec3;

/// An error from reading a surface file or building a soup. Messy geometry is never an
/// error (see [`Warning`]); only input that cannot be read or is not finite is.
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
    /// Occurs when a coordinate is NaN or infinite. `location` names the facet, line or
    /// vertex, e.g. `facet 12, vertex 2` or `line 30 (vertex 7)`.
    #[error("{location}: coordinate ({}, {}, {}) is not finite", value.x, value.y, value.z)]
    NonFinite {
        /// Where the coordinate is, in the words of the input format.
        location: String,
        /// The coordinate as read.
        value: DVec3,
    },
    /// Occurs when a text file (ASCII STL or OBJ) does not follow its grammar.
    #[error("line {line}: {message}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// What was expected and what was found.
        message: String,
    },
    /// Occurs when an OBJ face refers to a vertex that does not exist (yet).
    #[error(
        "line {line}: vertex index {index} is out of range ({vertices} vertices defined before this line)"
    )]
    IndexOutOfRange {
        /// 1-based line number of the face.
        line: usize,
        /// The index as written (1-based, or negative for relative indices).
        index: i64,
        /// Vertices defined before the face.
        vertices: usize,
    },
    /// Occurs when a binary STL's facet count disagrees with the file length.
    #[error(
        "binary STL declares {facets} facets ({expected} bytes) but the data has {found} bytes"
    )]
    LengthMismatch {
        /// Facets the header declares.
        facets: u64,
        /// Bytes those facets need (84 + 50 per facet).
        expected: u64,
        /// Bytes present.
        found: u64,
    },
    /// Occurs when data is too short to be a surface file of any supported kind.
    #[error("{0}")]
    Truncated(String),
    /// Occurs when the input declares or holds more triangles than the limit, checked before
    /// anything is allocated for them.
    #[error("{triangles} triangles exceed the limit of {limit}")]
    TooManyTriangles {
        /// Triangles declared or found.
        triangles: u64,
        /// The limit in force.
        limit: u64,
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

impl From<ErrorKind> for Error {
    fn from(kind: ErrorKind) -> Error {
        Error::new(kind)
    }
}

/// Something in the input that was repaired or is worth knowing, but is not an error.
/// Triangle indices are 0-based positions in the input list of triangles (for STL the
/// facet number, for OBJ the triangles after fan triangulation, in file order).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// Triangles of zero area (after welding) were dropped.
    DegenerateTriangles {
        /// Their input indices.
        triangles: Vec<usize>,
    },
    /// Triangles with the same three vertices in the same orientation: each pair counts
    /// twice, so the winding number there reaches 2.
    DuplicateTriangles {
        /// `(first, repeat)` input indices.
        pairs: Vec<(usize, usize)>,
    },
    /// Triangles with the same three vertices in opposite orientations: they cancel.
    OpposedTriangles {
        /// `(first, other)` input indices.
        pairs: Vec<(usize, usize)>,
    },
    /// Triangles whose orientation disagrees with the majority of their edge-connected
    /// component (a flipped patch).
    FlippedTriangles {
        /// Their input indices.
        triangles: Vec<usize>,
    },
    /// Edges shared by more than two triangles.
    NonManifoldEdges {
        /// How many.
        edges: usize,
    },
    /// Vertices closer than the weld tolerance were moved onto one point.
    Welded {
        /// How many vertices moved.
        vertices_moved: usize,
        /// The tolerance used (absolute, in input units).
        tolerance: f64,
    },
}

/// Lists at most this many indices in a warning's message.
const SHOWN: usize = 8;

fn list<T: std::fmt::Debug>(items: &[T]) -> String {
    let shown: Vec<String> = items.iter().take(SHOWN).map(|t| format!("{t:?}")).collect();
    let more = items.len().saturating_sub(SHOWN);
    if more > 0 {
        format!("{} and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Warning::DegenerateTriangles { triangles } => write!(
                f,
                "{} zero-area triangles dropped: {}",
                triangles.len(),
                list(triangles)
            ),
            Warning::DuplicateTriangles { pairs } => {
                write!(f, "{} duplicated triangles: {}", pairs.len(), list(pairs))
            }
            Warning::OpposedTriangles { pairs } => write!(
                f,
                "{} pairs of opposed (cancelling) triangles: {}",
                pairs.len(),
                list(pairs)
            ),
            Warning::FlippedTriangles { triangles } => write!(
                f,
                "{} triangles oriented against their neighbours: {}",
                triangles.len(),
                list(triangles)
            ),
            Warning::NonManifoldEdges { edges } => {
                write!(f, "{edges} edges shared by more than two triangles")
            }
            Warning::Welded {
                vertices_moved,
                tolerance,
            } => write!(f, "welded {vertices_moved} vertices within {tolerance:e}"),
        }
    }
}
