//! Bounded series behind the live charts: however long learning runs, the worth history
//! holds at most `cap` points per line (halving its resolution when full), so memory
//! stays flat.

use crate::control::fuzzy::N_RULES;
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

    #[test]
    fn bounded_keeps_the_latest() {
        let mut b = Bounded::new(3);
        for i in 0..10 {
            b.push(i);
        }
        assert_eq!(b.items.iter().copied().collect::<Vec<_>>(), vec![7, 8, 9]);
    }
}
