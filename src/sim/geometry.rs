//! Collision geometry: the solids of an arena, their walls, and the two queries the
//! simulation makes of them, all through parry2d: ray casts (the IR sensors) and the
//! swept disk of the robot (motion that stops at contact).
//!
//! A moving disk of radius R hits a shape exactly when its centre, moving along the
//! same line, hits the shape dilated by R (the Minkowski sum). So the swept-disk cast
//! is a ray cast of the centre against a parry `RoundShape` (a box with rounded corners,
//! or a larger disk): exact, and no step can tunnel through a thin obstacle.
//!
//! Every query looks only at the shapes near the robot: a uniform grid lists, for each
//! cell, the shapes within `reach` of any point of it. Queries that reach further
//! (never in the default model) fall back to every shape.

use parry2d::math::{Isometry, Point, Vector};
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Ball, Cuboid, RoundShape};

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
    Rect { center: [f64; 2], half: [f64; 2], angle: f64 },
    /// A disk: centre and radius.
    Disk { center: [f64; 2], radius: f64 },
}

impl Solid {
    pub fn rect(center: [f64; 2], half: [f64; 2], angle: f64) -> Solid {
        Solid::Rect { center, half, angle }
    }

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
    Rect { shape: Cuboid, dilated: RoundShape<Cuboid> },
    Disk { shape: Ball, dilated: Ball },
}

#[derive(Debug, Clone)]
struct Body {
    iso: Isometry<f32>,
    kind: Kind,
    /// Bounding circle, for a cheap rejection before the ray casts.
    bound_center: [f64; 2],
    bound_radius: f64,
}

impl Body {
    fn new(solid: &Solid, robot_radius: f64) -> Body {
        let r = robot_radius as f32;
        match *solid {
            Solid::Rect { center, half, angle } => {
                let shape = Cuboid::new(Vector::new(half[0] as f32, half[1] as f32));
                Body {
                    iso: Isometry::new(Vector::new(center[0] as f32, center[1] as f32), angle as f32),
                    kind: Kind::Rect { shape, dilated: RoundShape { inner_shape: shape, border_radius: r } },
                    bound_center: center,
                    bound_radius: half[0].hypot(half[1]),
                }
            }
            Solid::Disk { center, radius } => Body {
                iso: Isometry::translation(center[0] as f32, center[1] as f32),
                kind: Kind::Disk { shape: Ball::new(radius as f32), dilated: Ball::new(radius as f32 + r) },
                bound_center: center,
                bound_radius: radius,
            },
        }
    }

    fn ray(&self, ray: &Ray, max: f32) -> Option<f32> {
        match &self.kind {
            Kind::Rect { shape, .. } => shape.cast_ray(&self.iso, ray, max, true),
            Kind::Disk { shape, .. } => shape.cast_ray(&self.iso, ray, max, true),
        }
    }

    fn ray_dilated(&self, ray: &Ray, max: f32) -> Option<f32> {
        match &self.kind {
            Kind::Rect { dilated, .. } => dilated.cast_ray(&self.iso, ray, max, true),
            Kind::Disk { dilated, .. } => dilated.cast_ray(&self.iso, ray, max, true),
        }
    }

    /// The nearest point of the shape's surface to `p`.
    fn project(&self, p: &Point<f32>) -> Point<f32> {
        match &self.kind {
            Kind::Rect { shape, .. } => shape.project_point(&self.iso, p, false).point,
            Kind::Disk { shape, .. } => shape.project_point(&self.iso, p, false).point,
        }
    }

    fn distance(&self, p: &Point<f32>) -> f32 {
        match &self.kind {
            Kind::Rect { shape, .. } => shape.distance_to_point(&self.iso, p, true),
            Kind::Disk { shape, .. } => shape.distance_to_point(&self.iso, p, true),
        }
    }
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
    nx: usize,
    ny: usize,
    /// Compressed rows: the shapes of cell k are `items[offsets[k]..offsets[k + 1]]`.
    offsets: Vec<u32>,
    items: Vec<u32>,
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
        let mut bodies: Vec<Body> = solids.iter().map(|s| Body::new(s, robot_radius)).collect();
        let t = WALL_CM / 2.0;
        let walls = [
            Solid::rect([-t, height / 2.0], [t, height / 2.0 + WALL_CM], 0.0),
            Solid::rect([width + t, height / 2.0], [t, height / 2.0 + WALL_CM], 0.0),
            Solid::rect([width / 2.0, -t], [width / 2.0 + WALL_CM, t], 0.0),
            Solid::rect([width / 2.0, height + t], [width / 2.0 + WALL_CM, t], 0.0),
        ];
        bodies.extend(walls.iter().map(|s| Body::new(s, robot_radius)));
        // IR range (5 cm) from the body edge, or a 6 cm move of the centre.
        let reach = robot_radius + 6.0;
        let nx = ((width / CELL_CM).ceil() as usize).max(1);
        let ny = ((height / CELL_CM).ceil() as usize).max(1);
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        let all_solids: Vec<Solid> = solids.iter().cloned().chain(walls.iter().cloned()).collect();
        for (i, s) in all_solids.iter().enumerate() {
            let (lo, hi) = s.bounds();
            let cx = |x: f64| ((x / CELL_CM).floor().max(0.0) as usize).min(nx - 1);
            let cy = |y: f64| ((y / CELL_CM).floor().max(0.0) as usize).min(ny - 1);
            if hi[0] + reach < 0.0 || hi[1] + reach < 0.0 || lo[0] - reach > width || lo[1] - reach > height {
                continue;
            }
            for gy in cy(lo[1] - reach)..=cy(hi[1] + reach) {
                for gx in cx(lo[0] - reach)..=cx(hi[0] + reach) {
                    cells[gy * nx + gx].push(i as u32);
                }
            }
        }
        let mut offsets = Vec::with_capacity(cells.len() + 1);
        let mut items = Vec::new();
        offsets.push(0);
        for c in &cells {
            items.extend_from_slice(c);
            offsets.push(items.len() as u32);
        }
        let all = (0..bodies.len() as u32).collect();
        Geometry { width, height, robot_radius, reach, bodies, n_solids: solids.len(), nx, ny, offsets, items, all }
    }

    /// The shapes that can matter to a query from `p` reaching `extent` cm.
    fn candidates(&self, p: [f64; 2], extent: f64) -> &[u32] {
        let inside = p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= self.width && p[1] <= self.height;
        if extent > self.reach || !inside {
            return &self.all;
        }
        let gx = ((p[0] / CELL_CM) as usize).min(self.nx - 1);
        let gy = ((p[1] / CELL_CM) as usize).min(self.ny - 1);
        let k = gy * self.nx + gx;
        &self.items[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    /// Casts several rays from points around `from`, each `(origin, unit direction)`,
    /// writing the distances (or `None`) to `out`. Shares one candidate look-up.
    pub fn rays(&self, from: [f64; 2], rays: &[([f64; 2], [f64; 2])], max_len: f64, out: &mut [Option<f64>]) {
        let extent = max_len + self.robot_radius;
        out.iter_mut().for_each(|o| *o = None);
        let n = rays.len().min(16);
        let mut best = [max_len as f32; 16];
        let mut casts = [Ray::new(Point::origin(), Vector::zeros()); 16];
        for k in 0..n {
            let (o, d) = rays[k];
            casts[k] = Ray::new(Point::new(o[0] as f32, o[1] as f32), Vector::new(d[0] as f32, d[1] as f32));
        }
        for &i in self.candidates(from, extent) {
            let b = &self.bodies[i as usize];
            if !within(b.bound_center, from, b.bound_radius + extent) {
                continue;
            }
            for k in 0..n {
                // Skip the cast when the ray segment misses the shape's bounding circle.
                let (o, d) = rays[k];
                let (cx, cy) = (b.bound_center[0] - o[0], b.bound_center[1] - o[1]);
                let along = cx * d[0] + cy * d[1];
                let r = b.bound_radius;
                let len = f64::from(best[k]);
                if along < -r || along > len + r || cx * cx + cy * cy - along * along > r * r {
                    continue;
                }
                if let Some(t) = b.ray(&casts[k], best[k]) {
                    best[k] = t;
                    out[k] = Some(f64::from(t));
                }
            }
        }
    }

    /// Sweeps the robot's disk from `center` along the unit vector `dir` for `len` cm,
    /// stopping [`SKIN_CM`] short of the first solid.
    pub fn sweep(&self, center: [f64; 2], dir: [f64; 2], len: f64) -> Sweep {
        if len <= 0.0 {
            return Sweep { travelled: 0.0, contact: false };
        }
        let [ca, sa] = dir;
        let origin = Point::new(center[0] as f32, center[1] as f32);
        let ray = Ray::new(origin, Vector::new(ca as f32, sa as f32));
        let mut toi = f64::INFINITY;
        for &i in self.candidates(center, len + self.robot_radius) {
            let b = &self.bodies[i as usize];
            if !within(b.bound_center, center, b.bound_radius + len + self.robot_radius + 1.0) {
                continue;
            }
            // The distance to a shape changes by at most the distance moved: a shape
            // farther than radius + len cannot be touched, and needs no cast.
            let d0 = f64::from(b.distance(&origin));
            if d0 >= self.robot_radius + len + 2.0 * SKIN_CM {
                continue;
            }
            let probe = len + SKIN_CM;
            if let Some(t) = b.ray_dilated(&ray, probe as f32) {
                let mut t = f64::from(t);
                if t <= 0.0 {
                    // Touching already: block the move only if it goes deeper.
                    let ahead = Point::new((center[0] + ca * 1e-2) as f32, (center[1] + sa * 1e-2) as f32);
                    if f64::from(b.distance(&ahead)) >= d0 {
                        continue;
                    }
                    t = 0.0;
                }
                toi = toi.min(t);
            }
        }
        let (mut travelled, contact) =
            if toi <= len + SKIN_CM { ((toi - SKIN_CM).clamp(0.0, len), true) } else { (len, false) };
        // The dilated-shape cast is iterative (GJK) in single precision; check the end
        // point with the exact point distances and back off until the disk is clear.
        let ids = self.candidates(center, len + self.robot_radius);
        for _ in 0..12 {
            if travelled <= 0.0 {
                break;
            }
            let end = [center[0] + travelled * ca, center[1] + travelled * sa];
            let deficit = self.robot_radius + SKIN_CM / 2.0 - self.clearance_among(end, ids);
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
            let d = f64::from(b.distance(&q));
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

    fn clearance_among(&self, p: [f64; 2], ids: &[u32]) -> f64 {
        let q = Point::new(p[0] as f32, p[1] as f32);
        let mut best = f64::INFINITY;
        for &i in ids {
            let b = &self.bodies[i as usize];
            if dist(b.bound_center, p) - b.bound_radius > best {
                continue;
            }
            best = best.min(f64::from(b.distance(&q)));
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

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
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
        let mut out = [None];
        g.rays(from, &[(from, [angle.cos(), angle.sin()])], max_len, &mut out);
        out[0]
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
    fn clearance_to_box_and_walls() {
        let g = one_box();
        assert!((g.clearance([50.0, 40.0]) - 5.0).abs() < 1e-4);
        assert!((g.clearance([2.0, 20.0]) - 2.0).abs() < 1e-4);
        assert!(g.point_in_solid([60.0, 40.0]));
        assert!(!g.point_in_solid([40.0, 40.0]));
        assert!((g.clearance_near([50.0, 40.0]) - 5.0).abs() < 1e-4);
        assert_eq!(g.clearance_near([30.0, 40.0]), g.reach);
    }

    #[test]
    fn grid_and_brute_force_agree() {
        let solids: Vec<Solid> = (0..30)
            .map(|i| {
                let f = i as f64;
                if i % 2 == 0 {
                    Solid::rect([10.0 + (f * 37.0) % 100.0, 10.0 + (f * 23.0) % 60.0], [2.0, 3.0], f * 0.3)
                } else {
                    Solid::disk([10.0 + (f * 41.0) % 100.0, 10.0 + (f * 17.0) % 60.0], 2.0)
                }
            })
            .collect();
        let g = Geometry::new(120.0, 80.0, &solids, 3.5);
        for k in 0..2000 {
            // The sensors' query: eight rays from the body edge around the centre p.
            let p = [1.0 + (k as f64 * 7.3) % 118.0, 1.0 + (k as f64 * 3.7) % 78.0];
            let rays: Vec<([f64; 2], [f64; 2])> = (0..8)
                .map(|s| {
                    let a = k as f64 * 0.37 + s as f64 * 0.785;
                    ([p[0] + 3.5 * a.cos(), p[1] + 3.5 * a.sin()], [a.cos(), a.sin()])
                })
                .collect();
            let mut fast = [None; 8];
            g.rays(p, &rays, 5.0, &mut fast);
            for (s, &(o, d)) in rays.iter().enumerate() {
                let cast = Ray::new(Point::new(o[0] as f32, o[1] as f32), Vector::new(d[0] as f32, d[1] as f32));
                let slow = g.bodies.iter().filter_map(|b| b.ray(&cast, 5.0)).map(f64::from).reduce(f64::min);
                assert_eq!(fast[s], slow, "at {p:?}, ray {s}");
            }
        }
    }
}
