//! A controller on a robot: each rule's one rotation (its greedy candidate, ties to the
//! one nearest 0°, or its fixed consequent) and the rotation of eight raw readings, the
//! function the C export computes.

use super::SavedController;
use crate::agent::Consequents;
use crate::control::behaviour::{Behaviour, seek_command};
use crate::control::clamp_rotation;
use crate::control::fuzzy::N_RULES;
use crate::learn::fsl;
use crate::learn::fsl::{CANDIDATES, N_CAND};
use crate::task::Observation;

impl SavedController {
    /// The rotation each rule commands on a robot: its greedy candidate (ties go to the
    /// tied candidate nearest 0°, see [`robot_pick`]), or its fixed consequent.
    pub fn robot_consequents(&self) -> [f64; N_RULES] {
        let mut out = [0.0; N_RULES];
        match self.consequents() {
            Consequents::Worths(w) => {
                for (i, o) in out.iter_mut().enumerate() {
                    *o = CANDIDATES[robot_pick(w.rule(i))];
                }
            }
            Consequents::Fixed(q) => out = q,
        }
        out
    }

    /// The controller's rotation (degrees, + clockwise) for eight raw IR readings
    /// ps0..ps7 and the goal angle (degrees, + when the goal is to the right): the
    /// subsumption switch, goal seeking, and Eq. 3 over [`Self::robot_consequents`].
    /// Readings are taken within 0..3500 and theta within ±180 (a reading that is not a
    /// number counts as 0). This is the function the C export computes.
    pub fn rotation(&self, ir: &[f64; 8], theta_deg: f64) -> f64 {
        let q = self.robot_consequents();
        let s = &self.controller;
        let obs = Observation::from_raw(ir, theta_deg, s.detect_threshold);
        if obs.behaviour == Behaviour::Seek {
            return seek_command(obs.theta_deg, s.seek_max_turn_deg);
        }
        let firing = s.controller().antecedents.firing(&obs.groups, obs.theta_deg);
        clamp_rotation(firing.iter().map(|(i, mu)| mu * q[i]).sum::<f64>())
    }
}

/// The candidate a robot takes for a rule: its best, and among tied best the one
/// nearest 0° (the negative first), since a robot has no generator to break ties with
/// as the test phase does. A rule never visited then goes straight rather than -45°,
/// the first candidate.
pub fn robot_pick(w: &[f64; N_CAND]) -> usize {
    let best = fsl::first_best(w).1;
    (0..N_CAND)
        .filter(|&j| w[j] == best)
        .min_by(|&a, &b| CANDIDATES[a].abs().total_cmp(&CANDIDATES[b].abs()).then(a.cmp(&b)))
        .unwrap_or(0)
}

/// The candidates tied at the best worth of a rule.
pub fn best_candidates(w: &[f64; N_CAND]) -> Vec<usize> {
    let best = fsl::first_best(w).1;
    (0..N_CAND).filter(|&j| w[j] == best).collect()
}

#[cfg(test)]
mod tests {
    use super::super::training;
    use super::*;
    use crate::agent::Method;
    use crate::config::Config;
    use crate::experiment::initial_agent;
    use crate::learn::Supervision;

    #[test]
    fn the_robot_rotation_is_the_test_agents_action_where_no_rule_ties() {
        use rand::{Rng, SeedableRng};
        let cfg = Config::default();
        let arena = training();
        let mut rng = crate::seeds::SimRng::seed_from_u64(4);
        let agent = initial_agent(Method::FSL, &Supervision::none(&cfg), &cfg, 1);
        let mut s = SavedController::new(Method::FSL, agent.as_ref(), None, None, &cfg, &arena, 1).unwrap().unwrap();
        for row in s.worths.as_mut().unwrap() {
            row.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
        }
        let mut test = s.test_agent();
        let mut env = crate::task::Env::new(arena.clone(), &cfg).auto_recovering();
        let sampled = || crate::task::Episode::Sampled { face_goal: false };
        let mut obs = env.reset(sampled(), &mut rng).unwrap();
        let mut avoid = 0;
        for _ in 0..5000 {
            let a = test.act(&obs, &mut rng);
            assert_eq!(s.rotation(&obs.raw, obs.theta_deg), a.clamp(-45.0, 45.0), "{obs:?}");
            avoid += usize::from(obs.behaviour == Behaviour::Avoid);
            let t = env.step(rng.random_range(-45.0..45.0), &mut rng);
            obs = if t.done() { env.reset(sampled(), &mut rng).unwrap() } else { t.obs };
        }
        assert!(avoid > 500, "only {avoid} avoidance steps");
    }

    #[test]
    fn a_tie_goes_to_the_candidate_nearest_straight_ahead() {
        assert_eq!(CANDIDATES[robot_pick(&[0.0; N_CAND])], 0.0);
        let mut w = [0.0; N_CAND];
        w[0] = 1.0;
        w[12] = 1.0;
        assert_eq!(robot_pick(&w), 0, "-45 and +45 tie: the negative first");
        w[9] = 1.0;
        assert_eq!(CANDIDATES[robot_pick(&w)], 15.0);
        assert_eq!(best_candidates(&w), vec![0, 9, 12]);
    }
}
