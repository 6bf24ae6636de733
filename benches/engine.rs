//! Criterion benchmarks of the engine: one control step (the environment alone, and
//! with FSL learning) and one whole learning episode, in the training arena.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use sfsl::Config;
use sfsl::bench::{fresh_fsl, sim_steps};
use sfsl::sim::Arena;

fn setup() -> (Arc<Arena>, Config) {
    let cfg = Config::default();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
    (Arc::new(Arena::load(&path, cfg.robot.radius_cm).unwrap()), cfg)
}

fn benches(c: &mut Criterion) {
    let (arena, cfg) = setup();
    c.bench_function("1000 sim steps (env step + recovery, from a fresh pose)", |b| {
        b.iter(|| black_box(sim_steps(&arena, &cfg, 1000, 1)))
    });
    let mut l = fresh_fsl(&arena, &cfg, 1);
    let mut seed = 1;
    c.bench_function("learning step (sim + FSL)", |b| {
        b.iter(|| {
            if l.step().is_none() {
                seed += 1;
                l = fresh_fsl(&arena, &cfg, seed);
            }
        })
    });
    c.bench_function("learning episode (FSL from w = 0, first episode)", |b| {
        b.iter(|| {
            let mut l = fresh_fsl(&arena, &cfg, 7);
            while let Some(o) = l.step() {
                if o.ended.is_some() {
                    break;
                }
            }
            black_box(l.agent().learning_steps())
        })
    });
}

criterion_group!(engine, benches);
criterion_main!(engine);
