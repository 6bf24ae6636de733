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

/// The largest `results.json`, `sweep.json` or calibration state read, and written.
pub const MAX_RESULTS_BYTES: u64 = 1 << 30;

/// FNV-1a (64 bits) of `bytes`: the one hash of the program's files and texts (an
/// arena's content, a configuration, a manifest's entries).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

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
/// an error (status 1); inside it (and its `controllers/`), an entry that is not a
/// regular file or a directory (a FIFO, a socket, a device, a symbolic link) is bad input
/// (status 2): the files of an output directory are the program's own, and writing into
/// a FIFO planted there would block.
pub fn check_dir_target(dir: &Path) -> Result<(), Error> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => {
            return Err(Error::io(
                dir,
                "create",
                std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a directory"),
            ));
        }
        Ok(_) => {}
        Err(_) => return Ok(()),
    }
    for d in [dir.to_path_buf(), dir.join("controllers")] {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let Ok(kind) = e.file_type() else { continue };
            if !kind.is_file() && !kind.is_dir() {
                return Err(InputError::invalid(
                    &e.path(),
                    "is not a regular file: an output directory holds only the files sfsl writes (remove it, or choose another --out)",
                )
                .into());
            }
        }
    }
    Ok(())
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

/// What a path on the command line is to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A file or directory read.
    Input,
    /// A file written.
    OutFile,
    /// A directory written (sfsl owns the files it writes there).
    OutDir,
}

/// One path of a command: its flag (for the message), the path and its role.
#[derive(Debug, Clone, Copy)]
pub struct IoPath<'a> {
    /// The flag that named it (`--out`, `--controller`).
    pub flag: &'static str,
    /// The path as given.
    pub path: &'a Path,
    /// Read or written.
    pub role: Role,
}

/// Where a path leads: its longest existing prefix in canonical form (links followed),
/// then the rest of its components with `.` dropped and `..` taking one back, so that
/// `D/new/..`, `./D` and a link to D all resolve to D.
fn resolved(p: &Path) -> PathBuf {
    use std::path::Component;
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let parts: Vec<Component> = abs.components().collect();
    for k in (1..=parts.len()).rev() {
        let prefix: PathBuf = parts[..k].iter().collect();
        if let Ok(mut out) = std::fs::canonicalize(&prefix) {
            for c in &parts[k..] {
                match c {
                    Component::ParentDir => {
                        out.pop();
                    }
                    Component::CurDir => {}
                    other => out.push(other),
                }
            }
            return out;
        }
    }
    abs
}

/// Whether two existing paths are one file (the same device and inode, links followed),
/// from their metadata alone: nothing is opened, so a FIFO never blocks the check.
#[cfg(unix)]
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &Path) -> bool {
    false
}

/// Refuses, before any work, a command whose outputs clash with its inputs or with each
/// other: an output file that is an input (the same file, through links too: the same
/// device and inode), two outputs that are one path, an output file inside an output
/// directory (which sfsl owns and may rewrite), and an output directory that is an input
/// or holds one at any depth (`--config D/paper-fsl.toml --out D` once replaced or
/// deleted its own input). Paths are compared as they resolve: links followed, `..` and
/// `.` gone.
pub fn check_io(paths: &[IoPath]) -> Result<(), InputError> {
    let clash = |o: &IoPath, i: &IoPath, why: &str| {
        InputError::invalid(o.path, format!("{} {why} {} {}", o.flag, i.flag, i.path.display()))
    };
    for (k, o) in paths.iter().enumerate() {
        if o.role == Role::Input {
            continue;
        }
        for (j, i) in paths.iter().enumerate() {
            if j == k {
                continue;
            }
            let same = same_inode(o.path, i.path) || resolved(o.path) == resolved(i.path);
            match (o.role, i.role) {
                (_, Role::Input) if same => {
                    return Err(clash(o, i, "would overwrite an input: it is the same file as"));
                }
                (_, Role::OutFile | Role::OutDir) if same && j < k => {
                    return Err(clash(o, i, "is the same path as"));
                }
                (Role::OutFile, Role::OutDir) if !same && resolved(o.path).starts_with(resolved(i.path)) => {
                    return Err(clash(o, i, "is inside the output directory of"));
                }
                (Role::OutDir, Role::Input) if resolved(i.path).starts_with(resolved(o.path)) => {
                    let why = "is a directory sfsl owns and may rewrite, and it holds the input";
                    return Err(clash(o, i, why));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod io_tests {
    use super::*;

    #[test]
    fn outputs_that_clash_with_inputs_or_each_other_are_refused() {
        let t = tempfile::tempdir().unwrap();
        let c = t.path().join("c.toml");
        std::fs::write(&c, "x").unwrap();
        let hard = t.path().join("hard.toml");
        std::fs::hard_link(&c, &hard).unwrap();
        let soft = t.path().join("soft.toml");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&c, &soft).unwrap();
        let io = |flag, path, role| IoPath { flag, path, role };
        let input = io("--controller", &c, Role::Input);
        for out in [&c, &hard, &soft] {
            let e = check_io(&[input, io("--out", out, Role::OutFile)]).unwrap_err();
            assert!(e.message.contains("would overwrite an input"), "{e}");
        }
        let dir = t.path().join("out");
        let json = dir.join("results.json");
        let e = check_io(&[io("--json", &json, Role::OutFile), io("--out", &dir, Role::OutDir)]).unwrap_err();
        assert!(e.message.contains("inside the output directory"), "{e}");
        let e = check_io(&[io("--json", &dir, Role::OutFile), io("--out", &dir, Role::OutDir)]).unwrap_err();
        assert!(e.message.contains("is the same path as"), "{e}");
        let e = check_io(&[io("DIR", &dir, Role::Input), io("--out", &dir, Role::OutDir)]).unwrap_err();
        assert!(e.message.contains("would overwrite an input"), "{e}");
        // An input anywhere below an output directory, however the paths are spelt.
        let deep = dir.join("sub/paper-fsl.toml");
        std::fs::create_dir_all(deep.parent().unwrap()).unwrap();
        std::fs::write(&deep, "x").unwrap();
        let link = t.path().join("link");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&dir, &link).unwrap();
        let dotted = t.path().join("out/new/..");
        for out in [&dir, &link, &dotted] {
            let e = check_io(&[io("--config", &deep, Role::Input), io("--out", out, Role::OutDir)]).unwrap_err();
            assert!(e.message.contains("holds the input --config"), "{}: {e}", out.display());
            let e = check_io(&[io("--json", &deep, Role::OutFile), io("--out", out, Role::OutDir)]).unwrap_err();
            assert!(e.message.contains("inside the output directory"), "{}: {e}", out.display());
        }
        assert_eq!(resolved(&dotted), resolved(&dir));
        // Different files are fine, existing or not.
        let other = t.path().join("other.c");
        check_io(&[input, io("--out", &other, Role::OutFile)]).unwrap();
        check_io(&[io("--json", &t.path().join("r.json"), Role::OutFile), io("--out", &dir, Role::OutDir)]).unwrap();
    }
}

/// An output directory held by this process (an advisory lock on the directory itself,
/// released when dropped).
#[derive(Debug)]
pub struct DirLock {
    _dir: std::fs::File,
    /// The directory, when this lock made it: left empty (the command failed before
    /// writing), it is removed again, so a refused command leaves nothing behind.
    made: Option<PathBuf>,
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if let Some(d) = &self.made {
            // remove_dir removes only an empty directory.
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Takes `dir` (made if missing) for writing: a second sfsl writing the same directory
/// fails at once with a message (status 2) instead of interleaving its files with the
/// first's. The lock is the operating system's advisory lock (`flock`) on the directory
/// itself (no file is added to it), released at exit whatever the exit.
pub fn lock_dir(dir: &Path) -> Result<DirLock, Error> {
    check_dir_target(dir)?;
    let made = (!dir.exists()).then(|| dir.to_path_buf());
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    let file = std::fs::File::open(dir).map_err(|e| Error::io(dir, "open", e))?;
    match file.try_lock() {
        Ok(()) => Ok(DirLock { _dir: file, made }),
        Err(std::fs::TryLockError::WouldBlock) => Err(InputError::invalid(
            dir,
            "another sfsl is writing this directory now; wait for it to finish or choose another output directory",
        )
        .into()),
        Err(std::fs::TryLockError::Error(e)) => Err(Error::io(dir, "lock", e)),
    }
}
