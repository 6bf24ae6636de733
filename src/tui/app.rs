//! The workbench: the shared [`Workspace`], the screen that is up, and the dispatch of
//! keys, ticks and drawing to it. The screens ([`super::screens`]) hold their own state;
//! what they share with the batch (the worth initialisation, the learning run, the
//! greedy tests) they get from the engine's functions.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget, Wrap};
use std::time::Instant;

use super::history::Bounded;
use super::pacing::Pace;
use super::picker::{Pick, Picker};
use super::screens::Source;
use super::screens::compare::Compare;
use super::screens::init::Init;
use super::screens::learn::Learn;
use super::screens::teleop::{Recording, Teleop, is_arrow};
use super::screens::test::Test;
use super::screens::{Action, Component, EventCtx, RenderCtx, Workspace};
use super::widgets::{DIM, KEY, fit_line, keys_line, wrap};
use crate::agent::Method;
use crate::control::fuzzy::RULE_23;

/// The runs `c` in teleop tests the recording on: the batch's default `--runs`.
pub const JUDGE_RUNS: u32 = crate::experiment::DEFAULT_RUNS;
use crate::demo::{self, DemoRow};
use crate::draw::RasterCache;
use crate::error::ValueError;
use crate::experiment::{Learning, RouteResult, SavedController, initial_agent, run_tests};
use crate::task::Env;

/// Smallest terminal the workbench draws in.
pub const MIN_SIZE: (u16, u16) = (60, 20);

/// Which screen is up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Screen {
    /// Driving with the arrow keys, recording.
    Teleop,
    /// The worth initialisation (Fig. 5).
    Init,
    /// Live learning (Fig. 10).
    Learn,
    /// The greedy test.
    Test,
    /// Two learners side by side.
    Compare,
}

/// The screens: teleop always, the others once opened.
pub(crate) struct Screens {
    pub teleop: Teleop,
    pub init: Option<Init>,
    pub learn: Option<Learn>,
    pub test: Option<Test>,
    pub compare: Option<Compare>,
}

impl Screens {
    /// The screen `s`, if it was opened.
    pub fn get(&self, s: Screen) -> Option<&dyn Component> {
        use Screen as S;
        match s {
            S::Teleop => Some(&self.teleop),
            S::Init => self.init.as_ref().map(|v| v as &dyn Component),
            S::Learn => self.learn.as_ref().map(|v| v as &dyn Component),
            S::Test => self.test.as_ref().map(|v| v as &dyn Component),
            S::Compare => self.compare.as_ref().map(|v| v as &dyn Component),
        }
    }

    /// The screen `s` to change, if it was opened.
    pub fn get_mut(&mut self, s: Screen) -> Option<&mut dyn Component> {
        use Screen as S;
        match s {
            S::Teleop => Some(&mut self.teleop),
            S::Init => self.init.as_mut().map(|v| v as &mut dyn Component),
            S::Learn => self.learn.as_mut().map(|v| v as &mut dyn Component),
            S::Test => self.test.as_mut().map(|v| v as &mut dyn Component),
            S::Compare => self.compare.as_mut().map(|v| v as &mut dyn Component),
        }
    }
}

/// What the workbench opens with.
pub struct Setup {
    /// What the workbench works on.
    pub ws: Workspace,
    /// The method learning starts with.
    pub method: Method,
    /// The recording, its label and the rows already in it.
    pub recording: Recording,
    /// How the recording is named on screen.
    pub record_label: String,
    /// The rows already in the recording.
    pub existing_rows: Vec<DemoRow>,
}

/// Everything the workbench knows.
pub struct App {
    ws: Workspace,
    method: Method,
    screen: Screen,
    help: bool,
    /// The demonstration source the person chose with `d`, kept across `b` and `l`.
    source_choice: Option<Source>,
    /// The help page's first line shown (↑ ↓ scroll it).
    help_scroll: std::cell::Cell<u16>,
    quit: bool,
    /// Enter on the worth initialisation was pressed once with a run in progress: a
    /// second Enter discards it (any other key keeps it).
    confirm_restart: bool,
    /// The screens: teleop always, the others once opened.
    s: Screens,
    /// The controller picker, when open.
    picker: Option<Picker>,
    /// The latest message for the status line.
    status: String,
    /// Shorter forms of one status message, longest first, shown in its place where it
    /// does not fit: the (long, shorter forms) pair.
    status_short: Option<(String, Vec<String>)>,
    /// The last messages, newest last (`?` lists them), and how many frames the one shown
    /// has stood.
    log: Bounded<String>,
    status_age: u32,
    /// The arenas' solid cells, per size.
    raster: RasterCache,
}

impl App {
    /// The workbench in teleop.
    pub fn new(s: Setup) -> App {
        let env = Env::new(s.ws.arena.clone(), &s.ws.cfg).sliding();
        let stamp = crate::demo::Stamp::new(&s.ws.cfg, &s.ws.arena.name, "teleop").ok();
        let teleop = Teleop::new(env, s.ws.seed, s.recording, s.record_label, s.existing_rows).with_stamp(stamp);
        App {
            ws: s.ws,
            method: s.method,
            screen: Screen::Teleop,
            help: false,
            source_choice: None,
            help_scroll: std::cell::Cell::new(0),
            quit: false,
            confirm_restart: false,
            s: Screens { teleop, init: None, learn: None, test: None, compare: None },
            picker: None,
            status: String::new(),
            status_short: None,
            log: Bounded::new(LOG_KEPT),
            status_age: 0,
            raster: RasterCache::default(),
        }
    }

    /// The screen that is up.
    pub fn screen(&self) -> Screen {
        self.screen
    }

    /// Whether the user asked to quit.
    pub fn quitting(&self) -> bool {
        self.quit
    }

    /// Whether the key help is open.
    pub fn showing_help(&self) -> bool {
        self.help
    }

    /// What the workbench works on.
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    /// The status line's message.
    pub fn status(&self) -> &str {
        &self.status
    }

    /// The teleop screen.
    pub fn teleop(&self) -> &Teleop {
        &self.s.teleop
    }

    /// The worth initialisation screen, once opened.
    pub fn init(&self) -> Option<&Init> {
        self.s.init.as_ref()
    }

    /// The learning screen, once learning started.
    pub fn learning(&self) -> Option<&Learn> {
        self.s.learn.as_ref()
    }

    /// The last greedy test's routes.
    pub fn test_results(&self) -> Option<&[RouteResult]> {
        self.s.test.as_ref().map(Test::results)
    }

    /// Steps the learning run `n` control steps at once (what frames do a few at a time).
    pub fn advance_learning(&mut self, n: u32) {
        if let Some(l) = &mut self.s.learn {
            l.advance(n, None);
        }
    }

    // ----- keys -----

    /// Answers one key event.
    pub fn on_key(&mut self, k: KeyEvent, now: Instant) {
        if k.kind == KeyEventKind::Release {
            if self.screen == Screen::Teleop {
                self.s.teleop.on_release(k.code);
            }
            return;
        }
        let ctrl_c = k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
        if ctrl_c || k.code == KeyCode::Char('q') {
            self.quit = true;
            return;
        }
        // Esc closes what is open and otherwise goes back (the screen's `b`); it never
        // quits from a working screen, where it once threw a learning run away.
        let k = if k.code == KeyCode::Esc && self.picker.is_none() {
            if self.help {
                self.help = false;
                return;
            }
            if self.screen == Screen::Teleop {
                self.status = "q quits (every recorded row is kept); Esc goes back from the other screens".into();
                return;
            }
            KeyEvent::new_with_kind(KeyCode::Char('b'), KeyModifiers::NONE, k.kind)
        } else {
            k
        };
        if let Some(p) = &mut self.picker {
            if k.kind == KeyEventKind::Press {
                match p.on_key(k) {
                    Pick::Stay => {}
                    Pick::Close => self.picker = None,
                    Pick::Load(path) => {
                        self.picker = None;
                        self.test_controller(&path);
                    }
                }
            }
            return;
        }
        if k.code == KeyCode::Char('?') {
            self.help = !self.help;
            self.help_scroll.set(0);
            return;
        }
        if self.help {
            // The help page is full-screen: its keys scroll it, the rest wait for it to close.
            let s = self.help_scroll.get();
            self.help_scroll.set(match k.code {
                KeyCode::Up => s.saturating_sub(1),
                KeyCode::Down => s.saturating_add(1),
                KeyCode::PageUp => s.saturating_sub(10),
                KeyCode::PageDown | KeyCode::Char(' ') => s.saturating_add(10),
                KeyCode::Home => 0,
                _ => s,
            });
            return;
        }
        // Key repeats (kitty protocol) count only for the joystick's arrows and for `n`
        // (a held `n` keeps single-stepping); a held `m` must not restart learning.
        let repeatable = (self.screen == Screen::Teleop && is_arrow(k.code)) || k.code == KeyCode::Char('n');
        if k.kind == KeyEventKind::Repeat && !repeatable {
            return;
        }
        let mut cx = EventCtx { ctx: RenderCtx { ws: &self.ws, raster: &self.raster }, now, status: &mut self.status };
        let action = self.s.get_mut(self.screen).and_then(|v| v.on_key(k, &mut cx));
        let confirming = std::mem::take(&mut self.confirm_restart);
        match action {
            // A run in progress is not thrown away by one key: the first Enter asks.
            Some(Action::StartLearning) if !confirming && self.run_in_progress() => {
                if let Some(l) = &self.s.learn {
                    self.status = format!(
                        "Enter again discards the {} run at episode {} and starts afresh; any other key keeps it",
                        l.method().label(),
                        l.learning().episode_number()
                    );
                }
                self.confirm_restart = true;
            }
            Some(a) => self.act(a),
            None => {}
        }
    }

    /// Whether a learning run has learned and is not done: what a fresh start would discard.
    fn run_in_progress(&self) -> bool {
        self.s.learn.as_ref().is_some_and(|l| !l.learning().done() && l.learning().agent().learning_steps() > 0)
    }

    fn act(&mut self, a: Action) {
        // A message belongs to the screen that made it.
        self.status.clear();
        match a {
            Action::Say(s) => self.status = s,
            Action::Teleop => self.screen = Screen::Teleop,
            Action::Learn => self.screen = if self.s.learn.is_some() { Screen::Learn } else { Screen::Teleop },
            Action::SaveController => self.save_controller(),
            Action::OpenPicker => self.picker = Some(Picker::open(&self.ws.controllers)),
            Action::OpenInit => self.open_init(),
            Action::JudgeRecording => self.judge_recording(),
            Action::Init { method, source } => {
                self.method = method;
                self.build_init(source);
            }
            Action::ChooseSource { method, source } => {
                self.method = method;
                self.source_choice = Some(source);
                self.build_init(source);
            }
            Action::StartLearning => self.start_learning(),
            Action::RestartWith(method) => {
                self.method = method;
                let src = self.s.init.as_ref().map_or(Source::File, Init::source);
                self.build_init(src);
                self.start_learning();
            }
            Action::RunTests => self.run_tests(),
            Action::Compare => {
                let a = self.s.init.as_ref().map_or(self.method, Init::method);
                let b = if a == Method::FSL { Method::SFSL } else { Method::FSL };
                self.start_compare(a, b);
            }
            Action::CompareWith(a, b) => self.start_compare(a, b),
        }
    }

    // ----- the engine's functions, on the workspace -----

    /// `l` in teleop: the recording if it has avoid rows, else the demonstrations file.
    pub fn open_init(&mut self) {
        // The person's choice (`d`) stands; without one, the recording if it has avoid rows.
        let src =
            self.source_choice.unwrap_or(if self.s.teleop.avoid_rows() > 0 { Source::Recording } else { Source::File });
        if self.build_init(src) {
            self.screen = Screen::Init;
        }
    }

    /// `c` in teleop: the recording as a controller on its own, with no learning (the
    /// `init` method: Eq. 8's worths of its pairs, tested greedily on the test arenas),
    /// over the batch's 30 runs from the workbench's seed: what `sfsl --batch --demos
    /// FILE --seed S` says of the saved file on its line "as a controller on their own".
    pub fn judge_recording(&mut self) {
        let rows = self.s.teleop.rows();
        if self.s.teleop.avoid_rows() == 0 {
            self.status = "no avoid rows yet: drive near obstacles and turn away, then `c`".into();
            return;
        }
        let ws = &self.ws;
        let exp = crate::experiment::Experiment::new(
            ws.cfg.clone(),
            ws.arena.clone(),
            ws.tests.clone(),
            std::path::Path::new(self.s.teleop.label()),
            rows,
        );
        let routes: usize = ws.tests.iter().map(|a| a.routes.len()).sum();
        let keep = crate::experiment::Keep::SUMMARY;
        match crate::experiment::run_batch(&exp, &[Method::INIT], ws.seed, 0, JUDGE_RUNS, keep, &|| {}) {
            Ok(b) => {
                let m = crate::experiment::means(b.methods[0].runs.iter().map(|r| &r.summary));
                let words = crate::report::as_controller(
                    Method::INIT,
                    m.test_reached.unwrap_or(0.0),
                    routes,
                    m.test_failures.unwrap_or(0.0),
                );
                self.status = format!("as a controller: {words}");
                self.s.teleop.set_verdict(words);
            }
            Err(e) => self.status = format!("cannot test the recording: {e}"),
        }
    }

    /// Computes Fig. 5's counts from `src`; false (with a status message) on failure.
    fn build_init(&mut self, src: Source) -> bool {
        let loaded;
        let (rows, label): (&[DemoRow], String) = match src {
            Source::Recording => (self.s.teleop.rows(), self.s.teleop.label().to_string()),
            Source::File => match demo::read(&self.ws.demos_path) {
                Ok(r) => {
                    loaded = r;
                    // Learning from a recording made in another configuration is said.
                    let here = self.ws.cfg.world_hash().ok();
                    if let Some(st) = demo::stamp_of(&self.ws.demos_path)
                        && here.as_deref() != Some(st.config.as_str())
                    {
                        self.status = format!(
                            "{} was recorded in another world (robot and sensors, hash {}): its readings are another model's",
                            self.ws.demos_label, st.config
                        );
                    }
                    (&loaded, self.ws.demos_label.clone())
                }
                Err(e) => {
                    self.status = format!("cannot learn from the demonstrations: {e}");
                    return false;
                }
            },
        };
        let supervision = demo::supervision(rows, &self.ws.cfg);
        let ctx = RenderCtx { ws: &self.ws, raster: &self.raster };
        let focus = self.s.learn.as_ref().map_or(RULE_23, |l| l.pace().rule);
        self.s.init = Some(Init::new(&ctx, src, label, supervision, self.method, focus));
        true
    }

    /// Starts a fresh learning run of the current method (from the init screen's
    /// demonstrations), as run 1 of `--batch --seed S` starts.
    pub fn start_learning(&mut self) {
        if self.s.init.is_none() && !self.build_init(Source::File) {
            return;
        }
        let Some(i) = &self.s.init else { return };
        self.method = i.method();
        if self.method.supervised() && i.supervision().pairs.is_empty() {
            self.status = format!(
                "{} has nothing to learn from: no demonstration pairs (avoid rows) in {}; press m for FSL",
                self.method.label(),
                i.label()
            );
            self.screen = Screen::Init;
            return;
        }
        let agent = initial_agent(self.method, i.supervision(), &self.ws.cfg, self.ws.seed);
        let learning = Learning::new(self.ws.arena.clone(), &self.ws.cfg, agent, self.ws.seed);
        // The rule plotted is the one the initialisation showed (< > there).
        let pace = Pace { rule: i.focus(), ..self.s.learn.as_ref().map_or(Pace::default(), Learn::pace) };
        let mut view = Learn::new(self.method, learning, i.label().to_string(), i.supervision(), pace);
        if self.method.supervised() && self.ws.tests.iter().any(|a| !a.routes.is_empty()) {
            // The demonstrations alone, tested as `e` tests: what learning keeps or beats.
            let teacher = initial_agent(Method::INIT, i.supervision(), &self.ws.cfg, self.ws.seed);
            let routes = run_tests(&self.ws.tests, &self.ws.cfg, teacher.as_ref(), self.ws.seed);
            view.set_teacher(crate::experiment::TestSummary::of(&routes));
        }
        self.s.learn = Some(view);
        self.screen = Screen::Learn;
        if let Some(l) = &self.s.learn {
            let (long, short) = l.what_to_watch();
            self.status = long.to_string();
            self.status_short = Some((long.to_string(), vec![short.to_string()]));
        }
    }

    /// Two learners of `a` and `b`, from the worth initialisation's demonstrations (or the
    /// file's), on the same run seed, stepped together.
    pub fn start_compare(&mut self, a: Method, b: Method) {
        if self.s.init.is_none() && !self.build_init(Source::File) {
            return;
        }
        let Some(i) = &self.s.init else { return };
        for m in [a, b] {
            if m.supervised() && i.supervision().pairs.is_empty() {
                self.status =
                    format!("{} has nothing to learn from: no demonstration pairs in {}", m.label(), i.label());
                return;
            }
        }
        let pace = self.s.learn.as_ref().map_or(Pace::default(), Learn::pace);
        let run = |m: Method| {
            let agent = initial_agent(m, i.supervision(), &self.ws.cfg, self.ws.seed);
            let learning = Learning::new(self.ws.arena.clone(), &self.ws.cfg, agent, self.ws.seed);
            Learn::new(m, learning, i.label().to_string(), i.supervision(), pace)
        };
        self.s.compare = Some(Compare::new(run(a), run(b)));
        self.screen = Screen::Compare;
        self.status = format!("{} and {} on the same episodes, seed {}", a.label(), b.label(), self.ws.seed);
    }

    /// The compare screen's state, if it was opened.
    pub fn comparison(&self) -> Option<&Compare> {
        self.s.compare.as_ref()
    }

    /// Steps both learners of the compare screen `n` steps at once.
    pub fn advance_compare(&mut self, n: u32) {
        let ctx = RenderCtx { ws: &self.ws, raster: &self.raster };
        if let Some(c) = &mut self.s.compare {
            c.advance(&ctx, n, None);
        }
    }

    /// Goes on learning from a saved controller (`sfsl train --controller`): its
    /// method, its seed, its episodes. `label` names the file on screen.
    pub fn resume(&mut self, saved: &SavedController, label: &str) -> Result<(), ValueError> {
        let method = saved.method_of()?;
        let learning = saved.resume_learning(self.ws.arena.clone(), &self.ws.cfg)?;
        self.method = method;
        let pace = self.s.learn.as_ref().map_or(Pace::default(), Learn::pace);
        let episodes = learning.records().len();
        let steps = learning.agent().learning_steps();
        let done = learning.done();
        self.s.learn = Some(Learn::resumed(method, learning, label.to_string(), saved, pace, &self.ws.cfg));
        self.screen = Screen::Learn;
        let exact = match &saved.resume {
            Some(r) if r.at_boundary => "",
            _ => " (saved inside an episode: that episode runs again from its start)",
        };
        let state = if done { ", where learning had ended (e tests it)".to_string() } else { String::new() };
        let m = method.label();
        // The message and its shorter forms: every fact, in fewer words.
        let name = crate::tui::screens::learn::file_name(label);
        let again = if exact.is_empty() { "" } else { " (its last episode runs again)" };
        let mut forms = [
            format!("resumed from {label}: {m} after {episodes} episodes, {steps} learning steps{state}{exact}"),
            format!(
                "resumed {name}: {m}, {episodes} episodes, {steps} steps{}{again}",
                if done { ", learning had ended (e tests it)" } else { "" }
            ),
            format!("resumed {name}: {episodes} episodes{}", if done { ", learning had ended" } else { "" }),
            format!("resumed: {episodes} episodes{}", if done { ", ended" } else { "" }),
        ];
        let mut add = |words: [&str; 4]| forms.iter_mut().zip(words).for_each(|(f, w)| f.push_str(w));
        if self.ws.cfg.hash().ok().as_deref() != Some(saved.config_hash.as_str()) {
            add([
                "; the configuration differs from the one it learned with",
                "; another configuration",
                "; another configuration",
                "; other config",
            ]);
        }
        if saved.train_arena.hash != format!("{:016x}", self.ws.arena.content_hash) {
            let arena = &saved.train_arena.name;
            let (long, short) =
                (format!("; it learned in arena `{arena}`, a different file"), format!("; learned in arena `{arena}`"));
            add([&long, &short, "; another arena", "; other arena"]);
        }
        let [long, shorter @ ..] = forms;
        self.status = long.clone();
        self.status_short = Some((long, shorter.to_vec()));
        Ok(())
    }

    /// `s`: saves the learning run's controller in the workspace's `controllers/` as
    /// `{method}-seed{seed}-episode{n}.toml` (a new name if that exists).
    pub fn save_controller(&mut self) {
        let dir = &self.ws.controllers;
        let Some(l) = &self.s.learn else { return };
        let lr = l.learning();
        let made = SavedController::new(
            l.method(),
            lr.agent(),
            l.start(),
            Some(lr),
            &self.ws.cfg,
            &self.ws.arena,
            lr.run_seed(),
        );
        let saved = match made {
            Ok(Some(s)) => {
                let (pairs, counts) = l.demonstrations();
                s.with_demonstrations(pairs, counts).with_tries(l.tries().rows()).with_history(l.saved_history())
            }
            Ok(None) => {
                self.status = format!("{} has no controller to save", l.method().label());
                return;
            }
            Err(e) => {
                self.status = format!("not saved: the configuration {e}");
                return;
            }
        };
        let base = format!("{}-seed{}-episode{}", l.method().name(), lr.run_seed(), lr.records().len());
        let path = (1..)
            .map(|k| dir.join(if k == 1 { format!("{base}.toml") } else { format!("{base}-{k}.toml") }))
            .find(|p| !p.exists())
            .unwrap_or_else(|| dir.join(format!("{base}.toml")));
        let exact = saved.resume.as_ref().is_some_and(|r| r.at_boundary);
        let name = path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let (long, short) = match saved.save(&path) {
            Ok(()) if exact => (
                format!("saved {} (between episodes: resuming goes on exactly)", path.display()),
                format!("saved {name} (resumes exactly)"),
            ),
            Ok(()) => (
                format!(
                    "saved {} (inside episode {}: resuming runs it again from its start)",
                    path.display(),
                    lr.episode_number()
                ),
                format!("saved {name} (resumes from episode {})", lr.episode_number()),
            ),
            Err(e) => (format!("cannot save: {e}"), String::new()),
        };
        self.status = long.clone();
        // Where the whole message does not fit, its short form, never an ellipsis.
        if !short.is_empty() {
            self.status_short = Some((long, vec![short]));
        }
    }

    /// The greedy test of a saved controller with its own seed and settings, on the test
    /// screen; a bad file is a status message.
    pub fn test_controller(&mut self, path: &std::path::Path) {
        if self.ws.tests.iter().all(|a| a.routes.is_empty()) {
            self.status = "no test arena with routes".into();
            return;
        }
        let saved = match SavedController::load(path) {
            Ok(s) => s,
            Err(e) => {
                self.status = format!("cannot open: {e}");
                return;
            }
        };
        let Ok(method) = saved.method_of() else { return };
        let cfg = saved.controller.apply(&self.ws.cfg);
        let results = run_tests(&self.ws.tests, &cfg, saved.test_agent().as_ref(), saved.seed);
        let label = crate::error::path_label(path);
        self.s.test = Some(Test::of_file(method, results, saved.ldi.is_some(), label.clone()));
        self.screen = Screen::Test;
        self.status = format!("greedy test of {label} (seed {}, as sfsl test --controller gives)", saved.seed);
    }

    /// Whether the controller picker is open.
    pub fn picking(&self) -> Option<&Picker> {
        self.picker.as_ref()
    }

    /// The greedy test of the current worths on every route of every test arena.
    pub fn run_tests(&mut self) {
        let Some(l) = &self.s.learn else { return };
        if self.ws.tests.iter().all(|a| a.routes.is_empty()) {
            self.status = "no test arena with routes".into();
            return;
        }
        let results = run_tests(&self.ws.tests, &self.ws.cfg, l.learning().agent(), self.ws.seed);
        let (method, done) = (l.method(), l.learning().done());
        let summary = crate::experiment::TestSummary::of(&results);
        let said = l.teacher().map(|t| {
            let long = format!("learning {}", super::screens::learn::verdict(&summary, t));
            let sign = match super::screens::learn::compared(&summary, t) {
                std::cmp::Ordering::Greater => ">",
                std::cmp::Ordering::Equal => "=",
                std::cmp::Ordering::Less => "<",
            };
            let short = format!(
                "learned {}/{} ({} fails) {sign} teacher {}/{} ({})",
                summary.reached, summary.routes, summary.failures, t.reached, t.routes, t.failures
            );
            (long, short)
        });
        if let Some(l) = &mut self.s.learn {
            l.set_tested(summary);
        }
        self.s.test = Some(Test::new(method, results, done));
        self.screen = Screen::Test;
        if let Some((long, short)) = said {
            self.status = long.clone();
            self.status_short = Some((long, vec![short]));
        }
    }

    // ----- time -----

    /// Advances what runs by itself: learning and real-time teleop. Returns whether
    /// anything changed.
    pub fn tick(&mut self, now: Instant) -> bool {
        // A message stands STATUS_FRAMES frames (about ten seconds), then goes to the log.
        if !self.status.is_empty() {
            if self.log.items.back() != Some(&self.status) {
                self.log.push(self.status.clone());
                self.status_age = 0;
            }
            self.status_age += 1;
            if self.status_age > STATUS_FRAMES {
                self.status.clear();
            }
        }
        // The robot's flash fades behind another screen too.
        let mut changed = if self.screen == Screen::Teleop { false } else { self.s.teleop.fade() };
        let mut cx = EventCtx { ctx: RenderCtx { ws: &self.ws, raster: &self.raster }, now, status: &mut self.status };
        if let Some(v) = self.s.get_mut(self.screen) {
            changed |= v.tick(&mut cx);
        }
        changed
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        self.s.get(self.screen).map_or(&[], |v| v.keys())
    }

    fn help_text(&self) -> &'static [&'static str] {
        self.s.get(self.screen).map_or(&[], |v| v.help())
    }

    /// The help page: the whole screen, this screen's keys, what it shows, and the
    /// glossary; wrapped at words to the width, scrolled with ↑ ↓.
    fn render_help(&self, area: Rect, buf: &mut Buffer) {
        let bold = Style::new().add_modifier(Modifier::BOLD);
        let width = usize::from(area.width).saturating_sub(3);
        let mut lines = vec![Line::from(Span::styled(" keys on this screen", bold))];
        for (k, what) in self.keys() {
            lines.extend(
                wrap(what, "            ", Style::new(), width)
                    .into_iter()
                    .enumerate()
                    .map(|(i, l)| if i == 0 { with_key(k, l) } else { l }),
            );
        }
        lines.push(Line::raw(""));
        lines.push(Line::from(Span::styled(" what it shows", bold)));
        lines.extend(wrap(&self.help_text().join(" "), " ", Style::new(), width));
        if !self.log.is_empty() {
            lines.push(Line::raw(""));
            lines.push(Line::from(Span::styled(" last messages, newest last", bold)));
            for m in &self.log.items {
                lines.extend(wrap(m, " ", DIM, width));
            }
        }
        lines.push(Line::raw(""));
        lines.push(Line::from(Span::styled(" glossary", bold)));
        for (term, meaning) in GLOSSARY {
            let text = format!("{term}: {meaning}");
            lines.extend(wrap(&text, " ", Style::new(), width));
        }
        lines.push(Line::raw(""));
        lines.push(Line::from(Span::styled(" methods (m cycles them)", bold)));
        for m in crate::tui::screens::init::METHOD_CYCLE.iter().filter_map(|n| n.parse::<Method>().ok()) {
            let text = format!("{}: {}.", m.label(), m.about());
            lines.extend(wrap(&text, " ", Style::new(), width));
        }
        let room = area.height.saturating_sub(3);
        let most = (lines.len() as u16).saturating_sub(room);
        let top = self.help_scroll.get().min(most);
        self.help_scroll.set(top);
        let mut shown: Vec<Line<'static>> = lines.into_iter().skip(usize::from(top)).take(usize::from(room)).collect();
        let more = if top < most { "↑ ↓ scroll · " } else { "" };
        shown.push(Line::from(Span::styled(format!(" {more}? or esc closes this"), DIM)));
        Clear.render(area, buf);
        Paragraph::new(shown).block(Block::bordered().title(" help ")).render(area, buf);
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
            let msg = format!(
                "terminal too small: sfsl needs at least {} x {}, this one is {} x {}",
                MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
            );
            Paragraph::new(msg).wrap(Wrap { trim: true }).render(area, buf);
            return;
        }
        let [body, status, footer] =
            Layout::vertical([Constraint::Min(10), Constraint::Length(1), Constraint::Length(1)]).areas(area);
        let ctx = RenderCtx { ws: &self.ws, raster: &self.raster };
        if let Some(v) = self.s.get(self.screen) {
            v.render(&ctx, body, buf);
        }
        let room = usize::from(status.width).saturating_sub(1);
        let shown = match &self.status_short {
            Some((long, shorter)) if *long == self.status && long.chars().count() > room => {
                shorter.iter().find(|s| s.chars().count() <= room).or(shorter.last()).unwrap_or(long)
            }
            _ => &self.status,
        };
        fit_line(Line::from(Span::styled(shown.clone(), DIM)), room).render(status, buf);
        keys_line(self.keys(), footer.width).render(footer, buf);
        if let Some(p) = &self.picker {
            p.render(body, buf);
        }
        if self.help {
            self.render_help(area, buf);
        }
    }
}

/// The help page's key line: the key, right-aligned in ten columns, before the first
/// line of what it does.
fn with_key(k: &str, l: Line<'static>) -> Line<'static> {
    let text: String = l.spans.iter().map(|s| s.content.as_ref()).collect::<String>();
    let rest = text.get(12..).unwrap_or("").to_string();
    Line::from(vec![Span::styled(format!(" {k:>9}  "), KEY), Span::raw(rest)])
}

/// Messages kept for the help page's log.
const LOG_KEPT: usize = 10;
/// Frames a message stands on the status line (about ten seconds at 60 frames a second).
const STATUS_FRAMES: u32 = 600;

/// The terms the screens use, for a newcomer (the help page; the README defines the
/// same where it first uses them).
pub const GLOSSARY: [(&str, &str); 15] = [
    ("FSL", "Fuzzy Sarsa Learning: the fuzzy controller's worths start at zero and Sarsa learns them (Section 3)."),
    ("SFSL", "Supervised FSL: the worths start from the demonstrations by Eq. 8, then FSL learns on (Section 4)."),
    (
        "rule code",
        "θP NNF: the goal angle θ's term (N Neg, Z Zero, P Pos), then the front, right and left sensors' terms (N Near, F Far); rule = 1 + 8 θ + 4 front + 2 right + left, each term numbered from 0 in that order.",
    ),
    ("α", "the learning rate of Eq. 6, α0 τ / (τ + t) after t learning steps."),
    ("streak", "the episodes in a row that reached the goal without a failure; ten end learning (the LDI)."),
    ("LDI", "Learning Duration Index: the learning episodes until ten in a row reach the goal without a failure."),
    (
        "failure (collision)",
        "a contact with a solid, or Eq. 11's N = max(4 S_left, 4 S_right, S_front) at the paper's threshold (2500); while learning the robot then backs up and turns away (teleop leaves that to you).",
    ),
    ("Failure Rate 1", "the failures while learning, all episodes together."),
    ("Failure Rate 2", "the failures of the greedy test runs on the test arenas (no learning, no exploration)."),
    ("μ", "a rule's firing strength now: how much of the current state the rule covers (0 to 1)."),
    (
        "Eq. 8",
        "the paper's initialisation: each candidate's starting worth from how often the demonstrations chose it in that rule.",
    ),
    ("worth", "a candidate action's learned value in a rule (q in the paper); the greedy pick is the largest."),
    ("▶", "the greedy pick: the candidate with the largest worth now."),
    ("★", "the supervisor's favourite: the candidate the demonstrations chose most in this rule."),
    ("tried", "how often a candidate's worth has been updated; a candidate never tried still has its starting worth."),
];
