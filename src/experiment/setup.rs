//! Loading an experiment's inputs, with the checks that belong to the experiment rather
//! than to any one file: a test arena needs routes, supervised methods need avoid rows.
//! Every failure is an [`InputError`] naming the file.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::batch::Experiment;
use crate::config::Config;
use crate::control::behaviour::Behaviour;
use crate::demo::{self, DemoRow};
use crate::error::InputError;
use crate::sim::Arena;

/// The training arena used when none is given.
pub const DEFAULT_TRAIN: &str = "arenas/training.toml";
/// The test arenas used when none is given.
pub const DEFAULT_TESTS: [&str; 2] = ["arenas/test-1.toml", "arenas/test-2.toml"];
/// The shipped recording: what the workbench learns from when a recording has none, and
/// what `--batch --demos demos/training.csv` gives every run.
pub const DEFAULT_DEMOS: &str = "demos/training.csv";

/// A path as given, or, when it is relative and missing from the working directory,
/// the same path in the source checkout the program was built from (so `cargo run`
/// works from any directory of it).
pub fn resolve(p: &Path) -> PathBuf {
    if p.is_relative() && !p.exists() {
        let alt = Path::new(env!("CARGO_MANIFEST_DIR")).join(p);
        if alt.exists() {
            return alt;
        }
    }
    p.to_path_buf()
}

/// The given test arenas, or the default ones.
pub fn test_paths(given: &[PathBuf]) -> Vec<PathBuf> {
    if given.is_empty() { DEFAULT_TESTS.iter().map(PathBuf::from).collect() } else { given.to_vec() }
}

/// The configuration of `--config` (or the defaults), with `--no-noise` applied.
pub fn load_config(path: Option<&Path>, no_noise: bool) -> Result<Config, InputError> {
    let mut cfg = match path {
        Some(p) => Config::load(p)?,
        None => Config::default(),
    };
    if no_noise {
        cfg.sensors.noise = false;
    }
    Ok(cfg)
}

/// An arena for the robot of `cfg`.
pub fn load_arena(path: &Path, cfg: &Config) -> Result<Arc<Arena>, InputError> {
    Ok(Arc::new(Arena::load(&resolve(path), cfg.robot.radius_cm)?))
}

/// Test arenas; with `need_routes`, each must have at least one route.
pub fn load_tests(paths: &[PathBuf], cfg: &Config, need_routes: bool) -> Result<Vec<Arc<Arena>>, InputError> {
    let mut out = Vec::new();
    for p in paths {
        let a = load_arena(p, cfg)?;
        if need_routes && a.routes.is_empty() {
            return Err(InputError::invalid(&a.source, "a test arena needs at least one [[route]]"));
        }
        out.push(a);
    }
    Ok(out)
}

/// A demonstration file that has pairs to learn from.
pub fn load_demos(path: &Path) -> Result<Vec<DemoRow>, InputError> {
    let rows = demo::read(path)?;
    if !rows.iter().any(|r| r.mode == Behaviour::Avoid) {
        return Err(InputError::invalid(path, "no demonstration pairs (avoid rows) to learn from"));
    }
    Ok(rows)
}

/// How the inputs were named on the command line (for the report).
#[derive(Debug, Clone)]
pub struct Labels {
    /// How the training arena was named.
    pub train: String,
    /// How each test arena was named.
    pub tests: Vec<String>,
    /// The demonstration file as given; None: each run's own (the scripted supervisor).
    pub demos: Option<String>,
    /// FNV-1a of the demonstration file's bytes.
    pub demos_hash: Option<u64>,
}

/// Where an experiment's inputs are, as the command line gives them.
#[derive(Debug, Clone)]
pub struct Sources {
    /// The training arena's file.
    pub train: PathBuf,
    /// Empty: the default test arenas.
    pub tests: Vec<PathBuf>,
    /// One demonstration file for every run; None: each run records its own.
    pub demos: Option<PathBuf>,
    /// The configuration file, if any.
    pub config: Option<PathBuf>,
    /// Switch the IR sensor noise off.
    pub no_noise: bool,
}

/// The loaded inputs of an experiment: what `--batch` and `sweep` run on.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// The checked configuration.
    pub cfg: Config,
    /// The training arena.
    pub train: Arc<Arena>,
    /// The test arenas.
    pub tests: Vec<Arc<Arena>>,
    /// The demonstration file and its rows (rows empty when no method is supervised);
    /// None: each run records its own.
    pub demos: Option<(PathBuf, Vec<DemoRow>)>,
    /// How the inputs were named, for reports.
    pub labels: Labels,
    /// What the demonstration file says it was recorded in (its first line), if it says.
    pub demos_stamp: Option<crate::demo::Stamp>,
}

impl Inputs {
    /// The shipped training arena and the one test arena `test` (a path in the
    /// repository), each run's own demonstrations, the defaults: the library's tests'.
    #[cfg(test)]
    pub(crate) fn for_tests(test: &str) -> Inputs {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let src = Sources {
            train: root.join("arenas/training.toml"),
            tests: vec![root.join(test)],
            demos: None,
            config: None,
            no_noise: false,
        };
        Inputs::load(&src, true).expect("the shipped arenas load")
    }

    /// Loads and checks everything; the demonstrations only when `supervised`.
    pub fn load(src: &Sources, supervised: bool) -> Result<Inputs, InputError> {
        let cfg = load_config(src.config.as_deref(), src.no_noise)?;
        let train = load_arena(&src.train, &cfg)?;
        let test_paths = test_paths(&src.tests);
        let tests = load_tests(&test_paths, &cfg, true)?;
        let demos = match &src.demos {
            Some(given) => {
                let path = resolve(given);
                let rows = if supervised { load_demos(&path)? } else { Vec::new() };
                Some((path, rows))
            }
            None => None,
        };
        let labels = Labels {
            train: crate::error::path_label(&src.train),
            tests: test_paths.iter().map(crate::error::path_label).collect(),
            demos: src.demos.as_ref().map(crate::error::path_label),
            demos_hash: match &demos {
                Some((path, _)) if supervised => file_hash(path),
                _ => None,
            },
        };
        let demos_stamp = demos.as_ref().and_then(|(p, _)| crate::demo::stamp_of(p));
        Ok(Inputs { cfg, train, tests, demos, labels, demos_stamp })
    }

    /// The experiment of these inputs with configuration `cfg`, and, with `pairs`, only
    /// the first that many demonstration pairs of each run (a sweep's cell changes both).
    pub fn experiment(&self, cfg: Config, pairs: Option<usize>) -> Experiment {
        match &self.demos {
            Some((path, rows)) => self.experiment_on(cfg, pairs, path, rows),
            None => self.experiment_per_run(cfg, pairs),
        }
    }

    /// The experiment on the demonstration file at `path` (its `rows`), whatever
    /// `--demos` gave: a sweep's `source=FILE` cell.
    pub fn experiment_on(&self, cfg: Config, pairs: Option<usize>, path: &Path, rows: &[DemoRow]) -> Experiment {
        let rows = match pairs {
            Some(n) => demo::first_pairs(rows, n),
            None => rows.to_vec(),
        };
        Experiment::new(cfg, self.train.clone(), self.tests.clone(), path, &rows)
    }

    /// The experiment where each run records its own demonstrations from the
    /// configuration's teacher (its default number of pairs unless `pairs`).
    pub fn experiment_per_run(&self, cfg: Config, pairs: Option<usize>) -> Experiment {
        let pairs = pairs.unwrap_or(cfg.supervisor.teacher.default_pairs());
        Experiment::per_run(cfg, self.train.clone(), self.tests.clone(), pairs)
    }
}

/// FNV-1a of a file, for the report (None when it cannot be read).
pub fn file_hash(path: &Path) -> Option<u64> {
    std::fs::read(path).ok().map(|b| crate::files::fnv1a(&b))
}
