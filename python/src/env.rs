//! `NativeEnv`: one robot, the single env's step in one call (the action's check, the
//! observation's scaling, the info), its replay log for pickling, and its pictures.

use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;

use sfsl::draw::{RasterCache, Scene};
use sfsl::learn::fsl::CANDIDATES;
use sfsl::task::Observation;

use crate::*;

/// The task of Section 5 for one e-puck (`sfsl.EPuckNavigationEnv` wraps it). The step
/// checks the action, scales the observation and builds the info in Rust: through
/// `gymnasium.make` a step costs little more than Gymnasium's wrappers.
#[pyclass(module = "sfsl._sfsl")]
pub(crate) struct NativeEnv {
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
pub(crate) fn discrete_action(a: &Bound<'_, PyAny>) -> PyResult<f64> {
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
pub(crate) fn continuous_action(a: &Bound<'_, PyAny>) -> PyResult<f64> {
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
pub(crate) fn obs_array<'py>(py: Python<'py>, o: &Observation, grouped: bool, normalize: bool) -> Bound<'py, PyAny> {
    let mut row = [0.0; 9];
    let row = &mut row[..obs_width(grouped)];
    obs_into(o, grouped, row);
    obs_row(py, row, normalize)
}

#[pymethods]
impl NativeEnv {
    #[new]
    #[pyo3(signature = (arena, grouped=false, discrete=false, config=None, noise=true, normalize=false, seek_rule=false, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arena: PathBuf,
        grouped: bool,
        discrete: bool,
        config: Option<PathBuf>,
        noise: bool,
        normalize: bool,
        seek_rule: bool,
        max_steps: Option<i64>,
    ) -> PyResult<Self> {
        let cfg = Options { config, noise, max_steps }.config()?;
        let arena = load_arena(&arena, &cfg)?;
        Ok(NativeEnv {
            robot: Robot::new(arena, &cfg, seek_rule)?,
            grouped,
            discrete,
            normalize,
            image: Image::default(),
            needs_reset: true,
            log_seed: None,
            log: Vec::new(),
        })
    }

    /// Starts an episode (with `seed`, episode 1 of that run); returns the observation and
    /// the info: the run `seed`, the `episode_number` (from 1), its `start` (x cm, y cm, heading
    /// radians) and `goal` (x cm, y cm).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let o = self.robot.reset(seed)?;
        match seed {
            Some(s) => {
                self.log_seed = Some(s);
                self.log.clear();
            }
            None => self.log.push(f64::NAN),
        }
        self.needs_reset = false;
        Ok((obs_array(py, &o, self.grouped, self.normalize), self.robot.started().dict(py)?))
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
        let a = if self.discrete { discrete_action(action)? } else { continuous_action(action)? };
        let t = self.robot.step(decode_action(a, self.discrete, self.normalize)?);
        self.log.push(a);
        if t.done() {
            self.needs_reset = true;
        }
        let info = PyDict::new(py);
        info.set_item("failure", t.failure)?;
        info.set_item("contact", t.contact)?;
        info.set_item("behaviour", behaviour_name(t.obs.behaviour))?;
        info.set_item("distance_cm", self.robot.env.world().distance_cm())?;
        if t.done() {
            // How the episode ended, for SB3's Monitor and EvalCallback (`is_success`).
            info.set_item("is_success", success(t.reached, self.robot.failures()))?;
            info.set_item("end", end_reason(t.reached))?;
            info.set_item("episode_failures", self.robot.failures())?;
        }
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
                    let rot = decode_action(a, self.discrete, self.normalize)?;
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
        rgb(py, &mut self.image, &self.robot.env, px_per_cm)
    }
}

/// `env` as an RGB image at `px_per_cm` (1..16): (height, width, bytes).
pub(crate) fn rgb<'py>(
    py: Python<'py>,
    image: &mut Image,
    env: &sfsl::task::Env,
    px_per_cm: u32,
) -> PyResult<(usize, usize, Bound<'py, PyBytes>)> {
    if !(1..=16).contains(&px_per_cm) {
        return Err(PyValueError::new_err(format!("px_per_cm must be 1..16, got {px_per_cm}")));
    }
    let (h, w, v) = image.draw(env, px_per_cm);
    Ok((h, w, PyBytes::new(py, &v)))
}

/// The arena's solid pixels, made once per resolution, and the image drawn over them.
#[derive(Default)]
pub(crate) struct Image {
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

pub(crate) fn render_text(env: &sfsl::task::Env, cols: u16, rows: u16) -> String {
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
