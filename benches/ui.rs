//! Drawing cost of the workbench: a full learning frame on a 160 x 50 TestBackend, the big
//! layout (arena, failures per episode, Table 1, progress, rule 23's 13 candidates and
//! their 13-line chart). Target: under 2 ms a frame.

use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::time::Instant;

use sfsl::config::Config;
use sfsl::tui::App;

#[path = "../tests/common/mod.rs"]
mod common;

fn learning_app() -> App {
    let mut app = common::app_with(Config::default(), None);
    app.on_key(KeyEvent::new(KeyCode::Char('l'), KeyModifiers::NONE), Instant::now());
    app.on_key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE), Instant::now());
    app.advance_learning(20_000);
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
