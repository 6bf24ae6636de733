//! A uniform grid over an arena of the bounding boxes of its shapes: the one broad phase
//! of the simulator (the collision world's candidate shapes of a query) and of the
//! passage check (the shapes that can contain a point, the pairs within reach).

/// The items (shapes, by index) whose bounding boxes, grown by a margin, cover each cell
/// of a uniform grid over `[0, width] x [0, height]`. A box reaching outside the arena
/// is listed in the edge cells it overhangs. Cells are compressed rows: the items of cell
/// k are `items[offsets[k]..offsets[k + 1]]`, in the order the boxes were given.
#[derive(Debug, Clone)]
pub(crate) struct BoxGrid {
    cell: f64,
    nx: usize,
    ny: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl BoxGrid {
    /// The grid of cells of side `cell` over the arena, each listing the boxes that come
    /// within `margin` of it.
    pub(crate) fn new(width: f64, height: f64, cell: f64, boxes: &[([f64; 2], [f64; 2])], margin: f64) -> BoxGrid {
        let nx = ((width / cell).ceil() as usize).max(1);
        let ny = ((height / cell).ceil() as usize).max(1);
        let mut grid = BoxGrid { cell, nx, ny, offsets: Vec::new(), items: Vec::new() };
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (i, &(lo, hi)) in boxes.iter().enumerate() {
            let (x0, y0) = grid.cell_of([lo[0] - margin, lo[1] - margin]);
            let (x1, y1) = grid.cell_of([hi[0] + margin, hi[1] + margin]);
            for gy in y0..=y1 {
                for gx in x0..=x1 {
                    cells[gy * nx + gx].push(i as u32);
                }
            }
        }
        grid.offsets.reserve(cells.len() + 1);
        grid.offsets.push(0);
        for c in &cells {
            grid.items.extend_from_slice(c);
            grid.offsets.push(grid.items.len() as u32);
        }
        grid
    }

    /// The cell holding `p`, clamped into the grid.
    pub(crate) fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let c = |v: f64, n: usize| ((v / self.cell).floor().max(0.0) as usize).min(n - 1);
        (c(p[0], self.nx), c(p[1], self.ny))
    }

    /// The items of cell (gx, gy).
    #[inline]
    pub(crate) fn cell(&self, gx: usize, gy: usize) -> &[u32] {
        let k = gy * self.nx + gx;
        &self.items[self.offsets[k] as usize..self.offsets[k + 1] as usize]
    }

    /// The items of the cell of `p`, a point inside the arena (the hot path of the
    /// simulator: through i64, as a float-to-u64 cast costs a dozen instructions on
    /// x86-64 and a float-to-i64 one).
    #[inline]
    pub(crate) fn at_inside(&self, p: [f64; 2]) -> &[u32] {
        let gx = ((p[0] / self.cell) as i64 as usize).min(self.nx - 1);
        let gy = ((p[1] / self.cell) as i64 as usize).min(self.ny - 1);
        self.cell(gx, gy)
    }

    /// The items of the cells that a box grown by `margin` covers, each cell's in turn
    /// (an item may come more than once).
    pub(crate) fn around(&self, lo: [f64; 2], hi: [f64; 2], margin: f64) -> impl Iterator<Item = u32> + '_ {
        let (x0, y0) = self.cell_of([lo[0] - margin, lo[1] - margin]);
        let (x1, y1) = self.cell_of([hi[0] + margin, hi[1] + margin]);
        (y0..=y1).flat_map(move |gy| (x0..=x1).flat_map(move |gx| self.cell(gx, gy).iter().copied()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_are_listed_in_every_cell_they_come_within_margin_of() {
        // A 12 x 8 arena in 4 cm cells (3 x 2): one box in the first cell, one across
        // the last two columns of the top row, one outside the arena on the left.
        let boxes = [([1.0, 1.0], [2.0, 2.0]), ([5.0, 5.0], [11.0, 7.0]), ([-9.0, 1.0], [-8.0, 2.0])];
        let g = BoxGrid::new(12.0, 8.0, 4.0, &boxes, 0.0);
        assert_eq!(g.cell(0, 0), &[0, 2], "box 2, outside, is clamped into the edge cell it faces");
        assert_eq!(g.cell(1, 0), &[] as &[u32]);
        assert_eq!(g.cell(1, 1), &[1]);
        assert_eq!(g.cell(2, 1), &[1]);
        assert_eq!(g.cell(0, 1), &[] as &[u32]);
        assert_eq!(g.at_inside([11.9, 7.9]), &[1]);
        // A margin of 2.5 cm brings box 0 into the next cell to the right and above.
        let g = BoxGrid::new(12.0, 8.0, 4.0, &boxes, 2.5);
        assert_eq!(g.cell(1, 1), &[0, 1]);
        let near: Vec<u32> = g.around([1.0, 1.0], [2.0, 2.0], 0.0).collect();
        assert_eq!(near, vec![0, 1, 2], "box 1 grown by 2.5 cm reaches cell (0, 0)");
    }
}
