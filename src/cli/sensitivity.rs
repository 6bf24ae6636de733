//! `sfsl sensitivity`: each open choice of a space moved on its own around a base point.

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::experiment::{Inputs, Space};
use sfsl::files::{IoPath, Role};
use sfsl::report;

use super::args::Setup;
use super::{CliError, Invocation, Run, bad_flag, io, note, out, progress_bar};

/// `sfsl sensitivity`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The space whose keys are moved (their ranges set the step).
    #[arg(long, value_name = "FILE")]
    space: PathBuf,
    /// Runs of SFSL and FSL at every point.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    runs: u32,
    /// The first run seed.
    #[arg(long, default_value_t = 1001)]
    seed: u64,
    /// The step, as a share of each key's range (in its scale).
    #[arg(long, default_value_t = 0.1)]
    step: f64,
    #[command(flatten)]
    setup: Setup,
    /// Where sensitivity.md, sensitivity.json and tornado.svg go.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = vec![io("--space", &self.space, Role::Input)];
        v.extend(self.setup.paths());
        v.extend(self.out.iter().map(|p| io("--out", p, Role::OutDir)));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        if !(self.step > 0.0 && self.step <= 0.5) {
            return Err(bad_flag("--step", format!("must be within (0, 0.5], got {}", self.step)));
        }
        super::args::seeds_fit(self.seed, self.runs)?;
        if let Some(d) = &self.out {
            sfsl::files::check_dir_target(d)?;
        }
        let space = Space::load(&self.space)?;
        let inputs = Inputs::load(&self.setup.sources(None), true)?;
        let points = 1 + 2 * space.params.len();
        let pb = progress_bar(points as u64, "sensitivity", "runs");
        let t = Instant::now();
        let s = sfsl::experiment::sensitivity(&inputs, &space, self.runs, self.seed, self.step, &|| pb.inc(1))?;
        pb.finish_and_clear();
        let title = match &self.setup.common.config {
            Some(c) => format!("Around {}", report::code_span(&c.display().to_string())),
            None => "Around the defaults".to_string(),
        };
        if let Some(d) = &self.out {
            report::write_dir(d, &report::sensitivity_files(&s, &title, d)?)?;
            note(&format!("wrote sensitivity.md, sensitivity.json and tornado.svg in {}", d.display()));
        }
        note(&format!("{points} points x 2 methods x {} runs in {:.1} s", self.runs, t.elapsed().as_secs_f64()));
        out(&report::sensitivity_table(&s, &title))
    }
}
