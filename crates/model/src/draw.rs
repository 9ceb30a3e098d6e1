//! Overlaying predicted waypoints on a BEV image, for eyeballing predictions.
use crate::preprocess::RgbImage;

/// Where the ego sits in the BEV and its scale (facts §2.1: 1000×800, ego at row 700,
/// col 400, 10 px/m, heading up, right is right).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BevGeometry {
    pub width: u32,
    pub height: u32,
    pub ego_row: f64,
    pub ego_col: f64,
    pub px_per_m_rows: f64,
    pub px_per_m_cols: f64,
}

impl BevGeometry {
    /// PRIBOOT's 1000×800 BEV.
    pub const PRIBOOT: BevGeometry = BevGeometry {
        width: 800,
        height: 1000,
        ego_row: 700.0,
        ego_col: 400.0,
        px_per_m_rows: 10.0,
        px_per_m_cols: 10.0,
    };

    /// The PRIBOOT geometry stretched to an image of another size (e.g. the 256×256 input).
    pub fn scaled_to(width: u32, height: u32) -> Self {
        let g = Self::PRIBOOT;
        let sx = width as f64 / g.width as f64;
        let sy = height as f64 / g.height as f64;
        BevGeometry {
            width,
            height,
            ego_row: g.ego_row * sy,
            ego_col: g.ego_col * sx,
            px_per_m_rows: g.px_per_m_rows * sy,
            px_per_m_cols: g.px_per_m_cols * sx,
        }
    }

    /// Ego-frame metres (x forward, y right) → (row, col) in pixels.
    pub fn to_pixel(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        (
            self.ego_row - x_m * self.px_per_m_rows,
            self.ego_col + y_m * self.px_per_m_cols,
        )
    }
}

/// Draws the ego→waypoint polyline and a disc at each waypoint in `color`.
pub fn draw_waypoints(img: &mut RgbImage, waypoints_m: &[(f64, f64)], color: [u8; 3]) {
    let geo = BevGeometry::scaled_to(img.width, img.height);
    let radius = (img.width.min(img.height) as f64 / 160.0).max(2.0);
    let mut prev = geo.to_pixel(0.0, 0.0);
    for &(x, y) in waypoints_m {
        let p = geo.to_pixel(x, y);
        let steps = ((p.0 - prev.0).abs().max((p.1 - prev.1).abs()).ceil() as usize).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            disc(
                img,
                prev.0 + t * (p.0 - prev.0),
                prev.1 + t * (p.1 - prev.1),
                radius / 2.0,
                color,
            );
        }
        disc(img, p.0, p.1, radius, color);
        prev = p;
    }
}

fn disc(img: &mut RgbImage, row: f64, col: f64, r: f64, color: [u8; 3]) {
    let (w, h) = (img.width as i64, img.height as i64);
    let (r0, r1) = ((row - r).floor() as i64, (row + r).ceil() as i64);
    let (c0, c1) = ((col - r).floor() as i64, (col + r).ceil() as i64);
    for y in r0.max(0)..=r1.min(h - 1) {
        for x in c0.max(0)..=c1.min(w - 1) {
            let (dy, dx) = (y as f64 - row, x as f64 - col);
            if dy * dy + dx * dx <= r * r {
                let i = ((y * w + x) * 3) as usize;
                img.data[i..i + 3].copy_from_slice(&color);
            }
        }
    }
}
