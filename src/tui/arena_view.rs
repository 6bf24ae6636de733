//! The arena widget: [`crate::draw`]'s characters in the workbench's colours.

use ratatui::buffer::Buffer;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::Widget;

use crate::draw::RasterCache;
use crate::draw::{self, Mark, Scene};
use crate::sim::{Arena, Percept, Pose};

/// A path drawn over the arena (test routes), in its glyph and style.
#[derive(Debug, Clone, Copy)]
pub struct PathLayer<'a> {
    /// The path's points.
    pub points: &'a [[f64; 2]],
    /// The glyph of its cells.
    pub glyph: char,
    /// Their style.
    pub style: Style,
}

/// The arena widget; every field but the arena is optional.
pub struct ArenaView<'a> {
    /// The arena drawn.
    pub arena: &'a Arena,
    /// Its solid cells, per size.
    pub cache: &'a RasterCache,
    /// The robot, if drawn.
    pub robot: Option<Pose>,
    /// The robot is drawn red (a failure just happened).
    pub flash: bool,
    /// The sensors' rays, if drawn.
    pub percept: Option<&'a Percept>,
    /// The goal marker.
    pub goal: Option<[f64; 2]>,
    /// The start marker.
    pub start: Option<[f64; 2]>,
    /// The trail's points, oldest first.
    pub trail: &'a mut dyn Iterator<Item = [f64; 2]>,
    /// Test paths, each its own glyph.
    pub paths: &'a [PathLayer<'a>],
    /// More starts and goals (the routes of a test arena).
    pub starts: &'a [[f64; 2]],
    /// Numbered goals of the routes.
    pub goals: &'a [[f64; 2]],
    /// Number the starts and goals of `starts` and `goals` (route k: `Sk`, `Gk`).
    pub numbered: bool,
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
        let layers: Vec<draw::PathLayer> =
            self.paths.iter().map(|l| draw::PathLayer { points: l.points, glyph: l.glyph }).collect();
        let robot = if self.flash { ROBOT.fg(Color::Red) } else { ROBOT };
        let style = |m: Mark| match m {
            Mark::Solid => SOLID,
            Mark::Trail => TRAIL,
            Mark::Path(k) => self.paths[k].style,
            Mark::Start => START,
            Mark::Goal => GOAL,
            Mark::Ray => RAY,
            Mark::Robot => robot,
        };
        let scene = Scene {
            arena: self.arena,
            cache: self.cache,
            robot: self.robot,
            percept: self.percept,
            goal: self.goal,
            start: self.start,
            trail: self.trail,
            paths: &layers,
            starts: self.starts,
            goals: self.goals,
            numbered: self.numbered,
        };
        scene.draw(area.width, area.height, &mut |x, y, ch, m| {
            if let Some(cell) = buf.cell_mut(Position::new(area.x + x, area.y + y)) {
                cell.set_char(ch).set_style(style(m));
            }
        });
    }
}
