//! `sfsl bench`: control steps per second, single thread, in the training arena, for
//! the simulation alone (the task's environment under random commands, with the
//! recoveries of the protocol) and for simulation plus FSL learning (the learning phase
//! from w = 0, restarted when it ends). Each figure is the median of five timed repeats.

use rand::Rng;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

use crate::agent::Method;
use crate::config::Config;
use crate::error::InputError;
use crate::experiment::{Learning, initial_agent};
use crate::learn::Supervision;
use crate::seeds::{rng_for, stream};
use crate::sim::Arena;
use crate::task::{Env, Episode, MAX_ROTATION_DEG};

#[derive(Debug, Clone, Serialize)]
/// What `sfsl bench` measured.
pub struct BenchResult {
    /// Control steps a second of the environment alone (median of the repeats).
    pub sim_steps_per_s: f64,
    /// Control steps a second of FSL learning (median of the repeats).
    pub learn_steps_per_s: f64,
    /// Timed repeats of each.
    pub repeats: usize,
    /// Control steps per repeat.
    pub steps_per_repeat: u64,
}

/// Steps the environment alone `n` times; returns a checksum so no work is optimised
/// away.
pub fn sim_steps(arena: &Arc<Arena>, cfg: &Config, n: u64, seed: u64) -> f64 {
    let mut rng = rng_for(seed, &[stream::BENCH]);
    let mut env = Env::new(arena.clone(), cfg).auto_recovering();
    if env.reset(Episode::Sampled { face_goal: false }, &mut rng).is_err() {
        return 0.0;
    }
    let mut sum = 0.0;
    for _ in 0..n {
        let cmd: f64 = rng.random_range(-MAX_ROTATION_DEG..MAX_ROTATION_DEG);
        sum += env.step(cmd, &mut rng).obs.groups.front;
    }
    sum
}

/// A fresh FSL learning run (w = 0) with run seed `seed`, as the batch starts one.
pub fn fresh_fsl(arena: &Arc<Arena>, cfg: &Config, seed: u64) -> Learning {
    let agent = initial_agent(Method::FSL, &Supervision::none(cfg), cfg, seed);
    Learning::new(arena.clone(), cfg, agent, seed)
}

/// Steps FSL learning `n` control steps (restarting learning when it ends); returns the
/// learning steps made.
pub fn learn_steps(arena: &Arc<Arena>, cfg: &Config, n: u64, seed: u64) -> u64 {
    let mut l = fresh_fsl(arena, cfg, seed);
    let mut learned = 0;
    let mut s = seed;
    for _ in 0..n {
        match l.step() {
            Some(o) => learned += u64::from(o.learned),
            None => {
                s += 1;
                l = fresh_fsl(arena, cfg, s);
            }
        }
    }
    learned
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs both benchmarks, `repeats` (at least one) times each, interleaved; an arena where
/// no episode can start is refused first.
pub fn run(arena: &Arc<Arena>, cfg: &Config, steps: u64, repeats: usize) -> Result<BenchResult, InputError> {
    Env::new(arena.clone(), cfg).check_room()?;
    let repeats = repeats.max(1);
    let mut sim = Vec::new();
    let mut learn = Vec::new();
    // Interleaved repeats, so machine noise hits both alike.
    for k in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(sim_steps(arena, cfg, steps, k as u64));
        sim.push(steps as f64 / t.elapsed().as_secs_f64());
        let t = Instant::now();
        std::hint::black_box(learn_steps(arena, cfg, steps, k as u64));
        learn.push(steps as f64 / t.elapsed().as_secs_f64());
    }
    Ok(BenchResult { sim_steps_per_s: median(sim), learn_steps_per_s: median(learn), repeats, steps_per_repeat: steps })
}
