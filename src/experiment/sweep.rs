//! `sfsl sweep`: the batch over a grid of parameters, one table of the methods' means
//! (and of SFSL against FSL), and a heat map per metric.
//!
//! A parameter is any key of the configuration (`fsl.temperature`, `init.pessimistic_b`,
//! ...) or one of the short names below; `demos=N` takes the first N demonstration
//! pairs (avoid rows) of the file: how much supervision the learners need.

use plotters::prelude::*;
use std::fmt::Write as _;

use super::batch::{Experiment, run_batch};
use super::methods::Method;
use super::report::{Metric, fmt_p};
use super::results::{Labels, Report};
use super::stats::{mean, welch};
use crate::config::Config;
use crate::demo::DemoRow;

/// Short names of the usual parameters.
pub const ALIASES: [(&str, &str); 9] = [
    ("temperature", "fsl.temperature"),
    ("alpha0", "fsl.alpha0"),
    ("gamma", "fsl.gamma"),
    ("tau", "fsl.tau"),
    ("b", "init.pessimistic_b"),
    ("k", "init.pessimistic_k"),
    ("near_full", "fuzzy.near_full"),
    ("seek_max_turn", "control.seek_max_turn_deg"),
    ("scaled_k", "init.scaled_k"),
];

/// One swept parameter and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The name as given.
    pub name: String,
    /// The configuration key, or "demos".
    pub key: String,
    pub values: Vec<String>,
}

/// Parses `name=v1,v2,...`.
pub fn parse_param(s: &str) -> Result<Param, String> {
    let (name, vals) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected NAME=V1,V2,..."))?;
    let name = name.trim();
    let values: Vec<String> = vals.split(',').map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
    if values.is_empty() {
        return Err(format!("`{s}`: no values"));
    }
    let key = if name == "demos" {
        for v in &values {
            let n: usize = v.parse().map_err(|_| format!("demos={v}: not a whole number of pairs"))?;
            if n == 0 {
                return Err("demos=0: at least one pair is needed".into());
            }
        }
        "demos".to_string()
    } else {
        let key = ALIASES.iter().find(|(a, _)| *a == name).map_or(name.to_string(), |(_, k)| k.to_string());
        for v in &values {
            set(&Config::default(), &key, v)?;
        }
        key
    };
    Ok(Param { name: name.to_string(), key, values })
}

/// The configuration with `key` set to `value` (checked like a `--config` file).
pub fn set(cfg: &Config, key: &str, value: &str) -> Result<Config, String> {
    let mut root = toml::Value::try_from(cfg).map_err(|e| e.to_string())?;
    let (section, field) = key.split_once('.').ok_or_else(|| unknown(key))?;
    let table = root.get_mut(section).and_then(|t| t.as_table_mut()).ok_or_else(|| unknown(key))?;
    let old = table.get(field).ok_or_else(|| unknown(key))?;
    let v = match old {
        toml::Value::Integer(_) => {
            toml::Value::Integer(value.parse().map_err(|_| format!("{key}={value}: not an integer"))?)
        }
        toml::Value::Float(_) => toml::Value::Float(value.parse().map_err(|_| format!("{key}={value}: not a number"))?),
        toml::Value::Boolean(_) => {
            toml::Value::Boolean(value.parse().map_err(|_| format!("{key}={value}: not true or false"))?)
        }
        _ => toml::Value::String(value.to_string()),
    };
    table.insert(field.to_string(), v);
    let cfg: Config = root.try_into().map_err(|e: toml::de::Error| format!("{key}={value}: {}", e.message()))?;
    cfg.validate().map_err(|e| format!("{key}={value}: {e}"))?;
    Ok(cfg)
}

fn unknown(key: &str) -> String {
    format!(
        "unknown parameter `{key}`; use a configuration key like fsl.temperature, `demos`, or one of {}",
        ALIASES.iter().map(|(a, _)| *a).collect::<Vec<_>>().join(", ")
    )
}

/// One cell of the grid.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Cell {
    pub values: Vec<String>,
    /// Per method and metric: the mean over runs.
    pub means: Vec<(String, Vec<Option<f64>>)>,
    /// Welch p of SFSL against FSL for LDI and Failure Rate 1.
    pub p_ldi: Option<f64>,
    pub p_fr1: Option<f64>,
}

/// The first `n` pairs (avoid rows) of a demonstration, with the rows between them.
pub fn first_pairs(rows: &[DemoRow], n: usize) -> Vec<DemoRow> {
    let mut k = 0;
    let mut out = Vec::new();
    for r in rows {
        if k >= n {
            break;
        }
        if r.mode == crate::control::Behaviour::Avoid {
            k += 1;
        }
        out.push(*r);
    }
    out
}

/// What a sweep runs.
pub struct Spec<'a> {
    pub base: &'a Config,
    pub params: &'a [Param],
    pub rows: &'a [DemoRow],
    pub methods: &'a [Method],
    pub seed: u64,
    pub runs: u32,
    pub labels: &'a Labels,
}

/// Runs the grid. `make` builds the experiment of a configuration and demonstrations.
pub fn run(
    spec: &Spec,
    make: &dyn Fn(Config, &[DemoRow]) -> Experiment,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Cell>, String> {
    let mut grid: Vec<Vec<String>> = vec![Vec::new()];
    for p in spec.params {
        grid = grid
            .into_iter()
            .flat_map(|prefix| p.values.iter().map(move |v| [prefix.clone(), vec![v.clone()]].concat()))
            .collect();
    }
    let mut cells = Vec::new();
    for values in grid {
        let mut cfg = spec.base.clone();
        let mut demo_rows = spec.rows.to_vec();
        for (p, v) in spec.params.iter().zip(&values) {
            if p.key == "demos" {
                demo_rows = first_pairs(spec.rows, v.parse().unwrap_or(usize::MAX));
            } else {
                cfg = set(&cfg, &p.key, v)?;
            }
        }
        let exp = make(cfg, &demo_rows);
        let b = run_batch(&exp, spec.methods, spec.seed, 0, spec.runs, false, progress);
        let r = Report::new(&exp, &b, spec.labels);
        let means = r
            .iter()
            .map(|(m, mr)| (m.name().to_string(), Metric::ALL.iter().map(|x| mean_opt(&x.values(mr))).collect()))
            .collect();
        let p = |metric: Metric| {
            let (a, f) = (r.method(Method::Sfsl)?, r.method(Method::Fsl)?);
            welch(&metric.values(a), &metric.values(f)).map(|t| t.p)
        };
        cells.push(Cell { values, means, p_ldi: p(Metric::Ldi), p_fr1: p(Metric::TrainFailures) });
    }
    Ok(cells)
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
pub fn heat_map(params: &[Param], cells: &[Cell], metric: Metric) -> Result<String, String> {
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
        root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
        let panels = root.split_evenly((1, methods.len().max(1)));
        for (mi, (m, area)) in methods.iter().zip(panels.iter()).enumerate() {
            let title = format!("{}: mean {} (darker is higher)", m, metric.title());
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..xs.len() as f64, 0.0..ys.len() as f64)
                .map_err(|e| format!("{e:?}"))?;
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
                .map_err(|e| format!("{e:?}"))?;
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
                    .map_err(|e| format!("{e:?}"))?;
                let text_color = if t > 0.6 { WHITE } else { BLACK };
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{v:.1}"),
                        (xi as f64 + 0.35, yi as f64 + 0.6),
                        ("sans-serif", 13).into_font().color(&text_color),
                    )))
                    .map_err(|e| format!("{e:?}"))?;
            }
        }
        root.present().map_err(|e| format!("{e:?}"))?;
    }
    Ok(s)
}

fn label_at(values: &[String], x: f64) -> String {
    let k = x - 0.5;
    let r = k.round();
    if (k - r).abs() < 0.01 && r >= 0.0 { values.get(r as usize).cloned().unwrap_or_default() } else { String::new() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn params_parse_and_apply() {
        let p = parse_param("temperature=0.001,0.01").unwrap();
        assert_eq!(p.key, "fsl.temperature");
        assert_eq!(p.values, vec!["0.001", "0.01"]);
        let c = set(&Config::default(), "fsl.temperature", "0.01").unwrap();
        assert_eq!(c.fsl.temperature, 0.01);
        let c = set(&Config::default(), "protocol.max_episodes", "20").unwrap();
        assert_eq!(c.protocol.max_episodes, 20);
        assert!(parse_param("lambda=1").unwrap_err().contains("unknown parameter"));
        assert!(parse_param("temperature=-1").unwrap_err().contains("positive"));
        assert!(parse_param("temperature").is_err());
        assert!(parse_param("demos=0").is_err());
        assert_eq!(parse_param("demos=10,20").unwrap().key, "demos");
    }

    #[test]
    fn first_pairs_counts_avoid_rows() {
        use crate::control::Behaviour;
        use crate::sim::Groups;
        let row = |mode| DemoRow {
            t: 0.0,
            x_cm: 0.0,
            y_cm: 0.0,
            heading_deg: 0.0,
            groups: Groups::default(),
            theta_deg: 0.0,
            action_deg: 0.0,
            mode,
        };
        let rows = vec![
            row(Behaviour::Seek),
            row(Behaviour::Avoid),
            row(Behaviour::Seek),
            row(Behaviour::Avoid),
            row(Behaviour::Avoid),
        ];
        let f = first_pairs(&rows, 2);
        assert_eq!(f.len(), 4);
        assert_eq!(f.iter().filter(|r| r.mode == Behaviour::Avoid).count(), 2);
    }
}
