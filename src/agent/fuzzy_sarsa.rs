//! Fuzzy Sarsa Learning (Section 2, Eqs. 2-6) as an agent, with the Fuzzy Q-Learning
//! bootstrap (Jouffe 1998) that differs from it in one line, and the methods built on
//! it: the paper's SFSL and FSL, SFSL-P, and the ablations and controls.
//!
//! A control step of an avoidance state: each firing rule picks a candidate by the
//! softmax of Eq. 2 (the pick made when this state was the previous update's next state,
//! as Sarsa requires), the output is Eq. 3. Learning from the transition: Q' = Q(s', a')
//! for the pick a' at the next state (FQL: sum_i mu_i max_j w_ij), 0 at the goal or when
//! the next state is goal seeking (the avoidance manoeuvre is over); then Eqs. 5-6.

use super::{Agent, Consequents, Controller, MethodInfo, Observation, SimRng, Transition};
use crate::config::{Config, FslConfig};
use crate::control::behaviour::Behaviour;
use crate::learn::fsl::{self, Choice, Worths};
use crate::learn::init;

/// The bootstrap of the critic-only learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bootstrap {
    /// Fuzzy Sarsa Learning: Q' = Q(s', a') for the picked a' (on-policy).
    Sarsa,
    /// Fuzzy Q-Learning: Q' = sum_i mu_i max_j w_ij (off-policy).
    QLearning,
}

/// The softmax picking every Sarsa learner shares: goal seeking when nothing is sensed,
/// the rules' picks of Eq. 2 otherwise, and the on-policy bookkeeping (an act uses the
/// pick that the last update bootstrapped from).
#[derive(Debug, Clone)]
pub(super) struct SoftmaxPolicy {
    fsl: FslConfig,
    ctl: Controller,
    /// The pick made at the next state by the last update, used by the next act.
    pending: Option<Choice>,
    /// The pick of the last act, when it was an avoidance step.
    current: Option<Choice>,
}

impl SoftmaxPolicy {
    pub(super) fn new(cfg: &Config) -> SoftmaxPolicy {
        SoftmaxPolicy { fsl: cfg.fsl, ctl: Controller::new(cfg), pending: None, current: None }
    }

    pub(super) fn fsl(&self) -> &FslConfig {
        &self.fsl
    }

    /// Eq. 6's learning rate after `steps` learning steps.
    pub(super) fn alpha(&self, steps: u64) -> f64 {
        fsl::learning_rate(self.fsl.alpha0, self.fsl.tau, steps)
    }

    pub(super) fn controller(&self) -> Controller {
        self.ctl
    }

    /// The rotation for `obs` over worths `w`.
    pub(super) fn act(&mut self, w: &Worths, obs: &Observation, rng: &mut SimRng) -> f64 {
        if obs.behaviour == Behaviour::Seek {
            self.clear();
            return self.ctl.seek(obs);
        }
        let c = match self.pending.take() {
            Some(c) => c,
            None => fsl::choose(w, &self.ctl.firing(obs), self.fsl.temperature, rng),
        };
        self.current = Some(c);
        c.action
    }

    /// Makes `c` the pick of this act (a guide's, taken instead of the softmax's).
    pub(super) fn set_current(&mut self, c: Choice) {
        self.current = Some(c);
    }

    /// The pick of the last act, if it was an avoidance step (a learning step).
    pub(super) fn take_current(&mut self) -> Option<Choice> {
        self.current.take()
    }

    /// Whether the transition bootstraps (Q' != 0 by definition): not at the goal, and
    /// the next state is an avoidance state (or `fsl.bootstrap_seek`).
    pub(super) fn bootstraps(&self, t: &Transition) -> bool {
        !t.reached && (t.obs.behaviour == Behaviour::Avoid || self.fsl.bootstrap_seek)
    }

    /// Sarsa's Q(s', a'): a' drawn at the next state and kept for the next act, unless
    /// the robot is moved before it acts again (a failure, the step limit, goal seeking).
    pub(super) fn sarsa_next(&mut self, w: &Worths, t: &Transition, rng: &mut SimRng) -> f64 {
        self.sarsa_next_choice(w, t, rng).q
    }

    /// Sarsa's a' itself (picked over `w`), kept for the next act as
    /// [`SoftmaxPolicy::sarsa_next`] keeps it: for a learner that picks over other worths
    /// than it learns (a bias, a margin), whose Q' is then its learned worths' at a'.
    pub(super) fn sarsa_next_choice(&mut self, w: &Worths, t: &Transition, rng: &mut SimRng) -> Choice {
        let c2 = fsl::choose(w, &self.ctl.firing(&t.obs), self.fsl.temperature, rng);
        self.keep_next(c2, t);
        c2
    }

    /// Keeps `c2` as the next act's pick, unless the robot is moved before it acts again.
    pub(super) fn keep_next(&mut self, c2: Choice, t: &Transition) {
        if t.obs.behaviour == Behaviour::Avoid && !t.failure && !t.truncated {
            self.pending = Some(c2);
        }
    }

    pub(super) fn clear(&mut self) {
        self.pending = None;
        self.current = None;
    }
}

/// Softmax over worths, learning as it drives.
#[derive(Debug, Clone)]
pub struct FuzzySarsa {
    worths: Worths,
    bootstrap: Bootstrap,
    policy: SoftmaxPolicy,
    learn_steps: u64,
}

impl FuzzySarsa {
    /// An agent starting from `worths`, bootstrapping by Sarsa (FSL) or by the greedy next value (FQL).
    pub fn new(worths: Worths, bootstrap: Bootstrap, cfg: &Config) -> FuzzySarsa {
        FuzzySarsa { worths, bootstrap, policy: SoftmaxPolicy::new(cfg), learn_steps: 0 }
    }

    /// Going on from `worths` after `steps` learning steps (the learning rate continues).
    pub fn resumed(worths: Worths, bootstrap: Bootstrap, cfg: &Config, steps: u64) -> FuzzySarsa {
        FuzzySarsa { learn_steps: steps, ..FuzzySarsa::new(worths, bootstrap, cfg) }
    }
}

impl Agent for FuzzySarsa {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.policy.act(&self.worths, obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        let Some(c) = self.policy.take_current() else { return };
        let q_next = if !self.policy.bootstraps(t) {
            0.0
        } else {
            match self.bootstrap {
                Bootstrap::Sarsa => self.policy.sarsa_next(&self.worths, t, rng),
                Bootstrap::QLearning => fsl::greedy_value(&self.worths, &self.policy.controller().firing(&t.obs)),
            }
        };
        let f = self.policy.fsl();
        let alpha = self.policy.alpha(self.learn_steps);
        fsl::td_update(&mut self.worths, &c, t.reward, q_next, f.gamma, alpha);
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

pub(super) const RESUME_SARSA: fn(&Consequents, u64, &Config) -> Option<Box<dyn Agent>> = |c, steps, cfg| match c {
    Consequents::Worths(w) => Some(Box::new(FuzzySarsa::resumed(w.clone(), Bootstrap::Sarsa, cfg, steps))),
    Consequents::Fixed(_) => None,
};

const RESUME_Q: fn(&Consequents, u64, &Config) -> Option<Box<dyn Agent>> = |c, steps, cfg| match c {
    Consequents::Worths(w) => Some(Box::new(FuzzySarsa::resumed(w.clone(), Bootstrap::QLearning, cfg, steps))),
    Consequents::Fixed(_) => None,
};

fn sarsa(worths: Worths, cfg: &Config) -> Box<dyn Agent> {
    Box::new(FuzzySarsa::new(worths, Bootstrap::Sarsa, cfg))
}

pub(super) const SFSL: MethodInfo = MethodInfo {
    name: "sfsl",
    label: "SFSL",
    about: "Eq. 8: w = c / (Σc)²",
    learns: true,
    supervised: true,
    build: |s, cfg, _| sarsa(init::paper_worths(&s.counts), cfg),
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const FSL: MethodInfo = MethodInfo {
    name: "fsl",
    label: "FSL",
    about: "FSL: w = 0 (counts shown for reference)",
    learns: true,
    supervised: false,
    build: |_, cfg, _| sarsa(Worths::default(), cfg),
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const SFSL_P: MethodInfo = MethodInfo {
    name: "sfsl-p",
    label: "SFSL-P",
    about: "SFSL-P: w = k c/Σc − b (1 − c/max c)",
    learns: true,
    supervised: true,
    build: |s, cfg, _| sarsa(init::pessimistic_worths(&s.counts, cfg.init.pessimistic_k, cfg.init.pessimistic_b), cfg),
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const SFSL_SCALED: MethodInfo = MethodInfo {
    name: "sfsl-scaled",
    label: "SFSL-scaled",
    about: "scaled Eq. 8: w = k c / Σc",
    learns: true,
    supervised: true,
    build: |s, cfg, _| sarsa(init::scaled_worths(&s.counts, cfg.init.scaled_k), cfg),
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const FSL_P: MethodInfo = MethodInfo {
    name: "fsl-p",
    label: "FSL-P",
    about: "control: every candidate of a demonstrated rule at −b",
    learns: true,
    supervised: true,
    build: |s, cfg, _| sarsa(init::flat_pessimistic_worths(&s.counts, cfg.init.pessimistic_b), cfg),
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const SFSL_P_SHUFFLED: MethodInfo = MethodInfo {
    name: "sfsl-p-shuffled",
    label: "SFSL-P-shuffled",
    about: "control: SFSL-P's worths permuted within each rule",
    learns: true,
    supervised: true,
    build: |s, cfg, rng| {
        let w = init::pessimistic_worths(&s.counts, cfg.init.pessimistic_k, cfg.init.pessimistic_b);
        sarsa(init::shuffled(&w, rng), cfg)
    },
    resume: RESUME_SARSA,
    control: None,
};

pub(super) const FQL: MethodInfo = MethodInfo {
    name: "fql",
    label: "FQL",
    about: "Fuzzy Q-Learning: w = 0",
    learns: true,
    supervised: false,
    build: |_, cfg, _| Box::new(FuzzySarsa::new(Worths::default(), Bootstrap::QLearning, cfg)),
    resume: RESUME_Q,
    control: None,
};

pub(super) const SFQL: MethodInfo = MethodInfo {
    name: "sfql",
    label: "SFQL",
    about: "Fuzzy Q-Learning from Eq. 8: w = c / (Σc)²",
    learns: true,
    supervised: true,
    build: |s, cfg, _| Box::new(FuzzySarsa::new(init::paper_worths(&s.counts), Bootstrap::QLearning, cfg)),
    resume: RESUME_Q,
    control: Some("fql"),
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::fuzzy::N_RULES;
    use crate::sim::ir::Groups;
    use crate::task::Observation;

    /// The two bootstraps, each pinned to its cell and value on the same transition: the
    /// state's one rule has a worth of 0.3 on -20° (the candidate taken) and 0.8 on +20°,
    /// -9 elsewhere. At a temperature so high that the softmax is near uniform, Sarsa's
    /// next pick a' is (for this seed) a -9 candidate and Q' its worth; Q-learning's Q' is
    /// the rule's best, 0.8, whatever it would pick.
    #[test]
    fn sarsa_bootstraps_from_its_pick_and_q_learning_from_the_best() {
        let mut cfg = Config::default();
        cfg.fsl.temperature = 1e6;
        let s = avoid_obs(2500.0, 0.0);
        let f = Controller::new(&cfg).firing(&s);
        assert_eq!(f.len, 1);
        let rule = f.rules[0] as usize;
        let mut w = Worths::default();
        w.0[rule] = [-9.0; fsl::N_CAND];
        w.0[rule][2] = 0.3;
        w.0[rule][10] = 0.8;
        let learned = |bootstrap| {
            let mut a = FuzzySarsa::new(w.clone(), bootstrap, &cfg);
            let mut rng = crate::seeds::rng_for(5, &[]);
            a.act(&s, &mut rng);
            // The step taken: -20°, whatever the draw (Q(s, a) = 0.3 for both learners).
            let mut c = a.policy.current.take().unwrap();
            c.picks[0] = 2;
            a.policy.current = Some(c);
            a.learn(&transition(s, -0.05), &mut rng);
            a
        };
        let sarsa = learned(Bootstrap::Sarsa);
        let next = sarsa.policy.pending.expect("Sarsa keeps a' for its next act").picks[0] as usize;
        assert!(next != 2 && next != 10, "seed 5 draws a -9 candidate, got {next}");
        // Eq. 6 then 5 at alpha 0.4, mu 1: dQ = -0.05 + 0.9 * (-9) - 0.3 = -8.45.
        assert!((sarsa.worths.0[rule][2] - (0.3 - 0.4 * 8.45)).abs() < 1e-12, "{}", sarsa.worths.0[rule][2]);
        let q = learned(Bootstrap::QLearning);
        // dQ = -0.05 + 0.9 * 0.8 - 0.3 = 0.37.
        assert!((q.worths.0[rule][2] - (0.3 + 0.4 * 0.37)).abs() < 1e-12, "{}", q.worths.0[rule][2]);
        assert!(q.policy.pending.is_none(), "Q-learning keeps no pick: its next act draws afresh");
        // Only the taken cell moved.
        for a in [&sarsa, &q] {
            let moved = (0..fsl::N_CAND).filter(|&k| a.worths.0[rule][k] != w.0[rule][k]).count();
            assert_eq!(moved, 1);
        }
    }

    #[test]
    fn the_learning_rate_is_the_agents_own() {
        let mut cfg = Config::default();
        cfg.fsl.alpha0 = 0.7;
        let a = FuzzySarsa::resumed(Worths::default(), Bootstrap::Sarsa, &cfg, 500);
        assert_eq!(a.learning_rate(), Some(fsl::learning_rate(0.7, cfg.fsl.tau, 500)));
        assert_ne!(a.learning_rate(), Some(fsl::learning_rate(Config::default().fsl.alpha0, cfg.fsl.tau, 500)));
        assert_eq!(a.greedy().learning_rate(), None, "a greedy agent does not learn");
    }

    fn avoid_obs(front: f64, theta: f64) -> Observation {
        Observation {
            raw: [0.0; 8],
            groups: Groups { left: 0.0, front, right: 0.0 },
            theta_deg: theta,
            behaviour: Behaviour::Avoid,
        }
    }

    fn transition(obs: Observation, reward: f64) -> Transition {
        Transition {
            obs,
            action_deg: 0.0,
            reward,
            failure: false,
            contact: false,
            moved_cm: 1.0,
            reached: false,
            truncated: false,
        }
    }

    #[test]
    fn seek_steps_are_goal_seeking_and_not_learned() {
        let cfg = Config::default();
        let mut a = FuzzySarsa::new(Worths::default(), Bootstrap::Sarsa, &cfg);
        let mut rng = crate::seeds::rng_for(0, &[]);
        let mut obs = avoid_obs(0.0, 37.0);
        obs.behaviour = Behaviour::Seek;
        assert_eq!(a.act(&obs, &mut rng), 20.0);
        a.learn(&transition(obs, -0.05), &mut rng);
        assert_eq!(a.learning_steps(), 0);
    }

    #[test]
    fn sarsa_acts_on_the_pick_it_bootstrapped_from() {
        // A corner input: front Near, theta Zero; one rule fires with mu = 1.
        let cfg = Config::default();
        let mut a = FuzzySarsa::new(Worths::default(), Bootstrap::Sarsa, &cfg);
        let mut rng = crate::seeds::rng_for(3, &[]);
        let s = avoid_obs(2500.0, 0.0);
        a.act(&s, &mut rng);
        let picked = a.policy.current.expect("an avoidance step picks");
        assert_eq!(picked.firing.len, 1, "a corner input: one rule");
        let (rule, j) = (picked.firing.rules[0] as usize, picked.picks[0] as usize);
        a.learn(&transition(s, -0.5), &mut rng);
        let pending = a.policy.pending.expect("the next state is an avoidance state: a' is kept");
        // Eq. 5 with dQ = -0.5 + 0.9 * Q(s', a') - Q(s, a) = -0.5 + 0.9 * 0 - 0 at alpha
        // 0.4 and mu 1: the picked cell is -0.2, every other cell still 0.
        assert_eq!(a.worths.0[rule][j], -0.2);
        let moved: Vec<(usize, usize)> = (0..N_RULES)
            .flat_map(|i| (0..fsl::N_CAND).map(move |k| (i, k)))
            .filter(|&(i, k)| a.worths.0[i][k] != 0.0)
            .collect();
        assert_eq!(moved, vec![(rule, j)]);
        assert_eq!(a.act(&s, &mut rng), pending.action);
        // A failure drops a': the robot is moved before it acts again.
        a.learn(&Transition { failure: true, ..transition(s, -1.0) }, &mut rng);
        assert!(a.policy.pending.is_none());
        assert_eq!(a.learning_steps(), 2);
    }
}
