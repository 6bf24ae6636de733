//! The hostile user, round 3: no input costs more than its size, no file the program
//! writes is one it refuses, no output shared or swapped unseen. Each test tries variants
//! of one class, through the binary where the promise is the binary's.

use std::path::{Path, PathBuf};

mod common;
use common::{bin, refused, s, stderr, write};

/// SOURCE_DATE_EPOCH past what a file's date can say (the year 10000, u64::MAX) or not a
/// number: a warning, the clock's time, status 0; at the limit, the limit's date.
#[test]
fn source_date_epoch_out_of_range_is_a_warning() {
    let t = tempfile::tempdir().unwrap();
    for (v, warned) in [
        ("253402300800", Some("past the year 9999")),
        ("18446744073709551615", Some("past the year 9999")),
        ("99999999999999999999999", Some("not a whole number")),
        ("soon", Some("not a whole number")),
        ("253402300799", None),
    ] {
        let out = t.path().join(v);
        let o = bin()
            .env("SOURCE_DATE_EPOCH", v)
            .args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&out)])
            .output()
            .unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(0), "{v}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        let saved = std::fs::read_to_string(out.join("controllers/fsl-seed1.toml")).unwrap();
        let created = saved.lines().find(|l| l.starts_with("created_utc")).unwrap();
        match warned {
            Some(w) => {
                assert!(e.contains("warning: SOURCE_DATE_EPOCH") && e.contains(w), "{v}: {e}");
                assert!(created.contains("\"20"), "the clock's time: {created}");
            }
            None => assert_eq!(created, "created_utc = \"9999-12-31T23:59:59Z\""),
        }
    }
}

/// A demonstration file with a 10 MB field, or control characters in one: a one-line
/// message that quotes the start of the value, escaped, and says how long it was.
#[test]
fn a_huge_or_hostile_field_makes_a_short_message() {
    let t = tempfile::tempdir().unwrap();
    let header = "t,x_cm,y_cm,heading_deg,s_left,s_front,s_right,theta_deg,action_deg,mode\n";
    for (name, field, what) in [
        ("huge.csv", "9".repeat(10_000_000), "... (10000000 characters)"),
        ("nan.csv", "1e999999".to_string(), "is not finite"),
        ("esc.csv", "1\u{1b}[2J".to_string(), "1\\u{1b}[2J"),
    ] {
        let p = write(t.path(), name, &format!("{header}0,{field},1,0,0,0,0,0,0,avoid\n"));
        let o = bin().args(["--batch", "--runs", "1", "--demos", s(&p)]).output().unwrap();
        refused(&o, 2, &format!("{}:2: column 2", p.display()));
        let e = stderr(&o);
        assert!(e.len() < 400 && e.contains(what) && !e.contains('\u{1b}'), "{name}: {e}");
    }
}

/// An output that is an input (the same file, through a symbolic or a hard link), two
/// outputs that are one path, and a --json inside the --out directory: refused with
/// status 2 before any work, the input untouched.
#[test]
fn outputs_never_overwrite_inputs_or_each_other() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&d("o"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let c = d("c.toml");
    std::fs::copy(d("o/controllers/fsl-seed1.toml"), &c).unwrap();
    std::os::unix::fs::symlink(&c, d("sym.toml")).unwrap();
    std::fs::hard_link(&c, d("hard.toml")).unwrap();
    let before = std::fs::read(&c).unwrap();
    let results = d("o/results.json");
    let (out, sym, hard) = (d("o"), d("sym.toml"), d("hard.toml"));
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["export", "--controller", s(&c), "--format", "c", "--out", s(&c)], "--out would overwrite an input"),
        (vec!["export", "--controller", s(&c), "--format", "c", "--out", s(&sym)], "the same file as --controller"),
        (vec!["export", "--controller", s(&c), "--format", "c", "--out", s(&hard)], "the same file as --controller"),
        (vec!["test", "--controller", s(&c), "--json", s(&c)], "--json would overwrite an input"),
        (vec!["--batch", "--runs", "1", "--json", s(&out), "--out", s(&out)], "--out is the same path as --json"),
        (
            vec!["--batch", "--runs", "1", "--json", s(&results), "--out", s(&out)],
            "inside the output directory of --out",
        ),
        (vec!["merge", s(&out), "--out", s(&out)], "--out would overwrite an input"),
        (vec!["--batch", "--runs", "1", "--config", s(&c), "--json", s(&hard)], "--json would overwrite an input"),
    ];
    for (args, what) in cases {
        let o = common::run_within(bin().args(&args), std::time::Duration::from_secs(60));
        refused(&o, 2, what);
        assert!(o.stdout.is_empty(), "{args:?}: work was done");
    }
    assert_eq!(std::fs::read(&c).unwrap(), before, "the input is untouched");
    assert!(std::fs::metadata(&results).unwrap().len() > 0);
}

/// Text written into C and Webots files cannot escape its comment or string: a crafted
/// hash is refused at load, a hostile arena name is refused with line and column, a file
/// stem's control characters are shown as `?`, and a tiny box stays a solid.
#[test]
fn hostile_text_never_reaches_generated_code() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&d("o"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let good = std::fs::read_to_string(d("o/controllers/fsl-seed1.toml")).unwrap();
    let line = good.lines().find(|l| l.starts_with("config_hash")).unwrap();
    for bad in ["*/ int injected = 1; /*", "0123456789abcdeg", "0123"] {
        let p = write(t.path(), "bad.toml", &good.replace(line, &format!("config_hash = {bad:?}")));
        for args in [
            vec!["export", "--controller", s(&p), "--format", "c", "--out", s(&d("x.c"))],
            vec!["test", "--controller", s(&p)],
        ] {
            let o = bin().args(&args).output().unwrap();
            refused(&o, 2, "config_hash: ");
            assert!(stderr(&o).contains("is not 16 hexadecimal digits"), "{}", stderr(&o));
        }
        assert!(!d("x.c").exists());
    }
    // The training arena's name reaches the C header comment only through the escaper.
    let named = good.replacen("name = \"training\"", "name = \"*/ int injected = 1; /* ??/\"", 1);
    assert_ne!(named, good, "the controller names its arena");
    let p = write(t.path(), "named.toml", &named);
    let o = bin().args(["export", "--controller", s(&p), "--format", "c", "--out", s(&d("n.c"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let c = std::fs::read_to_string(d("n.c")).unwrap();
    let header_end = c.find("*/").unwrap();
    assert!(c[..header_end].contains("int injected"), "the name is in the comment");
    assert!(!c[header_end..].contains("injected") && !c.contains("??/"), "{}", &c[..header_end + 2]);
    // Arena names with control characters are refused where they are written.
    let esc = write(t.path(), "esc.toml", "name = \"a\\u001b[2Jb\"\nsize_cm = [120.0, 80.0]\n");
    let o = bin().args(["arena", "check", s(&esc)]).output().unwrap();
    refused(&o, 2, "esc.toml:1:8: name must be at most 64 characters, without control characters");
    assert!(!stderr(&o).contains('\u{1b}'));
    // A file stem with one is shown with `?`; a box of 0.04 mm stays a solid in Webots.
    let stem = write(
        t.path(),
        "x\u{1b}y.toml",
        "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [0.004, 0.004]\n",
    );
    let o = bin().args(["arena", "check", s(&stem)]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("(x?y, 120 x 80 cm") && !out.contains('\u{1b}'), "{out}");
    let o = bin().args(["export", "--arena", s(&stem), "--format", "wbt", "--out", s(&d("w.wbt"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let w = std::fs::read_to_string(d("w.wbt")).unwrap();
    assert!(w.contains("size 0.0001 0.0001 0.05") && !w.contains("size 0.0 0.0"), "{w}");
    assert!(!w.contains('\u{1b}'));
    // An arena smaller than the robot.
    let tiny = write(t.path(), "tiny.toml", "size_cm = [1e-300, 80.0]\n");
    let o = bin().args(["arena", "check", s(&tiny)]).output().unwrap();
    refused(&o, 2, "tiny.toml:1:11: size_cm must be at least the robot's diameter (7 cm) a side, got [1e-300, 8e1]");
}

/// A controller saved under its own `--config` (failure_n 1500, near_n 1000) is checked
/// against its own settings: test, diff and export open it, and test gives the batch's
/// Failure Rate 2 for that run with or without the configuration.
#[test]
fn controllers_saved_under_a_config_open_everywhere() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let cfg = write(t.path(), "low.toml", "[reward]\nfailure_n = 1500\nnear_n = 1000\n");
    let o = bin().args(["--batch", "--runs", "1", "--config", s(&cfg), "--out", s(&d("o"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (d("o/controllers/sfsl-seed1.toml"), d("o/controllers/fsl-seed1.toml"));
    for args in [
        vec!["test", "--controller", s(&a)],
        vec!["test", "--controller", s(&a), "--config", s(&cfg)],
        vec!["diff", s(&a), s(&b)],
        vec!["export", "--controller", s(&a), "--format", "c", "--out", s(&d("a.c"))],
    ] {
        let o = bin().args(&args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d("o/results.json")).unwrap()).unwrap();
    let fr2 = results["methods"]["sfsl"]["runs"][0]["test_failures"].as_u64();
    let o = bin().args(["test", "--controller", s(&a), "--json", s(&d("t.json"))]).output().unwrap();
    assert!(o.status.success());
    let tested: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d("t.json")).unwrap()).unwrap();
    assert!(fr2.is_some(), "{}", results["methods"]["sfsl"]["runs"][0]);
    assert_eq!(tested["runs"][0]["test_failures"].as_u64(), fr2, "{}", tested["runs"][0]);
}

/// The scripts find the binary where cargo builds it: with CARGO_TARGET_DIR outside the
/// checkout, `scripts/target-dir.sh` names that directory, and no script or CI step
/// assumes `./target`.
#[test]
fn scripts_follow_cargo_target_dir() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let elsewhere = tempfile::tempdir().unwrap();
    let o = std::process::Command::new("bash")
        .current_dir(root)
        .env("CARGO_TARGET_DIR", elsewhere.path())
        .args(["-c", ". scripts/target-dir.sh && sfsl_target_dir"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), s(elsewhere.path()));
    let mut scripts: Vec<PathBuf> =
        std::fs::read_dir(root.join("scripts")).unwrap().map(|e| e.unwrap().path()).collect();
    scripts.push(root.join(".ci/run"));
    for p in scripts.iter().filter(|p| p.extension().is_some_and(|e| e == "sh") || p.ends_with(".ci/run")) {
        let text = std::fs::read_to_string(p).unwrap();
        assert!(!text.contains("target/release") && !text.contains("target/debug"), "{} assumes ./target", p.display());
    }
}

/// A FIFO (or a symbolic link) planted in an output directory is refused with status 2
/// before any work, for every command that writes a directory, and the old manifest is
/// still there: nothing hangs, nothing is lost.
#[test]
fn special_files_in_an_output_directory_are_refused_first() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&d("o"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let fifo = d("o/report.md");
    std::fs::remove_file(&fifo).unwrap();
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let manifest = std::fs::read(d("o/manifest.json")).unwrap();
    std::fs::create_dir_all(d("s")).unwrap();
    std::os::unix::fs::symlink("/etc/hostname", d("s/sweep.md")).unwrap();
    let space = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/calibration-space.toml");
    for (args, dir) in [
        (vec!["--batch", "--runs", "1", "--out", s(&d("o"))], "o"),
        (vec!["sweep", "--param", "alpha0=0.2", "--runs", "1", "--out", s(&d("o"))], "o"),
        (vec!["sweep", "--param", "alpha0=0.2", "--runs", "1", "--out", s(&d("s"))], "s"),
        (vec!["calibrate", "--space", s(&space), "--budget", "1", "--runs", "1", "--out", s(&d("o"))], "o"),
        (vec!["sensitivity", "--space", s(&space), "--runs", "2", "--out", s(&d("o"))], "o"),
    ] {
        let mut child =
            bin().args(&args).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap();
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(st) = child.try_wait().unwrap() {
                break st;
            }
            if start.elapsed().as_secs() > 20 {
                child.kill().unwrap();
                panic!("{args:?} hangs");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        let mut e = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut e).unwrap();
        assert_eq!(status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(&format!("{dir}/")) && e.contains("is not a regular file"), "{args:?}: {e}");
    }
    assert_eq!(std::fs::read(d("o/manifest.json")).unwrap(), manifest, "the old manifest is kept");
}

/// Two writers into one output directory: the second fails at once (status 2, the
/// directory named) while the first holds it; the first's directory is whole (its
/// manifest verifies every file, SVGs too). Once the first is done the directory is free.
/// The first writer here is this test, holding the directory with the lock every sfsl
/// takes (no race on how long a real run lasts); then a real run writes it.
#[test]
fn a_second_writer_to_an_output_directory_fails_at_once() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let held = sfsl::files::lock_dir(&out).unwrap();
    let second = common::run_within(
        bin().args(["--batch", "--runs", "100000", "--out", s(&out)]),
        std::time::Duration::from_secs(60),
    );
    refused(&second, 2, "another sfsl is writing this directory now");
    drop(held);
    let first = bin().args(["--batch", "--runs", "4", "--out", s(&out)]).output().unwrap();
    assert!(first.status.success(), "{}", stderr(&first));
    // The first's directory verifies as a merge's slice: every listed file, figures too.
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let listed: Vec<&str> = m["files"].as_array().unwrap().iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert!(listed.iter().any(|n| n.ends_with(".svg")) && listed.contains(&"results.json"), "{listed:?}");
    let o = bin().args(["merge", s(&out), "--out", s(&t.path().join("m"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let again = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&out)]).output().unwrap();
    assert!(again.status.success(), "free again: {}", stderr(&again));
}

/// A crafted controller whose counts no run can have (u64::MAX learning steps, more
/// steps than its episodes hold, an LDI past its episodes) is refused at load, naming the
/// key; one of 600 episodes does not resume under a configuration of 500.
#[test]
fn crafted_resume_states_are_bounded() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&d("o"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let good = std::fs::read_to_string(d("o/controllers/fsl-seed1.toml")).unwrap();
    let key_line = |k: &str| good.lines().find(|l| l.starts_with(&format!("{k} = "))).unwrap().to_string();
    for (key, value, what) in [
        ("learning_steps", "18446744073709551615".to_string(), "learning_steps: 18446744073709551615 is more than"),
        ("learning_steps", "99999999".to_string(), "steps of the episodes in [resume]"),
        ("ldi", "100000".to_string(), "ldi: more than the"),
        ("episodes", "200000".to_string(), "episodes: 200000 is more than the 100000"),
    ] {
        let p = d("bad.toml");
        std::fs::write(&p, good.replacen(&key_line(key), &format!("{key} = {value}"), 1)).unwrap();
        let o = bin().args(["test", "--controller", s(&p)]).output().unwrap();
        refused(&o, 2, what);
    }
    // 600 episodes of a 600-episode configuration: valid, but not under 500.
    let saved = sfsl::experiment::SavedController::load(&d("o/controllers/fsl-seed1.toml")).unwrap();
    let arena = std::sync::Arc::new(
        sfsl::sim::Arena::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml"), 3.5).unwrap(),
    );
    let mut cfg = sfsl::config::Config::default();
    cfg.protocol.max_episodes = saved.episodes - 1;
    let e = saved.resume_learning(arena, &cfg).expect_err("refused");
    assert!(e.0.contains("more than the") && e.0.contains("protocol.max_episodes"), "{}", e.0);
}

fn fnv1a(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| (h ^ u64::from(x)).wrapping_mul(0x100_0000_01b3))
}

/// Rewrites `dir`'s `file` (results.json, sweep.json) through `edit` and its manifest to
/// match, as a forger who recomputes the hash would.
fn forge(dir: &Path, file: &str, edit: &dyn Fn(&mut serde_json::Value), version: Option<&str>) {
    let p = dir.join(file);
    let mut r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    edit(&mut r);
    let bytes = serde_json::to_vec_pretty(&r).unwrap();
    std::fs::write(&p, &bytes).unwrap();
    let mp = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&mp).unwrap()).unwrap();
    for f in m["files"].as_array_mut().unwrap() {
        if f["name"] == file {
            f["bytes"] = bytes.len().into();
            f["fnv1a"] = format!("{:016x}", fnv1a(&bytes)).into();
        }
    }
    if let Some(v) = version {
        m["sfsl"] = v.into();
    }
    std::fs::write(&mp, serde_json::to_vec_pretty(&m).unwrap()).unwrap();
}

/// `merge` checks each run's invariants even when the forger recomputed the hash, refuses
/// another version's slices, and the table's columns never run together.
#[test]
fn merge_checks_what_a_slice_claims() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let o = bin().args(["--batch", "--runs", "2", "--methods", "fsl", "--out", s(&d("good"))]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let run0 = |k: &'static str, v: serde_json::Value| -> Edit {
        Box::new(move |r: &mut serde_json::Value| r["methods"]["fsl"]["runs"][0][k] = v.clone())
    };
    let cases: Vec<(Edit, Option<&str>, &str)> = vec![
        (run0("early_failures", 999_999.into()), None, "early_failures: 999999 is more than train_failures"),
        (run0("test_failures", 4_000_000_000u64.into()), None, "test_failures: 4000000000 in 4 routes"),
        (run0("test_reached", 0.into()), None, "test_distance_cm: the mean distance of the reached routes, and 0"),
        (Box::new(|_: &mut serde_json::Value| {}), Some("9.9.9"), "written by sfsl 9.9.9, this is sfsl"),
    ];
    for (k, (edit, version, what)) in cases.into_iter().enumerate() {
        let dir = d(&format!("bad{k}"));
        let o = bin().args(["--batch", "--runs", "2", "--methods", "fsl", "--out", s(&dir)]).output().unwrap();
        assert!(o.status.success());
        forge(&dir, "results.json", &*edit, version);
        let o = bin().args(["merge", s(&dir), "--out", s(&d(&format!("m{k}")))]).output().unwrap();
        refused(&o, 2, what);
    }
    // Wide values keep a space between columns (a huge, valid Failure Rate 1).
    let o = bin()
        .args(["--batch", "--runs", "2", "--methods", "fsl", "--config", s(&write(t.path(), "c.toml", "[protocol]\nmax_steps = 1000000\nmax_episodes = 2\nsuccess_streak = 2\n[reward]\nfailure_n = 1\nnear_n = 1\n"))])
        .output()
        .unwrap();
    let table = String::from_utf8_lossy(&o.stdout);
    for line in table.lines().filter(|l| l.starts_with("FSL ")) {
        let cells: Vec<&str> = line.split("  ").filter(|c| !c.trim().is_empty()).collect();
        assert!(cells.len() >= 6, "columns ran together: {line}");
    }
}

/// Sweep slices merge only when they are one experiment's: a slice trained on another
/// arena, tested on other arenas or taught by another recording is refused, as is a
/// slice of another version. A sweep.json edited with its manifest recomputed is checked
/// before anything is drawn from it (an index past the grid, a parameter without values
/// once panicked; negative or huge means were merged; a `|` and a line break in a value
/// wrote rows into sweep.md): status 2, the field named, nothing written.
#[test]
fn merge_refuses_sweep_slices_of_other_inputs_or_forged_contents() {
    let t = tempfile::tempdir().unwrap();
    let d = |n: &str| t.path().join(n);
    let slice = |name: &str, range: &str, extra: &[&str]| {
        let mut a = vec!["sweep", "--param", "alpha0=0.2,0.8", "--methods", "sfsl", "--runs", "1"];
        a.extend(["--cell-range", range]);
        a.extend(extra);
        let out = d(name);
        a.extend(["--out", s(&out)]);
        let o = common::run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    slice("a", "0..1", &[]);
    slice("b", "1..2", &[]);
    let merge = |dirs: &[&str], out: &str| {
        let mut a = vec!["merge".to_string()];
        a.extend(dirs.iter().map(|x| d(x).display().to_string()));
        a.extend(["--out".to_string(), d(out).display().to_string()]);
        common::run(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    let o = merge(&["a", "b"], "m");
    assert!(o.status.success(), "the slices of one sweep merge: {}", stderr(&o));
    let other = [
        ("train", vec!["--arena", "arenas/narrow/training.toml"]),
        ("tests", vec!["--test-arena", "arenas/paper-length/test-1.toml"]),
        ("demos", vec!["--demos", "demos/people/hasty.csv"]),
    ];
    for (name, extra) in &other {
        slice(name, "1..2", extra);
        let o = merge(&["a", name], &format!("m-{name}"));
        refused(&o, 2, "ran on other inputs than");
        assert!(!d(&format!("m-{name}")).exists(), "{name}: a refused merge wrote");
    }
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let set = |path: &'static [&'static str], v: serde_json::Value| -> Edit {
        Box::new(move |j: &mut serde_json::Value| {
            let mut at = &mut *j;
            for k in path {
                at = match k.parse::<usize>() {
                    Ok(i) => &mut at[i],
                    Err(_) => &mut at[*k],
                };
            }
            *at = v.clone();
        })
    };
    let cases: Vec<(Edit, Option<&str>, &str)> = vec![
        (set(&["first_cell"], 7.into()), None, "cells: 1 cells from cell 7 pass the grid's 2"),
        (set(&["grid_cells"], 9.into()), None, "grid_cells: 9 is not the grid's or design's size"),
        (
            set(&["params", "0", "values"], serde_json::json!([])),
            None,
            "params[0].values: a parameter has at least one value",
        ),
        (
            set(&["cells", "0", "values"], serde_json::json!(["0.5"])),
            None,
            "cells[0].values: `0.5` is not a value of alpha0",
        ),
        (
            set(&["cells", "0", "means", "0", "1", "0"], (-3.0).into()),
            None,
            "cells[0].means.sfsl: a mean is not a finite",
        ),
        (
            set(&["cells", "0", "means", "0", "1", "1"], 1e308.into()),
            None,
            "cells[0].means.sfsl: a mean is not a finite",
        ),
        (set(&["cells", "0", "means", "0", "1"], serde_json::json!([1.0])), None, "cells[0].means.sfsl: 1 figures"),
        (set(&["methods"], serde_json::json!(["sfsl-x"])), None, "methods: "),
        (
            set(&["params", "0", "values", "0"], "0.2|\n| forged | row".into()),
            None,
            "params[0]: a `|`, line break or control character",
        ),
        (Box::new(|_: &mut serde_json::Value| {}), Some("9.9.9"), "written by sfsl 9.9.9, this is sfsl"),
    ];
    for (k, (edit, version, what)) in cases.into_iter().enumerate() {
        let dir = d(&format!("forged{k}"));
        std::fs::create_dir(&dir).unwrap();
        for (name, bytes) in common::files(&d("a")) {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
        forge(&dir, "sweep.json", &*edit, version);
        let o = common::run_within(
            bin().args(["merge", s(&dir), s(&d("b")), "--out", s(&d(&format!("fm{k}")))]),
            std::time::Duration::from_secs(60),
        );
        refused(&o, 2, what);
        assert!(stderr(&o).contains("sweep.json") || version.is_some(), "the file is named: {}", stderr(&o));
        assert!(!d(&format!("fm{k}")).exists(), "{what}: a refused merge wrote");
    }
}

/// A design stays within the Sobol generator's 2^16 points (past them points repeat
/// earlier ones), and a slice of the largest builds only its own cells (a one-cell slice
/// of a 1,000,000-point design once built all of them: 32 s and 3.9 GB).
#[test]
fn designs_stay_within_the_generator_and_a_slice_builds_only_its_cells() {
    let space = "configs/calibration-space.toml";
    let o = common::run(&["sweep", "--space", space, "--design", "65537", "--runs", "1"]);
    refused(&o, 2, "65537 is not in 1..=65536");
    let o = common::run_within(
        bin().args(["sweep", "--space", space, "--design", "65536", "--cell-range", "65535..65536"]).args([
            "--methods",
            "fsl",
            "--runs",
            "1",
        ]),
        std::time::Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| fsl.temperature")).count(),
        1,
        "{table}"
    );
    assert!(table.contains("nearest the space's target: cell 65535"), "{table}");
}

/// What a calibration or sensitivity run cannot stand behind is refused, not written:
/// a base configuration outside the space (sensitivity once moved it in and reported it
/// as the file's), a calibration none of whose finalists could run (it once wrote a
/// paper-fsl.toml the batch then refused), seeds past the largest; and no path, however
/// named, writes lines into a generated file.
#[test]
fn calibrations_refuse_what_they_cannot_stand_behind_and_paths_stay_on_their_line() {
    let t = tempfile::tempdir().unwrap();
    let one_key =
        write(t.path(), "one.toml", "[[param]]\nkey = \"robot.step_cm\"\nmin = 0.5\nmax = 2.0\nscale = \"linear\"\n");
    let outside = write(t.path(), "outside.toml", "[robot]\nstep_cm = 3.0\n");
    let sens = t.path().join("sens");
    let o = common::run(&[
        "sensitivity",
        "--space",
        s(&one_key),
        "--config",
        s(&outside),
        "--runs",
        "2",
        "--out",
        s(&sens),
    ]);
    refused(&o, 2, "--config: the base configuration's robot.step_cm = 3.0 lies outside the space's range 0.5..2");
    assert!(!sens.exists());
    let mut a = vec!["calibrate", "--space", s(&one_key), "--config", s(&outside)];
    a.extend(common::TINY_CALIBRATION);
    let cal = t.path().join("cal");
    a.extend(["--out", s(&cal)]);
    refused(&common::run(&a), 2, "lies outside the space's range");
    // No start and goal fit anywhere in the space: nothing can run.
    let far = write(t.path(), "far.toml", "[protocol]\nmin_start_goal_cm = 5000.0\n");
    let nofit = write(
        t.path(),
        "nofit.toml",
        "[[param]]\nkey = \"protocol.min_start_goal_cm\"\nmin = 5000.0\nmax = 6000.0\nscale = \"linear\"\n",
    );
    let mut a = vec!["calibrate", "--space", s(&nofit), "--config", s(&far)];
    a.extend(common::TINY_CALIBRATION);
    a.extend(["--out", s(&cal)]);
    refused(
        &common::run(&a),
        2,
        "--space: no finalist could run (0 of the 6 evaluations did; the chosen one: no start and goal 5000 cm apart",
    );
    assert!(!cal.join("paper-fsl.toml").exists(), "a calibration that ran nothing wrote a configuration");
    // Seeds past the largest.
    let top = u64::MAX.to_string();
    for args in [
        vec!["--batch", "--runs", "2", "--methods", "fsl", "--seed", &top],
        vec!["sweep", "--param", "alpha0=0.2", "--runs", "2", "--seed", &top],
        vec!["sensitivity", "--space", s(&one_key), "--runs", "2", "--seed", &top],
    ] {
        refused(&common::run(&args), 2, "--seed: 18446744073709551615 with 2 runs passes the largest seed");
    }
    // A space and a configuration whose names hold line breaks and TOML or Markdown.
    let space = t.path().join("s\n[robot]\nstep_cm = 9.0\n# x.toml");
    std::fs::copy(&one_key, &space).unwrap();
    let mut a = vec!["calibrate", "--space", s(&space)];
    a.extend(common::TINY_CALIBRATION);
    let cal = t.path().join("cal2");
    a.extend(["--out", s(&cal)]);
    let o = common::run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let toml_text = std::fs::read_to_string(cal.join("paper-fsl.toml")).unwrap();
    let header: Vec<&str> = toml_text.lines().take_while(|l| !l.is_empty()).collect();
    assert!(header.iter().all(|l| l.starts_with('#')), "{toml_text}");
    assert!(toml_text.contains("$'"), "the path is quoted as one shell word: {toml_text}");
    sfsl::config::Config::load(&cal.join("paper-fsl.toml")).unwrap();
    let report = std::fs::read_to_string(cal.join("report.md")).unwrap();
    assert!(!report.lines().any(|l| l.starts_with("[robot]") || l.starts_with("# x.toml")), "{report}");
    let config = t.path().join("c\n# injected.toml");
    std::fs::write(&config, "[robot]\nstep_cm = 1.0\n").unwrap();
    let o =
        common::run(&["sensitivity", "--space", s(&one_key), "--config", s(&config), "--runs", "2", "--out", s(&sens)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(sens.join("sensitivity.md")).unwrap();
    assert!(!md.lines().any(|l| l.starts_with("# injected")), "{md}");
    assert!(md.contains("c\\n# injected.toml"), "{md}");
    let o = common::run(&["sweep", "--param", "source=a|b.csv", "--runs", "1"]);
    refused(&o, 2, "a `|` or a control character would break sweep.md's table");
}

/// `--resume` trusts nothing in its state: the format's version, every index, the values
/// against their unit coordinates, the figures and their objective are checked (status 2
/// naming the file and field), and the noise and the finalists are run again, so a
/// made-up figure is never reported. A last line a kill cut short is dropped and the
/// calibration ends as one never stopped.
#[test]
fn a_resumed_calibration_trusts_nothing_in_its_state() {
    use sfsl::experiment::{Evaluation, Space, objective};
    let t = tempfile::tempdir().unwrap();
    let calibrate = |out: &Path, extra: &[&str]| {
        let mut a = vec!["calibrate", "--space", "configs/calibration-space.toml"];
        a.extend(common::TINY_CALIBRATION);
        a.extend(extra);
        a.extend(["--out", s(out)]);
        common::run(&a)
    };
    let whole = t.path().join("whole");
    assert!(calibrate(&whole, &[]).status.success());
    let paused = t.path().join("paused");
    let o = calibrate(&paused, &["--stop-after", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let journal = std::fs::read_to_string(paused.join("calibration.jsonl")).unwrap();
    let lines: Vec<serde_json::Value> = journal.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 5, "a header and four evaluations");
    type Edit = Box<dyn Fn(&mut Vec<serde_json::Value>)>;
    let forged_noise: Edit = Box::new(|l| {
        let mut e: Evaluation = serde_json::from_value(l[1].clone()).unwrap();
        let m = e.measured.as_mut().unwrap();
        m.ldi += 1.0;
        let space = Space::load(Path::new("configs/calibration-space.toml")).unwrap();
        e.terms = objective(m, space.goal());
        l[1] = serde_json::to_value(&e).unwrap();
    });
    let cases: Vec<(Edit, &str)> = vec![
        (Box::new(|l| l[0]["schema"] = 999.into()), "calibration.jsonl: schema: 999 is not this version's (3)"),
        (Box::new(|l| l[1]["index"] = 999.into()), "evaluations[0].index: 999 is not its place, 0"),
        (
            Box::new(|l| l[3]["values"][0] = (l[3]["values"][0].as_f64().unwrap() * 2.0).into()),
            "evaluations[2].values: not the space's values at the point's unit coordinates",
        ),
        (Box::new(|l| l[3]["measured"]["ldi"] = 1e300.into()), "evaluations[2].measured: a figure is not a finite"),
        (Box::new(|l| l[3]["measured"]["ldi"] = 12.0.into()), "evaluations[2].terms: not the objective"),
        (Box::new(|l| l[3]["unit"][0] = 7.0.into()), "evaluations[2].unit: not the point asked for"),
        (forged_noise, "evaluation 0 of the saved state is not what running it again gives"),
    ];
    for (k, (edit, what)) in cases.into_iter().enumerate() {
        let dir = t.path().join(format!("edited{k}"));
        std::fs::create_dir(&dir).unwrap();
        let mut l = lines.clone();
        edit(&mut l);
        let text: String = l.iter().map(|v| format!("{v}\n")).collect();
        std::fs::write(dir.join("calibration.jsonl"), text).unwrap();
        let o = calibrate(&dir, &["--resume"]);
        refused(&o, 2, what);
        assert!(!dir.join("paper-fsl.toml").exists(), "{what}: an edited state gave a configuration");
    }
    // A whole line that is not an evaluation, by its number.
    let dir = t.path().join("garbled");
    std::fs::create_dir(&dir).unwrap();
    let mut text: Vec<&str> = journal.lines().collect();
    text[2] = "{\"index\": oops}";
    std::fs::write(dir.join("calibration.jsonl"), text.join("\n") + "\n").unwrap();
    refused(&calibrate(&dir, &["--resume"]), 2, "calibration.jsonl:3: not an evaluation");
    // A last line cut short by a kill is dropped; the calibration ends as the whole one.
    let cut = t.path().join("cut");
    std::fs::create_dir(&cut).unwrap();
    std::fs::write(cut.join("calibration.jsonl"), &journal[..journal.len() - 40]).unwrap();
    let o = calibrate(&cut, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(common::files(&cut) == common::files(&whole), "resumed from a cut journal, the files differ");
    assert!(!cut.join("calibration.jsonl").exists(), "a finished calibration leaves no journal");
}

/// A configuration whose values are each in range but whose runs may last hours (1e5
/// episodes of 1e6 steps) is told before the work starts, with a time measured on it;
/// the defaults are not.
#[test]
fn a_run_that_may_last_hours_is_announced_with_an_estimate() {
    let t = tempfile::tempdir().unwrap();
    let long = write(t.path(), "long.toml", "[protocol]\nmax_episodes = 100000\nmax_steps = 1000000\n");
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--config", s(&long)]).output().unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("warning: a run may learn for up to 100000 episodes of 1000000 steps (100000000000 steps) if it never meets the streak: at the "), "{e}");
    assert!(e.contains("M steps/s measured now, up to ") && e.contains("lower protocol.max_episodes"), "{e}");
    let o = bin().args(["--batch", "--runs", "2", "--methods", "fsl"]).output().unwrap();
    assert!(!stderr(&o).contains("warning: a run may learn"), "{}", stderr(&o));
}

/// The batch leaves an arena of thousands of shapes to `sfsl arena check`, with a note
/// (its warning must not cost more than the runs); the check itself measures it.
#[test]
fn the_batch_leaves_huge_arenas_to_the_arena_check() {
    let t = tempfile::tempdir().unwrap();
    let mut text = String::from("size_cm = [120.0, 80.0]\n");
    for k in 0..1500 {
        let (x, y) = (2.0 + (k % 50) as f64 * 2.3, 2.0 + (k / 50) as f64 * 1.9);
        text += &format!("[[cylinder]]\ncenter_cm = [{x:.2}, {y:.2}]\nradius_cm = 0.01\n");
    }
    text += "[[route]]\nstart_cm = [10.0, 72.0]\ngoal_cm = [100.0, 72.0]\n";
    let p = write(t.path(), "many.toml", &text);
    let o = bin().args(["--batch", "--runs", "1", "--methods", "fsl", "--test-arena", s(&p)]).output().unwrap();
    let e = stderr(&o);
    assert!(e.contains("has 1500 shapes; its passages are not checked here (more than 1000)"), "{e}");
    let o = bin().args(["arena", "check", s(&p)]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("(many, 120 x 80 cm, 0 boxes, 1500 cylinders"), "{out}{}", stderr(&o));
}

/// No input of a run may lie inside its `--out`, however the paths are spelt (`..`, a
/// link): the natural next steps after a calibration (`--config D/paper-fsl.toml --out D`
/// for calibrate, the batch and a sweep; `--space D/report.md`; `--config O/results.json`)
/// once replaced or deleted their own inputs with status 0. Each is status 2 naming the
/// flag, and the directory is left as it was.
#[test]
fn an_input_inside_the_output_directory_is_refused_and_kept() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path().join("D");
    let mut a = vec!["calibrate", "--space", "configs/calibration-space.toml"];
    a.extend(common::TINY_CALIBRATION);
    a.extend(["--out", s(&d)]);
    let o = common::run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = common::files(&d);
    let config = d.join("paper-fsl.toml");
    let link = t.path().join("L");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&d, &link).unwrap();
    let dotted = d.join("new/..");
    let (c, r) = (s(&config).to_string(), d.join("report.md"));
    let mut cases: Vec<Vec<&str>> = vec![
        vec!["--batch", "--runs", "1", "--config", &c, "--out", s(&d)],
        vec!["--batch", "--runs", "1", "--config", &c, "--out", s(&dotted)],
        vec!["sweep", "--param", "alpha0=0.2", "--runs", "1", "--config", &c, "--out", s(&d)],
        vec!["calibrate", "--space", "configs/calibration-space.toml", "--budget", "3", "--config", &c, "--out", s(&d)],
        vec!["calibrate", "--space", s(&r), "--budget", "3", "--out", s(&d)],
    ];
    #[cfg(unix)]
    cases.push(vec!["--batch", "--runs", "1", "--config", &c, "--out", s(&link)]);
    for args in &cases {
        let o = common::run(args);
        refused(&o, 2, "is a directory sfsl owns and may rewrite, and it holds the input");
        assert_eq!(common::files(&d), before, "{args:?} changed the directory");
    }
    // A batch's own results.json given back to it as a configuration.
    let out = t.path().join("O");
    let o = common::run(&["--batch", "--runs", "1", "--methods", "fsl", "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kept = common::files(&out);
    let results = out.join("results.json");
    let o = common::run(&["--batch", "--runs", "1", "--config", s(&results), "--out", s(&out)]);
    refused(&o, 2, "holds the input --config");
    assert_eq!(common::files(&out), kept);
}
