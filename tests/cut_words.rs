//! No text is ever cut (issue 22): every screen of the workbench, in each of its states,
//! rendered at every size from the smallest accepted (60 x 20) to 200 x 60, and no text
//! touches a panel's right border or the screen's last column. ratatui cuts a line that
//! is too long at the border, so a word that reaches the border is a word that was (or
//! could have been) cut: "step 92/30", "strea", "S_right 3". Charts, bars, the arena and
//! the braille plots may fill to the border; text keeps a space before it.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use std::time::Instant;

use sfsl::config::Config;
use sfsl::tui::{App, Screen};

mod common;

const SIZES: [(u16, u16); 5] = [(60, 20), (80, 24), (100, 30), (120, 40), (200, 60)];

fn key(app: &mut App, code: KeyCode) {
    app.on_key(KeyEvent::new(code, KeyModifiers::NONE), Instant::now());
}

/// Characters that are drawing, not text: box lines, blocks and bars, braille, the
/// arena's walls.
fn drawing(c: char) -> bool {
    matches!(c as u32, 0x2500..=0x259F | 0x2800..=0x28FF) || "#·•*+-=<>^v/\\|o".contains(c)
}

fn is_border(c: char) -> bool {
    "│┐┘┤║".contains(c)
}

/// The rows of a frame, as characters.
fn rows(t: &Terminal<TestBackend>) -> Vec<Vec<char>> {
    let b = t.backend().buffer();
    (0..b.area.height)
        .map(|y| (0..b.area.width).map(|x| b[(x, y)].symbol().chars().next().unwrap_or(' ')).collect())
        .collect()
}

/// The places where text reaches a right border (a border cell followed by the end of
/// the row or another panel's left edge) or the last column: row, column and the row.
fn cuts(t: &Terminal<TestBackend>) -> Vec<String> {
    let mut found = Vec::new();
    for (y, row) in rows(t).iter().enumerate() {
        let w = row.len();
        let mut ends: Vec<usize> = (1..w)
            .filter(|&x| is_border(row[x]) && (x + 1 == w || "┌│└├".contains(row[x + 1])))
            .map(|x| x - 1)
            .collect();
        if !is_border(row[w - 1]) {
            ends.push(w - 1);
        }
        for x in ends {
            let c = row[x];
            if c != ' ' && !drawing(c) && c != '…' {
                let text: String = row.iter().collect();
                found.push(format!("row {y}, column {x}: {}", text.trim_end()));
            }
        }
    }
    found
}

/// Every screen in its states: a name and the workbench in that state.
fn states(controllers: &std::path::Path) -> Vec<(String, App)> {
    let ws = || {
        let mut ws = common::workspace(Config::default());
        ws.controllers = controllers.to_path_buf();
        ws
    };
    let fresh = || common::app_in(ws());
    let mut out: Vec<(String, App)> = Vec::new();
    out.push(("teleop at start".into(), fresh()));
    let mut a = fresh();
    for _ in 0..60 {
        key(&mut a, KeyCode::Up);
    }
    for _ in 0..6 {
        key(&mut a, KeyCode::Left);
    }
    out.push(("teleop after a drive".into(), a));
    let mut a = fresh();
    key(&mut a, KeyCode::Char('?'));
    out.push(("help over teleop".into(), a));
    let mut a = fresh();
    key(&mut a, KeyCode::Char('l'));
    out.push(("initialisation".into(), a));
    let learn = || {
        let mut a = fresh();
        key(&mut a, KeyCode::Char('l'));
        key(&mut a, KeyCode::Enter);
        a
    };
    out.push(("learning opened".into(), learn()));
    let mut a = learn();
    a.advance_learning(2500);
    out.push(("learning after 2500 steps".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    key(&mut a, KeyCode::Char('v'));
    out.push(("learning, the chart".into(), a));
    let mut a = learn();
    while a.learning().unwrap().lead_changes().is_empty() {
        a.advance_learning(20);
    }
    out.push(("learning, ★ lost the lead".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    for _ in 0..8 {
        key(&mut a, KeyCode::Left);
    }
    assert!(a.learning().unwrap().scrubbed().is_some());
    out.push(("learning, scrubbed back".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    key(&mut a, KeyCode::Char('v'));
    for _ in 0..8 {
        key(&mut a, KeyCode::Left);
    }
    out.push(("learning, the chart scrubbed back".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    key(&mut a, KeyCode::Char('?'));
    out.push(("help over learning".into(), a));
    let mut a = learn();
    while !a.learning().unwrap().learning().done() {
        a.advance_learning(20_000);
    }
    out.push(("learning done".into(), a));
    let mut a = learn();
    while a.learning().unwrap().learning().records().is_empty() {
        a.advance_learning(1);
    }
    key(&mut a, KeyCode::Char('s'));
    out.push(("learning, saved".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    key(&mut a, KeyCode::Char('e'));
    assert_eq!(a.screen(), Screen::Test);
    out.push(("greedy test".into(), a));
    let mut a = learn();
    a.advance_learning(2500);
    key(&mut a, KeyCode::Char('s'));
    key(&mut a, KeyCode::Char('o'));
    out.push(("controller picker".into(), a));
    let compare = || {
        let mut a = fresh();
        key(&mut a, KeyCode::Char('l'));
        key(&mut a, KeyCode::Char('c'));
        assert_eq!(a.screen(), Screen::Compare);
        a
    };
    let mut a = compare();
    a.advance_compare(3000);
    out.push(("compare running".into(), a));
    let mut a = compare();
    a.advance_compare(3000);
    for _ in 0..8 {
        key(&mut a, KeyCode::Left);
    }
    out.push(("compare scrubbed back".into(), a));
    let mut a = compare();
    while a.comparison().unwrap().rows().is_none() {
        a.advance_compare(20_000);
    }
    out.push(("compare done".into(), a));
    out
}

#[test]
fn no_text_is_cut_on_any_screen_at_any_accepted_size() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (name, app) in states(&dir.path().join("controllers")) {
        for (w, h) in SIZES {
            let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
            t.draw(|f| f.render_widget(&app, f.area())).unwrap();
            for c in cuts(&t) {
                failures.push(format!("{name} at {w}x{h}, {c}"));
            }
            // The status line is a message: it is never hidden behind an ellipsis.
            let buf = t.backend().buffer();
            let status: String = (0..w).map(|x| buf[(x, h - 2)].symbol().to_string()).collect();
            if status.trim_end().ends_with('…') {
                failures.push(format!("{name} at {w}x{h}, the status line cut: {}", status.trim_end()));
            }
        }
    }
    assert!(failures.is_empty(), "{} cut texts:\n{}", failures.len(), failures.join("\n"));
}

/// The detector itself: it finds a word at a border and at the last column, and passes
/// text that keeps a space before the border, and drawing that fills to it.
#[test]
fn the_detector_finds_a_cut_and_passes_drawing() {
    use ratatui::widgets::{Block, Paragraph, Widget};
    let frame = |text: &'static str| {
        let mut t = Terminal::new(TestBackend::new(20, 3)).unwrap();
        t.draw(|f| Paragraph::new(text).block(Block::bordered()).render(f.area(), f.buffer_mut())).unwrap();
        t
    };
    assert_eq!(cuts(&frame("episode 145/500 streak")).len(), 1);
    assert!(cuts(&frame("episode 145/500")).is_empty());
    assert!(cuts(&frame("##################")).is_empty());
    let mut t = Terminal::new(TestBackend::new(10, 1)).unwrap();
    t.draw(|f| Paragraph::new("status line").render(f.area(), f.buffer_mut())).unwrap();
    assert_eq!(cuts(&t).len(), 1);
}
