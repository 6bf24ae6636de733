//! `sfsl-bias`: Eq. 8's worths kept as a fixed bias of the softmax beside the learned
//! worths, never overwritten (a reading of Section 4 that no key expressed: "initial
//! worths" taken as a standing preference rather than a start that learning replaces).
//!
//! The learned worths w start at 0 and learn by FSL's update (Eqs. 5-6, Q and Q' from w
//! alone); the picks of Eq. 2, and the greedy tests, are over w + β e, where e is Eq. 8's
//! c / (Σc)² and β is `teach.bias_scale` (1: the paper's worths as they are). So the
//! demonstrated candidate keeps its e ahead of a candidate that earned the same returns,
//! forever, and loses only to one whose returns beat it by more than that.

use super::fuzzy_sarsa::SoftmaxPolicy;
use super::{Agent, MethodInfo, Observation, SimRng, Transition};
use crate::config::Config;
use crate::learn::fsl::{self, Worths};
use crate::learn::init;

/// FSL over learned worths, picking over them plus a fixed bias.
#[derive(Debug, Clone)]
pub struct Biased {
    /// The learned worths (w).
    learned: Worths,
    /// β e, never changed.
    bias: Worths,
    /// w + β e: what the softmax and the tests pick over (kept in step with w).
    picked: Worths,
    policy: SoftmaxPolicy,
    learn_steps: u64,
}

impl Biased {
    /// From w = 0 and the bias `bias` (already scaled).
    pub fn new(bias: Worths, cfg: &Config) -> Biased {
        Biased {
            learned: Worths::default(),
            picked: bias.clone(),
            bias,
            policy: SoftmaxPolicy::new(cfg),
            learn_steps: 0,
        }
    }

    /// The learned worths, without the bias.
    pub fn learned(&self) -> &Worths {
        &self.learned
    }
}

impl Agent for Biased {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.policy.act(&self.picked, obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        let Some(c) = self.policy.take_current() else { return };
        let q_next = if self.policy.bootstraps(t) {
            // a' picked over w + β e, its value from w alone.
            let c2 = self.policy.sarsa_next_choice(&self.picked, t, rng);
            fsl::q_of(&self.learned, &c2)
        } else {
            0.0
        };
        let f = *self.policy.fsl();
        let alpha = self.policy.alpha(self.learn_steps);
        fsl::td_update(&mut self.learned, &c, t.reward, q_next, f.gamma, alpha);
        for (k, (rule, _)) in c.firing.iter().enumerate() {
            let j = c.picks[k] as usize;
            self.picked.0[rule][j] = self.learned.0[rule][j] + self.bias.0[rule][j];
        }
        self.learn_steps += 1;
    }

    fn reset(&mut self) {
        self.policy.clear();
    }

    fn learning_rate(&self) -> Option<f64> {
        Some(self.policy.alpha(self.learn_steps))
    }

    fn greedy(&self) -> Box<dyn Agent> {
        Box::new(super::Greedy::new(self.picked.clone(), self.policy.controller()))
    }

    /// What it picks over: w + β e (the screens and a controller file show what acts).
    fn worths(&self) -> Option<&Worths> {
        Some(&self.picked)
    }

    fn learning_steps(&self) -> u64 {
        self.learn_steps
    }
}

pub(super) const SFSL_BIAS: MethodInfo = MethodInfo {
    name: "sfsl-bias",
    label: "SFSL-bias",
    about: "Eq. 8 as a fixed bias: picks over w + β c/(Σc)²",
    learns: true,
    supervised: true,
    build: |s, cfg, _| {
        let mut e = init::paper_worths(&s.counts);
        e.0.iter_mut().flatten().for_each(|v| *v *= cfg.teach.bias_scale);
        Box::new(Biased::new(e, cfg))
    },
    // A saved file keeps what acted (w + β e); it goes on as FSL from those worths.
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

    /// Two steps by hand in one rule (mu = 1): the bias picks the favourite, FSL's update
    /// moves only w, and the pick stays with the favourite while w + β e keeps it ahead.
    #[test]
    fn the_bias_picks_and_only_the_learned_worths_move() {
        let mut cfg = Config::default();
        cfg.teach.bias_scale = 1.0;
        let s = obs(2500.0);
        let rule = super::super::Controller::new(&cfg).firing(&s).rules[0] as usize;
        // e: candidate 0 (-45°) at 0.5, candidate 12 (+45°) at 0.2, others 0.
        let mut e = Worths::default();
        e.0[rule][0] = 0.5;
        e.0[rule][12] = 0.2;
        let mut a = Biased::new(e.clone(), &cfg);
        let mut rng = crate::seeds::rng_for(1, &[]);
        // Step 1: picks -45° (0.5 ahead at T = 1e-4); r = -0.05, Q' over w at a' = 0.
        assert_eq!(a.act(&s, &mut rng), -45.0);
        a.learn(&step(s, -0.05), &mut rng);
        // w = 0.4 * (-0.05 + 0.9 * 0 - 0) = -0.02; w + e = 0.48, still ahead of 0.2.
        assert!((a.learned().0[rule][0] + 0.02).abs() < 1e-15);
        assert!((a.worths().unwrap().0[rule][0] - 0.48).abs() < 1e-15);
        assert_eq!(a.worths().unwrap().0[rule][12], 0.2, "the bias is never overwritten");
        // Step 2: the kept a' (-45° again, picked over w + e); r = -1 (a failure-sized
        // reward without the failure's cut), Q' = w(a') = -0.02 at alpha 0.4 (t = 1:
        // 0.4 * 1000 / 1001).
        assert_eq!(a.act(&s, &mut rng), -45.0);
        a.learn(&step(s, -1.0), &mut rng);
        let alpha = fsl::learning_rate(0.4, 1000.0, 1);
        let want = -0.02 + alpha * (-1.0 + 0.9 * -0.02 - -0.02);
        assert!((a.learned().0[rule][0] - want).abs() < 1e-12, "{}", a.learned().0[rule][0]);
        // Now w + e = 0.5 - 0.42 = 0.08 < 0.2: the +45° candidate leads.
        assert!(a.worths().unwrap().0[rule][0] < a.worths().unwrap().0[rule][12]);
        assert_eq!(a.learning_steps(), 2);
    }
}
