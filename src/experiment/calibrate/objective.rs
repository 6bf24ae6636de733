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
//!
//! The paper's statement that "the robot could reach the goal in both methods in the
//! testing phase" enters as a penalty on the routes FSL's runs miss: with the space's
//! `[routes]` (`min_reached` a share of the test routes, `penalty` its weight),
//!
//! ```text
//! J += penalty × max(0, min_reached − reached / routes),
//! ```
//!
//! zero while the runs reach at least `min_reached` of the routes on average and steep
//! below (the shipped space: 0.95 and 20, so 5% of the routes missed beyond the allowance
//! costs 1, what being e times too slow costs). Without `[routes]` the term is 0.
//!
//! Failure Rate 2 is a total over a run's test routes, and the paper's test had two (one
//! path in each of its two test environments, Fig. 9): with `paper_routes = 2` a run's
//! total over 4 routes is halved before it is compared with the paper's 2.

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
    /// Mean test routes reached.
    pub reached: f64,
    /// Test routes each run was given (0 when unknown: a sweep's cells do not keep it,
    /// and then the routes term is 0).
    #[serde(default)]
    pub routes: f64,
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
            routes: runs.first().map_or(0.0, |r| f64::from(r.test_routes)),
        }
    }

    /// FSL's means over `runs` runs from `first_seed` at `cfg`, on `inputs`' arenas: one
    /// evaluation of a calibration or a profile.
    pub fn of_fsl(
        inputs: &crate::experiment::setup::Inputs,
        cfg: crate::config::Config,
        first_seed: u64,
        runs: u32,
    ) -> Result<Measured, crate::error::InputError> {
        use crate::experiment::batch::{Keep, run_batch};
        let exp = inputs.experiment(cfg, None);
        let b = run_batch(&exp, &[crate::agent::Method::FSL], first_seed, 0, runs, Keep::SUMMARY, &|| {})?;
        let summaries: Vec<RunSummary> = b.methods[0].runs.iter().map(|r| r.summary.clone()).collect();
        Ok(Measured::of(&summaries))
    }

    /// The share of the test routes reached (None when the routes are unknown).
    pub fn reached_share(&self) -> Option<f64> {
        (self.routes > 0.0).then(|| self.reached / self.routes)
    }
}

/// The paper's "the robot could reach the goal" as a penalty, and the paper's number of
/// test routes (the space's `[routes]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RouteGoal {
    /// The share of the test routes the runs must reach on average, in [0, 1].
    pub min_reached: f64,
    /// The weight of the shortfall below it.
    pub penalty: f64,
    /// The test routes of the paper's Failure Rate 2 (its two test environments, one path
    /// each in Fig. 9): FSL's Failure Rate 2, a total over this run's routes, is scaled to
    /// that many before it is compared (0: not scaled).
    #[serde(default)]
    pub paper_routes: f64,
}

impl RouteGoal {
    /// No constraint (a space without `[routes]`).
    pub const NONE: RouteGoal = RouteGoal { min_reached: 0.0, penalty: 0.0, paper_routes: 0.0 };

    /// `m`'s Failure Rate 2 on the paper's number of routes (as measured when either is
    /// unknown).
    pub fn failure_rate_2(&self, m: &Measured) -> f64 {
        if self.paper_routes > 0.0 && m.routes > 0.0 {
            m.failure_rate_2 * self.paper_routes / m.routes
        } else {
            m.failure_rate_2
        }
    }
}

/// What the objective measures against: the target row, its weights and the routes goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal<'a> {
    /// The paper's row.
    pub target: &'a Row,
    /// Each figure's weight.
    pub weights: &'a Row,
    /// The routes' constraint.
    pub routes: &'a RouteGoal,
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
    /// max(0, min_reached − reached share): the routes missed beyond the allowance.
    #[serde(default)]
    pub routes: f64,
    /// Σ_k w_k term_k + penalty × routes.
    pub total: f64,
}

/// The objective of `m` against `goal`.
pub fn objective(m: &Measured, goal: Goal) -> Terms {
    let (target, weights) = (goal.target, goal.weights);
    let term = |sim: f64, paper: f64, c: f64| ((sim + c) / (paper + c)).ln().abs();
    let ldi = term(m.ldi, target.ldi, 0.0);
    let failure_rate_1 = term(m.failure_rate_1, target.failure_rate_1, 1.0);
    let failure_rate_2 = term(goal.routes.failure_rate_2(m), target.failure_rate_2, 1.0);
    let distance_cm = m.distance_cm.map_or(10f64.ln(), |d| term(d, target.distance_cm, 0.0));
    let routes = m.reached_share().map_or(0.0, |s| (goal.routes.min_reached - s).max(0.0));
    let total = weights.ldi * ldi
        + weights.failure_rate_1 * failure_rate_1
        + weights.failure_rate_2 * failure_rate_2
        + weights.distance_cm * distance_cm
        + goal.routes.penalty * routes;
    Terms { ldi, failure_rate_1, failure_rate_2, distance_cm, routes, total }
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
        let g = Goal { target: &p, weights: &w, routes: &RouteGoal::NONE };
        let exact = Measured {
            ldi: 37.6,
            failure_rate_1: 87.3,
            failure_rate_2: 2.0,
            distance_cm: Some(124.0),
            early_failures: 0.0,
            reached: 4.0,
            routes: 4.0,
        };
        assert_eq!(objective(&exact, g).total, 0.0);
        // Two runs by hand: LDI 50 and 100 (mean 75, twice the paper's 37.5-ish), FR1 43
        // and 131 (mean 87, so (88/88.3)), FR2 0 and 4 (mean 2: 0), distances 100 and 148.
        let runs = [run(50, 43, 0, Some(100.0)), run(100, 131, 4, Some(148.0))];
        let m = Measured::of(&runs);
        assert_eq!((m.ldi, m.failure_rate_1, m.failure_rate_2, m.distance_cm), (75.0, 87.0, 2.0, Some(124.0)));
        let t = objective(&m, g);
        assert!((t.ldi - (75.0f64 / 37.6).ln()).abs() < 1e-12);
        assert!((t.failure_rate_1 - (88.3f64 / 88.0).ln()).abs() < 1e-12);
        assert_eq!((t.failure_rate_2, t.distance_cm), (0.0, 0.0));
        assert!((t.total - (t.ldi + t.failure_rate_1)).abs() < 1e-12);
        // Half as slow costs what twice as slow does; no distance counts ln 10.
        let half = objective(&Measured { ldi: 18.8, ..exact }, g).ldi;
        let twice = objective(&Measured { ldi: 75.2, ..exact }, g).ldi;
        assert!((half - twice).abs() < 1e-12 && (half - 2f64.ln()).abs() < 1e-12);
        let none = objective(&Measured { distance_cm: None, ..exact }, g);
        assert!((none.total - 0.25 * 10f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn routes_missed_beyond_the_allowance_cost_the_penalty_times_the_shortfall() {
        let p = Row { distance_cm: 124.0, ..crate::experiment::paper::PAPER_FSL };
        let w = super::super::space::DEFAULT_WEIGHTS;
        let goal = RouteGoal { min_reached: 0.95, penalty: 20.0, paper_routes: 0.0 };
        let g = Goal { target: &p, weights: &w, routes: &goal };
        let at = |reached: f64, routes: f64| {
            let m = Measured {
                ldi: 37.6,
                failure_rate_1: 87.3,
                failure_rate_2: 2.0,
                distance_cm: Some(124.0),
                early_failures: 0.0,
                reached,
                routes,
            };
            objective(&m, g)
        };
        // Every route, or 96% of them: nothing to pay.
        assert_eq!(at(4.0, 4.0).total, 0.0);
        assert_eq!(at(3.84, 4.0).total, 0.0);
        // 85% reached: 10% below the allowance, 20 x 0.10.
        let t = at(3.4, 4.0);
        assert!((t.routes - 0.10).abs() < 1e-12 && (t.total - 2.0).abs() < 1e-12, "{t:?}");
        // Nothing reached costs 20 x 0.95; unknown routes (a sweep's cell) cost nothing.
        assert!((at(0.0, 4.0).total - 19.0).abs() < 1e-12);
        assert_eq!(at(0.0, 0.0).total, 0.0);
        // Failure Rate 2 on the paper's two routes: 4 failures over 4 routes compare as 2.
        let two = RouteGoal { paper_routes: 2.0, ..goal };
        let m = Measured { failure_rate_2: 4.0, ..Measured::of(&[run(38, 87, 4, Some(124.0))]) };
        assert_eq!(two.failure_rate_2(&m), 2.0);
        let g2 = Goal { routes: &two, ..g };
        assert_eq!(objective(&m, g2).failure_rate_2, 0.0);
        assert!((objective(&m, g).failure_rate_2 - (5.0f64 / 3.0).ln()).abs() < 1e-12);
        // Four runs by hand: 4, 4, 3 and 2 of 4 routes: 13 of 16 reached.
        let runs = [run(40, 80, 2, Some(120.0)), run(40, 80, 2, Some(120.0))];
        let mut more = runs.to_vec();
        more.push(RunSummary { test_reached: 3, ..runs[0].clone() });
        more.push(RunSummary { test_reached: 2, ..runs[0].clone() });
        let m = Measured::of(&more);
        assert_eq!((m.reached, m.routes, m.reached_share()), (3.25, 4.0, Some(0.8125)));
    }
}
