//! What the screens share: styles, the key line, label-value lines, and the live arena
//! panel (teleop and learning).

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Widget};

use super::arena_view::ArenaView;
use super::history::Bounded;
use crate::draw::{RasterCache, Scene};
use crate::task::Env;

pub const KEY: Style = Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD);
pub const DIM: Style = Style::new().fg(Color::DarkGray);
pub const LABEL: Style = Style::new().fg(Color::Gray);

/// A screen's keys as one line of at most `width` columns: key in colour, then what it
/// does. The keys are listed by priority; those that do not fit are left out (`?` shows
/// them all), and `? keys` and `q quit` are always kept.
pub fn keys_line(keys: &[(&str, &str)], width: u16) -> Line<'static> {
    let cost = |(k, what): &(&str, &str)| k.chars().count() + what.chars().count() + 3;
    let fixed: Vec<(&str, &str)> = keys.iter().copied().filter(|(k, _)| *k == "?" || *k == "q").collect();
    let mut room = usize::from(width).saturating_sub(1 + fixed.iter().map(cost).sum::<usize>());
    let mut shown = Vec::new();
    for key in keys.iter().filter(|(k, _)| *k != "?" && *k != "q") {
        if cost(key) <= room {
            room -= cost(key);
            shown.push(*key);
        }
    }
    shown.extend(fixed);
    let mut spans = vec![Span::raw(" ")];
    for (k, what) in shown {
        spans.push(Span::styled(k.to_string(), KEY));
        spans.push(Span::raw(format!(" {what}  ")));
    }
    Line::from(spans)
}

/// A panel title that fits in `width` columns: `parts` in their order, joined by " · ",
/// each with a priority (0 is essential). Parts of the lowest priority go first (the last
/// of them first); if the essentials still do not fit, part `shorten` loses characters
/// from its left ("…/teleop-2026-12-13.csv").
pub fn fit_title(parts: &[(u8, String)], shorten: usize, width: u16) -> String {
    let room = usize::from(width).saturating_sub(4);
    let len = |ps: &[(usize, &String)]| ps.iter().map(|(_, s)| s.chars().count() + 3).sum::<usize>().saturating_sub(3);
    let mut keep: Vec<(usize, &String)> = parts.iter().map(|(_, s)| s).enumerate().collect();
    while len(&keep) > room {
        let Some(worst) = keep
            .iter()
            .enumerate()
            .filter(|(_, (i, _))| parts[*i].0 > 0)
            .max_by_key(|(k, (i, _))| (parts[*i].0, *k))
            .map(|(k, _)| k)
        else {
            break;
        };
        keep.remove(worst);
    }
    let over = len(&keep).saturating_sub(room);
    let mut out: Vec<String> = keep.iter().map(|(_, s)| (*s).clone()).collect();
    if over > 0
        && let Some(k) = keep.iter().position(|(i, _)| *i == shorten)
    {
        let n = out[k].chars().count();
        out[k] = shorten_left(&out[k], n.saturating_sub(over).max(1));
    }
    format!(" {} ", out.join(" · "))
}

/// `line` in at most `width` columns, never a word cut in two: a line too long loses
/// whole words from its end, and ends in "…" where it did. Every one-row text of the
/// workbench goes through it (the status, the panels' lines), so what does not fit is
/// left out visibly, not cut mid-word at a border.
pub fn fit_line(line: Line<'static>, width: usize) -> Line<'static> {
    // Trailing spaces (a `kv` line's last separator) may run past the width unseen.
    let shown = |l: &Line<'static>| {
        let text: String = l.spans.iter().map(|s| s.content.as_ref()).collect();
        unicode_width::UnicodeWidthStr::width(text.trim_end())
    };
    if shown(&line) <= width {
        return line;
    }
    // A `kv` line tightens its separators (three spaces, then two, then one) before
    // anything is cut.
    let mut line = line;
    for sep in ["  ", " "] {
        let spans = line
            .spans
            .iter()
            .map(|s| if s.content.len() > 1 && s.content.trim().is_empty() { Span::raw(sep) } else { s.clone() })
            .collect();
        let tighter = Line { spans, ..line.clone() };
        if shown(&tighter) <= width {
            return tighter;
        }
        if sep == " " {
            line = tighter;
        }
    }
    let style = line.spans.last().map(|s| s.style).unwrap_or_default();
    // The characters that fit with the ellipsis, and the last word boundary among them.
    let room = width.saturating_sub(1);
    let mut kept: Vec<(usize, char)> = Vec::new();
    let mut used = 0;
    'spans: for (k, span) in line.spans.iter().enumerate() {
        for c in span.content.chars() {
            let w = unicode_width::UnicodeWidthChar::width(c).unwrap_or(0);
            if used + w > room {
                break 'spans;
            }
            used += w;
            kept.push((k, c));
        }
    }
    let all: Vec<char> = line.spans.iter().flat_map(|s| s.content.chars()).collect();
    let next_is_space = all.get(kept.len()).is_none_or(|c| c.is_whitespace());
    if !next_is_space {
        while kept.last().is_some_and(|(_, c)| !c.is_whitespace()) {
            kept.pop();
        }
    }
    while kept.last().is_some_and(|(_, c)| c.is_whitespace()) {
        kept.pop();
    }
    let mut texts: Vec<String> = vec![String::new(); line.spans.len()];
    for (k, c) in kept {
        texts[k].push(c);
    }
    let mut spans: Vec<Span<'static>> = texts
        .into_iter()
        .zip(&line.spans)
        .filter(|(t, _)| !t.is_empty())
        .map(|(t, s)| Span::styled(t, s.style))
        .collect();
    spans.push(Span::styled("…", style));
    Line::from(spans).style(line.style)
}

/// `text` wrapped at word boundaries into lines of at most `width` columns, each led by
/// `indent` (a word longer than a line gets a line of its own, fitted by [`fit_line`]).
pub fn wrap(text: &str, indent: &str, style: Style, width: usize) -> Vec<Line<'static>> {
    let mut lines = Vec::new();
    let mut cur = String::from(indent);
    let room = |s: &str| unicode_width::UnicodeWidthStr::width(s);
    for word in text.split_whitespace() {
        let sep = if cur.trim().is_empty() { "" } else { " " };
        if room(&cur) + sep.len() + room(word) > width && !cur.trim().is_empty() {
            lines.push(std::mem::replace(&mut cur, format!("{indent}{word}")));
        } else {
            cur.push_str(sep);
            cur.push_str(word);
        }
    }
    if !cur.trim().is_empty() {
        lines.push(cur);
    }
    lines.into_iter().map(|l| fit_line(Line::from(Span::styled(l, style)), width)).collect()
}

/// Every line fitted to a bordered panel of `area`'s width, a column clear of its right
/// border ([`fit_line`]).
pub fn fit_panel(lines: Vec<Line<'static>>, area: Rect) -> Vec<Line<'static>> {
    let room = usize::from(area.width).saturating_sub(3);
    lines.into_iter().map(|l| fit_line(l, room)).collect()
}

/// `s` in at most `room` characters, shortened from its left with "…" when it is longer
/// ("…/teleop-2026-12-13.csv": a path's end says most).
pub fn shorten_left(s: &str, room: usize) -> String {
    let n = s.chars().count();
    if n <= room {
        return s.to_string();
    }
    let keep = room.saturating_sub(1);
    format!("…{}", s.chars().skip(n - keep).collect::<String>())
}

/// Labels and bold values on one line.
pub fn kv(items: &[(&str, String)]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for (k, v) in items {
        if !k.is_empty() {
            spans.push(Span::styled(format!("{k} "), LABEL));
        }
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

/// A worth in at most seven characters ("+1.2e-3", "-0.137").
pub fn worth_short(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if v.abs() >= 0.01 {
        format!("{v:+.3}")
    } else {
        format!("{v:+.1e}")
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
        let scene = Scene {
            arena: self.env.world().arena(),
            cache: self.cache,
            robot: Some(self.env.world().pose()),
            percept: Some(self.env.world().percept()),
            goal: Some(self.env.goal()),
            start: Some(self.start),
            trail: &mut points,
            paths: &[],
            starts: &[],
            goals: &[],
            numbered: false,
        };
        ArenaView { scene, flash: self.flash, path_styles: &[] }.render(inner, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn titles_keep_their_essentials() {
        let parts = [
            (3, "sfsl".to_string()),
            (2, "teleop".to_string()),
            (0, "recording → demos/a-long-file-name.csv".to_string()),
            (0, "12 rows".to_string()),
        ];
        assert_eq!(fit_title(&parts, 2, 200), " sfsl · teleop · recording → demos/a-long-file-name.csv · 12 rows ");
        assert_eq!(fit_title(&parts, 2, 61), " teleop · recording → demos/a-long-file-name.csv · 12 rows ");
        assert_eq!(fit_title(&parts, 2, 60), " recording → demos/a-long-file-name.csv · 12 rows ");
        let t = fit_title(&parts, 2, 40);
        assert!(t.chars().count() <= 38 && t.contains("12 rows") && t.contains("…") && t.contains(".csv"), "{t}");
    }

    #[test]
    fn the_key_bar_always_ends_with_help_and_quit() {
        let keys = [("↑", "straight"), ("← →", "turn"), ("[ ]", "turn size"), ("?", "keys"), ("q", "quit")];
        let text = |w| keys_line(&keys, w).spans.iter().map(|s| s.content.to_string()).collect::<String>();
        assert!(text(200).contains("turn size"));
        let short = text(30);
        assert!(short.contains("? keys") && short.contains("q quit") && short.chars().count() <= 30, "{short}");
    }
}
