//! The arena widget: [`crate::draw`]'s characters in the workbench's colours.

use ratatui::buffer::Buffer;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::Widget;

use crate::draw::{Mark, Scene};

/// The arena widget: a [`Scene`] in the workbench's colours.
pub struct ArenaView<'a> {
    /// What is drawn.
    pub scene: Scene<'a>,
    /// The robot is drawn red (a failure just happened).
    pub flash: bool,
    /// The style of each of the scene's path layers.
    pub path_styles: &'a [Style],
}

/// The robot's style.
pub const ROBOT: Style = Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD);
/// An IR ray's style.
pub const RAY: Style = Style::new().fg(Color::Red);
/// The trail's style.
pub const TRAIL: Style = Style::new().fg(Color::Blue);
/// A goal's style.
pub const GOAL: Style = Style::new().fg(Color::Green).add_modifier(Modifier::BOLD);
/// A start's style.
pub const START: Style = Style::new().fg(Color::Cyan);
/// The walls' and obstacles' style.
pub const SOLID: Style = Style::new().fg(Color::Gray);

impl Widget for ArenaView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let robot = if self.flash { ROBOT.fg(Color::Red) } else { ROBOT };
        let style = |m: Mark| match m {
            Mark::Solid => SOLID,
            Mark::Trail => TRAIL,
            Mark::Path(k) => self.path_styles.get(k).copied().unwrap_or(TRAIL),
            Mark::Start => START,
            Mark::Goal => GOAL,
            Mark::Ray => RAY,
            Mark::Robot => robot,
        };
        self.scene.draw(area.width, area.height, &mut |x, y, ch, m| {
            if let Some(cell) = buf.cell_mut(Position::new(area.x + x, area.y + y)) {
                cell.set_char(ch).set_style(style(m));
            }
        });
    }
}
