//! 16-bit PNG depth images and 8/16-bit masks, read and written with OpenCV.
//!
//! A depth PNG holds one unsigned 16-bit channel; 0 means no reading. The metres per unit are not
//! in the file: they come from [`super::CameraIntrinsics::depth_scale`] (0.001 for millimetres, as
//! the paper's Kinect and OpenNI cameras write; 1/5000 for the TUM RGB-D benchmark's files).

use super::{CameraIntrinsics, DepthFrame};
use crate::geometry::Pose;
use crate::{Error, Result};
use opencv::core::{CV_8U, CV_16U, Mat, MatTraitConst, MatTraitConstManual, Vector};
use opencv::imgcodecs;
use std::path::Path;

/// A single-channel image as read from a file: row-major values, `width × height`.
#[derive(Debug, Clone, PartialEq)]
pub struct RawImage<T> {
    /// Columns.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Row-major values.
    pub data: Vec<T>,
}

/// Decodes an image file into an OpenCV matrix, unchanged (bit depth and channels kept).
fn decode(path: &Path) -> Result<Mat> {
    crate::files::check_size(path, crate::files::MAX_IMAGE_BYTES, "an image")?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    crate::files::check_png_dimensions(path, &bytes)?;
    let buffer = Vector::<u8>::from_slice(&bytes);
    let image = imgcodecs::imdecode(&buffer, imgcodecs::IMREAD_UNCHANGED)
        .map_err(|e| Error::file(path, format!("not a readable image: {e}")))?;
    if image.empty() {
        return Err(Error::file(path, "not a readable image (corrupt, truncated or unknown format)"));
    }
    if image.channels() != 1 {
        return Err(Error::file(path, format!("expected one channel, the image has {}", image.channels())));
    }
    Ok(image)
}

fn values<T: opencv::core::DataType + Copy>(image: &Mat, path: &Path) -> Result<RawImage<T>> {
    let data =
        image.data_typed::<T>().map_err(|e| Error::file(path, format!("cannot access the pixels: {e}")))?.to_vec();
    Ok(RawImage { width: image.cols() as u32, height: image.rows() as u32, data })
}

/// Reads a 16-bit single-channel PNG (or any format OpenCV reads at 16 bits) as raw depth units.
/// An 8-bit, multi-channel, corrupt or truncated file is an error.
pub fn read_depth_png(path: &Path) -> Result<RawImage<u16>> {
    let image = decode(path)?;
    if image.depth() != CV_16U {
        return Err(Error::file(
            path,
            "the depth image is not 16-bit unsigned (an 8-bit image cannot hold millimetre depth)",
        ));
    }
    values(&image, path)
}

/// Reads a depth PNG into a frame, checking its size against the camera.
pub fn read_depth_frame(
    path: &Path,
    intrinsics: CameraIntrinsics,
    camera_in_world: Pose,
    timestamp: f64,
) -> Result<DepthFrame> {
    let image = read_depth_png(path)?;
    if image.width != intrinsics.width || image.height != intrinsics.height {
        return Err(Error::file(
            path,
            format!(
                "the depth image is {}x{}, the camera is {}x{}",
                image.width, image.height, intrinsics.width, intrinsics.height
            ),
        ));
    }
    DepthFrame::new(image.data, intrinsics, camera_in_world, timestamp)
}

/// Writes a frame's depth as a 16-bit PNG (raw units, 0 = no reading).
pub fn write_depth_png(path: &Path, frame: &DepthFrame) -> Result<()> {
    let rows = frame.intrinsics.height as i32;
    let cols = frame.intrinsics.width as i32;
    let image = Mat::new_rows_cols_with_data(rows, cols, &frame.depth)
        .map_err(|e| Error::file(path, format!("cannot wrap the depth buffer: {e}")))?;
    write_png(path, &image)
}

/// Writes an OpenCV image as PNG (its encoder is chosen by the file name).
pub(crate) fn write_png(path: &Path, image: &impl opencv::core::ToInputArray) -> Result<()> {
    let written = imgcodecs::imwrite(path.as_os_str(), image, &Vector::new())
        .map_err(|e| Error::file(path, format!("cannot write the PNG: {e}")))?;
    if !written {
        return Err(Error::file(path, "OpenCV could not write the PNG"));
    }
    Ok(())
}

/// Reads an object mask (8- or 16-bit, one channel): non-zero pixels belong to the object.
pub fn read_mask_png(path: &Path) -> Result<RawImage<bool>> {
    let image = decode(path)?;
    let image = match image.depth() {
        d if d == CV_8U => values::<u8>(&image, path).map(|m| RawImage {
            width: m.width,
            height: m.height,
            data: m.data.iter().map(|&v| v != 0).collect(),
        }),
        d if d == CV_16U => values::<u16>(&image, path).map(|m| RawImage {
            width: m.width,
            height: m.height,
            data: m.data.iter().map(|&v| v != 0).collect(),
        }),
        _ => Err(Error::file(path, "a mask must be an 8- or 16-bit unsigned image")),
    }?;
    Ok(image)
}
