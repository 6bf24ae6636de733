//! The workbench's screens, one file each with its state, its keys and its drawing, as
//! ratatui's demo2 gives each tab its own file: [`teleop`], [`init`] (Fig. 5), [`learn`]
//! (live FSL, Fig. 10) and [`test`](mod@test) (the greedy test). A screen answers a key with an
//! [`Action`] when the answer needs the rest of the workbench; [`App`](super::App) does
//! it.

pub(crate) mod compare;
pub(crate) mod init;
pub(crate) mod learn;
pub(crate) mod teleop;
pub(crate) mod test;

use std::path::PathBuf;
use std::sync::Arc;

use crate::agent::Method;
use crate::config::Config;
use crate::draw::RasterCache;
use crate::sim::Arena;
use init::Source;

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
pub struct Ctx<'a> {
    pub ws: &'a Workspace,
    pub raster: &'a RasterCache,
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
    /// Save the learning run's controller under `controllers/`.
    SaveController,
    /// Open the picker of saved controllers.
    OpenPicker,
}
