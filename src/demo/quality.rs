//! How good a recording is as teaching, judged over all of it as it is made: the share
//! of avoid pairs that drive straight on (0°), the share of turns to one side, and the
//! share of avoid pairs whose next step failed (Eq. 11's reading at the threshold, a
//! contact, or backing up). The workbench shows the warnings while a person drives (the
//! first five avoid rows' "all 0°" was once the only one); the batch and sweep print
//! them for a `--demos` file.
//!
//! The thresholds were set on the generated teachers (`sfsl demo --teacher`): the
//! scripted and consistent supervisors raise none, the careful, hasty, straight-on and
//! one-sided models and the shipped person recordings each raise theirs
//! (`tests::generated_teachers_and_recordings_are_told_apart`).

use super::DemoRow;
use crate::config::{Config, RewardConfig};
use crate::control::behaviour::Behaviour;

/// Avoid pairs (or turns, for the one-sided warning) before anything is judged.
pub const MIN_PAIRS: usize = 20;
/// Straight-on avoid pairs past this share are warned of.
pub const MAX_STRAIGHT: f64 = 0.5;
/// Turns to one side past this share are warned of.
pub const MAX_ONE_SIDE: f64 = 0.75;
/// Avoid pairs followed by a failure past this share are warned of.
pub const MAX_FAILED: f64 = 0.2;

/// What a recording's avoid pairs did, counted row by row.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Quality {
    /// Avoid rows: the pairs Fig. 5 counts.
    pub pairs: usize,
    /// Of them, those that drove straight on (0°).
    pub straight: usize,
    /// Of them, those that turned left (negative).
    pub left: usize,
    /// Of them, those that turned right (positive).
    pub right: usize,
    /// Avoid pairs whose next row goes on from them (the same drive).
    pub judged: usize,
    /// Of those, the pairs whose step failed.
    pub failed: usize,
    last: Option<DemoRow>,
}

/// One of a recording's faults as teaching.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// Mostly 0° in front of obstacles.
    Straight,
    /// Turns nearly all to one side.
    OneSided,
    /// Many avoid pairs led into a failure.
    IntoFailures,
}

impl Quality {
    /// Counts `row`, the recording's next row, its failures by Eq. 11 under `reward`.
    pub fn push(&mut self, row: &DemoRow, reward: &RewardConfig) {
        if let Some(a) = self.last.filter(|a| a.mode == Behaviour::Avoid && super::continues(a, row)) {
            self.judged += 1;
            self.failed += usize::from(super::judged(&a, row, reward).1);
        }
        if row.mode == Behaviour::Avoid {
            self.pairs += 1;
            match row.action_deg {
                a if a < 0.0 => self.left += 1,
                a if a > 0.0 => self.right += 1,
                _ => self.straight += 1,
            }
        }
        self.last = Some(*row);
    }

    /// The counts of `rows`.
    pub fn of(rows: &[DemoRow], cfg: &Config) -> Quality {
        let mut q = Quality::default();
        for r in rows {
            q.push(r, &cfg.reward);
        }
        q
    }

    /// The faults that hold so far (none before [`MIN_PAIRS`]), without their sentences:
    /// what a step checks.
    pub fn kinds(&self) -> Vec<Fault> {
        let share = |k: usize, n: usize| k as f64 / n.max(1) as f64;
        let turns = self.left + self.right;
        let holds = [
            (Fault::Straight, self.pairs >= MIN_PAIRS && share(self.straight, self.pairs) > MAX_STRAIGHT),
            (
                Fault::OneSided,
                self.pairs >= MIN_PAIRS
                    && turns >= MIN_PAIRS
                    && share(self.left.max(self.right), turns) >= MAX_ONE_SIDE,
            ),
            (
                Fault::IntoFailures,
                self.pairs >= MIN_PAIRS && self.judged >= MIN_PAIRS && share(self.failed, self.judged) > MAX_FAILED,
            ),
        ];
        holds.into_iter().filter(|&(_, h)| h).map(|(f, _)| f).collect()
    }

    /// The share behind `f` in percent, and the turns' side.
    fn figures(&self, f: Fault) -> (f64, &'static str) {
        let pct = |k: usize, n: usize| (100.0 * k as f64 / n.max(1) as f64).round();
        let side = if self.left > self.right { "left" } else { "right" };
        match f {
            Fault::Straight => (pct(self.straight, self.pairs), side),
            Fault::OneSided => (pct(self.left.max(self.right), self.left + self.right), side),
            Fault::IntoFailures => (pct(self.failed, self.judged), side),
        }
    }

    /// `f` in a few words, for a status line of 60 columns.
    pub fn brief(&self, f: Fault) -> String {
        let (p, side) = self.figures(f);
        match f {
            Fault::Straight => format!("{p}% of avoid pairs go straight on: turn away"),
            Fault::OneSided => format!("{p}% of turns go {side}: turn both ways"),
            Fault::IntoFailures => format!("{p}% of avoid pairs led to a failure: turn earlier"),
        }
    }

    /// `f` in a sentence, with its counts.
    pub fn sentence(&self, f: Fault) -> String {
        let (p, side) = self.figures(f);
        match f {
            Fault::Straight => {
                format!(
                    "{p}% of the {} avoid pairs drive straight on (0°): turn away in front of obstacles",
                    self.pairs
                )
            }
            Fault::OneSided => format!(
                "{p}% of the {} turns go {side}: turn away from each obstacle, on either side",
                self.left + self.right
            ),
            Fault::IntoFailures => format!(
                "{p}% of the avoid pairs were followed by a failure (Eq. 11: a side reading x4 or the front at the threshold, or a contact): turn earlier"
            ),
        }
    }

    /// The faults found so far, each with its sentence (empty before [`MIN_PAIRS`]).
    pub fn faults(&self) -> Vec<(Fault, String)> {
        self.kinds().into_iter().map(|f| (f, self.sentence(f))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Teacher;

    /// The generated teachers at their default pairs, seed 1, and the shipped recordings:
    /// the supervisors raise nothing (under 1% of their pairs fail), every person-like
    /// model and recording is told that its pairs lead into failures (43-69%), and the
    /// straight-on and one-sided ones of their own fault.
    #[test]
    fn generated_teachers_and_recordings_are_told_apart() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let cfg = Config::default();
        let arena = std::sync::Arc::new(
            crate::sim::Arena::load(&root.join("arenas/training.toml"), cfg.robot.radius_cm).unwrap(),
        );
        let faults = |q: &Quality| -> Vec<Fault> { q.faults().into_iter().map(|(f, _)| f).collect() };
        use Fault::*;
        for (teacher, want) in [
            (Teacher::Script, vec![]),
            (Teacher::Consistent, vec![]),
            (Teacher::Careful, vec![Straight, IntoFailures]),
            (Teacher::Hasty, vec![IntoFailures]),
            (Teacher::Straight, vec![Straight, IntoFailures]),
            (Teacher::OneSided, vec![OneSided, IntoFailures]),
        ] {
            let mut c = cfg.clone();
            c.supervisor.teacher = teacher;
            let mut rows = Vec::new();
            crate::demo::drive_teacher(arena.clone(), &c, teacher.default_pairs(), 1, |r| {
                rows.push(*r);
                Ok(())
            })
            .unwrap();
            let q = Quality::of(&rows, &c);
            assert_eq!(faults(&q), want, "{teacher:?}: {q:?}");
        }
        for (file, want) in [
            ("demos/training.csv", vec![]),
            ("demos/people/hasty.csv", vec![Straight, IntoFailures]),
            ("demos/people/late-steering.csv", vec![Straight, IntoFailures]),
            ("demos/people/left-turner.csv", vec![Straight, OneSided, IntoFailures]),
        ] {
            let q = Quality::of(&crate::demo::read(&root.join(file)).unwrap(), &cfg);
            assert_eq!(faults(&q), want, "{file}: {q:?}");
        }
        // Nothing is judged before MIN_PAIRS avoid pairs.
        let rows = crate::demo::read(&root.join("demos/people/hasty.csv")).unwrap();
        let few: Vec<DemoRow> = crate::demo::first_pairs(&rows, MIN_PAIRS - 1);
        assert!(Quality::of(&few, &cfg).faults().is_empty());
    }
}
