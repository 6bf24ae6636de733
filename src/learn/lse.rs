//! The supervised baseline (Section 5, "conventional supervised learning"): one real
//! consequent q_i per rule by least squares over all demonstration pairs,
//! min sum_p (y_p - sum_i mu_i(x_p) q_i)^2, solved by SVD with small singular values
//! cut off (the problem is badly conditioned: weakly supported rules would otherwise
//! get consequents of thousands of degrees).

use nalgebra::{DMatrix, DVector};

use super::Pair;
use crate::control::clamp_rotation;
use crate::control::fuzzy::{Antecedents, Firing, N_RULES};

/// The fitted consequents and what the fit looked like.
#[derive(Debug, Clone, PartialEq)]
pub struct LseFit {
    /// One consequent per rule (degrees).
    pub q: [f64; N_RULES],
    /// Largest over smallest non-zero singular value of the design matrix.
    pub condition: f64,
    /// Singular values kept after the cut-off.
    pub rank: usize,
    /// Root mean squared residual over the pairs (degrees).
    pub rmse: f64,
}

impl LseFit {
    /// The controller's output, a = sum_i mu_i q_i, clamped to [-45, 45].
    pub fn action(&self, firing: &Firing) -> f64 {
        clamp_rotation(firing.iter().map(|(r, m)| m * self.q[r]).sum::<f64>())
    }
}

/// Fits the consequents; rules with no support get 0 (the minimum-norm solution).
pub fn fit(pairs: &[Pair], antecedents: &Antecedents, cutoff: f64) -> LseFit {
    if pairs.is_empty() {
        return LseFit { q: [0.0; N_RULES], condition: f64::NAN, rank: 0, rmse: 0.0 };
    }
    let mut a = DMatrix::<f64>::zeros(pairs.len(), N_RULES);
    let mut y = DVector::<f64>::zeros(pairs.len());
    for (p, pair) in pairs.iter().enumerate() {
        let f = antecedents.firing(&pair.groups, pair.theta_deg);
        for (r, m) in f.iter() {
            a[(p, r)] = m;
        }
        y[p] = pair.action_deg;
    }
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let eps = (cutoff * smax).max(f64::MIN_POSITIVE);
    let kept: Vec<f64> = svd.singular_values.iter().copied().filter(|&s| s > eps).collect();
    let nonzero: Vec<f64> = svd.singular_values.iter().copied().filter(|&s| s > 1e-12 * smax).collect();
    let condition = nonzero.iter().copied().fold(0.0, f64::max) / nonzero.iter().copied().fold(f64::INFINITY, f64::min);
    let sol = svd.solve(&y, eps).unwrap_or_else(|_| DVector::zeros(N_RULES));
    let mut q = [0.0; N_RULES];
    for (i, v) in sol.iter().enumerate() {
        q[i] = if v.is_finite() { *v } else { 0.0 };
    }
    let resid = &a * DVector::from_column_slice(&q) - &y;
    let rmse = (resid.norm_squared() / pairs.len() as f64).sqrt();
    LseFit { q, condition, rank: kept.len(), rmse }
}

/// Fig. 1 in the data: the head-on pairs (obstacle sensed ahead only, goal roughly
/// ahead), how many the supervisor turned hard left and hard right (|y| >= 20 deg), and
/// what the fitted controller outputs on those same inputs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inconsistency {
    /// Head-on pairs.
    pub pairs: usize,
    /// Among them, turned hard left.
    pub left: usize,
    /// Among them, turned hard right.
    pub right: usize,
    /// Mean |output| of the fit on those inputs (degrees).
    pub mean_abs_output: f64,
    /// Pairs where the fit turns by less than 20 degrees.
    pub fit_soft: usize,
}

/// Head-on: S_front at or above `threshold`, both sides below it, |theta| < 30 deg.
pub fn inconsistency(pairs: &[Pair], fit: &LseFit, antecedents: &Antecedents, threshold: f64) -> Inconsistency {
    let mut out = Inconsistency { pairs: 0, left: 0, right: 0, mean_abs_output: 0.0, fit_soft: 0 };
    let mut sum = 0.0;
    for p in pairs {
        let g = &p.groups;
        if g.front < threshold || g.left >= threshold || g.right >= threshold || p.theta_deg.abs() >= 30.0 {
            continue;
        }
        out.pairs += 1;
        if p.action_deg <= -20.0 {
            out.left += 1;
        } else if p.action_deg >= 20.0 {
            out.right += 1;
        }
        let a = fit.action(&antecedents.firing(g, p.theta_deg));
        sum += a.abs();
        if a.abs() < 20.0 {
            out.fit_soft += 1;
        }
    }
    if out.pairs > 0 {
        out.mean_abs_output = sum / out.pairs as f64;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::sim::ir::Groups;

    fn ante() -> Antecedents {
        Antecedents::new(&Config::default())
    }

    fn pair(front: f64, right: f64, theta: f64, y: f64) -> Pair {
        Pair { groups: Groups { left: 0.0, front, right }, theta_deg: theta, action_deg: y }
    }

    #[test]
    fn recovers_consistent_consequents() {
        // Corner inputs each fire one rule: the fit is exact.
        let pairs = vec![pair(2500.0, 625.0, 180.0, -45.0), pair(0.0, 0.0, 0.0, 5.0), pair(0.0, 0.0, 180.0, 20.0)];
        let f = fit(&pairs, &ante(), 1e-3);
        assert!((f.q[22] + 45.0).abs() < 1e-9);
        assert!((f.q[8] - 5.0).abs() < 1e-9);
        assert!((f.q[16] - 20.0).abs() < 1e-9);
        assert!(f.q[0].abs() < 1e-9);
        assert!(f.rmse < 1e-9);
    }

    #[test]
    fn inconsistent_demonstrations_average_to_straight() {
        // Fig. 1: the same state demonstrated at -45 and +45.
        let pairs = vec![pair(2500.0, 0.0, 0.0, -45.0), pair(2500.0, 0.0, 0.0, 45.0)];
        let f = fit(&pairs, &ante(), 1e-3);
        let firing = ante().firing(&pairs[0].groups, 0.0);
        assert!(f.action(&firing).abs() < 1e-9);
        assert!((f.rmse - 45.0).abs() < 1e-9);
        let inc = inconsistency(&pairs, &f, &ante(), 100.0);
        assert_eq!((inc.pairs, inc.left, inc.right, inc.fit_soft), (2, 1, 1, 2));
        assert!(inc.mean_abs_output < 1e-9);
    }
}
