//! Typed errors of `quadout`.

use std::path::PathBuf;

/// An error from extracting, checking or writing a mesh: what went wrong ([`ErrorKind`]) and,
/// where one is concerned, the file.
#[derive(Debug, thiserror::Error)]
#[error("{}{kind}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
pub struct Error {
    path: Option<PathBuf>,
    // Not `#[source]`: the message above already shows the kind, and an error chain
    // printer would show it twice.
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when a per-cell or per-node slice does not have one entry per grid cell or node.
    #[error("{what} needs {expected} values, found {found}")]
    LengthMismatch {
        /// What the slice holds (`"mask"`, `"cell field volume_fraction"`, ...).
        what: String,
        /// Values expected.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// Occurs when a format cannot hold a mesh without nodes or elements (Exodus II).
    #[error("{format} cannot hold an empty mesh")]
    EmptyMesh {
        /// The format.
        format: &'static str,
    },
    /// Occurs when a grid has more nodes than 32-bit node ids can number.
    #[error("grid of {nodes} nodes exceeds the limit of {limit} nodes")]
    TooLarge {
        /// Grid nodes.
        nodes: u128,
        /// The limit.
        limit: u128,
    },
    /// Occurs when a field or set name is empty, longer than 32 bytes, or has characters
    /// other than ASCII letters, digits and `_` (what every format accepts).
    #[error("name {name:?} is not 1 to 32 ASCII letters, digits or '_'")]
    BadName {
        /// The offending name.
        name: String,
    },
    /// Occurs when two fields of the same kind share a name.
    #[error("a field named {name:?} already exists")]
    DuplicateName {
        /// The repeated name.
        name: String,
    },
    /// Occurs when an integer field value does not fit the format's integer type.
    #[error("value {value} of field {field:?} does not fit in {format}'s 32-bit integers")]
    ValueOutOfRange {
        /// The field.
        field: String,
        /// The value.
        value: i64,
        /// The format.
        format: &'static str,
    },
    /// Occurs when a file or section would exceed a limit of the format (netCDF-3 sizes).
    #[error("{0}")]
    FormatLimit(String),
    /// Occurs when an output path holds something that must not be written over (a
    /// directory, a block device, a socket).
    #[error("{reason}")]
    Refused {
        /// What is there.
        reason: String,
    },
    /// Occurs when the parts given to [`QuadMesh::from_parts`](crate::QuadMesh::from_parts)
    /// break one of its invariants (an id out of range, a clockwise quad, an open loop, ...).
    #[error("invalid mesh parts: {0}")]
    InvalidParts(String),
    /// Occurs when a voxel grid's origin, cell size or counts are not valid (see
    /// [`VoxelGrid::new`](crate::VoxelGrid::new)).
    #[error("invalid voxel grid: {0}")]
    InvalidGrid(String),
    /// Occurs when a format cannot hold what is asked of it (volume elements in OBJ).
    #[error("{format} cannot hold {what}")]
    Unsupported {
        /// The format.
        format: &'static str,
        /// What it cannot hold.
        what: &'static str,
    },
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

pub(crate) fn check_len(
    what: impl Into<String>,
    expected: usize,
    found: usize,
) -> Result<(), Error> {
    if expected != found {
        return Err(Error::new(ErrorKind::LengthMismatch {
            what: what.into(),
            expected,
            found,
        }));
    }
    Ok(())
}

pub(crate) fn check_name(name: &str) -> Result<(), Error> {
    let ok = !name.is_empty()
        && name.len() <= 32
        && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_');
    if ok {
        Ok(())
    } else {
        Err(Error::new(ErrorKind::BadName {
            name: name.to_string(),
        }))
    }
}
