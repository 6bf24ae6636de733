//! An agent written outside the crate, through its public API only: a hand-written
//! reactive avoider (no learning) run through the paper's protocol in the training
//! arena, then tested greedily on the test arenas, beside FSL on the same seed.
//!
//!     cargo run --release --example custom_agent

use std::path::Path;
use std::sync::Arc;

use sfsl::agent::{Agent, Method};
use sfsl::config::Config;
use sfsl::control::behaviour::Behaviour;
use sfsl::experiment::{Learning, initial_agent, run_tests};
use sfsl::learn::Supervision;
use sfsl::seeds::SimRng;
use sfsl::sim::Arena;
use sfsl::task::Observation;

/// Turns away from what it senses, harder the closer it is; seeks the goal otherwise.
#[derive(Clone)]
struct ReactiveAvoider {
    seek_max_turn_deg: f64,
}

impl Agent for ReactiveAvoider {
    fn act(&mut self, obs: &Observation, _rng: &mut SimRng) -> f64 {
        let g = obs.groups;
        if obs.behaviour == Behaviour::Seek {
            return obs.theta_deg.clamp(-self.seek_max_turn_deg, self.seek_max_turn_deg);
        }
        // Negative turns left (the controller convention): away from the nearer side.
        let away = if g.right >= g.left { -1.0 } else { 1.0 };
        if g.front >= 100.0 {
            return away * 45.0;
        }
        // A side obstacle only: steer off it in proportion, unless the goal is that way.
        let near = (g.left.max(g.right) / 625.0).min(1.0);
        if obs.theta_deg * away > 0.0 { obs.theta_deg.clamp(-20.0, 20.0) } else { away * 40.0 * near }
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Box::new(self.clone())
    }
}

fn main() -> Result<(), sfsl::error::Error> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = Config::default();
    let load = |p: &str| Arena::load(&root.join(p), cfg.robot.radius_cm).map(Arc::new);
    let train = load("arenas/training.toml")?;
    let tests = vec![load("arenas/test-1.toml")?, load("arenas/test-2.toml")?];
    let seed = 1;

    let fsl = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, seed);
    let avoider = Box::new(ReactiveAvoider { seek_max_turn_deg: cfg.control.seek_max_turn_deg });
    println!("{:<18}{:>6}{:>18}{:>20}{:>18}", "agent", "LDI", "Failure Rate 1", "first 10 episodes", "Failure Rate 2");
    for (name, agent) in [("reactive avoider", avoider as Box<dyn Agent>), ("FSL", fsl)] {
        let mut l = Learning::new(train.clone(), &cfg, agent, seed);
        l.run();
        let (ldi, fr1, early) = (l.ldi(), l.total_failures(), l.early_failures());
        let routes = run_tests(&tests, &cfg, l.agent(), seed);
        let fr2: u32 = routes.iter().map(|r| r.failures).sum();
        println!("{name:<18}{ldi:>6}{fr1:>18}{early:>20}{fr2:>18}");
    }
    Ok(())
}
