//! Criterion benchmarks of the engine: one control step (sensing and motion alone, and
//! with FSL learning) and one whole learning episode, in the training arena.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use sfsl::config::Config;
use sfsl::experiment::{Algo, Learning, Policy};
use sfsl::learn::Worths;
use sfsl::sim::Arena;

fn setup() -> (Arc<Arena>, Arc<Config>) {
    let cfg = Arc::new(Config::default());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
    (Arc::new(Arena::load(&path, cfg.robot.radius_cm).unwrap()), cfg)
}

fn fresh(arena: &Arc<Arena>, cfg: &Arc<Config>, seed: u64) -> Learning {
    Learning::new(arena.clone(), cfg.clone(), Policy::Learn { worths: Worths::default(), algo: Algo::Sarsa }, seed)
}

fn benches(c: &mut Criterion) {
    let (arena, cfg) = setup();
    c.bench_function("1000 sim steps (sense + act, from a fresh pose)", |b| {
        b.iter(|| black_box(sfsl::bench::sim_steps(&arena, &cfg, 1000, 1)))
    });
    let mut l = fresh(&arena, &cfg, 1);
    let mut seed = 1;
    c.bench_function("learning step (sim + FSL)", |b| {
        b.iter(|| {
            if l.step().is_none() {
                seed += 1;
                l = fresh(&arena, &cfg, seed);
            }
        })
    });
    c.bench_function("learning episode (FSL from w = 0, first episode)", |b| {
        b.iter(|| {
            let mut l = fresh(&arena, &cfg, 7);
            while let Some((_, ended)) = l.step() {
                if ended.is_some() {
                    break;
                }
            }
            black_box(l.runner.learn_steps)
        })
    });
}

criterion_group!(engine, benches);
criterion_main!(engine);
