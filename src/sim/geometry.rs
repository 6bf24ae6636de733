//! Collision geometry: the solids of an arena, their walls, and the two queries the
//! simulation makes of them: ray casts (the IR sensors) and the swept disk of the robot
//! (motion that stops at contact).
//!
//! Every query is analytic and in double precision: a ray against a box is a slab test
//! in the box's frame, against a cylinder a quadratic, and the four walls are
//! half-planes (a ray or a disk meets a wall in one division). parry2d's shapes project a
//! point onto a surface (the normal a sliding robot follows) and are the tests'
//! independent reference for every cast and distance. A moving
//! disk of radius R hits a shape exactly when its centre, moving along the same line,
//! hits the shape dilated by R (the Minkowski sum); that cast is analytic, in double
//! precision: a box dilated by R is the union of two slabs and four corner disks, a
//! cylinder a larger disk, a wall a shifted half-plane. It is exact, and no step can
//! tunnel through a thin obstacle. (It replaced parry's iterative GJK cast of a
//! `RoundShape`, 250 ns a cast in single precision, whose end point could overlap by
//! 0.006 cm; the exact end-point check below stays.)
//!
//! Every query looks only at the shapes near the robot: a uniform grid lists, for each
//! cell, the shapes within `reach` of any point of it. Queries that reach further
//! (never in the default model) fall back to every shape.

use super::grid::BoxGrid;
use parry2d::math::{Isometry, Point, Vector};
use parry2d::query::PointQuery;
#[cfg(test)]
use parry2d::query::{Ray, RayCast};
use parry2d::shape::{Ball, Cuboid};

/// The robot keeps this far (cm) from a solid it runs into, so that rounding in
/// single precision never lets it overlap.
pub const SKIN_CM: f64 = 1e-3;
/// Cell side of the broad-phase grid (cm).
const CELL_CM: f64 = 4.0;
/// Thickness of the walls placed outside the arena (cm).
const WALL_CM: f64 = 10.0;

/// One solid shape, as given by the arena file.
#[derive(Debug, Clone, PartialEq)]
pub enum Solid {
    /// A rectangle: centre, half extents before rotation, angle (radians, CCW).
    Rect {
        /// The centre (cm).
        center: [f64; 2],
        /// Half the width and height before rotation (cm).
        half: [f64; 2],
        /// The rotation (radians, counter-clockwise).
        angle: f64,
    },
    /// A disk: centre and radius.
    Disk {
        /// The centre (cm).
        center: [f64; 2],
        /// The radius (cm).
        radius: f64,
    },
}

impl Solid {
    /// A rectangle.
    pub fn rect(center: [f64; 2], half: [f64; 2], angle: f64) -> Solid {
        Solid::Rect { center, half, angle }
    }

    /// A disk.
    pub fn disk(center: [f64; 2], radius: f64) -> Solid {
        Solid::Disk { center, radius }
    }

    /// Axis-aligned bounds (min, max) of the shape.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        match *self {
            Solid::Rect { center, half, angle } => {
                let (s, c) = angle.sin_cos();
                let ex = (half[0] * c).abs() + (half[1] * s).abs();
                let ey = (half[0] * s).abs() + (half[1] * c).abs();
                ([center[0] - ex, center[1] - ey], [center[0] + ex, center[1] + ey])
            }
            Solid::Disk { center, radius } => {
                ([center[0] - radius, center[1] - radius], [center[0] + radius, center[1] + radius])
            }
        }
    }

    /// The four corners of a rectangle (for drawing), or None for a disk.
    pub fn corners(&self) -> Option<[[f64; 2]; 4]> {
        match *self {
            Solid::Rect { center, half, angle } => {
                let (s, c) = angle.sin_cos();
                let pt = |u: f64, v: f64| [center[0] + u * c - v * s, center[1] + u * s + v * c];
                Some([pt(-half[0], -half[1]), pt(half[0], -half[1]), pt(half[0], half[1]), pt(-half[0], half[1])])
            }
            Solid::Disk { .. } => None,
        }
    }
}

#[derive(Debug, Clone)]
enum Kind {
    /// A box: parry's shape, and its centre, half extents and (cos, sin) of its angle;
    /// `aligned` when the angle is 0 (cos 1, sin 0 exactly), so that the frame change is
    /// a translation: the same values without the rotation's products.
    Rect {
        shape: Cuboid,
        center: [f64; 2],
        half: [f64; 2],
        cs: [f64; 2],
        aligned: bool,
    },
    Disk {
        shape: Ball,
        center: [f64; 2],
        radius: f64,
    },
    /// A wall: the solid side of the line `p[axis] = at`, `side` -1 below it, +1 above.
    Wall {
        axis: usize,
        side: f64,
        at: f64,
    },
}

#[derive(Debug, Clone)]
struct Body {
    iso: Isometry<f32>,
    kind: Kind,
    /// Bounding circle, for a cheap rejection before the ray casts (not for walls).
    bound_center: [f64; 2],
    bound_radius: f64,
}

impl Body {
    fn new(solid: &Solid) -> Body {
        match *solid {
            Solid::Rect { center, half, angle } => {
                let shape = Cuboid::new(Vector::new(half[0] as f32, half[1] as f32));
                let (s, c) = angle.sin_cos();
                Body {
                    iso: Isometry::new(Vector::new(center[0] as f32, center[1] as f32), angle as f32),
                    kind: Kind::Rect { shape, center, half, cs: [c, s], aligned: c == 1.0 && s == 0.0 },
                    bound_center: center,
                    bound_radius: half[0].hypot(half[1]),
                }
            }
            Solid::Disk { center, radius } => Body {
                iso: Isometry::translation(center[0] as f32, center[1] as f32),
                kind: Kind::Disk { shape: Ball::new(radius as f32), center, radius },
                bound_center: center,
                bound_radius: radius,
            },
        }
    }

    fn wall(axis: usize, side: f64, at: f64) -> Body {
        Body {
            iso: Isometry::identity(),
            kind: Kind::Wall { axis, side, at },
            bound_center: [0.0, 0.0],
            bound_radius: f64::INFINITY,
        }
    }

    /// Whether any point within `extent` of `p` can touch the body.
    fn near(&self, p: [f64; 2], extent: f64) -> bool {
        match self.kind {
            Kind::Wall { axis, side, at } => side * (p[axis] - at) + extent >= 0.0,
            _ => within(self.bound_center, p, self.bound_radius + extent),
        }
    }

    /// The first hit of the ray from `o` along the unit `d` within `max`, exact in
    /// double precision; 0 from inside.
    fn ray(&self, o: [f64; 2], d: [f64; 2], max: f64) -> Option<f64> {
        let t = match self.kind {
            Kind::Rect { center, half, cs, aligned, .. } => {
                let (lo, ld) = to_local(o, d, center, cs, aligned);
                slab_toi(lo, ld, half)
            }
            Kind::Disk { center, radius, .. } => disk_ray_toi(o, d, center, radius),
            Kind::Wall { axis, side, at } => half_plane_toi(o, d, axis, side, at),
        };
        t.filter(|&t| t <= max)
    }

    /// parry's ray cast of a box or cylinder (the reference of the tests).
    #[cfg(test)]
    fn parry_ray(&self, o: [f64; 2], d: [f64; 2], max: f32) -> Option<f64> {
        let ray = Ray::new(Point::new(o[0] as f32, o[1] as f32), Vector::new(d[0] as f32, d[1] as f32));
        match &self.kind {
            Kind::Rect { shape, .. } => shape.cast_ray(&self.iso, &ray, max, true).map(f64::from),
            Kind::Disk { shape, .. } => shape.cast_ray(&self.iso, &ray, max, true).map(f64::from),
            Kind::Wall { .. } => None,
        }
    }

    /// The time of impact (cm along the unit `d`) of a disk of radius `r` moving from
    /// `o`, within `max`: the ray against the body dilated by `r`, exact; 0 when the disk
    /// overlaps the body already.
    fn disk_toi(&self, o: [f64; 2], d: [f64; 2], r: f64, max: f64) -> Option<f64> {
        let t = match self.kind {
            Kind::Rect { center, half, cs, aligned, .. } => {
                // In the box's frame; a rounded box is two slabs and four corner disks.
                let (lo, ld) = to_local(o, d, center, cs, aligned);
                let mut best = slab_toi(lo, ld, [half[0] + r, half[1]]);
                best = min_opt(best, slab_toi(lo, ld, [half[0], half[1] + r]));
                for corner in [[half[0], half[1]], [-half[0], half[1]], [half[0], -half[1]], [-half[0], -half[1]]] {
                    best = min_opt(best, disk_ray_toi(lo, ld, corner, r));
                }
                best
            }
            Kind::Disk { center, radius, .. } => disk_ray_toi(o, d, center, radius + r),
            Kind::Wall { axis, side, at } => half_plane_toi(o, d, axis, side, at - side * r),
        };
        t.filter(|&t| t <= max)
    }

    /// The nearest point of the shape's surface to `p`.
    fn project(&self, p: &Point<f32>) -> Point<f32> {
        match &self.kind {
            Kind::Rect { shape, .. } => shape.project_point(&self.iso, p, false).point,
            Kind::Disk { shape, .. } => shape.project_point(&self.iso, p, false).point,
            &Kind::Wall { axis, at, .. } => {
                let mut q = *p;
                q[axis] = at as f32;
                q
            }
        }
    }

    /// Distance from `p` to the body, 0 inside, exact in double precision.
    #[inline]
    fn distance(&self, p: [f64; 2]) -> f64 {
        match self.kind {
            Kind::Rect { center, half, cs, aligned, .. } => {
                let (x, y) = (p[0] - center[0], p[1] - center[1]);
                let (u, v) = if aligned { (x, y) } else { (x * cs[0] + y * cs[1], -x * cs[1] + y * cs[0]) };
                let ex = (u.abs() - half[0]).max(0.0);
                let ey = (v.abs() - half[1]).max(0.0);
                (ex * ex + ey * ey).sqrt()
            }
            Kind::Disk { center, radius, .. } => (dist(center, p) - radius).max(0.0),
            Kind::Wall { axis, side, at } => (-side * (p[axis] - at)).max(0.0),
        }
    }

    /// parry's distance from `q` to a box or cylinder (the reference of the tests).
    #[cfg(test)]
    fn parry_distance(&self, q: &Point<f32>) -> Option<f64> {
        match &self.kind {
            Kind::Rect { shape, .. } => Some(f64::from(shape.distance_to_point(&self.iso, q, true))),
            Kind::Disk { shape, .. } => Some(f64::from(shape.distance_to_point(&self.iso, q, true))),
            Kind::Wall { .. } => None,
        }
    }
}

/// A point and a direction in the frame of a box at `center` turned by (cos, sin) `cs`.
/// For an `aligned` box (cs = (1, 0)) the rotation is skipped: it would give the same
/// values (x * 1 + y * 0 is x, up to the sign of a zero, which no query tells apart).
fn to_local(o: [f64; 2], d: [f64; 2], center: [f64; 2], cs: [f64; 2], aligned: bool) -> ([f64; 2], [f64; 2]) {
    let (x, y) = (o[0] - center[0], o[1] - center[1]);
    if aligned {
        return ([x, y], d);
    }
    ([x * cs[0] + y * cs[1], -x * cs[1] + y * cs[0]], [d[0] * cs[0] + d[1] * cs[1], -d[0] * cs[1] + d[1] * cs[0]])
}

fn min_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

/// The first `t >= 0` at which `o + t d` is in the solid side of a wall (0 when `o` is).
fn half_plane_toi(o: [f64; 2], d: [f64; 2], axis: usize, side: f64, at: f64) -> Option<f64> {
    let g = side * (o[axis] - at);
    if g >= 0.0 {
        return Some(0.0);
    }
    let rate = side * d[axis];
    if rate <= 0.0 { None } else { Some(-g / rate) }
}

/// [`half_plane_toi`] as a number (infinity: never), written as selects rather than
/// early returns.
fn half_plane_toi_flat(o: [f64; 2], d: [f64; 2], axis: usize, side: f64, at: f64) -> f64 {
    let g = side * (o[axis] - at);
    let rate = side * d[axis];
    let t = -g / rate;
    let t = if rate <= 0.0 { f64::INFINITY } else { t };
    if g >= 0.0 { 0.0 } else { t }
}

/// The first `t >= 0` at which `o + t d` is in the axis-aligned box of half extents
/// `half` about the origin (0 when `o` is).
fn slab_toi(o: [f64; 2], d: [f64; 2], half: [f64; 2]) -> Option<f64> {
    slab_toi_inv(o, d, [1.0 / d[0], 1.0 / d[1]], half)
}

/// [`slab_toi`] with the inverses of the direction's components given (a ray set
/// computes them once for every aligned box); `inv[k]` is not read when `d[k]` is 0.
fn slab_toi_inv(o: [f64; 2], d: [f64; 2], inv: [f64; 2], half: [f64; 2]) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for k in 0..2 {
        if d[k] == 0.0 {
            if o[k].abs() > half[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((-half[k] - o[k]) * inv[k], (half[k] - o[k]) * inv[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

/// Added to a time of impact: 0 for a hit, infinity for a miss.
const MISS: [f64; 2] = [0.0, f64::INFINITY];

/// [`slab_toi_inv`] as a number (infinity: no hit), without early exits: both axes'
/// entry and exit, then one comparison. The same value: the early exit of the first axis
/// only ever returns what the second would (t0 only grows, t1 only shrinks). A direction
/// with a zero component takes [`slab_toi_inv`].
fn slab_toi_flat(o: [f64; 2], d: [f64; 2], inv: [f64; 2], half: [f64; 2]) -> f64 {
    if d[0] == 0.0 || d[1] == 0.0 {
        return slab_toi_inv(o, d, inv, half).unwrap_or(f64::INFINITY);
    }
    let (a0, b0) = ((-half[0] - o[0]) * inv[0], (half[0] - o[0]) * inv[0]);
    let (a1, b1) = ((-half[1] - o[1]) * inv[1], (half[1] - o[1]) * inv[1]);
    let t0 = 0.0f64.max(a0.min(b0)).max(a1.min(b1));
    let t1 = f64::INFINITY.min(a0.max(b0)).min(a1.max(b1));
    // `t0 + (0 or infinity)` from a table: a select the compiler would make a branch.
    t0 + MISS[usize::from(t0 > t1)]
}

/// The first `t >= 0` at which `o + t d` (unit `d`) is in the disk (0 when `o` is).
fn disk_ray_toi(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let m = [o[0] - c[0], o[1] - c[1]];
    let cc = m[0] * m[0] + m[1] * m[1] - r * r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    let b = m[0] * d[0] + m[1] * d[1];
    if b >= 0.0 {
        return None;
    }
    let disc = b * b - cc;
    if disc < 0.0 { None } else { Some(-b - disc.sqrt()) }
}

/// The collision world of one arena: solids, walls and the broad-phase grid.
#[derive(Debug, Clone)]
pub struct Geometry {
    width: f64,
    height: f64,
    robot_radius: f64,
    /// How far from a cell the grid lists shapes (cm).
    reach: f64,
    bodies: Vec<Body>,
    /// The first `n_solids` bodies are the arena's shapes, the rest its walls.
    n_solids: usize,
    /// The broad phase: the shapes within `reach` of each cell.
    grid: BoxGrid,
    all: Vec<u32>,
}

/// The result of sweeping the robot's disk along a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// Distance travelled (cm), at most the distance asked for.
    pub travelled: f64,
    /// Whether the disk stopped against a solid.
    pub contact: bool,
}

impl Geometry {
    /// Builds the geometry of a `width` x `height` arena with walls on all sides.
    pub fn new(width: f64, height: f64, solids: &[Solid], robot_radius: f64) -> Geometry {
        let mut bodies: Vec<Body> = solids.iter().map(Body::new).collect();
        bodies.extend([
            Body::wall(0, -1.0, 0.0),
            Body::wall(0, 1.0, width),
            Body::wall(1, -1.0, 0.0),
            Body::wall(1, 1.0, height),
        ]);
        // The grid lists a wall where a slab of it outside the arena would reach.
        let t = WALL_CM / 2.0;
        let walls = [
            Solid::rect([-t, height / 2.0], [t, height / 2.0 + WALL_CM], 0.0),
            Solid::rect([width + t, height / 2.0], [t, height / 2.0 + WALL_CM], 0.0),
            Solid::rect([width / 2.0, -t], [width / 2.0 + WALL_CM, t], 0.0),
            Solid::rect([width / 2.0, height + t], [width / 2.0 + WALL_CM, t], 0.0),
        ];
        // IR range (5 cm) from the body edge, or a 6 cm move of the centre.
        let reach = robot_radius + 6.0;
        let boxes: Vec<([f64; 2], [f64; 2])> = solids.iter().chain(walls.iter()).map(Solid::bounds).collect();
        let grid = BoxGrid::new(width, height, CELL_CM, &boxes, reach);
        let all = (0..bodies.len() as u32).collect();
        Geometry { width, height, robot_radius, reach, bodies, n_solids: solids.len(), grid, all }
    }

    /// The shapes that can matter to a query from `p` reaching `extent` cm.
    #[inline]
    fn candidates(&self, p: [f64; 2], extent: f64) -> &[u32] {
        let inside = p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= self.width && p[1] <= self.height;
        if extent > self.reach || !inside {
            return &self.all;
        }
        self.grid.at_inside(p)
    }

    /// Casts `N` rays from points around `from`, each `(origin, unit direction)`, and
    /// gives each one's distance to the first solid within `max_len` (`None`: nothing).
    /// The rays share one candidate look-up.
    pub fn rays<const N: usize>(
        &self,
        from: [f64; 2],
        rays: &[([f64; 2], [f64; 2]); N],
        max_len: f64,
    ) -> [Option<f64>; N] {
        let extent = max_len + self.robot_radius;
        let mut best = [max_len; N];
        let mut hit = [false; N];
        // The inverses of the rays' directions, for the slab tests of aligned boxes: made
        // once, when the first such box is near (in open space never).
        let mut inv = [[0.0; 2]; N];
        let mut have_inv = false;
        for &i in self.candidates(from, extent) {
            let b = &self.bodies[i as usize];
            // Every ray starts within the robot's radius of `from` and is at most
            // `max_len` long: a body farther than both from `from` meets none (the exact
            // distance rejects most bodies, and in open space every one).
            if !b.near(from, extent) || b.distance(from) > extent {
                continue;
            }
            match b.kind {
                // Walls and aligned boxes (the common bodies) are cast without branches on
                // the data: every ray's test, then a select. The rays near a body are where
                // a branch predictor guesses worst (cachegrind's model: three mispredicts a
                // ray set fewer); the values are those of the branching tests.
                Kind::Wall { axis, side, at } => {
                    for k in 0..N {
                        let (o, d) = rays[k];
                        let t = half_plane_toi_flat(o, d, axis, side, at);
                        hit[k] |= t <= best[k];
                        best[k] = best[k].min(t);
                    }
                }
                Kind::Rect { center, half, aligned: true, .. } => {
                    if !have_inv {
                        for k in 0..N {
                            let d = rays[k].1;
                            inv[k] = [1.0 / d[0], 1.0 / d[1]];
                        }
                        have_inv = true;
                    }
                    for k in 0..N {
                        let (o, d) = rays[k];
                        let lo = [o[0] - center[0], o[1] - center[1]];
                        let t = slab_toi_flat(lo, d, inv[k], half);
                        hit[k] |= t <= best[k];
                        best[k] = best[k].min(t);
                    }
                }
                _ => {
                    for k in 0..N {
                        let (o, d) = rays[k];
                        if misses_bound(b, o, d, best[k]) {
                            continue;
                        }
                        if let Some(t) = b.ray(o, d, best[k]) {
                            best[k] = t;
                            hit[k] = true;
                        }
                    }
                }
            }
        }
        std::array::from_fn(|k| hit[k].then_some(best[k]))
    }

    /// Sweeps the robot's disk from `center` along the unit vector `dir` for `len` cm,
    /// stopping [`SKIN_CM`] short of the first solid.
    pub fn sweep(&self, center: [f64; 2], dir: [f64; 2], len: f64) -> Sweep {
        if len <= 0.0 {
            return Sweep { travelled: 0.0, contact: false };
        }
        let [ca, sa] = dir;
        let mut toi = f64::INFINITY;
        let ids = self.candidates(center, len + self.robot_radius);
        // The bodies the move can reach (the rest are farther than the move plus the
        // radius and a skin, so no end point of it comes near them): the end-point check
        // below looks at these alone, when there are few (nearly always).
        let mut near = [0u32; 16];
        let mut n_near = 0;
        for &i in ids {
            let b = &self.bodies[i as usize];
            // The distance to a body changes by at most the distance moved.
            if !b.near(center, len + self.robot_radius + 1.0) || b.distance(center) > len + self.robot_radius + SKIN_CM
            {
                continue;
            }
            if n_near < near.len() {
                near[n_near] = i;
            }
            n_near += 1;
            let probe = len + SKIN_CM;
            if let Some(t) = b.disk_toi(center, dir, self.robot_radius, probe) {
                if t <= 0.0 {
                    // Touching already: block the move only if it goes deeper.
                    let d0 = b.distance(center);
                    let a = [center[0] + ca * 1e-2, center[1] + sa * 1e-2];
                    if b.distance(a) >= d0 {
                        continue;
                    }
                }
                toi = toi.min(t.max(0.0));
            }
        }
        let (mut travelled, contact) =
            if toi <= len + SKIN_CM { ((toi - SKIN_CM).clamp(0.0, len), true) } else { (len, false) };
        if n_near == 0 {
            return Sweep { travelled, contact };
        }
        let check = if n_near <= near.len() { &near[..n_near] } else { ids };
        // Check the end point with the exact point distances and back off until the disk
        // is clear (a guard: the cast is exact, so this only ever catches rounding).
        for _ in 0..12 {
            if travelled <= 0.0 {
                break;
            }
            let end = [center[0] + travelled * ca, center[1] + travelled * sa];
            let deficit = self.robot_radius + SKIN_CM / 2.0 - self.clearance_among(end, check);
            if deficit <= 0.0 {
                return Sweep { travelled, contact };
            }
            travelled = (travelled - 2.0 * deficit - SKIN_CM).max(0.0);
        }
        Sweep { travelled: 0.0, contact: true }
    }

    /// The unit normal, pointing from the surface toward `p`, of the nearest solid within
    /// `within` cm of `p` (a robot touching a solid slides along it, see
    /// [`crate::sim::World::translate_sliding`]).
    pub fn surface_normal(&self, p: [f64; 2], within: f64) -> Option<[f64; 2]> {
        let q = Point::new(p[0] as f32, p[1] as f32);
        let mut best: Option<(f64, [f64; 2])> = None;
        for &i in self.candidates(p, within) {
            let b = &self.bodies[i as usize];
            let d = b.distance(p);
            if d > within || best.is_some_and(|(bd, _)| bd <= d) {
                continue;
            }
            let s = b.project(&q);
            let n = [p[0] - f64::from(s.x), p[1] - f64::from(s.y)];
            let len = n[0].hypot(n[1]);
            if len > 1e-9 {
                best = Some((d, [n[0] / len, n[1] / len]));
            }
        }
        best.map(|(_, n)| n)
    }

    /// Distance from `p` to the nearest solid surface or wall (0 inside a solid), over
    /// every shape.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        self.clearance_among(p, &self.all)
    }

    /// Like [`Geometry::clearance`] but capped at the grid's reach: exact below it, and
    /// fast. Enough to test "is there room for the robot plus a margin".
    pub fn clearance_near(&self, p: [f64; 2]) -> f64 {
        self.clearance_among(p, self.candidates(p, 0.0)).min(self.reach)
    }

    /// Whether `p` is at least `need` cm from every solid and wall: the grid's answer
    /// when it is exact (below its reach), the whole arena's beyond (a start with 12 cm
    /// to spare is farther than the grid looks).
    pub fn has_clearance(&self, p: [f64; 2], need: f64) -> bool {
        let near = self.clearance_near(p);
        if near < self.reach { near >= need } else { self.clearance(p) >= need }
    }

    fn clearance_among(&self, p: [f64; 2], ids: &[u32]) -> f64 {
        let mut best = f64::INFINITY;
        for &i in ids {
            let b = &self.bodies[i as usize];
            if !matches!(b.kind, Kind::Wall { .. }) && dist(b.bound_center, p) - b.bound_radius > best {
                continue;
            }
            best = best.min(b.distance(p));
        }
        best
    }

    /// Distance from `p` to the nearest shape of the arena file, walls not counted.
    pub fn clearance_to_shapes(&self, p: [f64; 2]) -> f64 {
        let ids: Vec<u32> = self.candidates(p, 0.0).iter().copied().filter(|&i| (i as usize) < self.n_solids).collect();
        self.clearance_among(p, &ids).min(self.reach)
    }

    /// Whether the point lies inside (or on) a solid.
    pub fn point_in_solid(&self, p: [f64; 2]) -> bool {
        self.clearance(p) <= 0.0
    }
}

/// Whether the ray segment from `o` along the unit `d`, `len` long, misses the body's
/// bounding circle (then it misses the body: a cheap rejection before a cast).
fn misses_bound(b: &Body, o: [f64; 2], d: [f64; 2], len: f64) -> bool {
    let (cx, cy) = (b.bound_center[0] - o[0], b.bound_center[1] - o[1]);
    let along = cx * d[0] + cy * d[1];
    let r = b.bound_radius;
    // One branch for the three tests (`|`, not `||`).
    (along < -r) | (along > len + r) | (cx * cx + cy * cy - along * along > r * r)
}

pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    // Not `hypot`: its care for overflow costs 20 ns, and arena coordinates are small.
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// Whether `a` and `b` are at most `r` apart (no square root).
fn within(a: [f64; 2], b: [f64; 2], r: f64) -> bool {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    dx * dx + dy * dy <= r * r
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_box() -> Geometry {
        Geometry::new(120.0, 80.0, &[Solid::rect([60.0, 40.0], [5.0, 5.0], 0.0)], 3.5)
    }

    /// One ray through the production query.
    fn ray(g: &Geometry, from: [f64; 2], angle: f64, max_len: f64) -> Option<f64> {
        g.rays(from, &[(from, [angle.cos(), angle.sin()])], max_len)[0]
    }

    #[test]
    fn ray_hits_box_face() {
        let g = one_box();
        let d = ray(&g, [50.0, 40.0], 0.0, 10.0).unwrap();
        assert!((d - 5.0).abs() < 1e-4, "{d}");
        assert!(ray(&g, [50.0, 40.0], std::f64::consts::PI, 10.0).is_none());
    }

    #[test]
    fn ray_hits_wall() {
        let g = one_box();
        let d = ray(&g, [3.0, 40.0], std::f64::consts::PI, 10.0).unwrap();
        assert!((d - 3.0).abs() < 1e-4, "{d}");
    }

    #[test]
    fn sweep_stops_at_contact() {
        let g = one_box();
        // Centre at x = 50, the box face at 55, radius 3.5: contact after 1.5 cm.
        let s = g.sweep([50.0, 40.0], [1.0, 0.0], 4.0);
        assert!(s.contact);
        assert!((s.travelled - (1.5 - SKIN_CM)).abs() < 1e-3, "{s:?}");
        let s = g.sweep([50.0, 40.0], [1.0, 0.0], 1.0);
        assert!(!s.contact);
        assert_eq!(s.travelled, 1.0);
        // After contact, moving away is free and moving in is blocked.
        let c = [50.0 + 1.5 - SKIN_CM, 40.0];
        assert!(!g.sweep(c, [-1.0, 0.0], 1.0).contact);
        let s = g.sweep(c, [1.0, 0.0], 1.0);
        assert!(s.contact && s.travelled < 1e-3);
    }

    #[test]
    fn sweep_meets_rounded_corner() {
        let g = one_box();
        // Passing the corner (65, 45) at a lateral distance of 3 cm < 3.5: contact where
        // |centre - corner| = 3.5.
        let s = g.sweep([70.0, 48.0], [-1.0, 0.0], 20.0);
        assert!(s.contact);
        let x = 65.0 + (3.5f64 * 3.5 - 3.0 * 3.0).sqrt();
        assert!((70.0 - s.travelled - SKIN_CM - x).abs() < 1e-4, "{s:?}");
        // Passing at 4 cm: no contact.
        assert!(!g.sweep([70.0, 49.0], [-1.0, 0.0], 20.0).contact);
    }

    #[test]
    fn analytic_disk_cast_agrees_with_parry_point_distances() {
        // The time of impact of a disk of radius 3.5 with a rotated box, a cylinder and
        // the walls, against an independent measure: the first point of a fine march
        // along the path where parry's distance to the shape falls below the radius.
        let solids = [Solid::rect([60.0, 40.0], [6.0, 3.0], 0.7), Solid::disk([30.0, 20.0], 4.0)];
        let g = Geometry::new(120.0, 80.0, &solids, 3.5);
        let mut checked = 0;
        for k in 0..2000 {
            let f = k as f64;
            let o = [4.0 + (f * 7.31) % 112.0, 4.0 + (f * 3.77) % 72.0];
            let a = f * 0.618;
            let d = [a.cos(), a.sin()];
            for b in &g.bodies {
                if b.distance(o) < 3.5 + 0.01 {
                    continue;
                }
                let t = b.disk_toi(o, d, 3.5, 30.0);
                // March in 0.003 cm steps up to 30 cm.
                let mut first = None;
                for s in 0..10_000 {
                    let ts = s as f64 * 0.003;
                    let p = [o[0] + ts * d[0], o[1] + ts * d[1]];
                    let q = Point::new(p[0] as f32, p[1] as f32);
                    if b.parry_distance(&q).unwrap_or_else(|| b.distance(p)) < 3.5 {
                        first = Some(ts);
                        break;
                    }
                }
                match (t, first) {
                    (Some(t), Some(m)) => {
                        assert!((t - m).abs() < 0.006, "{:?} from {o:?} along {d:?}: {t} against {m}", b.kind);
                        checked += 1;
                    }
                    (None, None) => {}
                    (t, m) => {
                        // Grazing paths may differ at the edge of the march's resolution.
                        let edge = t.or(m).unwrap_or(0.0);
                        assert!(edge > 29.99, "{:?} from {o:?} along {d:?}: {t:?} against {m:?}", b.kind);
                    }
                }
            }
        }
        assert!(checked > 250, "{checked}");
    }

    #[test]
    fn exact_distances_agree_with_parry() {
        let solids = [Solid::rect([60.0, 40.0], [6.0, 3.0], 0.7), Solid::disk([30.0, 20.0], 4.0)];
        let g = Geometry::new(120.0, 80.0, &solids, 3.5);
        for k in 0..5000 {
            let f = k as f64;
            let p = [(f * 7.31) % 120.0, (f * 3.77) % 80.0];
            let q = Point::new(p[0] as f32, p[1] as f32);
            for b in &g.bodies[..2] {
                let (exact, parry) = (b.distance(p), b.parry_distance(&q).unwrap());
                assert!((exact - parry).abs() < 1e-4, "{p:?}: {exact} against {parry}");
            }
        }
    }

    #[test]
    fn clearance_to_box_and_walls() {
        let g = one_box();
        assert!((g.clearance([50.0, 40.0]) - 5.0).abs() < 1e-4);
        assert!((g.clearance([2.0, 20.0]) - 2.0).abs() < 1e-4);
        assert!(g.point_in_solid([60.0, 40.0]));
        assert!(!g.point_in_solid([40.0, 40.0]));
        assert!((g.clearance_near([50.0, 40.0]) - 5.0).abs() < 1e-4);
        assert_eq!(g.clearance_near([30.0, 40.0]), g.reach);
    }

    /// Directions all round, and the four axis directions exactly (a zero component).
    fn directions() -> Vec<[f64; 2]> {
        let mut ds: Vec<[f64; 2]> =
            (0..720).map(|k| (k as f64 * 0.5f64).to_radians()).map(|a| [a.cos(), a.sin()]).collect();
        ds.extend([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0], [1.0, -0.0], [-0.0, 1.0]]);
        ds
    }

    #[test]
    fn flat_casts_give_the_branching_casts_values() {
        let half = [5.0, 3.0];
        let mut origins = vec![[0.0, 0.0], [5.0, 3.0], [-5.0, 0.0], [0.0, 3.0], [5.0, 3.5], [-7.0, -3.0]];
        for k in 0..400 {
            let f = k as f64;
            origins.push([-12.0 + (f * 7.31) % 24.0, -9.0 + (f * 3.77) % 18.0]);
        }
        for &o in &origins {
            for d in directions() {
                let inv = [1.0 / d[0], 1.0 / d[1]];
                let branching = slab_toi_inv(o, d, inv, half).unwrap_or(f64::INFINITY);
                assert_eq!(slab_toi_flat(o, d, inv, half).to_bits(), branching.to_bits(), "{o:?} {d:?}");
                for (axis, side, at) in [(0, -1.0, -6.0), (0, 1.0, 6.0), (1, -1.0, -4.0), (1, 1.0, 4.0), (0, 1.0, 5.0)]
                {
                    let branching = half_plane_toi(o, d, axis, side, at).unwrap_or(f64::INFINITY);
                    let flat = half_plane_toi_flat(o, d, axis, side, at);
                    assert_eq!(flat.to_bits(), branching.to_bits(), "{o:?} {d:?} wall {axis} {side} {at}");
                }
            }
        }
    }

    #[test]
    fn an_aligned_box_skips_the_rotation_without_changing_a_value() {
        let aligned = Body::new(&Solid::rect([60.0, 40.0], [8.0, 5.0], 0.0));
        let mut rotated = aligned.clone();
        let Kind::Rect { aligned: flag, cs, .. } = &mut rotated.kind else { unreachable!() };
        assert!(*flag && *cs == [1.0, 0.0]);
        *flag = false;
        for k in 0..400 {
            let f = k as f64;
            let o = [45.0 + (f * 7.31) % 30.0, 28.0 + (f * 3.77) % 24.0];
            assert_eq!(aligned.distance(o), rotated.distance(o), "{o:?}");
            for d in directions() {
                assert_eq!(aligned.ray(o, d, 20.0), rotated.ray(o, d, 20.0), "{o:?} {d:?}");
                assert_eq!(aligned.disk_toi(o, d, 3.5, 20.0), rotated.disk_toi(o, d, 3.5, 20.0), "{o:?} {d:?}");
            }
        }
    }

    #[test]
    fn grid_and_brute_force_agree() {
        let solids: Vec<Solid> = (0..30)
            .map(|i| {
                let f = i as f64;
                if i % 2 == 0 {
                    // Every other box axis-aligned (the ray set's branch-free path).
                    let angle = if i % 4 == 0 { 0.0 } else { f * 0.3 };
                    Solid::rect([10.0 + (f * 37.0) % 100.0, 10.0 + (f * 23.0) % 60.0], [2.0, 3.0], angle)
                } else {
                    Solid::disk([10.0 + (f * 41.0) % 100.0, 10.0 + (f * 17.0) % 60.0], 2.0)
                }
            })
            .collect();
        let g = Geometry::new(120.0, 80.0, &solids, 3.5);
        for k in 0..2000 {
            // The sensors' query: eight rays from the body edge around the centre p.
            let p = [1.0 + (k as f64 * 7.3) % 118.0, 1.0 + (k as f64 * 3.7) % 78.0];
            let rays: [([f64; 2], [f64; 2]); 8] = std::array::from_fn(|s| {
                let a = k as f64 * 0.37 + s as f64 * 0.785;
                ([p[0] + 3.5 * a.cos(), p[1] + 3.5 * a.sin()], [a.cos(), a.sin()])
            });
            let fast = g.rays(p, &rays, 5.0);
            for (s, &(o, d)) in rays.iter().enumerate() {
                let slow = g.bodies.iter().filter_map(|b| b.ray(o, d, 5.0)).reduce(f64::min);
                assert_eq!(fast[s], slow, "at {p:?}, ray {s}");
                // And parry, in single precision, agrees with the exact casts.
                let parry = g.bodies.iter().filter_map(|b| b.parry_ray(o, d, 5.0)).reduce(f64::min);
                let walls = g.bodies[solids.len()..].iter().filter_map(|b| b.ray(o, d, 5.0)).reduce(f64::min);
                let reference = match (parry, walls) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                match (slow, reference) {
                    (Some(a), Some(b)) => assert!((a - b).abs() < 1e-4, "at {p:?}, ray {s}: {a} against {b}"),
                    (a, b) => assert!(a.or(b).is_none_or(|t| t > 5.0 - 1e-4), "at {p:?}, ray {s}: {a:?} against {b:?}"),
                }
            }
        }
    }
}
