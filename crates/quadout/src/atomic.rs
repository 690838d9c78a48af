//! Atomic file writes: the one place `quadout` touches the filesystem.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::Error;

/// Writes `path` through `write`, atomically: the bytes go to a temporary file in the same
/// directory, which is flushed, synced and renamed over `path` only when `write` succeeds.
/// On any failure the temporary file is removed and an existing file at `path` is left as
/// it was, so a failure never leaves a truncated file over a good one.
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
    write: impl FnOnce(&mut BufWriter<File>) -> Result<T, Error>,
) -> Result<T, Error> {
    let path = path.as_ref();
    let inner = || -> Result<T, Error> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let prefix = format!(".{}.", name.as_deref().unwrap_or("out"));
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        // tempfile creates 0600 files; a mesh is an ordinary output file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let tmp = builder.tempfile_in(dir)?;
        let (file, tmp_path) = tmp.into_parts();
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let value = write(&mut w)?;
        w.flush()?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        tmp_path.persist(path).map_err(|e| e.error)?;
        Ok(value)
    };
    inner().map_err(|e| e.with_path(path))
}
