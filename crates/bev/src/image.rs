//! Plain images and their PNG files.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::BevError;

/// 8-bit RGB, row-major, `data.len() == width * height * 3`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

impl RgbImage {
    pub fn new(width: usize, height: usize) -> RgbImage {
        RgbImage {
            width,
            height,
            data: vec![0; width * height * 3],
        }
    }

    pub fn pixel(&self, row: usize, col: usize) -> [u8; 3] {
        let i = (row * self.width + col) * 3;
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    pub fn save_png(&self, path: &Path) -> Result<(), BevError> {
        write_png(
            path,
            self.width,
            self.height,
            png::ColorType::Rgb,
            &self.data,
        )
    }
}

/// Writes an 8-bit PNG (RGB or grayscale).
pub fn write_png(
    path: &Path,
    width: usize,
    height: usize,
    color: png::ColorType,
    data: &[u8],
) -> Result<(), BevError> {
    let file = path.display().to_string();
    let f = File::create(path).map_err(|source| BevError::Io {
        file: file.clone(),
        source,
    })?;
    let mut enc = png::Encoder::new(BufWriter::new(f), width as u32, height as u32);
    enc.set_color(color);
    enc.set_depth(png::BitDepth::Eight);
    let err = |e: png::EncodingError| BevError::Png {
        file: file.clone(),
        message: e.to_string(),
    };
    let mut w = enc.write_header().map_err(err)?;
    w.write_image_data(data).map_err(err)?;
    w.finish().map_err(err)?;
    Ok(())
}
