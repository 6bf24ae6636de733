//! The fixture the Python package's tests compare against (`python/tests/fixture.json`):
//! an episode driven in Rust exactly as `sfsl.EPuckNavigationEnv` drives it (run seed 7,
//! a fixed action sequence, the recovery after a failure), a saved controller's greedy
//! rotations, and a small batch's JSON. `cargo test` checks that the committed file is
//! what the code produces; `SFSL_BLESS=1 cargo test --test python_fixture` rewrites it.

mod common;
use serde_json::json;
use std::path::Path;
use std::sync::Arc;

use sfsl::agent::Method;
use sfsl::config::Config;
use sfsl::experiment::{Keep, SaveControllers, run_batch};
use sfsl::seeds::{rng_for, stream};
use sfsl::sim::Arena;
use sfsl::task::Episode;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_python_fixture_is_what_the_engine_produces() {
    let cfg = Config::default();
    let arena = Arc::new(Arena::load(&root().join("arenas/training.toml"), cfg.robot.radius_cm).unwrap());
    // The Python env's episode 1 of run seed 7: start and goal from the batch's episode
    // stream, every step from the run's policy stream.
    let seed = 7;
    let mut env = sfsl::task::Env::new(arena.clone(), &cfg).auto_recovering();
    let mut rng = rng_for(seed, &[stream::POLICY]);
    let first = env.reset(Episode::Drawn { run_seed: seed, k: 0 }, &mut rng).unwrap();
    let mut obs = vec![first.raw.iter().copied().chain([first.theta_deg]).collect::<Vec<f64>>()];
    let (mut rewards, mut failures) = (Vec::new(), Vec::new());
    let mut actions = Vec::new();
    for k in 0..300u32 {
        let a = 45.0 * ((f64::from(k) * 0.37).sin());
        actions.push(a);
        let t = env.step(a, &mut rng);
        let o = t.obs;
        obs.push(o.raw.iter().copied().chain([o.theta_deg]).collect());
        rewards.push(t.reward);
        failures.push(t.failure);
        if t.done() {
            break;
        }
    }
    // Episodes of three run seeds driven by candidate indices (so that both action forms
    // can give them): one cycling through the candidates, one seeking the goal (it
    // reaches it), one a slow sweep; each step's observation, reward, failure,
    // terminated (the goal) and truncated (the step limit).
    let mut episodes = Vec::new();
    for (seed, style) in [(7u64, "cycle"), (21, "seek"), (1234567, "sweep")] {
        let mut env = sfsl::task::Env::new(arena.clone(), &cfg).auto_recovering();
        let mut rng = rng_for(seed, &[stream::POLICY]);
        let o = env.reset(Episode::Drawn { run_seed: seed, k: 0 }, &mut rng).unwrap();
        let row = |o: &sfsl::task::Observation| o.raw.iter().copied().chain([o.theta_deg]).collect::<Vec<f64>>();
        let mut obs = vec![row(&o)];
        let (mut idx, mut rewards, mut failures, mut terminated, mut truncated) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut last = o;
        for k in 0..cfg.protocol.max_steps as usize {
            let j = match style {
                "cycle" => (k * 5 + 3) % 13,
                "seek" => sfsl::learn::init::nearest_candidate(last.theta_deg.clamp(-45.0, 45.0)),
                _ => (k / 7) % 13,
            };
            idx.push(j);
            let t = env.step(sfsl::learn::fsl::CANDIDATES[j], &mut rng);
            obs.push(row(&t.obs));
            rewards.push(t.reward);
            failures.push(t.failure);
            terminated.push(t.reached);
            truncated.push(t.truncated);
            last = t.obs;
            if t.done() {
                break;
            }
        }
        episodes.push(json!({
            "seed": seed, "candidates": idx, "observations": obs, "rewards": rewards, "failures": failures,
            "terminated": terminated, "truncated": truncated,
        }));
    }
    // A controller of a one-run batch, and its greedy rotations for a few observations.
    let exp = sfsl::experiment::Experiment::per_run(cfg.clone(), arena, vec![], 1200);
    let b =
        run_batch(&exp, &[Method::SFSL], 3, 0, 1, Keep { report: false, controllers: SaveControllers::First }, &|| {})
            .unwrap();
    let saved = b.methods[0].runs[0].controller.as_ref().unwrap();
    // The time stamp is the one field that is not a function of the seed.
    let mut fixed = (**saved).clone();
    fixed.created_utc = "2026-01-01T00:00:00Z".to_string();
    let controller_text = fixed.to_toml().unwrap();
    let probes: Vec<Vec<f64>> = vec![
        vec![0.0; 9],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 60.0],
        vec![900.0, 300.0, 0.0, 0.0, 0.0, 0.0, 100.0, 1200.0, -20.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 1500.0, 2000.0, 0.0, 10.0],
    ];
    let mut agent = saved.test_agent();
    let mut crng = rng_for(saved.seed, &[stream::TEST]);
    let greedy: Vec<f64> = probes
        .iter()
        .map(|p| {
            let mut raw = [0.0; 8];
            raw.copy_from_slice(&p[..8]);
            let groups = sfsl::sim::ir::Groups::from_readings(&raw);
            let o = sfsl::task::Observation {
                raw,
                groups,
                theta_deg: p[8],
                behaviour: sfsl::control::behaviour::Behaviour::select(&groups, cfg.sensors.detect_threshold),
            };
            agent.act(&o, &mut crng)
        })
        .collect();
    // A small batch, as `run_batch(runs=2, seed=5, methods=["fsl", "lse"])` returns it.
    let inputs = common::shipped_inputs();
    let e2 = inputs.experiment(inputs.cfg.clone(), None);
    let methods = [Method::FSL, Method::LSE];
    let b2 = run_batch(&e2, &methods, 5, 0, 2, Keep::SUMMARY, &|| {}).unwrap();
    let batch = sfsl::report::Report::new(&e2, &b2, &inputs.labels).compact_json();
    let fixture = json!({
        "episode": { "seed": seed, "actions": actions, "observations": obs, "rewards": rewards, "failures": failures },
        "episodes": episodes,
        "controller": { "toml": controller_text, "probes": probes, "greedy": greedy },
        "batch": { "runs": 2, "seed": 5, "methods": ["fsl", "lse"], "json": batch },
    });
    let text = serde_json::to_string_pretty(&fixture).unwrap() + "\n";
    let path = root().join("python/tests/fixture.json");
    if common::bless() {
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).expect("python/tests/fixture.json is missing; bless it");
    assert!(
        committed == text,
        "python/tests/fixture.json differs from what the engine produces; after a deliberate change run SFSL_BLESS=1 cargo test --test python_fixture"
    );
}
