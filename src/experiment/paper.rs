//! The paper's Table 1 (five runs on a real e-puck): the one statement of its rows, which
//! Table 1 on stdout and in `report.md`, the learning screen, and the calibration's
//! default target all read.

use serde::{Deserialize, Serialize};

/// The four figures of a Table 1 row: what the paper reports, what the calibration's
/// objective compares, and (as weights) how much each figure counts.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// Learning Duration Index.
    pub ldi: f64,
    /// Failure Rate 1.
    pub failure_rate_1: f64,
    /// Failure Rate 2.
    pub failure_rate_2: f64,
    /// Avg. Distance of the test routes, cm.
    pub distance_cm: f64,
}

/// The paper's SFSL row.
pub const PAPER_SFSL: Row = Row { ldi: 25.4, failure_rate_1: 8.8, failure_rate_2: 1.0, distance_cm: 107.09 };
/// The paper's FSL row.
pub const PAPER_FSL: Row = Row { ldi: 37.6, failure_rate_1: 87.3, failure_rate_2: 2.0, distance_cm: 124.001 };
/// Both rows with their labels, in the paper's order.
pub const PAPER: [(&str, Row); 2] = [("SFSL", PAPER_SFSL), ("FSL", PAPER_FSL)];

impl Row {
    /// The row in words, to one decimal (`LDI 37.6, Failure Rate 1 87.3, ...`).
    pub fn words(&self) -> String {
        format!(
            "LDI {:.1}, Failure Rate 1 {:.1}, Failure Rate 2 {}, distance {:.1} cm",
            self.ldi, self.failure_rate_1, self.failure_rate_2, self.distance_cm
        )
    }
}
