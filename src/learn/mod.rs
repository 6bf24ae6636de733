//! The learners: FSL (Eqs. 2-6), the worth initialisation (Fig. 5, Eq. 8) and the
//! least-squares baseline.

pub mod fsl;
pub mod init;
pub mod lse;

pub use fsl::{CANDIDATES, Choice, N_CAND, Worths};

use crate::sim::Groups;

/// One demonstration pair: the controller's raw inputs and the supervisor's rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    pub groups: Groups,
    pub theta_deg: f64,
    pub action_deg: f64,
}
