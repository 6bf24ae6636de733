//! The report's figures, as SVG (plotters): learning curves, rule 23's worths (Fig. 10),
//! the greedy test paths (Fig. 9) and the distributions of LDI and Failure Rate 1.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::results::Report;
use super::sweep::SweepCell;
use super::table::Metric;
use crate::agent::Method;
use crate::experiment::sweep::Param;
use crate::learn::fsl::CANDIDATES;
use crate::sim::{Arena, Solid};
use crate::stats;

/// Episodes per point of the learning curves.
pub const BLOCK: usize = 10;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// One point of a learning curve: (first episode of the block, mean, sd, runs still
/// learning in it).
pub type CurvePoint = (f64, f64, f64, usize);

/// Why plotters could not draw a figure (its drawing error, as it prints it).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(String);

/// A figure of a report that could not be drawn: its file name and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("figure {name}: {source}")]
pub struct FigureError {
    /// The figure's file name.
    pub name: String,
    /// What plotters said.
    pub source: DrawError,
}

fn err<E: std::fmt::Debug>(e: E) -> DrawError {
    DrawError(format!("drawing a figure: {e:?}"))
}

/// A colour per method, stable across figures: the registry's order picks it from a
/// ten-colour palette, so a new method gets one without a line here.
pub fn method_color(m: Method) -> RGBColor {
    const PALETTE: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(127, 127, 127),
        RGBColor(44, 160, 44),
        RGBColor(23, 190, 207),
        RGBColor(255, 127, 14),
        RGBColor(188, 189, 34),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
    ];
    PALETTE[m.index() % PALETTE.len()]
}

/// Colours of the 13 candidate actions, from -45 (red) through 0 (grey) to 45 (blue).
pub fn candidate_color(j: usize) -> RGBColor {
    const C: [RGBColor; 13] = [
        RGBColor(165, 0, 38),
        RGBColor(215, 48, 39),
        RGBColor(244, 109, 67),
        RGBColor(253, 174, 97),
        RGBColor(230, 171, 2),
        RGBColor(166, 217, 106),
        RGBColor(100, 100, 100),
        RGBColor(102, 189, 99),
        RGBColor(26, 152, 80),
        RGBColor(116, 173, 209),
        RGBColor(69, 117, 180),
        RGBColor(49, 54, 149),
        RGBColor(120, 40, 160),
    ];
    C[j]
}

/// Failures per episode over every run, in blocks of [`BLOCK`] episodes: a run that has
/// finished learning counts as failing no more (0), so every curve runs to the episode
/// the last run ended at and its area is the mean Failure Rate 1. Each point is (the
/// block's first episode, mean, sd, runs still learning in it).
pub fn curve(report: &Report, m: Method) -> Vec<CurvePoint> {
    let Some(mr) = report.method(m) else { return Vec::new() };
    let series: Vec<&Vec<u32>> = mr.runs.iter().filter_map(|r| r.episodes.as_ref()).map(|e| &e.failures).collect();
    let longest = series.iter().map(|s| s.len()).max().unwrap_or(0);
    let mut out = Vec::new();
    for b in (0..longest).step_by(BLOCK) {
        let vals: Vec<f64> = series
            .iter()
            .map(|s| {
                let block = s.get(b..(b + BLOCK).min(s.len())).unwrap_or(&[]);
                block.iter().map(|&v| f64::from(v)).sum::<f64>() / BLOCK as f64
            })
            .collect();
        let sd = if vals.len() >= 2 { stats::variance(&vals).sqrt() } else { 0.0 };
        let learning = series.iter().filter(|s| s.len() > b).count();
        out.push((b as f64 + 1.0, stats::mean(&vals), sd, learning));
    }
    out
}

/// A tick label of a count: an integer, and never "-0".
fn count_label(v: &f64) -> String {
    let r = v.round();
    format!("{}", if r == 0.0 { 0.0 } else { r })
}

/// A tick label of a worth: three significant digits, and never "-0".
fn worth_label(v: &f64) -> String {
    let r = (v * 1e3).round() / 1e3;
    format!("{}", if r == 0.0 { 0.0 } else { r })
}

fn learning_panel(area: &Area, report: &Report, survival: bool) -> Result<(), DrawError> {
    let methods: Vec<Method> = report.iter().map(|(m, _)| m).filter(|m| m.learns()).collect();
    let curves: Vec<(Method, Vec<CurvePoint>)> = methods.iter().map(|&m| (m, curve(report, m))).collect();
    let xmax = curves.iter().flat_map(|(_, c)| c.iter().map(|p| p.0 + BLOCK as f64)).fold(10.0, f64::max);
    let runs = f64::from(report.runs.max(1));
    let ymax = if survival {
        100.0
    } else {
        curves.iter().flat_map(|(_, c)| c.iter().map(|p| p.1 + p.2)).fold(1.0, f64::max) * 1.05
    };
    let (title, ylabel) = if survival {
        ("Runs still learning (%): LDI is where each run leaves", "runs still learning (%)")
    } else {
        ("Failures per episode, all runs (mean ± sd; finished runs count 0)", "failures per episode")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..xmax, 0.0..ymax)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(format!("learning episode (each point: the mean of {BLOCK} episodes)"))
        .y_desc(ylabel)
        .x_label_formatter(&count_label)
        .y_label_formatter(&|v| if survival { count_label(v) } else { format!("{v:.1}") })
        .light_line_style(WHITE)
        .draw()
        .map_err(err)?;
    for (m, c) in &curves {
        if c.is_empty() {
            continue;
        }
        let color = method_color(*m);
        if survival {
            let pts: Vec<(f64, f64)> = c.iter().map(|p| (p.0, 100.0 * p.3 as f64 / runs)).collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(err)?
                .label(m.label())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            continue;
        }
        let mut band: Vec<(f64, f64)> = c.iter().map(|p| (p.0, p.1 + p.2)).collect();
        band.extend(c.iter().rev().map(|p| (p.0, (p.1 - p.2).max(0.0))));
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.15).filled()))).map_err(err)?;
        chart
            .draw_series(LineSeries::new(c.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
            .map_err(err)?
            .label(m.label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.9)).border_style(BLACK).draw().map_err(err)?;
    Ok(())
}

/// Two panels side by side in one SVG of `height` pixels.
fn side_by_side(height: u32, panel: impl Fn(&Area, bool) -> Result<(), DrawError>) -> Result<String, DrawError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (1100, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (a, b) = root.split_horizontally(550);
        panel(&a, false)?;
        panel(&b, true)?;
        root.present().map_err(err)?;
    }
    Ok(s)
}

/// Learning curves: failures per episode over every run, and the share of runs still
/// learning, each learning method.
pub fn learning_curves(report: &Report) -> Result<String, DrawError> {
    side_by_side(440, |area, survival| learning_panel(area, report, survival))
}

/// Fig. 10: rule 23's 13 candidate worths over learning steps, run 0 of `m`.
pub fn rule23(report: &Report, m: Method) -> Result<Option<String>, DrawError> {
    let Some(t) = report.method(m).and_then(|r| r.rule23.as_ref()) else { return Ok(None) };
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (900, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let xmax = t.steps.last().copied().unwrap_or(1).max(1) as f64;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for w in &t.worths {
            for &v in w {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        // An empty trace or one beyond any drawable range gets a small band at 0 (a
        // chart over an infinite range never finishes its ticks).
        if !(lo.is_finite() && hi.is_finite() && (hi - lo).is_finite()) {
            (lo, hi) = (0.0, 0.0);
        }
        if hi - lo < 1e-9 {
            lo -= 0.1;
            hi += 0.1;
        }
        let pad = 0.05 * (hi - lo);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Rule 23 (θ Pos, front Near, right Near, left Far): worths of its 13 candidates, {} run 1",
                    m.label()
                ),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..xmax * 1.18, (lo - pad)..(hi + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("learning step (avoidance steps)")
            .y_desc("worth w(23, j)")
            .x_label_formatter(&count_label)
            .y_label_formatter(&worth_label)
            .draw()
            .map_err(err)?;
        for j in 0..CANDIDATES.len() {
            let color = candidate_color(j);
            // -45 degrees (bold) is the hard left turn that rule 23 must learn (Fig. 10).
            let hard_left = CANDIDATES[j] == -45.0;
            chart
                .draw_series(LineSeries::new(
                    t.steps.iter().zip(&t.worths).map(|(&x, w)| (x as f64, w[j])),
                    color.stroke_width(if hard_left { 3 } else { 1 }),
                ))
                .map_err(err)?
                .label(if hard_left {
                    "-45° (bold): the turn to learn".to_string()
                } else {
                    format!("{:+}°", CANDIDATES[j])
                })
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(Some(s))
}

fn draw_arena<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    arena: &Arena,
) -> Result<(), DrawError> {
    let fill = RGBColor(90, 90, 90).filled();
    for s in &arena.solids {
        let pts: Vec<(f64, f64)> = match s {
            Solid::Rect { .. } => s.corners().map(|c| c.iter().map(|p| (p[0], p[1])).collect()).unwrap_or_default(),
            Solid::Disk { center, radius } => (0..40)
                .map(|k| {
                    let a = k as f64 / 40.0 * std::f64::consts::TAU;
                    (center[0] + radius * a.cos(), center[1] + radius * a.sin())
                })
                .collect(),
        };
        chart.draw_series(std::iter::once(Polygon::new(pts, fill))).map_err(err)?;
    }
    let border = vec![(0.0, 0.0), (arena.width, 0.0), (arena.width, arena.height), (0.0, arena.height), (0.0, 0.0)];
    chart.draw_series(std::iter::once(PathElement::new(border, BLACK.stroke_width(3)))).map_err(err)?;
    Ok(())
}

/// Fig. 9: the greedy test paths of run 1 in one test arena, one panel per method.
pub fn test_paths(report: &Report, arena: &Arena) -> Result<String, DrawError> {
    let methods: Vec<(Method, &super::results::MethodRecord)> =
        report.iter().filter(|(_, r)| r.test_paths.is_some()).collect();
    let n = methods.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    let (pw, ph) = (440u32, 330u32);
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (pw * cols as u32, ph * rows as u32 + 40)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (head, body) = root.split_vertically(40);
        head.draw_text(
            &format!(
                "Greedy test paths in {} (run 1 of each method): S start, G goal; route 1 green, route 2 blue",
                arena.name
            ),
            &("sans-serif", 16).into_text_style(&head),
            (10, 12),
        )
        .map_err(err)?;
        let panels = body.split_evenly((rows, cols));
        for ((m, mr), area) in methods.iter().zip(panels.iter()) {
            let paths: Vec<&super::results::PathRecord> = mr
                .test_paths
                .as_ref()
                .map(|p| p.iter().filter(|p| p.arena == arena.name).collect())
                .unwrap_or_default();
            let fails: u32 = paths.iter().map(|p| p.failures).sum();
            let reached = paths.iter().filter(|p| p.reached).count();
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("{}: {} of {} reached, {} failures", m.label(), reached, paths.len(), fails),
                    ("sans-serif", 14),
                )
                .margin(8)
                .x_label_area_size(22)
                .y_label_area_size(30)
                .build_cartesian_2d(0.0..arena.width, 0.0..arena.height)
                .map_err(err)?;
            chart.configure_mesh().disable_mesh().x_labels(7).y_labels(5).draw().map_err(err)?;
            draw_arena(&mut chart, arena)?;
            for (k, p) in paths.iter().enumerate() {
                let color = if k % 2 == 0 { RGBColor(0, 150, 0) } else { RGBColor(0, 90, 200) };
                chart
                    .draw_series(LineSeries::new(p.path.iter().map(|q| (q[0], q[1])), color.stroke_width(2)))
                    .map_err(err)?;
            }
            for r in &arena.routes {
                chart
                    .draw_series([
                        Text::new("S", (r.start[0], r.start[1]), ("sans-serif", 14).into_font().color(&BLACK)),
                        Text::new("G", (r.goal[0], r.goal[1]), ("sans-serif", 14).into_font().color(&RED)),
                    ])
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(s)
}

fn strip_panel(area: &Area, report: &Report, metric: Metric) -> Result<(), DrawError> {
    let methods: Vec<(Method, Vec<f64>)> =
        report.iter().map(|(m, r)| (m, metric.values(r))).filter(|(_, v)| !v.is_empty()).collect();
    let ymax = methods.iter().flat_map(|(_, v)| v.iter().copied()).fold(1.0, f64::max) * 1.08;
    let n = methods.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{} of each run (dots), mean ± 95% interval (black)", metric.run_title()), ("sans-serif", 15))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..ymax)
        .map_err(err)?;
    let labels: Vec<String> = methods.iter().map(|(m, _)| m.label().to_string()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 0.01 && k >= 0.0 {
                labels.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_desc(metric.run_title())
        .draw()
        .map_err(err)?;
    for (k, (m, v)) in methods.iter().enumerate() {
        let color = method_color(*m);
        // A deterministic jitter: the golden-ratio sequence.
        chart
            .draw_series(v.iter().enumerate().map(|(i, &y)| {
                let dx = ((i as f64 * 0.618_034) % 1.0 - 0.5) * 0.5;
                Circle::new((k as f64 + dx, y), 3, color.mix(0.6).filled())
            }))
            .map_err(err)?;
        let s = stats::summarize(v);
        let x = k as f64;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x - 0.3, s.mean), (x + 0.3, s.mean)],
                BLACK.stroke_width(3),
            )))
            .map_err(err)?;
        if s.ci95.is_finite() {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, (s.mean - s.ci95).max(0.0)), (x, s.mean + s.ci95)],
                    BLACK.stroke_width(2),
                )))
                .map_err(err)?;
        }
    }
    Ok(())
}

/// The distributions of LDI and Failure Rate 1 per learning method.
pub fn distributions(report: &Report) -> Result<String, DrawError> {
    side_by_side(420, |area, second| {
        strip_panel(area, report, if second { Metric::TrainFailures } else { Metric::Ldi })
    })
}

/// A name made safe as part of a file name: lowercase ASCII letters, digits and single
/// hyphens (`/../../x` gives `x`, `Test 2` gives `test-2`), "arena" when nothing is left.
pub fn slug(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars().flat_map(char::to_lowercase) {
        if c.is_ascii_lowercase() || c.is_ascii_digit() {
            out.push(c);
        } else if !out.is_empty() && !out.ends_with('-') {
            out.push('-');
        }
    }
    while out.ends_with('-') {
        out.pop();
    }
    out.truncate(64);
    if out.is_empty() { "arena".to_string() } else { out }
}

/// The slugs of `names`, made unique by an index suffix (`-2`, `-3`...) in order.
pub fn unique_slugs<'a>(names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        let base = slug(n);
        let mut s = base.clone();
        let mut k = 2;
        while out.contains(&s) {
            s = format!("{base}-{k}");
            k += 1;
        }
        out.push(s);
    }
    out
}

/// One figure of a report.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The file name in the report directory.
    pub file: String,
    /// The caption `report.md` gives it.
    pub caption: String,
    /// The SVG.
    pub svg: String,
}

fn figure(file: String, caption: String, svg: Result<String, DrawError>) -> Result<Figure, FigureError> {
    match svg {
        Ok(svg) => Ok(Figure { file, caption, svg }),
        Err(source) => Err(FigureError { name: file, source }),
    }
}

/// Every figure of a report.
pub fn all(report: &Report, tests: &[&Arena]) -> Result<Vec<Figure>, FigureError> {
    let mut out = Vec::new();
    if report.iter().any(|(m, _)| m.learns()) {
        out.push(figure(
            "learning-curves.svg".to_string(),
            "Learning curves: failures per episode over every run (a run that finished counts 0), mean ± sd in blocks of 10 episodes, and the share of runs still learning, per method"
                .to_string(),
            learning_curves(report),
        )?);
        out.push(figure(
            "distributions.svg".to_string(),
            "LDI and Failure Rate 1 of every run, per method".to_string(),
            distributions(report),
        )?);
    }
    for (m, _) in report.iter() {
        let file = format!("rule23-{}.svg", m.name());
        let caption = format!("Fig. 10: rule 23's worths during learning, {} run 1", m.label());
        match rule23(report, m) {
            Ok(None) => {}
            Ok(Some(svg)) => out.push(Figure { file, caption, svg }),
            Err(source) => return Err(FigureError { name: file, source }),
        }
    }
    let slugs = unique_slugs(tests.iter().map(|a| a.name.as_str()));
    for (a, slug) in tests.iter().zip(slugs) {
        out.push(figure(
            format!("paths-{slug}.svg"),
            format!("Fig. 9: greedy test paths in {}, run 1 of each method", a.name),
            test_paths(report, a),
        )?);
    }
    Ok(out)
}

/// A heat map of one metric: one panel per method, cells over the first two parameters.
pub fn heat_map(params: &[Param], cells: &[SweepCell], metric: Metric) -> Result<String, FigureError> {
    heat_map_svg(params, cells, metric)
        .map_err(|source| FigureError { name: format!("heat-{}.svg", metric.key()), source })
}

fn heat_map_svg(params: &[Param], cells: &[SweepCell], metric: Metric) -> Result<String, DrawError> {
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
        root.fill(&WHITE).map_err(err)?;
        let panels = root.split_evenly((1, methods.len().max(1)));
        for (mi, (m, area)) in methods.iter().zip(panels.iter()).enumerate() {
            let title = format!("{}: mean {} (darker is higher)", m, metric.title());
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..xs.len() as f64, 0.0..ys.len() as f64)
                .map_err(err)?;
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
                .map_err(err)?;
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
                    .map_err(err)?;
                let text_color = if t > 0.6 { WHITE } else { BLACK };
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{v:.1}"),
                        (xi as f64 + 0.35, yi as f64 + 0.6),
                        ("sans-serif", 13).into_font().color(&text_color),
                    )))
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(s)
}

fn label_at(values: &[String], x: f64) -> String {
    let k = x - 0.5;
    let r = k.round();
    if (k - r).abs() < 0.01 && r >= 0.0 { values.get(r as usize).cloned().unwrap_or_default() } else { String::new() }
}

/// `convergence.svg` of a calibration: the objective of every search evaluation (dots)
/// and the best so far (line) against the evaluation's number, with the start point's
/// spread over the noise phase's seed blocks (mean ± sd, dashed) and the finalists on
/// fresh seeds (squares, at the end).
#[cfg(feature = "calibrate")]
pub fn convergence(evals: &[crate::experiment::Evaluation]) -> Result<String, FigureError> {
    use crate::experiment::{FAILED, Phase};
    let name = || "convergence.svg".to_string();
    let draw = || -> Result<String, DrawError> {
        // Each search evaluation at its number in the search (failed ones, which have
        // no objective, leave gaps).
        let searched: Vec<&crate::experiment::Evaluation> = evals.iter().filter(|e| e.phase == Phase::Search).collect();
        let search: Vec<(f64, f64)> = searched
            .iter()
            .enumerate()
            .filter(|(_, e)| e.terms.total < FAILED)
            .map(|(k, e)| (k as f64 + 1.0, e.terms.total))
            .collect();
        // Only finite objectives below the failure mark are drawn: an infinite one on the
        // axis once made plotters' key points never end.
        let of = |p: Phase| -> Vec<f64> {
            evals.iter().filter(|e| e.phase == p && e.terms.total < FAILED).map(|e| e.terms.total).collect()
        };
        let (noise, finals) = (of(Phase::Noise), of(Phase::Reevaluate));
        let n = searched.len().max(1) as f64;
        // Room at the right for the finalists' marks.
        let pad = (n * 0.05).max(2.0);
        let ymax = search.iter().map(|p| p.1).chain(noise.iter().copied()).fold(0.1, f64::max) * 1.05;
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (900, 440)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let mut chart = ChartBuilder::on(&root)
                .caption("Calibration: objective of each evaluation and the best so far", ("sans-serif", 15))
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..n + pad, 0.0..ymax)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc("search evaluation")
                .y_desc("objective J")
                .x_label_formatter(&count_label)
                .light_line_style(WHITE)
                .draw()
                .map_err(err)?;
            let blue = RGBColor(31, 119, 180);
            chart
                .draw_series(search.iter().map(|&(x, y)| Circle::new((x, y), 2, blue.mix(0.5).filled())))
                .map_err(err)?;
            let mut best = f64::INFINITY;
            let line: Vec<(f64, f64)> = search
                .iter()
                .map(|&(x, y)| {
                    best = best.min(y);
                    (x, best)
                })
                .collect();
            chart
                .draw_series(LineSeries::new(line, blue.stroke_width(2)))
                .map_err(err)?
                .label("best so far")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
            if !noise.is_empty() {
                let m = noise.iter().sum::<f64>() / noise.len() as f64;
                let sd = if noise.len() > 1 {
                    (noise.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (noise.len() as f64 - 1.0)).sqrt()
                } else {
                    0.0
                };
                let grey = RGBColor(120, 120, 120);
                for (y, label) in [(m, true), (m - sd, false), (m + sd, false)] {
                    let s = chart
                        .draw_series(DashedLineSeries::new(vec![(0.0, y), (n + pad, y)], 6, 4, grey.stroke_width(1)))
                        .map_err(err)?;
                    if label {
                        s.label("the start point (mean ± sd over seed blocks)")
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(1)));
                    }
                }
            }
            let red = RGBColor(214, 39, 40);
            chart
                .draw_series(finals.iter().map(|&y| {
                    Rectangle::new([(n + pad * 0.3, y - ymax * 0.006), (n + pad * 0.7, y + ymax * 0.006)], red.filled())
                }))
                .map_err(err)?
                .label("finalists on fresh seeds")
                .legend(move |(x, y)| Rectangle::new([(x, y - 3), (x + 8, y + 3)], red.filled()));
            chart.configure_series_labels().background_style(WHITE.mix(0.9)).border_style(BLACK).draw().map_err(err)?;
            root.present().map_err(err)?;
        }
        Ok(s)
    };
    draw().map_err(|source| FigureError { name: name(), source })
}

/// `tornado.svg` of a sensitivity analysis: for each key (sorted by how far it moves
/// FSL's LDI) its value of each figure a step below (blue) and above (red) the base,
/// with their 95% intervals, and the base (the vertical line), in four panels: FSL's
/// LDI and Failure Rate 1, and SFSL's ratios to them.
#[cfg(feature = "calibrate")]
pub fn tornado(s: &crate::experiment::Sensitivity) -> Result<String, FigureError> {
    use crate::experiment::{Estimate, PointResult};
    let draw = || -> Result<String, DrawError> {
        type Figure = fn(&PointResult) -> Estimate;
        let figures: [(&str, Figure); 4] = [
            ("FSL's LDI", |p| p.fsl_ldi),
            ("FSL's Failure Rate 1", |p| p.fsl_fr1),
            ("SFSL's LDI / FSL's", |p| p.ldi_ratio),
            ("SFSL's Failure Rate 1 / FSL's", |p| p.fr1_ratio),
        ];
        let span = |k: &crate::experiment::KeyEffect| {
            let v = |x: &Option<(f64, PointResult)>| x.as_ref().map_or(s.base.fsl_ldi.value, |(_, p)| p.fsl_ldi.value);
            (v(&k.high) - v(&k.low)).abs()
        };
        let mut keys: Vec<&crate::experiment::KeyEffect> = s.keys.iter().collect();
        keys.sort_by(|a, b| span(b).total_cmp(&span(a)).then(a.key.cmp(&b.key)));
        let n = keys.len();
        let mut out = String::new();
        {
            let h = 80 + 26 * n as u32;
            let root = SVGBackend::with_string(&mut out, (1200, 2 * h)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let panels = root.split_evenly((2, 2));
            for (area, (title, f)) in panels.iter().zip(figures) {
                let mut lo = f(&s.base).value;
                let mut hi = lo;
                for k in &keys {
                    for (_, p) in k.low.iter().chain(k.high.iter()) {
                        let e = f(p);
                        for v in [e.lo, e.hi, e.value] {
                            if v.is_finite() {
                                lo = lo.min(v);
                                hi = hi.max(v);
                            }
                        }
                    }
                }
                let pad = ((hi - lo) * 0.08).max(1e-6);
                // The widest at the top.
                let labels: Vec<String> = keys.iter().rev().map(|k| k.key.clone()).collect();
                let mut chart = ChartBuilder::on(area)
                    .caption(title, ("sans-serif", 15))
                    .margin(10)
                    .x_label_area_size(30)
                    .y_label_area_size(190)
                    .build_cartesian_2d(lo - pad..hi + pad, -0.5..n as f64 - 0.5)
                    .map_err(err)?;
                chart
                    .configure_mesh()
                    .disable_y_mesh()
                    .y_labels(n)
                    .y_label_formatter(&|y| {
                        let r = y.round();
                        if (y - r).abs() < 0.01 && r >= 0.0 {
                            labels.get(r as usize).cloned().unwrap_or_default()
                        } else {
                            String::new()
                        }
                    })
                    .light_line_style(WHITE)
                    .draw()
                    .map_err(err)?;
                let base = f(&s.base).value;
                chart
                    .draw_series(LineSeries::new(vec![(base, -0.5), (base, n as f64 - 0.5)], BLACK.stroke_width(1)))
                    .map_err(err)?;
                let (blue, red) = (RGBColor(31, 119, 180), RGBColor(214, 39, 40));
                for (row, k) in keys.iter().enumerate() {
                    let y = (n - 1 - row) as f64;
                    for (side, color, dy) in [(&k.low, blue, -0.15), (&k.high, red, 0.15)] {
                        let Some((_, p)) = side else { continue };
                        let e = f(p);
                        if e.lo.is_finite() && e.hi.is_finite() {
                            chart
                                .draw_series(LineSeries::new(
                                    vec![(e.lo, y + dy), (e.hi, y + dy)],
                                    color.stroke_width(1),
                                ))
                                .map_err(err)?;
                        }
                        chart
                            .draw_series(std::iter::once(Circle::new((e.value, y + dy), 4, color.filled())))
                            .map_err(err)?;
                    }
                }
            }
            root.present().map_err(err)?;
        }
        Ok(out)
    };
    draw().map_err(|source| FigureError { name: "tornado.svg".into(), source })
}

/// `profiles.svg` of `sfsl profile`: one panel a key, the objective along the key's range
/// (the x axis in the space's scale, labelled with the key's values), the noise band above
/// the centre's objective (shaded), the centre (black line and dot) and the compared point
/// (red, dashed).
#[cfg(feature = "calibrate")]
pub fn profiles(p: &crate::experiment::Profile, space: &crate::experiment::Space) -> Result<String, FigureError> {
    use crate::experiment::calibrate::space::significant;
    let draw = || -> Result<String, DrawError> {
        let n = p.keys.len().max(1);
        let cols = 4usize.min(n);
        let rows = n.div_ceil(cols);
        // One y range for every panel, so that the profiles' depths compare at a glance.
        let ymax = p
            .keys
            .iter()
            .flat_map(|k| k.points.iter().map(|q| q.objective))
            .filter(|v| v.is_finite())
            .fold(0.1, f64::max)
            .min(p.noise[0] + 8.0 * p.band.max(0.05))
            * 1.05;
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (300 * cols as u32, 40 + 230 * rows as u32)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let (title, body) = root.split_vertically(40);
            title
                .titled(
                    &format!(
                        "Objective along each key, the others at the centre (band: +{:.3}, 2 sd over {} seed blocks)",
                        p.band,
                        p.noise.len()
                    ),
                    ("sans-serif", 16),
                )
                .map_err(err)?;
            let (blue, red, grey) = (RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(200, 200, 200));
            for (area, (k, param)) in body.split_evenly((rows, cols)).iter().zip(p.keys.iter().zip(&space.params)) {
                let mut chart = ChartBuilder::on(area)
                    .caption(format!("{} ({})", k.key, k.verdict.words()), ("sans-serif", 12))
                    .margin(8)
                    .x_label_area_size(24)
                    .y_label_area_size(36)
                    .build_cartesian_2d(0.0..1.0, 0.0..ymax)
                    .map_err(err)?;
                let label = |u: &f64| significant(param.value(*u), 2);
                chart
                    .configure_mesh()
                    .x_labels(3)
                    .y_labels(5)
                    .x_label_formatter(&label)
                    .light_line_style(WHITE)
                    .draw()
                    .map_err(err)?;
                let top = (k.best + p.band).min(ymax);
                chart
                    .draw_series(std::iter::once(Rectangle::new([(0.0, k.best), (1.0, top)], grey.filled())))
                    .map_err(err)?;
                let cu = param.unit(k.centre);
                // The profile through the centre (its J on the same seeds), as the band's
                // ends are read.
                let mut line: Vec<(f64, f64)> = k.points.iter().map(|q| (q.unit, q.objective.min(ymax))).collect();
                line.push((cu, p.noise[0].min(ymax)));
                line.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart.draw_series(LineSeries::new(line.clone(), blue.stroke_width(2))).map_err(err)?;
                chart
                    .draw_series(
                        k.points.iter().map(|q| Circle::new((q.unit, q.objective.min(ymax)), 3, blue.filled())),
                    )
                    .map_err(err)?;
                chart
                    .draw_series(std::iter::once(Circle::new((cu, p.noise[0].min(ymax)), 4, BLACK.filled())))
                    .map_err(err)?;
                chart.draw_series(LineSeries::new(vec![(cu, 0.0), (cu, ymax)], BLACK.stroke_width(1))).map_err(err)?;
                if let Some((v, _)) = k.compare {
                    let u = param.unit(v);
                    chart
                        .draw_series(DashedLineSeries::new(vec![(u, 0.0), (u, ymax)], 5, 4, red.stroke_width(2)))
                        .map_err(err)?;
                }
            }
            root.present().map_err(err)?;
        }
        Ok(s)
    };
    draw().map_err(|source| FigureError { name: "profiles.svg".into(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_safe_unique_file_names() {
        assert_eq!(slug("test-1"), "test-1");
        assert_eq!(slug("/../../victim"), "victim");
        assert_eq!(slug("Test 2 (long walls)"), "test-2-long-walls");
        assert_eq!(slug("..."), "arena");
        assert_eq!(slug("é/ß"), "arena");
        assert_eq!(unique_slugs(["a", "A", "a ", "b"].into_iter()), vec!["a", "a-2", "a-3", "b"]);
        for s in unique_slugs(["x/y", "../z", "\\w", "."].into_iter()) {
            assert!(s.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'), "{s}");
        }
    }
}
