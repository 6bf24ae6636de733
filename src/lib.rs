//! `sfsl`: Supervised Fuzzy Sarsa Learning on a simulated e-puck.
//!
//! One engine, two faces. The engine is this library; the faces are the headless batch
//! (Table 1) and the terminal workbench ([`tui`]), and both step the same
//! [`Learning`](experiment::Learning) on the same [`Env`](task::Env). Every item has one
//! path: the modules below, each with a curated list of what it offers.
//!
//! # What to call for what
//! - **Run the task yourself** (Gymnasium's contract): [`task::Env::new`] on an
//!   [`Arena`](sim::Arena) (`Arena::load` reads the TOML files of `arenas/`), then
//!   [`task::Env::reset`] with a [`task::Episode`] → [`task::Observation`], and
//!   [`task::Env::step`] → [`task::Transition`]; [`task::Env::recover`] after a failure,
//!   or [`task::Env::auto_recovering`] to have it done inside the step.
//! - **Write an agent**: implement [`agent::Agent`] (`act`, and `learn` if it learns);
//!   [`agent::Controller`] gives the paper's subsumption and fuzzy antecedents.
//!   `examples/custom_agent.rs` does it outside the crate.
//! - **Run the protocol of Section 5**: [`experiment::Learning::new`] with a
//!   `Box<dyn Agent>`, then `step` or `run` (LDI, Failure Rate 1, early failures);
//!   [`experiment::run_tests`] for the greedy test routes and [`experiment::TestSummary`]
//!   for their Failure Rate 2 and distance.
//! - **Use the paper's methods**: [`agent::Method`] (`"sfsl".parse()`), built from the
//!   demonstrations' [`Supervision`](learn::Supervision) by
//!   [`experiment::initial_agent`]; [`demo::read`] and [`demo::supervision`] turn a
//!   demonstration file into it.
//! - **Reproduce Table 1**: [`experiment::Inputs::load`], [`experiment::run_batch`], then
//!   [`report::Report::new`] and [`report::table()`] or [`report::write_report_dir`].
//! - **Record demonstrations**: [`demo::DemoWriter`], or the scripted supervisor
//!   ([`demo::write_demo`]).
//! - **Keep a controller**: [`experiment::SavedController`] (`new`, `save`, `load`,
//!   `test_runs`, `resume_learning`); [`export::c::source`] for a robot.
//!
//! # Where the paper lives
//! Eqs. 2-6 in [`learn::fsl`] (as an agent: [`agent::FuzzySarsa`]), Fig. 5 and Eq. 8 in
//! [`learn::init`], the least-squares baseline in [`learn::lse`], Eq. 7 in [`sim::ir`],
//! Eqs. 10-11 in [`control::reward`](mod@control::reward), the subsumption of Section 3.2 in
//! [`control::behaviour`], the fuzzy rules (and their one encoding) in [`control::fuzzy`],
//! the task and its rules in [`task`], the protocol of Section 5 in [`experiment`]'s
//! `Learning` and `run_tests`, Table 1 in [`report::table()`].
//!
//! # The house, bottom up
//! [`seeds`], [`config`], [`error`] and [`files`] under everything; [`sim`] (the world),
//! [`control`] (pure functions of a reading), [`task`] (the environment), [`learn`] (the
//! mathematics), [`demo`] (demonstrations), [`agent`] (the learners), [`experiment`]
//! (running), [`report`] (what results become), [`export`] (to a robot and to Webots),
//! [`tui`] and [`bench`](mod@bench) (faces). Every arrow points down.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]

pub mod agent;
pub mod bench;
pub mod config;
pub mod control;
pub mod demo;
pub mod draw;
pub mod error;
pub mod experiment;
pub mod export;
pub mod files;
pub mod learn;
pub mod report;
pub mod seeds;
pub mod sim;
pub mod stats;
pub mod task;
#[cfg(feature = "tui")]
pub mod tui;
