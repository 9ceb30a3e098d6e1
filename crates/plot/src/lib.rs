//! priboot's PNG figures: grouped bar charts and line plots with a title, axis labels, tick
//! labels and a legend, drawn with tiny-skia and labelled with the built-in bitmap font
//! ([`font`]), so the PNG alone can be read and no font file or system font is needed.
//!
//! Used by the experiment report (`priboot experiment paper`) and by the training run's
//! `curves.png` (`priboot-model`). [`overlay`] labels figures drawn elsewhere (the route
//! replays' trajectory plots, the town map): legend, scale bar, north/axes hint, text.

pub mod font;
pub mod overlay;

use std::path::{Path, PathBuf};
use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform};

/// Series colours, in order, with the names a caption can use for them.
pub const COLORS: [(&str, [u8; 3]); 6] = [
    ("blue", [31, 119, 180]),
    ("orange", [255, 127, 14]),
    ("green", [44, 160, 44]),
    ("red", [214, 39, 40]),
    ("purple", [148, 103, 189]),
    ("brown", [140, 86, 75]),
];

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct PlotError {
    pub path: PathBuf,
    pub message: String,
}

pub type Result<T> = std::result::Result<T, PlotError>;

/// Figure size in pixels.
pub const WIDTH: u32 = 900;
pub const HEIGHT: u32 = 540;

const BLACK: [u8; 3] = [0, 0, 0];
const GREY: [u8; 3] = [90, 90, 90];
const GRID: [u8; 3] = [225, 225, 225];
/// Font scales (screen pixels per font pixel).
const TITLE_SCALE: f32 = 3.0;
const TEXT_SCALE: f32 = 2.0;

/// Grouped bars: one group per category (left to right), one bar per series in each group,
/// on a linear axis from 0 to `y_max`.
#[derive(Clone, Debug)]
pub struct BarChart<'a> {
    pub title: &'a str,
    pub y_label: &'a str,
    pub y_max: f64,
    /// The x axis's labels, one per group.
    pub categories: &'a [String],
    /// Legend names, one per series (colours in [`COLORS`] order).
    pub series: &'a [&'a str],
    /// `values[category][series]`; a non-finite value draws no bar and reads "n/a".
    pub values: &'a [Vec<f64>],
}

/// One named curve of a [`LinePlot`].
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub name: String,
    /// (x, y) points in drawing order; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
}

/// Curves on linear axes fitted to the data (rounded out to tick steps).
#[derive(Clone, Debug)]
pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// Colours in [`COLORS`] order; each curve is a legend entry.
    pub curves: &'a [Curve],
    /// Start the y axis at 0 (or below, for negative data) instead of at the data.
    pub y_from_zero: bool,
    /// Whole-number x ticks (epochs).
    pub integer_x: bool,
    /// A dashed vertical line at x, in grey, with its legend name.
    pub marker: Option<(&'a str, f64)>,
}

/// Draws `chart` into the PNG `path`.
pub fn bar_chart(chart: &BarChart<'_>, path: &Path) -> Result<()> {
    let legend: Vec<(String, [u8; 3], Swatch)> = chart
        .series
        .iter()
        .enumerate()
        .map(|(s, name)| (name.to_string(), color(s), Swatch::Box))
        .collect();
    let ticks = Ticks::new(0.0, chart.y_max.max(1e-9), 5, false);
    let mut c = Canvas::new(path)?;
    let f = c.frame(chart.title, &legend, chart.y_label, "", &ticks);
    let groups = chart.values.len().max(chart.categories.len()).max(1);
    let series = chart
        .values
        .iter()
        .map(Vec::len)
        .max()
        .unwrap_or(0)
        .max(chart.series.len())
        .max(1);
    let group_w = (f.x1 - f.x0) / groups as f32;
    let bar_w = group_w * 0.8 / series as f32;
    for g in 0..groups {
        let gx = f.x0 + g as f32 * group_w;
        if let Some(label) = chart.categories.get(g) {
            c.text_fit(
                label,
                gx + group_w / 2.0,
                f.y1 + 8.0,
                group_w - 6.0,
                Anchor::Centre,
            );
        }
        for (s, v) in chart.values.get(g).into_iter().flatten().enumerate() {
            let x = gx + group_w * 0.1 + s as f32 * bar_w;
            let (label, top) = if v.is_finite() {
                let y = f.y(ticks.clamp(*v));
                c.rect(x, y, bar_w * 0.95, (f.y1 - y).max(1.0), color(s));
                (format!("{v:.1}"), y)
            } else {
                ("n/a".to_string(), f.y1)
            };
            let scale = [TEXT_SCALE, 1.0]
                .into_iter()
                .find(|&k| text_width(&label, k) <= bar_w * 0.95);
            if let Some(k) = scale {
                let h = font::GLYPH_H as f32 * k;
                c.text(
                    &label,
                    x + bar_w * 0.475,
                    top - h - 2.0,
                    k,
                    BLACK,
                    Anchor::Centre,
                );
            }
        }
    }
    c.save()
}

/// Draws `plot` into the PNG `path`; returns the y range of the axis drawn ((0, 0) when no
/// curve has a finite point).
pub fn line_plot(plot: &LinePlot<'_>, path: &Path) -> Result<(f64, f64)> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let pts = plot
        .curves
        .iter()
        .flat_map(|c| c.points.iter())
        .filter(finite);
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    let empty = xmin > xmax;
    if empty {
        (xmin, xmax, ymin, ymax) = (0.0, 1.0, 0.0, 1.0);
    }
    if let Some((_, m)) = plot.marker.filter(|m| m.1.is_finite()) {
        xmin = xmin.min(m);
        xmax = xmax.max(m);
    }
    if plot.y_from_zero {
        ymin = ymin.min(0.0);
    }
    let mut legend: Vec<(String, [u8; 3], Swatch)> = plot
        .curves
        .iter()
        .enumerate()
        .map(|(s, c)| (c.name.clone(), color(s), Swatch::Line))
        .collect();
    if let Some((name, _)) = plot.marker {
        legend.push((name.to_string(), GREY, Swatch::Dashed));
    }
    let xt = Ticks::new(xmin, xmax, 8, plot.integer_x);
    let yt = Ticks::new(ymin, ymax, 5, false);
    let mut c = Canvas::new(path)?;
    let f = c.frame(plot.title, &legend, plot.y_label, plot.x_label, &yt);
    for v in xt.values() {
        let x = f.x(&xt, v);
        c.line(&[(x, f.y0), (x, f.y1)], GRID, 1.0, false);
        c.line(&[(x, f.y1), (x, f.y1 + 5.0)], BLACK, 1.5, false);
        c.text(
            &xt.label(v),
            x,
            f.y1 + 8.0,
            TEXT_SCALE,
            BLACK,
            Anchor::Centre,
        );
    }
    c.axes(&f);
    if let Some((_, m)) = plot.marker.filter(|m| m.1.is_finite()) {
        let x = f.x(&xt, m);
        c.line(&[(x, f.y0), (x, f.y1)], GREY, 2.0, true);
    }
    for (s, curve) in plot.curves.iter().enumerate() {
        let xy: Vec<(f32, f32)> = curve
            .points
            .iter()
            .filter(finite)
            .map(|&(x, y)| (f.x(&xt, x), f.y(yt.clamp(y))))
            .collect();
        c.line(&xy, color(s), 2.5, false);
        // A dot per point: one-point curves still show.
        for &(x, y) in &xy {
            c.rect(x - 3.0, y - 3.0, 6.0, 6.0, color(s));
        }
    }
    if empty {
        c.text(
            "no data",
            (f.x0 + f.x1) / 2.0,
            (f.y0 + f.y1) / 2.0,
            TEXT_SCALE,
            GREY,
            Anchor::Centre,
        );
    }
    c.save()?;
    Ok(if empty { (0.0, 0.0) } else { (yt.lo, yt.hi) })
}

fn color(series: usize) -> [u8; 3] {
    COLORS[series % COLORS.len()].1
}

/// Width in pixels of `s` at `scale`.
pub fn text_width(s: &str, scale: f32) -> f32 {
    let n = s.chars().count() as f32;
    if n == 0.0 {
        0.0
    } else {
        (n * font::ADVANCE as f32 - (font::ADVANCE - font::GLYPH_W) as f32) * scale
    }
}

/// Evenly spaced ticks at a 1-2-5 step covering [lo, hi].
#[derive(Clone, Copy, Debug, PartialEq)]
struct Ticks {
    lo: f64,
    hi: f64,
    step: f64,
}

impl Ticks {
    fn new(min: f64, max: f64, most: usize, integer: bool) -> Ticks {
        let (mut min, mut max) = (min, max);
        if max - min < 1e-12 {
            let pad = if integer {
                1.0
            } else {
                (min.abs() * 0.1).max(1e-6)
            };
            (min, max) = (min - pad, max + pad);
        }
        let raw = (max - min) / most.max(1) as f64;
        let mag = 10f64.powf(raw.log10().floor());
        let mut step = [1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .map(|k| k * mag)
            .find(|s| *s >= raw * (1.0 - 1e-9))
            .unwrap_or(10.0 * mag);
        if integer {
            step = step.max(1.0).round();
        }
        let lo = (min / step + 1e-9).floor() * step;
        let hi = (max / step - 1e-9).ceil() * step;
        Ticks { lo, hi, step }
    }

    fn count(&self) -> usize {
        ((self.hi - self.lo) / self.step).round() as usize
    }

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        (0..=self.count()).map(|i| self.lo + i as f64 * self.step)
    }

    fn clamp(&self, v: f64) -> f64 {
        v.clamp(self.lo, self.hi)
    }

    fn label(&self, v: f64) -> String {
        let decimals = (-self.step.log10().floor()).max(0.0) as usize;
        let s = format!("{v:.decimals$}");
        // "-0" and "-0.00" read as 0.
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Swatch {
    Box,
    Line,
    Dashed,
}

/// Which point of a text line its x position names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Anchor {
    Left,
    Centre,
    Right,
}

/// The plot area in pixels and its y ticks.
struct Frame {
    x0: f32,
    x1: f32,
    y0: f32,
    y1: f32,
    yt: Ticks,
}

impl Frame {
    fn y(&self, v: f64) -> f32 {
        self.y1 - ((v - self.yt.lo) / (self.yt.hi - self.yt.lo)) as f32 * (self.y1 - self.y0)
    }

    fn x(&self, xt: &Ticks, v: f64) -> f32 {
        self.x0 + ((v - xt.lo) / (xt.hi - xt.lo)) as f32 * (self.x1 - self.x0)
    }
}

struct Canvas<'p> {
    pm: Pixmap,
    path: &'p Path,
}

impl<'p> Canvas<'p> {
    fn new(path: &'p Path) -> Result<Self> {
        let mut pm = Pixmap::new(WIDTH, HEIGHT).ok_or_else(|| PlotError {
            path: path.into(),
            message: "cannot allocate the figure".into(),
        })?;
        pm.fill(Color::WHITE);
        Ok(Canvas { pm, path })
    }

    fn save(&self) -> Result<()> {
        self.pm.save_png(self.path).map_err(|e| PlotError {
            path: self.path.into(),
            message: format!("writing the figure: {e}"),
        })
    }

    /// Title, legend, y label, y ticks with grid and (when `x_label` is not empty) the x
    /// label; returns the plot area. The x ticks are the caller's.
    fn frame(
        &mut self,
        title: &str,
        legend: &[(String, [u8; 3], Swatch)],
        y_label: &str,
        x_label: &str,
        yt: &Ticks,
    ) -> Frame {
        let w = WIDTH as f32;
        let h = HEIGHT as f32;
        let title_scale = if text_width(title, TITLE_SCALE) <= w - 20.0 {
            TITLE_SCALE
        } else {
            TEXT_SCALE
        };
        self.text(title, w / 2.0, 12.0, title_scale, BLACK, Anchor::Centre);
        let rows = self.legend(legend, 12.0 + 9.0 * title_scale + 10.0);
        let y0 = 12.0 + 9.0 * title_scale + 10.0 + rows as f32 * 24.0 + 24.0;
        let line_h = font::GLYPH_H as f32 * TEXT_SCALE;
        let y1 = h - 16.0 - 2.0 * line_h;
        let tick_w = yt
            .values()
            .map(|v| text_width(&yt.label(v), TEXT_SCALE))
            .fold(0.0, f32::max);
        let x0 = 10.0 + line_h + 12.0 + tick_w + 10.0;
        let x1 = w - 30.0;
        let f = Frame {
            x0,
            x1,
            y0,
            y1,
            yt: *yt,
        };
        // Tick labels sit with their capital height centred on the line.
        let cap = 7.0 * TEXT_SCALE;
        for v in yt.values() {
            let y = f.y(v);
            self.line(&[(x0, y), (x1, y)], GRID, 1.0, false);
            self.line(&[(x0 - 5.0, y), (x0, y)], BLACK, 1.5, false);
            let label = yt.label(v);
            self.text(
                &label,
                x0 - 8.0,
                y - cap / 2.0,
                TEXT_SCALE,
                BLACK,
                Anchor::Right,
            );
        }
        self.text_up(y_label, 10.0, (y0 + y1) / 2.0, TEXT_SCALE);
        if !x_label.is_empty() {
            self.text(
                x_label,
                (x0 + x1) / 2.0,
                y1 + 8.0 + line_h + 6.0,
                TEXT_SCALE,
                BLACK,
                Anchor::Centre,
            );
        }
        self.axes(&f);
        f
    }

    fn axes(&mut self, f: &Frame) {
        self.line(
            &[(f.x0, f.y0), (f.x0, f.y1), (f.x1, f.y1)],
            BLACK,
            1.5,
            false,
        );
    }

    /// Legend entries centred in rows from `top`; returns the number of rows.
    fn legend(&mut self, entries: &[(String, [u8; 3], Swatch)], top: f32) -> usize {
        const SWATCH: f32 = 28.0;
        const GAP: f32 = 28.0;
        let width = |e: &(String, [u8; 3], Swatch)| SWATCH + 8.0 + text_width(&e.0, TEXT_SCALE);
        let mut rows: Vec<Vec<&(String, [u8; 3], Swatch)>> = Vec::new();
        let mut row_w = f32::MAX;
        for e in entries {
            if row_w + GAP + width(e) > WIDTH as f32 - 40.0 {
                rows.push(Vec::new());
                row_w = -GAP;
            }
            row_w += GAP + width(e);
            if let Some(r) = rows.last_mut() {
                r.push(e);
            }
        }
        for (i, row) in rows.iter().enumerate() {
            let total: f32 =
                row.iter().map(|e| width(e)).sum::<f32>() + GAP * (row.len() - 1) as f32;
            let mut x = (WIDTH as f32 - total) / 2.0;
            let y = top + i as f32 * 24.0;
            let mid = y + 7.0;
            for e in row {
                match e.2 {
                    Swatch::Box => self.rect(x, y, SWATCH, 14.0, e.1),
                    Swatch::Line => {
                        self.line(&[(x, mid), (x + SWATCH, mid)], e.1, 2.5, false);
                        self.rect(x + SWATCH / 2.0 - 3.0, mid - 3.0, 6.0, 6.0, e.1);
                    }
                    Swatch::Dashed => self.line(&[(x, mid), (x + SWATCH, mid)], e.1, 2.0, true),
                }
                self.text(&e.0, x + SWATCH + 8.0, y, TEXT_SCALE, BLACK, Anchor::Left);
                x += width(e) + GAP;
            }
        }
        rows.len()
    }

    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, rgb: [u8; 3]) {
        overlay::fill_rect(&mut self.pm, x, y, w, h, rgb);
    }

    fn line(&mut self, pts: &[(f32, f32)], rgb: [u8; 3], width: f32, dashed: bool) {
        let mut pb = PathBuilder::new();
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        if pts.len() < 2 {
            return;
        }
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width,
                dash: if dashed {
                    StrokeDash::new(vec![8.0, 6.0], 0.0)
                } else {
                    None
                },
                ..Stroke::default()
            };
            self.pm.stroke_path(
                &path,
                &paint(rgb, true),
                &stroke,
                Transform::identity(),
                None,
            );
        }
    }

    /// `s` with its top at `y`, anchored at `x`.
    fn text(&mut self, s: &str, x: f32, y: f32, scale: f32, rgb: [u8; 3], anchor: Anchor) {
        overlay::text(&mut self.pm, s, x, y, scale, rgb, anchor);
    }

    /// `s` at the text scale if it fits in `max_w`, else at scale 1, else cut with "..".
    fn text_fit(&mut self, s: &str, x: f32, y: f32, max_w: f32, anchor: Anchor) {
        if text_width(s, TEXT_SCALE) <= max_w {
            return self.text(s, x, y, TEXT_SCALE, BLACK, anchor);
        }
        let mut t: String = s.to_string();
        while text_width(&t, 1.0) > max_w && t.chars().count() > 2 {
            let keep = t.chars().count().saturating_sub(3);
            t = t.chars().take(keep).collect::<String>() + "..";
        }
        self.text(&t, x, y, 1.0, BLACK, anchor);
    }

    /// `s` turned a quarter left (read bottom to top), its left edge at `x`, centred on `cy`.
    fn text_up(&mut self, s: &str, x: f32, cy: f32, scale: f32) {
        let bottom = (cy + text_width(s, scale) / 2.0).round();
        for (i, ch) in s.chars().enumerate() {
            let cy0 = bottom - (i as u32 * font::ADVANCE) as f32 * scale;
            for (row, bits) in font::glyph(ch).iter().enumerate() {
                for col in 0..font::GLYPH_W {
                    if bits & (1 << (font::GLYPH_W - 1 - col)) != 0 {
                        let px = x.round() + row as f32 * scale;
                        let py = cy0 - (col + 1) as f32 * scale;
                        self.rect(px, py, scale, scale, BLACK);
                    }
                }
            }
        }
    }
}

fn paint(rgb: [u8; 3], anti_alias: bool) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = anti_alias;
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_step_1_2_5_and_cover_the_data() {
        let t = Ticks::new(0.0, 100.0, 5, false);
        assert_eq!((t.lo, t.hi, t.step), (0.0, 100.0, 20.0));
        let t = Ticks::new(0.0312, 0.0871, 5, false);
        assert!((t.step - 0.02).abs() < 1e-12, "{t:?}");
        assert!(
            (t.lo - 0.02).abs() < 1e-12 && (t.hi - 0.1).abs() < 1e-12,
            "{t:?}"
        );
        assert_eq!(t.label(0.04), "0.04");
        let t = Ticks::new(1.0, 3.0, 8, true);
        assert_eq!((t.lo, t.hi, t.step), (1.0, 3.0, 1.0));
        assert_eq!(t.label(2.0), "2");
        // One epoch: a range around it.
        let t = Ticks::new(1.0, 1.0, 8, true);
        assert_eq!((t.lo, t.hi), (0.0, 2.0));
        assert_eq!(Ticks::new(-1.0, 1.0, 4, false).label(-0.0), "0.0");
    }

    #[test]
    fn text_width_counts_advances() {
        assert_eq!(text_width("", 2.0), 0.0);
        assert_eq!(text_width("a", 2.0), 10.0);
        assert_eq!(text_width("ab", 2.0), 22.0);
    }
}
