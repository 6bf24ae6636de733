//! Table 1 on stdout and `report.md`, both made from a [`Report`].

use std::fmt::Write as _;

use super::results::{MethodRecord, Report};
use crate::agent::Method;
use crate::experiment::RunSummary;
use crate::experiment::missed::{Miss, MissCounts};
use crate::stats::{Summary, mann_whitney, mean, summarize, welch};

use crate::experiment::paper::PAPER;

/// The demonstrations' quality as a controller on their own: `init`'s and `lse`'s routes
/// reached and Failure Rate 2 (each run tests its own demonstrations greedily, no
/// learning), from the batch's rows or from [`Report::teacher`]. None when the batch
/// learned from no demonstrations or neither was tested.
pub fn teacher_line(r: &Report) -> Option<String> {
    let d = r.demos.as_ref()?;
    let source = match d.hash {
        Some(_) => d.path.clone(),
        None => format!("each run's own, from the {}", d.path),
    };
    let routes = r.test_routes();
    let part = |m: Method| {
        let mr = r.teacher_record(m)?;
        let reached = mean(&Metric::TestReached.values(mr));
        let fr2 = mean(&Metric::TestFailures.values(mr));
        Some(as_controller(m, reached, routes, fr2))
    };
    let parts: Vec<String> = [Method::INIT, Method::LSE].into_iter().filter_map(part).collect();
    (!parts.is_empty())
        .then(|| format!("The demonstrations ({source}) as a controller on their own: {}\n", parts.join("; ")))
}

/// How a controller made of demonstrations alone did on the test routes: `m` (`init` or
/// `lse`) reached `reached` of `routes` routes on average with Failure Rate 2 `fr2`. The
/// batch's line and the workbench's `c` in teleop say it in these words.
pub fn as_controller(m: Method, reached: f64, routes: usize, fr2: f64) -> String {
    format!("{} reaches {reached:.2} / {routes} routes with Failure Rate 2 {fr2:.1}", m.label())
}

/// The metrics of Table 1, in column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Learning Duration Index.
    Ldi,
    /// Failure Rate 1.
    TrainFailures,
    /// Failures of the first ten learning episodes.
    EarlyFailures,
    /// Failure Rate 2.
    TestFailures,
    /// Traversed distance of the reached test routes.
    TestDistance,
    /// Test routes reached.
    TestReached,
}

impl Metric {
    /// Every metric, in Table 1's column order.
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

    /// The column's title.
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

    /// The name of one run's value (no "Avg.").
    pub fn run_title(self) -> &'static str {
        match self {
            Metric::Ldi => "LDI",
            Metric::TestDistance => "test distance (cm)",
            other => other.title(),
        }
    }

    /// The value of one run, if it has one.
    pub fn of(self, r: &RunSummary) -> Option<f64> {
        match self {
            Metric::Ldi => r.ldi.map(f64::from),
            Metric::TrainFailures => r.train_failures.map(f64::from),
            Metric::EarlyFailures => r.early_failures.map(f64::from),
            Metric::TestFailures => Some(f64::from(r.test_failures)),
            Metric::TestDistance => r.test_distance_cm,
            Metric::TestReached => Some(f64::from(r.test_reached)),
        }
    }

    /// The metric's value in every run of `m` that has one.
    pub fn values(self, m: &MethodRecord) -> Vec<f64> {
        m.runs.iter().filter_map(|r| self.of(&r.summary)).collect()
    }

    /// Whether lower is better.
    pub fn lower_is_better(self) -> bool {
        self != Metric::TestReached
    }
}

fn cell(s: &Summary) -> String {
    if s.n == 0 {
        "-".into()
    } else if s.ci95.is_finite() {
        format!("{:.1} ± {:.1}", s.mean, s.ci95)
    } else {
        format!("{:.1}", s.mean)
    }
}

/// A p-value for people: three decimals, scientific below 0.001.
pub fn fmt_p(p: f64) -> String {
    if p.is_nan() {
        "n/a".into()
    } else if p < 1e-16 {
        "<1e-16".into()
    } else if p < 1e-3 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// The learning methods compared with FSL, in report order.
fn against_fsl(r: &Report) -> Vec<(Method, &MethodRecord)> {
    r.iter().filter(|(m, _)| *m != Method::FSL && m.learns()).collect()
}

/// Table 1 as text: one row per method (means, with the 95% interval of the mean when
/// runs >= 2), the paper's rows, and Welch's tests of each learner against FSL.
pub fn table(r: &Report) -> String {
    let mut out = String::new();
    let routes = r.test_routes();
    let _ = writeln!(
        out,
        "Table 1: {} run{} per method from seed {} | training arena {} | test arenas {} ({} routes) | distance: {}{}",
        r.runs,
        if r.runs == 1 { "" } else { "s" },
        r.seed,
        r.train_arena.name,
        r.test_arenas.iter().map(|a| a.name.as_str()).collect::<Vec<_>>().join(", "),
        routes,
        r.config.robot.encoder_reading.describe(),
        r.demos.as_ref().map_or(String::new(), |d| match d.hash {
            Some(_) => format!(" | demonstrations: {} ({} pairs, every run)", d.path, d.pairs),
            None => format!(" | demonstrations: per run ({} pairs from the {})", d.pairs, d.path),
        })
    );
    let w = 18;
    let _ = write!(out, "{:<16}", "method");
    for m in Metric::ALL {
        let _ = write!(out, "{:>w$}", m.title());
    }
    out.push('\n');
    for (method, mr) in r.iter() {
        let _ = write!(out, "{:<16}", method.label());
        for m in Metric::ALL {
            let s = summarize(&m.values(mr));
            let text = if m == Metric::TestReached && s.n > 0 { format!("{:.2} / {routes}", s.mean) } else { cell(&s) };
            // At least two spaces before every cell, however wide its value: columns
            // never run together (right-aligned in w - 2 after them, the same text as
            // right-aligned in w for any value that fits).
            let _ = write!(out, "  {text:>width$}", width = w - 2);
        }
        out.push('\n');
    }
    for (name, r) in PAPER {
        let (ldi, fr1, fr2, dist) = (r.ldi, r.failure_rate_1, r.failure_rate_2, r.distance_cm);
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
    if let Some(fsl) = r.method(Method::FSL) {
        for (method, other) in against_fsl(r) {
            let _ = write!(out, "{} vs FSL (p: Welch / Mann-Whitney):", method.label());
            for m in [Metric::Ldi, Metric::TrainFailures, Metric::EarlyFailures, Metric::TestFailures] {
                let (a, f) = (m.values(other), m.values(fsl));
                match welch(&a, &f) {
                    Some(t) => {
                        let u = mann_whitney(&a, &f).map_or("n/a".to_string(), |u| fmt_p(u.p));
                        let _ = write!(
                            out,
                            "  {} {:+.1}{} p={}/{u}",
                            m.key(),
                            mean(&a) - mean(&f),
                            relative(&a, &f),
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
    let _ = write!(out, "Missed test routes, by cause:");
    for (method, mr) in r.iter() {
        let c = missed(mr);
        let causes: Vec<String> = Miss::ALL.iter().map(|&m| format!("{} {}", c.get(m), m.label())).collect();
        let _ = write!(out, "  {} {} ({})", method.label(), c.total(), causes.join(", "));
    }
    out.push('\n');
    if let Some(text) = lse_summary(r) {
        let _ = writeln!(out, "{text}");
    }
    out.push_str(&teacher_line(r).unwrap_or_default());
    out
}

/// The missed test routes of every run of a method, by cause.
fn missed(mr: &MethodRecord) -> MissCounts {
    mr.runs.iter().fold(MissCounts::default(), |c, x| c.merged(&x.summary.missed))
}

/// What the least-squares fit looked like, and Fig. 1 in the data (table and report).
fn lse_summary(r: &Report) -> Option<String> {
    let (lse, info) = (r.method(Method::LSE)?, r.lse.as_ref()?);
    let h = &info.head_on;
    // Per run, every run fits its own demonstrations; the figures are run 0's.
    let whose = match &r.demos {
        Some(d) if d.hash.is_none() => " (run 0's demonstrations; each run fits its own)",
        _ => "",
    };
    let mut warn = String::new();
    if info.rank < 24 {
        warn.push_str(&format!(
            "\nLSE warning: rank {} of 24: the demonstrations leave {} without support; their consequents are 0",
            info.rank,
            crate::error::count(24 - info.rank as u64, "rule")
        ));
    }
    if h.pairs == 0 {
        return Some(format!(
            "LSE fit{whose}: rank {} of 24, RMS residual {:.1} deg; {} test failures in {} runs\n\
             LSE head-on (Fig. 1): the demonstrations hold no pair with an obstacle ahead only{warn}",
            info.rank,
            info.rmse_deg,
            lse.runs.iter().map(|r| r.summary.test_failures).sum::<u32>(),
            lse.runs.len(),
        ));
    }
    Some(
        format!(
            "LSE fit{whose}: rank {} of 24, condition number {:.3e}, RMS residual {:.1} deg; {} test failures in {} runs\n\
         LSE head-on (Fig. 1): in {} pairs with an obstacle ahead only, the supervisor turned hard left {} times and hard right {}; \
         on those inputs the fit turns {:.1} deg on average and less than 20 deg in {} of them",
            info.rank,
            info.condition,
            info.rmse_deg,
            lse.runs.iter().map(|r| r.summary.test_failures).sum::<u32>(),
            lse.runs.len(),
            h.pairs,
            h.left,
            h.right,
            h.mean_abs_output,
            h.fit_soft
        ) + &warn,
    )
}

fn relative(a: &[f64], f: &[f64]) -> String {
    let (ma, mf) = (mean(a), mean(f));
    if mf != 0.0 && mf.is_finite() && ma.is_finite() {
        format!(" ({:+.0}%)", 100.0 * (ma / mf - 1.0))
    } else {
        String::new()
    }
}

fn md_num(v: f64) -> String {
    if v.is_finite() { format!("{v:.2}") } else { "-".into() }
}

/// `report.md`: Table 1 with mean, sd and 95% interval per metric, the paper's rows,
/// the tests against FSL, the figures, and the configuration.
pub fn markdown(r: &Report, figures: &[(String, String)]) -> Result<String, crate::error::ValueError> {
    let mut o = String::new();
    let _ = writeln!(o, "# sfsl report\n");
    let _ = writeln!(
        o,
        "{} independent runs per method; run *i* uses seed {} + *i*. Learning in `{}`, greedy tests on {} ({} routes); \
         the distance from {} (`robot.encoder_reading`). \
         Cells are mean ± half-width of the 95% interval of the mean (Student's t), sd in brackets.\n",
        r.runs,
        r.seed,
        r.train_arena.name,
        r.test_arenas.iter().map(|a| format!("`{}`", a.name)).collect::<Vec<_>>().join(", "),
        r.test_routes(),
        r.config.robot.encoder_reading.describe()
    );
    let _ = writeln!(o, "## Table 1\n");
    let _ = write!(o, "| method |");
    for m in Metric::ALL {
        let _ = write!(o, " {} |", m.title());
    }
    let _ = writeln!(o, "\n|---|{}", "---:|".repeat(Metric::ALL.len()));
    for (method, mr) in r.iter() {
        let _ = write!(o, "| {} |", method.label());
        for m in Metric::ALL {
            let s = summarize(&m.values(mr));
            if s.n == 0 {
                let _ = write!(o, " - |");
            } else if s.n >= 2 {
                let _ = write!(o, " {} ± {} ({}) |", md_num(s.mean), md_num(s.ci95), md_num(s.sd));
            } else {
                let _ = write!(o, " {} |", md_num(s.mean));
            }
        }
        o.push('\n');
    }
    for (name, r) in PAPER {
        let (ldi, fr1, fr2, dist) = (r.ldi, r.failure_rate_1, r.failure_rate_2, r.distance_cm);
        let _ = writeln!(o, "| paper {name} (5 runs, real e-puck) | {ldi} | {fr1} | - | {fr2} | {dist} | all |");
    }
    if let Some(line) = teacher_line(r) {
        let _ = write!(o, "\n{line}");
    }
    let _ = writeln!(o, "\n## Per metric: n, mean, sd, 95% interval\n");
    let _ = writeln!(o, "| metric | method | n | mean | sd | 95% interval |\n|---|---|---:|---:|---:|---:|");
    for m in Metric::ALL {
        for (method, mr) in r.iter() {
            let s = summarize(&m.values(mr));
            if s.n == 0 {
                continue;
            }
            let ci = if s.ci95.is_finite() {
                format!("{} .. {}", md_num(s.mean - s.ci95), md_num(s.mean + s.ci95))
            } else {
                "-".into()
            };
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {} | {} |",
                m.title(),
                method.label(),
                s.n,
                md_num(s.mean),
                md_num(s.sd),
                ci
            );
        }
    }
    if let Some(fsl) = r.method(Method::FSL) {
        for (method, other) in against_fsl(r) {
            let _ = writeln!(o, "\n## {} against FSL\n", method.label());
            let _ = writeln!(
                o,
                "| metric | {} | FSL | difference | relative | Welch t | Welch p | Mann-Whitney U | U p |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|",
                method.label()
            );
            for m in Metric::ALL {
                let (a, f) = (m.values(other), m.values(fsl));
                if a.is_empty() || f.is_empty() {
                    continue;
                }
                let (wt, wp) = welch(&a, &f).map_or(("-".into(), "-".into()), |t| (md_num(t.statistic), fmt_p(t.p)));
                let (u, up) = mann_whitney(&a, &f)
                    .map_or(("-".into(), "-".into()), |t| (format!("{:.1}", t.statistic), fmt_p(t.p)));
                let rel = relative(&a, &f);
                let _ = writeln!(
                    o,
                    "| {} | {} | {} | {} | {} | {wt} | {wp} | {u} | {up} |",
                    m.title(),
                    md_num(mean(&a)),
                    md_num(mean(&f)),
                    md_num(mean(&a) - mean(&f)),
                    rel.trim().trim_start_matches('(').trim_end_matches(')')
                );
            }
        }
    }
    if let Some(text) = lse_summary(r) {
        let _ = writeln!(o, "\n{text}");
    }
    let _ = writeln!(o, "\n## Why test routes were missed\n");
    let _ = writeln!(
        o,
        "Every greedy test run that ended at the step limit, classified from its last {} steps \
         (`docs/experiment.md`): still getting closer, in one spot, or moving without getting closer.\n",
        crate::experiment::missed::TAIL_STEPS
    );
    let _ = write!(o, "| method | test runs | missed |");
    for m in Miss::ALL {
        let _ = write!(o, " {} |", m.label());
    }
    let _ = writeln!(o, "\n|---|---:|---:|---:|---:|---:|");
    for (method, mr) in r.iter() {
        let c = missed(mr);
        let runs: u32 = mr.runs.iter().map(|x| x.summary.test_routes).sum();
        let _ = write!(o, "| {} | {runs} | {} |", method.label(), c.total());
        for m in Miss::ALL {
            let _ = write!(o, " {} |", c.get(m));
        }
        o.push('\n');
    }
    if !figures.is_empty() {
        let _ = writeln!(o, "\n## Figures\n");
        for (file, caption) in figures {
            let _ = writeln!(o, "![{caption}]({file})\n\n*{caption}*\n");
        }
    }
    let _ = writeln!(o, "## Configuration\n");
    let _ = writeln!(
        o,
        "- training arena: `{}` (`{}`, FNV-1a {})",
        r.train_arena.name, r.train_arena.path, r.train_arena.hash
    );
    for a in &r.test_arenas {
        let _ = writeln!(o, "- test arena: `{}` (`{}`, FNV-1a {}, {} routes)", a.name, a.path, a.hash, a.routes);
    }
    match &r.demos {
        Some(d) => {
            let _ = writeln!(o, "- demonstrations: {}", d.describe());
        }
        None => {
            let _ = writeln!(o, "- demonstrations: none (no supervised method)");
        }
    }
    let _ = writeln!(
        o,
        "- seed {}, {} runs, methods: {}",
        r.seed,
        r.runs,
        r.methods.keys().cloned().collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(
        o,
        "\nEvery parameter (the `--config` format):\n\n```toml\n{}```",
        crate::config::toml_text(&r.config)?
    );
    Ok(o)
}

/// `--routes`: every test route's straight line and shortest clear path (`clear`, by test
/// arena and route: [`crate::sim::route_length`]) and, over the runs that reached it, the
/// centre's path, the encoder distance (Section 5's Avg. Distance) and what the turns on
/// the spot add to it, per method: where the test distance comes from.
pub fn route_table(
    b: &crate::experiment::BatchResult,
    reading: crate::config::EncoderReading,
    clear: &[Vec<crate::sim::route_length::RouteLength>],
) -> String {
    // The arena column as wide as its longest name.
    let w =
        b.methods.iter().flat_map(|m| m.runs.first()).flat_map(|r| &r.tests).map(|t| t.arena.len()).max().unwrap_or(0);
    let w = w.max("arena".len());
    // Turns on the spot add to absolute pulses; signed counts cancel them.
    let turns = match reading {
        crate::config::EncoderReading::Absolute => "of which turns cm",
        crate::config::EncoderReading::Signed => " turns, not counted",
    };
    let reading = reading.describe();
    let mut o = format!(
        "Test routes (means over the runs that reached each route; clear: the shortest path 5 cm from every surface; encoder cm from {reading}):\n\
         method           {:<w$} route  straight cm  clear cm  reached   path cm  encoder cm  {turns}\n",
        "arena"
    );
    for m in &b.methods {
        let Some(first) = m.runs.first() else { continue };
        for (k, r0) in first.tests.iter().enumerate() {
            let reached: Vec<&crate::experiment::RouteResult> =
                m.runs.iter().filter_map(|r| r.tests.get(k)).filter(|t| t.reached).collect();
            let avg = |f: fn(&crate::experiment::RouteResult) -> f64| {
                if reached.is_empty() {
                    "-".to_string()
                } else {
                    format!("{:.1}", reached.iter().map(|t| f(t)).sum::<f64>() / reached.len() as f64)
                }
            };
            let _ = writeln!(
                o,
                "{:<16} {:<w$} {:>5} {:>12.1} {:>9} {:>5}/{:<3} {:>9} {:>11} {:>18}",
                m.method.label(),
                r0.arena,
                r0.route + 1,
                r0.straight_cm,
                clear
                    .get(r0.arena_index)
                    .and_then(|a| a.get(r0.route))
                    .and_then(|l| l.path_cm)
                    .map_or("-".to_string(), |c| format!("{c:.1}")),
                reached.len(),
                m.runs.len(),
                avg(|t| t.path_cm),
                avg(|t| t.distance_cm),
                avg(|t| t.turn_cm),
            );
        }
    }
    o
}

/// `s` as a Markdown code span on one line: control characters escaped (a path with a
/// line break once wrote a heading into sensitivity.md), fenced with one backtick more
/// than the longest run of them inside.
pub fn code_span(s: &str) -> String {
    let s = crate::error::printable(s);
    let longest = s.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest + 1);
    let pad = if s.starts_with('`') || s.ends_with('`') { " " } else { "" };
    format!("{fence}{pad}{s}{pad}{fence}")
}

#[cfg(test)]
mod code_span_tests {
    #[test]
    fn a_code_span_is_one_line_and_holds_its_backticks() {
        assert_eq!(super::code_span("a.toml"), "`a.toml`");
        assert_eq!(super::code_span("a\n# b.toml"), "`a\\n# b.toml`");
        assert_eq!(super::code_span("x``y"), "```x``y```");
        assert_eq!(super::code_span("`x"), "`` `x ``");
    }
}
