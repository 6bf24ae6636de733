//! Drawing cost of the workbench: a full learning frame (arena, progress, collisions,
//! rule 23's 13-line chart) on a 160 x 50 TestBackend. Target: under 2 ms a frame.

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use sfsl::config::Config;
use sfsl::experiment::Method;
use sfsl::sim::Arena;
use sfsl::tui::app::step_learning;
use sfsl::tui::{App, Setup};

fn learning_app() -> App {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = Arc::new(Config::default());
    let load = |p: &str| Arc::new(Arena::load(&root.join(p), cfg.robot.radius_cm).unwrap());
    let mut app = App::new(Setup {
        arena: load("arenas/training.toml"),
        arena_label: "arenas/training.toml".into(),
        tests: vec![load("arenas/test-1.toml"), load("arenas/test-2.toml")],
        demos_path: root.join("demos/training.csv"),
        demos_label: "demos/training.csv".into(),
        seed: 1,
        method: Method::Sfsl,
        writer: None,
        record_label: String::new(),
        existing_rows: Vec::new(),
        cfg,
    });
    app.on_key(KeyEvent::new(KeyCode::Char('l'), KeyModifiers::NONE), Instant::now());
    app.on_key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE), Instant::now());
    step_learning(app.learn.as_mut().unwrap(), 20_000, None);
    app
}

fn draw(c: &mut Criterion) {
    let app = learning_app();
    let mut terminal = Terminal::new(TestBackend::new(160, 50)).unwrap();
    c.bench_function("draw learning frame 160x50", |b| {
        b.iter(|| {
            terminal.draw(|f| f.render_widget(&app, f.area())).unwrap();
        })
    });
}

criterion_group!(ui, draw);
criterion_main!(ui);
