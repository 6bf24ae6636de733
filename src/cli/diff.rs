//! `sfsl diff`: two saved controllers compared rule by rule.

use clap::Args as ClapArgs;
use std::path::PathBuf;

use sfsl::error::path_label;
use sfsl::experiment::SavedController;

use super::{CliError, Invocation, Run, out};

/// `sfsl diff`'s arguments.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[arg(value_name = "A.toml")]
    a: PathBuf,
    #[arg(value_name = "B.toml")]
    b: PathBuf,
}

impl Run for Args {
    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let (ca, cb) = (SavedController::load(&self.a)?, SavedController::load(&self.b)?);
        out(&sfsl::report::diff((&path_label(&self.a), &ca), (&path_label(&self.b), &cb)))
    }
}
