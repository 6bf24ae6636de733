//! The simulated world: an arena (TOML, validation), its collision geometry (parry2d),
//! the e-puck (kinematics, encoders) and its IR sensors.
//!
//! [`World`] is the one place the robot moves. It knows what a simulator needs (the
//! robot's body and wheels, whether the sensors are noisy) and nothing of the task: the
//! goal, the reward, failures and the recovery live in [`crate::task`].

pub(crate) mod arena;
pub(crate) mod gaps;
pub(crate) mod geometry;
pub(crate) mod grid;
pub mod ir;
pub mod passages;
pub(crate) mod robot;
pub mod route_length;

use rand::Rng;
use std::sync::Arc;

pub use arena::{Arena, Route};
pub use geometry::Solid;
pub use robot::{Encoders, Pose, goal_angle_deg, wrap_pi};

use crate::config::{Config, RobotConfig};
use ir::Groups;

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
    arena: Arc<Arena>,
    robot: RobotConfig,
    noise: bool,
    /// The sensors' range scale, its inverse, and the noise factor (`sensors.range_scale`,
    /// `noise_scale`).
    range_scale: f64,
    inv_range_scale: f64,
    noise_scale: f64,
    pose: Pose,
    /// sin and cos of the heading, computed once per rotation (the move and the
    /// sensors of a step both need them).
    heading_sc: (f64, f64),
    /// The encoders' pulses per cm of wheel travel (from the robot's settings).
    pulses_per_cm: f64,
    encoders: Encoders,
    odometry: Odometry,
    percept: Percept,
}

/// What the robot did since the encoders were last cleared, as the encoders do not tell
/// it apart: how far the centre moved and how far it turned on the spot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Odometry {
    /// The centre's path length (every translation, backwards too), cm.
    pub path_cm: f64,
    /// The rotations on the spot, in absolute value, radians.
    pub turn_rad: f64,
}

impl Odometry {
    /// What the rotations add to the paper's encoder distance: each wheel turns by the
    /// angle times half the axle, counted at `cm_per_pulse` a pulse (before the rounding
    /// to whole pulses), cm.
    pub fn turn_cm(&self, robot: &RobotConfig) -> f64 {
        self.turn_rad * robot.axle_cm / 2.0 * Encoders::pulses_per_cm(robot) * robot.cm_per_pulse
    }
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
    /// The robot of `cfg.robot`, sensing with `cfg.sensors.noise`, at `pose`.
    pub fn new(arena: Arc<Arena>, cfg: &Config, pose: Pose) -> World {
        World {
            arena,
            robot: cfg.robot,
            noise: cfg.sensors.noise,
            range_scale: cfg.sensors.range_scale,
            inv_range_scale: 1.0 / cfg.sensors.range_scale,
            noise_scale: cfg.sensors.noise_scale,
            pose,
            heading_sc: pose.heading.sin_cos(),
            pulses_per_cm: Encoders::pulses_per_cm(&cfg.robot),
            encoders: Encoders::new(cfg.robot.encoder_reading),
            odometry: Odometry::default(),
            percept: Percept::default(),
        }
    }

    /// The arena the robot is in.
    pub fn arena(&self) -> &Arc<Arena> {
        &self.arena
    }

    /// Moves the robot to another arena (where it stands until it is placed).
    pub(crate) fn set_arena(&mut self, arena: Arc<Arena>) {
        self.arena = arena;
    }

    /// The robot's settings.
    pub fn robot(&self) -> &RobotConfig {
        &self.robot
    }

    /// The last reading of the sensors.
    pub fn percept(&self) -> &Percept {
        &self.percept
    }

    /// The robot's pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The wheel encoders' counts since they were last cleared.
    pub fn encoders(&self) -> Encoders {
        self.encoders
    }

    /// Clears the encoders and the odometry (an episode starts).
    pub fn clear_encoders(&mut self) {
        self.encoders = Encoders::new(self.robot.encoder_reading);
        self.odometry = Odometry::default();
    }

    /// The path and the turns since the encoders were last cleared.
    pub fn odometry(&self) -> Odometry {
        self.odometry
    }

    /// Places the robot (resets nothing else).
    pub fn place(&mut self, pose: Pose) {
        self.pose = pose;
        self.heading_sc = pose.heading.sin_cos();
    }

    /// Reads the eight IR sensors and groups them (Eq. 7).
    pub fn sense<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Groups {
        let r = self.robot.radius_cm;
        let c = self.pose.pos();
        let (sh, ch) = self.heading_sc;
        let mut rays = [([0.0; 2], [0.0; 2]); 8];
        for (k, (ca, sa)) in ir::SENSOR_DIRS.iter().enumerate() {
            // The sensor's direction: the heading rotated by the sensor angle.
            let d = [ch * ca - sh * sa, sh * ca + ch * sa];
            rays[k] = ([c[0] + r * d[0], c[1] + r * d[1]], d);
        }
        let dist = self.arena.geometry.rays(c, &rays, ir::IR_RANGE_CM * self.range_scale);
        let mut raw = [0.0; 8];
        for k in 0..8 {
            raw[k] = ir::reading(dist[k].map(|d| d * self.inv_range_scale), self.noise, self.noise_scale, rng);
        }
        let groups = Groups::from_readings(&raw);
        self.percept = Percept { raw, ray_cm: dist, groups };
        groups
    }

    /// Rotates in place by `command_deg` in the controller convention (positive turns
    /// clockwise), then moves forward `len` cm, stopping at contact.
    pub fn turn_and_move(&mut self, command_deg: f64, len: f64) -> Motion {
        self.rotate(-command_deg.to_radians());
        self.translate(len)
    }

    /// Rotates in place by `angle` world radians (counter-clockwise positive).
    pub fn rotate(&mut self, angle: f64) {
        self.pose.heading = wrap_pi(self.pose.heading + angle);
        self.heading_sc = self.pose.heading.sin_cos();
        self.encoders.add_rotation_at(self.pulses_per_cm, self.robot.axle_cm, angle);
        self.odometry.turn_rad += angle.abs();
    }

    /// Moves along the heading by `len` cm (negative: backwards), stopping at contact.
    pub fn translate(&mut self, len: f64) -> Motion {
        let (s, c) = self.heading_sc;
        let dir = if len >= 0.0 { [c, s] } else { [-c, -s] };
        let sweep = self.arena.geometry.sweep(self.pose.pos(), dir, len.abs());
        self.pose.x += sweep.travelled * dir[0];
        self.pose.y += sweep.travelled * dir[1];
        let signed = sweep.travelled * len.signum();
        self.encoders.add_at(self.pulses_per_cm, signed, signed);
        self.odometry.path_cm += sweep.travelled;
        Motion { contact: sweep.contact, travelled: sweep.travelled }
    }

    /// Like [`World::translate`], but a move that stops against a solid goes on along the
    /// surface with what remains of it (the part of the motion into the solid is all that
    /// is blocked). A person at the joystick is never trapped against a wall or in a
    /// corner; the learning protocol keeps the model's plain stop at contact.
    pub fn translate_sliding(&mut self, len: f64) -> Motion {
        let first = self.translate(len);
        let rest = len.abs() - first.travelled;
        if !first.contact || rest <= 1e-6 {
            return first;
        }
        let Some(n) = self.arena.geometry.surface_normal(self.pose.pos(), self.robot.radius_cm + 0.05) else {
            return first;
        };
        let (s, c) = self.heading_sc;
        let dir = if len >= 0.0 { [c, s] } else { [-c, -s] };
        let into = dir[0] * n[0] + dir[1] * n[1];
        let t = [dir[0] - into * n[0], dir[1] - into * n[1]];
        let tl = t[0].hypot(t[1]);
        if tl < 1e-3 {
            return first;
        }
        let t = [t[0] / tl, t[1] / tl];
        let sweep = self.arena.geometry.sweep(self.pose.pos(), t, rest * tl);
        self.pose.x += sweep.travelled * t[0];
        self.pose.y += sweep.travelled * t[1];
        self.encoders.add_at(self.pulses_per_cm, sweep.travelled, sweep.travelled);
        self.odometry.path_cm += sweep.travelled;
        Motion { contact: true, travelled: first.travelled + sweep.travelled }
    }

    /// Traversed distance of Section 5 since the encoders were last cleared (cm).
    pub fn distance_cm(&self) -> f64 {
        self.encoders.distance_cm(&self.robot)
    }

    /// Distance from the robot's centre to the nearest solid surface, minus its radius:
    /// negative means an overlap.
    pub fn gap(&self) -> f64 {
        self.arena.geometry.clearance(self.pose.pos()) - self.robot.radius_cm
    }
}

/// Draws a point where a disk of radius `need` cm fits in free space.
pub fn random_free_point<R: Rng + ?Sized>(arena: &Arena, need: f64, rng: &mut R) -> Option<[f64; 2]> {
    if arena.width <= 2.0 * need || arena.height <= 2.0 * need {
        return None;
    }
    for _ in 0..10_000 {
        let p = [rng.random_range(need..arena.width - need), rng.random_range(need..arena.height - need)];
        if arena.geometry.has_clearance(p, need) {
            return Some(p);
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
        World::new(Arc::new(arena), &cfg, pose)
    }

    #[test]
    fn sensors_see_a_box_ahead() {
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [10.0, 10.0]\n";
        // Centre 5.5 cm from the face: the body edge is 2 cm away along the heading.
        let mut w = world(text, Pose { x: 49.5, y: 40.0, heading: 0.0 });
        w.noise = false;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let g = w.sense(&mut rng);
        // ps0 at -17 deg: origin (49.5 + 3.5 cos 17, 40 - 3.5 sin 17), to x = 55.
        let ox = 49.5 + 3.5 * 17f64.to_radians().cos();
        let d = (55.0 - ox) / 17f64.to_radians().cos();
        assert!((w.percept().ray_cm[0].unwrap() - d).abs() < 1e-3);
        assert!((g.front - ir::response(d).0).abs() < 0.5, "{g:?}");
        assert_eq!(g.left, g.right);
        assert!(g.right < g.front);
    }

    #[test]
    fn turn_and_move_rotates_clockwise_for_positive_commands_and_stops_at_walls() {
        let mut w = world("size_cm = [120.0, 80.0]\n", Pose { x: 10.0, y: 40.0, heading: 0.0 });
        let m = w.turn_and_move(90.0, 1.0);
        assert!(!m.contact);
        // A quarter turn on the spot: each wheel runs pi/2 * 2.65 cm, at 0.013 cm a pulse.
        let o = w.odometry();
        assert_eq!((o.path_cm, o.turn_rad), (1.0, std::f64::consts::FRAC_PI_2));
        let r = Config::default().robot;
        let want = std::f64::consts::FRAC_PI_2 * 2.65 * 1000.0 / (std::f64::consts::PI * 4.1) * 0.013;
        assert!((o.turn_cm(&r) - want).abs() < 1e-12);
        assert!((w.pose().y - 39.0).abs() < 1e-9, "{:?}", w.pose());
        // Towards the bottom wall: 39 - 3.5 = 35.5 cm to go.
        let m = w.turn_and_move(0.0, 40.0);
        assert!(m.contact);
        assert!(w.gap() >= 0.0 && w.gap() < 0.01, "{}", w.gap());
        assert!(w.encoders().left > 0);
    }

    #[test]
    fn the_range_scale_stretches_what_a_reading_means() {
        // A face 2 cm ahead of the body edge reads, with range_scale 2, what it reads at
        // 1 cm with Webots' table; and a face 7 cm away is seen (the range is 10 cm).
        let text = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [10.0, 10.0]\n";
        let mut cfg = Config::default();
        cfg.sensors.noise = false;
        let arena = Arc::new(Arena::parse(Path::new("t.toml"), text, 3.5).unwrap());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let read = |cfg: &Config, x: f64, rng: &mut rand_chacha::ChaCha8Rng| {
            let mut w = World::new(arena.clone(), cfg, Pose { x, y: 40.0, heading: 0.0 });
            w.sense(rng);
            w.percept().raw[0]
        };
        let near = read(&cfg, 55.0 - (3.5 + 1.0) * 17f64.to_radians().cos(), &mut rng);
        cfg.sensors.range_scale = 2.0;
        let far = read(&cfg, 55.0 - (3.5 + 2.0) * 17f64.to_radians().cos(), &mut rng);
        assert!((near - far).abs() < 1e-6 && near > 1000.0, "{near} {far}");
        assert!(read(&cfg, 55.0 - (3.5 + 7.0) * 17f64.to_radians().cos(), &mut rng) > 0.0);
    }
}
