//! The paper's protocol for an agent written in Python (`sfsl.protocol`): a Python object
//! as an engine `Agent`, the engine's own learners handed over from Python, the runs and
//! the greedy tests.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

use sfsl::agent::{Agent, Method};
use sfsl::control::behaviour::Behaviour;
use sfsl::error::Error;
use sfsl::experiment::{self as setup, Inputs, Sources};
use sfsl::seeds::SimRng;
use sfsl::task::Observation;

use crate::env::{continuous_action, discrete_action, obs_array};
use crate::*;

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
        let v = if self.discrete { discrete_action(a)? } else { continuous_action(a)? };
        decode_action(v, self.discrete, self.normalize)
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
pub(crate) struct NativeAgent {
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
            train: arena.unwrap_or_else(|| sfsl::experiment::DEFAULT_TRAIN.into()),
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
pub(crate) fn protocol_run(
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
    let mean = sfsl::experiment::means(records.iter().map(|r| &r.summary));
    let runs: Vec<_> = records.iter().map(|r| &r.summary).collect();
    Ok(serde_json::json!({ "runs": runs, "mean": mean, "learning_steps": steps }).to_string())
}

/// The greedy tests alone of `policy` (its `greedy_act`) on the test arenas, with the
/// run seed `seed`: a summary (Failure Rate 2, routes reached, distance) as JSON text.
#[pyfunction]
#[pyo3(signature = (policy, seed, test_arenas, config=None, noise=true, grouped=false, discrete=false, normalize=true, seek_rule=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn protocol_test(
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

/// The protocol's settings of a configuration (`config`, or the defaults): the step
/// limit of an episode and the LDI stopping rule's numbers, as the engine reads them.
#[pyfunction]
#[pyo3(signature = (config=None))]
pub(crate) fn protocol_settings(config: Option<PathBuf>) -> PyResult<std::collections::HashMap<&'static str, u32>> {
    let p = load_config(config, true)?.protocol;
    Ok([
        ("max_steps", p.max_steps),
        ("max_episodes", p.max_episodes),
        ("success_streak", p.success_streak),
        ("early_episodes", p.early_episodes),
    ]
    .into_iter()
    .collect())
}

/// The engine's bookkeeping of the learning phase and its stopping rule
/// ([`sfsl::experiment::Tally`]), for a learner that trains on its own loop: count each
/// failure, close each episode; `over` once the LDI rule holds.
#[pyclass(module = "sfsl._sfsl")]
pub(crate) struct Tally {
    tally: sfsl::experiment::Tally,
    max_steps: u32,
}

#[pymethods]
impl Tally {
    #[new]
    #[pyo3(signature = (config=None))]
    fn new(config: Option<PathBuf>) -> PyResult<Self> {
        let p = load_config(config, true)?.protocol;
        Ok(Tally { tally: sfsl::experiment::Tally::new(&p), max_steps: p.max_steps })
    }

    /// Counts a failure of the episode running.
    fn failure(&mut self) {
        self.tally.failure();
    }

    /// Closes an episode of `steps` steps and `failures` failures that reached the goal
    /// or not; whether learning is over.
    fn end_episode(&mut self, steps: u32, failures: u32, reached: bool) -> bool {
        self.tally.end_episode(sfsl::experiment::EpisodeRecord { steps, failures, reached })
    }

    /// Whether the LDI stopping rule holds.
    #[getter]
    fn over(&self) -> bool {
        self.tally.over()
    }

    /// The most control steps learning can take: every episode to the step limit.
    #[getter]
    fn budget(&self) -> u64 {
        u64::from(self.tally.max_episodes()) * u64::from(self.max_steps)
    }

    /// The row's learning part: `{"ldi", "train_failures", "early_failures"}`.
    fn row(&self) -> std::collections::HashMap<&'static str, u32> {
        [
            ("ldi", self.tally.ldi()),
            ("train_failures", self.tally.total_failures()),
            ("early_failures", self.tally.early_failures()),
        ]
        .into_iter()
        .collect()
    }
}

/// Table 1's means of rows (JSON text of a list of run rows, as `run` returns them), by
/// the engine's [`sfsl::experiment::means`]: JSON text of the means.
#[pyfunction]
pub(crate) fn table_means(rows: &str) -> PyResult<String> {
    let runs: Vec<sfsl::experiment::RunSummary> =
        serde_json::from_str(rows).map_err(|e| PyValueError::new_err(format!("not rows of runs: {e}")))?;
    serde_json::to_string(&sfsl::experiment::means(&runs)).map_err(|e| PyValueError::new_err(e.to_string()))
}
