//! Writing results: every file goes to a temporary name beside its final one and is
//! renamed into place, so an interrupted batch never leaves a half-written file under
//! its final name. Failures are messages (status 1 at the edge), never panics.

use std::path::Path;

use crate::experiment::figures;
use crate::experiment::report;
use crate::experiment::results::Report;
use crate::sim::Arena;

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let fail = |what: &str, e: std::io::Error| format!("{}: cannot {what}: {e}", path.display());
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail("create its directory", e))?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    let res = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail("write", e));
    }
    Ok(())
}

/// Writes `results.json`, every figure and `report.md` into `dir`.
pub fn write_report_dir(dir: &Path, r: &Report, tests: &[&Arena]) -> Result<Vec<String>, String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!("{}: exists and is not a directory", dir.display()));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let json = serde_json::to_string_pretty(r).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("results.json"), format!("{json}\n").as_bytes())?;
    let figs = figures::all(r, tests)?;
    let mut written = vec!["results.json".to_string()];
    for (file, _, svg) in &figs {
        write_atomic(&dir.join(file), svg.as_bytes())?;
        written.push(file.clone());
    }
    let captions: Vec<(String, String)> = figs.iter().map(|(f, c, _)| (f.clone(), c.clone())).collect();
    write_atomic(&dir.join("report.md"), report::markdown(r, &captions).as_bytes())?;
    written.push("report.md".to_string());
    Ok(written)
}
