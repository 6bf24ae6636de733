//! Snapshot tests of the workbench's frames (insta + ratatui's TestBackend), and the
//! bounds that keep a long live run's memory flat.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::time::Instant;

use sfsl::agent::Method;
use sfsl::config::Config;
use sfsl::demo::DemoWriter;
use sfsl::tui::HISTORY_POINTS;
use sfsl::tui::TRAIL_POINTS;
use sfsl::tui::{App, Screen};

mod common;
use common::{app_with, root};

fn app() -> App {
    app_with(Config::default(), None)
}

fn key(app: &mut App, code: KeyCode) {
    app.on_key(KeyEvent::new(code, KeyModifiers::NONE), Instant::now());
}

fn draw(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t
}

#[test]
fn teleop_at_start() {
    insta::assert_snapshot!(draw(&app(), 160, 50).backend());
}

#[test]
fn teleop_after_a_scripted_drive() {
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rec.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    for code in [KeyCode::Up, KeyCode::Up, KeyCode::Right, KeyCode::Right, KeyCode::Char(']'), KeyCode::Left] {
        key(&mut a, code);
    }
    for _ in 0..12 {
        key(&mut a, KeyCode::Up);
    }
    key(&mut a, KeyCode::Down);
    assert_eq!(a.teleop().rows().len(), 17, "five arrows, twelve Ups; Down records no row");
    assert_eq!(a.teleop().turn(), 20.0);
    insta::assert_snapshot!(draw(&a, 160, 50).backend());
}

#[test]
fn help_overlay() {
    let mut a = app();
    key(&mut a, KeyCode::Char('?'));
    assert!(a.showing_help());
    insta::assert_snapshot!(draw(&a, 120, 40).backend());
    key(&mut a, KeyCode::Esc);
    assert!(!a.showing_help() && !a.quitting());
}

#[test]
fn worth_initialisation_view() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    assert_eq!(a.screen(), Screen::Init);
    insta::assert_snapshot!(draw(&a, 160, 40).backend());
}

#[test]
fn learning_view_after_fixed_steps() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.screen(), Screen::Learn);
    a.advance_learning(4000);
    assert!(a.learning().unwrap().learning().agent().learning_steps() > 0);
    insta::assert_snapshot!(draw(&a, 160, 50).backend());
}

#[test]
fn greedy_test_view() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    a.advance_learning(2000);
    key(&mut a, KeyCode::Char('e'));
    assert_eq!(a.screen(), Screen::Test);
    assert_eq!(a.test_results().unwrap().len(), 4);
    insta::assert_snapshot!(draw(&a, 160, 50).backend());
}

#[test]
fn too_small_terminal_gets_a_message() {
    let t = draw(&app(), 50, 12);
    insta::assert_snapshot!(t.backend());
    // Growing the terminal brings the screen back.
    let big = draw(&app(), 100, 30);
    assert!(format!("{}", big.backend()).contains("teleop"));
}

#[test]
fn styled_frame() {
    // The teleop frame at 80 x 24 with its styles: robot yellow, goal green, rays red.
    let t = draw(&app(), 80, 24);
    insta::assert_debug_snapshot!(t.backend().buffer());
}

#[test]
fn switching_method_starts_a_fresh_run() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    a.advance_learning(500);
    // One `m` on a run in progress asks; another key keeps the run; `m` `m` switches.
    key(&mut a, KeyCode::Char('m'));
    assert_eq!(a.learning().unwrap().method(), Method::SFSL);
    assert!(a.status().starts_with("m again discards this run"), "{}", a.status());
    key(&mut a, KeyCode::Char('v'));
    key(&mut a, KeyCode::Char('m'));
    assert_eq!(a.learning().unwrap().method(), Method::SFSL, "the other key cancelled it");
    key(&mut a, KeyCode::Char('m'));
    let l = a.learning().unwrap();
    assert_eq!(l.method(), Method::FSL);
    assert_eq!(l.learning().agent().learning_steps(), 0);
    assert!(l.learning().agent().worths().unwrap().0.iter().flatten().all(|&w| w == 0.0));
}

#[test]
fn keys_quit() {
    let mut a = app();
    key(&mut a, KeyCode::Char('q'));
    assert!(a.quitting());
    // Esc never quits (issue 31): in teleop it says how to, elsewhere it goes back.
    let mut a = app();
    key(&mut a, KeyCode::Esc);
    assert!(!a.quitting() && a.status().starts_with("q quits (every recorded row is kept)"), "{}", a.status());
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.screen(), Screen::Learn);
    key(&mut a, KeyCode::Char('e'));
    assert_eq!(a.screen(), Screen::Test);
    key(&mut a, KeyCode::Esc);
    assert_eq!(a.screen(), Screen::Learn, "Esc on the test screen goes back to learning");
    key(&mut a, KeyCode::Esc);
    assert!(a.screen() == Screen::Teleop && !a.quitting(), "Esc on learning goes back to teleop");
    assert!(a.learning().is_some(), "the learning run is kept");
    let mut a = app();
    a.on_key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL), Instant::now());
    assert!(a.quitting());
    // A key release alone does nothing.
    let mut a = app();
    a.on_key(KeyEvent::new_with_kind(KeyCode::Char('q'), KeyModifiers::NONE, KeyEventKind::Release), Instant::now());
    assert!(!a.quitting());
}

#[test]
fn a_million_learning_steps_stay_bounded() {
    let mut cfg = Config::default();
    cfg.protocol.max_episodes = 100_000;
    cfg.protocol.success_streak = u32::MAX;
    let mut a = app_with(cfg, None);
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    let mut steps = 0;
    while steps < 1_000_000 {
        a.advance_learning(50_000);
        steps += 50_000;
        let l = a.learning().unwrap();
        assert!(l.history().len() <= HISTORY_POINTS);
        assert!(l.trail().len() <= TRAIL_POINTS);
        assert!(l.episode_failures().len() <= l.episode_failures().cap());
    }
    let l = a.learning().unwrap();
    assert!(l.learning().agent().learning_steps() > 50_000);
    assert!(l.history().len() > HISTORY_POINTS / 4);
    assert!(!l.learning().done());
    assert!(l.learning().agent().worths().unwrap().is_finite());
}

#[test]
fn the_screen_shows_what_the_batch_reports() {
    // One engine, two faces: learning seed 1 on screen gives run 1 of `--batch --seed 1`.
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    while !a.learning().unwrap().learning().done() {
        a.advance_learning(10_000);
    }
    let l = a.learning().unwrap().learning();
    let (ldi, fr1, early) = (l.ldi(), l.total_failures(), l.early_failures());
    key(&mut a, KeyCode::Char('e'));
    let t = a.test_results().unwrap();
    let test_failures: u32 = t.iter().map(|r| r.failures).sum();
    let reached = t.iter().filter(|r| r.reached).count() as u32;

    let ws = a.workspace();
    let rows = sfsl::demo::read(&root("demos/training.csv")).unwrap();
    let exp = sfsl::experiment::Experiment::new(
        ws.cfg.clone(),
        ws.arena.clone(),
        ws.tests.clone(),
        &root("demos/training.csv"),
        &rows,
    );
    let r = sfsl::experiment::run_one(&exp, Method::SFSL, 1, sfsl::experiment::Detail::SUMMARY).unwrap().summary;
    assert_eq!((Some(ldi), Some(fr1), Some(early)), (r.ldi, r.train_failures, r.early_failures));
    assert_eq!((test_failures, reached), (r.test_failures, r.test_reached));
}

#[test]
fn real_time_teleop_steers_by_held_keys_at_ten_hertz() {
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rt.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    let t0 = Instant::now();
    a.on_key(KeyEvent::new(KeyCode::Char('t'), KeyModifiers::NONE), t0);
    assert!(a.teleop().realtime());
    let ms = |n: u64| t0 + std::time::Duration::from_millis(n);
    // Left held (its repeats arrive every 30 ms) for 300 ms, then nothing.
    for k in 0..10 {
        a.on_key(KeyEvent::new_with_kind(KeyCode::Left, KeyModifiers::NONE, KeyEventKind::Repeat), ms(30 * k + 1));
        a.tick(ms(30 * k + 2));
    }
    // Ticks at 100 ms steps: a row each, straight once the key is no longer reported.
    for k in 4..8 {
        a.tick(ms(100 * k));
    }
    let rows: Vec<f64> = a.teleop().rows().iter().map(|r| r.action_deg).collect();
    assert_eq!(rows.len(), 6, "{rows:?}");
    assert!(rows[..3].iter().all(|&v| v == -15.0), "{rows:?}");
    assert_eq!(*rows.last().unwrap(), 0.0, "{rows:?}");
    // A key release (kitty protocol) stops the turn at once.
    a.on_key(KeyEvent::new(KeyCode::Right, KeyModifiers::NONE), ms(801));
    a.on_key(KeyEvent::new_with_kind(KeyCode::Right, KeyModifiers::NONE, KeyEventKind::Release), ms(802));
    a.tick(ms(900));
    assert_eq!(a.teleop().rows().last().unwrap().action_deg, 0.0);
}

/// The workbench in teleop in an empty 60 x 40 cm arena.
fn empty_arena_app() -> App {
    let mut ws = common::workspace(Config::default());
    let arena = sfsl::sim::Arena::parse(std::path::Path::new("box.toml"), "size_cm = [60.0, 40.0]\n", 3.5).unwrap();
    ws.arena = std::sync::Arc::new(arena);
    common::app_in(ws)
}

#[test]
fn teleop_never_traps_the_robot_against_a_wall_or_in_a_corner() {
    let mut a = empty_arena_app();
    // Straight on: into a wall, then along it into a corner.
    for _ in 0..200 {
        key(&mut a, KeyCode::Up);
    }
    let gap = a.teleop().env().world().gap();
    assert!(gap < 0.01, "driven against a solid: gap {gap}");
    assert!(a.status().contains("blocked") || a.status().contains("sliding"), "{}", a.status());
    let stuck = a.teleop().env().world().pose();
    // Whatever way the robot points, turning and driving on gets it free.
    for turns in 1..=8 {
        for _ in 0..turns {
            key(&mut a, KeyCode::Left);
        }
        for _ in 0..10 {
            key(&mut a, KeyCode::Up);
        }
        let p = a.teleop().env().world().pose();
        if (p.x - stuck.x).hypot(p.y - stuck.y) > 5.0 {
            return;
        }
    }
    panic!("the robot did not get away from {stuck:?}");
}

/// Straight on until the first touch; the start faces the goal, not a wall squarely.
fn drive_to_a_wall(a: &mut App) {
    let mut n = 0;
    while a.teleop().env().world().gap() > 0.01 {
        key(a, KeyCode::Up);
        n += 1;
        assert!(n < 200, "never touched a wall");
    }
}

#[test]
fn touching_a_wall_slides_along_it_and_backing_up_leaves_it() {
    let mut a = empty_arena_app();
    drive_to_a_wall(&mut a);
    let touch = a.teleop().env().world().pose();
    for _ in 0..5 {
        key(&mut a, KeyCode::Up);
    }
    let slid = a.teleop().env().world().pose();
    assert!((slid.x - touch.x).hypot(slid.y - touch.y) > 1.0, "slid along the wall: {touch:?} -> {slid:?}");
    assert!(a.teleop().env().world().gap() > -1e-3, "never into it");
    key(&mut a, KeyCode::Down);
    key(&mut a, KeyCode::Down);
    let back = a.teleop().env().world().pose();
    assert!((back.x - slid.x).hypot(back.y - slid.y) > 1.5, "backing up moved {slid:?} -> {back:?}");
}

/// ↑ ↓ ↑ ↓ against a wall: straight back slides along it and ↑ brings the robot back,
/// so ↓ at a failure (contact, or N at the threshold) also turns away from it, and a few
/// pairs get the robot clear of the wall (N below the threshold again).
#[test]
fn down_turns_away_from_a_wall_it_touches() {
    let mut a = empty_arena_app();
    drive_to_a_wall(&mut a);
    let before = a.teleop().env().world().pose().heading;
    let rows = a.teleop().rows().len();
    key(&mut a, KeyCode::Down);
    let turned = (a.teleop().env().world().pose().heading - before).abs();
    assert!((turned - 15f64.to_radians()).abs() < 1e-9, "↓ in contact turns 15°: {turned}");
    assert_eq!(a.teleop().rows().len(), rows, "↓ records no row");
    let cfg = a.workspace().cfg.reward;
    for pair in 1..=8 {
        key(&mut a, KeyCode::Up);
        let g = a.teleop().env().observation().groups;
        if !sfsl::control::reward::is_failure(&cfg, &g, false) {
            assert!(pair <= 6, "off the wall only after {pair} pairs");
            // Away from every solid, ↓ turns no more.
            let h = a.teleop().env().world().pose().heading;
            key(&mut a, KeyCode::Down);
            assert_eq!(a.teleop().env().world().pose().heading, h, "↓ in the open backs straight");
            return;
        }
        key(&mut a, KeyCode::Down);
    }
    panic!("↑ ↓ never left the wall: {:?}", a.teleop().env().observation().groups);
}

#[test]
fn real_time_teleop_stops_at_a_contact_until_the_next_arrow() {
    let dir = tempfile::tempdir().unwrap();
    let mut ws = common::workspace(Config::default());
    let arena = sfsl::sim::Arena::parse(std::path::Path::new("box.toml"), "size_cm = [60.0, 40.0]\n", 3.5).unwrap();
    ws.arena = std::sync::Arc::new(arena);
    let mut a = App::new(sfsl::tui::Setup {
        ws,
        method: Method::SFSL,
        recording: sfsl::tui::Recording::Open(Box::new(DemoWriter::create(&dir.path().join("rt.csv")).unwrap())),
        record_label: "rt.csv".into(),
        existing_rows: Vec::new(),
    });
    let t0 = Instant::now();
    a.on_key(KeyEvent::new(KeyCode::Char('t'), KeyModifiers::NONE), t0);
    let ms = |n: u64| t0 + std::time::Duration::from_millis(n);
    // No key held: real time drives straight at 10 Hz in the open and waits once near a
    // wall, recording no pair it was not steered through (issue 31).
    let mut k = 1;
    while !a.status().starts_with("near an obstacle real time waits") && k < 500 {
        a.tick(ms(100 * k));
        k += 1;
    }
    assert!(k < 500, "never came near a wall");
    let waiting = a.teleop().env().world().pose();
    a.tick(ms(100 * k + 100));
    assert_eq!(a.teleop().env().world().pose(), waiting, "it waits");
    assert!(!a.teleop().rows().is_empty() && a.teleop().avoid_rows() == 0, "rows in the open, no avoid row unsteered");
    // ↑ held (its repeats every 30 ms) drives on, into the wall.
    k += 2;
    while a.teleop().env().world().gap() > 0.01 && k < 2000 {
        a.on_key(KeyEvent::new_with_kind(KeyCode::Up, KeyModifiers::NONE, KeyEventKind::Repeat), ms(100 * k));
        a.tick(ms(100 * k + 1));
        k += 1;
    }
    assert!(k < 2000, "never reached a wall");
    let at_wall = a.teleop().env().world().pose();
    for j in 0..20 {
        a.tick(ms(100 * (k + j)));
    }
    assert_eq!(a.teleop().env().world().pose(), at_wall, "real time stopped at the contact");
    // An arrow starts it again.
    a.on_key(KeyEvent::new(KeyCode::Left, KeyModifiers::NONE), ms(100 * (k + 21)));
    a.tick(ms(100 * (k + 22)));
    assert_ne!(a.teleop().env().world().pose(), at_wall);
}

#[test]
fn a_new_recording_is_made_at_the_first_row() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("new.csv");
    let mut a = App::new(sfsl::tui::Setup {
        ws: common::workspace(Config::default()),
        method: Method::SFSL,
        recording: sfsl::tui::Recording::New(path.clone()),
        record_label: "new.csv".into(),
        existing_rows: Vec::new(),
    });
    key(&mut a, KeyCode::Char('['));
    key(&mut a, KeyCode::Char(' '));
    key(&mut a, KeyCode::Char(' '));
    assert!(!path.exists(), "no key drove the robot: no file");
    key(&mut a, KeyCode::Up);
    assert_eq!(sfsl::demo::read(&path).unwrap().len(), 1);
}

/// From teleop: `l`, then `c` (compare the method shown with FSL), run until both
/// learners are done.
fn compare_to_the_end(a: &mut App) {
    key(a, KeyCode::Char('l'));
    key(a, KeyCode::Char('c'));
    assert_eq!(a.screen(), Screen::Compare);
    let mut n = 0;
    while a.comparison().unwrap().rows().is_none() {
        a.advance_compare(20_000);
        n += 1;
        assert!(n < 500, "both learners should end");
    }
}

/// The compare screen's two rows against the batch's rows of the same seed and methods.
fn assert_rows_are_the_batchs(a: &App) {
    let rows = a.comparison().unwrap().rows().unwrap().clone();
    let ws = a.workspace();
    let demos = root("demos/training.csv");
    let exp = sfsl::experiment::Experiment::new(
        ws.cfg.clone(),
        ws.arena.clone(),
        ws.tests.clone(),
        &demos,
        &sfsl::demo::read(&demos).unwrap(),
    );
    for r in &rows {
        let s = sfsl::experiment::run_one(&exp, r.method, ws.seed, sfsl::experiment::Detail::SUMMARY).unwrap().summary;
        assert_eq!(
            (
                Some(r.ldi),
                Some(r.train_failures),
                Some(r.early_failures),
                r.test_failures,
                r.test_reached,
                r.test_routes
            ),
            (s.ldi, s.train_failures, s.early_failures, s.test_failures, s.test_reached, s.test_routes),
            "{}",
            r.method
        );
        assert_eq!(r.test_distance_cm, s.test_distance_cm);
    }
    // Each learner's records are its LDI episodes.
    let [x, y] = a.comparison().unwrap().runs();
    assert_eq!(x.learning().records().len() as u32, rows[0].ldi);
    assert_eq!(y.learning().records().len() as u32, rows[1].ldi);
}

#[test]
fn compare_mode_gives_the_batch_rows_of_both_learners() {
    let mut a = app();
    compare_to_the_end(&mut a);
    let rows = a.comparison().unwrap().rows().unwrap().clone();
    assert_eq!((rows[0].method, rows[1].method), (Method::SFSL, Method::FSL));
    assert_rows_are_the_batchs(&a);
}

/// `m` and `r` race any two methods: a race in progress is discarded only by the same key
/// twice, a fresh one at once, and the new race's rows are the batch's.
#[test]
fn compare_races_any_two_methods() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Char('c'));
    a.advance_compare(500);
    let methods = |a: &App| a.comparison().map(|c| (c.runs()[0].method(), c.runs()[1].method()));
    key(&mut a, KeyCode::Char('r'));
    assert_eq!(methods(&a), Some((Method::SFSL, Method::FSL)), "one r keeps a race in progress");
    assert!(a.status().contains("r again discards this race"), "{}", a.status());
    key(&mut a, KeyCode::Char('r'));
    let sfsl_p: Method = "sfsl-p".parse().unwrap();
    assert_eq!(methods(&a), Some((Method::SFSL, sfsl_p)), "r twice races the next method");
    // A fresh race changes at once; the left learner never races its rival's method.
    key(&mut a, KeyCode::Char('m'));
    assert_eq!(methods(&a), Some((Method::FSL, sfsl_p)));
    key(&mut a, KeyCode::Char('m'));
    let next = methods(&a).unwrap();
    assert_eq!(next.1, sfsl_p);
    assert_eq!(next.0, "sfsl-return".parse().unwrap(), "m skips the rival's own method");
    let mut n = 0;
    while a.comparison().unwrap().rows().is_none() {
        a.advance_compare(20_000);
        n += 1;
        assert!(n < 500, "both learners should end");
    }
    assert_rows_are_the_batchs(&a);
}

/// The workbench on each screen, in the state a person meets it.
fn on_screen(screen: &str) -> App {
    let mut a = app();
    match screen {
        "teleop" => {
            for code in [KeyCode::Up, KeyCode::Up, KeyCode::Right, KeyCode::Up] {
                key(&mut a, code);
            }
        }
        "init" => key(&mut a, KeyCode::Char('l')),
        "learn" | "learn-chart" => {
            key(&mut a, KeyCode::Char('l'));
            key(&mut a, KeyCode::Enter);
            a.advance_learning(4000);
            if screen == "learn-chart" {
                key(&mut a, KeyCode::Char('v'));
            }
        }
        "test" => {
            key(&mut a, KeyCode::Char('l'));
            key(&mut a, KeyCode::Enter);
            a.advance_learning(2000);
            key(&mut a, KeyCode::Char('e'));
        }
        "compare" => {
            key(&mut a, KeyCode::Char('l'));
            key(&mut a, KeyCode::Char('c'));
            a.advance_compare(3000);
        }
        other => panic!("no screen {other}"),
    }
    a
}

#[test]
fn every_screen_at_common_sizes() {
    for screen in ["teleop", "init", "learn", "learn-chart", "test", "compare"] {
        let a = on_screen(screen);
        for (w, h) in [(200, 60), (160, 50), (100, 30), (80, 24)] {
            let frame = draw(&a, w, h);
            let text = format!("{}", frame.backend());
            // The essentials at every size: the way to the key help and out.
            assert!(text.contains("? keys") && text.contains("q quit"), "{screen} {w}x{h}:\n{text}");
            if screen == "learn-chart" {
                // Every candidate has its legend entry, 0° included, at every size.
                for c in sfsl::learn::fsl::CANDIDATES {
                    assert!(text.contains(&format!("{c:>3} ──")), "{screen} {w}x{h}: no legend for {c}°\n{text}");
                }
            }
            insta::assert_snapshot!(format!("{screen}_{w}x{h}"), frame.backend());
        }
    }
}

#[test]
fn small_screens_keep_their_essentials() {
    // Teleop at 80 x 24: the recording file and the row count in the title.
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rec.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    key(&mut a, KeyCode::Up);
    let t = format!("{}", draw(&a, 80, 24).backend());
    assert!(t.contains("recording.csv") && t.contains("· 1 row "), "{t}");
    // The worth initialisation at 80 x 24 opens on rule 23, and scrolls.
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    let t = format!("{}", draw(&a, 80, 24).backend());
    assert!(t.contains("23 PNNF") && t.contains("of 24"), "{t}");
    // At 60 x 20 every candidate's column and the greedy pick stay on screen: the cells
    // become each rule's shares in per cent (a row's shares add up to about 100).
    let t = format!("{}", draw(&a, 60, 20).backend());
    assert!(t.contains("← left (−)") && t.contains(" 45 30 20 15 10  5  0  5 10 15 20 30 45 pick"), "{t}");
    let row = t.lines().find(|l| l.contains("23 PNNF")).unwrap_or_else(|| panic!("{t}"));
    let cells: Vec<u32> = row.split_whitespace().skip(3).take(13).map(|c| c.parse().unwrap_or(0)).collect();
    let sum: u32 = cells.iter().sum();
    assert!((95..=105).contains(&sum), "{row}: {cells:?}");
    for _ in 0..30 {
        key(&mut a, KeyCode::Up);
    }
    let t = format!("{}", draw(&a, 80, 24).backend());
    assert!(t.contains(" 1 NFFF") && !t.contains("23 PNNF"), "{t}");
    // Learning at 80 x 24: the plotted rule's worths and the collision counts.
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    a.advance_learning(4000);
    let t = format!("{}", draw(&a, 80, 24).backend());
    assert!(t.contains("rule 23") && t.contains("▶") && t.contains("total"), "{t}");
}

#[test]
fn a_controller_saved_with_s_resumes_exactly_and_opens_in_the_test_view() {
    let dir = tempfile::tempdir().unwrap();
    let mut ws = common::workspace(Config::default());
    ws.controllers = dir.path().join("controllers");
    let mut a = common::app_in(ws.clone());
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    // To the boundary after episode 3.
    while a.learning().unwrap().learning().records().len() < 3 {
        a.advance_learning(1);
    }
    key(&mut a, KeyCode::Char('s'));
    let file = ws.controllers.join("sfsl-seed1-episode3.toml");
    assert!(file.exists(), "{}", a.status());
    assert!(
        a.status().contains("sfsl-seed1-episode3.toml") && a.status().contains("between episodes"),
        "{}",
        a.status()
    );
    // Saving again does not overwrite.
    key(&mut a, KeyCode::Char('s'));
    assert!(ws.controllers.join("sfsl-seed1-episode3-2.toml").exists(), "{}", a.status());

    // Resumed in a new workbench, learning goes on step for step as in the first.
    let saved = sfsl::experiment::SavedController::load(&file).unwrap();
    let mut b = common::app_in(ws.clone());
    b.resume(&saved, "controllers/sfsl-seed1-episode3.toml").unwrap();
    assert_eq!(b.screen(), Screen::Learn);
    assert!(
        b.status().starts_with("resumed from controllers/sfsl-seed1-episode3.toml: SFSL after 3 episodes"),
        "{}",
        b.status()
    );
    let t = format!("{}", draw(&b, 160, 50).backend());
    assert!(t.contains("resumed from controllers/sfsl-seed1-episode3.toml") && t.contains("episode 4 / 500"), "{t}");
    // The file keeps what the screen showed: the tries, the demonstration counts, so ★.
    let (va, vb) = (a.learning().unwrap(), b.learning().unwrap());
    assert!(va.tries().rows().iter().flatten().any(|&c| c > 0));
    assert_eq!(vb.tries().rows(), va.tries().rows());
    assert_eq!(vb.demonstrations(), va.demonstrations());
    assert!(va.demonstrations().0 > 0);
    assert!(t.contains('★') && !t.contains("since the resume"), "{t}");
    // The episodes before the resume keep their failure bars (issue 31).
    assert_eq!(vb.episode_failures().items, va.episode_failures().items);
    // So do the chart, every rule's lead changes and the episodes' ends (PgUp PgDn), as the
    // file kept them: the chart thinned to its points, to 4 significant digits.
    let kept = saved.history.as_ref().expect("the workbench keeps the history");
    let (ha, hb) = (va.history(), vb.history());
    assert_eq!(hb.lines[22][0][0].0, 0.0, "the chart starts at step 0, not at the resume");
    assert!(kept.steps.len() >= 32 && kept.steps.len() <= sfsl::experiment::HISTORY_SAVED, "{}", kept.steps.len());
    for j in 0..13 {
        for &(t, v) in &hb.lines[22][j][..kept.steps.len()] {
            let (at, row) = ha.at(22, t as u64).unwrap();
            assert_eq!(at as f64, t, "rule 23, step {t}");
            assert!((row[j] - v).abs() <= 5e-4 * row[j].abs(), "rule 23, candidate {j}, step {t}: {} {v}", row[j]);
        }
    }
    let (la, lb) = (va.saved_history(), vb.saved_history());
    assert!(!la.leads.is_empty(), "no lead change in 3 episodes");
    assert_eq!((lb.leads, lb.episode_ends), (la.leads, la.episode_ends));
    assert_eq!(vb.lead_changes(), va.lead_changes());
    a.advance_learning(3000);
    b.advance_learning(3000);
    let (la, lb) = (a.learning().unwrap().learning(), b.learning().unwrap().learning());
    assert_eq!(la.records(), lb.records());
    assert_eq!(la.agent().worths(), lb.agent().worths());
    assert_eq!(la.agent().learning_steps(), lb.agent().learning_steps());

    // `o` lists both files; enter tests the selected one as `sfsl test` does.
    key(&mut b, KeyCode::Char('o'));
    let picker = b.picking().unwrap();
    assert_eq!(picker.files().len(), 2);
    insta::assert_snapshot!("controller_picker", draw(&b, 100, 30).backend());
    let chosen = picker.files()[0].clone();
    key(&mut b, KeyCode::Enter);
    assert_eq!(b.screen(), Screen::Test);
    let saved = sfsl::experiment::SavedController::load(&chosen).unwrap();
    let want = saved.test_runs(&ws.tests, &ws.cfg, &[saved.seed]).remove(0);
    let got = b.test_results().unwrap();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!((g.reached, g.failures, g.steps, g.distance_cm), (w.reached, w.failures, w.steps, w.distance_cm));
    }
    let t = format!("{}", draw(&b, 160, 50).backend());
    assert!(t.contains("sfsl-seed1-episode3"), "{t}");
    // A bad file is a message, not a crash.
    std::fs::write(ws.controllers.join("broken.toml"), "schema = 1\n").unwrap();
    key(&mut b, KeyCode::Char('o'));
    let k = b.picking().unwrap().files().iter().position(|p| p.ends_with("broken.toml")).unwrap();
    for _ in 0..k {
        key(&mut b, KeyCode::Down);
    }
    key(&mut b, KeyCode::Enter);
    assert!(b.status().starts_with("cannot open:") && b.status().contains("broken.toml"), "{}", b.status());
}

#[test]
fn the_calibrated_configuration_runs_and_the_headers_name_it() {
    let cfg = Config::load(&root("configs/paper-fsl.toml")).unwrap();
    let mut ws = common::workspace(cfg);
    ws.config_label = Some("paper-fsl.toml".into());
    let mut a = common::app_in(ws);
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.screen(), Screen::Learn);
    a.advance_learning(3000);
    let text = format!("{:?}", draw(&a, 120, 40).backend());
    assert!(text.contains("config paper-fsl.toml"), "{text}");
    // The learning run is the calibrated one: its step is the file's.
    let step = a.learning().unwrap().learning().env().world().robot().step_cm;
    assert!((step - 0.4923).abs() < 1e-3, "{step}");
    key(&mut a, KeyCode::Char('b'));
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Char('c'));
    assert_eq!(a.screen(), Screen::Compare);
    a.advance_compare(2000);
    let text = format!("{:?}", draw(&a, 120, 40).backend());
    assert!(text.contains("seed 1 · paper-fsl.toml"), "{text}");
}

/// A finished batch run's controller (issue 21, item 6): resumed in the workbench, the
/// robot stands at the next episode's drawn start (never inside an obstacle), ★ comes from
/// the file's demonstration counts, and the screen says the tries count from the resume
/// on (the batch does not count them).
#[test]
fn a_finished_batch_controller_resumes_at_a_valid_pose_with_its_favourite() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = common::run(&["--batch", "--runs", "1", "--methods", "sfsl", "--out", common::s(&out)]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let saved = sfsl::experiment::SavedController::load(&out.join("controllers/sfsl-seed1.toml")).unwrap();
    assert!(saved.ldi.is_some(), "a finished run");
    let d = saved.demonstrations.as_ref().expect("the batch keeps the demonstration counts");
    assert!(d.pairs > 0 && saved.counts().unwrap().total() > 0);
    assert!(saved.tries.is_none(), "the batch does not count tries");
    let ws = common::workspace(Config::default());
    let mut a = common::app_in(ws);
    a.resume(&saved, "out/controllers/sfsl-seed1.toml").unwrap();
    let gap = a.learning().unwrap().learning().env().world().gap();
    assert!(gap >= 0.0, "the robot overlaps a solid by {} cm", -gap);
    let t = format!("{}", draw(&a, 200, 60).backend());
    assert!(t.contains('★'), "{t}");
    assert!(t.contains("not tried since the resume"), "{t}");
    // The batch keeps no chart history: the chart starts at the resume, and says so.
    assert!(saved.history.is_none());
    let v = a.learning().unwrap();
    assert_eq!(v.history().first_step(), saved.learning_steps);
    assert!(t.contains(&format!("history from the resume at step {}", saved.learning_steps)), "{t}");
    // The resume's message, whole or in a shorter form with the same facts, never cut.
    let (e, n) = (saved.episodes, saved.learning_steps);
    for (w, h, want) in [
        (200, 60, format!("resumed from out/controllers/sfsl-seed1.toml: SFSL after {e} episodes, {n} learning steps")),
        (120, 40, format!("resumed sfsl-seed1.toml: SFSL, {e} episodes, {n} steps, learning had ended (e tests it)")),
        (80, 24, format!("resumed sfsl-seed1.toml: {e} episodes, learning had ended")),
        (60, 20, format!("resumed sfsl-seed1.toml: {e} episodes, learning had ended")),
    ] {
        let t = format!("{}", draw(&a, w, h).backend());
        let status = t.lines().nth(usize::from(h) - 2).unwrap().trim_start_matches('"');
        assert!(status.starts_with(&want) && !status.contains('…'), "{w}x{h}: {status}");
    }
}

/// Learning opens paused at episode 1 with what to watch (issue 22); space starts it; ★'s
/// lead changes are found, written in the panel and kept; ← → scrub the plotted rule's
/// history and end returns to now.
#[test]
fn learning_opens_paused_marks_the_lead_and_scrubs() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.screen(), Screen::Learn);
    assert!(a.status().starts_with("★ is the candidate the demonstrations favour"), "{}", a.status());
    assert!(a.learning().unwrap().paused());
    a.tick(Instant::now());
    assert_eq!(a.learning().unwrap().learning().agent().learning_steps(), 0, "paused: nothing learned");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("PAUSED · ×1 · space starts"), "the speed is shown while paused: {t}");
    // `f`, `+` and `-` while paused say what they did, and the badge shows it.
    key(&mut a, KeyCode::Char('f'));
    assert!(a.status().contains("once space runs") && a.status().contains("paused now"), "{}", a.status());
    key(&mut a, KeyCode::Char('f'));
    key(&mut a, KeyCode::Char('+'));
    assert_eq!(a.status(), "speed ×2 steps a frame, once space runs (paused now)");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("PAUSED · ×2 · space starts"), "{t}");
    key(&mut a, KeyCode::Char('-'));
    key(&mut a, KeyCode::Char(' '));
    a.tick(Instant::now());
    assert_eq!(a.learning().unwrap().learning().env().episode().steps, 1, "one step a frame");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("LEARNING ×1"), "the first speed is one step a frame:\n{t}");
    // ★ of rule 23 loses its lead in the first episodes (Eq. 8's small positive worths).
    let mut n = 0;
    while a.learning().unwrap().lead_changes().is_empty() {
        a.advance_learning(50);
        n += 1;
        assert!(n < 400, "★ of rule 23 never lost its lead");
    }
    let c = a.learning().unwrap().lead_changes()[0];
    assert!(c.lost && c.episode >= 1 && c.learning_step > 0, "{c:?}");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains(&format!("★ lost the lead at episode {}, step {}", c.episode, c.step)), "{t}");
    // Scrubbing back shows a past step's worths; end is now again.
    a.advance_learning(500);
    let last = a.learning().unwrap().history().last_step;
    for _ in 0..5 {
        key(&mut a, KeyCode::Left);
    }
    let at = a.learning().unwrap().scrubbed().expect("scrubbed back");
    assert!(at < last);
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains(&format!("at learning step {at} of {last}")), "{t}");
    key(&mut a, KeyCode::Right);
    assert!(a.learning().unwrap().scrubbed().unwrap() > at);
    key(&mut a, KeyCode::End);
    assert_eq!(a.learning().unwrap().scrubbed(), None);
}

/// A message stands about ten seconds of frames, then leaves the status line for the
/// help page's log (issue 22: "touching a solid" stayed after 15 steps in open space).
#[test]
fn messages_expire_to_the_log_the_help_lists() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert!(a.status().contains("watch whether it keeps the lead"));
    for _ in 0..601 {
        a.tick(Instant::now());
    }
    assert_eq!(a.status(), "", "the message expired");
    key(&mut a, KeyCode::Char('?'));
    for _ in 0..40 {
        key(&mut a, KeyCode::Down);
    }
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("last messages, newest last") && t.contains("watch whether it keeps the lead"), "{t}");
    assert!(t.contains("Failure Rate 1: the failures while learning"), "the glossary:\n{t}");
}

/// While a person drives toward an obstacle, teleop names the rule that fires and how many
/// recorded pairs count for it, the same count Fig. 5 makes of the recording (issue 22).
#[test]
fn teleop_names_the_rule_that_fires_and_its_pairs() {
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rec.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    let cfg = Config::default();
    let mut seen = None;
    for k in 0..400 {
        key(&mut a, if k % 7 == 6 { KeyCode::Right } else { KeyCode::Up });
        if let Some(f) = a.teleop().firing_rule(&cfg)
            && f.2 > 0
        {
            seen = Some(f);
            break;
        }
    }
    let (rule, _, pairs) = seen.expect("the drive reached an obstacle with pairs recorded there");
    let rows = a.teleop().rows().to_vec();
    let sup = sfsl::demo::supervision(&rows, &cfg);
    assert_eq!(pairs, sup.counts.0[rule].iter().sum::<u32>(), "rule {}", rule + 1);
    let t = format!("{}", draw(&a, 160, 50).backend());
    assert!(t.contains(&format!("rule {} (", rule + 1)) && t.contains(&format!("its pairs {pairs}")), "{t}");
    // A tall panel lists every rule's pairs so far, the firing one among them.
    let t = format!("{}", draw(&a, 200, 60).backend());
    assert!(t.contains("rule        pairs  most chosen"), "{t}");
    let row = format!(" {:>2} {:<8} {pairs:>5}", rule + 1, sfsl::control::fuzzy::short_rule(rule));
    assert!(t.contains(&row), "{row}\n{t}");
}

/// `d`'s choice of demonstrations survives `b` and `l` (issue 22): a person who chose the
/// file over the recording finds the file again.
#[test]
fn the_chosen_demonstrations_survive_teleop_and_back() {
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rec.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    // Drive until the recording holds avoid rows, so `l` would take it by default.
    let mut k = 0;
    while a.teleop().avoid_rows() == 0 {
        key(&mut a, if k % 7 == 6 { KeyCode::Right } else { KeyCode::Up });
        k += 1;
        assert!(k < 600, "no avoid row recorded");
    }
    key(&mut a, KeyCode::Char('l'));
    assert_eq!(a.init().unwrap().source(), sfsl::tui::Source::Recording);
    key(&mut a, KeyCode::Char('d'));
    assert_eq!(a.init().unwrap().source(), sfsl::tui::Source::File);
    key(&mut a, KeyCode::Char('b'));
    key(&mut a, KeyCode::Char('l'));
    assert_eq!(a.init().unwrap().source(), sfsl::tui::Source::File, "the choice stood");
}

/// The worth initialisation warns where demonstrations cannot help: the rules without a
/// pair, and those whose pairs all chose one angle (issue 22), as Fig. 5's counts say.
#[test]
fn the_initialisation_warns_where_demonstrations_cannot_help() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    let cfg = Config::default();
    let rows = sfsl::demo::read(&root("demos/training.csv")).unwrap();
    let c = sfsl::demo::supervision(&rows, &cfg).counts.0;
    let none: Vec<String> = (0..24).filter(|&i| c[i].iter().all(|&n| n == 0)).map(|i| (i + 1).to_string()).collect();
    assert!(!none.is_empty(), "the shipped file leaves a rule without a pair");
    let t = format!("{}", draw(&a, 200, 60).backend());
    let want = format!("without a pair (demonstrations cannot help there): {}", none.join(", "));
    assert!(t.contains(&want), "{want}\n{t}");
}

/// The learning screen's four moments (issue 22), each at 80 x 24 and 200 x 60: opened
/// paused, ★ just lost the lead, scrubbed back, done (and tested). From 160 x 44 the
/// screen has everything at once: the full ranked list, the chart's legend beside it, the
/// failures of each episode on axes and Table 1's rows with the paper's.
#[test]
fn learning_moments_at_80x24_and_200x60() {
    let shots = |a: &App, moment: &str| {
        for (w, h) in [(80, 24), (200, 60)] {
            insta::assert_snapshot!(format!("learning-{moment}_{w}x{h}"), draw(a, w, h).backend());
        }
    };
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    shots(&a, "opened");
    while a.learning().unwrap().lead_changes().is_empty() {
        a.advance_learning(1);
    }
    shots(&a, "lost-lead");
    a.advance_learning(400);
    for _ in 0..8 {
        key(&mut a, KeyCode::Left);
    }
    shots(&a, "scrubbed");
    key(&mut a, KeyCode::End);
    while !a.learning().unwrap().learning().done() {
        a.advance_learning(1000);
    }
    let big = format!("{}", draw(&a, 200, 60).backend());
    assert!(big.contains("e runs the greedy test"), "{big}");
    key(&mut a, KeyCode::Char('e'));
    let routes = a.test_results().unwrap().len();
    key(&mut a, KeyCode::Char('b'));
    assert_eq!(a.screen(), Screen::Learn);
    shots(&a, "done-tested");
    let big = format!("{}", draw(&a, 200, 60).backend());
    let lr = a.learning().unwrap().learning();
    // Table 1's row of this run: its LDI and Failure Rate 1, the routes the test reached.
    let row = big.lines().find(|l| l.contains("this run")).expect("Table 1's row");
    assert!(row.contains(&format!(" {} ", lr.ldi())) && row.contains(&format!(" {} ", lr.total_failures())), "{row}");
    assert!(row.contains(&format!("/{routes}")), "{row}");
    assert!(big.contains("paper SFSL   25.4") && big.contains("paper FSL    37.6"), "{big}");
    assert!(big.contains("failures (collisions) per episode") && big.contains("episode"), "{big}");
    // All 13 candidates listed, and the legend's 13 angles beside the chart.
    let listed = big.lines().filter(|l| l.contains("° ")).count();
    assert!(listed >= 13, "{listed} candidate rows:\n{big}");
    assert!(big.contains("-45 ──") && big.contains("45 ──"), "{big}");
}

/// `< >` on the worth initialisation choose the plotted rule: bold in the table, detailed
/// beside it from 160 columns, and the rule learning then plots.
#[test]
fn the_initialisation_chooses_the_rule_learning_plots() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    let t = format!("{}", draw(&a, 160, 50).backend());
    assert!(t.contains("rule 23 · Fig. 5 and Eq. 8"), "{t}");
    key(&mut a, KeyCode::Char('>'));
    let t = format!("{}", draw(&a, 160, 50).backend());
    assert!(t.contains("rule 24 · Fig. 5 and Eq. 8") && t.contains("0 pairs here"), "{t}");
    key(&mut a, KeyCode::Char('<'));
    key(&mut a, KeyCode::Char('<'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.learning().unwrap().pace().rule, 21, "rule 22 is plotted");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("rule 22 ("), "{t}");
}

/// Driving ↑ past obstacles records avoid rows that all say 0° (issue 22): once the first
/// five do, the status line and the panel say so.
#[test]
fn a_recording_of_straight_driving_near_obstacles_is_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let writer = DemoWriter::create(&dir.path().join("rec.csv")).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    let mut said = None;
    for _ in 0..2000 {
        key(&mut a, KeyCode::Up);
        if a.status().contains("avoid rows, all 0° (↑)") {
            said = Some(a.status().to_string());
            break;
        }
    }
    let said = said.expect("the warning");
    assert_eq!(a.teleop().avoid_and_straight(), (5, 5), "{said}");
    assert!(said.contains("steer ← →") && said.chars().count() < 80, "{said}");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("avoid rows 5 (all 0°: steer ← →)"), "{t}");
    // A turn near the obstacle is a pair that says something else: the mark goes.
    for _ in 0..50 {
        let (avoid, straight) = a.teleop().avoid_and_straight();
        if avoid > straight {
            break;
        }
        key(&mut a, KeyCode::Left);
    }
    let (avoid, straight) = a.teleop().avoid_and_straight();
    assert!(avoid > straight, "no turn was recorded near the obstacle: {avoid} avoid rows, {straight} straight");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(!t.contains("(all 0°: steer"), "{t}");
    // The counts kept as rows arrive are the recording's.
    let rows = a.teleop().rows();
    let scan = rows.iter().filter(|r| r.mode == sfsl::control::behaviour::Behaviour::Avoid);
    let scanned = scan.fold((0, 0), |(n, z), r| (n + 1, z + usize::from(r.action_deg == 0.0)));
    assert_eq!(a.teleop().avoid_and_straight(), scanned);
}

/// What the workbench learns from is what it saved: a person's drive, recorded to a file
/// and learned from in compare mode without leaving the workbench, gives Fig. 5's counts
/// and the compare rows that the batch gives on the saved file (a recording that rounded
/// what the learner used once moved pairs between rules and changed SFSL's LDI).
#[test]
fn compare_on_a_fresh_recording_gives_the_batch_rows_on_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("drive.csv");
    let mut a = app_with(Config::default(), Some(DemoWriter::create(&path).unwrap()));
    // Straight bursts, turns of 5° now and then, backing up from a wall.
    let mut state: u64 = 11;
    let mut next = |n: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % n
    };
    for _ in 0..120 {
        for _ in 0..5 + next(20) {
            key(&mut a, KeyCode::Up);
        }
        let turn = if next(2) == 0 { KeyCode::Left } else { KeyCode::Right };
        for _ in 0..1 + next(4) {
            key(&mut a, turn);
        }
        if next(6) == 0 {
            for _ in 0..5 {
                key(&mut a, KeyCode::Down);
            }
        }
    }
    let shown = a.teleop().rows().to_vec();
    let cfg = Config::default();
    let live = sfsl::demo::supervision(&shown, &cfg);
    assert!(live.pairs.len() >= 30, "{} pairs", live.pairs.len());
    compare_to_the_end(&mut a);
    let rows = a.comparison().unwrap().rows().unwrap().clone();
    // The file, read back as the batch reads it.
    let file = sfsl::demo::read(&path).unwrap();
    let differ = file.iter().zip(&shown).filter(|(f, s)| f != s).count();
    assert!(
        file.len() == shown.len() && differ == 0,
        "{differ} of {} rows differ from what the screen used",
        shown.len()
    );
    let saved = sfsl::demo::supervision(&file, &cfg);
    assert_eq!(saved.counts.0, live.counts.0, "Fig. 5's counts of the file are the recording's");
    let ws = a.workspace();
    let exp = sfsl::experiment::Experiment::new(cfg, ws.arena.clone(), ws.tests.clone(), &path, &file);
    for r in &rows {
        let s = sfsl::experiment::run_one(&exp, r.method, ws.seed, sfsl::experiment::Detail::SUMMARY).unwrap().summary;
        assert_eq!(
            (Some(r.ldi), Some(r.train_failures), r.test_failures, r.test_reached),
            (s.ldi, s.train_failures, s.test_failures, s.test_reached),
            "{} on the saved file",
            r.method
        );
    }
}

/// The recording is judged as teaching over all its rows, not only the first five (issue
/// 31): a drive of mostly straight-on avoid rows, with a turn now and then, is warned of
/// on the status line once and in the panel while it holds, after 50 avoid rows and
/// after 500, and the judgement is the whole recording's (the batch's on the file).
#[test]
fn a_poor_recording_is_warned_of_at_any_length() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.csv");
    let writer = DemoWriter::create(&path).unwrap();
    let mut a = app_with(Config::default(), Some(writer));
    let mut told = Vec::new();
    let mut seen_at = Vec::new();
    for k in 0..60_000 {
        // Mostly ↑, a turn one press in five: a newcomer's driving.
        key(&mut a, if k % 5 == 4 { KeyCode::Left } else { KeyCode::Up });
        if a.status().starts_with("teaching: ") && !told.contains(&a.status().to_string()) {
            told.push(a.status().to_string());
        }
        let avoid = a.teleop().avoid_rows();
        if (avoid == 50 || avoid == 500) && !seen_at.contains(&avoid) {
            seen_at.push(avoid);
            let t = format!("{}", draw(&a, 120, 40).backend());
            assert!(
                t.contains("⚠ ") && t.contains(&format!("of the {avoid} avoid pairs")),
                "after {avoid} avoid rows: {t}"
            );
        }
        if avoid >= 500 {
            break;
        }
    }
    assert_eq!(seen_at, [50, 500], "the drive did not reach 500 avoid rows");
    // The poor recording's teleop as a person meets it: the warning at every size, the
    // coverage map where it fits.
    for (w, h) in [(60, 20), (80, 24), (120, 40), (200, 60)] {
        insta::assert_snapshot!(format!("teleop-poor-recording_{w}x{h}"), draw(&a, w, h).backend());
    }
    assert!(told.iter().any(|s| s.contains("of avoid pairs go straight on: turn away")), "{told:?}");
    assert!(told.iter().all(|s| s.chars().count() <= 60), "a status line fits 60 columns: {told:?}");
    assert_eq!(told.len(), told.iter().collect::<std::collections::HashSet<_>>().len(), "each fault told once");
    let q = a.teleop().quality().clone();
    let rows = sfsl::demo::read(&path).unwrap();
    let cfg = Config::default();
    assert_eq!(q.faults(), sfsl::demo::quality::Quality::of(&rows, &cfg).faults(), "the file is judged as the screen");
    assert_eq!(q.pairs, rows.iter().filter(|r| r.mode == sfsl::control::behaviour::Behaviour::Avoid).count());
}

/// `c` in teleop judges the recording as a controller on its own (issue 31): the routes
/// and Failure Rate 2 it prints are the batch's on the saved file
/// (`sfsl --batch --demos FILE`, whose line "as a controller on their own" tests `init`
/// over the same 30 runs), and the panel keeps the verdict, saying when rows came after.
#[test]
fn c_judges_the_recording_as_the_batch_judges_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.csv");
    let mut a = app_with(Config::default(), Some(DemoWriter::create(&path).unwrap()));
    key(&mut a, KeyCode::Char('c'));
    assert!(a.status().starts_with("no avoid rows yet"), "{}", a.status());
    // A drive that turns away from what it meets: ↑ in the open, ← near obstacles.
    for _ in 0..1500 {
        let near = a.teleop().env().observation().behaviour == sfsl::control::behaviour::Behaviour::Avoid;
        key(&mut a, if near { KeyCode::Left } else { KeyCode::Up });
    }
    assert!(a.teleop().avoid_rows() >= 20, "{} avoid rows", a.teleop().avoid_rows());
    key(&mut a, KeyCode::Char('c'));
    let said = a.status().to_string();
    let words = said.strip_prefix("as a controller: ").unwrap_or_else(|| panic!("{said}"));
    assert!(words.starts_with("init reaches ") && words.contains(" / 4 routes with Failure Rate 2 "), "{said}");
    let o = common::run(&["--batch", "--demos", path.to_str().unwrap(), "--methods", "sfsl", "--runs", "30"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let line = out.lines().find(|l| l.contains("as a controller on their own")).unwrap_or_else(|| panic!("{out}"));
    assert!(line.contains(words), "the screen: {words}\nthe batch: {line}");
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("as a controller:"), "{t}");
    key(&mut a, KeyCode::Up);
    let t = format!("{}", draw(&a, 200, 60).backend());
    assert!(t.contains("ago: c again)") && t.contains("(1 row"), "{t}");
}

/// A learning run in progress is not discarded by one key (issue 31): `b`, `l`, Enter
/// asks first; any other key keeps the run, a second Enter starts afresh.
#[test]
fn enter_asks_before_discarding_a_run_in_progress() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    a.advance_learning(3000);
    let episode = a.learning().unwrap().learning().episode_number();
    assert!(episode > 1, "the run went on: episode {episode}");
    key(&mut a, KeyCode::Char('b'));
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    assert!(a.status().starts_with("Enter again discards the SFSL run at episode"), "{}", a.status());
    assert_eq!(a.learning().unwrap().learning().episode_number(), episode, "kept");
    key(&mut a, KeyCode::Char('>'));
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.learning().unwrap().learning().episode_number(), episode, "another key cancelled: Enter asks again");
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.screen(), Screen::Learn);
    assert_eq!(a.learning().unwrap().learning().episode_number(), 1, "the second Enter starts afresh");
}

/// Teleop counts failures by learning's rule (issue 31): a contact, or Eq. 11's N at the
/// threshold. A careful driver once saw "failures 0" beside side readings that learning
/// counts as failures; now the panel's count is at least the readings' in the recorded
/// rows (each row holds what the step before it led to), and at most those plus the
/// contacts, and the panel shows N against the threshold.
#[test]
fn teleop_counts_failures_as_learning_does() {
    use sfsl::control::reward::closeness;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rec.csv");
    let mut a = app_with(Config::default(), Some(DemoWriter::create(&path).unwrap()));
    for k in 0..1200 {
        key(&mut a, if k % 7 == 6 { KeyCode::Right } else { KeyCode::Up });
    }
    let (failures, contacts) = a.teleop().failures_and_contacts();
    let rows = sfsl::demo::read(&path).unwrap();
    let threshold = Config::default().reward.failure_n;
    let by_reading = rows.windows(2).filter(|w| closeness(&w[1].groups) >= threshold).count() as u32;
    assert!(by_reading > 0, "the drive never came near a solid");
    assert!(
        failures >= by_reading && failures <= by_reading + 1 + contacts,
        "{failures} failures, {by_reading} by the readings, {contacts} contacts"
    );
    assert!(
        failures > contacts,
        "readings past the threshold without a contact count too: {failures} against {contacts}"
    );
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("N (Eq. 11, sides x4) ") && t.contains(&format!("failures (Eq. 11) {failures}")), "{t}");
}

/// Scrubbing reaches any moment in a few keys (issue 31): Home the first step kept,
/// PgUp PgDn by episode, `[` `]` the lead changes, End now; the list's header names the
/// step shown instead of "now".
#[test]
fn scrubbing_jumps_by_episode_and_lead_change() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    while a.learning().unwrap().lead_changes().is_empty() || a.learning().unwrap().learning().records().len() < 3 {
        a.advance_learning(200);
    }
    a.advance_learning(500);
    let l = a.learning().unwrap();
    let now = l.learning().agent().learning_steps();
    let change = l.lead_changes().last().unwrap().learning_step;
    key(&mut a, KeyCode::Char('['));
    assert_eq!(a.learning().unwrap().scrubbed(), Some(change), "[ jumps to the last lead change");
    let t = format!("{}", draw(&a, 160, 50).backend());
    assert!(t.contains(&format!("@{change}")) && t.contains(&format!("at learning step {change} of")), "{t}");
    key(&mut a, KeyCode::End);
    assert_eq!(a.learning().unwrap().scrubbed(), None);
    key(&mut a, KeyCode::PageUp);
    let first = a.learning().unwrap().scrubbed().expect("PgUp goes an episode back");
    assert!(first < now);
    key(&mut a, KeyCode::PageUp);
    let second = a.learning().unwrap().scrubbed().unwrap();
    assert!(second < first, "{second} then {first}");
    key(&mut a, KeyCode::PageDown);
    assert_eq!(a.learning().unwrap().scrubbed(), Some(first), "PgDn comes back an episode");
    key(&mut a, KeyCode::Home);
    let start = a.learning().unwrap().scrubbed().unwrap();
    assert!(start <= second, "Home is the first step kept: {start}");
    key(&mut a, KeyCode::End);
    let t = format!("{}", draw(&a, 160, 50).backend());
    assert!(!t.contains("at learning step"), "{t}");
}

/// Learning shows whether it kept the teaching (issue 31): Table 1's panel has the
/// demonstrations alone as a controller (the batch's `init`, tested on the same routes
/// and seed as `e`), and after `e` the status line says whether the learned worths beat,
/// match or fall short of it.
#[test]
fn learning_says_whether_it_kept_the_teaching() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    let teacher = a.learning().unwrap().teacher().cloned().expect("SFSL learns from demonstrations");
    // The teacher row is the init method's greedy test with the workbench's seed.
    let ws = common::workspace(Config::default());
    let rows = sfsl::demo::read(&ws.demos_path).unwrap();
    let sup = sfsl::demo::supervision(&rows, &ws.cfg);
    let init = sfsl::experiment::initial_agent(Method::INIT, &sup, &ws.cfg, ws.seed);
    let r = sfsl::experiment::run_tests(&ws.tests, &ws.cfg, init.as_ref(), ws.seed);
    assert_eq!(teacher, sfsl::experiment::TestSummary::of(&r));
    let t = format!("{}", draw(&a, 200, 60).backend());
    assert!(t.contains(" teacher ") && t.contains(&format!("{}/{}", teacher.reached, teacher.routes)), "{t}");
    a.advance_learning(20_000);
    key(&mut a, KeyCode::Char('e'));
    let said = a.status().to_string();
    assert!(
        ["learning beats the teacher", "learning matches the teacher", "learning falls short of the teacher"]
            .iter()
            .any(|v| said.starts_with(v)),
        "{said}"
    );
    assert!(said.contains(&format!("against its {}/{} with {}", teacher.reached, teacher.routes, teacher.failures)));
    // FSL learns from nothing: no teacher row.
    let mut f = app();
    key(&mut f, KeyCode::Char('l'));
    while f.init().unwrap().method() != Method::FSL {
        key(&mut f, KeyCode::Char('m'));
    }
    key(&mut f, KeyCode::Enter);
    assert_eq!(f.learning().unwrap().method(), Method::FSL);
    assert!(f.learning().unwrap().teacher().is_none());
}

/// Compare at 120 x 40 (issue 31) draws the two live arenas and the chart's legend, and
/// a badge says the race is running (it opens running, unlike learning) or paused.
#[test]
fn compare_at_120_by_40_has_its_arenas_legend_and_badge() {
    let mut a = app();
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Char('c'));
    a.advance_compare(3000);
    let t = format!("{}", draw(&a, 120, 40).backend());
    let top: Vec<&str> = t.lines().take(12).collect();
    assert!(top.iter().filter(|l| l.contains("####")).count() >= 2, "no live arena in the top panels:\n{t}");
    assert!(t.contains("RUNNING ×1"), "{t}");
    let chart_rows: Vec<&str> = t.lines().take(16).collect();
    assert!(chart_rows.iter().any(|l| l.contains("SFSL")) && chart_rows.iter().any(|l| l.contains("FSL")), "{t}");
    // The legend: a method's name inside the chart panel, the right third.
    assert!(
        chart_rows.iter().skip(1).any(|l| l.chars().skip(80).collect::<String>().contains("FSL")),
        "no legend in the chart:\n{t}"
    );
    insta::assert_snapshot!("compare-running_120x40", draw(&a, 120, 40).backend());
    key(&mut a, KeyCode::Char(' '));
    let t = format!("{}", draw(&a, 120, 40).backend());
    assert!(t.contains("PAUSED · ×1 · space runs"), "{t}");
}

/// Guided demonstration (issue 31): `g` places the robot where a rule with no pair yet
/// fires most, and one steer there gives that rule its first pair; the coverage fills.
#[test]
fn g_places_the_robot_where_an_uncovered_rule_fires() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = app_with(Config::default(), Some(DemoWriter::create(&dir.path().join("g.csv")).unwrap()));
    let cfg = Config::default();
    let mut filled = Vec::new();
    for _ in 0..5 {
        key(&mut a, KeyCode::Char('g'));
        let said = a.status().to_string();
        assert!(said.starts_with("g: rule ") && said.contains("no pair yet") && said.chars().count() <= 60, "{said}");
        let rule: usize = said.split_whitespace().nth(2).unwrap().parse().unwrap();
        let (firing, _, pairs) = a.teleop().firing_rule(&cfg).expect("placed where avoidance fires");
        assert_eq!((firing + 1, pairs), (rule, 0), "{said}");
        key(&mut a, KeyCode::Left);
        filled.push(rule);
    }
    // Each g chose another rule: the one before got its pair.
    let mut distinct = filled.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), filled.len(), "{filled:?}");
    let t = format!("{}", draw(&a, 200, 60).backend());
    assert!(t.contains("g fill a gap"), "{t}");
}

/// The routes table with arena names longer than the shipped ones (the paper-scale test
/// arenas, "scale-test-1"): at 120 x 40 and 80 x 24 each row has its whole name and its
/// distance with the unit, none cut; at 60 x 20 the names keep their distinct ends.
#[test]
fn the_routes_table_fits_long_arena_names() {
    let mut ws = common::workspace(Config::default());
    let load = |p: &str| std::sync::Arc::new(sfsl::sim::Arena::load(&root(p), ws.cfg.robot.radius_cm).unwrap());
    ws.tests = vec![load("arenas/paper-scale/test-1.toml"), load("arenas/paper-scale/test-2.toml")];
    let mut a = common::app_in(ws);
    key(&mut a, KeyCode::Char('l'));
    key(&mut a, KeyCode::Enter);
    a.advance_learning(2000);
    key(&mut a, KeyCode::Char('e'));
    assert_eq!(a.screen(), Screen::Test);
    for (w, h) in [(120, 40), (80, 24)] {
        let text = format!("{}", draw(&a, w, h).backend());
        let rows: Vec<&str> =
            text.lines().filter(|l| l.contains("scale-test-")).filter(|l| l.contains(" cm")).collect();
        assert_eq!(rows.len(), 4, "{w}x{h}:\n{text}");
        assert!(rows.iter().all(|r| !r.contains('…')), "{w}x{h}:\n{text}");
    }
    let small = format!("{}", draw(&a, 60, 20).backend());
    assert!(small.contains(" test-1  1") && small.contains(" test-2  2"), "{small}");
    assert!(!small.contains('…'), "{small}");
}
