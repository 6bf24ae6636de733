//! Running the experiment of Section 5: the protocol (learning episodes, greedy tests)
//! in [`protocol`], runs over seeds in [`batch`], the inputs and their checks in
//! [`setup`], parameter grids in [`sweep`]. What the results become (tables, figures,
//! reports) is [`crate::report`]'s.

pub mod batch;
pub mod missed;
pub mod protocol;
pub mod sampled;
pub mod saved;
pub mod setup;
pub mod sweep;

pub use batch::{
    BatchResult, Demos, Detail, Experiment, Keep, MethodResult, PER_RUN_PAIRS, RunResult, RunSummary, SaveControllers,
    initial_agent, run_batch, run_one, run_seed,
};
pub use protocol::{
    Checkpoint, EpisodeRecord, Learning, RouteResult, StepOutcome, TestSummary, control_step, run_route, run_tests,
};
pub use saved::SavedController;
pub use setup::{Inputs, Labels, Sources};
