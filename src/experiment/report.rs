//! Table 1 on stdout and the results JSON.

use serde_json::{Value, json};
use std::fmt::Write as _;

use super::batch::{BatchResult, Experiment, MethodResult, RunResult};
use super::methods::Method;
use super::stats::{Summary, summarize, welch};

/// The paper's Table 1 (five runs on a real e-puck).
pub const PAPER: [(&str, f64, f64, f64, f64); 2] =
    [("SFSL", 25.4, 8.8, 1.0, 107.09), ("FSL", 37.6, 87.3, 2.0, 124.001)];

/// The metrics of Table 1, in column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    Ldi,
    TrainFailures,
    EarlyFailures,
    TestFailures,
    TestDistance,
    TestReached,
}

impl Metric {
    pub const ALL: [Metric; 6] = [
        Metric::Ldi,
        Metric::TrainFailures,
        Metric::EarlyFailures,
        Metric::TestFailures,
        Metric::TestDistance,
        Metric::TestReached,
    ];

    /// The JSON key.
    pub fn key(self) -> &'static str {
        match self {
            Metric::Ldi => "ldi",
            Metric::TrainFailures => "train_failures",
            Metric::EarlyFailures => "early_failures",
            Metric::TestFailures => "test_failures",
            Metric::TestDistance => "test_distance_cm",
            Metric::TestReached => "test_reached",
        }
    }

    pub fn title(self) -> &'static str {
        match self {
            Metric::Ldi => "Avg. LDI",
            Metric::TrainFailures => "Failure Rate 1",
            Metric::EarlyFailures => "FR1 first 10 ep.",
            Metric::TestFailures => "Failure Rate 2",
            Metric::TestDistance => "Avg. Distance cm",
            Metric::TestReached => "routes reached",
        }
    }

    /// The value of one run, if it has one.
    pub fn of(self, r: &RunResult) -> Option<f64> {
        match self {
            Metric::Ldi => r.ldi.map(f64::from),
            Metric::TrainFailures => r.train_failures.map(f64::from),
            Metric::EarlyFailures => r.early_failures.map(f64::from),
            Metric::TestFailures => Some(f64::from(r.test_failures)),
            Metric::TestDistance => r.test_distance_cm,
            Metric::TestReached => Some(f64::from(r.test_reached)),
        }
    }

    pub fn values(self, m: &MethodResult) -> Vec<f64> {
        m.runs.iter().filter_map(|r| self.of(r)).collect()
    }
}

fn cell(s: &Summary, decimals: usize) -> String {
    if s.n == 0 {
        "-".into()
    } else if s.ci95.is_finite() {
        format!("{:.*} ± {:.*}", decimals, s.mean, decimals, s.ci95)
    } else {
        format!("{:.*}", decimals, s.mean)
    }
}

/// Table 1 as text: one row per method (means, with the 95% interval of the mean when
/// runs >= 2), the paper's rows, and the tests of each supervised method against FSL.
pub fn table(exp: &Experiment, b: &BatchResult) -> String {
    let mut out = String::new();
    let routes = exp.test_routes();
    let _ = writeln!(
        out,
        "Table 1: {} run{} per method from seed {} | training arena {} | test arenas {} ({} routes) | {} demonstration pairs",
        b.runs,
        if b.runs == 1 { "" } else { "s" },
        b.seed,
        exp.train.name,
        exp.tests.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", "),
        routes,
        exp.pairs.len()
    );
    let w = 18;
    let _ = write!(out, "{:<16}", "method");
    for m in Metric::ALL {
        let _ = write!(out, "{:>w$}", m.title());
    }
    out.push('\n');
    for mr in &b.methods {
        let _ = write!(out, "{:<16}", mr.method.label());
        for m in Metric::ALL {
            let s = summarize(&m.values(mr));
            let text =
                if m == Metric::TestReached && s.n > 0 { format!("{:.2} / {routes}", s.mean) } else { cell(&s, 1) };
            let _ = write!(out, "{text:>w$}");
        }
        out.push('\n');
    }
    for (name, ldi, fr1, fr2, dist) in PAPER {
        let _ = writeln!(
            out,
            "{:<16}{:>w$}{:>w$}{:>w$}{:>w$}{:>w$}{:>w$}",
            format!("paper {name}"),
            format!("{ldi:.1}"),
            format!("{fr1:.1}"),
            "-",
            format!("{fr2:.0}"),
            format!("{dist:.2}"),
            "all"
        );
    }
    if let Some(fsl) = b.methods.iter().find(|m| m.method == Method::Fsl) {
        for other in b.methods.iter().filter(|m| m.method != Method::Fsl && m.method.learns()) {
            let _ = write!(out, "{} vs FSL (Welch):", other.method.label());
            for m in [Metric::Ldi, Metric::TrainFailures, Metric::EarlyFailures, Metric::TestFailures] {
                let (a, f) = (m.values(other), m.values(fsl));
                match welch(&a, &f) {
                    Some(t) => {
                        let rel = if super::stats::mean(&f) != 0.0 {
                            format!(" ({:+.0}%)", 100.0 * (super::stats::mean(&a) / super::stats::mean(&f) - 1.0))
                        } else {
                            String::new()
                        };
                        let _ = write!(
                            out,
                            "  {} {:+.1}{} p={}",
                            m.key(),
                            super::stats::mean(&a) - super::stats::mean(&f),
                            rel,
                            fmt_p(t.p)
                        );
                    }
                    None => {
                        let _ = write!(out, "  {} n/a", m.key());
                    }
                }
            }
            out.push('\n');
        }
    }
    if let Some(lse) = b.methods.iter().find(|m| m.method == Method::Lse) {
        let _ = writeln!(
            out,
            "LSE fit: rank {} of 24, condition number {:.3e}, RMS residual {:.1} deg (inconsistent left/right demonstrations average out); {} test failures in {} runs",
            exp.lse.rank,
            exp.lse.condition,
            exp.lse.rmse,
            lse.runs.iter().map(|r| r.test_failures).sum::<u32>(),
            lse.runs.len()
        );
    }
    out
}

/// A p-value for people: three significant digits, scientific below 0.001.
pub fn fmt_p(p: f64) -> String {
    if p.is_nan() {
        "n/a".into()
    } else if p < 1e-3 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// The results JSON of the engine issue.
pub fn json(b: &BatchResult) -> Value {
    let mut methods = serde_json::Map::new();
    for mr in &b.methods {
        let mut mean = serde_json::Map::new();
        for m in Metric::ALL {
            let v = m.values(mr);
            let value = if v.is_empty() { Value::Null } else { json!(super::stats::mean(&v)) };
            mean.insert(m.key().into(), value);
        }
        methods.insert(mr.method.name().into(), json!({ "runs": mr.runs, "mean": mean }));
    }
    json!({ "seed": b.seed, "runs": b.runs, "methods": methods })
}
