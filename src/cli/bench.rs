//! `sfsl bench`: control steps per second, the simulation alone and with FSL learning.

use clap::Args as ClapArgs;

use super::args::{Common, TrainArena};
use super::{CliError, Invocation, Run, out, out_json};

/// `sfsl bench`'s flags.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(flatten)]
    train: TrainArena,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Control steps per timed repeat.
    #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(1000..=1_000_000_000))]
    steps: u64,
    #[command(flatten)]
    common: Common,
}

impl Run for Args {
    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let cfg = self.common.load()?;
        let arena = sfsl::experiment::load_arena(&self.train.arena, &cfg)?;
        let r = sfsl::bench::run(&arena, &cfg, self.steps, 5)?;
        if self.json {
            return out_json(&r);
        }
        out(&format!(
            "simulation alone:        {:>12.0} control steps/s (median of {}, single thread)\n\
             simulation + FSL:        {:>12.0} control steps/s\n",
            r.sim_steps_per_s, r.repeats, r.learn_steps_per_s
        ))
    }
}
