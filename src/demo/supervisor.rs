//! The scripted supervisor (`docs/model.md`, "Demonstrations"): a sensible driver that stands
//! in for the paper's joystick where no person is at hand, and `sfsl demo`.
//!
//! Like a person it is inconsistent in front of an obstacle: for each encounter it picks
//! left or right at random and keeps that side until five steps pass with nothing
//! detected (Fig. 1's inconsistency), and it adds noise to every command. The
//! *consistent* supervisor (`supervisor.teacher = "consistent"`) turns to the open side
//! instead: away from the side that reads more, or toward the goal's side when both read
//! alike (within 50 of each other), so the same reading always gets the same side.

use rand::Rng;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;

use super::file::{DemoRow, MAX_DEMO_ROWS};
use crate::config::Config;
use crate::control::clamp_rotation;
use crate::control::fuzzy::{Antecedents, LEFT, RIGHT};
use crate::error::{Error, InputError};
use crate::seeds::{rng_for, stream};
use crate::sim::Arena;
use crate::sim::ir::Groups;
use crate::task::{Env, Episode};

/// The supervisor's memory between steps.
#[derive(Debug, Clone, Default)]
pub struct Supervisor {
    /// The side chosen for the current encounter: -1 left, +1 right (controller sign).
    side: Option<f64>,
    quiet_steps: u32,
}

impl Supervisor {
    /// The command (degrees, controller convention) for the current percept.
    pub fn command<R: Rng + ?Sized>(&mut self, cfg: &Config, g: &Groups, theta_deg: f64, rng: &mut R) -> f64 {
        let s = &cfg.supervisor;
        let th = cfg.sensors.detect_threshold;
        let noise = |sd: f64, rng: &mut R| {
            if sd > 0.0 { Normal::new(0.0, sd).map_or(0.0, |n| n.sample(rng)) } else { 0.0 }
        };
        let detected = g.detects(th);
        if detected {
            self.quiet_steps = 0;
        } else if self.side.is_some() {
            self.quiet_steps += 1;
            if self.quiet_steps >= s.encounter_release_steps {
                self.side = None;
            }
        }
        let cmd = if g.front >= th {
            let side = *self.side.get_or_insert_with(|| {
                if s.teacher != crate::config::Teacher::Consistent {
                    if rng.random::<bool>() { 1.0 } else { -1.0 }
                } else if (g.right - g.left).abs() > 50.0 {
                    // The right reads more: turn left (controller sign negative).
                    if g.right > g.left { -1.0 } else { 1.0 }
                } else if theta_deg >= 0.0 {
                    1.0
                } else {
                    -1.0
                }
            });
            side * s.avoid_turn_deg + noise(s.avoid_noise_deg, rng)
        } else if detected {
            let x = Antecedents::new(cfg).inputs(g, theta_deg);
            // Obstacle on the right (positive theta side) or on the left.
            let (free_sign, x_side) = if g.right >= g.left { (-1.0, x.0[RIGHT]) } else { (1.0, x.0[LEFT]) };
            if theta_deg * free_sign > 0.0 {
                theta_deg.clamp(-s.seek_max_turn_deg, s.seek_max_turn_deg) + noise(s.avoid_noise_deg, rng)
            } else {
                free_sign * s.side_gain_deg * x_side + noise(s.avoid_noise_deg, rng)
            }
        } else {
            theta_deg.clamp(-s.seek_max_turn_deg, s.seek_max_turn_deg) + noise(s.seek_noise_deg, rng)
        };
        clamp_rotation(cmd)
    }
}

/// What `sfsl demo` did.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoSummary {
    /// Rows written.
    pub rows: usize,
    /// Avoid rows among them (the pairs).
    pub avoid_rows: usize,
    /// Goals reached.
    pub goals: usize,
    /// Failures of the supervisor.
    pub failures: usize,
}

/// Drives the scripted supervisor in `arena` until `samples` avoid rows are recorded,
/// writing every row (seek rows too) through `sink`. It stops with an error when the
/// pairs cannot be collected within [`MAX_DEMO_ROWS`] rows, the most a demonstration file
/// may hold: it never makes a file that `--demos` would refuse.
///
/// The supervisor drives the task's [`Env`] in legs: at a goal (the transition's
/// `reached`) it gets a new goal from where it stands, at the step limit (`truncated`) a
/// new start and goal; after a failure the env's own recovery (auto-recovery). It reads
/// its sensors afresh before each command (the reading the failure test judged is the
/// env's own), as a person at a joystick would look again.
pub fn drive(
    arena: Arc<Arena>,
    cfg: &Config,
    samples: usize,
    seed: u64,
    mut sink: impl FnMut(&DemoRow) -> Result<(), Error>,
) -> Result<DemoSummary, Error> {
    let mut rng = rng_for(seed, &[stream::SUPERVISOR, stream::DRIVE]);
    let no_room = |_| {
        InputError::invalid(
            &arena.source,
            format!(
                "the scripted supervisor (seed {seed}) stopped: no start and goal {} cm apart could be drawn",
                cfg.protocol.min_start_goal_cm
            ),
        )
    };
    let mut env = Env::new(arena.clone(), cfg).auto_recovering();
    env.check_room()?;
    env.reset(Episode::Sampled { face_goal: false }, &mut rng).map_err(no_room)?;
    let mut sup = Supervisor::default();
    let mut sum = DemoSummary { rows: 0, avoid_rows: 0, goals: 0, failures: 0 };
    while sum.avoid_rows < samples {
        if sum.rows >= MAX_DEMO_ROWS {
            return Err(InputError::invalid(
                &arena.source,
                format!(
                    "the supervisor collected only {} of the {samples} pairs (avoid rows) in {MAX_DEMO_ROWS} rows, \
                     the most a demonstration file may hold: too few obstacles come within sensing range",
                    sum.avoid_rows
                ),
            )
            .into());
        }
        let obs = *env.observation();
        let cmd = sup.command(cfg, &obs.groups, obs.theta_deg, &mut rng);
        sink(&DemoRow::new(sum.rows, env.world().pose(), &obs, cmd))?;
        sum.rows += 1;
        if obs.behaviour == crate::control::behaviour::Behaviour::Avoid {
            sum.avoid_rows += 1;
        }
        // With auto-recovery a failed step has backed up and turned already.
        let t = env.step(cmd, &mut rng);
        if t.failure {
            sum.failures += 1;
            sup = Supervisor::default();
        }
        if t.reached {
            sum.goals += 1;
            env.next_leg(&mut rng).map_err(no_room)?;
        } else if t.truncated {
            env.reset(Episode::Sampled { face_goal: false }, &mut rng).map_err(no_room)?;
            continue;
        }
        if !t.failure {
            env.observe(&mut rng);
        }
    }
    Ok(sum)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn quiet_cfg() -> Config {
        let mut c = Config::default();
        c.supervisor.seek_noise_deg = 0.0;
        c.supervisor.avoid_noise_deg = 0.0;
        c
    }

    #[test]
    fn free_space_turns_toward_goal_at_most_twenty() {
        let c = quiet_cfg();
        let mut s = Supervisor::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        assert_eq!(s.command(&c, &Groups::default(), 60.0, &mut rng), 20.0);
        assert_eq!(s.command(&c, &Groups::default(), -7.0, &mut rng), -7.0);
    }

    #[test]
    fn beside_an_obstacle_the_turn_to_a_free_side_goal_is_clamped_too() {
        // The paper's "turn toward the goal on the free side" does not say how far; the
        // supervisor turns at most seek_max_turn_deg (20) there as in free space, so a
        // goal behind the robot gives 20 deg, not 150.
        let c = quiet_cfg();
        let mut s = Supervisor::default();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        // An obstacle on the left; the goal 150 deg to the right (the free side).
        let left = Groups { left: 400.0, front: 0.0, right: 0.0 };
        assert_eq!(s.command(&c, &left, 150.0, &mut rng), 20.0);
        assert_eq!(s.command(&c, &left, 12.0, &mut rng), 12.0);
        // Mirrored: obstacle on the right, goal far to the left.
        let right = Groups { left: 0.0, front: 0.0, right: 400.0 };
        assert_eq!(s.command(&c, &right, -150.0, &mut rng), -20.0);
        // Goal on the obstacle's side: follow the obstacle away from it instead.
        assert!(s.command(&c, &left, -30.0, &mut rng) > 0.0);
    }

    #[test]
    fn front_obstacle_keeps_one_side_per_encounter() {
        let c = quiet_cfg();
        let front = Groups { left: 0.0, front: 500.0, right: 0.0 };
        let mut sides = [0; 2];
        for seed in 0..40 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut s = Supervisor::default();
            let first = s.command(&c, &front, 0.0, &mut rng);
            assert_eq!(first.abs(), 45.0);
            for _ in 0..3 {
                assert_eq!(s.command(&c, &front, 0.0, &mut rng), first);
            }
            sides[usize::from(first > 0.0)] += 1;
            // Five quiet steps end the encounter.
            for _ in 0..5 {
                s.command(&c, &Groups::default(), 0.0, &mut rng);
            }
            assert!(s.side.is_none());
        }
        assert!(sides[0] > 5 && sides[1] > 5, "{sides:?}");
    }

    #[test]
    fn side_obstacle_steers_away_unless_goal_is_free_side() {
        let c = quiet_cfg();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let right = Groups { left: 0.0, front: 0.0, right: 312.5 };
        let mut s = Supervisor::default();
        // x_right = 0.5: steer left by 40.
        assert_eq!(s.command(&c, &right, 30.0, &mut rng), -40.0);
        // Goal on the left (free) side: turn toward it.
        assert_eq!(s.command(&c, &right, -10.0, &mut rng), -10.0);
    }
}
