//! The hostile user, round 2: outputs that never clobber, inputs that never hang, results
//! that are never silently wrong. Each test tries several variants of one class, through
//! the real binary where the promise is the binary's.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{bin, refused, run, s, stderr, write};

/// A test arena with one route, named `name`.
fn test_arena(dir: &Path, file: &str, name: &str, box_angle: f64) -> PathBuf {
    write(
        dir,
        file,
        &format!(
            "name = {name:?}\nsize_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [4.0, 4.0]\nangle_deg = {box_angle:?}\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n"
        ),
    )
}

// ----- outputs -----

#[test]
fn names_become_slugs_inside_the_output_directory() {
    let dir = tempfile::tempdir().unwrap();
    let names = ["/../../victim", "/../../victim", "Test 2 (walls)", "..", ""];
    let mut args: Vec<String> = ["--batch", "--runs", "1", "--methods", "fsl"].iter().map(|a| a.to_string()).collect();
    for (k, n) in names.iter().enumerate() {
        args.push("--test-arena".into());
        args.push(s(&test_arena(dir.path(), &format!("t{k}.toml"), n, 0.0)).into());
    }
    let out = dir.path().join("trav/out");
    args.extend(["--out".to_string(), s(&out).to_string()]);
    let o = bin().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let mut files: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    files.sort();
    for f in
        ["paths-victim.svg", "paths-victim-2.svg", "paths-test-2-walls.svg", "paths-arena.svg", "paths-arena-2.svg"]
    {
        assert!(files.contains(&f.to_string()), "{f} missing from {files:?}");
    }
    assert!(!dir.path().join("trav/victim.svg").exists() && !dir.path().join("victim.svg").exists());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("(paths-victim-2.svg)"), "the report links the files it wrote");
}

#[test]
fn special_files_are_written_in_place_and_directories_refused_first() {
    use std::os::unix::fs::FileTypeExt;
    let dir = tempfile::tempdir().unwrap();
    // A device.
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--json", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // A FIFO with a reader: it stays a FIFO and the reader gets the JSON.
    let fifo = dir.path().join("j.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--json", s(&fifo)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = reader.join().unwrap();
    assert!(got.contains("\"methods\""), "{got}");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // The program's own stdout, by its /proc name: the JSON arrives on the pipe.
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--json", "/proc/self/fd/1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"methods\""));
    // A directory where a file is expected, or a file where a directory is: status 1
    // before any work (the --out directory is never made).
    // Each command asks for more work than a test can wait for: done first, it would be
    // killed by the guard and fail.
    let out = dir.path().join("never");
    for args in [
        vec!["--batch", "--runs", "100000", "--json", s(dir.path()), "--out", s(&out)],
        vec!["--batch", "--runs", "100000", "--out", s(&fifo)],
        vec!["demo", "--samples", "400000", "--out", s(dir.path())],
        vec!["sweep", "--param", "tau=1000", "--runs", "100000", "--out", "/dev/null"],
    ] {
        let o = common::run_within(bin().args(&args), Duration::from_secs(60));
        refused(&o, 1, "cannot");
        assert!(o.stdout.is_empty(), "{args:?} did the work first");
    }
    assert!(!out.exists());
}

#[test]
fn temporary_files_are_exclusive_and_planted_links_not_followed() {
    let dir = tempfile::tempdir().unwrap();
    let victim = write(dir.path(), "victim.txt", "keep me");
    // The old, predictable temporary names, planted as links to the victim.
    for name in [".r.json.tmp", ".r.json.tmp1", ".sfsl-r.tmp"] {
        std::os::unix::fs::symlink(&victim, dir.path().join(name)).unwrap();
    }
    let target = dir.path().join("r.json");
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--json", s(&target)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
    assert!(std::fs::read_to_string(&target).unwrap().contains("\"runs\": 1"));
    // Many writers into one directory at once: every file whole.
    std::thread::scope(|sc| {
        for k in 0..16 {
            let d = dir.path();
            sc.spawn(move || {
                let body = format!("{k}").repeat(10_000);
                sfsl::files::write_atomic(&d.join(format!("f{k}")), body.as_bytes()).unwrap();
            });
        }
    });
    for k in 0..16 {
        assert_eq!(std::fs::read_to_string(dir.path().join(format!("f{k}"))).unwrap(), format!("{k}").repeat(10_000));
    }
}

/// Runs `args` with stdout a pipe whose reader has gone.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = bin().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_failing_stdout_never_loses_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let slice = d.join("slice");
    let o = run(&["--batch", "--runs", "2", "--methods", "fsl", "--run-range", "0..2", "--out", s(&slice)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cases: Vec<(Vec<String>, Vec<PathBuf>)> = vec![
        (
            ["--batch", "--runs", "3", "--methods", "fsl"]
                .iter()
                .map(|a| a.to_string())
                .chain(["--out".into(), s(&d.join("D")).into(), "--json".into(), s(&d.join("j.json")).into()])
                .collect(),
            vec![d.join("D/manifest.json"), d.join("j.json")],
        ),
        (
            ["sweep", "--param", "tau=500,1000", "--runs", "1", "--methods", "fsl", "--out"]
                .iter()
                .map(|a| a.to_string())
                .chain([s(&d.join("S")).to_string()])
                .collect(),
            vec![d.join("S/manifest.json"), d.join("S/sweep.md")],
        ),
        (
            vec!["merge".into(), s(&slice).into(), "--out".into(), s(&d.join("M")).into()],
            vec![d.join("M/manifest.json"), d.join("M/report.md")],
        ),
    ];
    for (args, files) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        // A full disk on stdout: status 1 and a message; the files are written.
        let full = std::fs::File::create("/dev/full").unwrap();
        let o = bin().args(&args).stdout(full).output().unwrap();
        refused(&o, 1, "stdout: cannot write");
        for f in &files {
            assert!(f.exists(), "{args:?}: {} missing", f.display());
            std::fs::remove_file(f).unwrap();
        }
        // A closed pipe (`| head`): quiet, status 0, the files written.
        let o = with_closed_stdout(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("error") && !stderr(&o).contains("panicked"), "{}", stderr(&o));
        for f in &files {
            assert!(f.exists(), "{args:?}: {} missing", f.display());
        }
    }
    let o = with_closed_stdout(&["bench", "--steps", "1000"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn output_directories_tell_complete_from_torn() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("out");
    let t1 = test_arena(dir.path(), "a.toml", "alpha", 0.0);
    let t2 = test_arena(dir.path(), "b.toml", "beta", 0.0);
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--test-arena", s(&t1), "--out", s(&d)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("paths-alpha.svg").exists());
    std::fs::write(d.join("my-notes.md"), "mine").unwrap();
    std::fs::write(d.join(".sfsl-killed.tmp"), "left by a SIGKILL").unwrap();
    // Another run with other arenas: the first run's figure does not stay looking current,
    // the user's file stays, the leftover temporary file goes.
    let o = run(&["--batch", "--runs", "1", "--methods", "fsl", "--test-arena", s(&t2), "--out", s(&d)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("paths-alpha.svg").exists() && d.join("paths-beta.svg").exists());
    assert!(d.join("my-notes.md").exists() && !d.join(".sfsl-killed.tmp").exists());
    sfsl::report::verify_dir(&d, "results.json").unwrap();
    // Torn (no manifest) or changed after writing: merge refuses it, naming the file.
    let dest = dir.path().join("merged");
    let text = std::fs::read_to_string(d.join("results.json")).unwrap();
    std::fs::write(d.join("results.json"), text.replacen("\"seed\": 1", "\"seed\": 2", 1)).unwrap();
    let o = run(&["merge", s(&d), "--out", s(&dest)]);
    refused(&o, 2, "differs from what its manifest.json recorded");
    std::fs::remove_file(d.join("manifest.json")).unwrap();
    let o = run(&["merge", s(&d), "--out", s(&dest)]);
    refused(&o, 2, "manifest.json");
    assert!(!dest.exists());
}

#[test]
fn demo_never_destroys_an_existing_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("my.csv");
    let shipped = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("demos/training.csv")).unwrap();
    std::fs::write(&out, &shipped).unwrap();
    let o = run(&["demo", "--samples", "5", "--out", s(&out)]);
    refused(&o, 2, "pass --force");
    assert_eq!(std::fs::read(&out).unwrap(), shipped);
    // A failed run with --force (no room in the arena) leaves the file as it was.
    let small = write(dir.path(), "small.toml", "size_cm = [12.0, 12.0]\n");
    let o = run(&["demo", "--arena", s(&small), "--samples", "5", "--force", "--out", s(&out)]);
    refused(&o, 2, "small.toml");
    assert_eq!(std::fs::read(&out).unwrap(), shipped);
    let o = run(&["demo", "--samples", "5", "--force", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = sfsl::demo::read(&out).unwrap();
    assert_eq!(rows.iter().filter(|r| r.mode == sfsl::control::behaviour::Behaviour::Avoid).count(), 5);
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(!names.iter().any(|n| n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn demo_stops_when_the_pairs_cannot_be_collected() {
    let dir = tempfile::tempdir().unwrap();
    // The detection threshold at the sensor's maximum: obstacles are sensed at contact
    // only, and the supervisor collects next to no pairs.
    let c = write(dir.path(), "c.toml", "[sensors]\ndetect_threshold = 3500.0\n");
    let out = dir.path().join("d.csv");
    let o = common::run_within(
        bin().args(["demo", "--config", s(&c), "--samples", "400", "--out", s(&out)]),
        Duration::from_secs(300),
    );
    refused(&o, 2, "500000 rows");
    assert!(!out.exists(), "no file that --demos would refuse");
}

#[test]
fn demo_with_more_samples_than_a_file_holds_is_refused() {
    // 150,000 pairs need more than the 500,000 rows a demonstration file may hold.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d.csv");
    let o = run(&["demo", "--samples", "150000", "--out", s(&out)]);
    refused(&o, 2, "collected only");
    assert!(!out.exists());
}

// ----- inputs -----

#[test]
fn special_files_as_inputs_are_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("in.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let f = s(&fifo);
    for args in [
        vec!["--batch", "--runs", "1", "--demos", f],
        vec!["--batch", "--runs", "1", "--config", f],
        vec!["--batch", "--runs", "1", "--arena", f],
        vec!["--batch", "--runs", "1", "--test-arena", f],
        vec!["--batch", "--runs", "1", "--demos", "/dev/zero"],
        vec!["merge", s(dir.path()), "--out", s(&dir.path().join("m"))],
        vec!["train", "--demos", f],
    ] {
        let t = Instant::now();
        let mut child = bin().args(&args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
        loop {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            if t.elapsed() > Duration::from_secs(10) {
                let _ = child.kill();
                panic!("{args:?} blocked");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    let o = run(&["--batch", "--runs", "1", "--config", f]);
    refused(&o, 2, "in.fifo: is not a regular file");
}

#[test]
fn configuration_values_out_of_range_are_refused_by_key() {
    let dir = tempfile::tempdir().unwrap();
    for (text, key) in [
        ("[protocol]\nrecovery_turn_deg = 1e308\n", "protocol.recovery_turn_deg"),
        ("[reward]\ngoal_reward = nan\n", "reward.goal_reward"),
        ("[reward]\nnear_reward = inf\n", "reward.near_reward"),
        ("[supervisor]\navoid_noise_deg = -inf\n", "supervisor.avoid_noise_deg"),
        ("[robot]\ncm_per_pulse = 1e308\n", "robot.cm_per_pulse"),
        ("[sensors]\ndetect_threshold = 1e9\n", "sensors.detect_threshold"),
        ("[fsl]\nlambda = 1.5\n", "fsl.lambda"),
        ("[reward]\nnear_n = 3000.0\n", "reward.near_n"),
    ] {
        let c = write(dir.path(), "c.toml", text);
        let never = dir.path().join("never.csv");
        for cmd in [vec!["--batch", "--runs", "1"], vec!["demo", "--samples", "5", "--out", s(&never)]] {
            let mut args = cmd.clone();
            args.extend(["--config", s(&c)]);
            let o = run(&args);
            refused(&o, 2, key);
            assert!(stderr(&o).contains("c.toml"), "{}", stderr(&o));
        }
    }
    let o = run(&["sweep", "--param", "protocol.recovery_turn_deg=1e308", "--runs", "1"]);
    refused(&o, 2, "protocol.recovery_turn_deg must be within [0, 180]");
}

#[test]
fn huge_angles_are_reduced_or_refused() {
    let dir = tempfile::tempdir().unwrap();
    let bad = test_arena(dir.path(), "bad.toml", "bad", 1e300);
    let o = run(&["--batch", "--runs", "1", "--test-arena", s(&bad)]);
    refused(&o, 2, "bad.toml:6:");
    // The same box at 30, 30 + 720 and 30 - 360 degrees gives the same results.
    let mut tables = Vec::new();
    for (k, a) in [30.0, 750.0, -330.0].into_iter().enumerate() {
        let t = test_arena(dir.path(), &format!("t{k}.toml"), "same", a);
        let j = dir.path().join(format!("r{k}.json"));
        let o = run(&["--batch", "--runs", "2", "--methods", "fsl,lse", "--test-arena", s(&t), "--json", s(&j)]);
        assert!(o.status.success(), "{}", stderr(&o));
        tables.push(std::fs::read_to_string(j).unwrap());
    }
    assert_eq!(tables[0], tables[1]);
    assert_eq!(tables[0], tables[2]);
}

#[test]
fn arenas_without_room_are_refused_before_learning() {
    let dir = tempfile::tempdir().unwrap();
    let never = dir.path().join("never.csv");
    // Starts and goals 40 cm apart can be drawn in a 51 x 12 arena now and then, not for
    // every episode: the run that gets stuck is an error.
    let thin = write(dir.path(), "thin.toml", "size_cm = [51.0, 12.0]\n");
    let o = run(&["--batch", "--runs", "5", "--arena", s(&thin)]);
    refused(&o, 2, "thin.toml");
    assert!(stderr(&o).contains("no start and goal"), "{}", stderr(&o));
    // In these no start and goal 40 cm apart fit at all.
    for (name, text) in [("square.toml", "size_cm = [30.0, 30.0]\n"), ("tiny.toml", "size_cm = [12.0, 12.0]\n")] {
        let a = write(dir.path(), name, text);
        for args in [
            vec!["--batch", "--runs", "5", "--arena", s(&a)],
            vec!["train", "--arena", s(&a)],
            vec!["bench", "--steps", "1000", "--arena", s(&a)],
            vec!["sweep", "--param", "tau=1000", "--runs", "1", "--arena", s(&a)],
            vec!["demo", "--samples", "5", "--arena", s(&a), "--out", s(&never)],
        ] {
            let o = run(&args);
            refused(&o, 2, name);
            assert!(stderr(&o).contains("no start and goal"), "{args:?}: {}", stderr(&o));
        }
    }
    assert!(!never.exists());
    let c = write(dir.path(), "far.toml", "[protocol]\nmin_start_goal_cm = 10000.0\n");
    refused(&run(&["--batch", "--runs", "1", "--config", s(&c)]), 2, "no start and goal 10000 cm apart");
    let o = run(&["sweep", "--param", "robot.radius_cm=3.5,20", "--runs", "1", "--methods", "fsl"]);
    refused(&o, 2, "with robot.radius_cm=20: ");
    assert!(String::from_utf8_lossy(&o.stdout).is_empty(), "no cell ran before the check");
}

// ----- results -----

#[test]
fn merge_checks_the_structure_of_its_slices() {
    use sfsl::report::Report;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("s");
    let o = run(&["--batch", "--runs", "3", "--methods", "fsl,lse", "--out", s(&d)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let good = Report::load(&d.join("results.json")).unwrap();
    good.check().unwrap();
    assert!(good.teacher.contains_key("init"), "lse learns from demonstrations: init is tested beside it");
    type Tamper = fn(&mut Report);
    let cases: [(Tamper, &str); 9] = [
        (|r| r.teacher["init"].runs[1].summary.seed = 99, "teacher.init.runs[1].seed"),
        (
            |r| {
                let m = r.teacher.shift_remove("init").unwrap();
                r.teacher.insert("fsl".into(), m);
            },
            "teacher.fsl: only init and lse",
        ),
        (|r| r.runs = 1000, "runs listed, the file says 1000"),
        (|r| r.methods["fsl"].runs[1].summary.seed = 99, "runs[1].seed"),
        (
            |r| {
                let t = r.methods["fsl"].rule23.as_mut().unwrap();
                t.steps.clear();
                t.worths.clear();
            },
            "rule23",
        ),
        (|r| r.methods["fsl"].runs[0].summary.test_reached = 9, "routes reached"),
        (|r| r.methods["fsl"].runs[2].summary.ldi = Some(3), "ldi"),
        (|r| r.methods["fsl"].runs[0].episodes.as_mut().unwrap().failures[0] += 1, "add up"),
        (|r| r.methods["lse"].runs[0].summary.ldi = Some(20), "learning metrics"),
    ];
    for (tamper, what) in cases {
        let mut r = good.clone();
        tamper(&mut r);
        let e = r.check().unwrap_err();
        assert!(e.0.contains(what), "{what}: {e}");
    }
    // Through the binary: a slice whose manifest was made to match a tampered file is
    // still refused for its structure, quickly (an empty trace once made merge spin).
    let mut r = good.clone();
    let t = r.methods["fsl"].rule23.as_mut().unwrap();
    t.steps.clear();
    t.worths.clear();
    let files = vec![("results.json".to_string(), serde_json::to_vec_pretty(&r).unwrap())];
    sfsl::report::write_dir(&d, &files).unwrap();
    let o =
        common::run_within(bin().args(["merge", s(&d), "--out", s(&dir.path().join("m"))]), Duration::from_secs(60));
    refused(&o, 2, "rule23");
}

#[test]
fn runs_keep_only_what_the_outputs_need() {
    use sfsl::experiment::{self as setup, Experiment, Keep, SaveControllers, run_batch};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = sfsl::config::Config::default();
    let rows = sfsl::demo::read(&root.join("demos/training.csv")).unwrap();
    let train = setup::load_arena(&root.join("arenas/training.toml"), &cfg).unwrap();
    let tests = setup::load_tests(&setup::test_paths(&[]), &cfg, true).unwrap();
    let exp = Experiment::new(cfg.clone(), train.clone(), tests.clone(), Path::new("d"), &rows);
    let methods = [sfsl::agent::Method::FSL, sfsl::agent::Method::LSE];
    let summary = run_batch(&exp, &methods, 1, 0, 3, Keep::SUMMARY, &|| {}).unwrap();
    for m in &summary.methods {
        for r in &m.runs {
            assert!(r.episodes.is_empty() && r.rule23.is_empty() && r.tests.iter().all(|t| t.path.is_empty()));
            assert!(r.controller.is_none());
        }
    }
    let keep = Keep { report: true, controllers: SaveControllers::First };
    let report = run_batch(&exp, &methods, 1, 0, 3, keep, &|| {}).unwrap();
    for m in &report.methods {
        assert!(m.runs[0].controller.is_some() && m.runs[1..].iter().all(|r| r.controller.is_none()));
    }
    let fsl = &report.methods[0].runs;
    assert!(fsl.iter().all(|r| !r.episodes.is_empty()));
    assert!(!fsl[0].rule23.is_empty() && fsl[0].tests.iter().all(|t| !t.path.is_empty()));
    assert!(fsl[1..].iter().all(|r| r.rule23.is_empty() && r.tests.iter().all(|t| t.path.is_empty())));
    // The metrics do not depend on what is kept.
    for (a, b) in summary.methods.iter().zip(&report.methods) {
        let (x, y): (Vec<_>, Vec<_>) =
            (a.runs.iter().map(|r| &r.summary).collect(), b.runs.iter().map(|r| &r.summary).collect());
        assert_eq!(x, y);
    }
    // A path is bounded however long a route runs.
    let mut long = cfg.clone();
    long.protocol.max_steps = 100_000;
    let r = sfsl::experiment::run_route(&tests[0], &long, &mut Spinner, 0, 1, 0);
    assert_eq!(r.steps, 100_000);
    assert!(r.path.len() <= sfsl::experiment::PATH_POINTS + 1, "{}", r.path.len());
}

/// Turns in circles forever: a route that runs to the step limit.
struct Spinner;

impl sfsl::agent::Agent for Spinner {
    fn act(&mut self, _obs: &sfsl::task::Observation, _rng: &mut sfsl::seeds::SimRng) -> f64 {
        45.0
    }

    fn greedy(&self) -> Box<dyn sfsl::agent::Agent> {
        Box::new(Spinner)
    }
}
