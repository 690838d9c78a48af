//! Output files that never leave a half-written file over a good one: the one place
//! `quadout` touches the filesystem.
//!
//! # What happens at the output path
//! - **Nothing there, or a regular file:** the bytes go to a temporary file in the same
//!   directory (`.NAME.PID.XXXXXX.tmp`), which is flushed, synced and renamed over the path
//!   only when everything was written ([`Finished::commit`]). A failure removes the temporary
//!   file and leaves an existing file as it was.
//! - **A symbolic link:** it is followed, and the file it points to is replaced as above;
//!   the link itself stays.
//! - **A character device or a FIFO** (`/dev/null`, `/dev/stdout`, a named pipe): written
//!   through, directly, without a temporary file: replacing it would destroy it.
//! - **A directory, a block device or a socket:** refused with an error naming the path.
//! - **`-`:** standard output, written through.
//!
//! Temporary files of this naming pattern left by a process that no longer runs (after a
//! `kill -9`) are removed when the next output is staged in the same directory (Linux, where
//! `/proc` tells which processes run; elsewhere they stay).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, ErrorKind};

/// Writes `path` through `write`, atomically (see the [module docs](self) for what happens
/// with devices, FIFOs and links): a temporary file in the same directory is renamed over
/// `path` only when `write` succeeds, so a failure never leaves a truncated file over a good
/// one.
///
/// Errors carry `path`.
///
/// ```no_run
/// # fn main() -> Result<(), quadout::Error> {
/// quadout::write_atomically("out.txt", |w| {
///     use std::io::Write;
///     w.write_all(b"hello\n")?;
///     Ok(())
/// })?;
/// # Ok(()) }
/// ```
pub fn write_atomically<T>(
    path: impl AsRef<Path>,
    write: impl FnOnce(&mut dyn Write) -> Result<T, Error>,
) -> Result<T, Error> {
    let path = path.as_ref();
    let mut staged = Staged::create(path)?;
    let value = write(staged.writer()).map_err(|e| e.with_path(path))?;
    staged.finish()?.commit()?;
    Ok(value)
}

/// Where the bytes of a [`Staged`] output go.
#[derive(Debug)]
enum Sink {
    /// A temporary file, renamed over `target` on commit.
    Temp {
        writer: BufWriter<File>,
        tmp: tempfile::TempPath,
        target: PathBuf,
    },
    /// A device or FIFO, written directly.
    Through(BufWriter<File>),
    /// Standard output.
    Stdout(BufWriter<std::io::Stdout>),
}

/// One output being written: [`Staged::create`], write into [`Staged::writer`], then
/// [`Staged::finish`] (flush and sync) and [`Finished::commit`] (rename). Dropping it at any
/// point before the commit removes the temporary file.
///
/// Several outputs of one command land together when they are all finished before any is
/// committed: a failure while writing any of them then leaves every old file as it was.
#[derive(Debug)]
pub struct Staged {
    path: PathBuf,
    sink: Sink,
}

/// What the output path holds, for deciding how to write it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Destination {
    /// A new or regular file: written through a temporary file and renamed.
    File,
    /// A character device or FIFO: written through.
    Device,
    /// Standard output (`-`).
    Stdout,
}

impl Destination {
    /// Classifies `path` (following symbolic links); errors for a directory, a block device
    /// or a socket.
    pub fn of(path: &Path) -> Result<Destination, Error> {
        if path.as_os_str() == "-" {
            return Ok(Destination::Stdout);
        }
        let meta = match std::fs::metadata(path) {
            Ok(meta) => meta,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Destination::File),
            Err(e) => return Err(Error::from(e).with_path(path)),
        };
        let ft = meta.file_type();
        if ft.is_file() {
            return Ok(Destination::File);
        }
        if ft.is_dir() {
            return Err(refuse(path, "is a directory"));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            if ft.is_char_device() || ft.is_fifo() {
                return Ok(Destination::Device);
            }
            if ft.is_block_device() {
                return Err(refuse(path, "is a block device"));
            }
            if ft.is_socket() {
                return Err(refuse(path, "is a socket"));
            }
        }
        Err(refuse(path, "is not a regular file, a device or a FIFO"))
    }
}

fn refuse(path: &Path, what: &str) -> Error {
    Error::new(ErrorKind::Refused {
        reason: format!("{what}; not writing there"),
    })
    .with_path(path)
}

impl Staged {
    /// Starts writing `path` (see the [module docs](self)).
    pub fn create(path: impl AsRef<Path>) -> Result<Staged, Error> {
        let path = path.as_ref();
        let in_path = |e: std::io::Error| Error::from(e).with_path(path);
        let sink = match Destination::of(path)? {
            Destination::Stdout => {
                Sink::Stdout(BufWriter::with_capacity(1 << 16, std::io::stdout()))
            }
            Destination::Device => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(in_path)?;
                Sink::Through(BufWriter::with_capacity(1 << 16, file))
            }
            Destination::File => {
                // A link is followed: the file it names is replaced, the link stays.
                let target = match std::fs::symlink_metadata(path) {
                    Ok(m) if m.file_type().is_symlink() => {
                        std::fs::canonicalize(path).map_err(in_path)?
                    }
                    _ => path.to_path_buf(),
                };
                let dir = match target.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                    _ => PathBuf::from("."),
                };
                let name = target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "out".into());
                remove_stale_temporaries(&dir, &name);
                let prefix = format!(".{name}.{}.", std::process::id());
                let mut builder = tempfile::Builder::new();
                builder.prefix(&prefix).suffix(".tmp");
                // tempfile creates 0600 files; an output is an ordinary file.
                #[cfg(unix)]
                {
                    use std::os::unix::fs::PermissionsExt;
                    builder.permissions(std::fs::Permissions::from_mode(0o644));
                }
                let (file, tmp) = builder.tempfile_in(&dir).map_err(in_path)?.into_parts();
                Sink::Temp {
                    writer: BufWriter::with_capacity(1 << 20, file),
                    tmp,
                    target,
                }
            }
        };
        Ok(Staged {
            path: path.to_path_buf(),
            sink,
        })
    }

    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// True when the output is written through (a device, a FIFO or standard output), so it
    /// cannot be held back until other outputs succeed.
    pub fn is_direct(&self) -> bool {
        !matches!(self.sink, Sink::Temp { .. })
    }

    /// Where to write the bytes (buffered).
    pub fn writer(&mut self) -> &mut dyn Write {
        match &mut self.sink {
            Sink::Temp { writer, .. } => writer,
            Sink::Through(w) => w,
            Sink::Stdout(w) => w,
        }
    }

    /// Flushes (and for a temporary file, syncs) everything written; the output is then
    /// complete but not yet in place.
    pub fn finish(self) -> Result<Finished, Error> {
        let path = self.path;
        let in_path = |e: std::io::Error| Error::from(e).with_path(&path);
        let rename = match self.sink {
            Sink::Temp {
                writer,
                tmp,
                target,
            } => {
                let file = writer.into_inner().map_err(|e| in_path(e.into_error()))?;
                file.sync_all().map_err(in_path)?;
                Some((tmp, target))
            }
            Sink::Through(mut w) => {
                w.flush().map_err(in_path)?;
                None
            }
            Sink::Stdout(mut w) => {
                w.flush().map_err(in_path)?;
                None
            }
        };
        Ok(Finished { path, rename })
    }
}

/// A complete output waiting to be put in place by [`Finished::commit`]; dropping it removes
/// the temporary file.
#[derive(Debug)]
pub struct Finished {
    path: PathBuf,
    rename: Option<(tempfile::TempPath, PathBuf)>,
}

impl Finished {
    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The directory whose entry the commit replaces (`None` when written through).
    pub fn directory(&self) -> Option<PathBuf> {
        let (_, target) = self.rename.as_ref()?;
        Some(match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        })
    }

    /// Renames the temporary file over the target (nothing to do when written through).
    pub fn commit(self) -> Result<(), Error> {
        if let Some((tmp, target)) = self.rename {
            tmp.persist(&target)
                .map_err(|e| Error::from(e.error).with_path(&self.path))?;
        }
        Ok(())
    }
}

/// Removes `.NAME.PID.XXXXXX.tmp` files in `dir` whose process is gone. Best effort: a file
/// that cannot be removed stays, and nothing is removed where `/proc` does not exist.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .filter(|r| r.ends_with(".tmp"))
        else {
            continue;
        };
        let Some(pid) = rest.split('.').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
