//! The learned controller as a file (`controllers/*.toml`): what a run learned, to test
//! it later on other arenas, go on learning from it, compare two of them, or take it to
//! a robot. The schema (version 1) is documented in `docs/controllers.md`:
//!
//! ```toml
//! schema = 1                      # this format's version
//! sfsl = "0.1.0"                  # the version that wrote it
//! method = "sfsl"                 # a method of the registry
//! created_utc = "2026-12-13T18:20:23Z"
//! seed = 1                        # the run seed it learned with
//! ldi = 473                       # when learning had ended
//! episodes = 473                  # episodes learned
//! learning_steps = 12856
//! config_hash = "…"               # FNV-1a of the configuration's TOML
//! worths = [[…13…], …24…]         # or consequents = […24…] (least squares)
//! start_worths = [[…]]            # the worths it started from (`sfsl diff`)
//! [train_arena]
//! name = "training"
//! hash = "…"
//! [controller]                    # the settings the controller needs on a robot
//! near_full = 0.25
//! failure_n = 2500.0
//! seek_max_turn_deg = 20.0
//! detect_threshold = 100.0
//! [resume]                        # what learning needs to go on, exactly
//! rng_word_pos = "…"
//! streak = 10
//! …
//! [demonstrations]                # supervised methods: Fig. 5's counts (★ on resume)
//! pairs = 1200
//! counts = [[…13…], …24…]
//! ```
//!
//! A file the workbench saves also has `tries` (24 rows of 13: how often each
//! candidate's worth changed) and `[history]` (the chart's worths, thinned to 64 points,
//! the episodes' ends and ★'s lead changes); the batch keeps neither.
//!
//! Writing is atomic. Reading checks everything (the schema version, the method, the
//! shapes, finite values, a consistent resume state) and names the file, and the line
//! and column where the parser knows them; status 2 like every bad input.

use serde::{Deserialize, Serialize};
#[cfg(test)]
use std::{path::Path, sync::Arc};

use super::protocol::{Checkpoint, Learning};
use crate::agent::{Agent, Consequents, Controller, Method};
use crate::config::{Config, FuzzyConfig};
use crate::control::fuzzy::{Antecedents, N_RULES};
use crate::error::ValueError;
use crate::learn::fsl::{N_CAND, Worths};
use crate::learn::init::Counts;
use crate::sim::Arena;

mod file;
mod resume;
mod robot;
mod test_runs;

pub use robot::{best_candidates, robot_pick};

/// The version of the format this code writes and reads.
pub const SCHEMA: u32 = 1;

/// A controller file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedController {
    /// The format's version ([`SCHEMA`]).
    pub schema: u32,
    /// The sfsl version that wrote the file.
    pub sfsl: String,
    /// The method's registry name.
    pub method: String,
    /// When the file was written (RFC 3339, UTC).
    pub created_utc: String,
    /// The run seed it learned with.
    pub seed: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The LDI, when learning had ended.
    pub ldi: Option<u32>,
    /// Episodes learned.
    pub episodes: u32,
    /// Learning updates made.
    pub learning_steps: u64,
    /// FNV-1a of the configuration it learned with ([`Config::hash`]).
    pub config_hash: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The worths (24 rows of 13), for the fuzzy learners.
    pub worths: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The worths it started from (`sfsl diff`, the never-visited rules).
    pub start_worths: Option<Vec<Vec<f64>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// One consequent per rule, for least squares.
    pub consequents: Option<Vec<f64>>,
    /// The training arena.
    pub train_arena: ArenaRef,
    /// The settings the controller needs on a robot.
    pub controller: Settings,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// What learning needs to go on, when the file came from a learning run.
    pub resume: Option<ResumeState>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The demonstrations the run started from (Fig. 5's counts), for the supervised
    /// methods: a resumed run shows the supervisor's favourite (★) from them.
    pub demonstrations: Option<Demonstrations>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// How often each candidate's worth changed while learning (24 rows of 13), as the
    /// workbench counts it ("tried"). The batch does not count tries (it would cost the
    /// run a comparison of every worth at every step), so its files leave this out and a
    /// resumed run counts from the resume on, saying so.
    pub tries: Option<Vec<Vec<u32>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// The workbench's chart history (thinned) and ★'s lead changes, so a resumed run's
    /// chart, notes and episode scrubbing go back before the resume. The batch keeps no
    /// history; a run resumed from its file charts from the resume on, saying so.
    pub history: Option<History>,
}

/// The points of worth history a controller file keeps at most (the workbench keeps
/// 1,024 a line while it runs; a file thins them evenly, always keeping the last).
pub const HISTORY_SAVED: usize = 64;

/// A learning run's history as the workbench charts it (about 210 kB in a file of a
/// run where every rule moved).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct History {
    /// The learning steps of the points kept, increasing (at most [`HISTORY_SAVED`]).
    pub steps: Vec<u64>,
    /// The learning step at which each episode ended, increasing.
    #[serde(default)]
    pub episode_ends: Vec<u64>,
    /// ★'s lead changes, oldest first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub leads: Vec<Lead>,
    /// The rules whose worths moved over the history, each with one row of 13 worths a
    /// step (a rule left out kept its worths of now all along).
    #[serde(default, rename = "rule", skip_serializing_if = "Vec::is_empty")]
    pub rules: Vec<RuleHistory>,
}

/// One rule's worths over a [`History`]'s steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RuleHistory {
    /// The rule, from 1.
    pub rule: u32,
    /// One row of 13 worths for each of the history's steps (4 significant digits: a
    /// chart's precision).
    pub points: Vec<Vec<f32>>,
}

/// A moment the supervisor's favourite (★) lost or took back a rule's greedy lead.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lead {
    /// The rule, from 1.
    pub rule: u32,
    /// The learning step it happened at.
    pub learning_step: u64,
    /// The episode, from 1.
    pub episode: u32,
    /// The step within the episode.
    pub step: u32,
    /// Lost (true) or taken back.
    pub lost: bool,
}

/// The demonstrations a supervised run started from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Demonstrations {
    /// The pairs used.
    pub pairs: u64,
    /// Fig. 5's counts: for each rule (24 rows), how often each of its 13 candidates was
    /// demonstrated.
    pub counts: Vec<Vec<u32>>,
}

/// The training arena a controller learned in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaRef {
    /// The arena's name.
    pub name: String,
    /// FNV-1a of the arena file, hexadecimal.
    pub hash: String,
}

/// The settings the controller itself needs (on a robot too): the fuzzy antecedents,
/// goal seeking and the subsumption switch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// Near(x) = min(1, x / near_full).
    pub near_full: f64,
    /// Eq. 11's failure threshold, which the inputs are normalised to.
    pub failure_n: f64,
    /// Goal seeking's largest turn, degrees.
    pub seek_max_turn_deg: f64,
    /// The subsumption's detection threshold.
    pub detect_threshold: f64,
}

/// What learning needs to go on from where it was saved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResumeState {
    /// The policy stream's position at the start of the episode to resume (a decimal
    /// u128: TOML integers stop at 64 bits).
    pub rng_word_pos: String,
    /// Successive successful episodes at the save.
    pub streak: u32,
    /// Failure Rate 1 at the save.
    pub total_failures: u32,
    /// Failures of the early episodes at the save.
    pub early_failures: u32,
    /// Saved at an episode boundary: resuming is then exact.
    pub at_boundary: bool,
    /// Each episode's steps.
    pub episode_steps: Vec<u32>,
    /// Each episode's failures.
    pub episode_failures: Vec<u32>,
    /// Whether each episode reached its goal.
    pub episode_reached: Vec<bool>,
}

fn rows(w: &Worths) -> Vec<Vec<f64>> {
    w.0.iter().map(|r| r.to_vec()).collect()
}

impl Settings {
    /// The settings of `cfg`.
    pub fn of(cfg: &Config) -> Settings {
        Settings {
            near_full: cfg.fuzzy.near_full,
            failure_n: cfg.reward.failure_n,
            seek_max_turn_deg: cfg.control.seek_max_turn_deg,
            detect_threshold: cfg.sensors.detect_threshold,
        }
    }

    /// `cfg` with the controller's own settings in place of its own.
    pub fn apply(&self, cfg: &Config) -> Config {
        let mut c = cfg.clone();
        c.fuzzy.near_full = self.near_full;
        c.reward.failure_n = self.failure_n;
        c.control.seek_max_turn_deg = self.seek_max_turn_deg;
        c.sensors.detect_threshold = self.detect_threshold;
        c
    }

    /// The controller these settings make.
    pub fn controller(&self) -> Controller {
        Controller {
            antecedents: Antecedents { fuzzy: FuzzyConfig { near_full: self.near_full }, failure_n: self.failure_n },
            seek_max_turn_deg: self.seek_max_turn_deg,
        }
    }
}

impl SavedController {
    /// The controller of a learning run (or of an agent that does not learn), with the
    /// resume state of `learning` when there is one.
    pub fn new(
        method: Method,
        agent: &dyn Agent,
        start: Option<&Worths>,
        learning: Option<&Learning>,
        cfg: &Config,
        train: &Arena,
        seed: u64,
    ) -> Result<Option<SavedController>, ValueError> {
        let Some(consequents) = agent.consequents() else { return Ok(None) };
        let (worths, consequents) = match &consequents {
            Consequents::Worths(w) => (Some(rows(w)), None),
            Consequents::Fixed(q) => (None, Some(q.to_vec())),
        };
        let checkpoint: Option<Checkpoint> = learning.map(Learning::checkpoint);
        let resume = checkpoint.as_ref().map(|c| ResumeState {
            rng_word_pos: c.rng_word_pos.to_string(),
            streak: c.streak,
            total_failures: c.total_failures,
            early_failures: c.early_failures,
            at_boundary: c.at_boundary,
            episode_steps: c.records.iter().map(|e| e.steps).collect(),
            episode_failures: c.records.iter().map(|e| e.failures).collect(),
            episode_reached: c.records.iter().map(|e| e.reached).collect(),
        });
        Ok(Some(SavedController {
            schema: SCHEMA,
            sfsl: env!("CARGO_PKG_VERSION").to_string(),
            method: method.name().to_string(),
            created_utc: humantime::format_rfc3339_seconds(now()).to_string(),
            seed,
            ldi: learning.filter(|l| l.done()).map(Learning::ldi),
            episodes: learning.map_or(0, |l| l.records().len() as u32),
            learning_steps: agent.learning_steps(),
            config_hash: cfg.hash()?,
            worths,
            start_worths: start.map(rows),
            consequents,
            train_arena: ArenaRef { name: train.name.clone(), hash: format!("{:016x}", train.content_hash) },
            controller: Settings::of(cfg),
            resume,
            demonstrations: None,
            tries: None,
            history: None,
        }))
    }

    /// The file with the demonstrations the run started from (for the supervised methods;
    /// the others ignore demonstrations and keep none).
    pub fn with_demonstrations(mut self, pairs: usize, counts: &Counts) -> SavedController {
        if self.method_of().is_ok_and(|m| m.supervised()) {
            self.demonstrations =
                Some(Demonstrations { pairs: pairs as u64, counts: counts.0.iter().map(|r| r.to_vec()).collect() });
        }
        self
    }

    /// The file with the tries the workbench counted (24 rows of 13).
    pub fn with_tries(mut self, tries: Vec<Vec<u32>>) -> SavedController {
        self.tries = Some(tries);
        self
    }

    /// The file with the workbench's chart history.
    pub fn with_history(mut self, history: History) -> SavedController {
        self.history = Some(history);
        self
    }

    /// Fig. 5's counts the run started from, when the file has them.
    pub fn counts(&self) -> Option<Counts> {
        let d = self.demonstrations.as_ref()?;
        let mut c = Counts::default();
        for (row, r) in c.0.iter_mut().zip(&d.counts) {
            for (x, v) in row.iter_mut().zip(r) {
                *x = *v;
            }
        }
        Some(c)
    }

    /// The file's method, from the registry.
    pub fn method_of(&self) -> Result<Method, ValueError> {
        self.method.parse::<Method>().map_err(|e| ValueError(format!("method: {e}")))
    }

    /// The learned part.
    pub fn consequents(&self) -> Consequents {
        match (&self.worths, &self.consequents) {
            (Some(w), _) => Consequents::Worths(to_worths(w)),
            (None, Some(q)) => {
                let mut a = [0.0; N_RULES];
                for (x, v) in a.iter_mut().zip(q) {
                    *x = *v;
                }
                Consequents::Fixed(a)
            }
            (None, None) => Consequents::Worths(Worths::default()),
        }
    }

    /// The worths it started from, if the file has them.
    pub fn start(&self) -> Option<Worths> {
        self.start_worths.as_deref().map(to_worths)
    }

    /// Whether every worth of rule `i` is still its start (never updated), when the
    /// file has the start worths.
    pub fn never_visited(&self, i: usize) -> Option<bool> {
        let (w, s) = (self.worths.as_ref()?, self.start_worths.as_ref()?);
        Some(w.get(i)? == s.get(i)?)
    }
}

/// The latest time a controller file's `created_utc` can say (9999-12-31T23:59:59Z: RFC
/// 3339 has four-digit years).
pub const MAX_SOURCE_DATE_EPOCH: u64 = 253_402_300_799;

/// `SOURCE_DATE_EPOCH` (seconds since 1970, the reproducible-builds convention): None
/// when unset, the reason when set to something that is not a time a file can carry
/// (not a whole number, or past [`MAX_SOURCE_DATE_EPOCH`]); the files then take the
/// clock's time, and the binary says so on stderr.
pub fn source_date_epoch() -> Result<Option<u64>, String> {
    let Ok(s) = std::env::var("SOURCE_DATE_EPOCH") else { return Ok(None) };
    match s.trim().parse::<u64>() {
        Ok(v) if v <= MAX_SOURCE_DATE_EPOCH => Ok(Some(v)),
        Ok(v) => Err(format!("SOURCE_DATE_EPOCH={v} is past the year 9999; files are stamped with the clock's time")),
        Err(_) => Err(format!(
            "SOURCE_DATE_EPOCH={:?} is not a whole number of seconds; files are stamped with the clock's time",
            crate::error::shown(&s)
        )),
    }
}

/// The time a file is stamped with: `SOURCE_DATE_EPOCH` when it is valid, so that the
/// same command writes the same bytes; the clock otherwise.
fn now() -> std::time::SystemTime {
    match source_date_epoch() {
        Ok(Some(s)) => std::time::UNIX_EPOCH + std::time::Duration::from_secs(s),
        _ => std::time::SystemTime::now(),
    }
}

fn to_worths(w: &[Vec<f64>]) -> Worths {
    let mut out = Worths::default();
    for (i, row) in w.iter().enumerate().take(N_RULES) {
        for (j, v) in row.iter().enumerate().take(N_CAND) {
            out.0[i][j] = *v;
        }
    }
    out
}

/// The shipped training arena, for the tests of the submodules.
#[cfg(test)]
fn training() -> Arc<Arena> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
    Arc::new(Arena::load(&p, 3.5).unwrap())
}
