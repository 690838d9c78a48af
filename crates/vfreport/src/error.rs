//! Typed errors of `vfreport`.

/// An error from building, writing or reading back a report: what went wrong
/// ([`ErrorKind`]).
///
/// The message is the kind's own (which includes any underlying error's text; nothing is
/// also exposed as `source()`, so a chain prints each cause once).
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error {
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when a volume fraction is NaN.
    #[error("volume fraction of cell ({i}, {j}) is NaN")]
    NotANumber {
        /// Column of the cell.
        i: usize,
        /// Row of the cell.
        j: usize,
    },
    /// Occurs when the diagram is not the diagram of these fractions clamped to `[0, 1]`:
    /// a feature's birth or death differs from the clamped fraction of its birth or death
    /// cell, or names a cell outside the grid.
    #[error(
        "the diagram does not belong to these fractions clamped to [0, 1]: feature {feature} \
         (H{dim}) has {what} {found} but its cell ({i}, {j}) has clamped fraction {expected} \
         (compute the diagram with dualcomplex::persistence)"
    )]
    DiagramMismatch {
        /// Index of the feature in [`dualcomplex::VfDiagram::intervals`].
        feature: usize,
        /// Its dimension.
        dim: u8,
        /// `"birth"` or `"death"`.
        what: &'static str,
        /// The value in the diagram.
        found: f64,
        /// The clamped fraction of the cell (NaN when the cell is outside the grid).
        expected: f64,
        /// Column of the cell.
        i: usize,
        /// Row of the cell.
        j: usize,
    },
    /// Occurs when a volume fraction of a 3D grid is NaN.
    #[error("volume fraction of voxel {voxel:?} is NaN")]
    NotANumber3 {
        /// The voxel `[i, j, k]`.
        voxel: [usize; 3],
    },
    /// Occurs when a 3D diagram is not the diagram of these fractions clamped to `[0, 1]`:
    /// a feature's birth or death differs from the clamped fraction of its voxel, or names
    /// a voxel outside the grid.
    #[error(
        "the diagram does not belong to these fractions clamped to [0, 1]: feature {feature} \
         (H{dim}) has {what} {found} but its voxel {voxel:?} has clamped fraction {expected} \
         (compute the diagram with dualcomplex::persistence3)"
    )]
    DiagramMismatch3 {
        /// Index of the feature in [`dualcomplex::VfDiagram3::intervals`].
        feature: usize,
        /// Its dimension.
        dim: u8,
        /// `"birth"` or `"death"`.
        what: &'static str,
        /// The value in the diagram.
        found: f64,
        /// The clamped fraction of the voxel (NaN when it is outside the grid).
        expected: f64,
        /// The voxel `[i, j, k]`.
        voxel: [usize; 3],
    },
    /// Occurs when a 3D diagram was computed on a grid of another shape.
    #[error("the diagram is of a {diagram:?} grid but the fractions are {fractions:?}")]
    ShapeMismatch {
        /// `[nx, ny, nz]` of the diagram.
        diagram: [usize; 3],
        /// `[nx, ny, nz]` of the fractions.
        fractions: [usize; 3],
    },
    /// Occurs when a 3D grid has more voxels than a report embeds
    /// ([`crate::volume::Report3Options::max_voxels`]).
    #[error(
        "a {}x{}x{} grid has {voxels} voxels, above the {limit} a 3D report embeds (every voxel \
         is embedded, up to 256x256x256 by default); use fewer cells",
        shape[0], shape[1], shape[2]
    )]
    TooManyVoxels {
        /// `[nx, ny, nz]`.
        shape: [usize; 3],
        /// `nx * ny * nz`.
        voxels: usize,
        /// The limit.
        limit: usize,
    },
    /// Occurs when an option is out of its range.
    #[error("option {name}: {message}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// What is wrong.
        message: String,
    },
    /// Occurs when a report read back by [`crate::Embedded::from_html`] lacks a part or a
    /// part does not decode.
    #[error("not a vfreport report: {0}")]
    Malformed(String),
    /// Occurs when `dualcomplex` rejects the fractions.
    #[error("{0}")]
    Diagram(dualcomplex::Error),
    /// Occurs when writing the report fails.
    #[error("writing the report: {0}")]
    Io(std::io::Error),
}

impl Error {
    /// An error of the given kind.
    pub fn new(kind: ErrorKind) -> Error {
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

impl From<std::io::Error> for Error {
    fn from(err: std::io::Error) -> Error {
        Error::new(ErrorKind::Io(err))
    }
}

impl From<dualcomplex::Error> for Error {
    fn from(err: dualcomplex::Error) -> Error {
        Error::new(ErrorKind::Diagram(err))
    }
}
