//! Why a greedy test run missed its goal (`docs/experiment.md`, "Why routes are missed").
//!
//! A route that is not reached ends at the step limit. What the robot did in its last
//! [`TAIL_STEPS`] steps tells why:
//! - **out of steps while progressing**: in its last [`RECENT_STEPS`] steps it came at
//!   least [`PROGRESS_CM`] closer to the goal than ever before: the route was longer than
//!   the steps allowed (a loop never beats its own best by that much);
//! - **looping**: it moved over more than one spot ([`SPOT_CM`] from its middle) and got
//!   no closer: following walls back and forth; or it went round a point at least
//!   [`CIRCLE_CM`] away (three quarters of a turn or more): circling an obstacle;
//! - **oscillating**: anything else that got no closer: it stayed in one spot, switching
//!   between goal seeking and avoidance (or failing and recovering) in tight cycles of a
//!   few centimetres, typically in a corner that faces the goal.
//!
//! The classifier reads a stream of steps and keeps only the tail, so it costs no memory
//! that grows with the step limit.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Steps at the end of a missed route that decide its class.
pub const TAIL_STEPS: usize = 100;
/// The last steps in which a new best distance to the goal counts as progress.
pub const RECENT_STEPS: usize = 50;
/// Getting this much closer to the goal than ever before is progress (cm).
pub const PROGRESS_CM: f64 = 10.0;
/// A tail that stays within this distance of its mean position is in one spot (cm).
pub const SPOT_CM: f64 = 15.0;
/// Going round a point at least this far away is circling (cm): the robot's radius,
/// an obstacle's and a gap.
pub const CIRCLE_CM: f64 = 8.0;

/// Why a route was missed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Miss {
    /// Trapped in a wall-following loop or circling an obstacle.
    Loop,
    /// Stuck in one spot, between goal seeking and avoidance.
    Oscillation,
    /// Out of steps while still making progress.
    OutOfSteps,
}

impl Miss {
    /// Every cause, in the order reports list them.
    pub const ALL: [Miss; 3] = [Miss::Loop, Miss::Oscillation, Miss::OutOfSteps];

    /// The words a report uses.
    pub fn label(self) -> &'static str {
        match self {
            Miss::Loop => "wall-following loop",
            Miss::Oscillation => "oscillating seek/avoid",
            Miss::OutOfSteps => "out of steps, progressing",
        }
    }
}

/// Missed routes counted by cause.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct MissCounts {
    #[serde(rename = "loop")]
    /// Routes missed in a wall-following loop.
    pub looping: u32,
    /// Routes missed oscillating between seeking and avoiding.
    pub oscillation: u32,
    /// Routes that ran out of steps while still progressing.
    pub out_of_steps: u32,
}

impl MissCounts {
    /// Counts one more route missed for `m`.
    pub fn add(&mut self, m: Miss) {
        *self.get_mut(m) += 1;
    }

    /// The routes missed for `m`.
    pub fn get(&self, m: Miss) -> u32 {
        match m {
            Miss::Loop => self.looping,
            Miss::Oscillation => self.oscillation,
            Miss::OutOfSteps => self.out_of_steps,
        }
    }

    fn get_mut(&mut self, m: Miss) -> &mut u32 {
        match m {
            Miss::Loop => &mut self.looping,
            Miss::Oscillation => &mut self.oscillation,
            Miss::OutOfSteps => &mut self.out_of_steps,
        }
    }

    /// Every route missed.
    pub fn total(&self) -> u32 {
        self.looping + self.oscillation + self.out_of_steps
    }

    /// The counts of both.
    pub fn merged(mut self, other: &MissCounts) -> MissCounts {
        for m in Miss::ALL {
            *self.get_mut(m) += other.get(m);
        }
        self
    }
}

/// The tail of a route as it is driven.
#[derive(Debug, Clone)]
pub struct Tail {
    /// Position and distance to the goal of the last steps (the start first).
    steps: VecDeque<([f64; 2], f64)>,
    /// The least distance to the goal of the steps no longer in the tail.
    dropped_min: f64,
}

impl Tail {
    /// A tail that starts at `start`, `goal_cm` from the goal.
    pub fn new(start: [f64; 2], goal_cm: f64) -> Tail {
        let mut steps = VecDeque::with_capacity(TAIL_STEPS + 1);
        steps.push_back((start, goal_cm));
        Tail { steps, dropped_min: f64::INFINITY }
    }

    /// One step ended at `pos`, `goal_cm` from the goal.
    pub fn push(&mut self, pos: [f64; 2], goal_cm: f64) {
        if self.steps.len() > TAIL_STEPS
            && let Some(s) = self.steps.pop_front()
        {
            self.dropped_min = self.dropped_min.min(s.1);
        }
        self.steps.push_back((pos, goal_cm));
    }

    /// The class of a route that ended here without reaching its goal.
    pub fn classify(&self) -> Miss {
        let recent = self.steps.len().saturating_sub(RECENT_STEPS).max(1);
        let min = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::INFINITY, f64::min);
        let before = self.dropped_min.min(min(&mut self.steps.iter().take(recent).map(|s| s.1)));
        let lately = min(&mut self.steps.iter().skip(recent).map(|s| s.1));
        if before - lately >= PROGRESS_CM {
            return Miss::OutOfSteps;
        }
        let n = self.steps.len() as f64;
        let mean = self.steps.iter().fold([0.0, 0.0], |m, s| [m[0] + s.0[0] / n, m[1] + s.0[1] / n]);
        let spread = self.steps.iter().map(|s| (s.0[0] - mean[0]).hypot(s.0[1] - mean[1])).fold(0.0, f64::max);
        // How often the path goes round its own mean point (a robot spinning or
        // shuffling in a corner does not; one circling a cylinder does).
        let mut winding = 0.0;
        let mut prev: Option<f64> = None;
        for s in &self.steps {
            let v = [s.0[0] - mean[0], s.0[1] - mean[1]];
            if v[0].hypot(v[1]) < 1.0 {
                continue;
            }
            let a = v[1].atan2(v[0]);
            if let Some(p) = prev {
                winding += crate::sim::wrap_pi(a - p);
            }
            prev = Some(a);
        }
        let circling = winding.abs() >= 0.75 * std::f64::consts::TAU && spread >= CIRCLE_CM;
        if spread >= SPOT_CM || circling { Miss::Loop } else { Miss::Oscillation }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(points: impl Iterator<Item = [f64; 2]>, goal: [f64; 2]) -> Tail {
        let d = |p: [f64; 2]| (p[0] - goal[0]).hypot(p[1] - goal[1]);
        let mut it = points;
        let p0 = it.next().unwrap();
        let mut t = Tail::new(p0, d(p0));
        for p in it {
            t.push(p, d(p));
        }
        t
    }

    /// `n` steps round a circle of radius `r` about `c`, `step` radians apart.
    fn circle(c: [f64; 2], r: f64, step: f64, n: usize) -> impl Iterator<Item = [f64; 2]> {
        (0..n).map(move |k| {
            let a = k as f64 * step;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
    }

    #[test]
    fn a_circle_around_an_obstacle_is_a_loop() {
        // 300 steps round a 15 cm circle, the goal beyond it.
        assert_eq!(drive(circle([50.0, 40.0], 15.0, 0.07, 300), [100.0, 40.0]).classify(), Miss::Loop);
    }

    #[test]
    fn circling_a_small_cylinder_is_a_loop_though_it_stays_in_one_spot() {
        // Radius 10 cm: within SPOT_CM of its centre, but it turns full circles.
        assert_eq!(drive(circle([50.0, 40.0], 10.0, 0.1, 300), [100.0, 40.0]).classify(), Miss::Loop);
    }

    #[test]
    fn tight_cycles_in_a_corner_are_an_oscillation() {
        // Three-centimetre circles, many turns: stuck, not circling an obstacle.
        assert_eq!(drive(circle([25.0, 9.0], 3.0, 0.4, 300), [110.0, 40.0]).classify(), Miss::Oscillation);
    }

    #[test]
    fn dithering_in_place_is_an_oscillation() {
        let dither = (0..300).map(|k| [30.0 + if k % 2 == 0 { 0.0 } else { 1.5 }, 20.0 + (k % 5) as f64 * 0.5]);
        assert_eq!(drive(dither, [100.0, 40.0]).classify(), Miss::Oscillation);
    }

    #[test]
    fn still_getting_closer_is_out_of_steps() {
        // A slow zigzag that gains 0.3 cm a step: 30 cm over the tail.
        let zigzag = (0..300).map(|k| [10.0 + 0.3 * k as f64, 40.0 + if k % 2 == 0 { 2.0 } else { -2.0 }]);
        assert_eq!(drive(zigzag, [200.0, 40.0]).classify(), Miss::OutOfSteps);
        // Only the tail counts: progress early, then a loop, is a loop.
        let early = (0..100).map(|k| [10.0 + k as f64 * 0.4, 40.0]);
        let round = circle([50.0, 40.0], 15.0, 0.07, 200);
        assert_eq!(drive(early.chain(round), [100.0, 40.0]).classify(), Miss::Loop);
    }

    #[test]
    fn counts_add_and_merge() {
        let mut c = MissCounts::default();
        for m in [Miss::Loop, Miss::Loop, Miss::OutOfSteps] {
            c.add(m);
        }
        assert_eq!((c.get(Miss::Loop), c.get(Miss::Oscillation), c.total()), (2, 0, 3));
        assert_eq!(c.merged(&c).total(), 6);
    }
}
