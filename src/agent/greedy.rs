//! The test phase's policy (Section 5): each firing rule takes its best candidate, ties
//! broken by the seeded generator (taking the first would favour -45); no learning.
//! Also the `init` method: Eq. 8's worths tested as they are.

use super::{Agent, Consequents, Controller, MethodInfo, Observation, SimRng};
use crate::control::behaviour::Behaviour;
use crate::learn::fsl::{self, Worths};
use crate::learn::init;

/// Greedy over fixed worths.
#[derive(Debug, Clone)]
pub struct Greedy {
    worths: Worths,
    ctl: Controller,
}

impl Greedy {
    /// The greedy policy over `worths`.
    pub fn new(worths: Worths, ctl: Controller) -> Greedy {
        Greedy { worths, ctl }
    }
}

impl Agent for Greedy {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        match obs.behaviour {
            Behaviour::Seek => self.ctl.seek(obs),
            Behaviour::Avoid => fsl::greedy(&self.worths, &self.ctl.firing(obs), rng).action,
        }
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Box::new(self.clone())
    }

    fn worths(&self) -> Option<&Worths> {
        Some(&self.worths)
    }
}

pub(super) const INIT: MethodInfo = MethodInfo {
    name: "init",
    label: "init",
    about: "Eq. 8's worths tested greedily, no learning",
    learns: false,
    supervised: true,
    build: |s, cfg, _| Box::new(Greedy::new(init::paper_worths(&s.counts), Controller::new(cfg))),
    resume: |c, _, cfg| match c {
        Consequents::Worths(w) => Some(Box::new(Greedy::new(w.clone(), Controller::new(cfg)))),
        Consequents::Fixed(_) => None,
    },
    control: None,
};
