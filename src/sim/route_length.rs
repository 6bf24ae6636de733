//! How long a test route is for the robot: the shortest path of its centre from the start
//! to the goal, kept clear of every surface by the robot's radius and the failure band
//! (`sfsl arena check` prints it beside what an episode's steps can cover, docs/arenas.md).
//!
//! The path is searched with A* (the `pathfinding` crate) on a 0.5 cm grid whose cells are
//! free when their centre is at least `radius + FAILURE_BAND_CM` from every surface, with
//! 16 moves (the 8 neighbours and the 8 knight's moves, each allowed only when the cells
//! it crosses are free): a straight line at any angle is then overestimated by at most
//! 2.7%. The path ends at the first free cell within the goal radius (where an episode
//! succeeds), so it is the path to the goal's circle; the start counts as free whatever
//! its clearance and joins the grid at its own cell.

use pathfinding::prelude::astar;

use super::arena::{Arena, Route};

/// The failure band of a side sensor (cm): a surface nearer than this fails (4 S_side ≥
/// 2500 at about 1.42 cm, rounded up), so a path keeps this far from every surface.
pub const FAILURE_BAND_CM: f64 = 1.5;

/// The grid's cell (cm).
const CELL: f64 = 0.5;

/// One route's lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteLength {
    /// The straight line from start to goal (cm).
    pub straight_cm: f64,
    /// The shortest clear path to within the goal radius (cm); None when there is none.
    pub path_cm: Option<f64>,
}

/// The lengths of every route of `arena` for a robot of `robot_radius` cm.
pub fn route_lengths(arena: &Arena, robot_radius: f64, goal_radius: f64) -> Vec<RouteLength> {
    if arena.routes.is_empty() {
        return Vec::new();
    }
    let (nx, ny) = ((arena.width / CELL).floor() as i32, (arena.height / CELL).floor() as i32);
    let need = robot_radius + FAILURE_BAND_CM;
    let free: Vec<bool> = (0..ny)
        .flat_map(|gy| (0..nx).map(move |gx| (gx, gy)))
        .map(|(gx, gy)| arena.geometry.clearance(centre((gx, gy))) >= need)
        .collect();
    arena.routes.iter().map(|r| route_length(r, &free, nx, ny, goal_radius)).collect()
}

fn centre((gx, gy): (i32, i32)) -> [f64; 2] {
    [(f64::from(gx) + 0.5) * CELL, (f64::from(gy) + 0.5) * CELL]
}

fn route_length(r: &Route, free: &[bool], nx: i32, ny: i32, goal_radius: f64) -> RouteLength {
    let straight_cm = (r.goal[0] - r.start[0]).hypot(r.goal[1] - r.start[1]);
    let cell_of = |p: [f64; 2]| {
        (((p[0] / CELL).floor() as i32).clamp(0, nx - 1), ((p[1] / CELL).floor() as i32).clamp(0, ny - 1))
    };
    let start = cell_of(r.start);
    let open =
        |c: (i32, i32)| c == start || (c.0 >= 0 && c.1 >= 0 && c.0 < nx && c.1 < ny && free[(c.1 * nx + c.0) as usize]);
    let at_goal = |c: &(i32, i32)| {
        let p = centre(*c);
        (p[0] - r.goal[0]).hypot(p[1] - r.goal[1]) <= goal_radius
    };
    // Costs in micrometres, so that A* adds whole numbers.
    let um = |dx: i32, dy: i32| (f64::from(dx).hypot(f64::from(dy)) * CELL * 1e4).round() as u64;
    const MOVES: [(i32, i32); 16] = [
        (1, 0),
        (-1, 0),
        (0, 1),
        (0, -1),
        (1, 1),
        (1, -1),
        (-1, 1),
        (-1, -1),
        (2, 1),
        (2, -1),
        (-2, 1),
        (-2, -1),
        (1, 2),
        (1, -2),
        (-1, 2),
        (-1, -2),
    ];
    let successors = |&c: &(i32, i32)| {
        MOVES
            .iter()
            .filter(|&&(dx, dy)| {
                // The cells a move's segment crosses: a diagonal's two neighbours (no
                // corner is cut), a knight's move's two middle cells.
                let crossed = match (dx.abs(), dy.abs()) {
                    (1, 1) => [(c.0 + dx, c.1), (c.0, c.1 + dy)],
                    (2, 1) => [(c.0 + dx / 2, c.1), (c.0 + dx / 2, c.1 + dy)],
                    (1, 2) => [(c.0, c.1 + dy / 2), (c.0 + dx, c.1 + dy / 2)],
                    _ => [c, c],
                };
                open((c.0 + dx, c.1 + dy)) && crossed.iter().all(|&x| open(x))
            })
            .map(|&(dx, dy)| ((c.0 + dx, c.1 + dy), um(dx, dy)))
            .collect::<Vec<_>>()
    };
    let heuristic = |c: &(i32, i32)| {
        let p = centre(*c);
        // The straight line to the goal's circle, rounded down: never above the true cost.
        let d = ((p[0] - r.goal[0]).hypot(p[1] - r.goal[1]) - goal_radius - CELL).max(0.0);
        (d * 1e4).floor() as u64
    };
    let path_cm = astar(&start, successors, heuristic, at_goal).map(|(_, cost)| {
        // From the true start to its cell's centre.
        let a = centre(start);
        cost as f64 / 1e4 + (r.start[0] - a[0]).hypot(r.start[1] - a[1])
    });
    RouteLength { straight_cm, path_cm }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn arena(body: &str) -> Arena {
        Arena::parse(Path::new("t.toml"), &format!("size_cm = [120.0, 80.0]\n{body}"), 3.5).unwrap()
    }

    #[test]
    fn an_open_route_is_its_straight_line_and_a_wall_makes_it_go_round() {
        let open = arena(
            "[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n[[route]]\nstart_cm = [10.0, 10.0]\ngoal_cm = [70.0, 50.0]\n",
        );
        let l = route_lengths(&open, 3.5, 5.0);
        assert_eq!(l.len(), 2);
        assert_eq!(l[0].straight_cm, 100.0);
        // To the goal's 5 cm circle (the start joins the grid at its cell's centre, and
        // the path ends at the first cell centre inside the circle: within 0.75 cm).
        assert!((94.25..95.75).contains(&l[0].path_cm.unwrap()), "{l:?}");
        // At an angle the grid's 16 moves are at most 2.7% above the line.
        let d = l[1].path_cm.unwrap() / (l[1].straight_cm - 5.0);
        assert!((0.99..1.027 + 0.75 / 67.0).contains(&d), "{l:?}");
        // A wall from the bottom to y = 60 over x 58..62: round its end 5 cm clear (3.5 +
        // 1.5), so the path passes over (58, 65) and (62, 65).
        let walled = arena(
            "[[box]]\ncenter_cm = [60.0, 30.0]\nsize_cm = [4.0, 60.0]\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n",
        );
        let w = route_lengths(&walled, 3.5, 5.0)[0];
        // Two straight legs from (10, 40) to (58, 65) and from (62, 65) on, 4 cm between,
        // the second ending 5 cm short of the goal.
        let legs = 2.0 * (48.0f64).hypot(25.0) + 4.0 - 5.0;
        assert!(w.path_cm.unwrap() > legs && w.path_cm.unwrap() < legs * 1.03, "{w:?} against {legs}");
        // A wall across the whole arena: no path.
        let closed = arena(
            "[[box]]\ncenter_cm = [60.0, 40.0]\nsize_cm = [4.0, 80.0]\n[[route]]\nstart_cm = [10.0, 40.0]\ngoal_cm = [110.0, 40.0]\n",
        );
        assert_eq!(route_lengths(&closed, 3.5, 5.0)[0].path_cm, None);
    }
}
