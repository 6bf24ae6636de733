//! The zero-order Takagi-Sugeno controller's antecedents (Sections 2 and 5): the inputs,
//! their normalisation and membership functions, the grid-partition rules and their
//! normalised firing strengths.
//!
//! [`INPUTS`] is the one statement of the rule encoding: each input names where its
//! value comes from (a sensor group of Eq. 7, normalised to the failure threshold of
//! Eq. 11, or the goal angle) and its membership family. The rule count, the most rules
//! firing at once, the numbering, the descriptions on screen and in files, and the C
//! export's constants and loops are all derived from it, so a new input is a line here.
//!
//! Rule numbering (1-based, on screen and in files): the inputs are digits, the first
//! the most significant, each digit a term's index. With the paper's four inputs,
//! rule = 1 + 8*t + 4*f + 2*r + l, with t in {0 Neg, 1 Zero, 2 Pos} for theta and f, r,
//! l in {0 Far, 1 Near} for front, right and left. Inside the code rules are 0-based
//! indices (rule - 1).
//!
//! [`Antecedents`] is the whole IF part in one value: the normalisation to the failure
//! threshold of Eq. 11 (the reward's `failure_n`, so the two never disagree) and the
//! membership functions.

use crate::config::{Config, FuzzyConfig};
use crate::sim::ir::GROUPS;
use crate::sim::ir::Groups;

/// A membership family: the fuzzy terms an input is partitioned into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terms {
    /// Far and Near: Near(x) = min(1, x / near_full), Far = 1 - Near, on x in [0, 1].
    NearFar,
    /// Neg, Zero and Pos: triangles centred at -1, 0 and 1 with half-width 1, on x in
    /// [-1, 1] (a partition of unity).
    Triangles,
}

impl Terms {
    /// The number of terms.
    pub const fn count(self) -> usize {
        match self {
            Terms::NearFar => 2,
            Terms::Triangles => 3,
        }
    }

    /// The most terms with a membership above zero at once (neighbours only overlap).
    pub const fn max_active(self) -> usize {
        2
    }

    /// The terms' names, in index order.
    pub const fn names(self) -> &'static [&'static str] {
        match self {
            Terms::NearFar => &["Far", "Near"],
            Terms::Triangles => &["Neg", "Zero", "Pos"],
        }
    }

    /// The memberships of `x` in each term (index order; the unused slots 0).
    pub fn memberships(self, x: f64, cfg: &FuzzyConfig) -> [f64; 3] {
        match self {
            Terms::NearFar => {
                let n = near(x, cfg);
                [1.0 - n, n, 0.0]
            }
            Terms::Triangles => theta_memberships(x),
        }
    }
}

/// Where an input's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// A sensor group of Eq. 7 (its index in [`GROUPS`]), normalised to the failure
    /// threshold n of Eq. 11: x = min(gain * S / n, 1). The gains are Eq. 11's: 4 for
    /// the sides, 1 for the front.
    Group {
        /// The group's index in [`GROUPS`].
        group: usize,
        /// Eq. 11's factor of the group.
        gain: f64,
    },
    /// The goal angle (Fig. 3): x = theta / 180 in [-1, 1].
    Theta,
}

/// One input of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input {
    /// Its name in descriptions ("θ", "front"...).
    pub name: &'static str,
    /// Its one-letter name in rule labels ("θ", "F"...).
    pub letter: &'static str,
    /// Where its value comes from.
    pub source: Source,
    /// Its membership family.
    pub terms: Terms,
}

/// The index of the group named `name` in [`GROUPS`], found at compile time (a misspelt
/// name is a build error, never a panic at run time).
#[expect(clippy::panic, reason = "only ever evaluated in constants")]
const fn group(name: &str) -> usize {
    let mut i = 0;
    while i < GROUPS.len() {
        if GROUPS[i].name.eq_ignore_ascii_case(name) {
            return i;
        }
        i += 1;
    }
    panic!("no such sensor group")
}

/// The inputs, the most significant digit of the rule number first.
pub const INPUTS: [Input; 4] = [
    Input { name: "θ", letter: "θ", source: Source::Theta, terms: Terms::Triangles },
    Input {
        name: "front",
        letter: "F",
        source: Source::Group { group: group("front"), gain: 1.0 },
        terms: Terms::NearFar,
    },
    Input {
        name: "right",
        letter: "R",
        source: Source::Group { group: group("right"), gain: 4.0 },
        terms: Terms::NearFar,
    },
    Input {
        name: "left",
        letter: "L",
        source: Source::Group { group: group("left"), gain: 4.0 },
        terms: Terms::NearFar,
    },
];

/// The number of inputs.
pub const N_INPUTS: usize = INPUTS.len();
/// Indices of the inputs in [`INPUTS`] (and in [`Normalised`]).
pub const THETA: usize = 0;
/// The front group's input.
pub const FRONT: usize = 1;
/// The right group's input.
pub const RIGHT: usize = 2;
/// The left group's input.
pub const LEFT: usize = 3;

/// The number of rules: the grid over every input's terms (24 for the paper's inputs).
pub const N_RULES: usize = {
    let (mut n, mut k) = (1, 0);
    while k < N_INPUTS {
        n *= INPUTS[k].terms.count();
        k += 1;
    }
    n
};
/// At most this many rules fire at once (16: each input has two neighbouring terms).
pub const MAX_FIRING: usize = {
    let (mut n, mut k) = (1, 0);
    while k < N_INPUTS {
        n *= INPUTS[k].terms.max_active();
        k += 1;
    }
    n
};

/// The place value of each input's digit in a rule's index.
pub const STRIDES: [usize; N_INPUTS] = {
    let mut s = [1; N_INPUTS];
    let mut k = N_INPUTS - 1;
    while k > 0 {
        s[k - 1] = s[k] * INPUTS[k].terms.count();
        k -= 1;
    }
    s
};

/// The 0-based index of the rule with these terms (one per input, in [`INPUTS`] order).
pub const fn rule_index(terms: [usize; N_INPUTS]) -> usize {
    let mut i = 0;
    let mut k = 0;
    while k < N_INPUTS {
        i += STRIDES[k] * terms[k];
        k += 1;
    }
    i
}

/// The terms of rule `index` (0-based), one per input.
pub const fn rule_terms(index: usize) -> [usize; N_INPUTS] {
    let mut t = [0; N_INPUTS];
    let mut k = 0;
    while k < N_INPUTS {
        t[k] = (index / STRIDES[k]) % INPUTS[k].terms.count();
        k += 1;
    }
    t
}

/// Rule 23, 0-based: (θ Pos, front Near, right Near, left Far), the rule whose worths
/// Fig. 10 plots.
pub const RULE_23: usize = rule_index([2, 1, 1, 0]);

/// The name of input `k`'s term in rule `index`.
pub fn term_name(index: usize, k: usize) -> &'static str {
    INPUTS[k].terms.names()[rule_terms(index)[k]]
}

/// Human description of a rule, e.g. "θ Pos, front Near, right Near, left Far".
pub fn describe_rule(index: usize) -> String {
    INPUTS.iter().enumerate().map(|(k, p)| format!("{} {}", p.name, term_name(index, k))).collect::<Vec<_>>().join(", ")
}

/// A rule in letters: the goal angle's term, then one letter per sensor input ("θP NNF").
pub fn short_rule(index: usize) -> String {
    let mut s = String::new();
    for (k, input) in INPUTS.iter().enumerate() {
        let letter = &term_name(index, k)[..1];
        match input.source {
            Source::Theta => s = format!("{s}{}{letter} ", input.letter),
            Source::Group { .. } => s.push_str(letter),
        }
    }
    s.trim_end().to_string()
}

/// The antecedent part of the controller: what turns a reading into firing strengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Antecedents {
    /// The membership functions' settings.
    pub fuzzy: FuzzyConfig,
    /// The failure threshold of Eq. 11 that the inputs are normalised to.
    pub failure_n: f64,
}

impl Antecedents {
    /// The antecedents of `cfg`.
    pub fn new(cfg: &Config) -> Antecedents {
        Antecedents { fuzzy: cfg.fuzzy, failure_n: cfg.reward.failure_n }
    }

    /// The normalised inputs of a reading.
    pub fn inputs(&self, g: &Groups, theta_deg: f64) -> Normalised {
        Normalised::new(g, theta_deg, self.failure_n)
    }

    /// The firing strengths of a reading.
    pub fn firing(&self, g: &Groups, theta_deg: f64) -> Firing {
        Firing::new(&self.inputs(g, theta_deg), &self.fuzzy)
    }
}

/// The normalised controller inputs, in [`INPUTS`] order (index them with [`THETA`],
/// [`FRONT`], [`RIGHT`], [`LEFT`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalised(pub [f64; N_INPUTS]);

impl Normalised {
    /// Normalises the sensor groups to the failure threshold `n` of Eq. 11 (2500 by
    /// default), x = min(gain * S / n, 1), and theta to [-1, 1] (0 when not finite).
    pub fn new(g: &Groups, theta_deg: f64, n: f64) -> Normalised {
        Normalised(INPUTS.map(|input| match input.source {
            Source::Group { group, gain } => (gain * (GROUPS[group].get)(g) / n).clamp(0.0, 1.0),
            Source::Theta => {
                if theta_deg.is_finite() {
                    (theta_deg / 180.0).clamp(-1.0, 1.0)
                } else {
                    0.0
                }
            }
        }))
    }
}

/// Near(x) = min(1, x / near_full); Far = 1 - Near.
pub fn near(x: f64, cfg: &FuzzyConfig) -> f64 {
    (x / cfg.near_full).clamp(0.0, 1.0)
}

/// Theta's three triangles (Neg, Zero, Pos) centred at -1, 0, 1, half-width 1.
pub fn theta_memberships(x: f64) -> [f64; 3] {
    let x = x.clamp(-1.0, 1.0);
    [(-x).max(0.0), 1.0 - x.abs(), x.max(0.0)]
}

/// The rules that fire for one input, with their normalised strengths mu_i > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firing {
    /// The firing rules (0-based), in rule order.
    pub rules: [u8; MAX_FIRING],
    /// Their normalised strengths.
    pub mu: [f64; MAX_FIRING],
    /// How many fire.
    pub len: usize,
}

impl Firing {
    /// Product t-norm over the grid, normalised to sum to 1; only rules with mu > 0, in
    /// rule order (the first input's terms outermost). The product is taken input by
    /// input from the first (the C export multiplies in the same order).
    pub fn new(x: &Normalised, cfg: &FuzzyConfig) -> Firing {
        // Each input's terms with a membership above zero (at most two, neighbours).
        let mut terms = [[0usize; 2]; N_INPUTS];
        let mut degree = [[0.0f64; 2]; N_INPUTS];
        let mut active = [0usize; N_INPUTS];
        for (k, input) in INPUTS.iter().enumerate() {
            let m = input.terms.memberships(x.0[k], cfg);
            for (t, &v) in m.iter().enumerate().take(input.terms.count()) {
                if v > 0.0 && active[k] < 2 {
                    terms[k][active[k]] = t;
                    degree[k][active[k]] = v;
                    active[k] += 1;
                }
            }
            if active[k] == 0 {
                return Firing { rules: [0; MAX_FIRING], mu: [0.0; MAX_FIRING], len: 0 };
            }
        }
        let mut out = Firing { rules: [0; MAX_FIRING], mu: [0.0; MAX_FIRING], len: 0 };
        let mut sum = 0.0;
        // An odometer over the active terms, the last input turning fastest.
        let mut at = [0usize; N_INPUTS];
        loop {
            let mut m = degree[0][at[0]];
            let mut rule = STRIDES[0] * terms[0][at[0]];
            for k in 1..N_INPUTS {
                m *= degree[k][at[k]];
                rule += STRIDES[k] * terms[k][at[k]];
            }
            if m > 0.0 && out.len < MAX_FIRING {
                out.rules[out.len] = rule as u8;
                out.mu[out.len] = m;
                out.len += 1;
                sum += m;
            }
            let mut k = N_INPUTS;
            loop {
                if k == 0 {
                    if sum > 0.0 {
                        for v in &mut out.mu[..out.len] {
                            *v /= sum;
                        }
                    }
                    return out;
                }
                k -= 1;
                at[k] += 1;
                if at[k] < active[k] {
                    break;
                }
                at[k] = 0;
            }
        }
    }

    /// The firing rules and their strengths.
    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.rules[..self.len].iter().zip(&self.mu[..self.len]).map(|(&r, &m)| (r as usize, m))
    }

    /// The strengths of all the rules (zeros included).
    pub fn dense(&self) -> [f64; N_RULES] {
        let mut d = [0.0; N_RULES];
        for (r, m) in self.iter() {
            d[r] = m;
        }
        d
    }

    /// Strength of one rule (0-based).
    pub fn mu_of(&self, rule: usize) -> f64 {
        self.iter().find(|&(r, _)| r == rule).map_or(0.0, |(_, m)| m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> FuzzyConfig {
        FuzzyConfig::default()
    }

    #[test]
    fn rule_23_is_theta_pos_front_near_right_near_left_far() {
        assert_eq!(RULE_23 + 1, 23);
        assert_eq!(describe_rule(22), "θ Pos, front Near, right Near, left Far");
        assert_eq!(describe_rule(0), "θ Neg, front Far, right Far, left Far");
        assert_eq!(
            (short_rule(22), short_rule(0), short_rule(13)),
            ("θP NNF".into(), "θN FFF".into(), "θZ NFN".into())
        );
    }

    #[test]
    fn the_encoding_is_the_papers_formula() {
        // rule = 1 + 8 t + 4 f + 2 r + l, 24 rules, at most 16 firing.
        assert_eq!((N_RULES, MAX_FIRING, STRIDES), (24, 16, [8, 4, 2, 1]));
        for t in 0..3 {
            for f in 0..2 {
                for r in 0..2 {
                    for l in 0..2 {
                        let i = rule_index([t, f, r, l]);
                        assert_eq!(i, 8 * t + 4 * f + 2 * r + l);
                        assert_eq!(rule_terms(i), [t, f, r, l]);
                    }
                }
            }
        }
        assert_eq!(INPUTS[FRONT].source, Source::Group { group: 1, gain: 1.0 });
        assert_eq!(GROUPS[1].name, "front");
    }

    #[test]
    fn normalisation_follows_eq11_thresholds() {
        let g = Groups { left: 312.5, front: 1250.0, right: 1000.0 };
        let x = Normalised::new(&g, 90.0, 2500.0);
        assert_eq!(x.0, [0.5, 0.5, 1.0, 0.5]);
        // A swept failure threshold moves the normalisation with it.
        let mut cfg = Config::default();
        cfg.reward.failure_n = 5000.0;
        let x = Antecedents::new(&cfg).inputs(&g, 90.0);
        assert_eq!((x.0[LEFT], x.0[FRONT], x.0[RIGHT]), (0.25, 0.25, 0.8));
    }

    #[test]
    fn hand_worked_firing_strengths() {
        // x_left = 0.05 -> Near 0.2; x_front = 0.1 -> Near 0.4; x_right = 0.5 -> Near 1;
        // theta = 0.25 -> Zero 0.75, Pos 0.25.
        let x = Normalised([0.25, 0.1, 0.5, 0.05]);
        let f = Firing::new(&x, &cfg());
        assert_eq!(f.len, 8);
        let d = f.dense();
        // Rule 23 (Pos, front Near, right Near, left Far): 0.25 * 0.4 * 1 * 0.8.
        assert!((d[22] - 0.08).abs() < 1e-12);
        // Rule 15 (Zero, front Near, right Near, left Far): 0.75 * 0.4 * 0.8.
        assert!((d[rule_index([1, 1, 1, 0])] - 0.24).abs() < 1e-12);
        assert!((d.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(d[rule_index([2, 1, 0, 0])], 0.0);
        // In rule order, the first input outermost.
        assert!(f.rules[..f.len].windows(2).all(|w| w[0] < w[1]), "{:?}", &f.rules[..f.len]);
    }

    #[test]
    fn corners_fire_one_rule() {
        let x = Normalised([1.0, 1.0, 1.0, 0.0]);
        let f = Firing::new(&x, &cfg());
        assert_eq!(f.len, 1);
        assert_eq!(f.rules[0], 22);
        assert_eq!(f.mu[0], 1.0);
    }

    #[test]
    fn theta_triangles_partition_unity() {
        for k in -100..=100 {
            let m = theta_memberships(k as f64 / 100.0);
            assert!((m.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(theta_memberships(-1.0), [1.0, 0.0, 0.0]);
    }
}
