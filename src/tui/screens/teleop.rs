//! Teleop: the keyboard joystick. Each arrow press is one control step of the task's
//! environment and, while recording, one demonstration row (flushed as it is made). In
//! real-time mode the robot moves at 10 Hz and held arrows steer.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use super::{Action, Component, EventCtx, FLASH_FRAMES, RenderCtx};
use crate::control::fuzzy::{Antecedents, N_RULES, short_rule};
use crate::control::reward::{closeness, is_failure};
use crate::demo::MAX_DEMO_ROWS;
use crate::demo::quality::{Fault, Quality};
use crate::demo::{DemoRow, DemoWriter};
use crate::learn::fsl::CANDIDATES;
use crate::learn::init::{Counts, count_pair};
use crate::seeds::{SimRng, rng_for, stream};
use crate::sim::Pose;
use crate::task::{Env, Episode};
use crate::tui::history::Bounded;
use crate::tui::rule_view::favourite_of;
use crate::tui::widgets::{DIM, LABEL, LiveArena, fit_line, fit_title, kv, signed_deg, split_side, wrap};

/// Avoid rows after which a recording whose avoid rows all drove straight on is warned of.
pub const STRAIGHT_WARNING: usize = 5;
/// The warning's colour.
const WARN: Style = Style::new().fg(ratatui::style::Color::Yellow);
/// Turn sizes of the keyboard joystick (degrees).
pub const TURN_SIZES: [f64; 6] = [5.0, 10.0, 15.0, 20.0, 30.0, 45.0];
/// Trail points kept (one per step).
pub const TRAIL_POINTS: usize = 4000;
/// Real-time teleop tick.
pub const REALTIME_TICK: Duration = Duration::from_millis(100);
/// In real-time mode without key-release events, a key counts as held this long after
/// its last press or repeat.
pub const HOLD_TIMEOUT: Duration = Duration::from_millis(160);

/// An arrow of the joystick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    Straight,
    Left,
    Right,
}

/// (1, 1) for an avoid row that drove straight on, (1, 0) for another avoid row, else (0, 0).
fn avoid_tally(r: &DemoRow) -> (usize, usize) {
    let avoid = r.mode == crate::control::behaviour::Behaviour::Avoid;
    (usize::from(avoid), usize::from(avoid && r.action_deg == 0.0))
}

/// Whether a key is one of the joystick's steering arrows.
pub fn is_arrow(c: KeyCode) -> bool {
    matches!(c, KeyCode::Up | KeyCode::Left | KeyCode::Right)
}

/// The teleop screen's state.
#[derive(Debug)]
pub struct Teleop {
    env: Env,
    rng: SimRng,
    /// Where `r` puts the robot back.
    start: Pose,
    writer: Option<DemoWriter>,
    /// A recording not created yet: the file is made at the first recorded row.
    pending: Option<PathBuf>,
    /// What the screen calls the recording (a path relative to the working directory).
    label: String,
    /// Rows in the file: those there before and those recorded now.
    rows: Vec<DemoRow>,
    /// Of those rows, the avoid rows and those of them that drove straight on: counted as
    /// rows arrive, never by a scan on the step or the frame.
    avoid: (usize, usize),
    recording: bool,
    turn_index: usize,
    realtime: bool,
    /// The direction held in real-time mode and when it was last reported.
    held: Option<(Dir, Instant)>,
    last_tick: Option<Instant>,
    /// Contacts with a solid (a move blocked or sliding; backing up into one too).
    collisions: u32,
    /// Control steps that learning counts as a failure (Eq. 11: a contact, or N =
    /// max(4 S_left, 4 S_right, S_front) at the threshold): what the recording's rows
    /// hold, where the contacts alone once said 0 for a careful driver.
    failures: u32,
    goals: u32,
    trail: Bounded<[f64; 2]>,
    flash: u32,
    /// Real time stopped at a contact: the robot waits for the next arrow.
    stalled: bool,
    /// Fig. 5's counts of the rows recorded so far, and how many rows they cover (made
    /// as rows arrive, at drawing time).
    counts: std::cell::RefCell<(usize, Counts)>,
    /// The stamp of a new recording (made at its first row).
    stamp: Option<crate::demo::Stamp>,
    /// The recording judged as teaching, row by row, and the faults already told on the
    /// status line (each is told once; the panel shows them while they hold).
    quality: Quality,
    told: Vec<Fault>,
    /// The last `c`: the recording as a controller, and the rows it was made of.
    verdict: Option<(usize, String)>,
    /// The verdict before the last `c` (at its row count), to see teaching change it.
    earlier: Option<(usize, String)>,
}

/// Where teleop records.
#[derive(Debug)]
pub enum Recording {
    /// Not recording (`sfsl train`).
    Off,
    /// An open recording (an existing file appended to, or a test's writer).
    Open(Box<DemoWriter>),
    /// A new file, made at the first recorded row (no empty file when nothing is driven).
    New(PathBuf),
}

impl Teleop {
    /// The robot in `env`'s arena at a start drawn from the seed's teleop stream, facing
    /// its goal (as the test routes do), recording to `recording` after `rows`. `env`
    /// should slide ([`Env::sliding`]): a person is never trapped against a wall.
    pub fn new(mut env: Env, seed: u64, recording: Recording, label: String, rows: Vec<DemoRow>) -> Teleop {
        let (writer, pending) = match recording {
            Recording::Off => (None, None),
            Recording::Open(w) => (Some(*w), None),
            Recording::New(p) => (None, Some(p)),
        };
        let mut rng = rng_for(seed, &[stream::TELEOP]);
        if env.reset(Episode::Sampled { face_goal: true }, &mut rng).is_err() {
            // No room for a start and goal: the centre (the arena was checked before).
            let a = env.world().arena();
            let pose = Pose { x: a.width / 2.0, y: a.height / 2.0, heading: 0.0 };
            let _ = env.reset(Episode::At { pose, goal: Some([0.0, 0.0]) }, &mut rng);
        }
        let start = env.start();
        let mut trail = Bounded::new(TRAIL_POINTS);
        trail.push(start.pos());
        let mut quality = Quality::default();
        for r in &rows {
            quality.push(r, env.reward_config());
        }
        let told = quality.kinds();
        Teleop {
            env,
            rng,
            start,
            recording: writer.is_some() || pending.is_some(),
            writer,
            pending,
            label,
            avoid: rows.iter().map(avoid_tally).fold((0, 0), |(a, z), (x, y)| (a + x, z + y)),
            rows,
            turn_index: 2,
            realtime: false,
            held: None,
            last_tick: None,
            collisions: 0,
            failures: 0,
            goals: 0,
            trail,
            flash: 0,
            stalled: false,
            counts: std::cell::RefCell::new((0, Counts::default())),
            stamp: None,
            quality,
            told,
            verdict: None,
            earlier: None,
        }
    }

    /// The stamp a new recording starts with: the configuration and arena it is made in.
    pub fn with_stamp(mut self, stamp: Option<crate::demo::Stamp>) -> Teleop {
        self.stamp = stamp;
        self
    }

    /// Fig. 5's counts of the recorded rows, brought up to date.
    fn counts(&self, cfg: &crate::config::Config) -> Counts {
        {
            let mut c = self.counts.borrow_mut();
            if c.0 < self.rows.len() {
                let a = Antecedents::new(cfg);
                for r in &self.rows[c.0..] {
                    if r.mode == crate::control::behaviour::Behaviour::Avoid {
                        let p = r.pair();
                        let f = a.firing(&p.groups, p.theta_deg);
                        count_pair(&mut c.1, &f, p.action_deg, cfg.init.top_rules);
                    }
                }
                c.0 = self.rows.len();
            }
        }
        // A copy (1.2 kB), so no borrow outlives the call.
        self.counts.borrow().1.clone()
    }

    /// The rule that fires most now and how many recorded pairs count for it (what this
    /// drive teaches it), or None in open space (goal seeking: no rule learns there).
    pub fn firing_rule(&self, cfg: &crate::config::Config) -> Option<(usize, f64, u32)> {
        let obs = self.env.observation();
        if obs.behaviour != crate::control::behaviour::Behaviour::Avoid {
            return None;
        }
        let f = Antecedents::new(cfg).firing(&obs.groups, obs.theta_deg);
        let (rule, mu) = f.iter().max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))?;
        let pairs = self.counts(cfg).0[rule].iter().sum();
        Some((rule, mu, pairs))
    }

    /// Whether there is a recording (open, or made at the first row).
    fn records(&self) -> bool {
        self.writer.is_some() || self.pending.is_some()
    }

    /// The turn size of the arrow keys, degrees.
    pub fn turn(&self) -> f64 {
        TURN_SIZES[self.turn_index]
    }

    /// The rows of the recording, those there before included.
    pub fn rows(&self) -> &[DemoRow] {
        &self.rows
    }

    /// Rows recorded with mode `avoid`.
    pub fn avoid_rows(&self) -> usize {
        self.avoid_and_straight().0
    }

    /// The avoid rows, and how many of them drove straight on (↑, 0°): the pairs SFSL
    /// learns avoidance from, and those that teach it nothing of turning away.
    pub fn avoid_and_straight(&self) -> (usize, usize) {
        self.avoid
    }

    /// How the recording is named on screen.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// Whether the robot moves in real time.
    pub fn realtime(&self) -> bool {
        self.realtime
    }

    /// The environment driven.
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// A key release: in real time, the held arrow is let go.
    pub(crate) fn on_release(&mut self, code: KeyCode) {
        if self.realtime && is_arrow(code) {
            self.held = None;
        }
    }

    /// One joystick step: records the state and the command, then moves.
    pub fn step(&mut self, d: Dir, status: &mut String) {
        let cmd = match d {
            Dir::Straight => 0.0,
            Dir::Left => -self.turn(),
            Dir::Right => self.turn(),
        };
        let row = DemoRow::new(self.rows.len(), self.env.world().pose(), self.env.observation(), cmd);
        let mut warn = false;
        if self.recording
            && let Some(p) = self.pending.take()
        {
            match DemoWriter::create_stamped(&p, self.stamp.as_ref()) {
                Ok(w) => self.writer = Some(w),
                Err(e) => {
                    self.recording = false;
                    *status = format!("recording stopped: {e}");
                }
            }
        }
        if self.recording
            && let Some(w) = &mut self.writer
        {
            match w.write(&row) {
                Ok(()) => {
                    if self.rows.len() < MAX_DEMO_ROWS {
                        let (a, z) = avoid_tally(&row);
                        self.avoid = (self.avoid.0 + a, self.avoid.1 + z);
                        self.rows.push(row);
                        self.quality.push(&row, self.env.reward_config());
                        // Driving ↑ past obstacles records pairs that all say 0°: said
                        // once, when it becomes true of the first STRAIGHT_WARNING avoid rows.
                        warn = a == 1 && self.avoid == (STRAIGHT_WARNING, STRAIGHT_WARNING);
                    }
                }
                Err(e) => {
                    self.recording = false;
                    self.writer = None;
                    *status = format!("recording stopped: {e}");
                }
            }
        }
        let t = self.env.step(cmd, &mut self.rng);
        let failed = is_failure(self.env.reward_config(), &self.env.observation().groups, t.contact);
        self.failures += u32::from(failed);
        self.after_move(t.contact, t.moved_cm, t.reached, status);
        if warn {
            *status = format!("{STRAIGHT_WARNING} avoid rows, all 0° (↑): steer ← → near obstacles");
        }
        // A fault of the whole recording so far, the first time it holds.
        if let Some(f) = self.quality.kinds().into_iter().find(|f| !self.told.contains(f)) {
            self.told.push(f);
            *status = format!("teaching: {}", self.quality.brief(f));
        }
    }

    /// `g`: places the robot where a rule the recording has no pair for fires most (a pose
    /// of the arena's free space, facing one of 16 headings, toward the current goal), so
    /// a person fills the coverage map's gaps in a few presses. Says which rule, or that
    /// the rules left cannot fire in this arena.
    pub fn guide(&mut self, cfg: &crate::config::Config, status: &mut String) {
        let counts = self.counts(cfg);
        let uncovered: Vec<usize> = (0..N_RULES).filter(|&r| counts.0[r].iter().sum::<u32>() == 0).collect();
        if uncovered.is_empty() {
            *status = "every rule has pairs: g has no gap to fill".into();
            return;
        }
        let a = Antecedents::new(cfg);
        let goal = self.env.goal();
        let (w, h) = (self.env.world().arena().width, self.env.world().arena().height);
        let mut probe = self.env.clone();
        let mut rng = rng_for(1, &[stream::TELEOP]);
        // The best (μ, rule, pose) over a 3 cm grid and 16 headings: the highest firing of
        // any uncovered rule, ties to the lower rule.
        let mut best: Option<(f64, usize, Pose)> = None;
        let step = 3.0;
        let mut x = step;
        while x < w {
            let mut y = step;
            while y < h {
                for k in 0..16 {
                    let heading = f64::from(k) * std::f64::consts::TAU / 16.0;
                    let pose = Pose { x, y, heading };
                    let Ok(obs) = probe.reset(Episode::At { pose, goal: Some(goal) }, &mut rng) else { continue };
                    if probe.world().gap() < 0.5 || obs.behaviour != crate::control::behaviour::Behaviour::Avoid {
                        continue;
                    }
                    for (rule, mu) in a.firing(&obs.groups, obs.theta_deg).iter() {
                        if uncovered.contains(&rule)
                            && best.is_none_or(|(m, r, _)| mu > m + 1e-12 || ((mu - m).abs() <= 1e-12 && rule < r))
                        {
                            best = Some((mu, rule, pose));
                        }
                    }
                }
                y += step;
            }
            x += step;
        }
        match best {
            Some((mu, rule, pose)) => {
                let _ = self.env.reset(Episode::At { pose, goal: Some(goal) }, &mut self.rng);
                self.trail.clear();
                self.trail.push(pose.pos());
                // Within 60 columns: the rule, its firing here, what is left.
                *status = format!(
                    "g: rule {} ({}), μ {mu:.2}, no pair yet: steer ({} left)",
                    rule + 1,
                    short_rule(rule),
                    uncovered.len()
                );
            }
            None => {
                *status = format!("the {} rules without pairs fire nowhere in this arena", uncovered.len());
            }
        }
    }

    /// Keeps what `c` found of the recording as it is now.
    pub fn set_verdict(&mut self, words: String) {
        let was = self.verdict.replace((self.rows.len(), words));
        if let Some(w) = was.filter(|w| w.0 != self.rows.len()) {
            self.earlier = Some(w);
        }
    }

    /// Control steps learning counts as failures (Eq. 11), and contacts.
    pub fn failures_and_contacts(&self) -> (u32, u32) {
        (self.failures, self.collisions)
    }

    /// The recording judged as teaching so far (every row, not only the first).
    pub fn quality(&self) -> &Quality {
        &self.quality
    }

    fn after_move(&mut self, contact: bool, moved: f64, reached: bool, status: &mut String) {
        if contact {
            self.collisions += 1;
            self.flash = FLASH_FRAMES;
            if moved < 0.5 {
                *status = "blocked by a solid: turn away (← →) and drive on, or back up (↓)".into();
            } else {
                *status = "touching a solid: sliding along it".into();
            }
            // Real time does not keep pushing into the solid: it waits for an arrow.
            if self.realtime {
                self.stalled = true;
                self.held = None;
            }
        } else if status.starts_with("touching a solid") || status.starts_with("blocked by a solid") {
            // Free again: the contact message goes with the contact.
            status.clear();
        }
        self.trail.push(self.env.world().pose().pos());
        if reached {
            self.goals += 1;
            // With no room for another goal, the leg goes on toward the one reached.
            let _ = self.env.next_leg(&mut self.rng);
            *status = format!("goal {} reached; a new goal is drawn", self.goals);
        }
    }

    fn reset(&mut self, status: &mut String) {
        if self.env.reset(Episode::At { pose: self.start, goal: None }, &mut self.rng).is_err() {
            let goal = Some(self.env.goal());
            let _ = self.env.reset(Episode::At { pose: self.start, goal }, &mut self.rng);
        }
        self.trail.clear();
        self.trail.push(self.start.pos());
        *status = "back at the start, new goal".into();
    }

    /// Counts the flash down when another screen is up.
    pub(crate) fn fade(&mut self) -> bool {
        if self.flash > 0 {
            self.flash -= 1;
            return true;
        }
        false
    }

    pub(crate) const KEYS: [(&'static str, &'static str); 12] = [
        ("↑", "straight"),
        ("← →", "turn"),
        ("↓", "back up"),
        ("l", "learn"),
        ("c", "judge"),
        ("g", "fill a gap"),
        ("[ ]", "turn size"),
        ("space", "pause rec"),
        ("t", "real-time"),
        ("r", "reset"),
        ("?", "keys"),
        ("q", "quit"),
    ];

    pub(crate) const HELP: [&'static str; 13] = [
        "",
        "Step mode: every arrow press is one control step (1 cm) and,",
        "while recording, one demonstration row. Hold an arrow to drive:",
        "the terminal's key repeat (about 25 presses a second) drives 60 cm in a few seconds.",
        "Left turns negative (the controller convention), Right positive.",
        "Near obstacles steer with ← →: those rows are the pairs SFSL learns avoiding from, and ↑ records 0°.",
        "A failure is learning's: a contact, or N = max(4 S_left, 4 S_right, S_front) at the threshold (the panel's N).",
        "Real-time (t): the robot moves at 10 Hz, held arrows steer; with none held it drives on only in the open.",
        "↓ backs up 1 cm (no row); at a failure (a contact, or N at the threshold) it also turns 15° away, so a wall at the side lets go.",
        "Rows are flushed to the file as they are made.",
        "The panel warns (⚠) when the whole recording teaches poorly: mostly straight on, one side, or into failures.",
        "c judges the recording as a controller on its own (no learning): the batch's routes and Failure Rate 2.",
        "g places the robot where a rule the recording has no pair for fires most: steer there to fill the gap.",
    ];
}

/// How far ↓ turns away from a solid it backs along (degrees).
const BACK_OUT_DEG: f64 = 15.0;

impl Component for Teleop {
    fn on_key(&mut self, k: KeyEvent, cx: &mut EventCtx) -> Option<Action> {
        let (now, status) = (cx.now, &mut *cx.status);
        let dir = match k.code {
            KeyCode::Up => Some(Dir::Straight),
            KeyCode::Left => Some(Dir::Left),
            KeyCode::Right => Some(Dir::Right),
            _ => None,
        };
        if let Some(d) = dir {
            if self.realtime {
                self.held = Some((d, now));
                self.stalled = false;
            } else {
                self.step(d, status);
            }
            return None;
        }
        match k.code {
            KeyCode::Down => {
                // Backing up is no control step: it cannot reach the goal. Straight back
                // slides along a solid at the robot's side and never leaves it, so from a
                // failure's state (learning's rule: a contact, or N at the threshold) ↓
                // also turns away from the side that reads nearer, as learning's recovery
                // backs up and turns away.
                let touching = self.env.world().gap() < 0.05;
                let failing = is_failure(self.env.reward_config(), &self.env.observation().groups, touching);
                let contact = self.env.back_up(1.0);
                let g = self.env.observe(&mut self.rng).groups;
                if failing || contact {
                    self.env.turn(if g.left >= g.right { BACK_OUT_DEG } else { -BACK_OUT_DEG });
                    self.env.observe(&mut self.rng);
                }
                self.after_move(contact, 1.0, false, status);
            }
            KeyCode::Char('[') => self.turn_index = self.turn_index.saturating_sub(1),
            KeyCode::Char(']') => self.turn_index = (self.turn_index + 1).min(TURN_SIZES.len() - 1),
            KeyCode::Char(' ') if self.records() => {
                self.recording = !self.recording;
                *status = if self.recording { "recording resumed".into() } else { "recording paused".into() };
            }
            KeyCode::Char(' ') => {
                *status =
                    "not recording: `sfsl teleop --out FILE` (or plain `sfsl`) opens teleop with a recording".into();
            }
            KeyCode::Char('t') => {
                self.realtime = !self.realtime;
                self.held = None;
                self.last_tick = Some(now);
                *status = if self.realtime {
                    "real-time mode: hold the arrows to steer".into()
                } else {
                    "step mode: one press, one step".into()
                };
            }
            KeyCode::Char('r') => self.reset(status),
            KeyCode::Char('l') => return Some(Action::OpenInit),
            KeyCode::Char('c') => return Some(Action::JudgeRecording),
            KeyCode::Char('g') => self.guide(&cx.ctx.ws.cfg, status),
            _ => {}
        }
        None
    }

    /// Real time: a step every tick, steered by the arrow held. The flash counts down.
    fn tick(&mut self, cx: &mut EventCtx) -> bool {
        let (now, status) = (cx.now, &mut *cx.status);
        let mut changed = false;
        if self.flash > 0 {
            self.flash -= 1;
            changed = true;
        }
        if self.realtime && !self.stalled && self.last_tick.is_none_or(|t| now.duration_since(t) >= REALTIME_TICK) {
            self.last_tick = Some(now);
            let d = match self.held {
                Some((d, at)) if now.duration_since(at) <= HOLD_TIMEOUT => Some(d),
                _ => {
                    self.held = None;
                    None
                }
            };
            // With no arrow held, real time drives on only in the open: near an obstacle a
            // row is a pair Fig. 5 learns from, and only the person makes pairs (real time
            // once drove five 0° pairs into a box on its own).
            if d.is_none() && self.env.observation().behaviour == crate::control::behaviour::Behaviour::Avoid {
                self.stalled = true;
                *status = "near an obstacle real time waits: steer ← → or hold ↑".into();
                return true;
            }
            self.step(d.unwrap_or(Dir::Straight), status);
            changed = true;
        }
        changed
    }

    fn render(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let (left, right) = split_side(area, 46);
        // The words in full where they fit, else short ("rec →"), and only then the
        // file's name shortened from its left: never a cut word.
        let rec = |short: bool| match (self.records(), self.recording, short) {
            (true, true, false) => format!("recording → {}", self.label),
            (true, false, false) => format!("recording paused → {}", self.label),
            (true, true, true) => format!("rec → {}", self.label),
            (true, false, true) => format!("paused → {}", self.label),
            (false, _, _) => "not recording".to_string(),
        };
        let parts = |short: bool| {
            [
                (3, "sfsl".to_string()),
                (1, "teleop".to_string()),
                (2, ctx.ws.arena_label.clone()),
                (0, rec(short)),
                (0, crate::error::count(self.rows.len() as u64, "row")),
            ]
        };
        let title = fit_title(&parts(false), 3, left.width);
        let title = if title.contains('…') { fit_title(&parts(true), 3, left.width) } else { title };
        LiveArena {
            title,
            env: &self.env,
            flash: self.flash > 0,
            start: self.start.pos(),
            trail: &self.trail,
            cache: ctx.raster,
        }
        .render(left, buf);
        let obs = self.env.observation();
        let g = obs.groups;
        let block = Block::bordered().title(" robot ");
        let inner = block.inner(right);
        block.render(right, buf);
        let narrow = inner.width < 40;
        let (l, f, r) = if narrow { ("L", "F", "R") } else { ("S_left", "S_front", "S_right") };
        // Eq. 11's reading, warned of from Eq. 10's "near" on: a failure at the threshold.
        let (n, rc) = (closeness(&g), self.env.reward_config());
        let reading = {
            let text = if narrow {
                format!(" N {n:.0}/{:.0}", rc.failure_n)
            } else {
                format!(" N (Eq. 11, sides x4) {n:.0} of {:.0}", rc.failure_n)
            };
            Line::from(Span::styled(text, if n >= rc.near_n { WARN } else { Style::new() }))
        };
        let lines = vec![
            kv(&[(l, format!("{:.0}", g.left)), (f, format!("{:.0}", g.front)), (r, format!("{:.0}", g.right))]),
            reading,
            kv(&[
                (if narrow { "θ" } else { "theta" }, signed_deg(obs.theta_deg)),
                (if narrow { "" } else { "behaviour" }, obs.behaviour.as_str().to_string()),
            ]),
            kv(&[
                (if narrow { "turn" } else { "turn size" }, format!("{:.0}°", self.turn())),
                (if narrow { "" } else { "mode" }, if self.realtime { "real-time" } else { "step" }.to_string()),
            ]),
            kv(&[
                (if narrow { "fail" } else { "failures (Eq. 11)" }, self.failures.to_string()),
                (if narrow { "hits" } else { "contacts" }, self.collisions.to_string()),
                ("goals", self.goals.to_string()),
            ]),
            {
                let (avoid, straight) = self.avoid_and_straight();
                let avoid_label = if narrow { "avoid" } else { "avoid rows" };
                let mut line = kv(&[("rows", self.rows.len().to_string()), (avoid_label, avoid.to_string())]);
                if avoid >= STRAIGHT_WARNING && straight == avoid {
                    // In place of kv's last separator.
                    line.spans.pop();
                    line.spans.push(Span::styled(if narrow { " all 0°" } else { " (all 0°: steer ← →)" }, WARN));
                }
                line
            },
            match self.firing_rule(&ctx.ws.cfg) {
                Some((rule, mu, pairs)) if narrow => Line::raw(format!(" rule {}  μ {mu:.2}  {pairs} pairs", rule + 1)),
                Some((rule, mu, pairs)) => kv(&[
                    ("rule", format!("{} ({})", rule + 1, short_rule(rule))),
                    ("μ", format!("{mu:.2}")),
                    ("its pairs", pairs.to_string()),
                ]),
                None if narrow => Line::from(Span::styled(" seeking (no rule learns)", DIM)),
                None => Line::from(Span::styled(" seeking: no rule learns here", DIM)),
            },
            Line::raw(""),
        ];
        let width = usize::from(inner.width).saturating_sub(1);
        let mut lines: Vec<Line<'static>> = lines.into_iter().map(|l| fit_line(l, width)).collect();
        // What is wrong with the recording as teaching, while it holds, and what `c`
        // found of it as a controller, before the hint.
        let faults = self.quality.faults();
        if !faults.is_empty() || self.verdict.is_some() {
            lines.pop();
            for (_, why) in &faults {
                lines.extend(wrap(&format!("⚠ {why}"), " ", WARN, width));
            }
            if let Some((at, words)) = &self.verdict {
                let since = self.rows.len() - at;
                let when = if since == 0 {
                    String::new()
                } else {
                    format!(" ({} ago: c again)", crate::error::count(since as u64, "row"))
                };
                lines.extend(wrap(&format!("as a controller: {words}{when}"), " ", Style::new(), width));
            }
            if let Some((at, words)) = &self.earlier {
                lines.extend(wrap(&format!("at row {at}: {words}"), " ", DIM, width));
            }
            lines.push(Line::raw(""));
        }
        lines.extend(wrap(
            "Drive to the goal G; in front of an obstacle, turn away. `l` learns from the rows recorded (or the demos file).",
            " ",
            DIM,
            width,
        ));
        // A tall panel also shows what the recording teaches each rule so far (Fig. 5's
        // counts): its pairs and the angle demonstrated most, the firing rule bold.
        if usize::from(inner.height) >= lines.len() + 2 + N_RULES && width >= 30 {
            let firing = self.firing_rule(&ctx.ws.cfg).map(|f| f.0);
            let counts = self.counts(&ctx.ws.cfg);
            lines.push(Line::raw(""));
            lines.push(Line::from(Span::styled(" rule        pairs  most chosen", LABEL)));
            for (i, row) in counts.0.iter().enumerate() {
                let n: u32 = row.iter().sum();
                let fav = favourite_of(row).map_or("-".to_string(), |j| format!("{:+}°", CANDIDATES[j]));
                let st = if firing == Some(i) {
                    Style::new().add_modifier(Modifier::BOLD)
                } else if n == 0 {
                    DIM
                } else {
                    Style::new()
                };
                lines.push(Line::from(Span::styled(
                    format!(" {:>2} {:<8} {n:>5}  {fav:>11}", i + 1, short_rule(i)),
                    st,
                )));
            }
        }
        Paragraph::new(lines).render(inner, buf);
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        &Self::KEYS
    }

    fn help(&self) -> &'static [&'static str] {
        &Self::HELP
    }
}
