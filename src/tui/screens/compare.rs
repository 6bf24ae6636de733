//! Compare mode: the paper's claim is a comparison, so two learners (any two methods)
//! learn on the same sequence of episodes (the same run seed: the same starts, goals and
//! sensor streams as the batch's run of that seed), stepped together. For each, a small
//! live arena with its episode, streak and LDI; one chart of cumulative failures per
//! episode, both lines, to watch which one stops failing first; the plotted rule of both
//! below. When both are done, their two rows of Table 1 for that seed, the same numbers
//! as `sfsl --batch --runs 1 --seed S --methods A,B --demos FILE` with the workbench's
//! demonstration file (a test checks it; without `--demos` each batch run draws its own).

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Widget};
use std::time::{Duration, Instant};

use super::learn::Learn;
use super::{Action, Component, EventCtx, RenderCtx};
use crate::agent::Method;
use crate::experiment::{RouteResult, TestSummary, run_tests};
use crate::tui::pacing::{FAST_BUDGET, Pacing};
use crate::tui::rule_view::View;
use crate::tui::widgets::{DIM, LABEL, kv};

/// The colours of the two learners' lines.
const COLOURS: [Color; 2] = [Color::Cyan, Color::Red];

/// One learner's row of Table 1 for the seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub method: Method,
    pub ldi: u32,
    pub train_failures: u32,
    pub early_failures: u32,
    pub test_failures: u32,
    pub test_reached: u32,
    pub test_routes: u32,
    /// Mean traversed distance of the reached test routes.
    pub test_distance_cm: Option<f64>,
}

impl Row {
    fn new(l: &Learn, tests: &[RouteResult]) -> Row {
        let r = l.learning();
        let t = TestSummary::of(tests);
        Row {
            method: l.method(),
            ldi: r.ldi(),
            train_failures: r.total_failures(),
            early_failures: r.early_failures(),
            test_failures: t.failures,
            test_reached: t.reached,
            test_routes: t.routes,
            test_distance_cm: t.mean_distance_cm,
        }
    }
}

/// The compare screen's state.
pub struct Compare {
    runs: [Learn; 2],
    rule: usize,
    view: View,
    pacing: Pacing,
    /// Both rows, once both learners are done and tested.
    rows: Option<[Row; 2]>,
    /// `m` or `r` was pressed once on a race in progress: the same key again discards it.
    confirm: Option<KeyCode>,
}

impl Compare {
    /// Two fresh runs of the same seed.
    pub fn new(a: Learn, b: Learn) -> Compare {
        let pace = a.pace();
        Compare {
            runs: [a, b],
            rule: pace.rule,
            view: pace.view,
            pacing: Pacing { fastest: false, paused: false, ..pace.pacing },
            rows: None,
            confirm: None,
        }
    }

    /// The two methods raced after `m` (the first learner's next method) or `r` (the
    /// rival's), in [`super::init::METHOD_CYCLE`]'s order; a method never races itself.
    fn next_pair(&self, key: KeyCode) -> (Method, Method) {
        let (mut a, mut b) = (self.runs[0].method(), self.runs[1].method());
        let which = if key == KeyCode::Char('m') { &mut a } else { &mut b };
        *which = super::init::next_method(*which);
        if a == b {
            let which = if key == KeyCode::Char('m') { &mut a } else { &mut b };
            *which = super::init::next_method(*which);
        }
        (a, b)
    }

    /// `m` / `r`: a fresh race with one learner's method changed; a race in progress is
    /// discarded only by the same key twice.
    fn switch(&mut self, key: KeyCode, confirming: Option<KeyCode>) -> Action {
        let (a, b) = self.next_pair(key);
        let started = self.runs.iter().any(|r| r.learning().agent().learning_steps() > 0);
        if started && self.rows.is_none() && confirming != Some(key) {
            self.confirm = Some(key);
            let KeyCode::Char(c) = key else { unreachable!("m or r") };
            return Action::Say(format!(
                "{c} again discards this race (episode {}) and races {} against {}; any other key keeps it",
                self.runs[0].learning().episode_number(),
                a.label(),
                b.label()
            ));
        }
        Action::CompareWith(a, b)
    }

    /// Both learners.
    pub fn runs(&self) -> &[Learn; 2] {
        &self.runs
    }

    /// The two rows of Table 1, once both are done.
    pub fn rows(&self) -> Option<&[Row; 2]> {
        self.rows.as_ref()
    }

    /// Both learners `n` steps further (each stops at its end), then, when both are
    /// done, their greedy tests.
    pub fn advance(&mut self, ctx: &RenderCtx, n: u32, deadline: Option<Instant>) {
        for r in &mut self.runs {
            r.advance(n, deadline);
        }
        if self.rows.is_none() && self.runs.iter().all(|r| r.learning().done()) {
            let row =
                |l: &Learn| Row::new(l, &run_tests(&ctx.ws.tests, &ctx.ws.cfg, l.learning().agent(), ctx.ws.seed));
            self.rows = Some([row(&self.runs[0]), row(&self.runs[1])]);
        }
    }

    /// By priority: what does not fit the key bar is in `?`.
    pub(crate) const KEYS: [(&'static str, &'static str); 11] = [
        ("space", "pause"),
        ("m r", "methods"),
        ("+/-", "speed"),
        ("f", "fastest"),
        ("← →", "scrub"),
        ("< >", "rule"),
        ("v", "view"),
        ("b", "teleop"),
        ("l", "learning"),
        ("?", "keys"),
        ("q", "quit"),
    ];

    pub(crate) const HELP: [&'static str; 6] = [
        "",
        "Two learners on the same episodes (same starts, goals, seeds),",
        "stepped together; the chart counts their failures episode by",
        "episode. When both are done: their rows of Table 1 for the seed.",
        "m changes the left learner's method, r the right one's (any two",
        "of the methods, a fresh race; twice to discard one in progress).",
    ];

    fn learner(&self, ctx: &RenderCtx, run: &Learn, area: Rect, buf: &mut Buffer, colour: Color, big: bool) {
        let l = run.learning();
        let p = &ctx.ws.cfg.protocol;
        let ldi = if l.done() { l.ldi().to_string() } else { "-".into() };
        let items = [
            ("episode", format!("{}/{}", l.episode_number(), p.max_episodes)),
            ("streak", l.streak().to_string()),
            ("failures", l.total_failures().to_string()),
            ("LDI", ldi),
        ];
        // Two items a line where they fit, one a line in a narrow panel (the small
        // layout has four rows for them).
        let per_line = if area.width >= 32 || big { 2 } else { 1 };
        let stats: Vec<Line<'static>> = items.chunks(per_line).map(kv).collect();
        // The method always; the configuration's name and the seed where they fit whole.
        let mut parts = vec![(0, run.method().label().to_string()), (2, format!("seed {}", ctx.ws.seed))];
        parts.extend(run.demonstrations_named().map(|d| (3, d)));
        parts.extend(ctx.ws.config_label.iter().map(|c| (1, c.clone())));
        let title = crate::tui::widgets::fit_title(&parts, usize::MAX, area.width);
        if big {
            let [arena, text] = Layout::vertical([Constraint::Min(6), Constraint::Length(4)]).areas(area);
            run.render_arena(ctx, arena, buf, title);
            Paragraph::new(crate::tui::widgets::fit_panel(stats, text)).block(Block::bordered()).render(text, buf);
        } else {
            let block =
                Block::bordered().title(Span::styled(title, Style::new().fg(colour).add_modifier(Modifier::BOLD)));
            Paragraph::new(crate::tui::widgets::fit_panel(stats, area)).block(block).render(area, buf);
        }
    }

    fn chart(&self, area: Rect, buf: &mut Buffer) {
        let series: Vec<Vec<(f64, f64)>> = self
            .runs
            .iter()
            .map(|r| {
                let mut total = 0.0;
                r.learning()
                    .records()
                    .iter()
                    .enumerate()
                    .map(|(k, e)| {
                        total += f64::from(e.failures);
                        ((k + 1) as f64, total)
                    })
                    .collect()
            })
            .collect();
        let xmax = series.iter().map(|s| s.len()).max().unwrap_or(1).max(1) as f64;
        let ymax = series.iter().filter_map(|s| s.last().map(|p| p.1)).fold(1.0, f64::max) * 1.1;
        let datasets: Vec<Dataset> = series
            .iter()
            .zip(&self.runs)
            .enumerate()
            .map(|(k, (s, r))| {
                Dataset::default()
                    .name(r.method().label())
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(COLOURS[k]))
                    .data(s)
            })
            .collect();
        // What the race is doing, as learning's badge says it: compare opens running.
        let (badge, colour) = if self.rows.is_some() {
            (" DONE ".to_string(), Color::Green)
        } else if self.pacing.paused {
            (format!(" PAUSED · {} · space runs ", self.pacing.speed_label()), Color::Yellow)
        } else {
            (format!(" RUNNING {} ", self.pacing.speed_label()), Color::Cyan)
        };
        let room = usize::from(area.width).saturating_sub(2 + badge.chars().count());
        let name = [" cumulative failures by episode ", " total failures ", " failures "]
            .into_iter()
            .find(|n| n.chars().count() <= room)
            .unwrap_or("");
        let block = Block::bordered().title(Line::from(vec![
            Span::raw(name),
            Span::styled(badge, Style::new().fg(colour).add_modifier(Modifier::BOLD)),
        ]));
        // The plot a column clear of the border, so the legend's box does not touch it.
        let inner = block.inner(area);
        block.render(area, buf);
        let plot = Rect { width: inner.width.saturating_sub(1), ..inner };
        Chart::new(datasets)
            .x_axis(Axis::default().bounds([0.0, xmax]).labels(vec![Line::raw("1"), Line::raw(format!("{xmax:.0} "))]))
            .y_axis(Axis::default().bounds([0.0, ymax]).labels(vec![Line::raw("0"), Line::raw(format!("{ymax:.0}"))]))
            .legend_position(Some(ratatui::widgets::LegendPosition::TopRight))
            // The legend shown wherever it fits (ratatui hides it past a quarter of the plot).
            .hidden_legend_constraints((Constraint::Ratio(2, 3), Constraint::Ratio(1, 1)))
            .render(plot, buf);
    }

    fn table(&self, rows: &[Row; 2], area: Rect, buf: &mut Buffer) {
        // The columns that fit, by priority: method, LDI, FR1, FR2, reached, then the
        // first ten episodes' failures and the distance.
        let cells = |r: &Row| {
            [
                r.ldi.to_string(),
                r.train_failures.to_string(),
                r.test_failures.to_string(),
                format!("{} / {}", r.test_reached, r.test_routes),
                r.early_failures.to_string(),
                r.test_distance_cm.map_or("-".into(), |d| format!("{d:.1} cm")),
            ]
        };
        let heads = ["LDI", "FR1", "FR2", "reached", "first 10", "distance"];
        let widths = [6, 7, 6, 9, 10, 11];
        let room = usize::from(area.width).saturating_sub(1 + 9);
        let mut shown = 0;
        let mut used = 0;
        while shown < heads.len() && used + widths[shown] <= room {
            used += widths[shown];
            shown += 1;
        }
        let line = |first: &str, cols: &[String]| {
            let mut s = format!(" {first:<8}");
            for (k, c) in cols.iter().take(shown).enumerate() {
                s += &format!("{c:>w$}", w = widths[k]);
            }
            s
        };
        let head: Vec<String> = heads.iter().map(|h| h.to_string()).collect();
        let mut lines = vec![Line::from(Span::styled(line("Table 1", &head), LABEL))];
        for (k, r) in rows.iter().enumerate() {
            lines.push(Line::from(Span::styled(
                line(r.method.label(), &cells(r)),
                Style::new().fg(COLOURS[k]).add_modifier(Modifier::BOLD),
            )));
        }
        lines.extend(crate::tui::widgets::wrap(
            if area.width >= 84 {
                "this seed's rows, as `sfsl --batch --runs 1 --seed S --demos FILE` gives them"
            } else {
                "this seed's rows, as the batch gives them"
            },
            " ",
            DIM,
            usize::from(area.width).saturating_sub(1),
        ));
        Paragraph::new(lines).render(area, buf);
    }
}

impl Component for Compare {
    fn on_key(&mut self, k: KeyEvent, _cx: &mut EventCtx) -> Option<Action> {
        let confirming = self.confirm.take();
        match k.code {
            KeyCode::Char('f') | KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Char('-') => {
                self.pacing.on_key(k.code);
                return Some(Action::Say(self.pacing.note()));
            }
            c if self.pacing.on_key(c) => {}
            KeyCode::Char('m') | KeyCode::Char('r') => return Some(self.switch(k.code, confirming)),
            // ← → scrub both runs' rule histories back and forth; end: now.
            KeyCode::Left | KeyCode::Right => {
                for r in &mut self.runs {
                    r.scrub(k.code == KeyCode::Left);
                }
                return None;
            }
            KeyCode::End => {
                for r in &mut self.runs {
                    r.set_now();
                }
                return None;
            }
            KeyCode::Char('<') | KeyCode::Char(',') => self.rule = (self.rule + 23) % 24,
            KeyCode::Char('>') | KeyCode::Char('.') => self.rule = (self.rule + 1) % 24,
            KeyCode::Char('v') => self.view = if self.view == View::Ranked { View::Chart } else { View::Ranked },
            KeyCode::Char('b') | KeyCode::Backspace => return Some(Action::Teleop),
            KeyCode::Char('l') => return Some(Action::Learn),
            _ => return None,
        }
        for r in &mut self.runs {
            r.set_rule(self.rule, self.view);
        }
        None
    }

    fn tick(&mut self, cx: &mut EventCtx) -> bool {
        let (ctx, now) = (&cx.ctx, cx.now);
        if self.pacing.paused || self.rows.is_some() {
            return false;
        }
        // Each learner gets half the frame's budget.
        let half = Duration::from_micros(FAST_BUDGET.as_micros() as u64 / 2);
        let n = self.pacing.steps();
        for r in &mut self.runs {
            r.advance(n, Some(Instant::now().max(now) + half));
        }
        self.advance(ctx, 0, None);
        true
    }

    fn render(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        // A 120 x 40 terminal (a body of 38 rows) draws the two small live arenas.
        let big = area.width >= 120 && area.height >= 36;
        let top_rows = if big { area.height * 2 / 5 } else { 7 };
        let table_rows = if self.rows.is_some() { 4 } else { 0 };
        let [top, table, bottom] =
            Layout::vertical([Constraint::Length(top_rows), Constraint::Length(table_rows), Constraint::Min(4)])
                .areas(area);
        let [a, b, chart] = Layout::horizontal([Constraint::Ratio(1, 3); 3]).areas(top);
        for (k, (run, at)) in self.runs.iter().zip([a, b]).enumerate() {
            self.learner(ctx, run, at, buf, COLOURS[k], big);
        }
        self.chart(chart, buf);
        if let Some(rows) = &self.rows {
            self.table(rows, table, buf);
        }
        let [ra, rb] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(bottom);
        for (run, at) in self.runs.iter().zip([ra, rb]) {
            run.render_rule(ctx, at, buf, format!("{} · ", run.method().label()), false);
        }
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        &Self::KEYS
    }

    fn help(&self) -> &'static [&'static str] {
        &Self::HELP
    }
}
