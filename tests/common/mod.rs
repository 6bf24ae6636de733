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
