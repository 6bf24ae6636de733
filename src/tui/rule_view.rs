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
use super::widgets::{DIM, LABEL, fit_line, worth, worth_short};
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

/// The colour of a lead change: ★ lost it (orange) or took it back (purple), colours no
/// candidate's line uses (they were the yellow and green of the -20° and -10° lines).
pub fn lead_color(lost: bool) -> Color {
    if lost { Color::Indexed(208) } else { Color::Indexed(129) }
}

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

/// A moment the supervisor's favourite (★) lost or took back a rule's greedy lead.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LeadChange {
    /// The learning step it happened at.
    pub learning_step: u64,
    /// The episode (from 1) and its step.
    pub episode: u32,
    pub step: u32,
    /// Lost (true) or taken back.
    pub lost: bool,
}

impl LeadChange {
    /// "★ lost the lead at episode 3, step 41".
    pub fn text(&self) -> String {
        let what = if self.lost { "lost the lead" } else { "took the lead back" };
        format!("★ {what} at episode {}, step {}", self.episode, self.step)
    }

    /// [`LeadChange::text`], or a short form in `room` columns ("★ lost lead: ep 3 step 41").
    pub fn text_in(&self, room: usize) -> String {
        let long = self.text();
        if long.chars().count() <= room {
            return long;
        }
        let what = if self.lost { "lost lead" } else { "lead back" };
        format!("★ {what}: ep {} step {}", self.episode, self.step)
    }
}

/// The candidate demonstrated most in a rule's counts (the smaller on a tie), if any was.
pub fn favourite_of(counts: &[u32; N_CAND]) -> Option<usize> {
    crate::learn::init::favourite(counts)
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
    /// The rule's lead changes so far, oldest first.
    pub changes: &'a [LeadChange],
    /// The learning step scrubbed back to (← →), or None for now.
    pub at: Option<u64>,
    /// Room for everything (a big screen): the ranked list lists all 13 candidates and
    /// the history chart has its legend beside it.
    pub full: bool,
}

impl RuleView<'_> {
    /// The rule's worths shown: now, or at the scrubbed step (with that step).
    fn row(&self) -> ([f64; N_CAND], Option<u64>) {
        match self.at.and_then(|t| self.history.at(self.rule, t)) {
            Some((t, row)) => (row, Some(t)),
            None => (*self.worths.rule(self.rule), None),
        }
    }

    fn greedy(&self) -> usize {
        fsl::first_best(&self.row().0).0
    }

    /// The supervisor's favourite: the candidate demonstrated most, if any was.
    fn favourite(&self) -> Option<usize> {
        favourite_of(&self.counts?.0[self.rule])
    }

    /// The last lead change at or before the step shown.
    fn last_change(&self) -> Option<&LeadChange> {
        let t = self.row().1.unwrap_or(u64::MAX);
        self.changes.iter().rev().find(|c| c.learning_step <= t)
    }

    fn ranked(&self, area: Rect, buf: &mut Buffer) {
        let (row, scrubbed) = self.row();
        let w = &row;
        let tries = self.tries.of(self.rule);
        let demo = self.counts.map(|c| &c.0[self.rule]);
        let greedy = self.greedy();
        let fav = self.favourite();
        let mut order: Vec<usize> = (0..N_CAND).collect();
        order.sort_by(|&a, &b| w[b].total_cmp(&w[a]).then(a.cmp(&b)));
        // The candidates that say something first: tried or demonstrated, in rank order;
        // the rest (never tried, never demonstrated) are summed up in one line.
        let telling: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&j| self.full || tries[j] > 0 || demo.is_some_and(|d| d[j] > 0) || j == greedy)
            .collect();
        let rest = N_CAND - telling.len();
        // The list takes what it needs; the history the rest, when there is room for one.
        // What is said above the list: the scrubbed step, the last lead change.
        let mut notes: Vec<Line<'static>> = Vec::new();
        let note_width = usize::from(area.width).saturating_sub(1);
        if let Some(t) = scrubbed {
            let text =
                format!(" at learning step {t} of {} (← → PgUp PgDn [ ] scrub, End: now)", self.history.last_step);
            notes.push(fit_line(Line::from(Span::styled(text, Style::new().fg(Color::White))), note_width));
        }
        if let Some(c) = self.last_change() {
            let st = Style::new().fg(lead_color(c.lost)).add_modifier(Modifier::BOLD);
            let text = format!(" {}", c.text_in(note_width.saturating_sub(1)));
            notes.push(fit_line(Line::from(Span::styled(text, st)), note_width));
        }
        let [note_area, area] =
            Layout::vertical([Constraint::Length(notes.len() as u16), Constraint::Min(1)]).areas(area);
        Paragraph::new(notes).render(note_area, buf);
        let needed = 1 + telling.len() as u16 + u16::from(rest > 0 || self.full);
        let history_rows = if area.height >= needed + 6 {
            area.height - needed
        } else if area.height >= 14 {
            6
        } else {
            0
        };
        let [list, hist] = Layout::vertical([Constraint::Min(3), Constraint::Length(history_rows)]).areas(area);
        let cols = Columns::for_width(usize::from(list.width), demo.is_some());
        let mut lines = vec![Line::from(Span::styled(cols.header(scrubbed), LABEL))];
        let room = usize::from(list.height).saturating_sub(1);
        let untried = (0..N_CAND).filter(|&j| tries[j] == 0).count();
        // ▶ and ★ are always listed; the other rows in rank order fill what is left.
        let cap = if telling.len() + usize::from(rest > 0) <= room { telling.len() } else { room.saturating_sub(1) };
        let must = |j: usize| j == greedy || Some(j) == fav;
        let mut chosen: Vec<usize> = telling.iter().copied().filter(|&j| must(j)).collect();
        for &j in &telling {
            if chosen.len() >= cap.max(chosen.len()) {
                break;
            }
            if !must(j) {
                chosen.push(j);
            }
        }
        // Room left over (a panel taller than what says something): the silent candidates
        // too, in rank order, rather than empty rows under "… N more".
        let silent: Vec<usize> = order.iter().copied().filter(|j| !telling.contains(j)).collect();
        let spare = room.saturating_sub(chosen.len());
        let fits_all = chosen.len() + silent.len() <= room;
        let extra = if fits_all { silent.len() } else { spare.saturating_sub(1) };
        if chosen.len() == telling.len() {
            chosen.extend(silent.iter().copied().take(extra));
        }
        chosen.sort_by_key(|j| order.iter().position(|t| t == j));
        let scale = Scale::of(w);
        for &j in &chosen {
            let strong = must(j);
            let style = if strong {
                Style::new().fg(CANDIDATE_COLORS[j]).add_modifier(Modifier::BOLD)
            } else {
                Style::new().fg(CANDIDATE_COLORS[j])
            };
            let value = if tries[j] == 0 { Style::new().fg(Color::DarkGray) } else { Style::new() };
            let mark = match (j == greedy, Some(j) == fav) {
                (true, true) => "▶★",
                (true, false) => "▶ ",
                (false, true) => " ★",
                (false, false) => "  ",
            };
            let mut spans = vec![Span::styled(format!(" {:>4}° {mark}", CANDIDATES[j]), style)];
            if cols.bar > 0 {
                spans.push(Span::styled(format!(" {}", scale.bar(w[j], cols.bar)), style));
            }
            spans.push(Span::styled(
                if cols.short_worth { format!(" {:>7}", worth_short(w[j])) } else { format!(" {:>9}", worth(w[j])) },
                value,
            ));
            if cols.tried {
                spans.push(Span::raw(format!(" {:>5}", tries[j])));
            }
            if cols.demo {
                spans.push(Span::raw(format!(" {:>5}", demo.map_or("-".to_string(), |d| d[j].to_string()))));
            }
            lines.push(Line::from(spans));
        }
        let hidden = N_CAND - chosen.len();
        if hidden == 0 && self.full {
            // Every row is listed: what "tried" counts is still said.
            let text = if self.tries.counted_since_resume() {
                format!(" {untried} of 13 not tried since the resume")
            } else {
                format!(" {untried} of 13 never tried (still at their start)")
            };
            lines.push(fit_line(Line::from(Span::styled(text, DIM)), usize::from(list.width).saturating_sub(1)));
        } else if hidden > 0 {
            let since = self.tries.counted_since_resume();
            let text = match (list.width >= 56, since) {
                (true, false) => format!(" …  {hidden} more; {untried} of 13 never tried (still at their start)"),
                (false, false) => format!(" … {hidden} more · {untried} never tried"),
                (true, true) => format!(" …  {hidden} more; {untried} of 13 not tried since the resume"),
                (false, true) => format!(" … {hidden} more · {untried} untried since resume"),
            };
            lines.push(fit_line(Line::from(Span::styled(text, DIM)), usize::from(list.width).saturating_sub(1)));
        }
        Paragraph::new(lines).render(list, buf);
        if history_rows > 0 && self.full {
            self.full_chart(hist, buf);
        } else if history_rows > 0 {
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
        // From the first point kept: a run resumed from a file without history starts there.
        let xmin = self.history.first_step() as f64;
        let xmax = (self.history.last_step as f64).max(xmin + 1.0);
        // Faint lines first, so the strong ones are drawn over them.
        let mut order: Vec<usize> = (0..N_CAND).collect();
        order.sort_by_key(|&j| strong(j));
        // The lead changes as vertical lines (orange lost, purple taken back) and the
        // scrubbed step in white, under the worth lines.
        let marks: Vec<([(f64, f64); 2], Color)> = self
            .changes
            .iter()
            .map(|c| (c.learning_step as f64, lead_color(c.lost)))
            .chain(self.row().1.map(|t| (t as f64, Color::White)))
            .map(|(x, c)| ([(x, lo), (x, hi)], c))
            .collect();
        let mut datasets: Vec<Dataset> = marks
            .iter()
            .map(|(pts, c)| {
                Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(*c))
                    .data(pts)
            })
            .collect();
        datasets.extend(order.iter().map(|&j| {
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
        }));
        // The longest title that fits whole (a chart beside its legend can be narrow).
        let titles: Vec<String> = if xmin > 0.0 {
            // A run resumed from a file that kept no history (the batch's).
            vec![
                format!(" history from the resume at step {xmin:.0} (the file kept none before) "),
                format!(" history from the resume at step {xmin:.0} "),
                " since the resume ".into(),
            ]
        } else {
            vec![
                " history: ▶ greedy and ★ demonstrated bold, the rest faint ".into(),
                " history: ▶ and ★ bold, the rest faint ".into(),
                " history: ▶ ★ bold ".into(),
                " history ".into(),
            ]
        };
        let title = titles.into_iter().find(|t| t.chars().count() <= usize::from(area.width)).unwrap_or_default();
        let title = Line::from(Span::styled(title, DIM));
        let (y_lo, y_hi) = (worth(lo), worth(hi));
        // The plot's columns right of the y labels and the axis line.
        let plot_width = usize::from(area.width).saturating_sub(y_lo.chars().count().max(y_hi.chars().count()) + 1);
        Chart::new(datasets)
            .block(Block::new().title(title))
            .x_axis(Axis::default().bounds([xmin, xmax]).labels(x_labels(xmin, xmax, plot_width)))
            .y_axis(Axis::default().bounds([lo, hi]).labels(vec![Line::raw(y_lo), Line::raw(y_hi)]))
            .legend_position(None)
            .render(area, buf);
    }

    fn full_chart(&self, area: Rect, buf: &mut Buffer) {
        let greedy = self.greedy();
        let fav = self.favourite();
        // A column between the plot and its legend, so no line runs into a label.
        let [plot, _, legend] =
            Layout::horizontal([Constraint::Min(10), Constraint::Length(1), Constraint::Length(15)]).areas(area);
        let strong = |j: usize| j == greedy || Some(j) == fav;
        self.chart(plot, buf, &strong, true);
        // Every candidate's entry first (0° once fell off a short panel), then what room
        // is left: a blank line above, the marks below.
        let rows = usize::from(legend.height);
        let mut lines = if rows >= 9 { vec![Line::raw("")] } else { Vec::new() };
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
        lines.push(Line::from(vec![
            Span::styled(" │", Style::new().fg(lead_color(true))),
            Span::styled("★ lost ", DIM),
            Span::styled("│", Style::new().fg(lead_color(false))),
            Span::styled("back", DIM),
        ]));
        Paragraph::new(lines).render(legend, buf);
    }
}

/// The x axis's labels: the first step, "step" and the last (a column clear of the
/// panel's border), or the two ends alone, or the last alone: as many as fit whole
/// (ratatui gives each of n labels a plot's width over n; `plot_width` is the chart's
/// width less the y labels and the axis line).
fn x_labels(xmin: f64, xmax: f64, plot_width: usize) -> Vec<Line<'static>> {
    let (first, last) = (format!("{xmin:.0}"), format!("{xmax:.0} "));
    let widest = |l: &[&str]| l.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    // A column to spare beside three: the middle label is placed by its right end.
    if widest(&[&first, "step", &last]) < plot_width / 3 {
        vec![Line::raw(first), Line::raw("step"), Line::raw(last)]
    } else if widest(&[&first, &last]) <= plot_width / 2 {
        vec![Line::raw(first), Line::raw(last)]
    } else {
        // Room for one: the step now (without its margin if need be), or none.
        let now = format!("{xmax:.0}");
        let shown = if now.chars().count() <= plot_width / 2 { now } else { String::new() };
        vec![Line::raw(""), Line::raw(shown)]
    }
}

/// A bar of `frac` (0..=1) of `width` cells, in eighths, from the left.
fn bar(frac: f64, width: usize) -> String {
    const EIGHTHS: [char; 8] = ['▏', '▎', '▍', '▌', '▋', '▊', '▉', '█'];
    let eighths = (frac.clamp(0.0, 1.0) * (width * 8) as f64).round() as usize;
    let mut s = "█".repeat(eighths / 8);
    if !eighths.is_multiple_of(8) {
        s.push(EIGHTHS[eighths % 8 - 1]);
    }
    s
}

/// Signed bars of one rule's worths, scaled from zero: a negative worth's bar runs left
/// from the zero line, a positive one right, each cell worth the same amount, so a
/// value's sign and size read from its bar (-0.183 and -0.187 get bars of about one
/// length).
struct Scale {
    neg: f64,
    pos: f64,
}

impl Scale {
    fn of(w: &[f64; N_CAND]) -> Scale {
        let neg = w.iter().fold(0.0f64, |m, &v| m.max(-v));
        let pos = w.iter().fold(0.0f64, |m, &v| m.max(v));
        Scale { neg, pos }
    }

    /// The bar of `v` in `width` cells: the negative side's cells, then the positive's.
    fn bar(&self, v: f64, width: usize) -> String {
        let total = self.neg + self.pos;
        if total <= 0.0 || width == 0 {
            return format!("{:width$}", "│");
        }
        // Each side with a value gets at least a cell, so a small positive worth beside
        // large negative ones still shows.
        let lo = usize::from(self.neg > 0.0);
        let hi = width - usize::from(self.pos > 0.0);
        let left = (((self.neg / total) * width as f64).round() as usize).clamp(lo, hi.max(lo));
        let right = width - left;
        if v < 0.0 {
            // Halves, right-aligned against zero.
            let halves = ((-v / total) * (width * 2) as f64).round().max(1.0) as usize;
            let halves = halves.min(left * 2);
            let mut s = String::new();
            if halves % 2 == 1 {
                s.push('▐');
            }
            s.push_str(&"█".repeat(halves / 2));
            format!("{s:>left$}{:right$}", "")
        } else {
            let cells = bar(v / total * width as f64 / right.max(1) as f64, right);
            format!("{:left$}{cells:<right$}", "")
        }
    }
}

/// Which columns of the ranked list fit a width: the bar first gives way, then the tries,
/// then the long worths.
struct Columns {
    bar: usize,
    short_worth: bool,
    tried: bool,
    demo: bool,
}

impl Columns {
    fn for_width(width: usize, demo: bool) -> Columns {
        // Mark 9, bar 1 + b, worth 10 (8 short), tried 6, demo 6, one column clear.
        let room = width.saturating_sub(1);
        let d = if demo { 6 } else { 0 };
        let fixed = 9 + 10 + 6 + d;
        if room >= fixed + 7 {
            return Columns { bar: room - fixed - 1, short_worth: false, tried: true, demo };
        }
        let fixed = 9 + 10 + d;
        if room >= fixed + 5 {
            return Columns { bar: room - fixed - 1, short_worth: false, tried: false, demo };
        }
        let fixed = 9 + 8 + d;
        Columns { bar: if room >= fixed + 4 { room - fixed - 1 } else { 0 }, short_worth: true, tried: false, demo }
    }

    /// The list's header: "now", or the step scrubbed back to (`@1234`) in its place.
    fn header(&self, at: Option<u64>) -> String {
        let when = at.map_or_else(|| "now".to_string(), |t| format!("@{t}"));
        let mut h = format!(" {when:<8}");
        if self.bar > 0 {
            h += &format!(" {:<w$}", "", w = self.bar);
        }
        h += &if self.short_worth { format!(" {:>7}", "worth") } else { format!(" {:>9}", "worth") };
        if self.tried {
            h += &format!(" {:>5}", "tried");
        }
        if self.demo {
            h += &format!(" {:>5}", "demo");
        }
        h
    }
}

impl Widget for RuleView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let title = |words: String| format!(" {}rule {} ({words}) · μ {:.2} ", self.prefix, self.rule + 1, self.mu);
        let mut title = title(describe_rule(self.rule));
        let fits = |t: &String| t.chars().count() + 2 <= usize::from(area.width);
        if !fits(&title) {
            title = format!(" {}rule {} ({}) · μ {:.2} ", self.prefix, self.rule + 1, short_rule(self.rule), self.mu);
        }
        if !fits(&title) {
            title = format!(" {}rule {} · μ {:.2} ", self.prefix, self.rule + 1, self.mu);
        }
        if !fits(&title) {
            title = format!(" {}rule {} ", self.prefix, self.rule + 1);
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

    /// The lead-change marks are told apart from every candidate's line.
    #[test]
    fn lead_marks_use_no_line_colour() {
        for lost in [true, false] {
            assert!(!CANDIDATE_COLORS.contains(&lead_color(lost)));
        }
        assert_ne!(lead_color(true), lead_color(false));
    }

    #[test]
    fn bars_grow_in_eighths() {
        assert_eq!(bar(1.0, 4), "████");
        assert_eq!(bar(0.5, 4), "██");
        assert_eq!(bar(0.0, 4), "");
        assert_eq!(bar(1.0 / 32.0, 4), "▏");
        assert_eq!(bar(0.5 + 1.0 / 32.0, 4), "██▏");
    }

    /// Bars are signed and scaled from zero: negative worths run left from the zero line,
    /// positive right, and two close values get bars of about one length.
    #[test]
    fn bars_are_signed_and_scaled_from_zero() {
        let mut w = [0.0; N_CAND];
        w[0] = -0.183;
        w[1] = -0.187;
        w[2] = -0.05;
        let s = Scale::of(&w);
        let (a, b, c) = (s.bar(-0.183, 10), s.bar(-0.187, 10), s.bar(-0.05, 10));
        assert_eq!(a.chars().count(), 10);
        // All negative: every bar ends at the right (the zero line), its length |v|.
        for bar in [&a, &b, &c] {
            assert!(bar.ends_with('█'), "{bar:?}");
        }
        let len = |s: &str| s.trim_start().chars().count();
        assert!(len(&b) >= len(&a) && len(&b) - len(&a) <= 1, "{a:?} {b:?}");
        assert!(len(&c) * 3 < len(&a), "{c:?} {a:?}");
        // Mixed signs: the zero line splits the bar, a positive value grows right of it.
        w[3] = 0.1;
        let s = Scale::of(&w);
        let (neg, pos) = (s.bar(-0.187, 12), s.bar(0.1, 12));
        // A positive worth far smaller than the negative ones still gets its side.
        let tiny = Scale { neg: 1.0, pos: 0.01 };
        assert!(tiny.bar(0.01, 12).trim().chars().count() == 1, "{:?}", tiny.bar(0.01, 12));
        let zero = neg.trim_end().chars().count();
        assert!(pos.chars().take(zero).all(|c| c == ' ') && pos.chars().nth(zero) == Some('█'), "{neg:?} {pos:?}");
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
