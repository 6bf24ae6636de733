//! The experiment honest to its world: the arena check, a supervisor per run, and what
//! the table and `results.json` say of the demonstrations.

use std::path::Path;
use std::sync::Arc;

use sfsl::agent::Method;
use sfsl::config::Config;
use sfsl::experiment::{Demos, Experiment, PER_RUN_PAIRS, run_one, run_seed};
use sfsl::sim::Arena;

mod common;
use common::{root, run};

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn arena(p: &str) -> Arc<Arena> {
    Arc::new(Arena::load(&root(p), 3.5).unwrap())
}

#[test]
fn the_shipped_arenas_pass_the_check_and_the_narrow_ones_are_flagged() {
    let o = run(&["arena", "check", "arenas/training.toml", "arenas/test-1.toml", "arenas/test-2.toml"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", text(&o.stdout), text(&o.stderr));
    let out = text(&o.stdout);
    assert_eq!(out.matches("\n  ok\n").count(), 3, "{out}");
    assert!(out.contains("narrowest open passage: 15.0 cm between box 2 and the top wall"), "{out}");
    let o = run(&[
        "arena",
        "check",
        "arenas/narrow/training.toml",
        "arenas/narrow/test-1.toml",
        "arenas/narrow/test-2.toml",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert_eq!(out.matches("NARROW").count(), 3, "{out}");
    // The corridors the re-implementation found: 12 cm above one box, below another;
    // the 8 cm gaps at the long walls' ends of test-2.
    assert!(out.contains("12.0 cm between box 2 and the top wall"), "{out}");
    assert!(out.contains("12.0 cm between box 4 and the bottom wall"), "{out}");
    assert_eq!(out.matches("    8.0 cm between").count(), 2, "{out}");
    assert!(text(&o.stderr).contains("narrow passages in arenas/narrow/training.toml"));
    // A bad file is bad input (exit 2), named with its line, before any report.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [1.0]\n").unwrap();
    let o = run(&["arena", "check", "arenas/training.toml", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(text(&o.stderr).contains("bad.toml:3"), "{}", text(&o.stderr));
}

#[test]
fn the_batch_warns_of_a_narrow_arena_and_not_of_the_shipped_ones() {
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl"]);
    assert!(o.status.success());
    assert!(!text(&o.stderr).contains("warning"), "{}", text(&o.stderr));
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--arena", "arenas/narrow/training.toml"]);
    assert!(o.status.success());
    let e = text(&o.stderr);
    assert!(e.contains("warning: arenas/narrow/training.toml has 2 passage(s) between 7 and 15 cm"), "{e}");
    // A file that declares its narrow passages is not warned of.
    let dir = tempfile::tempdir().unwrap();
    let meant = dir.path().join("meant.toml");
    let body = std::fs::read_to_string(root("arenas/narrow/training.toml")).unwrap();
    std::fs::write(&meant, format!("deliberate_narrow_passages = true\n{body}")).unwrap();
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--arena", meant.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(!text(&o.stderr).contains("warning"), "{}", text(&o.stderr));
}

/// The rows the scripted supervisor records with `seed` in the training arena.
fn drive(seed: u64, pairs: usize) -> Vec<sfsl::demo::DemoRow> {
    let mut rows = Vec::new();
    sfsl::demo::drive(arena("arenas/training.toml"), &Config::default(), pairs, seed, |r| {
        rows.push(*r);
        Ok(())
    })
    .unwrap();
    rows
}

#[test]
fn a_run_learns_from_the_supervisor_with_its_own_seed() {
    let cfg = Config::default();
    let (train, tests) = (arena("arenas/training.toml"), vec![arena("arenas/test-1.toml")]);
    let per_run = Experiment::per_run(cfg.clone(), train.clone(), tests.clone(), PER_RUN_PAIRS);
    for i in 0..3 {
        let seed = run_seed(5, i);
        let rows = drive(seed, PER_RUN_PAIRS);
        let one_file = Experiment::new(cfg.clone(), train.clone(), tests.clone(), Path::new("d.csv"), &rows);
        for m in [Method::SFSL, Method::LSE] {
            let a = run_one(&per_run, m, seed, sfsl::experiment::Detail::SUMMARY).unwrap();
            let b = run_one(&one_file, m, seed, sfsl::experiment::Detail::SUMMARY).unwrap();
            assert_eq!(a.summary, b.summary, "{m} run {i}");
        }
    }
    // Runs differ in their demonstrations.
    let s1 = per_run.supervision(Method::SFSL, run_seed(5, 0)).unwrap();
    let s2 = per_run.supervision(Method::SFSL, run_seed(5, 1)).unwrap();
    assert_eq!((s1.pairs.len(), s2.pairs.len()), (PER_RUN_PAIRS, PER_RUN_PAIRS));
    assert_ne!(s1.pairs, s2.pairs);
    // FSL records nothing.
    assert!(per_run.supervision(Method::FSL, 1).unwrap().pairs.is_empty());
}

#[test]
fn demos_n_per_run_is_the_first_n_pairs_of_each_runs_demonstrations() {
    let cfg = Config::default();
    let exp = |pairs| Experiment::per_run(cfg.clone(), arena("arenas/training.toml"), vec![], pairs);
    let (short, long) = (exp(100), exp(PER_RUN_PAIRS));
    for seed in [1, 9] {
        let a = short.supervision(Method::SFSL, seed).unwrap();
        let b = long.supervision(Method::SFSL, seed).unwrap();
        assert_eq!(a.pairs.len(), 100);
        assert_eq!(a.pairs[..], b.pairs[..100]);
    }
    assert!(matches!(short.demos, Demos::PerRun { pairs: 100 }));
}

#[test]
fn the_shipped_recording_is_the_supervisor_of_seed_1() {
    // `sfsl demo --seed 1 --samples 1200` made demos/training.csv; per run, run 0 of a
    // batch from seed 1 records the same drive (to the file's 3 decimals).
    let file = sfsl::demo::read(&root("demos/training.csv")).unwrap();
    let drawn = drive(1, PER_RUN_PAIRS);
    assert_eq!(file.len(), drawn.len());
    for (f, d) in file.iter().zip(&drawn) {
        assert_eq!(f.mode, d.mode);
        assert!((f.theta_deg - d.theta_deg).abs() < 1e-3 && (f.action_deg - d.action_deg).abs() < 1e-3);
    }
}

#[test]
fn the_table_and_results_json_say_where_the_demonstrations_came_from() {
    let dir = tempfile::tempdir().unwrap();
    for (args, header, mode) in [
        (vec![], "demonstrations: per run (1200 pairs from the scripted supervisor)", "per-run"),
        (vec!["--demos", "demos/training.csv"], "demonstrations: demos/training.csv (1200 pairs, every run)", "file"),
    ] {
        let out = dir.path().join(mode);
        let mut a = vec!["--batch", "--runs", "2", "--methods", "sfsl,fsl", "--out", out.to_str().unwrap()];
        a.extend(args);
        let o = run(&a);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(text(&o.stdout).lines().next().unwrap().ends_with(header), "{}", text(&o.stdout));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
        assert_eq!(v["demos"]["mode"], mode);
        assert_eq!(v["demos"]["pairs"], 1200);
        assert_eq!(v["demos"]["hash"].is_null(), mode == "per-run");
        let md = std::fs::read_to_string(out.join("report.md")).unwrap();
        let line = md.lines().find(|l| l.starts_with("- demonstrations:")).unwrap();
        assert!(line.contains(if mode == "file" { "one file for every run" } else { "each run its own" }), "{line}");
    }
    // Without a supervised method no demonstrations are recorded or named.
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl"]);
    assert!(!text(&o.stdout).contains("demonstrations"), "{}", text(&o.stdout));
}

#[test]
fn every_missed_route_has_a_cause_in_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = run(&["--batch", "--runs", "6", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Why test routes were missed"), "{md}");
    let mut missed_somewhere = 0;
    for (name, m) in v["methods"].as_object().unwrap() {
        let (mut missed, mut causes) = (0, 0);
        for r in m["runs"].as_array().unwrap() {
            let s = r;
            missed += s["test_routes"].as_u64().unwrap() - s["test_reached"].as_u64().unwrap();
            causes +=
                ["loop", "oscillation", "out_of_steps"].iter().map(|k| s["missed"][k].as_u64().unwrap()).sum::<u64>();
        }
        assert_eq!(missed, causes, "{name}");
        missed_somewhere += missed;
        // Run 0's routes carry their cause, and only the missed ones.
        let paths = m["test_paths"].as_array().unwrap_or_else(|| panic!("{name}: run 0 keeps its test paths"));
        assert_eq!(paths.len(), 4, "{name}");
        for t in paths {
            assert_eq!(t["missed"].is_null(), t["reached"].as_bool().unwrap(), "{t}");
        }
        let label = sfsl::agent::Method::all().find(|x| x.name() == name).unwrap().label();
        let row = md.lines().find(|l| l.starts_with(&format!("| {label} | "))).unwrap_or_default();
        assert!(md.contains(&format!("| {label} | {} | {missed} |", 6 * 4)), "{row}");
    }
    assert!(missed_somewhere > 0, "the default batch misses some routes; the test should see one");
    assert!(text(&o.stdout).contains("Missed test routes, by cause:"));
}
