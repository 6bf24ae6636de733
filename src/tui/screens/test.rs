//! The greedy test (Section 5's test phase) of the learned worths on every route of
//! every test arena: the same [`run_tests`](crate::experiment::run_tests) as the batch,
//! the paths drawn per arena and the route table beside them.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::{Action, Component, EventCtx, RenderCtx};
use crate::agent::Method;
use crate::draw::{PathLayer, Scene};
use crate::experiment::{RouteResult, TestSummary};
use crate::tui::arena_view::{ArenaView, GOAL, START, TRAIL};
use crate::tui::widgets::{LABEL, fit_title, kv, split_side};

/// The test screen's state.
#[derive(Debug, Clone)]
pub struct Test {
    method: Method,
    results: Vec<RouteResult>,
    arena_index: usize,
    /// Learning had ended when the test ran.
    after_learning: bool,
    /// The controller file tested, when one was opened (else the learning run's).
    from: Option<String>,
}

impl Test {
    pub fn new(method: Method, results: Vec<RouteResult>, after_learning: bool) -> Test {
        Test { method, results, arena_index: 0, after_learning, from: None }
    }

    /// The test of the controller file `from`.
    pub fn of_file(method: Method, results: Vec<RouteResult>, after_learning: bool, from: String) -> Test {
        Test { from: Some(from), ..Test::new(method, results, after_learning) }
    }

    pub fn results(&self) -> &[RouteResult] {
        &self.results
    }

    pub(crate) const KEYS: [(&'static str, &'static str); 6] =
        [("tab", "next arena"), ("e", "test again"), ("o", "open saved"), ("b", "back"), ("?", "keys"), ("q", "quit")];

    pub(crate) const HELP: [&'static str; 4] = [
        "",
        "Greedy policy, no learning, on each test route.",
        "o opens a saved controller of controllers/ and tests it with its",
        "own seed: the numbers of sfsl test --controller FILE.",
    ];
}

impl Component for Test {
    fn on_key(&mut self, k: KeyEvent, cx: &mut EventCtx) -> Option<Action> {
        let arenas = cx.ctx.ws.tests.len();
        match k.code {
            KeyCode::Tab | KeyCode::Right | KeyCode::Left => {
                let n = arenas.max(1);
                self.arena_index =
                    if k.code == KeyCode::Left { (self.arena_index + n - 1) % n } else { (self.arena_index + 1) % n };
                None
            }
            KeyCode::Char('e') if self.from.is_none() => Some(Action::RunTests),
            KeyCode::Char('o') => Some(Action::OpenPicker),
            KeyCode::Char('b') | KeyCode::Backspace | KeyCode::Enter => Some(Action::Learn),
            _ => None,
        }
    }

    fn render(&self, ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        let tests = &ctx.ws.tests;
        let (left, right) = split_side(area, 52);
        let ai = self.arena_index.min(tests.len().saturating_sub(1));
        let arena = &tests[ai];
        let when = match &self.from {
            Some(f) => f.clone(),
            None if self.after_learning => "after learning".to_string(),
            None => "learning not finished".to_string(),
        };
        let parts = [
            (3, "sfsl".to_string()),
            (1, "greedy test".to_string()),
            (0, self.method.label().to_string()),
            (0, format!("{} ({}/{})", arena.name, ai + 1, tests.len())),
            (2, when),
        ];
        let title = fit_title(&parts, 3, left.width);
        let block = Block::bordered().title(title);
        let inner = block.inner(left);
        block.render(left, buf);
        let mine: Vec<&RouteResult> = self.results.iter().filter(|r| r.arena_index == ai).collect();
        let glyphs = ['.', ',', ':', ';'];
        let layers: Vec<PathLayer> = mine
            .iter()
            .enumerate()
            .map(|(k, r)| PathLayer { points: &r.path, glyph: glyphs[k % glyphs.len()] })
            .collect();
        let styles: Vec<Style> =
            (0..layers.len()).map(|k| if k % 2 == 0 { TRAIL } else { Style::new().fg(Color::Magenta) }).collect();
        let goals: Vec<[f64; 2]> = arena.routes.iter().map(|r| r.goal).collect();
        let starts: Vec<[f64; 2]> = arena.routes.iter().map(|r| r.start).collect();
        let mut none = std::iter::empty();
        let scene = Scene {
            arena,
            cache: ctx.raster,
            robot: None,
            percept: None,
            goal: None,
            start: None,
            trail: &mut none,
            paths: &layers,
            starts: &starts,
            goals: &goals,
            numbered: true,
        };
        ArenaView { scene, flash: false, path_styles: &styles }.render(inner, buf);
        // The arena column as wide as the longest name (at least 8); the steps and the long
        // headings need 41 more columns, the short ones 23 (plus the borders); narrower,
        // the units go and a long name is cut to its last 6 characters ("test-1" of
        // "scale-test-1": the start would not tell the arenas apart).
        let aw = self.results.iter().map(|r| r.arena.chars().count()).max().unwrap_or(0).max(8);
        let narrow = usize::from(right.width) < aw + 43;
        let tiny = usize::from(right.width) < aw + 25;
        let head = if tiny {
            // A column between "ok" and "fail" ("okfail" ran together).
            format!(" {:<7}{:>2}{:>4}{:>5}{:>7}", "arena", "#", "ok", "fail", "cm")
        } else if narrow {
            format!(" {:<aw$}{:>2}{:>4}{:>5}{:>11}", "arena", "#", "ok", "fail", "distance")
        } else {
            format!(" {:<aw$}{:>6}{:>8}{:>9}{:>6}{:>11}", "arena", "route", "reached", "failures", "steps", "distance")
        };
        let mut lines = vec![Line::from(Span::styled(head, LABEL))];
        for r in &self.results {
            let st = if r.arena_index == ai { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
            let ok = if r.reached { "yes" } else { "no" };
            let row = if tiny {
                let n = r.arena.chars().count();
                let name: String = r.arena.chars().skip(n.saturating_sub(6)).collect();
                format!(" {name:<7}{:>2}{:>4}{:>5}{:>7.1}", r.route + 1, ok, r.failures, r.distance_cm)
            } else if narrow {
                format!(" {:<aw$}{:>2}{:>4}{:>5}{:>8.1} cm", r.arena, r.route + 1, ok, r.failures, r.distance_cm)
            } else {
                format!(
                    " {:<aw$}{:>6}{:>8}{:>9}{:>6}{:>8.1} cm",
                    r.arena,
                    r.route + 1,
                    ok,
                    r.failures,
                    r.steps,
                    r.distance_cm
                )
            };
            lines.push(Line::from(Span::styled(row, st)));
        }
        let t = TestSummary::of(&self.results);
        lines.push(Line::raw(""));
        lines.push(kv(&[(if tiny { "FR2" } else { "Failure Rate 2" }, t.failures.to_string())]));
        lines.push(kv(&[("reached", format!("{} / {}", t.reached, t.routes))]));
        if let Some(d) = t.mean_distance_cm {
            lines.push(kv(&[("Avg. Distance", format!("{d:.1} cm"))]));
        }
        lines.push(Line::raw(""));
        lines.push(Line::from(vec![
            Span::styled(" S1", START),
            Span::raw(" "),
            Span::styled("G1", GOAL),
            Span::raw(if tiny { " route 1" } else { " route 1's start and goal" }),
        ]));
        lines.push(Line::from(vec![
            Span::styled(" . , : ;", TRAIL),
            Span::raw(if tiny { " routes' paths" } else { " paths of routes 1, 2, 3, 4" }),
        ]));
        Paragraph::new(crate::tui::widgets::fit_panel(lines, right))
            .block(Block::bordered().title(" routes "))
            .render(right, buf);
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        &Self::KEYS
    }

    fn help(&self) -> &'static [&'static str] {
        &Self::HELP
    }
}
