//! Methods: named recipes for an agent, from the demonstrations' [`Supervision`] to the
//! agent that learns (or is tested) under the protocol. The names are those of
//! `--methods`, the labels those of tables and screens.

use std::fmt;
use std::str::FromStr;

use super::{Agent, Consequents, REGISTRY, SimRng};
use crate::config::Config;
use crate::error::ValueError;
use crate::learn::Supervision;

/// One entry of the registry.
#[derive(Clone, Copy)]
pub struct MethodInfo {
    /// The `--methods` name, lowercase.
    pub name: &'static str,
    /// The label of tables and screens.
    pub label: &'static str,
    /// What the agent starts from and how it learns, in one line (the worth
    /// initialisation screen's title).
    pub about: &'static str,
    /// Whether the method has a learning phase (LDI, Failure Rate 1).
    pub learns: bool,
    /// Whether it needs demonstrations.
    pub supervised: bool,
    /// The initial agent. The generator is the run's `INIT` stream.
    pub build: fn(&Supervision, &Config, &mut SimRng) -> Box<dyn Agent>,
    /// The agent that goes on learning from saved consequents after `steps` learning
    /// steps (a resumed run); `None` when the consequents are not this method's kind.
    pub resume: fn(&Consequents, u64, &Config) -> Option<Box<dyn Agent>>,
    /// The same learner without the demonstrations, when that is not FSL (the registry
    /// name): what the demonstrations' own part of the method is tested against.
    pub control: Option<&'static str>,
}

/// A method of the registry.
#[derive(Clone, Copy)]
pub struct Method(&'static MethodInfo);

impl Method {
    /// Supervised Fuzzy Sarsa Learning: Eq. 8's start, then FSL.
    pub const SFSL: Method = Method(&super::fuzzy_sarsa::SFSL);
    /// Fuzzy Sarsa Learning from w = 0.
    pub const FSL: Method = Method(&super::fuzzy_sarsa::FSL);
    /// The least-squares baseline (no learning).
    pub const LSE: Method = Method(&super::least_squares::LSE);
    /// SFSL with the pessimistic start (beyond the paper).
    pub const SFSL_P: Method = Method(&super::fuzzy_sarsa::SFSL_P);

    /// The demonstrations' controller tested as it is (no learning).
    pub const INIT: Method = Method(&super::greedy::INIT);
    /// SFSL-R: each demonstrated candidate starts at the return it earned, with the
    /// passing bonus (the method of the teaching round, `docs/model.md`).
    pub const SFSL_RETURN: Method = Method(&super::shaped::SFSL_RETURN);

    /// The default methods of `--batch`: the paper's three and SFSL-P beside them.
    pub const DEFAULT: [Method; 4] = [Method::SFSL, Method::FSL, Method::LSE, Method::SFSL_P];

    /// Every registered method.
    pub fn all() -> impl Iterator<Item = Method> {
        REGISTRY.iter().map(Method)
    }

    /// The registry name (`sfsl`, `fsl-lambda`...), as the command line and files give it.
    pub fn name(self) -> &'static str {
        self.0.name
    }

    /// The label in tables and figures (`SFSL`, `FSL-lambda`...).
    pub fn label(self) -> &'static str {
        self.0.label
    }

    /// One line on what the method is (`--help`).
    pub fn about(self) -> &'static str {
        self.0.about
    }

    /// Whether it learns (has a learning phase, an LDI and a Failure Rate 1).
    pub fn learns(self) -> bool {
        self.0.learns
    }

    /// Whether it starts from demonstrations.
    pub fn supervised(self) -> bool {
        self.0.supervised
    }

    /// The initial agent of this method.
    pub fn build(self, s: &Supervision, cfg: &Config, rng: &mut SimRng) -> Box<dyn Agent> {
        (self.0.build)(s, cfg, rng)
    }

    /// This method's agent going on from saved consequents after `steps` learning steps.
    pub fn resume(self, c: &Consequents, steps: u64, cfg: &Config) -> Option<Box<dyn Agent>> {
        (self.0.resume)(c, steps, cfg)
    }

    /// The same learner without the demonstrations, when that is not FSL.
    pub fn control(self) -> Option<Method> {
        self.0.control.and_then(|n| n.parse().ok())
    }

    /// The position in the registry (a stable colour index for figures).
    pub fn index(self) -> usize {
        REGISTRY.iter().position(|m| m.name == self.0.name).unwrap_or(0)
    }
}

impl PartialEq for Method {
    fn eq(&self, other: &Method) -> bool {
        self.0.name == other.0.name
    }
}

impl Eq for Method {}

impl std::hash::Hash for Method {
    fn hash<H: std::hash::Hasher>(&self, h: &mut H) {
        self.0.name.hash(h);
    }
}

impl fmt::Debug for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Method({})", self.0.name)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = ValueError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let want = s.trim().to_ascii_lowercase();
        Method::all().find(|m| m.name() == want).ok_or_else(|| {
            ValueError(format!(
                "unknown method `{s}`; expected one of {}",
                Method::all().map(Method::name).collect::<Vec<_>>().join(", ")
            ))
        })
    }
}

/// Parses a comma-separated list of methods, keeping the given order, no repeats.
pub fn parse_list(s: &str) -> Result<Vec<Method>, ValueError> {
    let mut out = Vec::new();
    for part in s.split(',').filter(|p| !p.trim().is_empty()) {
        let m: Method = part.parse()?;
        if out.contains(&m) {
            return Err(format!("method `{m}` is listed twice").into());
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
    fn names_round_trip_and_are_unique() {
        let names: Vec<&str> = Method::all().map(Method::name).collect();
        for (i, m) in Method::all().enumerate() {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
            assert_eq!(m.index(), i);
            assert!(!names[i + 1..].contains(&m.name()), "{m} is registered twice");
            assert_eq!(m.name(), m.name().to_ascii_lowercase());
            // A control is a registered method that needs no demonstrations.
            if let Some(c) = m.0.control {
                let c: Method = c.parse().unwrap();
                assert!(!c.supervised() && c.learns(), "{m}'s control {c}");
            }
        }
        assert!("sarsa".parse::<Method>().is_err());
        assert_eq!(parse_list("sfsl,fsl,lse").unwrap(), vec![Method::SFSL, Method::FSL, Method::LSE]);
        assert!(parse_list("sfsl,sfsl").is_err());
        assert!(parse_list("").is_err());
    }

    #[test]
    fn only_the_unsupervised_learners_build_without_demonstrations() {
        let cfg = Config::default();
        let none = Supervision::none(&cfg);
        let mut rng = crate::seeds::rng_for(1, &[]);
        for m in Method::all() {
            let a = m.build(&none, &cfg, &mut rng);
            if !m.supervised() {
                assert!(a.worths().is_some_and(|w| w.0.iter().flatten().all(|&v| v == 0.0)), "{m} starts at w = 0");
            }
            assert_eq!(a.learning_steps(), 0, "{m}");
        }
    }
}
