//! The calibration's objective: how far FSL's row is from the paper's,
//!
//! ```text
//! J = Σ_k w_k |ln((sim_k + c_k) / (paper_k + c_k))|,   k in LDI, FR1, FR2, distance,
//! ```
//!
//! a sum of log ratios, so that being twice too slow costs what being half as fast does
//! and no figure dominates by its units. c_k is 1 for the two failure counts (a run may
//! fail 0 times in the tests; the paper's FSL failed 2) and 0 for LDI and the distance.
//! A run set that reached no test route has no distance: that term counts ln 10 (ten
//! times off). The weights and the target are the space file's.

use super::super::batch::RunSummary;
use crate::experiment::paper::Row;

/// The means of FSL's runs that the objective compares with the paper.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measured {
    /// Mean LDI.
    pub ldi: f64,
    /// Mean Failure Rate 1.
    pub failure_rate_1: f64,
    /// Mean Failure Rate 2.
    pub failure_rate_2: f64,
    /// Mean distance of the reached test routes (None when none was reached).
    pub distance_cm: Option<f64>,
    /// Mean failures of the first ten episodes (reported, not in the objective).
    pub early_failures: f64,
    /// Mean test routes reached (reported, not in the objective).
    pub reached: f64,
}

impl Measured {
    /// The means of `runs` (a learning method's: each has an LDI).
    pub fn of(runs: &[RunSummary]) -> Measured {
        let m = super::super::batch::means(runs);
        Measured {
            ldi: m.ldi.unwrap_or(0.0),
            failure_rate_1: m.train_failures.unwrap_or(0.0),
            failure_rate_2: m.test_failures.unwrap_or(0.0),
            distance_cm: m.test_distance_cm,
            early_failures: m.early_failures.unwrap_or(0.0),
            reached: m.test_reached.unwrap_or(0.0),
        }
    }
}

/// Each figure's term of the objective, and their weighted sum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Terms {
    /// |ln(LDI / paper)|.
    pub ldi: f64,
    /// |ln((FR1 + 1) / (paper + 1))|.
    pub failure_rate_1: f64,
    /// |ln((FR2 + 1) / (paper + 1))|.
    pub failure_rate_2: f64,
    /// |ln(distance / paper)|, ln 10 without a distance.
    pub distance_cm: f64,
    /// Σ_k w_k term_k.
    pub total: f64,
}

/// The objective of `m` against `target` with `weights`.
pub fn objective(m: &Measured, target: &Row, weights: &Row) -> Terms {
    let term = |sim: f64, paper: f64, c: f64| ((sim + c) / (paper + c)).ln().abs();
    let ldi = term(m.ldi, target.ldi, 0.0);
    let failure_rate_1 = term(m.failure_rate_1, target.failure_rate_1, 1.0);
    let failure_rate_2 = term(m.failure_rate_2, target.failure_rate_2, 1.0);
    let distance_cm = m.distance_cm.map_or(10f64.ln(), |d| term(d, target.distance_cm, 0.0));
    let total = weights.ldi * ldi
        + weights.failure_rate_1 * failure_rate_1
        + weights.failure_rate_2 * failure_rate_2
        + weights.distance_cm * distance_cm;
    Terms { ldi, failure_rate_1, failure_rate_2, distance_cm, total }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::missed::MissCounts;

    fn run(ldi: u32, fr1: u32, fr2: u32, dist: Option<f64>) -> RunSummary {
        RunSummary {
            seed: 1,
            ldi: Some(ldi),
            train_failures: Some(fr1),
            early_failures: Some(fr1 / 2),
            test_failures: fr2,
            test_reached: u32::from(dist.is_some()) * 4,
            test_routes: 4,
            test_distance_cm: dist,
            missed: MissCounts::default(),
        }
    }

    #[test]
    fn the_paper_row_scores_zero_and_each_term_is_a_log_ratio() {
        // The paper's row with its distance rounded (124.001 in the paper) to make the
        // hand-worked distances exact.
        let p = Row { distance_cm: 124.0, ..crate::experiment::paper::PAPER_FSL };
        let w = super::super::space::DEFAULT_WEIGHTS;
        let exact = Measured {
            ldi: 37.6,
            failure_rate_1: 87.3,
            failure_rate_2: 2.0,
            distance_cm: Some(124.0),
            early_failures: 0.0,
            reached: 4.0,
        };
        assert_eq!(objective(&exact, &p, &w).total, 0.0);
        // Two runs by hand: LDI 50 and 100 (mean 75, twice the paper's 37.5-ish), FR1 43
        // and 131 (mean 87, so (88/88.3)), FR2 0 and 4 (mean 2: 0), distances 100 and 148.
        let runs = [run(50, 43, 0, Some(100.0)), run(100, 131, 4, Some(148.0))];
        let m = Measured::of(&runs);
        assert_eq!((m.ldi, m.failure_rate_1, m.failure_rate_2, m.distance_cm), (75.0, 87.0, 2.0, Some(124.0)));
        let t = objective(&m, &p, &w);
        assert!((t.ldi - (75.0f64 / 37.6).ln()).abs() < 1e-12);
        assert!((t.failure_rate_1 - (88.3f64 / 88.0).ln()).abs() < 1e-12);
        assert_eq!((t.failure_rate_2, t.distance_cm), (0.0, 0.0));
        assert!((t.total - (t.ldi + t.failure_rate_1)).abs() < 1e-12);
        // Half as slow costs what twice as slow does; no distance counts ln 10.
        let half = objective(&Measured { ldi: 18.8, ..exact }, &p, &w).ldi;
        let twice = objective(&Measured { ldi: 75.2, ..exact }, &p, &w).ldi;
        assert!((half - twice).abs() < 1e-12 && (half - 2f64.ln()).abs() < 1e-12);
        let none = objective(&Measured { distance_cm: None, ..exact }, &p, &w);
        assert!((none.total - 0.25 * 10f64.ln()).abs() < 1e-12);
    }
}
