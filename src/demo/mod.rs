//! Demonstrations: the CSV files (and the names of new recordings), the scripted
//! supervisor, and what demonstrations give the learners.

pub mod file;
pub mod supervisor;

pub use file::{DemoRow, DemoWriter, new_recording_path, pairs, read};
pub use supervisor::{DemoSummary, Supervisor, write_demo};

use crate::config::Config;
use crate::learn::Supervision;

/// Fig. 5's counts and the least-squares fit of the rows the configuration selects
/// (`init.rows`: the avoid rows by default). The batch and the workbench both call this.
pub fn supervision(rows: &[DemoRow], cfg: &Config) -> Supervision {
    Supervision::new(pairs(rows, cfg.init.rows), cfg)
}
