//! From a depth frame to a cloud: the filtering real depth needs (OpenCV's median or bilateral
//! filter, range limits, flying pixels at depth edges) and pinhole back-projection, x = (u − cx)·z/fx,
//! y = (v − cy)·z/fy, in the camera's optical frame (x right, y down, z forward, metres).

use super::DepthFrame;
use super::view_normals::estimate_view_normals;
use crate::cloud::PointCloud;
use crate::{Error, Result};
use nalgebra::Point3;
use opencv::core::{BORDER_DEFAULT, BORDER_REPLICATE, Mat, MatTraitConstManual, Point, Scalar};
use opencv::imgproc;

/// OpenCV's edge-preserving bilateral filter, run on depth in metres (32-bit float).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilateralFilter {
    /// Neighbourhood diameter, pixels.
    pub diameter_px: i32,
    /// Range sigma, metres: depth differences much larger than this are not smoothed across.
    pub sigma_depth_m: f64,
    /// Spatial sigma, pixels.
    pub sigma_space_px: f64,
}

/// Which smoothing to apply before back-projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// None.
    None,
    /// OpenCV `medianBlur` on the raw 16-bit depth; kernel 3 or 5.
    Median {
        /// Kernel side, pixels (3 or 5).
        kernel: i32,
    },
    /// OpenCV `bilateralFilter`.
    Bilateral(BilateralFilter),
}

/// The depth filtering applied by [`filter_depth`]. Pixels without a reading stay without one:
/// smoothing never invents depth in holes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthFilter {
    /// Readings nearer than this are dropped, metres (the Kinect v2 sees from 0.5 m).
    pub min_depth_m: f64,
    /// Readings farther than this are dropped, metres.
    pub max_depth_m: f64,
    /// Flying pixels: a reading is dropped when a valid 3×3 neighbour differs from it by more
    /// than this fraction of its depth (`None` keeps them).
    pub flying_pixel_ratio: Option<f64>,
    /// Smoothing, applied before the flying-pixel test.
    pub smoothing: Smoothing,
}

impl Default for DepthFilter {
    fn default() -> Self {
        Self {
            min_depth_m: 0.3,
            max_depth_m: 4.5,
            flying_pixel_ratio: Some(0.03),
            smoothing: Smoothing::Median { kernel: 3 },
        }
    }
}

fn cv(context: &str) -> impl Fn(opencv::Error) -> Error + '_ {
    move |e| Error::InvalidConfig(format!("OpenCV {context}: {e}"))
}

fn to_vec<T: opencv::core::DataType + Copy>(mat: &Mat, context: &str) -> Result<Vec<T>> {
    Ok(mat.data_typed::<T>().map_err(cv(context))?.to_vec())
}

/// Applies `filter` to the frame's raw depth; returns raw depth units (0 = no reading).
pub fn filter_depth(frame: &DepthFrame, filter: &DepthFilter) -> Result<Vec<u16>> {
    if !(filter.min_depth_m.is_finite() && filter.max_depth_m > filter.min_depth_m) {
        return Err(Error::InvalidConfig(format!(
            "depth range {}..{} m is empty",
            filter.min_depth_m, filter.max_depth_m
        )));
    }
    let rows = frame.intrinsics.height as i32;
    let cols = frame.intrinsics.width as i32;
    let scale = frame.intrinsics.depth_scale;
    let raw = &frame.depth;
    let smoothed: Vec<u16> = match filter.smoothing {
        Smoothing::None => raw.clone(),
        Smoothing::Median { kernel } => {
            if kernel != 3 && kernel != 5 {
                return Err(Error::InvalidConfig(format!("median kernel {kernel} must be 3 or 5 for 16-bit depth")));
            }
            let src = Mat::new_rows_cols_with_data(rows, cols, raw).map_err(cv("wrap"))?;
            let mut dst = Mat::default();
            imgproc::median_blur(&src, &mut dst, kernel).map_err(cv("medianBlur"))?;
            to_vec(&dst, "medianBlur")?
        }
        Smoothing::Bilateral(b) => {
            let metres: Vec<f32> = raw.iter().map(|&d| (d as f64 * scale) as f32).collect();
            let src = Mat::new_rows_cols_with_data(rows, cols, &metres).map_err(cv("wrap"))?;
            let mut dst = Mat::default();
            imgproc::bilateral_filter(&src, &mut dst, b.diameter_px, b.sigma_depth_m, b.sigma_space_px, BORDER_DEFAULT)
                .map_err(cv("bilateralFilter"))?;
            let out: Vec<f32> = to_vec(&dst, "bilateralFilter")?;
            out.iter().map(|&m| (m as f64 / scale).round().clamp(0.0, u16::MAX as f64) as u16).collect()
        }
    };
    let (lo, hi) = (filter.min_depth_m / scale, filter.max_depth_m / scale);
    let mut depth: Vec<u16> = raw
        .iter()
        .zip(&smoothed)
        .map(|(&r, &s)| if r == 0 || (s as f64) < lo || (s as f64) > hi { 0 } else { s })
        .collect();
    if let Some(ratio) = filter.flying_pixel_ratio {
        remove_flying_pixels(&mut depth, rows, cols, ratio)?;
    }
    Ok(depth)
}

/// Drops readings whose 3×3 neighbourhood (OpenCV dilate / erode, holes ignored) spans more than
/// `ratio` of their depth: the interpolated points between a foreground edge and the background.
fn remove_flying_pixels(depth: &mut [u16], rows: i32, cols: i32, ratio: f64) -> Result<()> {
    let kernel = Mat::default();
    let anchor = Point::new(-1, -1);
    let border = imgproc::morphology_default_border_value().map_err(cv("border"))?;
    let src = Mat::new_rows_cols_with_data(rows, cols, depth).map_err(cv("wrap"))?;
    let mut max = Mat::default();
    imgproc::dilate(&src, &mut max, &kernel, anchor, 1, BORDER_REPLICATE, border).map_err(cv("dilate"))?;
    let holes_high: Vec<u16> = depth.iter().map(|&d| if d == 0 { u16::MAX } else { d }).collect();
    let src_high = Mat::new_rows_cols_with_data(rows, cols, &holes_high).map_err(cv("wrap"))?;
    let mut min = Mat::default();
    imgproc::erode(&src_high, &mut min, &kernel, anchor, 1, BORDER_REPLICATE, Scalar::all(f64::MAX))
        .map_err(cv("erode"))?;
    let max: Vec<u16> = to_vec(&max, "dilate")?;
    let min: Vec<u16> = to_vec(&min, "erode")?;
    for ((d, &hi), &lo) in depth.iter_mut().zip(&max).zip(&min) {
        let z = *d as f64;
        if *d != 0 && ((hi as f64 - z) > ratio * z || (z - lo as f64) > ratio * z) {
            *d = 0;
        }
    }
    Ok(())
}

/// Back-projects the valid readings of `depth` (raw units, the frame's size) where `mask` is true
/// (all pixels without a mask) into the camera's optical frame. `None` when no pixel is left.
pub fn back_project(frame: &DepthFrame, depth: &[u16], mask: Option<&[bool]>) -> Result<Option<PointCloud>> {
    let k = &frame.intrinsics;
    let pixels = k.width as usize * k.height as usize;
    if depth.len() != pixels || mask.is_some_and(|m| m.len() != pixels) {
        return Err(Error::InvalidConfig(format!(
            "depth ({}) or mask size does not match the {}x{} camera",
            depth.len(),
            k.width,
            k.height
        )));
    }
    let mut points = Vec::new();
    for v in 0..k.height as usize {
        let row = v * k.width as usize;
        let y_per_z = (v as f64 - k.cy) / k.fy;
        for u in 0..k.width as usize {
            let raw = depth[row + u];
            if raw == 0 || mask.is_some_and(|m| !m[row + u]) {
                continue;
            }
            let z = raw as f64 * k.depth_scale;
            points.push(Point3::new((u as f64 - k.cx) / k.fx * z, y_per_z * z, z));
        }
    }
    if points.is_empty() {
        return Ok(None);
    }
    PointCloud::new(points, None).map(Some)
}

/// The segmented partial view of a frame, ready to plan on or to register: filtered, masked,
/// back-projected into the camera's optical frame (x right, y down, z forward, metres), with
/// normals (PCA over `normal_radius_m`) facing the camera. An error when nothing is left.
pub fn depth_view_cloud(
    frame: &DepthFrame,
    mask: Option<&[bool]>,
    filter: &DepthFilter,
    normal_radius_m: f64,
) -> Result<PointCloud> {
    let depth = filter_depth(frame, filter)?;
    let cloud = back_project(frame, &depth, mask)?
        .ok_or_else(|| Error::InvalidCloud("no valid depth reading inside the mask".into()))?;
    let normals = estimate_view_normals(&cloud, normal_radius_m, Point3::origin());
    cloud.with_normals(normals)
}
