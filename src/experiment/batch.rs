//! The paper's experiment (Section 5, Table 1): for each method and each run, learn in
//! the training arena by the protocol, then test greedily on every route of every test
//! arena. Runs are independent given (seed, method, configuration) and go in parallel
//! (rayon); results are gathered in a fixed order, so the table and the JSON are the
//! same whatever the number of threads.

use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::episode::{EpisodeRecord, Learning, RouteResult, run_route};
use super::methods::Method;
use super::results::RunSummary;
use super::seeds::{rng_for, stream};
use crate::config::{Config, RowSelection};
use crate::control::Behaviour;
use crate::demo::file::DemoRow;
use crate::learn::Pair;
use crate::learn::fsl::N_CAND;
use crate::learn::init::{self, Counts};
use crate::learn::lse::{self, LseFit};
use crate::sim::Arena;

/// Rule 23, 0-based: the rule whose worths Fig. 10 plots.
pub const RULE_23: usize = 22;

/// Everything a run needs, shared by all runs.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub cfg: Arc<Config>,
    pub train: Arc<Arena>,
    pub tests: Vec<Arc<Arena>>,
    pub demos_path: PathBuf,
    /// The demonstration pairs used (avoid rows by default).
    pub pairs: Vec<Pair>,
    pub counts: Counts,
    pub lse: LseFit,
}

impl Experiment {
    /// Prepares the supervision (Fig. 5 counts and the least-squares fit) once.
    pub fn new(
        cfg: Arc<Config>,
        train: Arc<Arena>,
        tests: Vec<Arc<Arena>>,
        demos_path: &Path,
        rows: &[DemoRow],
    ) -> Experiment {
        let pairs: Vec<Pair> = rows
            .iter()
            .filter(|r| cfg.init.rows == RowSelection::All || r.mode == Behaviour::Avoid)
            .map(DemoRow::pair)
            .collect();
        let counts = init::count(&pairs, &cfg.fuzzy, cfg.init.top_rules);
        let lse = lse::fit(&pairs, &cfg.fuzzy, cfg.lse.svd_cutoff);
        Experiment { cfg, train, tests, demos_path: demos_path.to_path_buf(), pairs, counts, lse }
    }
}

/// The result of one run of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub summary: RunSummary,
    pub episodes: Vec<EpisodeRecord>,
    pub tests: Vec<RouteResult>,
    /// Rule 23's worths after each learning step (only when traced).
    pub rule23: Vec<[f64; N_CAND]>,
}

/// Runs one method once with `seed`; `trace` records rule 23's worths.
pub fn run_one(exp: &Experiment, method: Method, seed: u64, trace: bool) -> RunResult {
    let mut rng = rng_for(seed, &[stream::INIT]);
    let policy = method.initial_policy(&exp.cfg, &exp.counts, &exp.lse, &mut rng);
    let (policy, learned) = if method.learns() {
        let mut l = Learning::new(exp.train.clone(), exp.cfg.clone(), policy, seed);
        let mut trace_rows = Vec::new();
        if trace {
            trace_rows.push(*l.runner.policy.worths().map_or(&[0.0; N_CAND], |w| w.rule(RULE_23)));
        }
        while let Some((info, _)) = l.step() {
            if trace
                && info.learned
                && let Some(w) = l.runner.policy.worths()
            {
                trace_rows.push(*w.rule(RULE_23));
            }
        }
        let learned = (l.ldi(), l.total_failures, l.early_failures, l.records.clone(), trace_rows);
        (l.runner.policy.to_greedy(), Some(learned))
    } else {
        (policy, None)
    };
    let mut tests = Vec::new();
    for (ai, arena) in exp.tests.iter().enumerate() {
        for r in 0..arena.routes.len() {
            tests.push(run_route(arena.clone(), exp.cfg.clone(), policy.clone(), r, seed, ai as u64));
        }
    }
    let reached: Vec<&RouteResult> = tests.iter().filter(|t| t.reached).collect();
    let test_distance_cm = if reached.is_empty() {
        None
    } else {
        Some(reached.iter().map(|t| t.distance_cm).sum::<f64>() / reached.len() as f64)
    };
    let (ldi, train_failures, early_failures, episodes, rule23) = match learned {
        Some((a, b, c, d, e)) => (Some(a), Some(b), Some(c), d, e),
        None => (None, None, None, Vec::new(), Vec::new()),
    };
    RunResult {
        summary: RunSummary {
            seed,
            ldi,
            train_failures,
            early_failures,
            test_failures: tests.iter().map(|t| t.failures).sum(),
            test_reached: reached.len() as u32,
            test_routes: tests.len() as u32,
            test_distance_cm,
        },
        episodes,
        tests,
        rule23,
    }
}

/// All runs of one method.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodResult {
    pub method: Method,
    pub runs: Vec<RunResult>,
}

/// A whole batch.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchResult {
    pub seed: u64,
    /// Index of the first run (non-zero for a slice).
    pub first_run: u32,
    pub runs: u32,
    pub methods: Vec<MethodResult>,
}

/// The seed of run `i` of a batch with base `seed`.
pub fn run_seed(seed: u64, i: u32) -> u64 {
    seed.wrapping_add(u64::from(i))
}

/// Runs `methods` for runs `first..first + runs`, in parallel, in a fixed order.
/// `trace_first` records rule 23's worths in run 0 of each learning method.
/// `progress` is called once per finished run.
pub fn run_batch(
    exp: &Experiment,
    methods: &[Method],
    seed: u64,
    first: u32,
    runs: u32,
    trace_first: bool,
    progress: &(dyn Fn() + Sync),
) -> BatchResult {
    let jobs: Vec<(usize, u32)> = (0..methods.len()).flat_map(|m| (first..first + runs).map(move |r| (m, r))).collect();
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(m, r)| {
            let out = run_one(exp, methods[m], run_seed(seed, r), trace_first && r == 0 && methods[m].learns());
            progress();
            out
        })
        .collect();
    let mut it = results.into_iter();
    let methods = methods
        .iter()
        .map(|&method| MethodResult { method, runs: it.by_ref().take(runs as usize).collect() })
        .collect();
    BatchResult { seed, first_run: first, runs, methods }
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
