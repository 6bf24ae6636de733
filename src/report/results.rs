//! The results of a batch as data: what `results.json` holds, what `report.md`, the
//! figures and the table are made from, and what `sfsl merge` combines. A run's record
//! depends only on (seed, method, configuration), so slices computed apart and merged
//! give the same bytes as one run of all the seeds.

use indexmap::IndexMap;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::agent::Method;
use crate::config::Config;
use crate::error::{InputError, ValueError};
use crate::experiment::setup::{Labels, load_arena};
use crate::experiment::{BatchResult, Demos, Experiment, MeanRecord, RunResult, RunSummary, means};
use crate::files::read_text_with_limit;
use crate::learn::fsl::N_CAND;
use crate::sim::Arena;

/// Points kept of the rule-23 worth trajectory.
pub const TRACE_POINTS: usize = 1500;

/// Per-episode series of one learning run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Failures per episode.
    pub failures: Vec<u32>,
    /// Steps per episode.
    pub steps: Vec<u32>,
}

/// One run in `results.json`: its metrics and its per-episode series.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    #[serde(flatten)]
    /// The run's metrics.
    pub summary: RunSummary,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Per-episode series (with `--out`).
    pub episodes: Option<Series>,
}

/// Rule 23's 13 worths over learning steps (downsampled), for Fig. 10.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// The learning step of each row.
    pub steps: Vec<u64>,
    /// Rule 23's 13 worths at that step.
    pub worths: Vec<[f64; N_CAND]>,
}

/// One greedy test route's path, for Fig. 9.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathRecord {
    /// The test arena's name.
    pub arena: String,
    /// The route's index (0-based).
    pub route: usize,
    /// Whether the goal was reached.
    pub reached: bool,
    /// Failures on the route.
    pub failures: u32,
    /// Traversed distance, cm.
    pub distance_cm: f64,
    /// Why the goal was missed (absent when reached).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub missed: Option<crate::experiment::missed::Miss>,
    /// The centre's path, one point per step.
    pub path: Vec<[f64; 2]>,
}

/// All runs of one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRecord {
    /// Every run, in run order.
    pub runs: Vec<RunRecord>,
    /// The means over the runs.
    pub mean: MeanRecord,
    /// From the batch's run 0, for learning methods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule23: Option<Trace>,
    /// From the batch's run 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_paths: Option<Vec<PathRecord>>,
}

/// An arena as the report names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArenaInfo {
    /// The arena's name.
    pub name: String,
    /// Its file, as given.
    pub path: String,
    /// FNV-1a of the file, hexadecimal.
    pub hash: String,
    /// Its test routes.
    pub routes: usize,
}

/// The demonstrations used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoInfo {
    /// `per-run`: each run's own, from the scripted supervisor driven with the run's seed
    /// in the training arena; `file`: one file for every run.
    pub mode: String,
    /// The file (mode `file`), or `scripted supervisor`.
    pub path: String,
    /// FNV-1a of the file (mode `file`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hash: Option<String>,
    /// Pairs each run learned from (for `per-run`, how many each run recorded).
    pub pairs: usize,
}

impl DemoInfo {
    /// Says where the demonstrations came from, in a few words.
    pub fn describe(&self) -> String {
        match self.hash.as_deref() {
            Some(h) => format!("one file for every run, `{}` (FNV-1a {h}), {} pairs", self.path, self.pairs),
            None => format!("each run its own: the scripted supervisor with the run's seed, {} pairs", self.pairs),
        }
    }
}

/// What the least-squares fit looked like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LseInfo {
    /// Singular values kept.
    pub rank: usize,
    /// Largest over smallest non-zero singular value.
    pub condition: f64,
    /// Root mean squared residual, degrees.
    pub rmse_deg: f64,
    /// The head-on rule: left and right demonstrations and the fitted consequent.
    pub head_on: crate::learn::lse::Inconsistency,
}

/// Everything a batch produced and was made from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The batch's base seed.
    pub seed: u64,
    /// Runs per method.
    pub runs: u32,
    /// The first run index of a slice (`--run-range`); absent for a batch from run 0, so
    /// that a merged report equals a whole one byte for byte.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_run: Option<u32>,
    /// Every method's runs and means, in the order run.
    pub methods: IndexMap<String, MethodRecord>,
    /// The configuration of the batch.
    pub config: Config,
    /// The training arena.
    pub train_arena: ArenaInfo,
    /// The test arenas.
    pub test_arenas: Vec<ArenaInfo>,
    /// Where the demonstrations came from, when a method is supervised.
    pub demos: Option<DemoInfo>,
    /// The least-squares fit of run 0's demonstrations (of the file's, for mode `file`).
    pub lse: Option<LseInfo>,
    /// The demonstrations as a controller on their own, when a supervised method ran and
    /// `init` or `lse` did not: both tested greedily each run, no learning
    /// ([`Report::set_teacher`]). Kept here, not recomputed, so that merged slices
    /// report what the whole batch does.
    #[serde(default, skip_serializing_if = "IndexMap::is_empty")]
    pub teacher: IndexMap<String, MethodRecord>,
}

fn arena_info(a: &crate::sim::Arena, label: &str) -> ArenaInfo {
    ArenaInfo {
        name: a.name.clone(),
        path: label.to_string(),
        hash: format!("{:016x}", a.content_hash),
        routes: a.routes.len(),
    }
}

fn record(r: &RunResult) -> RunRecord {
    RunRecord {
        summary: r.summary.clone(),
        episodes: if r.episodes.is_empty() {
            None
        } else {
            Some(Series {
                failures: r.episodes.iter().map(|e| e.failures).collect(),
                steps: r.episodes.iter().map(|e| e.steps).collect(),
            })
        },
    }
}

/// At most [`TRACE_POINTS`] rows of a run's trace, evenly spaced, the last included.
fn trace(rows: &[(u64, [f64; N_CAND])]) -> Option<Trace> {
    if rows.is_empty() {
        return None;
    }
    let stride = rows.len().div_ceil(TRACE_POINTS).max(1);
    let mut steps = Vec::new();
    let mut worths = Vec::new();
    for (k, (t, w)) in rows.iter().enumerate() {
        if k % stride == 0 || k + 1 == rows.len() {
            steps.push(*t);
            worths.push(*w);
        }
    }
    Some(Trace { steps, worths })
}

fn round(v: f64, k: f64) -> f64 {
    (v * k).round() / k
}

impl Report {
    /// The report of a batch (or a slice of one).
    pub fn new(exp: &Experiment, b: &BatchResult, labels: &Labels) -> Report {
        let mut methods = IndexMap::new();
        for mr in &b.methods {
            let runs: Vec<RunRecord> = mr.runs.iter().map(record).collect();
            let first = mr.runs.first().filter(|_| b.first_run == 0);
            let rule23 = first.and_then(|r| trace(&r.rule23));
            let test_paths = first.map(|r| {
                r.tests
                    .iter()
                    .map(|t| PathRecord {
                        arena: t.arena.clone(),
                        route: t.route,
                        reached: t.reached,
                        failures: t.failures,
                        distance_cm: t.distance_cm,
                        missed: t.missed,
                        path: t.path.iter().map(|p| [round(p[0], 1000.0), round(p[1], 1000.0)]).collect(),
                    })
                    .collect()
            });
            methods.insert(
                mr.method.name().to_string(),
                MethodRecord { mean: means(runs.iter().map(|r| &r.summary)), runs, rule23, test_paths },
            );
        }
        let supervised = b.methods.iter().any(|m| m.method.supervised());
        // Run 0's demonstrations stand for the batch's (they are the file's in file mode);
        // a slice computes them too, so that merged slices equal the whole batch.
        let run0 = crate::experiment::run_seed(b.seed, 0);
        let has_lse = b.methods.iter().any(|m| m.method == Method::LSE);
        let sup = if has_lse { exp.demos.supervision(&exp.train, &exp.cfg, run0).ok() } else { None };
        Report {
            seed: b.seed,
            runs: b.runs,
            first_run: (b.first_run != 0).then_some(b.first_run),
            methods,
            config: exp.cfg.clone(),
            train_arena: arena_info(&exp.train, &labels.train),
            test_arenas: exp.tests.iter().zip(&labels.tests).map(|(a, l)| arena_info(a, l)).collect(),
            demos: supervised.then(|| match &exp.demos {
                Demos::File { supervision, .. } => DemoInfo {
                    mode: "file".into(),
                    path: labels.demos.clone().unwrap_or_default(),
                    hash: Some(format!("{:016x}", labels.demos_hash.unwrap_or(0))),
                    pairs: supervision.pairs.len(),
                },
                Demos::PerRun { pairs } => DemoInfo {
                    mode: "per-run".into(),
                    path: match exp.cfg.supervisor.teacher {
                        crate::config::Teacher::Script => "scripted supervisor".into(),
                        t => format!("{} teacher", t.name()),
                    },
                    hash: None,
                    pairs: *pairs,
                },
            }),
            lse: sup.map(|s| LseInfo {
                rank: s.lse.rank,
                condition: s.lse.condition,
                rmse_deg: s.lse.rmse,
                head_on: s.head_on(&exp.cfg),
            }),
            teacher: IndexMap::new(),
        }
    }

    /// Keeps the test-only runs of `init` and `lse` over the same runs (`b`, run with
    /// [`crate::experiment::Keep::SUMMARY`]) as the demonstrations' quality.
    pub fn set_teacher(&mut self, b: &BatchResult) {
        self.teacher = b
            .methods
            .iter()
            .map(|mr| {
                let runs: Vec<RunRecord> = mr.runs.iter().map(record).collect();
                let rec =
                    MethodRecord { mean: means(runs.iter().map(|r| &r.summary)), runs, rule23: None, test_paths: None };
                (mr.method.name().to_string(), rec)
            })
            .collect();
    }

    /// The demonstrations' test-only record of `m` (`init` or `lse`): the batch's own
    /// when it ran `m`, else the one kept by [`Report::set_teacher`].
    pub fn teacher_record(&self, m: Method) -> Option<&MethodRecord> {
        self.method(m).or_else(|| self.teacher.get(m.name()))
    }

    /// The method records in order, with their parsed method.
    pub fn iter(&self) -> impl Iterator<Item = (Method, &MethodRecord)> {
        self.methods.iter().filter_map(|(k, v)| k.parse::<Method>().ok().map(|m| (m, v)))
    }

    /// The record of `m`, if it ran.
    pub fn method(&self, m: Method) -> Option<&MethodRecord> {
        self.methods.get(m.name())
    }

    /// Routes per test run.
    pub fn test_routes(&self) -> usize {
        self.test_arenas.iter().map(|a| a.routes).sum()
    }

    /// The engine issue's JSON: runs and means, no series.
    pub fn compact_json(&self) -> serde_json::Value {
        let mut methods = serde_json::Map::new();
        for (name, m) in &self.methods {
            let runs: Vec<&RunSummary> = m.runs.iter().map(|r| &r.summary).collect();
            methods.insert(name.clone(), serde_json::json!({ "runs": runs, "mean": m.mean }));
        }
        serde_json::json!({ "seed": self.seed, "runs": self.runs, "methods": methods })
    }

    /// Reads a `results.json`.
    pub fn load(path: &Path) -> Result<Report, InputError> {
        let text = read_text_with_limit(path, crate::files::MAX_RESULTS_BYTES)?;
        serde_json::from_str(&text).map_err(|e| InputError {
            path: path.to_path_buf(),
            line: Some(e.line()),
            column: Some(e.column()),
            message: format!("not a results.json of sfsl: {e}"),
        })
    }

    /// Combines slices of one batch (same seed, configuration, inputs and methods,
    /// contiguous run ranges) into the report of the whole batch.
    pub fn merge(mut parts: Vec<(PathBuf, Report)>) -> Result<Report, InputError> {
        if parts.is_empty() {
            return Err(InputError::invalid(Path::new("."), "no slice to merge"));
        }
        parts.sort_by_key(|(_, r)| r.first_run.unwrap_or(0));
        let base = parts[0].1.clone();
        let mut expected = 0u32;
        for (path, r) in &parts {
            let start = r.first_run.unwrap_or(0);
            if start != expected {
                return Err(InputError::invalid(
                    path,
                    format!("runs {}..{} do not follow the runs merged so far (0..{expected})", start, start + r.runs),
                ));
            }
            let same = r.seed == base.seed
                && r.config == base.config
                && r.train_arena == base.train_arena
                && r.test_arenas == base.test_arenas
                && r.demos == base.demos
                && r.methods.keys().eq(base.methods.keys())
                && r.teacher.keys().eq(base.teacher.keys());
            if !same {
                return Err(InputError::invalid(
                    path,
                    "is a slice of a different batch (seed, configuration, inputs or methods differ)",
                ));
            }
            expected = start + r.runs;
        }
        let mut out = base;
        out.first_run = None;
        out.runs = expected;
        for (name, m) in out.methods.iter_mut() {
            m.runs.clear();
            for (_, r) in &parts {
                m.runs.extend(r.methods[name].runs.iter().cloned());
                if r.first_run.unwrap_or(0) == 0 {
                    m.rule23 = r.methods[name].rule23.clone();
                    m.test_paths = r.methods[name].test_paths.clone();
                }
            }
            m.mean = means(m.runs.iter().map(|r| &r.summary));
        }
        for (name, m) in out.teacher.iter_mut() {
            m.runs = parts.iter().flat_map(|(_, r)| r.teacher[name].runs.iter().cloned()).collect();
            m.mean = means(m.runs.iter().map(|r| &r.summary));
        }
        Ok(out)
    }

    /// Reads the `results.json` of every slice directory, each checked against its
    /// directory's manifest (complete, unchanged) and for structure, and merges them.
    pub fn merge_dirs(dirs: &[PathBuf]) -> Result<Report, InputError> {
        let mut parts = Vec::new();
        for d in dirs {
            let p = d.join("results.json");
            super::manifest::verify_slice(d, "results.json")?;
            let r = Report::load(&p)?;
            r.check().map_err(|m| InputError::invalid(&p, m))?;
            parts.push((p, r));
        }
        Report::merge(parts)
    }

    /// Checks that the report is what a batch writes: every method has `runs` runs with
    /// consecutive seeds, per-episode series as long as the LDI and adding up to Failure
    /// Rate 1, test counts within the routes, a rule-23 trace with one row per step, and
    /// every number finite and in range. The message names the method, run and field.
    pub fn check(&self) -> Result<(), ValueError> {
        let routes = self.test_routes() as u32;
        let first = self.first_run.unwrap_or(0);
        let p = &self.config.protocol;
        if self.runs == 0 {
            return Err("runs: a batch has at least one run".into());
        }
        let teacher = self.teacher.iter().map(|(n, m)| ("teacher", n, m));
        for (field, name, m) in self.methods.iter().map(|(n, m)| ("methods", n, m)).chain(teacher) {
            let method: Method = name.parse().map_err(|e| format!("{field}.{name}: {e}"))?;
            if field == "teacher" && method != Method::INIT && method != Method::LSE {
                return Err(format!("teacher.{name}: only init and lse test the demonstrations on their own").into());
            }
            if m.runs.len() != self.runs as usize {
                return Err(
                    format!("{field}.{name}.runs: {} runs listed, the file says {}", m.runs.len(), self.runs).into()
                );
            }
            for (i, r) in m.runs.iter().enumerate() {
                let at = format!("{field}.{name}.runs[{i}]");
                let s = &r.summary;
                let seed = crate::experiment::run_seed(self.seed, first + i as u32);
                if s.seed != seed {
                    return Err(format!(
                        "{at}.seed: {} where run {} of seed {} has {seed}",
                        s.seed,
                        first + i as u32,
                        self.seed
                    )
                    .into());
                }
                if s.test_routes != routes || s.test_reached > routes {
                    return Err(format!(
                        "{at}: {} of {} routes reached, the test arenas have {routes}",
                        s.test_reached, s.test_routes
                    )
                    .into());
                }
                if s.test_distance_cm.is_some_and(|d| !(d.is_finite() && d >= 0.0)) {
                    return Err(format!("{at}.test_distance_cm: not a distance").into());
                }
                if s.ldi.is_some() != method.learns()
                    || s.train_failures.is_some() != method.learns()
                    || s.early_failures.is_some() != method.learns()
                {
                    return Err(format!("{at}: learning metrics do not match the method {name}").into());
                }
                if let (Some(early), Some(all)) = (s.early_failures, s.train_failures)
                    && early > all
                {
                    return Err(format!("{at}.early_failures: {early} is more than train_failures ({all})").into());
                }
                // A step counts at most one failure.
                if let (Some(all), Some(ldi)) = (s.train_failures, s.ldi)
                    && u64::from(all) > u64::from(ldi) * u64::from(p.max_steps)
                {
                    return Err(format!(
                        "{at}.train_failures: {all} in {ldi} episodes of at most {} steps",
                        p.max_steps
                    )
                    .into());
                }
                if u64::from(s.test_failures) > u64::from(routes) * u64::from(p.max_steps) {
                    return Err(format!(
                        "{at}.test_failures: {} in {routes} routes of at most {} steps",
                        s.test_failures, p.max_steps
                    )
                    .into());
                }
                if s.test_distance_cm.is_some() != (s.test_reached > 0) {
                    return Err(format!(
                        "{at}.test_distance_cm: the mean distance of the reached routes, and {} were reached",
                        s.test_reached
                    )
                    .into());
                }
                // Learning ends at the success streak or at the episode cap, not before.
                let least = p.success_streak.min(p.max_episodes);
                if let Some(ldi) = s.ldi
                    && !(least..=p.max_episodes).contains(&ldi)
                {
                    return Err(format!("{at}.ldi: {ldi} is not within {least}..={}", p.max_episodes).into());
                }
                if let Some(e) = &r.episodes {
                    if e.failures.len() != e.steps.len() || Some(e.failures.len() as u32) != s.ldi {
                        return Err(format!(
                            "{at}.episodes: series of {} and {} episodes for an LDI of {:?}",
                            e.failures.len(),
                            e.steps.len(),
                            s.ldi
                        )
                        .into());
                    }
                    if Some(e.failures.iter().map(|&f| u64::from(f)).sum::<u64>()) != s.train_failures.map(u64::from) {
                        return Err(format!("{at}.episodes.failures: they do not add up to train_failures").into());
                    }
                    if e.steps.iter().any(|&n| n == 0 || n > p.max_steps) {
                        return Err(format!("{at}.episodes.steps: an episode outside 1..={} steps", p.max_steps).into());
                    }
                }
            }
            if let Some(t) = &m.rule23 {
                if t.steps.is_empty() || t.steps.len() != t.worths.len() {
                    return Err(format!(
                        "{field}.{name}.rule23: {} steps and {} rows of worths",
                        t.steps.len(),
                        t.worths.len()
                    )
                    .into());
                }
                if t.steps.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(format!("{field}.{name}.rule23.steps: not increasing").into());
                }
                if t.worths.iter().flatten().any(|w| !(w.is_finite() && w.abs() <= 1e12)) {
                    return Err(
                        format!("{field}.{name}.rule23.worths: a worth is not a finite number within 1e12").into()
                    );
                }
            }
            for (k, path) in m.test_paths.iter().flatten().enumerate() {
                if path.path.iter().flatten().any(|v| !v.is_finite()) || !path.distance_cm.is_finite() {
                    return Err(
                        format!("{field}.{name}.test_paths[{k}]: a coordinate or distance is not finite").into()
                    );
                }
            }
        }
        Ok(())
    }

    /// The test arenas the report names, loaded from where the batch read them and
    /// checked to be the same files (their figures need their solids).
    pub fn load_test_arenas(&self) -> Result<Vec<Arc<Arena>>, InputError> {
        let mut tests = Vec::new();
        for info in &self.test_arenas {
            let a = load_arena(Path::new(&info.path), &self.config)?;
            if format!("{:016x}", a.content_hash) != info.hash {
                return Err(InputError::invalid(
                    &a.source,
                    "differs from the test arena the slices were computed with",
                ));
            }
            tests.push(a);
        }
        Ok(tests)
    }
}
