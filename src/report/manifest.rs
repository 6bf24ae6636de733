//! The manifest of an output directory: written last by [`super::output::write_dir`], it
//! lists every file with its size and FNV-1a hash, so a reader (`sfsl merge`) can tell a
//! complete directory from a torn or edited one.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::error::InputError;
use crate::files::fnv1a;

/// The name of an output directory's manifest.
pub const MANIFEST: &str = "manifest.json";

/// What a complete output directory holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sfsl version that wrote it.
    pub sfsl: String,
    pub files: Vec<ManifestFile>,
}

impl ManifestFile {
    /// The entry of the file `name` holding `bytes`.
    pub fn new(name: &str, bytes: &[u8]) -> ManifestFile {
        ManifestFile { name: name.to_string(), bytes: bytes.len() as u64, fnv1a: format!("{:016x}", fnv1a(bytes)) }
    }
}

/// One file of an output directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestFile {
    pub name: String,
    pub bytes: u64,
    /// FNV-1a of the file's bytes, hexadecimal.
    pub fnv1a: String,
}

/// The largest manifest read (and written: a directory whose manifest would be larger is
/// refused before any of its files is written). An entry is about 120 bytes, so this is
/// about half a million files.
pub const MAX_MANIFEST_BYTES: u64 = 64 << 20;

/// Reads an output directory's manifest.
pub fn read_manifest(dir: &Path) -> Result<Manifest, InputError> {
    let path = dir.join(MANIFEST);
    let text = crate::files::read_text_with_limit(&path, MAX_MANIFEST_BYTES).map_err(|e| InputError {
        message: format!("{}; without it the directory is incomplete (an interrupted write?)", e.message),
        ..e
    })?;
    serde_json::from_str(&text).map_err(|e| InputError {
        path: path.clone(),
        line: Some(e.line()),
        column: Some(e.column()),
        message: format!("not a manifest of sfsl: {e}"),
    })
}

/// Checks that `dir` is a complete output directory and that `name` is as the manifest
/// says (size and hash); returns the manifest.
pub fn verify_dir(dir: &Path, name: &str) -> Result<Manifest, InputError> {
    let m = read_manifest(dir)?;
    let Some(f) = m.files.iter().find(|f| f.name == name) else {
        return Err(InputError::invalid(&dir.join(name), format!("is not listed in {}", dir.join(MANIFEST).display())));
    };
    verified_bytes(dir, f)?;
    Ok(m)
}

/// [`verify_dir`] for a slice that `sfsl merge` joins: also written by this version of
/// sfsl (slices merge only within one version, whose model they all ran).
pub fn verify_slice(dir: &Path, name: &str) -> Result<Manifest, InputError> {
    let manifest = verify_dir(dir, name)?;
    if manifest.sfsl != env!("CARGO_PKG_VERSION") {
        return Err(InputError::invalid(
            &dir.join(MANIFEST),
            format!(
                "written by sfsl {}, this is sfsl {}: slices merge only within one version",
                crate::error::shown(&manifest.sfsl),
                env!("CARGO_PKG_VERSION")
            ),
        ));
    }
    Ok(manifest)
}

/// The bytes of one entry of `dir`'s manifest (already read), checked against its size
/// and hash: many files of one directory are verified with one reading of the manifest.
pub fn verified_bytes(dir: &Path, f: &ManifestFile) -> Result<Vec<u8>, InputError> {
    let path = dir.join(&f.name);
    let bytes = std::fs::read(&path).map_err(|e| crate::error::io_error(&path, &e))?;
    if bytes.len() as u64 != f.bytes || format!("{:016x}", fnv1a(&bytes)) != f.fnv1a {
        return Err(InputError::invalid(
            &path,
            "differs from what its manifest.json recorded: the directory is torn or the file was changed",
        ));
    }
    Ok(bytes)
}
