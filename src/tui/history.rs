//! Bounded series behind the live charts: however long learning runs, the worth history
//! holds at most `cap` points per line (halving its resolution when full), so memory
//! stays flat.

use crate::control::fuzzy::N_RULES;
use crate::experiment::{History, RuleHistory};
use crate::learn::fsl::{N_CAND, Worths};

/// The worths of every rule and candidate over learning steps, downsampled.
#[derive(Debug, Clone)]
pub struct WorthHistory {
    /// `lines[rule][candidate]`: (learning step, worth) points.
    pub lines: Vec<Vec<Vec<(f64, f64)>>>,
    cap: usize,
    /// Record one point every `stride` learning steps.
    stride: u64,
    /// The last learning step seen.
    pub last_step: u64,
}

impl WorthHistory {
    /// A history of at most `cap` rows.
    pub fn new(cap: usize) -> WorthHistory {
        let cap = cap.max(4);
        let lines = (0..N_RULES).map(|_| (0..N_CAND).map(|_| Vec::with_capacity(cap)).collect()).collect();
        WorthHistory { lines, cap, stride: 1, last_step: 0 }
    }

    /// Rule `rule`'s worths at the last point recorded at or before learning step `t`,
    /// and that point's step.
    pub fn at(&self, rule: usize, t: u64) -> Option<(u64, [f64; N_CAND])> {
        let line = &self.lines[rule];
        let k = line[0].partition_point(|&(x, _)| x <= t as f64).checked_sub(1)?;
        let mut row = [0.0; N_CAND];
        for (v, l) in row.iter_mut().zip(line) {
            *v = l[k].1;
        }
        Some((line[0][k].0 as u64, row))
    }

    /// The learning step of the recorded point before (`back`) or after `t`, if any.
    pub fn neighbour(&self, t: u64, back: bool) -> Option<u64> {
        let xs = &self.lines[0][0];
        if back {
            let k = xs.partition_point(|&(x, _)| x < t as f64).checked_sub(1)?;
            Some(xs[k].0 as u64)
        } else {
            xs.iter().find(|&&(x, _)| x > t as f64).map(|&(x, _)| x as u64)
        }
    }

    /// Records the worths at learning step `t` (kept when `t` falls on the stride).
    pub fn record(&mut self, t: u64, w: &Worths) {
        self.last_step = t;
        if !t.is_multiple_of(self.stride) {
            return;
        }
        if self.lines[0][0].len() >= self.cap {
            for rule in &mut self.lines {
                for line in rule {
                    let mut k = 0;
                    line.retain(|_| {
                        k += 1;
                        k % 2 == 1
                    });
                }
            }
            self.stride *= 2;
            if !t.is_multiple_of(self.stride) {
                return;
            }
        }
        for (i, rule) in self.lines.iter_mut().enumerate() {
            for (j, line) in rule.iter_mut().enumerate() {
                line.push((t as f64, w.0[i][j]));
            }
        }
    }

    /// The learning step of the first point kept: 0, or the resume of a file that kept no
    /// history.
    pub fn first_step(&self) -> u64 {
        self.lines[0][0].first().map_or(0, |p| p.0 as u64)
    }

    /// Rows kept.
    pub fn len(&self) -> usize {
        self.lines[0][0].len()
    }

    /// No row kept.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Smallest and largest worth of one rule over the history.
    pub fn range(&self, rule: usize) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for line in &self.lines[rule] {
            for &(_, v) in line {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if lo > hi { (0.0, 0.0) } else { (lo, hi) }
    }

    /// The most rows kept.
    pub fn cap(&self) -> usize {
        self.cap
    }

    /// At most `n` of the points, evenly spread with the last always kept: their steps,
    /// and the rows of each rule whose worths moved (a rule left out was flat).
    pub fn thinned(&self, n: usize) -> (Vec<u64>, Vec<RuleHistory>) {
        let len = self.len();
        let n = n.max(2).min(len);
        // Index k of n: evenly from the first to the last point.
        let picks: Vec<usize> =
            if n < 2 { (0..len).collect() } else { (0..n).map(|k| k * (len - 1) / (n - 1)).collect() };
        let steps = picks.iter().map(|&k| self.lines[0][0][k].0 as u64).collect();
        let rules = (0..N_RULES)
            .filter(|&i| self.lines[i].iter().any(|l| l.iter().any(|&(_, v)| v != l[0].1)))
            .map(|i| RuleHistory {
                rule: i as u32 + 1,
                points: picks
                    .iter()
                    .map(|&k| self.lines[i].iter().map(|l| chart_precision(l[k].1)).collect())
                    .collect(),
            })
            .collect();
        (steps, rules)
    }

    /// A history of at most `cap` rows holding a file's points (`now`'s worths for the
    /// rules it left out, which never moved), at learning step `last`; points recorded
    /// from then on come at about the file's spacing, so the chart's density stays even.
    pub fn from_saved(cap: usize, h: &History, now: &Worths, last: u64) -> WorthHistory {
        let mut out = WorthHistory::new(cap);
        let keep = h.steps.len().min(out.cap / 2);
        let steps = &h.steps[h.steps.len() - keep..];
        for (i, rule) in out.lines.iter_mut().enumerate() {
            let saved = h.rules.iter().find(|r| r.rule as usize == i + 1);
            for (j, line) in rule.iter_mut().enumerate() {
                for (k, &t) in steps.iter().enumerate() {
                    let v = saved.map_or(now.0[i][j], |r| f64::from(r.points[h.steps.len() - keep + k][j]));
                    line.push((t as f64, v));
                }
            }
        }
        if let (Some(&a), Some(&b)) = (steps.first(), steps.last())
            && keep > 1
        {
            // The largest power of two within the file's mean spacing.
            let gap = ((b - a) / (keep as u64 - 1)).max(1);
            out.stride = 1 << gap.ilog2();
        }
        out.last_step = last;
        out
    }
}

/// `v` to 4 significant digits, in single precision: a chart's precision, and a third of
/// a file's size at full precision.
fn chart_precision(v: f64) -> f32 {
    if v == 0.0 || !v.is_finite() {
        return v as f32;
    }
    let scale = 10f64.powi(3 - v.abs().log10().floor() as i32);
    ((v * scale).round() / scale) as f32
}

/// A FIFO of at most `cap` values (trails, per-episode series).
#[derive(Debug, Clone)]
pub struct Bounded<T> {
    /// The values kept, oldest first.
    pub items: std::collections::VecDeque<T>,
    cap: usize,
}

impl<T> Bounded<T> {
    /// A buffer of at most `cap` values.
    pub fn new(cap: usize) -> Self {
        Bounded { items: std::collections::VecDeque::with_capacity(cap.min(4096)), cap: cap.max(1) }
    }

    /// Adds `v`, dropping the oldest when full.
    pub fn push(&mut self, v: T) {
        if self.items.len() == self.cap {
            self.items.pop_front();
        }
        self.items.push_back(v);
    }

    /// Drops every value.
    pub fn clear(&mut self) {
        self.items.clear();
    }

    /// Values kept.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// No value kept.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The most values kept.
    pub fn cap(&self) -> usize {
        self.cap
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_stays_bounded_and_spans_all_steps() {
        let mut h = WorthHistory::new(100);
        let mut w = Worths::default();
        for t in 0..1_000_000u64 {
            w.0[22][0] = t as f64;
            h.record(t, &w);
            assert!(h.len() <= 100);
        }
        let line = &h.lines[22][0];
        assert_eq!(line[0].0, 0.0);
        assert!(line.last().unwrap().0 > 990_000.0);
        assert!(line.windows(2).all(|p| p[0].0 < p[1].0));
    }

    /// A file keeps at most `n` evenly spread points with the last, leaves out the rules
    /// that never moved, and a history made from it holds the same points, the left-out
    /// rules flat at now's worths, and goes on at the file's spacing.
    #[test]
    fn a_thinned_history_comes_back_with_its_points() {
        let mut h = WorthHistory::new(1024);
        let mut w = Worths::default();
        w.0[3][5] = 7.0;
        for t in 0..1000u64 {
            w.0[22][2] = t as f64 / 10.0;
            h.record(t, &w);
        }
        let (steps, rules) = h.thinned(64);
        assert_eq!(steps.len(), 64);
        assert_eq!((steps[0], steps[63]), (0, 999));
        let gaps: Vec<u64> = steps.windows(2).map(|p| p[1] - p[0]).collect();
        assert!(gaps.iter().all(|&g| (15..=16).contains(&g)), "{gaps:?}");
        assert_eq!(rules.iter().map(|r| r.rule).collect::<Vec<_>>(), vec![23], "only rule 23 moved");
        let saved = History { steps: steps.clone(), episode_ends: vec![], leads: vec![], rules };
        let mut back = WorthHistory::from_saved(1024, &saved, &w, 999);
        assert_eq!(back.len(), 64);
        for (k, &t) in steps.iter().enumerate() {
            let (x, v) = back.lines[22][2][k];
            assert_eq!((x, v as f32), (t as f64, chart_precision(t as f64 / 10.0)), "4 significant digits");
            assert!((v - t as f64 / 10.0).abs() <= 5e-4 * t as f64 / 10.0);
            assert_eq!(back.lines[3][5][k], (t as f64, 7.0), "a rule left out is flat at now's worth");
        }
        // Points go on every 8 steps (the power of two within the spacing of 15.9).
        for t in 1000..1100u64 {
            back.record(t, &w);
        }
        let after: Vec<f64> = back.lines[0][0][64..].iter().map(|p| p.0).collect();
        assert_eq!(after.first(), Some(&1000.0));
        assert!(after.windows(2).all(|p| p[1] - p[0] == 8.0), "{after:?}");
    }

    #[test]
    fn chart_precision_keeps_four_digits() {
        assert_eq!(chart_precision(0.00036060254), 0.0003606);
        assert_eq!(chart_precision(-123.456), -123.5);
        assert_eq!(chart_precision(0.0), 0.0);
    }

    #[test]
    fn bounded_keeps_the_latest() {
        let mut b = Bounded::new(3);
        for i in 0..10 {
            b.push(i);
        }
        assert_eq!(b.items.iter().copied().collect::<Vec<_>>(), vec![7, 8, 9]);
    }
}
