//! The training curves as a PNG: train (blue) and validation (orange) loss per epoch, with
//! the best epoch marked (green), on a linear axis with a few labelled ticks. A tiny
//! built-in digit font labels the axes (no font files needed).
use crate::error::{ModelError, Result};
use std::path::Path;
use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

const W: u32 = 800;
const H: u32 = 480;
const LEFT: f32 = 70.0;
const RIGHT: f32 = 20.0;
const TOP: f32 = 20.0;
const BOTTOM: f32 = 40.0;

/// One point per epoch: (epoch, train loss, validation loss).
pub fn write_curves_png(
    path: &Path,
    points: &[(u64, f64, f64)],
    best_epoch: Option<u64>,
) -> Result<()> {
    let err = |m: String| ModelError::Png {
        path: path.into(),
        message: m,
    };
    let mut pm = Pixmap::new(W, H).ok_or_else(|| err("cannot allocate the plot".into()))?;
    pm.fill(Color::WHITE);
    let finite = points
        .iter()
        .flat_map(|p| [p.1, p.2])
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = ((lo - pad).max(0.0), hi + pad);
    let x_max = points.last().map(|p| p.0).unwrap_or(1).max(1) as f64;
    let x_min = points.first().map(|p| p.0).unwrap_or(0) as f64;
    let span = (x_max - x_min).max(1.0);
    let (pw, ph) = (W as f32 - LEFT - RIGHT, H as f32 - TOP - BOTTOM);
    let sx = |e: f64| LEFT + ((e - x_min) / span) as f32 * pw;
    let sy = |v: f64| TOP + ph - ((v - lo) / (hi - lo)) as f32 * ph;

    let mut grey = Paint::default();
    grey.set_color_rgba8(220, 220, 220, 255);
    let mut black = Paint::default();
    black.set_color_rgba8(0, 0, 0, 255);
    let thin = Stroke {
        width: 1.0,
        ..Stroke::default()
    };
    for k in 0..=4 {
        let v = lo + (hi - lo) * k as f64 / 4.0;
        line(&mut pm, (LEFT, sy(v)), (LEFT + pw, sy(v)), &grey, &thin);
        let label = format!("{v:.3}");
        text(&mut pm, &label, 4.0, sy(v) - 5.0, 2.0, &black);
    }
    for k in 0..=4 {
        let e = x_min + span * k as f64 / 4.0;
        line(&mut pm, (sx(e), TOP), (sx(e), TOP + ph), &grey, &thin);
        text(
            &mut pm,
            &format!("{}", e.round() as i64),
            sx(e) - 6.0,
            TOP + ph + 8.0,
            2.0,
            &black,
        );
    }
    line(
        &mut pm,
        (LEFT, TOP + ph),
        (LEFT + pw, TOP + ph),
        &black,
        &thin,
    );
    line(&mut pm, (LEFT, TOP), (LEFT, TOP + ph), &black, &thin);
    if let Some(b) = best_epoch {
        let mut green = Paint::default();
        green.set_color_rgba8(40, 170, 60, 255);
        line(
            &mut pm,
            (sx(b as f64), TOP),
            (sx(b as f64), TOP + ph),
            &green,
            &thin,
        );
    }
    let wide = Stroke {
        width: 2.0,
        ..Stroke::default()
    };
    for (series, rgb) in [(1usize, (31u8, 119u8, 180u8)), (2, (255, 127, 14))] {
        let mut paint = Paint::default();
        paint.set_color_rgba8(rgb.0, rgb.1, rgb.2, 255);
        paint.anti_alias = true;
        let pts: Vec<(f32, f32)> = points
            .iter()
            .map(|p| (p.0 as f64, if series == 1 { p.1 } else { p.2 }))
            .filter(|p| p.1.is_finite())
            .map(|(e, v)| (sx(e), sy(v)))
            .collect();
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        if pts.len() >= 2 {
            if let Some(p) = pb.finish() {
                pm.stroke_path(&p, &paint, &wide, Transform::identity(), None);
            }
        }
        for &(x, y) in &pts {
            if let Some(r) = Rect::from_xywh(x - 2.0, y - 2.0, 4.0, 4.0) {
                pm.fill_rect(r, &paint, Transform::identity(), None);
            }
        }
        // Legend swatch: train top right, validation below it.
        let ly = TOP + 6.0 + 14.0 * (series as f32 - 1.0);
        if let Some(r) = Rect::from_xywh(W as f32 - RIGHT - 40.0, ly, 30.0, 6.0) {
            pm.fill_rect(r, &paint, Transform::identity(), None);
        }
    }
    pm.save_png(path).map_err(|e| err(e.to_string()))
}

fn line(pm: &mut Pixmap, a: (f32, f32), b: (f32, f32), paint: &Paint, stroke: &Stroke) {
    let mut pb = PathBuilder::new();
    pb.move_to(a.0, a.1);
    pb.line_to(b.0, b.1);
    if let Some(p) = pb.finish() {
        pm.stroke_path(&p, paint, stroke, Transform::identity(), None);
    }
}

/// 3×5 bitmaps, one row per 3 bits (MSB left), for the characters tick labels use.
fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b111, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        _ => return None,
    })
}

fn text(pm: &mut Pixmap, s: &str, x: f32, y: f32, scale: f32, paint: &Paint) {
    let mut cx = x;
    for ch in s.chars() {
        if let Some(g) = glyph(ch) {
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits & (0b100 >> col) != 0 {
                        let r = Rect::from_xywh(
                            cx + col as f32 * scale,
                            y + row as f32 * scale,
                            scale,
                            scale,
                        );
                        if let Some(r) = r {
                            pm.fill_rect(r, paint, Transform::identity(), None);
                        }
                    }
                }
            }
        }
        cx += 4.0 * scale;
    }
}
