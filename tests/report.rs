//! `--batch --out`: the report, the JSON and the figures; slices merged; reproducibility.

use std::path::Path;
use std::process::Command;

fn sfsl(args: &[&str], threads: &str) -> std::process::Output {
    let o = Command::new(env!("CARGO_BIN_EXE_sfsl"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RAYON_NUM_THREADS", threads)
        // Controller files are stamped with this time instead of the clock's.
        .env("SOURCE_DATE_EPOCH", "1765000000")
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The files of a directory, compared by name and a digest (so a failure names files,
/// not megabytes of bytes).
fn files(dir: &Path) -> Vec<(String, usize, u64)> {
    use std::hash::{Hash, Hasher};
    let digest = |b: &[u8]| {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        b.hash(&mut h);
        h.finish()
    };
    raw_files(dir).into_iter().map(|(n, b)| (n, b.len(), digest(&b))).collect()
}

/// The files of a directory and of its subdirectories (`controllers/`), by relative name.
fn raw_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().map(|e| e.unwrap()) {
        let name = e.file_name().to_string_lossy().into_owned();
        if e.file_type().unwrap().is_dir() {
            v.extend(raw_files(&e.path()).into_iter().map(|(n, b)| (format!("{name}/{n}"), b)));
        } else {
            v.push((name, std::fs::read(e.path()).unwrap()));
        }
    }
    v.sort();
    v
}

#[test]
fn thirty_runs_make_report_json_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    sfsl(&["--batch", "--runs", "30", "--out", out.to_str().unwrap()], "2");
    let names: Vec<String> = files(&out).into_iter().map(|(n, _, _)| n).collect();
    for f in [
        "results.json",
        "report.md",
        "learning-curves.svg",
        "distributions.svg",
        "rule23-sfsl.svg",
        "rule23-fsl.svg",
        "rule23-sfsl-p.svg",
        "paths-test-1.svg",
        "paths-test-2.svg",
    ] {
        assert!(names.contains(&f.to_string()), "{f} missing from {names:?}");
    }
    assert!(!names.iter().any(|n| n.contains(".tmp")), "a temporary file was left: {names:?}");
    for (n, bytes) in raw_files(&out) {
        if n.ends_with(".svg") {
            let text = String::from_utf8(bytes).unwrap();
            let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{n} is not XML: {e}"));
            assert_eq!(doc.root_element().tag_name().name(), "svg");
            assert!(doc.descendants().filter(|d| d.has_tag_name("text")).count() > 3, "{n} has no labels");
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // Every mean of Table 1 in report.md is the mean of results.json.
    let keys = ["ldi", "train_failures", "early_failures", "test_failures", "test_distance_cm", "test_reached"];
    for (name, label) in [("sfsl", "SFSL"), ("fsl", "FSL"), ("lse", "LSE"), ("sfsl-p", "SFSL-P")] {
        let row =
            md.lines().find(|l| l.starts_with(&format!("| {label} |"))).unwrap_or_else(|| panic!("no row {label}"));
        let cells: Vec<&str> = row.split('|').map(str::trim).filter(|c| !c.is_empty()).skip(1).collect();
        assert_eq!(cells.len(), keys.len(), "{row}");
        for (cell, key) in cells.iter().zip(keys) {
            let mean = &json["methods"][name]["mean"][key];
            if mean.is_null() {
                assert_eq!(*cell, "-", "{label} {key}");
            } else {
                let first = cell.split_whitespace().next().unwrap();
                assert_eq!(first, format!("{:.2}", mean.as_f64().unwrap()), "{label} {key}: {row}");
            }
        }
        assert_eq!(json["methods"][name]["runs"].as_array().unwrap().len(), 30);
    }
    // Per-episode series and the rule-23 trajectory are in results.json.
    let run0 = &json["methods"]["sfsl"]["runs"][0];
    let eps = run0["episodes"]["failures"].as_array().unwrap();
    assert_eq!(eps.len() as u64, run0["ldi"].as_u64().unwrap());
    let fr1: u64 = eps.iter().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(fr1, run0["train_failures"].as_u64().unwrap());
    assert!(json["methods"]["fsl"]["rule23"]["worths"][0].as_array().unwrap().iter().all(|w| w.as_f64() == Some(0.0)));
    assert!(json["methods"]["lse"]["rule23"].is_null());
    assert!(md.contains("## SFSL against FSL") && md.contains("Mann-Whitney"));
    assert!(md.contains("![") && md.contains("learning-curves.svg"));
    assert!(md.contains("[fsl]") && md.contains("temperature"), "the configuration is in the report");
}

#[test]
fn merged_slices_equal_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let whole = sfsl(&["--batch", "--runs", "6", "--seed", "4", "--out", &p("whole")], "2");
    sfsl(&["--batch", "--seed", "4", "--run-range", "0..2", "--out", &p("a")], "2");
    sfsl(&["--batch", "--seed", "4", "--run-range", "2..6", "--out", &p("b")], "1");
    let o = sfsl(&["merge", &p("b"), &p("a"), "--out", &p("merged")], "2");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Table 1: 6 runs"));
    // The table on stdout too, with the demonstrations' quality (init and lse tested
    // over each slice's runs and kept in its results.json).
    assert!(text.contains("as a controller on their own: init reaches"), "{text}");
    assert_eq!(text, String::from_utf8_lossy(&whole.stdout));
    assert_eq!(files(&dir.path().join("whole")), files(&dir.path().join("merged")));
    // A gap is refused.
    let o = Command::new(env!("CARGO_BIN_EXE_sfsl"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["merge", &p("b"), "--out", &p("bad")])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("do not follow"));
}

#[test]
fn same_command_same_bytes_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut outs = Vec::new();
    for (k, threads) in ["1", "2", "2"].iter().enumerate() {
        let d = dir.path().join(format!("r{k}"));
        let o =
            sfsl(&["--batch", "--runs", "4", "--methods", "sfsl,fsl,fql,init", "--out", d.to_str().unwrap()], threads);
        outs.push((o.stdout, files(&d)));
    }
    assert_eq!(outs[0], outs[1]);
    assert_eq!(outs[1], outs[2]);
}

/// `--routes`: per test route, its straight line, how many runs reached it, the path of
/// the robot's centre and the encoder distance with the turns' share, in aligned columns
/// whatever the arenas' names.
#[test]
fn routes_table_measures_each_route() {
    let o = sfsl(
        &["--batch", "--runs", "3", "--methods", "fsl", "--routes", "--test-arena", "arenas/paper-length/test-1.toml"],
        "2",
    );
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().skip_while(|l| !l.starts_with("Test routes")).skip(1).collect();
    let head = lines[0];
    assert!(head.starts_with("method") && head.contains("straight cm"), "{text}");
    let rows: Vec<Vec<&str>> =
        lines[1..].iter().filter(|l| l.starts_with("FSL")).map(|l| l.split_whitespace().collect()).collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert!(rows.iter().any(|r| r[5] != "0/3"), "FSL reaches a paper-length route in three runs: {text}");
    for (k, r) in rows.iter().enumerate() {
        // method arena route straight clear reached path encoder turns
        assert_eq!(r[1], "paper-test-1");
        assert_eq!(r[2], (k + 1).to_string());
        let num = |i: usize| r[i].parse::<f64>().unwrap();
        assert!((65.0..75.0).contains(&num(3)), "a paper-length route: {r:?}");
        // The shortest clear path to the goal's 5 cm circle: about the line, less 5 cm,
        // plus what the obstacles cost (arena check: 73.3 and 72.8 cm).
        assert!(num(4) > num(3) - 6.0 && num(4) < num(3) * 1.2, "{r:?}");
        assert!(r[5].ends_with("/3"), "{r:?}");
        if r[5] != "0/3" {
            // The path ends within the goal's 5 cm; the encoders count the path and the turns.
            assert!(num(6) >= num(3) - 5.0, "{r:?}");
            assert!(num(7) >= num(6) - 0.5 && num(8) > 0.0 && num(8) < num(7), "{r:?}");
        }
        // Columns line up with the header's.
        let line = lines[1 + k];
        assert_eq!(line.find("paper-test-1"), head.find("arena"), "{text}");
    }
}

/// `robot.encoder_reading` (issue 32): Table 1 and `--routes` name the reading; the
/// signed one (the centre's net travel) is shorter than absolute pulses on every reached
/// route, and never shorter than the straight line less the goal's 5 cm.
#[test]
fn the_encoder_reading_is_named_and_changes_only_the_distance() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("signed.toml");
    std::fs::write(&cfg, "[robot]\nencoder_reading = \"signed\"\n").unwrap();
    let args =
        ["--batch", "--runs", "3", "--methods", "fsl", "--routes", "--test-arena", "arenas/paper-length/test-1.toml"];
    let abs = String::from_utf8_lossy(&sfsl(&args, "2").stdout).into_owned();
    let mut with = args.to_vec();
    with.extend(["--config", cfg.to_str().unwrap()]);
    let signed = String::from_utf8_lossy(&sfsl(&with, "2").stdout).into_owned();
    assert!(abs.contains("| distance: encoder pulses counted in absolute value"), "{abs}");
    assert!(signed.contains("| distance: signed encoder counts, the mean of the wheels"), "{signed}");
    assert!(signed.contains("encoder cm from signed encoder counts"), "{signed}");
    let rows = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .skip_while(|l| !l.starts_with("Test routes"))
            .filter(|l| l.starts_with("FSL"))
            .map(|l| l.split_whitespace().map(str::to_string).collect())
            .collect()
    };
    let (a, s) = (rows(&abs), rows(&signed));
    assert_eq!(a.len(), 2);
    let mut compared = 0;
    for (ra, rs) in a.iter().zip(&s) {
        // The same runs: the reading changes no trajectory, so the same routes reached.
        assert_eq!((&ra[..7]), (&rs[..7]), "{abs}\n{signed}");
        if ra[5] != "0/3" {
            let (ea, es, straight) =
                (ra[7].parse::<f64>().unwrap(), rs[7].parse::<f64>().unwrap(), ra[3].parse::<f64>().unwrap());
            assert!(es < ea && es >= straight - 5.0, "{ra:?} {rs:?}");
            compared += 1;
        }
    }
    assert!(compared > 0, "{abs}");
}

/// A reading that is neither is refused with the file, line and column, status 2.
#[test]
fn a_bad_encoder_reading_is_refused_by_place() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "[robot]\nencoder_reading = \"bogus\"\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sfsl"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["--batch", "--runs", "1", "--config", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bad.toml:2:19") && err.contains("expected `absolute` or `signed`"), "{err}");
    assert!(o.stdout.is_empty());
}
