//! `sfsl-outcome`: an outcome-weighted prior (advantage-weighted regression's idea,
//! Peng et al. 2019, and AWAC's, Nair et al. 2020, with a Q-filter's "trust a
//! demonstration only where it did well", Nair et al. 2018), then FSL. Each recorded pair
//! is weighted by what followed it in the recording under Eqs. 10-11 (the recording holds
//! the next readings): a pair whose manoeuvre failed counts against its candidate, a
//! worse than average one counts less; each rule's start is SFSL-P's form over those
//! weighted counts, scaled by how much the rule's record supports it (many pairs that
//! went well, few that failed). See [`crate::learn::init::outcome_worths`].

use super::MethodInfo;
use super::fuzzy_sarsa::{Bootstrap, FuzzySarsa};
use crate::control::fuzzy::Antecedents;
use crate::learn::init;

pub(super) const SFSL_OUTCOME: MethodInfo = MethodInfo {
    name: "sfsl-outcome",
    label: "SFSL-outcome",
    about: "SFSL-P's form over outcome-weighted counts, scaled by each rule's confidence",
    learns: true,
    supervised: true,
    build: |s, cfg, _| {
        let weights = init::outcome_weights(s, cfg.teach.outcome_beta);
        let v = init::weighted_count(&s.pairs, &weights, &Antecedents::new(cfg), cfg.init.top_rules);
        let w = init::outcome_worths(&v, cfg.init.pessimistic_k, cfg.init.pessimistic_b, cfg.teach.outcome_n0);
        Box::new(FuzzySarsa::new(w, Bootstrap::Sarsa, cfg))
    },
    resume: super::fuzzy_sarsa::RESUME_SARSA,
    control: None,
};
