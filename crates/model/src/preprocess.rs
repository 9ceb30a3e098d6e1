//! Image input in one place: PNG decoding, the BEV's 1000×800 → 256×256 area resize
//! (the agent's `cv2.INTER_AREA`), and torchvision's ImageNet preset
//! (`ImageClassification`: resize shorter side, bicubic + antialias; centre crop; normalise).
use crate::config::ModelConfig;
use crate::error::{ModelError, Result};
use std::path::Path;
use tch::{Device, Kind, Tensor};

pub const IMAGENET_MEAN: [f64; 3] = [0.485, 0.456, 0.406];
pub const IMAGENET_STD: [f64; 3] = [0.229, 0.224, 0.225];

/// An 8-bit RGB image, row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl RgbImage {
    /// Decodes any PNG colour type / bit depth to 8-bit RGB (alpha dropped, grey expanded).
    pub fn read_png(path: &Path) -> Result<Self> {
        let err = |m: String| ModelError::Png {
            path: path.into(),
            message: m,
        };
        let file = std::fs::File::open(path).map_err(|e| ModelError::io(path, e))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = dec.read_info().map_err(|e| err(e.to_string()))?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| err("image too large".into()))?;
        let mut buf = vec![0u8; size];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| err(e.to_string()))?;
        buf.truncate(info.buffer_size());
        let (w, h) = (info.width, info.height);
        let px = (w as usize) * (h as usize);
        let data = match info.color_type {
            png::ColorType::Rgb => buf,
            png::ColorType::Rgba => buf
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect(),
            png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g]).collect(),
            png::ColorType::GrayscaleAlpha => buf
                .chunks_exact(2)
                .flat_map(|p| [p[0], p[0], p[0]])
                .collect(),
            png::ColorType::Indexed => return Err(err("palette not expanded".into())),
        };
        if data.len() != px * 3 {
            return Err(err(format!("decoded {} bytes for {w}×{h} RGB", data.len())));
        }
        Ok(RgbImage {
            width: w,
            height: h,
            data,
        })
    }

    pub fn write_png(&self, path: &Path) -> Result<()> {
        let err = |m: String| ModelError::Png {
            path: path.into(),
            message: m,
        };
        let file = std::fs::File::create(path).map_err(|e| ModelError::io(path, e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| err(e.to_string()))?;
        w.write_image_data(&self.data)
            .map_err(|e| err(e.to_string()))?;
        w.finish().map_err(|e| err(e.to_string()))
    }

    /// [1, 3, H, W] float in [0, 1] on `device`.
    pub fn to_tensor(&self, device: Device) -> Tensor {
        let (h, w) = (self.height as i64, self.width as i64);
        Tensor::from_slice(&self.data)
            .view([h, w, 3])
            .permute([2, 0, 1])
            .unsqueeze(0)
            .to_kind(Kind::Float)
            .to_device(device)
            / 255.0
    }
}

/// Resizes [N, C, H, W] to [N, C, out_h, out_w] by exact pixel-area averaging, what
/// OpenCV's `INTER_AREA` does when shrinking (the agent's BEV → 256×256 step).
pub fn area_resize(x: &Tensor, out_h: i64, out_w: i64) -> Tensor {
    let s = x.size();
    let ry = area_matrix(s[2], out_h, x.device()); // [out_h, H]
    let rx = area_matrix(s[3], out_w, x.device()); // [out_w, W]
    ry.matmul(x).matmul(&rx.transpose(0, 1))
}

/// Row i averages input span [i·r, (i+1)·r) with r = n_in/n_out, by overlap length.
fn area_matrix(n_in: i64, n_out: i64, device: Device) -> Tensor {
    let r = n_in as f64 / n_out as f64;
    let mut m = vec![0f32; (n_in * n_out) as usize];
    for i in 0..n_out {
        let (a, b) = (i as f64 * r, (i + 1) as f64 * r);
        let mut j = a.floor() as i64;
        while (j as f64) < b && j < n_in {
            let overlap = (b.min((j + 1) as f64) - a.max(j as f64)).max(0.0);
            m[(i * n_in + j) as usize] = (overlap / r) as f32;
            j += 1;
        }
    }
    Tensor::from_slice(&m).view([n_out, n_in]).to_device(device)
}

/// torchvision's `ImageClassification` preset on [N, C, H, W] floats in [0, 1]: resize the
/// shorter side to `resize_size` (bicubic, antialias; skipped when it already matches),
/// centre-crop `crop_size`, and normalise with the ImageNet mean/std when C == 3
/// (the 14-channel mask input stays 0/1).
pub fn imagenet_preset(x: &Tensor, cfg: &ModelConfig) -> Result<Tensor> {
    let s = x.size();
    if s.len() != 4 {
        return Err(ModelError::Input(format!(
            "image batch must be [N, C, H, W], got {s:?}"
        )));
    }
    let (h, w) = (s[2], s[3]);
    let (short, long) = (h.min(w), h.max(w));
    let r = cfg.resize_size;
    let x = if short == r {
        x.shallow_clone()
    } else {
        // torchvision: new long side = int(r * long / short), truncated.
        let new_long = (r as f64 * long as f64 / short as f64) as i64;
        let (oh, ow) = if h <= w { (r, new_long) } else { (new_long, r) };
        x.internal_upsample_bicubic2d_aa([oh, ow], false, None, None)
    };
    let (h, w) = (x.size()[2], x.size()[3]);
    let c = cfg.crop_size;
    if h < c || w < c {
        return Err(ModelError::Input(format!(
            "image {h}×{w} is smaller than the {c}-px crop"
        )));
    }
    // torchvision: top = int(round((h - c) / 2.0)).
    let top = ((h - c) as f64 / 2.0).round() as i64;
    let left = ((w - c) as f64 / 2.0).round() as i64;
    let x = x.narrow(2, top, c).narrow(3, left, c);
    if s[1] == 3 {
        let opts = (Kind::Float, x.device());
        let mean = Tensor::from_slice(&IMAGENET_MEAN)
            .to_kind(opts.0)
            .to_device(opts.1)
            .view([1, 3, 1, 1]);
        let std = Tensor::from_slice(&IMAGENET_STD)
            .to_kind(opts.0)
            .to_device(opts.1)
            .view([1, 3, 1, 1]);
        Ok((x - mean) / std)
    } else {
        Ok(x.contiguous())
    }
}

/// A BEV image ([N, C, H, W] in [0, 1], e.g. the 1000×800 render) → network input:
/// area-resize to `resize_size`² as the agent does, then the ImageNet preset.
pub fn bev_input(x: &Tensor, cfg: &ModelConfig) -> Result<Tensor> {
    let s = x.size();
    let r = cfg.resize_size;
    let x = if s.len() == 4 && (s[2] != r || s[3] != r) {
        area_resize(x, r, r)
    } else {
        x.shallow_clone()
    };
    imagenet_preset(&x, cfg)
}
