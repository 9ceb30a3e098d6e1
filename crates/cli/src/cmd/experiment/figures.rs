//! The report's PNG figures, drawn with tiny-skia (no text: the report's Markdown gives the
//! legend and the numbers beside each figure).

use anyhow::Context;
use std::path::Path;
use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// Series colours, in the order the report's legends list them.
pub const COLORS: [(&str, [u8; 3]); 6] = [
    ("blue", [31, 119, 180]),
    ("orange", [255, 127, 14]),
    ("green", [44, 160, 44]),
    ("red", [214, 39, 40]),
    ("purple", [148, 103, 189]),
    ("brown", [140, 86, 75]),
];

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = true;
    p
}

const W: f32 = 900.0;
const H: f32 = 500.0;
const MARGIN: f32 = 50.0;

fn canvas() -> anyhow::Result<Pixmap> {
    let mut pm = Pixmap::new(W as u32, H as u32).context("allocating the figure")?;
    pm.fill(Color::WHITE);
    Ok(pm)
}

/// Horizontal grid lines at `ticks` fractions of the plot height, and the axes.
fn axes(pm: &mut Pixmap, ticks: usize) {
    let grid = paint([220, 220, 220]);
    let axis = paint([0, 0, 0]);
    let (x0, x1, y0, y1) = (MARGIN, W - MARGIN / 2.0, MARGIN / 2.0, H - MARGIN);
    for i in 0..=ticks {
        let y = y1 - (y1 - y0) * i as f32 / ticks as f32;
        line(pm, &grid, 1.0, &[(x0, y), (x1, y)]);
    }
    line(pm, &axis, 1.5, &[(x0, y0), (x0, y1), (x1, y1)]);
}

fn line(pm: &mut Pixmap, p: &Paint, width: f32, pts: &[(f32, f32)]) {
    let mut pb = PathBuilder::new();
    for (i, &(x, y)) in pts.iter().enumerate() {
        if i == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    if let Some(path) = pb.finish() {
        let stroke = Stroke {
            width,
            ..Stroke::default()
        };
        pm.stroke_path(&path, p, &stroke, Transform::identity(), None);
    }
}

fn save(pm: &Pixmap, path: &Path) -> anyhow::Result<()> {
    pm.save_png(path)
        .with_context(|| format!("writing {}", path.display()))
}

/// Grouped bars on a 0–100 axis (grid every 20): one group per label, one bar per series
/// (`values[group][series]`; NaN leaves a gap).
pub fn bar_chart(values: &[Vec<f64>], path: &Path) -> anyhow::Result<()> {
    let mut pm = canvas()?;
    axes(&mut pm, 5);
    let groups = values.len().max(1);
    let series = values.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let (x0, x1, y1) = (MARGIN, W - MARGIN / 2.0, H - MARGIN);
    let plot_h = y1 - MARGIN / 2.0;
    let group_w = (x1 - x0) / groups as f32;
    let bar_w = group_w * 0.8 / series as f32;
    for (g, vals) in values.iter().enumerate() {
        for (s, v) in vals.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let h = (v.clamp(0.0, 100.0) / 100.0) as f32 * plot_h;
            let x = x0 + g as f32 * group_w + group_w * 0.1 + s as f32 * bar_w;
            if let Some(r) = Rect::from_xywh(x, y1 - h, bar_w * 0.95, h.max(1.0)) {
                pm.fill_rect(
                    r,
                    &paint(COLORS[s % COLORS.len()].1),
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    save(&pm, path)
}

/// Line plot of `curves[series] = [(x, y)]`, both axes from the data's range (y from 0 or
/// the minimum, grid every fifth of it). Returns the y range drawn.
pub fn line_plot(curves: &[Vec<(f64, f64)>], path: &Path) -> anyhow::Result<(f64, f64)> {
    let mut pm = canvas()?;
    axes(&mut pm, 5);
    let pts = curves
        .iter()
        .flatten()
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    if xmin > xmax {
        save(&pm, path)?;
        return Ok((0.0, 0.0));
    }
    let ymin = ymin.min(0.0);
    let (xspan, yspan) = ((xmax - xmin).max(1e-9), (ymax - ymin).max(1e-9));
    let (x0, x1, y0, y1) = (MARGIN, W - MARGIN / 2.0, MARGIN / 2.0, H - MARGIN);
    let px = |x: f64| x0 + ((x - xmin) / xspan) as f32 * (x1 - x0);
    let py = |y: f64| y1 - ((y - ymin) / yspan) as f32 * (y1 - y0);
    for (s, c) in curves.iter().enumerate() {
        let p = paint(COLORS[s % COLORS.len()].1);
        let xy: Vec<(f32, f32)> = c
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|&(x, y)| (px(x), py(y)))
            .collect();
        line(&mut pm, &p, 2.5, &xy);
        // A dot per point: one-epoch runs still show.
        for &(x, y) in &xy {
            if let Some(r) = Rect::from_xywh(x - 3.0, y - 3.0, 6.0, 6.0) {
                pm.fill_rect(r, &p, Transform::identity(), None);
            }
        }
    }
    save(&pm, path)?;
    Ok((ymin, ymax))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_draw_their_data() {
        let dir = std::env::temp_dir().join(format!("priboot-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bars = dir.join("bars.png");
        bar_chart(&[vec![50.0, 100.0], vec![f64::NAN, 0.0]], &bars).unwrap();
        let pm = Pixmap::load_png(&bars).unwrap();
        // The full-height orange bar of the first group reaches the top grid line's band.
        let blue = pm
            .pixels()
            .iter()
            .filter(|p| (p.red(), p.green(), p.blue()) == (31, 119, 180))
            .count();
        assert!(blue > 1000, "{blue} blue pixels");
        let lines = dir.join("lines.png");
        let (lo, hi) =
            line_plot(&[vec![(1.0, 2.0), (2.0, 1.0)], vec![(1.0, 3.0)]], &lines).unwrap();
        assert_eq!((lo, hi), (0.0, 3.0));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
