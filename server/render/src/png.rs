//! PNG files: what `raybeat render` writes and the golden tests read back.

use raybeat_core::error::{Error, Result};
use std::path::Path;

pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let img = image::RgbaImage::from_raw(width, height, rgba.to_vec())
        .ok_or_else(|| Error::Internal(format!("image buffer of {} bytes is not {width}x{height}", rgba.len())))?;
    img.save(path).map_err(|e| match e {
        image::ImageError::IoError(io) => Error::user_file(path, io),
        other => Error::Internal(format!("{}: {other}", path.display())),
    })
}

pub fn read_png(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let img = image::open(path).map_err(|e| match e {
        image::ImageError::IoError(io) => Error::user_file(path, io),
        other => Error::bad_input(path.display().to_string(), other.to_string()),
    })?;
    let rgba = img.to_rgba8();
    Ok((rgba.width(), rgba.height(), rgba.into_raw()))
}
