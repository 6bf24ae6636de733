//! `NativeVecEnv`: N robots stepped in one call, in parallel, with Gymnasium's vector info
//! built in Rust.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

use sfsl::control::behaviour::Behaviour;

use crate::*;

/// N robots in one arena, stepped in one call (`sfsl.EPuckNavigationVectorEnv`). Robot i
/// of a reset with seed s is run seed s + i. A robot whose episode ends starts its next
/// one in the same call (its final observation and info are kept aside).
#[pyclass(module = "sfsl._sfsl")]
pub(crate) struct NativeVecEnv {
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
    /// The pictures of `render_rgb`.
    image: crate::env::Image,
}

#[pymethods]
impl NativeVecEnv {
    #[new]
    #[pyo3(signature = (arena, num_envs, grouped=false, discrete=false, config=None, noise=true, same_step=false, normalize=false, seek_rule=false, max_steps=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arena: PathBuf,
        num_envs: i64,
        grouped: bool,
        discrete: bool,
        config: Option<PathBuf>,
        noise: bool,
        same_step: bool,
        normalize: bool,
        seek_rule: bool,
        max_steps: Option<i64>,
    ) -> PyResult<Self> {
        let num_envs = usize::try_from(num_envs).ok().filter(|n| (1..=MAX_ROBOTS).contains(n)).ok_or_else(|| {
            PyValueError::new_err(format!("num_envs is an integer 1 .. {MAX_ROBOTS}, got {num_envs}"))
        })?;
        let cfg = Options { config, noise, max_steps }.config()?;
        let arena = load_arena(&arena, &cfg)?;
        let robots = (0..num_envs).map(|_| Robot::new(arena.clone(), &cfg, seek_rule)).collect::<PyResult<Vec<_>>>()?;
        let pending = vec![false; num_envs];
        Ok(NativeVecEnv { robots, grouped, discrete, same_step, pending, normalize, image: Default::default() })
    }

    /// Resets every robot; returns the observations, an (n, width) array, and the info as
    /// SyncVectorEnv batches the single env's: `seed`, `episode_number`, `start` (n, 3) and
    /// `goal` (n, 2), each with its `_key` mask.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let width = obs_width(self.grouped);
        let mut v = vec![0.0; self.robots.len() * width];
        self.pending.fill(false);
        for (i, (r, row)) in self.robots.iter_mut().zip(v.chunks_exact_mut(width)).enumerate() {
            let o = r.reset(seed.map(|s| s.wrapping_add(i as u64)))?;
            obs_into(&o, self.grouped, row);
        }
        let info = PyDict::new(py);
        let robots = &self.robots;
        add_started(py, &info, |i| robots[i].started(), &vec![true; robots.len()])?;
        Ok((obs_rows(py, v, width, self.normalize)?, info))
    }

    /// Draws robot `i` as the single env does: an RGB image at `px_per_cm`, (height,
    /// width, bytes).
    #[pyo3(signature = (i, px_per_cm=2))]
    fn render_rgb<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        px_per_cm: u32,
    ) -> PyResult<(usize, usize, Bound<'py, pyo3::types::PyBytes>)> {
        let r = self.robots.get(i).ok_or_else(|| PyValueError::new_err(format!("no robot {i}")))?;
        crate::env::rgb(py, &mut self.image, &r.env, px_per_cm)
    }

    /// Robot `i`'s arena in text (`cols` x `rows` characters).
    #[pyo3(signature = (i, cols=122, rows=42))]
    fn render(&self, i: usize, cols: u16, rows: u16) -> PyResult<String> {
        let r = self.robots.get(i).ok_or_else(|| PyValueError::new_err(format!("no robot {i}")))?;
        Ok(crate::env::render_text(&r.env, cols, rows))
    }

    /// Steps every robot with `actions` (the rotations in degrees, or the candidates'
    /// indices, one per robot), the robots in
    /// parallel on the machine's threads (each robot is its own run: the results do not
    /// depend on the number of threads). Every action is checked before any robot moves.
    /// Returns a [`Stepped`]: numpy arrays and Gymnasium's info.
    fn step<'py>(&mut self, py: Python<'py>, actions: PyReadonlyArray1<'py, f64>) -> PyResult<Stepped<'py>> {
        let n = self.robots.len();
        let actions = actions.as_slice()?;
        if actions.len() != n {
            return Err(PyValueError::new_err(format!("expected {n} actions, got {}", actions.len())));
        }
        // Checked (finite; a candidate's index 0..12) and, for the continuous form, clipped
        // to the Box and scaled from [-1, 1] when normalized.
        let (discrete, normalize) = (self.discrete, self.normalize);
        let mut rotations: Vec<f64> = Vec::with_capacity(n);
        for (i, &a) in actions.iter().enumerate() {
            let r =
                decode_action(a, discrete, normalize).map_err(|e| PyValueError::new_err(format!("robot {i}: {e}")))?;
            rotations.push(r);
        }
        let (grouped, same_step) = (self.grouped, self.same_step);
        let width = obs_width(grouped);
        let robots = &mut self.robots;
        let pending = &mut self.pending;
        // Each robot writes its own slots of the outputs: no serial assembly afterwards.
        let mut obs = vec![0.0; n * width];
        // The normalized observations, scaled by each robot's thread (none when raw).
        let mut obs32: Vec<f32> = vec![0.0; if self.normalize { n * width } else { 0 }];
        let mut last = vec![0.0; n * width];
        let mut rewards = vec![0.0; n];
        let mut distance = vec![0.0; n];
        // terminated, truncated, failure, contact, avoid, reset (next-step), ended (same-step).
        let mut flags = vec![[false; 7]; n];
        // An ended episode's success and failures, a started one's seed, start and goal.
        let mut metas = vec![Meta::default(); n];
        let one = |r: &mut Robot,
                   a: f64,
                   pending: &mut bool,
                   (obs, last): (&mut [f64], &mut [f64]),
                   reward: &mut f64,
                   distance: &mut f64,
                   flags: &mut [bool; 7],
                   meta: &mut Meta|
         -> PyResult<()> {
            if std::mem::take(pending) {
                // Next-step autoreset: this call starts the robot's next episode.
                let next = r.reset(None)?;
                obs_into(&next, grouped, obs);
                *distance = r.env.world().distance_cm();
                flags[5] = true;
                meta.started = r.started();
                return Ok(());
            }
            let t = r.step(a);
            *reward = t.reward;
            *flags = [t.reached, t.truncated, t.failure, t.contact, t.obs.behaviour == Behaviour::Avoid, false, false];
            *distance = r.env.world().distance_cm();
            if t.done() {
                meta.failures = r.failures();
            }
            if t.done() && !same_step {
                *pending = true;
                obs_into(&t.obs, grouped, obs);
            } else if t.done() {
                obs_into(&t.obs, grouped, last);
                flags[6] = true;
                let next = r.reset(None)?;
                obs_into(&next, grouped, obs);
                meta.started = r.started();
            } else {
                obs_into(&t.obs, grouped, obs);
            }
            Ok(())
        };
        // Pieces of the robots and of their outputs, stepped by the calling thread and the
        // pool's workers (see `share`); a few robots, on the calling thread alone.
        let piece = if n < PARALLEL_FROM {
            n
        } else {
            n.div_ceil(PIECES_PER_THREAD * rayon::current_num_threads()).max(MIN_PIECE)
        };
        let pieces: Vec<Piece<'_>> =
            robots
                .chunks_mut(piece)
                .zip(rotations.chunks(piece))
                .zip(pending.chunks_mut(piece))
                .zip(obs.chunks_mut(piece * width).zip(last.chunks_mut(piece * width)))
                .zip(chunks_or_empty(&mut obs32, piece * width))
                .zip(rewards.chunks_mut(piece).zip(distance.chunks_mut(piece)))
                .zip(flags.chunks_mut(piece).zip(metas.chunks_mut(piece)))
                .map(|((((((robots, rot), pending), (obs, last)), obs32), (rewards, distance)), (flags, metas))| {
                    Piece { robots, rot, pending, obs, obs32, last, rewards, distance, flags, metas }
                })
                .collect();
        let run = |p: Piece<'_>| -> PyResult<()> {
            for (i, r) in p.robots.iter_mut().enumerate() {
                let (o, l) = (&mut p.obs[i * width..(i + 1) * width], &mut p.last[i * width..(i + 1) * width]);
                one(
                    r,
                    p.rot[i],
                    &mut p.pending[i],
                    (o, l),
                    &mut p.rewards[i],
                    &mut p.distance[i],
                    &mut p.flags[i],
                    &mut p.metas[i],
                )?;
            }
            // Scaled here, on the piece's thread: the caller only wraps the buffer.
            for (row, out) in p.obs.chunks_exact(width).zip(p.obs32.chunks_exact_mut(width)) {
                for (o, v) in out.iter_mut().zip(crate::scaled(row)) {
                    *o = v;
                }
            }
            Ok(())
        };
        let failed: Option<PyErr> = py.allow_threads(|| share(pieces, run));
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
        // The episodes that ended (with their own info: next-step) and those that started.
        if !same_step {
            let ended: Vec<bool> = own.iter().zip(&done).map(|(&o, &d)| o && d).collect();
            add_ended(py, &info, &flags, &metas, &ended)?;
        }
        let started: Vec<bool> = if same_step { done.clone() } else { flags.iter().map(|f| f[5]).collect() };
        add_started(py, &info, |i| metas[i].started, &started)?;
        if same_step && done.iter().any(|&d| d) {
            let mut rows: Vec<Py<PyAny>> = Vec::with_capacity(n);
            for (i, &d) in done.iter().enumerate() {
                rows.push(if d {
                    obs_row(py, &last[i * width..(i + 1) * width], self.normalize).unbind()
                } else {
                    py.None()
                });
            }
            info.set_item("final_obs", PyArray1::from_vec(py, rows))?;
            info.set_item("_final_obs", PyArray1::from_slice(py, &done))?;
            let final_info = info_dict(py, &flags, &distance, &done)?;
            add_ended(py, &final_info, &flags, &metas, &done)?;
            info.set_item("final_info", final_info)?;
            info.set_item("_final_info", PyArray1::from_slice(py, &done))?;
        }
        Ok(Stepped {
            obs: if self.normalize {
                PyArray1::from_vec(py, obs32).reshape([n, width])?.into_any()
            } else {
                obs_rows(py, obs, width, false)?
            },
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

    /// The most steps of an episode.
    #[getter]
    fn max_steps(&self) -> u32 {
        self.robots.first().map_or(0, |r| r.env.max_steps())
    }
}

/// The most robots a vector env has.
const MAX_ROBOTS: usize = 1_000_000;
/// Robots from which the vector env steps them in parallel.
const PARALLEL_FROM: usize = 256;
/// Pieces a thread: small enough to balance robots whose steps cost more (a recovery, a
/// reset), large enough that handing one out costs nothing beside it.
const PIECES_PER_THREAD: usize = 16;
/// The fewest robots a piece.
const MIN_PIECE: usize = 16;

/// A run of robots and their slots of the outputs.
struct Piece<'a> {
    robots: &'a mut [Robot],
    rot: &'a [f64],
    pending: &'a mut [bool],
    obs: &'a mut [f64],
    /// The rows scaled to float32 (empty when the env is raw).
    obs32: &'a mut [f32],
    last: &'a mut [f64],
    rewards: &'a mut [f64],
    distance: &'a mut [f64],
    flags: &'a mut [[bool; 7]],
    metas: &'a mut [Meta],
}

/// Runs `run` on every piece: the calling thread takes pieces from a shared stack, and so
/// do the helpers, the workers of a pool of its own with one thread fewer than rayon's
/// count (`RAYON_NUM_THREADS`, by default the cores). Each robot is its own run, so which
/// thread steps it changes nothing. The first error, if any, after every piece taken has
/// run.
///
/// Why not `par_iter`: called from a thread outside the pool it parks the caller and wakes
/// every worker, and on this 2-core VM a woken thread is often placed on the core that
/// woke it, so the two cores' step took 0.8 to 0.9 of one core's (docs/python.md). Here
/// the caller works instead of sleeping and waits for its helpers awake, and a pool of its
/// own means no other worker is woken in a helper's place. (Helpers kept awake between
/// calls, spinning 300 µs, gained nothing measurable.)
fn share<T: Send>(pieces: Vec<T>, run: impl Fn(T) -> PyResult<()> + Sync) -> Option<PyErr> {
    use std::sync::Mutex;
    use std::sync::atomic::AtomicUsize;
    let pool = helper_pool().filter(|_| pieces.len() > 1);
    let helpers = pool.map_or(0, |p| p.current_num_threads().min(pieces.len() - 1));
    // The caller takes pieces from the front, the helpers from the back: a robot is
    // stepped by the same thread call after call (its state stays in that core's cache;
    // handed out at random, the two threads' call took 0.8 of one's).
    let stack = Mutex::new(std::collections::VecDeque::from(pieces));
    let failed: Mutex<Option<PyErr>> = Mutex::new(None);
    let finished = AtomicUsize::new(0);
    let work = |front: bool| {
        loop {
            let mut queue = stack.lock().unwrap_or_else(|p| p.into_inner());
            let next = if front { queue.pop_front() } else { queue.pop_back() };
            drop(queue);
            let Some(piece) = next else { break };
            if let Err(e) = run(piece) {
                failed.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert(e);
                // The others stop at their next piece.
                stack.lock().unwrap_or_else(|p| p.into_inner()).clear();
                break;
            }
        }
    };
    let Some(pool) = pool else {
        work(true);
        return failed.into_inner().unwrap_or_else(|p| p.into_inner());
    };
    pool.in_place_scope(|s| {
        for _ in 0..helpers {
            s.spawn(|_| {
                work(false);
                finished.fetch_add(1, Ordering::Release);
            });
        }
        work(true);
        // The helpers' last pieces, waited for awake a little (a parked caller's wake-up
        // costs more than the wait), then yielding, so a helper placed on this core runs.
        let t = std::time::Instant::now();
        while finished.load(Ordering::Acquire) < helpers {
            if t.elapsed() < SPIN_FOR {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    });
    failed.into_inner().unwrap_or_else(|p| p.into_inner())
}

/// The helpers' pool: rayon's thread count less the caller, built once; None on one thread
/// (or if the threads cannot be made: then the caller steps every robot).
fn helper_pool() -> Option<&'static rayon::ThreadPool> {
    static POOL: std::sync::OnceLock<Option<rayon::ThreadPool>> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        let n = rayon::current_num_threads().saturating_sub(1);
        if n == 0 {
            return None;
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).thread_name(|i| format!("sfsl-vec-{i}")).build().ok()
    })
    .as_ref()
}

/// How long the caller waits for its helpers spinning before it yields.
const SPIN_FOR: std::time::Duration = std::time::Duration::from_micros(20);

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
    set_masked(
        py,
        &d,
        mask,
        [
            ("failure", "_failure", PyArray1::from_vec(py, pick(2)).into_any()),
            ("contact", "_contact", PyArray1::from_vec(py, pick(3)).into_any()),
            ("behaviour", "_behaviour", PyArray1::from_vec(py, behaviour).into_any()),
            ("distance_cm", "_distance_cm", PyArray1::from_vec(py, dist).into_any()),
        ],
    )?;
    Ok(d)
}

/// Gymnasium's batched keys: each value under its key and `mask` under its `_key` (one
/// array for all of them: each `_key` of SyncVectorEnv holds the same mask).
fn set_masked<'py, const N: usize>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    mask: &[bool],
    items: [(&str, &str, Bound<'py, PyAny>); N],
) -> PyResult<()> {
    let m = PyArray1::from_slice(py, mask);
    for (key, mask_key, value) in items {
        d.set_item(key, value)?;
        d.set_item(mask_key, &m)?;
    }
    Ok(())
}

/// What one robot's step tells of an episode's end or start.
#[derive(Clone, Copy, Default)]
struct Meta {
    /// The ended episode's failures.
    failures: u32,
    /// The started episode.
    started: Started,
}

/// The end info of the robots where `mask` holds, as SyncVectorEnv batches the single
/// env's: `is_success`, `end` ("goal" or "time limit") and `episode_failures`.
fn add_ended<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    flags: &[[bool; 7]],
    metas: &[Meta],
    mask: &[bool],
) -> PyResult<()> {
    if !mask.iter().any(|&m| m) {
        return Ok(());
    }
    // The two words interned once, not a string a robot.
    let words = [false, true].map(|reached| pyo3::types::PyString::intern(py, end_reason(reached)));
    let end: Vec<Py<PyAny>> = flags
        .iter()
        .zip(mask)
        .map(|(f, &m)| if m { words[usize::from(f[0])].clone().into_any().unbind() } else { py.None() })
        .collect();
    let ended = flags.iter().zip(metas).zip(mask);
    let ok: Vec<bool> = ended.clone().map(|((f, x), &m)| m && success(f[0], x.failures)).collect();
    let failures: Vec<i64> = ended.map(|((_, x), &m)| if m { i64::from(x.failures) } else { 0 }).collect();
    set_masked(
        py,
        d,
        mask,
        [
            ("is_success", "_is_success", PyArray1::from_vec(py, ok).into_any()),
            ("end", "_end", PyArray1::from_vec(py, end).into_any()),
            ("episode_failures", "_episode_failures", PyArray1::from_vec(py, failures).into_any()),
        ],
    )
}

/// The reset info of the robots where `mask` holds (robot i's start `at(i)`): `seed`
/// (uint64), `episode_number`, `start` (n, 3) and `goal` (n, 2), zeros elsewhere, with
/// their masks.
fn add_started<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyDict>,
    at: impl Fn(usize) -> Started,
    mask: &[bool],
) -> PyResult<()> {
    if !mask.iter().any(|&m| m) {
        return Ok(());
    }
    let n = mask.len();
    let (mut seed, mut episode) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut start, mut goal) = (Vec::with_capacity(3 * n), Vec::with_capacity(2 * n));
    for (i, &m) in mask.iter().enumerate() {
        let s = if m { at(i) } else { Started::default() };
        seed.push(s.seed);
        episode.push(s.episode as i64);
        start.extend(s.start);
        goal.extend(s.goal);
    }
    set_masked(
        py,
        d,
        mask,
        [
            ("seed", "_seed", PyArray1::from_vec(py, seed).into_any()),
            ("episode_number", "_episode_number", PyArray1::from_vec(py, episode).into_any()),
            ("start", "_start", PyArray1::from_vec(py, start).reshape([n, 3])?.into_any()),
            ("goal", "_goal", PyArray1::from_vec(py, goal).reshape([n, 2])?.into_any()),
        ],
    )
}

/// `v` in chunks of `size`, or endless empty slices when `v` is empty (a raw env's float32
/// buffer), so it zips with the other buffers' chunks.
fn chunks_or_empty(v: &mut [f32], size: usize) -> Box<dyn Iterator<Item = &mut [f32]> + '_> {
    if v.is_empty() { Box::new(std::iter::repeat_with(<&mut [f32]>::default)) } else { Box::new(v.chunks_mut(size)) }
}
