//! What `sfsl test` and `sfsl diff` print about saved controllers: the greedy test's
//! route table (one run, or the spread over sensor-noise seeds) with its JSON, and the
//! rule-by-rule comparison of two controllers.

use serde::Serialize;
use std::fmt::Write as _;

use crate::control::fuzzy::{N_RULES, describe_rule};
use crate::experiment::saved::{SavedController, best_candidates};
use crate::stats::summarize;
use std::sync::Arc;

use crate::config::Config;
use crate::experiment::{RouteResult, TestSummary};
use crate::learn::fsl::CANDIDATES;
use crate::sim::Arena;

/// One route of one test run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteRow {
    /// The test arena's name.
    pub arena: String,
    /// 1-based, as on screen.
    pub route: usize,
    /// Whether the goal was reached.
    pub reached: bool,
    /// Failures on the route.
    pub failures: u32,
    /// Control steps driven.
    pub steps: u32,
    /// Traversed distance, cm.
    pub distance_cm: f64,
}

/// One test run: the batch's test metrics for that seed, and its routes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestRun {
    /// The run's seed (the sensor noise's).
    pub seed: u64,
    /// Failure Rate 2.
    pub test_failures: u32,
    /// Routes reached.
    pub test_reached: u32,
    /// Routes driven.
    pub test_routes: u32,
    /// Mean distance of the reached routes, as the batch's `test_distance_cm`.
    pub test_distance_cm: Option<f64>,
    /// Every route.
    pub routes: Vec<RouteRow>,
}

impl TestRun {
    /// The test run of `seed` over `routes`.
    pub fn new(seed: u64, routes: &[RouteResult]) -> TestRun {
        let t = TestSummary::of(routes);
        TestRun {
            seed,
            test_failures: t.failures,
            test_reached: t.reached,
            test_routes: t.routes,
            test_distance_cm: t.mean_distance_cm,
            routes: routes
                .iter()
                .map(|r| RouteRow {
                    arena: r.arena.clone(),
                    route: r.route + 1,
                    reached: r.reached,
                    failures: r.failures,
                    steps: r.steps,
                    distance_cm: r.distance_cm,
                })
                .collect(),
        }
    }
}

/// What `sfsl test` reports (and writes with `--json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestReport {
    /// The controller file, as named.
    pub controller: String,
    /// Its method.
    pub method: String,
    /// The seed the controller learned with.
    pub trained_seed: u64,
    /// Its LDI, when learning had ended.
    pub ldi: Option<u32>,
    /// Whether this test ran with the configuration the controller learned with.
    pub same_config: bool,
    /// The test arenas' names.
    pub test_arenas: Vec<String>,
    /// One run per seed.
    pub runs: Vec<TestRun>,
}

impl TestReport {
    /// The report of `saved`'s greedy tests on `tests` under `cfg`, one run per seed of
    /// `seeds` (in that order); `label` names the file.
    pub fn of(label: &str, saved: &SavedController, tests: &[Arc<Arena>], cfg: &Config, seeds: &[u64]) -> TestReport {
        let results = saved.test_runs(tests, cfg, seeds);
        TestReport {
            controller: label.to_string(),
            method: saved.method.clone(),
            trained_seed: saved.seed,
            ldi: saved.ldi,
            same_config: cfg.hash().is_ok_and(|h| h == saved.config_hash),
            test_arenas: tests.iter().map(|a| a.name.clone()).collect(),
            runs: seeds.iter().zip(&results).map(|(&s, r)| TestRun::new(s, r)).collect(),
        }
    }

    /// The route table: every route of one run, or with several runs each route's
    /// reached count and failure spread, then the totals per run.
    pub fn text(&self) -> String {
        let mut out = String::new();
        let n = self.runs.len();
        let learns = self.method.parse::<crate::agent::Method>().is_ok_and(|m| m.learns());
        let how = match self.ldi {
            Some(l) => format!("learned with seed {}, LDI {l}", self.trained_seed),
            None if learns => format!("learned with seed {}, learning not finished", self.trained_seed),
            None => format!("seed {}, no learning", self.trained_seed),
        };
        let _ = writeln!(
            out,
            "controller {} | {} {how} | test arenas {}",
            self.controller,
            self.method,
            self.test_arenas.join(", ")
        );
        if !self.same_config {
            out.push_str("note: the configuration differs from the one it learned with (config hash)\n");
        }
        let Some(first) = self.runs.first() else { return out };
        if n == 1 {
            let _ = writeln!(out, "greedy test, seed {}", first.seed);
            let _ = writeln!(
                out,
                "{:<14}{:>6}{:>9}{:>10}{:>8}{:>15}",
                "arena", "route", "reached", "failures", "steps", "distance"
            );
            for r in &first.routes {
                let _ = writeln!(
                    out,
                    "{:<14}{:>6}{:>9}{:>10}{:>8}{:>12.1} cm",
                    r.arena,
                    r.route,
                    if r.reached { "yes" } else { "no" },
                    r.failures,
                    r.steps,
                    r.distance_cm
                );
            }
            let _ = writeln!(
                out,
                "total: {} of {} routes reached, {} failures (Failure Rate 2), mean distance of the reached {}",
                first.test_reached,
                first.test_routes,
                first.test_failures,
                first.test_distance_cm.map_or_else(|| "-".into(), |d| format!("{d:.1} cm"))
            );
            return out;
        }
        let last = self.runs.last().map_or(first.seed, |r| r.seed);
        let _ = writeln!(out, "greedy test over {n} sensor-noise seeds ({}..{last})", first.seed);
        let _ = writeln!(
            out,
            "{:<14}{:>6}{:>9}{:>28}{:>12}{:>15}",
            "arena", "route", "reached", "failures mean ± sd [range]", "steps mean", "distance mean"
        );
        for (k, r) in first.routes.iter().enumerate() {
            let rows: Vec<&RouteRow> = self.runs.iter().filter_map(|t| t.routes.get(k)).collect();
            let f: Vec<f64> = rows.iter().map(|r| f64::from(r.failures)).collect();
            let s = summarize(&f);
            let steps = summarize(&rows.iter().map(|r| f64::from(r.steps)).collect::<Vec<_>>());
            let d: Vec<f64> = rows.iter().filter(|r| r.reached).map(|r| r.distance_cm).collect();
            let _ = writeln!(
                out,
                "{:<14}{:>6}{:>9}{:>28}{:>12.0}{:>15}",
                r.arena,
                r.route,
                format!("{}/{n}", d.len()),
                format!("{:.1} ± {:.1} [{}, {}]", s.mean, s.sd, min(&f), max(&f)),
                steps.mean,
                if d.is_empty() { "-".into() } else { format!("{:.1} cm", summarize(&d).mean) }
            );
        }
        let fr2: Vec<f64> = self.runs.iter().map(|t| f64::from(t.test_failures)).collect();
        let reached: Vec<f64> = self.runs.iter().map(|t| f64::from(t.test_reached)).collect();
        let dist: Vec<f64> = self.runs.iter().filter_map(|t| t.test_distance_cm).collect();
        let (sf, sr) = (summarize(&fr2), summarize(&reached));
        let _ = writeln!(
            out,
            "per run: Failure Rate 2 {:.1} ± {:.1} (95% CI; sd {:.1}, range {}..{}) | routes reached {:.2} ± {:.2} of {} | mean distance {}",
            sf.mean,
            sf.ci95,
            sf.sd,
            min(&fr2),
            max(&fr2),
            sr.mean,
            sr.ci95,
            first.test_routes,
            if dist.is_empty() { "-".into() } else { format!("{:.1} cm", summarize(&dist).mean) }
        );
        out
    }
}

fn min(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::INFINITY, f64::min)
}

fn max(x: &[f64]) -> f64 {
    x.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// A rule's greedy candidate for `sfsl diff`: the angle, all tied angles, or the fixed
/// consequent.
fn greedy_text(c: &SavedController, i: usize) -> (String, Vec<usize>) {
    match (&c.worths, &c.consequents) {
        (Some(w), _) => {
            let mut row = [0.0; crate::learn::fsl::N_CAND];
            for (j, v) in row.iter_mut().enumerate() {
                *v = w[i][j];
            }
            let best = best_candidates(&row);
            let text = match best.as_slice() {
                [j] => format!("{:+.1}", CANDIDATES[*j]),
                all if all.len() == crate::learn::fsl::N_CAND => "tie (all 13)".into(),
                all => {
                    format!("tie {}", all.iter().map(|&j| format!("{:+}", CANDIDATES[j])).collect::<Vec<_>>().join("/"))
                }
            };
            (text, best)
        }
        (None, Some(q)) => (format!("{:+.2}", q[i]), Vec::new()),
        (None, None) => ("-".into(), Vec::new()),
    }
}

/// `sfsl diff`: per rule, the greedy candidate of each controller and whether they
/// differ; then the rules each never visited (every worth still at its start).
pub fn diff(a: (&str, &SavedController), b: (&str, &SavedController)) -> String {
    let mut out = String::new();
    let head = |name: &str, c: &SavedController| {
        let ldi = c.ldi.map_or_else(|| "learning not finished".into(), |l| format!("LDI {l}"));
        format!("{name}: {}, seed {}, {ldi}, {} learning steps", c.method, c.seed, c.learning_steps)
    };
    let _ = writeln!(out, "A = {}\nB = {}", head(a.0, a.1), head(b.0, b.1));
    // Each column as wide as its longest entry, two spaces apart: a tie's list of angles
    // never runs into the next column.
    let rows: Vec<(String, String, bool)> = (0..N_RULES)
        .map(|i| {
            let ((ta, ba), (tb, bb)) = (greedy_text(a.1, i), greedy_text(b.1, i));
            let same = ta == tb && ba == bb;
            (ta, tb, same)
        })
        .collect();
    let wa = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0).max(14);
    let wb = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0).max(14);
    let _ = writeln!(out, "{:>4}  {:<40}  {:>wa$}  {:>wb$}", "rule", "antecedents", "A greedy", "B greedy");
    let mut differ = Vec::new();
    for (i, (ta, tb, same)) in rows.iter().enumerate() {
        if !same {
            differ.push(i + 1);
        }
        let _ = writeln!(
            out,
            "{:>4}  {:<40}  {ta:>wa$}  {tb:>wb$}{}",
            i + 1,
            describe_rule(i),
            if *same { "" } else { "  differs" }
        );
    }
    let _ = writeln!(out, "{} of {N_RULES} rules differ{}", differ.len(), list(&differ));
    for (name, c) in [("A", a.1), ("B", b.1)] {
        let never: Option<Vec<usize>> = (0..N_RULES)
            .map(|i| c.never_visited(i).map(|v| (i, v)))
            .collect::<Option<Vec<_>>>()
            .map(|v| v.into_iter().filter(|&(_, nv)| nv).map(|(i, _)| i + 1).collect());
        match never {
            Some(n) => {
                let _ = writeln!(
                    out,
                    "{name} never visited {} rule{}{}",
                    n.len(),
                    if n.len() == 1 { "" } else { "s" },
                    list(&n)
                );
            }
            None => {
                let _ =
                    writeln!(out, "{name}: the file keeps no start worths (it does not learn), so visits are unknown");
            }
        }
    }
    out
}

fn list(rules: &[usize]) -> String {
    if rules.is_empty() {
        String::new()
    } else {
        format!(": {}", rules.iter().map(ToString::to_string).collect::<Vec<_>>().join(", "))
    }
}
