//! Invariants of the simulation over random worlds (proptest): the robot never overlaps
//! a solid, never leaves the arena, its encoders only grow, and every sensor value is
//! within [0, 3500]. A plain `cargo test` runs about 200,000 control steps; the ignored
//! heavy test (run by `.ci/run`) over a million.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::sync::Arc;

use sfsl::config::Config;
use sfsl::control::closeness;
use sfsl::sim::{Arena, Pose, World, random_free_point};

#[derive(Debug, Clone)]
enum Shape {
    Rect { c: (f64, f64), s: (f64, f64), a: f64 },
    Disk { c: (f64, f64), r: f64 },
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (10.0..110.0f64, 10.0..70.0f64, 0.2..20.0f64, 0.2..20.0f64, -180.0..180.0f64)
            .prop_map(|(x, y, w, h, a)| Shape::Rect { c: (x, y), s: (w, h), a }),
        (10.0..110.0f64, 10.0..70.0f64, 0.2..8.0f64).prop_map(|(x, y, r)| Shape::Disk { c: (x, y), r }),
    ]
}

/// An arena file of the given shapes, keeping those wholly inside.
fn arena_text(shapes: &[Shape]) -> String {
    let mut t = String::from("size_cm = [120.0, 80.0]\n");
    for s in shapes {
        match *s {
            Shape::Rect { c, s, a } => {
                let (sn, cs) = a.to_radians().sin_cos();
                let ex = (s.0 / 2.0 * cs).abs() + (s.1 / 2.0 * sn).abs();
                let ey = (s.0 / 2.0 * sn).abs() + (s.1 / 2.0 * cs).abs();
                if c.0 - ex > 0.0 && c.0 + ex < 120.0 && c.1 - ey > 0.0 && c.1 + ey < 80.0 {
                    t.push_str(&format!(
                        "[[box]]\ncenter_cm = [{:?}, {:?}]\nsize_cm = [{:?}, {:?}]\nangle_deg = {:?}\n",
                        c.0, c.1, s.0, s.1, a
                    ));
                }
            }
            Shape::Disk { c, r } => {
                t.push_str(&format!("[[cylinder]]\ncenter_cm = [{:?}, {:?}]\nradius_cm = {:?}\n", c.0, c.1, r));
            }
        }
    }
    t
}

/// Drives `steps` random commands (with the protocol's recoveries) and checks the
/// invariants after every motion. Returns the steps made.
fn drive(shapes: &[Shape], seed: u64, steps: usize, step_cm: f64) -> usize {
    let mut cfg = Config::default();
    cfg.robot.step_cm = step_cm;
    let cfg = Arc::new(cfg);
    let arena = Arc::new(Arena::parse(Path::new("random.toml"), &arena_text(shapes), 3.5).unwrap());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let Some(p) = random_free_point(&arena, &cfg, &mut rng) else {
        return 0;
    };
    let mut w = World::new(arena.clone(), cfg.clone(), Pose { x: p[0], y: p[1], heading: rng.random_range(-3.0..3.0) });
    let mut prev = (0, 0);
    for _ in 0..steps {
        let cmd = rng.random_range(-45.0..=45.0);
        let m = w.act(cmd, step_cm);
        let g = w.sense(&mut rng);
        if m.contact || closeness(&g) >= 2500.0 {
            w.recover(&mut rng);
        }
        let gap = w.gap();
        assert!(gap >= -1e-3, "overlap of {gap} cm at {:?}", w.pose);
        assert!(
            w.pose.x > 0.0 && w.pose.x < 120.0 && w.pose.y > 0.0 && w.pose.y < 80.0,
            "left the arena: {:?}",
            w.pose
        );
        assert!(w.encoders.left >= prev.0 && w.encoders.right >= prev.1);
        prev = (w.encoders.left, w.encoders.right);
        for v in w.percept.raw {
            assert!((0.0..=3500.0).contains(&v), "sensor value {v}");
        }
    }
    steps
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn robot_never_overlaps_or_escapes(shapes in prop::collection::vec(shape(), 0..25), seed in any::<u64>()) {
        drive(&shapes, seed, 3000, 1.0);
    }

    #[test]
    fn long_steps_never_tunnel(shapes in prop::collection::vec(shape(), 0..25), seed in any::<u64>()) {
        // Steps longer than the thinnest obstacle (0.2 cm) still stop at contact.
        drive(&shapes, seed, 300, 6.0);
    }
}

#[test]
#[ignore = "heavy: over a million control steps; run by .ci/run"]
fn a_million_steps_over_random_worlds() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases: 100,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let total = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&(prop::collection::vec(shape(), 0..40), any::<u64>()), |(shapes, seed)| {
            total.fetch_add(drive(&shapes, seed, 12_000, 1.0), std::sync::atomic::Ordering::Relaxed);
            Ok(())
        })
        .unwrap();
    assert!(total.into_inner() >= 1_000_000);
}
