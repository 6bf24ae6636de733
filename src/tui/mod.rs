//! The terminal workbench: an ASCII arena, arrow-key teleop that records
//! demonstrations, the worth initialisation, and live FSL with Fig. 10's worth chart.
//!
//! The loop polls input at a steady rate, advances learning within a time budget per
//! frame (so keys are answered within a frame at every speed), and redraws only when
//! something changed. The terminal is restored on every exit and on a panic: raw mode,
//! the alternate screen and any keyboard enhancement flags pushed.

pub(crate) mod app;
pub(crate) mod arena_view;
pub(crate) mod history;
pub(crate) mod pacing;
pub(crate) mod picker;
pub(crate) mod rule_view;
pub(crate) mod screens;
pub(crate) mod widgets;

pub use app::{App, MIN_SIZE, Screen, Setup};
pub use arena_view::ArenaView;
pub use history::{Bounded, WorthHistory};
pub use picker::CONTROLLERS_DIR;
pub use screens::Source;
pub use screens::Workspace;
pub use screens::compare::Compare;
pub use screens::init::Init;
pub use screens::learn::{HISTORY_POINTS, Learn};
pub use screens::teleop::{Recording, TRAIL_POINTS, Teleop};

use ratatui::crossterm::event::{
    self, Event, KeyboardEnhancementFlags, PopKeyboardEnhancementFlags, PushKeyboardEnhancementFlags,
};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::supports_keyboard_enhancement;
use std::io::{IsTerminal, stdout};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::agent::Method;
use crate::demo::{self, DemoWriter};
use crate::error::{Error, InputError};
use crate::experiment::SavedController;
use crate::experiment::setup::{self, Sources};

/// What the command line asks of the workbench.
#[derive(Debug, Clone)]
pub struct Launch {
    /// The arena driven in, the test arenas of `e`, the demonstrations learned from when
    /// the recording has none, the configuration.
    pub inputs: Sources,
    /// The learning run's seed.
    pub seed: u64,
    /// The recording (appended to when it exists), or none.
    pub record: Option<PathBuf>,
    /// The method learning starts with.
    pub method: Method,
    /// Open straight into live learning.
    pub learn: bool,
    /// Open straight into compare mode with these two learners.
    pub compare: Option<(Method, Method)>,
    /// Go on learning from this controller file.
    pub resume: Option<PathBuf>,
}

/// What the workbench can fail with.
#[derive(Debug, thiserror::Error)]
pub enum TuiError {
    /// Bad input (reported before the terminal is taken over), or an output.
    #[error(transparent)]
    Engine(#[from] Error),
    /// The terminal could not be set up or drawn to.
    #[error("terminal: {0}")]
    Terminal(#[source] std::io::Error),
    /// The workbench was started without a terminal to draw on.
    #[error("the workbench needs a terminal; use --batch for the headless experiment")]
    NoTerminal,
}

impl From<InputError> for TuiError {
    fn from(e: InputError) -> Self {
        TuiError::Engine(e.into())
    }
}

/// Loads and checks the inputs (bad input is reported before the terminal is taken
/// over), opens the recording, and runs the workbench until the user quits.
pub fn launch(l: Launch) -> Result<(), TuiError> {
    let src = &l.inputs;
    let cfg = setup::load_config(src.config.as_deref(), src.no_noise)?;
    let arena = setup::load_arena(&src.train, &cfg)?;
    crate::task::Env::new(arena.clone(), &cfg).check_room()?;
    let tests = setup::load_tests(&setup::test_paths(&src.tests), &cfg, false)?;
    let demos_given = src.demos.clone().unwrap_or_else(|| setup::DEFAULT_DEMOS.into());
    let demos_path = setup::resolve(&demos_given);
    // A controller to go on from is read and checked before the terminal is taken over.
    let resume = match &l.resume {
        Some(p) => {
            let saved = SavedController::load(p)?;
            saved.resume_learning(arena.clone(), &cfg).map_err(|m| InputError::invalid(p, m))?;
            Some((saved, crate::error::path_label(p)))
        }
        None => None,
    };
    // The controller's own settings and seed, on every screen.
    let (cfg, seed) = match &resume {
        Some((s, _)) => (s.controller.apply(&cfg), s.seed),
        None => (cfg, l.seed),
    };
    if l.learn && resume.is_none() {
        // The rule of the batch: a supervised method needs demonstration pairs.
        let supervised = match l.compare {
            Some((a, b)) => a.supervised() || b.supervised(),
            None => l.method.supervised(),
        };
        if supervised { setup::load_demos(&demos_path).map(drop)? } else { demo::read(&demos_path).map(drop)? }
    }
    if !stdout().is_terminal() {
        return Err(TuiError::NoTerminal);
    }
    // An existing recording is checked and locked now; a new one is made at the first
    // recorded row, so a session that records nothing leaves no file.
    let (recording, existing, label) = match &l.record {
        Some(p) if p.exists() => {
            let (w, rows) = DemoWriter::append(p)?;
            (Recording::Open(Box::new(w)), rows, crate::error::path_label(p))
        }
        Some(p) => {
            crate::files::check_file_target(p)?;
            (Recording::New(p.clone()), Vec::new(), crate::error::path_label(p))
        }
        None => (Recording::Off, Vec::new(), String::new()),
    };
    let ws = Workspace {
        cfg,
        arena_label: crate::error::path_label(&src.train),
        arena,
        tests,
        demos_label: crate::error::path_label(&demos_given),
        demos_path,
        seed,
        config_label: src
            .config
            .as_ref()
            .map(|p| p.file_name().map_or(crate::error::path_label(p), |n| n.to_string_lossy().into_owned())),
        controllers: PathBuf::from(picker::CONTROLLERS_DIR),
    };
    let mut app = App::new(Setup { ws, method: l.method, recording, record_label: label, existing_rows: existing });
    match (&resume, l.learn, l.compare) {
        (Some((saved, label)), _, _) => app.resume(saved, label).map_err(|m| InputError::invalid(label.as_ref(), m))?,
        (None, _, Some((a, b))) => app.start_compare(a, b),
        (None, true, None) => app.start_learning(),
        (None, false, None) => {}
    }
    run(app).map_err(TuiError::Terminal)?;
    if let Some(p) = &l.record {
        use std::io::Write;
        let what =
            if p.exists() { format!("demonstrations recorded in {}", p.display()) } else { "nothing recorded".into() };
        let _ = writeln!(std::io::stderr(), "{what}");
    }
    Ok(())
}

/// Frame period: at most about 60 redraws a second.
const FRAME: Duration = Duration::from_millis(16);

static KEYBOARD_FLAGS: AtomicBool = AtomicBool::new(false);

fn restore() {
    if KEYBOARD_FLAGS.swap(false, Ordering::SeqCst) {
        let _ = execute!(stdout(), PopKeyboardEnhancementFlags);
    }
    ratatui::restore();
}

/// Runs the workbench until the user quits.
pub fn run(mut app: App) -> std::io::Result<()> {
    // Our hook first, so that ratatui's (installed by init) restores the screen and
    // then ours pops the keyboard flags before the panic message prints.
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore();
        prev(info);
    }));
    let mut terminal = ratatui::try_init()?;
    if supports_keyboard_enhancement().unwrap_or(false)
        && execute!(stdout(), PushKeyboardEnhancementFlags(KeyboardEnhancementFlags::REPORT_EVENT_TYPES)).is_ok()
    {
        KEYBOARD_FLAGS.store(true, Ordering::SeqCst);
    }
    let result = event_loop(&mut terminal, &mut app);
    restore();
    result
}

fn event_loop(terminal: &mut ratatui::DefaultTerminal, app: &mut App) -> std::io::Result<()> {
    let mut dirty = true;
    let mut next_frame = Instant::now();
    while !app.quitting() {
        if dirty {
            terminal.draw(|f| f.render_widget(&*app, f.area()))?;
            dirty = false;
        }
        // Wait for input until the next frame is due.
        let now = Instant::now();
        let wait = next_frame.saturating_duration_since(now);
        if event::poll(wait)? {
            // Drain everything pending, so held keys never queue up behind frames.
            loop {
                match event::read()? {
                    Event::Key(k) => app.on_key(k, Instant::now()),
                    Event::Resize(..) => {}
                    _ => {}
                }
                dirty = true;
                if app.quitting() || !event::poll(Duration::ZERO)? {
                    break;
                }
            }
        }
        let now = Instant::now();
        if now >= next_frame {
            next_frame = now + FRAME;
            if app.tick(now) {
                dirty = true;
            }
        }
    }
    Ok(())
}
