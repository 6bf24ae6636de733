//! The terminal workbench's commands: `sfsl teleop`, `sfsl train`, and `sfsl` alone.

use clap::Args;
use std::path::PathBuf;

use sfsl::agent::{Method, parse_list};
use sfsl::error::ValueError;
use sfsl::experiment::DEFAULT_DEMOS;
use sfsl::{demo, tui};

use super::args::{Common, ExpArgs, Setup, TestArenas, TrainArena};
use super::{CliError, Invocation, Run};

/// Options of the workbench screens.
#[derive(Args, Debug)]
pub struct Workbench {
    /// Demonstrations to learn from when the recording has none.
    #[arg(long, value_name = "PATH", default_value = DEFAULT_DEMOS)]
    demos: PathBuf,
    /// Seed of the learning run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    tests: TestArenas,
    #[command(flatten)]
    common: Common,
}

impl Workbench {
    fn launch(self, train: &TrainArena, record: Option<PathBuf>, method: Method, learn: bool) -> tui::Launch {
        tui::Launch {
            inputs: self.common.sources(train, &self.tests, Some(self.demos)),
            seed: self.seed,
            record,
            method,
            learn,
            compare: None,
            resume: None,
        }
    }
}

/// `sfsl teleop`.
#[derive(Args, Debug)]
pub struct Teleop {
    #[command(flatten)]
    train: TrainArena,
    /// Recording; an existing file is appended to after its header and rows are checked.
    /// Default: a new file under demos/.
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    #[command(flatten)]
    ws: Workbench,
}

// Teleop appends to its --out on purpose: no path of it is checked against another.
impl Run for Teleop {
    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let path = self.out.unwrap_or_else(|| demo::new_recording_path("demos".as_ref()));
        Ok(tui::launch(self.ws.launch(&self.train, Some(path), Method::SFSL, false))?)
    }
}

/// `sfsl train`.
#[derive(Args, Debug)]
pub struct Train {
    #[command(flatten)]
    train: TrainArena,
    #[arg(long, default_value = "sfsl", value_parser = parse_learning_method, help = learning_methods_help())]
    method: Method,
    /// Two learners side by side on the same episodes, e.g. sfsl,fsl.
    #[arg(long, value_name = "A,B", value_parser = parse_pair, conflicts_with = "method")]
    compare: Option<(Method, Method)>,
    /// Go on learning from a saved controller (its method, seed and episodes).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["method", "compare"])]
    controller: Option<PathBuf>,
    #[command(flatten)]
    ws: Workbench,
}

impl Run for Train {
    fn run(self, _: &Invocation) -> Result<(), CliError> {
        let mut l = self.ws.launch(&self.train, None, self.method, true);
        l.compare = self.compare;
        l.resume = self.controller;
        Ok(tui::launch(l)?)
    }
}

/// `sfsl` with no subcommand and no `--batch`: teleop on the experiment's inputs,
/// recording to a new file under demos/.
pub fn open_default(e: ExpArgs) -> Result<(), CliError> {
    if e.methods.is_some() {
        return Err(super::bad_flag(
            "--methods",
            "needs --batch (the workbench picks its method with `m`, or `sfsl train --method`)",
        ));
    }
    let demos = e.demos.unwrap_or_else(|| DEFAULT_DEMOS.into());
    let Setup { train, tests, common } = e.setup;
    let ws = Workbench { demos, seed: e.seed, tests, common };
    let record = Some(demo::new_recording_path("demos".as_ref()));
    Ok(tui::launch(ws.launch(&train, record, Method::SFSL, false))?)
}

fn parse_learning_method(s: &str) -> Result<Method, ValueError> {
    let m: Method = s.parse()?;
    if m.learns() { Ok(m) } else { Err(format!("`{m}` does not learn; pick sfsl, fsl, sfsl-p, fql, ...").into()) }
}

/// The `train --method` help: the registry's learning methods.
fn learning_methods_help() -> String {
    let names: Vec<&str> = Method::all().filter(|m| m.learns()).map(Method::name).collect();
    format!("Learning method: {}", names.join(", "))
}

/// Two different learning methods, `A,B`.
fn parse_pair(s: &str) -> Result<(Method, Method), ValueError> {
    match parse_list(s)?.as_slice() {
        [a, b] if a.learns() && b.learns() => Ok((*a, *b)),
        [_, _] => Err("both methods must learn (sfsl, fsl, sfsl-p, fql, ...)".into()),
        _ => Err(format!("`{s}`: give two methods, e.g. sfsl,fsl").into()),
    }
}
