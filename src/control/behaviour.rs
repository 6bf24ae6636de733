//! Subsumption (Section 3.2): goal seeking suppresses obstacle avoidance when no
//! obstacle is sensed.

use crate::sim::ir::Groups;

/// The active behaviour of one control step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Behaviour {
    /// Nothing sensed: rotate toward the goal.
    Seek,
    /// An obstacle sensed: the fuzzy controller sets the rotation.
    Avoid,
}

impl Behaviour {
    /// Avoid when any group reaches the detection threshold.
    pub fn select(g: &Groups, threshold: f64) -> Behaviour {
        if g.detects(threshold) { Behaviour::Avoid } else { Behaviour::Seek }
    }

    /// The name in demonstration files ("seek", "avoid").
    pub fn as_str(self) -> &'static str {
        match self {
            Behaviour::Seek => "seek",
            Behaviour::Avoid => "avoid",
        }
    }
}

/// Goal seeking: rotate by clamp(theta, -max, +max) (controller convention).
pub fn seek_command(theta_deg: f64, max_deg: f64) -> f64 {
    theta_deg.clamp(-max_deg, max_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_switches_behaviour() {
        let quiet = Groups { left: 99.0, front: 0.0, right: 50.0 };
        assert_eq!(Behaviour::select(&quiet, 100.0), Behaviour::Seek);
        let near = Groups { left: 0.0, front: 100.0, right: 0.0 };
        assert_eq!(Behaviour::select(&near, 100.0), Behaviour::Avoid);
    }

    #[test]
    fn seek_clamps_to_twenty_degrees() {
        assert_eq!(seek_command(37.0, 20.0), 20.0);
        assert_eq!(seek_command(-170.0, 20.0), -20.0);
        assert_eq!(seek_command(7.5, 20.0), 7.5);
    }
}
