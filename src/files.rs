//! Limits on the files `inhand` reads, so that a hostile or mistaken file (a multi-gigabyte
//! "mesh", a PNG that declares a billion pixels) is refused with a clear error before it can
//! exhaust memory.

use crate::{Error, Result};
use std::path::Path;

/// Largest mesh (STL, OBJ) or point cloud (PLY) file, bytes.
pub const MAX_GEOMETRY_BYTES: u64 = 512 << 20;
/// Largest image file (depth PNG, mask), bytes.
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;
/// Largest image, pixels (a 4096 × 4096 depth image; depth cameras give well under 1 Mpx).
pub const MAX_IMAGE_PIXELS: u64 = 4096 * 4096;
/// Largest JSON or TOML description (camera intrinsics, scenario), bytes.
pub const MAX_TEXT_BYTES: u64 = 1 << 20;
/// Largest report an evaluation reads back (`runs.json`, `tasks.json`, `shard.json`), bytes.
pub const MAX_REPORT_BYTES: u64 = 256 << 20;

/// An error when `path` is larger than `max` bytes (`what` names the kind of file).
pub fn check_size(path: &Path, max: u64, what: &str) -> Result<()> {
    let size = std::fs::metadata(path).map_err(|e| Error::io(path, e))?.len();
    if size > max {
        return Err(Error::file(path, format!("{size} bytes is too large for {what} (at most {max})")));
    }
    Ok(())
}

/// The text of `path`, refused when larger than `max` bytes (`what` names the kind of file).
pub fn read_text(path: &Path, max: u64, what: &str) -> Result<String> {
    check_size(path, max, what)?;
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

/// An error when `bytes` are a PNG whose header declares more than [`MAX_IMAGE_PIXELS`] pixels
/// (checked before decoding, which would allocate them).
pub fn check_png_dimensions(path: &Path, bytes: &[u8]) -> Result<()> {
    const SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";
    if bytes.len() < 24 || &bytes[..8] != SIGNATURE || &bytes[12..16] != b"IHDR" {
        return Ok(()); // not a PNG with a header: the decoder reports what it is
    }
    let width = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let height = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    if u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS {
        return Err(Error::file(path, format!("the PNG declares {width}×{height} pixels, more than any depth camera gives")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_declaring_a_huge_image_is_refused_before_decoding() {
        let mut header = b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR".to_vec();
        header.extend_from_slice(&100_000u32.to_be_bytes());
        header.extend_from_slice(&100_000u32.to_be_bytes());
        let e = check_png_dimensions(Path::new("big.png"), &header).unwrap_err().to_string();
        assert!(e.contains("big.png") && e.contains("100000×100000"), "{e}");
        header[16..24].copy_from_slice(&[0, 0, 2, 0, 0, 0, 1, 0xa8]);
        assert!(check_png_dimensions(Path::new("ok.png"), &header).is_ok(), "512×424 is fine");
    }
}
