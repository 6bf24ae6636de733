//! The learners' mathematics: FSL (Eqs. 2-6) in [`fsl`], the worth initialisation
//! (Fig. 5, Eq. 8) and the other starts in [`init`], the least-squares baseline in
//! [`lse`]; and [`Supervision`], what demonstrations give them.

pub mod fsl;
pub mod init;
pub mod lse;

use crate::config::Config;
use crate::control::fuzzy::Antecedents;
use crate::sim::ir::Groups;
use init::Counts;
use lse::LseFit;

/// One demonstration pair: the controller's raw inputs and the supervisor's rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The groups of Eq. 7.
    pub groups: Groups,
    /// The goal angle (degrees).
    pub theta_deg: f64,
    /// The supervisor's rotation (degrees).
    pub action_deg: f64,
}

/// What followed one demonstrated pair in its recording, judged by Eqs. 10-11 on the
/// recorded readings: the recording holds the next rows, so each pair is a transition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Followed {
    /// Eq. 10 of the pair's own step (the next row's reading; -1 for a failure).
    pub reward: f64,
    /// The step failed: the next reading at or past the failure threshold, or the robot
    /// moved back (a recovery, or a person backing up after a contact).
    pub failure: bool,
    /// The step's next state, when it is an avoidance state of the same drive: the next
    /// pair's index (a recording replayed as transitions bootstraps from it).
    pub next: Option<usize>,
    /// The discounted return (`fsl.gamma`) of the manoeuvre from this pair: the rewards
    /// until the avoidance ends (a seek row: the learner's bootstrap is 0 there), a
    /// failure (-1, and the end), or the recording's end.
    pub ret: f64,
    /// Whether a failure came in the manoeuvre after this pair (its own step included).
    pub failed_after: bool,
    /// Whether the manoeuvre ended by passing: a goal-seeking row next, no failure.
    pub passed: bool,
    /// The manoeuvre's steps from this pair to its end (1: this pair's step ends it).
    pub steps_left: u32,
}

impl Followed {
    /// The manoeuvre's return read with a bonus for passing (`teach.pass_bonus`): its
    /// Eq. 10 return, plus the bonus discounted to this pair when it ended by passing.
    pub fn return_with(&self, bonus: f64, gamma: f64) -> f64 {
        let pass = if self.passed { gamma.powi(self.steps_left.saturating_sub(1) as i32) * bonus } else { 0.0 };
        self.ret + pass
    }
}

/// What a set of demonstration pairs gives the methods: Fig. 5's counts and the
/// least-squares fit, and what followed each pair where the recording tells. The batch and
/// the workbench's worth-initialisation screen both make it here, once per set of pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervision {
    /// The pairs used.
    pub pairs: Vec<Pair>,
    /// Fig. 5's counts.
    pub counts: Counts,
    /// The least-squares fit.
    pub lse: LseFit,
    /// What followed each pair (aligned with `pairs`), None where the recording does not
    /// tell (its last row, a jump to a new start); empty for pairs given without rows.
    pub followed: Vec<Option<Followed>>,
}

impl Supervision {
    /// Fig. 5's counts and the least-squares fit of `pairs`.
    pub fn new(pairs: Vec<Pair>, cfg: &Config) -> Supervision {
        let a = Antecedents::new(cfg);
        let counts = init::count(&pairs, &a, cfg.init.top_rules);
        let lse = lse::fit(&pairs, &a, cfg.lse.svd_cutoff);
        Supervision { pairs, counts, lse, followed: Vec::new() }
    }

    /// The same, with what followed each pair.
    pub fn with_followed(mut self, followed: Vec<Option<Followed>>) -> Supervision {
        debug_assert!(followed.is_empty() || followed.len() == self.pairs.len());
        self.followed = followed;
        self
    }

    /// No demonstrations: the unsupervised methods' supervision.
    pub fn none(cfg: &Config) -> Supervision {
        Supervision::new(Vec::new(), cfg)
    }

    /// Fig. 1 in the data (see [`lse::inconsistency`]).
    pub fn head_on(&self, cfg: &Config) -> lse::Inconsistency {
        lse::inconsistency(&self.pairs, &self.lse, &Antecedents::new(cfg), cfg.sensors.detect_threshold)
    }
}
