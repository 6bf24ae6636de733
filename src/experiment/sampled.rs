//! A series kept in bounded memory however long it runs: every point until `cap`, then
//! every second one (and so on, the stride doubling each time it fills), always with
//! the last point. Rule 23's worth trace and the test paths use it, so a run of a million
//! steps an episode holds no more than a run of three hundred.

/// Points (index, value) of a long series, at most `cap` plus the last.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled<T> {
    cap: usize,
    stride: u64,
    points: Vec<(u64, T)>,
    last: Option<(u64, T)>,
    next: u64,
}

impl<T: Clone> Sampled<T> {
    /// An empty series keeping at most `cap` (at least 2) points.
    pub fn new(cap: usize) -> Sampled<T> {
        Sampled { cap: cap.max(2), stride: 1, points: Vec::new(), last: None, next: 0 }
    }

    /// Appends the next point of the series.
    pub fn push(&mut self, v: T) {
        let i = self.next;
        self.next += 1;
        if i.is_multiple_of(self.stride) {
            if self.points.len() == self.cap {
                self.stride *= 2;
                let s = self.stride;
                self.points.retain(|(k, _)| k.is_multiple_of(s));
            }
            if i.is_multiple_of(self.stride) {
                self.points.push((i, v.clone()));
            }
        }
        self.last = Some((i, v));
    }

    /// Points pushed so far (kept or not).
    #[cfg(test)]
    fn pushed(&self) -> u64 {
        self.next
    }

    /// The kept points in order, the last point included.
    pub fn points(&self) -> Vec<(u64, T)> {
        let mut out = self.points.clone();
        if let Some(l) = &self.last
            && out.last().is_none_or(|(k, _)| *k != l.0)
        {
            out.push(l.clone());
        }
        out
    }

    /// The kept values in order, the last included.
    pub fn values(&self) -> Vec<T> {
        self.points().into_iter().map(|(_, v)| v).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole() {
        let mut s = Sampled::new(8);
        for v in 0..8 {
            s.push(v * 10);
        }
        assert_eq!(s.values(), (0..8).map(|v| v * 10).collect::<Vec<_>>());
    }

    #[test]
    fn long_series_stay_bounded_and_keep_the_ends() {
        let mut s = Sampled::new(100);
        for v in 0..1_000_000u64 {
            s.push(v);
        }
        let p = s.points();
        assert!(p.len() <= 101, "{}", p.len());
        assert!(p.len() > 50);
        assert_eq!(p[0], (0, 0));
        assert_eq!(*p.last().unwrap(), (999_999, 999_999));
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(s.pushed(), 1_000_000);
    }
}
