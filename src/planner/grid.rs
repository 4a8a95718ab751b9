//! The square cells the planner bins the sliding plane into, anchored at multiples of the cell
//! size (so every grid over the same plane agrees on which cell a point is in), and the boolean
//! grid operations of the slice: morphological closing, hole filling, and the line through a set
//! of border cells.

use nalgebra::Vector2;

/// A rectangle of cells: cell (i, j) covers [(i0 + i)·s, (i0 + i + 1)·s) × [(j0 + j)·s, …).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CellGrid {
    cell: f64,
    i0: i64,
    j0: i64,
    width: usize,
    height: usize,
}

impl CellGrid {
    /// The grid covering [lo, hi] with `margin` metres around, its bounds rounded out to
    /// multiples of `block` cells.
    pub(super) fn covering(lo: Vector2<f64>, hi: Vector2<f64>, cell: f64, margin: f64, block: i64) -> Self {
        let down = |v: f64| ((v - margin) / cell).floor() as i64;
        let up = |v: f64| ((v + margin) / cell).floor() as i64;
        let (i0, j0) = (down(lo.x).div_euclid(block) * block, down(lo.y).div_euclid(block) * block);
        let (i1, j1) = ((up(hi.x).div_euclid(block) + 1) * block, (up(hi.y).div_euclid(block) + 1) * block);
        Self { cell, i0, j0, width: (i1 - i0) as usize, height: (j1 - j0) as usize }
    }

    /// A grid covering both this one and [lo, hi] with its margin, or `None` when this one does.
    pub(super) fn grown_to(&self, lo: Vector2<f64>, hi: Vector2<f64>, margin: f64, block: i64) -> Option<Self> {
        let needed = Self::covering(lo, hi, self.cell, margin, block);
        let (i0, j0) = (self.i0.min(needed.i0), self.j0.min(needed.j0));
        let i1 = (self.i0 + self.width as i64).max(needed.i0 + needed.width as i64);
        let j1 = (self.j0 + self.height as i64).max(needed.j0 + needed.height as i64);
        let grown = Self { cell: self.cell, i0, j0, width: (i1 - i0) as usize, height: (j1 - j0) as usize };
        (grown != *self).then_some(grown)
    }

    /// The index in this grid of cell `c` of `old` (a grid this one covers).
    pub(super) fn remap(&self, old: &CellGrid, c: usize) -> usize {
        let (i, j) = ((c % old.width) as i64 + old.i0 - self.i0, (c / old.width) as i64 + old.j0 - self.j0);
        j as usize * self.width + i as usize
    }

    /// The cell side, metres.
    pub(super) fn cell(&self) -> f64 {
        self.cell
    }

    /// Cells in x.
    pub(super) fn width(&self) -> usize {
        self.width
    }

    /// Cells in y.
    pub(super) fn height(&self) -> usize {
        self.height
    }

    /// The number of cells.
    pub(super) fn len(&self) -> usize {
        self.width * self.height
    }

    /// The cell holding `p`, if the grid covers it.
    pub(super) fn index_of(&self, p: &Vector2<f64>) -> Option<usize> {
        let fx = p.x / self.cell - self.i0 as f64;
        let fy = p.y / self.cell - self.j0 as f64;
        if !(fx >= 0.0 && fy >= 0.0) || fx >= self.width as f64 || fy >= self.height as f64 {
            return None;
        }
        Some(fy as usize * self.width + fx as usize)
    }

    /// The centre of cell `c`.
    pub(super) fn center(&self, c: usize) -> Vector2<f64> {
        let (i, j) = ((c % self.width) as i64 + self.i0, (c / self.width) as i64 + self.j0);
        Vector2::new((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell)
    }

    /// The cells whose centres lie within `radius` (plus one cell) of `p`, row by row.
    pub(super) fn cells_near(&self, p: Vector2<f64>, radius: f64) -> impl Iterator<Item = usize> + '_ {
        self.cells_near_centred(p, radius).map(|(c, _)| c)
    }

    /// [`CellGrid::cells_near`] with each cell's centre (computed from its row and column, not
    /// from its index: this runs for every border cell of an index).
    pub(super) fn cells_near_centred(&self, p: Vector2<f64>, radius: f64) -> impl Iterator<Item = (usize, Vector2<f64>)> + '_ {
        let to_cell = |v: f64, o: i64, n: usize| ((v / self.cell - o as f64).floor().max(0.0) as usize).min(n - 1);
        let (i0, i1) = (to_cell(p.x - radius, self.i0, self.width), to_cell(p.x + radius, self.i0, self.width));
        let (j0, j1) = (to_cell(p.y - radius, self.j0, self.height), to_cell(p.y + radius, self.j0, self.height));
        let r2 = (radius + self.cell) * (radius + self.cell);
        let centre = move |i: usize, j: usize| {
            Vector2::new(((i as i64 + self.i0) as f64 + 0.5) * self.cell, ((j as i64 + self.j0) as f64 + 0.5) * self.cell)
        };
        (j0..=j1)
            .flat_map(move |j| (i0..=i1).map(move |i| (j * self.width + i, centre(i, j))))
            .filter(move |(_, centre)| (centre - p).norm_squared() <= r2)
    }

    /// The cell `di`, `dj` away from `c`, if in the grid.
    pub(super) fn offset(&self, c: usize, di: isize, dj: isize) -> Option<usize> {
        let (i, j) = ((c % self.width) as isize + di, (c / self.width) as isize + dj);
        (i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height)
            .then(|| j as usize * self.width + i as usize)
    }
}

/// A block of a grid's cells: columns `i0..i1` and rows `j0..j1`. The footprint's operations run
/// on the block around the data (a partial view's grid keeps a wide empty margin).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct CellRect {
    i0: usize,
    i1: usize,
    j0: usize,
    j1: usize,
}

impl CellRect {
    /// The smallest block holding every set cell of a grid `width` wide; `None` when none is.
    pub(super) fn bounding(cells: &[bool], width: usize) -> Option<Self> {
        let mut found: Option<Self> = None;
        for (j, row) in cells.chunks_exact(width).enumerate() {
            let Some(first) = row.iter().position(|&set| set) else { continue };
            let last = row.iter().rposition(|&set| set).unwrap_or(first);
            let rect = found.get_or_insert(Self { i0: first, i1: last + 1, j0: j, j1: j + 1 });
            rect.i0 = rect.i0.min(first);
            rect.i1 = rect.i1.max(last + 1);
            rect.j1 = j + 1;
        }
        found
    }

    /// The block grown by `by` cells on every side, within a grid of `width` × `height`.
    pub(super) fn grown(&self, by: usize, width: usize, height: usize) -> Self {
        Self {
            i0: self.i0.saturating_sub(by),
            i1: (self.i1 + by).min(width),
            j0: self.j0.saturating_sub(by),
            j1: (self.j1 + by).min(height),
        }
    }

    /// Columns.
    pub(super) fn width(&self) -> usize {
        self.i1 - self.i0
    }

    /// Rows.
    pub(super) fn height(&self) -> usize {
        self.j1 - self.j0
    }

    /// The grid's indices of the block's cells, row by row (ascending).
    pub(super) fn cells(&self, width: usize) -> impl Iterator<Item = usize> + use<> {
        let (i0, i1) = (self.i0, self.i1);
        (self.j0..self.j1).flat_map(move |j| (j * width + i0)..(j * width + i1))
    }

    /// The block's values of a grid `width` wide, row by row.
    pub(super) fn extract<T: Copy>(&self, cells: &[T], width: usize) -> Vec<T> {
        self.cells(width).map(|c| cells[c]).collect()
    }

    /// Writes a block's values (as [`CellRect::extract`] gives them) into a grid `width` wide.
    pub(super) fn insert<T: Copy>(&self, block: &[T], cells: &mut [T], width: usize) {
        for (c, &value) in self.cells(width).zip(block) {
            cells[c] = value;
        }
    }
}

/// The cells of a boolean grid with one of their four edge neighbours unset, and those with one
/// of their eight neighbours unset (cells beyond the grid count as unset): the set's border lines.
pub(super) fn border_cells(cells: &[bool], width: usize, height: usize) -> (Vec<bool>, Vec<bool>) {
    let set = |i: isize, j: isize| i >= 0 && j >= 0 && (i as usize) < width && (j as usize) < height && cells[j as usize * width + i as usize];
    let (mut four, mut eight) = (vec![false; cells.len()], vec![false; cells.len()]);
    for j in 0..height {
        for i in 0..width {
            let c = j * width + i;
            if !cells[c] {
                continue;
            }
            let (i, j) = (i as isize, j as isize);
            four[c] = !(set(i + 1, j) && set(i - 1, j) && set(i, j + 1) && set(i, j - 1));
            eight[c] = four[c] || !(set(i + 1, j + 1) && set(i + 1, j - 1) && set(i - 1, j + 1) && set(i - 1, j - 1));
        }
    }
    (four, eight)
}

/// The moments of a set of points, for the direction of the line through them (principal axis),
/// accumulated point by point (the border normal of every border cell fits one).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct LineFit {
    count: usize,
    sum: Vector2<f64>,
    /// Σx², Σxy, Σy².
    squares: [f64; 3],
}

impl LineFit {
    /// Adds a point (best given relative to a point nearby, which keeps the moments small).
    pub(super) fn add(&mut self, p: &Vector2<f64>) {
        self.count += 1;
        self.sum += p;
        self.squares[0] += p.x * p.x;
        self.squares[1] += p.x * p.y;
        self.squares[2] += p.y * p.y;
    }

    /// The line's direction, or `None` when the points do not lie along a line (fewer than two,
    /// or the smaller principal variance is not small against the larger).
    pub(super) fn direction(&self) -> Option<Vector2<f64>> {
        if self.count < 2 {
            return None;
        }
        let mean = self.sum / self.count as f64;
        let n = self.count as f64;
        let sxx = self.squares[0] - n * mean.x * mean.x;
        let sxy = self.squares[1] - n * mean.x * mean.y;
        let syy = self.squares[2] - n * mean.y * mean.y;
        let half_trace = (sxx + syy) / 2.0;
        let spread = (((sxx - syy) / 2.0).powi(2) + sxy * sxy).sqrt();
        let (large, small) = (half_trace + spread, half_trace - spread);
        if large <= 0.0 || small > 0.1 * large {
            return None;
        }
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        Some(Vector2::new(angle.cos(), angle.sin()))
    }
}

/// The footprint with its holes filled: cells that cannot be reached from the grid's edge without
/// crossing the footprint are unseen parts of the object (an occlusion in a partial view), not
/// outside it, so no push is planned at their rim.
pub(super) fn fill_holes(mut footprint: Vec<bool>, width: usize, height: usize) -> Vec<bool> {
    let mut outside = vec![false; footprint.len()];
    let mut stack: Vec<usize> = (0..width)
        .flat_map(|i| [i, (height - 1) * width + i])
        .chain((0..height).flat_map(|j| [j * width, j * width + width - 1]))
        .filter(|&c| !footprint[c])
        .collect();
    for &c in &stack {
        outside[c] = true;
    }
    // Every cell on the stack is outside already, so each cell is pushed at most once.
    while let Some(c) = stack.pop() {
        let (i, j) = (c % width, c / width);
        let neighbours = [(i > 0).then(|| c - 1), (i + 1 < width).then(|| c + 1), (j > 0).then(|| c - width), (j + 1 < height).then(|| c + width)];
        for n in neighbours.into_iter().flatten() {
            if !outside[n] && !footprint[n] {
                outside[n] = true;
                stack.push(n);
            }
        }
    }
    for (cell, out) in footprint.iter_mut().zip(outside) {
        *cell = !out;
    }
    footprint
}

/// Morphological closing (dilation, then erosion) of a boolean grid with a square of half-size
/// `radius` cells, by running sums along rows and then columns.
pub(super) fn close(cells: &[bool], width: usize, height: usize, radius: usize) -> Vec<bool> {
    square_filter(&dilate(cells, width, height, radius), width, height, radius, true)
}

/// Dilation of a boolean grid with a square of half-size `radius` cells: the cells within
/// `radius` cells (in x and in y) of a set cell.
pub(super) fn dilate(cells: &[bool], width: usize, height: usize, radius: usize) -> Vec<bool> {
    square_filter(cells, width, height, radius, false)
}

/// `erode = false`: a cell is set when any cell of its square is; `erode = true`: when all are
/// (cells beyond the grid count as unset).
fn square_filter(cells: &[bool], width: usize, height: usize, radius: usize, erode: bool) -> Vec<bool> {
    if width == 0 || height == 0 {
        return cells.to_vec();
    }
    let full = 2 * radius as u32 + 1;
    let keep = |set: u32| if erode { set == full } else { set > 0 };
    // Rows: a prefix sum along each row.
    let mut rows = vec![false; cells.len()];
    let mut prefix = vec![0u32; width + 1];
    for (row, out) in cells.chunks_exact(width).zip(rows.chunks_exact_mut(width)) {
        for (i, &cell) in row.iter().enumerate() {
            prefix[i + 1] = prefix[i] + u32::from(cell);
        }
        for (i, out) in out.iter_mut().enumerate() {
            *out = keep(prefix[(i + radius + 1).min(width)] - prefix[i.saturating_sub(radius)]);
        }
    }
    // Columns: prefix sums down every column at once, row by row (row-major, in cache order).
    let mut columns = vec![0u32; (height + 1) * width];
    for j in 0..height {
        for i in 0..width {
            columns[(j + 1) * width + i] = columns[j * width + i] + u32::from(rows[j * width + i]);
        }
    }
    let mut out = vec![false; cells.len()];
    for j in 0..height {
        let (top, bottom) = (j.saturating_sub(radius) * width, (j + radius + 1).min(height) * width);
        for i in 0..width {
            out[j * width + i] = keep(columns[bottom + i] - columns[top + i]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_over_different_data_agree_on_cells() {
        let a = CellGrid::covering(Vector2::new(-0.1, -0.05), Vector2::new(0.1, 0.05), 0.002, 0.07, 16);
        let b = CellGrid::covering(Vector2::new(-0.02, 0.0), Vector2::new(0.3, 0.01), 0.002, 0.07, 16);
        let p = Vector2::new(0.0123, 0.0047);
        let (ca, cb) = (a.index_of(&p).unwrap(), b.index_of(&p).unwrap());
        assert_eq!(a.center(ca), b.center(cb));
        let grown = a.grown_to(Vector2::new(-0.02, 0.0), Vector2::new(0.3, 0.01), 0.07, 16).unwrap();
        assert_eq!(grown.center(grown.remap(&a, ca)), a.center(ca));
        assert!(grown.grown_to(Vector2::new(0.0, 0.0), Vector2::new(0.01, 0.01), 0.07, 16).is_none());
    }

    #[test]
    fn a_line_fit_finds_the_direction_of_points_along_a_line_and_none_in_a_blob() {
        let mut line = LineFit::default();
        for k in 0..7 {
            line.add(&(Vector2::new(0.6, 0.8) * (k as f64 * 0.002) + Vector2::new(0.1, -0.05)));
        }
        let along = line.direction().unwrap();
        assert!((along.dot(&Vector2::new(0.6, 0.8)).abs() - 1.0).abs() < 1e-9, "{along}");
        let mut blob = LineFit::default();
        for (i, j) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
            blob.add(&Vector2::new(i as f64, j as f64));
        }
        assert!(blob.direction().is_none());
        let mut one = LineFit::default();
        one.add(&Vector2::zeros());
        assert!(one.direction().is_none());
    }

    #[test]
    fn closing_fills_a_one_cell_gap_and_holes_are_filled() {
        let (w, h) = (7, 7);
        let mut cells = vec![false; w * h];
        for i in 1..6 {
            for j in 1..6 {
                cells[j * w + i] = !(i == 3 && j == 3);
            }
        }
        assert!(fill_holes(cells.clone(), w, h)[3 * w + 3]);
        cells[3 * w + 1] = false;
        assert!(close(&cells, w, h, 1)[3 * w + 1]);
    }
}
