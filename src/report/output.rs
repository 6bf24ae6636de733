//! Writing results so that nothing is clobbered and nothing torn looks complete. Every
//! file goes through [`write_atomic`] (see [`crate::files`]).
//!
//! - An output directory is complete when its `manifest.json` (written last) lists every
//!   file with its size and FNV-1a hash. The old manifest is removed before anything is
//!   written, the files it listed that this run does not write are removed, temporary
//!   files of an interrupted run are removed, and files sfsl did not write are never
//!   touched. [`super::manifest::verify_dir`] tells a complete directory from a torn or edited one;
//!   `sfsl merge` relies on it.
//!
//! Failures are [`Error::Io`] values (status 1), never panics.

use serde::Serialize;
use std::path::Path;

use super::manifest::{MANIFEST, Manifest, ManifestFile, read_manifest};
use crate::error::Error;
use crate::experiment::BatchResult;
use crate::files::{TMP_PREFIX, TMP_SUFFIX};
use crate::files::{check_dir_target, write_atomic};

/// `value` as pretty JSON with a final newline, for the file `path`.
pub fn json_bytes(path: &Path, value: &impl Serialize) -> Result<Vec<u8>, Error> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| Error::io(path, "write", e.into()))?;
    text.push('\n');
    Ok(text.into_bytes())
}

/// Writes `value` as pretty JSON with a final newline.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), Error> {
    write_atomic(path, &json_bytes(path, value)?)
}

/// A plain name: one component, not hidden.
fn plain(name: &str) -> bool {
    !name.is_empty() && !name.starts_with('.') && !name.contains(['/', '\\'])
}

/// The subdirectory of an output directory that holds the saved controllers.
pub const CONTROLLERS: &str = "controllers";

/// A file name of an output directory's own: a plain name, or a plain name in
/// [`CONTROLLERS`].
fn own_name(name: &str) -> bool {
    match name.split_once('/') {
        Some((d, f)) => d == CONTROLLERS && plain(f),
        None => plain(name) && name != MANIFEST,
    }
}

/// Writes `files` (name, bytes) into `dir`, then the manifest; see the module doc.
pub fn write_dir(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    check_dir_target(dir)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    // The old manifest stays until the new files are written: a directory interrupted
    // between the two reads as torn (its files differ from the manifest), never as whole.
    let old = read_manifest(dir).ok();
    for d in [dir.to_path_buf(), dir.join(CONTROLLERS)] {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with(TMP_PREFIX) && name.ends_with(TMP_SUFFIX) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    // What merge and resume will read back: refused before any file is written.
    let too_big = |what: &Path, size: u64, limit: u64| {
        Error::from(crate::error::InputError::invalid(
            what,
            format!(
                "would be {:.1} MB, more than the {:.0} MB sfsl reads back (merge, resume): use fewer runs, or --run-range slices",
                size as f64 / 1e6,
                limit as f64 / 1e6
            ),
        ))
    };
    for (name, bytes) in files {
        if name.ends_with(".json") && bytes.len() as u64 > crate::files::MAX_RESULTS_BYTES {
            return Err(too_big(&dir.join(name), bytes.len() as u64, crate::files::MAX_RESULTS_BYTES));
        }
    }
    let manifest_estimate: u64 = files.iter().map(|(n, _)| n.len() as u64 + 80).sum::<u64>() + 64;
    if manifest_estimate > super::manifest::MAX_MANIFEST_BYTES {
        return Err(too_big(&dir.join(MANIFEST), manifest_estimate, super::manifest::MAX_MANIFEST_BYTES));
    }
    let mut manifest = Manifest { sfsl: env!("CARGO_PKG_VERSION").to_string(), files: Vec::new() };
    for (name, bytes) in files {
        if !own_name(name) {
            return Err(Error::io(
                &dir.join(name),
                "write",
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a plain file name"),
            ));
        }
        write_atomic(&dir.join(name), bytes)?;
        manifest.files.push(ManifestFile::new(name, bytes));
    }
    // The files of the run before that this one did not write would look current.
    let written: std::collections::HashSet<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    for f in old.iter().flat_map(|m| &m.files) {
        if own_name(&f.name) && !written.contains(f.name.as_str()) {
            let _ = std::fs::remove_file(dir.join(&f.name));
        }
    }
    write_json(&dir.join(MANIFEST), &manifest)
}

/// The controller files a batch kept, as `controllers/{method}-seed{seed}.toml`.
pub fn controller_files(b: &BatchResult) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let mut out = Vec::new();
    for m in &b.methods {
        for r in &m.runs {
            if let Some(c) = &r.controller {
                let name = controller_name(m.method.name(), r.summary.seed);
                let text = c.to_toml().map_err(|e| Error::io(name.as_ref(), "write", std::io::Error::other(e)))?;
                out.push((name, text.into_bytes()));
            }
        }
    }
    Ok(out)
}

/// The name in an output directory of the controller of `method`'s run with `seed`.
pub fn controller_name(method: &str, seed: u64) -> String {
    format!("{CONTROLLERS}/{method}-seed{seed}.toml")
}

/// The controller files listed in the manifests of `dirs` (output directories), each
/// checked against its manifest: what `sfsl merge` carries over.
pub fn listed_controllers(dirs: &[std::path::PathBuf]) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let prefix = format!("{CONTROLLERS}/");
    let mut out: Vec<(String, Vec<u8>)> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for d in dirs {
        // One reading of each manifest, one set of names: linear in the controllers.
        let m = super::manifest::read_manifest(d)?;
        for f in m.files.iter().filter(|f| f.name.starts_with(&prefix)) {
            let bytes = super::manifest::verified_bytes(d, f)?;
            if seen.insert(f.name.clone()) {
                out.push((f.name.clone(), bytes));
            }
        }
    }
    Ok(out)
}

/// The files of an output directory for a message: the report's by name, the
/// controllers counted.
pub fn listing(files: &[String]) -> String {
    let prefix = format!("{}/", CONTROLLERS);
    let n = files.iter().filter(|f| f.starts_with(&prefix)).count();
    let mut names: Vec<&str> = files.iter().filter(|f| !f.starts_with(&prefix)).map(String::as_str).collect();
    let c = match n {
        0 => String::new(),
        1 => format!("{prefix}(1 controller)"),
        n => format!("{prefix}({n} controllers)"),
    };
    if !c.is_empty() {
        names.push(&c);
    }
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::super::manifest::verify_dir;
    use super::*;
    use crate::files::check_file_target;

    /// A directory of 12,000 controllers has a manifest over 1 MB (the old reading limit):
    /// what sfsl writes it reads back, and a rewrite removes the files it no longer writes.
    #[test]
    fn a_large_manifest_is_read_back() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path().join("o");
        let files: Vec<(String, Vec<u8>)> =
            (0..12_000).map(|k| (format!("{CONTROLLERS}/fsl-seed{k}.toml"), b"x".to_vec())).collect();
        write_dir(&d, &files).unwrap();
        assert!(std::fs::metadata(d.join(MANIFEST)).unwrap().len() > 1 << 20);
        assert_eq!(read_manifest(&d).unwrap().files.len(), 12_000);
        assert_eq!(listed_controllers(std::slice::from_ref(&d)).unwrap().len(), 12_000);
        write_dir(&d, &files[..10]).unwrap();
        assert_eq!(std::fs::read_dir(d.join(CONTROLLERS)).unwrap().count(), 10, "stale controllers removed");
    }

    #[test]
    fn special_files_are_written_in_place_and_links_followed() {
        use std::os::unix::fs::FileTypeExt;
        write_atomic(Path::new("/dev/null"), b"x").unwrap();
        assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.json");
        std::fs::write(&real, "old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
        let e = write_atomic(dir.path(), b"x").unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        assert!(check_file_target(dir.path()).is_err());
        assert!(check_dir_target(&real).is_err());
    }

    #[test]
    fn a_directory_is_complete_only_with_its_manifest() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        std::fs::write(d.join(".sfsl-abc.tmp"), "left by a killed run").unwrap();
        let first = vec![("a.svg".to_string(), b"one".to_vec()), ("results.json".to_string(), b"{}".to_vec())];
        write_dir(d, &first).unwrap();
        verify_dir(d, "results.json").unwrap();
        assert!(!d.join(".sfsl-abc.tmp").exists(), "temporary files are cleaned");
        // A second run that draws other figures: the first run's a.svg goes, notes stay.
        let second = vec![("b.svg".to_string(), b"two".to_vec()), ("results.json".to_string(), b"{ }".to_vec())];
        write_dir(d, &second).unwrap();
        assert!(!d.join("a.svg").exists());
        assert!(d.join("b.svg").exists() && d.join("notes.txt").exists());
        // An edited or torn file is caught.
        std::fs::write(d.join("results.json"), "{\"x\": 1}").unwrap();
        let e = verify_dir(d, "results.json").unwrap_err();
        assert!(e.message.contains("differs"), "{e}");
        std::fs::remove_file(d.join(MANIFEST)).unwrap();
        assert!(verify_dir(d, "results.json").unwrap_err().message.contains("incomplete"));
        // Names that would leave the directory are refused.
        assert!(write_dir(d, &[("../x".to_string(), vec![])]).is_err());
    }
}
