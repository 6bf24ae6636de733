//! Every parameter of the model (`docs/model.md`), with its default, loadable from TOML.
//!
//! `--config PATH` reads a file of the same shape as [`Config`]; every section and key
//! is optional, unknown keys are rejected with the file, line and column.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::error::{InputError, read_text_limited};

/// The whole model configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub robot: RobotConfig,
    pub sensors: SensorConfig,
    pub control: ControlConfig,
    pub fuzzy: FuzzyConfig,
    pub fsl: FslConfig,
    pub reward: RewardConfig,
    pub protocol: ProtocolConfig,
    pub init: InitConfig,
    pub lse: LseConfig,
    pub supervisor: SupervisorConfig,
}

/// The e-puck (Section 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    pub radius_cm: f64,
    pub axle_cm: f64,
    pub wheel_diameter_cm: f64,
    pub pulses_per_rev: f64,
    /// The paper's conversion from pulses to centimetres (Section 5).
    pub cm_per_pulse: f64,
    /// Forward move of one control step.
    pub step_cm: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            radius_cm: 3.5,
            axle_cm: 5.3,
            wheel_diameter_cm: 4.1,
            pulses_per_rev: 1000.0,
            cm_per_pulse: 0.013,
            step_cm: 1.0,
        }
    }
}

/// The IR sensors (Eq. 7 and the Webots table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorConfig {
    /// Gaussian noise of the Webots table; `--no-noise` switches it off.
    pub noise: bool,
    /// A group value at or above this means "obstacle sensed" (subsumption).
    pub detect_threshold: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self { noise: true, detect_threshold: 100.0 }
    }
}

/// Subsumption (Section 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlConfig {
    /// Goal seeking rotates by clamp(theta, -max, +max).
    pub seek_max_turn_deg: f64,
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self { seek_max_turn_deg: 20.0 }
    }
}

/// Membership functions (Fig. 8 is not in the paper's text; `docs/model.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FuzzyConfig {
    /// Near(x) = min(1, x / near_full): the normalised input at which Near is 1.
    pub near_full: f64,
}

impl Default for FuzzyConfig {
    fn default() -> Self {
        Self { near_full: 0.25 }
    }
}

/// Fuzzy Sarsa Learning (Eqs. 2-6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FslConfig {
    pub gamma: f64,
    pub alpha0: f64,
    /// alpha_t = alpha0 * tau / (tau + t), t counted in learning steps.
    pub tau: f64,
    pub temperature: f64,
    /// Bootstrap from the rules at a goal-seeking next state instead of Q' = 0.
    pub bootstrap_seek: bool,
    /// The trace decay of Fuzzy Sarsa(λ) (`fsl-lambda`, `sfsl-lambda`): traces fall by
    /// gamma * lambda a learning step; 0 is FSL.
    pub lambda: f64,
}

impl Default for FslConfig {
    fn default() -> Self {
        Self { gamma: 0.9, alpha0: 0.4, tau: 1000.0, temperature: 1e-4, bootstrap_seek: false, lambda: 0.7 }
    }
}

/// The unit of Delta in Eq. 10.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    Radians,
    Degrees,
}

/// The reward (Eqs. 10 and 11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    pub delta_unit: AngleUnit,
    pub failure_n: f64,
    pub near_n: f64,
    pub near_reward: f64,
    pub goal_reward: f64,
    pub failure_reward: f64,
    pub away_penalty: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            delta_unit: AngleUnit::Radians,
            failure_n: 2500.0,
            near_n: 2000.0,
            near_reward: -0.5,
            goal_reward: 1.0,
            failure_reward: -1.0,
            away_penalty: -0.05,
        }
    }
}

/// The learning and test protocol (Section 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProtocolConfig {
    pub max_steps: u32,
    pub max_episodes: u32,
    pub success_streak: u32,
    pub goal_radius_cm: f64,
    pub min_start_goal_cm: f64,
    pub clearance_cm: f64,
    pub backup_cm: f64,
    pub recovery_turn_deg: f64,
    /// "Early failures" counts the failures of this many first episodes.
    pub early_episodes: u32,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        Self {
            max_steps: 300,
            max_episodes: 500,
            success_streak: 10,
            goal_radius_cm: 5.0,
            min_start_goal_cm: 40.0,
            clearance_cm: 1.0,
            backup_cm: 5.0,
            recovery_turn_deg: 45.0,
            early_episodes: 10,
        }
    }
}

/// Which demonstration rows the initialisation and the least-squares fit use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RowSelection {
    Avoid,
    All,
}

/// The supervised worth initialisation (Section 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitConfig {
    pub rows: RowSelection,
    /// Dominant rules credited per pair (Fig. 5: four).
    pub top_rules: usize,
    /// k of the scaled variant, w = k * c / sum c.
    pub scaled_k: f64,
    /// k and b of SFSL-P: w = k * c / sum c - b * (1 - c / max c).
    pub pessimistic_k: f64,
    pub pessimistic_b: f64,
}

impl Default for InitConfig {
    fn default() -> Self {
        Self { rows: RowSelection::Avoid, top_rules: 4, scaled_k: 1.0, pessimistic_k: 0.3, pessimistic_b: 0.5 }
    }
}

/// The least-squares baseline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LseConfig {
    /// Singular values below this fraction of the largest are cut off.
    pub svd_cutoff: f64,
}

impl Default for LseConfig {
    fn default() -> Self {
        Self { svd_cutoff: 1e-3 }
    }
}

/// The scripted supervisor that makes demonstrations where no person is at hand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorConfig {
    pub seek_max_turn_deg: f64,
    pub seek_noise_deg: f64,
    pub avoid_turn_deg: f64,
    pub avoid_noise_deg: f64,
    /// Steer away from a side obstacle by gain * x_side degrees.
    pub side_gain_deg: f64,
    /// The chosen side is kept until this many steps pass with nothing detected.
    pub encounter_release_steps: u32,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            seek_max_turn_deg: 20.0,
            seek_noise_deg: 2.0,
            avoid_turn_deg: 45.0,
            avoid_noise_deg: 5.0,
            side_gain_deg: 80.0,
            encounter_release_steps: 5,
        }
    }
}

impl Config {
    /// Reads a configuration file; every key optional, unknown keys rejected.
    pub fn load(path: &Path) -> Result<Config, InputError> {
        let text = read_text_limited(path)?;
        Self::parse(path, &text)
    }

    /// Parses configuration text; `path` only names the source in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Config, InputError> {
        let cfg: Config = toml::from_str(text).map_err(|e| InputError::toml(path, text, &e))?;
        cfg.validate().map_err(|msg| InputError::invalid(path, msg))?;
        Ok(cfg)
    }

    /// Checks the values that would make the model meaningless.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("robot.radius_cm", self.robot.radius_cm),
            ("robot.axle_cm", self.robot.axle_cm),
            ("robot.wheel_diameter_cm", self.robot.wheel_diameter_cm),
            ("robot.pulses_per_rev", self.robot.pulses_per_rev),
            ("robot.cm_per_pulse", self.robot.cm_per_pulse),
            ("robot.step_cm", self.robot.step_cm),
            ("sensors.detect_threshold", self.sensors.detect_threshold),
            ("fuzzy.near_full", self.fuzzy.near_full),
            ("fsl.tau", self.fsl.tau),
            ("fsl.temperature", self.fsl.temperature),
            ("protocol.goal_radius_cm", self.protocol.goal_radius_cm),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive finite number, got {v}"));
            }
        }
        let finite = [
            ("fsl.gamma", self.fsl.gamma),
            ("fsl.alpha0", self.fsl.alpha0),
            ("protocol.min_start_goal_cm", self.protocol.min_start_goal_cm),
            ("protocol.clearance_cm", self.protocol.clearance_cm),
            ("protocol.backup_cm", self.protocol.backup_cm),
            ("protocol.recovery_turn_deg", self.protocol.recovery_turn_deg),
            ("init.scaled_k", self.init.scaled_k),
            ("init.pessimistic_k", self.init.pessimistic_k),
            ("init.pessimistic_b", self.init.pessimistic_b),
            ("lse.svd_cutoff", self.lse.svd_cutoff),
            ("control.seek_max_turn_deg", self.control.seek_max_turn_deg),
        ];
        for (name, v) in finite {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be a finite number >= 0, got {v}"));
            }
        }
        if self.robot.step_cm > 10.0 || self.protocol.backup_cm > 20.0 {
            return Err("robot.step_cm must be <= 10 and protocol.backup_cm <= 20".into());
        }
        for (name, v) in [("fsl.gamma", self.fsl.gamma), ("fsl.lambda", self.fsl.lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name} must be within [0, 1], got {v}"));
            }
        }
        if self.protocol.max_steps == 0 || self.protocol.max_episodes == 0 {
            return Err("protocol.max_steps and protocol.max_episodes must be at least 1".into());
        }
        if self.protocol.max_steps > 1_000_000 || self.protocol.max_episodes > 100_000 {
            return Err("protocol.max_steps must be <= 1000000 and max_episodes <= 100000".into());
        }
        if !(1..=24).contains(&self.init.top_rules) {
            return Err(format!("init.top_rules must be within 1..=24, got {}", self.init.top_rules));
        }
        Ok(())
    }
}
