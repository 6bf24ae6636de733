//! `sfsl merge`: the slices of a batch (`--run-range`) or of a sweep (`--cell-range`)
//! joined into one output directory.

use clap::Args as ClapArgs;
use std::path::PathBuf;

use sfsl::files::{IoPath, Role};
use sfsl::report;

use super::{CliError, Invocation, Run, inputs, io, note, out};

/// `sfsl merge`'s arguments.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// Slice directories: a batch's (each with a results.json) or a sweep's (each with
    /// a sweep.json).
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Where to write the merged report.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = inputs("DIR", &self.dirs);
        v.push(io("--out", &self.out, Role::OutDir));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let (dirs, dest) = (&self.dirs, &self.out);
        if dirs.first().is_some_and(|d| report::is_sweep_slice(d)) {
            let s = report::merge_sweeps(dirs, dest)?;
            note(&format!("merged {} sweep slices ({} cells) in {}", dirs.len(), s.cells.len(), dest.display()));
            out(&report::sweep_report_table(&s.params(), &s.cells, s.runs))?;
            return out(&report::best_cell(&s)?.map_or(String::new(), |(line, _)| line));
        }
        let (report, files) = report::merge_into(dirs, dest)?;
        note(&format!(
            "merged {} slices ({} runs): wrote {} in {}",
            dirs.len(),
            report.runs,
            report::listing(&files),
            dest.display()
        ));
        out(&report::table(&report))
    }
}
