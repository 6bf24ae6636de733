//! Live learning: the same [`Learning`] as `--batch` steps a few control steps a frame
//! (or for a time budget at "fastest"), with the progress of the protocol, the
//! collisions, and one rule's 13 worth curves (Fig. 10).

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Sparkline, Widget};
use std::time::Instant;

use super::{Action, Component, EventCtx, FLASH_FRAMES, RenderCtx};
use crate::agent::{Controller, Method};
use crate::control::fuzzy::N_RULES;
use crate::experiment::paper::PAPER;
use crate::experiment::{History, Lead, Learning, SavedController, TestSummary};
use crate::learn::fsl::Worths;
use crate::learn::init::Counts;
use crate::learn::{Supervision, fsl};
use crate::tui::history::{Bounded, WorthHistory};
use crate::tui::pacing::{FAST_BUDGET, Pace, Pacing};
use crate::tui::rule_view::{LeadChange, RuleView, Tries, View, favourite_of};
use crate::tui::widgets::{
    DIM, LABEL, LiveArena, fit_line, fit_panel, fit_title, kv, shorten_left, signed_deg, split_side, wrap,
};

use super::teleop::TRAIL_POINTS;

/// Points kept per worth line of the chart.
pub const HISTORY_POINTS: usize = 1024;
/// Episodes kept for the per-episode collision bars.
pub const EPISODE_POINTS: usize = 1000;
/// From this body size (columns, rows: the terminal less the status and key lines) the
/// learning screen shows everything at once.
pub const BIG: (u16, u16) = (160, 42);
/// The side column of the big layout, at least.
const BIG_SIDE: u16 = 64;
/// Rows under the arena in the big layout (the failures chart and Table 1), at least.
const BIG_BOTTOM: u16 = 11;
/// Table 1's panel in the big layout.
const TABLE_WIDTH: u16 = 60;
/// The live learning screen's state.
pub struct Learn {
    method: Method,
    learning: Learning,
    history: WorthHistory,
    rule: usize,
    episode_failures: Bounded<u32>,
    /// The learning step at which each episode ended (PgUp PgDn scrub by episode).
    episode_ends: Bounded<u64>,
    trail: Bounded<[f64; 2]>,
    pacing: Pacing,
    flash: u32,
    source_label: String,
    pairs: usize,
    /// The demonstration counts (Fig. 5) the run started from.
    counts: Counts,
    tries: Tries,
    view: View,
    /// The worths the run started from (what a saved controller keeps to tell the rules
    /// never visited).
    start: Option<Worths>,
    /// The controller file the run went on from.
    resumed: Option<String>,
    /// Each rule's supervisor's favourite (★), from the counts.
    favourites: [Option<usize>; N_RULES],
    /// Whether ★ holds each rule's greedy lead now.
    leads: [Option<bool>; N_RULES],
    /// Each rule's lead changes (the last 64).
    changes: Vec<Vec<LeadChange>>,
    /// The learning step scrubbed back to (← →), None for now.
    scrub: Option<u64>,
    /// `m` was pressed once on a run in progress: a second `m` discards it.
    confirm_switch: bool,
    /// The last greedy test of this run's worths (`e`) and the learning step it tested at.
    tested: Option<(u64, TestSummary)>,
    /// The demonstrations alone as a controller (`init`: Eq. 8's worths, greedy), tested
    /// on the same routes and seed as `e`: what learning has to keep or beat.
    teacher: Option<TestSummary>,
}

/// Lead changes kept per rule.
const CHANGES_KEPT: usize = 64;

impl Learn {
    /// A fresh view of `learning` (just started) of `method`, learning from `pairs`
    /// demonstration pairs of `source_label`, at `pace`.
    pub fn new(
        method: Method,
        learning: Learning,
        source_label: String,
        supervision: &Supervision,
        pace: Pace,
    ) -> Learn {
        let mut history = WorthHistory::new(HISTORY_POINTS);
        if let Some(w) = learning.agent().worths() {
            history.record(0, w);
        }
        let tries = Tries::new(learning.agent().worths().unwrap_or(&Worths::default()));
        let mut trail = Bounded::new(TRAIL_POINTS);
        trail.push(learning.env().world().pose().pos());
        let start = learning.agent().worths().cloned();
        Learn {
            method,
            learning,
            history,
            rule: pace.rule,
            episode_failures: Bounded::new(EPISODE_POINTS),
            episode_ends: Bounded::new(EPISODE_POINTS),
            trail,
            // Learning opens paused at episode 1, the line of what to watch on the status.
            pacing: Pacing { paused: true, ..pace.pacing },
            flash: 0,
            source_label,
            pairs: supervision.pairs.len(),
            counts: supervision.counts.clone(),
            tries,
            view: pace.view,
            start,
            resumed: None,
            favourites: [None; N_RULES],
            leads: [None; N_RULES],
            changes: vec![Vec::new(); N_RULES],
            scrub: None,
            confirm_switch: false,
            tested: None,
            teacher: None,
        }
        .with_favourites()
    }

    /// ★ of each rule from the counts, and who leads at the start.
    fn with_favourites(mut self) -> Learn {
        let supervised = self.method.supervised();
        for i in 0..N_RULES {
            self.favourites[i] = if supervised { favourite_of(&self.counts.0[i]) } else { None };
        }
        if let Some(w) = self.learning.agent().worths().cloned() {
            for i in 0..N_RULES {
                self.leads[i] = self.favourites[i].map(|f| fsl::first_best(w.rule(i)).0 == f);
            }
        }
        self
    }

    /// The plotted rule's lead changes so far.
    pub fn lead_changes(&self) -> &[LeadChange] {
        &self.changes[self.rule]
    }

    /// The learning step scrubbed back to, if any.
    pub fn scrubbed(&self) -> Option<u64> {
        self.scrub
    }

    /// Back to now from a scrubbed step.
    pub fn set_now(&mut self) {
        self.scrub = None;
    }

    /// Scrubs to the first kept step of the history (Home).
    pub fn scrub_to_start(&mut self) {
        self.scrub = self.history.neighbour(1, true).or_else(|| self.history.neighbour(0, false));
        if self.scrub.is_some_and(|t| t >= self.history.last_step) {
            self.scrub = None;
        }
    }

    /// Scrubs to the nearest of `marks` (learning steps) before (`back`) or after the
    /// step shown; past the last, now.
    fn scrub_to(&mut self, marks: impl Iterator<Item = u64>, back: bool) {
        let now = self.history.last_step;
        let from = self.scrub.unwrap_or(now);
        let mut marks: Vec<u64> = marks.filter(|&t| t < now).collect();
        marks.sort_unstable();
        let target = if back { marks.iter().rev().find(|&&t| t < from) } else { marks.iter().find(|&&t| t > from) };
        match target {
            Some(&t) => self.scrub = Some(t),
            None if !back => self.scrub = None,
            None => {}
        }
    }

    /// PgUp / PgDn: to the end of the episode before or after the step shown.
    pub fn scrub_episode(&mut self, back: bool) {
        let ends: Vec<u64> = self.episode_ends.items.iter().copied().collect();
        self.scrub_to(ends.into_iter(), back);
    }

    /// `[` / `]`: to the plotted rule's lead change before or after the step shown.
    pub fn scrub_lead_change(&mut self, back: bool) {
        let steps: Vec<u64> = self.changes[self.rule].iter().map(|c| c.learning_step).collect();
        self.scrub_to(steps.into_iter(), back);
    }

    /// ← (back) or → through the plotted rule's history; past the last point is now.
    pub fn scrub(&mut self, back: bool) {
        let now = self.history.last_step;
        let from = self.scrub.unwrap_or(now);
        self.scrub = match self.history.neighbour(from, back) {
            Some(t) if back || t < now => Some(t),
            Some(_) | None if !back => None,
            _ => self.scrub.or(self.history.neighbour(now, true)),
        };
    }

    /// The view of a run resumed from the controller file `saved` (shown as `label`): its
    /// start worths, demonstration counts (★) and tries where the file keeps them.
    pub fn resumed(
        method: Method,
        learning: Learning,
        label: String,
        saved: &SavedController,
        pace: Pace,
        cfg: &crate::config::Config,
    ) -> Learn {
        let mut l = Learn::new(method, learning, label.clone(), &Supervision::none(cfg), pace);
        let (steps, w) = (l.learning.agent().learning_steps(), l.learning.agent().worths().cloned());
        match (&saved.history, &w) {
            // The chart, the lead changes and the episodes' ends from before the resume.
            (Some(h), Some(w)) => {
                l.history = WorthHistory::from_saved(HISTORY_POINTS, h, w, steps);
                l.history.record(steps, w);
                for c in &h.leads {
                    let at =
                        LeadChange { learning_step: c.learning_step, episode: c.episode, step: c.step, lost: c.lost };
                    keep_change(&mut l.changes[c.rule as usize - 1], at);
                }
                for &t in &h.episode_ends {
                    l.episode_ends.push(t);
                }
            }
            (None, Some(w)) => {
                l.history = WorthHistory::new(HISTORY_POINTS);
                l.history.record(steps, w);
            }
            _ => {}
        }
        if let (Some(c), Some(d)) = (saved.counts(), &saved.demonstrations) {
            l.counts = c;
            l.pairs = usize::try_from(d.pairs).unwrap_or(usize::MAX);
            l = l.with_favourites();
        }
        match (&saved.tries, &w) {
            (Some(t), Some(w)) => l.tries = Tries::resumed(w, t),
            (None, Some(w)) => l.tries = Tries::since_resume(w),
            _ => {}
        }
        // The episodes before the resume keep their bars (the file has their failures).
        for &f in saved.resume.iter().flat_map(|r| &r.episode_failures) {
            l.episode_failures.push(f);
        }
        l.start = saved.start();
        l.resumed = Some(label);
        l
    }

    /// The history a controller file keeps: the chart thinned to
    /// [`HISTORY_SAVED`](crate::experiment::HISTORY_SAVED) points, the episodes' ends and
    /// every rule's lead changes.
    pub fn saved_history(&self) -> History {
        let (steps, rules) = self.history.thinned(crate::experiment::HISTORY_SAVED);
        let leads = (0..N_RULES)
            .flat_map(|i| {
                self.changes[i].iter().map(move |c| Lead {
                    rule: i as u32 + 1,
                    learning_step: c.learning_step,
                    episode: c.episode,
                    step: c.step,
                    lost: c.lost,
                })
            })
            .collect();
        History { steps, episode_ends: self.episode_ends.items.iter().copied().collect(), leads, rules }
    }

    /// Where the run's demonstrations came from, for a title ("demos training.csv"), for
    /// the methods that use them.
    pub fn demonstrations_named(&self) -> Option<String> {
        if !self.method.supervised() || self.resumed.is_some() {
            return None;
        }
        Some(format!("demos {}", file_name(&self.source_label)))
    }

    /// The demonstration pairs and Fig. 5's counts the run started from.
    pub fn demonstrations(&self) -> (usize, &Counts) {
        (self.pairs, &self.counts)
    }

    /// How often each candidate's worth changed.
    pub fn tries(&self) -> &Tries {
        &self.tries
    }

    /// The worths the run started from.
    pub fn start(&self) -> Option<&Worths> {
        self.start.as_ref()
    }

    /// The controller file the run went on from, if it was resumed.
    pub fn resumed_from(&self) -> Option<&str> {
        self.resumed.as_deref()
    }

    /// The speed, the plotted rule and the view, carried to the next run.
    pub fn pace(&self) -> Pace {
        Pace { rule: self.rule, pacing: Pacing { paused: false, ..self.pacing }, view: self.view }
    }

    /// The method learning.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The learning run.
    pub fn learning(&self) -> &Learning {
        &self.learning
    }

    /// The plotted rule's worth history.
    pub fn history(&self) -> &WorthHistory {
        &self.history
    }

    /// The robot's trail in the current episode.
    pub fn trail(&self) -> &Bounded<[f64; 2]> {
        &self.trail
    }

    /// Failures of the last episodes.
    pub fn episode_failures(&self) -> &Bounded<u32> {
        &self.episode_failures
    }

    /// Control steps per frame.
    pub fn speed(&self) -> u32 {
        self.pacing.speed()
    }

    /// Steps learning up to `n` steps, stopping early at `deadline` (checked every 64).
    pub fn advance(&mut self, n: u32, deadline: Option<Instant>) {
        for k in 0..n {
            if k % 64 == 63 && deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let Some(o) = self.learning.step() else { break };
            if o.learned
                && let Some(w) = self.learning.agent().worths()
            {
                let at = LeadChange {
                    learning_step: self.learning.agent().learning_steps(),
                    episode: self.learning.episode_number(),
                    step: self.learning.env().episode().steps,
                    lost: false,
                };
                self.history.record(at.learning_step, w);
                self.tries.update(w);
                track_leads(w, &self.favourites, &mut self.leads, &mut self.changes, at);
            }
            if o.transition.failure {
                self.flash = FLASH_FRAMES;
            }
            if let Some(rec) = o.ended {
                self.episode_failures.push(rec.failures);
                self.episode_ends.push(self.learning.agent().learning_steps());
                self.trail.clear();
            }
            self.trail.push(self.learning.env().world().pose().pos());
        }
    }

    /// The status badge: what the run is doing.
    /// `speed`: with the speed while paused (a narrow panel drops it).
    pub fn badge(&self, speed: bool) -> (String, Style) {
        if self.learning.done() {
            (" DONE: e test · s save ".into(), Style::new().fg(Color::Green).add_modifier(Modifier::BOLD))
        } else if self.pacing.paused {
            let fresh = self.learning.agent().learning_steps() == 0 && self.learning.records().is_empty();
            let what = if fresh { "space starts" } else { "space resumes" };
            let speed = if speed { format!(" · {}", self.pacing.speed_label()) } else { String::new() };
            (format!(" PAUSED{speed} · {what} "), Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD))
        } else if self.pacing.fastest {
            (" LEARNING fastest ".into(), Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD))
        } else {
            (format!(" LEARNING ×{} ", self.speed()), Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD))
        }
    }

    /// Whether learning waits for space.
    pub fn paused(&self) -> bool {
        self.pacing.paused
    }

    /// The line that says what to watch when learning opens, and its short form.
    pub fn what_to_watch(&self) -> (&'static str, &'static str) {
        if self.method.supervised() {
            (
                "★ is the candidate the demonstrations favour: watch whether it keeps the lead",
                "★ = the demonstrations' favourite: does it keep the lead?",
            )
        } else {
            (
                "▶ is the greedy pick: watch the worths sort themselves out as the robot fails and learns",
                "▶ = the greedy pick: watch the worths sort themselves out",
            )
        }
    }

    /// By priority: what does not fit the key bar is in `?`.
    pub(crate) const KEYS: [(&'static str, &'static str); 15] = [
        ("space", "pause"),
        ("e", "test"),
        ("+/-", "speed"),
        ("f", "fastest"),
        ("← →", "scrub"),
        ("[ ]", "leads"),
        ("< >", "rule"),
        ("v", "view"),
        ("s", "save"),
        ("m", "SFSL/FSL/SFSL-P"),
        ("n", "step"),
        ("o", "open saved"),
        ("b", "teleop"),
        ("?", "keys"),
        ("q", "quit"),
    ];

    pub(crate) const HELP: [&'static str; 13] = [
        "",
        "s saves the controller to controllers/ (exactly resumable when",
        "saved between episodes): sfsl train --controller FILE goes on,",
        "sfsl test --controller FILE tests it; o opens one to test.",
        "The rule panel is Fig. 10: one rule's 13 candidates ranked by",
        "their worth now; ▶ the greedy pick, ★ the supervisor's favourite,",
        "tried: updates so far, demo: Fig. 5's counts. Below, the history",
        "with the greedy and demonstrated lines bold. v: the 13-line chart.",
        "< > picks the rule. ← → scrub back and forth through the rule's history (the worths",
        "at any past step, a white line on the chart), end returns to now. An orange line marks",
        "where ★ lost the lead, a purple one where it took it back.",
        "Home goes to the first step kept, PgUp PgDn an episode back or on, [ ] to the lead change",
        "before or after; the list's header names the step shown.",
    ];

    /// The arena panel's title for a panel `width` wide: the method always, the rest by
    /// priority.
    fn title(&self, ctx: &RenderCtx, width: u16) -> String {
        let mut parts = vec![
            (3, "sfsl".to_string()),
            (1, "learning".to_string()),
            (0, self.method.label().to_string()),
            (2, ctx.ws.arena_label.clone()),
            (1, format!("seed {}", ctx.ws.seed)),
        ];
        if let Some(d) = self.demonstrations_named() {
            parts.push((2, d));
        }
        if let Some(c) = &ctx.ws.config_label {
            // "config X" where it fits beside the method, the bare file name where only
            // that does, dropped before the method where not even that does.
            let room = usize::from(width).saturating_sub(4);
            let method = self.method.label().chars().count() + 3;
            let long = format!("config {c}");
            let part = if method + long.chars().count() <= room {
                (0, long)
            } else if method + c.chars().count() <= room {
                (0, c.clone())
            } else {
                (1, c.clone())
            };
            parts.push(part);
        }
        fit_title(&parts, 3, width)
    }

    /// From 160 x 42 (the body): the arena with the failures of each episode (a chart with axes) and
    /// Table 1's rows below it; beside them the progress and the plotted rule's full
    /// ranked list above its history chart, the legend outside the plot.
    fn render_big(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        // The arena at its full 1 cm a column where the width allows, the side the rest.
        let arena_w = ctx.ws.arena.width.ceil() as u16 + 4;
        let side = area.width.saturating_sub(arena_w).max(BIG_SIDE);
        let (left, right) = split_side(area, side);
        let rows = crate::draw::Scale::fit(&ctx.ws.arena, left.width.saturating_sub(2), left.height)
            .map_or(left.height, |s| s.rows + 4);
        let arena_h = rows.min(left.height.saturating_sub(BIG_BOTTOM));
        let [arena, bottom] = Layout::vertical([Constraint::Length(arena_h), Constraint::Min(BIG_BOTTOM)]).areas(left);
        self.render_arena(ctx, arena, buf, self.title(ctx, arena.width));
        let [failures, table] =
            Layout::horizontal([Constraint::Min(30), Constraint::Length(TABLE_WIDTH)]).areas(bottom);
        self.failures_chart(ctx, failures, buf);
        self.table(ctx, table, buf);
        let [prog, rule] = Layout::vertical([Constraint::Length(9), Constraint::Min(8)]).areas(right);
        self.progress(ctx, prog, buf);
        self.render_rule(ctx, rule, buf, String::new(), true);
    }

    /// The failures of each learning episode so far, a bar an episode, with axes.
    fn failures_chart(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let lr = &self.learning;
        let early = ctx.ws.cfg.protocol.early_episodes;
        let first = self.learning.records().len().saturating_sub(self.episode_failures.items.len());
        let points: Vec<(f64, f64)> = self
            .episode_failures
            .items
            .iter()
            .enumerate()
            .map(|(k, &f)| ((first + k + 1) as f64, f64::from(f)))
            .collect();
        let xmin = (first + 1) as f64;
        let xmax = (first + points.len()).max(first + 2) as f64;
        let ymax = points.iter().map(|p| p.1).fold(1.0, f64::max);
        let block = Block::bordered().title(if area.width >= 38 {
            " failures (collisions) per episode "
        } else if area.width >= 26 {
            " failures (collisions) "
        } else {
            " failures "
        });
        let inner = block.inner(area);
        block.render(area, buf);
        let [counts, area] = Layout::vertical([Constraint::Length(1), Constraint::Min(3)]).areas(inner);
        let first_n = if counts.width >= 44 { format!("first {early} episodes") } else { format!("first {early}") };
        fit_line(
            kv(&[
                (if counts.width >= 44 { "this episode" } else { "now" }, lr.env().episode().failures.to_string()),
                ("total", lr.total_failures().to_string()),
                (&first_n, lr.early_failures().to_string()),
            ]),
            usize::from(counts.width).saturating_sub(1),
        )
        .render(counts, buf);
        let data = Dataset::default()
            .marker(Marker::HalfBlock)
            .graph_type(GraphType::Bar)
            .style(Style::new().fg(Color::Red))
            .data(&points);
        Chart::new(vec![data])
            .x_axis(Axis::default().bounds([xmin - 0.5, xmax + 0.5]).labels(vec![
                Line::raw(format!("{xmin:.0}")),
                Line::raw("episode"),
                // A column clear of the panel's border.
                Line::raw(format!("{xmax:.0} ")),
            ]))
            .y_axis(Axis::default().bounds([0.0, ymax]).labels(vec![Line::raw("0"), Line::raw(format!("{ymax:.0}"))]))
            .render(area, buf);
    }

    /// Table 1's columns for this run (the greedy test's once `e` ran on these worths)
    /// and the paper's two rows.
    fn table(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let lr = &self.learning;
        let p = &ctx.ws.cfg.protocol;
        let now = lr.agent().learning_steps();
        let tested = self.tested.as_ref().filter(|(at, _)| *at == now).map(|(_, t)| t);
        let line = |name: &str, c: [String; 6]| {
            format!(" {name:<11}{:>6}{:>6}{:>9}{:>5}{:>10}{:>8}", c[0], c[1], c[2], c[3], c[4], c[5])
        };
        let dash = || "-".to_string();
        let mut lines = vec![
            Line::from(Span::styled(
                line("", ["LDI", "FR1", "first 10", "FR2", "distance", "reached"].map(String::from)),
                LABEL,
            )),
            Line::from(Span::styled(
                line(
                    "this run",
                    [
                        if lr.done() { lr.ldi().to_string() } else { dash() },
                        lr.total_failures().to_string(),
                        if lr.records().len() >= p.early_episodes as usize {
                            lr.early_failures().to_string()
                        } else {
                            dash()
                        },
                        tested.map_or_else(dash, |t| t.failures.to_string()),
                        tested.and_then(|t| t.mean_distance_cm).map_or_else(dash, |d| format!("{d:.1}")),
                        tested.map_or_else(dash, |t| format!("{}/{}", t.reached, t.routes)),
                    ],
                ),
                Style::new().add_modifier(Modifier::BOLD),
            )),
        ];
        if let Some(t) = &self.teacher {
            lines.push(Line::from(line(
                "teacher",
                [
                    dash(),
                    dash(),
                    dash(),
                    t.failures.to_string(),
                    t.mean_distance_cm.map_or_else(dash, |d| format!("{d:.1}")),
                    format!("{}/{}", t.reached, t.routes),
                ],
            )));
        }
        for (name, r) in PAPER {
            let (ldi, fr1, fr2, dist) = (r.ldi, r.failure_rate_1, r.failure_rate_2, r.distance_cm);
            lines.push(Line::from(Span::styled(
                line(
                    &format!("paper {name}"),
                    [format!("{ldi}"), format!("{fr1}"), dash(), format!("{fr2}"), format!("{dist:.1}"), dash()],
                ),
                DIM,
            )));
        }
        let note = match (tested, lr.done()) {
            (Some(t), _) if self.teacher.is_some() => format!(
                "this run's test columns: the greedy test of these worths (e); teacher: the demonstrations alone. Learning {}",
                self.teacher.as_ref().map_or(String::new(), |d| verdict(t, d))
            ),
            (Some(_), _) => "this run's test columns: the greedy test of these worths (e); distance in cm".to_string(),
            (None, true) => "e runs the greedy test for FR2 and the distance (cm)".to_string(),
            (None, false) => "LDI once ten episodes in a row are failure-free; e tests for FR2".to_string(),
        };
        lines.push(Line::raw(""));
        lines.extend(wrap(&note, " ", DIM, usize::from(area.width).saturating_sub(3)));
        Paragraph::new(fit_panel(lines, area)).block(Block::bordered().title(" Table 1 ")).render(area, buf);
    }

    /// The demonstrations alone, tested as `e` tests (for Table 1's "teacher" row and
    /// the verdict after `e`).
    pub fn set_teacher(&mut self, summary: TestSummary) {
        self.teacher = Some(summary);
    }

    /// The demonstrations alone as a controller, when the method learns from them.
    pub fn teacher(&self) -> Option<&TestSummary> {
        self.teacher.as_ref()
    }

    /// The greedy test of the current worths ran (`e`): its summary for Table 1's row.
    pub fn set_tested(&mut self, summary: TestSummary) {
        self.tested = Some((self.learning.agent().learning_steps(), summary));
    }

    fn progress(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let cfg = &ctx.ws.cfg;
        let p = &cfg.protocol;
        let lr = &self.learning;
        let env = lr.env();
        let obs = env.observation();
        let g = obs.groups;
        let speed = self.pacing.label();
        let ldi = if let Some(k) = lr.stuck() {
            format!("- (stopped: no start and goal could be drawn for episode {k})")
        } else if lr.done() {
            format!(
                "{} (done: FR1 {}, first {} episodes {})",
                lr.ldi(),
                lr.total_failures(),
                p.early_episodes,
                lr.early_failures()
            )
        } else {
            "- (learning)".to_string()
        };
        let steps = lr.agent().learning_steps();
        // The agent's own rate (its configuration, its steps), "-" for one that does not learn.
        let alpha = lr.agent().learning_rate().map_or("-".to_string(), |a| format!("{a:.3}"));
        let mu = Controller::new(cfg).firing(obs).mu_of(self.rule);
        // Under 50 columns the same lines in short words.
        let narrow = area.width < 52;
        let mut lines = if narrow {
            vec![
                kv(&[
                    (
                        if area.width < 34 { "ep" } else { "episode" },
                        format!("{}/{}", lr.episode_number(), p.max_episodes),
                    ),
                    ("step", format!("{}/{}", env.episode().steps, p.max_steps)),
                ]),
                kv(&[
                    ("streak", format!("{} / {}", lr.streak(), p.success_streak)),
                    ("LDI", if lr.done() { lr.ldi().to_string() } else { "-".into() }),
                ]),
                kv(&[
                    ("L", format!("{:.0}", g.left)),
                    ("F", format!("{:.0}", g.front)),
                    ("R", format!("{:.0}", g.right)),
                    ("θ", signed_deg(obs.theta_deg)),
                ]),
                kv(&[
                    (obs.behaviour.as_str(), String::new()),
                    (&format!("rule {} μ", self.rule + 1), format!("{mu:.2}")),
                ]),
                kv(&[("steps", steps.to_string()), ("α", alpha.clone()), ("", speed.clone())]),
            ]
        } else {
            Vec::new()
        };
        if lines.is_empty() {
            lines = vec![
                kv(&[
                    ("episode", format!("{} / {}", lr.episode_number(), p.max_episodes)),
                    ("step", format!("{} / {}", env.episode().steps, p.max_steps)),
                ]),
                kv(&[("streak", format!("{} / {} failure-free episodes", lr.streak(), p.success_streak))]),
                kv(&[("LDI", ldi)]),
                kv(&[
                    ("behaviour", obs.behaviour.as_str().to_string()),
                    (&format!("rule {} μ", self.rule + 1), format!("{mu:.2}")),
                ]),
                kv(&[
                    ("S_left", format!("{:.0}", g.left)),
                    ("S_front", format!("{:.0}", g.front)),
                    ("S_right", format!("{:.0}", g.right)),
                    ("θ", signed_deg(obs.theta_deg)),
                ]),
                kv(&[("learning steps", steps.to_string()), ("α", alpha), ("speed", speed)]),
            ];
        }
        lines.push(Line::from(Span::styled(
            if let Some(r) = &self.resumed {
                // The file's name always (shortened from its left), then what it kept.
                let room = usize::from(area.width).saturating_sub(4 + "resumed from ".len()).max(2);
                let r = shorten_left(r, room);
                let mut parts = vec![(0, format!("resumed from {r}"))];
                if self.method.supervised() && self.pairs > 0 {
                    parts.push((1, format!("{} demonstration pairs", self.pairs)));
                } else if self.method.supervised() {
                    parts.push((1, "no ★: the file has no demonstration counts".to_string()));
                }
                if self.tries.counted_since_resume() {
                    parts.push((2, "tried counts from the resume on".to_string()));
                }
                fit_title(&parts, 0, area.width).trim_end().to_string()
            } else if self.method.supervised() {
                // The whole line where it fits; else the source's name shortened from its
                // left ("…training.csv"); else the count alone.
                let room = usize::from(area.width).saturating_sub(3);
                let long = format!(" demonstrations: {} pairs from {}", self.pairs, self.source_label);
                let head = format!(" {} demonstration pairs from ", self.pairs);
                let left = room.saturating_sub(head.chars().count());
                let brief = format!(" {} pairs from ", self.pairs);
                let brief_left = room.saturating_sub(brief.chars().count());
                if long.chars().count() <= room {
                    long
                } else if left >= file_name(&self.source_label).chars().count() {
                    format!("{head}{}", file_name(&self.source_label))
                } else if brief_left >= 8 {
                    // "12 pairs from …135835.csv": the count, then as much of the name as fits.
                    format!("{brief}{}", shorten_left(&file_name(&self.source_label), brief_left))
                } else {
                    format!(" {} demonstration pairs", self.pairs)
                }
            } else {
                format!(" demonstrations: not used ({})", self.method.about())
            },
            DIM,
        )));
        // A narrow panel keeps the badge whole by dropping the speed from it.
        let (mut badge, mut style) = self.badge(true);
        if badge.chars().count() + 2 > usize::from(area.width) {
            (badge, style) = self.badge(false);
        }
        let title = if usize::from(area.width) >= badge.chars().count() + 14 {
            Line::from(vec![Span::raw(" progress ·"), Span::styled(badge, style)])
        } else {
            Line::from(Span::styled(badge, style))
        };
        Paragraph::new(fit_panel(lines, area)).block(Block::bordered().title(title)).render(area, buf);
    }

    fn collisions(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let lr = &self.learning;
        // One name for one count: the failures of Table 1, which the robot meets as collisions.
        let block = Block::bordered().title(if area.width >= 30 { " failures (collisions) " } else { " failures " });
        let inner = block.inner(area);
        block.render(area, buf);
        let [a, b] = Layout::vertical([Constraint::Length(1), Constraint::Min(1)]).areas(inner);
        let early = ctx.ws.cfg.protocol.early_episodes;
        let (this, total, first) = if inner.width < 32 {
            ("now".to_string(), "all", format!("1-{early}"))
        } else if inner.width < 50 {
            ("now".to_string(), "total", format!("first {early}"))
        } else {
            ("this episode".to_string(), "total", format!("first {early} episodes"))
        };
        fit_line(
            kv(&[
                (&this, lr.env().episode().failures.to_string()),
                (total, lr.total_failures().to_string()),
                (&first, lr.early_failures().to_string()),
            ]),
            usize::from(a.width).saturating_sub(1),
        )
        .render(a, buf);
        let [label, bars] = Layout::horizontal([Constraint::Length(16), Constraint::Min(1)]).areas(b);
        let n = bars.width as usize;
        let data: Vec<u64> = self.episode_failures.items.iter().rev().take(n).rev().map(|&f| u64::from(f)).collect();
        let top = data.iter().copied().max().unwrap_or(0);
        // Which episodes the bars are, when the panel holds only the latest.
        let last = lr.ldi() as usize;
        let first = (last + 1).saturating_sub(data.len()).max(1);
        let which = if first <= 1 { " per episode".to_string() } else { format!(" ep {first}-{last}") };
        Paragraph::new(vec![
            Line::from(Span::styled(which, LABEL)),
            Line::from(Span::styled(format!(" (bar max {top})"), DIM)),
        ])
        .render(label, buf);
        Sparkline::default().data(&data).style(Style::new().fg(Color::Red)).render(bars, buf);
    }

    /// The plotted rule's panel of this run, its title starting with `prefix`; `full` lists
    /// every candidate and puts the chart's legend beside it (a big screen).
    pub fn render_rule(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer, prefix: String, full: bool) {
        let Some(w) = self.learning.agent().worths() else {
            Paragraph::new(Line::from(Span::styled(" this method has no worths to show", DIM)))
                .block(Block::bordered().title(format!(" {prefix}worths ")))
                .render(area, buf);
            return;
        };
        let mu = Controller::new(&ctx.ws.cfg).firing(self.learning.env().observation()).mu_of(self.rule);
        RuleView {
            rule: self.rule,
            worths: w,
            history: &self.history,
            tries: &self.tries,
            counts: self.method.supervised().then_some(&self.counts),
            mu,
            view: self.view,
            prefix,
            changes: &self.changes[self.rule],
            at: self.scrub,
            full,
        }
        .render(area, buf);
    }

    /// The run's arena panel (the robot, its trail, start and goal) with `title`.
    pub fn render_arena(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer, title: String) {
        let env = self.learning.env();
        LiveArena {
            title,
            env,
            flash: self.flash > 0,
            start: env.start().pos(),
            trail: &self.trail,
            cache: ctx.raster,
        }
        .render(area, buf);
    }

    /// The plotted rule and the view, set from outside (compare mode moves both runs).
    pub fn set_rule(&mut self, rule: usize, view: View) {
        self.rule = rule;
        self.view = view;
    }
}

impl Component for Learn {
    fn on_key(&mut self, k: KeyEvent, _cx: &mut EventCtx) -> Option<Action> {
        let confirming = std::mem::take(&mut self.confirm_switch);
        match k.code {
            KeyCode::Char('f') | KeyCode::Char('+') | KeyCode::Char('=') | KeyCode::Char('-') => {
                self.pacing.on_key(k.code);
                return Some(Action::Say(self.pacing.note()));
            }
            c if self.pacing.on_key(c) => {}
            KeyCode::Char('n') => {
                self.pacing.paused = true;
                self.advance(1, None);
            }
            KeyCode::Left => self.scrub(true),
            KeyCode::Right => self.scrub(false),
            KeyCode::End => self.set_now(),
            KeyCode::Home => self.scrub_to_start(),
            KeyCode::PageUp => self.scrub_episode(true),
            KeyCode::PageDown => self.scrub_episode(false),
            KeyCode::Char('[') => self.scrub_lead_change(true),
            KeyCode::Char(']') => self.scrub_lead_change(false),
            KeyCode::Char('<') | KeyCode::Char(',') => self.rule = (self.rule + 23) % 24,
            KeyCode::Char('>') | KeyCode::Char('.') => self.rule = (self.rule + 1) % 24,
            KeyCode::Char('v') => self.view = if self.view == View::Ranked { View::Chart } else { View::Ranked },
            KeyCode::Char('m') => {
                let next = super::init::next_method(self.method);
                let started = self.learning.agent().learning_steps() > 0 || !self.learning.records().is_empty();
                if started && !self.learning.done() && !confirming {
                    // A run in progress is not thrown away by one key.
                    self.confirm_switch = true;
                    return Some(Action::Say(format!(
                        "m again discards this run (episode {}) and starts {} afresh; any other key keeps it",
                        self.learning.episode_number(),
                        next.label()
                    )));
                }
                return Some(Action::RestartWith(next));
            }
            KeyCode::Char('e') => return Some(Action::RunTests),
            KeyCode::Char('s') => return Some(Action::SaveController),
            KeyCode::Char('o') => return Some(Action::OpenPicker),
            KeyCode::Char('b') | KeyCode::Backspace => return Some(Action::Teleop),
            _ => {}
        }
        None
    }

    /// Learns for this frame (a number of steps, or the time budget at "fastest").
    fn tick(&mut self, cx: &mut EventCtx) -> bool {
        let now = cx.now;
        let mut changed = false;
        if self.flash > 0 {
            self.flash -= 1;
            changed = true;
        }
        if !self.pacing.paused && !self.learning.done() {
            let n = self.pacing.steps();
            self.advance(n, Some(now + FAST_BUDGET));
            changed = true;
        }
        changed
    }

    fn render(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        if area.width >= BIG.0 && area.height >= BIG.1 {
            return self.render_big(ctx, area, buf);
        }
        let side = if area.width >= 140 { 62 } else { (area.width / 2).max(30) };
        let (left, right) = split_side(area, side);
        self.render_arena(ctx, left, buf, self.title(ctx, left.width));
        let prog_rows = if right.width < 52 { 8 } else { 9 };
        let [prog, coll, chart] =
            Layout::vertical([Constraint::Length(prog_rows), Constraint::Length(5), Constraint::Min(8)]).areas(right);
        self.progress(ctx, prog, buf);
        self.collisions(ctx, coll, buf);
        self.render_rule(ctx, chart, buf, String::new(), false);
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        &Self::KEYS
    }

    fn help(&self) -> &'static [&'static str] {
        &Self::HELP
    }
}

/// A path label's last component (the whole label when it has none).
pub(crate) fn file_name(label: &str) -> String {
    std::path::Path::new(label).file_name().map_or_else(|| label.to_string(), |f| f.to_string_lossy().into_owned())
}

/// Adds `at` to a rule's lead changes, the oldest dropped past [`CHANGES_KEPT`].
fn keep_change(changes: &mut Vec<LeadChange>, at: LeadChange) {
    if changes.len() == CHANGES_KEPT {
        changes.remove(0);
    }
    changes.push(at);
}

/// Notes where ★ lost or took back a rule's lead at `at` (its `lost` is set here), for
/// the rules with a favourite.
fn track_leads(
    w: &Worths,
    favourites: &[Option<usize>; N_RULES],
    leads: &mut [Option<bool>; N_RULES],
    changes: &mut [Vec<LeadChange>],
    at: LeadChange,
) {
    for i in 0..N_RULES {
        let Some(f) = favourites[i] else { continue };
        let now = fsl::first_best(w.rule(i)).0 == f;
        if leads[i].is_some_and(|was| was != now) {
            keep_change(&mut changes[i], LeadChange { lost: !now, ..at });
        }
        leads[i] = Some(now);
    }
}

/// Whether the learned controller `learned` is better than the teacher's `teacher` on the
/// same routes: more routes reached first, then fewer test failures.
pub fn verdict(learned: &TestSummary, teacher: &TestSummary) -> String {
    let how = match compared(learned, teacher) {
        std::cmp::Ordering::Greater => "beats the teacher",
        std::cmp::Ordering::Less => "falls short of the teacher",
        std::cmp::Ordering::Equal => "matches the teacher",
    };
    format!(
        "{how}: {}/{} routes with {} test failures against its {}/{} with {}",
        learned.reached, learned.routes, learned.failures, teacher.reached, teacher.routes, teacher.failures
    )
}

/// `learned` against `teacher`: more routes reached is better, then fewer test failures.
pub fn compared(learned: &TestSummary, teacher: &TestSummary) -> std::cmp::Ordering {
    learned.reached.cmp(&teacher.reached).then(teacher.failures.cmp(&learned.failures))
}
