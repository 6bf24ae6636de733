//! The binary end to end: `--batch`, `demo`, `bench`, and bad input of every kind
//! getting exit status 2 and a message that names the file (and line, column).

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;
use common::{bin, run};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn batch_prints_table_and_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("r.json");
    let o = run(&["--batch", "--runs", "2", "--seed", "3", "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for row in ["SFSL ", "FSL ", "LSE ", "SFSL-P ", "paper SFSL", "paper FSL", "SFSL vs FSL (p: Welch / Mann-Whitney)"]
    {
        assert!(out.contains(row), "missing {row} in\n{out}");
    }
    assert!(stderr(&o).contains("runs of 4 methods in"));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["seed"], 3);
    assert_eq!(v["runs"], 2);
    let sfsl = &v["methods"]["sfsl"];
    assert_eq!(sfsl["runs"].as_array().unwrap().len(), 2);
    assert_eq!(sfsl["runs"][0]["seed"], 3);
    assert_eq!(sfsl["runs"][1]["seed"], 4);
    // Each run is the library's run of its seed (the binary adds nothing of its own).
    let inputs = common::shipped_inputs();
    let exp = inputs.experiment(inputs.cfg.clone(), None);
    for (k, seed) in [3u64, 4].into_iter().enumerate() {
        let r = sfsl::experiment::run_one(&exp, sfsl::agent::Method::SFSL, seed, sfsl::experiment::Detail::SUMMARY)
            .unwrap();
        assert_eq!(sfsl["runs"][k]["ldi"].as_u64(), r.summary.ldi.map(u64::from), "seed {seed}");
        assert_eq!(sfsl["runs"][k]["train_failures"].as_u64(), r.summary.train_failures.map(u64::from));
    }
    assert_eq!(sfsl["runs"][0]["test_routes"], 4);
    let lse = &v["methods"]["lse"];
    assert!(lse["runs"][0]["ldi"].is_null());
    assert!(lse["mean"]["train_failures"].is_null());
    assert!(lse["mean"]["test_failures"].is_number());
    // The mean is the mean of the runs.
    let runs = v["methods"]["fsl"]["runs"].as_array().unwrap();
    let m = runs.iter().map(|r| r["ldi"].as_f64().unwrap()).sum::<f64>() / 2.0;
    assert_eq!(v["methods"]["fsl"]["mean"]["ldi"].as_f64().unwrap(), m);
}

/// The same seed gives the same results on any number of threads: 1, 2, 3 and 7 threads
/// over 11 runs of three methods (33 runs, a count none of 2, 3 and 7 divides, so the
/// runs fall into uneven pieces differently on each).
#[test]
fn batch_is_the_same_on_any_number_of_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for threads in ["1", "2", "3", "7"] {
        let json = dir.path().join(format!("r{threads}.json"));
        let o = bin()
            .env("RAYON_NUM_THREADS", threads)
            .args(["--batch", "--runs", "11", "--methods", "fsl,sfsl,sfsl-p", "--json", json.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains(&format!("on {threads} threads")), "{}", stderr(&o));
        outs.push((stdout(&o), std::fs::read(&json).unwrap()));
    }
    for (k, o) in outs.iter().enumerate().skip(1) {
        assert!(o == &outs[0], "run {k} differs from one thread's");
    }
}

#[test]
fn demo_writes_the_requested_avoid_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    let o = run(&["demo", "--samples", "50", "--seed", "2", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = sfsl::demo::read(&out).unwrap();
    let avoid = rows.iter().filter(|r| r.mode == sfsl::control::behaviour::Behaviour::Avoid).count();
    assert_eq!(avoid, 50);
    assert!(rows.len() > 50);
}

#[test]
fn bench_json_has_both_rates() {
    let o = run(&["bench", "--json", "--steps", "2000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(v["sim_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(v["learn_steps_per_s"].as_f64().unwrap() > 0.0);
}

/// Runs the batch on a bad arena and returns stderr, after checking status 2.
fn bad_arena(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bad.toml", text);
    let o = run(&["--batch", "--runs", "1", "--arena", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("bad.toml"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    e
}

#[test]
fn bad_arenas_get_located_messages() {
    let e = bad_arena("size_cm = [120.0, 80.0\n");
    assert!(e.contains("bad.toml:1:"), "{e}");
    let e = bad_arena("size_cm = [120.0, 80.0]\nwalls = true\n");
    assert!(e.contains("bad.toml:2:1") && e.contains("unknown field"), "{e}");
    let e = bad_arena("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [200.0, 10.0]\nsize_cm = [5.0, 5.0]\n");
    assert!(e.contains("bad.toml:3:") && e.contains("not wholly inside"), "{e}");
    let e = bad_arena("size_cm = [2000.0, 80.0]\n");
    assert!(e.contains("limit"), "{e}");
    let e = bad_arena(&"#".repeat(2 << 20));
    assert!(e.contains("larger than the limit"), "{e}");
}

#[test]
fn bad_demos_and_configs_and_flags() {
    let dir = tempfile::tempdir().unwrap();
    let d = write(
        dir.path(),
        "d.csv",
        "t,x_cm,y_cm,heading_deg,s_left,s_front,s_right,theta_deg,action_deg,mode\n0,1,1,0,0,0,0,0,90,avoid\n",
    );
    let o = run(&["--batch", "--runs", "1", "--demos", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("d.csv:2: action_deg = 90"), "{}", stderr(&o));

    let c = write(dir.path(), "c.toml", "[fsl]\ngamma = 0.9\nepsilon = 0.5\n");
    let o = run(&["--batch", "--runs", "1", "--config", c.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("c.toml:3:1") && stderr(&o).contains("unknown field"), "{}", stderr(&o));

    let c = write(dir.path(), "c2.toml", "[fsl]\ntemperature = -1.0\n");
    let o = run(&["--batch", "--runs", "1", "--config", c.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("fsl.temperature"), "{}", stderr(&o));

    for args in [
        vec!["--batch", "--runs", "0"],
        vec!["--batch", "--methods", "sfsl,dqn"],
        vec!["--batch", "--seed", "-1"],
        vec!["--batch", "--arena", "no/such/file.toml"],
        vec!["--batch", "--demos", "."],
        vec!["--batch", "--runs", "10000000"],
        vec!["--batch", "--run-range", "5..2"],
        vec!["--batch", "--run-range", "x..2"],
        vec!["--batch", "--config", "/no/such.toml"],
        vec!["sweep", "--param", "lambda=1,2"],
        vec!["sweep", "--param", "temperature=0,1"],
        vec!["demo", "--samples", "0", "--out", "/tmp/x.csv"],
        vec!["train", "--method", "lse"],
        vec!["merge", "/no/such/dir", "--out", "/tmp/m"],
        vec!["--batch", "--save-controllers", "all"],
        vec!["--batch", "--out", "/tmp/sfsl-never", "--save-controllers", "some"],
        vec!["test", "--controller", "/no/such.toml"],
        vec!["test", "--controller", "/no/such.toml", "--runs", "0"],
        vec!["diff", "/no/such.toml"],
        vec!["export", "--arena", "arenas/test-1.toml", "--format", "c", "--out", "/tmp/sfsl-never.c"],
        vec!["export", "--controller", "/no/such.toml", "--format", "wbt", "--out", "/tmp/sfsl-never.wbt"],
        vec!["export", "--arena", "arenas/test-1.toml", "--format", "pdf", "--out", "/tmp/sfsl-never"],
        vec!["export", "--format", "c", "--out", "/tmp/sfsl-never.c"],
        vec!["train", "--controller", "/no/such.toml"],
        vec!["train", "--controller", "/no/such.toml", "--method", "fsl"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}");
    }
    let o = run(&["--batch", "--arena", "no/such/file.toml"]);
    assert!(stderr(&o).contains("no/such/file.toml: no such file"), "{}", stderr(&o));
    let o = run(&["--batch", "--demos", "."]);
    assert!(stderr(&o).contains("directory"), "{}", stderr(&o));
    let o = run(&["--batch", "--runs", "10000000"]);
    assert!(stderr(&o).contains("10000000") && stderr(&o).contains("--runs"), "{}", stderr(&o));
    let o = run(&["sweep", "--param", "lambda=1,2"]);
    assert!(stderr(&o).contains("unknown parameter `lambda`"), "{}", stderr(&o));
    let o = run(&["export", "--arena", "arenas/test-1.toml", "--format", "c", "--out", "/tmp/sfsl-never.c"]);
    assert!(stderr(&o).contains("give --controller FILE"), "{}", stderr(&o));
    assert!(!Path::new("/tmp/sfsl-never.c").exists() && !Path::new("/tmp/sfsl-never.wbt").exists());
}

#[test]
fn unwritable_outputs_are_errors_not_panics() {
    for args in [
        vec!["--batch", "--runs", "1", "--methods", "fsl", "--out", "/proc/sfsl/out"],
        vec!["--batch", "--runs", "1", "--methods", "fsl", "--json", "/proc/sfsl.json"],
        vec!["demo", "--samples", "5", "--out", "/proc/sfsl/demo.csv"],
    ] {
        let o = run(&args);
        assert!(matches!(o.status.code(), Some(1) | Some(2)), "{args:?}: {:?}", o.status);
        assert!(stderr(&o).contains("/proc/sfsl"), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    for args in [
        vec!["--batch", "--runs", "1", "--methods", "fsl", "--out", "/proc/sfsl/out"],
        vec!["demo", "--samples", "5", "--out", "/proc/sfsl/demo.csv"],
    ] {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(1), "an unwritable output is not bad input: {args:?}");
        assert!(stderr(&o).contains("cannot create"), "{}", stderr(&o));
    }
}

#[test]
fn the_workbench_without_a_terminal_says_so_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rec.csv");
    let o = run(&["teleop", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("needs a terminal"), "{}", stderr(&o));
    assert!(!out.exists(), "no recording is created when the screen cannot open");
    // Bad input is still reported first, with status 2.
    let o = run(&["train", "--demos", "no/such.csv"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("no/such.csv"));
}

/// `--out` into a directory that holds an earlier output says it replaces it (issue 22);
/// a fresh directory says nothing of the kind.
#[test]
fn out_into_an_earlier_output_says_it_replaces_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let args = ["--batch", "--runs", "1", "--methods", "fsl", "--out", out.to_str().unwrap()];
    let first = common::run(&args);
    assert!(first.status.success());
    assert!(!common::stderr(&first).contains("earlier sfsl output"), "{}", common::stderr(&first));
    let second = common::run(&args);
    assert!(second.status.success());
    assert!(common::stderr(&second).contains("holds an earlier sfsl output: its files are replaced"));
}
