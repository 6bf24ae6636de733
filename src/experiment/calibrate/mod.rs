//! `sfsl calibrate`: the open choices of the model searched to bring the control
//! condition (FSL) to the paper's row, as experimenters calibrate a simulation before
//! testing the treatment in it. Only FSL runs; SFSL is never looked at.
//!
//! A calibration is three phases, every evaluation FSL's batch of `runs` runs on
//! calibration seeds (all below [`REPORT_SEED`], where reports start):
//! 1. **noise**: the start point (the base configuration's place in the space) on
//!    `noise_blocks` disjoint blocks of seeds, so that the objective's spread at one
//!    point is measured and stated;
//! 2. **search**: `budget` evaluations by an optimiser from a crate (CMA-ES from `cmaes`,
//!    or Nelder-Mead from `argmin`, restarted from the best point when it converges
//!    early), every one on the same block of seeds (common random numbers), in the unit
//!    cube of the space (a point outside it is evaluated at its nearest point inside,
//!    plus a penalty of 10 times the squared distance);
//! 3. **re-evaluation**: the `finalists` best distinct points of the search (by the
//!    objective where they were evaluated, the penalty aside) on
//!    `final_factor` times as many runs, on seeds the search did not use; the chosen
//!    point is the best of them there.
//!
//! Every evaluation is kept in order ([`CalibrationState`]), saved after each one, and
//! a resumed calibration replays the optimiser against the evaluations already made
//! (checking that it asks for the same points, bit for bit) before computing new ones:
//! the optimisers are deterministic given their seed and the values they are told, and
//! the batch is deterministic on any number of threads, so a calibration killed and
//! resumed ends where one that never stopped ends, byte for byte.

pub mod journal;
pub mod objective;
pub mod profile;
pub mod sensitivity;
pub mod space;

use serde::{Deserialize, Serialize};

use super::setup::Inputs;
use crate::config::Config;
use crate::error::{Error, InputError};
use crate::seeds::{rng_for, stream};
use objective::{Measured, Terms, objective};
use space::Space;

/// The first seed of the reports; every calibration seed stays below it.
pub const REPORT_SEED: u64 = 1001;
/// The objective of an evaluation that could not run (its error is kept with it).
pub const FAILED: f64 = 1e6;

/// The optimiser of the search phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "workbench", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Optimiser {
    /// CMA-ES (the `cmaes` crate): a population per generation, default size 4 + 3 ln d.
    Cmaes,
    /// Nelder-Mead (the `argmin` crate): a simplex of d + 1 points.
    NelderMead,
}

impl Optimiser {
    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Optimiser::Cmaes => "cmaes",
            Optimiser::NelderMead => "nelder-mead",
        }
    }
}

/// The phase of an evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Phase {
    /// The start point on one block of seeds.
    Noise,
    /// A point the optimiser asked for.
    Search,
    /// A finalist on more runs.
    Reevaluate,
}

/// One evaluation: FSL's batch at one point of the space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Its place in the order made (0-based).
    pub index: usize,
    /// Its phase.
    pub phase: Phase,
    /// The point asked for, in the unit cube's coordinates (possibly outside it).
    pub asked: Vec<f64>,
    /// The point evaluated (`asked` clamped into the cube).
    pub unit: Vec<f64>,
    /// The keys' values there, in the space's order.
    pub values: Vec<f64>,
    /// The first run seed of its batch.
    pub first_seed: u64,
    /// Its runs.
    pub runs: u32,
    /// FSL's means (None when the batch could not run).
    pub measured: Option<Measured>,
    /// The objective's terms (total [`FAILED`] when the batch could not run).
    pub terms: Terms,
    /// 10 × the squared distance of `asked` outside the cube.
    pub penalty: f64,
    /// Why the batch could not run, if it could not.
    pub error: Option<String>,
}

impl Evaluation {
    /// What the optimiser was told: the objective plus the penalty.
    pub fn score(&self) -> f64 {
        self.terms.total + self.penalty
    }
}

/// The settings of a calibration, as `sfsl calibrate` takes them and its state file keeps
/// them (the one statement of them: the command line flattens this struct).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "workbench", derive(clap::Args))]
pub struct CalibrationSettings {
    /// FSL runs per evaluation.
    #[cfg_attr(feature = "workbench", arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000)))]
    pub runs: u32,
    /// The first calibration seed (every seed stays below 1001, where reports start).
    #[cfg_attr(feature = "workbench", arg(long, default_value_t = 1))]
    pub seed: u64,
    /// Evaluations of the search (each of --runs runs; at most 100000, whose state
    /// stays well within what --resume reads).
    #[cfg_attr(feature = "workbench", arg(long, value_parser = clap::value_parser!(u32).range(1..=100_000)))]
    pub budget: u32,
    /// The optimiser of the search phase.
    #[cfg_attr(feature = "workbench", arg(long, value_enum, default_value = "cmaes"))]
    pub optimiser: Optimiser,
    /// Seed blocks the start point is evaluated on, for the objective's noise.
    #[cfg_attr(feature = "workbench", arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100)))]
    pub noise_blocks: u32,
    /// Best points of the search re-evaluated at the end.
    #[cfg_attr(feature = "workbench", arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100)))]
    pub finalists: u32,
    /// Their runs, as a multiple of --runs (on seeds the search did not use).
    #[cfg_attr(feature = "workbench", arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100)))]
    pub final_factor: u32,
}

/// What fixes a calibration: a state is resumed only with the same key.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StateKey {
    /// FNV-1a of the space file.
    pub space: String,
    /// FNV-1a of the base configuration's TOML.
    pub config: String,
    /// FNV-1a of the training arena and of each test arena.
    pub arenas: Vec<String>,
    /// The calibration's settings.
    #[serde(flatten)]
    pub settings: CalibrationSettings,
}

/// Every evaluation made so far, with the key that made them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationState {
    /// The format's version.
    pub schema: u32,
    /// What fixes the calibration.
    pub key: StateKey,
    /// The evaluations, in order.
    pub evaluations: Vec<Evaluation>,
}

impl CalibrationState {
    /// The state saved in `dir` (`--resume`): the journal of an unfinished calibration
    /// ([`journal::JOURNAL`]), else the whole state a finished one wrote (`name`).
    /// The file read is returned with it, for messages.
    pub fn load_from(dir: &std::path::Path, name: &str) -> Result<(CalibrationState, std::path::PathBuf), InputError> {
        let j = dir.join(journal::JOURNAL);
        if j.exists() {
            return journal::load_journal(&j).map(|s| (s, j));
        }
        let path = dir.join(name);
        if !path.exists() {
            return Err(InputError::invalid(
                &j,
                format!("no saved calibration here (nor {name}): --resume goes on from one that was paused or killed"),
            ));
        }
        let text = crate::files::read_text_with_limit(&path, crate::files::MAX_RESULTS_BYTES)?;
        let state = serde_json::from_str(&text)
            .map_err(|e| InputError::at_line(&path, e.line(), format!("not a calibration state: {e}")))?;
        Ok((state, path))
    }

    /// Checks a saved state against what this calibration makes of it (`--resume`
    /// trusted it: an edited index panicked, values that disagreed with their unit
    /// coordinates were written as the chosen configuration): the format's version;
    /// each evaluation's index its place; its point of the space's size, `unit` the
    /// clamp of `asked` and `values` the space's values there, bit for bit; the penalty
    /// and the objective's terms those of `asked` and the measured figures; the figures
    /// finite and within [0, 1e12]; an error exactly when nothing was measured. The
    /// message names the evaluation and the field.
    pub fn check(&self, space: &Space) -> Result<(), String> {
        if self.schema != journal::STATE_SCHEMA {
            return Err(format!("schema: {} is not this version's ({})", self.schema, journal::STATE_SCHEMA));
        }
        let d = space.params.len();
        for (i, e) in self.evaluations.iter().enumerate() {
            let at = |f: &str, m: &str| format!("evaluations[{i}].{f}: {m}");
            if e.index != i {
                return Err(at("index", &format!("{} is not its place, {i}", e.index)));
            }
            if e.asked.len() != d || e.unit.len() != d || e.values.len() != d {
                return Err(at("asked", &format!("a point of the space has {d} coordinates")));
            }
            if e.runs == 0 {
                return Err(at("runs", "at least one"));
            }
            let bits = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
            let (unit, values, penalty) = point(space, &e.asked);
            if e.asked.iter().any(|x| !x.is_finite()) || !bits(&unit, &e.unit) {
                return Err(at("unit", "not the point asked for, clamped into the cube"));
            }
            if !bits(&values, &e.values) {
                return Err(at("values", "not the space's values at the point's unit coordinates"));
            }
            if penalty.to_bits() != e.penalty.to_bits() {
                return Err(at("penalty", "not 10 times the squared distance outside the cube"));
            }
            match (&e.measured, &e.error) {
                (Some(m), None) => {
                    let figures = [m.ldi, m.failure_rate_1, m.failure_rate_2, m.early_failures, m.reached];
                    let ok = |v: f64| v.is_finite() && (0.0..=1e12).contains(&v);
                    if !figures.into_iter().chain(m.distance_cm).all(ok) {
                        return Err(at("measured", "a figure is not a finite number within [0, 1e12]"));
                    }
                    if objective(m, space.goal()) != e.terms {
                        return Err(at("terms", "not the objective of the measured figures"));
                    }
                }
                (None, Some(_)) => {
                    if e.terms.total != FAILED {
                        return Err(at("terms", &format!("an evaluation that could not run scores {FAILED}")));
                    }
                }
                _ => return Err(at("error", "an evaluation has measured figures or an error, one of them")),
            }
        }
        Ok(())
    }
}

/// The point evaluated for `asked`: its unit coordinates (clamped into the cube), the
/// keys' values there, and the penalty, 10 times the squared distance outside the cube.
fn point(space: &Space, asked: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
    let unit: Vec<f64> = asked.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    let values = space.params.iter().zip(&unit).map(|(p, &u)| p.value(u)).collect();
    let penalty = 10.0 * asked.iter().zip(&unit).map(|(a, u)| (a - u) * (a - u)).sum::<f64>();
    (unit, values, penalty)
}

/// What a calibration runs.
pub struct CalibrationSpec<'a> {
    /// The base configuration (the keys the space does not search), arenas, test arenas.
    pub inputs: &'a Inputs,
    /// The space searched.
    pub space: &'a Space,
    /// The runs, seeds, budget, optimiser and phases.
    pub settings: CalibrationSettings,
}

impl CalibrationSpec<'_> {
    /// The key of this calibration.
    pub fn key(&self) -> Result<StateKey, Error> {
        let mut arenas = vec![format!("{:016x}", self.inputs.train.content_hash)];
        arenas.extend(self.inputs.tests.iter().map(|a| format!("{:016x}", a.content_hash)));
        Ok(StateKey {
            space: format!("{:016x}", self.space.hash),
            config: self.inputs.cfg.hash().map_err(|e| InputError::invalid("--config".as_ref(), e.0))?,
            arenas,
            settings: self.settings,
        })
    }

    /// The first seed of the re-evaluation's block (after the noise blocks).
    pub fn final_seed(&self) -> u64 {
        let s = &self.settings;
        s.seed + u64::from(s.noise_blocks) * u64::from(s.runs)
    }

    /// Evaluations a whole calibration makes.
    pub fn total(&self) -> usize {
        let s = &self.settings;
        (s.noise_blocks + s.finalists) as usize + s.budget as usize
    }

    /// Checks the seeds stay below [`REPORT_SEED`] and the counts are sensible.
    pub fn check(&self) -> Result<(), InputError> {
        let flag = |f: &str, m: String| InputError::invalid(std::path::Path::new(f), m);
        let s = &self.settings;
        if s.runs == 0 || s.budget == 0 || s.noise_blocks == 0 || s.finalists == 0 || s.final_factor == 0 {
            return Err(flag(
                "--budget",
                "runs, budget, noise blocks, finalists and their factor must be at least 1".into(),
            ));
        }
        let last = self.final_seed() + u64::from(s.final_factor) * u64::from(s.runs);
        if s.seed == 0 || last > REPORT_SEED {
            return Err(flag(
                "--seed",
                format!(
                    "the calibration's seeds {}..{} must stay within 1..{REPORT_SEED}, where reports start ({} noise blocks and {}x the runs for the finalists, of {} runs)",
                    s.seed, last, s.noise_blocks, s.final_factor, s.runs
                ),
            ));
        }
        Ok(())
    }
}

/// The end of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Every evaluation, in order.
    pub state: CalibrationState,
    /// The index of the chosen evaluation (a re-evaluation).
    pub chosen: usize,
    /// The configuration at the chosen point.
    pub config: Config,
}

/// The evaluations, made or replayed, and what the search needs of them.
struct Evaluator<'a, 'b> {
    spec: &'a CalibrationSpec<'b>,
    replay: Vec<Evaluation>,
    state: CalibrationState,
    searched: usize,
    progress: &'a (dyn Fn(&Evaluation) + Sync),
    save: &'a mut dyn FnMut(&CalibrationState) -> Result<(), Error>,
    /// New evaluations to make before pausing (`--stop-after`), if any.
    stop_after: Option<usize>,
    /// New evaluations made and saved.
    made: usize,
    /// What stops the calibration: the first error (a state that diverged, a failed
    /// save), or the pause.
    stop: Option<Stop>,
}

/// Why a calibration stopped before its end.
enum Stop {
    Failed(Error),
    Paused,
}

impl Evaluator<'_, '_> {
    fn evaluate(&mut self, phase: Phase, asked: &[f64], first_seed: u64, runs: u32) -> Option<f64> {
        if self.stop.is_some() {
            return None;
        }
        let index = self.state.evaluations.len();
        let e = if let Some(old) = self.replay.get(index) {
            let same = old.phase == phase
                && old.first_seed == first_seed
                && old.runs == runs
                && old.asked.len() == asked.len()
                && old.asked.iter().zip(asked).all(|(a, b)| a.to_bits() == b.to_bits());
            if !same {
                self.stop = Some(Stop::Failed(
                    InputError::invalid(
                        std::path::Path::new("--resume"),
                        format!("evaluation {index} of the saved state is not the one this calibration asks for: the state was made by another version or another input"),
                    )
                    .into(),
                ));
                return None;
            }
            if phase == Phase::Search {
                old.clone()
            } else {
                // What is reported (the noise, the finalists) is never taken from the file:
                // it is run again, and a saved figure that differs stops the calibration.
                let again = self.compute(index, phase, asked, first_seed, runs);
                if &again != old {
                    self.stop = Some(Stop::Failed(
                        InputError::invalid(
                            std::path::Path::new("--resume"),
                            format!("evaluation {index} of the saved state is not what running it again gives: the state was edited or made by another version"),
                        )
                        .into(),
                    ));
                    return None;
                }
                again
            }
        } else {
            self.compute(index, phase, asked, first_seed, runs)
        };
        let score = e.score();
        (self.progress)(&e);
        self.state.evaluations.push(e);
        if index >= self.replay.len() {
            if let Err(err) = (self.save)(&self.state) {
                self.stop = Some(Stop::Failed(err));
                return None;
            }
            self.made += 1;
            if self.stop_after == Some(self.made) {
                self.stop = Some(Stop::Paused);
            }
        }
        Some(score)
    }

    fn compute(&self, index: usize, phase: Phase, asked: &[f64], first_seed: u64, runs: u32) -> Evaluation {
        let s = self.spec;
        let (unit, values, penalty) = point(s.space, asked);
        let failed = |error: String| Evaluation {
            index,
            phase,
            asked: asked.to_vec(),
            unit: unit.clone(),
            values: values.clone(),
            first_seed,
            runs,
            measured: None,
            terms: Terms {
                ldi: 0.0,
                failure_rate_1: 0.0,
                failure_rate_2: 0.0,
                distance_cm: 0.0,
                routes: 0.0,
                total: FAILED,
            },
            penalty,
            error: Some(error),
        };
        let cfg = match s.space.config(&s.inputs.cfg, &unit) {
            Ok(c) => c,
            Err(e) => return failed(e.message),
        };
        match Measured::of_fsl(s.inputs, cfg, first_seed, runs) {
            Ok(m) => Evaluation {
                index,
                phase,
                asked: asked.to_vec(),
                unit,
                values,
                first_seed,
                runs,
                measured: Some(m),
                terms: objective(&m, s.space.goal()),
                penalty,
                error: None,
            },
            Err(e) => failed(e.message),
        }
    }

    /// A search evaluation, or None once the budget is spent (or the calibration must stop).
    fn search(&mut self, asked: &[f64]) -> Option<f64> {
        if self.searched >= self.spec.settings.budget as usize {
            return None;
        }
        self.searched += 1;
        let s = &self.spec.settings;
        self.evaluate(Phase::Search, asked, s.seed, s.runs)
    }

    /// The search's best point by its objective (the point evaluated, inside the cube:
    /// the penalty only steers the optimiser back into it).
    fn best_search(&self) -> Option<&Evaluation> {
        self.state
            .evaluations
            .iter()
            .filter(|e| e.phase == Phase::Search)
            .min_by(|a, b| a.terms.total.total_cmp(&b.terms.total).then(a.index.cmp(&b.index)))
    }
}

/// Runs (or resumes, from `resume`'s evaluations) the calibration of `spec`: `progress`
/// is told of every evaluation, `save` is given the state after every new one. With
/// `stop_after`, it pauses once that many new evaluations are saved (`None` then: the
/// state saved is what `--resume` goes on from); a calibration that ends first gives its
/// outcome.
pub fn calibrate(
    spec: &CalibrationSpec,
    resume: Option<CalibrationState>,
    stop_after: Option<usize>,
    progress: &(dyn Fn(&Evaluation) + Sync),
    save: &mut dyn FnMut(&CalibrationState) -> Result<(), Error>,
) -> Result<Option<Outcome>, Error> {
    spec.check()?;
    let key = spec.key()?;
    let set = spec.settings;
    let replay = match resume {
        Some(s) if s.key == key => {
            s.check(spec.space).map_err(|m| InputError::invalid(std::path::Path::new("--resume"), m))?;
            s.evaluations
        }
        Some(_) => {
            return Err(InputError::invalid(
                std::path::Path::new("--resume"),
                "the saved calibration was made with another space, configuration, arena, seed, budget or optimiser",
            )
            .into());
        }
        None => Vec::new(),
    };
    let mut ev = Evaluator {
        spec,
        replay,
        state: CalibrationState { schema: journal::STATE_SCHEMA, key, evaluations: Vec::new() },
        searched: 0,
        progress,
        save,
        stop_after,
        made: 0,
        stop: None,
    };
    let start = spec.space.base_unit(&spec.inputs.cfg, "--config")?;
    for b in 0..set.noise_blocks {
        ev.evaluate(Phase::Noise, &start, set.seed + u64::from(b) * u64::from(set.runs), set.runs);
    }
    let mut opt_seed = rng_for(set.seed, &[stream::CALIBRATE]);
    match set.optimiser {
        Optimiser::Cmaes => search_cmaes(&mut ev, &start, &mut opt_seed),
        Optimiser::NelderMead => search_nelder_mead(&mut ev, &start),
    }
    match ev.stop.take() {
        Some(Stop::Failed(e)) => return Err(e),
        Some(Stop::Paused) => return Ok(None),
        None => {}
    }
    // The finalists: the best distinct points of the search, on fresh seeds.
    let mut finalists: Vec<Vec<f64>> = Vec::new();
    let mut ranked: Vec<&Evaluation> = ev.state.evaluations.iter().filter(|e| e.phase == Phase::Search).collect();
    ranked.sort_by(|a, b| a.terms.total.total_cmp(&b.terms.total).then(a.index.cmp(&b.index)));
    for e in ranked {
        if finalists.len() == set.finalists as usize {
            break;
        }
        if !finalists.iter().any(|f| f.iter().zip(&e.unit).all(|(a, b)| a.to_bits() == b.to_bits())) {
            finalists.push(e.unit.clone());
        }
    }
    for f in &finalists {
        ev.evaluate(Phase::Reevaluate, f, spec.final_seed(), set.runs * set.final_factor);
    }
    match ev.stop.take() {
        Some(Stop::Failed(e)) => return Err(e),
        Some(Stop::Paused) => return Ok(None),
        None => {}
    }
    let chosen = ev
        .state
        .evaluations
        .iter()
        .filter(|e| e.phase == Phase::Reevaluate)
        .min_by(|a, b| a.terms.total.total_cmp(&b.terms.total).then(a.index.cmp(&b.index)))
        .map(|e| e.index)
        .unwrap_or(0);
    // No configuration is written from a point whose batch could not run: it would be
    // "the configuration nearest the target" that the batch then refuses.
    if let Some(e) = ev.state.evaluations.get(chosen).filter(|e| e.measured.is_none()) {
        let ran = ev.state.evaluations.iter().filter(|e| e.measured.is_some()).count();
        let why = e.error.as_deref().unwrap_or("it could not run");
        return Err(InputError::invalid(
            std::path::Path::new("--space"),
            format!(
                "no finalist could run ({ran} of the {} evaluations did; the chosen one: {why}): no configuration is written; choose ranges where episodes can start",
                ev.state.evaluations.len()
            ),
        )
        .into());
    }
    let config = spec.space.config(&spec.inputs.cfg, &ev.state.evaluations[chosen].unit)?;
    Ok(Some(Outcome { state: ev.state, chosen, config }))
}

/// CMA-ES from `start` (step size 0.3 of the cube), restarted from the best point with
/// half the step and the next seed whenever it stops before the budget.
fn search_cmaes(ev: &mut Evaluator, start: &[f64], seeds: &mut crate::seeds::SimRng) {
    use rand::RngCore;
    let mut mean = start.to_vec();
    let mut sigma = 0.3;
    while ev.searched < (ev.spec.settings.budget as usize) && ev.stop.is_none() {
        let seed = seeds.next_u64();
        let before = ev.searched;
        let remaining = (ev.spec.settings.budget as usize) - ev.searched;
        {
            // Past the budget the last generation is told the worst value, and CMA-ES stops
            // at its own count of evaluations.
            let objective = |x: &cmaes::DVector<f64>| ev.search(x.as_slice()).unwrap_or(f64::MAX);
            let options = cmaes::CMAESOptions::new(mean.clone(), sigma).seed(seed).max_function_evals(remaining);
            let Ok(mut cma) = options.build(objective) else { break };
            cma.run();
        }
        if ev.searched == before {
            break;
        }
        if let Some(b) = ev.best_search() {
            mean = b.unit.clone();
        }
        sigma = (sigma / 2.0).max(0.02);
    }
}

/// The cost function argmin's Nelder-Mead calls. Once the budget is spent it answers
/// -f64::MAX without evaluating, below the run's target cost, so argmin stops after that
/// iteration (an Err would not do: argmin unwraps the costs of its first simplex).
struct NelderMeadCost<'r, 'a, 'b> {
    ev: &'r std::cell::RefCell<&'r mut Evaluator<'a, 'b>>,
}

impl argmin::core::CostFunction for NelderMeadCost<'_, '_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Self::Param) -> Result<f64, argmin::core::Error> {
        Ok(self.ev.borrow_mut().search(p).unwrap_or(-f64::MAX))
    }
}

/// Nelder-Mead from a simplex of `start` and a step of 0.2 along each axis (inward at the
/// cube's edge), restarted from the best point with half the step when it converges.
fn search_nelder_mead(ev: &mut Evaluator, start: &[f64]) {
    use argmin::core::Executor;
    use argmin::solver::neldermead::NelderMead;
    let mut base = start.to_vec();
    let mut step = 0.2;
    while ev.searched < (ev.spec.settings.budget as usize) && ev.stop.is_none() {
        let mut simplex = vec![base.clone()];
        for i in 0..base.len() {
            let mut v = base.clone();
            v[i] = if v[i] + step <= 1.0 { v[i] + step } else { v[i] - step };
            simplex.push(v);
        }
        let before = ev.searched;
        {
            let cell = std::cell::RefCell::new(&mut *ev);
            let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-9) else { break };
            let run = Executor::new(NelderMeadCost { ev: &cell }, solver);
            let _ = run.configure(|s| s.max_iters(u64::MAX).target_cost(-1e300)).run();
        }
        if ev.searched == before {
            break;
        }
        if let Some(b) = ev.best_search() {
            base = b.unit.clone();
        }
        step = (step / 2.0).max(0.01);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    fn inputs() -> Inputs {
        Inputs::for_tests("arenas/paper-length/test-1.toml")
    }

    fn space() -> Space {
        let text = "[[param]]\nkey = \"robot.step_cm\"\nmin = 0.5\nmax = 1.5\nscale = \"linear\"\n[[param]]\nkey = \"fsl.alpha0\"\nmin = 0.1\nmax = 1.0\nscale = \"log\"\n";
        Space::parse(Path::new("s.toml"), text).unwrap()
    }

    fn spec<'a>(inputs: &'a Inputs, space: &'a Space, optimiser: Optimiser) -> CalibrationSpec<'a> {
        let settings = CalibrationSettings {
            runs: 2,
            seed: 1,
            budget: 9,
            optimiser,
            noise_blocks: 2,
            finalists: 2,
            final_factor: 2,
        };
        CalibrationSpec { inputs, space, settings }
    }

    #[test]
    fn a_calibration_stopped_anywhere_and_resumed_ends_as_one_that_never_stopped() {
        let (inputs, space) = (inputs(), space());
        for optimiser in [Optimiser::Cmaes, Optimiser::NelderMead] {
            let spec = spec(&inputs, &space, optimiser);
            let whole = calibrate(&spec, None, None, &|_| {}, &mut |_| Ok(())).unwrap().unwrap();
            let n = whole.state.evaluations.len();
            assert_eq!(n, spec.total(), "{optimiser:?}: every phase ran");
            let phases: Vec<Phase> = whole.state.evaluations.iter().map(|e| e.phase).collect();
            assert_eq!(&phases[..2], &[Phase::Noise, Phase::Noise]);
            assert_eq!(&phases[n - 2..], &[Phase::Reevaluate, Phase::Reevaluate]);
            assert_eq!(whole.state.evaluations[whole.chosen].phase, Phase::Reevaluate);
            // The finalists run on seeds the search never used, below the report's seeds.
            assert_eq!(whole.state.evaluations[n - 1].first_seed, 1 + 2 * 2);
            for stop_after in [1, 4, n - 1] {
                let mut last = None;
                let mut made = 0;
                let died = calibrate(&spec, None, None, &|_| {}, &mut |s| {
                    made += 1;
                    last = Some(s.clone());
                    if made == stop_after {
                        Err(Error::io(&PathBuf::from("killed"), "write", std::io::ErrorKind::Other.into()))
                    } else {
                        Ok(())
                    }
                });
                assert!(died.is_err());
                let resumed = calibrate(&spec, last, None, &|_| {}, &mut |_| Ok(())).unwrap().unwrap();
                assert_eq!(resumed, whole, "{optimiser:?} stopped after {stop_after}");
                // Paused after as many (`--stop-after`), then resumed: the same end.
                let mut kept = None;
                let paused = calibrate(&spec, None, Some(stop_after), &|_| {}, &mut |s| {
                    kept = Some(s.clone());
                    Ok(())
                });
                assert_eq!(paused.unwrap(), None, "{optimiser:?} pauses after {stop_after}");
                assert_eq!(kept.as_ref().map(|s| s.evaluations.len()), Some(stop_after));
                let resumed = calibrate(&spec, kept, None, &|_| {}, &mut |_| Ok(())).unwrap().unwrap();
                assert_eq!(resumed, whole, "{optimiser:?} paused after {stop_after}");
            }
            // Another key is refused.
            let other = CalibrationSpec { settings: CalibrationSettings { runs: 3, ..spec.settings }, ..spec };
            let e = calibrate(&other, Some(whole.state.clone()), None, &|_| {}, &mut |_| Ok(())).unwrap_err();
            assert!(e.to_string().contains("another space"), "{e}");
        }
    }

    #[test]
    fn the_seeds_stay_below_the_reports() {
        let (inputs, space) = (inputs(), space());
        let ok = spec(&inputs, &space, Optimiser::Cmaes);
        ok.check().unwrap();
        let far = CalibrationSpec {
            settings: CalibrationSettings { runs: 100, noise_blocks: 5, final_factor: 6, ..ok.settings },
            ..ok
        };
        let e = far.check().unwrap_err();
        assert!(e.to_string().contains("1001"), "{e}");
    }
}
