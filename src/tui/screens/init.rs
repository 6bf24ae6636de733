//! The worth initialisation (Fig. 5): the counts c_ij per rule and candidate from the
//! demonstrations (the recording, or the `--demos` file), and the worths the chosen
//! method starts learning from.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};
use std::cell::Cell;

use super::{Action, Component, EventCtx, RenderCtx, Source};
use crate::agent::{Agent, Method};
use crate::control::fuzzy::{INPUTS, N_INPUTS, N_RULES, term_name};
use crate::experiment::initial_agent;
use crate::learn::fsl::{CANDIDATES, Worths};
use crate::learn::{Supervision, fsl};
use crate::tui::widgets::{DIM, LABEL, fit_title, worth, worth_short};

/// The worth initialisation's result, shown before learning starts.
pub struct Init {
    source: Source,
    label: String,
    supervision: Supervision,
    method: Method,
    /// The agent learning would start from (its worths are shown).
    start: Box<dyn Agent>,
    /// The rule shown bold, and scrolled to: the plotted rule of the learning screen.
    focus: usize,
    /// The first rule row shown, once the user scrolls (until then, around `focus`).
    top: Option<usize>,
    /// How many rule rows the last frame had room for.
    rows_shown: Cell<usize>,
}

impl Init {
    /// Fig. 5 on the demonstrations of `source` (`label` names them), and `method`'s start
    /// with the learning run's seed, exactly as a batch run with that seed starts.
    pub fn new(
        ctx: &RenderCtx,
        source: Source,
        label: String,
        supervision: Supervision,
        method: Method,
        focus: usize,
    ) -> Init {
        let start = initial_agent(method, &supervision, &ctx.ws.cfg, ctx.ws.seed);
        Init { source, label, supervision, method, start, focus, top: None, rows_shown: Cell::new(24) }
    }

    /// Where the demonstrations came from.
    pub fn source(&self) -> Source {
        self.source
    }

    /// How they are named on screen.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The method whose start is shown.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The demonstrations' counts and fit.
    pub fn supervision(&self) -> &Supervision {
        &self.supervision
    }

    /// The worths learning starts from (zeros for agents without worths).
    pub fn worths(&self) -> Worths {
        self.start.worths().cloned().unwrap_or_default()
    }

    pub(crate) const KEYS: [(&'static str, &'static str); 9] = [
        ("enter", "start learning"),
        ("m", "SFSL/FSL/SFSL-P"),
        ("c", "compare two"),
        ("d", "demo source"),
        ("< >", "rule"),
        ("↑ ↓", "scroll"),
        ("b", "back to teleop"),
        ("?", "keys"),
        ("q", "quit"),
    ];

    pub(crate) const HELP: [&'static str; 3] = [
        "",
        "Counts c_ij of Fig. 5 per rule and candidate;",
        "the learner starts from the worths of the method shown.",
    ];
}

impl Component for Init {
    fn on_key(&mut self, k: KeyEvent, _cx: &mut EventCtx) -> Option<Action> {
        match k.code {
            KeyCode::Enter | KeyCode::Char('l') => Some(Action::StartLearning),
            KeyCode::Char('m') => Some(Action::Init { method: next_method(self.method), source: self.source }),
            KeyCode::Char('d') => {
                let other = if self.source == Source::File { Source::Recording } else { Source::File };
                Some(Action::ChooseSource { method: self.method, source: other })
            }
            KeyCode::Char('b') | KeyCode::Backspace => Some(Action::Teleop),
            KeyCode::Char('c') => Some(Action::Compare),
            // The plotted rule: bold here, detailed beside the table on a wide screen, and
            // the one learning plots.
            KeyCode::Char('<') | KeyCode::Char(',') => {
                self.focus = (self.focus + N_RULES - 1) % N_RULES;
                self.top = None;
                None
            }
            KeyCode::Char('>') | KeyCode::Char('.') => {
                self.focus = (self.focus + 1) % N_RULES;
                self.top = None;
                None
            }
            KeyCode::Up | KeyCode::Down | KeyCode::PageUp | KeyCode::PageDown => {
                let room = self.rows_shown.get().max(1);
                let top =
                    self.top.unwrap_or_else(|| self.focus.saturating_sub(room / 2)).min(24usize.saturating_sub(room));
                let step = if matches!(k.code, KeyCode::PageUp | KeyCode::PageDown) { room } else { 1 };
                let down = matches!(k.code, KeyCode::Down | KeyCode::PageDown);
                let top = if down { top + step } else { top.saturating_sub(step) };
                self.top = Some(top.min(24usize.saturating_sub(room)));
                None
            }
            _ => None,
        }
    }

    fn render(&self, _ctx: &RenderCtx, area: Rect, buf: &mut Buffer) {
        // A wide screen: the table at its width and the plotted rule's detail beside it.
        let area = if area.width >= WIDE {
            let (table, side) = crate::tui::widgets::split_side(area, area.width - TABLE_COLUMNS);
            self.detail(side, buf);
            table
        } else {
            area
        };
        let src = if self.source == Source::Recording { "this recording" } else { "file" };
        let parts = [
            (1, "worth initialisation (Fig. 5)".to_string()),
            (0, self.method.label().to_string()),
            (2, self.method.about().to_string()),
            (0, format!("{} pairs from {} ({src})", self.supervision.pairs.len(), self.label)),
        ];
        let title = fit_title(&parts, 3, area.width);
        let block = Block::bordered().title(title);
        let inner = block.inner(area);
        block.render(area, buf);
        let w = self.worths();
        let counts = &self.supervision.counts;
        // Narrow terminals get narrower columns: the whole table still fits 80 columns;
        // under 77 (60 x 20) the cells are each rule's shares in per cent (two digits and
        // a space) and the start its greedy pick alone, so the 30°, 45° and start columns
        // stay on screen.
        let wide = inner.width >= 110;
        let compact = inner.width < COMPACT_BELOW;
        let col = if wide {
            5
        } else if compact {
            3
        } else {
            4
        };
        let letters: Vec<&str> = INPUTS.iter().map(|i| i.letter).collect();
        let mut head = if wide {
            vec![Span::styled(format!("{:>4} {:<11}{:>6} ", "rule", letters.join(" "), "Σc"), LABEL)]
        } else {
            vec![Span::styled(format!("{:>2} {:<4}{:>5} ", "#", letters.concat(), "Σc"), LABEL)]
        };
        // Compact: the angles' sizes under a line giving their sides (a three-column "-45"
        // would run into the next).
        for o in CANDIDATES {
            let o = if compact { o.abs() } else { o };
            head.push(Span::styled(format!("{o:>col$}"), LABEL));
        }
        let sides = compact.then(|| {
            let lead = 2 + 1 + 4 + 5 + 1;
            Line::from(Span::styled(
                format!("{:lead$}{:<18}{:>21}", "", "← left (−)", "right (+) →", lead = lead),
                LABEL,
            ))
        });
        head.push(Span::styled(
            if wide {
                "   start (greedy, worth)"
            } else if compact {
                " pick"
            } else {
                " start"
            },
            LABEL,
        ));
        let max = counts.0.iter().flatten().copied().max().unwrap_or(1).max(1);
        let mut rows = Vec::new();
        for rule in 0..N_RULES {
            let c = &counts.0[rule];
            let total: u32 = c.iter().sum();
            let style = if rule == self.focus { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
            // Wide: the first input's term in full ("Pos "), the others' first letters.
            let terms: Vec<&str> = (0..N_INPUTS).map(|k| term_name(rule, k)).collect();
            let mut spans = if wide {
                let rest: Vec<&str> = terms[1..].iter().map(|t| &t[..1]).collect();
                let label = format!("{:<4} {}", terms[0], rest.join(" "));
                vec![Span::styled(format!("{:>4} {:<11}{:>6} ", rule + 1, label, total), style)]
            } else {
                let label: String = terms.iter().map(|t| &t[..1]).collect();
                vec![Span::styled(format!("{:>2} {label}{:>5} ", rule + 1, total), style)]
            };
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
                let text = if v == 0 {
                    "·".to_string()
                } else if compact {
                    // The share of the rule's pairs, "all" where it has every one.
                    match (u64::from(v) * 100 + u64::from(total) / 2) / u64::from(total) {
                        100 => "all".to_string(),
                        p => p.max(1).to_string(),
                    }
                } else {
                    v.to_string()
                };
                spans.push(Span::styled(format!("{text:>col$}"), heat));
            }
            let (best, bw) = fsl::first_best(&w.0[rule]);
            // Where every worth ties (FSL's zeros) there is no greedy candidate to name.
            let pick = if w.0[rule].iter().all(|&x| x == bw) {
                "tie".to_string()
            } else {
                format!("{:.0}{}", CANDIDATES[best], if wide { "°" } else { "" })
            };
            if total > 0 || bw != 0.0 {
                spans.push(Span::raw(if wide {
                    format!("   {pick:>5} {}", worth(bw))
                } else if compact {
                    format!(" {pick:>4}")
                } else {
                    format!(" {pick:>3} {:>7}", worth_short(bw))
                }));
            }
            rows.push(Line::from(spans));
        }
        let mut foot = Vec::new();
        let foot_width = usize::from(inner.width).saturating_sub(1);
        if self.supervision.pairs.is_empty() && self.method.supervised() {
            foot.extend(crate::tui::widgets::wrap(
                &format!(
                    "No demonstration pairs (avoid rows) here: {} has nothing to learn from. m: FSL.",
                    self.method.label()
                ),
                " ",
                Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
                foot_width,
            ));
        }
        // Where demonstrations cannot help: rules without a pair, and rules whose pairs all
        // chose one angle (they teach that angle and nothing of the rest).
        if self.method.supervised() && !self.supervision.pairs.is_empty() {
            let counts = &self.supervision.counts.0;
            let list = |v: Vec<usize>| v.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(", ");
            let none: Vec<usize> = (0..counts.len()).filter(|&i| counts[i].iter().all(|&c| c == 0)).collect();
            let one: Vec<usize> = (0..counts.len())
                .filter(|&i| counts[i].iter().sum::<u32>() > 1 && counts[i].iter().filter(|&&c| c > 0).count() == 1)
                .collect();
            let warn = Style::new().fg(Color::Yellow);
            for (rules, what) in
                [(none, "without a pair (demonstrations cannot help there)"), (one, "whose pairs all chose one angle")]
            {
                if !rules.is_empty() {
                    let text = format!("{} {what}: {}", crate::error::count(rules.len() as u64, "rule"), list(rules));
                    foot.extend(crate::tui::widgets::wrap(&text, " ", warn, foot_width));
                }
            }
        }
        foot.extend(crate::tui::widgets::wrap(
            &if wide {
                format!(
                    "Counts per rule (rows) and candidate action (columns); rule {} (bold) is the plotted one. Enter starts learning.",
                    self.focus + 1
                )
            } else if compact {
                format!(
                    "Fig. 5's counts as % of each rule's Σc; pick: the greedy start. Rule {} (bold) is plotted. Enter: learn.",
                    self.focus + 1
                )
            } else {
                format!("Fig. 5's counts; rule {} (bold) is the plotted one. Enter: learn.", self.focus + 1)
            },
            "",
            DIM,
            foot_width,
        ));
        // The rows that fit between the header and the footer, scrolled to the plotted
        // rule unless the user scrolled.
        let room = usize::from(inner.height).saturating_sub(2 + usize::from(sides.is_some()) + foot.len()).max(1);
        self.rows_shown.set(room);
        let top = self.top.unwrap_or_else(|| self.focus.saturating_sub(room / 2)).min(24usize.saturating_sub(room));
        let mut lines: Vec<Line> = sides.into_iter().collect();
        lines.push(Line::from(head));
        lines.extend(rows.into_iter().skip(top).take(room));
        if room < 24 {
            lines.push(Line::from(Span::styled(
                format!(" rules {}-{} of 24 (↑ ↓ scroll)", top + 1, (top + room).min(24)),
                DIM,
            )));
        } else {
            lines.push(Line::raw(""));
        }
        lines.extend(foot);
        // A wide screen's spare rows: the start worths themselves under the counts (what
        // Fig. 5's counts become), as many rules as fit around the plotted one, each
        // rule's greedy pick bold.
        let spare = usize::from(inner.height).saturating_sub(lines.len() + 2);
        if wide && room >= N_RULES && spare >= 6 {
            let shown = spare.min(N_RULES);
            let shown = if shown < N_RULES { shown - 1 } else { shown };
            let first = self.focus.saturating_sub(shown / 2).min(N_RULES - shown);
            lines.push(Line::raw(""));
            let mut head = vec![Span::styled(format!("{:>4} {:<17} ", "rule", "start worths"), LABEL)];
            head.extend(CANDIDATES.iter().map(|o| Span::styled(format!("{o:>WORTH_COL$}"), LABEL)));
            lines.push(Line::from(head));
            for (rule, row) in w.0.iter().enumerate().skip(first).take(shown) {
                let (best, bw) = fsl::first_best(row);
                let tie = row.iter().all(|&x| x == bw);
                let style = if rule == self.focus { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
                let mut spans = vec![Span::styled(format!("{:>4} {:<17} ", rule + 1, ""), style)];
                for (j, &v) in row.iter().enumerate() {
                    let st = if v == 0.0 {
                        DIM
                    } else if j == best && !tie {
                        Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD)
                    } else {
                        style
                    };
                    spans.push(Span::styled(format!("{:>WORTH_COL$}", worth_cell(v)), st));
                }
                lines.push(Line::from(spans));
            }
            if shown < N_RULES {
                lines.push(Line::from(Span::styled(
                    format!(
                        " start worths of rules {}-{} of 24 (< > moves the plotted rule)",
                        first + 1,
                        first + shown
                    ),
                    DIM,
                )));
            }
        }
        Paragraph::new(lines).render(inner, buf);
    }

    fn keys(&self) -> &'static [(&'static str, &'static str)] {
        &Self::KEYS
    }

    fn help(&self) -> &'static [&'static str] {
        &Self::HELP
    }
}

/// The start worths' columns: a cell of five and a space.
const WORTH_COL: usize = 6;

/// A start worth in five columns: "·" for 0, one digit and the exponent below 0.01
/// ("+5e-3"), three decimals without the leading zero below 1 ("+.019", "-.500"), fewer
/// above ("+1.00", "+12.5").
fn worth_cell(v: f64) -> String {
    if v == 0.0 {
        return "·".into();
    }
    let a = v.abs();
    if a < 0.0095 {
        format!("{v:+.0e}")
    } else if a < 0.9995 {
        format!("{v:+.3}").replacen("0.", ".", 1)
    } else if a < 9.995 {
        format!("{v:+.2}")
    } else if a < 99.95 {
        format!("{v:+.1}")
    } else {
        format!("{v:+.0e}")
    }
}

/// Below this inner width the table's cells are shares in per cent (its 4-column form
/// needs 77).
const COMPACT_BELOW: u16 = 77;
/// From this width the plotted rule's detail stands beside the table.
const WIDE: u16 = 160;
/// The table's columns on a wide screen (its wide form and the border).
const TABLE_COLUMNS: u16 = 116;

impl Init {
    /// The plotted rule in Fig. 5's terms: each candidate's count, bar and starting worth,
    /// ★ the most chosen and ▶ the greedy pick at the start.
    fn detail(&self, area: Rect, buf: &mut Buffer) {
        let rule = self.focus;
        let c = &self.supervision.counts.0[rule];
        let total: u32 = c.iter().sum();
        let w = self.worths();
        let row = &w.0[rule];
        let (greedy, _) = fsl::first_best(row);
        let fav = crate::tui::rule_view::favourite_of(c);
        let most = c.iter().copied().max().unwrap_or(0).max(1);
        let width = usize::from(area.width).saturating_sub(3);
        let bar_w = width.saturating_sub(30).min(30);
        let mut lines = crate::tui::widgets::wrap(
            &format!("{} (< > another rule)", crate::control::fuzzy::describe_rule(rule)),
            " ",
            Style::new().add_modifier(Modifier::BOLD),
            width,
        );
        lines.extend(crate::tui::widgets::wrap(
            &format!(
                "{} here; {} starts from these worths",
                crate::error::count(u64::from(total), "pair"),
                self.method.label()
            ),
            " ",
            DIM,
            width,
        ));
        lines.push(Line::raw(""));
        lines.push(Line::from(Span::styled(
            format!(" {:<9}{:<w$} {:>5} {:>10}", "angle", "", "count", "start", w = bar_w),
            LABEL,
        )));
        for (j, &v) in c.iter().enumerate() {
            let mark = match (j == greedy, Some(j) == fav) {
                (true, true) => "▶★",
                (true, false) => "▶ ",
                (false, true) => " ★",
                (false, false) => "  ",
            };
            let filled = (f64::from(v) / f64::from(most) * bar_w as f64).round() as usize;
            let style =
                if j == greedy || Some(j) == fav { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
            lines.push(Line::from(vec![
                Span::styled(format!(" {:>4}° {mark} ", CANDIDATES[j]), style),
                Span::styled(format!("{:<w$}", "█".repeat(filled), w = bar_w), Style::new().fg(Color::Yellow)),
                Span::styled(format!(" {v:>5} {:>10}", worth(row[j])), style),
            ]));
        }
        lines.push(Line::raw(""));
        let said = if !self.method.supervised() {
            format!("{} does not start from the demonstrations: {}.", self.method.label(), self.method.about())
        } else if total == 0 {
            "No pair fell in this rule: its worths start as FSL's, and the demonstrations cannot help here.".to_string()
        } else if fav == Some(greedy) {
            "▶ is ★ at the start: the greedy pick is the demonstrations' favourite. Learning shows whether it keeps the lead.".to_string()
        } else {
            "▶ differs from ★ at the start (the method's start is not Eq. 8's counts alone).".to_string()
        };
        lines.extend(crate::tui::widgets::wrap(&said, " ", DIM, width));
        let covered = self.supervision.counts.0.iter().filter(|r| r.iter().any(|&v| v > 0)).count();
        lines.push(Line::raw(""));
        lines.extend(crate::tui::widgets::wrap(
            &format!("{covered} of {N_RULES} rules have a pair; the table's bold row is this rule."),
            " ",
            DIM,
            width,
        ));
        let title = fit_title(&[(0, format!("rule {}", rule + 1)), (1, "Fig. 5 and Eq. 8".to_string())], 0, area.width);
        Paragraph::new(crate::tui::widgets::fit_panel(lines, area))
            .block(Block::bordered().title(title))
            .render(area, buf);
    }

    /// The plotted rule (bold, and the one learning plots).
    pub fn focus(&self) -> usize {
        self.focus
    }
}

/// What `m` goes through, in order: the paper's SFSL and FSL, SFSL-P, then the methods
/// of the teaching round (SFSL-R first, `docs/model.md`); a method not in the list goes
/// to SFSL.
pub const METHOD_CYCLE: [&str; 9] =
    ["sfsl", "fsl", "sfsl-p", "sfsl-return", "sfsl-pass", "sfsl-outcome", "sfsl-margin", "sfsl-guide", "sfsl-bias"];

/// The method after `m` in [`METHOD_CYCLE`].
pub fn next_method(m: Method) -> Method {
    let at = METHOD_CYCLE.iter().position(|n| *n == m.name());
    let next = at.map_or(METHOD_CYCLE[0], |k| METHOD_CYCLE[(k + 1) % METHOD_CYCLE.len()]);
    next.parse().unwrap_or(Method::SFSL)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_worth_cell_is_five_columns() {
        for (v, s) in [
            (0.0, "·"),
            (5.2e-3, "+5e-3"),
            (-4.2e-4, "-4e-4"),
            (0.019, "+.019"),
            (-0.5, "-.500"),
            (1.0, "+1.00"),
            (12.5, "+12.5"),
        ] {
            assert_eq!(super::worth_cell(v), s);
        }
        for v in [1e-9, 0.0094, -0.9996, 9.99, -99.9, 1234.5, -3e4] {
            assert!(super::worth_cell(v).chars().count() <= 5, "{v}: {}", super::worth_cell(v));
        }
    }
}
