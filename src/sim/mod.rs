//! The simulated world: an arena (TOML, validation), its collision geometry (parry2d),
//! the e-puck (kinematics, encoders) and its IR sensors.
//!
//! [`World`] is the one place the robot moves. Each control step rotates in place by
//! the command, then moves one step forward, stopping at contact.

pub mod arena;
pub mod geometry;
pub mod ir;
pub mod robot;

use rand::Rng;
use std::sync::Arc;

pub use arena::{Arena, Route};
pub use geometry::{Geometry, Solid, Sweep};
pub use ir::Groups;
pub use robot::{Encoders, Pose, goal_angle_deg, wrap_pi};

use crate::config::Config;

/// What the robot senses at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Percept {
    /// The eight raw IR values ps0..ps7.
    pub raw: [f64; 8],
    /// The distance each ray saw (cm), if within range.
    pub ray_cm: [Option<f64>; 8],
    /// The groups of Eq. 7.
    pub groups: Groups,
}

/// The robot in an arena.
#[derive(Debug, Clone)]
pub struct World {
    pub arena: Arc<Arena>,
    pub cfg: Arc<Config>,
    pub pose: Pose,
    pub encoders: Encoders,
    pub percept: Percept,
}

/// The outcome of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Whether the robot stopped against a solid.
    pub contact: bool,
    /// Distance travelled by the centre (cm).
    pub travelled: f64,
}

impl World {
    pub fn new(arena: Arc<Arena>, cfg: Arc<Config>, pose: Pose) -> World {
        World { arena, cfg, pose, encoders: Encoders::default(), percept: Percept::default() }
    }

    /// Places the robot (resets nothing else).
    pub fn place(&mut self, pose: Pose) {
        self.pose = pose;
    }

    /// Reads the eight IR sensors and groups them (Eq. 7).
    pub fn sense<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Groups {
        let r = self.cfg.robot.radius_cm;
        let c = self.pose.pos();
        let (sh, ch) = self.pose.heading.sin_cos();
        let mut rays = [([0.0; 2], [0.0; 2]); 8];
        for (k, (ca, sa)) in ir::SENSOR_DIRS.iter().enumerate() {
            // The sensor's direction: the heading rotated by the sensor angle.
            let d = [ch * ca - sh * sa, sh * ca + ch * sa];
            rays[k] = ([c[0] + r * d[0], c[1] + r * d[1]], d);
        }
        let mut dist = [None; 8];
        self.arena.geometry.rays(c, &rays, ir::IR_RANGE_CM, &mut dist);
        let noise = self.cfg.sensors.noise;
        let mut raw = [0.0; 8];
        for k in 0..8 {
            raw[k] = ir::reading(dist[k], noise, rng);
        }
        let groups = Groups::from_readings(&raw);
        self.percept = Percept { raw, ray_cm: dist, groups };
        groups
    }

    /// Rotates in place by `command_deg` in the controller convention (positive turns
    /// clockwise), then moves forward `len` cm, stopping at contact.
    pub fn act(&mut self, command_deg: f64, len: f64) -> Motion {
        self.rotate(-command_deg.to_radians());
        self.translate(len)
    }

    /// Rotates in place by `angle` world radians (counter-clockwise positive).
    pub fn rotate(&mut self, angle: f64) {
        self.pose.heading = wrap_pi(self.pose.heading + angle);
        self.encoders.add_rotation(&self.cfg.robot, angle);
    }

    /// Moves along the heading by `len` cm (negative: backwards), stopping at contact.
    pub fn translate(&mut self, len: f64) -> Motion {
        let (s, c) = self.pose.heading.sin_cos();
        let dir = if len >= 0.0 { [c, s] } else { [-c, -s] };
        let sweep = self.arena.geometry.sweep(self.pose.pos(), dir, len.abs());
        self.pose.x += sweep.travelled * dir[0];
        self.pose.y += sweep.travelled * dir[1];
        let signed = sweep.travelled * len.signum();
        self.encoders.add(&self.cfg.robot, signed, signed);
        Motion { contact: sweep.contact, travelled: sweep.travelled }
    }

    /// The recovery after a failure (Section 5): back straight up (stopping at
    /// contact), then rotate by a uniform random angle in [-45, 45] degrees.
    pub fn recover<R: Rng + ?Sized>(&mut self, rng: &mut R) {
        self.translate(-self.cfg.protocol.backup_cm);
        let m = self.cfg.protocol.recovery_turn_deg;
        let turn: f64 = if m > 0.0 { rng.random_range(-m..=m) } else { 0.0 };
        self.rotate(-turn.to_radians());
    }

    /// Distance from the robot's centre to the nearest solid surface, minus its radius:
    /// negative means an overlap.
    pub fn gap(&self) -> f64 {
        self.arena.geometry.clearance(self.pose.pos()) - self.cfg.robot.radius_cm
    }
}

/// Draws a point where the robot fits with `clearance_cm` to spare.
pub fn random_free_point<R: Rng + ?Sized>(arena: &Arena, cfg: &Config, rng: &mut R) -> Option<[f64; 2]> {
    let need = cfg.robot.radius_cm + cfg.protocol.clearance_cm;
    if arena.width <= 2.0 * need || arena.height <= 2.0 * need {
        return None;
    }
    for _ in 0..10_000 {
        let p = [rng.random_range(need..arena.width - need), rng.random_range(need..arena.height - need)];
        if arena.geometry.clearance_near(p) >= need {
            return Some(p);
        }
    }
    None
}

/// Draws a random start pose and goal for an episode: both in free space with room for
/// the robot, at least `min_start_goal_cm` apart.
pub fn random_start_goal<R: Rng + ?Sized>(arena: &Arena, cfg: &Config, rng: &mut R) -> Option<(Pose, [f64; 2])> {
    for _ in 0..1000 {
        let s = random_free_point(arena, cfg, rng)?;
        let g = random_free_point(arena, cfg, rng)?;
        if (s[0] - g[0]).hypot(s[1] - g[1]) >= cfg.protocol.min_start_goal_cm {
            let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            return Some((Pose { x: s[0], y: s[1], heading }, g));
        }
    }
    None
}

/// A goal for a robot already at `from` (teleop and the scripted supervisor).
pub fn random_goal_from<R: Rng + ?Sized>(arena: &Arena, cfg: &Config, from: [f64; 2], rng: &mut R) -> Option<[f64; 2]> {
    for _ in 0..1000 {
        let g = random_free_point(arena, cfg, rng)?;
        if (from[0] - g[0]).hypot(from[1] - g[1]) >= cfg.protocol.min_start_goal_cm {
            return Some(g);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use std::path::Path;

    fn world(text: &str, pose: Pose) -> World {
        let cfg = Config::default();
        let arena = Arena::parse(Path::new("t.toml"), text, cfg.robot.radius_cm).unwrap();
        World::new(Arc::new(arena), Arc::new(cfg), pose)
    }

    #[test]
    fn sensors_see_a_box_ahead() {
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [10.0, 10.0]\n";
        // Centre 5.5 cm from the face: the body edge is 2 cm away along the heading.
        let mut w = world(text, Pose { x: 49.5, y: 40.0, heading: 0.0 });
        let mut cfg = (*w.cfg).clone();
        cfg.sensors.noise = false;
        w.cfg = Arc::new(cfg);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let g = w.sense(&mut rng);
        // ps0 at -17 deg: origin (49.5 + 3.5 cos 17, 40 - 3.5 sin 17), to x = 55.
        let ox = 49.5 + 3.5 * 17f64.to_radians().cos();
        let d = (55.0 - ox) / 17f64.to_radians().cos();
        assert!((w.percept.ray_cm[0].unwrap() - d).abs() < 1e-3);
        assert!((g.front - ir::response(d).0).abs() < 0.5, "{g:?}");
        assert_eq!(g.left, g.right);
        assert!(g.right < g.front);
    }

    #[test]
    fn act_rotates_clockwise_for_positive_commands_and_stops_at_walls() {
        let mut w = world("size_cm = [120.0, 80.0]\n", Pose { x: 10.0, y: 40.0, heading: 0.0 });
        let m = w.act(90.0, 1.0);
        assert!(!m.contact);
        assert!((w.pose.y - 39.0).abs() < 1e-9, "{:?}", w.pose);
        // Towards the bottom wall: 39 - 3.5 = 35.5 cm to go.
        let m = w.act(0.0, 40.0);
        assert!(m.contact);
        assert!(w.gap() >= 0.0 && w.gap() < 0.01, "{}", w.gap());
        assert!(w.encoders.left > 0);
    }

    #[test]
    fn random_poses_have_room() {
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [30.0, 30.0]\n";
        let w = world(text, Pose { x: 10.0, y: 10.0, heading: 0.0 });
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let (p, g) = random_start_goal(&w.arena, &w.cfg, &mut rng).unwrap();
            assert!(w.arena.geometry.clearance(p.pos()) >= 4.5 - 1e-4);
            assert!(w.arena.geometry.clearance(g) >= 4.5 - 1e-4);
            assert!((p.x - g[0]).hypot(p.y - g[1]) >= 40.0);
        }
    }
}
