//! `sfsl profile`: what a calibration pins down, each key of a space profiled around a
//! calibrated point ([`sfsl::experiment::profile`]), with another calibration's point
//! placed on the profiles.

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::experiment::{Inputs, ProfileSettings, Space};
use sfsl::files::{IoPath, Role};
use sfsl::report;

use super::args::Setup;
use super::{CliError, Invocation, Run, io, note, out, progress_bar};

/// `sfsl profile`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The space whose keys are profiled (their ranges, the objective, the fixed keys).
    #[arg(long, value_name = "FILE")]
    space: PathBuf,
    /// Points along each key's range, its ends included.
    #[arg(long, default_value_t = 11, value_parser = clap::value_parser!(u32).range(3..=101))]
    points: u32,
    /// FSL runs a point.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(2..=10_000))]
    runs: u32,
    /// The first seed (profiles describe the calibration: keep them below 1001, where
    /// reports start).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Seed blocks the centre is evaluated on, for the noise band.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(2..=100))]
    noise_blocks: u32,
    /// Another calibrated configuration, placed on each profile.
    #[arg(long, value_name = "PATH")]
    compare: Option<PathBuf>,
    #[command(flatten)]
    setup: Setup,
    /// Where profile.md, profile.json and profiles.svg go.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = vec![io("--space", &self.space, Role::Input)];
        v.extend(self.compare.iter().map(|p| io("--compare", p, Role::Input)));
        v.extend(self.setup.paths());
        v.push(io("--out", &self.out, Role::OutDir));
        v
    }

    fn run(self, how: &Invocation) -> Result<(), CliError> {
        super::args::seeds_fit(self.seed, self.runs.saturating_mul(self.noise_blocks))?;
        sfsl::files::check_dir_target(&self.out)?;
        let space = Space::load(&self.space)?;
        let inputs = Inputs::load(&self.setup.sources(None), false)?;
        super::warn_arenas(&inputs);
        let compare = match &self.compare {
            Some(p) => Some(sfsl::experiment::load_config(Some(p), self.setup.common.no_noise)?),
            None => None,
        };
        let settings =
            ProfileSettings { points: self.points, runs: self.runs, seed: self.seed, noise_blocks: self.noise_blocks };
        let total = u64::from(self.noise_blocks) + u64::from(self.points) * space.params.len() as u64;
        let pb = progress_bar(total, "profile", "points");
        let t = Instant::now();
        let p = sfsl::experiment::profile(&inputs, &space, &inputs.cfg, compare.as_ref(), settings, &|| pb.inc(1))?;
        pb.finish_and_clear();
        let label = |p: &Option<PathBuf>| p.as_ref().map(|c| report::code_span(&sfsl::error::path_label(c)));
        let centre = label(&self.setup.common.config).unwrap_or_else(|| "the defaults".into());
        let cmp = label(&self.compare);
        let command = how.recorded(&["out"]);
        let files = report::profile_files(&p, &space, &command, &centre, cmp.as_deref(), &self.out)?;
        report::write_dir(&self.out, &files)?;
        note(&format!(
            "wrote profile.md, profile.json and profiles.svg in {} ({total} points of {} runs in {:.1} s)",
            self.out.display(),
            self.runs,
            t.elapsed().as_secs_f64()
        ));
        // profile.md's summary, without each profile's points.
        let md =
            files.iter().find(|(n, _)| n == "profile.md").map(|(_, b)| String::from_utf8_lossy(b)).unwrap_or_default();
        out(md.split("\n![profiles]").next().unwrap_or(&md))
    }
}
