//! A command's output files, which land together or not at all.
//!
//! Every output is written to a temporary file beside it ([`quadout::Staged`]); only when all
//! of a command's outputs are complete does [`Outputs::commit`] rename them into place, one
//! directory lock held across the renames so that two runs writing the same paths never
//! interleave (one run's `.npy` with the other's sidecar). A failure anywhere before the
//! commit leaves every old file as it was and removes the temporary files.
//!
//! Devices, FIFOs and `-` (standard output) are written through at once: they cannot be
//! held back, and replacing them would destroy them. The inputs of a command are never
//! written: [`Outputs::protect`] names them.

use std::io::Write;
use std::path::{Path, PathBuf};

use quadout::atomic::{Destination, Finished, Staged};

use crate::Error;

/// Identity of a file (following links): device and inode on Unix, else its canonical path.
#[cfg(unix)]
fn file_id(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.dev(), meta.ino()))
}

/// Identity of a file (following links): device and inode on Unix, else its canonical path.
#[cfg(not(unix))]
fn file_id(path: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(path).ok()
}

#[cfg(unix)]
type FileId = (u64, u64);
#[cfg(not(unix))]
type FileId = PathBuf;

/// The outputs of one command, staged until [`Outputs::commit`].
#[derive(Debug, Default)]
pub struct Outputs {
    protected: Vec<(PathBuf, FileId)>,
    finished: Vec<Finished>,
    targets: Vec<PathBuf>,
}

impl Outputs {
    /// No outputs yet.
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// Never writes `path` (an input of the command), nor any path naming the same file.
    pub fn protect(&mut self, path: &Path) {
        if let Some(id) = file_id(path) {
            self.protected.push((path.to_path_buf(), id));
        }
    }

    /// Where `path` would be written (see [`quadout::atomic`]).
    pub fn destination(path: &Path) -> Result<Destination, Error> {
        Ok(Destination::of(path)?)
    }

    /// Writes one output through `write`, staged (or through, for a device or `-`).
    pub fn write(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut dyn Write) -> Result<(), Error>,
    ) -> Result<(), Error> {
        if path.as_os_str() != "-" {
            if let Some(id) = file_id(path)
                && let Some((input, _)) = self.protected.iter().find(|(_, p)| *p == id)
            {
                return Err(Error::Request(format!(
                    "{}: refusing to write over the input file {}",
                    path.display(),
                    input.display()
                )));
            }
            if self.targets.iter().any(|t| t == path) {
                return Err(Error::Request(format!(
                    "{}: named for two outputs of one command",
                    path.display()
                )));
            }
        }
        let mut staged = Staged::create(path)?;
        write(staged.writer()).map_err(|e| Error::Writing {
            path: path.to_path_buf(),
            err: Box::new(e),
        })?;
        self.finished.push(staged.finish()?);
        self.targets.push(path.to_path_buf());
        Ok(())
    }

    /// Writes volume fractions as `.npy` at `path` and, when `path` is a file, the sidecar
    /// `PATH.json` beside it (a device or `-` gets the array only). Returns whether the
    /// sidecar was written.
    pub fn write_fractions(
        &mut self,
        path: &Path,
        fractions: &vfgrid::VolumeFractions,
    ) -> Result<bool, Error> {
        self.write_with_sidecar(
            path,
            |w| Ok(vfgrid::npy::write_npy(w, fractions)?),
            &vfgrid::npy::sidecar_json(fractions),
        )
    }

    /// [`Outputs::write_fractions`] for 3D volume fractions.
    pub fn write_fractions3(
        &mut self,
        path: &Path,
        fractions: &vfgrid3d::VolumeFractions3,
    ) -> Result<bool, Error> {
        self.write_with_sidecar(
            path,
            |w| Ok(vfgrid3d::npy::write_npy(w, fractions)?),
            &vfgrid3d::npy::sidecar_json(fractions),
        )
    }

    /// Writes an array at `path` and, when `path` is a file, `sidecar` at `PATH.json`.
    fn write_with_sidecar(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut dyn Write) -> Result<(), Error>,
        sidecar: &str,
    ) -> Result<bool, Error> {
        self.write(path, write)?;
        if Outputs::destination(path)? != Destination::File {
            return Ok(false);
        }
        let sidecar_path = PathBuf::from(format!("{}.json", path.display()));
        self.write(&sidecar_path, |w| Ok(w.write_all(sidecar.as_bytes())?))?;
        Ok(true)
    }

    /// Puts every staged output in place, under exclusive locks on their directories (taken
    /// in a fixed order, so concurrent commits cannot deadlock). Returns the paths written.
    pub fn commit(self) -> Result<Vec<PathBuf>, Error> {
        let mut dirs: Vec<PathBuf> = self
            .finished
            .iter()
            .filter_map(Finished::directory)
            .collect();
        dirs.sort();
        dirs.dedup();
        let mut locks = Vec::with_capacity(dirs.len());
        for dir in &dirs {
            // A directory that cannot be opened for locking still gets its renames: the lock
            // only orders concurrent runs.
            if let Ok(handle) = std::fs::File::open(dir)
                && handle.lock().is_ok()
            {
                locks.push(handle);
            }
        }
        for f in self.finished {
            f.commit()?;
        }
        drop(locks);
        Ok(self.targets)
    }
}
