//! The flags several subcommands share, each stated once with its default: the model's
//! settings ([`Common`]), the training arena ([`TrainArena`]), the test arenas
//! ([`TestArenas`]), an experiment's inputs ([`ExpArgs`]), and the parsers of ranges
//! and method lists.

use clap::Args;
use std::path::PathBuf;

use sfsl::agent::{Method, parse_list};
use sfsl::config::Teacher;
use sfsl::error::{Error, ValueError};
use sfsl::experiment::{DEFAULT_TRAIN, Inputs, Sources};
use sfsl::files::{IoPath, Role};

use super::{CliError, inputs, io};

/// The model's settings: `--config` and `--no-noise`.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Model parameters (TOML; every key optional, unknown keys rejected).
    #[arg(long, value_name = "PATH")]
    pub config: Option<PathBuf>,
    /// Switch the IR sensor noise off.
    #[arg(long)]
    pub no_noise: bool,
}

impl Common {
    /// The configuration they give (the defaults, or `--config`; `--no-noise` applied).
    pub fn load(&self) -> Result<sfsl::config::Config, sfsl::error::InputError> {
        sfsl::experiment::load_config(self.config.as_deref(), self.no_noise)
    }

    /// Where an experiment's inputs are, with these settings.
    pub fn sources(&self, train: &TrainArena, tests: &TestArenas, demos: Option<PathBuf>) -> Sources {
        Sources {
            train: train.arena.clone(),
            tests: tests.test_arena.clone(),
            demos,
            config: self.config.clone(),
            no_noise: self.no_noise,
        }
    }

    /// `--config`, read.
    pub fn paths(&self) -> Vec<IoPath<'_>> {
        inputs("--config", &self.config)
    }
}

/// `--arena`: the training arena.
#[derive(Args, Debug, Clone)]
pub struct TrainArena {
    /// Training arena.
    #[arg(long, value_name = "PATH", default_value = DEFAULT_TRAIN)]
    pub arena: PathBuf,
}

impl TrainArena {
    /// `--arena`, read.
    pub fn paths(&self) -> Vec<IoPath<'_>> {
        vec![io("--arena", &self.arena, Role::Input)]
    }
}

/// `--test-arena`, repeated: the test arenas.
#[derive(Args, Debug, Clone)]
pub struct TestArenas {
    /// Test arena (repeat for several); default arenas/test-1.toml and arenas/test-2.toml.
    #[arg(long = "test-arena", value_name = "PATH")]
    pub test_arena: Vec<PathBuf>,
}

impl TestArenas {
    /// Every `--test-arena`, read.
    pub fn paths(&self) -> Vec<IoPath<'_>> {
        inputs("--test-arena", &self.test_arena)
    }
}

/// The world of a run: the training and test arenas and the model's settings.
#[derive(Args, Debug, Clone)]
pub struct Setup {
    #[command(flatten)]
    pub train: TrainArena,
    #[command(flatten)]
    pub tests: TestArenas,
    #[command(flatten)]
    pub common: Common,
}

impl Setup {
    /// Where an experiment's inputs are, with `demos`.
    pub fn sources(&self, demos: Option<PathBuf>) -> Sources {
        self.common.sources(&self.train, &self.tests, demos)
    }

    /// The arenas and `--config`, read.
    pub fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = self.train.paths();
        v.extend(self.tests.paths());
        v.extend(self.common.paths());
        v
    }
}

/// The inputs of an experiment, shared by `--batch` and `sweep`.
#[derive(Args, Debug)]
pub struct ExpArgs {
    #[command(flatten)]
    pub setup: Setup,
    /// One demonstration file for every run (the paper's one recording); default: each
    /// run records its own 1200 pairs from the scripted supervisor, with the run's seed.
    #[arg(long, value_name = "PATH")]
    pub demos: Option<PathBuf>,
    /// Who makes each run's demonstrations without --demos (`supervisor.teacher`):
    /// script, consistent, or a person-like careful, hasty, straight, one-sided.
    #[arg(long, value_name = "NAME", conflicts_with = "demos")]
    pub teacher: Option<Teacher>,
    /// Seed of the first run (run i uses seed + i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, value_name = "LIST", value_parser = parse_methods, help = methods_help())]
    pub methods: Option<MethodList>,
}

impl ExpArgs {
    /// The methods given, or `default`.
    pub fn methods_or(&self, default: &[Method]) -> Vec<Method> {
        self.methods.as_ref().map_or_else(|| default.to_vec(), |m| m.0.clone())
    }

    /// Loads and checks the inputs (the demonstrations when a method needs them).
    pub fn load(&self, methods: &[Method]) -> Result<Inputs, Error> {
        let mut inputs = Inputs::load(&self.setup.sources(self.demos.clone()), methods.iter().any(|m| m.supervised()))?;
        if let Some(t) = self.teacher {
            inputs.cfg.supervisor.teacher = t;
        }
        Ok(inputs)
    }

    /// Refuses a `--seed` whose runs (`runs` after it) would pass the largest seed
    /// (they once wrapped round to 0 without a word).
    pub fn check_seeds(&self, runs: u32) -> Result<(), CliError> {
        seeds_fit(self.seed, runs)
    }

    /// The inputs of an experiment, read.
    pub fn paths(&self) -> Vec<IoPath<'_>> {
        let mut v = self.setup.paths();
        v.extend(inputs("--demos", &self.demos));
        v
    }
}

/// Refuses a first seed `seed` whose `runs` runs (seeds `seed..seed + runs`) would pass
/// the largest seed.
pub fn seeds_fit(seed: u64, runs: u32) -> Result<(), CliError> {
    if seed.checked_add(u64::from(runs)).is_none() {
        return Err(super::bad_flag(
            "--seed",
            format!("{seed} with {runs} runs passes the largest seed, {}: choose a smaller first seed", u64::MAX),
        ));
    }
    Ok(())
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

/// `--run-range A..B`.
pub fn parse_range(s: &str) -> Result<(u32, u32), ValueError> {
    parse_span(s, "run", "0..10", 100_000)
}

/// `--cell-range A..B`.
pub fn parse_cell_range(s: &str) -> Result<(u32, u32), ValueError> {
    parse_span(s, "cell", "0..4", u32::MAX)
}

/// A comma-separated list of methods, as one flag value.
#[derive(Debug, Clone)]
pub struct MethodList(pub Vec<Method>);

fn parse_methods(s: &str) -> Result<MethodList, ValueError> {
    parse_list(s).map(MethodList)
}

/// The `--methods` help, from the registry (a new method appears without a line here).
fn methods_help() -> String {
    let names: Vec<&str> = Method::all().map(Method::name).collect();
    format!("Comma-separated methods ({}); default sfsl,fsl,lse,sfsl-p (sweep: sfsl,fsl)", names.join(", "))
}
