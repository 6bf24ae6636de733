//! Every parameter of the model (`docs/model.md`), with its default, loadable from TOML.
//!
//! `--config PATH` reads a file of the same shape as [`Config`]; every section and key
//! is optional, unknown keys are rejected with the file, line and column.

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::error::{InputError, ValueError};
use crate::files::read_text_limited;

/// The whole model configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The e-puck.
    pub robot: RobotConfig,
    /// The IR sensors.
    pub sensors: SensorConfig,
    /// Subsumption.
    pub control: ControlConfig,
    /// Membership functions.
    pub fuzzy: FuzzyConfig,
    /// Fuzzy Sarsa Learning.
    pub fsl: FslConfig,
    /// The reward.
    pub reward: RewardConfig,
    /// The learning and test protocol.
    pub protocol: ProtocolConfig,
    /// The supervised worth initialisation.
    pub init: InitConfig,
    /// The least-squares baseline.
    pub lse: LseConfig,
    /// The scripted supervisor, and the teacher that makes each run's demonstrations.
    pub supervisor: SupervisorConfig,
    /// The methods that learn from demonstrations beyond Eq. 8 and SFSL-P.
    pub teach: TeachConfig,
}

/// The e-puck (Section 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Radius of the body (cm).
    pub radius_cm: f64,
    /// Distance between the wheels (cm).
    pub axle_cm: f64,
    /// Wheel diameter (cm).
    pub wheel_diameter_cm: f64,
    /// Encoder pulses per wheel revolution.
    pub pulses_per_rev: f64,
    /// The paper's conversion from pulses to centimetres (Section 5).
    pub cm_per_pulse: f64,
    /// Forward move of one control step.
    pub step_cm: f64,
    /// How the encoders' pulses become Section 5's traversed distance (the paper does
    /// not say; written only when not the default, so older files hash the same).
    #[serde(skip_serializing_if = "EncoderReading::is_absolute")]
    pub encoder_reading: EncoderReading,
}

/// How the traversed distance is read from the wheel encoders (an open choice of the
/// paper: docs/model.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EncoderReading {
    /// Each wheel counts its pulses in absolute value (turns on the spot and backing up
    /// add to the distance); distance = (left + right) / 2 x cm_per_pulse. The default.
    #[default]
    Absolute,
    /// Each wheel's counter goes up forward and down backward, as an e-puck's step
    /// counters do; distance = |left + right| / 2 x cm_per_pulse: the centre's net travel
    /// (turns on the spot cancel, backing up subtracts).
    Signed,
}

impl EncoderReading {
    /// The default reading (kept out of a written configuration).
    pub fn is_absolute(&self) -> bool {
        *self == EncoderReading::Absolute
    }

    /// Words for a table's header.
    pub fn describe(self) -> &'static str {
        match self {
            EncoderReading::Absolute => "encoder pulses counted in absolute value",
            EncoderReading::Signed => "signed encoder counts, the mean of the wheels",
        }
    }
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
            encoder_reading: EncoderReading::Absolute,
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
    /// The distance each reading means, as a factor on the table's distances: a reading
    /// of the table's row at d cm is read at `range_scale` × d cm (the paper states the
    /// thresholds on the reading, not their distances; 1 is Webots' table).
    pub range_scale: f64,
    /// A factor on the table's relative noise sd (1 is Webots'; 0 keeps the draws but
    /// adds nothing).
    pub noise_scale: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self { noise: true, detect_threshold: 100.0, range_scale: 1.0, noise_scale: 1.0 }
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
    /// The discount factor of Eq. 6.
    pub gamma: f64,
    /// The learning rate at t = 0.
    pub alpha0: f64,
    /// alpha_t = alpha0 * tau / (tau + t), t counted in learning steps.
    pub tau: f64,
    /// The softmax temperature T of Eq. 2.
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
    /// Delta in radians (the default).
    Radians,
    /// Delta in degrees (the paper read literally).
    Degrees,
}

/// The reward (Eqs. 10 and 11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// The unit of Delta.
    pub delta_unit: AngleUnit,
    /// N at or above this is a failure (reward -1).
    pub failure_n: f64,
    /// N at or above this (below failure_n) is near an obstacle.
    pub near_n: f64,
    /// The reward near an obstacle.
    pub near_reward: f64,
    /// The reward at the goal.
    pub goal_reward: f64,
    /// The reward of a failure.
    pub failure_reward: f64,
    /// The constant of -0.05 + Delta/100 when the robot turned away from the goal.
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
    /// Steps after which an episode ends without the goal.
    pub max_steps: u32,
    /// Episodes after which learning ends.
    pub max_episodes: u32,
    /// Successive failure-free episodes at the goal that end learning.
    pub success_streak: u32,
    /// The goal is reached when the centre is closer than this (cm).
    pub goal_radius_cm: f64,
    /// Least distance between an episode's start and goal (cm).
    pub min_start_goal_cm: f64,
    /// Room around the robot at a start or goal (cm).
    pub clearance_cm: f64,
    /// How far the recovery backs up (cm).
    pub backup_cm: f64,
    /// The recovery turns by a uniform angle within ±this (degrees).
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
    /// The avoid rows (the avoidance module's; the default).
    Avoid,
    /// Every row.
    All,
}

/// The supervised worth initialisation (Section 4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitConfig {
    /// Which demonstration rows count.
    pub rows: RowSelection,
    /// Dominant rules credited per pair (Fig. 5: four).
    pub top_rules: usize,
    /// k of the scaled variant, w = k * c / sum c.
    pub scaled_k: f64,
    /// k and b of SFSL-P: w = k * c / sum c - b * (1 - c / max c).
    pub pessimistic_k: f64,
    /// b of SFSL-P.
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

/// Who makes a run's demonstrations where no file is given (`docs/model.md`,
/// "Demonstration sources"): the scripted supervisor, a consistent one, or a model of a
/// person at the workbench's keys in one of four styles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Teacher {
    /// The scripted supervisor: in front of an obstacle a random side per encounter.
    Script,
    /// The scripted supervisor turning to the open side (the goal's side when both are
    /// as open) instead of a random one.
    Consistent,
    /// A person at the keys, careful: early, the open side, 15° presses, rarely straight on.
    Careful,
    /// A person at the keys, hasty: late, one 45° turn size, straight on a fifth of the time.
    Hasty,
    /// A person at the keys who mostly drives straight on in front of obstacles.
    Straight,
    /// A person at the keys who always turns left.
    OneSided,
}

impl Teacher {
    /// Every teacher, in the order of help and tables.
    pub const ALL: [Teacher; 6] =
        [Teacher::Script, Teacher::Consistent, Teacher::Careful, Teacher::Hasty, Teacher::Straight, Teacher::OneSided];

    /// The name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Teacher::Script => "script",
            Teacher::Consistent => "consistent",
            Teacher::Careful => "careful",
            Teacher::Hasty => "hasty",
            Teacher::Straight => "straight",
            Teacher::OneSided => "one-sided",
        }
    }

    /// Whether it is a model of a person at the keys (short recordings, key presses).
    pub fn person_like(self) -> bool {
        !matches!(self, Teacher::Script | Teacher::Consistent)
    }

    /// The pairs (avoid rows) a run records from it by default: the paper's 1200 from a
    /// script, a newcomer's few hundred from a person.
    pub fn default_pairs(self) -> usize {
        match self {
            Teacher::Script | Teacher::Consistent => 1200,
            Teacher::Careful => 300,
            Teacher::Hasty => 250,
            Teacher::Straight => 350,
            Teacher::OneSided => 300,
        }
    }
}

impl std::str::FromStr for Teacher {
    type Err = ValueError;
    fn from_str(s: &str) -> Result<Teacher, ValueError> {
        Teacher::ALL.into_iter().find(|t| t.name() == s.trim()).ok_or_else(|| {
            ValueError(format!("unknown teacher `{s}`; expected one of {}", Teacher::ALL.map(Teacher::name).join(", ")))
        })
    }
}

/// The scripted supervisor that makes demonstrations where no person is at hand.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorConfig {
    /// Who makes each run's demonstrations (no `--demos` file): `script` (this
    /// supervisor), `consistent`, or a person-like teacher (`careful`, `hasty`,
    /// `straight`, `one-sided`).
    pub teacher: Teacher,
    /// Its largest turn toward the goal (degrees).
    pub seek_max_turn_deg: f64,
    /// Noise of its goal-seeking commands (sd, degrees).
    pub seek_noise_deg: f64,
    /// Its turn in front of an obstacle (degrees).
    pub avoid_turn_deg: f64,
    /// Noise of its avoidance commands (sd, degrees).
    pub avoid_noise_deg: f64,
    /// Steer away from a side obstacle by gain * x_side degrees.
    pub side_gain_deg: f64,
    /// The chosen side is kept until this many steps pass with nothing detected.
    pub encounter_release_steps: u32,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            teacher: Teacher::Script,
            seek_max_turn_deg: 20.0,
            seek_noise_deg: 2.0,
            avoid_turn_deg: 45.0,
            avoid_noise_deg: 5.0,
            side_gain_deg: 80.0,
            encounter_release_steps: 5,
        }
    }
}

/// The parameters of the methods that learn from demonstrations beyond Eq. 8 and SFSL-P
/// (`docs/model.md`, "Learning from demonstrations"). Each method reads its own keys;
/// FSL and the paper's methods read none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TeachConfig {
    /// `sfsl-bias`: β of the fixed bias, Eq. 8's worths times β added to the learned
    /// worths wherever a candidate is picked (1: the paper's worths as they are).
    pub bias_scale: f64,
    /// `sfsl-pass`: the reward of an avoidance step whose next state is goal seeking with
    /// no failure (the obstacle passed), added to Eq. 10's.
    pub pass_bonus: f64,
    /// `sfsl-guide`: the guide drives the avoidance steps of the first `guide_steps`
    /// steps of an episode, ...
    pub guide_steps: u32,
    /// ... fewer as the learner's own streak of successful episodes grows: none after
    /// this many in a row, ...
    pub guide_streak: u32,
    /// ... and fewer episode by episode: none after this episode (a poor guide, whose
    /// episodes never succeed, hands over by then).
    pub guide_episodes: u32,
    /// `sfsl-margin`: the margin by which the demonstrated candidate is kept above the
    /// rule's others, ...
    pub margin: f64,
    /// ... halved after this many updates of the rule, ...
    pub margin_tau: f64,
    /// ... pulled with this weight of the learning rate (DQfD's λ).
    pub margin_weight: f64,
    /// `sfsl-outcome`: the temperature of the advantage weights exp(A / β) of the pairs
    /// (A: a pair's return less the recording's mean, in Eq. 10's units).
    pub outcome_beta: f64,
    /// `sfsl-outcome`: the pairs at which a rule's confidence is half.
    pub outcome_n0: f64,
    /// `sfsl-return`: the pairs of no evidence (return 0) each demonstrated candidate's
    /// start is shrunk by: w = Σ μ G / (Σ μ + n0).
    pub return_n0: f64,
    /// `sfsl-return`: where a rule's best demonstrated candidate earned a positive return,
    /// its never-demonstrated candidates start this far below 0 (0: FSL's untried worth;
    /// elsewhere they stay at 0).
    pub return_untried: f64,
}

impl Default for TeachConfig {
    fn default() -> Self {
        Self {
            bias_scale: 1.0,
            pass_bonus: 0.5,
            guide_steps: 30,
            guide_streak: 3,
            guide_episodes: 5,
            margin: 0.05,
            margin_tau: 3.0,
            margin_weight: 1.0,
            outcome_beta: 1.0,
            outcome_n0: 20.0,
            return_n0: 5.0,
            return_untried: 0.0,
        }
    }
}

/// The TOML text of `v`: the one writer of the TOML files sfsl makes (configurations,
/// controllers, a sweep's best cell, the parameters of a report). A value TOML cannot hold
/// is an error for the caller to report, never an empty text.
pub fn toml_text<T: Serialize + ?Sized>(v: &T) -> Result<String, ValueError> {
    toml::to_string(v).map_err(|e| ValueError(format!("cannot be written as TOML: {e}")))
}

impl Config {
    /// FNV-1a of the configuration's TOML, hexadecimal: the one hash of a configuration
    /// (a controller file's `config_hash`, a calibration state's key).
    pub fn hash(&self) -> Result<String, ValueError> {
        Ok(format!("{:016x}", crate::files::fnv1a(toml_text(self)?.as_bytes())))
    }

    /// FNV-1a of the robot's and the sensors' sections alone: what decides the readings
    /// and the motion a recording holds (a demonstration file's stamp), whatever the
    /// learners' keys. Two configurations of one world give one hash.
    pub fn world_hash(&self) -> Result<String, ValueError> {
        #[derive(Serialize)]
        struct World<'a> {
            robot: &'a RobotConfig,
            sensors: &'a SensorConfig,
        }
        let text = toml_text(&World { robot: &self.robot, sensors: &self.sensors })?;
        Ok(format!("{:016x}", crate::files::fnv1a(text.as_bytes())))
    }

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

    /// Checks every key against its range ([`Config::ranges`]): the first key outside
    /// its range is named with the range.
    pub fn validate(&self) -> Result<(), ValueError> {
        for r in Config::ranges() {
            let v = (r.get)(self);
            if !r.contains(v) {
                return Err(format!("{} must be {}, got {v}", r.key, r.describe()).into());
            }
        }
        if self.reward.near_n > self.reward.failure_n {
            return Err(format!(
                "reward.near_n must not exceed reward.failure_n ({}), got {}",
                self.reward.failure_n, self.reward.near_n
            )
            .into());
        }
        Ok(())
    }

    /// The valid range of every numeric key: finite, and within bounds that keep the model
    /// meaningful (a sensor never reads more than 3500, a rotation is at most 180 degrees,
    /// a step at most 10 cm...). `docs/configuration.md` lists the same table.
    pub fn ranges() -> Vec<KeyRange> {
        let r = |key, lo, lo_open, hi, get: fn(&Config) -> f64| KeyRange { key, lo, lo_open, hi, get };
        vec![
            r("robot.radius_cm", 0.0, true, 50.0, |c| c.robot.radius_cm),
            r("robot.axle_cm", 0.0, true, 50.0, |c| c.robot.axle_cm),
            r("robot.wheel_diameter_cm", 0.0, true, 50.0, |c| c.robot.wheel_diameter_cm),
            r("robot.pulses_per_rev", 1.0, false, 1e6, |c| c.robot.pulses_per_rev),
            r("robot.cm_per_pulse", 0.0, true, 1.0, |c| c.robot.cm_per_pulse),
            r("robot.step_cm", 0.0, true, 10.0, |c| c.robot.step_cm),
            r("sensors.detect_threshold", 0.0, true, 3500.0, |c| c.sensors.detect_threshold),
            r("sensors.range_scale", 0.0, true, 10.0, |c| c.sensors.range_scale),
            r("sensors.noise_scale", 0.0, false, 100.0, |c| c.sensors.noise_scale),
            r("control.seek_max_turn_deg", 0.0, false, 45.0, |c| c.control.seek_max_turn_deg),
            r("fuzzy.near_full", 0.0, true, 1.0, |c| c.fuzzy.near_full),
            r("fsl.gamma", 0.0, false, 1.0, |c| c.fsl.gamma),
            r("fsl.alpha0", 0.0, false, 10.0, |c| c.fsl.alpha0),
            r("fsl.tau", 0.0, true, 1e12, |c| c.fsl.tau),
            r("fsl.temperature", 1e-12, false, 1e6, |c| c.fsl.temperature),
            r("fsl.lambda", 0.0, false, 1.0, |c| c.fsl.lambda),
            r("reward.failure_n", 0.0, true, 14_000.0, |c| c.reward.failure_n),
            r("reward.near_n", 0.0, false, 14_000.0, |c| c.reward.near_n),
            r("reward.near_reward", -1e6, false, 1e6, |c| c.reward.near_reward),
            r("reward.goal_reward", -1e6, false, 1e6, |c| c.reward.goal_reward),
            r("reward.failure_reward", -1e6, false, 1e6, |c| c.reward.failure_reward),
            r("reward.away_penalty", -1e6, false, 1e6, |c| c.reward.away_penalty),
            r("protocol.max_steps", 1.0, false, 1e6, |c| f64::from(c.protocol.max_steps)),
            r("protocol.max_episodes", 1.0, false, 1e5, |c| f64::from(c.protocol.max_episodes)),
            r("protocol.success_streak", 1.0, false, f64::from(u32::MAX), |c| f64::from(c.protocol.success_streak)),
            r("protocol.goal_radius_cm", 0.0, true, 100.0, |c| c.protocol.goal_radius_cm),
            r("protocol.min_start_goal_cm", 0.0, false, 10_000.0, |c| c.protocol.min_start_goal_cm),
            r("protocol.clearance_cm", 0.0, false, 100.0, |c| c.protocol.clearance_cm),
            r("protocol.backup_cm", 0.0, false, 20.0, |c| c.protocol.backup_cm),
            r("protocol.recovery_turn_deg", 0.0, false, 180.0, |c| c.protocol.recovery_turn_deg),
            r("protocol.early_episodes", 0.0, false, 1e5, |c| f64::from(c.protocol.early_episodes)),
            r("init.top_rules", 1.0, false, 24.0, |c| c.init.top_rules as f64),
            r("init.scaled_k", 0.0, false, 1e6, |c| c.init.scaled_k),
            r("init.pessimistic_k", 0.0, false, 1e6, |c| c.init.pessimistic_k),
            r("init.pessimistic_b", 0.0, false, 1e6, |c| c.init.pessimistic_b),
            r("lse.svd_cutoff", 0.0, false, 0.5, |c| c.lse.svd_cutoff),
            r("supervisor.seek_max_turn_deg", 0.0, false, 45.0, |c| c.supervisor.seek_max_turn_deg),
            r("supervisor.seek_noise_deg", 0.0, false, 90.0, |c| c.supervisor.seek_noise_deg),
            r("supervisor.avoid_turn_deg", 0.0, false, 45.0, |c| c.supervisor.avoid_turn_deg),
            r("supervisor.avoid_noise_deg", 0.0, false, 90.0, |c| c.supervisor.avoid_noise_deg),
            r("supervisor.side_gain_deg", 0.0, false, 1000.0, |c| c.supervisor.side_gain_deg),
            r("supervisor.encounter_release_steps", 0.0, false, 1e6, |c| {
                f64::from(c.supervisor.encounter_release_steps)
            }),
            r("teach.bias_scale", 0.0, false, 1e6, |c| c.teach.bias_scale),
            r("teach.pass_bonus", -1e6, false, 1e6, |c| c.teach.pass_bonus),
            r("teach.guide_steps", 0.0, false, 1e6, |c| f64::from(c.teach.guide_steps)),
            r("teach.guide_streak", 1.0, false, 1e6, |c| f64::from(c.teach.guide_streak)),
            r("teach.guide_episodes", 1.0, false, 1e6, |c| f64::from(c.teach.guide_episodes)),
            r("teach.margin", 0.0, false, 1e6, |c| c.teach.margin),
            r("teach.margin_tau", 0.0, true, 1e12, |c| c.teach.margin_tau),
            r("teach.margin_weight", 0.0, false, 1e3, |c| c.teach.margin_weight),
            r("teach.outcome_beta", 0.0, true, 1e6, |c| c.teach.outcome_beta),
            r("teach.outcome_n0", 0.0, false, 1e6, |c| c.teach.outcome_n0),
            r("teach.return_n0", 0.0, false, 1e6, |c| c.teach.return_n0),
            r("teach.return_untried", 0.0, false, 1e6, |c| c.teach.return_untried),
        ]
    }
}

/// The valid range of one key: finite, above `lo` (or at it, unless `lo_open`) and at most
/// `hi`.
#[derive(Clone, Copy)]
pub struct KeyRange {
    /// The key (`section.name`).
    pub key: &'static str,
    /// The lower bound.
    pub lo: f64,
    /// Whether the lower bound is excluded.
    pub lo_open: bool,
    /// The upper bound (included).
    pub hi: f64,
    /// The key's value in a configuration.
    pub get: fn(&Config) -> f64,
}

impl KeyRange {
    /// Whether `v` is finite and within the range.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.hi && if self.lo_open { v > self.lo } else { v >= self.lo }
    }

    /// "within (0, 50]", the form the messages and the docs use.
    pub fn describe(&self) -> String {
        format!("within {}{}, {}]", if self.lo_open { "(" } else { "[" }, num(self.lo), num(self.hi))
    }
}

fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) { format!("{v:e}") } else { format!("{v}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_every_key_is_checked() {
        let d = Config::default();
        d.validate().unwrap();
        let ranges = Config::ranges();
        for r in &ranges {
            assert!(r.contains((r.get)(&d)), "{} default outside {}", r.key, r.describe());
            // One value past the top and, where the bottom is not a sign bound, below it.
            for bad in [r.hi * 2.0 + 1.0, f64::NAN, f64::INFINITY, r.lo - 1.0] {
                assert!(!r.contains(bad), "{} accepts {bad}", r.key);
                let text =
                    format!("[{}]\n{} = {bad:?}\n", r.key.split('.').next().unwrap(), r.key.split('.').nth(1).unwrap());
                let text = text.replace("NaN", "nan");
                match Config::parse(Path::new("c.toml"), &text) {
                    Err(e) => assert!(e.message.contains(r.key) || e.message.contains("invalid"), "{}: {e}", r.key),
                    Ok(_) => panic!("{} = {bad} was accepted", r.key),
                }
            }
        }
        // Every key of the file format is in the table (the non-numeric ones aside).
        let table = toml::Value::try_from(&d).unwrap();
        let mut keys = Vec::new();
        for (section, t) in table.as_table().unwrap() {
            for (k, v) in t.as_table().unwrap() {
                if v.is_float() || v.is_integer() {
                    keys.push(format!("{section}.{k}"));
                }
            }
        }
        keys.sort();
        let mut listed: Vec<String> = ranges.iter().map(|r| r.key.to_string()).collect();
        listed.sort();
        assert_eq!(keys, listed);
    }

    #[test]
    fn the_documented_ranges_are_the_checked_ones() {
        let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/configuration.md")).unwrap();
        let d = Config::default();
        for r in Config::ranges() {
            let line = format!("| `{}` | {} | {} |", r.key, r.describe(), (r.get)(&d));
            assert!(doc.contains(&line), "docs/configuration.md lacks: {line}");
        }
    }

    #[test]
    fn near_n_above_failure_n_is_refused() {
        let e = Config::parse(Path::new("c.toml"), "[reward]\nnear_n = 3000.0\n").unwrap_err();
        assert!(e.message.contains("reward.near_n must not exceed reward.failure_n"), "{e}");
    }
}
