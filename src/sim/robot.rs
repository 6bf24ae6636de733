//! The e-puck's body, kinematics and wheel encoders (Section 3.1, Section 5's distance).

use crate::config::{EncoderReading, RobotConfig};

/// World pose: centre (cm) and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// x (cm).
    pub x: f64,
    /// y (cm).
    pub y: f64,
    /// Heading (radians, counter-clockwise from +x).
    pub heading: f64,
}

impl Pose {
    /// The position (x, y).
    pub fn pos(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// Wheel encoders: pulses counted in absolute value per wheel, whole pulses with the
/// fraction carried, so the counts only grow. A count saturates at `u64::MAX` rather than
/// wrapping: with an extreme but valid configuration (a wheel of 5e-8 cm and a million
/// pulses a turn) a run counts more pulses than a `u64` holds, and a wrapped count would
/// be a silently wrong distance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Encoders {
    /// Pulses of the left wheel.
    pub left: u64,
    /// Pulses of the right wheel.
    pub right: u64,
    frac_left: f64,
    frac_right: f64,
    /// The reading the distance is made of: the signed counts are kept only for it.
    reading: EncoderReading,
    /// The signed counts (forward up, backward down) and their fractions.
    net_left: i64,
    net_right: i64,
    net_frac_left: f64,
    net_frac_right: f64,
}

impl Encoders {
    /// Cleared encoders counting for `reading` (the default is absolute pulses).
    pub fn new(reading: EncoderReading) -> Encoders {
        Encoders { reading, ..Encoders::default() }
    }

    /// Pulses per cm of wheel travel.
    pub fn pulses_per_cm(cfg: &RobotConfig) -> f64 {
        cfg.pulses_per_rev / (std::f64::consts::PI * cfg.wheel_diameter_cm)
    }

    /// Adds the wheel travel (cm, signed) of one motion.
    pub fn add(&mut self, cfg: &RobotConfig, left_cm: f64, right_cm: f64) {
        self.add_at(Self::pulses_per_cm(cfg), left_cm, right_cm);
    }

    /// [`Encoders::add`] with the pulses per cm given (the world keeps them, so a step
    /// divides no more).
    pub(crate) fn add_at(&mut self, per_cm: f64, left_cm: f64, right_cm: f64) {
        self.frac_left += left_cm.abs() * per_cm;
        self.frac_right += right_cm.abs() * per_cm;
        let (wl, nl) = whole(self.frac_left);
        let (wr, nr) = whole(self.frac_right);
        self.left = self.left.saturating_add(nl);
        self.right = self.right.saturating_add(nr);
        self.frac_left -= wl;
        self.frac_right -= wr;
        if self.reading == EncoderReading::Absolute {
            return;
        }
        // The signed counters: whole pulses toward zero, the rest carried.
        self.net_frac_left += left_cm * per_cm;
        self.net_frac_right += right_cm * per_cm;
        let (tl, tr) = (self.net_frac_left.trunc(), self.net_frac_right.trunc());
        self.net_left = self.net_left.saturating_add(tl as i64);
        self.net_right = self.net_right.saturating_add(tr as i64);
        self.net_frac_left -= tl;
        self.net_frac_right -= tr;
    }

    /// An in-place rotation by `angle` radians: each wheel turns by angle * axle / 2.
    pub fn add_rotation(&mut self, cfg: &RobotConfig, angle: f64) {
        self.add_rotation_at(Self::pulses_per_cm(cfg), cfg.axle_cm, angle);
    }

    /// [`Encoders::add_rotation`] with the pulses per cm given.
    pub(crate) fn add_rotation_at(&mut self, per_cm: f64, axle_cm: f64, angle: f64) {
        let arc = angle * axle_cm / 2.0;
        self.add_at(per_cm, -arc, arc);
    }

    /// The paper's traversed distance at the encoders' reading: (pulses_left +
    /// pulses_right) / 2 * 0.013 cm in absolute pulses, or |signed left + signed right| /
    /// 2 * 0.013 cm (the centre's net travel) in signed counts.
    pub fn distance_cm(&self, cfg: &RobotConfig) -> f64 {
        match self.reading {
            EncoderReading::Absolute => (self.left as f64 + self.right as f64) / 2.0 * cfg.cm_per_pulse,
            EncoderReading::Signed => (self.net_left as f64 + self.net_right as f64).abs() / 2.0 * cfg.cm_per_pulse,
        }
    }
}

/// The whole pulses of a non-negative count: `x.floor()`, and that as a `u64` (an `as`
/// cast saturates beyond the range and maps NaN to 0). Below 2^52 through `i64`, one
/// instruction each way on x86-64, where `floor` is a library call (no SSE4.1 `roundsd`
/// in the baseline) and a `u64` cast a dozen instructions: truncation is the floor there,
/// and the integer converts back exactly. Anything else takes `floor` itself. The same
/// values in every case (a test compares them).
fn whole(x: f64) -> (f64, u64) {
    if (0.0..4_503_599_627_370_496.0).contains(&x) {
        let n = x as i64;
        (n as f64, n as u64)
    } else {
        let f = x.floor();
        (f, f as u64)
    }
}

/// Wraps an angle in radians to (-pi, pi].
pub fn wrap_pi(a: f64) -> f64 {
    // Already in range (nearly always: a heading plus one turn, a bearing difference):
    // `a % TAU` would return `a` itself, so this is the same value without the division.
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let two_pi = std::f64::consts::TAU;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// The goal angle theta of Fig. 3 in the controller convention: degrees in
/// [-180, 180], positive when the goal is to the robot's right.
pub fn goal_angle_deg(pose: &Pose, goal: [f64; 2]) -> f64 {
    let bearing = (goal[1] - pose.y).atan2(goal[0] - pose.x);
    -wrap_near(bearing - pose.heading).to_degrees()
}

/// What [`wrap_pi`] adds to an angle in (-2 pi, 2 pi): -0 inside (-pi, pi], which leaves
/// every angle as it is, the sign of a zero too), 2 pi at or below -pi, -2 pi above pi.
const WRAP_ADD: [f64; 3] = [-0.0, std::f64::consts::TAU, -std::f64::consts::TAU];

/// [`wrap_pi`] of a bearing minus a heading, without the branch on whether it is already
/// in range (for the goal angle it is out of range often and unpredictably): below 2 pi
/// in size `fmod` returns the angle itself, so wrap_pi adds 2 pi or -2 pi, or nothing. The
/// same value in every case; at 2 pi and beyond, `wrap_pi` itself.
fn wrap_near(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a.abs() >= TAU {
        return wrap_pi(a);
    }
    a + WRAP_ADD[usize::from(a <= -PI) + 2 * usize::from(a > PI)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two readings of the same motions: forward 10 cm, a quarter turn on the spot,
    /// 2 cm back. Absolute pulses add all three; signed counts give the centre's net 8 cm
    /// (the turn's wheels cancel, backing up subtracts).
    #[test]
    fn the_signed_reading_is_the_centres_net_travel() {
        let cfg = RobotConfig::default();
        let drive = |reading: EncoderReading| {
            let mut e = Encoders::new(reading);
            e.add(&cfg, 10.0, 10.0);
            e.add_rotation(&cfg, std::f64::consts::FRAC_PI_2);
            e.add(&cfg, -2.0, -2.0);
            e
        };
        let turn = std::f64::consts::FRAC_PI_2 * cfg.axle_cm / 2.0;
        let pulse = cfg.cm_per_pulse * Encoders::pulses_per_cm(&cfg);
        let absolute = drive(EncoderReading::Absolute).distance_cm(&cfg);
        assert!((absolute - (12.0 + turn) * pulse).abs() < 0.02, "{absolute}");
        let signed = drive(EncoderReading::Signed);
        assert!((signed.distance_cm(&cfg) - 8.0 * pulse).abs() < 0.02, "{}", signed.distance_cm(&cfg));
        // The absolute pulses are counted whatever the reading.
        assert_eq!(
            (signed.left, signed.right),
            (drive(EncoderReading::Absolute).left, drive(EncoderReading::Absolute).right)
        );
        // Only backward: the magnitude, never a negative distance.
        let mut back = Encoders::new(EncoderReading::Signed);
        back.add(&cfg, -3.0, -3.0);
        assert!((back.distance_cm(&cfg) - 3.0 * pulse).abs() < 0.02);
    }

    #[test]
    fn one_cm_forward_counts_the_epuck_pulses() {
        let cfg = RobotConfig::default();
        let mut e = Encoders::default();
        e.add(&cfg, 1.0, 1.0);
        // 1000 pulses per turn of a 4.1 cm wheel: 77.6 pulses per cm.
        assert_eq!((e.left, e.right), (77, 77));
        for _ in 0..99 {
            e.add(&cfg, 1.0, 1.0);
        }
        // 100 cm = 7763.7 pulses; the fraction is carried, not lost.
        assert_eq!(e.left, 7763);
        assert!((e.distance_cm(&cfg) - 7763.0 * 0.013).abs() < 1e-9);
    }

    #[test]
    fn rotation_counts_both_wheels() {
        let cfg = RobotConfig::default();
        let mut e = Encoders::default();
        // A full turn in place: each wheel rolls pi * 5.3 cm = 16.65 cm = 1292.7 pulses.
        e.add_rotation(&cfg, std::f64::consts::TAU);
        assert_eq!((e.left, e.right), (1292, 1292));
        let mut back = Encoders::default();
        back.add(&cfg, -5.0, -5.0);
        assert_eq!(back.left, 388);
    }

    #[test]
    fn whole_pulses_are_the_floor() {
        let big = 4_503_599_627_370_496.0;
        let xs =
            [0.0, 0.25, 0.999_999_999, 1.0, 77.6, 1e9 + 0.5, big - 0.5, big, big * 3.0, 1e300, f64::INFINITY, f64::NAN];
        for x in xs.into_iter().chain((0..10_000).map(|k| k as f64 * 0.37)) {
            let (f, n) = whole(x);
            assert_eq!(f.to_bits(), x.floor().to_bits(), "{x}");
            assert_eq!(n, x.floor() as u64, "{x}");
        }
    }

    #[test]
    fn counts_saturate_instead_of_wrapping() {
        // The extreme corner of the valid ranges: a 5e-8 cm wheel, 1e6 pulses a turn.
        let cfg = RobotConfig { wheel_diameter_cm: 5e-8, pulses_per_rev: 1e6, ..RobotConfig::default() };
        let mut e = Encoders::default();
        for _ in 0..10_000 {
            e.add(&cfg, 1e4, -1e4);
        }
        assert_eq!((e.left, e.right), (u64::MAX, u64::MAX));
        let d = e.distance_cm(&cfg);
        assert!(d.is_finite() && d > 0.0);
        // Past saturation the counts never shrink.
        e.add(&cfg, 1.0, 1.0);
        assert_eq!(e.left, u64::MAX);
    }

    #[test]
    fn goal_angle_is_positive_to_the_right() {
        let p = Pose { x: 0.0, y: 0.0, heading: 0.0 };
        assert!((goal_angle_deg(&p, [10.0, -10.0]) - 45.0).abs() < 1e-9);
        assert!((goal_angle_deg(&p, [10.0, 10.0]) + 45.0).abs() < 1e-9);
        assert!(goal_angle_deg(&p, [10.0, 0.0]).abs() < 1e-9);
        let up = Pose { x: 0.0, y: 0.0, heading: std::f64::consts::FRAC_PI_2 };
        assert!((goal_angle_deg(&up, [10.0, 0.0]) - 90.0).abs() < 1e-9);
        assert!((goal_angle_deg(&p, [-10.0, 0.0]).abs() - 180.0).abs() < 1e-9);
    }

    #[test]
    fn wrap_near_is_wrap_pi() {
        use std::f64::consts::{PI, TAU};
        let mut xs: Vec<f64> = (-200_000..=200_000).map(|k| k as f64 * (2.0 * TAU / 200_000.0)).collect();
        for e in [PI, TAU, 3.0 * PI] {
            for v in [e, -e] {
                xs.extend([v, f64::from_bits(v.to_bits() + 1), f64::from_bits(v.to_bits() - 1)]);
            }
        }
        xs.extend([0.0, -0.0, 1e-300, -1e-300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e9]);
        for x in xs {
            assert_eq!(wrap_near(x).to_bits(), wrap_pi(x).to_bits(), "{x}");
        }
    }

    #[test]
    fn wrap_stays_in_range() {
        for k in -100..100 {
            let a = wrap_pi(k as f64 * 0.7);
            assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI);
        }
    }
}
