//! The episode loop: one robot driving in an arena under a policy, one control step at
//! a time, learning or not. Both faces step this same type: `--batch` runs it to the
//! end, the terminal UI a few steps per frame.
//!
//! A control step (Section 2's procedure, with subsumption):
//! 1. In a goal-seeking state, rotate by clamp(theta, +-20); in an avoidance state, the
//!    rules pick their candidates (Eq. 2; the pick made when this state was the "next
//!    state" of the previous update, as Sarsa requires) and the output is Eq. 3.
//! 2. Rotate, move one step, stopping at contact; sense the next state.
//! 3. Reward (Eq. 10). If the step started in an avoidance state and the policy learns:
//!    pick a' at the next state, Q' = Q(s', a') (0 at the goal or when the next state
//!    is goal seeking), then Eq. 5-6.
//! 4. After a failure: back up 5 cm and rotate at random (no action, no reward).

use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

use super::seeds::{rng_for, stream};
use crate::config::Config;
use crate::control::{Behaviour, Firing, Inputs, reward, seek_command};
use crate::learn::fsl::{self, Choice, Worths};
use crate::learn::lse::LseFit;
use crate::sim::{Arena, Groups, Pose, World, goal_angle_deg, random_start_goal};

/// The bootstrap of the critic-only learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algo {
    /// Fuzzy Sarsa Learning: Q' = Q(s', a') for the picked a' (on-policy).
    Sarsa,
    /// Fuzzy Q-Learning: Q' = sum_i mu_i max_j w_ij (off-policy).
    QLearning,
}

/// How the avoidance module chooses its rotation.
#[derive(Debug, Clone, PartialEq)]
pub enum Policy {
    /// Softmax over worths, learning as it drives (when asked to).
    Learn { worths: Worths, algo: Algo },
    /// Greedy over worths (the test phase).
    Greedy(Worths),
    /// The least-squares consequents.
    Lse(LseFit),
}

impl Policy {
    pub fn worths(&self) -> Option<&Worths> {
        match self {
            Policy::Learn { worths, .. } | Policy::Greedy(worths) => Some(worths),
            Policy::Lse(_) => None,
        }
    }

    /// The greedy policy of the same worths (what is tested after learning).
    pub fn to_greedy(&self) -> Policy {
        match self {
            Policy::Learn { worths, .. } => Policy::Greedy(worths.clone()),
            other => other.clone(),
        }
    }
}

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    pub behaviour: Behaviour,
    /// The rotation applied (degrees, controller convention).
    pub command: f64,
    pub reward: f64,
    pub failure: bool,
    pub contact: bool,
    pub reached: bool,
    /// Whether a TD update was made (a learning step).
    pub learned: bool,
}

/// Counters of the current episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeStats {
    pub steps: u32,
    pub failures: u32,
    pub reached: bool,
}

/// A robot driving under a policy.
#[derive(Debug, Clone)]
pub struct Runner {
    pub world: World,
    pub goal: [f64; 2],
    pub start: Pose,
    pub policy: Policy,
    pub rng: ChaCha8Rng,
    pending: Option<Choice>,
    groups: Groups,
    theta: f64,
    /// Learning steps so far (the t of alpha_t).
    pub learn_steps: u64,
    pub episode: EpisodeStats,
}

impl Runner {
    pub fn new(arena: Arc<Arena>, cfg: Arc<Config>, policy: Policy, rng: ChaCha8Rng) -> Runner {
        let start = Pose { x: arena.width / 2.0, y: arena.height / 2.0, heading: 0.0 };
        let world = World::new(arena, cfg, start);
        Runner {
            world,
            goal: [0.0, 0.0],
            start,
            policy,
            rng,
            pending: None,
            groups: Groups::default(),
            theta: 0.0,
            learn_steps: 0,
            episode: EpisodeStats::default(),
        }
    }

    /// Starts an episode at `pose` toward `goal` (encoders and counters reset).
    pub fn reset(&mut self, pose: Pose, goal: [f64; 2]) {
        self.world.place(pose);
        self.world.encoders = Default::default();
        self.start = pose;
        self.goal = goal;
        self.pending = None;
        self.episode = EpisodeStats::default();
        self.groups = self.world.sense(&mut self.rng);
        self.theta = goal_angle_deg(&self.world.pose, goal);
    }

    pub fn groups(&self) -> Groups {
        self.groups
    }

    pub fn theta(&self) -> f64 {
        self.theta
    }

    pub fn cfg(&self) -> &Config {
        &self.world.cfg
    }

    /// The behaviour of the current state.
    pub fn behaviour(&self) -> Behaviour {
        Behaviour::select(&self.groups, self.world.cfg.sensors.detect_threshold)
    }

    /// The firing strengths of the current state.
    pub fn firing(&self) -> Firing {
        Firing::new(&Inputs::new(&self.groups, self.theta), &self.world.cfg.fuzzy)
    }

    /// One control step; learns when `learning` and the policy is [`Policy::Learn`].
    pub fn step(&mut self, learning: bool) -> StepInfo {
        let cfg = self.world.cfg.clone();
        let behaviour = self.behaviour();
        let mut choice = None;
        let command = match behaviour {
            Behaviour::Seek => seek_command(self.theta, cfg.control.seek_max_turn_deg),
            // The pick Sarsa made at this state as the previous update's next state, if
            // any, already holds its firing strengths.
            Behaviour::Avoid => match (&self.policy, self.pending.take()) {
                (Policy::Learn { .. }, Some(c)) => {
                    choice = Some(c);
                    c.action
                }
                (Policy::Learn { worths, .. }, None) => {
                    let c = fsl::choose(worths, &self.firing(), cfg.fsl.temperature, &mut self.rng);
                    choice = Some(c);
                    c.action
                }
                (Policy::Greedy(worths), _) => fsl::greedy(worths, &self.firing(), &mut self.rng).action,
                (Policy::Lse(fit), _) => fit.action(&self.firing()),
            },
        }
        .clamp(-45.0, 45.0);

        let motion = self.world.act(command, cfg.robot.step_cm);
        let g2 = self.world.sense(&mut self.rng);
        let theta2 = goal_angle_deg(&self.world.pose, self.goal);
        let reached =
            (self.world.pose.x - self.goal[0]).hypot(self.world.pose.y - self.goal[1]) < cfg.protocol.goal_radius_cm;
        let r = reward(&cfg.reward, self.theta, theta2, &g2, reached, motion.contact);

        let mut learned = false;
        if let (true, Some(c), Policy::Learn { worths, algo }) = (learning, choice, &mut self.policy) {
            let next_avoid = Behaviour::select(&g2, cfg.sensors.detect_threshold) == Behaviour::Avoid;
            let q_next = if reached || !(next_avoid || cfg.fsl.bootstrap_seek) {
                0.0
            } else {
                let f2 = Firing::new(&Inputs::new(&g2, theta2), &cfg.fuzzy);
                match algo {
                    Algo::Sarsa => {
                        let c2 = fsl::choose(worths, &f2, cfg.fsl.temperature, &mut self.rng);
                        if next_avoid && !r.failure {
                            self.pending = Some(c2);
                        }
                        c2.q
                    }
                    Algo::QLearning => fsl::greedy_value(worths, &f2),
                }
            };
            let alpha = fsl::learning_rate(cfg.fsl.alpha0, cfg.fsl.tau, self.learn_steps);
            fsl::td_update(worths, &c, r.value, q_next, cfg.fsl.gamma, alpha);
            self.learn_steps += 1;
            learned = true;
        }

        self.episode.steps += 1;
        if r.failure {
            self.episode.failures += 1;
            self.pending = None;
            self.world.recover(&mut self.rng);
            self.groups = self.world.sense(&mut self.rng);
            self.theta = goal_angle_deg(&self.world.pose, self.goal);
        } else {
            self.groups = g2;
            self.theta = theta2;
        }
        if reached {
            self.episode.reached = true;
        }
        StepInfo { behaviour, command, reward: r.value, failure: r.failure, contact: motion.contact, reached, learned }
    }

    /// Whether the current episode is over (goal reached or step limit).
    pub fn episode_over(&self) -> bool {
        self.episode.reached || self.episode.steps >= self.world.cfg.protocol.max_steps
    }
}

/// One finished learning episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct EpisodeRecord {
    pub steps: u32,
    pub failures: u32,
    pub reached: bool,
}

impl EpisodeRecord {
    /// Reached the goal with no failure.
    pub fn success(&self) -> bool {
        self.reached && self.failures == 0
    }
}

/// The learning phase of Section 5: random episodes until ten successive failure-free
/// episodes reach the goal, or 500 episodes. LDI is the number of episodes run.
#[derive(Debug, Clone)]
pub struct Learning {
    pub runner: Runner,
    run_seed: u64,
    pub records: Vec<EpisodeRecord>,
    pub streak: u32,
    pub total_failures: u32,
    pub early_failures: u32,
    pub done: bool,
}

impl Learning {
    /// Starts learning with `policy` (normally [`Policy::Learn`]) in `arena`.
    pub fn new(arena: Arc<Arena>, cfg: Arc<Config>, policy: Policy, run_seed: u64) -> Learning {
        let rng = rng_for(run_seed, &[stream::POLICY]);
        let runner = Runner::new(arena, cfg, policy, rng);
        let mut l = Learning {
            runner,
            run_seed,
            records: Vec::new(),
            streak: 0,
            total_failures: 0,
            early_failures: 0,
            done: false,
        };
        l.begin_episode();
        l
    }

    /// The 1-based number of the current (or, when done, the last) episode.
    pub fn episode_number(&self) -> u32 {
        if self.done { self.records.len() as u32 } else { self.records.len() as u32 + 1 }
    }

    fn begin_episode(&mut self) {
        let k = self.records.len() as u64;
        let mut rng = rng_for(self.run_seed, &[stream::EPISODE, k]);
        let arena = self.runner.world.arena.clone();
        let cfg = self.runner.world.cfg.clone();
        match random_start_goal(&arena, &cfg, &mut rng) {
            Some((pose, goal)) => self.runner.reset(pose, goal),
            None => self.done = true,
        }
    }

    /// One control step; closes the episode and opens the next when it ends. Returns
    /// the step and, when an episode ended at it, its record.
    pub fn step(&mut self) -> Option<(StepInfo, Option<EpisodeRecord>)> {
        if self.done {
            return None;
        }
        let info = self.runner.step(true);
        let mut ended = None;
        if info.failure {
            self.total_failures += 1;
            if (self.records.len() as u32) < self.runner.cfg().protocol.early_episodes {
                self.early_failures += 1;
            }
        }
        if self.runner.episode_over() {
            let e = self.runner.episode;
            let rec = EpisodeRecord { steps: e.steps, failures: e.failures, reached: e.reached };
            self.records.push(rec);
            self.streak = if rec.success() { self.streak + 1 } else { 0 };
            let p = &self.runner.cfg().protocol;
            if self.streak >= p.success_streak || self.records.len() as u32 >= p.max_episodes {
                self.done = true;
            } else {
                self.begin_episode();
            }
            ended = Some(rec);
        }
        Some((info, ended))
    }

    /// Runs to the end of learning.
    pub fn run(&mut self) {
        while self.step().is_some() {}
    }

    /// Learning Duration Index: episodes run (meaningful once done).
    pub fn ldi(&self) -> u32 {
        self.records.len() as u32
    }
}

/// The result of one greedy test run on a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteResult {
    pub arena: String,
    pub route: usize,
    pub reached: bool,
    pub failures: u32,
    pub steps: u32,
    pub distance_cm: f64,
    /// The centre's path, one point per step.
    pub path: Vec<[f64; 2]>,
}

/// Drives `policy` (not learning) along one route of a test arena.
pub fn run_route(
    arena: Arc<Arena>,
    cfg: Arc<Config>,
    policy: Policy,
    route: usize,
    seed: u64,
    arena_index: u64,
) -> RouteResult {
    let rng = rng_for(seed, &[stream::TEST, arena_index, route as u64]);
    let r = arena.routes[route].clone();
    let name = arena.name.clone();
    let mut runner = Runner::new(arena, cfg, policy, rng);
    runner.reset(Pose { x: r.start[0], y: r.start[1], heading: r.start_heading() }, r.goal);
    let mut path = vec![r.start];
    while !runner.episode_over() {
        runner.step(false);
        path.push(runner.world.pose.pos());
    }
    let e = runner.episode;
    RouteResult {
        arena: name,
        route,
        reached: e.reached,
        failures: e.failures,
        steps: e.steps,
        distance_cm: runner.world.encoders.distance_cm(&runner.world.cfg.robot),
        path,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn arena() -> Arc<Arena> {
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [12.0, 12.0]\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n[[route]]\nstart_cm = [10.0, 20.0]\ngoal_cm = [110.0, 20.0]\n";
        Arc::new(Arena::parse(Path::new("t.toml"), text, 3.5).unwrap())
    }

    #[test]
    fn learning_is_reproducible_and_ends() {
        let cfg = Arc::new(Config::default());
        let run = || {
            let mut l =
                Learning::new(arena(), cfg.clone(), Policy::Learn { worths: Worths::default(), algo: Algo::Sarsa }, 5);
            l.run();
            (l.ldi(), l.total_failures, l.runner.policy.worths().unwrap().clone())
        };
        let (a, b) = (run(), run());
        assert_eq!(a, b);
        assert!(a.0 >= 10 && a.0 <= 500);
        assert!(a.2.is_finite());
    }

    #[test]
    fn failures_are_learned_from_and_recovered() {
        let cfg = Arc::new(Config::default());
        let mut l = Learning::new(arena(), cfg, Policy::Learn { worths: Worths::default(), algo: Algo::Sarsa }, 9);
        let mut saw_failure = false;
        for _ in 0..20_000 {
            let Some((info, _)) = l.step() else { break };
            assert!(l.runner.world.gap() >= -1e-3);
            if info.failure {
                saw_failure = true;
                assert_eq!(info.reward, -1.0);
            }
        }
        assert!(saw_failure);
        assert!(l.runner.learn_steps > 0);
        // Some worth moved below zero (avoidance returns are negative).
        assert!(l.runner.policy.worths().unwrap().0.iter().flatten().any(|&w| w < 0.0));
    }

    #[test]
    fn route_runs_are_greedy_and_measure_distance() {
        let cfg = Arc::new(Config::default());
        // Route 1 goes round the box: whatever the policy, the path is recorded step by step.
        let r = run_route(arena(), cfg.clone(), Policy::Greedy(Worths::default()), 0, 1, 0);
        assert!(r.steps > 0);
        assert_eq!(r.path.len() as u32, r.steps + 1);
        // Route 2 is free: goal seeking alone drives straight in 1 cm steps until the
        // centre is less than 5 cm from the goal (96 steps: at 95 it is exactly 5 cm
        // away); 96 cm is 7453 whole pulses a wheel (77.64 a cm), times 0.013 cm.
        let r = run_route(arena(), cfg, Policy::Greedy(Worths::default()), 1, 1, 0);
        assert!(r.reached && r.failures == 0, "{r:?}");
        assert_eq!(r.steps, 96);
        assert!((r.distance_cm - 7453.0 * 0.013).abs() < 1e-9, "{}", r.distance_cm);
    }
}
