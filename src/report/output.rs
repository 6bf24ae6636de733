//! Writing results: every file goes to a temporary name beside its final one and is
//! renamed into place, so an interrupted batch never leaves a half-written file under
//! its final name. Failures are [`Error::Io`] values (status 1), never panics.

use std::path::Path;

use super::figures;
use super::results::Report;
use super::table;
use crate::error::Error;
use crate::sim::Arena;

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(path, "create its directory", e))?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let res = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, "write", e));
    }
    Ok(())
}

/// Writes `value` as pretty JSON with a final newline.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).map_err(|e| Error::io(path, "write", e.into()))?;
    write_atomic(path, format!("{text}\n").as_bytes())
}

/// Writes `results.json`, every figure and `report.md` into `dir`; returns the file names.
pub fn write_report_dir(dir: &Path, r: &Report, tests: &[&Arena]) -> Result<Vec<String>, Error> {
    if dir.exists() && !dir.is_dir() {
        let e = std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a directory");
        return Err(Error::io(dir, "create", e));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    write_json(&dir.join("results.json"), r)?;
    let figs = figures::all(r, tests)?;
    let mut written = vec!["results.json".to_string()];
    for f in &figs {
        write_atomic(&dir.join(&f.file), f.svg.as_bytes())?;
        written.push(f.file.clone());
    }
    let captions: Vec<(String, String)> = figs.iter().map(|f| (f.file.clone(), f.caption.clone())).collect();
    write_atomic(&dir.join("report.md"), table::markdown(r, &captions).as_bytes())?;
    written.push("report.md".to_string());
    Ok(written)
}
