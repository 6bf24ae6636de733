//! The arena as characters, for every face that draws it: `#` walls and solids, `o` the
//! robot with its heading mark, `.` the trail, `G` the goal, `S` the start, and the IR
//! rays that see something. One column is 1 cm and one row 2 cm when there is room
//! (120 x 40 cells for the default arena), scaled down evenly when there is less,
//! keeping the cell aspect.
//!
//! A [`Scene`] says what is drawn and [`Scene::draw`] hands each cell's character and
//! [`Mark`] (what the cell shows) to the caller: the workbench styles the marks into its
//! terminal buffer, [`Scene::text`] writes plain text (the Python package's ANSI
//! render). No terminal library below this line.

use std::cell::RefCell;
use std::rc::Rc;

use crate::sim::ir::{SENSOR_ANGLES_DEG, SENSOR_DIRS};
use crate::sim::{Arena, Percept, Pose};

/// What a drawn cell shows (the workbench gives each its colour).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// The arena's border or an obstacle.
    Solid,
    /// The robot's trail.
    Trail,
    /// A point of path layer `k` ([`Scene::paths`]).
    Path(usize),
    /// A start, or its route's number.
    Start,
    /// A goal, or its route's number.
    Goal,
    /// An IR ray that sees something.
    Ray,
    /// The robot or its heading mark.
    Robot,
}

/// How world centimetres map to cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Centimetres per column (a row is twice as tall).
    pub cm_per_col: f64,
    /// Columns of the map (inside its border).
    pub cols: u16,
    /// Rows of the map (inside its border).
    pub rows: u16,
}

impl Scale {
    /// The largest map that fits `width` x `height` cells with a one-cell wall border, at
    /// most 1 cm a column; None when too small to draw.
    pub fn fit(arena: &Arena, width: u16, height: u16) -> Option<Scale> {
        let aw = f64::from(width.saturating_sub(2));
        let ah = f64::from(height.saturating_sub(2));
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

/// One rasterised arena: (arena key, columns, rows, solid cells).
type Raster = (u64, u16, u16, Rc<Vec<bool>>);

/// The solid cells of one arena at one size, computed once per (arena, size).
#[derive(Debug, Default)]
pub struct RasterCache {
    entries: RefCell<Vec<Raster>>,
}

impl RasterCache {
    fn get(&self, arena: &Arena, scale: &Scale) -> Rc<Vec<bool>> {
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
        let v = Rc::new(cells);
        if e.len() >= 6 {
            e.remove(0);
        }
        e.push((key, scale.cols, scale.rows, v.clone()));
        v
    }
}

/// A path drawn over the arena (a test route), in its own glyph.
#[derive(Debug, Clone, Copy)]
pub struct PathLayer<'a> {
    /// The path's points.
    pub points: &'a [[f64; 2]],
    /// The glyph of its cells.
    pub glyph: char,
}

/// What is drawn; every field but the arena is optional.
pub struct Scene<'a> {
    /// The arena drawn.
    pub arena: &'a Arena,
    /// Its solid cells, per size.
    pub cache: &'a RasterCache,
    /// The robot, if drawn.
    pub robot: Option<Pose>,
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

/// The heading mark for a world heading (radians), and the cell it goes in beside the
/// robot.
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

impl Scene<'_> {
    /// Draws the scene centred in `width` x `height` cells: `put(x, y, char, mark)` for
    /// each cell drawn, from the bottom layer up (a later call overwrites an earlier one
    /// in the same cell). Nothing is drawn when the area is too small.
    pub fn draw(self, width: u16, height: u16, put: &mut dyn FnMut(u16, u16, char, Mark)) {
        let Some(s) = Scale::fit(self.arena, width, height) else { return };
        // Centre the map (with its walls) in the area.
        let x0 = i32::from((width - (s.cols + 2)) / 2 + 1);
        let y0 = i32::from((height - (s.rows + 2)) / 2 + 1);
        let h = self.arena.height;
        let mut put = |c: i32, r: i32, ch: char, m: Mark| {
            if c < -1 || r < -1 || c > i32::from(s.cols) || r > i32::from(s.rows) {
                return;
            }
            let (x, y) = (x0 + c, y0 + r);
            if x >= 0 && y >= 0 && x < i32::from(width) && y < i32::from(height) {
                put(x as u16, y as u16, ch, m);
            }
        };
        for c in -1..=i32::from(s.cols) {
            put(c, -1, '#', Mark::Solid);
            put(c, i32::from(s.rows), '#', Mark::Solid);
        }
        for r in 0..i32::from(s.rows) {
            put(-1, r, '#', Mark::Solid);
            put(i32::from(s.cols), r, '#', Mark::Solid);
        }
        let solid = self.cache.get(self.arena, &s);
        for r in 0..s.rows {
            for c in 0..s.cols {
                if solid[r as usize * s.cols as usize + c as usize] {
                    put(i32::from(c), i32::from(r), '#', Mark::Solid);
                }
            }
        }
        for p in self.trail {
            if let Some((c, r)) = s.cell(p, h) {
                put(i32::from(c), i32::from(r), '.', Mark::Trail);
            }
        }
        for (k, layer) in self.paths.iter().enumerate() {
            for &p in layer.points {
                if let Some((c, r)) = s.cell(p, h) {
                    put(i32::from(c), i32::from(r), layer.glyph, Mark::Path(k));
                }
            }
        }
        let digit = |k: usize| char::from_digit(((k + 1) % 10) as u32, 10).unwrap_or('?');
        for (ch, single, many, mark) in
            [('S', self.start, self.starts, Mark::Start), ('G', self.goal, self.goals, Mark::Goal)]
        {
            if let Some(p) = single
                && let Some((c, r)) = s.cell(p, h)
            {
                put(i32::from(c), i32::from(r), ch, mark);
            }
            for (k, p) in many.iter().enumerate() {
                if let Some((c, r)) = s.cell(*p, h) {
                    put(i32::from(c), i32::from(r), ch, mark);
                    if self.numbered {
                        put(i32::from(c) + 1, i32::from(r), digit(k), mark);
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
                            put(i32::from(c), i32::from(r), ray_glyph(a), Mark::Ray);
                        }
                    }
                }
            }
            if let Some((c, r)) = robot_cell {
                let (g, dc, dr) = heading_glyph(pose.heading);
                put(i32::from(c) + dc, i32::from(r) + dr, g, Mark::Robot);
                put(i32::from(c), i32::from(r), 'o', Mark::Robot);
            }
        }
    }

    /// The scene as `width` x `height` characters, one line a row, trailing spaces cut.
    pub fn text(self, width: u16, height: u16) -> String {
        let mut grid = vec![vec![' '; usize::from(width)]; usize::from(height)];
        self.draw(width, height, &mut |x, y, ch, _| grid[usize::from(y)][usize::from(x)] = ch);
        let mut out = String::new();
        for row in grid {
            let line: String = row.into_iter().collect();
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_arena_is_one_cm_per_column_with_room() {
        let a = Arena::parse(std::path::Path::new("a.toml"), "size_cm = [120.0, 80.0]\n", 3.5).unwrap();
        let s = Scale::fit(&a, 122, 42).unwrap();
        assert_eq!((s.cm_per_col, s.cols, s.rows), (1.0, 120, 40));
        let s = Scale::fit(&a, 62, 42).unwrap();
        assert_eq!(s.cm_per_col, 2.0);
        assert_eq!((s.cols, s.rows), (60, 20));
        assert_eq!(s.cell([119.9, 0.1], 80.0), Some((59, 19)));
        assert_eq!(s.cell([0.0, 80.0], 80.0), Some((0, 0)));
        assert!(Scale::fit(&a, 9, 5).is_none());
    }

    #[test]
    fn heading_marks() {
        assert_eq!(heading_glyph(0.0).0, '>');
        assert_eq!(heading_glyph(std::f64::consts::FRAC_PI_2).0, '^');
        assert_eq!(heading_glyph(-std::f64::consts::FRAC_PI_2).0, 'v');
        assert_eq!(heading_glyph(std::f64::consts::PI).0, '<');
    }

    #[test]
    fn text_draws_the_border_robot_goal_and_start() {
        let a = Arena::parse(std::path::Path::new("a.toml"), "size_cm = [120.0, 80.0]\n", 3.5).unwrap();
        let cache = RasterCache::default();
        let mut none = std::iter::empty();
        let t = Scene {
            arena: &a,
            cache: &cache,
            robot: Some(Pose { x: 60.5, y: 40.5, heading: 0.0 }),
            percept: None,
            goal: Some([100.5, 40.5]),
            start: Some([10.5, 10.5]),
            trail: &mut none,
            paths: &[],
            starts: &[],
            goals: &[],
            numbered: false,
        }
        .text(122, 42);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 42);
        assert_eq!(lines[0], "#".repeat(122));
        // Row 1 + (80 - 40.5) / 2 = 20.75 -> row 20 of the map, line 20 (after the border).
        assert_eq!(&lines[20][61..63], "o>", "{}", lines[20]);
        assert_eq!(&lines[20][101..102], "G");
        assert_eq!(&lines[35][11..12], "S");
    }
}
