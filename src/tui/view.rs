//! The screens: each a function of `&App`, drawn into a ratatui buffer. Every key that
//! works on a screen is named in its footer; `?` shows them all.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, Paragraph, Sparkline, Widget, Wrap};

use super::app::{App, LearnState, Screen, Source};
use super::arena_view::{ArenaView, GOAL, PathLayer, START, TRAIL};
use crate::control::describe_rule;
use crate::learn::{CANDIDATES, N_CAND, fsl};

/// Smallest terminal the workbench draws in.
pub const MIN_SIZE: (u16, u16) = (60, 20);

/// One colour per candidate action, -45 ... 45.
pub const CANDIDATE_COLORS: [Color; N_CAND] = [
    Color::Red,
    Color::LightRed,
    Color::Yellow,
    Color::LightYellow,
    Color::Green,
    Color::LightGreen,
    Color::White,
    Color::LightCyan,
    Color::Cyan,
    Color::LightBlue,
    Color::Blue,
    Color::LightMagenta,
    Color::Magenta,
];

const KEY: Style = Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD);
const DIM: Style = Style::new().fg(Color::DarkGray);
const LABEL: Style = Style::new().fg(Color::Gray);

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
            let msg = format!(
                "terminal too small: sfsl needs at least {} x {}, this one is {} x {}",
                MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
            );
            Paragraph::new(msg).wrap(Wrap { trim: true }).render(area, buf);
            return;
        }
        let [body, status, footer] =
            Layout::vertical([Constraint::Min(10), Constraint::Length(1), Constraint::Length(1)]).areas(area);
        match self.screen {
            Screen::Teleop => teleop(self, body, buf),
            Screen::Init => init(self, body, buf),
            Screen::Learn => learn(self, body, buf),
            Screen::Test => test(self, body, buf),
        }
        Line::from(Span::styled(self.status.clone(), DIM)).render(status, buf);
        keys_line(&footer_keys(self)).render(footer, buf);
        if self.help {
            help(self, area, buf);
        }
    }
}

fn keys_line(keys: &[(&str, &str)]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, what) in keys {
        spans.push(Span::styled(k.to_string(), KEY));
        spans.push(Span::raw(format!(" {what}  ")));
    }
    Line::from(spans)
}

fn footer_keys(app: &App) -> Vec<(&'static str, &'static str)> {
    match app.screen {
        Screen::Teleop => vec![
            ("↑", "straight"),
            ("← →", "turn"),
            ("↓", "back up"),
            ("[ ]", "turn size"),
            ("space", "pause rec"),
            ("t", "real-time"),
            ("r", "reset"),
            ("l", "learn"),
            ("?", "keys"),
            ("q", "quit"),
        ],
        Screen::Init => vec![
            ("enter", "start learning"),
            ("m", "SFSL/FSL/SFSL-P"),
            ("d", "demo source"),
            ("b", "back to teleop"),
            ("?", "keys"),
            ("q", "quit"),
        ],
        Screen::Learn => vec![
            ("space", "pause"),
            ("n", "step"),
            ("+/-", "speed"),
            ("f", "fastest"),
            ("< >", "rule"),
            ("m", "SFSL/FSL/SFSL-P"),
            ("e", "test"),
            ("b", "teleop"),
            ("?", "keys"),
            ("q", "quit"),
        ],
        Screen::Test => {
            vec![("tab", "next arena"), ("e", "test again"), ("b", "back to learning"), ("?", "keys"), ("q", "quit")]
        }
    }
}

fn help(app: &App, area: Rect, buf: &mut Buffer) {
    let mut lines =
        vec![Line::from(Span::styled("keys on this screen", Style::new().add_modifier(Modifier::BOLD))), Line::raw("")];
    for (k, what) in footer_keys(app) {
        lines.push(Line::from(vec![Span::styled(format!("{k:>8}  "), KEY), Span::raw(what)]));
    }
    let extra: &[&str] = match app.screen {
        Screen::Teleop => &[
            "",
            "Step mode: every arrow press is one control step and,",
            "while recording, one demonstration row. Left turns",
            "negative (the controller convention), Right positive.",
            "Real-time (t): the robot moves at 10 Hz, held arrows steer.",
            "Rows are flushed to the file as they are made.",
        ],
        Screen::Init => &[
            "",
            "Counts c_ij of Fig. 5 per rule and candidate;",
            "the learner starts from the worths of the method shown.",
        ],
        Screen::Learn => &[
            "",
            "The chart is Fig. 10: the worths of one rule's 13",
            "candidates over learning steps; bold: the greedy pick.",
        ],
        Screen::Test => &["", "Greedy policy, no learning, on each test route."],
    };
    lines.extend(extra.iter().map(|s| Line::raw(*s)));
    lines.push(Line::raw(""));
    lines.push(Line::from(Span::styled("? or esc closes this", DIM)));
    let w = 64.min(area.width);
    let h = (lines.len() as u16 + 2).min(area.height);
    let r = Rect::new(area.x + (area.width - w) / 2, area.y + (area.height - h) / 2, w, h);
    Clear.render(r, buf);
    Paragraph::new(lines).block(Block::bordered().title(" help ")).render(r, buf);
}

fn split_side(area: Rect, side: u16) -> (Rect, Rect) {
    let side = side.min(area.width / 2);
    let [a, b] = Layout::horizontal([Constraint::Min(20), Constraint::Length(side)]).areas(area);
    (a, b)
}

fn teleop(app: &App, area: Rect, buf: &mut Buffer) {
    let t = &app.teleop;
    let (left, right) = split_side(area, 46);
    let rec = match (&t.writer, t.recording) {
        (Some(_), true) => format!("recording → {}", t.label),
        (Some(_), false) => format!("recording paused → {}", t.label),
        (None, _) => "not recording".to_string(),
    };
    let title = format!(" sfsl · teleop · {} · {} · {} rows ", app.ws.arena_label, rec, t.rows.len());
    live_arena(app, left, title, &t.world, t.flash > 0, t.goal, t.start.pos(), &t.trail, buf);
    let g = t.groups;
    let lines = vec![
        kv(&[
            ("S_left", format!("{:.0}", g.left)),
            ("S_front", format!("{:.0}", g.front)),
            ("S_right", format!("{:.0}", g.right)),
        ]),
        kv(&[("theta", format!("{:+.0}°", t.theta())), ("behaviour", t.behaviour().as_str().to_string())]),
        kv(&[
            ("turn size", format!("{:.0}°", t.turn())),
            ("mode", if t.realtime { "real-time" } else { "step" }.to_string()),
        ]),
        kv(&[("collisions", t.collisions.to_string()), ("goals reached", t.goals.to_string())]),
        kv(&[("rows", t.rows.len().to_string()), ("avoid rows", t.avoid_rows().to_string())]),
        Line::raw(""),
        Line::from(Span::styled("Drive to the goal G; in front of an", DIM)),
        Line::from(Span::styled("obstacle, turn away. `l` learns from", DIM)),
        Line::from(Span::styled("the rows recorded (or the demos file).", DIM)),
    ];
    Paragraph::new(lines).block(Block::bordered().title(" robot ")).render(right, buf);
}

/// A bordered panel with the robot driving in the workbench's arena (teleop, learning).
#[allow(clippy::too_many_arguments)]
fn live_arena(
    app: &App,
    area: Rect,
    title: String,
    world: &crate::sim::World,
    flash: bool,
    goal: [f64; 2],
    start: [f64; 2],
    trail: &super::history::Bounded<[f64; 2]>,
    buf: &mut Buffer,
) {
    let block = Block::bordered().title(title);
    let inner = block.inner(area);
    block.render(area, buf);
    let mut points = trail.items.iter().copied();
    ArenaView {
        arena: &app.ws.arena,
        cache: &app.raster,
        robot: Some(world.pose),
        flash,
        percept: Some(&world.percept),
        goal: Some(goal),
        start: Some(start),
        trail: &mut points,
        paths: &[],
        starts: &[],
        goals: &[],
    }
    .render(inner, buf);
}

fn kv(items: &[(&str, String)]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, v) in items {
        spans.push(Span::styled(format!("{k} "), LABEL));
        spans.push(Span::styled(v.clone(), Style::new().add_modifier(Modifier::BOLD)));
        spans.push(Span::raw("   "));
    }
    Line::from(spans)
}

fn init(app: &App, area: Rect, buf: &mut Buffer) {
    let Some(i) = &app.init else { return };
    let what = match i.method {
        crate::experiment::Method::Sfsl => "Eq. 8: w = c / (Σc)²",
        crate::experiment::Method::SfslP => "SFSL-P: w = k c/Σc − b (1 − c/max c)",
        crate::experiment::Method::Fsl => "FSL: w = 0 (counts shown for reference)",
        _ => "",
    };
    let src = if i.source == Source::Recording { "recording" } else { "file" };
    let title = format!(
        " worth initialisation (Fig. 5) · {} · {} · {} pairs from {} ({src}) ",
        i.method.label(),
        what,
        i.pairs,
        i.label
    );
    let block = Block::bordered().title(title);
    let inner = block.inner(area);
    block.render(area, buf);
    let w = i.worths();
    let mut lines = Vec::new();
    let mut head = vec![Span::styled(format!("{:>4} {:<11}{:>6} ", "rule", "θ F R L", "Σc"), LABEL)];
    for o in CANDIDATES {
        head.push(Span::styled(format!("{o:>5}"), LABEL));
    }
    head.push(Span::styled("   start (greedy, worth)", LABEL));
    lines.push(Line::from(head));
    let max = i.counts.0.iter().flatten().copied().max().unwrap_or(1).max(1);
    for rule in 0..24 {
        let c = &i.counts.0[rule];
        let total: u32 = c.iter().sum();
        let t = ["Neg ", "Zero", "Pos "][rule / 8];
        let nf = |b: usize| if b == 1 { 'N' } else { 'F' };
        let desc = format!("{t} {} {} {}", nf((rule >> 2) & 1), nf((rule >> 1) & 1), nf(rule & 1));
        let style = if rule == 22 { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
        let mut spans = vec![Span::styled(format!("{:>4} {:<11}{:>6} ", rule + 1, desc, total), style)];
        for &v in c {
            let heat = if v == 0 {
                DIM
            } else {
                let f = f64::from(v) / f64::from(max);
                Style::new().fg(if f > 0.5 {
                    Color::Red
                } else if f > 0.15 {
                    Color::Yellow
                } else {
                    Color::Green
                })
            };
            spans.push(Span::styled(if v == 0 { format!("{:>5}", "·") } else { format!("{v:>5}") }, heat));
        }
        let row = &w.0[rule];
        let (best, bw) = fsl::first_best(row);
        if total > 0 || bw != 0.0 {
            spans.push(Span::raw(format!("   {:>4.0}° {:+.3}", CANDIDATES[best], bw)));
        }
        lines.push(Line::from(spans));
    }
    lines.push(Line::raw(""));
    lines.push(Line::from(Span::styled(
        "Counts per rule (rows) and candidate action (columns); rule 23 (bold) is Fig. 10's. Enter starts learning.",
        DIM,
    )));
    Paragraph::new(lines).render(inner, buf);
}

fn learn(app: &App, area: Rect, buf: &mut Buffer) {
    let Some(l) = &app.learn else { return };
    let side = if area.width >= 140 { 62 } else { (area.width / 2).max(30) };
    let (left, right) = split_side(area, side);
    let title = format!(" sfsl · learning · {} · {} · seed {} ", l.method.label(), app.ws.arena_label, app.ws.seed);
    let r = &l.learning.runner;
    live_arena(app, left, title, &r.world, l.flash > 0, r.goal, r.start.pos(), &l.trail, buf);
    let [prog, coll, chart] =
        Layout::vertical([Constraint::Length(9), Constraint::Length(5), Constraint::Min(8)]).areas(right);
    progress(app, l, prog, buf);
    collisions(app, l, coll, buf);
    worth_chart(l, chart, buf);
}

fn progress(app: &App, l: &LearnState, area: Rect, buf: &mut Buffer) {
    let p = &app.ws.cfg.protocol;
    let lr = &l.learning;
    let r = &lr.runner;
    let g = r.groups();
    let speed = if l.paused {
        "paused".to_string()
    } else if l.fastest {
        "fastest".to_string()
    } else {
        format!("×{}", l.speed())
    };
    let ldi = if lr.done {
        format!(
            "{} (done: FR1 {}, first {} episodes {})",
            lr.ldi(),
            lr.total_failures,
            p.early_episodes,
            lr.early_failures
        )
    } else {
        "- (learning)".to_string()
    };
    let alpha = crate::learn::fsl::learning_rate(app.ws.cfg.fsl.alpha0, app.ws.cfg.fsl.tau, r.learn_steps);
    let lines = vec![
        kv(&[
            ("episode", format!("{} / {}", lr.episode_number(), p.max_episodes)),
            ("step", format!("{} / {}", r.episode.steps, p.max_steps)),
        ]),
        kv(&[("streak", format!("{} / {} failure-free episodes", lr.streak, p.success_streak))]),
        kv(&[("LDI", ldi)]),
        kv(&[
            ("behaviour", r.behaviour().as_str().to_string()),
            (&format!("rule {} μ", l.rule + 1), format!("{:.2}", app.learn_mu(l.rule))),
        ]),
        kv(&[
            ("S_left", format!("{:.0}", g.left)),
            ("S_front", format!("{:.0}", g.front)),
            ("S_right", format!("{:.0}", g.right)),
            ("θ", format!("{:+.0}°", r.theta())),
        ]),
        kv(&[("learning steps", r.learn_steps.to_string()), ("α", format!("{alpha:.3}")), ("speed", speed)]),
        Line::from(Span::styled(format!(" demonstrations: {} pairs from {}", l.pairs, l.source_label), DIM)),
    ];
    Paragraph::new(lines).block(Block::bordered().title(" progress ")).render(area, buf);
}

fn collisions(app: &App, l: &LearnState, area: Rect, buf: &mut Buffer) {
    let lr = &l.learning;
    let block = Block::bordered().title(" collisions ");
    let inner = block.inner(area);
    block.render(area, buf);
    let [a, b] = Layout::vertical([Constraint::Length(1), Constraint::Min(1)]).areas(inner);
    kv(&[
        ("this episode", lr.runner.episode.failures.to_string()),
        ("total", lr.total_failures.to_string()),
        (&format!("first {} episodes", app.ws.cfg.protocol.early_episodes), lr.early_failures.to_string()),
    ])
    .render(a, buf);
    let [label, bars] = Layout::horizontal([Constraint::Length(13), Constraint::Min(1)]).areas(b);
    Paragraph::new(Span::styled(" per episode", LABEL)).render(label, buf);
    let n = bars.width as usize;
    let data: Vec<u64> = l.episode_failures.items.iter().rev().take(n).rev().map(|&f| u64::from(f)).collect();
    Sparkline::default().data(&data).style(Style::new().fg(Color::Red)).render(bars, buf);
}

fn worth_chart(l: &LearnState, area: Rect, buf: &mut Buffer) {
    let rule = l.rule;
    let title = format!(" rule {} ({}) ", rule + 1, describe_rule(rule));
    let block = Block::bordered().title(title);
    let inner = block.inner(area);
    block.render(area, buf);
    let [plot, legend] = Layout::horizontal([Constraint::Min(10), Constraint::Length(15)]).areas(inner);
    let greedy = l.learning.runner.policy.worths().map_or(0, |w| fsl::first_best(w.rule(rule)).0);
    let (lo, hi) = l.history.range(rule);
    let (lo, hi) = if hi - lo < 1e-9 { (lo - 0.1, hi + 0.1) } else { (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)) };
    let xmax = (l.history.last_step.max(1)) as f64;
    let datasets: Vec<Dataset> = (0..N_CAND)
        .map(|j| {
            let mut st = Style::new().fg(CANDIDATE_COLORS[j]);
            if j == greedy {
                st = st.add_modifier(Modifier::BOLD);
            }
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(st)
                .data(&l.history.lines[rule][j])
        })
        .collect();
    Chart::new(datasets)
        .x_axis(Axis::default().bounds([0.0, xmax]).labels(vec![
            Line::raw("0"),
            Line::raw("step"),
            Line::raw(format!("{xmax:.0}")),
        ]))
        .y_axis(Axis::default().bounds([lo, hi]).labels(vec![
            Line::raw(format!("{lo:.2}")),
            Line::raw(format!("{:.2}", (lo + hi) / 2.0)),
            Line::raw(format!("{hi:.2}")),
        ]))
        .legend_position(None)
        .render(plot, buf);
    let mut lines = Vec::new();
    for k in 0..7 {
        let mut spans = Vec::new();
        for j in [k, k + 7] {
            if j < N_CAND {
                let mut st = Style::new().fg(CANDIDATE_COLORS[j]);
                if j == greedy {
                    st = st.add_modifier(Modifier::BOLD | Modifier::REVERSED);
                }
                spans.push(Span::styled(format!("{:>3} ──", CANDIDATES[j]), st));
                spans.push(Span::raw(" "));
            }
        }
        lines.push(Line::from(spans));
    }
    Paragraph::new(lines).render(legend, buf);
}

fn test(app: &App, area: Rect, buf: &mut Buffer) {
    let Some(t) = &app.test else { return };
    let (left, right) = split_side(area, 52);
    let ai = t.arena_index.min(app.ws.tests.len().saturating_sub(1));
    let arena = &app.ws.tests[ai];
    let when = if t.after_learning { "after learning" } else { "learning not finished" };
    let title = format!(
        " sfsl · greedy test · {} · {} ({}/{}) · {when} ",
        t.method.label(),
        arena.name,
        ai + 1,
        app.ws.tests.len()
    );
    let block = Block::bordered().title(title);
    let inner = block.inner(left);
    block.render(left, buf);
    let mine: Vec<&crate::experiment::RouteResult> =
        t.results.iter().filter(|(a, _)| *a == ai).map(|(_, r)| r).collect();
    let glyphs = ['.', ',', ':', ';'];
    let layers: Vec<PathLayer> = mine
        .iter()
        .enumerate()
        .map(|(k, r)| PathLayer {
            points: &r.path,
            glyph: glyphs[k % glyphs.len()],
            style: if k % 2 == 0 { TRAIL } else { Style::new().fg(Color::Magenta) },
        })
        .collect();
    let goals: Vec<[f64; 2]> = arena.routes.iter().map(|r| r.goal).collect();
    let starts: Vec<[f64; 2]> = arena.routes.iter().map(|r| r.start).collect();
    let mut none = std::iter::empty();
    ArenaView {
        arena,
        cache: &app.raster,
        robot: None,
        flash: false,
        percept: None,
        goal: None,
        start: None,
        trail: &mut none,
        paths: &layers,
        starts: &starts,
        goals: &goals,
    }
    .render(inner, buf);
    let mut lines = vec![Line::from(Span::styled(
        format!(" {:<8}{:>6}{:>8}{:>10}{:>7}{:>12}", "arena", "route", "reached", "failures", "steps", "distance"),
        LABEL,
    ))];
    for (a, r) in &t.results {
        let st = if *a == ai { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
        lines.push(Line::from(Span::styled(
            format!(
                " {:<8}{:>6}{:>8}{:>10}{:>7}{:>9.1} cm",
                app.ws.tests[*a].name,
                r.route + 1,
                if r.reached { "yes" } else { "no" },
                r.failures,
                r.steps,
                r.distance_cm
            ),
            st,
        )));
    }
    let reached: Vec<&crate::experiment::RouteResult> =
        t.results.iter().map(|(_, r)| r).filter(|r| r.reached).collect();
    let fails: u32 = t.results.iter().map(|(_, r)| r.failures).sum();
    lines.push(Line::raw(""));
    lines.push(kv(&[
        ("Failure Rate 2", fails.to_string()),
        ("reached", format!("{} / {}", reached.len(), t.results.len())),
    ]));
    if !reached.is_empty() {
        let d = reached.iter().map(|r| r.distance_cm).sum::<f64>() / reached.len() as f64;
        lines.push(kv(&[("Avg. Distance", format!("{d:.1} cm"))]));
    }
    lines.push(Line::raw(""));
    lines.push(Line::from(vec![
        Span::styled(" S", START),
        Span::raw(" start  "),
        Span::styled("G", GOAL),
        Span::raw(" goal  "),
        Span::styled(". ,", TRAIL),
        Span::raw(" paths of routes 1, 2"),
    ]));
    Paragraph::new(lines).block(Block::bordered().title(" routes ")).render(right, buf);
}
