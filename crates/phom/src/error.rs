//! Typed errors of `phom`.

/// An error from validating a filtered complex or a grid: what went wrong ([`ErrorKind`]) and,
/// when it came from text, the line.
#[derive(Debug, thiserror::Error)]
#[error("{}{kind}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
pub struct Error {
    line: Option<usize>,
    // Not `#[source]`: the message above already shows the kind, and an error chain
    // printer would show it twice.
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when a column lists a face whose index is not smaller than its own.
    #[error("column {column} lists face {face}, which does not come before it")]
    FaceNotBefore {
        /// The column.
        column: usize,
        /// The offending face index.
        face: u32,
    },
    /// Occurs when the faces of a column are not strictly increasing.
    #[error("faces of column {column} are not strictly increasing")]
    UnsortedFaces {
        /// The column.
        column: usize,
    },
    /// Occurs when a face does not have dimension one less than its column.
    #[error("column {column} of dimension {dim} lists face {face} of dimension {face_dim}")]
    FaceDimension {
        /// The column.
        column: usize,
        /// Its dimension.
        dim: u8,
        /// The face.
        face: u32,
        /// The face's dimension.
        face_dim: u8,
    },
    /// Occurs when a column of dimension 0 lists faces.
    #[error("column {column} has dimension 0 but lists faces")]
    VertexWithFaces {
        /// The column.
        column: usize,
    },
    /// Occurs when filtration values decrease from one column to the next.
    #[error("filtration value {value} of column {column} is below {previous}, the previous one")]
    NonMonotone {
        /// The column.
        column: usize,
        /// The value of the column before it.
        previous: f64,
        /// Its value.
        value: f64,
    },
    /// Occurs when a filtration value or a cell value is NaN.
    #[error("value of {what} {index} is NaN")]
    NotANumber {
        /// `"column"` or `"cell"`.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// Occurs when array lengths disagree (offsets, dimensions, values, cells).
    #[error("{what}: expected {expected}, found {found}")]
    ShapeMismatch {
        /// Which array.
        what: &'static str,
        /// Length expected.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// Occurs when a complex or grid has more elements than `u32` indices can address.
    #[error("{len} elements exceed the limit of {limit}")]
    TooLarge {
        /// Elements requested.
        len: usize,
        /// The limit.
        limit: usize,
    },
    /// Occurs when a grid has no cells.
    #[error("grid of {nx} x {ny} cells has no cells")]
    EmptyGrid {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Occurs when a tile side is zero.
    #[error("tile of {nx} x {ny} cells has no cells")]
    EmptyTile {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Occurs when a 3D array has no voxels.
    #[error("array of {nx} x {ny} x {nz} voxels has no voxels")]
    EmptyVolume {
        /// Voxels along x.
        nx: usize,
        /// Voxels along y.
        ny: usize,
        /// Voxels along z.
        nz: usize,
    },
    /// Occurs when a cell index is outside the grid.
    #[error("cell {cell} is outside a grid of {len} cells")]
    CellOutOfRange {
        /// The cell.
        cell: usize,
        /// Cells in the grid.
        len: usize,
    },
    /// Occurs when a line of a PHAT ASCII matrix cannot be read.
    #[error("{0}")]
    Parse(String),
}

impl Error {
    /// An error of the given kind, with no line attached.
    pub fn new(kind: ErrorKind) -> Error {
        Error { line: None, kind }
    }

    /// The same error, naming the (1-based) line of text it concerns.
    pub fn with_line(mut self, line: usize) -> Error {
        self.line = Some(line);
        self
    }

    /// The line of text the error concerns, if any.
    pub fn line(&self) -> Option<usize> {
        self.line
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
