//! `sfsl sweep`'s report: one table of the methods' means per cell (and of SFSL
//! against FSL), and a heat map per metric.

use std::fmt::Write as _;

use super::results::Report;
use super::table::{Metric, fmt_p};
use crate::agent::Method;
use crate::experiment::setup::Labels;
use crate::experiment::sweep::Param;
use crate::experiment::{BatchResult, Experiment};
use crate::stats::{mean, welch};

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepCell {
    /// The cell's values, one per parameter.
    pub values: Vec<String>,
    /// Per method and metric: the mean over runs.
    pub means: Vec<(String, Vec<Option<f64>>)>,
    /// Welch's p of LDI against FSL.
    pub p_ldi: Option<f64>,
    /// Welch's p of Failure Rate 1 against FSL.
    pub p_fr1: Option<f64>,
    /// Each other method against FSL on the same run seeds (when FSL ran): paired
    /// one-sided tests of LDI and Failure Rate 1.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vs_fsl: Vec<(String, VsFsl)>,
    /// Each method whose control (the same learner without demonstrations, when it is
    /// not FSL) also ran, against it on the same seeds: (method, control, the tests).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vs_control: Vec<(String, String, VsFsl)>,
}

/// A method against FSL on the same run seeds: the Wilcoxon signed-rank test of its LDI
/// and Failure Rate 1 less FSL's, run by run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VsFsl {
    /// LDI: the one-sided p of "larger than FSL's" (worse) and of "smaller" (better).
    pub ldi: Option<crate::stats::Paired>,
    /// Failure Rate 1, the same.
    pub fr1: Option<crate::stats::Paired>,
}

impl SweepCell {
    /// The summary of one cell's batch.
    pub fn new(values: &[String], exp: &Experiment, b: &BatchResult, labels: &Labels) -> SweepCell {
        let r = Report::new(exp, b, labels);
        let means = r
            .iter()
            .map(|(m, mr)| (m.name().to_string(), Metric::ALL.iter().map(|x| mean_opt(&x.values(mr))).collect()))
            .collect();
        let p = |metric: Metric| {
            let (a, f) = (r.method(Method::SFSL)?, r.method(Method::FSL)?);
            welch(&metric.values(a), &metric.values(f)).map(|t| t.p)
        };
        let fsl = r.method(Method::FSL);
        let vs_fsl = r
            .iter()
            .filter(|(m, _)| *m != Method::FSL && m.learns())
            .filter_map(|(m, mr)| {
                let f = fsl?;
                let paired = |x: Metric| crate::stats::wilcoxon_signed_rank(&x.values(mr), &x.values(f));
                Some((m.name().to_string(), VsFsl { ldi: paired(Metric::Ldi), fr1: paired(Metric::TrainFailures) }))
            })
            .collect();
        let vs_control = r
            .iter()
            .filter_map(|(m, mr)| {
                let c = m.control()?;
                let cr = r.method(c)?;
                let paired = |x: Metric| crate::stats::wilcoxon_signed_rank(&x.values(mr), &x.values(cr));
                let v = VsFsl { ldi: paired(Metric::Ldi), fr1: paired(Metric::TrainFailures) };
                Some((m.name().to_string(), c.name().to_string(), v))
            })
            .collect();
        SweepCell {
            values: values.to_vec(),
            means,
            p_ldi: p(Metric::Ldi),
            p_fr1: p(Metric::TrainFailures),
            vs_fsl,
            vs_control,
        }
    }

    /// A design's point that was not run (its episodes cannot start): every mean absent.
    pub fn cannot_start(values: &[String], methods: &[Method]) -> SweepCell {
        let means = methods.iter().map(|m| (m.name().to_string(), vec![None; Metric::ALL.len()])).collect();
        SweepCell {
            values: values.to_vec(),
            means,
            p_ldi: None,
            p_fr1: None,
            vs_fsl: Vec::new(),
            vs_control: Vec::new(),
        }
    }
}

/// `sweep.json`: what a sweep (or a slice of one, `--cell-range`) ran and its cells.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The parameters of the whole grid, as given.
    pub params: Vec<ParamRecord>,
    /// The methods, by registry name.
    pub methods: Vec<String>,
    /// Runs per method and cell.
    pub runs: u32,
    /// The batch's seed in every cell.
    pub seed: u64,
    /// The cells of the whole grid (or design).
    pub grid_cells: usize,
    /// The design the cells are, when they are not the parameters' grid (`sobol N seed S`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<String>,
    /// The index of the first cell here.
    pub first_cell: usize,
    /// The cells here, in the grid's order.
    pub cells: Vec<SweepCell>,
    /// The configuration the cells' values change.
    pub config: crate::config::Config,
    /// What the cells ran on, by content: `sfsl merge` joins only slices of the same
    /// inputs (absent in files of earlier versions, which merge refuses by version).
    #[serde(default)]
    pub inputs: SweepInputs,
    /// The calibration space given (`--space`): its target names the nearest cell.
    #[cfg(feature = "calibrate")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub space: Option<crate::experiment::Space>,
}

/// A sweep's inputs by content (FNV-1a, 16 hex digits): the arenas, the demonstration
/// file and each `source=` file, so that slices run on other inputs do not merge.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepInputs {
    /// The training arena's.
    pub train: String,
    /// Each test arena's.
    pub tests: Vec<String>,
    /// The `--demos` file's, when a method learned from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub demos: Option<String>,
    /// Each demonstration file a `source=` value names: (the value, its hash).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sources: Vec<(String, String)>,
}

impl SweepInputs {
    /// The inputs of `spec`, its `source=` files read for their hash.
    pub fn of(spec: &crate::experiment::SweepSpec) -> SweepInputs {
        let hex = |h: u64| format!("{h:016x}");
        let sources = spec
            .params
            .iter()
            .filter(|p| p.key == "source")
            .flat_map(|p| p.values.iter())
            .filter(|v| v.parse::<crate::config::Teacher>().is_err())
            .map(|v| {
                let path = crate::experiment::setup::resolve(std::path::Path::new(v));
                (v.clone(), crate::experiment::setup::file_hash(&path).map_or_else(|| "-".into(), hex))
            })
            .collect();
        SweepInputs {
            train: hex(spec.inputs.train.content_hash),
            tests: spec.inputs.tests.iter().map(|a| hex(a.content_hash)).collect(),
            demos: spec.inputs.labels.demos_hash.map(hex),
            sources,
        }
    }
}

/// Whether `dir` is a sweep's output (a `sweep.json`, no `results.json`): what `sfsl
/// merge` is given decides which merge it makes.
pub fn is_sweep_slice(dir: &std::path::Path) -> bool {
    dir.join("sweep.json").exists() && !dir.join("results.json").exists()
}

/// A swept parameter as `sweep.json` keeps it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamRecord {
    /// The name as given.
    pub name: String,
    /// The configuration key, or `demos`.
    pub key: String,
    /// The values.
    pub values: Vec<String>,
}

impl SweepFile {
    /// The parameters as the sweep's functions take them.
    pub fn params(&self) -> Vec<Param> {
        self.params
            .iter()
            .map(|p| Param { name: p.name.clone(), key: p.key.clone(), values: p.values.clone() })
            .collect()
    }

    /// The record of a sweep of `params` whose cells `first_cell..` are `cells`.
    pub fn new(
        params: &[Param],
        methods: &[Method],
        runs: u32,
        seed: u64,
        first_cell: usize,
        cells: Vec<SweepCell>,
        config: crate::config::Config,
    ) -> SweepFile {
        SweepFile {
            params: params
                .iter()
                .map(|p| ParamRecord { name: p.name.clone(), key: p.key.clone(), values: p.values.clone() })
                .collect(),
            methods: methods.iter().map(|m| m.name().to_string()).collect(),
            runs,
            seed,
            grid_cells: params.iter().map(|p| p.values.len()).product(),
            design: None,
            first_cell,
            cells,
            config,
            inputs: SweepInputs::default(),
            #[cfg(feature = "calibrate")]
            space: None,
        }
    }

    /// Runs the cells of `spec` (the whole grid, a slice, or a design's points) and
    /// gathers them into the sweep's record, with `space` (a calibration space names the
    /// cell nearest its target); `progress` is called once a run.
    pub fn run(
        spec: &crate::experiment::SweepSpec,
        #[cfg(feature = "calibrate")] space: Option<crate::experiment::Space>,
        progress: &(dyn Fn() + Sync),
    ) -> Result<SweepFile, crate::error::InputError> {
        use crate::experiment::CellRun;
        let mut cells = Vec::new();
        crate::experiment::run_sweep(spec, progress, &mut |values, run| {
            cells.push(match run {
                CellRun::Ran(exp, b) => SweepCell::new(values, exp, b, &spec.inputs.labels),
                CellRun::CannotStart => SweepCell::cannot_start(values, spec.methods),
            });
        })?;
        let first = spec.cell_range.map_or(0, |r| r.0);
        let mut file =
            SweepFile::new(spec.params, spec.methods, spec.runs, spec.seed, first, cells, spec.inputs.cfg.clone());
        if let Some(d) = &spec.design {
            file.grid_cells = d.points;
            file.design = Some(format!("sobol {} seed {}", d.points, spec.seed));
        }
        file.inputs = SweepInputs::of(spec);
        #[cfg(feature = "calibrate")]
        {
            file.space = space;
        }
        Ok(file)
    }

    /// Checks that the file is what a sweep writes, before anything is drawn from it:
    /// every parameter of a grid with values, known methods, a grid of the parameters' size (a
    /// design within the limit), the cells inside it, each with a value per parameter
    /// (a grid's from its parameter), a finite non-negative mean or none per method and
    /// metric, p within [0, 1], and no text that would break a table (`|`, a line break,
    /// a control character). The message names the field.
    pub fn check(&self) -> Result<(), crate::error::ValueError> {
        let bad_text = |t: &str| t.chars().any(|c| c == '|' || c.is_control());
        if self.params.is_empty() {
            return Err("params: a sweep has at least one parameter".into());
        }
        for (i, p) in self.params.iter().enumerate() {
            // A design's values are its cells' own; a grid's are listed with the parameter.
            if p.values.is_empty() && self.design.is_none() {
                return Err(format!("params[{i}].values: a parameter has at least one value").into());
            }
            if [&p.name, &p.key].into_iter().chain(&p.values).any(|t| bad_text(t)) {
                return Err(format!("params[{i}]: a `|`, line break or control character in a name or value").into());
            }
        }
        if self.methods.is_empty() {
            return Err("methods: a sweep runs at least one method".into());
        }
        for m in &self.methods {
            m.parse::<Method>().map_err(|e| format!("methods: {e}"))?;
        }
        if self.runs == 0 {
            return Err("runs: a sweep has at least one run a cell".into());
        }
        let grid = self.params.iter().try_fold(1usize, |n, p| n.checked_mul(p.values.len()));
        let expected = match &self.design {
            None => grid.filter(|&n| n <= crate::experiment::MAX_CELLS),
            Some(_) => {
                (1..=crate::experiment::MAX_DESIGN as usize).contains(&self.grid_cells).then_some(self.grid_cells)
            }
        };
        if expected != Some(self.grid_cells) {
            return Err(format!("grid_cells: {} is not the grid's or design's size", self.grid_cells).into());
        }
        if self.first_cell.checked_add(self.cells.len()).is_none_or(|end| end > self.grid_cells) {
            return Err(format!(
                "cells: {} cells from cell {} pass the grid's {}",
                self.cells.len(),
                self.first_cell,
                self.grid_cells
            )
            .into());
        }
        for (k, c) in self.cells.iter().enumerate() {
            let at = format!("cells[{k}]");
            if c.values.len() != self.params.len() {
                return Err(
                    format!("{at}.values: {} values for {} parameters", c.values.len(), self.params.len()).into()
                );
            }
            for (v, p) in c.values.iter().zip(&self.params) {
                let known = if self.design.is_some() {
                    v.parse::<f64>().is_ok_and(f64::is_finite)
                } else {
                    p.values.contains(v)
                };
                if !known || bad_text(v) {
                    return Err(
                        format!("{at}.values: `{}` is not a value of {}", crate::error::shown(v), p.name).into()
                    );
                }
            }
            let names: Vec<&str> = c.means.iter().map(|(n, _)| n.as_str()).collect();
            if names != self.methods.iter().map(String::as_str).collect::<Vec<_>>() {
                return Err(format!("{at}.means: the methods are not the sweep's").into());
            }
            for (n, v) in &c.means {
                if v.len() != Metric::ALL.len() {
                    return Err(
                        format!("{at}.means.{n}: {} figures, Table 1 has {}", v.len(), Metric::ALL.len()).into()
                    );
                }
                if v.iter().flatten().any(|x| !(x.is_finite() && (0.0..=1e12).contains(x))) {
                    return Err(format!("{at}.means.{n}: a mean is not a finite number within [0, 1e12]").into());
                }
            }
            let probability = |p: &Option<f64>| p.is_some_and(|p| !(0.0..=1.0).contains(&p));
            let paired = |t: &VsFsl| {
                [t.ldi, t.fr1]
                    .iter()
                    .flatten()
                    .any(|p| !((0.0..=1.0).contains(&p.p_less) && (0.0..=1.0).contains(&p.p_greater)))
            };
            if probability(&c.p_ldi)
                || probability(&c.p_fr1)
                || c.vs_fsl.iter().any(|(_, t)| paired(t))
                || c.vs_control.iter().any(|(_, _, t)| paired(t))
            {
                return Err(format!("{at}: a p outside [0, 1]").into());
            }
            let unknown = |n: &String| !self.methods.contains(n);
            if c.vs_fsl.iter().any(|(n, _)| unknown(n)) || c.vs_control.iter().any(|(n, b, _)| unknown(n) || unknown(b))
            {
                return Err(format!("{at}: a test of a method the sweep did not run").into());
            }
        }
        Ok(())
    }

    /// The sweep of slices (their `sweep.json`, each checked): the same grid, methods,
    /// runs and seed, their cells adjoining from 0 to the grid's end.
    pub fn merge(mut parts: Vec<(std::path::PathBuf, SweepFile)>) -> Result<SweepFile, crate::error::InputError> {
        use crate::error::InputError;
        parts.sort_by_key(|(_, s)| s.first_cell);
        let Some((first_path, first)) = parts.first() else {
            return Err(InputError::invalid(std::path::Path::new("merge"), "no slice given"));
        };
        let mut cells = Vec::new();
        for (path, s) in &parts {
            let same = s.params == first.params
                && s.methods == first.methods
                && s.runs == first.runs
                && s.seed == first.seed
                && s.design == first.design
                && s.config == first.config;
            if !same || s.grid_cells != first.grid_cells {
                return Err(InputError::invalid(
                    path,
                    format!(
                        "is a slice of another sweep than {} (parameters, methods, runs or seed differ)",
                        first_path.display()
                    ),
                ));
            }
            #[cfg(feature = "calibrate")]
            let same_space = s.space == first.space;
            #[cfg(not(feature = "calibrate"))]
            let same_space = true;
            if s.inputs != first.inputs || !same_space {
                return Err(InputError::invalid(
                    path,
                    format!(
                        "ran on other inputs than {} (the arenas, the demonstrations or the space differ)",
                        first_path.display()
                    ),
                ));
            }
            if s.first_cell != cells.len() {
                return Err(InputError::invalid(
                    path,
                    format!(
                        "starts at cell {} where the slices before end at {}: a slice is missing or overlaps",
                        s.first_cell,
                        cells.len()
                    ),
                ));
            }
            cells.extend(s.cells.iter().cloned());
        }
        if cells.len() != first.grid_cells {
            return Err(InputError::invalid(
                &parts[parts.len() - 1].0,
                format!("the slices end at cell {} of the grid's {}", cells.len(), first.grid_cells),
            ));
        }
        Ok(SweepFile { first_cell: 0, cells, ..first.clone() })
    }
}

fn mean_opt(v: &[f64]) -> Option<f64> {
    if v.is_empty() { None } else { Some(mean(v)) }
}

/// The grid as a table of one row per cell and method (text, also valid Markdown): the
/// means of Table 1's columns, and against FSL (when it ran) the change of the mean LDI
/// and Failure Rate 1 with the paired one-sided p of "worse" and of "better".
pub fn sweep_methods_table(params: &[Param], cells: &[SweepCell], runs: u32) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "Sweep: {runs} runs per method and cell; means; against FSL on the same run seeds: the change of the mean, and the Wilcoxon signed-rank one-sided p of worse / better\n"
    );
    let _ = write!(o, "|");
    for p in params {
        let _ = write!(o, " {} |", p.name);
    }
    let _ = writeln!(
        o,
        " method | LDI | Failure Rate 1 | first 10 ep. | Failure Rate 2 | routes reached | LDI vs FSL (p worse / better) | FR1 vs FSL (p worse / better) |"
    );
    let _ = writeln!(o, "|{}", "---|".repeat(params.len() + 8));
    let at = |means: &[Option<f64>], x: Metric| means[Metric::ALL.iter().position(|m| *m == x).unwrap_or(0)];
    for c in cells {
        let fsl = c.means.iter().find(|(m, _)| m == "fsl").map(|(_, v)| v.clone());
        for (name, means) in &c.means {
            let _ = write!(o, "|");
            for v in &c.values {
                let _ = write!(o, " {v} |");
            }
            let num = |x: Metric, d: usize| at(means, x).map_or("-".into(), |v| format!("{v:.d$}"));
            let _ = write!(
                o,
                " {name} | {} | {} | {} | {} | {} |",
                num(Metric::Ldi, 1),
                num(Metric::TrainFailures, 1),
                num(Metric::EarlyFailures, 1),
                num(Metric::TestFailures, 1),
                num(Metric::TestReached, 2)
            );
            let vs = c.vs_fsl.iter().find(|(m, _)| m == name).map(|(_, v)| *v);
            for (x, p) in [(Metric::Ldi, vs.and_then(|v| v.ldi)), (Metric::TrainFailures, vs.and_then(|v| v.fr1))] {
                let change = match (at(means, x), fsl.as_ref().and_then(|f| at(f, x))) {
                    (Some(m), Some(f)) if f != 0.0 && name != "fsl" => format!("{:+.0}%", 100.0 * (m - f) / f),
                    _ => "-".into(),
                };
                match p {
                    Some(p) => {
                        let _ = write!(o, " {change} ({} / {}) |", fmt_p(p.p_greater), fmt_p(p.p_less));
                    }
                    None => {
                        let _ = write!(o, " {change} |");
                    }
                }
            }
            o.push('\n');
        }
    }
    o
}

/// One matrix cell: the change of a mean from the reference's (`-` when either is
/// absent or the reference is 0), marked `-` where the paired test says worse at
/// p < 0.05 and `+` where it says better.
fn change_cell(
    mine: Option<&[Option<f64>]>,
    base: Option<&[Option<f64>]>,
    x: Metric,
    p: Option<crate::stats::Paired>,
) -> String {
    let at = |means: &[Option<f64>]| means[Metric::ALL.iter().position(|m| *m == x).unwrap_or(0)];
    let change = match (mine.and_then(at), base.and_then(at)) {
        (Some(a), Some(f)) if f != 0.0 => format!("{:+.0}%", 100.0 * (a - f) / f),
        _ => "-".into(),
    };
    let mark = match p {
        Some(p) if p.p_greater < 0.05 => "-",
        Some(p) if p.p_less < 0.05 => "+",
        _ => "",
    };
    format!("{change}{mark}")
}

/// The methods against FSL over the sources of a sweep whose only parameter is
/// `source`: a row per method, a column per source, each cell the change of the mean
/// LDI and Failure Rate 1 from FSL's on the same seeds, marked `-` where the paired
/// one-sided test says worse (p < 0.05) and `+` where it says better; then a row per
/// source of the demonstrations' quality as a controller (`init`'s and `lse`'s routes
/// reached and Failure Rate 2), when they ran. None for any other sweep.
pub fn sweep_source_matrix(params: &[Param], cells: &[SweepCell], runs: u32) -> Option<String> {
    if params.len() != 1 || params[0].key != "source" || cells.is_empty() {
        return None;
    }
    let at = |means: &[Option<f64>], x: Metric| means[Metric::ALL.iter().position(|m| *m == x).unwrap_or(0)];
    let mut o = format!(
        "Against FSL (a row `A against B`: against its control B, the same learner without demonstrations), {runs} runs a cell on the same seeds: the change of the mean LDI / Failure Rate 1 (a sign after a figure: the paired one-sided Wilcoxon test at p < 0.05, `+` better, `-` worse)\n\n| method |"
    );
    for c in cells {
        let _ = write!(o, " {} |", c.values[0]);
    }
    let _ = writeln!(o, "\n|---|{}", "---:|".repeat(cells.len()));
    let methods: Vec<String> = cells[0].means.iter().map(|(m, _)| m.clone()).collect();
    let mean_of = |c: &SweepCell, n: &str| c.means.iter().find(|(x, _)| x == n).map(|(_, v)| v.clone());
    // A method's row against a reference (FSL, or its control) with that cell's tests.
    let row = |o: &mut String, label: &str, m: &str, reference: &str, tests: &dyn Fn(&SweepCell) -> Option<VsFsl>| {
        let _ = write!(o, "| {label} |");
        for c in cells {
            let (mine, base) = (mean_of(c, m), mean_of(c, reference));
            let vs = tests(c);
            let _ = write!(
                o,
                " {} / {} |",
                change_cell(mine.as_deref(), base.as_deref(), Metric::Ldi, vs.and_then(|v| v.ldi)),
                change_cell(mine.as_deref(), base.as_deref(), Metric::TrainFailures, vs.and_then(|v| v.fr1))
            );
        }
        o.push('\n');
    };
    for m in methods.iter().filter(|m| m.as_str() != "fsl" && m.as_str() != "init" && m.as_str() != "lse") {
        row(&mut o, m, m, "fsl", &|c| c.vs_fsl.iter().find(|(n, _)| n == m).map(|(_, v)| *v));
    }
    // The demonstrations' own part: a method against its control (the same learner
    // without demonstrations), where both ran.
    for (m, ctl, _) in &cells[0].vs_control {
        let label = format!("{m} against {ctl}");
        row(&mut o, &label, m, ctl, &|c| c.vs_control.iter().find(|(x, y, _)| x == m && y == ctl).map(|(_, _, v)| *v));
    }
    let _ = write!(o, "| FSL itself (LDI / FR1) |");
    for c in cells {
        let f = c.means.iter().find(|(n, _)| n == "fsl").map(|(_, v)| v);
        let v = |x: Metric| f.and_then(|v| at(v, x)).map_or("-".into(), |v| format!("{v:.1}"));
        let _ = write!(o, " {} / {} |", v(Metric::Ldi), v(Metric::TrainFailures));
    }
    o.push('\n');
    for q in ["init", "lse"] {
        if !methods.iter().any(|m| m == q) {
            continue;
        }
        let _ = write!(o, "| {q} as a controller (routes / FR2) |");
        for c in cells {
            let f = c.means.iter().find(|(n, _)| n == q).map(|(_, v)| v);
            let v = |x: Metric, d: usize| f.and_then(|v| at(v, x)).map_or("-".into(), |v| format!("{v:.d$}"));
            let _ = write!(o, " {} / {} |", v(Metric::TestReached, 2), v(Metric::TestFailures, 1));
        }
        o.push('\n');
    }
    Some(o)
}

/// The sweep's table: a row per cell with every method's columns for one or two
/// methods, a row per cell and method (with the paired tests against FSL) for more.
pub fn sweep_report_table(params: &[Param], cells: &[SweepCell], runs: u32) -> String {
    let methods = cells.first().map_or(0, |c| c.means.len());
    let table = if methods > 2 { sweep_methods_table(params, cells, runs) } else { sweep_table(params, cells, runs) };
    match sweep_source_matrix(params, cells, runs) {
        Some(matrix) => format!("{matrix}\n{table}"),
        None => table,
    }
}

/// The grid as a table (text, also valid Markdown).
pub fn sweep_table(params: &[Param], cells: &[SweepCell], runs: u32) -> String {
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

/// The cell of `sweep` whose FSL means come nearest the space's target by the
/// calibration's objective, with its objective (None without FSL among the methods).
#[cfg(feature = "calibrate")]
pub fn best_by_objective(sweep: &SweepFile, space: &crate::experiment::Space) -> Option<(usize, f64)> {
    let k = sweep.methods.iter().position(|m| m == "fsl")?;
    sweep
        .cells
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let m = &c.means.get(k)?.1;
            let get = |x: Metric| Metric::ALL.iter().position(|y| *y == x).and_then(|j| m[j]);
            let measured = crate::experiment::Measured {
                ldi: get(Metric::Ldi)?,
                failure_rate_1: get(Metric::TrainFailures)?,
                failure_rate_2: get(Metric::TestFailures)?,
                distance_cm: get(Metric::TestDistance),
                early_failures: get(Metric::EarlyFailures).unwrap_or(0.0),
                reached: get(Metric::TestReached).unwrap_or(0.0),
                // A cell keeps no route count: the routes term is 0 here.
                routes: 0.0,
            };
            Some((i, crate::experiment::objective(&measured, space.goal()).total))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
}

/// The nearest cell's configuration (`best.toml`) and a line naming it, when the sweep
/// was given a space.
#[cfg(feature = "calibrate")]
pub fn best_cell(sweep: &SweepFile) -> Result<Option<(String, String)>, crate::error::InputError> {
    let Some(space) = &sweep.space else { return Ok(None) };
    let Some((i, j)) = best_by_objective(sweep, space) else { return Ok(None) };
    let cell = &sweep.cells[i];
    let mut cfg = sweep.config.clone();
    for (p, v) in sweep.params.iter().zip(&cell.values) {
        if p.key != "demos" {
            cfg = crate::experiment::set_param(&cfg, &p.key, v).map_err(|e| e.at(std::path::Path::new("--space")))?;
        }
    }
    let named: Vec<String> = sweep.params.iter().zip(&cell.values).map(|(p, v)| format!("{}={v}", p.name)).collect();
    let line = format!("nearest the space's target: cell {} ({}), J {j:.3}\n", sweep.first_cell + i, named.join(" "));
    let text = format!(
        "# The cell of the sweep nearest the space's target (J {j:.3}): {}\n\n{}",
        named.join(" "),
        crate::config::toml_text(&cfg).map_err(|e| e.at(std::path::Path::new("best.toml")))?
    );
    Ok(Some((line, text)))
}
