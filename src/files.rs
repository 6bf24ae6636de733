//! Files in and out, safely, at the bottom of the house.
//!
//! Every file the program reads (arena, demonstration, configuration, results) goes
//! through [`read_text_limited`] (or [`regular_file`] first), so a huge file, a directory,
//! a FIFO or a device gets a message, never a hang, an allocation of its whole size or a
//! panic.
//!
//! Every file it writes goes through [`write_atomic`]: to a temporary file created
//! exclusively (`O_EXCL`, the tempfile crate) beside it and renamed into place, so an
//! interrupted write never leaves a half-written file under its final name and no planted
//! name is written through. An existing target that is not a regular file (a device such
//! as `/dev/null`, a FIFO, a socket, `/proc/self/fd/1`) is written in place, never renamed
//! over; a symbolic link is followed and its target replaced; a directory where a file is
//! expected is an error, checked before any work ([`check_file_target`]).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, InputError, io_error};

/// The prefix and suffix of sfsl's temporary files.
pub const TMP_PREFIX: &str = ".sfsl-";
/// The suffix of sfsl's temporary files.
pub const TMP_SUFFIX: &str = ".tmp";

/// The largest input file read (arenas, configurations); demonstration files have
/// their own, larger limit.
pub const MAX_TEXT_BYTES: u64 = 1 << 20;

/// Reads a UTF-8 text file of at most [`MAX_TEXT_BYTES`].
pub fn read_text_limited(path: &Path) -> Result<String, InputError> {
    read_text_with_limit(path, MAX_TEXT_BYTES)
}

/// The metadata of an input that must be a regular file: a directory, a FIFO, a device
/// or a socket is refused before it is opened (opening a FIFO for reading blocks until a
/// writer comes; reading a device may never end).
pub fn regular_file(path: &Path) -> Result<std::fs::Metadata, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| io_error(path, &e))?;
    if meta.is_dir() {
        return Err(InputError::invalid(path, "is a directory, not a file"));
    }
    if !meta.is_file() {
        return Err(InputError::invalid(path, "is not a regular file (a FIFO, a device or a socket)"));
    }
    Ok(meta)
}

/// Reads a UTF-8 text file of at most `limit` bytes, without reading past the limit.
pub fn read_text_with_limit(path: &Path, limit: u64) -> Result<String, InputError> {
    regular_file(path)?;
    let file = std::fs::File::open(path).map_err(|e| io_error(path, &e))?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| io_error(path, &e))?;
    if bytes.len() as u64 > limit {
        return Err(InputError::invalid(path, format!("file is larger than the limit of {limit} bytes")));
    }
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..offset]).into_owned();
        InputError::at_offset(path, &text, offset, "file is not valid UTF-8 text")
    })
}

fn not_a_file(path: &Path) -> Error {
    Error::io(path, "write", std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory"))
}

/// Checks a file that is to be written, before any work: an existing directory is an
/// error (status 1).
pub fn check_file_target(path: &Path) -> Result<(), Error> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(not_a_file(path)),
        _ => Ok(()),
    }
}

/// Checks a directory that is to be written, before any work: an existing file there is
/// an error (status 1).
pub fn check_dir_target(dir: &Path) -> Result<(), Error> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(Error::io(
            dir,
            "create",
            std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a directory"),
        )),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path`: through an exclusive temporary file and a rename, or in place
/// when the target exists and is not a regular file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    // A symbolic link is followed, so the link stays and its target is replaced.
    let target = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
        _ => path.to_path_buf(),
    };
    match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => return Err(not_a_file(path)),
        Ok(m) if !m.is_file() => {
            let mut f =
                std::fs::OpenOptions::new().write(true).open(&target).map_err(|e| Error::io(path, "open", e))?;
            return f.write_all(bytes).and_then(|()| f.flush()).map_err(|e| Error::io(path, "write", e));
        }
        _ => {}
    }
    let mut tmp = temp_beside(&target)?;
    tmp.write_all(bytes).and_then(|()| tmp.flush()).map_err(|e| Error::io(path, "write", e))?;
    readable(tmp.as_file());
    tmp.persist(&target).map_err(|e| Error::io(path, "write", e.error))?;
    Ok(())
}

/// Temporary files are created for the owner only; results are for everyone to read, as
/// a file made by `File::create` would be.
#[cfg(unix)]
pub fn readable(f: &std::fs::File) {
    use std::os::unix::fs::PermissionsExt;
    let _ = f.set_permissions(std::fs::Permissions::from_mode(0o644));
}

#[cfg(not(unix))]
pub fn readable(_: &std::fs::File) {}

/// A temporary file beside `path` (in its directory), created exclusively.
pub fn temp_beside(path: &Path) -> Result<tempfile::NamedTempFile, Error> {
    let dir = match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => d.to_path_buf(),
        None => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(path, "create its directory", e))?;
    tempfile::Builder::new()
        .prefix(TMP_PREFIX)
        .suffix(TMP_SUFFIX)
        .tempfile_in(&dir)
        .map_err(|e| Error::io(path, "create a temporary file beside", e))
}
