//! How fast the live screens run: the speed keys learning and compare share
//! ([`Pacing`]), and what a new run takes over from the last one ([`Pace`]).

use ratatui::crossterm::event::KeyCode;
use std::time::Duration;

use super::rule_view::View;

/// Steps per frame of the speed control.
pub const SPEEDS: [u32; 13] = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096];
/// Time spent learning per frame at "fastest".
pub const FAST_BUDGET: Duration = Duration::from_millis(14);

/// How the run was set up, and how fast it goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    /// The plotted rule (0-based).
    pub rule: usize,
    /// The speed (its pause aside: a new run opens paused, or running in compare).
    pub pacing: Pacing,
    /// The picture of the plotted rule.
    pub view: View,
}

impl Default for Pace {
    fn default() -> Pace {
        Pace {
            rule: crate::control::fuzzy::RULE_23,
            pacing: Pacing { speed_index: 0, fastest: false, paused: false },
            view: View::Ranked,
        }
    }
}

/// The pacing keys learning and compare share: space pauses and resumes, + and - change
/// the steps a frame, f goes as fast as a frame's time allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pacing {
    /// Index into [`SPEEDS`].
    pub speed_index: usize,
    pub fastest: bool,
    pub paused: bool,
}

impl Pacing {
    /// Answers a pacing key; whether `code` was one.
    pub fn on_key(&mut self, code: KeyCode) -> bool {
        match code {
            KeyCode::Char(' ') => self.paused = !self.paused,
            KeyCode::Char('+') | KeyCode::Char('=') => {
                self.fastest = false;
                self.speed_index = (self.speed_index + 1).min(SPEEDS.len() - 1);
            }
            KeyCode::Char('-') => {
                self.fastest = false;
                self.speed_index = self.speed_index.saturating_sub(1);
            }
            KeyCode::Char('f') => self.fastest = !self.fastest,
            _ => return false,
        }
        true
    }

    /// Control steps a frame at the speed set (not at "fastest").
    pub fn speed(&self) -> u32 {
        SPEEDS[self.speed_index]
    }

    /// Steps this frame may take: none paused, all the frame's time allows at fastest.
    pub fn steps(&self) -> u32 {
        if self.paused {
            0
        } else if self.fastest {
            u32::MAX
        } else {
            self.speed()
        }
    }

    /// What the speed keys set, for the status line: the speed, and while paused that it
    /// applies once space runs again (`+` `-` `f` once said nothing while paused).
    pub fn note(&self) -> String {
        let speed = if self.fastest {
            "fastest: as many steps as a frame's time allows".to_string()
        } else {
            format!("speed ×{} steps a frame", self.speed())
        };
        if self.paused { format!("{speed}, once space runs (paused now)") } else { speed }
    }

    /// "fastest" or "×N", paused or not.
    pub fn speed_label(&self) -> String {
        if self.fastest { "fastest".to_string() } else { format!("×{}", self.speed()) }
    }

    /// "paused", "fastest" or "×N".
    pub fn label(&self) -> String {
        if self.paused { "paused".to_string() } else { self.speed_label() }
    }
}
