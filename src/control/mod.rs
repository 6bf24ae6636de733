//! The controller: fuzzy antecedents, subsumption and the reward.

pub mod behaviour;
pub mod fuzzy;
pub mod reward;

pub use behaviour::{Behaviour, seek_command};
pub use fuzzy::{Firing, Inputs, N_RULES, describe_rule};
pub use reward::{Reward, closeness, reward};
