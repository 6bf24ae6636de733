//! The terminal workbench: an ASCII arena, arrow-key teleop that records
//! demonstrations, the worth initialisation, and live FSL with Fig. 10's worth chart.
//!
//! The loop polls input at a steady rate, advances learning within a time budget per
//! frame (so keys are answered within a frame at every speed), and redraws only when
//! something changed. The terminal is restored on every exit and on a panic: raw mode,
//! the alternate screen and any keyboard enhancement flags pushed.

pub mod app;
pub mod arena_view;
pub mod history;
pub mod view;

pub use app::{App, Screen, Setup};

use ratatui::crossterm::event::{
    self, Event, KeyboardEnhancementFlags, PopKeyboardEnhancementFlags, PushKeyboardEnhancementFlags,
};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::supports_keyboard_enhancement;
use std::io::stdout;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Frame period: at most about 60 redraws a second.
const FRAME: Duration = Duration::from_millis(16);

static KEYBOARD_FLAGS: AtomicBool = AtomicBool::new(false);

fn restore() {
    if KEYBOARD_FLAGS.swap(false, Ordering::SeqCst) {
        let _ = execute!(stdout(), PopKeyboardEnhancementFlags);
    }
    ratatui::restore();
}

/// Runs the workbench until the user quits.
pub fn run(mut app: App) -> std::io::Result<()> {
    // Our hook first, so that ratatui's (installed by init) restores the screen and
    // then ours pops the keyboard flags before the panic message prints.
    let prev = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        restore();
        prev(info);
    }));
    let mut terminal = ratatui::try_init()?;
    if supports_keyboard_enhancement().unwrap_or(false)
        && execute!(stdout(), PushKeyboardEnhancementFlags(KeyboardEnhancementFlags::REPORT_EVENT_TYPES)).is_ok()
    {
        KEYBOARD_FLAGS.store(true, Ordering::SeqCst);
    }
    let result = event_loop(&mut terminal, &mut app);
    restore();
    result
}

fn event_loop(terminal: &mut ratatui::DefaultTerminal, app: &mut App) -> std::io::Result<()> {
    let mut dirty = true;
    let mut next_frame = Instant::now();
    while !app.quit {
        if dirty {
            terminal.draw(|f| f.render_widget(&*app, f.area()))?;
            dirty = false;
        }
        // Wait for input until the next frame is due.
        let now = Instant::now();
        let wait = next_frame.saturating_duration_since(now);
        if event::poll(wait)? {
            // Drain everything pending, so held keys never queue up behind frames.
            loop {
                match event::read()? {
                    Event::Key(k) => app.on_key(k, Instant::now()),
                    Event::Resize(..) => {}
                    _ => {}
                }
                dirty = true;
                if app.quit || !event::poll(Duration::ZERO)? {
                    break;
                }
            }
        }
        let now = Instant::now();
        if now >= next_frame {
            next_frame = now + FRAME;
            if app.tick(now) {
                dirty = true;
            }
        }
    }
    Ok(())
}
