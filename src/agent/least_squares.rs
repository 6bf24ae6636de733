//! The supervised baseline as an agent (Section 5, "conventional supervised learning"):
//! a = sum_i mu_i q_i with the least-squares consequents of [`crate::learn::lse`],
//! clamped to [-45, 45]; no reinforcement learning.

use super::{Agent, Consequents, Controller, MethodInfo, Observation, SimRng};
use crate::control::behaviour::Behaviour;
use crate::control::fuzzy::N_RULES;
use crate::learn::lse::LseFit;

#[derive(Debug, Clone)]
/// The supervised baseline's controller: one fixed consequent per rule, no learning.
pub struct LeastSquares {
    fit: LseFit,
    ctl: Controller,
}

impl LeastSquares {
    /// The controller of a least-squares fit.
    pub fn new(fit: LseFit, ctl: Controller) -> LeastSquares {
        LeastSquares { fit, ctl }
    }

    /// The baseline of saved consequents (the fit's diagnostics are not kept).
    pub fn from_consequents(q: [f64; N_RULES], ctl: Controller) -> LeastSquares {
        LeastSquares { fit: LseFit { q, condition: f64::NAN, rank: 0, rmse: f64::NAN }, ctl }
    }
}

impl Agent for LeastSquares {
    fn act(&mut self, obs: &Observation, _rng: &mut SimRng) -> f64 {
        match obs.behaviour {
            Behaviour::Seek => self.ctl.seek(obs),
            Behaviour::Avoid => self.fit.action(&self.ctl.firing(obs)),
        }
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Box::new(self.clone())
    }

    fn consequents(&self) -> Option<Consequents> {
        Some(Consequents::Fixed(self.fit.q))
    }
}

pub(super) const LSE: MethodInfo = MethodInfo {
    name: "lse",
    label: "LSE",
    about: "least squares: one consequent per rule, no RL",
    learns: false,
    supervised: true,
    build: |s, cfg, _| Box::new(LeastSquares::new(s.lse.clone(), Controller::new(cfg))),
    resume: |c, _, cfg| match c {
        Consequents::Fixed(q) => Some(Box::new(LeastSquares::from_consequents(*q, Controller::new(cfg)))),
        Consequents::Worths(_) => None,
    },
    control: None,
};
