//! The original's network preprocessing: OpenCV `INTER_AREA` resize of the 1000x800 RGB to
//! 256x256, centre crop 224x224, ImageNet normalisation to CHW f32.
//!
//! Area resize with a non-integer ratio: each output cell averages the source pixels under
//! it, with fractional weights for the pixels its borders cut (OpenCV drops slivers thinner
//! than 1e-3 of a pixel), accumulated in f32 and rounded to the nearest u8.

use crate::image::RgbImage;
use crate::view::{NET, NET_CROP_OFFSET};

/// ImageNet mean and standard deviation (torchvision's EfficientNet preset).
pub const IMAGENET_MEAN: [f32; 3] = [0.485, 0.456, 0.406];
pub const IMAGENET_STD: [f32; 3] = [0.229, 0.224, 0.225];

/// Per output index: (first source index, weights of consecutive source pixels).
fn area_table(src: usize, dst: usize) -> Vec<(usize, Vec<f32>)> {
    let scale = src as f64 / dst as f64;
    (0..dst)
        .map(|d| {
            let f0 = d as f64 * scale;
            let f1 = f0 + scale;
            let cell = scale.min(src as f64 - f0);
            let s0 = f0.ceil();
            let s1 = f1.floor().min(src as f64);
            let mut first = s0 as usize;
            let mut w = Vec::new();
            if s0 - f0 > 1e-3 {
                first = s0 as usize - 1;
                w.push(((s0 - f0) / cell) as f32);
            }
            let mut s = s0 as usize;
            while (s as f64) < s1 {
                w.push((1.0 / cell) as f32);
                s += 1;
            }
            if f1 - s1 > 1e-3 && (s1 as usize) < src {
                w.push(((f1 - s1).min(1.0) / cell) as f32);
            }
            (first, w)
        })
        .collect()
}

/// `cv2.resize(img, (w, h), interpolation=INTER_AREA)` for downscaling.
pub fn area_resize(img: &RgbImage, out_w: usize, out_h: usize) -> RgbImage {
    let (w, h) = (img.width, img.height);
    let xt = area_table(w, out_w);
    let yt = area_table(h, out_h);
    // Horizontal pass into f32 rows, then vertical.
    let mut tmp = vec![0f32; h * out_w * 3];
    for y in 0..h {
        let src = &img.data[y * w * 3..(y + 1) * w * 3];
        for (x, (first, ws)) in xt.iter().enumerate() {
            let mut acc = [0f32; 3];
            for (k, &wt) in ws.iter().enumerate() {
                let p = &src[(first + k) * 3..(first + k) * 3 + 3];
                for c in 0..3 {
                    acc[c] += wt * p[c] as f32;
                }
            }
            tmp[(y * out_w + x) * 3..(y * out_w + x) * 3 + 3].copy_from_slice(&acc);
        }
    }
    let mut out = RgbImage::new(out_w, out_h);
    for (y, (first, ws)) in yt.iter().enumerate() {
        for x in 0..out_w {
            let mut acc = [0f32; 3];
            for (k, &wt) in ws.iter().enumerate() {
                let p = &tmp[((first + k) * out_w + x) * 3..((first + k) * out_w + x) * 3 + 3];
                for c in 0..3 {
                    acc[c] += wt * p[c];
                }
            }
            for (o, a) in out.data[(y * out_w + x) * 3..(y * out_w + x) * 3 + 3]
                .iter_mut()
                .zip(acc)
            {
                *o = a.round_ties_even().clamp(0.0, 255.0) as u8;
            }
        }
    }
    out
}

/// Centre crop 224x224 of a 256x256 RGB, /255, ImageNet-normalised, CHW.
pub fn normalize_crop(img256: &RgbImage, out: &mut [f32]) {
    assert_eq!(out.len(), 3 * NET * NET, "network input is 3x224x224");
    let w = img256.width;
    for c in 0..3 {
        let (m, s) = (IMAGENET_MEAN[c], IMAGENET_STD[c]);
        for y in 0..NET {
            for x in 0..NET {
                let v = img256.data[((y + NET_CROP_OFFSET) * w + x + NET_CROP_OFFSET) * 3 + c];
                out[(c * NET + y) * NET + x] = (v as f32 / 255.0 - m) / s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_weights_sum_to_one_and_cover_the_source() {
        for (src, dst) in [(800, 256), (1000, 256), (10, 4), (9, 3)] {
            let t = area_table(src, dst);
            for (first, w) in &t {
                let sum: f32 = w.iter().sum();
                assert!((sum - 1.0).abs() < 1e-5, "{src}->{dst}: {sum}");
                assert!(first + w.len() <= src);
            }
        }
        // 800 -> 256 (ratio 3.125): cell 0 is pixels 0,1,2 fully and 1/8 of pixel 3.
        let t = area_table(800, 256);
        assert_eq!(t[0].0, 0);
        assert_eq!(t[0].1.len(), 4);
        assert!((t[0].1[3] - 0.125 / 3.125).abs() < 1e-6);
        assert_eq!(t[1].0, 3);
    }

    #[test]
    fn constant_image_stays_constant_and_a_block_averages() {
        let mut img = RgbImage::new(800, 1000);
        img.data.iter_mut().for_each(|p| *p = 200);
        let r = area_resize(&img, 256, 256);
        assert!(r.data.iter().all(|&p| p == 200));
        // A white pixel block of exactly one output cell's columns 0..3 and rows 0..3.
        let mut img = RgbImage::new(8, 8);
        for y in 0..4 {
            for x in 0..4 {
                img.data[(y * 8 + x) * 3] = 255;
            }
        }
        let r = area_resize(&img, 2, 2);
        assert_eq!(r.data[0], 255);
        assert_eq!(r.data[3], 0);
    }
}
