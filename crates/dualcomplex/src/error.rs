//! Typed errors of `dualcomplex`.

/// An error from ordering fractions, building a complex or reading a fixture grid: what went
/// wrong ([`ErrorKind`]) and, when it came from text, the line.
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
    /// Occurs when a volume fraction is NaN (infinite fractions are ordered like any other).
    #[error("volume fraction of cell {cell} is NaN")]
    NotANumber {
        /// Linear index of the cell.
        cell: usize,
    },
    /// Occurs when the number of fractions is not `nx * ny`, or a grid has no cells.
    #[error("grid of {nx} x {ny} cells needs {} fractions, found {found}", nx * ny)]
    ShapeMismatch {
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
        /// Fractions given.
        found: usize,
    },
    /// Occurs when a complex would exceed `u32` indices.
    #[error("the complex would have {len} cells, more than the limit of {limit}")]
    TooLarge {
        /// Cells it would have.
        len: usize,
        /// The limit.
        limit: usize,
    },
    /// Occurs when a cell is outside the grid.
    #[error("cell ({i}, {j}) is outside a grid of {nx} x {ny} cells")]
    CellOutOfRange {
        /// Column of the cell.
        i: usize,
        /// Row of the cell.
        j: usize,
        /// Columns.
        nx: usize,
        /// Rows.
        ny: usize,
    },
    /// Occurs when the number of fractions is not `nx * ny * nz`, or an array has no voxels.
    #[error("array of {nx} x {ny} x {nz} voxels needs {} fractions, found {found}", nx.saturating_mul(*ny).saturating_mul(*nz))]
    ShapeMismatch3 {
        /// Voxels along x.
        nx: usize,
        /// Voxels along y.
        ny: usize,
        /// Voxels along z.
        nz: usize,
        /// Fractions given.
        found: usize,
    },
    /// Occurs when a voxel is outside the array.
    #[error("voxel ({i}, {j}, {k}) is outside an array of {nx} x {ny} x {nz} voxels")]
    VoxelOutOfRange {
        /// Index along x.
        i: usize,
        /// Index along y.
        j: usize,
        /// Index along z.
        k: usize,
        /// Voxels along x.
        nx: usize,
        /// Voxels along y.
        ny: usize,
        /// Voxels along z.
        nz: usize,
    },
    /// Occurs when a text grid cannot be read.
    #[error("{0}")]
    Parse(String),
    /// Occurs when `phom` rejects its input.
    #[error(transparent)]
    Phom(#[from] phom::Error),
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

impl From<phom::Error> for Error {
    fn from(err: phom::Error) -> Error {
        Error::new(ErrorKind::Phom(err))
    }
}
