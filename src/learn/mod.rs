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

/// What a set of demonstration pairs gives the methods: Fig. 5's counts and the
/// least-squares fit. The batch and the workbench's worth-initialisation screen both
/// make it here, once per set of pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervision {
    /// The pairs used.
    pub pairs: Vec<Pair>,
    /// Fig. 5's counts.
    pub counts: Counts,
    /// The least-squares fit.
    pub lse: LseFit,
}

impl Supervision {
    /// Fig. 5's counts and the least-squares fit of `pairs`.
    pub fn new(pairs: Vec<Pair>, cfg: &Config) -> Supervision {
        let a = Antecedents::new(cfg);
        let counts = init::count(&pairs, &a, cfg.init.top_rules);
        let lse = lse::fit(&pairs, &a, cfg.lse.svd_cutoff);
        Supervision { pairs, counts, lse }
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
