//! Arenas: the TOML schema of `arenas/*.toml` and its validation (`docs/model.md`, "Arenas").
//!
//! The schema is a contract other tools read too:
//!
//! ```toml
//! name = "training"            # optional
//! size_cm = [120.0, 80.0]      # required; walls on all four sides
//! deliberate_narrow_passages = false  # optional; true: gaps of 7-15 cm are meant
//! [[box]]                      # solid rectangles
//! center_cm = [30.0, 25.0]
//! size_cm = [12.0, 12.0]       # along x, along y before rotation
//! angle_deg = 0.0              # optional, counter-clockwise
//! [[cylinder]]                 # solid disks
//! center_cm = [90.0, 55.0]
//! radius_cm = 5.0
//! [[route]]                    # optional fixed start/goal pairs
//! start_cm = [10.0, 10.0]
//! heading_deg = 0.0            # optional; default facing the goal
//! goal_cm = [110.0, 70.0]
//! ```
//!
//! Every check names the file and, where the parser knows it, the line and column of
//! the offending value.

use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

use super::geometry::{Geometry, Solid};
use crate::error::{InputError, ValueError};
use crate::files::read_text_limited;

/// Largest arena side accepted.
pub const MAX_SIDE_CM: f64 = 1000.0;
/// Most shapes (boxes plus cylinders) accepted.
pub const MAX_SHAPES: usize = 10_000;
/// Smallest distance between a route's start and goal.
pub const MIN_ROUTE_CM: f64 = 5.0;
/// Largest angle a file may give, in degrees.
pub const MAX_ANGLE_DEG: f64 = 1e6;

/// The longest arena name (it is shown in tables, figures and exported files).
pub const MAX_NAME_CHARS: usize = 64;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ArenaFile {
    name: Option<Spanned<String>>,
    size_cm: Spanned<[f64; 2]>,
    #[serde(default)]
    deliberate_narrow_passages: bool,
    #[serde(default, rename = "box")]
    boxes: Vec<BoxSpec>,
    #[serde(default, rename = "cylinder")]
    cylinders: Vec<CylinderSpec>,
    #[serde(default, rename = "route")]
    routes: Vec<RouteSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BoxSpec {
    center_cm: Spanned<[f64; 2]>,
    size_cm: Spanned<[f64; 2]>,
    #[serde(default)]
    angle_deg: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderSpec {
    center_cm: Spanned<[f64; 2]>,
    radius_cm: Spanned<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RouteSpec {
    start_cm: Spanned<[f64; 2]>,
    #[serde(default)]
    heading_deg: Option<Spanned<f64>>,
    goal_cm: Spanned<[f64; 2]>,
}

/// A fixed start and goal of a test arena.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Where the robot starts (cm).
    pub start: [f64; 2],
    /// World heading in degrees (counter-clockwise from +x); `None`: facing the goal.
    pub heading_deg: Option<f64>,
    /// The goal (cm).
    pub goal: [f64; 2],
}

impl Route {
    /// The start heading in world radians.
    pub fn start_heading(&self) -> f64 {
        match self.heading_deg {
            Some(h) => h.to_radians(),
            None => (self.goal[1] - self.start[1]).atan2(self.goal[0] - self.start[0]),
        }
    }
}

/// A validated arena with its collision geometry.
#[derive(Debug, Clone)]
pub struct Arena {
    /// The arena's name (the file's, or its stem).
    pub name: String,
    /// Where it was read from (for messages and reports), or a label.
    pub source: PathBuf,
    /// FNV-1a hash of the file text, for reports.
    pub content_hash: u64,
    /// Width (cm, x).
    pub width: f64,
    /// Height (cm, y).
    pub height: f64,
    /// The obstacles.
    pub solids: Vec<Solid>,
    /// The test routes.
    pub routes: Vec<Route>,
    /// The file says its passages between the robot's diameter and 15 cm are meant
    /// (`deliberate_narrow_passages = true`; see [`super::passages`]).
    pub deliberate_narrow_passages: bool,
    pub(crate) geometry: Geometry,
}

impl Arena {
    /// Reads and validates an arena file for a robot of `robot_radius` cm.
    pub fn load(path: &Path, robot_radius: f64) -> Result<Arena, InputError> {
        let text = read_text_limited(path)?;
        Self::parse(path, &text, robot_radius)
    }

    /// Parses and validates arena text; `path` names the source in messages.
    pub fn parse(path: &Path, text: &str, robot_radius: f64) -> Result<Arena, InputError> {
        let file: ArenaFile = toml::from_str(text).map_err(|e| InputError::toml(path, text, &e))?;
        let at = |span: std::ops::Range<usize>, msg: String| InputError::at_offset(path, text, span.start, msg);
        let at_value = |span: std::ops::Range<usize>, e: ValueError| at(span, e.0);

        let size = *file.size_cm.get_ref();
        let size_span = file.size_cm.span();
        check_finite(&size, "size_cm").map_err(|e| at_value(size_span.clone(), e))?;
        if size[0] <= 0.0 || size[1] <= 0.0 {
            return Err(at(size_span, format!("size_cm must be positive, got [{}, {}]", size[0], size[1])));
        }
        if size[0] < 2.0 * robot_radius || size[1] < 2.0 * robot_radius {
            return Err(at(
                size_span,
                format!(
                    "size_cm must be at least the robot's diameter ({} cm) a side, got [{:e}, {:e}]",
                    2.0 * robot_radius,
                    size[0],
                    size[1]
                ),
            ));
        }
        if size[0] > MAX_SIDE_CM || size[1] > MAX_SIDE_CM {
            return Err(at(
                size_span,
                format!("size_cm [{}, {}] is over the limit of {MAX_SIDE_CM} cm a side", size[0], size[1]),
            ));
        }
        let (w, h) = (size[0], size[1]);
        let shapes = file.boxes.len() + file.cylinders.len();
        if shapes > MAX_SHAPES {
            return Err(InputError::invalid(path, format!("{shapes} shapes is over the limit of {MAX_SHAPES}")));
        }

        let mut solids = Vec::with_capacity(shapes);
        for (i, b) in file.boxes.iter().enumerate() {
            let n = i + 1;
            let c = *b.center_cm.get_ref();
            let s = *b.size_cm.get_ref();
            check_finite(&c, "center_cm").map_err(|m| at(b.center_cm.span(), format!("box {n}: {m}")))?;
            check_finite(&s, "size_cm").map_err(|m| at(b.size_cm.span(), format!("box {n}: {m}")))?;
            if s[0] <= 0.0 || s[1] <= 0.0 {
                return Err(at(
                    b.size_cm.span(),
                    format!("box {n}: size_cm must be positive, got [{}, {}]", s[0], s[1]),
                ));
            }
            let angle = match &b.angle_deg {
                Some(a) => degrees(*a.get_ref()).map_err(|m| at(a.span(), format!("box {n}: angle_deg {m}")))?,
                None => 0.0,
            };
            let solid = Solid::rect(c, [s[0] / 2.0, s[1] / 2.0], angle.to_radians());
            let (lo, hi) = solid.bounds();
            if lo[0] < 0.0 || lo[1] < 0.0 || hi[0] > w || hi[1] > h {
                return Err(at(
                    b.center_cm.span(),
                    format!(
                        "box {n} is not wholly inside the {w} x {h} cm arena (it spans x {:.2}..{:.2}, y {:.2}..{:.2})",
                        lo[0], hi[0], lo[1], hi[1]
                    ),
                ));
            }
            solids.push(solid);
        }
        for (i, cy) in file.cylinders.iter().enumerate() {
            let n = i + 1;
            let c = *cy.center_cm.get_ref();
            let r = *cy.radius_cm.get_ref();
            check_finite(&c, "center_cm").map_err(|m| at(cy.center_cm.span(), format!("cylinder {n}: {m}")))?;
            if !(r.is_finite() && r > 0.0) {
                return Err(at(
                    cy.radius_cm.span(),
                    format!("cylinder {n}: radius_cm must be positive and finite, got {r}"),
                ));
            }
            if c[0] - r < 0.0 || c[1] - r < 0.0 || c[0] + r > w || c[1] + r > h {
                return Err(at(
                    cy.center_cm.span(),
                    format!("cylinder {n} is not wholly inside the {w} x {h} cm arena"),
                ));
            }
            solids.push(Solid::disk(c, r));
        }

        let geometry = Geometry::new(w, h, &solids, robot_radius);
        let mut routes = Vec::with_capacity(file.routes.len());
        for (i, r) in file.routes.iter().enumerate() {
            let n = i + 1;
            let s = *r.start_cm.get_ref();
            let g = *r.goal_cm.get_ref();
            check_finite(&s, "start_cm").map_err(|m| at(r.start_cm.span(), format!("route {n}: {m}")))?;
            check_finite(&g, "goal_cm").map_err(|m| at(r.goal_cm.span(), format!("route {n}: {m}")))?;
            let inside = |p: [f64; 2]| p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= w && p[1] <= h;
            if !inside(s) {
                return Err(at(
                    r.start_cm.span(),
                    format!("route {n}: start [{}, {}] is outside the arena", s[0], s[1]),
                ));
            }
            if !inside(g) {
                return Err(at(r.goal_cm.span(), format!("route {n}: goal [{}, {}] is outside the arena", g[0], g[1])));
            }
            if geometry.clearance(s) < robot_radius {
                return Err(at(
                    r.start_cm.span(),
                    format!(
                        "route {n}: a robot of radius {robot_radius} cm at the start [{}, {}] would overlap a solid or a wall",
                        s[0], s[1]
                    ),
                ));
            }
            if geometry.point_in_solid(g) {
                return Err(at(r.goal_cm.span(), format!("route {n}: goal [{}, {}] is inside a solid", g[0], g[1])));
            }
            let d = ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2)).sqrt();
            if d < MIN_ROUTE_CM {
                return Err(at(
                    r.goal_cm.span(),
                    format!("route {n}: goal is {d:.2} cm from the start, less than {MIN_ROUTE_CM} cm"),
                ));
            }
            let heading_deg = match &r.heading_deg {
                Some(hd) => {
                    Some(degrees(*hd.get_ref()).map_err(|m| at(hd.span(), format!("route {n}: heading_deg {m}")))?)
                }
                None => None,
            };
            routes.push(Route { start: s, heading_deg, goal: g });
        }

        let name = match &file.name {
            Some(n) => {
                let s = n.get_ref();
                if s.chars().count() > MAX_NAME_CHARS || s.chars().any(char::is_control) {
                    return Err(at(
                        n.span(),
                        format!(
                            "name must be at most {MAX_NAME_CHARS} characters, without control characters, got `{}`",
                            crate::error::shown(s)
                        ),
                    ));
                }
                s.clone()
            }
            // The file's stem, its control characters (a file name may hold them) shown as `?`.
            None => path.file_stem().map_or_else(
                || "arena".to_string(),
                |s| {
                    s.to_string_lossy()
                        .chars()
                        .map(|c| if c.is_control() { '?' } else { c })
                        .take(MAX_NAME_CHARS)
                        .collect()
                },
            ),
        };
        Ok(Arena {
            name,
            source: path.to_path_buf(),
            content_hash: crate::files::fnv1a(text.as_bytes()),
            width: w,
            height: h,
            solids,
            routes,
            deliberate_narrow_passages: file.deliberate_narrow_passages,
            geometry,
        })
    }
}

impl Arena {
    /// Whether `p` (cm) lies inside or on a solid of the arena file (walls not counted):
    /// what a picture of the arena fills.
    pub fn in_solid(&self, p: [f64; 2]) -> bool {
        self.geometry.clearance_to_shapes(p) <= 0.0
    }

    /// The first point (scanning rows of 1 cm from the lower left) where a robot of
    /// `radius` cm is clear of every solid and wall by a centimetre: where to put a robot
    /// in an arena without routes.
    pub fn free_point(&self, radius: f64) -> Option<[f64; 2]> {
        let (nx, ny) = (self.width.floor() as i64, self.height.floor() as i64);
        (0..=ny)
            .flat_map(|y| (0..=nx).map(move |x| [x as f64, y as f64]))
            .find(|&p| p[0] >= radius && p[1] >= radius && self.geometry.clearance(p) >= radius + 1.0)
    }
}

fn check_finite(v: &[f64; 2], what: &str) -> Result<(), ValueError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!("{what} must be finite numbers, got [{}, {}]", v[0], v[1]).into())
    }
}

/// FNV-1a, 64 bits: a stable content hash for reports (not for security).
/// An angle of a file, reduced to [-180, 180] in double precision (the collision code
/// works in single precision, where a huge angle would lose every digit); an angle already
/// in that range is kept bit for bit. Angles beyond a million degrees are refused as
/// mistakes.
fn degrees(v: f64) -> Result<f64, ValueError> {
    if !v.is_finite() {
        return Err(format!("must be finite, got {v}").into());
    }
    if v.abs() > MAX_ANGLE_DEG {
        return Err(format!("must be within [-{MAX_ANGLE_DEG}, {MAX_ANGLE_DEG}] degrees, got {v}").into());
    }
    Ok(v - 360.0 * (v / 360.0).round())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Arena, InputError> {
        Arena::parse(Path::new("t.toml"), text, 3.5)
    }

    #[test]
    fn minimal_arena_parses() {
        let a = parse("size_cm = [120.0, 80.0]\n").unwrap();
        assert_eq!((a.width, a.height), (120.0, 80.0));
        assert_eq!(a.name, "t");
        assert!(a.solids.is_empty());
    }

    fn err(text: &str) -> InputError {
        parse(text).unwrap_err()
    }

    #[test]
    fn syntax_error_has_line_and_column() {
        let e = err("size_cm = [120.0, 80.0]\n[[box]\n");
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.column.is_some());
    }

    #[test]
    fn unknown_key_is_rejected_with_its_line() {
        let e = err("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [10.0, 10.0]\nsize_cm = [2.0, 2.0]\ncolour = 3\n");
        assert!(e.message.contains("unknown field"), "{e}");
        assert_eq!(e.line, Some(5), "{e}");
    }

    #[test]
    fn missing_and_mistyped_fields() {
        assert!(err("name = \"x\"\n").message.contains("size_cm"));
        let e = err("size_cm = [120.0, \"80\"]\n");
        assert_eq!(e.line, Some(1), "{e}");
        let e = err("size_cm = [120.0, 80.0]\n[[cylinder]]\ncenter_cm = [10.0, 10.0]\n");
        assert!(e.message.contains("radius_cm"), "{e}");
    }

    #[test]
    fn non_finite_and_non_positive_values() {
        assert!(err("size_cm = [nan, 80.0]\n").message.contains("finite"));
        assert!(err("size_cm = [0.0, 80.0]\n").message.contains("positive"));
        let e = err("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [10.0, 10.0]\nsize_cm = [-2.0, 2.0]\n");
        assert!(e.message.contains("box 1") && e.message.contains("positive"), "{e}");
        assert_eq!(e.line, Some(4));
        let e = err("size_cm = [120.0, 80.0]\n[[cylinder]]\ncenter_cm = [10.0, 10.0]\nradius_cm = inf\n");
        assert!(e.message.contains("cylinder 1"), "{e}");
    }

    #[test]
    fn shapes_must_be_inside() {
        let e = err("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [118.0, 10.0]\nsize_cm = [6.0, 2.0]\n");
        assert!(e.message.contains("not wholly inside"), "{e}");
        assert_eq!(e.line, Some(3));
        // A rotated box whose corners poke out.
        let e =
            err("size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [5.0, 40.0]\nsize_cm = [9.0, 9.0]\nangle_deg = 45.0\n");
        assert!(e.message.contains("not wholly inside"), "{e}");
        let e = err("size_cm = [120.0, 80.0]\n[[cylinder]]\ncenter_cm = [3.0, 40.0]\nradius_cm = 4.0\n");
        assert!(e.message.contains("not wholly inside"), "{e}");
    }

    #[test]
    fn route_checks() {
        let base = "size_cm = [120.0, 80.0]\n[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [10.0, 10.0]\n";
        let e = err(&format!("{base}[[route]]\nstart_cm = [130.0, 10.0]\ngoal_cm = [50.0, 50.0]\n"));
        assert!(e.message.contains("outside"), "{e}");
        let e = err(&format!("{base}[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [10.0, 90.0]\n"));
        assert!(e.message.contains("goal") && e.message.contains("outside"), "{e}");
        // The robot (3.5 cm) at 7 cm from the box centre overlaps the box (half 5 cm).
        let e = err(&format!("{base}[[route]]\nstart_cm = [67.0, 40.0]\ngoal_cm = [10.0, 10.0]\n"));
        assert!(e.message.contains("overlap"), "{e}");
        assert_eq!(e.line, Some(6));
        let e = err(&format!("{base}[[route]]\nstart_cm = [2.0, 40.0]\ngoal_cm = [30.0, 10.0]\n"));
        assert!(e.message.contains("overlap"), "{e}");
        let e = err(&format!("{base}[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [61.0, 41.0]\n"));
        assert!(e.message.contains("inside a solid"), "{e}");
        let e = err(&format!("{base}[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [13.0, 13.0]\n"));
        assert!(e.message.contains("less than 5"), "{e}");
        let ok = parse(&format!("{base}[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [110.0, 70.0]\n")).unwrap();
        assert_eq!(ok.routes.len(), 1);
        assert!((ok.routes[0].start_heading() - (60.0f64).atan2(100.0)).abs() < 1e-12);
    }

    #[test]
    fn limits() {
        assert!(err("size_cm = [1200.0, 80.0]\n").message.contains("limit"));
        let mut t = String::from("size_cm = [1000.0, 1000.0]\n");
        for i in 0..10_001 {
            t.push_str(&format!("[[cylinder]]\ncenter_cm = [{}.0, 500.0]\nradius_cm = 0.01\n", 1 + i % 900));
        }
        assert!(err(&t).message.contains("over the limit of 10000"));
    }
}
