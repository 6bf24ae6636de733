//! The methods compared, all under the same protocol (Section 5):
//! - `sfsl`: Fig. 5 / Eq. 8 worths, then FSL (the paper's method);
//! - `fsl`: w = 0, then FSL;
//! - `lse`: least-squares consequents, no RL;
//! - `sfsl-scaled`: w = k c / sum c, then FSL (an ablation of Eq. 8's normalisation);
//! - `sfsl-p`: the pessimistic variant of SPEC.md's last section, then FSL;
//! - `fsl-p`: every candidate of a demonstrated rule at -b, then FSL (control);
//! - `sfsl-p-shuffled`: SFSL-P's worths permuted within each rule, then FSL (control);
//! - `fql` / `sfql`: Fuzzy Q-Learning from w = 0 / from Eq. 8;
//! - `init`: Eq. 8's worths tested greedily, no RL.

use rand_chacha::ChaCha8Rng;
use std::fmt;
use std::str::FromStr;

use super::episode::{Algo, Policy};
use crate::config::Config;
use crate::learn::Worths;
use crate::learn::init::{self, Counts};
use crate::learn::lse::LseFit;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    Sfsl,
    Fsl,
    Lse,
    SfslScaled,
    SfslP,
    FslP,
    SfslPShuffled,
    Fql,
    Sfql,
    Init,
}

impl Method {
    pub const ALL: [Method; 10] = [
        Method::Sfsl,
        Method::Fsl,
        Method::Lse,
        Method::SfslP,
        Method::SfslScaled,
        Method::FslP,
        Method::SfslPShuffled,
        Method::Fql,
        Method::Sfql,
        Method::Init,
    ];

    /// The default methods of `--batch`: the paper's three and SFSL-P beside them.
    pub const DEFAULT: [Method; 4] = [Method::Sfsl, Method::Fsl, Method::Lse, Method::SfslP];

    pub fn name(self) -> &'static str {
        match self {
            Method::Sfsl => "sfsl",
            Method::Fsl => "fsl",
            Method::Lse => "lse",
            Method::SfslScaled => "sfsl-scaled",
            Method::SfslP => "sfsl-p",
            Method::FslP => "fsl-p",
            Method::SfslPShuffled => "sfsl-p-shuffled",
            Method::Fql => "fql",
            Method::Sfql => "sfql",
            Method::Init => "init",
        }
    }

    /// The label used in tables and on screen.
    pub fn label(self) -> &'static str {
        match self {
            Method::Sfsl => "SFSL",
            Method::Fsl => "FSL",
            Method::Lse => "LSE",
            Method::SfslScaled => "SFSL-scaled",
            Method::SfslP => "SFSL-P",
            Method::FslP => "FSL-P",
            Method::SfslPShuffled => "SFSL-P-shuffled",
            Method::Fql => "FQL",
            Method::Sfql => "SFQL",
            Method::Init => "init",
        }
    }

    /// Whether the method has a learning phase (LDI, Failure Rate 1).
    pub fn learns(self) -> bool {
        !matches!(self, Method::Lse | Method::Init)
    }

    /// Whether the method needs demonstrations.
    pub fn supervised(self) -> bool {
        !matches!(self, Method::Fsl | Method::Fql)
    }

    /// The initial policy, from the demonstration counts and the least-squares fit.
    pub fn initial_policy(self, cfg: &Config, counts: &Counts, lse: &LseFit, rng: &mut ChaCha8Rng) -> Policy {
        let i = &cfg.init;
        let learn = |worths: Worths, algo| Policy::Learn { worths, algo };
        match self {
            Method::Sfsl => learn(init::paper_worths(counts), Algo::Sarsa),
            Method::Fsl => learn(Worths::default(), Algo::Sarsa),
            Method::Lse => Policy::Lse(lse.clone()),
            Method::SfslScaled => learn(init::scaled_worths(counts, i.scaled_k), Algo::Sarsa),
            Method::SfslP => learn(init::pessimistic_worths(counts, i.pessimistic_k, i.pessimistic_b), Algo::Sarsa),
            Method::FslP => learn(init::flat_pessimistic_worths(counts, i.pessimistic_b), Algo::Sarsa),
            Method::SfslPShuffled => {
                let w = init::pessimistic_worths(counts, i.pessimistic_k, i.pessimistic_b);
                learn(init::shuffled(&w, rng), Algo::Sarsa)
            }
            Method::Fql => learn(Worths::default(), Algo::QLearning),
            Method::Sfql => learn(init::paper_worths(counts), Algo::QLearning),
            Method::Init => Policy::Greedy(init::paper_worths(counts)),
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL.iter().copied().find(|m| m.name() == s.trim().to_ascii_lowercase()).ok_or_else(|| {
            format!("unknown method `{s}`; expected one of {}", Method::ALL.map(Method::name).join(", "))
        })
    }
}

/// Parses a comma-separated list of methods, keeping the given order, no repeats.
pub fn parse_list(s: &str) -> Result<Vec<Method>, String> {
    let mut out = Vec::new();
    for part in s.split(',').filter(|p| !p.trim().is_empty()) {
        let m: Method = part.parse()?;
        if out.contains(&m) {
            return Err(format!("method `{m}` is listed twice"));
        }
        out.push(m);
    }
    if out.is_empty() {
        return Err("no method given".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        assert!("sarsa".parse::<Method>().is_err());
        assert_eq!(parse_list("sfsl,fsl,lse").unwrap(), vec![Method::Sfsl, Method::Fsl, Method::Lse]);
        assert!(parse_list("sfsl,sfsl").is_err());
        assert!(parse_list("").is_err());
    }
}
