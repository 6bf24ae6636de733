//! The `sfsl` command line: the workbench (default), `--batch`, and the subcommands.
//! This file is the shell: the top-level flags, one line per subcommand, one dispatch;
//! each subcommand's flags, paths and handler are its own file under `src/cli/`, and
//! every error is mapped to its exit status in one place ([`cli::CliError::exit_code`]).

#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod cli;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

use cli::{Invocation, execute};

#[derive(Parser, Debug)]
#[command(
    name = "sfsl",
    version,
    about = "Supervised Fuzzy Sarsa Learning on a simulated e-puck: terminal workbench and headless experiment",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    cmd: Option<Cmd>,
    #[command(flatten)]
    batch: cli::batch::Args,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Drive the scripted supervisor and write a demonstration file.
    Demo(cli::demo::Args),
    /// Open the workbench in teleop: drive with the arrow keys, recording demonstrations.
    Teleop(cli::workbench::Teleop),
    /// Open the workbench in live learning.
    Train(cli::workbench::Train),
    /// Join the output directories of `--batch --run-range` slices into one report.
    Merge(cli::merge::Args),
    /// Run the batch over a grid of parameters.
    Sweep(cli::sweep::Args),
    /// Search the model's open choices to bring FSL's row to the paper's (FSL only).
    Calibrate(cli::calibrate::Args),
    /// Each open choice of a space moved on its own around a base point: its effect on
    /// FSL's LDI and Failure Rate 1 and on SFSL's gain over FSL, with intervals.
    Sensitivity(cli::sensitivity::Args),
    /// What a calibration pins down: the objective along each key of a space around a
    /// calibrated point, the noise band, which keys are identified and which lie on a ridge.
    Profile(cli::profile::Args),
    /// Test a saved controller greedily on every route of the test arenas.
    Test(cli::test::Args),
    /// Compare two saved controllers rule by rule.
    Diff(cli::diff::Args),
    /// Export a controller as C for an e-puck, or an arena as a Webots world.
    Export(cli::export::Args),
    /// Arena tools: `sfsl arena check A...` measures every passage.
    #[command(subcommand)]
    Arena(cli::arena::ArenaCmd),
    /// Print control steps per second (simulation alone, and with FSL learning).
    Bench(cli::bench::Args),
}

fn main() -> ExitCode {
    let command = Cli::command();
    let matches = command.clone().get_matches();
    let parsed = Cli::from_arg_matches(&matches).map_err(|e| e.format(&mut Cli::command()));
    let cli = match parsed {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let (name, sub) = matches.subcommand().unwrap_or(("", &matches));
    let def = command.find_subcommand(name).unwrap_or(&command);
    let how = Invocation { name, command: def, matches: sub };
    let r = match cli.cmd {
        None => execute(cli.batch, &how),
        Some(Cmd::Demo(a)) => execute(a, &how),
        Some(Cmd::Teleop(a)) => execute(a, &how),
        Some(Cmd::Train(a)) => execute(a, &how),
        Some(Cmd::Merge(a)) => execute(a, &how),
        Some(Cmd::Sweep(a)) => execute(a, &how),
        Some(Cmd::Calibrate(a)) => execute(a, &how),
        Some(Cmd::Sensitivity(a)) => execute(a, &how),
        Some(Cmd::Profile(a)) => execute(a, &how),
        Some(Cmd::Test(a)) => execute(a, &how),
        Some(Cmd::Diff(a)) => execute(a, &how),
        Some(Cmd::Export(a)) => execute(a, &how),
        Some(Cmd::Arena(a)) => execute(a, &how),
        Some(Cmd::Bench(a)) => execute(a, &how),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            cli::note(&format!("sfsl: error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}
