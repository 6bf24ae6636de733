//! The reinforcement signal (Eqs. 10 and 11) and what counts as a failure.

use crate::config::{AngleUnit, RewardConfig};
use crate::sim::ir::Groups;

/// Eq. 11: N = max(4 S_left, 4 S_right, S_front).
pub fn closeness(g: &Groups) -> f64 {
    (4.0 * g.left).max(4.0 * g.right).max(g.front)
}

/// Whether a step into a state with groups `g` fails (Eq. 11): a contact with a solid, or
/// N at or above the failure threshold. Learning and teleop's panel count by this.
pub fn is_failure(cfg: &RewardConfig, g: &Groups, contact: bool) -> bool {
    contact || closeness(g) >= cfg.failure_n
}

/// The reward of one transition and whether it was a failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reward {
    /// Eq. 10's value.
    pub value: f64,
    /// A failure: a contact, or N at or above the failure threshold.
    pub failure: bool,
}

/// Eq. 10 for the transition into a state with groups `g` and goal angle
/// `theta_deg`, from a state with goal angle `prev_theta_deg`. A contact with a solid
/// is a failure whatever the sensors say; reaching the goal without one earns 1.
pub fn reward(
    cfg: &RewardConfig,
    prev_theta_deg: f64,
    theta_deg: f64,
    g: &Groups,
    goal: bool,
    contact: bool,
) -> Reward {
    if is_failure(cfg, g, contact) {
        return Reward { value: cfg.failure_reward, failure: true };
    }
    if goal {
        return Reward { value: cfg.goal_reward, failure: false };
    }
    if closeness(g) >= cfg.near_n {
        return Reward { value: cfg.near_reward, failure: false };
    }
    let mut delta = prev_theta_deg.abs() - theta_deg.abs();
    if cfg.delta_unit == AngleUnit::Radians {
        delta = delta.to_radians();
    }
    let value = if delta <= 0.0 { cfg.away_penalty + delta / 100.0 } else { delta / 100.0 };
    Reward { value, failure: false }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(l: f64, f: f64, r: f64) -> Groups {
        Groups { left: l, front: f, right: r }
    }

    #[test]
    fn eq11_weights_the_sides_by_four() {
        assert_eq!(closeness(&g(100.0, 300.0, 50.0)), 400.0);
        assert_eq!(closeness(&g(0.0, 2600.0, 600.0)), 2600.0);
    }

    #[test]
    fn eq10_cases() {
        let c = RewardConfig::default();
        assert_eq!(reward(&c, 10.0, 5.0, &g(0.0, 2500.0, 0.0), false, false), Reward { value: -1.0, failure: true });
        assert_eq!(reward(&c, 10.0, 5.0, &g(625.0, 0.0, 0.0), false, false).value, -1.0);
        assert_eq!(reward(&c, 10.0, 5.0, &g(0.0, 2000.0, 0.0), false, false).value, -0.5);
        assert_eq!(reward(&c, 10.0, 5.0, &g(0.0, 0.0, 0.0), false, true).value, -1.0);
        assert_eq!(reward(&c, 10.0, 5.0, &g(0.0, 0.0, 0.0), true, false).value, 1.0);
        // Turned 45 deg toward the goal: Delta = pi/4 rad.
        let r = reward(&c, 50.0, 5.0, &g(0.0, 500.0, 0.0), false, false);
        assert!((r.value - std::f64::consts::FRAC_PI_4 / 100.0).abs() < 1e-12);
        // Turned 45 deg away: -0.05 - pi/400.
        let r = reward(&c, -5.0, 50.0, &g(0.0, 500.0, 0.0), false, false);
        assert!((r.value - (-0.05 - std::f64::consts::FRAC_PI_4 / 100.0)).abs() < 1e-12);
        // Delta = 0 counts as "not toward": -0.05.
        assert_eq!(reward(&c, 5.0, -5.0, &g(0.0, 0.0, 0.0), false, false).value, -0.05);
        // In degrees, literally: a 45-degree turn away costs -0.5.
        let deg = RewardConfig { delta_unit: AngleUnit::Degrees, ..c };
        let r = reward(&deg, 0.0, 45.0, &g(0.0, 0.0, 0.0), false, false);
        assert!((r.value + 0.5).abs() < 1e-12);
    }
}
