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
    /// Default: the teacher's (1200 from a script, a few hundred from a person).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=400_000))]
    samples: Option<u64>,
    /// Who drives (`supervisor.teacher`): script, consistent, or a person-like careful,
    /// hasty, straight, one-sided.
    #[arg(long, value_name = "NAME")]
    teacher: Option<sfsl::config::Teacher>,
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
        let mut cfg = self.common.load()?;
        if let Some(t) = self.teacher {
            cfg.supervisor.teacher = t;
        }
        let samples = self.samples.map_or(cfg.supervisor.teacher.default_pairs(), |n| n as usize);
        let arena = sfsl::experiment::load_arena(&self.train.arena, &cfg)?;
        let t = Instant::now();
        let s = sfsl::demo::write_demo(arena, &cfg, samples, self.seed, &self.out, self.force)?;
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
