//! Invariants of the simulation over random worlds (proptest), driven through the task's
//! environment with its recoveries: the robot never overlaps a solid, never leaves the
//! arena, its encoders only grow, and every sensor value is within [0, 3500]. A plain `cargo test` runs about 200,000 control steps; the ignored
//! heavy test (run by `.ci/run`) over a million.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::sync::Arc;

use sfsl::config::Config;
use sfsl::sim::Arena;
use sfsl::task::Env;
use sfsl::task::Episode;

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
/// invariants after every motion. Returns the steps made: 0 when no start fits the
/// random world (a case the properties reject, so each accepted case checked `steps`).
fn drive(shapes: &[Shape], seed: u64, steps: usize, step_cm: f64) -> usize {
    let mut cfg = Config::default();
    cfg.robot.step_cm = step_cm;
    let arena = Arc::new(Arena::parse(Path::new("random.toml"), &arena_text(shapes), 3.5).unwrap());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut env = Env::new(arena, &cfg).auto_recovering();
    if env.reset(Episode::Sampled { face_goal: false }, &mut rng).is_err() {
        return 0;
    }
    let mut prev = (0, 0);
    for _ in 0..steps {
        let cmd = rng.random_range(-45.0..=45.0);
        env.step(cmd, &mut rng);
        let w = env.world();
        let gap = w.gap();
        let pose = w.pose();
        assert!(gap >= -1e-3, "overlap of {gap} cm at {pose:?}");
        assert!(pose.x > 0.0 && pose.x < 120.0 && pose.y > 0.0 && pose.y < 80.0, "left the arena: {pose:?}");
        let enc = w.encoders();
        assert!(enc.left >= prev.0 && enc.right >= prev.1);
        prev = (enc.left, enc.right);
        for v in w.percept().raw {
            assert!((0.0..=3500.0).contains(&v), "sensor value {v}");
        }
    }
    steps
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn robot_never_overlaps_or_escapes(shapes in prop::collection::vec(shape(), 0..25), seed in any::<u64>()) {
        let n = drive(&shapes, seed, 3000, 1.0);
        // A world where no start fits is rejected: proptest draws another (and fails
        // when too many are), so the 64 cases are 64 worlds driven 3000 steps each.
        prop_assume!(n > 0);
        prop_assert_eq!(n, 3000);
    }

    #[test]
    fn long_steps_never_tunnel(shapes in prop::collection::vec(shape(), 0..25), seed in any::<u64>()) {
        // Steps longer than the thinnest obstacle (0.2 cm) still stop at contact.
        let n = drive(&shapes, seed, 300, 6.0);
        prop_assume!(n > 0);
        prop_assert_eq!(n, 300);
    }
}

/// The case proptest once shrank a failure to (a 0.006 cm overlap with one cylinder by
/// the right wall), replayed as a plain test: the regression file it was kept in is not
/// read when failure persistence is off, as it is here.
#[test]
fn the_cylinder_by_the_right_wall_is_never_overlapped() {
    let shapes = [Shape::Disk { c: (105.6803005166732, 37.08594072042443), r: 4.459367992733105 }];
    assert_eq!(drive(&shapes, 1790505658052795795, 3000, 1.0), 3000);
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
    let cases = std::sync::atomic::AtomicUsize::new(0);
    runner
        .run(&(prop::collection::vec(shape(), 0..40), any::<u64>()), |(shapes, seed)| {
            let n = drive(&shapes, seed, 12_000, 1.0);
            total.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
            cases.fetch_add(usize::from(n > 0), std::sync::atomic::Ordering::Relaxed);
            Ok(())
        })
        .unwrap();
    // Most random worlds of up to 40 shapes have room for a start: at least 84 of the 100.
    assert!(cases.into_inner() >= 84);
    assert!(total.into_inner() >= 1_000_000);
}

mod controller {
    use proptest::prelude::*;
    use rand::SeedableRng;
    use sfsl::config::FuzzyConfig;
    use sfsl::control::fuzzy::{Antecedents, Firing, Normalised};
    use sfsl::learn::Pair;
    use sfsl::learn::fsl::{self, N_CAND, Worths};
    use sfsl::learn::init;
    use sfsl::sim::ir::Groups;

    /// Sensor values, including the corners 0 and 3500 and the thresholds.
    fn sensor() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(3500.0), Just(156.25), Just(625.0), Just(2500.0), 0.0..=3500.0f64]
    }

    fn theta() -> impl Strategy<Value = f64> {
        prop_oneof![Just(-180.0), Just(0.0), Just(180.0), -180.0..=180.0f64]
    }

    fn worth() -> impl Strategy<Value = f64> {
        prop_oneof![Just(0.0), Just(1e12), Just(-1e12), -1e12..1e12f64, -1.0..1.0f64]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn firing_strengths_are_a_partition_of_unity(l in sensor(), f in sensor(), r in sensor(), t in theta()) {
            let firing = Firing::new(&Normalised::new(&Groups { left: l, front: f, right: r }, t, 2500.0), &FuzzyConfig::default());
            prop_assert!(firing.len >= 1 && firing.len <= 16);
            let mut sum = 0.0;
            for (_, mu) in firing.iter() {
                prop_assert!(mu > 0.0 && mu <= 1.0);
                sum += mu;
            }
            prop_assert!((sum - 1.0).abs() < 1e-12);
        }

        #[test]
        fn output_stays_within_candidates(l in sensor(), f in sensor(), r in sensor(), t in theta(),
                                          ws in prop::collection::vec(worth(), 24 * N_CAND), seed in any::<u64>()) {
            let firing = Firing::new(&Normalised::new(&Groups { left: l, front: f, right: r }, t, 2500.0), &FuzzyConfig::default());
            let mut w = Worths::default();
            for (k, v) in ws.iter().enumerate() {
                w.0[k / N_CAND][k % N_CAND] = *v;
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for c in [fsl::choose(&w, &firing, 1e-4, &mut rng), fsl::greedy(&w, &firing, &mut rng)] {
                prop_assert!((-45.0..=45.0).contains(&c.action), "{}", c.action);
                prop_assert!(c.q.is_finite());
            }
        }

        #[test]
        fn softmax_and_updates_stay_finite(ws in prop::collection::vec(worth(), N_CAND),
                                           t in prop_oneof![Just(1e-12), Just(1e-4), Just(1.0), Just(1e12), 1e-12..1e3f64],
                                           mu in prop_oneof![Just(1e-9), Just(1.0), 1e-9..=1.0f64],
                                           reward in -1.0..=1.0f64, seed in any::<u64>()) {
            let row: [f64; N_CAND] = ws.clone().try_into().unwrap();
            let p = fsl::softmax(mu, &row, t);
            prop_assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0));
            prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            let firing = Firing::new(&Normalised([0.4, 0.6, 1.0, 0.3]), &FuzzyConfig::default());
            let mut w = Worths::default();
            for (rule, _) in firing.iter() {
                w.0[rule] = row;
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for step in 0..50 {
                let c = fsl::choose(&w, &firing, t, &mut rng);
                let next = fsl::choose(&w, &firing, t, &mut rng);
                let q_next = if step % 2 == 0 { next.q } else { fsl::greedy_value(&w, &firing) };
                fsl::td_update(&mut w, &c, reward, q_next, 0.9, 0.4);
                prop_assert!(w.is_finite());
            }
        }

        #[test]
        fn initialisation_counts_and_worths(pairs in prop::collection::vec(
            (sensor(), sensor(), sensor(), theta(), -45.0..=45.0f64), 0..200)) {
            let pairs: Vec<Pair> = pairs
                .into_iter()
                .map(|(l, f, r, t, y)| Pair { groups: Groups { left: l, front: f, right: r }, theta_deg: t, action_deg: y })
                .collect();
            let a = Antecedents::new(&sfsl::config::Config::default());
            let c = init::count(&pairs, &a, 4);
            let expected: u64 = pairs
                .iter()
                .map(|p| a.firing(&p.groups, p.theta_deg).len.min(4) as u64)
                .sum();
            prop_assert_eq!(c.total(), expected);
            let w = init::paper_worths(&c);
            prop_assert!(w.0.iter().flatten().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
            let s = init::scaled_worths(&c, 1.0);
            prop_assert!(s.0.iter().flatten().all(|v| (0.0..=1.0).contains(v)));
            // Each rule's scaled worths are its shares of its counts: they sum to 1.
            for (i, row) in s.0.iter().enumerate() {
                let n: u32 = c.0[i].iter().sum();
                prop_assert!(n == 0 || (row.iter().sum::<f64>() - 1.0).abs() < 1e-9, "rule {}", i + 1);
            }
        }
    }
}

mod configurations {
    use proptest::prelude::*;
    use std::path::Path;
    use std::sync::Arc;

    use sfsl::agent::Method;
    use sfsl::config::Config;
    use sfsl::experiment::{Learning, initial_agent, run_tests};
    use sfsl::sim::Arena;
    use sfsl::task::Env;

    /// A value of every numeric key within its documented range: the ends, or a point
    /// between them drawn log-uniformly where the range spans decades.
    fn config() -> impl Strategy<Value = Config> {
        let n = Config::ranges().len();
        prop::collection::vec((0u8..4, 0.0..1.0f64), n).prop_map(|draws| {
            let mut cfg = Config::default();
            for (r, (kind, u)) in Config::ranges().iter().zip(draws) {
                let mut r = *r;
                // The keys that decide whether a start and goal fit in the arena stay near
                // their defaults, so that most cases run (a configuration where none fits
                // is refused, and that is tested on its own).
                if ["robot.radius_cm", "protocol.clearance_cm", "protocol.min_start_goal_cm"].contains(&r.key) {
                    r.hi = 3.0 * (r.get)(&Config::default());
                }
                let lo = if r.lo_open { r.lo + (r.hi - r.lo) * 1e-9 } else { r.lo };
                let v = match kind {
                    0 => lo,
                    1 => r.hi,
                    2 => (r.get)(&Config::default()),
                    _ if lo > 0.0 => (lo.ln() + u * (r.hi.ln() - lo.ln())).exp().clamp(lo, r.hi),
                    _ => lo + u * (r.hi - lo),
                };
                let int = r.key.ends_with("steps")
                    || r.key.ends_with("episodes")
                    || r.key.ends_with("streak")
                    || r.key.ends_with("rules");
                let value = if int { format!("{}", v.round().max(r.lo.max(0.0))) } else { format!("{v:?}") };
                if let Ok(c) = sfsl::experiment::set_param(&cfg, r.key, &value) {
                    cfg = c;
                }
            }
            // Keep each case short: a few episodes of a few hundred steps.
            cfg.protocol.max_episodes = cfg.protocol.max_episodes.min(3);
            cfg.protocol.max_steps = cfg.protocol.max_steps.min(200);
            cfg
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn any_valid_configuration_runs_without_panic_or_nan(cfg in config(), seed in 0u64..1000) {
            prop_assert!(cfg.validate().is_ok());
            let root = Path::new(env!("CARGO_MANIFEST_DIR"));
            // A robot too large for the shipped arenas, or a clearance and distance that no
            // start and goal meet, is refused (and tested so on its own): such a case is
            // rejected here and another drawn, so every accepted case runs everything below.
            let train = Arena::load(&root.join("arenas/training.toml"), cfg.robot.radius_cm);
            let test = Arena::load(&root.join("arenas/test-1.toml"), cfg.robot.radius_cm);
            prop_assume!(train.is_ok() && test.is_ok());
            let (train, test) = (Arc::new(train.unwrap()), Arc::new(test.unwrap()));
            prop_assume!(Env::new(train.clone(), &cfg).check_room().is_ok());
            let rows = sfsl::demo::read(&root.join("demos/training.csv")).unwrap();
            let sup = sfsl::demo::supervision(&rows, &cfg);
            let tests = vec![test];
            for m in [Method::FSL, Method::SFSL_P, Method::LSE, "fsl-lambda".parse().unwrap()] {
                let mut agent = initial_agent(m, &sup, &cfg, seed);
                if m.learns() {
                    let mut l = Learning::new(train.clone(), &cfg, agent, seed);
                    for _ in 0..3000 {
                        match l.step() {
                            Some(o) => prop_assert!(o.transition.reward.is_finite() && o.transition.obs.theta_deg.is_finite()),
                            None => break,
                        }
                    }
                    prop_assert!(l.agent().worths().unwrap().is_finite());
                    agent = l.into_agent();
                }
                let routes = run_tests(&tests, &cfg, agent.as_ref(), seed);
                prop_assert_eq!(routes.len(), tests[0].routes.len());
                for r in routes {
                    prop_assert!(r.distance_cm.is_finite() && r.path.iter().flatten().all(|v| v.is_finite()));
                }
            }
            // The supervisor records its pairs in any valid configuration, or says why not.
            let mut rows = 0;
            let mut avoid = 0;
            let drove = sfsl::demo::drive(train, &cfg, 10, seed, |r| {
                rows += 1;
                avoid += usize::from(r.mode == sfsl::control::behaviour::Behaviour::Avoid);
                assert!(r.action_deg.is_finite() && r.theta_deg.is_finite());
                Ok(())
            });
            match drove {
                Ok(s) => prop_assert!(s.avoid_rows == 10 && avoid == 10 && s.rows == rows, "{s:?}"),
                // Bad input naming the arena: no start and goal that far apart, or too few
                // obstacles in sensing range to collect the pairs.
                Err(e) => prop_assert!(e.exit_code() == 2 && e.to_string().contains("training.toml"), "{e}"),
            }
        }
    }
}
