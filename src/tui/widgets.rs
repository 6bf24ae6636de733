//! What the screens share: styles, the key line, label-value lines, and the live arena
//! panel (teleop and learning).

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Widget};

use super::arena_view::{ArenaView, RasterCache};
use super::history::Bounded;
use crate::task::Env;

pub const KEY: Style = Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD);
pub const DIM: Style = Style::new().fg(Color::DarkGray);
pub const LABEL: Style = Style::new().fg(Color::Gray);

/// A screen's keys as one line: key in colour, then what it does.
pub fn keys_line(keys: &[(&str, &str)]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, what) in keys {
        spans.push(Span::styled(k.to_string(), KEY));
        spans.push(Span::raw(format!(" {what}  ")));
    }
    Line::from(spans)
}

/// Labels and bold values on one line.
pub fn kv(items: &[(&str, String)]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, v) in items {
        spans.push(Span::styled(format!("{k} "), LABEL));
        spans.push(Span::styled(v.clone(), Style::new().add_modifier(Modifier::BOLD)));
        spans.push(Span::raw("   "));
    }
    Line::from(spans)
}

/// A signed angle in whole degrees, never "-0°".
pub fn signed_deg(v: f64) -> String {
    let r = v.round();
    format!("{:+.0}°", if r == 0.0 { 0.0 } else { r })
}

/// A worth with four significant digits: Eq. 8's worths are thousandths.
pub fn worth(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if v.abs() >= 0.01 {
        format!("{v:+.3}")
    } else {
        format!("{v:+.2e}")
    }
}

/// The area split into a main part and a side panel of at most `side` columns.
pub fn split_side(area: Rect, side: u16) -> (Rect, Rect) {
    let side = side.min(area.width / 2);
    let [a, b] = Layout::horizontal([Constraint::Min(20), Constraint::Length(side)]).areas(area);
    (a, b)
}

/// A bordered panel with the robot of `env` driving in its arena, its trail, start and
/// goal (teleop, learning).
pub struct LiveArena<'a> {
    pub title: String,
    pub env: &'a Env,
    /// The robot is drawn red (a failure just happened).
    pub flash: bool,
    pub start: [f64; 2],
    pub trail: &'a Bounded<[f64; 2]>,
    pub cache: &'a RasterCache,
}

impl Widget for LiveArena<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let block = Block::bordered().title(self.title);
        let inner = block.inner(area);
        block.render(area, buf);
        let mut points = self.trail.items.iter().copied();
        ArenaView {
            arena: self.env.arena(),
            cache: self.cache,
            robot: Some(self.env.pose()),
            flash: self.flash,
            percept: Some(self.env.percept()),
            goal: Some(self.env.goal()),
            start: Some(self.start),
            trail: &mut points,
            paths: &[],
            starts: &[],
            goals: &[],
            numbered: false,
        }
        .render(inner, buf);
    }
}
