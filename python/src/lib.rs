//! `sfsl._sfsl`: the native half of the Python package. The task's `Env` (its rules, its
//! arenas, its reward and recovery), a vector of them stepped in one call, a saved
//! controller's greedy policy, and the batch. The Gymnasium classes around them are in
//! `python/sfsl/`.
//!
//! Observations, actions and the vector env's results cross the boundary as numpy arrays
//! (the `numpy` crate), made and read in Rust: no Python loop. The single env's step
//! checks the action, scales the observation and builds the info in one call, and the
//! vector env steps its robots in parallel (rayon) with the GIL released.

use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIOError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use sfsl::agent::{Agent, Method};
use sfsl::config::Config;
use sfsl::control::behaviour::Behaviour;
use sfsl::draw::{RasterCache, Scene};
use sfsl::error::{Error, InputError};
use sfsl::experiment::{self as setup, Inputs, Sources};
use sfsl::experiment::{Keep, SavedController, run_batch};
use sfsl::learn::fsl::CANDIDATES;
use sfsl::seeds::{SimRng, rng_for, stream};
use sfsl::sim::Arena;
use sfsl::sim::ir::{GROUPS, IR_MAX};
use sfsl::task::Observation;
use sfsl::task::{Episode, MAX_ROTATION_DEG};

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

/// The observation as the Python side sees it: the eight raw IR values and theta, or
/// the paper's three groups and theta.
fn obs_values(o: &Observation, grouped: bool, out: &mut Vec<f64>) {
    if grouped {
        out.extend_from_slice(&o.groups.values());
        out.push(o.theta_deg);
    } else {
        out.extend_from_slice(&o.raw);
        out.push(o.theta_deg);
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
}

impl Robot {
    fn new(arena: Arc<Arena>, cfg: &Config) -> PyResult<Robot> {
        let env = sfsl::task::Env::new(arena, cfg).auto_recovering();
        env.check_room().map_err(input_err)?;
        Ok(Robot { env, rng: rng_for(0, &[stream::POLICY]), seed: 0, episode: 0 })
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

    /// One control step (with the recovery after a failure).
    fn step(&mut self, rotation_deg: f64) -> sfsl::task::Transition {
        self.env.step(rotation_deg, &mut self.rng)
    }
}

/// The rotation of an action: degrees for the continuous form, a candidate's index
/// (0..13, the paper's -45..45) for the discrete one.
fn rotation(action: f64, discrete: bool) -> PyResult<f64> {
    if !action.is_finite() {
        return Err(PyValueError::new_err(format!("an action must be a finite number, got {action}")));
    }
    if !discrete {
        // The Box convention: out of range is clipped (the environment clamps to ±45°).
        return Ok(action);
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

/// The task of Section 5 for one e-puck (`sfsl.EPuckNavigationEnv` wraps it). The step
/// checks the action, scales the observation and builds the info in Rust: through
/// `gymnasium.make` a step costs little more than Gymnasium's wrappers.
#[pyclass(module = "sfsl._sfsl")]
struct NativeEnv {
    robot: Robot,
    grouped: bool,
    discrete: bool,
    /// Observations scaled to [0, 1] and [-1, 1] in float32, continuous actions in [-1, 1].
    normalize: bool,
    image: Image,
    /// No episode runs: before the first reset, or after one ended.
    needs_reset: bool,
    /// The replay log (pickling): the last seeded reset's seed, then each step's rotation
    /// (NaN for a reset without a seed).
    log_seed: Option<u64>,
    log: Vec<f64>,
    /// In the seek behaviour the fixed goal-seeking rule steers (the action is ignored).
    seek_rule: Option<sfsl::agent::Controller>,
}

/// `gymnasium.error.ResetNeeded(msg)`.
fn reset_needed(py: Python<'_>, msg: &str) -> PyErr {
    match py.import("gymnasium.error").and_then(|m| m.getattr("ResetNeeded")).and_then(|c| c.call1((msg,))) {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// A discrete action: an integer 0..12 (a Python or numpy integer, or an integer array of
/// one element).
fn discrete_action(a: &Bound<'_, PyAny>) -> PyResult<f64> {
    let bad = || PyValueError::new_err(format!("a discrete action is an integer 0..12, got {a}"));
    if a.is_instance_of::<pyo3::types::PyBool>() || a.is_instance_of::<pyo3::types::PyFloat>() {
        return Err(bad());
    }
    let k = match a.extract::<i64>() {
        Ok(k) => k,
        Err(_) => match a.downcast::<PyUntypedArray>() {
            Ok(arr) if arr.len() == 1 && matches!(arr.dtype().kind(), b'i' | b'u') => {
                arr.call_method0("item")?.extract::<i64>()?
            }
            _ => return Err(bad()),
        },
    };
    if !(0..CANDIDATES.len() as i64).contains(&k) {
        return Err(bad());
    }
    Ok(k as f64)
}

/// A continuous action's value: a number, or an array of shape () or (1,).
fn continuous_action(a: &Bound<'_, PyAny>) -> PyResult<f64> {
    // The common cases first, without a call back into Python: float32 and float64
    // arrays of shape (1,).
    if let Ok(arr) = a.downcast::<PyArray1<f32>>()
        && let Ok(r) = arr.try_readonly()
        && let Ok(&[v]) = r.as_slice()
    {
        return finite_action(f64::from(v));
    }
    if let Ok(arr) = a.downcast::<PyArray1<f64>>()
        && let Ok(r) = arr.try_readonly()
        && let Ok(&[v]) = r.as_slice()
    {
        return finite_action(v);
    }
    let v = if let Ok(arr) = a.downcast::<PyUntypedArray>() {
        if !(arr.shape().is_empty() || arr.shape() == [1]) {
            return Err(PyValueError::new_err(format!(
                "a continuous action has shape (1,), got shape {:?}",
                arr.shape()
            )));
        }
        arr.call_method0("item")?.extract::<f64>()
    } else if a.is_none() || a.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyValueError::new_err(format!(
            "a continuous action is a number or an array of shape (1,), got {a}"
        )));
    } else {
        a.extract::<f64>()
    };
    let v = v.map_err(|_| {
        PyValueError::new_err(format!("a continuous action is a number or an array of shape (1,), got {a}"))
    })?;
    finite_action(v)
}

fn finite_action(v: f64) -> PyResult<f64> {
    if !v.is_finite() {
        return Err(PyValueError::new_err(format!("a continuous action must be finite, got {v}")));
    }
    Ok(v)
}

/// The observation as an array of the space's dtype: float32 scaled, or float64 raw.
fn obs_array<'py>(py: Python<'py>, o: &Observation, grouped: bool, normalize: bool) -> Bound<'py, PyAny> {
    let mut v = Vec::with_capacity(9);
    obs_values(o, grouped, &mut v);
    if normalize {
        let last = v.len() - 1;
        let scaled: Vec<f32> =
            v.iter().enumerate().map(|(i, x)| (if i == last { x / 180.0 } else { x / IR_MAX }) as f32).collect();
        PyArray1::from_slice(py, &scaled).into_any()
    } else {
        PyArray1::from_slice(py, &v).into_any()
    }
}

impl NativeEnv {
    /// The rotation of a checked action, or the seek rule's in the seek behaviour.
    fn rotation_of(&self, a: f64) -> PyResult<f64> {
        match &self.seek_rule {
            Some(ctl) if self.robot.env.observation().behaviour == Behaviour::Seek => {
                Ok(ctl.seek(self.robot.env.observation()))
            }
            _ => rotation(a, self.discrete),
        }
    }
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (arena, grouped=false, discrete=false, config=None, noise=true, normalize=false, seek_rule=false))]
    fn new(
        arena: PathBuf,
        grouped: bool,
        discrete: bool,
        config: Option<PathBuf>,
        noise: bool,
        normalize: bool,
        seek_rule: bool,
    ) -> PyResult<Self> {
        let cfg = load_config(config, noise)?;
        let arena = load_arena(&arena, &cfg)?;
        Ok(NativeEnv {
            robot: Robot::new(arena, &cfg)?,
            grouped,
            discrete,
            normalize,
            image: Image::default(),
            needs_reset: true,
            log_seed: None,
            log: Vec::new(),
            seek_rule: seek_rule.then(|| sfsl::agent::Controller::new(&cfg)),
        })
    }

    /// Starts an episode (with `seed`, episode 1 of that run); returns the observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyAny>> {
        let o = self.robot.reset(seed)?;
        match seed {
            Some(s) => {
                self.log_seed = Some(s);
                self.log.clear();
            }
            None => self.log.push(f64::NAN),
        }
        self.needs_reset = false;
        Ok(obs_array(py, &o, self.grouped, self.normalize))
    }

    /// One step: (observation, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>)> {
        if self.needs_reset {
            return Err(reset_needed(py, "call reset() before step(): no episode is running"));
        }
        let a = if self.discrete {
            discrete_action(action)?
        } else {
            let v = continuous_action(action)?;
            // The Box convention: out of range is clipped.
            if self.normalize {
                v.clamp(-1.0, 1.0) * MAX_ROTATION_DEG
            } else {
                v.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG)
            }
        };
        let t = self.robot.step(self.rotation_of(a)?);
        self.log.push(a);
        if t.done() {
            self.needs_reset = true;
        }
        let info = PyDict::new(py);
        info.set_item("failure", t.failure)?;
        info.set_item("contact", t.contact)?;
        info.set_item("behaviour", behaviour_name(t.obs.behaviour))?;
        info.set_item("distance_cm", self.robot.env.world().distance_cm())?;
        Ok((obs_array(py, &t.obs, self.grouped, self.normalize), t.reward, t.reached, t.truncated, info))
    }

    /// The replay log for pickling: (seed of the last seeded reset, bytes of the steps'
    /// rotations with NaN for a reset without a seed, whether a reset is needed).
    fn log_state<'py>(&self, py: Python<'py>) -> (Option<u64>, Bound<'py, PyBytes>, bool) {
        (self.log_seed, f64_bytes(py, &self.log), self.needs_reset)
    }

    /// Replays a [`NativeEnv::log_state`] on a fresh environment: the same state exactly.
    fn restore(&mut self, seed: Option<u64>, log: &[u8], needs_reset: bool) -> PyResult<()> {
        if let Some(s) = seed {
            self.robot.reset(Some(s))?;
            for b in log.chunks_exact(8) {
                let a = f64::from_le_bytes(b.try_into().unwrap_or([0; 8]));
                if a.is_nan() {
                    self.robot.reset(None)?;
                } else {
                    let rot = self.rotation_of(a)?;
                    self.robot.step(rot);
                }
            }
            self.log_seed = Some(s);
            self.log = log.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8]))).collect();
        }
        self.needs_reset = needs_reset;
        Ok(())
    }

    /// The robot's pose (x cm, y cm, heading radians) and the goal (x, y).
    fn state(&self) -> ([f64; 3], [f64; 2]) {
        let p = self.robot.env.world().pose();
        ([p.x, p.y, p.heading], self.robot.env.goal())
    }

    /// The most steps of an episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.robot.env.max_steps()
    }

    /// The arena in text, as the workbench draws it (`cols` x `rows` characters).
    #[pyo3(signature = (cols=122, rows=42))]
    fn render(&self, cols: u16, rows: u16) -> String {
        render_text(&self.robot.env, cols, rows)
    }

    /// The arena as an RGB image at `px_per_cm` pixels a centimetre: (height, width,
    /// bytes of height x width x 3, row 0 at the top).
    #[pyo3(signature = (px_per_cm=2))]
    fn render_rgb<'py>(&mut self, py: Python<'py>, px_per_cm: u32) -> PyResult<(usize, usize, Bound<'py, PyBytes>)> {
        if !(1..=16).contains(&px_per_cm) {
            return Err(PyValueError::new_err(format!("px_per_cm must be 1..16, got {px_per_cm}")));
        }
        let (h, w, v) = self.image.draw(&self.robot.env, px_per_cm);
        Ok((h, w, PyBytes::new(py, &v)))
    }
}

/// The arena's solid pixels, made once per resolution, and the image drawn over them.
#[derive(Default)]
struct Image {
    mask: Option<(u32, usize, usize, Vec<bool>)>,
}

impl Image {
    fn draw(&mut self, env: &sfsl::task::Env, px: u32) -> (usize, usize, Vec<u8>) {
        let arena = env.world().arena().clone();
        let scale = f64::from(px);
        if self.mask.as_ref().is_none_or(|m| m.0 != px) {
            let (w, h) = ((arena.width * scale).ceil() as usize, (arena.height * scale).ceil() as usize);
            let mut mask = vec![false; w * h];
            for r in 0..h {
                for c in 0..w {
                    let p = [(c as f64 + 0.5) / scale, arena.height - (r as f64 + 0.5) / scale];
                    let edge = r == 0 || c == 0 || r + 1 == h || c + 1 == w;
                    mask[r * w + c] = edge || arena.in_solid(p);
                }
            }
            self.mask = Some((px, w, h, mask));
        }
        let Some((_, w, h, mask)) = &self.mask else { return (0, 0, Vec::new()) };
        let (w, h) = (*w, *h);
        let mut img: Vec<u8> =
            mask.iter().flat_map(|&solid| if solid { [60u8, 60, 70] } else { [245u8, 245, 240] }).collect();
        let mut disc = |centre: [f64; 2], radius: f64, rgb: [u8; 3]| {
            let (cx, cy) = (centre[0] * scale, (arena.height - centre[1]) * scale);
            let rr = radius * scale;
            let (r0, r1) = ((cy - rr).floor().max(0.0) as usize, ((cy + rr).ceil() as usize).min(h));
            let (c0, c1) = ((cx - rr).floor().max(0.0) as usize, ((cx + rr).ceil() as usize).min(w));
            for r in r0..r1 {
                for c in c0..c1 {
                    let (dx, dy) = (c as f64 + 0.5 - cx, r as f64 + 0.5 - cy);
                    if dx * dx + dy * dy <= rr * rr {
                        img[3 * (r * w + c)..3 * (r * w + c) + 3].copy_from_slice(&rgb);
                    }
                }
            }
        };
        let start = env.start().pos();
        disc(start, 1.5, [150, 150, 150]);
        disc(env.goal(), 5.0, [40, 170, 60]);
        let pose = env.world().pose();
        disc(pose.pos(), 3.5, [40, 90, 200]);
        // The heading: a short line of small discs from the centre.
        for k in 0..4 {
            let d = 2.0 + 0.5 * f64::from(k);
            disc([pose.x + d * pose.heading.cos(), pose.y + d * pose.heading.sin()], 0.6, [250, 200, 40]);
        }
        (h, w, img)
    }
}

fn render_text(env: &sfsl::task::Env, cols: u16, rows: u16) -> String {
    let cache = RasterCache::default();
    let w = env.world();
    let mut trail = std::iter::empty();
    Scene {
        arena: w.arena(),
        cache: &cache,
        robot: Some(w.pose()),
        percept: Some(w.percept()),
        goal: Some(env.goal()),
        start: Some(env.start().pos()),
        trail: &mut trail,
        paths: &[],
        starts: &[],
        goals: &[],
        numbered: false,
    }
    .text(cols.max(10), rows.max(6))
}

/// N robots in one arena, stepped in one call (`sfsl.EPuckNavigationVectorEnv`). Robot i
/// of a reset with seed s is run seed s + i. A robot whose episode ends starts its next
/// one in the same call (its final observation and info are kept aside).
#[pyclass(module = "sfsl._sfsl")]
struct NativeVecEnv {
    robots: Vec<Robot>,
    grouped: bool,
    discrete: bool,
    /// Same-step autoreset (an ended robot starts its next episode in the same call);
    /// else next-step (Gymnasium's default: the call after the end resets it).
    same_step: bool,
    /// Next-step mode: the robots whose episode ended in the last call.
    pending: Vec<bool>,
    /// Observations scaled to [0, 1] and [-1, 1] in float32.
    normalize: bool,
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (arena, num_envs, grouped=false, discrete=false, config=None, noise=true, same_step=false, normalize=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arena: PathBuf,
        num_envs: usize,
        grouped: bool,
        discrete: bool,
        config: Option<PathBuf>,
        noise: bool,
        same_step: bool,
        normalize: bool,
    ) -> PyResult<Self> {
        if num_envs == 0 || num_envs > 1_000_000 {
            return Err(PyValueError::new_err(format!("num_envs must be 1..1000000, got {num_envs}")));
        }
        let cfg = load_config(config, noise)?;
        let arena = load_arena(&arena, &cfg)?;
        let robots = (0..num_envs).map(|_| Robot::new(arena.clone(), &cfg)).collect::<PyResult<Vec<_>>>()?;
        Ok(NativeVecEnv { robots, grouped, discrete, same_step, pending: vec![false; num_envs], normalize })
    }

    /// Resets every robot; returns the observations as bytes of f64, robot-major.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(self.robots.len() * 9);
        self.pending.fill(false);
        for (i, r) in self.robots.iter_mut().enumerate() {
            let o = r.reset(seed.map(|s| s.wrapping_add(i as u64)))?;
            obs_values(&o, self.grouped, &mut v);
        }
        let width = if self.grouped { GROUPS.len() + 1 } else { 9 };
        obs_matrix(py, v, self.robots.len(), width, self.normalize)
    }

    /// Steps every robot with `actions` (the rotations in degrees, or the candidates'
    /// indices, one per robot), the robots in
    /// parallel on the machine's threads (each robot is its own run: the results do not
    /// depend on the number of threads). Every action is checked before any robot moves.
    /// Returns a [`Stepped`] of bytes; robots that ended have started their next episode
    /// (their final observations, robot by robot, follow).
    fn step<'py>(&mut self, py: Python<'py>, actions: PyReadonlyArray1<'py, f64>) -> PyResult<Stepped<'py>> {
        let n = self.robots.len();
        let actions = actions.as_slice()?;
        if actions.len() != n {
            return Err(PyValueError::new_err(format!("expected {n} actions, got {}", actions.len())));
        }
        // Checked (finite; a candidate's index 0..12) and, for the continuous form, clipped
        // to the Box and scaled from [-1, 1] when normalized.
        let (discrete, normalize) = (self.discrete, self.normalize);
        let rotations: Vec<f64> = actions
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                let r = rotation(a, discrete).map_err(|e| PyValueError::new_err(format!("robot {i}: {e}")))?;
                Ok(match (discrete, normalize) {
                    (true, _) => r,
                    (false, true) => r.clamp(-1.0, 1.0) * MAX_ROTATION_DEG,
                    (false, false) => r.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG),
                })
            })
            .collect::<PyResult<_>>()?;
        let (grouped, same_step) = (self.grouped, self.same_step);
        let width = if grouped { GROUPS.len() + 1 } else { 9 };
        let robots = &mut self.robots;
        let pending = &mut self.pending;
        // Each robot writes its own slots of the outputs: no serial assembly afterwards.
        let mut obs = vec![0.0; n * width];
        let mut last = vec![0.0; n * width];
        let mut rewards = vec![0.0; n];
        let mut distance = vec![0.0; n];
        // terminated, truncated, failure, contact, avoid, reset (next-step), ended (same-step).
        let mut flags = vec![[false; 7]; n];
        let one = |r: &mut Robot,
                   a: f64,
                   pending: &mut bool,
                   (obs, last): (&mut [f64], &mut [f64]),
                   reward: &mut f64,
                   distance: &mut f64,
                   flags: &mut [bool; 7]|
         -> PyResult<()> {
            let mut v = Vec::with_capacity(9);
            if std::mem::take(pending) {
                // Next-step autoreset: this call starts the robot's next episode.
                let next = r.reset(None)?;
                obs_values(&next, grouped, &mut v);
                obs.copy_from_slice(&v);
                *distance = r.env.world().distance_cm();
                flags[5] = true;
                return Ok(());
            }
            let t = r.step(a);
            *reward = t.reward;
            *flags = [t.reached, t.truncated, t.failure, t.contact, t.obs.behaviour == Behaviour::Avoid, false, false];
            *distance = r.env.world().distance_cm();
            obs_values(&t.obs, grouped, &mut v);
            if t.done() && !same_step {
                *pending = true;
            } else if t.done() {
                last.copy_from_slice(&v);
                flags[6] = true;
                v.clear();
                let next = r.reset(None)?;
                obs_values(&next, grouped, &mut v);
            }
            obs.copy_from_slice(&v);
            Ok(())
        };
        let failed: Option<PyErr> = py.allow_threads(|| {
            use rayon::prelude::*;
            if n < PARALLEL_FROM {
                let mut err = None;
                for (i, r) in robots.iter_mut().enumerate() {
                    let (o, l) = (&mut obs[i * width..(i + 1) * width], &mut last[i * width..(i + 1) * width]);
                    let (rw, d, f) = (&mut rewards[i], &mut distance[i], &mut flags[i]);
                    if let Err(e) = one(r, rotations[i], &mut pending[i], (o, l), rw, d, f) {
                        err = Some(e);
                        break;
                    }
                }
                return err;
            }
            (
                robots.par_iter_mut(),
                rotations.par_iter(),
                pending.par_iter_mut(),
                obs.par_chunks_mut(width),
                last.par_chunks_mut(width),
                rewards.par_iter_mut(),
                distance.par_iter_mut(),
                flags.par_iter_mut(),
            )
                .into_par_iter()
                // Eight pieces a thread: large enough that a robot's state stays in one
                // core's cache, small enough to balance robots whose steps cost more (a
                // recovery, a reset). At 1024 robots on 2 threads: 1.83x one thread's with
                // eight, 1.61x with two, 1.57x with sixteen (medians of three runs).
                .with_min_len(n.div_ceil(8 * rayon::current_num_threads()).max(32))
                .map(|(r, &a, p, o, l, rw, d, f)| one(r, a, p, (o, l), rw, d, f))
                .find_any(|r| r.is_err())
                .and_then(Result::err)
        });
        if let Some(e) = failed {
            return Err(e);
        }
        let flag = |k: usize| PyArray1::from_vec(py, flags.iter().map(|f| f[k]).collect::<Vec<bool>>());
        // Gymnasium's info, as SyncVectorEnv builds it: each robot's step info where this
        // step is its own (not a next-step reset; in same-step mode not an episode's end,
        // whose info is final_info).
        let done: Vec<bool> = flags.iter().map(|f| f[0] || f[1]).collect();
        let own: Vec<bool> = flags.iter().zip(&done).map(|(f, &d)| if same_step { !d } else { !f[5] }).collect();
        let info = info_dict(py, &flags, &distance, &own)?;
        if same_step && done.iter().any(|&d| d) {
            let mut rows: Vec<Py<PyAny>> = Vec::with_capacity(n);
            for (i, &d) in done.iter().enumerate() {
                rows.push(if d {
                    obs_matrix(py, last[i * width..(i + 1) * width].to_vec(), 1, width, self.normalize)?
                        .call_method1("reshape", (width,))?
                        .unbind()
                } else {
                    py.None()
                });
            }
            info.set_item("final_obs", PyArray1::from_vec(py, rows))?;
            info.set_item("_final_obs", PyArray1::from_slice(py, &done))?;
            info.set_item("final_info", info_dict(py, &flags, &distance, &done)?)?;
            info.set_item("_final_info", PyArray1::from_slice(py, &done))?;
        }
        Ok(Stepped {
            obs: obs_matrix(py, obs, n, width, self.normalize)?,
            rewards: PyArray1::from_vec(py, rewards),
            terminated: flag(0),
            truncated: flag(1),
            info,
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.robots.len()
    }
}

/// Robots from which the vector env steps them in parallel.
const PARALLEL_FROM: usize = 256;

/// What the vector env's step returns (a dict of numpy arrays).
#[derive(IntoPyObject)]
struct Stepped<'py> {
    /// (n, width), in the space's dtype.
    obs: Bound<'py, PyAny>,
    rewards: Bound<'py, PyArray1<f64>>,
    terminated: Bound<'py, PyArray1<bool>>,
    truncated: Bound<'py, PyArray1<bool>>,
    /// Gymnasium's vector info (keys with `_key` masks; `final_obs` and `final_info` in
    /// same-step mode).
    info: Bound<'py, PyDict>,
}

/// The step info of the robots where `mask` holds, as Gymnasium's `_add_info` makes it:
/// each key's array (False, 0.0 or None elsewhere) and its `_key` mask; empty when no
/// robot has info. `flags` are each robot's (terminated, truncated, failure, contact,
/// avoid, ...).
fn info_dict<'py>(
    py: Python<'py>,
    flags: &[[bool; 7]],
    distance: &[f64],
    mask: &[bool],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if !mask.iter().any(|&m| m) {
        return Ok(d);
    }
    let (seek, avoid) = (pyo3::intern!(py, "seek"), pyo3::intern!(py, "avoid"));
    let pick = |k: usize| flags.iter().zip(mask).map(|(f, &m)| m && f[k]).collect::<Vec<bool>>();
    let behaviour: Vec<Py<PyAny>> = flags
        .iter()
        .zip(mask)
        .map(|(f, &m)| match (m, f[4]) {
            (false, _) => py.None(),
            (true, true) => avoid.clone().into_any().unbind(),
            (true, false) => seek.clone().into_any().unbind(),
        })
        .collect();
    let dist: Vec<f64> = distance.iter().zip(mask).map(|(&x, &m)| if m { x } else { 0.0 }).collect();
    d.set_item("failure", PyArray1::from_vec(py, pick(2)))?;
    d.set_item("_failure", PyArray1::from_slice(py, mask))?;
    d.set_item("contact", PyArray1::from_vec(py, pick(3)))?;
    d.set_item("_contact", PyArray1::from_slice(py, mask))?;
    d.set_item("behaviour", PyArray1::from_vec(py, behaviour))?;
    d.set_item("_behaviour", PyArray1::from_slice(py, mask))?;
    d.set_item("distance_cm", PyArray1::from_vec(py, dist))?;
    d.set_item("_distance_cm", PyArray1::from_slice(py, mask))?;
    Ok(d)
}

/// Observations, robot-major, as an (rows, width) array: float32 scaled, or float64 raw.
fn obs_matrix<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    rows: usize,
    width: usize,
    normalize: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if normalize {
        let scaled: Vec<f32> = v
            .iter()
            .enumerate()
            .map(|(i, x)| (if i % width == width - 1 { x / 180.0 } else { x / IR_MAX }) as f32)
            .collect();
        Ok(PyArray1::from_vec(py, scaled).reshape([rows, width])?.into_any())
    } else {
        Ok(PyArray1::from_vec(py, v).reshape([rows, width])?.into_any())
    }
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
        train: arena.unwrap_or_else(|| "arenas/training.toml".into()),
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

// ----- the paper's protocol for an agent written in Python -----

/// How a Python agent sees the task: the observation's form and the action's.
#[derive(Clone, Copy)]
struct Form {
    grouped: bool,
    discrete: bool,
    normalize: bool,
    /// In the seek behaviour the fixed goal-seeking rule steers and the agent is not
    /// asked: it acts only where the paper's learner acts (the avoidance behaviour).
    seek_rule: Option<sfsl::agent::Controller>,
}

impl Form {
    /// The rotation of what the agent's `act` returned, or ValueError.
    fn rotation(&self, a: &Bound<'_, PyAny>) -> PyResult<f64> {
        if self.discrete {
            rotation(discrete_action(a)?, true)
        } else {
            let v = continuous_action(a)?;
            Ok(if self.normalize {
                v.clamp(-1.0, 1.0) * MAX_ROTATION_DEG
            } else {
                v.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG)
            })
        }
    }
}

/// An agent written in Python (`sfsl.protocol`'s adapter): `act(obs)`, `learn(t)`,
/// `greedy_act(obs)` and `reset()` are called back with the GIL held. The first error a
/// call raises is kept (`error`): the run stops at the next step and raises it.
struct PyAgent {
    obj: Py<PyAny>,
    form: Form,
    greedy: bool,
    /// The observation the last action was taken in, and the action as given.
    last: Option<(Py<PyAny>, Py<PyAny>)>,
    error: Arc<std::sync::Mutex<Option<PyErr>>>,
}

impl PyAgent {
    fn keep(&self, e: PyErr) {
        if let Ok(mut slot) = self.error.lock()
            && slot.is_none()
        {
            *slot = Some(e);
        }
    }

    fn failed(&self) -> bool {
        self.error.lock().map_or(true, |e| e.is_some())
    }
}

impl Agent for PyAgent {
    fn act(&mut self, obs: &Observation, _rng: &mut SimRng) -> f64 {
        if self.failed() {
            return 0.0;
        }
        if let Some(ctl) = &self.form.seek_rule
            && obs.behaviour == Behaviour::Seek
        {
            self.last = None;
            return ctl.seek(obs);
        }
        Python::with_gil(|py| {
            let o = obs_array(py, obs, self.form.grouped, self.form.normalize);
            let method = if self.greedy { "greedy_act" } else { "act" };
            let r = self.obj.bind(py).call_method1(method, (o.clone(),)).and_then(|a| {
                let rot = self.form.rotation(&a)?;
                Ok((rot, a))
            });
            match r {
                Ok((rot, a)) => {
                    self.last = Some((o.unbind(), a.unbind()));
                    rot
                }
                Err(e) => {
                    self.keep(e);
                    0.0
                }
            }
        })
    }

    fn learn(&mut self, t: &sfsl::task::Transition, _rng: &mut SimRng) {
        if self.greedy || self.failed() {
            return;
        }
        let Some((obs, action)) = self.last.take() else { return };
        Python::with_gil(|py| {
            let r = (|| -> PyResult<()> {
                let d = PyDict::new(py);
                d.set_item("obs", obs)?;
                d.set_item("action", action)?;
                d.set_item("reward", t.reward)?;
                d.set_item("next_obs", obs_array(py, &t.obs, self.form.grouped, self.form.normalize))?;
                d.set_item("failure", t.failure)?;
                d.set_item("terminated", t.reached)?;
                d.set_item("truncated", t.truncated)?;
                self.obj.bind(py).call_method1("learn", (d,))?;
                Ok(())
            })();
            if let Err(e) = r {
                self.keep(e);
            }
        })
    }

    fn reset(&mut self) {
        self.last = None;
        if self.failed() {
            return;
        }
        Python::with_gil(|py| {
            if let Err(e) = self.obj.bind(py).call_method0("reset") {
                self.keep(e);
            }
        })
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Python::with_gil(|py| {
            Box::new(PyAgent {
                obj: self.obj.clone_ref(py),
                form: self.form,
                greedy: true,
                last: None,
                error: self.error.clone(),
            })
        })
    }
}

/// One of the engine's own learners (FSL, SFSL, ...), handed to `sfsl.protocol.run` from
/// Python: it learns inside the engine, as in the batch (what the protocol's test checks).
#[pyclass(module = "sfsl._sfsl", unsendable)]
struct NativeAgent {
    agent: Option<Box<dyn Agent>>,
    method: String,
}

#[pymethods]
impl NativeAgent {
    /// `method`'s start for run seed `seed`, from the demonstrations a batch run of that
    /// seed uses (the file, or the supervisor's drive).
    #[new]
    #[pyo3(signature = (method, seed, arena=None, demos=None, config=None, noise=true))]
    fn new(
        method: &str,
        seed: u64,
        arena: Option<PathBuf>,
        demos: Option<PathBuf>,
        config: Option<PathBuf>,
        noise: bool,
    ) -> PyResult<Self> {
        let m: Method = method.parse().map_err(|e: sfsl::error::ValueError| PyValueError::new_err(e.0))?;
        let src = Sources {
            train: arena.unwrap_or_else(|| "arenas/training.toml".into()),
            tests: Vec::new(),
            demos,
            config,
            no_noise: !noise,
        };
        let inputs = Inputs::load(&src, m.supervised()).map_err(|e| err(Error::from(e)))?;
        let exp = inputs.experiment(inputs.cfg.clone(), None);
        let sup = exp.supervision(m, seed).map_err(input_err)?;
        let agent = setup::initial_agent(m, &sup, &exp.cfg, seed);
        Ok(NativeAgent { agent: Some(agent), method: m.name().to_string() })
    }

    #[getter]
    fn method(&self) -> String {
        self.method.clone()
    }
}

/// The paper's protocol for agents made by `make_agent(run_seed)` (the adapter of
/// `sfsl.protocol`, or a `NativeAgent`): run i has run seed `seed + i`, as the batch's;
/// returns `{"runs": [...], "mean": {...}}` as the binary's JSON has a method (JSON text).
#[pyfunction]
#[pyo3(signature = (make_agent, runs, seed, arena, test_arenas, config=None, noise=true, grouped=false, discrete=false, normalize=true, seek_rule=false))]
#[allow(clippy::too_many_arguments)]
fn protocol_run(
    py: Python<'_>,
    make_agent: &Bound<'_, PyAny>,
    runs: u32,
    seed: u64,
    arena: PathBuf,
    test_arenas: Vec<PathBuf>,
    config: Option<PathBuf>,
    noise: bool,
    grouped: bool,
    discrete: bool,
    normalize: bool,
    seek_rule: bool,
) -> PyResult<String> {
    if runs == 0 {
        return Err(PyValueError::new_err("runs must be at least 1"));
    }
    let src = Sources { train: arena, tests: test_arenas, demos: None, config, no_noise: !noise };
    let inputs = Inputs::load(&src, false).map_err(|e| err(Error::from(e)))?;
    let exp = inputs.experiment(inputs.cfg.clone(), None);
    let seek_rule = seek_rule.then(|| sfsl::agent::Controller::new(&exp.cfg));
    let form = Form { grouped, discrete, normalize, seek_rule };
    let mut records = Vec::new();
    let mut steps = Vec::new();
    for i in 0..runs {
        let s = sfsl::experiment::run_seed(seed, i);
        let made = make_agent.call1((s,))?;
        let error = Arc::new(std::sync::Mutex::new(None));
        let agent: Box<dyn Agent> = match made.downcast::<NativeAgent>() {
            Ok(n) => {
                n.borrow_mut().agent.take().ok_or_else(|| PyValueError::new_err("this NativeAgent has run already"))?
            }
            Err(_) => Box::new(PyAgent { obj: made.unbind(), form, greedy: false, last: None, error: error.clone() }),
        };
        let stop = || error.lock().map_or(true, |e| e.is_some());
        let summary = sfsl::experiment::run_agent(&exp, agent, s, &stop).map_err(input_err)?;
        if let Some(e) = error.lock().ok().and_then(|mut e| e.take()) {
            return Err(e);
        }
        let Some((summary, learning_steps)) = summary else {
            return Err(PyValueError::new_err("the run stopped"));
        };
        records.push(sfsl::report::RunRecord { summary, episodes: None });
        steps.push(learning_steps);
        py.check_signals()?;
    }
    let mean = sfsl::report::means(&records);
    let runs: Vec<_> = records.iter().map(|r| &r.summary).collect();
    Ok(serde_json::json!({ "runs": runs, "mean": mean, "learning_steps": steps }).to_string())
}

/// The greedy tests alone of `policy` (its `greedy_act`) on the test arenas, with the
/// run seed `seed`: a summary (Failure Rate 2, routes reached, distance) as JSON text.
#[pyfunction]
#[pyo3(signature = (policy, seed, test_arenas, config=None, noise=true, grouped=false, discrete=false, normalize=true, seek_rule=false))]
#[allow(clippy::too_many_arguments)]
fn protocol_test(
    policy: &Bound<'_, PyAny>,
    seed: u64,
    test_arenas: Vec<PathBuf>,
    config: Option<PathBuf>,
    noise: bool,
    grouped: bool,
    discrete: bool,
    normalize: bool,
    seek_rule: bool,
) -> PyResult<String> {
    let cfg = load_config(config, noise)?;
    let tests = test_arenas.iter().map(|p| load_arena(p, &cfg)).collect::<PyResult<Vec<_>>>()?;
    let error = Arc::new(std::sync::Mutex::new(None));
    let form = Form { grouped, discrete, normalize, seek_rule: seek_rule.then(|| sfsl::agent::Controller::new(&cfg)) };
    let agent = PyAgent { obj: policy.clone().unbind(), form, greedy: true, last: None, error: error.clone() };
    let results = sfsl::experiment::run_tests(&tests, &cfg, &agent, seed);
    if let Some(e) = error.lock().ok().and_then(|mut e| e.take()) {
        return Err(e);
    }
    let t = sfsl::experiment::TestSummary::of(&results);
    let routes: Vec<_> = results
        .iter()
        .map(|r| serde_json::json!({ "arena": r.arena, "route": r.route, "reached": r.reached, "failures": r.failures, "distance_cm": r.distance_cm }))
        .collect();
    Ok(serde_json::json!({
        "test_failures": t.failures, "test_reached": t.reached, "test_routes": t.routes,
        "test_distance_cm": t.mean_distance_cm, "routes": routes,
    })
    .to_string())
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
    m.add_function(wrap_pyfunction!(candidates, m)?)?;
    m.add_function(wrap_pyfunction!(max_rotation_deg, m)?)?;
    m.add_function(wrap_pyfunction!(ir_max, m)?)?;
    m.add_function(wrap_pyfunction!(group_names, m)?)?;
    let info = PyDict::new(m.py());
    info.set_item("version", env!("CARGO_PKG_VERSION"))?;
    m.add("build", info)?;
    Ok(())
}
