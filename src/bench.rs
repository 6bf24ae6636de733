//! `sfsl bench`: control steps per second, single thread, in the training arena, for
//! the simulation alone (sense and move under random commands, with the recoveries of
//! the protocol) and for simulation plus FSL learning (the learning phase from w = 0,
//! restarted when it ends). Each figure is the median of five timed repeats.

use rand::Rng;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

use crate::config::Config;
use crate::control::closeness;
use crate::experiment::seeds::rng_for;
use crate::experiment::{Algo, Learning, Policy};
use crate::learn::Worths;
use crate::sim::{Arena, World, random_start_goal};

#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub sim_steps_per_s: f64,
    pub learn_steps_per_s: f64,
    pub repeats: usize,
    pub steps_per_repeat: u64,
}

/// Steps the simulation alone `n` times; returns a checksum so no work is optimised away.
pub fn sim_steps(arena: &Arc<Arena>, cfg: &Arc<Config>, n: u64, seed: u64) -> f64 {
    let mut rng = rng_for(seed, &[77]);
    let (pose, _) = random_start_goal(arena, cfg, &mut rng).expect("the training arena has room");
    let mut w = World::new(arena.clone(), cfg.clone(), pose);
    let mut sum = 0.0;
    for _ in 0..n {
        let cmd: f64 = rng.random_range(-45.0..45.0);
        let m = w.act(cmd, cfg.robot.step_cm);
        let g = w.sense(&mut rng);
        if m.contact || closeness(&g) >= cfg.reward.failure_n {
            w.recover(&mut rng);
        }
        sum += g.front;
    }
    sum
}

/// Steps FSL learning `n` control steps (restarting learning when it ends).
pub fn learn_steps(arena: &Arc<Arena>, cfg: &Arc<Config>, n: u64, seed: u64) -> u64 {
    let fresh = |s| {
        Learning::new(arena.clone(), cfg.clone(), Policy::Learn { worths: Worths::default(), algo: Algo::Sarsa }, s)
    };
    let mut l = fresh(seed);
    let mut learned = 0;
    let mut s = seed;
    for _ in 0..n {
        match l.step() {
            Some((info, _)) => learned += u64::from(info.learned),
            None => {
                s += 1;
                l = fresh(s);
            }
        }
    }
    learned
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs both benchmarks.
pub fn run(arena: Arc<Arena>, cfg: Arc<Config>, steps: u64, repeats: usize) -> BenchResult {
    let mut sim = Vec::new();
    let mut learn = Vec::new();
    // Interleaved repeats, so machine noise hits both alike.
    for k in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(sim_steps(&arena, &cfg, steps, k as u64));
        sim.push(steps as f64 / t.elapsed().as_secs_f64());
        let t = Instant::now();
        std::hint::black_box(learn_steps(&arena, &cfg, steps, k as u64));
        learn.push(steps as f64 / t.elapsed().as_secs_f64());
    }
    BenchResult { sim_steps_per_s: median(sim), learn_steps_per_s: median(learn), repeats, steps_per_repeat: steps }
}
