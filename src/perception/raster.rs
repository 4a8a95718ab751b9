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

/// Calls `visit(col, row, depth)` for every pixel centre within `rect` that the triangle (camera
/// frame, in front of the near plane) covers; a centre on an edge belongs to both triangles.
pub(crate) fn rasterise(corners: &[Point3<f64>; 3], k: &CameraIntrinsics, rect: &PixelRect, mut visit: impl FnMut(usize, usize, f64)) {
    let project = |p: &Point3<f64>| {
        let [x, y] = k.project(p);
        (x, y, 1.0 / p.z)
    };
    let [(x0, y0, w0), (x1, y1, w1), (x2, y2, w2)] = corners.map(|c| project(&c));
    let area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if area.abs() < 1e-12 || ![x0, y0, x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
        return;
    }
    let lo_x = x0.min(x1).min(x2).ceil().max(rect.cols.0 as f64);
    let hi_x = x0.max(x1).max(x2).floor().min(rect.cols.1 as f64);
    let lo_y = y0.min(y1).min(y2).ceil().max(rect.rows.0 as f64);
    let hi_y = y0.max(y1).max(y2).floor().min(rect.rows.1 as f64);
    if lo_x > hi_x || lo_y > hi_y {
        return;
    }
    // The barycentric coordinates are affine in the pixel's position: b_k · area = a_k x + d_k y
    // + c_k. Each row visits only the columns the three half-planes admit, widened by a
    // tolerance far above rounding (their bounds are affine in y too), and tests each with the
    // same tolerance as the edges' shared centres, without a division but the depth's.
    let (a0, d0, c0) = (y1 - y2, x2 - x1, x1 * y2 - x2 * y1);
    let (a1, d1, c1) = (y2 - y0, x0 - x2, x2 * y0 - x0 * y2);
    let lines = [(a0, d0, c0), (a1, d1, c1), (-a0 - a1, -d0 - d1, area - c0 - c1)];
    let sign = area.signum();
    let scale = [x0, y0, x1, y1, x2, y2].iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let slack = 1e-6 * scale * scale + 1e-9 * area.abs();
    // sign · (a x + d y + c) ≥ −slack, solved for x as x ≥ (or ≤) p + q y where the edge is not
    // parallel to the rows.
    let bounds = lines.map(|(a, d, c)| {
        let a = sign * a;
        (a.abs() > 1e-12).then(|| (a > 0.0, -(sign * c + slack) / a, -sign * d / a))
    });
    let inverse_area = 1.0 / area;
    let [(a0, d0, c0), (a1, d1, c1)] = [(a0, d0, c0), (a1, d1, c1)].map(|(a, d, c)| (a * inverse_area, d * inverse_area, c * inverse_area));
    for row in lo_y as usize..=hi_y as usize {
        let y = row as f64;
        let (mut first, mut last) = (lo_x, hi_x);
        for &(lower, p, q) in bounds.iter().flatten() {
            // Clamped to the row's range first, so the integer rounding below is exact.
            let bound = (p + q * y).clamp(lo_x - 1.0, hi_x + 1.0);
            if lower {
                first = first.max(ceil(bound));
            } else {
                last = last.min(floor(bound));
            }
        }
        if first > last {
            continue;
        }
        let (row0, row1) = (d0 * y + c0, d1 * y + c1);
        for col in first as usize..=last as usize {
            let x = col as f64;
            let (b0, b1) = (a0 * x + row0, a1 * x + row1);
            let b2 = 1.0 - b0 - b1;
            if b0 >= -1e-9 && b1 >= -1e-9 && b2 >= -1e-9 {
                visit(col, row, 1.0 / (b0 * w0 + b1 * w1 + b2 * w2));
            }
        }
    }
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
}
