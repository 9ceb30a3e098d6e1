//! Drawing a [`StepDebug`] on a BEV frame (replay GIFs): the network's waypoints (white),
//! the followed ones when they differ (cyan, creeping), the aim point (yellow), and a bar
//! along the top edge in the colour of the rule that fired (see [`rule_color`]); its length
//! is the desired speed (full width = 10 m/s).

use super::debug::{Rule, StepDebug};
use super::hazard::HazardClass;
use super::light::LightColor;
use priboot_bev::{RgbImage, EGO_COL, EGO_ROW, FULL_COLS, FULL_ROWS, PX_PER_M};

/// Colour of each rule's bar.
pub fn rule_color(rule: Rule) -> [u8; 3] {
    match rule {
        Rule::Drive => [0, 200, 0],
        Rule::PidBrake => [120, 120, 255],
        Rule::SlowDown => [255, 160, 0],
        Rule::Emergency(HazardClass::Vehicle) => [255, 0, 255],
        Rule::Emergency(HazardClass::Pedestrian) => [255, 0, 128],
        Rule::Emergency(HazardClass::Construction) => [200, 100, 0],
        Rule::Light(LightColor::Red) => [255, 0, 0],
        Rule::Light(_) => [255, 255, 0],
        Rule::Creep => [0, 255, 255],
        Rule::PolicyError => [255, 255, 255],
    }
}

/// Draws `rec` on `img`, any size with the BEV's geometry (1000×800, ego at row 700,
/// col 400, scaled to the image).
pub fn draw_step(img: &mut RgbImage, rec: &StepDebug) {
    let sy = img.height as f64 / FULL_ROWS as f64;
    let sx = img.width as f64 / FULL_COLS as f64;
    let px = |p: [f64; 2]| {
        (
            (EGO_ROW as f64 - p[0] * PX_PER_M) * sy,
            (EGO_COL as f64 + p[1] * PX_PER_M) * sx,
        )
    };
    let r = (img.width.min(img.height) as f64 / 160.0).max(1.5);
    if rec.waypoints != rec.network_waypoints {
        polyline(img, &rec.waypoints.map(px), r, [0, 255, 255]);
    }
    polyline(img, &rec.network_waypoints.map(px), r, [255, 255, 255]);
    let (ar, ac) = px(rec.aim);
    disc(img, ar, ac, r * 1.5, [255, 255, 0]);
    let bar_h = (img.height / 50).max(2);
    let len = ((rec.desired_speed_mps / 10.0).clamp(0.02, 1.0) * img.width as f64) as usize;
    let c = rule_color(rec.rule);
    for row in 0..bar_h.min(img.height) {
        for col in 0..len.min(img.width) {
            let i = (row * img.width + col) * 3;
            img.data[i..i + 3].copy_from_slice(&c);
        }
    }
}

fn polyline(img: &mut RgbImage, pts: &[(f64, f64)], r: f64, color: [u8; 3]) {
    let mut prev = (
        EGO_ROW as f64 * img.height as f64 / FULL_ROWS as f64,
        EGO_COL as f64 * img.width as f64 / FULL_COLS as f64,
    );
    for &p in pts {
        let steps = ((p.0 - prev.0).abs().max((p.1 - prev.1).abs()).ceil() as usize).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            disc(
                img,
                prev.0 + t * (p.0 - prev.0),
                prev.1 + t * (p.1 - prev.1),
                r / 2.0,
                color,
            );
        }
        disc(img, p.0, p.1, r, color);
        prev = p;
    }
}

fn disc(img: &mut RgbImage, row: f64, col: f64, r: f64, color: [u8; 3]) {
    let (w, h) = (img.width as i64, img.height as i64);
    for y in ((row - r).floor() as i64).max(0)..=((row + r).ceil() as i64).min(h - 1) {
        for x in ((col - r).floor() as i64).max(0)..=((col + r).ceil() as i64).min(w - 1) {
            let (dy, dx) = (y as f64 - row, x as f64 - col);
            if dy * dy + dx * dx <= r * r {
                let i = ((y * w + x) * 3) as usize;
                img.data[i..i + 3].copy_from_slice(&color);
            }
        }
    }
}
