//! Running the experiment of Section 5: the protocol ([`Learning`]: learning episodes
//! until the streak; [`run_tests`]: the greedy test routes), runs over seeds
//! ([`run_batch`]), the inputs and their checks ([`Inputs`]), parameter grids
//! ([`run_sweep`]), why test routes are missed ([`Miss`]) and the saved controller
//! ([`SavedController`]). What the results become (tables, figures, reports) is
//! [`crate::report`]'s. The files behind this list are private; this list is the
//! module's surface.

pub(crate) mod batch;
#[cfg(feature = "calibrate")]
pub(crate) mod calibrate;
pub(crate) mod missed;
pub mod paper;
pub(crate) mod protocol;
pub(crate) mod sampled;
pub(crate) mod saved;
pub(crate) mod setup;
pub(crate) mod sweep;

pub use batch::{
    BatchResult, DEFAULT_RUNS, Demos, Detail, Experiment, Keep, MeanRecord, MethodResult, PER_RUN_PAIRS, RunResult,
    RunSummary, SaveControllers, TRACE_ROWS, initial_agent, means, run_agent, run_batch, run_one, run_seed,
};
#[cfg(feature = "calibrate")]
pub use calibrate::journal::{JOURNAL, Journal};
#[cfg(feature = "calibrate")]
pub use calibrate::objective::{Measured, Terms, objective};
#[cfg(feature = "calibrate")]
pub use calibrate::profile::{KeyProfile, Profile, ProfilePoint, ProfileSettings, Verdict, profile};
#[cfg(feature = "calibrate")]
pub use calibrate::sensitivity::{Estimate, KeyEffect, PointResult, Sensitivity, sensitivity};
#[cfg(feature = "calibrate")]
pub use calibrate::space::{DEFAULT_WEIGHTS, Scale, Space, SpaceParam};
#[cfg(feature = "calibrate")]
pub use calibrate::{
    CalibrationSettings, CalibrationSpec, CalibrationState, Evaluation, FAILED, Optimiser, Outcome, Phase, REPORT_SEED,
    StateKey, calibrate,
};
pub use missed::{Miss, MissCounts};
pub use protocol::{
    Checkpoint, EpisodeRecord, Learning, PATH_POINTS, RouteResult, StepOutcome, Tally, TestSummary, control_step,
    run_route, run_tests,
};
pub use saved::{
    ArenaRef, Demonstrations, HISTORY_SAVED, History, Lead, MAX_SOURCE_DATE_EPOCH, ResumeState, RuleHistory, SCHEMA,
    SavedController, Settings, best_candidates, robot_pick, source_date_epoch,
};
pub use setup::{
    DEFAULT_DEMOS, DEFAULT_TESTS, DEFAULT_TRAIN, Inputs, Labels, Sources, load_arena, load_config, load_demos,
    load_tests, resolve, test_paths,
};
pub use sweep::{ALIASES, CellRun, Design, MAX_CELLS, MAX_DESIGN, Param, SweepSpec, parse_param, run_sweep, set_param};
