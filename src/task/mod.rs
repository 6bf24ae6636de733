//! The task of Section 5 as an environment with the Gymnasium contract: [`Env::reset`]
//! starts an [`Episode`] and gives an [`Observation`], [`Env::step`] takes a rotation
//! and gives a [`Transition`] (observation, reward, failure, contact, reached,
//! truncated).
//!
//! This is the one place the task's rules live: where episodes start (the batch's
//! draws, the test routes, a given pose), the goal and its test (`< 5 cm`, the paper's
//! "within"), the reward of Eqs. 10 and 11, the failure test (a contact, or N >= 2500),
//! the step limit, and the recovery after a failure. Learning, the greedy tests, teleop,
//! the scripted supervisor, `sfsl bench` and the Python package all drive it; the agent
//! outside it chooses rotations ([`crate::agent`]).
//!
//! Two decisions of the written model, taken here:
//! - A step that reaches the goal *and* fails is a failure (reward -1, counted), and it
//!   still ends the episode at the goal (not a success: a success has no failure).
//! - After a failure the paper learns from the contact state, then recovers. So by
//!   default [`Env::step`] returns the contact state as the transition's observation and
//!   the driver calls [`Env::recover`] once the agent has learned from it (the learning
//!   protocol does; a person in teleop backs up by hand). A driver that does not learn
//!   from the contact state turns [`Env::auto_recovering`] on, as Gymnasium wraps an
//!   environment: the recovery is then made inside `step`, whose observation is where the
//!   next action is taken (the Python package, `sfsl bench`, the scripted supervisor).
//!   The randomness of the step and of the recovery is drawn in that order from the one
//!   generator passed in, either way.

use rand::Rng;
use std::sync::Arc;

use crate::config::{Config, ProtocolConfig, RewardConfig};
use crate::control::behaviour::Behaviour;
use crate::control::clamp_rotation;
use crate::control::reward::reward;
use crate::error::InputError;
use crate::seeds::{rng_for, stream};
use crate::sim::ir::Groups;
use crate::sim::ir::IR_MAX;
use crate::sim::{Arena, Pose, World, goal_angle_deg, random_free_point};

pub use crate::control::MAX_ROTATION_DEG;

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

impl Observation {
    /// The observation of eight raw readings ps0..ps7 and a goal angle, as the robot's
    /// controller makes it: readings taken within 0..3500 (one that is not a number
    /// counts as 0), theta within ±180 (0 when not a number), the groups of Eq. 7, and
    /// the subsumption's pick with `detect_threshold`. The environment, a saved
    /// controller's rotation and the Python controller all build it here.
    pub fn from_raw(raw: &[f64; 8], theta_deg: f64, detect_threshold: f64) -> Observation {
        let raw = raw.map(|v| if v.is_finite() { v.clamp(0.0, IR_MAX) } else { 0.0 });
        let theta_deg = if theta_deg.is_finite() { theta_deg.clamp(-180.0, 180.0) } else { 0.0 };
        Observation::of_reading(raw, Groups::from_readings(&raw), theta_deg, detect_threshold)
    }

    /// The observation of a reading the simulator made (within range by construction,
    /// its groups already taken): what [`Observation::from_raw`] makes of it, without
    /// the checks on the hot path.
    fn of_reading(raw: [f64; 8], groups: Groups, theta_deg: f64, detect_threshold: f64) -> Observation {
        Observation { raw, groups, theta_deg, behaviour: Behaviour::select(&groups, detect_threshold) }
    }
}

/// What one control step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The observation where the move ended: the contact state after a failure, or
    /// (with [`Env::auto_recovering`]) the observation after the recovery.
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

/// Counters of the current episode (or leg, after [`Env::next_leg`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EpisodeStats {
    /// Control steps made.
    pub steps: u32,
    /// Failures counted.
    pub failures: u32,
    /// Whether the goal was reached.
    pub reached: bool,
}

/// Where an episode starts, for [`Env::reset`].
#[derive(Debug, Clone)]
pub enum Episode {
    /// Learning episode `k` (0-based) of the run with seed `run_seed`: start and goal
    /// drawn from the run's `[EPISODE, k]` stream, so that every driver (the batch, the
    /// workbench, Python) draws the batch's episodes.
    Drawn {
        /// The run's seed.
        run_seed: u64,
        /// The episode's index in the run.
        k: u64,
    },
    /// A start and goal drawn from the generator given to `reset` (a driver with a stream
    /// of its own: the scripted supervisor, teleop); the heading uniform, or facing the
    /// goal with `face_goal`.
    Sampled {
        /// Turn the robot toward the goal instead of a uniform heading.
        face_goal: bool,
    },
    /// Test route `route` of `arena` (the greedy tests): the route's start, heading and
    /// goal; the environment moves to that arena.
    Route {
        /// The test arena.
        arena: Arc<Arena>,
        /// The route's index in it.
        route: usize,
    },
    /// At `pose`, toward `goal`, or toward a goal drawn from the generator (at least
    /// `protocol.min_start_goal_cm` from the pose) when `goal` is None.
    At {
        /// The start pose.
        pose: Pose,
        /// The goal, or None to draw one.
        goal: Option<[f64; 2]>,
    },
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
    /// A failed step recovers inside `step` (Gymnasium-style wrapper).
    auto_recover: bool,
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
            auto_recover: false,
            start,
            goal: [0.0, 0.0],
            obs: Observation { raw: [0.0; 8], groups: Groups::default(), theta_deg: 0.0, behaviour: Behaviour::Seek },
            episode: EpisodeStats::default(),
        }
    }

    /// The same task with the recovery made inside [`Env::step`] after every failure
    /// (the step's observation is then the one after the recovery): for drivers that do
    /// not learn from the contact state.
    pub fn auto_recovering(mut self) -> Env {
        self.auto_recover = true;
        self
    }

    /// The same task with moves that slide along a solid they touch instead of stopping
    /// (a person driving in teleop is never trapped); the learning protocol keeps the
    /// model's stop at contact.
    pub fn sliding(mut self) -> Env {
        self.sliding = true;
        self
    }

    /// Starts `episode`: the robot placed, encoders and counters cleared, the sensors
    /// read. Fails, naming the arena, when no start and goal can be drawn (or the route
    /// does not exist).
    pub fn reset<R: Rng + ?Sized>(&mut self, episode: Episode, rng: &mut R) -> Result<Observation, InputError> {
        let (start, goal) = match episode {
            Episode::Drawn { run_seed, k } => self.draw_start_goal(&mut rng_for(run_seed, &[stream::EPISODE, k])),
            Episode::Sampled { face_goal } => self.draw_start_goal(rng).map(|(mut p, g)| {
                if face_goal {
                    p.heading = (g[1] - p.y).atan2(g[0] - p.x);
                }
                (p, g)
            }),
            Episode::Route { arena, route } => {
                let Some(r) = arena.routes.get(route) else {
                    return Err(InputError::invalid(
                        &arena.source,
                        format!("arena {} has no route {}", arena.name, route + 1),
                    ));
                };
                let at = (Pose { x: r.start[0], y: r.start[1], heading: r.start_heading() }, r.goal);
                if !Arc::ptr_eq(self.world.arena(), &arena) {
                    self.world.set_arena(arena);
                }
                Some(at)
            }
            Episode::At { pose, goal: Some(g) } => Some((pose, g)),
            Episode::At { pose, goal: None } => self.draw_goal_from(pose.pos(), rng).map(|g| (pose, g)),
        }
        .ok_or_else(|| self.no_room())?;
        self.world.place(start);
        self.world.clear_encoders();
        self.start = start;
        self.goal = goal;
        self.episode = EpisodeStats::default();
        Ok(self.observe(rng))
    }

    /// One control step: rotate in place by `rotation_deg` (clamped to ±45; a value that
    /// is not finite is 0), move one step forward stopping at contact, read the sensors,
    /// and judge the move (Eqs. 10-11, the goal test, the step limit); with
    /// [`Env::auto_recovering`], recover after a failure.
    pub fn step<R: Rng + ?Sized>(&mut self, rotation_deg: f64, rng: &mut R) -> Transition {
        let action_deg = clamp_rotation(rotation_deg);
        let prev_theta = self.obs.theta_deg;
        let motion = if self.sliding {
            self.world.rotate(-action_deg.to_radians());
            self.world.translate_sliding(self.step_cm)
        } else {
            self.world.turn_and_move(action_deg, self.step_cm)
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
        let obs = if r.failure && self.auto_recover { self.recover(rng) } else { self.obs };
        Transition {
            obs,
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

    /// A new leg of a goal chain (teleop and the supervisor, at a goal): a goal drawn
    /// from the generator at least `protocol.min_start_goal_cm` from where the robot
    /// stands; the step count and the leg's counters start again, the encoders and the
    /// sensors are left as they are. Returns the new goal.
    pub fn next_leg<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Result<[f64; 2], InputError> {
        let goal = self.draw_goal_from(self.world.pose().pos(), rng).ok_or_else(|| self.no_room())?;
        self.goal = goal;
        self.start = self.world.pose();
        self.episode = EpisodeStats::default();
        self.obs.theta_deg = goal_angle_deg(&self.world.pose(), goal);
        Ok(goal)
    }

    /// Backs straight up by `cm` (stopping at contact, or sliding along the surface in
    /// sliding mode) without reading the sensors; returns whether it touched a solid.
    /// Teleop's down arrow, and the first half of [`Env::recover`].
    pub fn back_up(&mut self, cm: f64) -> bool {
        if self.sliding { self.world.translate_sliding(-cm).contact } else { self.world.translate(-cm).contact }
    }

    /// Turns on the spot by `deg` (positive to the right, as an action) without a step or
    /// a reading: a disk turning in place touches nothing new. Teleop's way out of a
    /// contact at the robot's side.
    pub fn turn(&mut self, deg: f64) {
        self.world.rotate(-deg.to_radians());
    }

    /// Reads the sensors afresh at the current pose (a new noisy reading).
    pub fn observe<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Observation {
        self.read(rng);
        self.obs
    }

    fn read<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        let groups = self.world.sense(rng);
        let theta = goal_angle_deg(&self.world.pose(), self.goal);
        self.obs = Observation::of_reading(self.world.percept().raw, groups, theta, self.detect_threshold);
    }

    /// The goal test: the robot's centre is less than the goal radius from the goal.
    fn at_goal(&self) -> bool {
        let p = &self.world.pose();
        let (dx, dy) = (p.x - self.goal[0], p.y - self.goal[1]);
        dx * dx + dy * dy < self.protocol.goal_radius_cm * self.protocol.goal_radius_cm
    }

    /// A random start pose and goal for an episode: both in free space with
    /// `protocol.clearance_cm` to spare around the robot, at least
    /// `protocol.min_start_goal_cm` apart, the heading uniform.
    fn draw_start_goal<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<(Pose, [f64; 2])> {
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

    /// A random goal at least `protocol.min_start_goal_cm` from `from`.
    fn draw_goal_from<R: Rng + ?Sized>(&self, from: [f64; 2], rng: &mut R) -> Option<[f64; 2]> {
        for _ in 0..1000 {
            let g = random_free_point(self.world.arena(), self.room(), rng)?;
            if (from[0] - g[0]).hypot(from[1] - g[1]) >= self.protocol.min_start_goal_cm {
                return Some(g);
            }
        }
        None
    }

    /// Whether episodes can start in this arena at all: one start and goal drawn with a
    /// fixed generator, before any run depends on it. The error names the arena and what
    /// did not fit.
    pub fn check_room(&self) -> Result<(), InputError> {
        match self.draw_start_goal(&mut rng_for(0, &[])) {
            Some(_) => Ok(()),
            None => Err(self.no_room()),
        }
    }

    fn no_room(&self) -> InputError {
        let a = self.world.arena();
        InputError::invalid(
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
        )
    }

    /// The radius a start or goal needs free around it.
    fn room(&self) -> f64 {
        self.world.robot().radius_cm + self.protocol.clearance_cm
    }

    /// The last observation (after the last step, recovery or reading).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The counters of the current episode.
    pub fn episode(&self) -> EpisodeStats {
        self.episode
    }

    /// Where the current episode (or leg) started.
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The step limit of an episode (`protocol.max_steps`; Gymnasium's
    /// `max_episode_steps`).
    pub fn max_steps(&self) -> u32 {
        self.protocol.max_steps
    }

    /// The current goal.
    pub fn goal(&self) -> [f64; 2] {
        self.goal
    }

    /// Eq. 10-11's settings the task judges its steps by.
    pub fn reward_config(&self) -> &RewardConfig {
        &self.reward
    }

    /// The simulated robot: its pose, arena, last percept (the rays), and the encoders'
    /// distance of the episode (Section 5).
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

    fn at(x: f64, y: f64, goal: [f64; 2]) -> Episode {
        Episode::At { pose: Pose { x, y, heading: 0.0 }, goal: Some(goal) }
    }

    const BOX: &str = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [30.0, 30.0]\n";

    #[test]
    fn random_poses_have_room() {
        let mut e = env(BOX, &Config::default());
        let mut rng = rng_for(3, &[]);
        for k in 0..200 {
            let episode =
                if k % 2 == 0 { Episode::Sampled { face_goal: k % 4 == 0 } } else { Episode::Drawn { run_seed: 1, k } };
            e.reset(episode, &mut rng).unwrap();
            let (p, g) = (e.world().pose(), e.goal());
            assert!(e.world().arena().geometry.clearance(p.pos()) >= 4.5 - 1e-4);
            assert!(e.world().arena().geometry.clearance(g) >= 4.5 - 1e-4);
            assert!((p.x - g[0]).hypot(p.y - g[1]) >= 40.0);
            if k % 4 == 0 {
                assert!((goal_angle_deg(&p, g)).abs() < 1e-9, "facing the goal");
            }
        }
        // The batch's episode k is the same wherever it is drawn.
        let mut other = env(BOX, &Config::default());
        let a = e.reset(Episode::Drawn { run_seed: 7, k: 3 }, &mut rng_for(1, &[])).unwrap();
        let b = other.reset(Episode::Drawn { run_seed: 7, k: 3 }, &mut rng_for(1, &[])).unwrap();
        assert_eq!((a, e.world().pose(), e.goal()), (b, other.world().pose(), other.goal()));
    }

    #[test]
    fn free_drive_reaches_the_goal_in_96_steps() {
        // 1 cm steps straight at a goal 100 cm away: at 95 steps the centre is exactly
        // 5 cm away, which is not "within" 5 cm; step 96 reaches it.
        let mut cfg = Config::default();
        cfg.sensors.noise = false;
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(1, &[]);
        let obs = e.reset(at(10.0, 20.0, [110.0, 20.0]), &mut rng).unwrap();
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
        e.reset(at(115.4, 40.0, [10.0, 40.0]), &mut rng).unwrap();
        let t = e.step(0.0, &mut rng);
        assert!(t.failure && t.reward == -1.0, "{t:?}");
        assert_eq!(t.obs.behaviour, Behaviour::Avoid);
        assert_eq!(e.episode().failures, 1);
        let x = e.world().pose().x;
        let after = e.recover(&mut rng);
        assert!(e.world().pose().x < x - 4.9, "backed up 5 cm: {} -> {}", x, e.world().pose().x);
        assert!(after.groups.front < t.obs.groups.front);
        // The recovery is no step.
        assert_eq!(e.episode().steps, 1);
        // Auto-recovery makes the same recovery inside the step, from the same draws.
        let mut auto = env("size_cm = [120.0, 80.0]\n", &cfg).auto_recovering();
        let mut rng = rng_for(2, &[]);
        auto.reset(at(115.4, 40.0, [10.0, 40.0]), &mut rng).unwrap();
        let u = auto.step(0.0, &mut rng);
        assert!(u.failure && u.contact == t.contact && u.reward == t.reward);
        assert_eq!((u.obs, auto.world().pose()), (after, e.world().pose()));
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
        e.reset(at(115.4, 40.0, [119.9, 43.0]), &mut rng).unwrap();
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
        e.reset(at(60.0, 40.0, [10.0, 10.0]), &mut rng).unwrap();
        let t = e.step(90.0, &mut rng);
        assert_eq!(t.action_deg, 45.0);
        assert_eq!(e.step(f64::NAN, &mut rng).action_deg, 0.0);
        let t = e.step(0.0, &mut rng);
        assert!(t.truncated && !t.reached && t.done());
    }

    #[test]
    fn routes_legs_and_drawn_goals() {
        let cfg = Config::default();
        let text = format!("{BOX}[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [110.0, 70.0]\n");
        let other = Arc::new(Arena::parse(Path::new("r.toml"), &text, cfg.robot.radius_cm).unwrap());
        let mut e = env("size_cm = [120.0, 80.0]\n", &cfg);
        let mut rng = rng_for(6, &[]);
        // A test route moves the env to its arena and faces its goal.
        e.reset(Episode::Route { arena: other.clone(), route: 0 }, &mut rng).unwrap();
        assert!(Arc::ptr_eq(e.world().arena(), &other));
        assert_eq!((e.world().pose().pos(), e.goal()), ([10.0, 10.0], [110.0, 70.0]));
        assert!((e.world().pose().heading - 60f64.atan2(100.0)).abs() < 1e-12);
        let missing = e.reset(Episode::Route { arena: other.clone(), route: 1 }, &mut rng).unwrap_err();
        assert!(missing.message.contains("no route 2"), "{missing}");
        // A leg starts where the robot stands, its counters cleared, the encoders kept.
        for _ in 0..3 {
            e.step(0.0, &mut rng);
        }
        let (pose, dist) = (e.world().pose(), e.world().distance_cm());
        let g = e.next_leg(&mut rng).unwrap();
        assert_eq!((e.start(), e.goal(), e.episode()), (pose, g, EpisodeStats::default()));
        assert!((pose.x - g[0]).hypot(pose.y - g[1]) >= cfg.protocol.min_start_goal_cm);
        assert_eq!(e.world().distance_cm(), dist);
        // At a pose with no goal given, one is drawn far enough away.
        let pose = Pose { x: 30.0, y: 20.0, heading: 1.0 };
        e.reset(Episode::At { pose, goal: None }, &mut rng).unwrap();
        assert_eq!(e.world().pose(), pose);
        assert!((30.0 - e.goal()[0]).hypot(20.0 - e.goal()[1]) >= 40.0);
        // No room: the error names the arena.
        let tiny = Arc::new(Arena::parse(Path::new("tiny.toml"), "size_cm = [20.0, 20.0]\n", 3.5).unwrap());
        let mut t = Env::new(tiny, &cfg);
        let err = t.reset(Episode::Drawn { run_seed: 1, k: 0 }, &mut rng).unwrap_err();
        assert!(err.to_string().starts_with("tiny.toml: no start and goal 40 cm apart fit"), "{err}");
    }

    #[test]
    fn observations_from_raw_readings_are_sanitised() {
        let raw = [900.0, f64::NAN, 5000.0, 0.0, 0.0, -3.0, 150.0, 1200.0];
        let o = Observation::from_raw(&raw, f64::INFINITY, 100.0);
        assert_eq!(o.raw, [900.0, 0.0, 3500.0, 0.0, 0.0, 0.0, 150.0, 1200.0]);
        assert_eq!((o.groups.front, o.groups.right, o.groups.left), (1200.0, 3500.0, 150.0));
        assert_eq!((o.theta_deg, o.behaviour), (0.0, Behaviour::Avoid));
        assert_eq!(Observation::from_raw(&[0.0; 8], -200.0, 100.0).theta_deg, -180.0);
        assert_eq!(Observation::from_raw(&[99.0; 8], 0.0, 100.0).behaviour, Behaviour::Seek);
    }
}
