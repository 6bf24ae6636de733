//! `sfsl._sfsl`: the native half of the Python package. The task's `Env` (its rules, its
//! arenas, its reward and recovery) for one robot ([`env`]), a vector of them stepped in
//! one call ([`vec_env`]), the paper's protocol for an agent written in Python
//! ([`protocol`]); here, what they share, a saved controller's greedy policy, the batch and
//! the module. The Gymnasium classes around them are in `python/sfsl/`.
//!
//! Observations, actions and the vector env's results cross the boundary as numpy arrays
//! (the `numpy` crate), made and read in Rust: no Python loop. The single env's step
//! checks the action, scales the observation and builds the info in one call, and the
//! vector env steps its robots in parallel (rayon) with the GIL released.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyIOError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use sfsl::agent::{Agent, Method};
use sfsl::config::Config;
use sfsl::control::behaviour::Behaviour;
use sfsl::error::{Error, InputError};
use sfsl::experiment::{self as setup, Inputs, Sources};
use sfsl::experiment::{Keep, SavedController, run_batch};
use sfsl::learn::fsl::CANDIDATES;
use sfsl::seeds::{SimRng, rng_for, stream};
use sfsl::sim::Arena;
use sfsl::sim::ir::{GROUPS, IR_MAX};
use sfsl::task::Observation;
use sfsl::task::{Episode, MAX_ROTATION_DEG};

mod env;
mod protocol;
mod vec_env;

use env::NativeEnv;
use protocol::{NativeAgent, Tally, protocol_run, protocol_settings, protocol_test, table_means};
use vec_env::NativeVecEnv;

/// An input error as Python's ValueError, with the same message (file, line, column).
fn input_err(e: InputError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn err(e: Error) -> PyErr {
    match e {
        Error::Input(i) => input_err(i),
        other => PyIOError::new_err(other.to_string()),
    }
}

fn load_config(config: Option<PathBuf>, noise: bool) -> PyResult<Config> {
    setup::load_config(config.as_deref(), !noise).map_err(input_err)
}

/// Values in an observation row: the eight raw IR values and theta, or the paper's three
/// groups and theta.
fn obs_width(grouped: bool) -> usize {
    if grouped { GROUPS.len() + 1 } else { 9 }
}

/// The observation as the Python side sees it, written into `out` (its row,
/// [`obs_width`] long).
fn obs_into(o: &Observation, grouped: bool, out: &mut [f64]) {
    let n = out.len() - 1;
    if grouped {
        out[..n].copy_from_slice(&o.groups.values());
    } else {
        out[..n].copy_from_slice(&o.raw);
    }
    out[n] = o.theta_deg;
}

/// A row scaled to the normalized space: the IR values over their maximum, theta over
/// 180°, in float32.
fn scaled(row: &[f64]) -> impl Iterator<Item = f32> + '_ {
    let last = row.len() - 1;
    row.iter().enumerate().map(move |(i, x)| (if i == last { x / 180.0 } else { x / IR_MAX }) as f32)
}

/// One observation row as an array of the space's dtype: float32 scaled, or float64 raw.
fn obs_row<'py>(py: Python<'py>, row: &[f64], normalize: bool) -> Bound<'py, PyAny> {
    if normalize { PyArray1::from_iter(py, scaled(row)).into_any() } else { PyArray1::from_slice(py, row).into_any() }
}

/// Observation rows, robot-major, as a (rows, width) array of the space's dtype.
fn obs_rows<'py>(py: Python<'py>, v: Vec<f64>, width: usize, normalize: bool) -> PyResult<Bound<'py, PyAny>> {
    let rows = v.len() / width;
    if normalize {
        // Row by row into a buffer of the right size (a flat_map's collect grows it).
        let mut s: Vec<f32> = Vec::with_capacity(v.len());
        for row in v.chunks_exact(width) {
            s.extend(scaled(row));
        }
        Ok(PyArray1::from_vec(py, s).reshape([rows, width])?.into_any())
    } else {
        Ok(PyArray1::from_vec(py, v).reshape([rows, width])?.into_any())
    }
}

fn f64_bytes<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyBytes> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    PyBytes::new(py, &bytes)
}

fn behaviour_name(b: Behaviour) -> &'static str {
    match b {
        Behaviour::Avoid => "avoid",
        Behaviour::Seek => "seek",
    }
}

/// One robot: the task's environment (recovering by itself after a failure, so that the
/// observation returned is where the next action is taken) with the run's generator,
/// episode by episode as the batch draws them.
struct Robot {
    env: sfsl::task::Env,
    rng: SimRng,
    seed: u64,
    episode: u64,
    /// In the seek behaviour the paper's fixed goal-seeking rule steers (the action is
    /// ignored), so a learner acts only where the paper's does.
    seek_rule: Option<sfsl::agent::Controller>,
}

/// The options both envs take besides their spaces: the configuration (a file or the
/// defaults), the sensor noise and the step limit.
#[derive(Clone)]
struct Options {
    config: Option<PathBuf>,
    noise: bool,
    /// The episode's step limit in place of the configuration's `protocol.max_steps`
    /// (checked against that key's range).
    max_steps: Option<i64>,
}

impl Options {
    /// The configuration these options make, checked.
    fn config(&self) -> PyResult<Config> {
        let mut cfg = load_config(self.config.clone(), self.noise)?;
        if let Some(n) = self.max_steps {
            // Out of a u32, 0 (which the key's range refuses, naming it).
            cfg.protocol.max_steps = u32::try_from(n).unwrap_or(0);
            cfg.validate().map_err(|e| PyValueError::new_err(format!("max_episode_steps={n}: {e}")))?;
        }
        Ok(cfg)
    }
}

/// Where and how an episode started: the reset's info.
#[derive(Clone, Copy, Default)]
struct Started {
    /// The run seed and the episode (from 1).
    seed: u64,
    episode: u64,
    /// The start pose (x cm, y cm, heading radians) and the goal (x cm, y cm).
    start: [f64; 3],
    goal: [f64; 2],
}

impl Started {
    /// The info of a single env's reset.
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        // numpy values, so SyncVectorEnv batches them as the vector env does: a uint64
        // array of seeds (a seed may pass 2**63), (n, 3) starts and (n, 2) goals.
        d.set_item("seed", py.import("numpy")?.getattr("uint64")?.call1((self.seed,))?)?;
        d.set_item("episode_number", self.episode)?;
        d.set_item("start", PyArray1::from_slice(py, &self.start))?;
        d.set_item("goal", PyArray1::from_slice(py, &self.goal))?;
        Ok(d)
    }
}

/// An episode's end: `goal` (terminated: `reached`) or `time limit` (truncated). A failure
/// never ends an episode (the recovery backs up and turns), so it is no reason of an
/// ending.
fn end_reason(reached: bool) -> &'static str {
    if reached { "goal" } else { "time limit" }
}

/// An ended episode's success: the goal, with no failure on the way.
fn success(reached: bool, failures: u32) -> bool {
    reached && failures == 0
}

impl Robot {
    fn new(arena: Arc<Arena>, cfg: &Config, seek_rule: bool) -> PyResult<Robot> {
        let env = sfsl::task::Env::new(arena, cfg).auto_recovering();
        env.check_room().map_err(input_err)?;
        Ok(Robot {
            env,
            rng: rng_for(0, &[stream::POLICY]),
            seed: 0,
            episode: 0,
            seek_rule: seek_rule.then(|| sfsl::agent::Controller::new(cfg)),
        })
    }

    /// A new episode: with `seed`, the first episode of that run seed; without, the next
    /// one. Its start and goal are the batch's for (seed, episode).
    fn reset(&mut self, seed: Option<u64>) -> PyResult<Observation> {
        if let Some(s) = seed {
            self.seed = s;
            self.episode = 0;
            self.rng = rng_for(s, &[stream::POLICY]);
        }
        let k = self.episode;
        self.episode += 1;
        self.env.reset(Episode::Drawn { run_seed: self.seed, k }, &mut self.rng).map_err(input_err)
    }

    /// The episode running: its seed, number, start and goal.
    fn started(&self) -> Started {
        let p = self.env.start();
        Started { seed: self.seed, episode: self.episode, start: [p.x, p.y, p.heading], goal: self.env.goal() }
    }

    /// One control step (with the recovery after a failure) with `rotation_deg`, or the
    /// seek rule's rotation where it steers.
    fn step(&mut self, rotation_deg: f64) -> sfsl::task::Transition {
        let rotation = match &self.seek_rule {
            Some(ctl) if self.env.observation().behaviour == Behaviour::Seek => ctl.seek(self.env.observation()),
            _ => rotation_deg,
        };
        self.env.step(rotation, &mut self.rng)
    }

    /// The failures of the episode running (or just ended).
    fn failures(&self) -> u32 {
        self.env.episode().failures
    }
}

/// The rotation (degrees) of an action of the form given: a candidate's index (discrete:
/// an integer 0..12), or a number clipped to the Box (Gymnasium's convention: ±45°, or
/// ±1 times 45° when normalized). The one decoder of the single env, the vector env and
/// the protocol's adapter; a value that is not finite, or not a candidate's index, is
/// ValueError.
pub(crate) fn decode_action(action: f64, discrete: bool, normalize: bool) -> PyResult<f64> {
    if !action.is_finite() {
        return Err(PyValueError::new_err(format!("an action must be a finite number, got {action}")));
    }
    if !discrete {
        return Ok(if normalize {
            action.clamp(-1.0, 1.0) * MAX_ROTATION_DEG
        } else {
            action.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG)
        });
    }
    let k = action as i64;
    if action.fract() != 0.0 || !(0..CANDIDATES.len() as i64).contains(&k) {
        return Err(PyValueError::new_err(format!("a discrete action is 0..12, got {action}")));
    }
    Ok(CANDIDATES[k as usize])
}

fn load_arena(path: &Path, cfg: &Config) -> PyResult<Arc<Arena>> {
    setup::load_arena(path, cfg).map_err(input_err)
}

/// A saved controller's greedy policy (`sfsl.Controller`).
#[pyclass(module = "sfsl._sfsl", unsendable)]
struct NativeController {
    agent: Box<dyn Agent>,
    method: String,
    rng: SimRng,
    threshold: f64,
}

#[pymethods]
impl NativeController {
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let saved = SavedController::load(&path).map_err(input_err)?;
        let threshold = saved.controller.detect_threshold;
        Ok(NativeController {
            agent: saved.test_agent(),
            method: saved.method.clone(),
            rng: rng_for(saved.seed, &[stream::TEST]),
            threshold,
        })
    }

    /// The greedy rotation (degrees) for eight raw IR values and the goal angle.
    fn act(&mut self, obs: Vec<f64>) -> PyResult<f64> {
        if obs.len() != 9 || obs.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err("act needs 9 finite values: 8 raw IR readings and theta in degrees"));
        }
        let mut raw = [0.0; 8];
        raw.copy_from_slice(&obs[..8]);
        let o = Observation::from_raw(&raw, obs[8], self.threshold);
        Ok(self.agent.act(&o, &mut self.rng))
    }

    #[getter]
    fn method(&self) -> String {
        self.method.clone()
    }
}

/// Table 1 as the binary's `--json` writes it, as a JSON string.
#[pyfunction]
#[pyo3(signature = (runs=30, seed=1, methods=None, arena=None, test_arenas=None, demos=None, config=None, noise=true))]
#[allow(clippy::too_many_arguments)]
fn run_batch_json(
    py: Python<'_>,
    runs: u32,
    seed: u64,
    methods: Option<Vec<String>>,
    arena: Option<PathBuf>,
    test_arenas: Option<Vec<PathBuf>>,
    demos: Option<PathBuf>,
    config: Option<PathBuf>,
    noise: bool,
) -> PyResult<String> {
    let methods: Vec<Method> = match methods {
        Some(m) => {
            m.iter().map(|s| s.parse::<Method>().map_err(|e| PyValueError::new_err(e.0))).collect::<PyResult<_>>()?
        }
        None => Method::DEFAULT.to_vec(),
    };
    if runs == 0 {
        return Err(PyValueError::new_err("runs must be at least 1"));
    }
    let src = Sources {
        train: arena.unwrap_or_else(|| sfsl::experiment::DEFAULT_TRAIN.into()),
        tests: test_arenas.unwrap_or_default(),
        demos,
        config,
        no_noise: !noise,
    };
    py.allow_threads(|| {
        let inputs = Inputs::load(&src, methods.iter().any(|m| m.supervised())).map_err(Error::from)?;
        let exp = inputs.experiment(inputs.cfg.clone(), None);
        let b = run_batch(&exp, &methods, seed, 0, runs, Keep::SUMMARY, &|| {}).map_err(Error::from)?;
        let report = sfsl::report::Report::new(&exp, &b, &inputs.labels);
        Ok::<String, Error>(report.compact_json().to_string())
    })
    .map_err(err)
}

/// The paper's 13 candidate rotations (degrees).
#[pyfunction]
fn candidates() -> Vec<f64> {
    CANDIDATES.to_vec()
}

/// The action space's bound: a rotation is within ±this many degrees.
#[pyfunction]
fn max_rotation_deg() -> f64 {
    MAX_ROTATION_DEG
}

/// The sensor groups of Eq. 7, in the order of the grouped observation.
#[pyfunction]
fn group_names() -> Vec<&'static str> {
    GROUPS.iter().map(|g| g.name).collect()
}

/// The largest raw IR reading.
#[pyfunction]
fn ir_max() -> f64 {
    IR_MAX
}

#[pymodule]
fn _sfsl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeEnv>()?;
    m.add_class::<NativeVecEnv>()?;
    m.add_class::<NativeController>()?;
    m.add_function(wrap_pyfunction!(run_batch_json, m)?)?;
    m.add_class::<NativeAgent>()?;
    m.add_function(wrap_pyfunction!(protocol_run, m)?)?;
    m.add_function(wrap_pyfunction!(protocol_test, m)?)?;
    m.add_function(wrap_pyfunction!(protocol_settings, m)?)?;
    m.add_function(wrap_pyfunction!(table_means, m)?)?;
    m.add_class::<Tally>()?;
    m.add_function(wrap_pyfunction!(candidates, m)?)?;
    m.add_function(wrap_pyfunction!(max_rotation_deg, m)?)?;
    m.add_function(wrap_pyfunction!(ir_max, m)?)?;
    m.add_function(wrap_pyfunction!(group_names, m)?)?;
    let info = PyDict::new(m.py());
    info.set_item("version", env!("CARGO_PKG_VERSION"))?;
    m.add("build", info)?;
    Ok(())
}
