//! End to end: the real binary in a real terminal (tmux), driven by keys as a person
//! would. `.ci/run` installs tmux and exports `CI=true`; without tmux these tests fail
//! under CI, naming it, and are skipped with a message elsewhere.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn has_tmux() -> bool {
    Command::new("tmux").arg("-V").output().is_ok_and(|o| o.status.success())
}

struct Session {
    name: String,
}

/// `tmux new-session ...`. The tests run in parallel, and when no tmux server is running
/// two of them starting one at the same moment can both fail to reach it: a failed start
/// is tried again a few times before it counts.
fn new_session(args: &[&str]) {
    for attempt in 0..6 {
        let ok = Command::new("tmux").args(args).env("TERM", "xterm-256color").status().unwrap().success();
        if ok {
            return;
        }
        std::thread::sleep(Duration::from_millis(150 * (attempt + 1)));
    }
    panic!("tmux new-session failed six times: {args:?}");
}

impl Session {
    /// Starts `args` in a new detached tmux session of 160 x 50 (None without tmux).
    fn start(tag: &str, args: &[&str]) -> Option<Session> {
        Session::sized(tag, args, 160, 50)
    }

    /// Starts `args` in a new detached tmux session of `w` x `h`.
    fn sized(tag: &str, args: &[&str], w: u16, h: u16) -> Option<Session> {
        if !common::have("tmux", has_tmux()) {
            return None;
        }
        let name = format!("sfsl-{tag}-{}", std::process::id());
        let bin = env!("CARGO_BIN_EXE_sfsl");
        let cmd = format!("cd {} && exec {} {}", env!("CARGO_MANIFEST_DIR"), bin, args.join(" "));
        let (w, h) = (w.to_string(), h.to_string());
        new_session(&["new-session", "-d", "-s", &name, "-x", &w, "-y", &h, &cmd]);
        Some(Session { name })
    }

    /// Starts a shell command (in the checkout) in a new detached session.
    fn shell(tag: &str, script: &str) -> Option<Session> {
        if !common::have("tmux", has_tmux()) {
            return None;
        }
        let name = format!("sfsl-{tag}-{}", std::process::id());
        let cmd = format!("cd {} && {script}", env!("CARGO_MANIFEST_DIR"));
        new_session(&["new-session", "-d", "-s", &name, "-x", "160", "-y", "50", &cmd]);
        Some(Session { name })
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", &self.name];
        args.extend_from_slice(keys);
        assert!(Command::new("tmux").args(&args).status().unwrap().success());
    }

    fn screen(&self) -> String {
        let o = Command::new("tmux").args(["capture-pane", "-p", "-t", &self.name]).output().unwrap();
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    /// Waits until the screen satisfies `f` (up to 15 s), returning it.
    fn wait_for(&self, what: &str, f: impl Fn(&str) -> bool) -> String {
        let t = Instant::now();
        loop {
            let s = self.screen();
            if f(&s) {
                return s;
            }
            assert!(t.elapsed() < Duration::from_secs(15), "timed out waiting for {what}; screen:\n{s}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn alive(&self) -> bool {
        Command::new("tmux").args(["has-session", "-t", &self.name]).output().is_ok_and(|o| o.status.success())
    }

    fn wait_exit(&self) {
        let t = Instant::now();
        while self.alive() {
            assert!(t.elapsed() < Duration::from_secs(10), "the program did not exit");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The pid of the program in the session's pane.
    fn pid(&self) -> u32 {
        let o = Command::new("tmux").args(["display-message", "-p", "-t", &self.name, "#{pane_pid}"]).output().unwrap();
        String::from_utf8_lossy(&o.stdout).trim().parse().unwrap()
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let _ = Command::new("tmux").args(["kill-session", "-t", &self.name]).output();
    }
}

/// Teleop at 120 x 40 recording to a new file in a temporary directory (kept while the
/// directory lives), on its first screen; None without tmux.
fn recording(tag: &str) -> Option<(tempfile::TempDir, std::path::PathBuf, Session)> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(format!("{tag}.csv"));
    let s = Session::sized(tag, &["teleop", "--out", out.to_str().unwrap()], 120, 40)?;
    s.wait_for("the teleop screen", |t| t.contains("0 rows"));
    Some((dir, out, s))
}

fn rows_shown(screen: &str) -> Option<usize> {
    let i = screen.find(" rows ─").or_else(|| screen.find(" row ─"))?;
    screen[..i].rsplit(' ').next()?.parse().ok()
}

#[test]
fn arrow_keys_record_one_row_each() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rec.csv");
    let Some(s) = Session::start("rec", &["teleop", "--out", out.to_str().unwrap()]) else { return };
    s.wait_for("the teleop screen", |t| t.contains("teleop") && t.contains("0 rows"));
    let mut sent = 0;
    for chunk in [&["Up", "Up", "Up", "Left", "Left"][..], &["Right", "Up", "Up", "Right", "Up"][..], &["Up"; 7][..]] {
        s.keys(chunk);
        sent += chunk.len();
    }
    // Down and the turn-size keys record nothing.
    s.keys(&["Down", "]", "["]);
    let screen = s.wait_for("all rows", |t| rows_shown(t) == Some(sent));
    assert!(screen.contains("robot"));
    s.keys(&["q"]);
    s.wait_exit();
    let rows = sfsl::demo::read(&out).unwrap();
    assert_eq!(rows.len(), sent);
    assert_eq!(rows.iter().filter(|r| r.action_deg == 0.0).count(), 13);
    assert_eq!(rows.iter().filter(|r| r.action_deg == -15.0).count(), 2);
    assert_eq!(rows.iter().filter(|r| r.action_deg == 15.0).count(), 2);
}

#[test]
fn live_learning_shows_rule_23_and_counts_that_change() {
    let Some(s) = Session::start("learn", &["train", "--seed", "3"]) else { return };
    let first = s.wait_for("the learning screen", |t| t.contains("rule 23 (θ Pos, front Near, right Near, left Far)"));
    assert!(
        first.contains("failures (collisions)") && first.contains("total") && first.contains("first 10"),
        "{first}"
    );
    assert!(first.contains("▶") && first.contains("tried") && first.contains("demo"), "the ranked list:\n{first}");
    let steps = |t: &str| -> Option<u64> {
        let i = t.find("learning steps ")?;
        t[i + 15..].split_whitespace().next()?.parse().ok()
    };
    let a = steps(&first).expect("learning steps shown");
    // Learning opens paused, saying what to watch; space starts it.
    assert!(
        first.contains("PAUSED · ×1 · space starts") && first.contains("watch whether it keeps the lead"),
        "{first}"
    );
    s.keys(&["Space"]);
    let later = s.wait_for("learning to advance", |t| steps(t).is_some_and(|b| b > a + 100));
    let total = |t: &str| -> Option<u64> {
        let i = t.find("total ")?;
        t[i + 6..].split_whitespace().next()?.parse().ok()
    };
    // Collisions accumulate as FSL explores.
    s.wait_for("collisions to be counted", |t| total(t).is_some_and(|n| n > 0));
    s.keys(&["v"]);
    s.wait_for("the 13-line chart and its legend", |t| t.contains("-45 ──") && t.contains("45 ──"));
    s.keys(&[">"]);
    s.wait_for("rule 24", |t| t.contains("rule 24 ("));
    s.keys(&["q"]);
    s.wait_exit();
    assert_ne!(first, later);
}

#[test]
fn killed_mid_teleop_loses_no_shown_row() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("killed.csv");
    let Some(s) = Session::start("kill", &["teleop", "--out", out.to_str().unwrap()]) else { return };
    s.wait_for("the teleop screen", |t| t.contains("0 rows"));
    s.keys(&["Up"; 9]);
    s.keys(&["Left", "Left", "Up"]);
    let screen = s.wait_for("12 rows", |t| rows_shown(t) == Some(12));
    let shown = rows_shown(&screen).unwrap();
    let pid = s.pid();
    assert!(Command::new("kill").args(["-KILL", &pid.to_string()]).status().unwrap().success());
    let t = Instant::now();
    while Path::new(&format!("/proc/{pid}")).exists() && t.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let rows = sfsl::demo::read(&out).expect("the file still parses");
    assert!(rows.len() >= shown, "{} rows in the file, {shown} shown", rows.len());
}

#[test]
fn a_second_teleop_on_the_same_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("G.csv");
    let o = out.to_str().unwrap();
    let Some(a) = Session::start("lock-a", &["teleop", "--out", o]) else { return };
    a.wait_for("the first teleop", |t| t.contains("0 rows"));
    a.keys(&["Up", "Up", "Up"]);
    a.wait_for("three rows", |t| rows_shown(t) == Some(3));
    let bin = env!("CARGO_BIN_EXE_sfsl");
    let b = Session::shell("lock-b", &format!("{bin} teleop --out {o}; echo EXIT=$?; sleep 30")).unwrap();
    let screen = b.wait_for("the second teleop's refusal", |t| t.contains("EXIT="));
    assert!(screen.contains("is being recorded by another sfsl") && screen.contains("G.csv"), "{screen}");
    assert!(screen.contains("EXIT=2"), "{screen}");
    a.keys(&["Up", "Up"]);
    a.wait_for("five rows", |t| rows_shown(t) == Some(5));
    a.keys(&["q"]);
    a.wait_exit();
    let rows = sfsl::demo::read(&out).unwrap();
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    assert_eq!(t, vec![0.0, 1.0, 2.0, 3.0, 4.0], "no row lost or repeated");
    // Once the first has quit, a second recording appends to it.
    let Some(c) = Session::start("lock-c", &["teleop", "--out", o]) else { return };
    c.wait_for("the appending teleop", |t| t.contains("5 rows"));
    c.keys(&["q"]);
    c.wait_exit();
}

#[test]
fn every_screen_keeps_its_essentials_at_80_by_24() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("small.csv");
    let Some(s) = Session::sized("small", &["teleop", "--out", out.to_str().unwrap()], 80, 24) else { return };
    // Waited for whole: a capture can catch a frame half written to the terminal.
    let t = s.wait_for("teleop at 80x24", |t| t.contains("0 rows") && t.contains("q quit"));
    assert!(t.contains("small.csv") && t.contains("? keys"), "{t}");
    s.keys(&["Up", "Up"]);
    s.wait_for("two rows", |t| t.contains("2 rows"));
    s.keys(&["l"]);
    // Rule 23 must be in view of the table (a timeout prints the screen).
    let t =
        s.wait_for("the worth initialisation with rule 23 in view", |t| t.contains("θFRL") && t.contains("23 PNNF"));
    assert!(t.contains("q quit"), "{t}");
    s.keys(&["Enter"]);
    // The initialisation screen names rule 23 too: wait for what only learning shows.
    let t = s.wait_for("learning", |t| t.contains("rule 23") && t.contains("total"));
    assert!(t.contains("q quit"), "{t}");
    // Esc goes back to teleop (it never quits a working screen); q quits.
    s.keys(&["Escape"]);
    s.wait_for("teleop again", |t| t.contains("↑ straight") && t.contains("rows 2"));
    s.keys(&["q"]);
    s.wait_exit();
    assert_eq!(sfsl::demo::read(&out).unwrap().len(), 2);
}

/// Teaching the robot (issue 22): about two minutes of a person's driving (3,000 arrow
/// presses, the terminal's key repeat at 25 a second), scripted as bursts of ↑ with turns
/// and backing up; then `l` learns from that recording and space starts learning. Checks
/// the recording (a row per arrow press, pairs in several rules, turns among them) and
/// that the screens say what they learn from.
#[test]
fn two_minutes_of_teaching_then_learning_from_the_recording() {
    let Some((_dir, out, s)) = recording("teach") else { return };
    // A person's drive: straight bursts, a turn now and then, backing up from a wall.
    let mut state: u64 = 7;
    let mut next = |n: u64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) % n
    };
    let mut arrows = 0;
    let mut burst: Vec<&str> = Vec::new();
    while arrows < 3000 {
        let straight = 5 + next(25) as usize;
        burst.extend(std::iter::repeat_n("Up", straight));
        let turn = if next(2) == 0 { "Left" } else { "Right" };
        let turns = 1 + next(5) as usize;
        burst.extend(std::iter::repeat_n(turn, turns));
        arrows += straight + turns;
        if next(8) == 0 {
            burst.extend(std::iter::repeat_n("Down", 6));
        }
        if burst.len() >= 120 {
            s.keys(&burst);
            burst.clear();
        }
    }
    s.keys(&burst);
    let screen = s.wait_for("every arrow press recorded", |t| rows_shown(t) == Some(arrows));
    assert!(screen.contains("failures (Eq. 11)") && screen.contains("contacts"), "{screen}");
    // Learn from this recording.
    s.keys(&["l"]);
    let init = s.wait_for("the initialisation of the recording", |t| t.contains("(this recording)"));
    s.keys(&["Enter"]);
    let learning = s.wait_for("learning, paused", |t| t.contains("PAUSED") && t.contains("teach.csv"));
    s.keys(&["Space", "+", "+", "+", "+"]);
    s.wait_for("learning to run", |t| t.contains("LEARNING ×16"));
    s.keys(&["q"]);
    s.wait_exit();
    // The recording: a row an arrow press, pairs (avoid rows) in several rules, turns.
    let rows = sfsl::demo::read(&out).unwrap();
    assert_eq!(rows.len(), arrows);
    let cfg = sfsl::config::Config::default();
    let sup = sfsl::demo::supervision(&rows, &cfg);
    let covered = sup.counts.0.iter().filter(|r| r.iter().any(|&c| c > 0)).count();
    assert!(sup.pairs.len() >= 50 && covered >= 3, "{} pairs in {covered} rules", sup.pairs.len());
    assert!(sup.pairs.iter().any(|p| p.action_deg != 0.0), "the turns are among the pairs");
    eprintln!("{arrows} arrow presses: {} pairs in {covered} rules", sup.pairs.len());
    // The screens said where the demonstrations come from, and what they cannot do.
    let pairs = format!("{} pairs from", sup.pairs.len());
    assert!(init.contains(&pairs), "{init}");
    // The warning of the rules without a pair says how many, or is absent with none.
    let without = 24 - covered;
    let said = format!("{without} rule{} without a pair", if without == 1 { "" } else { "s" });
    assert_eq!(init.contains("without a pair"), without > 0, "{init}");
    assert!(without == 0 || init.contains(&said), "{init}");
    assert!(learning.contains("teach.csv"), "{learning}");
}

/// The number after `label ` on the screen ("avoid rows 500").
fn number_after(screen: &str, label: &str) -> Option<usize> {
    let i = screen.find(label)? + label.len();
    screen[i..].split_whitespace().next()?.parse().ok()
}

/// The right-hand panel's text, its lines joined (wrapped sentences whole again).
fn right_panel(screen: &str) -> String {
    let parts: Vec<&str> =
        screen.lines().filter_map(|l| l.split_once("││").map(|(_, r)| r.trim_end_matches('│').trim())).collect();
    parts.join(" ")
}

/// The words of `c`'s verdict on the screen: "reaches R / 4 routes with Failure Rate 2 F".
fn verdict(screen: &str) -> Option<String> {
    let line = screen.lines().find(|l| l.starts_with("as a controller: "))?;
    let words = line.strip_prefix("as a controller: ")?.trim_end();
    words.contains(" routes with Failure Rate 2 ").then(|| words.to_string())
}

/// A newcomer teaches badly (mostly ↑ in front of obstacles, turning one way), is warned
/// after 50 avoid rows and still after 500, judges the recording with `c` (the batch's
/// figures on the saved file), fills gaps with `g` and sees the verdict change.
#[test]
fn a_poor_teacher_is_warned_fills_gaps_and_sees_the_verdict_change() {
    let Some((_dir, out, s)) = recording("poor") else { return };
    let mut sent = 0;
    let mut warned = Vec::new();
    while warned.len() < 2 {
        // Mostly ↑, a left turn one press in five.
        let burst: Vec<&str> = (sent..sent + 10).map(|k| if k % 5 == 4 { "Left" } else { "Up" }).collect();
        s.keys(&burst);
        sent += burst.len();
        let t = s.wait_for("the burst recorded", |t| rows_shown(t) == Some(sent));
        let avoid = number_after(&t, "avoid rows ").unwrap_or_else(|| panic!("no avoid count:\n{t}"));
        let panel = right_panel(&t);
        for at in [50, 500] {
            if avoid >= at && !warned.contains(&at) {
                let said = format!("of the {avoid} avoid pairs drive straight on");
                assert!(panel.contains("⚠ ") && panel.contains(&said), "after {avoid} avoid rows:\n{t}");
                warned.push(at);
            }
        }
        assert!(sent < 5000, "500 avoid rows never came:\n{t}");
    }
    s.keys(&["c"]);
    let t = s.wait_for("c's verdict", |t| verdict(t).is_some());
    let first = verdict(&t).unwrap();
    // Guided demonstration: g places the robot where an uncovered rule fires; turning
    // away there is that rule's first pair.
    let judged_at = sent;
    let mut filled = 0;
    loop {
        s.keys(&["g"]);
        let t = s.wait_for("g's answer", |t| t.contains("no pair yet") || t.contains("no gap to fill"));
        if t.contains("no gap to fill") {
            break;
        }
        s.keys(&["Right", "Right", "Right"]);
        sent += 3;
        filled += 1;
        s.wait_for("the pairs recorded", |t| rows_shown(t) == Some(sent) && !t.contains("no pair yet"));
        assert!(filled <= 24, "g found more gaps than rules");
    }
    assert!(filled >= 1, "the poor recording had no gap for g");
    s.keys(&["c"]);
    let t = s.wait_for("c's new verdict", |t| right_panel(t).contains(&format!("at row {judged_at}: ")));
    let second = verdict(&t).unwrap();
    assert!(
        right_panel(&t).contains(&format!("at row {judged_at}: {first}")),
        "the earlier verdict beside the new:\n{t}"
    );
    assert_ne!(first, second, "filling gaps changed nothing:\n{t}");
    s.keys(&["q"]);
    s.wait_exit();
    // The batch on the saved file: the same routes and Failure Rate 2, and the init row.
    let o = common::run(&["--batch", "--demos", out.to_str().unwrap(), "--methods", "init"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line =
        stdout.lines().find(|l| l.contains("as a controller on their own")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(line.contains(&second), "the screen: {second}\nthe batch: {line}");
    let words: Vec<&str> = second.split_whitespace().collect();
    let (reached, fr2) = (words[2], words[words.len() - 1]);
    let row = stdout.lines().find(|l| l.starts_with("init ")).unwrap_or_else(|| panic!("{stdout}"));
    assert!(row.contains(&format!("{reached} / 4")) && row.contains(&format!(" {fr2} ±")), "{row}\n{second}");
    eprintln!("{sent} rows, {filled} gaps filled; c: {first} -> {second}");
}
