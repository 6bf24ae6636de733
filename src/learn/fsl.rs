//! Fuzzy Sarsa Learning (Section 2, Eqs. 2 to 6), and the Fuzzy Q-Learning bootstrap
//! (Jouffe 1998) that differs from it in one line.
//!
//! Each rule i holds a worth w_ij for each of the 13 candidate actions o_j (Eq. 9).
//! A rule picks a candidate by the modified softmax (Eq. 2); the output is the
//! strength-weighted sum of the picks (Eq. 3) and its value the weighted sum of their
//! worths (Eq. 4). The TD error (Eq. 6) updates only the picked candidate of each rule
//! that fired, in proportion to its strength (Eq. 5).

use rand::Rng;

use crate::control::fuzzy::{Firing, MAX_FIRING, N_RULES};

/// Candidate actions of every rule (Eq. 9), degrees, controller convention.
pub const CANDIDATES: [f64; N_CAND] = [-45.0, -30.0, -20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0];
/// The number of candidate actions per rule.
pub const N_CAND: usize = 13;

/// The worths w_ij of all rules.
#[derive(Debug, Clone, PartialEq)]
pub struct Worths(pub [[f64; N_CAND]; N_RULES]);

impl Default for Worths {
    fn default() -> Self {
        Worths([[0.0; N_CAND]; N_RULES])
    }
}

impl Worths {
    /// The 13 worths of rule `i` (0-based).
    pub fn rule(&self, i: usize) -> &[f64; N_CAND] {
        &self.0[i]
    }

    /// Whether every worth is a finite number.
    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(|w| w.is_finite())
    }
}

/// The candidate each firing rule picked, and the resulting action and value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// The rules that fired.
    pub firing: Firing,
    /// The candidate each firing rule picked.
    pub picks: [u8; MAX_FIRING],
    /// Eq. 3: a = sum_i mu_i o_i,picked (degrees).
    pub action: f64,
    /// Eq. 4: Q(s, a) = sum_i mu_i w_i,picked, with the worths at choice time.
    pub q: f64,
}

impl Choice {
    fn build(firing: Firing, picks: [u8; MAX_FIRING], w: &Worths) -> Choice {
        let mut action = 0.0;
        let mut q = 0.0;
        for (k, (rule, mu)) in firing.iter().enumerate() {
            let j = picks[k] as usize;
            action += mu * CANDIDATES[j];
            q += mu * w.0[rule][j];
        }
        // A convex combination of the candidates, up to rounding: keep it in their range.
        let action = action.clamp(CANDIDATES[0], CANDIDATES[N_CAND - 1]);
        Choice { firing, picks, action, q }
    }
}

/// Terms of the softmax this far below the largest exponent count as 0.
const SOFTMAX_CUT: f64 = 40.0;

/// The unnormalised terms of Eq. 2, computed stably: exp(mu w_j / T - max_k mu w_k / T),
/// every one finite and the largest 1, and their sum (at least 1).
fn softmax_terms(mu: f64, w: &[f64; N_CAND], temperature: f64) -> ([f64; N_CAND], f64) {
    let mut z = [0.0; N_CAND];
    let mut max = f64::NEG_INFINITY;
    let scale = mu / temperature;
    for j in 0..N_CAND {
        let v = w[j] * scale;
        // Clamp so that extreme worths or temperatures never make inf - inf = NaN.
        z[j] = if v.is_nan() { 0.0 } else { v.clamp(-f64::MAX, f64::MAX) };
        // Not `f64::max`: its NaN handling is not needed here (z is a number).
        if z[j] > max {
            max = z[j];
        }
    }
    let mut sum = 0.0;
    for v in &mut z {
        let d = *v - max;
        // Equal worths (d = 0) are common, and at small temperatures most terms are far
        // below the largest (which is 1): one below e^-40 = 4e-18 cannot change the sum
        // (an ulp of 1 is 2.2e-16) and would be drawn once in 1e17 picks; it counts 0.
        // Skip the call for both.
        *v = if d == 0.0 {
            1.0
        } else if d < -SOFTMAX_CUT {
            0.0
        } else {
            d.exp()
        };
        sum += *v;
    }
    (z, sum)
}

/// Eq. 2: the probabilities, every one finite, summing to 1.
pub fn softmax(mu: f64, w: &[f64; N_CAND], temperature: f64) -> [f64; N_CAND] {
    let (mut p, sum) = softmax_terms(mu, w, temperature);
    for v in &mut p {
        *v /= sum;
    }
    p
}

/// Draws one candidate from the softmax of Eq. 2, without normalising: a uniform draw
/// scaled by the terms' sum against their running total.
pub fn sample_softmax<R: Rng + ?Sized>(mu: f64, w: &[f64; N_CAND], temperature: f64, rng: &mut R) -> usize {
    let (e, sum) = softmax_terms(mu, w, temperature);
    let u: f64 = rng.random::<f64>() * sum;
    let mut acc = 0.0;
    for (j, ej) in e.iter().enumerate() {
        acc += ej;
        if u < acc {
            return j;
        }
    }
    // Rounding left u at or above the total: the last candidate with mass.
    e.iter().rposition(|&x| x > 0.0).unwrap_or(N_CAND - 1)
}

/// The first best candidate of a rule and its worth (for display; the policy breaks
/// ties at random with [`argmax_random_tie`]).
pub fn first_best(w: &[f64; N_CAND]) -> (usize, f64) {
    w.iter().enumerate().fold((0, f64::NEG_INFINITY), |a, (j, &x)| if x > a.1 { (j, x) } else { a })
}

/// The best candidate of a rule, ties broken at random (taking the first would favour
/// -45, the first candidate).
pub fn argmax_random_tie<R: Rng + ?Sized>(w: &[f64; N_CAND], rng: &mut R) -> usize {
    let best = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let n = w.iter().filter(|&&v| v == best).count();
    if n <= 1 {
        return w.iter().position(|&v| v == best).unwrap_or(0);
    }
    let k = rng.random_range(0..n);
    w.iter().enumerate().filter(|&(_, &v)| v == best).nth(k).map_or(0, |(j, _)| j)
}

/// Eqs. 2 to 4: each firing rule samples a candidate.
pub fn choose<R: Rng + ?Sized>(w: &Worths, firing: &Firing, temperature: f64, rng: &mut R) -> Choice {
    let mut picks = [0u8; MAX_FIRING];
    for (k, (rule, mu)) in firing.iter().enumerate() {
        picks[k] = sample_softmax(mu, &w.0[rule], temperature, rng) as u8;
    }
    Choice::build(*firing, picks, w)
}

/// The test-phase policy: each firing rule takes its best candidate.
pub fn greedy<R: Rng + ?Sized>(w: &Worths, firing: &Firing, rng: &mut R) -> Choice {
    let mut picks = [0u8; MAX_FIRING];
    for (k, (rule, _)) in firing.iter().enumerate() {
        picks[k] = argmax_random_tie(&w.0[rule], rng) as u8;
    }
    Choice::build(*firing, picks, w)
}

/// Eq. 4 of a choice's picks over worths `w` (which may be other worths than those the
/// picks were made over): sum_i mu_i w_i,picked.
pub fn q_of(w: &Worths, c: &Choice) -> f64 {
    c.firing.iter().enumerate().map(|(k, (rule, mu))| mu * w.0[rule][c.picks[k] as usize]).sum()
}

/// The choice of given picks (one per firing rule) over `w`: Eq. 3's action, Eq. 4's Q.
pub fn choice_of(w: &Worths, firing: &Firing, picks: [u8; MAX_FIRING]) -> Choice {
    Choice::build(*firing, picks, w)
}

/// FQL's bootstrap: sum_i mu_i max_j w_ij.
pub fn greedy_value(w: &Worths, firing: &Firing) -> f64 {
    firing.iter().map(|(rule, mu)| mu * w.0[rule].iter().copied().fold(f64::NEG_INFINITY, f64::max)).sum()
}

/// The learning rate schedule: alpha_t = alpha0 * tau / (tau + t).
pub fn learning_rate(alpha0: f64, tau: f64, t: u64) -> f64 {
    alpha0 * tau / (tau + t as f64)
}

/// Eqs. 5 and 6: dQ = r + gamma Q' - Q(s, a), w_ij += alpha dQ mu_i for the picked j
/// of each rule that fired at s. Q(s, a) is taken with the current worths. Returns dQ.
pub fn td_update(w: &mut Worths, choice: &Choice, reward: f64, q_next: f64, gamma: f64, alpha: f64) -> f64 {
    let mut q = 0.0;
    for (k, (rule, mu)) in choice.firing.iter().enumerate() {
        q += mu * w.0[rule][choice.picks[k] as usize];
    }
    let dq = reward + gamma * q_next - q;
    if !dq.is_finite() {
        return 0.0;
    }
    for (k, (rule, mu)) in choice.firing.iter().enumerate() {
        let cell = &mut w.0[rule][choice.picks[k] as usize];
        let next = *cell + alpha * dq * mu;
        if next.is_finite() {
            *cell = next;
        }
    }
    dq
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::FuzzyConfig;
    use crate::control::fuzzy::Normalised;
    use rand::SeedableRng;

    #[test]
    fn eq2_hand_worked() {
        let mut w = [0.0; N_CAND];
        w[0] = 1.0;
        // mu = 0.5, T = 0.5: z_0 = 1, others 0: p_0 = e / (e + 12).
        let p = softmax(0.5, &w, 0.5);
        let e = std::f64::consts::E;
        assert!((p[0] - e / (e + 12.0)).abs() < 1e-12);
        assert!((p[1] - 1.0 / (e + 12.0)).abs() < 1e-12);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn softmax_is_finite_for_extremes() {
        let mut w = [0.0; N_CAND];
        w[3] = 1e12;
        w[4] = -1e12;
        for t in [1e-12, 1e-4, 1.0, 1e12] {
            let p = softmax(1.0, &w, t);
            assert!(p.iter().all(|v| v.is_finite()));
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        let p = softmax(1.0, &[f64::MAX; N_CAND], 1e-12);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn eqs3_to_6_hand_worked() {
        // Two rules fire: theta = 0.5 (Zero 0.5, Pos 0.5), all sensors Far.
        let f = Firing::new(&Normalised([0.5, 0.0, 0.0, 0.0]), &FuzzyConfig::default());
        assert_eq!(f.len, 2);
        let (r1, r2) = (f.rules[0] as usize, f.rules[1] as usize);
        let mut w = Worths::default();
        w.0[r1][0] = 0.2; // -45
        w.0[r2][12] = 0.4; // +45
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let c = greedy(&w, &f, &mut rng);
        // Eq. 3: 0.5 * -45 + 0.5 * 45 = 0; Eq. 4: 0.5 * 0.2 + 0.5 * 0.4 = 0.3.
        assert_eq!(c.action, 0.0);
        assert!((c.q - 0.3).abs() < 1e-12);
        // Eq. 6: dQ = -1 + 0.9 * 0.1 - 0.3 = -1.21; Eq. 5 with alpha 0.4, mu 0.5.
        let dq = td_update(&mut w, &c, -1.0, 0.1, 0.9, 0.4);
        assert!((dq + 1.21).abs() < 1e-12);
        assert!((w.0[r1][0] - (0.2 - 0.4 * 1.21 * 0.5)).abs() < 1e-12);
        assert!((w.0[r2][12] - (0.4 - 0.4 * 1.21 * 0.5)).abs() < 1e-12);
        // Only the picked candidates move.
        assert_eq!(w.0[r1][1], 0.0);
        // FQL's bootstrap after the update: rule 1's best is an untouched 0 (its -45 is at
        // -0.042), rule 2's its +45 at 0.158: 0.5 * 0 + 0.5 * 0.158.
        assert!((greedy_value(&w, &f) - 0.079).abs() < 1e-12, "{}", greedy_value(&w, &f));
    }

    #[test]
    fn learning_rate_decays() {
        assert_eq!(learning_rate(0.4, 1000.0, 0), 0.4);
        assert!((learning_rate(0.4, 1000.0, 1000) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn ties_are_broken_at_random() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let w = [0.0; N_CAND];
        let mut seen = [0u32; N_CAND];
        for _ in 0..1300 {
            seen[argmax_random_tie(&w, &mut rng)] += 1;
        }
        assert!(seen.iter().all(|&n| n > 50), "{seen:?}");
        let mut w2 = [0.0; N_CAND];
        w2[5] = 1.0;
        assert_eq!(argmax_random_tie(&w2, &mut rng), 5);
    }

    #[test]
    fn sampling_follows_probabilities() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut w = [0.0; N_CAND];
        w[2] = 2.0_f64.ln();
        let mut n2 = 0;
        for _ in 0..14_000 {
            if sample_softmax(1.0, &w, 1.0, &mut rng) == 2 {
                n2 += 1;
            }
        }
        // p_2 = 2 / 14.
        assert!((n2 as f64 / 14_000.0 - 2.0 / 14.0).abs() < 0.01, "{n2}");
    }
}
