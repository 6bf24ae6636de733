//! The `sfsl` command line: clap definitions and dispatch. The workbench (default),
//! `--batch`, and the subcommands; every error is mapped to its exit status in one
//! place ([`sfsl::error::Error::exit_code`]).
//!
//! Output files are written before anything is printed, so they exist whatever happens
//! to stdout; a closed stdout (`| head`) ends the printing quietly, any other failure of
//! stdout is an error (status 1); nothing here panics on a failed print.

#![forbid(unsafe_code)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use clap::{Args, Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;

use sfsl::files::{IoPath, Role};
use std::process::ExitCode;
use std::time::Instant;

use sfsl::agent::{Method, parse_list};
use sfsl::error::Error;
use sfsl::error::ValueError;
use sfsl::experiment::{self as setup, Inputs, Sources};
use sfsl::experiment::{CellRun, Param, SweepSpec, parse_param, run_sweep};
use sfsl::experiment::{Keep, SaveControllers, SavedController, run_batch};
use sfsl::report::ReportError;
use sfsl::report::{self, Report, TestReport, controller_files, write_json, write_report_dir};
use sfsl::sim::Arena;
use sfsl::tui::TuiError;
use sfsl::{demo, tui};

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
    batch: BatchArgs,
}

#[derive(Args, Debug, Clone)]
struct Common {
    /// Model parameters (TOML; every key optional, unknown keys rejected).
    #[arg(long, value_name = "PATH")]
    config: Option<PathBuf>,
    /// Switch the IR sensor noise off.
    #[arg(long)]
    no_noise: bool,
}

/// Options of the workbench screens.
#[derive(Args, Debug)]
struct Workbench {
    /// Demonstrations to learn from when the recording has none.
    #[arg(long, value_name = "PATH", default_value = "demos/training.csv")]
    demos: PathBuf,
    /// Seed of the learning run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Test arena for `e` (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    test_arena: Vec<PathBuf>,
    #[command(flatten)]
    common: Common,
}

impl Workbench {
    fn launch(self, arena: PathBuf, record: Option<PathBuf>, method: Method, learn: bool) -> tui::Launch {
        tui::Launch {
            inputs: Sources {
                train: arena,
                tests: self.test_arena,
                demos: Some(self.demos),
                config: self.common.config,
                no_noise: self.common.no_noise,
            },
            seed: self.seed,
            record,
            method,
            learn,
            compare: None,
            resume: None,
        }
    }
}

fn parse_learning_method(s: &str) -> Result<Method, ValueError> {
    let m: Method = s.parse()?;
    if m.learns() { Ok(m) } else { Err(format!("`{m}` does not learn; pick sfsl, fsl, sfsl-p, fql, ...").into()) }
}

#[derive(Args, Debug)]
struct BatchArgs {
    /// Run the paper's experiment headless and print Table 1.
    #[arg(long)]
    batch: bool,
    #[command(flatten)]
    exp: ExpArgs,
    /// Independent runs per method (30 take about half a second).
    #[arg(long, default_value_t = 30, requires = "batch", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    runs: u32,
    /// Write the results as JSON (runs and means).
    #[arg(long, value_name = "PATH", requires = "batch")]
    json: Option<PathBuf>,
    /// Write results.json (with per-episode series), report.md and the SVG figures here.
    #[arg(long, value_name = "DIR", requires = "batch")]
    out: Option<PathBuf>,
    /// Compute only runs A..B (0-based, end excluded) of the batch; `sfsl merge` joins slices.
    #[arg(long, value_name = "A..B", requires = "batch", value_parser = parse_range)]
    run_range: Option<(u32, u32)>,
    /// Print each test route's straight line, path, encoder distance and turns after Table 1.
    #[arg(long, requires = "batch")]
    routes: bool,
    /// Which runs' controllers --out writes to DIR/controllers/METHOD-seedS.toml.
    #[arg(long, value_enum, value_name = "WHICH", default_value = "first", requires = "out")]
    save_controllers: SaveArg,
}

/// The inputs of an experiment, shared by `--batch` and `sweep`.
#[derive(Args, Debug)]
struct ExpArgs {
    /// Training arena.
    #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
    arena: PathBuf,
    /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    test_arena: Vec<PathBuf>,
    /// One demonstration file for every run (the paper's one recording); default: each
    /// run records its own 1200 pairs from the scripted supervisor, with the run's seed.
    #[arg(long, value_name = "PATH")]
    demos: Option<PathBuf>,
    /// Seed of the first run (run i uses seed + i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, value_name = "LIST", value_parser = parse_methods, help = methods_help())]
    methods: Option<MethodList>,
    #[command(flatten)]
    common: Common,
}

impl ExpArgs {
    fn methods_or(&self, default: &[Method]) -> Vec<Method> {
        self.methods.as_ref().map_or_else(|| default.to_vec(), |m| m.0.clone())
    }

    fn load(&self, methods: &[Method]) -> Result<Inputs, Error> {
        let src = Sources {
            train: self.arena.clone(),
            tests: self.test_arena.clone(),
            demos: self.demos.clone(),
            config: self.common.config.clone(),
            no_noise: self.common.no_noise,
        };
        Ok(Inputs::load(&src, methods.iter().any(|m| m.supervised()))?)
    }
}

/// `A..B` (end excluded, not empty) of `what`s, at most `most` of them.
fn parse_span(s: &str, what: &str, example: &str, most: u32) -> Result<(u32, u32), ValueError> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B, e.g. {example}"))?;
    let a: u32 = a.trim().parse().map_err(|_| format!("`{a}` is not a {what} index"))?;
    let b: u32 = b.trim().parse().map_err(|_| format!("`{b}` is not a {what} index"))?;
    if b <= a {
        return Err(format!("`{s}`: the range is empty").into());
    }
    if b - a > most {
        return Err(format!("`{s}`: at most {most} {what}s").into());
    }
    Ok((a, b))
}

fn parse_range(s: &str) -> Result<(u32, u32), ValueError> {
    parse_span(s, "run", "0..10", 100_000)
}

fn parse_cell_range(s: &str) -> Result<(u32, u32), ValueError> {
    parse_span(s, "cell", "0..4", u32::MAX)
}

/// A comma-separated list of methods, as one flag value.
#[derive(Debug, Clone)]
struct MethodList(Vec<Method>);

/// The `--methods` help, from the registry (a new method appears without a line here).
fn methods_help() -> String {
    let names: Vec<&str> = Method::all().map(Method::name).collect();
    format!("Comma-separated methods ({}); default sfsl,fsl,lse,sfsl-p (sweep: sfsl,fsl)", names.join(", "))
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

/// `--save-controllers`: which runs' controllers the batch keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SaveArg {
    /// None.
    None,
    /// Run 0 of every method (seed = the batch's seed), the run whose figures are drawn.
    First,
    /// Every run.
    All,
}

impl From<SaveArg> for SaveControllers {
    fn from(a: SaveArg) -> Self {
        match a {
            SaveArg::None => SaveControllers::None,
            SaveArg::First => SaveControllers::First,
            SaveArg::All => SaveControllers::All,
        }
    }
}

/// `--optimiser`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum OptimiserArg {
    /// CMA-ES (the `cmaes` crate).
    Cmaes,
    /// Nelder-Mead (the `argmin` crate).
    NelderMead,
}

/// What `sfsl export` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ExportFormat {
    /// A controller as one C99 file.
    C,
    /// An arena as a Webots world.
    Wbt,
}

#[derive(Subcommand, Debug)]
enum ArenaCmd {
    /// Print each arena's free area, narrowest open passage and any passage between the
    /// robot's diameter and 15 cm; exit 1 when one has such a passage it does not declare.
    Check {
        #[arg(required = true, value_name = "PATH")]
        arenas: Vec<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
}

fn parse_methods(s: &str) -> Result<MethodList, ValueError> {
    parse_list(s).map(MethodList)
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Drive the scripted supervisor and write a demonstration file.
    Demo {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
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
    },
    /// Open the workbench in teleop: drive with the arrow keys, recording demonstrations.
    Teleop {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Recording; an existing file is appended to after its header and rows are checked.
        /// Default: a new file under demos/.
        #[arg(long, value_name = "PATH")]
        out: Option<PathBuf>,
        #[command(flatten)]
        ws: Workbench,
    },
    /// Open the workbench in live learning.
    Train {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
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
    },
    /// Join the output directories of `--batch --run-range` slices into one report.
    Merge {
        /// Slice directories: a batch's (each with a results.json) or a sweep's (each with
        /// a sweep.json).
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Where to write the merged report.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Run the batch over a grid of parameters.
    Sweep {
        /// NAME=V1,V2,... (repeat for a grid): a configuration key, a short name
        /// (temperature, alpha0, gamma, tau, b, k, near_full, seek_max_turn, scaled_k) or demos.
        #[arg(long = "param", value_name = "NAME=VALUES", required_unless_present = "design", value_parser = parse_param)]
        params: Vec<Param>,
        #[command(flatten)]
        exp: ExpArgs,
        /// Runs per method and cell.
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=100_000))]
        runs: u32,
        /// Write sweep.md, sweep.json and a heat map per metric here.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Compute only cells A..B of the grid (0-based, end excluded, the first parameter
        /// varying slowest); `sfsl merge` joins the slices' directories.
        #[arg(long, value_name = "A..B", value_parser = parse_cell_range)]
        cell_range: Option<(u32, u32)>,
        /// A calibration space: with --design, its keys are swept; either way the cell
        /// nearest its target (by the calibration's objective on FSL's means) is named
        /// and written to DIR/best.toml.
        #[arg(long, value_name = "FILE")]
        space: Option<PathBuf>,
        /// N points of a scrambled Sobol design over --space's keys instead of a grid
        /// (seeded by --seed), e.g. a calibration's first look, sliced over a cluster.
        #[arg(long, value_name = "N", requires = "space", conflicts_with = "params", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
        design: Option<u32>,
    },
    /// Search the model's open choices to bring FSL's row to the paper's (FSL only).
    Calibrate {
        /// The search space (TOML: the keys, their ranges and scales, the target, the weights).
        #[arg(long, value_name = "FILE")]
        space: PathBuf,
        /// Evaluations of the search (each of --runs runs).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
        budget: u32,
        /// FSL runs per evaluation.
        #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        runs: u32,
        /// The first calibration seed (every seed stays below 1001, where reports start).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, value_enum, default_value = "cmaes")]
        optimiser: OptimiserArg,
        /// Seed blocks the start point is evaluated on, for the objective's noise.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
        noise_blocks: u32,
        /// Best points of the search re-evaluated at the end.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
        finalists: u32,
        /// Their runs, as a multiple of --runs (on seeds the search did not use).
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
        final_factor: u32,
        /// Training arena.
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
        #[arg(long = "test-arena", value_name = "PATH")]
        test_arena: Vec<PathBuf>,
        /// Where paper-fsl.toml, trace.csv, calibration.json, convergence.svg and report.md go.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Go on from DIR/calibration.json (what an interrupted calibration saved).
        #[arg(long)]
        resume: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Each open choice of a space moved on its own around a base point: its effect on
    /// FSL's LDI and Failure Rate 1 and on SFSL's gain over FSL, with intervals.
    Sensitivity {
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
        /// Training arena.
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
        #[arg(long = "test-arena", value_name = "PATH")]
        test_arena: Vec<PathBuf>,
        /// Where sensitivity.md, sensitivity.json and tornado.svg go.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        common: Common,
    },
    /// Test a saved controller greedily on every route of the test arenas.
    Test {
        /// The controller file (from `--batch --out`, or `s` in the workbench).
        #[arg(long, value_name = "FILE")]
        controller: PathBuf,
        /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
        #[arg(long = "test-arena", value_name = "PATH")]
        test_arena: Vec<PathBuf>,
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
    },
    /// Compare two saved controllers rule by rule.
    Diff {
        #[arg(value_name = "A.toml")]
        a: PathBuf,
        #[arg(value_name = "B.toml")]
        b: PathBuf,
    },
    /// Export a controller as C for an e-puck, or an arena as a Webots world.
    Export {
        /// The controller file (with --format c).
        #[arg(long, value_name = "FILE", required_unless_present = "arena", conflicts_with = "arena")]
        controller: Option<PathBuf>,
        /// The arena file (with --format wbt).
        #[arg(long, value_name = "PATH")]
        arena: Option<PathBuf>,
        #[arg(long, value_enum)]
        format: ExportFormat,
        #[arg(long, value_name = "PATH")]
        out: PathBuf,
        /// The e-puck's controller named in the world (a directory of the Webots
        /// project's controllers/).
        #[arg(long, value_name = "NAME", default_value = "epuck_sfsl")]
        webots_controller: String,
        /// With --format wbt: the route whose start and goal the world holds (1-based;
        /// one world per route).
        #[arg(long, value_name = "N", default_value_t = 1)]
        route: usize,
    },
    /// Arena tools: `sfsl arena check A...` measures every passage.
    Arena {
        #[command(subcommand)]
        cmd: ArenaCmd,
    },
    /// Print control steps per second (simulation alone, and with FSL learning).
    Bench {
        #[arg(long, value_name = "PATH", default_value = "arenas/training.toml")]
        arena: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Control steps per timed repeat.
        #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(1000..=1_000_000_000))]
        steps: u64,
        #[command(flatten)]
        common: Common,
    },
}

/// Every failure of the command line: the engine's, the faces' (a figure, the
/// terminal), and a check's finding; [`CliError::exit_code`] gives each its status.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error(transparent)]
    Engine(#[from] Error),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error(transparent)]
    Tui(#[from] TuiError),
    /// A check that ran and found a problem (`sfsl arena check`): exit 1, not bad input.
    #[error("{0}")]
    Finding(String),
}

impl From<sfsl::error::InputError> for CliError {
    fn from(e: sfsl::error::InputError) -> Self {
        CliError::Engine(e.into())
    }
}

impl CliError {
    /// 2 for bad input (wherever it was found), 1 for everything else.
    fn exit_code(&self) -> u8 {
        match self {
            CliError::Engine(e) | CliError::Report(ReportError::Engine(e)) | CliError::Tui(TuiError::Engine(e)) => {
                e.exit_code()
            }
            _ => 1,
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            note(&format!("sfsl: error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}

/// Prints to stdout: a closed pipe ends the output quietly (the reader wanted no more),
/// any other failure (a full disk) is an error.
fn out(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    match o.write_all(text.as_bytes()).and_then(|()| o.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(Error::io("stdout".as_ref(), "write", e).into()),
        _ => Ok(()),
    }
}

/// A line on stderr; a stderr that cannot be written is no reason to fail.
/// Says on stderr that `--out DIR` holds an earlier output of sfsl, which this run
/// replaces (files sfsl did not write stay).
fn say_replaces(dir: &std::path::Path) {
    if dir.join(sfsl::report::MANIFEST).is_file() {
        note(&format!(
            "{} holds an earlier sfsl output: its files are replaced (files sfsl did not write stay)",
            sfsl::error::path_label(dir)
        ));
    }
}

fn note(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{text}");
}

fn io<'a>(flag: &'static str, path: &'a std::path::Path, role: Role) -> IoPath<'a> {
    IoPath { flag, path, role }
}

fn inputs<'a>(flag: &'static str, paths: impl IntoIterator<Item = &'a PathBuf>) -> Vec<IoPath<'a>> {
    paths.into_iter().map(|p| io(flag, p, Role::Input)).collect()
}

/// The inputs of an experiment.
fn exp_io(e: &ExpArgs) -> Vec<IoPath<'_>> {
    let mut v = vec![io("--arena", &e.arena, Role::Input)];
    v.extend(inputs("--test-arena", &e.test_arena));
    v.extend(inputs("--demos", &e.demos));
    v.extend(inputs("--config", &e.common.config));
    v
}

/// Every path of the command line with its role, for [`sfsl::files::check_io`].
fn io_paths(cli: &Cli) -> Vec<IoPath<'_>> {
    let mut v = Vec::new();
    match &cli.cmd {
        None => {
            v.extend(exp_io(&cli.batch.exp));
            v.extend(cli.batch.json.iter().map(|p| io("--json", p, Role::OutFile)));
            v.extend(cli.batch.out.iter().map(|p| io("--out", p, Role::OutDir)));
        }
        Some(Cmd::Demo { arena, out, common, .. }) => {
            v.push(io("--arena", arena, Role::Input));
            v.extend(inputs("--config", &common.config));
            v.push(io("--out", out, Role::OutFile));
        }
        Some(Cmd::Merge { dirs, out }) => {
            v.extend(inputs("DIR", dirs));
            v.push(io("--out", out, Role::OutDir));
        }
        Some(Cmd::Sweep { exp, out, space, .. }) => {
            v.extend(exp_io(exp));
            v.extend(inputs("--space", space));
            v.extend(out.iter().map(|p| io("--out", p, Role::OutDir)));
        }
        Some(Cmd::Calibrate { space, arena, test_arena, out, common, .. }) => {
            v.extend([io("--space", space, Role::Input), io("--arena", arena, Role::Input)]);
            v.extend(inputs("--test-arena", test_arena));
            v.extend(inputs("--config", &common.config));
            v.push(io("--out", out, Role::OutDir));
        }
        Some(Cmd::Sensitivity { space, arena, test_arena, out, common, .. }) => {
            v.extend([io("--space", space, Role::Input), io("--arena", arena, Role::Input)]);
            v.extend(inputs("--test-arena", test_arena));
            v.extend(inputs("--config", &common.config));
            v.extend(out.iter().map(|p| io("--out", p, Role::OutDir)));
        }
        Some(Cmd::Test { controller, test_arena, json, common, .. }) => {
            v.push(io("--controller", controller, Role::Input));
            v.extend(inputs("--test-arena", test_arena));
            v.extend(inputs("--config", &common.config));
            v.extend(json.iter().map(|p| io("--json", p, Role::OutFile)));
        }
        Some(Cmd::Export { controller, arena, out, .. }) => {
            v.extend(inputs("--controller", controller));
            v.extend(inputs("--arena", arena));
            v.push(io("--out", out, Role::OutFile));
        }
        // Teleop appends to its --out on purpose; the rest write nothing named by a path.
        Some(Cmd::Teleop { .. } | Cmd::Train { .. } | Cmd::Diff { .. } | Cmd::Arena { .. } | Cmd::Bench { .. }) => {}
    }
    v
}

fn run(cli: Cli) -> Result<(), CliError> {
    if let Err(why) = sfsl::experiment::source_date_epoch() {
        note(&format!("warning: {why}"));
    }
    let paths = io_paths(&cli);
    sfsl::files::check_io(&paths).map_err(Error::from)?;
    // Every output directory is held until the command ends.
    let _locks = paths
        .iter()
        .filter(|p| p.role == Role::OutDir)
        .map(|p| sfsl::files::lock_dir(p.path))
        .collect::<Result<Vec<_>, Error>>()?;
    match cli.cmd {
        Some(Cmd::Demo { arena, samples, seed, out: path, force, common }) => {
            sfsl::files::check_file_target(&path)?;
            let cfg = setup::load_config(common.config.as_deref(), common.no_noise)?;
            let arena = setup::load_arena(&arena, &cfg)?;
            let t = Instant::now();
            let s = demo::write_demo(arena, &cfg, samples as usize, seed, &path, force)?;
            note(&format!(
                "wrote {}: {} ({} avoid, {} seek), {} reached, {}, in {:.2} s",
                path.display(),
                sfsl::error::count(s.rows as u64, "row"),
                s.avoid_rows,
                s.rows - s.avoid_rows,
                sfsl::error::count(s.goals as u64, "goal"),
                sfsl::error::count(s.failures as u64, "failure"),
                t.elapsed().as_secs_f64()
            ));
            Ok(())
        }
        Some(Cmd::Bench { arena, json, steps, common }) => {
            let cfg = setup::load_config(common.config.as_deref(), common.no_noise)?;
            let arena = setup::load_arena(&arena, &cfg)?;
            let r = sfsl::bench::run(&arena, &cfg, steps, 5)?;
            if json {
                let text = serde_json::to_string(&r).map_err(|e| Error::io("stdout".as_ref(), "write", e.into()))?;
                out(&format!("{text}\n"))
            } else {
                out(&format!(
                    "simulation alone:        {:>12.0} control steps/s (median of {}, single thread)\n\
                     simulation + FSL:        {:>12.0} control steps/s\n",
                    r.sim_steps_per_s, r.repeats, r.learn_steps_per_s
                ))
            }
        }
        Some(Cmd::Teleop { arena, out, ws }) => {
            let path = out.unwrap_or_else(|| demo::new_recording_path("demos".as_ref()));
            Ok(tui::launch(ws.launch(arena, Some(path), Method::SFSL, false))?)
        }
        Some(Cmd::Train { arena, method, compare, controller, ws }) => {
            let mut l = ws.launch(arena, None, method, true);
            l.compare = compare;
            l.resume = controller;
            Ok(tui::launch(l)?)
        }
        Some(Cmd::Calibrate {
            space,
            budget,
            runs,
            seed,
            optimiser,
            noise_blocks,
            finalists,
            final_factor,
            arena,
            test_arena,
            out: dir,
            resume,
            common,
        }) => {
            let src = Sources {
                train: arena,
                tests: test_arena,
                demos: None,
                config: common.config.clone(),
                no_noise: common.no_noise,
            };
            let c = CalibrateArgs { space, budget, runs, seed, optimiser, noise_blocks, finalists, final_factor };
            calibrate(&c, &src, &dir, resume)
        }
        Some(Cmd::Sensitivity { space, runs, seed, step, arena, test_arena, out: dest, common }) => {
            if !(step > 0.0 && step <= 0.5) {
                return Err(sfsl::error::InputError::invalid(
                    "--step".as_ref(),
                    format!("must be within (0, 0.5], got {step}"),
                )
                .into());
            }
            if let Some(d) = &dest {
                sfsl::files::check_dir_target(d)?;
            }
            let space = sfsl::experiment::Space::load(&space)?;
            let src = Sources {
                train: arena,
                tests: test_arena,
                demos: None,
                config: common.config.clone(),
                no_noise: common.no_noise,
            };
            let inputs = Inputs::load(&src, true)?;
            let pb = progress_bar(1 + 2 * space.params.len() as u64, "sensitivity");
            let t = Instant::now();
            let s = sfsl::experiment::sensitivity(&inputs, &space, runs, seed, step, &|| pb.inc(1))?;
            pb.finish_and_clear();
            let title = match &common.config {
                Some(c) => format!("Around `{}`", c.display()),
                None => "Around the defaults".to_string(),
            };
            let table = report::sensitivity_table(&s, &title);
            if let Some(d) = &dest {
                let files = vec![
                    (
                        "sensitivity.md".to_string(),
                        format!("# sfsl sensitivity\n\n{table}\n![tornado](tornado.svg)\n").into_bytes(),
                    ),
                    ("sensitivity.json".to_string(), report::json_bytes(&d.join("sensitivity.json"), &s)?),
                    ("tornado.svg".to_string(), report::tornado(&s).map_err(ReportError::from)?.into_bytes()),
                ];
                report::write_dir(d, &files)?;
                note(&format!("wrote sensitivity.md, sensitivity.json and tornado.svg in {}", d.display()));
            }
            note(&format!(
                "{} points x 2 methods x {runs} runs in {:.1} s",
                1 + 2 * space.params.len(),
                t.elapsed().as_secs_f64()
            ));
            out(&table)
        }
        Some(Cmd::Test { controller, test_arena, runs, seed, json, common }) => {
            test(&controller, &test_arena, runs, seed, json.as_deref(), &common)
        }
        Some(Cmd::Diff { a, b }) => {
            let (ca, cb) = (SavedController::load(&a)?, SavedController::load(&b)?);
            out(&report::diff((&sfsl::error::path_label(&a), &ca), (&sfsl::error::path_label(&b), &cb)))
        }
        Some(Cmd::Export { controller, arena, format, out: path, webots_controller, route }) => {
            export(controller.as_deref(), arena.as_deref(), format, &path, &webots_controller, route)
        }
        Some(Cmd::Merge { dirs, out }) => merge(&dirs, &out),
        Some(Cmd::Arena { cmd: ArenaCmd::Check { arenas, common } }) => arena_check(&arenas, &common),
        Some(Cmd::Sweep { params, exp, runs, out: dest, cell_range, space, design }) => {
            if let Some(d) = &dest {
                sfsl::files::check_dir_target(d)?;
                say_replaces(d);
            }
            let methods = exp.methods_or(&[Method::SFSL, Method::FSL]);
            let inputs = exp.load(&methods)?;
            for w in inputs.arena_warnings() {
                note(&w);
            }
            let range = cell_range.map(|(a, b)| (a as usize, b as usize));
            let space = space.map(|p| sfsl::experiment::Space::load(&p)).transpose()?;
            let s = SweepArgs { params, methods, seed: exp.seed, runs, dest, cell_range: range, space, design };
            sweep(&inputs, s)
        }
        None if cli.batch.batch => batch(cli.batch),
        None => {
            let e = cli.batch.exp;
            if e.methods.is_some() {
                return Err(sfsl::error::InputError::invalid(
                    "--methods".as_ref(),
                    "needs --batch (the workbench picks its method with `m`, or `sfsl train --method`)",
                )
                .into());
            }
            let demos = e.demos.unwrap_or_else(|| setup::DEFAULT_DEMOS.into());
            let ws = Workbench { demos, seed: e.seed, test_arena: e.test_arena, common: e.common };
            Ok(tui::launch(ws.launch(e.arena, Some(demo::new_recording_path("demos".as_ref())), Method::SFSL, false))?)
        }
    }
}

/// A progress bar on stderr when it is a terminal, nothing otherwise.
fn progress_bar(total: u64, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, eta {eta}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

fn batch(a: BatchArgs) -> Result<(), CliError> {
    if let Some(p) = &a.json {
        sfsl::files::check_file_target(p)?;
    }
    if let Some(d) = &a.out {
        sfsl::files::check_dir_target(d)?;
        say_replaces(d);
    }
    let methods = a.exp.methods_or(&Method::DEFAULT);
    let inputs = a.exp.load(&methods)?;
    for w in inputs.arena_warnings() {
        note(&w);
    }
    let exp = inputs.experiment(inputs.cfg.clone(), None);
    let (first, runs) = match a.run_range {
        Some((s, e)) => (s, e - s),
        None => (0, a.runs),
    };
    let t = Instant::now();
    let pb = progress_bar(u64::from(runs) * methods.len() as u64, "batch");
    let keep = Keep {
        report: a.out.is_some(),
        controllers: if a.out.is_some() { a.save_controllers.into() } else { SaveControllers::None },
    };
    let result = run_batch(&exp, &methods, a.exp.seed, first, runs, keep, &|| pb.inc(1))?;
    pb.finish_and_clear();
    let elapsed = t.elapsed().as_secs_f64();
    let report = Report::new(&exp, &result, &inputs.labels);
    if let Some(path) = &a.json {
        write_json(path, &report.compact_json())?;
    }
    if let Some(dir) = &a.out {
        let tests: Vec<&Arena> = inputs.tests.iter().map(|a| a.as_ref()).collect();
        let files = write_report_dir(dir, &report, &tests, controller_files(&result))?;
        note(&format!("wrote {} in {}", report::listing(&files), dir.display()));
    }
    out(&report::table(&report))?;
    if a.routes {
        out(&report::route_table(&result))?;
    }
    note(&format!(
        "{} runs of {} methods in {:.2} s on {} threads",
        runs,
        methods.len(),
        elapsed,
        rayon::current_num_threads()
    ));
    Ok(())
}

/// `sfsl test`: the batch's greedy test of a saved controller.
fn test(
    path: &std::path::Path,
    arenas: &[PathBuf],
    runs: u32,
    seed: Option<u64>,
    json: Option<&std::path::Path>,
    common: &Common,
) -> Result<(), CliError> {
    if let Some(p) = json {
        sfsl::files::check_file_target(p)?;
    }
    let saved = SavedController::load(path)?;
    let cfg = setup::load_config(common.config.as_deref(), common.no_noise)?;
    let paths = setup::test_paths(arenas);
    let tests = setup::load_tests(&paths, &cfg, true)?;
    let first = seed.unwrap_or(saved.seed);
    let seeds: Vec<u64> = (0..runs).map(|i| sfsl::experiment::run_seed(first, i)).collect();
    let rep = TestReport::of(&sfsl::error::path_label(path), &saved, &tests, &cfg, &seeds);
    if let Some(p) = json {
        write_json(p, &rep)?;
    }
    out(&rep.text())
}

/// `sfsl arena check`: every arena is read first (a bad file is exit 2 before any
/// report), then each is reported; a narrow passage not declared is exit 1.
fn arena_check(paths: &[PathBuf], common: &Common) -> Result<(), CliError> {
    let cfg = setup::load_config(common.config.as_deref(), common.no_noise)?;
    let arenas = paths.iter().map(|p| setup::load_arena(p, &cfg)).collect::<Result<Vec<_>, _>>()?;
    let labels: Vec<String> = paths.iter().map(sfsl::error::path_label).collect();
    let (text, failed) = report::arena_check(&labels, &arenas, cfg.robot.radius_cm);
    out(&text)?;
    if failed.is_empty() { Ok(()) } else { Err(CliError::Finding(format!("narrow passages in {}", failed.join(", ")))) }
}

/// `sfsl export`: a controller as C, or an arena as a Webots world.
fn export(
    controller: Option<&std::path::Path>,
    arena: Option<&std::path::Path>,
    format: ExportFormat,
    path: &std::path::Path,
    webots: &str,
    route: usize,
) -> Result<(), CliError> {
    sfsl::files::check_file_target(path)?;
    let text = match (format, controller, arena) {
        (ExportFormat::C, Some(c), _) => {
            let saved = SavedController::load(c)?;
            sfsl::export::c::source(&saved, &sfsl::error::path_label(c))
        }
        (ExportFormat::Wbt, _, Some(a)) => {
            let cfg = sfsl::config::Config::default();
            let arena = setup::load_arena(a, &cfg)?;
            let n = arena.routes.len();
            if route == 0 || (route > n && !(route == 1 && n == 0)) {
                return Err(sfsl::error::InputError::invalid(
                    "--route".as_ref(),
                    format!(
                        "{} has {}: give a route from 1 to {n}, got {route}",
                        arena.name,
                        sfsl::error::count(n as u64, "route")
                    ),
                )
                .into());
            }
            sfsl::export::wbt::world_of_route(&arena, route - 1, webots, cfg.robot.radius_cm)
        }
        (ExportFormat::C, None, _) => {
            return Err(sfsl::error::InputError::invalid(
                "--format c".as_ref(),
                "exports a controller: give --controller FILE",
            )
            .into());
        }
        (ExportFormat::Wbt, _, None) => {
            return Err(sfsl::error::InputError::invalid(
                "--format wbt".as_ref(),
                "exports an arena: give --arena PATH",
            )
            .into());
        }
    };
    sfsl::files::write_atomic(path, text.as_bytes())?;
    note(&format!("wrote {}", path.display()));
    Ok(())
}

fn merge(dirs: &[PathBuf], dest: &std::path::Path) -> Result<(), CliError> {
    if dirs.first().is_some_and(|d| d.join("sweep.json").exists() && !d.join("results.json").exists()) {
        let s = report::merge_sweeps(dirs, dest)?;
        note(&format!("merged {} sweep slices ({} cells) in {}", dirs.len(), s.cells.len(), dest.display()));
        out(&report::sweep_table(&s.params(), &s.cells, s.runs))?;
        return out(&report::best_cell(&s)?.map_or(String::new(), |(line, _)| line));
    }
    let (report, files) = report::merge_into(dirs, dest)?;
    note(&format!(
        "merged {} slices ({} runs): wrote {} in {}",
        dirs.len(),
        report.runs,
        report::listing(&files),
        dest.display()
    ));
    out(&report::table(&report))
}

/// What `sfsl sweep` runs.
struct SweepArgs {
    params: Vec<Param>,
    methods: Vec<Method>,
    seed: u64,
    runs: u32,
    dest: Option<PathBuf>,
    cell_range: Option<(usize, usize)>,
    space: Option<sfsl::experiment::Space>,
    design: Option<u32>,
}

fn sweep(inputs: &Inputs, a: SweepArgs) -> Result<(), CliError> {
    let (params, design) = match (&a.space, a.design) {
        (Some(space), Some(n)) => {
            let params: Vec<Param> = space
                .params
                .iter()
                .map(|p| Param { name: p.key.clone(), key: p.key.clone(), values: Vec::new() })
                .collect();
            let cells = space.design(n, a.seed);
            (params, Some(cells))
        }
        _ => (a.params.clone(), None),
    };
    let methods = &a.methods;
    let spec = SweepSpec {
        inputs,
        params: &params,
        methods,
        seed: a.seed,
        runs: a.runs,
        cell_range: a.cell_range,
        design: design.clone(),
    };
    let t = Instant::now();
    let (cells, cannot) = spec.to_run()?;
    if cannot > 0 {
        note(&format!(
            "{cannot} of the {} design points here not run (rows of -): no start and goal fit the arena with their clearance and distance",
            cells + cannot
        ));
    }
    let pb = progress_bar((cells * methods.len()) as u64 * u64::from(a.runs), "sweep");
    let mut grid = Vec::new();
    run_sweep(&spec, &|| pb.inc(1), &mut |values, run| {
        grid.push(match run {
            CellRun::Ran(exp, b) => report::SweepCell::new(values, exp, b, &inputs.labels),
            CellRun::CannotStart => report::SweepCell::cannot_start(values, methods),
        });
    })?;
    pb.finish_and_clear();
    let table = report::sweep_table(&params, &grid, a.runs);
    let mut file = report::SweepFile::new(
        &params,
        methods,
        a.runs,
        a.seed,
        a.cell_range.map_or(0, |r| r.0),
        grid,
        inputs.cfg.clone(),
    );
    if let Some(d) = &design {
        file.grid_cells = d.len();
        file.design = Some(format!("sobol {} seed {}", d.len(), a.seed));
    }
    file.space = a.space.clone();
    let best = report::best_cell(&file)?.map_or(String::new(), |(line, _)| line);
    if let Some(dir) = &a.dest {
        let files = report::write_sweep_dir(dir, &file)?;
        note(&format!("wrote {} in {}", report::listing(&files), dir.display()));
    }
    out(&table)?;
    out(&best)?;
    note(&format!("{cells} cells x {} methods x {} runs in {:.2} s", methods.len(), a.runs, t.elapsed().as_secs_f64()));
    Ok(())
}

/// The numbers of `sfsl calibrate`.
struct CalibrateArgs {
    space: PathBuf,
    budget: u32,
    runs: u32,
    seed: u64,
    optimiser: OptimiserArg,
    noise_blocks: u32,
    finalists: u32,
    final_factor: u32,
}

/// `sfsl calibrate`: the search, saved after every evaluation to DIR/calibration.json,
/// then the directory's files. The command recorded in them leaves out `--resume` and
/// `--out`, so a resumed calibration writes what one that never stopped writes, wherever.
fn calibrate(a: &CalibrateArgs, src: &Sources, dir: &std::path::Path, resume: bool) -> Result<(), CliError> {
    use sfsl::experiment::{CalibrationSpec, CalibrationState, Optimiser, Space};
    sfsl::files::check_dir_target(dir)?;
    let space = Space::load(&a.space)?;
    let inputs = Inputs::load(src, false)?;
    for w in inputs.arena_warnings() {
        note(&w);
    }
    let optimiser = match a.optimiser {
        OptimiserArg::Cmaes => Optimiser::Cmaes,
        OptimiserArg::NelderMead => Optimiser::NelderMead,
    };
    let spec = CalibrationSpec {
        inputs: &inputs,
        space: &space,
        runs: a.runs,
        seed: a.seed,
        budget: a.budget as usize,
        optimiser,
        noise_blocks: a.noise_blocks as usize,
        finalists: a.finalists as usize,
        final_factor: a.final_factor,
    };
    spec.check()?;
    let state_path = dir.join(report::CALIBRATION_STATE);
    let saved: Option<CalibrationState> = if resume {
        let text = sfsl::files::read_text_with_limit(&state_path, report::MAX_RESULTS_BYTES)?;
        Some(serde_json::from_str(&text).map_err(|e| {
            sfsl::error::InputError::at_line(&state_path, e.line(), format!("not a calibration state: {e}"))
        })?)
    } else {
        None
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "create", e))?;
    let mut command = format!(
        "sfsl calibrate --space {} --budget {} --runs {} --seed {} --optimiser {}",
        a.space.display(),
        a.budget,
        a.runs,
        a.seed,
        optimiser.name()
    );
    if (a.noise_blocks, a.finalists, a.final_factor) != (5, 5, 5) {
        command += &format!(
            " --noise-blocks {} --finalists {} --final-factor {}",
            a.noise_blocks, a.finalists, a.final_factor
        );
    }
    if src.train != std::path::Path::new("arenas/training.toml") {
        command += &format!(" --arena {}", src.train.display());
    }
    for t in &src.tests {
        command += &format!(" --test-arena {}", t.display());
    }
    if let Some(c) = &src.config {
        command += &format!(" --config {}", c.display());
    }
    if src.no_noise {
        command += " --no-noise";
    }
    let pb = progress_bar(spec.total() as u64, "calibrate");
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} evaluations, {elapsed} elapsed, eta {eta}",
    ) {
        pb.set_style(style.progress_chars("=> "));
    }
    let best = std::sync::Mutex::new(f64::INFINITY);
    let progress = |e: &sfsl::experiment::Evaluation| {
        if let Ok(mut b) = best.lock()
            && e.phase == sfsl::experiment::Phase::Search
            && e.terms.total < *b
        {
            *b = e.terms.total;
            pb.set_message(format!("calibrate (best J {:.3})", e.terms.total));
        }
        pb.inc(1);
    };
    let mut save = |s: &CalibrationState| -> Result<(), Error> {
        let bytes = serde_json::to_vec(s).map_err(|e| Error::io(&state_path, "write", e.into()))?;
        sfsl::files::write_atomic(&state_path, &bytes)
    };
    let t = Instant::now();
    let outcome = sfsl::experiment::calibrate(&spec, saved, &progress, &mut save)?;
    pb.finish_and_clear();
    let files = report::calibration_files(&space, &inputs.cfg, &outcome, &command)?;
    report::write_dir(dir, &files)?;
    let chosen = &outcome.state.evaluations[outcome.chosen];
    note(&format!(
        "wrote paper-fsl.toml, trace.csv, {}, convergence.svg and report.md in {} ({} evaluations in {:.1} s)",
        report::CALIBRATION_STATE,
        dir.display(),
        outcome.state.evaluations.len(),
        t.elapsed().as_secs_f64()
    ));
    let m = chosen.measured.as_ref();
    out(&format!(
        "chosen: evaluation {} (J {:.3} on {} runs): FSL LDI {}, Failure Rate 1 {}, Failure Rate 2 {}, distance {} cm (the paper: 37.6, 87.3, 2, 124.0)\n",
        chosen.index,
        chosen.terms.total,
        chosen.runs,
        m.map_or("-".into(), |m| format!("{:.1}", m.ldi)),
        m.map_or("-".into(), |m| format!("{:.1}", m.failure_rate_1)),
        m.map_or("-".into(), |m| format!("{:.1}", m.failure_rate_2)),
        m.and_then(|m| m.distance_cm).map_or("-".into(), |d| format!("{d:.1}")),
    ))
}
