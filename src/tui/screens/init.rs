//! The worth initialisation (Fig. 5): the counts c_ij per rule and candidate from the
//! demonstrations (the recording, or the `--demos` file), and the worths the chosen
//! method starts learning from.

use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::{Action, Ctx};
use crate::agent::{Agent, Method};
use crate::control::fuzzy::RULE_23;
use crate::experiment::initial_agent;
use crate::learn::{CANDIDATES, Supervision, Worths, fsl};
use crate::tui::widgets::{DIM, LABEL, worth};

/// Where the worth initialisation takes its demonstrations from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Recording,
    File,
}

/// The worth initialisation's result, shown before learning starts.
pub struct Init {
    source: Source,
    label: String,
    supervision: Supervision,
    method: Method,
    /// The agent learning would start from (its worths are shown).
    start: Box<dyn Agent>,
}

impl Init {
    /// Fig. 5 on the demonstrations of `source` (`label` names them), and `method`'s start
    /// with the learning run's seed, exactly as a batch run with that seed starts.
    pub fn new(ctx: &Ctx, source: Source, label: String, supervision: Supervision, method: Method) -> Init {
        let start = initial_agent(method, &supervision, &ctx.ws.cfg, ctx.ws.seed);
        Init { source, label, supervision, method, start }
    }

    pub fn source(&self) -> Source {
        self.source
    }

    pub fn label(&self) -> &str {
        &self.label
    }

    pub fn method(&self) -> Method {
        self.method
    }

    pub fn supervision(&self) -> &Supervision {
        &self.supervision
    }

    /// The worths learning starts from (zeros for agents without worths).
    pub fn worths(&self) -> Worths {
        self.start.worths().cloned().unwrap_or_default()
    }

    pub fn on_key(&mut self, k: KeyEvent) -> Option<Action> {
        match k.code {
            KeyCode::Enter | KeyCode::Char('l') => Some(Action::StartLearning),
            KeyCode::Char('m') => Some(Action::Init { method: next_method(self.method), source: self.source }),
            KeyCode::Char('d') => {
                let other = if self.source == Source::File { Source::Recording } else { Source::File };
                Some(Action::Init { method: self.method, source: other })
            }
            KeyCode::Char('b') | KeyCode::Backspace => Some(Action::Teleop),
            _ => None,
        }
    }

    pub const KEYS: [(&'static str, &'static str); 6] = [
        ("enter", "start learning"),
        ("m", "SFSL/FSL/SFSL-P"),
        ("d", "demo source"),
        ("b", "back to teleop"),
        ("?", "keys"),
        ("q", "quit"),
    ];

    pub const HELP: [&'static str; 3] = [
        "",
        "Counts c_ij of Fig. 5 per rule and candidate;",
        "the learner starts from the worths of the method shown.",
    ];

    pub fn render(&self, area: Rect, buf: &mut Buffer) {
        let src = if self.source == Source::Recording { "this recording" } else { "file" };
        let title = format!(
            " worth initialisation (Fig. 5) · {} · {} · {} pairs from {} ({src}) ",
            self.method.label(),
            self.method.about(),
            self.supervision.pairs.len(),
            self.label
        );
        let block = Block::bordered().title(title);
        let inner = block.inner(area);
        block.render(area, buf);
        let w = self.worths();
        let counts = &self.supervision.counts;
        let mut lines = Vec::new();
        let mut head = vec![Span::styled(format!("{:>4} {:<11}{:>6} ", "rule", "θ F R L", "Σc"), LABEL)];
        for o in CANDIDATES {
            head.push(Span::styled(format!("{o:>5}"), LABEL));
        }
        head.push(Span::styled("   start (greedy, worth)", LABEL));
        lines.push(Line::from(head));
        let max = counts.0.iter().flatten().copied().max().unwrap_or(1).max(1);
        for rule in 0..24 {
            let c = &counts.0[rule];
            let total: u32 = c.iter().sum();
            let t = ["Neg ", "Zero", "Pos "][rule / 8];
            let nf = |b: usize| if b == 1 { 'N' } else { 'F' };
            let desc = format!("{t} {} {} {}", nf((rule >> 2) & 1), nf((rule >> 1) & 1), nf(rule & 1));
            let style = if rule == RULE_23 { Style::new().add_modifier(Modifier::BOLD) } else { Style::new() };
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
                spans.push(Span::raw(format!("   {:>4.0}° {}", CANDIDATES[best], worth(bw))));
            }
            lines.push(Line::from(spans));
        }
        lines.push(Line::raw(""));
        if self.supervision.pairs.is_empty() && self.method.supervised() {
            lines.push(Line::from(Span::styled(
                format!(
                    " No demonstration pairs (avoid rows) here: {} has nothing to learn from. m: FSL.",
                    self.method.label()
                ),
                Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
            )));
        }
        lines.push(Line::from(Span::styled(
            "Counts per rule (rows) and candidate action (columns); rule 23 (bold) is Fig. 10's. Enter starts learning.",
            DIM,
        )));
        Paragraph::new(lines).render(inner, buf);
    }
}

/// `m` cycles the methods worth watching side by side.
pub fn next_method(m: Method) -> Method {
    if m == Method::SFSL {
        Method::FSL
    } else if m == Method::FSL {
        Method::SFSL_P
    } else {
        Method::SFSL
    }
}
