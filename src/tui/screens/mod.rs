//! The workbench's screens, one file each with its state, its keys and its drawing, as
//! ratatui's demo2 gives each tab its own file: [`teleop`], [`init`] (Fig. 5), [`learn`]
//! (live FSL, Fig. 10), [`test`](mod@test) (the greedy test) and [`compare`]. Each
//! implements [`Component`] (gitui's component shape: keys, time, drawing, its key list and
//! help text), so [`App`](super::App) dispatches to the screen that is up in one place. A screen answers a key with an [`Action`] when the answer needs the
//! rest of the workbench; the app does it.
//!
//! This module is what the screens share (the workspace, the contexts they draw and
//! answer keys in, the [`Component`] trait, the [`Action`]s); the list of the screens is
//! the app's ([`Screen`](super::Screen) beside `Screens` in `app.rs`). A new screen is
//! its file, its variant and field there, and its line in `Screens::get` and
//! `Screens::get_mut`.

pub(crate) mod compare;
pub(crate) mod init;
pub(crate) mod learn;
pub(crate) mod teleop;
pub(crate) mod test;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::KeyEvent;
use ratatui::layout::Rect;

use crate::agent::Method;
use crate::config::Config;
use crate::draw::RasterCache;
use crate::sim::Arena;

/// What the workbench works on: the model, the arenas, the demonstrations, the seed.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The model's parameters.
    pub cfg: Config,
    /// The arena driven and learned in.
    pub arena: Arc<Arena>,
    /// How the arena was named on the command line (shown in titles).
    pub arena_label: String,
    /// The arenas of the greedy test (`e`).
    pub tests: Vec<Arc<Arena>>,
    /// The demonstrations learned from when the recording has none.
    pub demos_path: PathBuf,
    /// How the demonstrations file is named on screen.
    pub demos_label: String,
    /// The learning run's seed.
    pub seed: u64,
    /// The configuration file given (`--config`), as the screens' headers name it.
    pub config_label: Option<String>,
    /// Where `s` saves controllers and `o` looks for them (`controllers/`).
    pub controllers: PathBuf,
}

/// Frames a failure flashes the robot.
pub const FLASH_FRAMES: u32 = 6;

/// What a screen draws from besides its own state.
pub struct RenderCtx<'a> {
    pub ws: &'a Workspace,
    pub raster: &'a RasterCache,
}

/// What a screen answers a key or a tick with besides its own state: what it draws from,
/// the time, and the status line it may write.
pub struct EventCtx<'a> {
    pub ctx: RenderCtx<'a>,
    pub now: Instant,
    pub status: &'a mut String,
}

/// One screen of the workbench.
pub(crate) trait Component {
    /// Answers a key press (or a repeat of a key that repeats).
    fn on_key(&mut self, k: KeyEvent, cx: &mut EventCtx) -> Option<Action>;
    /// Advances what runs by itself while the screen is up; whether anything changed.
    fn tick(&mut self, _cx: &mut EventCtx) -> bool {
        false
    }
    /// Draws the screen's body.
    fn render(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer);
    /// The keys of the footer and the help page: (key, what it does).
    fn keys(&self) -> &'static [(&'static str, &'static str)];
    /// The help page's "what it shows".
    fn help(&self) -> &'static [&'static str];
}

/// Where the worth initialisation takes its demonstrations from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// This session's teleop recording.
    Recording,
    /// The demonstration file (`--demos`, `demos/training.csv` by default).
    File,
}

/// What a screen asks of the workbench.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Action {
    /// A line for the status bar.
    Say(String),
    /// Back to teleop.
    Teleop,
    /// Back to the learning screen.
    Learn,
    /// The worth initialisation of the recording (if it has avoid rows) or the file.
    OpenInit,
    /// The recording as a controller on its own (`init`), tested as the batch tests it.
    JudgeRecording,
    /// The worth initialisation of `method` from `source`.
    Init { method: Method, source: Source },
    /// The person chose `source` (`d`): the worth initialisation from it, and the choice
    /// kept for the next `l`.
    ChooseSource { method: Method, source: Source },
    /// A fresh learning run from the worth initialisation shown.
    StartLearning,
    /// A fresh learning run of another method from the same demonstrations.
    RestartWith(Method),
    /// The greedy test of the current worths.
    RunTests,
    /// Two learners side by side: the method shown and another.
    Compare,
    /// A fresh race of these two methods (`m` and `r` on the compare screen).
    CompareWith(Method, Method),
    /// Save the learning run's controller under `controllers/`.
    SaveController,
    /// Open the picker of saved controllers.
    OpenPicker,
}
