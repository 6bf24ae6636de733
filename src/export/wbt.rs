//! An arena as a Webots world (`.wbt`, Webots R2023b and later): a `RectangleArena` of
//! the arena's size, every box and cylinder as a solid at its pose, the goal of one route
//! (the first, or `--route N`: one world per route) as a flat marker (not solid, as in
//! the model), and an `E-puck` at that route's start facing its heading (without routes, at the first free point from the
//! lower left, facing +x), with a GPS and a compass on its turret and the goal (x y, m)
//! as its `controllerArgs`. Webots is z-up (ENU) in metres with the arena's
//! centre at the origin; the arena's x and y (cm, y up) map to x and y.

use super::{literal, vrml_string};
use crate::sim::Arena;
use crate::sim::geometry::Solid;

/// The height of obstacles and walls (m): above the e-puck's IR sensors.
pub const OBSTACLE_HEIGHT_M: f64 = 0.05;

/// A GPS and a compass on the e-puck's turret slot: what a controller needs to compute
/// the goal angle theta in simulation.
const TURRET: &str = "  turretSlot [\n    GPS {\n    }\n    Compass {\n    }\n  ]\n";

const PROTO: &str = "https://raw.githubusercontent.com/cyberbotics/webots/R2023b/projects";

/// The world text of `arena` with its first route; `controller` names the e-puck's
/// controller (a directory of the Webots project's `controllers/`), `"<extern>"` for an
/// external one.
pub fn world(arena: &Arena, controller: &str, robot_radius: f64) -> String {
    world_of_route(arena, 0, controller, robot_radius)
}

/// [`world`] with route `number` (1-based, as `--route` gives it): a route the arena
/// does not have is bad input naming `--route` (an arena without routes has the world of
/// route 1, with no start and goal).
pub fn world_of_route_number(
    arena: &Arena,
    number: usize,
    controller: &str,
    robot_radius: f64,
) -> Result<String, crate::error::InputError> {
    let n = arena.routes.len();
    if number == 0 || (number > n && !(number == 1 && n == 0)) {
        return Err(crate::error::InputError::invalid(
            "--route".as_ref(),
            format!(
                "{} has {}: give a route from 1 to {n}, got {number}",
                arena.name,
                crate::error::count(n as u64, "route")
            ),
        ));
    }
    Ok(world_of_route(arena, number - 1, controller, robot_radius))
}

/// [`world`] with route `route` (0-based; past the last, the arena without a route).
pub fn world_of_route(arena: &Arena, route: usize, controller: &str, robot_radius: f64) -> String {
    let (cx, cy) = (arena.width / 2.0, arena.height / 2.0);
    let m = |v: f64| literal(round_m(v / 100.0));
    let pos = |p: [f64; 2]| format!("{} {}", m(p[0] - cx), m(p[1] - cy));
    let mut w = format!(
        "#VRML_SIM R2023b utf8\n\
         \n\
         EXTERNPROTO \"{PROTO}/objects/backgrounds/protos/TexturedBackground.proto\"\n\
         EXTERNPROTO \"{PROTO}/objects/backgrounds/protos/TexturedBackgroundLight.proto\"\n\
         EXTERNPROTO \"{PROTO}/objects/floors/protos/RectangleArena.proto\"\n\
         EXTERNPROTO \"{PROTO}/robots/gctronic/e-puck/protos/E-puck.proto\"\n\
         \n\
         WorldInfo {{\n  info [\n    \"{name}: written by sfsl {version} from {source}\"\n  ]\n  basicTimeStep 16\n}}\n\
         Viewpoint {{\n  orientation 0 1 0 1.5708\n  position 0 0 {view}\n}}\n\
         TexturedBackground {{\n}}\n\
         TexturedBackgroundLight {{\n}}\n\
         RectangleArena {{\n  floorSize {fw} {fh}\n  floorTileSize 0.2 0.2\n  wallThickness 0.01\n  wallHeight {h}\n}}\n",
        name = vrml_string(&arena.name),
        version = env!("CARGO_PKG_VERSION"),
        source = vrml_string(&arena.source.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned())),
        view = literal(round_m(arena.width.max(arena.height) / 100.0 * 1.6)),
        fw = m(arena.width),
        fh = m(arena.height),
        h = literal(OBSTACLE_HEIGHT_M),
    );
    let z = literal(OBSTACLE_HEIGHT_M / 2.0);
    let appearance =
        "PBRAppearance {\n        baseColor 0.8 0.5 0.3\n        roughness 1\n        metalness 0\n      }";
    let (mut boxes, mut cylinders) = (0, 0);
    for s in &arena.solids {
        match *s {
            Solid::Rect { center, half, angle } => {
                boxes += 1;
                w.push_str(&format!(
                    "Solid {{\n  translation {} {z}\n  rotation 0 0 1 {}\n  children [\n    Shape {{\n      appearance {appearance}\n      geometry DEF BOX{boxes} Box {{\n        size {} {} {}\n      }}\n    }}\n  ]\n  name \"box {boxes}\"\n  boundingObject USE BOX{boxes}\n}}\n",
                    pos(center),
                    literal(round_rad(angle)),
                    literal(size_m(2.0 * half[0])),
                    literal(size_m(2.0 * half[1])),
                    literal(OBSTACLE_HEIGHT_M),
                ));
            }
            Solid::Disk { center, radius } => {
                cylinders += 1;
                w.push_str(&format!(
                    "Solid {{\n  translation {} {z}\n  children [\n    Shape {{\n      appearance {appearance}\n      geometry DEF CYLINDER{cylinders} Cylinder {{\n        height {}\n        radius {}\n      }}\n    }}\n  ]\n  name \"cylinder {cylinders}\"\n  boundingObject USE CYLINDER{cylinders}\n}}\n",
                    pos(center),
                    literal(OBSTACLE_HEIGHT_M),
                    literal(size_m(radius)),
                ));
            }
        }
    }
    if let Some(r) = arena.routes.get(route) {
        w.push_str(&format!(
            "Solid {{\n  translation {} 0.0005\n  children [\n    Shape {{\n      appearance PBRAppearance {{\n        baseColor 0.1 0.7 0.2\n        roughness 1\n        metalness 0\n      }}\n      geometry Cylinder {{\n        height 0.001\n        radius 0.05\n      }}\n    }}\n  ]\n  name \"goal\"\n}}\n",
            pos(r.goal)
        ));
        let g = pos(r.goal);
        let (gx, gy) = g.split_once(' ').unwrap_or(("0", "0"));
        w.push_str(&format!(
            "E-puck {{\n  translation {} 0\n  rotation 0 0 1 {}\n  controller \"{}\"\n  controllerArgs [\n    \"{gx}\"\n    \"{gy}\"\n  ]\n{TURRET}}}\n",
            pos(r.start),
            literal(round_rad(r.start_heading())),
            vrml_string(controller)
        ));
    } else {
        let p = arena.free_point(robot_radius).unwrap_or([cx, cy]);
        w.push_str(&format!(
            "E-puck {{\n  translation {} 0\n  controller \"{}\"\n{TURRET}}}\n",
            pos(p),
            vrml_string(controller)
        ));
    }
    w
}

/// Metres to a tenth of a millimetre: clean numbers in the file, far below what matters.
fn round_m(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// A size (cm) in metres, rounded as [`round_m`] but never to 0: a box or cylinder of
/// 0.05 mm stays a solid Webots can build.
fn size_m(v: f64) -> f64 {
    round_m(v / 100.0).max(1e-4)
}

/// Radians to 1e-6.
fn round_rad(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}
