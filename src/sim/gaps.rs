//! The geometry of the passage check: the gap between two shapes of an arena (boxes,
//! cylinders and the walls) as the shortest segment between them, and the grid that
//! finds the shapes near a point or near each other ([`super::passages`] classifies the
//! gaps).

use super::arena::Arena;
use super::geometry::dist;
use super::grid::BoxGrid;

/// A body as geometry: a convex polygon, a disk, or a wall (a half-plane bounding the
/// arena's inside).
pub(crate) enum Shape {
    Poly([[f64; 2]; 4]),
    Disk([f64; 2], f64),
    /// Axis 0 (x) or 1 (y) and the wall's coordinate.
    Wall(usize, f64),
}

/// The solids of an arena in a uniform grid of their bounding boxes.
pub(crate) struct Index {
    bounds: Vec<([f64; 2], [f64; 2])>,
    grid: BoxGrid,
}

impl Index {
    pub(crate) fn new(arena: &Arena) -> Index {
        let bounds: Vec<([f64; 2], [f64; 2])> = arena.solids.iter().map(|s| s.bounds()).collect();
        // About one solid a cell, at most 512 x 512 cells, at least 1 cm.
        let n = bounds.len().max(1) as f64;
        let cell = (arena.width * arena.height / n).sqrt().max(arena.width.max(arena.height) / 512.0).max(1.0);
        let grid = BoxGrid::new(arena.width, arena.height, cell, &bounds, 0.0);
        Index { bounds, grid }
    }

    /// The solids whose bounding box covers the cell of `p` (those that can contain it).
    pub(crate) fn at(&self, p: [f64; 2]) -> &[u32] {
        let (x, y) = self.grid.cell_of(p);
        self.grid.cell(x, y)
    }

    /// The pairs (i < j) of solids whose bounding boxes are less than `reach` apart.
    pub(crate) fn pairs_within(&self, reach: f64) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for (i, &(lo, hi)) in self.bounds.iter().enumerate() {
            for j in self.grid.around(lo, hi, reach).map(|j| j as usize) {
                if j > i && box_gap(self.bounds[i], self.bounds[j]) < reach {
                    pairs.push((i, j));
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }
}

/// The distance between two bounding boxes (0 when they overlap).
fn box_gap(a: ([f64; 2], [f64; 2]), b: ([f64; 2], [f64; 2])) -> f64 {
    let dx = (b.0[0] - a.1[0]).max(a.0[0] - b.1[0]).max(0.0);
    let dy = (b.0[1] - a.1[1]).max(a.0[1] - b.1[1]).max(0.0);
    dx.hypot(dy)
}

/// The closest point of segment `a..b` to `p`.
fn on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 { (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0) } else { 0.0 };
    [a[0] + t * d[0], a[1] + t * d[1]]
}

/// Whether `p` is inside (or on) a shape.
pub(crate) fn inside(s: &Shape, p: [f64; 2]) -> bool {
    match s {
        Shape::Poly(v) => poly_contains(v, p),
        Shape::Disk(c, r) => dist(*c, p) <= *r,
        Shape::Wall(..) => false,
    }
}

fn poly_contains(v: &[[f64; 2]; 4], p: [f64; 2]) -> bool {
    // The corners run counter-clockwise: inside is left of every edge.
    (0..4).all(|k| {
        let (a, b) = (v[k], v[(k + 1) % 4]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

/// Whether two convex quadrilaterals overlap (no separating edge normal).
fn polys_overlap(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> bool {
    let separated_by = |v: &[[f64; 2]; 4], other: &[[f64; 2]; 4]| {
        (0..4).any(|k| {
            let (p, q) = (v[k], v[(k + 1) % 4]);
            let n = [q[1] - p[1], p[0] - q[0]];
            let proj = |x: [f64; 2]| n[0] * (x[0] - p[0]) + n[1] * (x[1] - p[1]);
            // Outward normal of a counter-clockwise polygon: every point of `other` beyond.
            other.iter().all(|&x| proj(x) > 0.0)
        })
    };
    !(separated_by(a, b) || separated_by(b, a))
}

/// The closest point of a polygon's boundary to `p`.
fn poly_closest(v: &[[f64; 2]; 4], p: [f64; 2]) -> [f64; 2] {
    (0..4).map(|k| on_segment(p, v[k], v[(k + 1) % 4])).min_by(|a, b| dist(*a, p).total_cmp(&dist(*b, p))).unwrap_or(p)
}

/// The closest points of two shapes (equal when they touch or overlap), or None for two
/// walls that meet at a corner.
pub(crate) fn closest(a: &Shape, b: &Shape, arena: &Arena) -> Option<([f64; 2], [f64; 2])> {
    use Shape::*;
    Some(match (a, b) {
        (Poly(u), Poly(v)) => {
            if polys_overlap(u, v) {
                let c = [(u[0][0] + u[2][0]) / 2.0, (u[0][1] + u[2][1]) / 2.0];
                return Some((c, c));
            }
            let mut best = (u[0], v[0]);
            let mut d = f64::INFINITY;
            for (from, to, flip) in [(u, v, false), (v, u, true)] {
                for &p in from {
                    let q = poly_closest(to, p);
                    if dist(p, q) < d {
                        d = dist(p, q);
                        best = if flip { (q, p) } else { (p, q) };
                    }
                }
            }
            best
        }
        (Poly(v), Disk(c, r)) | (Disk(c, r), Poly(v)) => {
            let q = poly_closest(v, *c);
            if poly_contains(v, *c) || dist(q, *c) <= *r {
                return Some((q, q));
            }
            let d = dist(q, *c);
            let on_disk = [c[0] + (q[0] - c[0]) * r / d, c[1] + (q[1] - c[1]) * r / d];
            (q, on_disk)
        }
        (Disk(c1, r1), Disk(c2, r2)) => {
            let d = dist(*c1, *c2);
            if d <= r1 + r2 {
                return Some((*c1, *c1));
            }
            let u = [(c2[0] - c1[0]) / d, (c2[1] - c1[1]) / d];
            ([c1[0] + u[0] * r1, c1[1] + u[1] * r1], [c2[0] - u[0] * r2, c2[1] - u[1] * r2])
        }
        (Poly(v), Wall(axis, w)) | (Wall(axis, w), Poly(v)) => {
            let p = *v.iter().min_by(|a, b| (a[*axis] - w).abs().total_cmp(&(b[*axis] - w).abs()))?;
            let mut q = p;
            q[*axis] = *w;
            (p, q)
        }
        (Disk(c, r), Wall(axis, w)) | (Wall(axis, w), Disk(c, r)) => {
            let mut p = *c;
            p[*axis] += if *w > c[*axis] { *r } else { -*r };
            let mut q = *c;
            q[*axis] = *w;
            (p, q)
        }
        (Wall(a1, w1), Wall(a2, w2)) => {
            if a1 != a2 {
                return None;
            }
            // Opposite walls: the passage is the arena itself, measured across its middle.
            let mid = [arena.width / 2.0, arena.height / 2.0];
            let (mut p, mut q) = (mid, mid);
            p[*a1] = *w1;
            q[*a1] = *w2;
            (p, q)
        }
    })
}
