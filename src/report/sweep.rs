//! `sfsl sweep`'s report: one table of the methods' means per cell (and of SFSL
//! against FSL), and a heat map per metric.

use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

use super::figures::{DrawError, FigureError, err as draw_err};
use super::output::{self, json_bytes};
use super::results::Report;
use super::stats::{mean, welch};
use super::table::{Metric, fmt_p};
use crate::agent::Method;
use crate::experiment::setup::Labels;
use crate::experiment::sweep::Param;
use crate::experiment::{BatchResult, Experiment};
use crate::files::check_dir_target;

/// One cell of the grid.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Cell {
    /// The cell's values, one per parameter.
    pub values: Vec<String>,
    /// Per method and metric: the mean over runs.
    pub means: Vec<(String, Vec<Option<f64>>)>,
    /// Welch p of SFSL against FSL for LDI and Failure Rate 1.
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

/// A heat map of one metric: one panel per method, cells over the first two parameters.
pub fn heat_map(params: &[Param], cells: &[Cell], metric: Metric) -> Result<String, FigureError> {
    heat_map_svg(params, cells, metric)
        .map_err(|source| FigureError { name: format!("heat-{}.svg", metric.key()), source })
}

fn heat_map_svg(params: &[Param], cells: &[Cell], metric: Metric) -> Result<String, DrawError> {
    let k = Metric::ALL.iter().position(|m| *m == metric).unwrap_or(0);
    let methods: Vec<String> =
        cells.first().map(|c| c.means.iter().map(|(m, _)| m.clone()).collect()).unwrap_or_default();
    let xs = params.first().map_or(vec![String::new()], |p| p.values.clone());
    let ys = params.get(1).map_or(vec![String::new()], |p| p.values.clone());
    let (lo, hi) = cells
        .iter()
        .flat_map(|c| c.means.iter().filter_map(|(_, m)| m[k]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut s = String::new();
    {
        let pw = 120 + 90 * xs.len() as u32;
        let ph = 110 + 50 * ys.len() as u32;
        let root = SVGBackend::with_string(&mut s, (pw * methods.len().max(1) as u32, ph)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let panels = root.split_evenly((1, methods.len().max(1)));
        for (mi, (m, area)) in methods.iter().zip(panels.iter()).enumerate() {
            let title = format!("{}: mean {} (darker is higher)", m, metric.title());
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..xs.len() as f64, 0.0..ys.len() as f64)
                .map_err(draw_err)?;
            let xname = params.first().map_or(String::new(), |p| p.name.clone());
            let yname = params.get(1).map_or(String::new(), |p| p.name.clone());
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(xs.len() * 2 + 1)
                .y_labels(ys.len() * 2 + 1)
                .x_label_formatter(&|x| label_at(&xs, *x))
                .y_label_formatter(&|y| label_at(&ys, *y))
                .x_desc(xname)
                .y_desc(yname)
                .draw()
                .map_err(draw_err)?;
            for (ci, c) in cells.iter().enumerate() {
                let (xi, yi) = (ci / ys.len(), ci % ys.len());
                let Some(v) = c.means.get(mi).and_then(|(_, m)| m[k]) else { continue };
                let t = (v - lo) / span;
                let shade = (235.0 - 200.0 * t) as u8;
                let color = RGBColor(shade, shade, 255);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(xi as f64, yi as f64), (xi as f64 + 1.0, yi as f64 + 1.0)],
                        color.filled(),
                    )))
                    .map_err(draw_err)?;
                let text_color = if t > 0.6 { WHITE } else { BLACK };
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{v:.1}"),
                        (xi as f64 + 0.35, yi as f64 + 0.6),
                        ("sans-serif", 13).into_font().color(&text_color),
                    )))
                    .map_err(draw_err)?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(s)
}

fn label_at(values: &[String], x: f64) -> String {
    let k = x - 0.5;
    let r = k.round();
    if (k - r).abs() < 0.01 && r >= 0.0 { values.get(r as usize).cloned().unwrap_or_default() } else { String::new() }
}

/// Writes `sweep.md` (the table and, for one or two parameters, a heat map per metric),
/// `sweep.json` and the heat maps into `dir`, then its manifest.
pub fn write_dir(dir: &Path, params: &[Param], cells: &[Cell], table: &str) -> Result<(), super::ReportError> {
    check_dir_target(dir)?;
    let mut files = Vec::new();
    let mut md = format!("# sfsl sweep\n\n{table}\n");
    if params.len() <= 2 {
        for m in Metric::ALL {
            let name = format!("heat-{}.svg", m.key());
            md.push_str(&format!("![{}]({name})\n\n", m.title()));
            files.push((name, heat_map(params, cells, m)?.into_bytes()));
        }
    }
    files.push(("sweep.md".to_string(), md.into_bytes()));
    files.push(("sweep.json".to_string(), json_bytes(&dir.join("sweep.json"), &cells)?));
    Ok(output::write_dir(dir, &files)?)
}
