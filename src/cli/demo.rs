//! `sfsl demo`: the scripted supervisor drives and writes a demonstration file.

use clap::Args as ClapArgs;
use std::path::PathBuf;
use std::time::Instant;

use sfsl::error::count;
use sfsl::files::{IoPath, Role};

use super::args::{Common, TrainArena};
use super::{CliError, Invocation, Run, io, note};

/// `sfsl demo`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    train: TrainArena,
    /// Avoid rows (the paper's pairs) to record; seek rows between them are kept too.
    #[arg(long, default_value_t = 1200, value_parser = clap::value_parser!(u64).range(1..=400_000))]
    samples: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, value_name = "PATH")]
    out: PathBuf,
    /// Replace an existing --out file.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    common: Common,
}

impl Run for Args {
    fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = self.train.paths();
        v.extend(self.common.paths());
        v.push(io("--out", &self.out, Role::OutFile));
        v
    }

    fn run(self, _: &Invocation) -> Result<(), CliError> {
        sfsl::files::check_file_target(&self.out)?;
        let cfg = self.common.load()?;
        let arena = sfsl::experiment::load_arena(&self.train.arena, &cfg)?;
        let t = Instant::now();
        let s = sfsl::demo::write_demo(arena, &cfg, self.samples as usize, self.seed, &self.out, self.force)?;
        note(&format!(
            "wrote {}: {} ({} avoid, {} seek), {} reached, {}, in {:.2} s",
            self.out.display(),
            count(s.rows as u64, "row"),
            s.avoid_rows,
            s.rows - s.avoid_rows,
            count(s.goals as u64, "goal"),
            count(s.failures as u64, "failure"),
            t.elapsed().as_secs_f64()
        ));
        Ok(())
    }
}
