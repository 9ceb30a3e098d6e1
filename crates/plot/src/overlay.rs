//! Labels drawn onto a figure someone else has drawn (a route's trajectory plot, the town
//! map): text, a legend, a metres scale bar and a north/axes hint, in the charts' bitmap
//! font, plus [`extend`] to make room for them around the figure.
//!
//! Everything here draws with whole-pixel, unblended-edge rectangles (text, boxes, the scale
//! bar), so the pixels a test looks for are exactly where the layout says.

use crate::{font, paint, text_width, Anchor};
use tiny_skia::{Color, FillRule, PathBuilder, Pixmap, PixmapPaint, Rect, Stroke, Transform};

/// Ink and paper colours and the font scale (screen pixels per font pixel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Style {
    pub scale: f32,
    pub ink: [u8; 3],
    pub paper: [u8; 3],
}

impl Style {
    /// Black on white.
    pub fn light(scale: f32) -> Style {
        Style {
            scale,
            ink: [0, 0, 0],
            paper: [255, 255, 255],
        }
    }

    /// Light grey ink on `paper` (a dark figure's background).
    pub fn dark(scale: f32, paper: [u8; 3]) -> Style {
        Style {
            scale,
            ink: [230, 230, 230],
            paper,
        }
    }

    /// The font scale for a figure whose longest side is `side_px`: whole font pixels,
    /// 2 up to 900 px, one more per 600 px after (a 4096-px map gets 7), so the labels stay
    /// legible when the whole figure is shown on a screen.
    pub fn scale_for(side_px: u32) -> f32 {
        (side_px as f32 / 600.0).round().clamp(2.0, 8.0)
    }

    /// Height of a line of text in pixels (capitals and descenders).
    pub fn line_h(&self) -> f32 {
        font::GLYPH_H as f32 * self.scale
    }

    /// The margin the helpers leave around what they draw.
    pub fn pad(&self) -> f32 {
        4.0 * self.scale
    }
}

/// `s` at `scale`, its top at `y`, anchored at `x`, in whole pixels.
pub fn text(pm: &mut Pixmap, s: &str, x: f32, y: f32, scale: f32, rgb: [u8; 3], anchor: Anchor) {
    let left = match anchor {
        Anchor::Left => x,
        Anchor::Centre => x - text_width(s, scale) / 2.0,
        Anchor::Right => x - text_width(s, scale),
    }
    .round();
    for (i, ch) in s.chars().enumerate() {
        let cx = left + (i as u32 * font::ADVANCE) as f32 * scale;
        for (row, bits) in font::glyph(ch).iter().enumerate() {
            for col in 0..font::GLYPH_W {
                if bits & (1 << (font::GLYPH_W - 1 - col)) != 0 {
                    let (px, py) = (cx + col as f32 * scale, y.round() + row as f32 * scale);
                    fill_rect(pm, px, py, scale, scale, rgb);
                }
            }
        }
    }
}

/// A filled axis-aligned rectangle, no anti-aliasing.
pub fn fill_rect(pm: &mut Pixmap, x: f32, y: f32, w: f32, h: f32, rgb: [u8; 3]) {
    if let Some(r) = Rect::from_xywh(x, y, w, h) {
        pm.fill_rect(r, &paint(rgb, false), Transform::identity(), None);
    }
}

/// `pm` on a larger canvas of `paper`, with that many pixels added on each side; `None` when
/// the result would be empty or too large to allocate.
pub fn extend(
    pm: &Pixmap,
    left: u32,
    top: u32,
    right: u32,
    bottom: u32,
    paper: [u8; 3],
) -> Option<Pixmap> {
    let w = pm.width().checked_add(left)?.checked_add(right)?;
    let h = pm.height().checked_add(top)?.checked_add(bottom)?;
    let mut out = Pixmap::new(w, h)?;
    out.fill(Color::from_rgba8(paper[0], paper[1], paper[2], 255));
    out.draw_pixmap(
        i32::try_from(left).ok()?,
        i32::try_from(top).ok()?,
        pm.as_ref(),
        &PixmapPaint::default(),
        Transform::identity(),
        None,
    );
    Some(out)
}

/// How a legend entry shows its colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Key {
    /// A horizontal line this many pixels thick.
    Line(f32),
    /// A dashed horizontal line this many pixels thick.
    Dashed(f32),
    /// A filled box with an ink outline.
    Box,
    /// A filled circle of this radius in pixels.
    Dot(f32),
}

/// One legend line: a key in `rgb`, then `label`.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub rgb: [u8; 3],
    pub key: Key,
}

impl LegendEntry {
    pub fn new(label: impl Into<String>, rgb: [u8; 3], key: Key) -> LegendEntry {
        LegendEntry {
            label: label.into(),
            rgb,
            key,
        }
    }
}

/// Where [`legend`] puts each entry: rows, left-aligned, wrapped at the width given.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendLayout {
    /// Top-left corner of each entry's key, relative to the legend's top-left, in entry order.
    pub keys: Vec<(f32, f32)>,
    /// The key's size in pixels (all entries share it).
    pub key_size: (f32, f32),
    pub width: f32,
    pub height: f32,
}

/// The layout of `entries` in rows no wider than `max_width` (padding included).
pub fn legend_layout(entries: &[LegendEntry], style: &Style, max_width: f32) -> LegendLayout {
    let s = style.scale;
    let (key_w, gap, pad) = (14.0 * s, 12.0 * s, style.pad());
    let row_h = style.line_h() + 3.0 * s;
    let entry_w = |e: &LegendEntry| key_w + 4.0 * s + text_width(&e.label, s);
    let mut keys = Vec::with_capacity(entries.len());
    let (mut x, mut row, mut widest) = (0.0f32, 0usize, 0.0f32);
    for e in entries {
        let w = entry_w(e);
        if x > 0.0 && pad + x + w + pad > max_width {
            row += 1;
            x = 0.0;
        }
        keys.push((pad + x, pad + row as f32 * row_h));
        widest = widest.max(x + w);
        x += w + gap;
    }
    let rows = if entries.is_empty() { 0 } else { row + 1 };
    LegendLayout {
        keys,
        key_size: (key_w, 7.0 * s),
        width: widest + 2.0 * pad,
        height: rows as f32 * row_h - 3.0 * s + 2.0 * pad,
    }
}

/// Draws `entries` on a box of paper whose top-left is (`x`, `y`), wrapped at `max_width`;
/// returns the layout (relative to (`x`, `y`)).
pub fn legend(
    pm: &mut Pixmap,
    entries: &[LegendEntry],
    x: f32,
    y: f32,
    max_width: f32,
    style: &Style,
) -> LegendLayout {
    let l = legend_layout(entries, style, max_width);
    let (x, y) = (x.round(), y.round());
    fill_rect(pm, x, y, l.width, l.height, style.paper);
    let s = style.scale;
    let (kw, kh) = l.key_size;
    for (e, &(kx, ky)) in entries.iter().zip(&l.keys) {
        let (kx, ky) = (x + kx, y + ky);
        let mid = ky + kh / 2.0;
        match e.key {
            Key::Line(w) => fill_rect(pm, kx, (mid - w / 2.0).round(), kw, w.max(1.0), e.rgb),
            Key::Dashed(w) => {
                let dash = (kw / 5.0).round();
                for i in [0.0, 2.0, 4.0] {
                    fill_rect(
                        pm,
                        kx + i * dash,
                        (mid - w / 2.0).round(),
                        dash,
                        w.max(1.0),
                        e.rgb,
                    );
                }
            }
            Key::Box => {
                let o = (s / 2.0).max(1.0).round();
                fill_rect(pm, kx, ky, kw, kh, style.ink);
                fill_rect(pm, kx + o, ky + o, kw - 2.0 * o, kh - 2.0 * o, e.rgb);
            }
            Key::Dot(r) => {
                if let Some(c) = PathBuilder::from_circle(kx + kw / 2.0, mid, r) {
                    pm.fill_path(
                        &c,
                        &paint(e.rgb, true),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
        }
        text(
            pm,
            &e.label,
            kx + kw + 4.0 * s,
            ky,
            s,
            style.ink,
            Anchor::Left,
        );
    }
    l
}

/// The longest 1-2-5 length (1, 2, 5, 10, 20 m ...) not over `max_m`; `None` under 1 m.
pub fn nice_length(max_m: f64) -> Option<f64> {
    if !max_m.is_finite() || max_m < 1.0 {
        return None;
    }
    let mag = 10f64.powf(max_m.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * mag)
        .find(|l| *l <= max_m * (1.0 + 1e-9))
}

/// A scale bar as drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct ScaleBar {
    /// The length it stands for.
    pub metres: f64,
    /// The bar itself: `metres` × pixels-per-metre wide (rounded to a whole pixel).
    pub bar: Rect,
    /// Everything drawn (bar, end ticks, label), for laying out what comes next.
    pub bounds: Rect,
}

/// Its label: "50 m", "2 km".
pub fn metres_label(m: f64) -> String {
    if m >= 1000.0 && (m / 1000.0).fract() == 0.0 {
        format!("{} km", m / 1000.0)
    } else {
        format!("{m} m")
    }
}

/// The size [`scale_bar`] takes for a bar `bar_px` long.
pub fn scale_bar_size(metres: f64, bar_px: f32, style: &Style) -> (f32, f32) {
    let s = style.scale;
    (
        bar_px + 4.0 * s + text_width(&metres_label(metres), s),
        style.line_h(),
    )
}

/// A metres scale bar with its left end at `x` and its top at `y`: the longest 1-2-5 length
/// whose bar fits in `max_px`, as an ink bar with end ticks and its length written after it;
/// `None` when not even 1 m fits.
pub fn scale_bar(
    pm: &mut Pixmap,
    x: f32,
    y: f32,
    px_per_m: f64,
    max_px: f32,
    style: &Style,
) -> Option<ScaleBar> {
    if !px_per_m.is_finite() || px_per_m <= 0.0 {
        return None;
    }
    let metres = nice_length(max_px as f64 / px_per_m)?;
    let px = (metres * px_per_m).round() as f32;
    let s = style.scale;
    let (w, h) = scale_bar_size(metres, px, style);
    let (x, y) = (x.round(), y.round());
    // The bar's bottom on the label's baseline (under font row 6), its ticks rising from it.
    let thick = (1.5 * s).round().max(2.0);
    let bar_y = y + 7.0 * s - thick;
    let bar = Rect::from_xywh(x, bar_y, px, thick)?;
    fill_rect(pm, x, bar_y, px, thick, style.ink);
    let tick_w = s.max(2.0).round();
    for tx in [x, x + px - tick_w] {
        fill_rect(pm, tx, bar_y - 3.0 * s, tick_w, 3.0 * s, style.ink);
    }
    text(
        pm,
        &metres_label(metres),
        x + px + 4.0 * s,
        y,
        s,
        style.ink,
        Anchor::Left,
    );
    Some(ScaleBar {
        metres,
        bar,
        bounds: Rect::from_xywh(x, y, w, h)?,
    })
}

/// The size [`axes_hint`] takes.
pub fn axes_hint_size(style: &Style) -> (f32, f32) {
    let s = style.scale;
    (30.0 * s, 18.0 * s)
}

/// A north arrow ("N", pointing up) and the image's axes (x to the right, y down: CARLA's
/// world frame seen from above), top-left at (`x`, `y`); returns what it covers.
pub fn axes_hint(pm: &mut Pixmap, x: f32, y: f32, style: &Style) -> Option<Rect> {
    let s = style.scale;
    let (w, h) = axes_hint_size(style);
    let (x, y) = (x.round(), y.round());
    let ink = style.ink;
    let width = s.max(1.5);
    // North: "N" over an arrow up.
    let nx = x + 3.0 * s;
    text(pm, "N", nx, y, s, ink, Anchor::Centre);
    arrow(pm, (nx, y + h), (nx, y + 9.0 * s), s, width, ink);
    // Axes from an origin: x right, y down, each letter by its arrow's tip.
    let (ox, oy) = (x + 10.0 * s, y + 5.0 * s);
    arrow(pm, (ox, oy), (ox + 11.0 * s, oy), s, width, ink);
    arrow(pm, (ox, oy), (ox, oy + 10.0 * s), s, width, ink);
    text(pm, "x", ox + 13.0 * s, oy - 4.5 * s, s, ink, Anchor::Left);
    text(pm, "y", ox + 3.5 * s, oy + 4.0 * s, s, ink, Anchor::Left);
    Rect::from_xywh(x, y, w, h)
}

fn arrow(pm: &mut Pixmap, from: (f32, f32), to: (f32, f32), s: f32, width: f32, rgb: [u8; 3]) {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let len = (dx * dx + dy * dy).sqrt().max(1e-6);
    let (ux, uy) = (dx / len, dy / len);
    let head = 3.0 * s;
    let mut pb = PathBuilder::new();
    pb.move_to(from.0, from.1);
    pb.line_to(to.0 - ux * head * 0.5, to.1 - uy * head * 0.5);
    if let Some(p) = pb.finish() {
        let stroke = Stroke {
            width,
            ..Stroke::default()
        };
        pm.stroke_path(&p, &paint(rgb, true), &stroke, Transform::identity(), None);
    }
    let mut pb = PathBuilder::new();
    pb.move_to(to.0, to.1);
    pb.line_to(
        to.0 - ux * head - uy * head * 0.6,
        to.1 - uy * head + ux * head * 0.6,
    );
    pb.line_to(
        to.0 - ux * head + uy * head * 0.6,
        to.1 - uy * head - ux * head * 0.6,
    );
    pb.close();
    if let Some(p) = pb.finish() {
        pm.fill_path(
            &p,
            &paint(rgb, true),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
}
