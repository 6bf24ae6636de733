//! `sfsl-pass`: SFSL with a reading of Eq. 10 in which a good avoidance step earns a
//! positive return: the step whose next state is goal seeking with no failure (the
//! obstacle is passed, the manoeuvre over) earns `teach.pass_bonus` on top of Eq. 10.
//!
//! Under Eq. 10 every avoidance return is negative, so a candidate never tried (w = 0)
//! looks better than any tried one and Eq. 8's small positive start is gone at the first
//! update. With the bonus, a manoeuvre that gets past an obstacle is worth more than
//! nothing, so the candidates that pass (the demonstrated ones, with a good teacher) climb
//! above the untried ones instead of sinking below them. Only the learner's reward is
//! read so: the environment, the failures counted and every figure are the protocol's.

use super::fuzzy_sarsa::{Bootstrap, FuzzySarsa};
use super::{Agent, MethodInfo, Observation, SimRng, Transition};
use crate::control::behaviour::Behaviour;
use crate::learn::fsl::Worths;
use crate::learn::init;

/// FSL learning from a reward with a bonus for passing.
#[derive(Debug, Clone)]
pub struct Shaped {
    inner: FuzzySarsa,
    bonus: f64,
}

impl Shaped {
    /// From `worths`, with `bonus` for a passing step.
    pub fn new(worths: Worths, bonus: f64, cfg: &crate::config::Config) -> Shaped {
        Shaped { inner: FuzzySarsa::new(worths, Bootstrap::Sarsa, cfg), bonus }
    }

    /// The reward the learner reads for transition `t`.
    pub fn reward(&self, t: &Transition) -> f64 {
        let passed = t.obs.behaviour == Behaviour::Seek && !t.failure && !t.reached;
        t.reward + if passed { self.bonus } else { 0.0 }
    }
}

impl Agent for Shaped {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.inner.act(obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        let read = Transition { reward: self.reward(t), ..*t };
        self.inner.learn(&read, rng);
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn learning_rate(&self) -> Option<f64> {
        self.inner.learning_rate()
    }

    fn greedy(&self) -> Box<dyn Agent> {
        self.inner.greedy()
    }

    fn worths(&self) -> Option<&Worths> {
        self.inner.worths()
    }

    fn learning_steps(&self) -> u64 {
        self.inner.learning_steps()
    }
}

pub(super) const SFSL_PASS: MethodInfo = MethodInfo {
    name: "sfsl-pass",
    label: "SFSL-pass",
    about: "Eq. 8, and a passing avoidance step earns a bonus",
    learns: true,
    supervised: true,
    build: |s, cfg, _| Box::new(Shaped::new(init::paper_worths(&s.counts), cfg.teach.pass_bonus, cfg)),
    resume: |c, steps, cfg| match c {
        super::Consequents::Worths(w) => {
            let mut a = Shaped::new(w.clone(), cfg.teach.pass_bonus, cfg);
            a.inner = FuzzySarsa::resumed(w.clone(), Bootstrap::Sarsa, cfg, steps);
            Some(Box::new(a))
        }
        super::Consequents::Fixed(_) => None,
    },
    control: Some("fsl-pass"),
};

pub(super) const SFSL_RETURN: MethodInfo = MethodInfo {
    name: "sfsl-return",
    label: "SFSL-return",
    about: "each demonstrated candidate starts at the return it earned in the recording; the passing bonus",
    learns: true,
    supervised: true,
    build: |s, cfg, _| {
        let a = crate::control::fuzzy::Antecedents::new(cfg);
        let b = cfg.teach.pass_bonus;
        let t = &cfg.teach;
        let w = init::return_worths(s, &a, cfg.init.top_rules, b, cfg.fsl.gamma, t.return_n0, t.return_untried);
        Box::new(Shaped::new(w, b, cfg))
    },
    resume: SFSL_PASS.resume,
    control: Some("fsl-pass"),
};

pub(super) const FSL_PASS: MethodInfo = MethodInfo {
    name: "fsl-pass",
    label: "FSL-pass",
    about: "control: the passing bonus from w = 0, no demonstrations",
    learns: true,
    supervised: false,
    build: |_, cfg, _| Box::new(Shaped::new(Worths::default(), cfg.teach.pass_bonus, cfg)),
    resume: SFSL_PASS.resume,
    control: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::sim::ir::Groups;

    fn obs(front: f64, b: Behaviour) -> Observation {
        Observation { raw: [0.0; 8], groups: Groups { left: 0.0, front, right: 0.0 }, theta_deg: 0.0, behaviour: b }
    }

    fn step(o: Observation, reward: f64, failure: bool) -> Transition {
        Transition {
            obs: o,
            action_deg: 0.0,
            reward,
            failure,
            contact: false,
            moved_cm: 1.0,
            reached: false,
            truncated: false,
        }
    }

    /// Two steps by hand in one rule (mu = 1): a step that stays in front of the obstacle
    /// learns Eq. 10 as it is; the step that passes it earns the bonus, and the worth of
    /// the candidate that passed rises above 0, above the untried ones.
    #[test]
    fn passing_earns_the_bonus_and_lifts_the_candidate() {
        let mut cfg = Config::default();
        cfg.fsl.temperature = 1e-4;
        let s = obs(2500.0, Behaviour::Avoid);
        let rule = super::super::Controller::new(&cfg).firing(&s).rules[0] as usize;
        let mut w = Worths::default();
        w.0[rule][0] = 0.1;
        let mut a = Shaped::new(w, 0.5, &cfg);
        let mut rng = crate::seeds::rng_for(2, &[]);
        assert_eq!(a.act(&s, &mut rng), -45.0);
        // Step 1: still in front (an avoidance state next): Eq. 10's -0.05, Q' = w(a') =
        // 0.1 (a' is -45° again, 0.1 ahead): 0.1 + 0.4 (-0.05 + 0.09 - 0.1) = 0.076.
        a.learn(&step(s, -0.05, false), &mut rng);
        assert!((a.worths().unwrap().0[rule][0] - 0.076).abs() < 1e-12);
        // Step 2: past it (goal seeking next, no failure): -0.05 + 0.5, Q' = 0.
        assert_eq!(a.act(&s, &mut rng), -45.0);
        a.learn(&step(obs(0.0, Behaviour::Seek), -0.05, false), &mut rng);
        let alpha = crate::learn::fsl::learning_rate(0.4, 1000.0, 1);
        let want = 0.076 + alpha * (0.45 - 0.076);
        assert!((a.worths().unwrap().0[rule][0] - want).abs() < 1e-12);
        assert!(a.worths().unwrap().0[rule][0] > 0.2);
        // A failure that leaves the avoidance behaviour earns no bonus.
        assert_eq!(a.reward(&step(obs(0.0, Behaviour::Seek), -1.0, true)), -1.0);
    }
}
