//! Demonstrations: the CSV files (and the names of new recordings), the scripted
//! supervisor, and what demonstrations give the learners.

pub(crate) mod file;
pub(crate) mod supervisor;

pub use file::{DemoRow, DemoWriter, HEADER, MAX_DEMO_BYTES, MAX_DEMO_ROWS, new_recording_path, pairs, parse, read};
pub use supervisor::{DemoSummary, Supervisor, drive, write_demo};

use crate::config::Config;
use crate::learn::Supervision;

/// Fig. 5's counts and the least-squares fit of the rows the configuration selects
/// (`init.rows`: the avoid rows by default). The batch and the workbench both call this.
pub fn supervision(rows: &[DemoRow], cfg: &Config) -> Supervision {
    Supervision::new(pairs(rows, cfg.init.rows), cfg)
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
