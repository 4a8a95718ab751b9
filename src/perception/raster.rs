//! Pinhole rasterisation of triangles: which pixel centres a triangle in the camera's optical
//! frame covers, and its depth there (1/z interpolated in the image, so the depth is exact for a
//! plane), with triangles cut at a near plane first. Used where a whole robot must be drawn into
//! a depth image in milliseconds: the URDF filter's hulls and the simulated camera's robot.

use super::frame::CameraIntrinsics;
use nalgebra::Point3;

/// Triangles closer to the camera than this are cut, metres.
pub(crate) const NEAR_PLANE_M: f64 = 0.02;

/// An inclusive rectangle of pixels: columns `cols.0..=cols.1`, rows `rows.0..=rows.1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PixelRect {
    pub cols: (usize, usize),
    pub rows: (usize, usize),
}

impl PixelRect {
    /// The whole image.
    pub(crate) fn image(k: &CameraIntrinsics) -> Self {
        Self { cols: (0, k.width as usize - 1), rows: (0, k.height as usize - 1) }
    }

    /// The pixels whose centres the projections of `points` (in front of the camera) can cover,
    /// within the image; `None` when none.
    pub(crate) fn covering<'a>(points: impl IntoIterator<Item = &'a Point3<f64>>, k: &CameraIntrinsics) -> Option<Self> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            let pixel = k.project(p);
            for axis in 0..2 {
                lo[axis] = lo[axis].min(pixel[axis]);
                hi[axis] = hi[axis].max(pixel[axis]);
            }
        }
        let last = [f64::from(k.width) - 1.0, f64::from(k.height) - 1.0];
        let range = |axis: usize| {
            let (a, b) = (lo[axis].ceil().max(0.0), hi[axis].floor().min(last[axis]));
            (a <= b).then(|| (a as usize, b as usize))
        };
        Some(Self { cols: range(0)?, rows: range(1)? })
    }

    /// Whether the pixel is in the rectangle.
    pub(crate) fn contains(&self, col: usize, row: usize) -> bool {
        (self.cols.0..=self.cols.1).contains(&col) && (self.rows.0..=self.rows.1).contains(&row)
    }

    /// Columns in the rectangle.
    pub(crate) fn width(&self) -> usize {
        self.cols.1 - self.cols.0 + 1
    }

    /// Pixels in the rectangle.
    pub(crate) fn len(&self) -> usize {
        self.width() * (self.rows.1 - self.rows.0 + 1)
    }

    /// Where a row span within the rectangle lies in a row-major buffer over it.
    pub(crate) fn cells(&self, span: &RowSpan) -> std::ops::RangeInclusive<usize> {
        let start = (span.row - self.rows.0) * self.width() + span.first - self.cols.0;
        start..=start + (span.last - span.first)
    }
}

/// The triangle (camera frame) cut to z ≥ [`NEAR_PLANE_M`]: none, one or two triangles.
pub(crate) fn clip_near(corners: &[Point3<f64>; 3]) -> [Option<[Point3<f64>; 3]>; 2] {
    let inside = corners.map(|c| c.z >= NEAR_PLANE_M);
    match inside.iter().filter(|&&i| i).count() {
        3 => return [Some(*corners), None],
        0 => return [None, None],
        _ => {}
    }
    // Walk the edges, keeping inside corners and the crossings (Sutherland-Hodgman, one plane).
    let mut polygon = Vec::with_capacity(4);
    for i in 0..3 {
        let (a, b) = (corners[i], corners[(i + 1) % 3]);
        if inside[i] {
            polygon.push(a);
        }
        if inside[i] != inside[(i + 1) % 3] {
            let s = (NEAR_PLANE_M - a.z) / (b.z - a.z);
            polygon.push(a + (b - a) * s);
        }
    }
    match polygon.as_slice() {
        [a, b, c] => [Some([*a, *b, *c]), None],
        [a, b, c, d] => [Some([*a, *b, *c]), Some([*a, *c, *d])],
        _ => [None, None],
    }
}

/// The pixel centres of one image row that a triangle covers, `first..=last`, and the reciprocal
/// of the triangle's depth along the row (affine in the column, as 1/z is over a projected plane).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowSpan {
    pub row: usize,
    pub first: usize,
    pub last: usize,
    inverse_depth_at_first: f64,
    inverse_depth_per_column: f64,
}

impl RowSpan {
    /// 1/z at each pixel of the span, first to last, 1/m.
    pub(crate) fn inverse_depths(&self) -> impl Iterator<Item = f64> + use<> {
        let (at_first, per_column) = (self.inverse_depth_at_first, self.inverse_depth_per_column);
        // A span is at most an image row wide, so its offsets fit an i32 (converted to f64 by one
        // instruction, as a usize is not).
        (0..=(self.last - self.first) as i32).map(move |i| at_first + per_column * f64::from(i))
    }
}

/// Calls `visit(col, row, depth)` for every pixel centre within `rect` that the triangle (camera
/// frame, in front of the near plane) covers; a centre on an edge belongs to both triangles.
pub(crate) fn rasterise(corners: &[Point3<f64>; 3], k: &CameraIntrinsics, rect: &PixelRect, mut visit: impl FnMut(usize, usize, f64)) {
    rasterise_rows(corners, k, rect, |span| {
        for (col, w) in (span.first..=span.last).zip(span.inverse_depths()) {
            visit(col, span.row, 1.0 / w);
        }
    });
}

/// Calls `visit` with each row's span of the pixel centres within `rect` that the triangle (camera
/// frame, in front of the near plane) covers, the same pixels as [`rasterise`] visits.
pub(crate) fn rasterise_rows(corners: &[Point3<f64>; 3], k: &CameraIntrinsics, rect: &PixelRect, mut visit: impl FnMut(RowSpan)) {
    let project = |p: &Point3<f64>| {
        let [x, y] = k.project(p);
        (x, y, 1.0 / p.z)
    };
    let [(x0, y0, w0), (x1, y1, w1), (x2, y2, w2)] = corners.map(|c| project(&c));
    let area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if area.abs() < 1e-12 || ![x0, y0, x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
        return;
    }
    let lo_x = max(ceil(min(min(x0, x1), x2)), rect.cols.0 as f64);
    let hi_x = min(floor(max(max(x0, x1), x2)), rect.cols.1 as f64);
    let lo_y = max(ceil(min(min(y0, y1), y2)), rect.rows.0 as f64);
    let hi_y = min(floor(max(max(y0, y1), y2)), rect.rows.1 as f64);
    if lo_x > hi_x || lo_y > hi_y {
        return;
    }
    // The barycentric coordinates are affine in the pixel's position: b_k · area = a_k x + d_k y
    // + c_k. A pixel is covered when all three are at least −1e-9 (the edges' shared centres
    // belong to both triangles). In a row that is an interval of columns: each row first takes
    // the columns the three half-planes admit widened by a tolerance far above rounding (their
    // bounds are affine in y too), then narrows them by the exact test at either end.
    let (a0, d0, c0) = (y1 - y2, x2 - x1, x1 * y2 - x2 * y1);
    let (a1, d1, c1) = (y2 - y0, x0 - x2, x2 * y0 - x0 * y2);
    let lines = [(a0, d0, c0), (a1, d1, c1), (-a0 - a1, -d0 - d1, area - c0 - c1)];
    let sign = area.signum();
    let scale = [x0, y0, x1, y1, x2, y2].iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let slack = 1e-6 * scale * scale + 1e-9 * area.abs();
    // sign · (a x + d y + c) ≥ −slack, solved for x as x ≥ (or ≤) p + q y where the edge is not
    // parallel to the rows. The three a sum to 0, so at most two bound each side; the unused
    // places bound nothing.
    let (mut lower, mut upper) = ([(lo_x - 1.0, 0.0); 2], [(hi_x + 1.0, 0.0); 2]);
    let (mut lowers, mut uppers) = (0, 0);
    for (a, d, c) in lines {
        let a = sign * a;
        let bound = (-(sign * c + slack) / a, -sign * d / a);
        if a > 1e-12 {
            lower[lowers] = bound;
            lowers += 1;
        } else if a < -1e-12 {
            upper[uppers] = bound;
            uppers += 1;
        }
    }
    let inverse_area = 1.0 / area;
    let [(a0, d0, c0), (a1, d1, c1)] = [(a0, d0, c0), (a1, d1, c1)].map(|(a, d, c)| (a * inverse_area, d * inverse_area, c * inverse_area));
    // 1/z = b0 w0 + b1 w1 + b2 w2 with b2 = 1 − b0 − b1: affine in x along a row.
    let inverse_depth_per_column = a0 * (w0 - w2) + a1 * (w1 - w2);
    // Clamped to the row's range first, so the integer rounding is exact.
    let at = |(p, q): (f64, f64), y: f64| min(max(p + q * y, lo_x - 1.0), hi_x + 1.0);
    for row in lo_y as usize..=hi_y as usize {
        let y = row as f64;
        let (row0, row1) = (d0 * y + c0, d1 * y + c1);
        let covers = |x: f64| {
            let (b0, b1) = (a0 * x + row0, a1 * x + row1);
            b0 >= -1e-9 && b1 >= -1e-9 && 1.0 - b0 - b1 >= -1e-9
        };
        let mut first = max(max(lo_x, ceil(at(lower[0], y))), ceil(at(lower[1], y)));
        let mut last = min(min(hi_x, floor(at(upper[0], y))), floor(at(upper[1], y)));
        while first <= last && !covers(first) {
            first += 1.0;
        }
        while last > first && !covers(last) {
            last -= 1.0;
        }
        if first > last {
            continue;
        }
        let inverse_depth_at_first = (row0 + a0 * first) * (w0 - w2) + (row1 + a1 * first) * (w1 - w2) + w2;
        visit(RowSpan { row, first: first as usize, last: last as usize, inverse_depth_at_first, inverse_depth_per_column });
    }
}

/// The larger of two finite values (one instruction: `f64::max` also orders NaN).
fn max(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of two finite values, as [`max`].
fn min(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// ⌈v⌉ for |v| < 2⁵², without libm's call (the baseline x86-64 has no rounding instruction).
fn ceil(v: f64) -> f64 {
    let t = v as i64 as f64;
    if t < v { t + 1.0 } else { t }
}

/// ⌊v⌋ for |v| < 2⁵², as [`ceil`].
fn floor(v: f64) -> f64 {
    let t = v as i64 as f64;
    if t > v { t - 1.0 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_through_the_near_plane_is_cut_there() {
        let corners = [Point3::new(0.0, 0.0, -1.0), Point3::new(1.0, 0.0, 1.0), Point3::new(0.0, 1.0, 1.0)];
        let pieces: Vec<_> = clip_near(&corners).into_iter().flatten().collect();
        assert_eq!(pieces.len(), 2);
        assert!(pieces.iter().flatten().all(|c| c.z >= NEAR_PLANE_M - 1e-12));
        assert_eq!(clip_near(&corners.map(|c| Point3::new(c.x, c.y, -2.0))), [None, None]);
    }

    #[test]
    fn a_slanted_triangle_covers_the_pixels_inside_it_at_the_depth_of_its_plane() {
        let k = CameraIntrinsics { width: 40, height: 30, fx: 20.0, fy: 20.0, cx: 20.0, cy: 15.0, depth_scale: 0.001 };
        // The plane z = 1 + x, cut to a triangle spanning x, y in [-0.5, 0.5] at its corners.
        let corners = [Point3::new(-0.5, -0.5, 0.5), Point3::new(0.5, -0.5, 1.5), Point3::new(-0.5, 0.5, 0.5)];
        let mut covered = Vec::new();
        rasterise(&corners, &k, &PixelRect::image(&k), |col, row, z| covered.push((col, row, z)));
        assert!(covered.len() > 20);
        for (col, row, z) in covered {
            // The pixel's ray (u, v, 1)·z meets z = 1 + x at z = 1 / (1 − u).
            let (u, v) = ((col as f64 - k.cx) / k.fx, (row as f64 - k.cy) / k.fy);
            assert!((z - 1.0 / (1.0 - u)).abs() < 1e-9, "({col}, {row}): {z}");
            let (x, y) = (u * z, v * z);
            assert!(x >= -0.5 - 1e-6 && y >= -0.5 - 1e-6 && x + y <= 1e-6, "({col}, {row}) is outside the triangle");
        }
    }

    #[test]
    fn the_rows_cover_exactly_the_pixel_centres_whose_barycentric_coordinates_are_not_negative() {
        let k = CameraIntrinsics { width: 64, height: 48, fx: 40.0, fy: 40.0, cx: 32.0, cy: 24.0, depth_scale: 0.001 };
        let rect = PixelRect::image(&k);
        // A fixed spread of triangles at 1-2 m (a linear congruential sequence), some slivers,
        // some past the image's border; and a pair sharing an edge through pixel centres.
        let mut state = 12345u64;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut triangles: Vec<[Point3<f64>; 3]> = (0..300)
            .map(|_| [(); 3].map(|_| Point3::new(next() * 2.0 - 1.0, next() * 1.6 - 0.8, 1.0 + next())))
            .collect();
        let at = |col: f64, row: f64| Point3::new((col - k.cx) / k.fx, (row - k.cy) / k.fy, 1.0);
        triangles.push([at(10.0, 10.0), at(30.0, 10.0), at(10.0, 30.0)]);
        triangles.push([at(30.0, 10.0), at(30.0, 30.0), at(10.0, 30.0)]);
        for corners in &triangles {
            let mut visited = Vec::new();
            rasterise(corners, &k, &rect, |col, row, _| visited.push((col, row)));
            let [p0, p1, p2] = corners.map(|c| k.project(&c));
            let area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
            let mut expected = Vec::new();
            if area.abs() >= 1e-12 {
                for row in 0..k.height as usize {
                    for col in 0..k.width as usize {
                        let (x, y) = (col as f64, row as f64);
                        let edge = |a: [f64; 2], b: [f64; 2]| ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / area;
                        if [edge(p1, p2), edge(p2, p0), edge(p0, p1)].iter().all(|b| *b >= -1e-9) {
                            expected.push((col, row));
                        }
                    }
                }
            }
            visited.sort_unstable();
            expected.sort_unstable();
            assert_eq!(visited, expected, "{corners:?}");
        }
        // The shared diagonal's centres belong to both halves of the square.
        let count = |t: &[Point3<f64>; 3]| {
            let mut n = 0;
            rasterise(t, &k, &rect, |_, _, _| n += 1);
            n
        };
        assert_eq!(count(&triangles[300]) + count(&triangles[301]), 21 * 21 + 21);
    }
}
