//! Typed errors of `meshfit`.

/// An error from fitting a mesh: what went wrong ([`ErrorKind`]). Its message is the kind's;
/// nested errors are printed in the message, not exposed again as `source()`.
#[derive(Debug, thiserror::Error)]
#[error(transparent)]
pub struct Error {
    kind: ErrorKind,
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// Occurs when an option is out of its range (a quality target outside `(−1, 1]`, a
    /// feature angle that is not a finite number of degrees, ...).
    #[error("option {name} = {value}: {reason}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Occurs when even the fully relaxed mesh (the pillowed staircase, refined or not) fails a guarantee;
    /// it never should, and no mesh is returned rather than a broken one.
    #[error("no valid fitted mesh: {0}")]
    GuaranteeFailed(String),
    /// From `quadout` (building the mesh, carrying fields over).
    #[error("mesh: {0}")]
    Mesh(quadout::Error),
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

impl From<quadout::Error> for Error {
    fn from(err: quadout::Error) -> Error {
        Error::new(ErrorKind::Mesh(err))
    }
}
