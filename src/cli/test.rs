//! `sfsl test`: the batch's greedy test of a saved controller.

use clap::Args as ClapArgs;
use std::path::PathBuf;

use sfsl::experiment::{SavedController, run_seed};
use sfsl::files::{IoPath, Role};
use sfsl::report::TestReport;

use super::args::{Common, TestArenas};
use super::{CliError, Invocation, Run, io, out};

/// `sfsl test`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The controller file (from `--batch --out`, or `s` in the workbench).
    #[arg(long, value_name = "FILE")]
    controller: PathBuf,
    #[command(flatten)]
    tests: TestArenas,
    /// Runs over consecutive sensor-noise seeds, for the spread.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// First seed; default the controller's own (its batch run's test, exactly).
    #[arg(long)]
    seed: Option<u64>,
    /// Write the runs and their routes as JSON.
    #[arg(long, value_name = "PATH")]
    json: Option<PathBuf>,
    #[command(flatten)]
    common: Common,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = vec![io("--controller", &self.controller, Role::Input)];
        v.extend(self.tests.paths());
        v.extend(self.common.paths());
        v.extend(self.json.iter().map(|p| io("--json", p, Role::OutFile)));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        if let Some(p) = &self.json {
            sfsl::files::check_file_target(p)?;
        }
        let saved = SavedController::load(&self.controller)?;
        let cfg = self.common.load()?;
        let tests = sfsl::experiment::load_tests(&sfsl::experiment::test_paths(&self.tests.test_arena), &cfg, true)?;
        let first = self.seed.unwrap_or(saved.seed);
        let seeds: Vec<u64> = (0..self.runs).map(|i| run_seed(first, i)).collect();
        let rep = TestReport::of(&sfsl::error::path_label(&self.controller), &saved, &tests, &cfg, &seeds);
        if let Some(p) = &self.json {
            sfsl::report::write_json(p, &rep)?;
        }
        out(&rep.text())
    }
}
