//! Demonstrations: the CSV files (and the names of new recordings), the scripted
//! supervisor, and what demonstrations give the learners.

pub(crate) mod file;
pub mod quality;
pub(crate) mod supervisor;
pub(crate) mod teacher;

pub use file::{
    DemoRow, DemoWriter, HEADER, MAX_DEMO_BYTES, MAX_DEMO_ROWS, Stamp, new_recording_path, pairs, parse, read, stamp_of,
};
pub use supervisor::{DemoSummary, Supervisor, drive};
pub use teacher::{SideHabit, Style, drive_teacher, write_demo};

use crate::config::Config;
use crate::control::behaviour::Behaviour;
use crate::learn::Supervision;

/// Fig. 5's counts and the least-squares fit of the rows the configuration selects
/// (`init.rows`: the avoid rows by default), and what followed each of them in the
/// recording. The batch and the workbench both call this.
pub fn supervision(rows: &[DemoRow], cfg: &Config) -> Supervision {
    let picked: Vec<usize> = (0..rows.len())
        .filter(|&i| cfg.init.rows == crate::config::RowSelection::All || rows[i].mode == Behaviour::Avoid)
        .collect();
    let pairs = picked.iter().map(|&i| rows[i].pair()).collect();
    Supervision::new(pairs, cfg).with_followed(followed(rows, &picked, cfg))
}

/// Whether row `b` is the step after row `a` in one drive: the next index, and a move of
/// at most a few centimetres (a new leg or a new start is a jump).
pub(crate) fn continues(a: &DemoRow, b: &DemoRow) -> bool {
    b.t == a.t + 1.0 && (b.x_cm - a.x_cm).hypot(b.y_cm - a.y_cm) <= 12.0
}

/// What the step from row `a` to row `b` earned (Eqs. 10-11 on the recorded readings)
/// and whether it failed: a reading at the failure threshold, or a move backward (the
/// recovery after a failure, or a person backing up after a contact).
pub(crate) fn judged(a: &DemoRow, b: &DemoRow, reward: &crate::config::RewardConfig) -> (f64, bool) {
    let h = a.heading_deg.to_radians();
    let along = (b.x_cm - a.x_cm) * h.cos() + (b.y_cm - a.y_cm) * h.sin();
    let r = crate::control::reward::reward(reward, a.theta_deg, b.theta_deg, &b.groups, false, along < -0.3);
    (r.value, r.failure)
}

/// What followed each picked row (`picked`: indices into `rows`, in order).
fn followed(rows: &[DemoRow], picked: &[usize], cfg: &Config) -> Vec<Option<crate::learn::Followed>> {
    let pair_of: std::collections::HashMap<usize, usize> = picked.iter().enumerate().map(|(p, &i)| (i, p)).collect();
    let gamma = cfg.fsl.gamma;
    // Backward over the rows: the return of row i from row i + 1's.
    let mut ret = vec![0.0; rows.len()];
    let mut failed = vec![false; rows.len()];
    let mut passed = vec![false; rows.len()];
    let mut left = vec![0u32; rows.len()];
    for i in (0..rows.len().saturating_sub(1)).rev() {
        let (a, b) = (&rows[i], &rows[i + 1]);
        if a.mode != Behaviour::Avoid || !continues(a, b) {
            continue;
        }
        let (r, fail) = judged(a, b, &cfg.reward);
        let goes_on = !fail && b.mode == Behaviour::Avoid;
        ret[i] = r + if goes_on { gamma * ret[i + 1] } else { 0.0 };
        failed[i] = fail || (goes_on && failed[i + 1]);
        passed[i] = if goes_on { passed[i + 1] } else { !fail && b.mode == Behaviour::Seek };
        left[i] = 1 + if goes_on { left[i + 1] } else { 0 };
    }
    picked
        .iter()
        .map(|&i| {
            let b = rows.get(i + 1).filter(|b| continues(&rows[i], b))?;
            if rows[i].mode != Behaviour::Avoid {
                return None;
            }
            let (reward, failure) = judged(&rows[i], b, &cfg.reward);
            let next = if failure || b.mode != Behaviour::Avoid { None } else { pair_of.get(&(i + 1)).copied() };
            Some(crate::learn::Followed {
                reward,
                failure,
                next,
                ret: ret[i],
                failed_after: failed[i],
                passed: passed[i],
                steps_left: left[i],
            })
        })
        .collect()
}

/// The first `n` pairs (avoid rows) of a demonstration, with the rows between them.
pub fn first_pairs(rows: &[DemoRow], n: usize) -> Vec<DemoRow> {
    let mut k = 0;
    let mut out = Vec::new();
    for r in rows {
        if k >= n {
            break;
        }
        if r.mode == crate::control::behaviour::Behaviour::Avoid {
            k += 1;
        }
        out.push(*r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_pairs_counts_avoid_rows() {
        use crate::control::behaviour::Behaviour;
        use crate::sim::ir::Groups;
        let row = |mode| DemoRow {
            t: 0.0,
            x_cm: 0.0,
            y_cm: 0.0,
            heading_deg: 0.0,
            groups: Groups::default(),
            theta_deg: 0.0,
            action_deg: 0.0,
            mode,
        };
        let rows = vec![
            row(Behaviour::Seek),
            row(Behaviour::Avoid),
            row(Behaviour::Seek),
            row(Behaviour::Avoid),
            row(Behaviour::Avoid),
        ];
        let f = first_pairs(&rows, 2);
        assert_eq!(f.len(), 4);
        assert_eq!(f.iter().filter(|r| r.mode == Behaviour::Avoid).count(), 2);
    }
}

#[cfg(test)]
mod outcome_tests {
    use super::*;
    use crate::control::fuzzy::Antecedents;
    use crate::learn::init;
    use crate::sim::ir::Groups;

    /// A row of a drive along +x at `x`, reading `front` ahead, given `action_deg`.
    fn row(t: usize, x: f64, front: f64, action_deg: f64) -> DemoRow {
        let groups = Groups { left: 0.0, front, right: 0.0 };
        let mode = if front >= 100.0 { Behaviour::Avoid } else { Behaviour::Seek };
        DemoRow { t: t as f64, x_cm: x, y_cm: 40.0, heading_deg: 0.0, groups, theta_deg: 0.0, action_deg, mode }
    }

    /// Two drives at a wall, by hand. One goes straight on into it: its readings climb to
    /// the failure threshold and the robot is moved back (the recovery); every pair of it
    /// failed after. The other turns away and passes: the obstacle leaves the sensors.
    fn recording() -> Vec<DemoRow> {
        vec![
            // Straight on, 0°: 300, 1200, then 2600 (N >= 2500: a failure), moved back 5 cm.
            row(0, 10.0, 300.0, 0.0),
            row(1, 11.0, 1200.0, 0.0),
            row(2, 12.0, 2600.0, 0.0),
            row(3, 7.0, 400.0, 0.0),
            row(4, 8.0, 0.0, 0.0),
            // A jump to another place: a new drive (no outcome across it).
            // Turning hard left, -45°: 300, 200, then nothing ahead (goal seeking).
            row(5, 60.0, 300.0, -45.0),
            row(6, 61.0, 200.0, -45.0),
            row(7, 62.0, 0.0, 0.0),
        ]
    }

    #[test]
    fn pairs_that_drove_into_the_wall_count_against_their_candidate() {
        let cfg = Config::default();
        let s = supervision(&recording(), &cfg);
        // Avoid rows: 0, 1, 2, 3 (the first drive), 5, 6 (the second).
        assert_eq!(s.pairs.len(), 6);
        let f: Vec<crate::learn::Followed> = s.followed.iter().map(|f| f.unwrap()).collect();
        // Row 1 -> 2 reads 2600: a failure; rows 0 and 1 failed after; row 2 -> 3 moved
        // back: a failure too.
        assert_eq!(f.iter().map(|f| f.failure).collect::<Vec<_>>(), [false, true, true, false, false, false]);
        assert!(f[0].failed_after && f[1].failed_after && !f[3].failed_after);
        // Row 0's return: Eq. 10 of the step to 1200 (theta unchanged: -0.05), then the
        // failure's -1 discounted: -0.05 + 0.9 * -1 = -0.95; it did not pass.
        assert!((f[0].ret - -0.95).abs() < 1e-12 && !f[0].passed);
        // The second drive passed: -0.05 + 0.9 * -0.05, two steps to its end.
        assert!((f[4].ret - -0.095).abs() < 1e-12 && f[4].passed && f[4].steps_left == 2);
        assert_eq!(f[4].next, Some(5));
        // Weighted: the failed pairs weigh -1, the passing ones 1 (above the mean return).
        let w = init::outcome_weights(&s, cfg.teach.outcome_beta);
        assert_eq!(&w[..3], &[-1.0, -1.0, -1.0]);
        assert_eq!(&w[4..], &[1.0, 1.0]);
        // The rule of a wall ahead (theta Zero, front Near, sides Far): its 0° counted
        // against, -45° for.
        let a = Antecedents::new(&cfg);
        let v = init::weighted_count(&s.pairs, &w, &a, cfg.init.top_rules);
        let rule = a.firing(&s.pairs[2].groups, 0.0).rules[0] as usize;
        assert!(v[rule][6] < 0.0 && v[rule][0] > 0.0, "{:?}", v[rule]);
        let start = init::outcome_worths(&v, 0.3, 0.5, 5.0);
        assert!(start.0[rule][6] < start.0[rule][3], "the failed 0° starts below an untried -15°");
        assert!(start.0[rule][0] > start.0[rule][3], "the passing -45° above it");
        // On the learner's scale: 0° at the failure's return, -45° at the pass's with the
        // bonus; the untried at 0.
        let r = init::return_worths(&s, &a, cfg.init.top_rules, 0.5, 0.9, 0.0, 0.0);
        assert!(r.0[rule][6] < -0.5 && r.0[rule][0] > 0.3 && r.0[rule][3] == 0.0, "{:?}", r.0[rule]);
    }
}
