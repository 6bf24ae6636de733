//! The paper's experiment (Section 5, Table 1): for each method and each run, learn in
//! the training arena by the protocol, then test greedily on every route of every test
//! arena. Runs are independent given (seed, method, configuration) and go in parallel
//! (rayon); results are gathered in a fixed order, so the table and the JSON are the
//! same whatever the number of threads.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::protocol::{EpisodeRecord, Learning, RouteResult, TestSummary, run_tests};
use super::sampled::Sampled;
use super::saved::SavedController;
use crate::agent::{Agent, Method};
use crate::config::Config;
use crate::control::fuzzy::RULE_23;
use crate::demo::DemoRow;
use crate::error::InputError;
use crate::learn::Supervision;
use crate::learn::fsl::N_CAND;
use crate::seeds::{rng_for, stream};
use crate::sim::Arena;
use crate::task::Env;

/// Pairs the scripted supervisor records for each run by default: the paper's 1200 (a
/// person-like teacher records fewer: [`crate::config::Teacher::default_pairs`]).
pub const PER_RUN_PAIRS: usize = 1200;

/// The batch's runs per method when `--runs` is not given (and what the workbench's `c`
/// tests a recording on, so that it says what the batch says).
pub const DEFAULT_RUNS: u32 = 30;

/// Where each run's demonstrations come from.
#[derive(Debug, Clone)]
pub enum Demos {
    /// One demonstration file for every run (`--demos FILE`): the paper's situation, one
    /// person and one recording. Its counts and fit are made once.
    File {
        /// The file.
        path: PathBuf,
        /// Its counts and fit.
        supervision: Arc<Supervision>,
    },
    /// Each run its own (the default): the scripted supervisor drives in the training
    /// arena with the run's seed until `pairs` avoid rows are recorded, so that a run is a
    /// new supervisor and a new learner. The first N pairs of a longer drive are exactly
    /// the drive that stops at N, so `pairs` is also the sweep's `demos=N`.
    PerRun {
        /// Avoid rows each run records.
        pairs: usize,
    },
}

impl Demos {
    /// The demonstrations of the run with seed `seed`, and their counts and fit.
    pub fn supervision(&self, train: &Arc<Arena>, cfg: &Config, seed: u64) -> Result<Cow<'_, Supervision>, InputError> {
        match self {
            Demos::File { supervision, .. } => Ok(Cow::Borrowed(supervision.as_ref())),
            Demos::PerRun { pairs } => {
                let mut rows = Vec::new();
                crate::demo::drive_teacher(train.clone(), cfg, *pairs, seed, |r| {
                    rows.push(*r);
                    Ok(())
                })
                .map_err(|e| match e {
                    crate::error::Error::Input(i) => i,
                    other => InputError::invalid(&train.source, other.to_string()),
                })?;
                Ok(Cow::Owned(crate::demo::supervision(&rows, cfg)))
            }
        }
    }
}

/// Everything a run needs, shared by all runs.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The model's parameters.
    pub cfg: Config,
    /// The training arena.
    pub train: Arc<Arena>,
    /// The test arenas of the greedy test phase.
    pub tests: Vec<Arc<Arena>>,
    /// Where each run's demonstrations come from.
    pub demos: Demos,
    /// The supervision of the unsupervised methods (no pairs), made once.
    none: Arc<Supervision>,
}

impl Experiment {
    /// An experiment on one demonstration file's `rows` (Fig. 5's counts and the
    /// least-squares fit are made once for every run).
    pub fn new(
        cfg: Config,
        train: Arc<Arena>,
        tests: Vec<Arc<Arena>>,
        demos_path: &Path,
        rows: &[DemoRow],
    ) -> Experiment {
        let supervision = Arc::new(crate::demo::supervision(rows, &cfg));
        let demos = Demos::File { path: demos_path.to_path_buf(), supervision };
        Experiment::with_demos(cfg, train, tests, demos)
    }

    /// An experiment where every run records its own `pairs` demonstrations.
    pub fn per_run(cfg: Config, train: Arc<Arena>, tests: Vec<Arc<Arena>>, pairs: usize) -> Experiment {
        Experiment::with_demos(cfg, train, tests, Demos::PerRun { pairs })
    }

    fn with_demos(cfg: Config, train: Arc<Arena>, tests: Vec<Arc<Arena>>, demos: Demos) -> Experiment {
        let none = Arc::new(Supervision::none(&cfg));
        Experiment { cfg, train, tests, demos, none }
    }

    /// What run `seed` of `method` learns from: its demonstrations for a supervised
    /// method, none otherwise (and then none are recorded).
    pub fn supervision(&self, method: Method, seed: u64) -> Result<Cow<'_, Supervision>, InputError> {
        if method.supervised() {
            self.demos.supervision(&self.train, &self.cfg, seed)
        } else {
            Ok(Cow::Borrowed(self.none.as_ref()))
        }
    }
}

/// The metrics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// The run's seed.
    pub seed: u64,
    /// Learning Duration Index; None for methods without learning.
    pub ldi: Option<u32>,
    /// Failure Rate 1: failures during learning.
    pub train_failures: Option<u32>,
    /// Failures of the first `protocol.early_episodes` learning episodes.
    pub early_failures: Option<u32>,
    /// Failure Rate 2: failures in the greedy test runs.
    pub test_failures: u32,
    /// Test routes that reached their goal.
    pub test_reached: u32,
    /// Test routes driven.
    pub test_routes: u32,
    /// Mean traversed distance of the reached test routes.
    pub test_distance_cm: Option<f64>,
    /// The missed test routes by cause ([`super::Miss`]).
    #[serde(default)]
    pub missed: super::missed::MissCounts,
}

/// Table 1's means over a method's runs (null where no run has the metric): the one
/// statement of them, for the table, `results.json`, the calibration and Python's protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeanRecord {
    /// Mean LDI.
    pub ldi: Option<f64>,
    /// Mean Failure Rate 1.
    pub train_failures: Option<f64>,
    /// Mean failures of the first ten episodes.
    pub early_failures: Option<f64>,
    /// Mean Failure Rate 2.
    pub test_failures: Option<f64>,
    /// Mean routes reached.
    pub test_reached: Option<f64>,
    /// Mean traversed distance of the reached routes, cm.
    pub test_distance_cm: Option<f64>,
}

/// The means of `runs`: each metric over the runs that have it.
pub fn means<'a>(runs: impl IntoIterator<Item = &'a RunSummary> + Clone) -> MeanRecord {
    let m = |f: &dyn Fn(&RunSummary) -> Option<f64>| {
        let v: Vec<f64> = runs.clone().into_iter().filter_map(f).collect();
        if v.is_empty() { None } else { Some(crate::stats::mean(&v)) }
    };
    MeanRecord {
        ldi: m(&|r| r.ldi.map(f64::from)),
        train_failures: m(&|r| r.train_failures.map(f64::from)),
        early_failures: m(&|r| r.early_failures.map(f64::from)),
        test_failures: m(&|r| Some(f64::from(r.test_failures))),
        test_reached: m(&|r| Some(f64::from(r.test_reached))),
        test_distance_cm: m(&|r| r.test_distance_cm),
    }
}

/// The result of one run of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The run's metrics.
    pub summary: RunSummary,
    /// Per-episode records (kept for reports, empty for a summary).
    pub episodes: Vec<EpisodeRecord>,
    /// The test routes (their paths only when kept for figures).
    pub tests: Vec<RouteResult>,
    /// Rule 23's worths at learning steps (the step and the 13 worths; only when traced,
    /// thinned evenly beyond [`TRACE_ROWS`]).
    pub rule23: Vec<(u64, [f64; N_CAND])>,
    /// The learned controller as a file keeps it (only when asked for).
    pub controller: Option<Box<SavedController>>,
}

/// Most rows kept of a rule-23 trace (a default run has far fewer learning steps).
pub const TRACE_ROWS: usize = 1 << 16;

/// What a run keeps beyond its metrics: what the outputs asked for need, no more, so
/// that memory does not grow with `--runs` or `max_steps`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Detail {
    /// Per-episode records (the learning curves of a report).
    pub episodes: bool,
    /// Rule 23's worth trace (Fig. 10).
    pub trace: bool,
    /// The test routes' paths (Fig. 9).
    pub paths: bool,
    /// The controller, to be saved as a file.
    pub controller: bool,
}

impl Detail {
    /// Metrics only: the table and `--json`.
    pub const SUMMARY: Detail = Detail { episodes: false, trace: false, paths: false, controller: false };
    /// Everything: the run whose figures are drawn.
    pub const FULL: Detail = Detail { episodes: true, trace: true, paths: true, controller: true };
}

/// What learning left: the learned agent and the protocol's measures.
struct Learned {
    ldi: u32,
    train_failures: u32,
    early_failures: u32,
    episodes: Vec<EpisodeRecord>,
    trace: Vec<(u64, [f64; N_CAND])>,
    controller: Option<Box<SavedController>>,
}

/// The agent a run of `method` with run seed `seed` starts from (the batch and the
/// workbench's learning screen both start here).
pub fn initial_agent(method: Method, supervision: &Supervision, cfg: &Config, seed: u64) -> Box<dyn Agent> {
    let mut rng = rng_for(seed, &[stream::INIT]);
    method.build(supervision, cfg, &mut rng)
}

/// Runs one method once with `seed`, keeping `detail`. A run that cannot go on (no start
/// and goal could be drawn) is an error, never a result.
pub fn run_one(exp: &Experiment, method: Method, seed: u64, detail: Detail) -> Result<RunResult, InputError> {
    let supervision = exp.supervision(method, seed)?;
    run_with(exp, method, &supervision, seed, detail)
}

/// [`run_one`] with the run's supervision made already (the batch makes it once per run
/// for all its methods).
fn run_with(
    exp: &Experiment,
    method: Method,
    supervision: &Supervision,
    seed: u64,
    detail: Detail,
) -> Result<RunResult, InputError> {
    let trace = detail.trace;
    let agent = initial_agent(method, supervision, &exp.cfg, seed);
    let start = agent.worths().cloned();
    let save = |l: Option<&Learning>, agent: &dyn Agent| {
        if !detail.controller {
            return Ok(None);
        }
        let saved = SavedController::new(method, agent, start.as_ref(), l, &exp.cfg, &exp.train, seed)
            .map_err(|e| InputError::invalid("--config".as_ref(), e.0))?;
        Ok(saved.map(|s| Box::new(s.with_demonstrations(supervision.pairs.len(), &supervision.counts))))
    };
    let (agent, learned) = if method.learns() {
        let mut l = Learning::new(exp.train.clone(), &exp.cfg, agent, seed);
        let rule23 = |l: &Learning| *l.agent().worths().map_or(&[0.0; N_CAND], |w| w.rule(RULE_23));
        let mut rows = Sampled::new(TRACE_ROWS);
        if trace {
            rows.push(rule23(&l));
        }
        while let Some(o) = l.step() {
            if trace && o.learned {
                rows.push(rule23(&l));
            }
        }
        if let Some(e) = l.stuck_error() {
            return Err(e);
        }
        let learned = Learned {
            ldi: l.ldi(),
            train_failures: l.total_failures(),
            early_failures: l.early_failures(),
            episodes: if detail.episodes { l.records().to_vec() } else { Vec::new() },
            trace: rows.points(),
            controller: save(Some(&l), l.agent())?,
        };
        (l.into_agent(), Some(learned))
    } else {
        (agent, None)
    };
    let mut tests = run_tests(&exp.tests, &exp.cfg, agent.as_ref(), seed);
    if !detail.paths {
        for t in &mut tests {
            t.path = Vec::new();
        }
    }
    let t = TestSummary::of(&tests);
    let summary = RunSummary {
        seed,
        ldi: learned.as_ref().map(|l| l.ldi),
        train_failures: learned.as_ref().map(|l| l.train_failures),
        early_failures: learned.as_ref().map(|l| l.early_failures),
        test_failures: t.failures,
        test_reached: t.reached,
        test_routes: t.routes,
        test_distance_cm: t.mean_distance_cm,
        missed: t.missed,
    };
    let (episodes, rule23, controller) = match learned {
        Some(l) => (l.episodes, l.trace, l.controller),
        None => (Vec::new(), Vec::new(), save(None, agent.as_ref())?),
    };
    Ok(RunResult { summary, episodes, tests, rule23, controller })
}

/// One run of an agent made outside the batch (the Python protocol's): learning as
/// [`run_one`] runs it (the run seed's episode draws, the recovery after a failure, the
/// LDI stopping rule, the failures counted), then the greedy tests of `agent.greedy()`.
/// `stop` is asked after every step (an agent that failed says so); a run stopped so
/// returns None. With the summary, the control steps learning took.
pub fn run_agent(
    exp: &Experiment,
    agent: Box<dyn Agent>,
    seed: u64,
    stop: &dyn Fn() -> bool,
) -> Result<Option<(RunSummary, u64)>, InputError> {
    let mut l = Learning::new(exp.train.clone(), &exp.cfg, agent, seed);
    while l.step().is_some() {
        if stop() {
            return Ok(None);
        }
    }
    if let Some(e) = l.stuck_error() {
        return Err(e);
    }
    let (ldi, train_failures, early_failures) = (l.ldi(), l.total_failures(), l.early_failures());
    let steps = l.records().iter().map(|r| u64::from(r.steps)).sum();
    let agent = l.into_agent();
    let tests = run_tests(&exp.tests, &exp.cfg, agent.as_ref(), seed);
    if stop() {
        return Ok(None);
    }
    let t = TestSummary::of(&tests);
    Ok(Some((
        RunSummary {
            seed,
            ldi: Some(ldi),
            train_failures: Some(train_failures),
            early_failures: Some(early_failures),
            test_failures: t.failures,
            test_reached: t.reached,
            test_routes: t.routes,
            test_distance_cm: t.mean_distance_cm,
            missed: t.missed,
        },
        steps,
    )))
}

/// All runs of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    /// The method.
    pub method: Method,
    /// Its runs, in run order.
    pub runs: Vec<RunResult>,
}

/// A whole batch.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchResult {
    /// The batch's base seed (run i uses seed + i).
    pub seed: u64,
    /// Index of the first run (non-zero for a slice).
    pub first_run: u32,
    /// Runs per method.
    pub runs: u32,
    /// Every method's runs, in the order asked for.
    pub methods: Vec<MethodResult>,
}

/// The seed of run `i` of a batch with base `seed`.
pub fn run_seed(seed: u64, i: u32) -> u64 {
    seed.wrapping_add(u64::from(i))
}

/// Which runs of a batch keep their controller (`--save-controllers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "workbench", derive(clap::ValueEnum))]
pub enum SaveControllers {
    /// None.
    None,
    /// Run 0 of every method (seed = the batch's seed), the run whose figures are drawn.
    #[default]
    First,
    /// Every run.
    All,
}

/// What the runs of a batch keep beyond their metrics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Keep {
    /// What a report directory draws: every run's per-episode records, run 0's rule-23
    /// trace and test paths.
    pub report: bool,
    /// Which runs keep their controller.
    pub controllers: SaveControllers,
}

impl Keep {
    /// Metrics only: the table and `--json`.
    pub const SUMMARY: Keep = Keep { report: false, controllers: SaveControllers::None };

    /// What run `r` of `method` keeps.
    pub fn detail(&self, method: Method, r: u32) -> Detail {
        let mut d = match (self.report, r == 0) {
            (false, _) => Detail::SUMMARY,
            (true, true) => Detail { trace: method.learns(), controller: false, ..Detail::FULL },
            (true, false) => Detail { episodes: true, ..Detail::SUMMARY },
        };
        d.controller = match self.controllers {
            SaveControllers::None => false,
            SaveControllers::First => r == 0,
            SaveControllers::All => true,
        };
        d
    }
}

/// Runs `methods` for runs `first..first + runs`, in parallel, in a fixed order, keeping
/// what `keep` asks for (runs keep their metrics only otherwise). `progress` is called
/// once per finished run. The first run (in that order) that could not go on is the
/// error.
pub fn run_batch(
    exp: &Experiment,
    methods: &[Method],
    seed: u64,
    first: u32,
    runs: u32,
    keep: Keep,
    progress: &(dyn Fn() + Sync),
) -> Result<BatchResult, InputError> {
    Env::new(exp.train.clone(), &exp.cfg).check_room()?;
    // One job per run: its demonstrations (per run, a supervisor's drive) are made once
    // and shared by its supervised methods, which run as jobs of their own.
    let supervised = methods.iter().any(|m| m.supervised());
    let per_run: Vec<Vec<Result<RunResult, InputError>>> = (first..first + runs)
        .into_par_iter()
        .map(|r| {
            let s = run_seed(seed, r);
            let shared = if supervised { Some(exp.demos.supervision(&exp.train, &exp.cfg, s)) } else { None };
            // The methods of a run are jobs of their own too, so a thread that runs out
            // of runs takes another run's methods (runs learn for 100 to 500 episodes: with
            // a job per run the last, long one ran alone).
            methods
                .par_iter()
                .map(|&m| {
                    let out = match (&shared, m.supervised()) {
                        (Some(Ok(sup)), true) => run_with(exp, m, sup, s, keep.detail(m, r)),
                        (Some(Err(e)), true) => Err(e.clone()),
                        _ => run_with(exp, m, &exp.none, s, keep.detail(m, r)),
                    };
                    progress();
                    out
                })
                .collect()
        })
        .collect();
    // Method by method, run by run: the first run in that order that could not go on is
    // the error.
    let mut columns: Vec<Vec<RunResult>> = methods.iter().map(|_| Vec::with_capacity(runs as usize)).collect();
    let mut first_error: Option<(usize, usize, InputError)> = None;
    for (ri, row) in per_run.into_iter().enumerate() {
        for (mi, out) in row.into_iter().enumerate() {
            match out {
                Ok(res) => columns[mi].push(res),
                Err(e) if first_error.as_ref().is_none_or(|(m, r, _)| (mi, ri) < (*m, *r)) => {
                    first_error = Some((mi, ri, e))
                }
                Err(_) => {}
            }
        }
    }
    if let Some((_, _, e)) = first_error {
        return Err(e);
    }
    let methods = methods.iter().zip(columns).map(|(&method, runs)| MethodResult { method, runs }).collect();
    Ok(BatchResult { seed, first_run: first, runs, methods })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_seeds_are_consecutive() {
        assert_eq!(run_seed(1, 0), 1);
        assert_eq!(run_seed(1, 4), 5);
        assert_eq!(run_seed(u64::MAX, 1), 0);
    }
}
