//! Agents: what chooses the rotation from an [`Observation`] and learns from the
//! [`Transition`] that follows. The learning protocol ([`crate::experiment`]) drives an
//! [`Env`](crate::task::Env) and an agent and knows neither's insides: an agent's state
//! (worths, the pending Sarsa pick, traces) is the agent's.
//!
//! **Why a trait, not an enum.** A learner is one file: its agent type, its
//! `impl Agent`, its [`MethodInfo`] entries and its tests, registered in the registry
//! below. An enum would put every learner's state and every learner's arm of every match
//! in one type. The protocol holds a `Box<dyn Agent>`; two virtual calls a control step
//! cost nothing beside the ray casts. The generator is the concrete [`SimRng`] rather
//! than a generic parameter, so the trait is object safe and the random draws are not
//! dispatched through a vtable.
//!
//! The agents here:
//! - [`FuzzySarsa`]: Fuzzy Sarsa Learning (Eqs. 2-6) or, with the Q-learning bootstrap,
//!   Fuzzy Q-Learning, from any start (w = 0, Eq. 8, SFSL-P...);
//! - [`SarsaLambda`]: Fuzzy Sarsa(λ) with replacing eligibility traces;
//! - [`Greedy`]: the test phase's policy over learned worths (argmax per rule);
//! - [`LeastSquares`]: the supervised baseline's consequents, no learning.
//!
//! Every one of them shares the architecture of Section 3.2 ([`Controller`]): goal seeking
//! when nothing is sensed, the fuzzy module otherwise; only avoidance steps are learned.

mod biased;
mod fuzzy_sarsa;
mod greedy;
mod guided;
mod least_squares;
mod margin;
mod method;
mod outcome;
mod sarsa_lambda;
mod shaped;

pub use biased::Biased;
pub use fuzzy_sarsa::{Bootstrap, FuzzySarsa};
pub use greedy::Greedy;
pub use guided::Guided;
pub use least_squares::LeastSquares;
pub use margin::Margin;
pub use method::{Method, MethodInfo, parse_list};
pub use sarsa_lambda::SarsaLambda;
pub use shaped::Shaped;

use crate::config::Config;
use crate::control::behaviour::seek_command;
use crate::control::fuzzy::{Antecedents, Firing, N_RULES};
use crate::learn::fsl::Worths;
use crate::seeds::SimRng;
use crate::task::{Observation, Transition};

/// A controller of the robot: acts on observations, and may learn from transitions.
pub trait Agent: Send {
    /// The rotation for this observation: degrees, controller convention (+ clockwise);
    /// the environment clamps it to [-45, 45].
    fn act(&mut self, obs: &Observation, rng: &mut SimRng) -> f64;

    /// Learns from the transition that followed the last [`Agent::act`]. The default
    /// learns nothing.
    fn learn(&mut self, _t: &Transition, _rng: &mut SimRng) {}

    /// Forgets what belongs to one episode (a pending pick, traces): called at the start
    /// of every episode.
    fn reset(&mut self) {}

    /// The controller the test phase drives: greedy, not learning.
    fn greedy(&self) -> Box<dyn Agent>;

    /// The worths w_ij, for agents that have them (screens, traces, reports).
    fn worths(&self) -> Option<&Worths> {
        None
    }

    /// Learning updates made so far (the t of the learning rate).
    fn learning_steps(&self) -> u64 {
        0
    }

    /// The learning rate its next update uses, for agents that learn (the workbench
    /// shows the agent's own, never one recomputed from a configuration).
    fn learning_rate(&self) -> Option<f64> {
        None
    }

    /// What a saved controller keeps of this agent: its worths, or its fixed
    /// consequents; `None` for an agent with neither.
    fn consequents(&self) -> Option<Consequents> {
        self.worths().cloned().map(Consequents::Worths)
    }
}

/// The learned part of a fuzzy controller, as a controller file keeps it.
#[derive(Debug, Clone, PartialEq)]
#[expect(clippy::large_enum_variant, reason = "made once per saved or loaded file, never in a loop")]
pub enum Consequents {
    /// The worths w_ij of every rule's 13 candidates (the fuzzy learners).
    Worths(Worths),
    /// One real consequent per rule (the least-squares baseline).
    Fixed([f64; N_RULES]),
}

/// The test-phase controller of saved consequents: greedy over worths (ties broken by
/// the generator, as the batch's test phase does), or the fixed consequents.
pub fn test_agent(c: &Consequents, ctl: Controller) -> Box<dyn Agent> {
    match c {
        Consequents::Worths(w) => Box::new(Greedy::new(w.clone(), ctl)),
        Consequents::Fixed(q) => Box::new(LeastSquares::from_consequents(*q, ctl)),
    }
}

/// Every method the batch and the workbench know, in this order in help and messages.
/// A new learner is one file plus its entries here.
pub(crate) const REGISTRY: &[MethodInfo] = &[
    fuzzy_sarsa::SFSL,
    fuzzy_sarsa::FSL,
    least_squares::LSE,
    fuzzy_sarsa::SFSL_P,
    fuzzy_sarsa::SFSL_SCALED,
    fuzzy_sarsa::FSL_P,
    fuzzy_sarsa::SFSL_P_SHUFFLED,
    fuzzy_sarsa::FQL,
    fuzzy_sarsa::SFQL,
    greedy::INIT,
    sarsa_lambda::FSL_LAMBDA,
    sarsa_lambda::SFSL_LAMBDA,
    biased::SFSL_BIAS,
    shaped::SFSL_PASS,
    shaped::FSL_PASS,
    shaped::SFSL_RETURN,
    guided::SFSL_GUIDE,
    margin::SFSL_MARGIN,
    outcome::SFSL_OUTCOME,
];

/// The architecture every fuzzy agent shares (Section 3.2): goal seeking rotates by
/// clamp(theta, +-20) when nothing is sensed; otherwise the fuzzy module's rules fire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    /// The fuzzy IF part: normalisation and membership.
    pub antecedents: Antecedents,
    /// Goal seeking's largest turn, degrees.
    pub seek_max_turn_deg: f64,
}

impl Controller {
    /// The controller of `cfg`.
    pub fn new(cfg: &Config) -> Controller {
        Controller { antecedents: Antecedents::new(cfg), seek_max_turn_deg: cfg.control.seek_max_turn_deg }
    }

    /// Goal seeking's rotation.
    pub fn seek(&self, obs: &Observation) -> f64 {
        seek_command(obs.theta_deg, self.seek_max_turn_deg)
    }

    /// The firing strengths of an observation.
    pub fn firing(&self, obs: &Observation) -> Firing {
        self.antecedents.firing(&obs.groups, obs.theta_deg)
    }
}
