//! Loading an experiment's inputs, with the checks that belong to the experiment rather
//! than to any one file: a test arena needs routes, supervised methods need avoid rows.
//! Every failure is an [`InputError`] naming the file.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::batch::Experiment;
use crate::config::Config;
use crate::control::Behaviour;
use crate::demo::{self, DemoRow};
use crate::error::InputError;
use crate::sim::Arena;

/// The test arenas used when none is given.
pub const DEFAULT_TESTS: [&str; 2] = ["arenas/test-1.toml", "arenas/test-2.toml"];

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
    pub train: String,
    pub tests: Vec<String>,
    pub demos: String,
    /// FNV-1a of the demonstration file's bytes.
    pub demos_hash: Option<u64>,
}

/// Where an experiment's inputs are, as the command line gives them.
#[derive(Debug, Clone)]
pub struct Sources {
    pub train: PathBuf,
    /// Empty: the default test arenas.
    pub tests: Vec<PathBuf>,
    pub demos: PathBuf,
    pub config: Option<PathBuf>,
    pub no_noise: bool,
}

/// The loaded inputs of an experiment: what `--batch` and `sweep` run on.
#[derive(Debug, Clone)]
pub struct Inputs {
    pub cfg: Config,
    pub train: Arc<Arena>,
    pub tests: Vec<Arc<Arena>>,
    pub demos_path: PathBuf,
    /// The demonstration rows (empty when no method is supervised).
    pub rows: Vec<DemoRow>,
    pub labels: Labels,
}

impl Inputs {
    /// Loads and checks everything; the demonstrations only when `supervised`.
    pub fn load(src: &Sources, supervised: bool) -> Result<Inputs, InputError> {
        let cfg = load_config(src.config.as_deref(), src.no_noise)?;
        let train = load_arena(&src.train, &cfg)?;
        let test_paths = test_paths(&src.tests);
        let tests = load_tests(&test_paths, &cfg, true)?;
        let demos_path = resolve(&src.demos);
        let rows = if supervised { load_demos(&demos_path)? } else { Vec::new() };
        let labels = Labels {
            train: src.train.display().to_string(),
            tests: test_paths.iter().map(|p| p.display().to_string()).collect(),
            demos: src.demos.display().to_string(),
            demos_hash: if supervised { file_hash(&demos_path) } else { None },
        };
        Ok(Inputs { cfg, train, tests, demos_path, rows, labels })
    }

    /// The experiment of these inputs with configuration `cfg` and demonstration `rows`
    /// (a sweep's cell changes both).
    pub fn experiment(&self, cfg: Config, rows: &[DemoRow]) -> Experiment {
        Experiment::new(cfg, self.train.clone(), self.tests.clone(), &self.demos_path, rows)
    }
}

/// FNV-1a of a file, for the report (None when it cannot be read).
pub fn file_hash(path: &Path) -> Option<u64> {
    std::fs::read(path).ok().map(|b| crate::sim::arena::fnv1a(&b))
}
