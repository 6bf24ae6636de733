//! The experiment of Section 5: the episode loop and the learning protocol, the
//! methods, runs over seeds, statistics and reports.

pub mod batch;
pub mod episode;
pub mod figures;
pub mod methods;
pub mod report;
pub mod results;
pub mod seeds;
pub mod stats;
pub mod sweep;

pub use batch::{BatchResult, Experiment, RunResult, run_batch, run_one};
pub use episode::{Algo, EpisodeRecord, Learning, Policy, RouteResult, Runner, StepInfo, run_route};
pub use methods::Method;
