//! Saved controllers end to end: the batch's controllers tested with `sfsl test` give the
//! batch's test results; `sfsl diff` tells what differs; the C export computes the Rust
//! controller's rotation (compiled with the system's C compiler); the Webots world of an
//! arena is the committed one; bad controller files are refused with status 2.

use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sfsl::experiment::SavedController;

mod common;

use common::run as sfsl;

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "status {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// A batch of 2 runs of the default methods and SFSL-λ, every controller saved.
fn batch(dir: &Path) -> serde_json::Value {
    let out = dir.join("out");
    let json = dir.join("batch.json");
    ok(&sfsl(&[
        "--batch",
        "--runs",
        "2",
        "--methods",
        "sfsl,fsl,lse,sfsl-p,sfsl-lambda",
        "--out",
        out.to_str().unwrap(),
        "--save-controllers",
        "all",
        "--json",
        json.to_str().unwrap(),
    ]));
    serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap()
}

#[test]
fn a_batch_controller_tested_with_sfsl_test_gives_the_batch_results() {
    let dir = tempfile::tempdir().unwrap();
    let b = batch(dir.path());
    let mut checked = 0;
    for (method, m) in b["methods"].as_object().unwrap() {
        for run in m["runs"].as_array().unwrap() {
            let seed = run["seed"].as_u64().unwrap();
            let file = dir.path().join(format!("out/controllers/{method}-seed{seed}.toml"));
            assert!(file.exists(), "{} was not written", file.display());
            let json = dir.path().join(format!("test-{method}-{seed}.json"));
            let text = ok(&sfsl(&["test", "--controller", file.to_str().unwrap(), "--json", json.to_str().unwrap()]));
            assert!(text.contains("Failure Rate 2"), "{text}");
            let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            let r = &t["runs"][0];
            for key in ["seed", "test_failures", "test_reached", "test_routes", "test_distance_cm"] {
                assert_eq!(r[key], run[key], "{method} seed {seed}: {key}");
            }
            assert_eq!(t["same_config"], true);
            checked += 1;
        }
    }
    assert_eq!(checked, 10);
    // Several seeds: the first is the file's own, the spread is over the rest.
    let file = dir.path().join("out/controllers/sfsl-seed1.toml");
    let json = dir.path().join("spread.json");
    let text =
        ok(&sfsl(&["test", "--controller", file.to_str().unwrap(), "--runs", "5", "--json", json.to_str().unwrap()]));
    assert!(text.contains("over 5 sensor-noise seeds (1..5)"), "{text}");
    let t: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let seeds: Vec<u64> = t["runs"].as_array().unwrap().iter().map(|r| r["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds, [1, 2, 3, 4, 5]);
    assert_eq!(t["runs"][0]["test_failures"], b["methods"]["sfsl"]["runs"][0]["test_failures"]);
}

#[test]
fn the_default_out_saves_run_one_of_every_method_and_merge_carries_them() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, m) = (dir.path().join("a"), dir.path().join("b"), dir.path().join("m"));
    for (range, d) in [("0..2", &a), ("2..3", &b)] {
        ok(&sfsl(&["--batch", "--run-range", range, "--methods", "sfsl,fsl", "--out", d.to_str().unwrap()]));
    }
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("controllers"))
            .map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        v.sort();
        v
    };
    assert_eq!(names(&a), ["fsl-seed1.toml", "sfsl-seed1.toml"]);
    assert!(names(&b).is_empty(), "{:?}", names(&b));
    ok(&sfsl(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "--out", m.to_str().unwrap()]));
    assert_eq!(names(&m), names(&a));
    let manifest = std::fs::read_to_string(m.join("manifest.json")).unwrap();
    assert!(manifest.contains("controllers/sfsl-seed1.toml"), "{manifest}");
    // A second batch into the same directory with no controllers removes the old ones.
    ok(&sfsl(&[
        "--batch",
        "--runs",
        "1",
        "--methods",
        "fsl",
        "--out",
        a.to_str().unwrap(),
        "--save-controllers",
        "none",
    ]));
    assert!(names(&a).is_empty(), "{:?}", names(&a));
}

#[test]
fn diff_lists_the_rules_whose_greedy_candidates_differ() {
    let dir = tempfile::tempdir().unwrap();
    batch(dir.path());
    let c = |m: &str| dir.path().join(format!("out/controllers/{m}-seed1.toml"));
    let same = ok(&sfsl(&["diff", c("sfsl").to_str().unwrap(), c("sfsl").to_str().unwrap()]));
    assert!(same.contains("0 of 24 rules differ"), "{same}");
    let text = ok(&sfsl(&["diff", c("sfsl").to_str().unwrap(), c("fsl").to_str().unwrap()]));
    let (a, b) = (SavedController::load(&c("sfsl")).unwrap(), SavedController::load(&c("fsl")).unwrap());
    let best = |s: &SavedController, i: usize| {
        let w = &s.worths.as_ref().unwrap()[i];
        let top = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (0..13).filter(|&j| w[j] == top).collect::<Vec<_>>()
    };
    let mut n = 0;
    for i in 0..24 {
        let line = text.lines().find(|l| l.trim_start().starts_with(&format!("{} ", i + 1))).unwrap();
        let differs = best(&a, i) != best(&b, i);
        assert_eq!(line.ends_with("differs"), differs, "rule {}: {line}", i + 1);
        // Columns never run together: a tie's list stands two spaces from its neighbours.
        assert!(!line.as_bytes().windows(4).any(|w| w[0] != b' ' && &w[1..] == b"tie"), "{line}");
        n += usize::from(differs);
    }
    assert!(text.contains(&format!("{n} of 24 rules differ")), "{text}");
    // Never visited: every worth still at its start.
    let never = (0..24).filter(|&i| b.worths.as_ref().unwrap()[i] == b.start_worths.as_ref().unwrap()[i]).count();
    assert!(text.contains(&format!("B never visited {never} rule")), "{text}");
}

#[test]
fn a_controller_saved_with_rules_never_visited_says_so() {
    // FSL starts from zeros; a short run leaves rules untouched, and their candidates tie.
    let cfg = sfsl::config::Config::default();
    let arena = common::workspace(cfg.clone()).arena;
    let sup = sfsl::learn::Supervision::none(&cfg);
    let agent = sfsl::experiment::initial_agent(sfsl::agent::Method::FSL, &sup, &cfg, 1);
    let start = agent.worths().cloned();
    let mut l = sfsl::experiment::Learning::new(arena.clone(), &cfg, agent, 1);
    for _ in 0..200 {
        l.step();
    }
    let s = SavedController::new(sfsl::agent::Method::FSL, l.agent(), start.as_ref(), Some(&l), &cfg, &arena, 1)
        .unwrap()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("short.toml");
    s.save(&p).unwrap();
    let text = ok(&sfsl(&["diff", p.to_str().unwrap(), p.to_str().unwrap()]));
    let never: Vec<usize> = (0..24).filter(|&i| s.never_visited(i) == Some(true)).map(|i| i + 1).collect();
    assert!(!never.is_empty() && never.len() < 24, "{never:?}");
    let list = never.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ");
    assert!(text.contains(&format!("A never visited {} rules: {list}", never.len())), "{text}");
    assert!(text.contains("tie (all 13)"), "{text}");
}

/// Every IR reading and goal angle the C export must agree on: random ones and the
/// thresholds of the subsumption, the memberships and the normalisation, saturated and
/// broken sensors, theta at and beyond ±180.
fn inputs(s: &SavedController) -> Vec<([f64; 8], f64)> {
    let c = &s.controller;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let mut v = Vec::new();
    let specials = [
        0.0,
        c.detect_threshold,
        c.detect_threshold - 1e-9,
        c.detect_threshold + 1e-9,
        c.near_full * c.failure_n,
        c.near_full * c.failure_n / 4.0,
        c.failure_n / 4.0,
        c.failure_n,
        c.failure_n + 1.0,
        3500.0,
        3500.0 + 1e-6,
        4095.0,
        1e300,
        -1.0,
        -0.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let thetas = [0.0, -0.0, 180.0, -180.0, 179.999, 200.0, -720.0, 90.0, -90.0, 20.0, -20.0, 1e-12, f64::NAN];
    for &a in &specials {
        for &t in &thetas {
            for k in 0..8 {
                let mut ir = [0.0; 8];
                ir[k] = a;
                v.push((ir, t));
            }
            v.push(([a; 8], t));
            v.push(([a, 0.0, a, 0.0, 0.0, a, 0.0, 0.0], t));
        }
    }
    while v.len() < 100_000 + specials.len() * thetas.len() * 10 {
        let mut ir = [0.0; 8];
        for r in &mut ir {
            *r = match rng.random_range(0..10) {
                0..=3 => 0.0,
                4 => rng.random_range(0.0..c.detect_threshold * 1.2),
                5 => 3500.0,
                _ => rng.random_range(0.0..3500.0),
            };
        }
        let t = rng.random_range(-180.0..=180.0);
        v.push((ir, t));
    }
    v
}

fn c_compiler() -> Option<String> {
    ["cc", "gcc", "clang"]
        .into_iter()
        .find(|c| Command::new(c).arg("--version").output().is_ok_and(|o| o.status.success()))
        .map(String::from)
}

const HARNESS: &str = r#"
#include <stdio.h>
#include <stdlib.h>
double sfsl_rotation(const double ir[8], double theta_deg);
int main(int argc, char **argv)
{
    char line[1024];
    FILE *in = fopen(argv[1], "r");
    if (argc < 2 || !in) return 2;
    while (fgets(line, sizeof line, in)) {
        double ir[8], t;
        char *p = line, *end;
        int i;
        for (i = 0; i < 8; i++) { ir[i] = strtod(p, &end); p = end; }
        t = strtod(p, &end);
        printf("%.17g\n", sfsl_rotation(ir, t));
    }
    fclose(in);
    return 0;
}
"#;

/// A controller of each kind: learned worths with ties (FSL, short), learned worths
/// (SFSL, to the end), random worths, and least-squares consequents.
fn controllers() -> Vec<(String, SavedController)> {
    let cfg = sfsl::config::Config::default();
    let ws = common::workspace(cfg.clone());
    let rows = sfsl::demo::read(&common::root("demos/training.csv")).unwrap();
    let exp = sfsl::experiment::Experiment::new(cfg.clone(), ws.arena.clone(), ws.tests.clone(), &ws.demos_path, &rows);
    let detail = sfsl::experiment::Detail { controller: true, ..sfsl::experiment::Detail::SUMMARY };
    let mut out = Vec::new();
    for m in ["sfsl", "lse"] {
        let r = sfsl::experiment::run_one(&exp, m.parse().unwrap(), 1, detail).unwrap();
        out.push((m.to_string(), *r.controller.unwrap()));
    }
    let mut short = out[0].1.clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let w = short.worths.as_mut().unwrap();
    for row in w.iter_mut().step_by(3) {
        row.iter_mut().for_each(|v| *v = 0.0);
    }
    out.push(("ties".into(), short.clone()));
    for row in short.worths.as_mut().unwrap() {
        row.iter_mut().for_each(|v| *v = rng.random_range(-2.0..2.0));
    }
    // Other settings than the defaults, so that none is hard-wired.
    short.controller.near_full = 0.4;
    short.controller.failure_n = 3000.0;
    short.controller.seek_max_turn_deg = 25.0;
    short.controller.detect_threshold = 150.0;
    out.push(("random".into(), short));
    out
}

#[test]
fn the_c_export_computes_the_rust_controller() {
    let cc = c_compiler();
    if !common::have("a C compiler (cc, gcc or clang)", cc.is_some()) {
        return;
    }
    let cc = cc.unwrap_or_default();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("harness.c"), HARNESS).unwrap();
    for (name, saved) in controllers() {
        let toml = dir.path().join(format!("{name}.toml"));
        saved.save(&toml).unwrap();
        let c = dir.path().join(format!("{name}.c"));
        ok(&sfsl(&["export", "--controller", toml.to_str().unwrap(), "--format", "c", "--out", c.to_str().unwrap()]));
        let src = std::fs::read_to_string(&c).unwrap();
        assert!(!src.contains("#include") && !src.contains("alloc("), "{name}: the export must stand alone");
        let exe = dir.path().join(format!("{name}-check"));
        let o = Command::new(&cc)
            .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-o"])
            .arg(&exe)
            .arg(&c)
            .arg(dir.path().join("harness.c"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{cc} on {name}.c: {}", String::from_utf8_lossy(&o.stderr));
        let cases = inputs(&saved);
        let mut text = String::new();
        for (ir, t) in &cases {
            for v in ir {
                text.push_str(&format!("{v:?} "));
            }
            text.push_str(&format!("{t:?}\n"));
        }
        let input = dir.path().join(format!("{name}.in"));
        std::fs::write(&input, text).unwrap();
        let o = Command::new(&exe).arg(&input).output().unwrap();
        assert!(o.status.success());
        let outs: Vec<f64> = String::from_utf8(o.stdout).unwrap().lines().map(|l| l.parse().unwrap()).collect();
        assert_eq!(outs.len(), cases.len());
        let mut worst: f64 = 0.0;
        for ((ir, t), c) in cases.iter().zip(&outs) {
            let r = saved.rotation(ir, *t);
            assert!(r.is_finite() && (-45.0..=45.0).contains(&r), "{name}: {ir:?} {t}: {r}");
            assert!((r - c).abs() <= 1e-9, "{name}: {ir:?}, theta {t}: Rust {r}, C {c}");
            worst = worst.max((r - c).abs());
        }
        println!("{name}: {} inputs, largest difference {worst:e} degrees", cases.len());
    }
}

#[test]
fn the_webots_worlds_are_the_committed_ones() {
    let golden = common::root("tests/golden-webots");
    let dir = tempfile::tempdir().unwrap();
    for name in ["training", "test-1", "test-2"] {
        let out = dir.path().join(format!("{name}.wbt"));
        let arena = format!("arenas/{name}.toml");
        ok(&sfsl(&["export", "--arena", &arena, "--format", "wbt", "--out", out.to_str().unwrap()]));
        let text = std::fs::read_to_string(&out).unwrap();
        let want = golden.join(format!("{name}.wbt"));
        if common::bless() {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&want, &text).unwrap();
            continue;
        }
        let committed = std::fs::read_to_string(&want).unwrap_or_default();
        assert!(
            committed == text,
            "tests/golden-webots/{name}.wbt differs from the export; if deliberate, SFSL_BLESS=1 cargo test --test controllers"
        );
        // Every box and cylinder of the arena is a solid of the world, and one e-puck.
        let a = sfsl::sim::Arena::load(&common::root(&arena), 3.5).unwrap();
        assert_eq!(text.matches("boundingObject USE").count(), a.solids.len());
        assert_eq!(text.matches("\nE-puck {").count(), 1);
        assert!(text.contains("RectangleArena {\n  floorSize 1.2 0.8"), "{name}");
    }
}

/// Writes `text` as a controller file and runs `sfsl test` and `sfsl export` on it.
fn refused(dir: &Path, name: &str, text: &str, want: &str) {
    let p: PathBuf = dir.join(name);
    std::fs::write(&p, text).unwrap();
    let out = dir.join("x.c");
    for args in [
        vec!["test", "--controller", p.to_str().unwrap()],
        vec!["export", "--controller", p.to_str().unwrap(), "--format", "c", "--out", out.to_str().unwrap()],
        vec!["train", "--controller", p.to_str().unwrap()],
        vec!["diff", p.to_str().unwrap(), p.to_str().unwrap()],
    ] {
        let o = sfsl(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name} {args:?}: {err}");
        assert!(err.contains(p.to_str().unwrap()) && err.contains(want), "{name} {args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "nothing is written from a bad file");
    }
}

#[test]
fn bad_controller_files_are_refused_with_status_2_and_the_file_named() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = sfsl::config::Config::default();
    let ws = common::workspace(cfg.clone());
    let sup = sfsl::learn::Supervision::none(&cfg);
    let agent = sfsl::experiment::initial_agent(sfsl::agent::Method::FSL, &sup, &cfg, 1);
    let mut l = sfsl::experiment::Learning::new(ws.arena.clone(), &cfg, agent, 1);
    for _ in 0..500 {
        l.step();
    }
    let good = SavedController::new(sfsl::agent::Method::FSL, l.agent(), None, Some(&l), &cfg, &ws.arena, 1)
        .unwrap()
        .unwrap()
        .to_toml()
        .unwrap();
    // The good file is good.
    let p = dir.path().join("good.toml");
    std::fs::write(&p, &good).unwrap();
    ok(&sfsl(&["test", "--controller", p.to_str().unwrap()]));
    let first_row = good.lines().find(|l| l.starts_with("    [")).unwrap();
    let (_, rest) = first_row.split_once(',').unwrap();
    refused(dir.path(), "truncated.toml", &good[..good.len() * 2 / 3], "truncated.toml:");
    refused(dir.path(), "schema.toml", &good.replace("schema = 1", "schema = 7"), "schema 7");
    refused(
        dir.path(),
        "shape.toml",
        &good.replacen(first_row, &first_row.replacen('[', "[1.0, ", 1), 1),
        "24 rows of 13",
    );
    refused(dir.path(), "nan.toml", &good.replacen(first_row, &format!("    [nan,{rest}"), 1), "finite");
    refused(dir.path(), "empty.toml", "", "empty.toml");
    refused(dir.path(), "method.toml", &good.replace("method = \"fsl\"", "method = \"ppo\""), "ppo");
    refused(dir.path(), "steps.toml", &good.replace("total_failures = ", "total_failures = 9"), "total_failures");
}

/// docs/examples/rear-sensor.patch, the fifth fuzzy input docs/architecture.md describes
/// (S_rear = max(ps3, ps4)), still applies to the tree and touches only the two files the
/// doc names: the sensor's group in sim/ir.rs and its input in control/fuzzy.rs.
#[test]
fn the_rear_sensor_patch_applies_and_touches_two_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let patch = std::fs::read_to_string(root.join("docs/examples/rear-sensor.patch")).unwrap();
    let files: Vec<&str> = patch.lines().filter_map(|l| l.strip_prefix("+++ b/")).collect();
    assert_eq!(files, ["src/control/fuzzy.rs", "src/sim/ir.rs"]);
    let o = std::process::Command::new("git")
        .args(["apply", "--check", "docs/examples/rear-sensor.patch"])
        .current_dir(root)
        .output()
        .expect("git runs");
    assert!(o.status.success(), "the patch no longer applies: {}", String::from_utf8_lossy(&o.stderr));
}

/// `--route N` puts route N's start and goal in the Webots world (issue 22: only route 1
/// was written); a route the arena does not have is status 2 naming --route.
#[test]
fn the_webots_export_takes_any_route() {
    let dir = tempfile::tempdir().unwrap();
    let arena = common::root("arenas/test-1.toml");
    let a = sfsl::sim::Arena::load(&arena, 3.5).unwrap();
    assert!(a.routes.len() >= 2);
    let export = |route: &str| {
        let out = dir.path().join(format!("r{route}.wbt"));
        let o = sfsl(&[
            "export",
            "--arena",
            arena.to_str().unwrap(),
            "--format",
            "wbt",
            "--route",
            route,
            "--out",
            out.to_str().unwrap(),
        ]);
        (o, out)
    };
    let (o1, p1) = export("1");
    let (o2, p2) = export("2");
    assert!(o1.status.success() && o2.status.success());
    let (w1, w2) = (std::fs::read_to_string(p1).unwrap(), std::fs::read_to_string(p2).unwrap());
    let m = |v: f64, c: f64| format!("{}", ((v - c) / 100.0 * 1e4).round() / 1e4);
    let start2 =
        format!("translation {} {} 0", m(a.routes[1].start[0], a.width / 2.0), m(a.routes[1].start[1], a.height / 2.0));
    assert!(w2.contains(&start2) && !w1.contains(&start2), "{start2}\n{w2}");
    let (bad, _) = export("9");
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--route") && err.contains("give a route from 1 to"), "{err}");
}
