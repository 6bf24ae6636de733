//! `sfsl-margin`: the large-margin term of Deep Q-learning from Demonstrations (Hester et
//! al., 2018) for a fuzzy Sarsa learner. DQfD adds to its TD loss
//! J_E = max_a [Q(s, a) + l(a_E, a)] - Q(s, a_E), with l = margin for a != a_E: the
//! demonstrated action stays a margin above the others where the demonstrator acted,
//! while TD pulls every value toward the returns, so a demonstration is kept until the
//! returns disagree with it by more than the margin.
//!
//! Here a_E is each rule's most demonstrated candidate (Fig. 5's counts). After FSL's
//! update (Eqs. 5-6, from w = 0) of a choice, each firing rule i with a demonstrated
//! candidate f whose worth is below the best other's plus the margin m_i is pulled up by
//! J_E's gradient step: w_if += λ α_t μ_i (max_{j≠f} w_ij + m_i - w_if). The margin
//! decays with the rule's own updates n_i, m_i = m τ_m / (τ_m + n_i) (`teach.margin`,
//! `teach.margin_tau`, λ = `teach.margin_weight`): the rule's own experience takes over
//! from the teacher as it accumulates.

use super::fuzzy_sarsa::SoftmaxPolicy;
use super::{Agent, MethodInfo, Observation, SimRng, Transition};
use crate::config::Config;
use crate::control::fuzzy::N_RULES;
use crate::learn::fsl::{self, Choice, N_CAND, Worths};
use crate::learn::init::Counts;

/// FSL with DQfD's large margin toward the demonstrated candidates.
#[derive(Debug, Clone)]
pub struct Margin {
    worths: Worths,
    favourite: [Option<u8>; N_RULES],
    /// Updates of each rule so far (n_i).
    updates: [u64; N_RULES],
    margin: f64,
    tau: f64,
    weight: f64,
    policy: SoftmaxPolicy,
    learn_steps: u64,
}

impl Margin {
    /// From w = 0, with the demonstrated candidate of each rule of `counts`.
    pub fn new(counts: &Counts, cfg: &Config) -> Margin {
        let favourite = counts.favourites();
        Margin {
            worths: Worths::default(),
            favourite,
            updates: [0; N_RULES],
            margin: cfg.teach.margin,
            tau: cfg.teach.margin_tau,
            weight: cfg.teach.margin_weight,
            policy: SoftmaxPolicy::new(cfg),
            learn_steps: 0,
        }
    }

    /// Rule i's margin now.
    pub fn margin_of(&self, i: usize) -> f64 {
        self.margin * self.tau / (self.tau + self.updates[i] as f64)
    }

    /// J_E's step for the rules of `c` (after the TD update), at learning rate `alpha`.
    fn pull(&mut self, c: &Choice, alpha: f64) {
        for (rule, mu) in c.firing.iter() {
            let Some(f) = self.favourite[rule] else { continue };
            let f = f as usize;
            let row = &self.worths.0[rule];
            let other = (0..N_CAND).filter(|&j| j != f).map(|j| row[j]).fold(f64::NEG_INFINITY, f64::max);
            let gap = other + self.margin_of(rule) - row[f];
            if gap > 0.0 {
                let next = row[f] + self.weight * alpha * mu * gap;
                if next.is_finite() {
                    self.worths.0[rule][f] = next;
                }
            }
        }
    }
}

impl Agent for Margin {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.policy.act(&self.worths, obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        let Some(c) = self.policy.take_current() else { return };
        let q_next = if self.policy.bootstraps(t) { self.policy.sarsa_next(&self.worths, t, rng) } else { 0.0 };
        let f = *self.policy.fsl();
        let alpha = self.policy.alpha(self.learn_steps);
        fsl::td_update(&mut self.worths, &c, t.reward, q_next, f.gamma, alpha);
        for (rule, _) in c.firing.iter() {
            self.updates[rule] += 1;
        }
        self.pull(&c, alpha);
        self.learn_steps += 1;
    }

    fn reset(&mut self) {
        self.policy.clear();
    }

    fn learning_rate(&self) -> Option<f64> {
        Some(self.policy.alpha(self.learn_steps))
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Box::new(super::Greedy::new(self.worths.clone(), self.policy.controller()))
    }

    fn worths(&self) -> Option<&Worths> {
        Some(&self.worths)
    }

    fn learning_steps(&self) -> u64 {
        self.learn_steps
    }
}

pub(super) const SFSL_MARGIN: MethodInfo = MethodInfo {
    name: "sfsl-margin",
    label: "SFSL-margin",
    about: "DQfD's large margin: the demonstrated candidate kept a decaying margin ahead",
    learns: true,
    supervised: true,
    build: |s, cfg, _| Box::new(Margin::new(&s.counts, cfg)),
    // A saved file keeps the worths, not the rules' update counts: it goes on as FSL.
    resume: super::fuzzy_sarsa::RESUME_SARSA,
    control: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::behaviour::Behaviour;
    use crate::sim::ir::Groups;

    fn obs(front: f64) -> Observation {
        Observation {
            raw: [0.0; 8],
            groups: Groups { left: 0.0, front, right: 0.0 },
            theta_deg: 0.0,
            behaviour: Behaviour::Avoid,
        }
    }

    fn step(o: Observation, reward: f64) -> Transition {
        Transition {
            obs: o,
            action_deg: 0.0,
            reward,
            failure: false,
            contact: false,
            moved_cm: 1.0,
            reached: false,
            truncated: false,
        }
    }

    /// Two steps by hand (one rule, mu = 1, margin 0.3, τ_m 1, λ 1): the demonstrated -20°
    /// is picked, TD takes it to -0.02 and the margin pulls it back to the best other (0)
    /// plus m = 0.3 / 2 (one update) at the learning rate: -0.02 + 0.4 (0.15 + 0.02).
    #[test]
    fn the_margin_pulls_the_demonstrated_candidate_back_ahead() {
        let mut cfg = Config::default();
        cfg.teach.margin = 0.3;
        cfg.teach.margin_tau = 1.0;
        cfg.teach.margin_weight = 1.0;
        let s = obs(2500.0);
        let rule = super::super::Controller::new(&cfg).firing(&s).rules[0] as usize;
        let mut counts = Counts::default();
        counts.0[rule][2] = 5;
        let mut a = Margin::new(&counts, &cfg);
        // The favourite starts at 0 like the others: give it the lead by a hair to pick it.
        a.worths.0[rule][2] = 1e-3;
        let mut rng = crate::seeds::rng_for(1, &[]);
        assert_eq!(a.act(&s, &mut rng), -20.0);
        a.learn(&step(s, -0.05), &mut rng);
        // TD: 1e-3 + 0.4 (-0.05 + 0.9 * 1e-3 - 1e-3) = -0.01904; then the pull.
        let td = 1e-3 + 0.4 * (-0.05 + 0.9 * 1e-3 - 1e-3);
        let want = td + 0.4 * (0.0 + 0.15 - td);
        assert!((a.worths.0[rule][2] - want).abs() < 1e-12, "{} {want}", a.worths.0[rule][2]);
        assert!(a.worths.0[rule][2] > 0.0, "ahead of the untried candidates again");
        // Step 2: a failure-sized return, a margin of 0.3 / 3 after two updates.
        assert_eq!(a.act(&s, &mut rng), -20.0);
        let before = a.worths.0[rule][2];
        a.learn(&step(s, -1.0), &mut rng);
        let alpha = fsl::learning_rate(0.4, 1000.0, 1);
        let td = before + alpha * (-1.0 + 0.9 * before - before);
        let want = td + alpha * (0.1 - td);
        assert!((a.worths.0[rule][2] - want).abs() < 1e-12);
        assert!(a.worths.0[rule][2] < 0.0, "the returns now outweigh the margin");
        assert!((a.margin_of(rule) - 0.1).abs() < 1e-15);
    }
}
