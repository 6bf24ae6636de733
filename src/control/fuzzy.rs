//! The zero-order Takagi-Sugeno controller's antecedents (Sections 2 and 5): input
//! normalisation, membership functions, the 24 grid-partition rules and their
//! normalised firing strengths.
//!
//! Rule numbering (1-based, on screen and in files): rule = 1 + 8*t + 4*f + 2*r + l,
//! with t in {0 Neg, 1 Zero, 2 Pos} for theta and f, r, l in {0 Far, 1 Near} for front,
//! right and left. Inside the code rules are 0-based indices (rule - 1).
//!
//! [`Antecedents`] is the whole IF part in one value: the normalisation to the failure
//! threshold of Eq. 11 (the reward's `failure_n`, so the two never disagree) and the
//! membership functions.

use crate::config::{Config, FuzzyConfig};
use crate::sim::Groups;

pub const N_RULES: usize = 24;
/// At most 2*2*2*2 rules fire at once (theta's triangles overlap pairwise).
pub const MAX_FIRING: usize = 16;
/// Rule 23, 0-based: (θ Pos, front Near, right Near, left Far), the rule whose worths
/// Fig. 10 plots.
pub const RULE_23: usize = rule_index(2, 1, 1, 0);

/// The antecedent part of the controller: what turns a reading into firing strengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Antecedents {
    pub fuzzy: FuzzyConfig,
    /// The failure threshold of Eq. 11 that the inputs are normalised to.
    pub failure_n: f64,
}

impl Antecedents {
    pub fn new(cfg: &Config) -> Antecedents {
        Antecedents { fuzzy: cfg.fuzzy, failure_n: cfg.reward.failure_n }
    }

    /// The normalised inputs of a reading.
    pub fn inputs(&self, g: &Groups, theta_deg: f64) -> Inputs {
        Inputs::new(g, theta_deg, self.failure_n)
    }

    /// The firing strengths of a reading.
    pub fn firing(&self, g: &Groups, theta_deg: f64) -> Firing {
        Firing::new(&self.inputs(g, theta_deg), &self.fuzzy)
    }
}

/// The normalised controller inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    pub left: f64,
    pub front: f64,
    pub right: f64,
    /// theta / 180, in [-1, 1].
    pub theta: f64,
}

impl Inputs {
    /// Normalises the sensor groups to the failure threshold `n` of Eq. 11 (2500 by
    /// default) and theta to [-1, 1]: x_side = min(4 S / n, 1), x_front = min(S / n, 1).
    pub fn new(g: &Groups, theta_deg: f64, n: f64) -> Inputs {
        let side = |s: f64| (4.0 * s / n).clamp(0.0, 1.0);
        let theta = if theta_deg.is_finite() { (theta_deg / 180.0).clamp(-1.0, 1.0) } else { 0.0 };
        Inputs { left: side(g.left), front: (g.front / n).clamp(0.0, 1.0), right: side(g.right), theta }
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

/// 0-based index of the rule (t, f, r, l).
pub const fn rule_index(t: usize, f: usize, r: usize, l: usize) -> usize {
    8 * t + 4 * f + 2 * r + l
}

/// Human description of a rule, e.g. "θ Pos, front Near, right Near, left Far".
pub fn describe_rule(index: usize) -> String {
    let t = ["Neg", "Zero", "Pos"][index / 8];
    let nf = |b: usize| if b == 1 { "Near" } else { "Far" };
    format!("θ {t}, front {}, right {}, left {}", nf((index >> 2) & 1), nf((index >> 1) & 1), nf(index & 1))
}

/// The rules that fire for one input, with their normalised strengths mu_i > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Firing {
    pub rules: [u8; MAX_FIRING],
    pub mu: [f64; MAX_FIRING],
    pub len: usize,
}

impl Firing {
    /// Product t-norm over the grid, normalised to sum to 1; only rules with mu > 0.
    pub fn new(x: &Inputs, cfg: &FuzzyConfig) -> Firing {
        let two = |v: f64| {
            let n = near(v, cfg);
            [1.0 - n, n]
        };
        let (ml, mf, mr, mt) = (two(x.left), two(x.front), two(x.right), theta_memberships(x.theta));
        let mut out = Firing { rules: [0; MAX_FIRING], mu: [0.0; MAX_FIRING], len: 0 };
        let mut sum = 0.0;
        for (t, &a) in mt.iter().enumerate() {
            if a <= 0.0 {
                continue;
            }
            for (f, &b) in mf.iter().enumerate() {
                if b <= 0.0 {
                    continue;
                }
                for (r, &c) in mr.iter().enumerate() {
                    if c <= 0.0 {
                        continue;
                    }
                    for (l, &d) in ml.iter().enumerate() {
                        let m = a * b * c * d;
                        if m > 0.0 && out.len < MAX_FIRING {
                            out.rules[out.len] = rule_index(t, f, r, l) as u8;
                            out.mu[out.len] = m;
                            out.len += 1;
                            sum += m;
                        }
                    }
                }
            }
        }
        if sum > 0.0 {
            for m in &mut out.mu[..out.len] {
                *m /= sum;
            }
        }
        out
    }

    pub fn iter(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.rules[..self.len].iter().zip(&self.mu[..self.len]).map(|(&r, &m)| (r as usize, m))
    }

    /// The strengths of all 24 rules (zeros included).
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
    }

    #[test]
    fn normalisation_follows_eq11_thresholds() {
        let g = Groups { left: 312.5, front: 1250.0, right: 1000.0 };
        let x = Inputs::new(&g, 90.0, 2500.0);
        assert_eq!((x.left, x.front, x.right, x.theta), (0.5, 0.5, 1.0, 0.5));
        // A swept failure threshold moves the normalisation with it.
        let mut cfg = Config::default();
        cfg.reward.failure_n = 5000.0;
        let x = Antecedents::new(&cfg).inputs(&g, 90.0);
        assert_eq!((x.left, x.front, x.right), (0.25, 0.25, 0.8));
    }

    #[test]
    fn hand_worked_firing_strengths() {
        // x_left = 0.05 -> Near 0.2; x_front = 0.1 -> Near 0.4; x_right = 0.5 -> Near 1;
        // theta = 0.25 -> Zero 0.75, Pos 0.25.
        let x = Inputs { left: 0.05, front: 0.1, right: 0.5, theta: 0.25 };
        let f = Firing::new(&x, &cfg());
        assert_eq!(f.len, 8);
        let d = f.dense();
        // Rule 23 (Pos, front Near, right Near, left Far): 0.25 * 0.4 * 1 * 0.8.
        assert!((d[22] - 0.08).abs() < 1e-12);
        // Rule 15 (Zero, front Near, right Near, left Far): 0.75 * 0.4 * 0.8.
        assert!((d[rule_index(1, 1, 1, 0)] - 0.24).abs() < 1e-12);
        assert!((d.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(d[rule_index(2, 1, 0, 0)], 0.0);
    }

    #[test]
    fn corners_fire_one_rule() {
        let x = Inputs { left: 0.0, front: 1.0, right: 1.0, theta: 1.0 };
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
