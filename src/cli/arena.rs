//! `sfsl arena check`: every passage of the arenas measured.

use clap::{Args, Subcommand};
use std::path::PathBuf;

use super::args::Common;
use super::{CliError, Invocation, Run, out};

/// `sfsl arena`'s tools.
#[derive(Subcommand, Debug)]
pub enum ArenaCmd {
    /// Print each arena's free area, narrowest open passage and any passage between the
    /// robot's diameter and 15 cm; exit 1 when one has such a passage it does not declare.
    Check(Check),
}

/// `sfsl arena check`'s arguments.
#[derive(Args, Debug)]
pub struct Check {
    #[arg(required = true, value_name = "PATH")]
    arenas: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
}

impl Run for ArenaCmd {
    /// Every arena is read first (a bad file is exit 2 before any report), then each is
    /// reported; a narrow passage not declared is exit 1.
    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let ArenaCmd::Check(c) = self;
        let cfg = c.common.load()?;
        let arenas = c.arenas.iter().map(|p| sfsl::experiment::load_arena(p, &cfg)).collect::<Result<Vec<_>, _>>()?;
        let labels: Vec<String> = c.arenas.iter().map(sfsl::error::path_label).collect();
        let (text, failed) = sfsl::report::arena_check(&labels, &arenas, &cfg);
        out(&text)?;
        if failed.is_empty() {
            Ok(())
        } else {
            Err(CliError::Finding(format!("narrow passages in {}", failed.join(", "))))
        }
    }
}
