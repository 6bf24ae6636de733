//! The arena in ASCII: `#` walls and solids, `o` the robot with its heading mark,
//! `.` the trail, `G` the goal, `S` the start, and the IR rays that see something.
//! One column is 1 cm and one row 2 cm when there is room (120 x 40 cells for the
//! default arena), scaled down evenly when there is less, keeping the cell aspect.

use ratatui::buffer::Buffer;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::Widget;
use std::cell::RefCell;

use crate::sim::ir::{SENSOR_ANGLES_DEG, SENSOR_DIRS};
use crate::sim::{Arena, Percept, Pose};

/// One rasterised arena: (arena key, columns, rows, solid cells).
type Raster = (u64, u16, u16, std::rc::Rc<Vec<bool>>);

/// The solid cells of one arena at one size, computed once per (arena, size).
#[derive(Debug, Default)]
pub struct RasterCache {
    entries: RefCell<Vec<Raster>>,
}

impl RasterCache {
    fn get(&self, arena: &Arena, scale: &Scale) -> std::rc::Rc<Vec<bool>> {
        let key = arena.content_hash ^ (arena.width.to_bits().rotate_left(7)) ^ arena.height.to_bits();
        let mut e = self.entries.borrow_mut();
        if let Some((_, _, _, v)) = e.iter().find(|(k, w, h, _)| *k == key && *w == scale.cols && *h == scale.rows) {
            return v.clone();
        }
        let mut cells = vec![false; scale.cols as usize * scale.rows as usize];
        for r in 0..scale.rows {
            for c in 0..scale.cols {
                let p = scale.center(c, r, arena.height);
                if arena.geometry.clearance_to_shapes(p) < scale.cm_per_col * 0.5 {
                    cells[r as usize * scale.cols as usize + c as usize] = true;
                }
            }
        }
        let v = std::rc::Rc::new(cells);
        if e.len() >= 6 {
            e.remove(0);
        }
        e.push((key, scale.cols, scale.rows, v.clone()));
        v
    }
}

/// How world centimetres map to cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Centimetres per column (a row is twice as tall).
    pub cm_per_col: f64,
    pub cols: u16,
    pub rows: u16,
}

impl Scale {
    /// The largest map that fits `area` with a one-cell wall border, at most 1 cm a column.
    pub fn fit(arena: &Arena, area: Rect) -> Option<Scale> {
        let aw = f64::from(area.width.saturating_sub(2));
        let ah = f64::from(area.height.saturating_sub(2));
        if aw < 8.0 || ah < 4.0 {
            return None;
        }
        let c = (arena.width / aw).max(arena.height / (2.0 * ah)).max(1.0);
        let cols = ((arena.width / c).ceil() as u16).min(aw as u16).max(1);
        let rows = ((arena.height / (2.0 * c)).ceil() as u16).min(ah as u16).max(1);
        Some(Scale { cm_per_col: c, cols, rows })
    }

    fn center(&self, col: u16, row: u16, height: f64) -> [f64; 2] {
        let c = self.cm_per_col;
        [(f64::from(col) + 0.5) * c, height - (f64::from(row) + 0.5) * 2.0 * c]
    }

    /// The cell of a world point, if inside.
    pub fn cell(&self, p: [f64; 2], height: f64) -> Option<(u16, u16)> {
        let c = self.cm_per_col;
        let col = (p[0] / c).floor();
        let row = ((height - p[1]) / (2.0 * c)).floor();
        if col < 0.0 || row < 0.0 || col >= f64::from(self.cols) || row >= f64::from(self.rows) {
            return None;
        }
        Some((col as u16, row as u16))
    }
}

/// A path drawn over the arena (test routes).
#[derive(Debug, Clone, Copy)]
pub struct PathLayer<'a> {
    pub points: &'a [[f64; 2]],
    pub glyph: char,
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

pub const ROBOT: Style = Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD);
pub const RAY: Style = Style::new().fg(Color::Red);
pub const TRAIL: Style = Style::new().fg(Color::Blue);
pub const GOAL: Style = Style::new().fg(Color::Green).add_modifier(Modifier::BOLD);
pub const START: Style = Style::new().fg(Color::Cyan);
pub const SOLID: Style = Style::new().fg(Color::Gray);

/// The heading mark for a world heading (radians).
pub fn heading_glyph(h: f64) -> (char, i32, i32) {
    let oct = ((h.rem_euclid(std::f64::consts::TAU)) / (std::f64::consts::PI / 4.0)).round() as i32 % 8;
    match oct {
        0 => ('>', 1, 0),
        1 => ('/', 1, -1),
        2 => ('^', 0, -1),
        3 => ('\\', -1, -1),
        4 => ('<', -1, 0),
        5 => ('/', -1, 1),
        6 => ('v', 0, 1),
        _ => ('\\', 1, 1),
    }
}

fn ray_glyph(a: f64) -> char {
    // Screen rows grow downwards; a world angle of 45 degrees draws as '/'.
    let oct = ((a.rem_euclid(std::f64::consts::PI)) / (std::f64::consts::PI / 4.0)).round() as i32 % 4;
    ['-', '/', '|', '\\'][oct as usize]
}

impl Widget for ArenaView<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let Some(s) = Scale::fit(self.arena, area) else { return };
        // Centre the map (with its walls) in the area.
        let x0 = area.x + (area.width - (s.cols + 2)) / 2 + 1;
        let y0 = area.y + (area.height - (s.rows + 2)) / 2 + 1;
        let h = self.arena.height;
        let mut put = |c: i32, r: i32, ch: char, st: Style| {
            if c < -1 || r < -1 || c > i32::from(s.cols) || r > i32::from(s.rows) {
                return;
            }
            let (x, y) = (i32::from(x0) + c, i32::from(y0) + r);
            if let Some(cell) = buf.cell_mut(Position::new(x as u16, y as u16)) {
                cell.set_char(ch).set_style(st);
            }
        };
        for c in -1..=i32::from(s.cols) {
            put(c, -1, '#', SOLID);
            put(c, i32::from(s.rows), '#', SOLID);
        }
        for r in 0..i32::from(s.rows) {
            put(-1, r, '#', SOLID);
            put(i32::from(s.cols), r, '#', SOLID);
        }
        let solid = self.cache.get(self.arena, &s);
        for r in 0..s.rows {
            for c in 0..s.cols {
                if solid[r as usize * s.cols as usize + c as usize] {
                    put(i32::from(c), i32::from(r), '#', SOLID);
                }
            }
        }
        for p in self.trail {
            if let Some((c, r)) = s.cell(p, h) {
                put(i32::from(c), i32::from(r), '.', TRAIL);
            }
        }
        for layer in self.paths {
            for &p in layer.points {
                if let Some((c, r)) = s.cell(p, h) {
                    put(i32::from(c), i32::from(r), layer.glyph, layer.style);
                }
            }
        }
        let digit = |k: usize| char::from_digit(((k + 1) % 10) as u32, 10).unwrap_or('?');
        for (mark, single, many, style) in [('S', self.start, self.starts, START), ('G', self.goal, self.goals, GOAL)] {
            if let Some(p) = single
                && let Some((c, r)) = s.cell(p, h)
            {
                put(i32::from(c), i32::from(r), mark, style);
            }
            for (k, p) in many.iter().enumerate() {
                if let Some((c, r)) = s.cell(*p, h) {
                    put(i32::from(c), i32::from(r), mark, style);
                    if self.numbered {
                        put(i32::from(c) + 1, i32::from(r), digit(k), style);
                    }
                }
            }
        }
        if let Some(pose) = self.robot {
            let robot_cell = s.cell(pose.pos(), h);
            if let Some(per) = self.percept {
                let (sh, chh) = pose.heading.sin_cos();
                for (k, (ca, sa)) in SENSOR_DIRS.iter().enumerate() {
                    let Some(d) = per.ray_cm[k] else { continue };
                    let dir = [chh * ca - sh * sa, sh * ca + chh * sa];
                    let a = pose.heading + SENSOR_ANGLES_DEG[k].to_radians();
                    let o = [pose.x + 3.5 * dir[0], pose.y + 3.5 * dir[1]];
                    let n = ((d / (s.cm_per_col * 0.5)).ceil() as usize).max(1);
                    for i in 0..=n {
                        let t = d * i as f64 / n as f64;
                        let p = [o[0] + t * dir[0], o[1] + t * dir[1]];
                        if let Some((c, r)) = s.cell(p, h)
                            && Some((c, r)) != robot_cell
                        {
                            put(i32::from(c), i32::from(r), ray_glyph(a), RAY);
                        }
                    }
                }
            }
            if let Some((c, r)) = robot_cell {
                let style = if self.flash { ROBOT.fg(Color::Red) } else { ROBOT };
                let (g, dc, dr) = heading_glyph(pose.heading);
                put(i32::from(c) + dc, i32::from(r) + dr, g, style);
                put(i32::from(c), i32::from(r), 'o', style);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_arena_is_one_cm_per_column_with_room() {
        let a = Arena::parse(std::path::Path::new("a.toml"), "size_cm = [120.0, 80.0]\n", 3.5).unwrap();
        let s = Scale::fit(&a, Rect::new(0, 0, 122, 42)).unwrap();
        assert_eq!((s.cm_per_col, s.cols, s.rows), (1.0, 120, 40));
        let s = Scale::fit(&a, Rect::new(0, 0, 62, 42)).unwrap();
        assert_eq!(s.cm_per_col, 2.0);
        assert_eq!((s.cols, s.rows), (60, 20));
        assert_eq!(s.cell([119.9, 0.1], 80.0), Some((59, 19)));
        assert_eq!(s.cell([0.0, 80.0], 80.0), Some((0, 0)));
        assert!(Scale::fit(&a, Rect::new(0, 0, 9, 5)).is_none());
    }

    #[test]
    fn heading_marks() {
        assert_eq!(heading_glyph(0.0).0, '>');
        assert_eq!(heading_glyph(std::f64::consts::FRAC_PI_2).0, '^');
        assert_eq!(heading_glyph(-std::f64::consts::FRAC_PI_2).0, 'v');
        assert_eq!(heading_glyph(std::f64::consts::PI).0, '<');
    }
}
