//! Passages of an arena, and the check that none is an artefact (`sfsl arena check`,
//! `docs/arenas.md`).
//!
//! A failure fires when a side sensor is within about 1.42 cm of a surface, so a gap a
//! little wider than the 7 cm robot is a trap: the robot fits, but has a band of about
//! 2 cm in which it does not fail. Such corridors made half of all training failures in
//! the first training arena. So every passage of a shipped arena is either *closed*
//! (narrower than the robot's diameter: the robot cannot enter) or *open* (at least
//! [`open_min_cm`]: 15 cm for the e-puck, its diameter plus twice the failure band plus a
//! margin). A passage in between is *narrow*, and allowed only in an arena that says
//! `deliberate_narrow_passages = true`.
//!
//! A passage is the gap between two bodies (boxes, cylinders and the four walls): its
//! width is the shortest distance between them, its place the middle of the shortest
//! segment. A gap whose shortest segment runs through a third solid is no passage (the
//! robot cannot be there), and two walls that meet at a corner have none.

use super::arena::Arena;
use super::gaps::{Index, Shape, closest, inside};
use super::geometry::{Solid, dist};

/// Width from which a passage counts as open, for a robot of `robot_radius` cm: the
/// diameter plus 8 cm (twice the 1.42 cm failure band and about 5 cm to steer in), which
/// is 15 cm for the e-puck.
pub fn open_min_cm(robot_radius: f64) -> f64 {
    2.0 * robot_radius + 8.0
}

/// One of the bodies a passage lies between, named as the arena file numbers them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// The n-th `[[box]]` (1-based).
    Box(usize),
    /// The n-th `[[cylinder]]` (1-based).
    Cylinder(usize),
    /// A wall: 0 left (x = 0), 1 right, 2 bottom (y = 0), 3 top.
    Wall(u8),
}

impl std::fmt::Display for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Body::Box(n) => write!(f, "box {n}"),
            Body::Cylinder(n) => write!(f, "cylinder {n}"),
            Body::Wall(w) => write!(f, "the {} wall", ["left", "right", "bottom", "top"][usize::from(*w)]),
        }
    }
}

/// How wide a passage is, for the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// Narrower than the robot: it cannot enter.
    Closed,
    /// The robot fits, with less than the margin: the artefact the check is for.
    Narrow,
    /// Wide enough.
    Open,
}

impl Class {
    /// What a gap `width` cm wide means for a robot of `robot_radius` cm.
    pub fn of(width: f64, robot_radius: f64) -> Class {
        if width < 2.0 * robot_radius {
            Class::Closed
        } else if width < open_min_cm(robot_radius) {
            Class::Narrow
        } else {
            Class::Open
        }
    }
}

/// The gap between two bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passage {
    /// One body.
    pub a: Body,
    /// The other.
    pub b: Body,
    /// Shortest distance between the two (cm); 0 when they touch or overlap.
    pub width_cm: f64,
    /// The middle of the shortest segment.
    pub at: [f64; 2],
    /// What the width means for the robot.
    pub class: Class,
}

impl std::fmt::Display for Passage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.1} cm between {} and {} at ({:.1}, {:.1})", self.width_cm, self.a, self.b, self.at[0], self.at[1])
    }
}

/// What `sfsl arena check` says of one arena.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Area where the robot's centre can be (cm²), on a 0.5 cm grid.
    pub free_area_cm2: f64,
    /// That area as a fraction of the arena.
    pub free_fraction: f64,
    /// The passages, narrowest first: every closed and narrow one, and the open ones
    /// between bodies near enough to hold the narrowest open passage (pairs of solids
    /// farther apart are not measured: none can be narrower).
    pub passages: Vec<Passage>,
    /// The arena says its narrow passages are deliberate.
    pub deliberate: bool,
    /// The robot's radius the check was made for (cm).
    pub robot_radius: f64,
}

impl Check {
    /// The narrowest passage the robot can enter.
    pub fn narrowest_open(&self) -> Option<&Passage> {
        self.passages.iter().find(|p| p.class != Class::Closed)
    }

    /// The passages in the forbidden band.
    pub fn narrow(&self) -> impl Iterator<Item = &Passage> {
        self.passages.iter().filter(|p| p.class == Class::Narrow)
    }

    /// Passes: no narrow passage, or the arena says they are deliberate.
    pub fn passes(&self) -> bool {
        self.deliberate || self.narrow().next().is_none()
    }
}

/// The arena's solids as numbered bodies (boxes and cylinders in the file's order), then
/// its four walls; and how many are solids.
fn bodies(arena: &Arena) -> (Vec<(Body, Shape)>, usize) {
    let mut bodies: Vec<(Body, Shape)> = Vec::new();
    let (mut nb, mut nc) = (0, 0);
    for s in &arena.solids {
        match *s {
            Solid::Rect { .. } => {
                nb += 1;
                bodies.push((Body::Box(nb), Shape::Poly(s.corners().unwrap_or_default())));
            }
            Solid::Disk { center, radius } => {
                nc += 1;
                bodies.push((Body::Cylinder(nc), Shape::Disk(center, radius)));
            }
        }
    }
    let n_solids = bodies.len();
    for (w, axis, at) in [(0, 0, 0.0), (1, 0, arena.width), (2, 1, 0.0), (3, 1, arena.height)] {
        bodies.push((Body::Wall(w), Shape::Wall(axis, at)));
    }
    (bodies, n_solids)
}

/// Checks the passages of `arena` for a robot of `robot_radius` cm.
pub fn check(arena: &Arena, robot_radius: f64) -> Check {
    let (bodies, n_solids) = bodies(arena);
    let open = open_min_cm(robot_radius);
    let index = Index::new(arena);
    let passage = |i: usize, j: usize| -> Option<Passage> {
        let (p, q) = closest(&bodies[i].1, &bodies[j].1, arena)?;
        let width = dist(p, q);
        // A gap the segment of which crosses a third solid is no passage (only the solids
        // indexed where the segment's points fall can contain them).
        let blocked = width > 0.0
            && (1..20).any(|k| {
                let t = f64::from(k) / 20.0;
                let m = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
                index.at(m).iter().map(|&s| s as usize).any(|s| s != i && s != j && inside(&bodies[s].1, m))
            });
        if blocked {
            return None;
        }
        let class = Class::of(width, robot_radius);
        let at = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
        Some(Passage { a: bodies[i].0, b: bodies[j].0, width_cm: width, at, class })
    };
    // Every pair with a wall, and the pairs of solids whose bounding boxes are less than
    // `reach` apart: every closed and narrow passage is among them (a gap is at least the
    // gap of the bounding boxes). The reach doubles until the narrowest open passage
    // found is no wider than it, so that no pair farther apart can be narrower: exact,
    // and near-linear in the shapes for an arena whose passages are local.
    let diagonal = arena.width.hypot(arena.height);
    let mut reach = open;
    let mut passages = loop {
        let mut pairs = index.pairs_within(reach);
        for w in n_solids..bodies.len() {
            pairs.extend((0..w).map(|i| (i, w)));
        }
        pairs.sort_unstable();
        let found: Vec<Passage> = pairs.into_iter().filter_map(|(i, j)| passage(i, j)).collect();
        let narrowest_open =
            found.iter().filter(|p| p.class != Class::Closed).map(|p| p.width_cm).fold(f64::INFINITY, f64::min);
        if narrowest_open <= reach || reach >= diagonal {
            break found;
        }
        reach *= 2.0;
    };
    passages.sort_by(|a, b| a.width_cm.total_cmp(&b.width_cm));
    let step = 0.5;
    let (nx, ny) = ((arena.width / step).floor() as usize, (arena.height / step).floor() as usize);
    let mut free = 0usize;
    for gy in 0..ny {
        for gx in 0..nx {
            let p = [(gx as f64 + 0.5) * step, (gy as f64 + 0.5) * step];
            if arena.geometry.clearance(p) >= robot_radius {
                free += 1;
            }
        }
    }
    let free_area_cm2 = free as f64 * step * step;
    Check {
        free_area_cm2,
        free_fraction: free_area_cm2 / (arena.width * arena.height),
        passages,
        deliberate: arena.deliberate_narrow_passages,
        robot_radius,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn arena(body: &str) -> Arena {
        Arena::parse(Path::new("t.toml"), &format!("size_cm = [120.0, 80.0]\n{body}"), 3.5).unwrap()
    }

    /// Every pair of bodies, every solid tested for blocking: the check as it was before
    /// the index, the reference the indexed one must equal.
    fn brute_force(arena: &Arena, robot_radius: f64) -> (Vec<Passage>, Option<Passage>) {
        let (bodies, n) = bodies(arena);
        let mut all = Vec::new();
        for i in 0..bodies.len() {
            for j in i + 1..bodies.len() {
                let Some((p, q)) = closest(&bodies[i].1, &bodies[j].1, arena) else { continue };
                let width = dist(p, q);
                let blocked = width > 0.0
                    && (1..20).any(|k| {
                        let t = f64::from(k) / 20.0;
                        let m = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
                        (0..n).any(|s| s != i && s != j && inside(&bodies[s].1, m))
                    });
                if blocked {
                    continue;
                }
                let class = Class::of(width, robot_radius);
                let at = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
                all.push(Passage { a: bodies[i].0, b: bodies[j].0, width_cm: width, at, class });
            }
        }
        all.sort_by(|a, b| a.width_cm.total_cmp(&b.width_cm));
        let open_one = all.iter().find(|p| p.class != Class::Closed).copied();
        (all.into_iter().filter(|p| p.class != Class::Open).collect(), open_one)
    }

    #[test]
    fn the_indexed_check_equals_every_pair_checked() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for k in 0..150 {
            let n = [2, 6, 15, 40, 90][k % 5];
            let mut body = String::new();
            for _ in 0..n {
                if rng.random_bool(0.5) {
                    let (w, h) = (rng.random_range(1.0..20.0), rng.random_range(1.0..20.0));
                    let e = f64::hypot(w, h) / 2.0 + 0.1;
                    let c = [rng.random_range(e..120.0 - e), rng.random_range(e..80.0 - e)];
                    body += &bx(c, [w, h], rng.random_range(0.0..90.0));
                } else {
                    let r = rng.random_range(0.3..8.0);
                    let c = [rng.random_range(r + 0.1..119.9 - r), rng.random_range(r + 0.1..79.9 - r)];
                    body += &format!("[[cylinder]]\ncenter_cm = [{:?}, {:?}]\nradius_cm = {r:?}\n", c[0], c[1]);
                }
            }
            let a = arena(&body);
            let c = check(&a, 3.5);
            let (closed_and_narrow, open) = brute_force(&a, 3.5);
            let mine: Vec<Passage> = c.passages.iter().filter(|p| p.class != Class::Open).copied().collect();
            assert_eq!(mine, closed_and_narrow, "arena {k}: closed and narrow passages");
            assert_eq!(c.narrowest_open().copied(), open, "arena {k}: the narrowest open passage");
        }
    }

    fn bx(c: [f64; 2], s: [f64; 2], angle: f64) -> String {
        format!(
            "[[box]]\ncenter_cm = [{:?}, {:?}]\nsize_cm = [{:?}, {:?}]\nangle_deg = {angle:?}\n",
            c[0], c[1], s[0], s[1]
        )
    }

    #[test]
    fn bands_follow_the_robot() {
        assert_eq!(open_min_cm(3.5), 15.0);
        // A box 12 cm below the top wall: the first training arena's corridor.
        let c = check(&arena(&bx([28.0, 60.0], [10.0, 16.0], 0.0)), 3.5);
        let p = c.narrow().next().expect("a narrow passage");
        assert!((p.width_cm - 12.0).abs() < 1e-9, "{p}");
        assert_eq!((p.a, p.b), (Body::Box(1), Body::Wall(3)));
        assert!((p.at[1] - 74.0).abs() < 1e-9 && (23.0..=33.0).contains(&p.at[0]), "{p}");
        assert!(!c.passes());
        // 3 cm lower: 15 cm, open.
        let c = check(&arena(&bx([28.0, 57.0], [10.0, 16.0], 0.0)), 3.5);
        assert!(c.passes(), "{:?}", c.passages);
        assert_eq!(c.narrowest_open().unwrap().width_cm, 15.0);
        // 6 cm: closed, and passes.
        let c = check(&arena(&bx([28.0, 66.0], [10.0, 16.0], 0.0)), 3.5);
        assert!(c.passes());
        assert_eq!(c.passages[0].class, Class::Closed);
    }

    #[test]
    fn rotated_boxes_and_cylinders_measure_their_true_gap() {
        // Two boxes rotated 45 degrees, corners facing: the gap is between the corners.
        let half_diag = 5.0 * 2f64.sqrt();
        let text = bx([40.0, 40.0], [10.0, 10.0], 45.0) + &bx([60.0, 40.0], [10.0, 10.0], 45.0);
        let c = check(&arena(&text), 3.5);
        let p = c.passages.iter().find(|p| p.a == Body::Box(1) && p.b == Body::Box(2)).unwrap();
        assert!((p.width_cm - (20.0 - 2.0 * half_diag)).abs() < 1e-9, "{p}");
        assert!((p.at[0] - 50.0).abs() < 1e-9 && (p.at[1] - 40.0).abs() < 1e-9);
        // A cylinder 10 cm from a box face and 9 cm from the bottom wall.
        let text = bx([40.0, 40.0], [10.0, 10.0], 0.0) + "[[cylinder]]\ncenter_cm = [60.0, 14.0]\nradius_cm = 5.0\n";
        let c = check(&arena(&text), 3.5);
        let wall = c.passages.iter().find(|p| p.a == Body::Cylinder(1) && p.b == Body::Wall(2)).unwrap();
        assert!((wall.width_cm - 9.0).abs() < 1e-9);
        // The box and the cylinder, 20.8 cm apart (wider than any passage the check needs
        // to list here), measured by the same geometry.
        let a = arena(&text);
        let poly = Shape::Poly(a.solids[0].corners().unwrap());
        let (p, q) = closest(&poly, &Shape::Disk([60.0, 14.0], 5.0), &a).unwrap();
        let expected = (15.0f64.powi(2) + 21.0f64.powi(2)).sqrt() - 5.0;
        assert!((dist(p, q) - expected).abs() < 1e-9, "{p:?} {q:?}");
    }

    #[test]
    fn overlapping_and_blocked_gaps() {
        // Two crossing boxes touch: width 0, closed.
        let text = bx([40.0, 40.0], [20.0, 4.0], 0.0) + &bx([40.0, 40.0], [4.0, 20.0], 0.0);
        let c = check(&arena(&text), 3.5);
        let p = c.passages.iter().find(|p| p.a == Body::Box(1) && p.b == Body::Box(2)).unwrap();
        assert_eq!((p.width_cm, p.class), (0.0, Class::Closed));
        // A box between two cylinders hides their 14 cm gap.
        let text = bx([60.0, 40.0], [4.0, 4.0], 0.0)
            + "[[cylinder]]\ncenter_cm = [48.0, 40.0]\nradius_cm = 5.0\n[[cylinder]]\ncenter_cm = [72.0, 40.0]\nradius_cm = 5.0\n";
        let c = check(&arena(&text), 3.5);
        assert!(!c.passages.iter().any(|p| p.a == Body::Cylinder(1) && p.b == Body::Cylinder(2)));
        // Opposite walls are a passage too (a corridor-shaped arena), adjacent ones none.
        let narrow = Arena::parse(Path::new("t.toml"), "size_cm = [120.0, 12.0]\n", 3.5).unwrap();
        let c = check(&narrow, 3.5);
        assert_eq!(c.passages.len(), 2);
        assert_eq!(c.narrow().count(), 1);
        assert_eq!(c.narrow().next().unwrap().width_cm, 12.0);
    }

    #[test]
    fn deliberate_arenas_pass_and_free_area_is_measured() {
        let text = format!("deliberate_narrow_passages = true\n{}", bx([28.0, 60.0], [10.0, 16.0], 0.0));
        let c = check(&arena(&text), 3.5);
        assert!(c.passes() && c.narrow().count() == 1);
        let empty = check(&arena(""), 3.5);
        // The robot's centre keeps 3.5 cm from every wall: (120 - 7) x (80 - 7).
        assert!((empty.free_area_cm2 - 113.0 * 73.0).abs() < 120.0, "{}", empty.free_area_cm2);
        let with_box = check(&arena(&bx([60.0, 40.0], [10.0, 10.0], 0.0)), 3.5);
        // A 10 cm box removes its area dilated by the robot: 17 x 17 less the rounded corners.
        let removed = 17.0 * 17.0 - (4.0 - std::f64::consts::PI) * 3.5 * 3.5;
        assert!((empty.free_area_cm2 - with_box.free_area_cm2 - removed).abs() < 6.0);
    }
}
