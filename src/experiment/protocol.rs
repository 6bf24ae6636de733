//! The protocol of Section 5: an agent driving the task's environment, one control step
//! at a time ([`control_step`]), in learning episodes until ten successive episodes
//! reach the goal without a failure or 500 episodes ([`Learning`]), and in greedy test
//! runs on fixed routes ([`run_tests`]). Both faces step these same functions: `--batch`
//! runs them to the end, the terminal UI a few steps per frame.
//!
//! The order of one control step (Section 2's procedure, with subsumption):
//! 1. the agent acts on the observation (goal seeking, or the rules' picks, Eqs. 2-3);
//! 2. the environment rotates, moves one step stopping at contact, reads the sensors and
//!    judges the move (Eq. 10, the failure and goal tests);
//! 3. the agent learns from the transition (Eqs. 5-6), with the bootstrap at the contact
//!    state after a failure;
//! 4. after a failure the environment recovers: back up 5 cm, rotate at random.

use std::sync::Arc;

use super::sampled::Sampled;
use crate::agent::Agent;
use crate::config::{Config, ProtocolConfig};
use crate::error::InputError;
use crate::seeds::{SimRng, rng_for, stream};
use crate::sim::Arena;
use crate::task::{Env, Episode, Transition};

/// One control step of `agent` in `env`, learning or not, in the order above.
pub fn control_step(env: &mut Env, agent: &mut dyn Agent, learn: bool, rng: &mut SimRng) -> Transition {
    let action = agent.act(env.observation(), rng);
    let t = env.step(action, rng);
    if learn {
        agent.learn(&t, rng);
    }
    if t.failure {
        env.recover(rng);
    }
    t
}

/// One finished learning episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct EpisodeRecord {
    /// Control steps of the episode.
    pub steps: u32,
    /// Failures counted in it.
    pub failures: u32,
    /// Whether it reached the goal.
    pub reached: bool,
}

impl EpisodeRecord {
    /// Reached the goal with no failure.
    pub fn success(&self) -> bool {
        self.reached && self.failures == 0
    }
}

/// What learning needs to go on: the episodes so far, the streak and failure counts, the
/// generator's position and the learning steps (the agent's worths are the agent's).
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The episodes learned so far.
    pub records: Vec<EpisodeRecord>,
    /// Successive successful episodes up to now.
    pub streak: u32,
    /// Failure Rate 1 so far.
    pub total_failures: u32,
    /// Failures of the first `protocol.early_episodes` episodes.
    pub early_failures: u32,
    /// The policy stream's position at the start of the episode resumed.
    pub rng_word_pos: u128,
    /// Learning updates made (the t of the learning rate).
    pub learning_steps: u64,
    /// Taken at an episode boundary (resuming is then exact).
    pub at_boundary: bool,
}

impl Checkpoint {
    /// Before the first episode: where every learning run starts.
    pub const START: Checkpoint = Checkpoint {
        records: Vec::new(),
        streak: 0,
        total_failures: 0,
        early_failures: 0,
        rng_word_pos: 0,
        learning_steps: 0,
        at_boundary: true,
    };
}

/// The bookkeeping of the learning phase and its stopping rule (Section 5), the one
/// statement of them: the episodes so far, the failures (all, and those of the first
/// `early_episodes` episodes), and the streak of successive successful episodes; learning
/// is over after `success_streak` successes in a row (LDI = the episodes run) or
/// `max_episodes` episodes. [`Learning`] keeps one, and so does Python's protocol for a
/// learner that trains on its own loop (`sfsl.protocol.run_sb3`).
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    records: Vec<EpisodeRecord>,
    streak: u32,
    total_failures: u32,
    early_failures: u32,
    max_episodes: u32,
    success_streak: u32,
    early_episodes: u32,
}

impl Tally {
    /// Before the first episode, under the protocol `p`.
    pub fn new(p: &ProtocolConfig) -> Tally {
        Tally::resumed(p, &Checkpoint::START)
    }

    /// Going on from `c`'s counts.
    pub fn resumed(p: &ProtocolConfig, c: &Checkpoint) -> Tally {
        Tally {
            records: c.records.clone(),
            streak: c.streak,
            total_failures: c.total_failures,
            early_failures: c.early_failures,
            max_episodes: p.max_episodes,
            success_streak: p.success_streak,
            early_episodes: p.early_episodes,
        }
    }

    /// Counts a failure of the episode running (the one after the records).
    pub fn failure(&mut self) {
        self.total_failures += 1;
        if (self.records.len() as u32) < self.early_episodes {
            self.early_failures += 1;
        }
    }

    /// Closes an episode; whether learning is over.
    pub fn end_episode(&mut self, rec: EpisodeRecord) -> bool {
        self.records.push(rec);
        self.streak = if rec.success() { self.streak + 1 } else { 0 };
        self.over()
    }

    /// Whether the stopping rule holds: the streak, or the episode limit.
    pub fn over(&self) -> bool {
        self.streak >= self.success_streak || self.records.len() as u32 >= self.max_episodes
    }

    /// The episodes closed so far.
    pub fn records(&self) -> &[EpisodeRecord] {
        &self.records
    }

    /// Learning Duration Index: the episodes run (meaningful once over).
    pub fn ldi(&self) -> u32 {
        self.records.len() as u32
    }

    /// Successive successful episodes up to now.
    pub fn streak(&self) -> u32 {
        self.streak
    }

    /// Failure Rate 1 so far.
    pub fn total_failures(&self) -> u32 {
        self.total_failures
    }

    /// Failures of the first `early_episodes` episodes so far.
    pub fn early_failures(&self) -> u32 {
        self.early_failures
    }

    /// The most episodes learning runs.
    pub fn max_episodes(&self) -> u32 {
        self.max_episodes
    }

    /// Whether the episode running is one of the first `early_episodes`.
    fn in_early_episodes(&self) -> bool {
        (self.records.len() as u32) < self.early_episodes
    }
}

/// What one step of [`Learning`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// What the environment did.
    pub transition: Transition,
    /// Whether the agent made a learning update (an avoidance step).
    pub learned: bool,
    /// The record of the episode that ended at this step.
    pub ended: Option<EpisodeRecord>,
}

/// The learning phase of Section 5: random episodes until `success_streak` successive
/// failure-free episodes reach the goal, or `max_episodes`. LDI is the number of
/// episodes run.
pub struct Learning {
    env: Env,
    agent: Box<dyn Agent>,
    rng: SimRng,
    run_seed: u64,
    tally: Tally,
    done: bool,
    /// The episode for which no start and goal could be drawn, if learning stopped so.
    stuck: Option<u32>,
    /// Where the generator stood when the current episode began (a checkpoint resumes
    /// from there).
    episode_rng_pos: u128,
}

impl std::fmt::Debug for Learning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Learning")
            .field("run_seed", &self.run_seed)
            .field("episode", &self.episode_number())
            .field("streak", &self.tally.streak)
            .field("total_failures", &self.tally.total_failures)
            .field("done", &self.done)
            .finish_non_exhaustive()
    }
}

impl Learning {
    /// Starts learning with `agent` in `arena`; episode k's start and goal come from the
    /// run seed's `[EPISODE, k]` stream, the rest from its `POLICY` stream.
    pub fn new(arena: Arc<Arena>, cfg: &Config, agent: Box<dyn Agent>, run_seed: u64) -> Learning {
        Learning::resume(arena, cfg, agent, run_seed, &Checkpoint::START)
    }

    fn begin_episode(&mut self) {
        self.episode_rng_pos = self.rng.get_word_pos();
        let episode = Episode::Drawn { run_seed: self.run_seed, k: u64::from(self.tally.ldi()) };
        match self.env.reset(episode, &mut self.rng) {
            Ok(_) => self.agent.reset(),
            Err(_) => {
                self.stuck = Some(self.tally.ldi() + 1);
                self.done = true;
            }
        }
    }

    /// One control step; closes the episode and opens the next when it ends. `None`
    /// once learning is over.
    pub fn step(&mut self) -> Option<StepOutcome> {
        if self.done {
            return None;
        }
        let before = self.agent.learning_steps();
        let t = control_step(&mut self.env, self.agent.as_mut(), true, &mut self.rng);
        let learned = self.agent.learning_steps() != before;
        if t.failure {
            self.tally.failure();
        }
        let mut ended = None;
        if t.done() {
            let e = self.env.episode();
            let rec = EpisodeRecord { steps: e.steps, failures: e.failures, reached: e.reached };
            if self.tally.end_episode(rec) {
                self.done = true;
            } else {
                self.begin_episode();
            }
            ended = Some(rec);
        }
        Some(StepOutcome { transition: t, learned, ended })
    }

    /// What learning needs to go on from the start of the current episode: exact when
    /// taken at an episode boundary (right after an episode ended, before a step of the
    /// next), where the agent holds nothing of the new episode yet.
    ///
    /// Taken inside an episode, the counts are those at its start (the episode is run
    /// again from its start on resuming) while the worths keep what it learned so far.
    pub fn checkpoint(&self) -> Checkpoint {
        let at_boundary = self.done || self.env.episode().steps == 0;
        let (mut total, mut early) = (self.tally.total_failures, self.tally.early_failures);
        if !at_boundary {
            let f = self.env.episode().failures;
            total -= f.min(total);
            if self.tally.in_early_episodes() {
                early -= f.min(early);
            }
        }
        Checkpoint {
            records: self.tally.records.clone(),
            streak: self.tally.streak,
            total_failures: total,
            early_failures: early,
            rng_word_pos: self.episode_rng_pos,
            learning_steps: self.agent.learning_steps(),
            at_boundary,
        }
    }

    /// Learning resumed from `checkpoint` with `agent` (the learner of the saved worths,
    /// its learning-step count restored): the same run seed goes on where it stood, so
    /// from an episode boundary it steps exactly as the run that never stopped.
    pub fn resume(
        arena: Arc<Arena>,
        cfg: &Config,
        agent: Box<dyn Agent>,
        run_seed: u64,
        checkpoint: &Checkpoint,
    ) -> Learning {
        let mut rng = rng_for(run_seed, &[stream::POLICY]);
        rng.set_word_pos(checkpoint.rng_word_pos);
        let mut l = Learning {
            env: Env::new(arena, cfg),
            agent,
            rng,
            run_seed,
            tally: Tally::resumed(&cfg.protocol, checkpoint),
            done: false,
            stuck: None,
            episode_rng_pos: checkpoint.rng_word_pos,
        };
        // The next episode's start and goal (their own stream: the policy's is untouched),
        // so the robot stands at a valid pose even when the file's run is finished.
        l.begin_episode();
        if l.tally.over() {
            l.done = true;
        }
        l
    }

    /// The run's seed.
    pub fn run_seed(&self) -> u64 {
        self.run_seed
    }

    /// Runs to the end of learning.
    pub fn run(&mut self) {
        while self.step().is_some() {}
    }

    /// Learning Duration Index: episodes run (meaningful once done).
    pub fn ldi(&self) -> u32 {
        self.tally.ldi()
    }

    /// The 1-based number of the current (or, when done, the last) episode.
    pub fn episode_number(&self) -> u32 {
        if self.done { self.ldi() } else { self.ldi() + 1 }
    }

    /// The environment learned in.
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// The learning agent.
    pub fn agent(&self) -> &dyn Agent {
        self.agent.as_ref()
    }

    /// The learned agent (to test it, or to keep it).
    pub fn into_agent(self) -> Box<dyn Agent> {
        self.agent
    }

    /// The episodes finished so far.
    pub fn records(&self) -> &[EpisodeRecord] {
        self.tally.records()
    }

    /// Successive failure-free episodes that reached the goal, up to now.
    pub fn streak(&self) -> u32 {
        self.tally.streak
    }

    /// Failure Rate 1 so far.
    pub fn total_failures(&self) -> u32 {
        self.tally.total_failures
    }

    /// Failures of the first `protocol.early_episodes` episodes.
    pub fn early_failures(&self) -> u32 {
        self.tally.early_failures
    }

    /// The protocol's bookkeeping.
    pub fn tally(&self) -> &Tally {
        &self.tally
    }

    /// Whether learning is over (the streak, the episode limit, or stuck).
    pub fn done(&self) -> bool {
        self.done
    }

    /// Learning could not go on: no start and goal could be drawn for this episode (1-based).
    /// Its LDI is then no result.
    pub fn stuck(&self) -> Option<u32> {
        self.stuck
    }

    /// The error of a run that could not go on (see [`Learning::stuck`]).
    pub fn stuck_error(&self) -> Option<InputError> {
        let k = self.stuck?;
        let a = self.env.world().arena();
        Some(InputError::invalid(
            &a.source,
            format!(
                "learning stopped at episode {k} of run seed {}: no start and goal could be drawn in arena {}",
                self.run_seed, a.name
            ),
        ))
    }
}

/// Most points kept of a test route's path (a route of the default 300 steps keeps all).
pub const PATH_POINTS: usize = 4096;

/// The result of one greedy test run on a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteResult {
    /// The test arena's name.
    pub arena: String,
    /// The test arena's position in the list given.
    pub arena_index: usize,
    /// The route's index in its arena (0-based).
    pub route: usize,
    /// Whether the goal was reached.
    pub reached: bool,
    /// Failures on the route (Failure Rate 2's share).
    pub failures: u32,
    /// Control steps driven.
    pub steps: u32,
    /// Traversed distance from the encoders (Section 5), cm.
    pub distance_cm: f64,
    /// The straight line from the start to the goal, cm.
    pub straight_cm: f64,
    /// The length of the centre's path (every move, backing up included), cm.
    pub path_cm: f64,
    /// What the rotations on the spot add to the encoder distance (each wheel turns by
    /// the angle times half the axle; the recovery's turns included), cm.
    pub turn_cm: f64,
    /// The centre's path, one point per step (thinned evenly beyond [`PATH_POINTS`]).
    pub path: Vec<[f64; 2]>,
    /// Why the goal was missed; None when it was reached.
    pub missed: Option<super::missed::Miss>,
}

/// What the greedy test phase measured over its routes (Section 5, Table 1): Failure
/// Rate 2, the routes reached, their mean traversed distance, and why the others were
/// missed. The batch, `sfsl test`, and the workbench's test and compare screens all
/// summarise their routes here.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TestSummary {
    /// Failure Rate 2: the failures of all the routes.
    pub failures: u32,
    /// Routes that reached their goal.
    pub reached: u32,
    /// Routes driven.
    pub routes: u32,
    /// Mean traversed distance of the reached routes (None when none was reached).
    pub mean_distance_cm: Option<f64>,
    /// The missed routes by cause.
    pub missed: super::missed::MissCounts,
}

impl TestSummary {
    /// The summary of `routes`.
    pub fn of(routes: &[RouteResult]) -> TestSummary {
        let mut s = TestSummary { routes: routes.len() as u32, ..TestSummary::default() };
        let mut distance = 0.0;
        for r in routes {
            s.failures += r.failures;
            if r.reached {
                s.reached += 1;
                distance += r.distance_cm;
            }
            if let Some(m) = r.missed {
                s.missed.add(m);
            }
        }
        s.mean_distance_cm = (s.reached > 0).then(|| distance / f64::from(s.reached));
        s
    }
}

/// Drives `agent` (not learning) along route `route` of `arena`, the test arena at
/// position `arena_index`, with the run seed's `[TEST, arena_index, route]` stream.
pub fn run_route(
    arena: &Arc<Arena>,
    cfg: &Config,
    agent: &mut dyn Agent,
    route: usize,
    seed: u64,
    arena_index: usize,
) -> RouteResult {
    let mut rng = rng_for(seed, &[stream::TEST, arena_index as u64, route as u64]);
    let r = &arena.routes[route];
    let mut env = Env::new(arena.clone(), cfg);
    agent.reset();
    // The routes are the arena's own: the route exists.
    let _ = env.reset(Episode::Route { arena: arena.clone(), route }, &mut rng);
    let mut path = Sampled::new(PATH_POINTS);
    path.push(r.start);
    let to_goal = |p: [f64; 2]| (p[0] - r.goal[0]).hypot(p[1] - r.goal[1]);
    let mut tail = super::missed::Tail::new(r.start, to_goal(r.start));
    loop {
        let t = control_step(&mut env, agent, false, &mut rng);
        let pose = env.world().pose();
        path.push(pose.pos());
        tail.push(pose.pos(), to_goal(pose.pos()));
        if t.done() {
            break;
        }
    }
    let e = env.episode();
    RouteResult {
        arena: arena.name.clone(),
        arena_index,
        route,
        reached: e.reached,
        failures: e.failures,
        steps: e.steps,
        distance_cm: env.world().distance_cm(),
        straight_cm: to_goal(r.start),
        path_cm: env.world().odometry().path_cm,
        turn_cm: env.world().odometry().turn_cm(&cfg.robot),
        path: path.values(),
        missed: (!e.reached).then(|| tail.classify()),
    }
}

/// The greedy test phase: `agent`'s test policy on every route of every test arena.
pub fn run_tests(tests: &[Arc<Arena>], cfg: &Config, agent: &dyn Agent, seed: u64) -> Vec<RouteResult> {
    let mut out = Vec::new();
    for (ai, arena) in tests.iter().enumerate() {
        for r in 0..arena.routes.len() {
            out.push(run_route(arena, cfg, agent.greedy().as_mut(), r, seed, ai));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::{Bootstrap, FuzzySarsa, Greedy};
    use crate::learn::fsl::Worths;
    use std::path::Path;

    fn arena() -> Arc<Arena> {
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [12.0, 12.0]\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n[[route]]\nstart_cm = [10.0, 20.0]\ngoal_cm = [110.0, 20.0]\n";
        Arc::new(Arena::parse(Path::new("t.toml"), text, 3.5).unwrap())
    }

    fn fsl(cfg: &Config) -> Box<dyn Agent> {
        Box::new(FuzzySarsa::new(Worths::default(), Bootstrap::Sarsa, cfg))
    }

    /// A finished run resumed (a controller file of a run that reached its streak) stands
    /// at the next episode's drawn start, clear of every solid, not at the arena's middle
    /// inside the central box.
    #[test]
    fn a_finished_run_resumed_stands_at_a_valid_start() {
        let cfg = Config::default();
        let mut l = Learning::new(arena(), &cfg, fsl(&cfg), 5);
        l.run();
        assert!(l.done());
        let r = Learning::resume(arena(), &cfg, fsl(&cfg), 5, &l.checkpoint());
        assert!(r.done());
        let pose = r.env().world().pose();
        let clear = r.env().world().arena().geometry.clearance([pose.x, pose.y]);
        assert!(clear >= cfg.robot.radius_cm, "the robot at ({}, {}) is {clear} cm from a solid", pose.x, pose.y);
        // The pose is the draw of the episode after the last one.
        let mut env = Env::new(arena(), &cfg);
        let mut rng = rng_for(5, &[stream::POLICY]);
        env.reset(Episode::Drawn { run_seed: 5, k: u64::from(l.ldi()) }, &mut rng).unwrap();
        assert_eq!(env.world().pose(), pose);
    }

    #[test]
    fn learning_is_reproducible_and_ends() {
        let cfg = Config::default();
        let run = || {
            let mut l = Learning::new(arena(), &cfg, fsl(&cfg), 5);
            l.run();
            (l.ldi(), l.total_failures(), l.agent().worths().unwrap().clone())
        };
        let (a, b) = (run(), run());
        assert_eq!(a, b);
        assert!(a.2.is_finite());
        // The run ended by the rule: ten successes in a row, the one before not one.
        let mut l = Learning::new(arena(), &cfg, fsl(&cfg), 5);
        l.run();
        let r = l.records();
        assert_eq!(r.len() as u32, a.0);
        assert!(r.len() < 500, "FSL learns this small arena: {}", r.len());
        assert!(r[r.len() - 10..].iter().all(EpisodeRecord::success));
        assert!(r.len() == 10 || !r[r.len() - 11].success());
        assert_eq!(l.total_failures(), r.iter().map(|e| e.failures).sum::<u32>());
    }

    /// What a scripted episode does.
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Plan {
        /// Turn to the goal (at most 45° a step) and drive there: a success.
        Reach,
        /// Drive straight away from the goal into a wall (a failure), then to the goal.
        FailThenReach,
        /// Circle on the spot: never a failure, never the goal, out of steps.
        Circle,
    }

    /// An agent whose every episode follows its plan, whatever it observes.
    struct Script {
        plans: Vec<Plan>,
        episode: usize,
        failed: bool,
    }

    impl Agent for Script {
        fn act(&mut self, obs: &crate::task::Observation, _rng: &mut SimRng) -> f64 {
            let plan = self.plans.get(self.episode.wrapping_sub(1)).copied().unwrap_or(Plan::Reach);
            match plan {
                Plan::Circle => 45.0,
                Plan::FailThenReach if !self.failed => {
                    // Turn the back to the goal, then straight on to the wall.
                    let away = obs.theta_deg - 180.0 * obs.theta_deg.signum();
                    if obs.theta_deg.abs() < 170.0 { away.clamp(-45.0, 45.0) } else { 0.0 }
                }
                _ => obs.theta_deg.clamp(-45.0, 45.0),
            }
        }

        fn learn(&mut self, t: &Transition, _rng: &mut SimRng) {
            self.failed |= t.failure;
        }

        fn reset(&mut self) {
            self.episode += 1;
            self.failed = false;
        }

        fn greedy(&self) -> Box<dyn Agent> {
            Box::new(Script { plans: self.plans.clone(), episode: 0, failed: false })
        }
    }

    /// A free arena whose starts and goals keep 12 cm from the walls: the straight line
    /// between them never comes near a wall, so a `Reach` episode has no failure.
    fn open_world() -> (Arc<Arena>, Config) {
        let mut cfg = Config::default();
        cfg.protocol.clearance_cm = 12.0;
        cfg.protocol.max_steps = 1000;
        let arena = Arena::parse(Path::new("open.toml"), "size_cm = [120.0, 80.0]\n", 3.5).unwrap();
        (Arc::new(arena), cfg)
    }

    fn scripted(plans: Vec<Plan>, cfg: &Config, arena: Arc<Arena>) -> Learning {
        let mut l = Learning::new(arena, cfg, Box::new(Script { plans, episode: 0, failed: false }), 3);
        l.run();
        l
    }

    #[test]
    fn the_ldi_rule_counts_ten_successes_in_a_row() {
        let (arena, cfg) = open_world();
        // Nine successes, one episode that reaches the goal after a failure, ten successes:
        // the failure resets the streak, and learning ends at the tenth success after it.
        let mut plans = vec![Plan::Reach; 9];
        plans.push(Plan::FailThenReach);
        plans.extend(vec![Plan::Reach; 15]);
        let l = scripted(plans, &cfg, arena.clone());
        let r = l.records();
        assert_eq!(l.ldi(), 20, "{r:?} {:?}", l.stuck_error());
        assert!(r[..9].iter().all(EpisodeRecord::success), "{r:?}");
        assert!(r[9].reached && r[9].failures >= 1 && !r[9].success(), "{:?}", r[9]);
        assert!(r[10..].iter().all(EpisodeRecord::success), "{r:?}");
        assert_eq!((l.streak(), l.total_failures(), l.early_failures()), (10, r[9].failures, r[9].failures));
        // Ten successes from the start: LDI 10, the least there is.
        assert_eq!(scripted(vec![Plan::Reach; 12], &cfg, arena.clone()).ldi(), 10);
        // Failures in episodes 1 and 11: only the first counts among the first ten's.
        let mut plans = vec![Plan::FailThenReach];
        plans.extend(vec![Plan::Reach; 9]);
        plans.push(Plan::FailThenReach);
        plans.extend(vec![Plan::Reach; 12]);
        let l = scripted(plans, &cfg, arena);
        let r = l.records();
        assert_eq!(l.ldi(), 21, "{r:?}");
        assert!(r[0].failures >= 1 && r[10].failures >= 1);
        assert_eq!(l.early_failures(), r[0].failures);
        assert_eq!(l.total_failures(), r[0].failures + r[10].failures);
    }

    #[test]
    fn learning_stops_at_the_episode_limit() {
        let (arena, mut cfg) = open_world();
        // Episodes that never succeed run to the limit: 500 by default.
        cfg.protocol.max_steps = 20;
        let l = scripted(vec![Plan::Circle; 600], &cfg, arena.clone());
        assert_eq!(l.ldi(), 500);
        assert!(l.records().iter().all(|e| !e.reached && e.steps == 20 && e.failures == 0));
        assert!(l.done() && l.streak() == 0);
        // The configuration's limit, not a constant.
        cfg.protocol.max_episodes = 37;
        assert_eq!(scripted(vec![Plan::Circle; 600], &cfg, arena).ldi(), 37);
    }

    #[test]
    fn the_tally_is_the_rule_by_itself() {
        let p = ProtocolConfig { success_streak: 3, max_episodes: 8, early_episodes: 2, ..ProtocolConfig::default() };
        let mut t = Tally::new(&p);
        let ok = EpisodeRecord { steps: 50, failures: 0, reached: true };
        let missed = EpisodeRecord { steps: 300, failures: 0, reached: false };
        let hit = EpisodeRecord { steps: 80, failures: 2, reached: true };
        assert!(!t.end_episode(ok) && !t.end_episode(ok) && t.streak() == 2);
        t.failure();
        t.failure();
        assert!(!t.end_episode(hit), "a reach with failures is no success");
        assert_eq!((t.streak(), t.total_failures(), t.early_failures()), (0, 2, 0));
        t.failure();
        assert!(!t.end_episode(missed) && t.streak() == 0);
        assert_eq!((t.total_failures(), t.early_failures()), (3, 0), "episode 4 is past the first 2");
        assert!(!t.end_episode(ok) && !t.end_episode(ok));
        assert!(t.end_episode(ok), "three in a row");
        assert_eq!(t.ldi(), 7);
        let mut t = Tally::new(&p);
        t.failure();
        assert_eq!(t.early_failures(), 1);
        for k in 1..=8 {
            assert_eq!(t.end_episode(missed), k == 8, "episode {k}");
        }
        assert!(t.over() && t.ldi() == 8);
    }

    #[test]
    fn failures_are_learned_from_and_recovered() {
        let cfg = Config::default();
        let mut l = Learning::new(arena(), &cfg, fsl(&cfg), 9);
        let mut saw_failure = false;
        for _ in 0..20_000 {
            let Some(o) = l.step() else { break };
            assert!(l.env().world().gap() >= -1e-3);
            if o.transition.failure {
                saw_failure = true;
                assert_eq!(o.transition.reward, -1.0);
            }
        }
        assert!(saw_failure);
        assert!(l.agent().learning_steps() > 0);
        // Some worth moved below zero (avoidance returns are negative).
        assert!(l.agent().worths().unwrap().0.iter().flatten().any(|&w| w < 0.0));
    }

    #[test]
    fn route_runs_are_greedy_and_measure_distance() {
        let cfg = Config::default();
        let mut g = Greedy::new(Worths::default(), crate::agent::Controller::new(&cfg));
        // Route 1 goes round the box: whatever the policy, the path is recorded step by step.
        let r = run_route(&arena(), &cfg, &mut g, 0, 1, 0);
        assert!(r.steps > 0);
        assert_eq!(r.path.len() as u32, r.steps + 1);
        // Route 2 is free: goal seeking alone drives straight in 1 cm steps until the
        // centre is less than 5 cm from the goal (96 steps: at 95 it is exactly 5 cm
        // away); 96 cm is 7453 whole pulses a wheel (77.64 a cm), times 0.013 cm.
        let r = run_route(&arena(), &cfg, &mut g, 1, 1, 0);
        assert!(r.reached && r.failures == 0, "{r:?}");
        assert_eq!(r.steps, 96);
        assert!((r.distance_cm - 7453.0 * 0.013).abs() < 1e-9, "{}", r.distance_cm);
        // Straight on: the path is the steps, no turn adds to the distance.
        assert_eq!((r.straight_cm, r.path_cm, r.turn_cm), (100.0, 96.0, 0.0));
        // The test phase runs every route of every arena, in order.
        let all = run_tests(&[arena(), arena()], &cfg, &g, 1);
        let order: Vec<(usize, usize)> = all.iter().map(|r| (r.arena_index, r.route)).collect();
        assert_eq!(order, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
    }
}
