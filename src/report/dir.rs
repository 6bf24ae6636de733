//! Output directories with figures: a batch's report (`--out`, `sfsl merge`) and a
//! sweep's. Built with the `figures` feature (plotters); the rest of reporting needs no
//! plotting crate.

use std::path::{Path, PathBuf};

use super::ReportError;
use super::figures;
use super::manifest::MANIFEST;
use super::output::{json_bytes, listed_controllers, write_dir};
use super::results::Report;
use super::sweep::SweepFile;
use super::table::{self, Metric};
use crate::files::check_dir_target;
use crate::sim::Arena;

/// The files of a report directory `dir`: `results.json`, every figure and `report.md`.
pub fn report_files(dir: &Path, r: &Report, tests: &[&Arena]) -> Result<Vec<(String, Vec<u8>)>, ReportError> {
    let figs = figures::all(r, tests)?;
    let mut files = vec![("results.json".to_string(), json_bytes(&dir.join("results.json"), r)?)];
    let captions: Vec<(String, String)> = figs.iter().map(|f| (f.file.clone(), f.caption.clone())).collect();
    for f in figs {
        files.push((f.file, f.svg.into_bytes()));
    }
    let md = table::markdown(r, &captions)
        .map_err(|e| crate::error::Error::io(&dir.join("report.md"), "write", std::io::Error::other(e)))?;
    files.push(("report.md".to_string(), md.into_bytes()));
    Ok(files)
}

/// Writes `results.json`, every figure, `report.md` and the `extra` files (controllers)
/// into `dir`, then its manifest; returns the file names.
pub fn write_report_dir(
    dir: &Path,
    r: &Report,
    tests: &[&Arena],
    extra: Vec<(String, Vec<u8>)>,
) -> Result<Vec<String>, ReportError> {
    check_dir_target(dir)?;
    let mut files = report_files(dir, r, tests)?;
    files.extend(extra);
    write_dir(dir, &files)?;
    let mut names: Vec<String> = files.into_iter().map(|(n, _)| n).collect();
    names.push(MANIFEST.to_string());
    Ok(names)
}

/// `sfsl merge`: the slices' reports joined into one (every slice checked first) and
/// written to `dest` with the controllers the slices list; returns the merged report and
/// the files written.
pub fn merge_into(dirs: &[PathBuf], dest: &Path) -> Result<(Report, Vec<String>), ReportError> {
    check_dir_target(dest)?;
    let report = Report::merge_dirs(dirs)?;
    let tests = report.load_test_arenas()?;
    let refs: Vec<&Arena> = tests.iter().map(|a| a.as_ref()).collect();
    let files = write_report_dir(dest, &report, &refs, listed_controllers(dirs)?)?;
    Ok((report, files))
}

/// Writes `sweep.md` (the table and, for one or two parameters of a whole grid, a heat
/// map per metric), `sweep.json`, the heat maps and, given a space, `best.toml` into
/// `dir`, then its manifest; the names written, in order.
pub fn write_sweep_dir(dir: &Path, sweep: &SweepFile) -> Result<Vec<String>, ReportError> {
    check_dir_target(dir)?;
    let params = sweep.params();
    let mut files = Vec::new();
    let table = super::sweep::sweep_report_table(&params, &sweep.cells, sweep.runs);
    let mut md = format!("# sfsl sweep\n\n{table}\n");
    let numeric = params.iter().all(|p| p.key != "source");
    if numeric && params.len() <= 2 && sweep.design.is_none() && sweep.cells.len() == sweep.grid_cells {
        for m in Metric::ALL {
            let name = format!("heat-{}.svg", m.key());
            md.push_str(&format!("![{}]({name})\n\n", m.title()));
            files.push((name, figures::heat_map(&params, &sweep.cells, m)?.into_bytes()));
        }
    }
    #[cfg(feature = "calibrate")]
    if let Some((line, best)) = super::sweep::best_cell(sweep)? {
        md.push_str(&line);
        files.push(("best.toml".to_string(), best.into_bytes()));
    }
    files.push(("sweep.md".to_string(), md.into_bytes()));
    files.push(("sweep.json".to_string(), json_bytes(&dir.join("sweep.json"), sweep)?));
    write_dir(dir, &files)?;
    Ok(files.into_iter().map(|(name, _)| name).collect())
}

/// `sfsl merge` of sweep slices: their `sweep.json` joined (every slice checked by its
/// manifest first) and written to `dest` as the unsliced sweep writes it.
pub fn merge_sweeps(dirs: &[PathBuf], dest: &Path) -> Result<SweepFile, ReportError> {
    check_dir_target(dest)?;
    let mut parts = Vec::new();
    for d in dirs {
        super::manifest::verify_slice(d, "sweep.json")?;
        let p = d.join("sweep.json");
        let text = crate::files::read_text_with_limit(&p, crate::files::MAX_RESULTS_BYTES)?;
        let s: SweepFile = serde_json::from_str(&text)
            .map_err(|e| crate::error::InputError::at_line(&p, e.line(), format!("not a sweep's sweep.json: {e}")))?;
        s.check().map_err(|m| crate::error::InputError::invalid(&p, m))?;
        parts.push((p, s));
    }
    let merged = SweepFile::merge(parts)?;
    write_sweep_dir(dest, &merged)?;
    Ok(merged)
}
