//! A sweep cut into slices (`--cell-range`) and joined by `sfsl merge` is, byte for byte,
//! the sweep that was never cut; a missing or repeated slice is refused.

use std::path::Path;

mod common;
use common::{files, run};

fn sweep(out: &Path, range: Option<&str>) {
    let mut a = vec![
        "sweep",
        "--param",
        "temperature=0.0001,0.001",
        "--param",
        "alpha0=0.2,0.8",
        "--methods",
        "sfsl,fsl",
        "--runs",
        "2",
    ];
    if let Some(r) = range {
        a.extend(["--cell-range", r]);
    }
    a.extend(["--out", out.to_str().unwrap()]);
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn sliced_and_merged_is_the_whole_sweep() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    sweep(&d("whole"), None);
    sweep(&d("a"), Some("0..1"));
    sweep(&d("b"), Some("1..3"));
    sweep(&d("c"), Some("3..4"));
    // Given in any order.
    let o = run(&[
        "merge",
        d("c").to_str().unwrap(),
        d("a").to_str().unwrap(),
        d("b").to_str().unwrap(),
        "--out",
        d("m").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files(&d("m")) == files(&d("whole")), "the merged sweep differs from the whole one");
    assert!(files(&d("whole")).iter().any(|(n, _)| n == "heat-ldi.svg"));
    // A gap, and an overlap.
    for (dirs, what) in [(vec!["a", "c"], "missing or overlaps"), (vec!["a", "b", "b", "c"], "missing or overlaps")] {
        let mut args = vec!["merge".to_string()];
        args.extend(dirs.iter().map(|x| d(x).display().to_string()));
        args.extend(["--out".to_string(), d("bad").display().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(what), "{err}");
    }
    let o = run(&["sweep", "--param", "alpha0=0.2,0.8", "--cell-range", "1..5", "--runs", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--cell-range: 1..5 is not within the grid's 2 cells"));
}

/// A Sobol design over a calibration space, run whole and in two slices: the merge is
/// the whole design's directory, the points that cannot start an episode are rows of `-`
/// (counted, and indexed like the others, so slices are the design's), and the cell
/// nearest the space's target is `best.toml`, a configuration `sfsl calibrate --config`
/// starts from.
#[test]
fn a_design_over_a_space_slices_merges_and_names_its_best_cell() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n).display().to_string();
    // A space of two keys whose start-to-goal distance reaches past what the arena holds
    // (the draw of a start and goal gives up after 1000 tries): some points cannot start.
    let space = t.path().join("space.toml");
    std::fs::write(
        &space,
        "[[param]]\nkey = \"fsl.temperature\"\nmin = 1e-5\nmax = 0.1\nscale = \"log\"\n\
         [[param]]\nkey = \"protocol.min_start_goal_cm\"\nmin = 10.0\nmax = 200.0\nscale = \"linear\"\n",
    )
    .unwrap();
    let space = space.display().to_string();
    let design = |out: &str, range: Option<&str>| {
        let mut a = vec!["sweep", "--space", &space, "--design", "8", "--methods", "fsl", "--runs", "2"];
        if let Some(r) = range {
            a.extend(["--cell-range", r]);
        }
        a.extend(["--out", out]);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (stdout, stderr) = design(&d("whole"), None);
    // The points that ask for more start-to-goal room than the arena has are rows of -.
    let rows: Vec<&str> =
        stdout.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| fsl.temperature")).collect();
    assert_eq!(rows.len(), 8, "{stdout}");
    let dashes: Vec<&&str> = rows.iter().filter(|r| r.ends_with("| - | - | - | - |")).collect();
    assert!(!dashes.is_empty() && dashes.len() < 8, "{stdout}");
    for r in &dashes {
        let distance: f64 = r.split('|').nth(2).unwrap().trim().parse().unwrap();
        assert!(distance > 100.0, "only a distance few start and goal pairs reach stops a point: {r}");
    }
    assert!(stderr.contains(&format!("{} of the 8 design points here not run", dashes.len())), "{stderr}");
    assert!(stdout.contains("nearest the space's target: cell "), "{stdout}");
    design(&d("a"), Some("0..3"));
    design(&d("b"), Some("3..8"));
    let o = run(&["merge", &d("b"), &d("a"), "--out", &d("m")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files(&t.path().join("m")) == files(&t.path().join("whole")), "the merged design differs");
    // best.toml holds the nearest cell's values and is a configuration calibrate starts from.
    let best = std::fs::read_to_string(t.path().join("whole/best.toml")).unwrap();
    let line = stdout.lines().find(|l| l.starts_with("nearest")).unwrap();
    let first_value = line.split("fsl.temperature=").nth(1).unwrap().split(' ').next().unwrap();
    let table: toml::Table = best.parse().unwrap();
    let temperature = table["fsl"]["temperature"].as_float().unwrap();
    assert_eq!(temperature, first_value.parse::<f64>().unwrap(), "{best}");
    let best = format!("{}/best.toml", d("whole"));
    let mut a = vec!["calibrate", "--space", "configs/calibration-space.toml", "--config", &best];
    let cal = d("cal");
    a.extend(common::TINY_CALIBRATION);
    a.extend(["--out", &cal]);
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(t.path().join("cal/report.md")).unwrap();
    let row = report.lines().find(|l| l.starts_with("| `fsl.temperature` |")).unwrap();
    let start: f64 = row.split('|').nth(5).unwrap().trim().parse().unwrap();
    assert_eq!(start, temperature, "calibrate did not start from best.toml: {row}");
    let o = run(&["sweep", "--space", "configs/calibration-space.toml", "--design", "8", "--cell-range", "3..9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--cell-range: 3..9 is not within the design's 8 cells"));
}

/// What a sweep refuses before it runs anything (status 2, the flag named): a key swept
/// twice (by its short name and its key, or by one name twice), `demos=N` beyond the
/// file's pairs, and a grid past the documented limit, counted without being built.
#[test]
fn a_sweep_refuses_what_would_mislabel_or_exhaust() {
    let many = |f: &dyn Fn(usize) -> String| (0..81).map(f).collect::<Vec<_>>().join(",");
    let t = format!("temperature={}", many(&|i| format!("{}", 1e-5 * (i + 1) as f64)));
    let a = format!("alpha0={}", many(&|i| format!("{}", 0.01 * (i + 1) as f64)));
    let g = format!("gamma={}", many(&|i| format!("{}", 0.5 + 0.005 * i as f64)));
    let tau = format!("tau={}", many(&|i| format!("{}", i + 1)));
    let b = format!("b={}", many(&|i| format!("{}", 0.01 * (i + 1) as f64)));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--param", "temperature=0.0001,1000", "--param", "fsl.temperature=0.0001,1000"],
            "temperature and fsl.temperature both set fsl.temperature",
        ),
        (vec!["--param", "temperature=0.1", "--param", "temperature=0.2"], "temperature is given twice"),
        (
            vec!["--param", "demos=5000", "--demos", "demos/training.csv"],
            "demos=5000: demos/training.csv has 1200 pairs",
        ),
        (vec!["--param", "demos=99999999"], "demos=99999999: more pairs than the 500000 rows"),
        (
            vec!["--param", &t, "--param", &a, "--param", &g, "--param", &tau, "--param", &b],
            "the grid has 3486784401 cells, more than the 1000000 a sweep may have",
        ),
    ];
    for (args, what) in cases {
        let mut all = vec!["sweep", "--runs", "1", "--methods", "sfsl,fsl"];
        all.extend(args);
        let o = run(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
        assert!(err.contains("--param: ") && err.contains(what), "{all:?}: {err}");
        assert!(o.stdout.is_empty(), "nothing runs: {}", String::from_utf8_lossy(&o.stdout));
    }
}

/// A sweep over demonstration sources writes the source matrix: a column per source, each
/// method against FSL and `sfsl-return` against its control `fsl-pass`, every figure the
/// change of the two means in `sweep.json` and every mark its paired test's verdict; and
/// the quality rows tell a good teacher (the scripted supervisor) from a poor one (the
/// person who drives straight on).
#[test]
fn a_source_sweep_writes_the_matrix_against_fsl_and_against_the_control() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("s");
    let o = run(&[
        "sweep",
        "--param",
        "source=script,straight",
        "--methods",
        "fsl,sfsl-return,fsl-pass,init",
        "--runs",
        "6",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let row = |label: &str| -> Vec<String> {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {label} |")))
            .unwrap_or_else(|| panic!("no row {label}:\n{md}"));
        line.split('|').skip(2).map(|c| c.trim().to_string()).filter(|c| !c.is_empty()).collect()
    };
    assert!(md.contains("| method | script | straight |"), "{md}");
    let cells = json["cells"].as_array().unwrap();
    let mean = |cell: &serde_json::Value, m: &str, k: usize| -> f64 {
        let means = cell["means"].as_array().unwrap();
        means.iter().find(|x| x[0] == m).unwrap()[1][k].as_f64().unwrap()
    };
    // LDI and Failure Rate 1 are the first two metrics of a cell's means.
    let expect = |cell: &serde_json::Value, m: &str, base: &str, tests: &serde_json::Value| -> String {
        let one = |k: usize, key: &str| {
            let (a, b) = (mean(cell, m, k), mean(cell, base, k));
            let mark = match &tests[key] {
                p if p["p_greater"].as_f64().unwrap() < 0.05 => "-",
                p if p["p_less"].as_f64().unwrap() < 0.05 => "+",
                _ => "",
            };
            format!("{:+.0}%{mark}", 100.0 * (a - b) / b)
        };
        format!("{} / {}", one(0, "ldi"), one(1, "fr1"))
    };
    for (label, m, base) in
        [("sfsl-return", "sfsl-return", "fsl"), ("sfsl-return against fsl-pass", "sfsl-return", "fsl-pass")]
    {
        let got = row(label);
        assert_eq!(got.len(), 2, "{md}");
        for (c, g) in cells.iter().zip(&got) {
            let tests = if base == "fsl" {
                &c["vs_fsl"].as_array().unwrap().iter().find(|x| x[0] == m).unwrap()[1]
            } else {
                &c["vs_control"].as_array().unwrap().iter().find(|x| x[0] == m && x[1] == base).unwrap()[2]
            };
            assert_eq!(g, &expect(c, m, base, tests), "{label}:\n{md}");
        }
    }
    // fsl-pass learns without demonstrations: the same figure whatever the source.
    let control = row("fsl-pass");
    assert_eq!(control[0], control[1], "{md}");
    // Routes reached by the demonstrations as a controller: the script's, not the
    // straight-on driver's.
    let quality = row("init as a controller (routes / FR2)");
    let routes = |c: &str| c.split(" / ").next().unwrap().parse::<f64>().unwrap();
    assert!(routes(&quality[0]) > 2.0 && routes(&quality[1]) < 1.0, "{md}");
}
