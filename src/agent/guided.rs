//! `sfsl-guide`: a guide policy in Jump-Start RL's style (Uchendu et al., 2022). The
//! demonstrations' controller (each rule's most demonstrated candidate, the `init`
//! method's policy) drives the avoidance steps of the first h steps of every episode;
//! the learner (FSL from w = 0) drives the rest, and a rule no demonstration reached is
//! always the learner's. h starts at `teach.guide_steps` and shrinks as the learner's own
//! streak of successful episodes grows, to none after `teach.guide_streak` in a row (the
//! guide hands over by competence), and episode by episode, to none after episode
//! `teach.guide_episodes` (a poor guide, whose episodes never succeed, hands over by
//! then): h is the smaller of the two.
//!
//! The learner learns from every avoidance step, the guide's too (Sarsa on the picks
//! made, whoever made them: the guide's picks teach the values of the demonstrated
//! candidates). Every guided episode counts: its steps and failures are the run's, its
//! LDI the protocol's; the guide is part of the learning phase, never hidden from it. The
//! greedy tests are the learner's alone.

use super::fuzzy_sarsa::SoftmaxPolicy;
use super::{Agent, MethodInfo, Observation, SimRng, Transition};
use crate::config::Config;
use crate::control::behaviour::Behaviour;
use crate::control::fuzzy::{MAX_FIRING, N_RULES};
use crate::learn::fsl::{self, Choice, Worths};
use crate::learn::init::Counts;

/// FSL with a guide for the first steps of each episode.
#[derive(Debug, Clone)]
pub struct Guided {
    worths: Worths,
    /// Each rule's demonstrated candidate (None: no demonstration reached the rule).
    guide: [Option<u8>; N_RULES],
    policy: SoftmaxPolicy,
    learn_steps: u64,
    /// The guide's reach at the start: steps of an episode.
    steps0: u32,
    /// The learner's streak at which the guide is gone.
    streak_out: u32,
    /// The episode from which the guide is gone, and the episodes begun.
    episodes_out: u32,
    episode: u32,
    /// Steps of the episode so far, its failures, and the learner's streak.
    step: u32,
    failed: bool,
    streak: u32,
    /// Guided steps made, in all (for the record: what the guide drove).
    guided: u64,
}

impl Guided {
    /// From w = 0, guided by the most demonstrated candidate of each rule of `counts`.
    pub fn new(counts: &Counts, cfg: &Config) -> Guided {
        let guide = counts.favourites();
        Guided {
            worths: Worths::default(),
            guide,
            policy: SoftmaxPolicy::new(cfg),
            learn_steps: 0,
            steps0: cfg.teach.guide_steps,
            streak_out: cfg.teach.guide_streak.max(1),
            episodes_out: cfg.teach.guide_episodes.max(1),
            episode: 0,
            step: 0,
            failed: false,
            streak: 0,
            guided: 0,
        }
    }

    /// The guide's reach now: steps of an episode it drives (avoidance steps only).
    pub fn reach(&self) -> u32 {
        let by = |left: u32, of: u32| (u64::from(self.steps0) * u64::from(left) / u64::from(of)) as u32;
        let competence = by(self.streak_out.saturating_sub(self.streak), self.streak_out);
        let time = by(self.episodes_out.saturating_sub(self.episode.saturating_sub(1)), self.episodes_out);
        competence.min(time)
    }

    /// Guided steps made so far.
    pub fn guided_steps(&self) -> u64 {
        self.guided
    }

    /// The guide's picks where it has one, the learner's softmax elsewhere.
    fn guide_choice(&self, obs: &Observation, rng: &mut SimRng) -> Choice {
        let firing = self.policy.controller().firing(obs);
        let own = fsl::choose(&self.worths, &firing, self.policy.fsl().temperature, rng);
        let mut picks = [0u8; MAX_FIRING];
        for (k, (rule, _)) in firing.iter().enumerate() {
            picks[k] = self.guide[rule].unwrap_or(own.picks[k]);
        }
        fsl::choice_of(&self.worths, &firing, picks)
    }
}

impl Agent for Guided {
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64 {
        self.step += 1;
        if obs.behaviour == Behaviour::Avoid && self.step <= self.reach() {
            // The guide acts: its choice replaces any pick the last update kept.
            let c = self.guide_choice(obs, rng);
            self.policy.clear();
            self.policy.set_current(c);
            self.guided += 1;
            return c.action;
        }
        self.policy.act(&self.worths, obs, rng)
    }

    fn learn(&mut self, t: &Transition, rng: &mut SimRng) {
        self.failed |= t.failure;
        if t.done() {
            self.streak = if t.reached && !self.failed { self.streak + 1 } else { 0 };
        }
        let Some(c) = self.policy.take_current() else { return };
        let q_next = if !self.policy.bootstraps(t) {
            0.0
        } else if self.step < self.reach() {
            // The next step is the guide's: Q' of its picks.
            let c2 = self.guide_choice(&t.obs, rng);
            fsl::q_of(&self.worths, &c2)
        } else {
            self.policy.sarsa_next(&self.worths, t, rng)
        };
        let f = *self.policy.fsl();
        let alpha = self.policy.alpha(self.learn_steps);
        fsl::td_update(&mut self.worths, &c, t.reward, q_next, f.gamma, alpha);
        self.learn_steps += 1;
    }

    fn reset(&mut self) {
        self.policy.clear();
        self.step = 0;
        self.failed = false;
        self.episode += 1;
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

pub(super) const SFSL_GUIDE: MethodInfo = MethodInfo {
    name: "sfsl-guide",
    label: "SFSL-guide",
    about: "a guide (the demonstrations' controller) drives the first steps, handing over",
    learns: true,
    supervised: true,
    build: |s, cfg, _| Box::new(Guided::new(&s.counts, cfg)),
    // A saved file keeps the learner's worths; it goes on as FSL from them.
    resume: super::fuzzy_sarsa::RESUME_SARSA,
    control: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::fsl::N_CAND;
    use crate::sim::ir::Groups;

    fn obs(front: f64, b: Behaviour) -> Observation {
        Observation { raw: [0.0; 8], groups: Groups { left: 0.0, front, right: 0.0 }, theta_deg: 0.0, behaviour: b }
    }

    fn step(o: Observation, reward: f64, reached: bool) -> Transition {
        Transition {
            obs: o,
            action_deg: 0.0,
            reward,
            failure: false,
            contact: false,
            moved_cm: 1.0,
            reached,
            truncated: false,
        }
    }

    /// Two steps by hand (one rule, mu = 1): the guide drives step 1 with the demonstrated
    /// candidate (+30°, though the learner's worths prefer -45°), the learner learns from
    /// it; past the guide's reach the learner picks by its own worths.
    #[test]
    fn the_guide_drives_first_and_the_learner_learns_from_it() {
        let mut cfg = Config::default();
        cfg.teach.guide_steps = 1;
        cfg.teach.guide_streak = 2;
        cfg.teach.guide_episodes = 10;
        let s = obs(2500.0, Behaviour::Avoid);
        let rule = super::super::Controller::new(&cfg).firing(&s).rules[0] as usize;
        let mut counts = Counts::default();
        counts.0[rule][11] = 3; // +30°
        let mut a = Guided::new(&counts, &cfg);
        a.worths.0[rule][0] = 0.1; // the learner's own favourite: -45°
        let mut rng = crate::seeds::rng_for(3, &[]);
        a.reset();
        assert_eq!(a.act(&s, &mut rng), 30.0, "step 1 of the episode is the guide's");
        a.learn(&step(s, -0.05, false), &mut rng);
        // Sarsa on the guide's pick: Q' from the learner's a' (-45°, 0.1): 0.4 (-0.05 + 0.09).
        assert!((a.worths.0[rule][11] - 0.016).abs() < 1e-12, "{}", a.worths.0[rule][11]);
        assert_eq!(a.act(&s, &mut rng), -45.0, "step 2 is past the reach: the learner's");
        assert_eq!(a.guided_steps(), 1);
        // Two successful episodes in a row take the reach to none.
        a.learn(&step(obs(0.0, Behaviour::Seek), 1.0, true), &mut rng);
        assert_eq!((a.streak, a.reach()), (1, 0), "1 of 2: half of 1 step rounds down");
        let untouched = (0..N_CAND).filter(|&j| j != 0 && j != 11).all(|j| a.worths.0[rule][j] == 0.0);
        assert!(untouched);
        // By time too: with no success at all, none after episode 10 (of a reach of 40).
        let mut cfg = cfg.clone();
        cfg.teach.guide_steps = 40;
        let mut b = Guided::new(&counts, &cfg);
        let reaches: Vec<u32> = (0..12)
            .map(|_| {
                b.reset();
                b.reach()
            })
            .collect();
        assert_eq!(reaches, vec![40, 36, 32, 28, 24, 20, 16, 12, 8, 4, 0, 0]);
    }
}
