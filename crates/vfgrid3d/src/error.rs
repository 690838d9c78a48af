//! Typed errors of `vfgrid3d`.

use std::path::PathBuf;

use glam::DVec3;
use winding3d::BBox3;

/// An error from building a grid, computing fractions or reading and writing 3D `.npy`
/// grids: what went wrong ([`ErrorKind`]) and, where one is concerned, the file.
#[derive(Debug, thiserror::Error)]
#[error("{}{kind}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
pub struct Error {
    path: Option<PathBuf>,
    // Not `#[source]`: the message above already shows the kind.
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when a grid would have no cells.
    #[error("grid of {nx} x {ny} x {nz} cells has no cells")]
    EmptyGrid {
        /// Requested cells along x.
        nx: usize,
        /// Requested cells along y.
        ny: usize,
        /// Requested cells along z.
        nz: usize,
    },
    /// Occurs when a bounding box is not finite or has no volume.
    #[error("bounding box [{}, {}, {}, {}, {}, {}] is not finite or has no volume", bbox.min.x, bbox.min.y, bbox.min.z, bbox.max.x, bbox.max.y, bbox.max.z)]
    BadBox {
        /// The offending box.
        bbox: BBox3,
    },
    /// Occurs when a cell size is not finite and positive.
    #[error("cell size {} x {} x {} is not finite and positive", cell.x, cell.y, cell.z)]
    BadCellSize {
        /// The offending cell size.
        cell: DVec3,
    },
    /// Occurs when a grid would exceed a cell limit.
    #[error("grid of {cells} cells exceeds the limit of {limit} cells")]
    TooManyCells {
        /// Cells requested.
        cells: u128,
        /// The limit.
        limit: u128,
    },
    /// Occurs when a sampled method asks for zero samples per axis.
    #[error("sampled fractions need at least 1 sample per axis")]
    NoSamples,
    /// Occurs when the number of values does not match the grid.
    #[error("grid needs {expected} values, found {found}")]
    ShapeMismatch {
        /// Values expected.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// Occurs when a `.npy` file or its sidecar is malformed.
    #[error("{0}")]
    Format(String),
    /// Occurs on an I/O failure.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl Error {
    /// An error of the given kind, with no file attached.
    pub fn new(kind: ErrorKind) -> Error {
        Error { path: None, kind }
    }

    /// The same error, naming the file it concerns.
    pub fn with_path(mut self, path: impl Into<PathBuf>) -> Error {
        self.path = Some(path.into());
        self
    }

    /// The file the error concerns, if any.
    pub fn path(&self) -> Option<&std::path::Path> {
        self.path.as_deref()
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

impl From<vfgrid::Error> for Error {
    fn from(err: vfgrid::Error) -> Error {
        Error::new(ErrorKind::Format(err.to_string()))
    }
}
