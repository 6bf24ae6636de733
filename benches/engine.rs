//! Criterion benchmarks of the engine, part by part: the softmax of Eq. 2 (one rule's
//! draw), one IR ray set (the eight sensors, near an obstacle and in open space), one
//! swept-disk move (into a box and in open space), one control step (the environment
//! alone, and with FSL learning) and one whole learning episode, in the training arena;
//! and the passage check of `sfsl arena check` on 800 and 10,000 scattered cylinders.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use sfsl::bench::{fresh_fsl, sim_steps};
use sfsl::config::Config;
use sfsl::learn::fsl::N_CAND;
use sfsl::learn::fsl::sample_softmax;
use sfsl::sim::{Arena, Pose, World};

fn setup() -> (Arc<Arena>, Config) {
    let cfg = Config::default();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
    (Arc::new(Arena::load(&path, cfg.robot.radius_cm).unwrap()), cfg)
}

fn parts(c: &mut Criterion) {
    let (arena, cfg) = setup();
    let mut rng = sfsl::seeds::rng_for(1, &[]);
    // Worths a few hundredths apart at the default temperature (1e-4): most terms are
    // computed, a few cut.
    let w: [f64; N_CAND] = std::array::from_fn(|j| -0.05 + 0.004 * j as f64);
    c.bench_function("softmax draw (13 candidates, T = 1e-4)", |b| {
        b.iter(|| black_box(sample_softmax(black_box(0.7), &w, cfg.fsl.temperature, &mut rng)))
    });
    // Box 3 of the training arena spans x 52..68, y 35..45: 2 cm below it the front and
    // side sensors see it; at (60, 20) nothing is within range.
    let near = Pose { x: 60.0, y: 31.5, heading: std::f64::consts::FRAC_PI_2 };
    let open = Pose { x: 45.0, y: 8.0, heading: 0.0 };
    let mut world = World::new(arena.clone(), &cfg, near);
    c.bench_function("IR ray set, near a box (8 rays)", |b| b.iter(|| black_box(world.sense(&mut rng))));
    world.place(open);
    c.bench_function("IR ray set, open space (8 rays)", |b| b.iter(|| black_box(world.sense(&mut rng))));
    c.bench_function("swept disk, 1 cm into a box (stops at contact)", |b| {
        b.iter(|| {
            world.place(Pose { x: 60.0, y: 30.8, heading: std::f64::consts::FRAC_PI_2 });
            black_box(world.translate(1.0))
        })
    });
    c.bench_function("swept disk, 1 cm in open space", |b| {
        b.iter(|| {
            world.place(open);
            black_box(world.translate(1.0))
        })
    });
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

/// An arena of `n` cylinders of radius 0.01 cm scattered over 120 x 80 cm (a fixed
/// pseudo-random pattern): the passage check's worst case of issue 21.
fn scattered(n: usize) -> Arena {
    let mut text = String::from("size_cm = [120.0, 80.0]\n");
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n {
        text += &format!(
            "[[cylinder]]\ncenter_cm = [{:.3}, {:.3}]\nradius_cm = 0.01\n",
            1.0 + 118.0 * next(),
            1.0 + 78.0 * next()
        );
    }
    Arena::parse(Path::new("scattered.toml"), &text, 3.5).unwrap()
}

fn passages(c: &mut Criterion) {
    let mut g = c.benchmark_group("arena check (sfsl arena check's passages)");
    g.sample_size(10);
    for n in [800, 10_000] {
        let a = scattered(n);
        g.bench_function(format!("{n} cylinders of radius 0.01 cm"), |b| {
            b.iter(|| black_box(sfsl::sim::passages::check(&a, 3.5).passages.len()))
        });
    }
    g.finish();
}

criterion_group!(engine, parts, benches, passages);
criterion_main!(engine);
