//! Fuzzy Sarsa(λ) with replacing eligibility traces, the form of the fuzzy RL
//! literature since Glorennec and Jouffe (1997): Sarsa's TD error (Eq. 6) updates every
//! candidate with a trace, not only the ones just picked, so a failure is charged to the
//! picks that led to it a few steps back.
//!
//! For the transition from s (rules i firing with strength mu_i, picks j_i) to s':
//! 1. dQ = r + gamma Q(s', a') - Q(s, a), as in FSL (Q' = 0 at the goal, after a failure
//!    as FSL bootstraps it, and when s' is goal seeking);
//! 2. replacing traces: each rule that fired at s gets e_ij_i = mu_i and e_ik = 0 for its
//!    other candidates (a revisited rule forgets its older pick);
//! 3. w_ij += alpha_t dQ e_ij for every candidate;
//! 4. e *= gamma lambda; every trace is cleared when the chain is cut: at the goal, at
//!    the step limit, after a failure (the recovery moves the robot) and when s' is goal
//!    seeking (the avoidance manoeuvre is over).
//!
//! With lambda = 0 the traces after step 4 are all zero and step 3 is Eq. 5: this agent
//! is then FSL, bit for bit (a test below).
//!
//! This learner is one file plus its two entries in the registry
//! ([`super::REGISTRY`]); `lambda` is `[fsl] lambda` of the configuration.

use super::fuzzy_sarsa::SoftmaxPolicy;
use super::{Agent, Consequents, MethodInfo, Observation, SimRng, Transition};
use crate::config::Config;
use crate::control::behaviour::Behaviour;
use crate::control::fuzzy::N_RULES;
use crate::learn::fsl::{Choice, N_CAND, Worths};
use crate::learn::init;

/// The eligibility traces e_ij of every rule and candidate.
pub type Traces = [[f64; N_CAND]; N_RULES];

/// One update of Fuzzy Sarsa(λ) (steps 1-4 above) for the choice `c` made at s, toward
/// `target` = r + gamma Q(s', a'); `decay` is gamma * lambda, or `None` to clear the
/// traces after the update. Returns dQ = target - Q(s, a) (0, and no change, when it is
/// not finite).
pub fn trace_update(w: &mut Worths, e: &mut Traces, c: &Choice, target: f64, alpha: f64, decay: Option<f64>) -> f64 {
    let mut q = 0.0;
    for (k, (rule, mu)) in c.firing.iter().enumerate() {
        q += mu * w.0[rule][c.picks[k] as usize];
    }
    let dq = target - q;
    if !dq.is_finite() {
        return 0.0;
    }
    for (k, (rule, mu)) in c.firing.iter().enumerate() {
        e[rule] = [0.0; N_CAND];
        e[rule][c.picks[k] as usize] = mu;
    }
    for (wr, er) in w.0.iter_mut().zip(e.iter_mut()) {
        for (cell, trace) in wr.iter_mut().zip(er.iter_mut()) {
            if *trace != 0.0 {
                let next = *cell + alpha * dq * *trace;
                if next.is_finite() {
                    *cell = next;
                }
                *trace = decay.map_or(0.0, |d| *trace * d);
            }
        }
    }
    dq
}

/// Fuzzy Sarsa(λ): softmax over worths (Eq. 2), learning with replacing traces.
#[derive(Debug, Clone)]
pub struct SarsaLambda {
    worths: Worths,
    traces: Box<Traces>,
    policy: SoftmaxPolicy,
    learn_steps: u64,
}

impl SarsaLambda {
    /// Fuzzy Sarsa(λ) from `worths`, its traces cleared.
    pub fn new(worths: Worths, cfg: &Config) -> SarsaLambda {
        SarsaLambda {
            worths,
            traces: Box::new([[0.0; N_CAND]; N_RULES]),
            policy: SoftmaxPolicy::new(cfg),
            learn_steps: 0,
        }
    }

    /// Going on from `worths` after `steps` learning steps (traces start empty, as at
    /// every episode start).
    pub fn resumed(worths: Worths, cfg: &Config, steps: u64) -> SarsaLambda {
        SarsaLambda { learn_steps: steps, ..SarsaLambda::new(worths, cfg) }
    }
}

impl Agent for SarsaLambda {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.policy.act(&self.worths, obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        let Some(c) = self.policy.take_current() else { return };
        let bootstraps = self.policy.bootstraps(t);
        let q_next = if bootstraps { self.policy.sarsa_next(&self.worths, t, rng) } else { 0.0 };
        let cut = !bootstraps || t.obs.behaviour != Behaviour::Avoid || t.failure || t.truncated;
        let f = self.policy.fsl();
        let decay = (!cut).then_some(f.gamma * f.lambda);
        let alpha = self.policy.alpha(self.learn_steps);
        trace_update(&mut self.worths, &mut self.traces, &c, t.reward + f.gamma * q_next, alpha, decay);
        self.learn_steps += 1;
    }

    fn learning_rate(&self) -> Option<f64> {
        Some(self.policy.alpha(self.learn_steps))
    }

    fn reset(&mut self) {
        self.policy.clear();
        *self.traces = [[0.0; N_CAND]; N_RULES];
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

const RESUME: fn(&Consequents, u64, &Config) -> Option<Box<dyn Agent>> = |c, steps, cfg| match c {
    Consequents::Worths(w) => Some(Box::new(SarsaLambda::resumed(w.clone(), cfg, steps))),
    Consequents::Fixed(_) => None,
};

pub(super) const FSL_LAMBDA: MethodInfo = MethodInfo {
    name: "fsl-lambda",
    label: "FSL-lambda",
    about: "Fuzzy Sarsa(λ), replacing traces: w = 0",
    learns: true,
    supervised: false,
    build: |_, cfg, _| Box::new(SarsaLambda::new(Worths::default(), cfg)),
    resume: RESUME,
    control: None,
};

pub(super) const SFSL_LAMBDA: MethodInfo = MethodInfo {
    name: "sfsl-lambda",
    label: "SFSL-lambda",
    about: "Fuzzy Sarsa(λ) from Eq. 8: w = c / (Σc)²",
    learns: true,
    supervised: true,
    build: |s, cfg, _| Box::new(SarsaLambda::new(init::paper_worths(&s.counts), cfg)),
    resume: RESUME,
    control: Some("fsl-lambda"),
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::fuzzy::{Firing, MAX_FIRING};

    /// A choice of the given (rule, mu, pick) triples.
    fn choice(fired: &[(u8, f64, u8)]) -> Choice {
        let mut firing = Firing { rules: [0; MAX_FIRING], mu: [0.0; MAX_FIRING], len: fired.len() };
        let mut picks = [0; MAX_FIRING];
        for (k, &(r, m, p)) in fired.iter().enumerate() {
            firing.rules[k] = r;
            firing.mu[k] = m;
            picks[k] = p;
        }
        Choice { firing, picks, action: 0.0, q: 0.0 }
    }

    #[test]
    fn traces_hand_worked() {
        let (gamma, alpha, lambda) = (0.9, 0.4, 0.5);
        let target = |r: f64, q_next: f64| r + gamma * q_next;
        let decay = Some(gamma * lambda);
        let mut w = Worths::default();
        let mut e: Traces = [[0.0; N_CAND]; N_RULES];
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;

        // Step 1: rule 23 (index 22) alone, mu 1, picks -45 (0). dQ = -0.5 + 0.9 * 0 - 0.
        let dq = trace_update(&mut w, &mut e, &choice(&[(22, 1.0, 0)]), target(-0.5, 0.0), alpha, decay);
        assert!(close(dq, -0.5));
        assert!(close(w.0[22][0], -0.2)); // 0.4 * -0.5 * 1
        assert!(close(e[22][0], 0.45)); // 1 * 0.9 * 0.5

        // Step 2: rule 15 (index 14) alone, picks -15 (3). Its own update, and rule 23's
        // pick of step 1 charged through its trace.
        let dq = trace_update(&mut w, &mut e, &choice(&[(14, 1.0, 3)]), target(-1.0, 0.0), alpha, decay);
        assert!(close(dq, -1.0));
        assert!(close(w.0[14][3], -0.4));
        assert!(close(w.0[22][0], -0.2 - 0.4 * 0.45)); // -0.38, dQ = -1
        assert!(close(e[22][0], 0.45 * 0.45));
        assert!(close(e[14][3], 0.45));

        // Step 3: rule 23 again with another pick, +45 (12), the goal (chain cut). The
        // replacing trace forgets its -45 pick, so that worth does not move; rule 15's
        // trace still carries the reward back.
        let dq = trace_update(&mut w, &mut e, &choice(&[(22, 1.0, 12)]), target(1.0, 0.0), alpha, None);
        assert!(close(dq, 1.0));
        assert!(close(w.0[22][12], 0.4));
        assert!(close(w.0[22][0], -0.38));
        assert!(close(w.0[14][3], -0.4 + 0.4 * 1.0 * 0.45)); // -0.22
        assert!(e.iter().flatten().all(|&x| x == 0.0), "the goal clears every trace");
    }

    #[test]
    fn two_rules_share_the_error_by_strength() {
        let mut w = Worths::default();
        w.0[6][8] = 0.5;
        let mut e: Traces = [[0.0; N_CAND]; N_RULES];
        // Q(s, a) = 0.25 * 0.5 + 0.75 * 0 = 0.125; dQ = -1 + 0.9 * 0.2 - 0.125 = -0.945.
        let c = choice(&[(6, 0.25, 8), (7, 0.75, 1)]);
        let dq = trace_update(&mut w, &mut e, &c, -1.0 + 0.9 * 0.2, 0.4, Some(0.63));
        assert!((dq + 0.945).abs() < 1e-12);
        assert!((w.0[6][8] - (0.5 + 0.4 * -0.945 * 0.25)).abs() < 1e-12);
        assert!((w.0[7][1] - 0.4 * -0.945 * 0.75).abs() < 1e-12);
        assert!((e[7][1] - 0.75 * 0.63).abs() < 1e-12);
    }

    #[test]
    fn lambda_zero_is_fsl_bit_for_bit() {
        use crate::experiment::Learning;
        use crate::sim::Arena;
        use std::sync::Arc;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("arenas/training.toml");
        let arena = Arc::new(Arena::load(&path, 3.5).unwrap());
        let mut cfg = Config::default();
        cfg.fsl.lambda = 0.0;
        let fsl = Box::new(super::super::FuzzySarsa::new(Worths::default(), super::super::Bootstrap::Sarsa, &cfg));
        let mut a = Learning::new(arena.clone(), &cfg, fsl, 3);
        let mut b = Learning::new(arena, &cfg, Box::new(SarsaLambda::new(Worths::default(), &cfg)), 3);
        for _ in 0..50_000 {
            let (x, y) = (a.step(), b.step());
            assert_eq!(x, y);
            if x.is_none() {
                break;
            }
        }
        assert!(a.agent().learning_steps() > 500, "{}", a.agent().learning_steps());
        assert_eq!(a.agent().worths(), b.agent().worths());
        // With lambda > 0 the same run learns otherwise.
        cfg.fsl.lambda = 0.7;
        let mut c = Learning::new(
            a.env().world().arena().clone(),
            &cfg,
            Box::new(SarsaLambda::new(Worths::default(), &cfg)),
            3,
        );
        for _ in 0..50_000 {
            if c.step().is_none() {
                break;
            }
        }
        assert_ne!(c.agent().worths(), a.agent().worths());
    }
}
