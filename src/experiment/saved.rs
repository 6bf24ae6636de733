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
//! ```
//!
//! Writing is atomic. Reading checks everything (the schema version, the method, the
//! shapes, finite values, a consistent resume state) and names the file, and the line
//! and column where the parser knows them; status 2 like every bad input.

use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;

use super::protocol::{Checkpoint, EpisodeRecord, Learning, RouteResult, run_tests};
use crate::agent::{Agent, Consequents, Controller, Method, test_agent};
use crate::config::{Config, FuzzyConfig};
use crate::control::behaviour::{Behaviour, seek_command};
use crate::control::clamp_rotation;
use crate::control::fuzzy::{Antecedents, N_RULES};
use crate::error::{Error, InputError, ValueError};
use crate::files::{read_text_limited, write_atomic};
use crate::learn::fsl;
use crate::learn::fsl::{CANDIDATES, N_CAND, Worths};
use crate::sim::Arena;
use crate::sim::arena::fnv1a;
use crate::task::Observation;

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
    /// FNV-1a of the configuration it learned with ([`config_hash`]).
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

/// FNV-1a of a configuration's TOML, hexadecimal.
pub fn config_hash(cfg: &Config) -> String {
    format!("{:016x}", fnv1a(toml::to_string(cfg).unwrap_or_default().as_bytes()))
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
    ) -> Option<SavedController> {
        let consequents = agent.consequents()?;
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
        Some(SavedController {
            schema: SCHEMA,
            sfsl: env!("CARGO_PKG_VERSION").to_string(),
            method: method.name().to_string(),
            created_utc: humantime::format_rfc3339_seconds(now()).to_string(),
            seed,
            ldi: learning.filter(|l| l.done()).map(Learning::ldi),
            episodes: learning.map_or(0, |l| l.records().len() as u32),
            learning_steps: agent.learning_steps(),
            config_hash: config_hash(cfg),
            worths,
            start_worths: start.map(rows),
            consequents,
            train_arena: ArenaRef { name: train.name.clone(), hash: format!("{:016x}", train.content_hash) },
            controller: Settings::of(cfg),
            resume,
        })
    }

    /// The file's text, a rule's 13 worths to a line.
    pub fn to_toml(&self) -> String {
        let text = toml::to_string(self).unwrap_or_default();
        let mut out = String::with_capacity(text.len() + 256);
        for line in text.lines() {
            if (line.starts_with("worths = [[") || line.starts_with("start_worths = [[")) && line.ends_with("]]") {
                // The serializer writes the grid on one line of numbers: one row a line.
                let (key, grid) = line.split_once(" = ").unwrap_or((line, ""));
                let inner = &grid[1..grid.len() - 1];
                out.push_str(key);
                out.push_str(" = [\n    ");
                out.push_str(&inner.replace("], [", "],\n    ["));
                out.push_str(",\n]\n");
            } else {
                out.push_str(line);
                out.push('\n');
            }
        }
        out
    }

    /// Writes the file atomically.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        write_atomic(path, self.to_toml().as_bytes())
    }

    /// Reads and checks a controller file.
    pub fn load(path: &Path) -> Result<SavedController, InputError> {
        let text = read_text_limited(path)?;
        Self::parse(path, &text)
    }

    /// Parses and checks controller text; `path` names it in messages.
    pub fn parse(path: &Path, text: &str) -> Result<SavedController, InputError> {
        let s: SavedController = toml::from_str(text).map_err(|e| InputError::toml(path, text, &e))?;
        s.check().map_err(|m| m.at(path))?;
        Ok(s)
    }

    /// The checks of [`SavedController::parse`].
    pub fn check(&self) -> Result<(), ValueError> {
        if self.schema != SCHEMA {
            return Err(format!("schema {} is not the version this sfsl reads ({SCHEMA})", self.schema).into());
        }
        self.method_of()?;
        match (&self.worths, &self.consequents) {
            (Some(w), None) => grid(w, "worths")?,
            (None, Some(q)) => {
                if q.len() != N_RULES || q.iter().any(|v| !v.is_finite() || v.abs() > 1e12) {
                    return Err(format!("consequents: {N_RULES} finite numbers are needed, found {}", q.len()).into());
                }
            }
            _ => return Err("a controller holds either worths (24 x 13) or consequents (24), not both".into()),
        }
        if let Some(w) = &self.start_worths {
            grid(w, "start_worths")?;
        }
        let c = &self.controller;
        let probe = Settings::apply(c, &Config::default());
        probe.validate().map_err(|e| format!("controller: {e}"))?;
        if let Some(r) = &self.resume {
            let n = r.episode_steps.len();
            if r.episode_failures.len() != n || r.episode_reached.len() != n || n != self.episodes as usize {
                return Err(
                    format!("resume: the episode series must all have the {} episodes learned", self.episodes).into()
                );
            }
            if r.rng_word_pos.parse::<u128>().is_err() {
                return Err(format!("resume.rng_word_pos: `{}` is not a whole number", r.rng_word_pos).into());
            }
            if u64::from(r.total_failures) != r.episode_failures.iter().map(|&f| u64::from(f)).sum::<u64>() {
                return Err("resume.total_failures: not the sum of the episodes' failures".into());
            }
            if r.early_failures > r.total_failures {
                return Err("resume.early_failures: more than resume.total_failures".into());
            }
            if r.streak as usize > n {
                return Err(format!("resume.streak: {} is more than the {n} episodes", r.streak).into());
            }
        }
        Ok(())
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

    /// The test-phase controller (greedy, not learning) with the file's own settings.
    pub fn test_agent(&self) -> Box<dyn Agent> {
        test_agent(&self.consequents(), self.controller.controller())
    }

    /// The learning run this file resumes: the same run seed, its episodes, the learning
    /// rate going on. Exact when the file was saved at an episode boundary.
    pub fn resume_learning(&self, train: Arc<Arena>, cfg: &Config) -> Result<Learning, ValueError> {
        let method = self.method_of()?;
        if !method.learns() {
            return Err(format!("{} does not learn", method.label()).into());
        }
        let cfg = self.controller.apply(cfg);
        let agent = method
            .resume(&self.consequents(), self.learning_steps, &cfg)
            .ok_or_else(|| format!("{} cannot go on from these consequents", method.label()))?;
        let r = self.resume.as_ref().ok_or("the file has no [resume] state")?;
        let records = (0..r.episode_steps.len())
            .map(|k| EpisodeRecord {
                steps: r.episode_steps[k],
                failures: r.episode_failures[k],
                reached: r.episode_reached[k],
            })
            .collect();
        let checkpoint = Checkpoint {
            records,
            streak: r.streak,
            total_failures: r.total_failures,
            early_failures: r.early_failures,
            rng_word_pos: r.rng_word_pos.parse().map_err(|_| "resume.rng_word_pos is not a number")?,
            learning_steps: self.learning_steps,
            at_boundary: r.at_boundary,
        };
        Ok(Learning::resume(train, &cfg, agent, self.seed, &checkpoint))
    }

    /// The rotation each rule commands on a robot: its greedy candidate (ties go to the
    /// tied candidate nearest 0°, see [`robot_pick`]), or its fixed consequent.
    pub fn robot_consequents(&self) -> [f64; N_RULES] {
        let mut out = [0.0; N_RULES];
        match self.consequents() {
            Consequents::Worths(w) => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = CANDIDATES[robot_pick(w.rule(i))];
                }
            }
            Consequents::Fixed(q) => out = q,
        }
        out
    }

    /// The controller's rotation (degrees, + clockwise) for eight raw IR readings
    /// ps0..ps7 and the goal angle (degrees, + when the goal is to the right): the
    /// subsumption switch, goal seeking, and Eq. 3 over [`Self::robot_consequents`].
    /// Readings are taken within 0..3500 and theta within ±180 (a reading that is not a
    /// number counts as 0). This is the function the C export computes.
    pub fn rotation(&self, ir: &[f64; 8], theta_deg: f64) -> f64 {
        let q = self.robot_consequents();
        let s = &self.controller;
        let obs = Observation::from_raw(ir, theta_deg, s.detect_threshold);
        if obs.behaviour == Behaviour::Seek {
            return seek_command(obs.theta_deg, s.seek_max_turn_deg);
        }
        let firing = s.controller().antecedents.firing(&obs.groups, obs.theta_deg);
        clamp_rotation(firing.iter().map(|(i, mu)| mu * q[i]).sum::<f64>())
    }

    /// The greedy test of this controller on every route of `tests`, once per seed of
    /// `seeds` (in parallel, results in `seeds`' order): the batch's test phase, so the
    /// file's own seed gives the batch's numbers for its run. Paths are not kept.
    pub fn test_runs(&self, tests: &[Arc<Arena>], cfg: &Config, seeds: &[u64]) -> Vec<Vec<RouteResult>> {
        use rayon::prelude::*;
        let cfg = self.controller.apply(cfg);
        seeds
            .par_iter()
            .map(|&seed| {
                let mut routes = run_tests(tests, &cfg, self.test_agent().as_ref(), seed);
                for r in &mut routes {
                    r.path = Vec::new();
                }
                routes
            })
            .collect()
    }

    /// Whether every worth of rule `i` is still its start (never updated), when the
    /// file has the start worths.
    pub fn never_visited(&self, i: usize) -> Option<bool> {
        let (w, s) = (self.worths.as_ref()?, self.start_worths.as_ref()?);
        Some(w.get(i)? == s.get(i)?)
    }
}

/// The candidate a robot takes for a rule: its best, and among tied best the one
/// nearest 0° (the negative first), since a robot has no generator to break ties with
/// as the test phase does. A rule never visited then goes straight rather than -45°,
/// the first candidate.
pub fn robot_pick(w: &[f64; N_CAND]) -> usize {
    let best = fsl::first_best(w).1;
    (0..N_CAND)
        .filter(|&j| w[j] == best)
        .min_by(|&a, &b| CANDIDATES[a].abs().total_cmp(&CANDIDATES[b].abs()).then(a.cmp(&b)))
        .unwrap_or(0)
}

/// The candidates tied at the best worth of a rule.
pub fn best_candidates(w: &[f64; N_CAND]) -> Vec<usize> {
    let best = fsl::first_best(w).1;
    (0..N_CAND).filter(|&j| w[j] == best).collect()
}

/// The time a file is stamped with: `SOURCE_DATE_EPOCH` (seconds since 1970, the
/// reproducible-builds convention) when set, so that the same command writes the same
/// bytes; the clock otherwise.
fn now() -> std::time::SystemTime {
    match std::env::var("SOURCE_DATE_EPOCH").ok().and_then(|s| s.trim().parse::<u64>().ok()) {
        Some(s) => std::time::UNIX_EPOCH + std::time::Duration::from_secs(s),
        None => std::time::SystemTime::now(),
    }
}

fn grid(w: &[Vec<f64>], what: &str) -> Result<(), ValueError> {
    if w.len() != N_RULES || w.iter().any(|r| r.len() != N_CAND) {
        return Err(format!("{what}: {N_RULES} rows of {N_CAND} worths are needed").into());
    }
    if w.iter().flatten().any(|v| !v.is_finite() || v.abs() > 1e12) {
        return Err(format!("{what}: every worth must be a finite number within 1e12").into());
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::initial_agent;
    use crate::learn::Supervision;

    fn training() -> Arc<Arena> {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
        Arc::new(Arena::load(&p, 3.5).unwrap())
    }

    #[test]
    fn a_controller_file_round_trips() {
        let cfg = Config::default();
        let arena = training();
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 3);
        let mut l = Learning::new(arena.clone(), &cfg, agent, 3);
        for _ in 0..3000 {
            l.step();
        }
        let s =
            SavedController::new(Method::FSL, l.agent(), Some(&Worths::default()), Some(&l), &cfg, &arena, 3).unwrap();
        let text = s.to_toml();
        let back = SavedController::parse(Path::new("c.toml"), &text).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.consequents(), Consequents::Worths(l.agent().worths().unwrap().clone()));
    }

    #[test]
    fn resumed_learning_equals_learning_that_never_stopped() {
        let cfg = Config::default();
        let arena = training();
        for method in [Method::SFSL, "fsl-lambda".parse().unwrap(), "fql".parse().unwrap()] {
            let rows = crate::demo::read(&Path::new(env!("CARGO_MANIFEST_DIR")).join("demos/training.csv")).unwrap();
            let sup = crate::demo::supervision(&rows, &cfg);
            let mut a = Learning::new(arena.clone(), &cfg, initial_agent(method, &sup, &cfg, 5), 5);
            // Learn to an episode boundary, save, and go on both ways.
            while a.records().len() < 12 || a.env().episode().steps != 0 {
                a.step();
            }
            let saved = SavedController::new(method, a.agent(), None, Some(&a), &cfg, &arena, 5).unwrap();
            let saved = SavedController::parse(Path::new("s.toml"), &saved.to_toml()).unwrap();
            assert!(saved.resume.as_ref().unwrap().at_boundary);
            let mut b = saved.resume_learning(arena.clone(), &cfg).unwrap();
            assert_eq!(b.records(), a.records());
            for k in 0..20_000 {
                let (x, y) = (a.step(), b.step());
                assert_eq!(x, y, "{method} step {k} after resuming");
                if x.is_none() {
                    break;
                }
            }
            assert!(b.agent().learning_steps() > saved.learning_steps, "{method}: learning went on");
            assert_eq!(a.agent().worths(), b.agent().worths(), "{method}");
            assert_eq!(a.agent().learning_steps(), b.agent().learning_steps());
        }
    }

    #[test]
    fn the_robot_rotation_is_the_test_agents_action_where_no_rule_ties() {
        use rand::{Rng, SeedableRng};
        let cfg = Config::default();
        let arena = training();
        let mut rng = crate::seeds::SimRng::seed_from_u64(4);
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 1);
        let mut s = SavedController::new(Method::FSL, agent.as_ref(), None, None, &cfg, &arena, 1).unwrap();
        for row in s.worths.as_mut().unwrap() {
            row.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
        }
        let mut test = s.test_agent();
        let mut env = crate::task::Env::new(arena.clone(), &cfg).auto_recovering();
        let sampled = || crate::task::Episode::Sampled { face_goal: false };
        let mut obs = env.reset(sampled(), &mut rng).unwrap();
        let mut avoid = 0;
        for _ in 0..5000 {
            let a = test.act(&obs, &mut rng);
            assert_eq!(s.rotation(&obs.raw, obs.theta_deg), a.clamp(-45.0, 45.0), "{obs:?}");
            avoid += usize::from(obs.behaviour == Behaviour::Avoid);
            let t = env.step(rng.random_range(-45.0..45.0), &mut rng);
            obs = if t.done() { env.reset(sampled(), &mut rng).unwrap() } else { t.obs };
        }
        assert!(avoid > 500, "only {avoid} avoidance steps");
    }

    #[test]
    fn a_tie_goes_to_the_candidate_nearest_straight_ahead() {
        assert_eq!(CANDIDATES[robot_pick(&[0.0; N_CAND])], 0.0);
        let mut w = [0.0; N_CAND];
        w[0] = 1.0;
        w[12] = 1.0;
        assert_eq!(robot_pick(&w), 0, "-45 and +45 tie: the negative first");
        w[9] = 1.0;
        assert_eq!(CANDIDATES[robot_pick(&w)], 15.0);
        assert_eq!(best_candidates(&w), vec![0, 9, 12]);
    }

    #[test]
    fn bad_files_are_refused_by_name() {
        let cfg = Config::default();
        let arena = training();
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 1);
        let good = SavedController::new(Method::FSL, agent.as_ref(), None, None, &cfg, &arena, 1).unwrap().to_toml();
        let p = Path::new("bad.toml");
        for (text, what) in [
            (good.replace("schema = 1", "schema = 2"), "schema 2"),
            (good.replace("method = \"fsl\"", "method = \"dqn\""), "unknown method"),
            (good.replacen("0.0, ", "nan, ", 1), "finite"),
            (good.replacen("[0.0, ", "[", 1), "24 rows of 13"),
            (good[..good.len() / 2].to_string(), "bad.toml:"),
            (good.replace("near_full = 0.25", "near_full = 7.0"), "fuzzy.near_full"),
            (format!("{good}\nextra = 1\n"), "unknown field"),
        ] {
            let e = SavedController::parse(p, &text).unwrap_err();
            let m = e.to_string();
            assert!(m.starts_with("bad.toml") && (m.contains(what) || e.message.contains(what)), "{what}: {m}");
        }
    }
}
