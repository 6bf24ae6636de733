//! What the tests and benchmarks share: the binary run from the repository's root, and
//! the shipped arenas and demonstrations opened the way `sfsl` opens them, with labels
//! that do not depend on the machine.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

use sfsl::agent::Method;
use sfsl::config::Config;
use sfsl::demo::DemoWriter;
use sfsl::sim::Arena;
use sfsl::tui::Recording;
use sfsl::tui::{App, Setup, Workspace};

/// The `sfsl` binary, run from the repository's root (where `arenas/` and `demos/` are).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sfsl"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// The files of a directory (not its subdirectories), by name with their bytes, sorted.
pub fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

/// What a run wrote on stderr.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts status `code`, no panic, and a message naming `what`.
pub fn refused(o: &Output, code: i32, what: &str) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert!(e.contains(what), "expected {what:?} in: {e}");
}

/// Runs the binary with `args` and returns what it did.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

pub fn root(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The shipped arenas and demonstrations, seed 1.
pub fn workspace(cfg: Config) -> Workspace {
    let load = |p: &str| Arc::new(Arena::load(&root(p), cfg.robot.radius_cm).unwrap());
    Workspace {
        arena: load("arenas/training.toml"),
        arena_label: "arenas/training.toml".into(),
        tests: vec![load("arenas/test-1.toml"), load("arenas/test-2.toml")],
        demos_path: root("demos/training.csv"),
        demos_label: "demos/training.csv".into(),
        seed: 1,
        config_label: None,
        controllers: "controllers".into(),
        cfg,
    }
}

/// The workbench of `ws` in teleop, SFSL, not recording.
pub fn app_in(ws: Workspace) -> App {
    App::new(Setup {
        ws,
        method: Method::SFSL,
        recording: Recording::Off,
        record_label: String::new(),
        existing_rows: Vec::new(),
    })
}

/// The workbench in teleop, recording through `writer` (shown as demos/recording.csv).
pub fn app_with(cfg: Config, writer: Option<DemoWriter>) -> App {
    App::new(Setup {
        ws: workspace(cfg),
        method: Method::SFSL,
        recording: writer.map_or(Recording::Off, |w| Recording::Open(Box::new(w))),
        record_label: "demos/recording.csv".into(),
        existing_rows: Vec::new(),
    })
}

/// Whether the tests run under CI: `CI` set and not empty, `0` or `false` (`.ci/run`
/// exports `CI=true`).
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

/// Whether a tool a test needs is here. When it is missing, a test under CI fails naming
/// it (a gate that passes by skipping checks nothing), and elsewhere the test says it is
/// skipped and why, and returns.
pub fn have(tool: &str, present: bool) -> bool {
    if present {
        return true;
    }
    assert!(!under_ci(), "{tool} is missing: CI needs it (.ci/run installs it)");
    // Written to the process's stderr, not through `eprintln!`, which the test harness
    // captures and hides for a test that passes.
    let _ = std::io::Write::write_all(
        &mut std::io::stderr(),
        format!("SKIPPED: {tool} is missing on this machine (under CI this test fails)\n").as_bytes(),
    );
    false
}

/// Runs `cmd` to its end, its output captured; a run that takes longer than `limit` is
/// killed and the test fails saying so (a hang guard, never a measure of speed).
pub fn run_within(cmd: &mut Command, limit: std::time::Duration) -> Output {
    use std::process::Stdio;
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("the binary starts");
    // The pipes are drained on threads, so a chatty child never blocks on a full pipe.
    let mut out = child.stdout.take().expect("stdout is piped");
    let mut err = child.stderr.take().expect("stderr is piped");
    let o = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).map(|_| v)
    });
    let e = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).map(|_| v)
    });
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("the child can be waited for") {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} ran longer than {limit:?}: killed (a hang, or work done before a check)");
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    Output {
        status,
        stdout: o.join().expect("stdout reader").expect("stdout read"),
        stderr: e.join().expect("stderr reader").expect("stderr read"),
    }
}

/// Whether `SFSL_BLESS=1` asks a golden test to rewrite its files. Anything else (unset,
/// `0`, `yes`) leaves them to be compared; blessing under CI is refused, since a run that
/// rewrites what it checks passes whatever the code does.
pub fn bless() -> bool {
    let asked = std::env::var("SFSL_BLESS").is_ok_and(|v| v == "1");
    assert!(!(asked && under_ci()), "SFSL_BLESS=1 under CI: golden files are blessed by hand, never by CI");
    asked
}

/// The shipped inputs of `--batch` (the training arena, the default test arenas, each
/// run's own demonstrations), loaded as the binary loads them.
pub fn shipped_inputs() -> sfsl::experiment::Inputs {
    let src = sfsl::experiment::Sources {
        train: root("arenas/training.toml"),
        tests: vec![],
        demos: None,
        config: None,
        no_noise: false,
    };
    sfsl::experiment::Inputs::load(&src, true).unwrap()
}

/// The smallest calibration that runs every phase (3 search evaluations of 1 run, 2 noise
/// blocks, 1 finalist re-evaluated once): flags after `calibrate --space S`.
pub const TINY_CALIBRATION: [&str; 10] =
    ["--budget", "3", "--runs", "1", "--noise-blocks", "2", "--finalists", "1", "--final-factor", "1"];
