//! The plotted rule (Fig. 10), read in two seconds: its 13 candidates ranked by their
//! current worth, with the greedy pick (▶), the supervisor's favourite (★, the candidate
//! demonstrated most) and the candidates never tried (still at their start) marked, the
//! tries and demonstration counts that say why a worth is where it is, and below them a
//! compact history where only the greedy and the demonstrated lines are drawn strongly.
//! `v` switches to the full 13-line chart with its legend beside the plot.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Widget};

use super::history::WorthHistory;
use super::widgets::{DIM, LABEL, worth};
use crate::control::fuzzy::N_RULES;
use crate::control::fuzzy::{describe_rule, short_rule};
use crate::learn::fsl;
use crate::learn::fsl::{CANDIDATES, N_CAND, Worths};
use crate::learn::init::Counts;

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

/// How often each candidate of each rule was updated: a worth that moved was tried.
#[derive(Debug, Clone)]
pub struct Tries {
    counts: Box<[[u32; N_CAND]; N_RULES]>,
    last: Worths,
    /// Counted from a resume on (the file kept no tries): "never tried" cannot be said.
    from_resume: bool,
}

impl Tries {
    pub fn new(start: &Worths) -> Tries {
        Tries { counts: Box::new([[0; N_CAND]; N_RULES]), last: start.clone(), from_resume: false }
    }

    /// Tries counted from a resume on, from the worths `now`, of a file that kept none.
    pub fn since_resume(now: &Worths) -> Tries {
        Tries { from_resume: true, ..Tries::new(now) }
    }

    /// Whether the counts start at a resume (the file kept no tries).
    pub fn counted_since_resume(&self) -> bool {
        self.from_resume
    }

    /// Counts the candidates whose worth changed since the last call.
    pub fn update(&mut self, w: &Worths) {
        for ((c, last), now) in self.counts.iter_mut().zip(self.last.0.iter_mut()).zip(&w.0) {
            for j in 0..N_CAND {
                if now[j] != last[j] {
                    c[j] += 1;
                    last[j] = now[j];
                }
            }
        }
    }

    /// Tries counted before (a controller file's), going on from the worths `now`.
    pub fn resumed(now: &Worths, rows: &[Vec<u32>]) -> Tries {
        let mut t = Tries::new(now);
        for (c, r) in t.counts.iter_mut().zip(rows) {
            for (x, v) in c.iter_mut().zip(r) {
                *x = *v;
            }
        }
        t
    }

    pub fn of(&self, rule: usize) -> &[u32; N_CAND] {
        &self.counts[rule]
    }

    /// Every rule's counts, as a controller file keeps them.
    pub fn rows(&self) -> Vec<Vec<u32>> {
        self.counts.iter().map(|r| r.to_vec()).collect()
    }
}

/// Which picture of the rule is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// The ranked list above a compact history (the default).
    Ranked,
    /// The 13-line history chart with its legend beside it.
    Chart,
}

/// The plotted rule of one learning run.
pub struct RuleView<'a> {
    pub rule: usize,
    pub worths: &'a Worths,
    pub history: &'a WorthHistory,
    pub tries: &'a Tries,
    /// The demonstration counts, for methods that start from them.
    pub counts: Option<&'a Counts>,
    /// The rule's firing strength now.
    pub mu: f64,
    pub view: View,
    /// Words before the rule in the title ("SFSL · ").
    pub prefix: String,
}

impl RuleView<'_> {
    fn greedy(&self) -> usize {
        fsl::first_best(self.worths.rule(self.rule)).0
    }

    /// The supervisor's favourite: the candidate demonstrated most, if any was.
    fn favourite(&self) -> Option<usize> {
        let c = &self.counts?.0[self.rule];
        let (j, &n) = c.iter().enumerate().max_by_key(|&(j, &n)| (n, std::cmp::Reverse(j)))?;
        (n > 0).then_some(j)
    }

    fn ranked(&self, area: Rect, buf: &mut Buffer) {
        let w = self.worths.rule(self.rule);
        let tries = self.tries.of(self.rule);
        let demo = self.counts.map(|c| &c.0[self.rule]);
        let greedy = self.greedy();
        let fav = self.favourite();
        let mut order: Vec<usize> = (0..N_CAND).collect();
        order.sort_by(|&a, &b| w[b].total_cmp(&w[a]).then(a.cmp(&b)));
        // The candidates that say something first: tried or demonstrated, in rank order;
        // the rest (never tried, never demonstrated) are summed up in one line.
        let telling: Vec<usize> =
            order.iter().copied().filter(|&j| tries[j] > 0 || demo.is_some_and(|d| d[j] > 0) || j == greedy).collect();
        let rest = N_CAND - telling.len();
        // The list takes what it needs; the history the rest, when there is room for one.
        let needed = 1 + telling.len() as u16 + u16::from(rest > 0);
        let history_rows = if area.height >= needed + 6 {
            area.height - needed
        } else if area.height >= 14 {
            6
        } else {
            0
        };
        let [list, hist] = Layout::vertical([Constraint::Min(3), Constraint::Length(history_rows)]).areas(area);
        let (lo, hi) = w.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let bar_width = usize::from(list.width).saturating_sub(37).max(3);
        let mut lines = vec![Line::from(Span::styled(
            format!(" {:<7}{:<w$} {:>9} {:>6} {:>6}", "now", "worth", "", "tried", "demo", w = bar_width),
            LABEL,
        ))];
        let room = usize::from(list.height).saturating_sub(1);
        let untried = (0..N_CAND).filter(|&j| tries[j] == 0).count();
        let shown = if telling.len() + usize::from(rest > 0) <= room { telling.len() } else { room.saturating_sub(1) };
        for &j in telling.iter().take(shown) {
            let frac = if hi > lo { (w[j] - lo) / (hi - lo) } else { 1.0 };
            let bar = bar(frac, bar_width);
            let strong = j == greedy || Some(j) == fav;
            let style = if strong {
                Style::new().fg(CANDIDATE_COLORS[j]).add_modifier(Modifier::BOLD)
            } else {
                Style::new().fg(CANDIDATE_COLORS[j])
            };
            let value = if tries[j] == 0 { Style::new().fg(Color::DarkGray) } else { Style::new() };
            let mark = if j == greedy { "▶" } else { " " };
            let star = if Some(j) == fav { " ★" } else { "" };
            lines.push(Line::from(vec![
                Span::styled(format!(" {:>4}° {mark} ", CANDIDATES[j]), style),
                Span::styled(format!("{bar:<bar_width$}"), style),
                Span::styled(format!(" {:>9}", worth(w[j])), value),
                Span::raw(format!(" {:>6}", tries[j])),
                Span::raw(format!(" {:>6}{star}", demo.map_or("-".to_string(), |d| d[j].to_string()))),
            ]));
        }
        let hidden = telling.len() - shown + rest;
        if hidden > 0 {
            lines.push(Line::from(Span::styled(
                match (list.width >= 56, self.tries.counted_since_resume()) {
                    (true, false) => format!(" …  {hidden} more; {untried} of 13 never tried (still at their start)"),
                    (false, false) => format!(" … {hidden} more · {untried} never tried"),
                    (true, true) => format!(" …  {hidden} more; {untried} of 13 not tried since the resume"),
                    (false, true) => format!(" … {hidden} more · {untried} untried since resume"),
                },
                DIM,
            )));
        }
        Paragraph::new(lines).render(list, buf);
        if history_rows > 0 {
            let strong = |j: usize| j == greedy || Some(j) == fav;
            self.chart(hist, buf, &strong, false);
        }
    }

    /// The history chart; `strong` candidates are drawn in colour and bold, the rest faint.
    fn chart(&self, area: Rect, buf: &mut Buffer, strong: &dyn Fn(usize) -> bool, every_colour: bool) {
        let rule = self.rule;
        let (lo, hi) = self.history.range(rule);
        let span = (hi - lo).max(1e-3);
        let (lo, hi) = (lo - 0.1 * span, hi + 0.1 * span);
        let xmax = self.history.last_step.max(1) as f64;
        // Faint lines first, so the strong ones are drawn over them.
        let mut order: Vec<usize> = (0..N_CAND).collect();
        order.sort_by_key(|&j| strong(j));
        let datasets: Vec<Dataset> = order
            .iter()
            .map(|&j| {
                let st = if strong(j) {
                    Style::new().fg(CANDIDATE_COLORS[j]).add_modifier(Modifier::BOLD)
                } else if every_colour {
                    Style::new().fg(CANDIDATE_COLORS[j])
                } else {
                    Style::new().fg(Color::DarkGray)
                };
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(st)
                    .data(&self.history.lines[rule][j])
            })
            .collect();
        let title = Line::from(Span::styled(" history: ▶ greedy and ★ demonstrated bold, the rest faint ", DIM));
        Chart::new(datasets)
            .block(Block::new().title(title))
            .x_axis(Axis::default().bounds([0.0, xmax]).labels(vec![
                Line::raw("0"),
                Line::raw("step"),
                Line::raw(format!("{xmax:.0}")),
            ]))
            .y_axis(Axis::default().bounds([lo, hi]).labels(vec![Line::raw(worth(lo)), Line::raw(worth(hi))]))
            .legend_position(None)
            .render(area, buf);
    }

    fn full_chart(&self, area: Rect, buf: &mut Buffer) {
        let greedy = self.greedy();
        let fav = self.favourite();
        let [plot, legend] = Layout::horizontal([Constraint::Min(10), Constraint::Length(15)]).areas(area);
        let strong = |j: usize| j == greedy || Some(j) == fav;
        self.chart(plot, buf, &strong, true);
        let mut lines = vec![Line::raw("")];
        for k in 0..7 {
            let mut spans = Vec::new();
            for j in [k, k + 7] {
                if j < N_CAND {
                    let mut st = Style::new().fg(CANDIDATE_COLORS[j]);
                    if strong(j) {
                        st = st.add_modifier(Modifier::BOLD | Modifier::REVERSED);
                    }
                    spans.push(Span::styled(format!("{:>3} ──", CANDIDATES[j]), st));
                    spans.push(Span::raw(" "));
                }
            }
            lines.push(Line::from(spans));
        }
        lines.push(Line::from(Span::styled(" reversed: ▶ ★", DIM)));
        Paragraph::new(lines).render(legend, buf);
    }
}

/// A bar of `frac` (0..=1) of `width` cells, in eighths.
fn bar(frac: f64, width: usize) -> String {
    const EIGHTHS: [char; 8] = ['▏', '▎', '▍', '▌', '▋', '▊', '▉', '█'];
    let eighths = (frac.clamp(0.0, 1.0) * (width * 8) as f64).round() as usize;
    let mut s = "█".repeat(eighths / 8);
    if !eighths.is_multiple_of(8) {
        s.push(EIGHTHS[eighths % 8 - 1]);
    }
    if s.is_empty() {
        s.push('▏');
    }
    s
}

impl Widget for RuleView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let title = |words: String| format!(" {}rule {} ({words}) · μ {:.2} ", self.prefix, self.rule + 1, self.mu);
        let mut title = title(describe_rule(self.rule));
        if title.chars().count() + 2 > usize::from(area.width) {
            title = format!(" {}rule {} ({}) · μ {:.2} ", self.prefix, self.rule + 1, short_rule(self.rule), self.mu);
        }
        let block = Block::bordered().title(title);
        let inner = block.inner(area);
        block.render(area, buf);
        match self.view {
            View::Ranked => self.ranked(inner, buf),
            View::Chart => self.full_chart(inner, buf),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_grow_in_eighths() {
        assert_eq!(bar(1.0, 4), "████");
        assert_eq!(bar(0.5, 4), "██");
        assert_eq!(bar(0.0, 4), "▏");
        assert_eq!(bar(1.0 / 32.0, 4), "▏");
        assert_eq!(bar(0.5 + 1.0 / 32.0, 4), "██▏");
    }

    #[test]
    fn tries_count_the_worths_that_moved() {
        let mut w = Worths::default();
        let mut t = Tries::new(&w);
        w.0[22][0] = -0.1;
        t.update(&w);
        w.0[22][0] = -0.2;
        w.0[22][3] = -0.05;
        t.update(&w);
        t.update(&w);
        assert_eq!(t.of(22)[0], 2);
        assert_eq!(t.of(22)[3], 1);
        assert_eq!(t.of(22)[1], 0);
    }
}
