//! The workbench's state and its answers to keys: one [`App`] holds everything a frame
//! shows, so the views render from a reference. Learning steps the same
//! [`Learning`] type as `--batch`; nothing about learning is written here.

use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::history::{Bounded, WorthHistory};
use crate::config::{Config, RowSelection};
use crate::control::{Behaviour, Firing, Inputs};
use crate::demo::{DemoRow, DemoWriter};
use crate::experiment::batch::RULE_23;
use crate::experiment::seeds::{rng_for, stream};
use crate::experiment::{Learning, Method, Policy, RouteResult, StepInfo, run_route};
use crate::learn::init::{self, Counts};
use crate::learn::lse;
use crate::learn::{Pair, Worths};
use crate::sim::{Arena, Groups, Pose, World, goal_angle_deg, random_goal_from, random_start_goal};

/// Turn sizes of the keyboard joystick (degrees).
pub const TURN_SIZES: [f64; 6] = [5.0, 10.0, 15.0, 20.0, 30.0, 45.0];
/// Steps per frame of the speed control.
pub const SPEEDS: [u32; 13] = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096];
/// Points kept per worth line of the chart.
pub const HISTORY_POINTS: usize = 1024;
/// Trail points kept (one per step).
pub const TRAIL_POINTS: usize = 4000;
/// Episodes kept for the per-episode collision bars.
pub const EPISODE_POINTS: usize = 1000;
/// Time spent learning per frame at "fastest".
pub const FAST_BUDGET: Duration = Duration::from_millis(14);
/// Real-time teleop tick.
pub const REALTIME_TICK: Duration = Duration::from_millis(100);
/// In real-time mode without key-release events, a key counts as held this long after
/// its last press or repeat.
pub const HOLD_TIMEOUT: Duration = Duration::from_millis(160);
/// Frames a failure flashes the robot.
pub const FLASH_FRAMES: u32 = 6;

/// Which screen is up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Screen {
    Teleop,
    Init,
    Learn,
    Test,
}

/// The keyboard joystick.
#[derive(Debug)]
pub struct Teleop {
    pub world: World,
    pub start: Pose,
    pub goal: [f64; 2],
    pub groups: Groups,
    pub rng: ChaCha8Rng,
    pub writer: Option<DemoWriter>,
    /// What the screen calls the recording (a path relative to the working directory).
    pub label: String,
    /// Rows in the file: those there before and those recorded now.
    pub rows: Vec<DemoRow>,
    pub recording: bool,
    pub turn_index: usize,
    pub realtime: bool,
    /// The direction held in real-time mode and when it was last reported.
    pub held: Option<(Dir, Instant)>,
    pub last_tick: Option<Instant>,
    pub collisions: u32,
    pub goals: u32,
    pub trail: Bounded<[f64; 2]>,
    pub flash: u32,
}

/// An arrow of the joystick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    Straight,
    Left,
    Right,
}

impl Teleop {
    pub fn turn(&self) -> f64 {
        TURN_SIZES[self.turn_index]
    }

    pub fn theta(&self) -> f64 {
        goal_angle_deg(&self.world.pose, self.goal)
    }

    pub fn behaviour(&self) -> Behaviour {
        Behaviour::select(&self.groups, self.world.cfg.sensors.detect_threshold)
    }

    /// Rows recorded with mode `avoid`.
    pub fn avoid_rows(&self) -> usize {
        self.rows.iter().filter(|r| r.mode == Behaviour::Avoid).count()
    }
}

/// Where the worth initialisation takes its demonstrations from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Recording,
    File,
}

/// The worth initialisation's result, shown before learning starts.
#[derive(Debug, Clone)]
pub struct InitState {
    pub source: Source,
    pub label: String,
    pub pairs: usize,
    pub counts: Counts,
    pub method: Method,
    /// The policy learning starts from.
    pub policy: Policy,
}

impl InitState {
    pub fn worths(&self) -> Worths {
        self.policy.worths().cloned().unwrap_or_default()
    }
}

/// Live learning.
#[derive(Debug, Clone)]
pub struct LearnState {
    pub method: Method,
    pub learning: Learning,
    pub history: WorthHistory,
    pub rule: usize,
    pub episode_failures: Bounded<u32>,
    pub trail: Bounded<[f64; 2]>,
    pub speed_index: usize,
    pub fastest: bool,
    pub paused: bool,
    pub last: Option<StepInfo>,
    pub flash: u32,
    pub source_label: String,
    pub pairs: usize,
}

impl LearnState {
    pub fn speed(&self) -> u32 {
        SPEEDS[self.speed_index]
    }
}

/// The greedy test on the test arenas.
#[derive(Debug, Clone)]
pub struct TestState {
    pub method: Method,
    pub results: Vec<(usize, RouteResult)>,
    pub arena_index: usize,
    /// Learning had ended when the test ran.
    pub after_learning: bool,
}

/// What the workbench works on: the model, the arenas, the demonstrations, the seed.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub cfg: Arc<Config>,
    pub arena: Arc<Arena>,
    /// How the arena was named on the command line (shown in titles).
    pub arena_label: String,
    /// The arenas of the greedy test (`e`).
    pub tests: Vec<Arc<Arena>>,
    /// The demonstrations learned from when the recording has none.
    pub demos_path: PathBuf,
    pub demos_label: String,
    pub seed: u64,
}

/// Everything the workbench knows.
#[derive(Debug)]
pub struct App {
    pub ws: Workspace,
    pub method: Method,
    pub screen: Screen,
    pub help: bool,
    pub quit: bool,
    pub teleop: Teleop,
    pub init: Option<InitState>,
    pub learn: Option<LearnState>,
    pub test: Option<TestState>,
    /// The latest message for the status line.
    pub status: String,
    /// The arenas' solid cells, per size.
    pub raster: super::arena_view::RasterCache,
}

/// What the workbench opens with.
#[derive(Debug)]
pub struct Setup {
    pub ws: Workspace,
    pub method: Method,
    /// The recording, its label and the rows already in it.
    pub writer: Option<DemoWriter>,
    pub record_label: String,
    pub existing_rows: Vec<DemoRow>,
}

impl App {
    pub fn new(s: Setup) -> App {
        let ws = s.ws;
        let mut rng = rng_for(ws.seed, &[0x7e1e_0b0b]);
        let (mut start, goal) = random_start_goal(&ws.arena, &ws.cfg, &mut rng)
            .unwrap_or((Pose { x: ws.arena.width / 2.0, y: ws.arena.height / 2.0, heading: 0.0 }, [0.0, 0.0]));
        // A person starts facing the goal, as the test routes do.
        start.heading = (goal[1] - start.y).atan2(goal[0] - start.x);
        let mut world = World::new(ws.arena.clone(), ws.cfg.clone(), start);
        let groups = world.sense(&mut rng);
        let mut trail = Bounded::new(TRAIL_POINTS);
        trail.push(start.pos());
        let teleop = Teleop {
            world,
            start,
            goal,
            groups,
            rng,
            recording: s.writer.is_some(),
            writer: s.writer,
            label: s.record_label,
            rows: s.existing_rows,
            turn_index: 2,
            realtime: false,
            held: None,
            last_tick: None,
            collisions: 0,
            goals: 0,
            trail,
            flash: 0,
        };
        App {
            ws,
            method: s.method,
            screen: Screen::Teleop,
            help: false,
            quit: false,
            teleop,
            init: None,
            learn: None,
            test: None,
            status: String::new(),
            raster: Default::default(),
        }
    }

    // ----- keys -----

    /// Answers one key event.
    pub fn on_key(&mut self, k: KeyEvent, now: Instant) {
        if k.kind == KeyEventKind::Release {
            if self.screen == Screen::Teleop && self.teleop.realtime && is_arrow(k.code) {
                self.teleop.held = None;
            }
            return;
        }
        let ctrl_c = k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
        if ctrl_c || k.code == KeyCode::Char('q') {
            self.quit = true;
            return;
        }
        if k.code == KeyCode::Esc {
            if self.help {
                self.help = false
            } else {
                self.quit = true
            }
            return;
        }
        if k.code == KeyCode::Char('?') {
            self.help = !self.help;
            return;
        }
        // Key repeats (kitty protocol) count only for the joystick's arrows and for `n`
        // (a held `n` keeps single-stepping); a held `m` must not restart learning.
        let repeatable = (self.screen == Screen::Teleop && is_arrow(k.code)) || k.code == KeyCode::Char('n');
        if k.kind == KeyEventKind::Repeat && !repeatable {
            return;
        }
        match self.screen {
            Screen::Teleop => self.teleop_key(k, now),
            Screen::Init => self.init_key(k),
            Screen::Learn => self.learn_key(k),
            Screen::Test => self.test_key(k),
        }
    }

    fn teleop_key(&mut self, k: KeyEvent, now: Instant) {
        let dir = match k.code {
            KeyCode::Up => Some(Dir::Straight),
            KeyCode::Left => Some(Dir::Left),
            KeyCode::Right => Some(Dir::Right),
            _ => None,
        };
        if let Some(d) = dir {
            if self.teleop.realtime {
                self.teleop.held = Some((d, now));
            } else {
                self.teleop_step(d);
            }
            return;
        }
        let t = &mut self.teleop;
        match k.code {
            KeyCode::Down => self.teleop_back(),
            KeyCode::Char('[') => t.turn_index = t.turn_index.saturating_sub(1),
            KeyCode::Char(']') => t.turn_index = (t.turn_index + 1).min(TURN_SIZES.len() - 1),
            KeyCode::Char(' ') if t.writer.is_some() => {
                t.recording = !t.recording;
                self.status = if t.recording { "recording resumed".into() } else { "recording paused".into() };
            }
            KeyCode::Char('t') => {
                t.realtime = !t.realtime;
                t.held = None;
                t.last_tick = Some(now);
                self.status = if t.realtime {
                    "real-time mode: hold the arrows to steer".into()
                } else {
                    "step mode: one press, one step".into()
                };
            }
            KeyCode::Char('r') => self.teleop_reset(),
            KeyCode::Char('l') => self.open_init(),
            _ => {}
        }
    }

    fn init_key(&mut self, k: KeyEvent) {
        match k.code {
            KeyCode::Enter | KeyCode::Char('l') => self.start_learning(),
            KeyCode::Char('m') => {
                if let Some(i) = &self.init {
                    self.method = next_method(i.method);
                    let src = i.source;
                    self.build_init(src);
                }
            }
            KeyCode::Char('d') => {
                if let Some(i) = &self.init {
                    let other = if i.source == Source::File { Source::Recording } else { Source::File };
                    self.build_init(other);
                }
            }
            KeyCode::Char('b') | KeyCode::Backspace => self.screen = Screen::Teleop,
            _ => {}
        }
    }

    fn learn_key(&mut self, k: KeyEvent) {
        let Some(l) = &mut self.learn else { return };
        match k.code {
            KeyCode::Char(' ') => l.paused = !l.paused,
            KeyCode::Char('n') => {
                l.paused = true;
                step_learning(l, 1, None);
            }
            KeyCode::Char('+') | KeyCode::Char('=') => {
                l.fastest = false;
                l.speed_index = (l.speed_index + 1).min(SPEEDS.len() - 1);
            }
            KeyCode::Char('-') => {
                l.fastest = false;
                l.speed_index = l.speed_index.saturating_sub(1);
            }
            KeyCode::Char('f') => l.fastest = !l.fastest,
            KeyCode::Char('<') | KeyCode::Char(',') => l.rule = (l.rule + 23) % 24,
            KeyCode::Char('>') | KeyCode::Char('.') => l.rule = (l.rule + 1) % 24,
            KeyCode::Char('m') => {
                self.method = next_method(l.method);
                let src = self.init.as_ref().map_or(Source::File, |i| i.source);
                self.build_init(src);
                self.start_learning();
            }
            KeyCode::Char('e') => self.run_tests(),
            KeyCode::Char('b') | KeyCode::Backspace => self.screen = Screen::Teleop,
            _ => {}
        }
    }

    fn test_key(&mut self, k: KeyEvent) {
        match k.code {
            KeyCode::Tab | KeyCode::Right | KeyCode::Left => {
                if let Some(t) = &mut self.test {
                    let n = self.ws.tests.len().max(1);
                    t.arena_index =
                        if k.code == KeyCode::Left { (t.arena_index + n - 1) % n } else { (t.arena_index + 1) % n };
                }
            }
            KeyCode::Char('e') => self.run_tests(),
            KeyCode::Char('b') | KeyCode::Backspace | KeyCode::Enter => self.screen = Screen::Learn,
            _ => {}
        }
    }

    // ----- teleop -----

    /// One joystick step: records the state and the command, then moves.
    pub fn teleop_step(&mut self, d: Dir) {
        let t = &mut self.teleop;
        let cmd = match d {
            Dir::Straight => 0.0,
            Dir::Left => -t.turn(),
            Dir::Right => t.turn(),
        };
        let theta = t.theta();
        let row = DemoRow {
            t: t.rows.len() as f64,
            x_cm: t.world.pose.x,
            y_cm: t.world.pose.y,
            heading_deg: t.world.pose.heading.to_degrees(),
            groups: t.groups,
            theta_deg: theta,
            action_deg: cmd,
            mode: t.behaviour(),
        };
        if t.recording
            && let Some(w) = &mut t.writer
        {
            match w.write(&row) {
                Ok(()) => {
                    if t.rows.len() < crate::demo::file::MAX_DEMO_ROWS {
                        t.rows.push(row);
                    }
                }
                Err(e) => {
                    t.recording = false;
                    t.writer = None;
                    self.status = format!("recording stopped: {e}");
                }
            }
        }
        let t = &mut self.teleop;
        let m = t.world.act(cmd, t.world.cfg.robot.step_cm);
        self.after_teleop_move(m.contact);
    }

    /// Down: back up 1 cm, no row.
    fn teleop_back(&mut self) {
        let m = self.teleop.world.translate(-1.0);
        self.after_teleop_move(m.contact);
    }

    fn after_teleop_move(&mut self, contact: bool) {
        let t = &mut self.teleop;
        if contact {
            t.collisions += 1;
            t.flash = FLASH_FRAMES;
        }
        t.groups = t.world.sense(&mut t.rng);
        t.trail.push(t.world.pose.pos());
        let p = t.world.pose.pos();
        if (p[0] - t.goal[0]).hypot(p[1] - t.goal[1]) < t.world.cfg.protocol.goal_radius_cm {
            t.goals += 1;
            if let Some(g) = random_goal_from(&t.world.arena, &t.world.cfg, p, &mut t.rng) {
                t.goal = g;
            }
            self.status = format!("goal {} reached; a new goal is drawn", t.goals);
        }
    }

    fn teleop_reset(&mut self) {
        let t = &mut self.teleop;
        t.world.place(t.start);
        t.trail.clear();
        t.trail.push(t.start.pos());
        if let Some(g) = random_goal_from(&t.world.arena, &t.world.cfg, t.start.pos(), &mut t.rng) {
            t.goal = g;
        }
        t.groups = t.world.sense(&mut t.rng);
        self.status = "back at the start, new goal".into();
    }

    // ----- worth initialisation -----

    /// `l` in teleop: the recording if it has avoid rows, else the demonstrations file.
    pub fn open_init(&mut self) {
        let src = if self.teleop.avoid_rows() > 0 { Source::Recording } else { Source::File };
        if self.build_init(src) {
            self.screen = Screen::Init;
        }
    }

    /// Computes Fig. 5's counts from `src`; false (with a status message) on failure.
    fn build_init(&mut self, src: Source) -> bool {
        let (rows, label) = match src {
            Source::Recording => (self.teleop.rows.clone(), format!("{} (this recording)", self.teleop.label)),
            Source::File => match crate::demo::file::read(&self.ws.demos_path) {
                Ok(r) => (r, self.ws.demos_label.clone()),
                Err(e) => {
                    self.status = format!("cannot learn from the demonstrations: {e}");
                    return false;
                }
            },
        };
        let pairs = pairs_of(&self.ws.cfg, &rows);
        let counts = init::count(&pairs, &self.ws.cfg.fuzzy, self.ws.cfg.init.top_rules);
        let fit = lse::fit(&pairs, &self.ws.cfg.fuzzy, self.ws.cfg.lse.svd_cutoff);
        let mut rng = rng_for(self.ws.seed, &[stream::INIT]);
        let policy = self.method.initial_policy(&self.ws.cfg, &counts, &fit, &mut rng);
        self.init = Some(InitState { source: src, label, pairs: pairs.len(), counts, method: self.method, policy });
        true
    }

    /// Starts a fresh learning run of the current method (from the init screen's worths).
    pub fn start_learning(&mut self) {
        if self.init.is_none() && !self.build_init(Source::File) {
            return;
        }
        let Some(i) = &self.init else { return };
        let learning = Learning::new(self.ws.arena.clone(), self.ws.cfg.clone(), i.policy.clone(), self.ws.seed);
        let mut history = WorthHistory::new(HISTORY_POINTS);
        if let Some(w) = learning.runner.policy.worths() {
            history.record(0, w);
        }
        let mut trail = Bounded::new(TRAIL_POINTS);
        trail.push(learning.runner.world.pose.pos());
        let (source_label, npairs) = (i.label.clone(), i.pairs);
        let prev = self.learn.as_ref();
        self.learn = Some(LearnState {
            method: self.method,
            learning,
            history,
            rule: prev.map_or(RULE_23, |l| l.rule),
            episode_failures: Bounded::new(EPISODE_POINTS),
            trail,
            speed_index: prev.map_or(6, |l| l.speed_index),
            fastest: prev.is_some_and(|l| l.fastest),
            paused: false,
            last: None,
            flash: 0,
            source_label,
            pairs: npairs,
        });
        self.screen = Screen::Learn;
        self.status = format!("{} learning from seed {}", self.method.label(), self.ws.seed);
    }

    /// The greedy test of the current worths on every route of every test arena.
    pub fn run_tests(&mut self) {
        let Some(l) = &self.learn else { return };
        if self.ws.tests.iter().all(|a| a.routes.is_empty()) {
            self.status = "no test arena with routes".into();
            return;
        }
        let policy = l.learning.runner.policy.to_greedy();
        let mut results = Vec::new();
        for (ai, a) in self.ws.tests.iter().enumerate() {
            for r in 0..a.routes.len() {
                results
                    .push((ai, run_route(a.clone(), self.ws.cfg.clone(), policy.clone(), r, self.ws.seed, ai as u64)));
            }
        }
        self.test = Some(TestState { method: l.method, results, arena_index: 0, after_learning: l.learning.done });
        self.screen = Screen::Test;
    }

    // ----- time -----

    /// Advances what runs by itself: learning (a number of steps, or a time budget at
    /// "fastest") and real-time teleop. Returns whether anything changed.
    pub fn tick(&mut self, now: Instant) -> bool {
        let mut changed = false;
        if self.teleop.flash > 0 {
            self.teleop.flash -= 1;
            changed = true;
        }
        if self.screen == Screen::Teleop && self.teleop.realtime {
            let due = self.teleop.last_tick.is_none_or(|t| now.duration_since(t) >= REALTIME_TICK);
            if due {
                self.teleop.last_tick = Some(now);
                let d = match self.teleop.held {
                    Some((d, at)) if now.duration_since(at) <= HOLD_TIMEOUT => d,
                    _ => {
                        self.teleop.held = None;
                        Dir::Straight
                    }
                };
                self.teleop_step(d);
                changed = true;
            }
        }
        if self.screen == Screen::Learn
            && let Some(l) = &mut self.learn
        {
            if l.flash > 0 {
                l.flash -= 1;
                changed = true;
            }
            if !l.paused && !l.learning.done {
                if l.fastest {
                    step_learning(l, u32::MAX, Some(now + FAST_BUDGET));
                } else {
                    let n = l.speed();
                    step_learning(l, n, Some(now + FAST_BUDGET));
                }
                changed = true;
            }
        }
        changed
    }

    /// Current firing of rule `rule` in the learning view (for the progress box).
    pub fn learn_mu(&self, rule: usize) -> f64 {
        self.learn.as_ref().map_or(0.0, |l| {
            let r = &l.learning.runner;
            Firing::new(&Inputs::new(&r.groups(), r.theta()), &self.ws.cfg.fuzzy).mu_of(rule)
        })
    }
}

/// Steps learning up to `n` steps, stopping early at `deadline` (checked every 64).
pub fn step_learning(l: &mut LearnState, n: u32, deadline: Option<Instant>) {
    for k in 0..n {
        if k % 64 == 63 && deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let Some((info, ended)) = l.learning.step() else { break };
        if info.learned
            && let Some(w) = l.learning.runner.policy.worths()
        {
            l.history.record(l.learning.runner.learn_steps, w);
        }
        if info.failure {
            l.flash = FLASH_FRAMES;
        }
        l.last = Some(info);
        if let Some(rec) = ended {
            l.episode_failures.push(rec.failures);
            l.trail.clear();
        }
        l.trail.push(l.learning.runner.world.pose.pos());
    }
}

fn is_arrow(c: KeyCode) -> bool {
    matches!(c, KeyCode::Up | KeyCode::Left | KeyCode::Right)
}

/// `m` cycles the methods worth watching side by side.
pub fn next_method(m: Method) -> Method {
    match m {
        Method::Sfsl => Method::Fsl,
        Method::Fsl => Method::SfslP,
        _ => Method::Sfsl,
    }
}

fn pairs_of(cfg: &Config, rows: &[DemoRow]) -> Vec<Pair> {
    rows.iter()
        .filter(|r| cfg.init.rows == RowSelection::All || r.mode == Behaviour::Avoid)
        .map(DemoRow::pair)
        .collect()
}
