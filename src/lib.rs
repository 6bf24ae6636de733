//! `sfsl`: Supervised Fuzzy Sarsa Learning on a simulated e-puck.
//!
//! One engine, two faces. The engine is this library: the world ([`sim`]), the
//! controller ([`control`]), the learners ([`learn`]), demonstrations ([`demo`]) and
//! the experiment ([`experiment`]). The faces are the headless batch (Table 1) and the
//! terminal workbench ([`tui`]); both step the same [`experiment::Learning`].
//!
//! Where the paper lives: Eqs. 2-6 in [`learn::fsl`], Fig. 5 and Eq. 8 in
//! [`learn::init`], Eq. 7 in [`sim::ir`], Eqs. 10-11 in [`control::reward`], the
//! subsumption of Section 3.2 in [`control::behaviour`], the fuzzy rules in
//! [`control::fuzzy`], the protocol of Section 5 in [`experiment::episode`].

#![forbid(unsafe_code)]

pub mod bench;
pub mod config;
pub mod control;
pub mod demo;
pub mod error;
pub mod experiment;
pub mod learn;
pub mod output;
pub mod sim;
pub mod tui;

pub use config::Config;
pub use error::InputError;
