//! `sfsl calibrate` through the binary: killed with SIGKILL and resumed it writes what an
//! uninterrupted calibration writes, byte for byte, on 1 and 2 threads; a bad space file
//! is status 2 with the file, line and column; `sfsl profile` writes its files and refuses
//! bad flags; a route no episode can cover is named by `arena check` and the batch.

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

mod common;
use common::{bin, files, run};

const ARGS: [&str; 12] = [
    "calibrate",
    "--space",
    "configs/calibration-space.toml",
    "--budget",
    "24",
    "--runs",
    "3",
    "--noise-blocks",
    "2",
    "--finalists",
    "2",
    "--final-factor",
];

fn args(out: &Path) -> Vec<String> {
    let mut a: Vec<String> = ARGS.iter().map(|s| s.to_string()).collect();
    a.extend(["2".to_string(), "--out".to_string(), out.display().to_string()]);
    a
}

/// The evaluations saved in `dir`: the journal's whole lines after its header while a
/// calibration runs, calibration.json's once it has ended.
fn evaluations(dir: &Path) -> usize {
    if let Ok(t) = std::fs::read_to_string(dir.join("calibration.jsonl")) {
        return t.matches('\n').count().saturating_sub(1);
    }
    std::fs::read_to_string(dir.join("calibration.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["evaluations"].as_array().map(|a| a.len()))
        .unwrap_or(0)
}

#[test]
fn killed_and_resumed_it_ends_where_an_uninterrupted_calibration_ends() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cal");
    let a = args(&out);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = files(&out);
    let names: Vec<&str> = whole.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["calibration.json", "convergence.svg", "manifest.json", "paper-fsl.toml", "report.md", "trace.csv"]
    );
    // The calibrated configuration is a configuration.
    sfsl::config::Config::load(&out.join("paper-fsl.toml")).unwrap();
    for threads in ["1", "2"] {
        std::fs::remove_dir_all(&out).unwrap();
        // Paused after 8 of the 33 evaluations: a state that stops where it is told, not
        // where a kill happened to land.
        let mut paused: Vec<&str> = a.clone();
        paused.extend(["--stop-after", "8"]);
        let o = bin().args(&paused).env("RAYON_NUM_THREADS", threads).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("paused after 8 new evaluations"));
        assert_eq!(evaluations(&out), 8);
        assert!(!out.join("paper-fsl.toml").exists(), "a paused calibration writes only its state");
        // Run again without --resume, it is not replaced.
        let o = bin().args(&a).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("holds an unfinished calibration: --resume goes on from it")
        );
        assert_eq!(evaluations(&out), 8);
        // Resumed, then killed with SIGKILL at whatever point it reached: the journal's
        // whole lines are a whole state (a line the kill cut short is dropped), and
        // resuming from it ends where the uninterrupted calibration ends, wherever the
        // kill fell.
        let mut resumed: Vec<&str> = a.clone();
        resumed.push("--resume");
        let mut child = bin()
            .args(&resumed)
            .env("RAYON_NUM_THREADS", threads)
            .stderr(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        let t = Instant::now();
        while evaluations(&out) < 9 && t.elapsed() < Duration::from_secs(120) {
            std::thread::sleep(Duration::from_millis(5));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        let saved = evaluations(&out);
        assert!(saved >= 9, "the resumed calibration saved no new evaluation in 120 s");
        let o = bin().args(&resumed).env("RAYON_NUM_THREADS", threads).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(files(&out) == whole, "{threads} threads: resumed after {saved} evaluations, the files differ");
    }
}

#[test]
fn bad_spaces_and_seeds_are_status_2_with_the_place_named() {
    let tmp = tempfile::tempdir().unwrap();
    let space = tmp.path().join("space.toml");
    std::fs::write(&space, "[[param]]\nkey = \"fsl.gamma\"\nmin = 0.9\nmax = 0.5\nscale = \"linear\"\n").unwrap();
    let out = tmp.path().join("o");
    let s = space.to_str().unwrap();
    let o = run(&["calibrate", "--space", s, "--budget", "3", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("{s}:3:7:")) && err.contains("empty"), "{err}");
    std::fs::write(&space, "[[param]]\nkey = \"fsl.gamma\"\nmin = 0.5\nmax = 0.9\nscale = \"linear\"\nstep = 2\n")
        .unwrap();
    let o = run(&["calibrate", "--space", s, "--budget", "3", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("{s}:6:1:")) && err.contains("unknown field"), "{err}");
    // Seeds that would reach the reports' 1001.
    let o = run(&[
        "calibrate",
        "--space",
        "configs/calibration-space.toml",
        "--budget",
        "3",
        "--seed",
        "950",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("1001"), "{err}");
    // --resume without a saved calibration.
    let o = run(&[
        "calibrate",
        "--space",
        "configs/calibration-space.toml",
        "--budget",
        "3",
        "--resume",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("calibration.json") && !err.contains("panicked"), "{err}");
}

/// A space with its own `[target]` is reported against that target, never as the
/// paper's: the printed line, paper-fsl.toml's header and report.md; the shipped space
/// (the paper's row) is called the paper's.
#[test]
fn a_custom_target_is_named_as_the_spaces_not_the_papers() {
    let tmp = tempfile::tempdir().unwrap();
    let shipped = std::fs::read_to_string(common::root("configs/calibration-space.toml")).unwrap();
    let custom = shipped.replace("ldi = 37.6\n", "ldi = 55.5\n");
    assert_ne!(custom, shipped);
    let space = tmp.path().join("space.toml");
    std::fs::write(&space, &custom).unwrap();
    let calibrate = |space: &str, out: &Path| {
        let mut a = vec!["calibrate", "--space", space];
        a.extend(common::TINY_CALIBRATION);
        a.extend(["--out", out.to_str().unwrap()]);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let line = String::from_utf8_lossy(&o.stdout).into_owned();
        let header = std::fs::read_to_string(out.join("paper-fsl.toml")).unwrap();
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        (line, header, report)
    };
    let (line, header, report) = calibrate(space.to_str().unwrap(), &tmp.path().join("custom"));
    assert!(line.contains("(the space's target: 55.5, 87.3, 2, 124.0;") && !line.contains("the paper"), "{line}");
    assert!(
        header.starts_with("# The configuration that brings FSL's row nearest the space's target (LDI 55.5,"),
        "{header}"
    );
    assert!(
        report.contains("the space's target for FSL: 55.5, 87.3, 2, 124 cm") && !report.contains("the paper's FSL"),
        "{report}"
    );
    let (line, header, report) = calibrate("configs/calibration-space.toml", &tmp.path().join("paper"));
    assert!(line.contains("(the paper: 37.6, 87.3, 2, 124.0; routes asked: at least 95%)"), "{line}");
    assert!(
        header.starts_with("# The configuration that brings FSL's row nearest the paper's (Table 1: LDI 37.6,"),
        "{header}"
    );
    assert!(report.contains("the paper's FSL: 37.6, 87.3, 2, 124 cm"), "{report}");
}

/// `sfsl profile` through the binary: a one-key space profiled around a point, another
/// point placed on it; the files, the verdict line and the agreement line; bad flags and a
/// missing compared file refused with status 2 and the name.
#[test]
fn a_profile_writes_its_table_figure_and_data_and_refuses_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let space = common::write(
        tmp.path(),
        "space.toml",
        "[routes]\nmin_reached = 0.95\npenalty = 20.0\n[[param]]\nkey = \"robot.step_cm\"\nmin = 0.4\nmax = 2.5\nscale = \"linear\"\n",
    );
    let other = common::write(tmp.path(), "other.toml", "[robot]\nstep_cm = 2.5\n");
    let out = tmp.path().join("prof");
    let base = [
        "profile",
        "--space",
        common::s(&space),
        "--points",
        "3",
        "--runs",
        "3",
        "--noise-blocks",
        "2",
        "--test-arena",
        "arenas/paper-scale/test-2.toml",
        "--out",
        common::s(&out),
    ];
    let mut a = base.to_vec();
    a.extend(["--compare", common::s(&other)]);
    let o = run(&a);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let names: Vec<String> = files(&out).into_iter().map(|(n, _)| n).collect();
    assert_eq!(names, ["manifest.json", "profile.json", "profile.md", "profiles.svg"]);
    let md = std::fs::read_to_string(out.join("profile.md")).unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    for text in [&md[..], &stdout[..]] {
        assert!(text.contains("Around the defaults: FSL on seeds 1..3"), "{text}");
        assert!(text.contains("| `robot.step_cm` | 1 |"), "{text}");
        assert!(text.contains("lies within this profile's band on"), "{text}");
    }
    // The points of the profile (0.4, 1.45, 2.5 cm) are in the file, not on stdout.
    assert!(md.contains("| 1.45 |") && !stdout.contains("| 1.45 |"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("profile.json")).unwrap()).unwrap();
    assert_eq!(json["keys"][0]["points"].as_array().map(Vec::len), Some(3));
    assert_eq!(json["keys"][0]["compare"][0], 2.5);
    // Bad input: a grid of 2 points, one noise block, a compared file that is not there.
    let mut two = base.to_vec();
    two[4] = "2";
    common::refused(&run(&two), 2, "--points");
    let mut one = base.to_vec();
    one[8] = "1";
    common::refused(&run(&one), 2, "--noise-blocks");
    let mut missing = base.to_vec();
    missing.extend(["--compare", "no-such.toml"]);
    common::refused(&run(&missing), 2, "no-such.toml");
}

/// A test route no episode can cover at the configured step: `arena check` says LONG and
/// the batch warns, naming the route and the arena.
#[test]
fn a_route_longer_than_an_episode_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let slow = common::write(tmp.path(), "slow.toml", "[robot]\nstep_cm = 0.3\n");
    let o = run(&["arena", "check", "--config", common::s(&slow), "arenas/test-2.toml"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(
        text.contains("route 1 (10.0, 40.0) -> (110.0, 40.0): 100.0 cm straight; clear path to within 5 cm")
            && text.contains("300 steps of 0.3 cm cover 90 cm")
            && text.contains("LONG: an episode cannot cover it"),
        "{text}"
    );
    let o = run(&["--batch", "--runs", "1", "--methods", "lse", "--config", common::s(&slow)]);
    let e = common::stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(
        e.contains("warning: route 1 of arenas/test-2.toml needs a 128 cm path; 300 steps of 0.3 cm cover 90 cm"),
        "{e}"
    );
}
