//! The task of Section 5 as an environment with the Gymnasium contract: [`Env::reset`]
//! gives an [`Observation`], [`Env::step`] takes a rotation and gives a [`Transition`]
//! (observation, reward, failure, contact, reached, truncated).
//!
//! This is the one place the task's rules live: the goal and its test (`< 5 cm`, the
//! paper's "within"), the reward of Eqs. 10 and 11, the failure test (a contact, or
//! N >= 2500), the step limit, the recovery after a failure, and where episodes may start.
//! Learning, the greedy tests, teleop, the scripted supervisor and `sfsl bench` all drive
//! it. The agent outside it chooses rotations ([`crate::agent`]).
//!
//! Two decisions of the written model, taken here:
//! - A step that reaches the goal *and* fails is a failure (reward -1, counted), and it
//!   still ends the episode at the goal (not a success: a success has no failure).
//! - After a failure the paper learns from the contact state, then recovers. So
//!   [`Env::step`] returns the contact state as the transition's observation and the
//!   driver calls [`Env::recover`] once the agent has learned from it (the learning
//!   protocol and the supervisor do; a person in teleop backs up by hand). The
//!   randomness of both is drawn in that order from the one generator passed in.

use rand::Rng;
use std::sync::Arc;

use crate::config::{Config, ProtocolConfig, RewardConfig};
use crate::control::{Behaviour, reward};
use crate::error::InputError;
use crate::seeds::rng_for;
use crate::sim::{Arena, Groups, Percept, Pose, World, goal_angle_deg, random_free_point};

/// The action space: rotations in degrees, controller convention (+ clockwise).
pub const MAX_ROTATION_DEG: f64 = 45.0;

/// What the robot's controller sees at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The eight raw IR values ps0..ps7 (0..3500).
    pub raw: [f64; 8],
    /// The groups of Eq. 7: S_left, S_front, S_right.
    pub groups: Groups,
    /// The goal angle theta (Fig. 3), degrees, positive when the goal is to the right.
    pub theta_deg: f64,
    /// The subsumption's pick for this reading: avoid when an obstacle is sensed.
    pub behaviour: Behaviour,
}

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The observation where the move ended (the contact state after a failure).
    pub obs: Observation,
    /// The rotation applied (the action, clamped to the action space).
    pub action_deg: f64,
    /// Eq. 10.
    pub reward: f64,
    /// A contact, or N of Eq. 11 at or above the failure threshold.
    pub failure: bool,
    /// Whether the move stopped against a solid.
    pub contact: bool,
    /// How far the robot's centre moved (cm): less than a step when a solid stopped it.
    pub moved_cm: f64,
    /// The goal was reached: the episode is over (terminated).
    pub reached: bool,
    /// The step limit was reached without the goal (truncated).
    pub truncated: bool,
}

impl Transition {
    /// The episode is over.
    pub fn done(&self) -> bool {
        self.reached || self.truncated
    }
}

/// Counters of the current episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EpisodeStats {
    pub steps: u32,
    pub failures: u32,
    pub reached: bool,
}

/// The robot, its goal and the rules of the task.
#[derive(Debug, Clone)]
pub struct Env {
    world: World,
    reward: RewardConfig,
    protocol: ProtocolConfig,
    detect_threshold: f64,
    step_cm: f64,
    /// Moves slide along surfaces (teleop) instead of stopping at contact (the model).
    sliding: bool,
    start: Pose,
    goal: [f64; 2],
    obs: Observation,
    episode: EpisodeStats,
}

impl Env {
    /// The task in `arena` with the settings of `cfg` (copied: the step reads no shared
    /// configuration). The robot waits at the centre until [`Env::reset`].
    pub fn new(arena: Arc<Arena>, cfg: &Config) -> Env {
        let start = Pose { x: arena.width / 2.0, y: arena.height / 2.0, heading: 0.0 };
        Env {
            world: World::new(arena, cfg, start),
            reward: cfg.reward,
            protocol: cfg.protocol,
            detect_threshold: cfg.sensors.detect_threshold,
            step_cm: cfg.robot.step_cm,
            sliding: false,
            start,
            goal: [0.0, 0.0],
            obs: Observation { raw: [0.0; 8], groups: Groups::default(), theta_deg: 0.0, behaviour: Behaviour::Seek },
            episode: EpisodeStats::default(),
        }
    }

    /// Starts an episode at `start` toward `goal`: encoders and counters cleared, the
    /// sensors read.
    pub fn reset<R: Rng + ?Sized>(&mut self, start: Pose, goal: [f64; 2], rng: &mut R) -> Observation {
        self.world.place(start);
        self.world.clear_encoders();
        self.start = start;
        self.goal = goal;
        self.episode = EpisodeStats::default();
        self.observe(rng)
    }

    /// One control step: rotate in place by `rotation_deg` (clamped to +-45; a value that
    /// is not finite is 0), move one step forward stopping at contact, read the sensors,
    /// and judge the move (Eqs. 10-11, the goal test, the step limit).
    pub fn step<R: Rng + ?Sized>(&mut self, rotation_deg: f64, rng: &mut R) -> Transition {
        let action_deg =
            if rotation_deg.is_finite() { rotation_deg.clamp(-MAX_ROTATION_DEG, MAX_ROTATION_DEG) } else { 0.0 };
        let prev_theta = self.obs.theta_deg;
        let motion = if self.sliding {
            self.world.rotate(-action_deg.to_radians());
            self.world.translate_sliding(self.step_cm)
        } else {
            self.world.act(action_deg, self.step_cm)
        };
        self.read(rng);
        let reached = self.at_goal();
        let r = reward(&self.reward, prev_theta, self.obs.theta_deg, &self.obs.groups, reached, motion.contact);
        self.episode.steps += 1;
        if r.failure {
            self.episode.failures += 1;
        }
        if reached {
            self.episode.reached = true;
        }
        Transition {
            obs: self.obs,
            action_deg,
            reward: r.value,
            failure: r.failure,
            contact: motion.contact,
            moved_cm: motion.travelled,
            reached,
            truncated: !reached && self.episode.steps >= self.protocol.max_steps,
        }
    }

    /// The recovery after a failure (Section 5): back straight up (stopping at contact),
    /// rotate by a uniform random angle in [-45, 45] degrees, read the sensors. No
    /// action, no reward, no step.
    pub fn recover<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Observation {
        self.back_up(self.protocol.backup_cm);
        let m = self.protocol.recovery_turn_deg;
        let turn: f64 = if m > 0.0 { rng.random_range(-m..=m) } else { 0.0 };
        self.world.rotate(-turn.to_radians());
        self.observe(rng)
    }

    /// Backs straight up by `cm` (stopping at contact, or sliding along the surface in
    /// sliding mode) without reading the sensors; returns whether it touched a solid.
    /// Teleop's down arrow, and the first half of [`Env::recover`].
    pub fn back_up(&mut self, cm: f64) -> bool {
        if self.sliding { self.world.translate_sliding(-cm).contact } else { self.world.translate(-cm).contact }
    }

    /// Moves slide along a solid they touch instead of stopping (a person driving in
    /// teleop is never trapped); the learning protocol leaves it off, as the model says.
    pub fn set_sliding(&mut self, on: bool) {
        self.sliding = on;
    }

    /// Reads the sensors afresh at the current pose (a new noisy reading).
    pub fn observe<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Observation {
        self.read(rng);
        self.obs
    }

    fn read<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let groups = self.world.sense(rng);
        let p = self.world.percept();
        self.obs = Observation {
            raw: p.raw,
            groups,
            theta_deg: goal_angle_deg(&self.world.pose(), self.goal),
            behaviour: Behaviour::select(&groups, self.detect_threshold),
        };
    }

    /// A new leg toward `goal` from where the robot stands: the step count and the
    /// episode's counters start again, the encoders and the sensors are left as they are.
    pub fn set_goal(&mut self, goal: [f64; 2]) {
        self.goal = goal;
        self.start = self.world.pose();
        self.episode = EpisodeStats::default();
        self.obs.theta_deg = goal_angle_deg(&self.world.pose(), goal);
    }

    /// The goal test: the robot's centre is less than the goal radius from the goal.
    pub fn at_goal(&self) -> bool {
        let p = &self.world.pose();
        let (dx, dy) = (p.x - self.goal[0], p.y - self.goal[1]);
        dx * dx + dy * dy < self.protocol.goal_radius_cm * self.protocol.goal_radius_cm
    }

    /// A random start pose and goal for an episode: both in free space with
    /// `protocol.clearance_cm` to spare around the robot, at least
    /// `protocol.min_start_goal_cm` apart, the heading uniform.
    pub fn draw_start_goal<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<(Pose, [f64; 2])> {
        let arena = self.world.arena();
        for _ in 0..1000 {
            let s = random_free_point(arena, self.room(), rng)?;
            let g = random_free_point(arena, self.room(), rng)?;
            if (s[0] - g[0]).hypot(s[1] - g[1]) >= self.protocol.min_start_goal_cm {
                let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                return Some((Pose { x: s[0], y: s[1], heading }, g));
            }
        }
        None
    }

    /// Whether episodes can start in this arena at all: one start and goal drawn with a
    /// fixed generator, before any run depends on it. The error names the arena and what
    /// did not fit.
    pub fn check_room(&self) -> Result<(), InputError> {
        if self.draw_start_goal(&mut rng_for(0, &[])).is_some() {
            return Ok(());
        }
        let a = self.world.arena();
        Err(InputError::invalid(
            &a.source,
            format!(
                "no start and goal {} cm apart fit in arena {} ({} x {} cm) for a robot of radius {} cm with {} cm to spare",
                self.protocol.min_start_goal_cm,
                a.name,
                a.width,
                a.height,
                self.world.robot().radius_cm,
                self.protocol.clearance_cm
            ),
        ))
    }

    /// A random goal at least `protocol.min_start_goal_cm` from where the robot stands
    /// (teleop and the scripted supervisor, after reaching one).
    pub fn draw_goal<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<[f64; 2]> {
        self.draw_goal_from(self.world.pose().pos(), rng)
    }

    /// A random goal at least `protocol.min_start_goal_cm` from `from`.
    pub fn draw_goal_from<R: Rng + ?Sized>(&self, from: [f64; 2], rng: &mut R) -> Option<[f64; 2]> {
        for _ in 0..1000 {
            let g = random_free_point(self.world.arena(), self.room(), rng)?;
            if (from[0] - g[0]).hypot(from[1] - g[1]) >= self.protocol.min_start_goal_cm {
                return Some(g);
            }
        }
        None
    }

    /// The radius a start or goal needs free around it.
    fn room(&self) -> f64 {
        self.world.robot().radius_cm + self.protocol.clearance_cm
    }

    /// The last observation (after the last step, recovery or reading).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    pub fn episode(&self) -> EpisodeStats {
        self.episode
    }

    pub fn pose(&self) -> Pose {
        self.world.pose()
    }

    pub fn start(&self) -> Pose {
        self.start
    }

    /// The step limit of an episode (`protocol.max_steps`).
    pub fn max_steps(&self) -> u32 {
        self.protocol.max_steps
    }

    pub fn goal(&self) -> [f64; 2] {
        self.goal
    }

    pub fn arena(&self) -> &Arc<Arena> {
        self.world.arena()
    }

    /// The last reading with the distance each ray saw (for drawing the rays).
    pub fn percept(&self) -> &Percept {
        self.world.percept()
    }

    /// Traversed distance of the episode (Section 5, from the encoders), cm.
    pub fn distance_cm(&self) -> f64 {
        self.world.distance_cm()
    }

    /// The simulated robot (for invariant checks and drawing).
    pub fn world(&self) -> &World {
        &self.world
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeds::rng_for;
    use std::path::Path;

    fn env(text: &str, cfg: &Config) -> Env {
        let arena = Arena::parse(Path::new("t.toml"), text, cfg.robot.radius_cm).unwrap();
        Env::new(Arc::new(arena), cfg)
    }

    const BOX: &str = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [30.0, 30.0]\n";

    #[test]
    fn random_poses_have_room() {
        let e = env(BOX, &Config::default());
        let mut rng = rng_for(3, &[]);
        for _ in 0..200 {
            let (p, g) = e.draw_start_goal(&mut rng).unwrap();
            assert!(e.arena().geometry.clearance(p.pos()) >= 4.5 - 1e-4);
            assert!(e.arena().geometry.clearance(g) >= 4.5 - 1e-4);
            assert!((p.x - g[0]).hypot(p.y - g[1]) >= 40.0);
        }
    }

    #[test]
    fn free_drive_reaches_the_goal_in_96_steps() {
        // 1 cm steps straight at a goal 100 cm away: at 95 steps the centre is exactly
        // 5 cm away, which is not "within" 5 cm; step 96 reaches it.
        let mut cfg = Config::default();
        cfg.sensors.noise = false;
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(1, &[]);
        let obs = e.reset(Pose { x: 10.0, y: 20.0, heading: 0.0 }, [110.0, 20.0], &mut rng);
        assert_eq!((obs.theta_deg, obs.behaviour), (0.0, Behaviour::Seek));
        for k in 1..=96 {
            let t = e.step(0.0, &mut rng);
            assert_eq!(t.reached, k == 96, "step {k}");
            assert!(!t.failure && !t.truncated);
            assert_eq!(t.reward, if k == 96 { 1.0 } else { -0.05 });
        }
        assert_eq!(e.episode(), EpisodeStats { steps: 96, failures: 0, reached: true });
    }

    #[test]
    fn a_wall_is_a_failure_and_recovery_backs_off() {
        let mut cfg = Config::default();
        cfg.sensors.noise = false;
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(2, &[]);
        // Facing the right wall, 1.1 cm from it: one step ends 0.1 cm from it, where the
        // front reading is above the failure threshold.
        e.reset(Pose { x: 115.4, y: 40.0, heading: 0.0 }, [10.0, 40.0], &mut rng);
        let t = e.step(0.0, &mut rng);
        assert!(t.failure && t.reward == -1.0, "{t:?}");
        assert_eq!(t.obs.behaviour, Behaviour::Avoid);
        assert_eq!(e.episode().failures, 1);
        let x = e.pose().x;
        let after = e.recover(&mut rng);
        assert!(e.pose().x < x - 4.9, "backed up 5 cm: {} -> {}", x, e.pose().x);
        assert!(after.groups.front < t.obs.groups.front);
        // The recovery is no step.
        assert_eq!(e.episode().steps, 1);
    }

    #[test]
    fn a_step_that_reaches_the_goal_and_fails_is_a_failure() {
        // The written model leaves open which of Eq. 10's cases wins; here the failure
        // does: reward -1, counted, and the episode still ends at the goal.
        let mut cfg = Config::default();
        cfg.sensors.noise = false;
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(5, &[]);
        // 5 cm from a goal on the wall (not within), 1.5 cm of front gap; one step ends
        // 4 cm from the goal with 0.5 cm of gap, above the failure threshold.
        e.reset(Pose { x: 115.4, y: 40.0, heading: 0.0 }, [119.9, 43.0], &mut rng);
        assert!(!e.at_goal());
        let t = e.step(0.0, &mut rng);
        assert!(t.reached && t.failure && t.done(), "{t:?}");
        assert_eq!(t.reward, cfg.reward.failure_reward);
        assert_eq!(e.episode(), EpisodeStats { steps: 1, failures: 1, reached: true });
        // Not a success for the protocol's streak.
        let rec =
            crate::experiment::EpisodeRecord { steps: 1, failures: e.episode().failures, reached: e.episode().reached };
        assert!(!rec.success());
    }

    #[test]
    fn the_step_limit_truncates_and_actions_are_clamped() {
        let mut cfg = Config::default();
        cfg.protocol.max_steps = 3;
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(4, &[]);
        e.reset(Pose { x: 60.0, y: 40.0, heading: 0.0 }, [10.0, 10.0], &mut rng);
        let t = e.step(90.0, &mut rng);
        assert_eq!(t.action_deg, 45.0);
        assert_eq!(e.step(f64::NAN, &mut rng).action_deg, 0.0);
        let t = e.step(0.0, &mut rng);
        assert!(t.truncated && !t.reached && t.done());
    }
}
