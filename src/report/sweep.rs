//! `sfsl sweep`'s report: one table of the methods' means per cell (and of SFSL
//! against FSL), and a heat map per metric.

use std::fmt::Write as _;

use super::results::Report;
use super::stats::{mean, welch};
use super::table::{Metric, fmt_p};
use crate::agent::Method;
use crate::experiment::setup::Labels;
use crate::experiment::sweep::Param;
use crate::experiment::{BatchResult, Experiment};

/// One cell of the grid.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Cell {
    /// The cell's values, one per parameter.
    pub values: Vec<String>,
    /// Per method and metric: the mean over runs.
    pub means: Vec<(String, Vec<Option<f64>>)>,
    /// Welch's p of LDI against FSL.
    pub p_ldi: Option<f64>,
    /// Welch's p of Failure Rate 1 against FSL.
    pub p_fr1: Option<f64>,
}

impl Cell {
    /// The summary of one cell's batch.
    pub fn new(values: &[String], exp: &Experiment, b: &BatchResult, labels: &Labels) -> Cell {
        let r = Report::new(exp, b, labels);
        let means = r
            .iter()
            .map(|(m, mr)| (m.name().to_string(), Metric::ALL.iter().map(|x| mean_opt(&x.values(mr))).collect()))
            .collect();
        let p = |metric: Metric| {
            let (a, f) = (r.method(Method::SFSL)?, r.method(Method::FSL)?);
            welch(&metric.values(a), &metric.values(f)).map(|t| t.p)
        };
        Cell { values: values.to_vec(), means, p_ldi: p(Metric::Ldi), p_fr1: p(Metric::TrainFailures) }
    }
}

fn mean_opt(v: &[f64]) -> Option<f64> {
    if v.is_empty() { None } else { Some(mean(v)) }
}

/// The grid as a table (text, also valid Markdown).
pub fn table(params: &[Param], cells: &[Cell], runs: u32) -> String {
    let mut o = String::new();
    let metrics = [Metric::Ldi, Metric::TrainFailures, Metric::EarlyFailures, Metric::TestFailures];
    let methods: Vec<String> =
        cells.first().map(|c| c.means.iter().map(|(m, _)| m.clone()).collect()).unwrap_or_default();
    let _ = writeln!(o, "Sweep: {runs} runs per method and cell; means per method; p: Welch, SFSL against FSL\n");
    let _ = write!(o, "|");
    for p in params {
        let _ = write!(o, " {} |", p.name);
    }
    for m in &methods {
        for x in metrics {
            let _ = write!(o, " {} {} |", m, x.key());
        }
    }
    let has_p = methods.iter().any(|m| m == "sfsl") && methods.iter().any(|m| m == "fsl");
    if has_p {
        let _ = write!(o, " p ldi | p train_failures |");
    }
    let _ =
        writeln!(o, "\n|{}", "---|".repeat(params.len() + methods.len() * metrics.len() + if has_p { 2 } else { 0 }));
    for c in cells {
        let _ = write!(o, "|");
        for v in &c.values {
            let _ = write!(o, " {v} |");
        }
        for (_, means) in &c.means {
            for x in metrics {
                let k = Metric::ALL.iter().position(|m| *m == x).unwrap_or(0);
                let _ = write!(o, " {} |", means[k].map_or("-".into(), |v| format!("{v:.1}")));
            }
        }
        if has_p {
            let _ = write!(o, " {} | {} |", c.p_ldi.map_or("-".into(), fmt_p), c.p_fr1.map_or("-".into(), fmt_p));
        }
        o.push('\n');
    }
    o
}
