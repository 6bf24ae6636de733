//! The supervised worth initialisation (Section 4, Fig. 5, Eq. 8), its scaled variant,
//! and SFSL-P (`docs/model.md`) with its two controls.
//!
//! Fig. 5: for each demonstration pair (x_p, y_p), take the four rules with the highest
//! strength, d_1..d_4 (descending; ties by rule number; fewer when fewer fire). With
//! y' = y_p, for l = 1..4: k_l = the candidate of rule d_l nearest y' / mu_dl (ties to
//! the smaller candidate), `c[d_l][k_l] += 1`, y' -= mu_dl * o_k_l.

use rand::Rng;
use rand::seq::SliceRandom;

use super::Pair;
use super::fsl::{CANDIDATES, N_CAND, Worths};
use crate::control::fuzzy::{Antecedents, Firing, N_RULES};

/// The counters c_ij of Fig. 5.
#[derive(Debug, Clone, PartialEq)]
pub struct Counts(pub [[u32; N_CAND]; N_RULES]);

impl Default for Counts {
    /// No demonstration (a manual impl: arrays past 32 rows, as a fifth input's 48 rules
    /// make, have no derived Default).
    fn default() -> Counts {
        Counts([[0; N_CAND]; N_RULES])
    }
}

impl Counts {
    /// Each rule's most demonstrated candidate (ties to the smaller), None for a rule no
    /// demonstration reached: the supervisor's favourite, ★.
    pub fn favourites(&self) -> [Option<u8>; N_RULES] {
        std::array::from_fn(|i| favourite(&self.0[i]).map(|j| j as u8))
    }

    /// Every count added up.
    pub fn total(&self) -> u64 {
        self.0.iter().flatten().map(|&c| u64::from(c)).sum()
    }
}

/// The most counted candidate of one rule's counts (ties to the smaller), None when
/// nothing was counted.
pub fn favourite(counts: &[u32; N_CAND]) -> Option<usize> {
    let (j, &n) = counts.iter().enumerate().max_by_key(|&(j, &n)| (n, std::cmp::Reverse(j)))?;
    (n > 0).then_some(j)
}

/// The candidate nearest `v` (ties to the first, i.e. smaller, candidate).
pub fn nearest_candidate(v: f64) -> usize {
    let mut best = 0;
    let mut best_d = f64::INFINITY;
    for (j, o) in CANDIDATES.iter().enumerate() {
        let d = (o - v).abs();
        if d < best_d {
            best = j;
            best_d = d;
        }
    }
    best
}

/// Fig. 5's counting for one pair, adding into `c`.
pub fn count_pair(c: &mut Counts, firing: &Firing, y: f64, top: usize) {
    let mut order: Vec<(usize, f64)> = firing.iter().filter(|&(_, m)| m > 0.0).collect();
    order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut rest = y;
    for &(rule, mu) in order.iter().take(top) {
        let k = nearest_candidate(rest / mu);
        c.0[rule][k] += 1;
        rest -= mu * CANDIDATES[k];
    }
}

/// Fig. 5 over all pairs.
pub fn count(pairs: &[Pair], antecedents: &Antecedents, top: usize) -> Counts {
    let mut c = Counts([[0; N_CAND]; N_RULES]);
    for p in pairs {
        let f = antecedents.firing(&p.groups, p.theta_deg);
        count_pair(&mut c, &f, p.action_deg, top);
    }
    c
}

/// Eq. 8: w_ij = c_ij / (sum_j c_ij)^2, 0 for a rule with no counts.
pub fn paper_worths(c: &Counts) -> Worths {
    map_rules(c, |cij, sum, _| cij / (sum * sum))
}

/// The scaled variant: w_ij = k * c_ij / sum_j c_ij.
pub fn scaled_worths(c: &Counts, k: f64) -> Worths {
    map_rules(c, |cij, sum, _| k * cij / sum)
}

/// SFSL-P: w_ij = k * c_ij / sum_j c_ij - b * (1 - c_ij / max_j c_ij) in every rule with
/// counts; the supervisor's favourite starts at its share, a candidate never
/// demonstrated at -b.
pub fn pessimistic_worths(c: &Counts, k: f64, b: f64) -> Worths {
    map_rules(c, |cij, sum, max| k * cij / sum - b * (1.0 - cij / max))
}

/// The control FSL-P: every candidate of a demonstrated rule at -b, no preference.
pub fn flat_pessimistic_worths(c: &Counts, b: f64) -> Worths {
    map_rules(c, |_, _, _| -b)
}

/// The control SFSL-P-shuffled: SFSL-P's values, the candidates permuted at random
/// within each rule (pessimism without the supervisor's preference).
pub fn shuffled<R: Rng + ?Sized>(w: &Worths, rng: &mut R) -> Worths {
    let mut out = w.clone();
    for row in &mut out.0 {
        row.shuffle(rng);
    }
    out
}

/// The weight of each pair by what followed it in the recording (AWR's advantage weights,
/// with a failure counting against): a pair whose manoeuvre failed weighs -1; one that
/// did not, exp(min(A, 0) / β) with A its return less the recording's mean return (a
/// better than average pair weighs 1, a worse one less); a pair whose outcome the
/// recording does not tell weighs 1 (Eq. 8's trust).
pub fn outcome_weights(s: &super::Supervision, beta: f64) -> Vec<f64> {
    let known: Vec<f64> = s.followed.iter().flatten().map(|f| f.ret).collect();
    let mean = if known.is_empty() { 0.0 } else { known.iter().sum::<f64>() / known.len() as f64 };
    (0..s.pairs.len())
        .map(|p| match s.followed.get(p).copied().flatten() {
            Some(f) if f.failed_after => -1.0,
            Some(f) => ((f.ret - mean).min(0.0) / beta).max(-50.0).exp(),
            None => 1.0,
        })
        .collect()
}

/// Fig. 5's counting with a weight per pair: each pair adds its weight (negative for a
/// pair that counts against its candidate) where Fig. 5 adds 1.
pub fn weighted_count(
    pairs: &[Pair],
    weights: &[f64],
    antecedents: &Antecedents,
    top: usize,
) -> [[f64; N_CAND]; N_RULES] {
    let mut v = [[0.0; N_CAND]; N_RULES];
    for (p, &wt) in pairs.iter().zip(weights) {
        let f = antecedents.firing(&p.groups, p.theta_deg);
        let mut one = Counts::default();
        count_pair(&mut one, &f, p.action_deg, top);
        for (i, row) in one.0.iter().enumerate() {
            for (j, &c) in row.iter().enumerate() {
                if c > 0 {
                    v[i][j] += wt * f64::from(c);
                }
            }
        }
    }
    v
}

/// `sfsl-outcome`'s start: SFSL-P's form over the outcome-weighted counts `v`, scaled by
/// each rule's confidence. With P_ij = max(v_ij, 0) (the evidence for a candidate), the
/// rule's confidence is ΣP / (Σ|v| + n0): many pairs that went well, few that failed
/// (n0 pairs give half the confidence of an unlimited record). A candidate with evidence
/// for it starts at conf (k P/ΣP - b (1 - P/max P)), one never demonstrated at -b conf,
/// and one counted against (v < 0: its demonstrations failed) at
/// -b (conf + |v| / (Σ|v| + n0)), below the untried. A rule with no evidence for any
/// candidate starts at 0 (FSL), its failed candidates below.
pub fn outcome_worths(v: &[[f64; N_CAND]; N_RULES], k: f64, b: f64, n0: f64) -> Worths {
    let mut w = Worths::default();
    for (i, row) in v.iter().enumerate() {
        let total: f64 = row.iter().map(|x| x.abs()).sum();
        if total == 0.0 {
            continue;
        }
        let pos: f64 = row.iter().map(|x| x.max(0.0)).sum();
        let max = row.iter().copied().fold(0.0, f64::max);
        let conf = pos / (total + n0);
        for (j, &vij) in row.iter().enumerate() {
            w.0[i][j] = if vij < 0.0 {
                -b * (conf + vij.abs() / (total + n0))
            } else if pos > 0.0 {
                conf * (k * vij / pos - b * (1.0 - vij / max))
            } else {
                0.0
            };
        }
    }
    w
}

/// `sfsl-return`'s start: each demonstrated candidate at the return its demonstrations
/// earned in the recording, on the learner's own scale (the manoeuvre's discounted
/// Eq. 10 return read with the passing bonus, [`super::Followed::return_with`]), averaged
/// over the pairs Fig. 5 credits to it, weighted by the rule's strength in each, and
/// shrunk toward 0 by `n0` pairs of no evidence: w_ij = Σ μ G / (Σ μ + n0). A candidate
/// whose demonstrations got past their obstacle starts above the untried ones (0), one
/// whose demonstrations failed below them; the never-demonstrated stay at 0, as in FSL.
/// Pairs whose outcome the recording does not tell are left out.
pub fn return_worths(
    s: &super::Supervision,
    antecedents: &Antecedents,
    top: usize,
    bonus: f64,
    gamma: f64,
    n0: f64,
    untried: f64,
) -> Worths {
    let mut sum = [[0.0; N_CAND]; N_RULES];
    let mut weight = [[0.0; N_CAND]; N_RULES];
    for (p, pair) in s.pairs.iter().enumerate() {
        let Some(f) = s.followed.get(p).copied().flatten() else { continue };
        let g = f.return_with(bonus, gamma);
        let firing = antecedents.firing(&pair.groups, pair.theta_deg);
        let mut order: Vec<(usize, f64)> = firing.iter().filter(|&(_, m)| m > 0.0).collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let mut rest = pair.action_deg;
        for &(rule, mu) in order.iter().take(top) {
            let k = nearest_candidate(rest / mu);
            sum[rule][k] += mu * g;
            weight[rule][k] += mu;
            rest -= mu * CANDIDATES[k];
        }
    }
    let mut w = Worths::default();
    for i in 0..N_RULES {
        for j in 0..N_CAND {
            if weight[i][j] > 0.0 {
                w.0[i][j] = sum[i][j] / (weight[i][j] + n0);
            }
        }
        // Where the teacher's best candidate got past its obstacles, the untried start
        // below the untried elsewhere (`untried` > 0).
        if untried > 0.0 && w.0[i].iter().any(|&v| v > 0.0) {
            for (cell, &wt) in w.0[i].iter_mut().zip(&weight[i]) {
                if wt == 0.0 {
                    *cell = -untried;
                }
            }
        }
    }
    w
}

fn map_rules(c: &Counts, f: impl Fn(f64, f64, f64) -> f64) -> Worths {
    let mut w = Worths::default();
    for i in 0..N_RULES {
        let sum: u32 = c.0[i].iter().sum();
        if sum == 0 {
            continue;
        }
        let max = *c.0[i].iter().max().unwrap_or(&1);
        for j in 0..N_CAND {
            w.0[i][j] = f(f64::from(c.0[i][j]), f64::from(sum), f64::from(max));
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::fuzzy::MAX_FIRING;

    fn firing(rules: &[(u8, f64)]) -> Firing {
        let mut f = Firing { rules: [0; MAX_FIRING], mu: [0.0; MAX_FIRING], len: rules.len() };
        for (k, &(r, m)) in rules.iter().enumerate() {
            f.rules[k] = r;
            f.mu[k] = m;
        }
        f
    }

    #[test]
    fn nearest_candidate_picks_closest_and_saturates() {
        assert_eq!(CANDIDATES[nearest_candidate(-44.0)], -45.0);
        assert_eq!(CANDIDATES[nearest_candidate(12.4)], 10.0);
        assert_eq!(CANDIDATES[nearest_candidate(12.5)], 10.0); // tie: the smaller
        assert_eq!(CANDIDATES[nearest_candidate(1e9)], 45.0);
        assert_eq!(CANDIDATES[nearest_candidate(-1e9)], -45.0);
    }

    #[test]
    fn fig5_hand_worked_example() {
        // mu: rule 22 0.5, rule 14 0.3, rule 6 0.15, rule 20 0.05; y = -30.
        let f = firing(&[(6, 0.15), (22, 0.5), (20, 0.05), (14, 0.3)]);
        let mut c = Counts([[0; N_CAND]; N_RULES]);
        count_pair(&mut c, &f, -30.0, 4);
        // d1 = 22: -30 / 0.5 = -60 -> -45; y' = -30 + 22.5 = -7.5.
        assert_eq!(c.0[22][0], 1);
        // d2 = 14: -7.5 / 0.3 = -25 -> -30 (tie between -30 and -20 goes to -30); y' = 1.5.
        assert_eq!(c.0[14][1], 1);
        // d3 = 6: 1.5 / 0.15 = 10 -> 10; y' = 0.
        assert_eq!(c.0[6][8], 1);
        // d4 = 20: 0 / 0.05 = 0 -> 0.
        assert_eq!(c.0[20][6], 1);
        assert_eq!(c.total(), 4);
    }

    #[test]
    fn fewer_rules_fire_fewer_counts() {
        let f = firing(&[(22, 1.0)]);
        let mut c = Counts([[0; N_CAND]; N_RULES]);
        count_pair(&mut c, &f, 45.0, 4);
        assert_eq!(c.total(), 1);
    }

    #[test]
    fn eq8_and_variants() {
        let mut c = Counts([[0; N_CAND]; N_RULES]);
        c.0[22][0] = 3;
        c.0[22][12] = 1;
        c.0[5][6] = 1;
        let w = paper_worths(&c);
        // 3 / 4^2 and 1 / 4^2; a rule counted once gets 1.
        assert_eq!(w.0[22][0], 3.0 / 16.0);
        assert_eq!(w.0[22][12], 1.0 / 16.0);
        assert_eq!(w.0[22][1], 0.0);
        assert_eq!(w.0[5][6], 1.0);
        assert_eq!(w.0[0], [0.0; N_CAND]);
        let s = scaled_worths(&c, 1.0);
        assert_eq!(s.0[22][0], 0.75);
        let p = pessimistic_worths(&c, 0.3, 0.5);
        assert!((p.0[22][0] - 0.225).abs() < 1e-12);
        assert!((p.0[22][12] - (0.075 - 0.5 * (1.0 - 1.0 / 3.0))).abs() < 1e-12);
        assert_eq!(p.0[22][3], -0.5);
        assert_eq!(p.0[0][3], 0.0);
        let flat = flat_pessimistic_worths(&c, 0.5);
        assert_eq!(flat.0[22], [-0.5; N_CAND]);
        assert_eq!(flat.0[1], [0.0; N_CAND]);
    }

    #[test]
    fn shuffle_permutes_within_rules() {
        use rand::SeedableRng;
        let mut c = Counts([[0; N_CAND]; N_RULES]);
        c.0[22][0] = 5;
        c.0[22][3] = 2;
        let w = pessimistic_worths(&c, 0.3, 0.5);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let s = shuffled(&w, &mut rng);
        let mut a = w.0[22];
        let mut b = s.0[22];
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        assert_eq!(a, b);
        assert_ne!(w.0[22], s.0[22]);
    }
}
