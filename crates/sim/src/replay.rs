//! Per-route replay files: a top-down trajectory plot (PNG) with infractions marked, titled,
//! with a legend and a metres scale bar (labels by `priboot-plot`'s overlay), and a GIF of
//! the BEV when frames were recorded.

use crate::runner::RouteRun;
use crate::world::MapContext;
use priboot_map::LaneType;
use priboot_plot::overlay::{
    self, axes_hint_size, legend_layout, Key, LegendEntry, LegendLayout, ScaleBar, Style,
};
use priboot_plot::{text_width, Anchor};
use priboot_routes::DenseRoute;
use priboot_scoring::InfractionKind;
use std::path::Path;
use tiny_skia::{Color, Paint, PathBuilder, Pixmap, Stroke, Transform as SkTransform};

/// Pixels per metre of the trajectory plot, and its largest side.
const PX_PER_M: f32 = 4.0;
const MAX_SIDE_PX: f32 = 2400.0;
const MARGIN_M: f64 = 25.0;

/// Writes `<dir>/<route_id>.png` and, with frames, `<dir>/<route_id>.gif`.
pub fn write_replay(
    dir: &Path,
    route_id: &str,
    ctx: &MapContext,
    route: &DenseRoute,
    run: &RouteRun,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let png = dir.join(format!("{route_id}.png"));
    trajectory_plot(ctx, route, run)?
        .save_png(&png)
        .map_err(|e| format!("{}: {e}", png.display()))?;
    if !run.frames.is_empty() {
        let gif = dir.join(format!("{route_id}.gif"));
        write_gif(&gif, run).map_err(|e| format!("{}: {e}", gif.display()))?;
    }
    Ok(())
}

/// Driving lanes under the route, as drawn.
const LANE_RGB: [u8; 3] = [215, 215, 215];
const ROUTE_RGB: [u8; 3] = [40, 90, 230];
const DRIVEN_RGB: [u8; 3] = [20, 160, 60];
const START_RGB: [u8; 3] = [0, 0, 0];
const FRAME_RGB: [u8; 3] = [170, 170, 170];

/// The marker colour of an infraction, one per kind (reds for collisions, orange and gold
/// for lights and stop signs, magenta for a route deviation, violet for blocked).
fn marker_rgb(kind: InfractionKind) -> [u8; 3] {
    match kind {
        InfractionKind::CollisionVehicle => [220, 20, 20],
        InfractionKind::CollisionPedestrian => [255, 110, 150],
        InfractionKind::CollisionLayout => [130, 60, 20],
        InfractionKind::RedLight => [240, 140, 0],
        InfractionKind::StopSign => [190, 160, 0],
        InfractionKind::OutsideRouteLanes => [0, 170, 170],
        InfractionKind::MinSpeed => [120, 120, 0],
        InfractionKind::YieldToEmergencyVehicle => [255, 200, 0],
        InfractionKind::ScenarioTimeout => [100, 100, 100],
        InfractionKind::RouteDeviation => [200, 0, 200],
        InfractionKind::AgentBlocked => [110, 40, 170],
        InfractionKind::RouteTimeout => [0, 0, 120],
    }
}

/// The legend's name of an infraction kind.
fn kind_label(kind: InfractionKind) -> &'static str {
    match kind {
        InfractionKind::CollisionLayout => "collision: layout",
        InfractionKind::CollisionPedestrian => "collision: pedestrian",
        InfractionKind::CollisionVehicle => "collision: vehicle",
        InfractionKind::RedLight => "red light",
        InfractionKind::StopSign => "stop sign",
        InfractionKind::OutsideRouteLanes => "outside route lanes",
        InfractionKind::MinSpeed => "min speed",
        InfractionKind::YieldToEmergencyVehicle => "yield to emergency vehicle",
        InfractionKind::ScenarioTimeout => "scenario timeout",
        InfractionKind::RouteDeviation => "route deviation",
        InfractionKind::AgentBlocked => "agent blocked",
        InfractionKind::RouteTimeout => "route timeout",
    }
}

/// The labels around the plot: title, scores line, legend, and a line under the legend
/// (empty: none).
struct Labels {
    title: String,
    subtitle: String,
    legend: Vec<LegendEntry>,
    note: String,
}

/// Where [`decorate`] put things (the tests check the pixels there).
#[derive(Debug)]
#[cfg_attr(not(test), allow(dead_code))]
struct Decorated {
    /// Top-left of the map area in the figure.
    area_at: (u32, u32),
    /// Bottom of the title band and top of the legend band.
    title_bottom: f32,
    legend_top: f32,
    legend: LegendLayout,
    scale_bar: Option<ScaleBar>,
}

/// The map area `area` (at `px_per_m`) with a title band above it and the legend, a metres
/// scale bar and the north/axes hint below it, on white.
fn decorate(area: &Pixmap, px_per_m: f64, labels: &Labels) -> Result<(Pixmap, Decorated), String> {
    let style = Style::light(Style::scale_for(area.width().max(area.height())));
    let s = style.scale;
    let big = Style {
        scale: s + 1.0,
        ..style
    };
    let pad = style.pad();
    let w = [
        area.width() as f32 + 2.0 * pad,
        text_width(&labels.title, big.scale) + 2.0 * pad,
        text_width(&labels.subtitle, s) + 2.0 * pad,
        text_width(&labels.note, s) + 2.0 * pad,
        240.0 * s,
    ]
    .into_iter()
    .fold(0.0, f32::max)
    .ceil();
    let legend_l = legend_layout(&labels.legend, &style, w - 2.0 * pad);
    let (hint_w, hint_h) = axes_hint_size(&style);
    let title_h = pad + big.line_h() + 2.0 * s + style.line_h() + pad;
    let note_h = if labels.note.is_empty() {
        0.0
    } else {
        style.line_h() + pad
    };
    let bottom_h = pad + legend_l.height + note_h + pad + style.line_h().max(hint_h) + 2.0 * pad;
    let left = ((w - area.width() as f32) / 2.0).floor() as u32;
    let right = w as u32 - area.width() - left;
    let mut pm = overlay::extend(
        area,
        left,
        title_h.ceil() as u32,
        right,
        bottom_h.ceil() as u32,
        [255, 255, 255],
    )
    .ok_or("plot too large")?;
    let top = title_h.ceil();
    // A thin frame round the map area.
    let (aw, ah) = (area.width() as f32, area.height() as f32);
    let l = left as f32;
    overlay::fill_rect(&mut pm, l - 1.0, top - 1.0, aw + 2.0, 1.0, FRAME_RGB);
    overlay::fill_rect(&mut pm, l - 1.0, top + ah, aw + 2.0, 1.0, FRAME_RGB);
    overlay::fill_rect(&mut pm, l - 1.0, top - 1.0, 1.0, ah + 2.0, FRAME_RGB);
    overlay::fill_rect(&mut pm, l + aw, top - 1.0, 1.0, ah + 2.0, FRAME_RGB);
    let ink = style.ink;
    overlay::text(
        &mut pm,
        &labels.title,
        pad,
        pad,
        big.scale,
        ink,
        Anchor::Left,
    );
    let sub_y = pad + big.line_h() + 2.0 * s;
    overlay::text(&mut pm, &labels.subtitle, pad, sub_y, s, ink, Anchor::Left);
    let legend_top = top + ah + pad;
    let legend = overlay::legend(&mut pm, &labels.legend, 0.0, legend_top, w, &style);
    let note_y = legend_top + legend.height + pad / 2.0;
    overlay::text(&mut pm, &labels.note, pad, note_y, s, ink, Anchor::Left);
    let row_y = legend_top + legend.height + note_h + pad;
    let max_bar = (w - hint_w - 6.0 * pad) * 0.5;
    let scale_bar = overlay::scale_bar(&mut pm, pad, row_y, px_per_m, max_bar, &style);
    overlay::axes_hint(&mut pm, w - pad - hint_w, row_y, &style);
    Ok((
        pm,
        Decorated {
            area_at: (left, top as u32),
            title_bottom: top,
            legend_top,
            legend,
            scale_bar,
        },
    ))
}

/// The route's trajectory plot: lanes (grey), route (blue, its start a black dot), driven
/// trajectory (green), infractions (a colour per kind: [`marker_rgb`]), under a title (route id, town; DS, RC, IP, status) and over a legend of exactly
/// what is drawn, a line naming the infractions that have no place (min speed, outside
/// route lanes: counted, not marked), a metres scale bar and the north/axes hint.
pub fn trajectory_plot(
    ctx: &MapContext,
    route: &DenseRoute,
    run: &RouteRun,
) -> Result<Pixmap, String> {
    let pts = route
        .points
        .iter()
        .map(|p| {
            let l = p.location();
            [l.x, l.y]
        })
        .chain(run.trajectory.iter().copied());
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for [x, y] in pts {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return Err("empty route".into());
    }
    x0 -= MARGIN_M;
    y0 -= MARGIN_M;
    x1 += MARGIN_M;
    y1 += MARGIN_M;
    let scale = PX_PER_M.min(MAX_SIDE_PX / (x1 - x0).max(y1 - y0) as f32);
    let w = (((x1 - x0) as f32) * scale).ceil() as u32;
    let h = (((y1 - y0) as f32) * scale).ceil() as u32;
    let mut pm = Pixmap::new(w.max(1), h.max(1)).ok_or("plot too large")?;
    pm.fill(Color::from_rgba8(255, 255, 255, 255));
    // Lines and markers grow with the labels on large plots (2 px at font scale 2).
    let thick = Style::scale_for(w.max(h)) / 2.0;
    // CARLA's frame is left-handed: with +y down the image, the map is not mirrored.
    let to_px = |x: f64, y: f64| (((x - x0) as f32) * scale, ((y - y0) as f32) * scale);
    let draw_line =
        |pm: &mut Pixmap, pts: &mut dyn Iterator<Item = [f64; 2]>, rgb: [u8; 3], width: f32| {
            let mut pb = PathBuilder::new();
            let mut first = true;
            for [x, y] in pts {
                let (px, py) = to_px(x, y);
                if first {
                    pb.move_to(px, py);
                    first = false;
                } else {
                    pb.line_to(px, py);
                }
            }
            if let Some(path) = pb.finish() {
                let stroke = Stroke {
                    width,
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &paint(rgb), &stroke, SkTransform::identity(), None);
            }
        };
    let dot = |pm: &mut Pixmap, px: f32, py: f32, r: f32, rgb: [u8; 3]| {
        if let Some(c) = PathBuilder::from_circle(px, py, r) {
            pm.fill_path(
                &c,
                &paint(rgb),
                tiny_skia::FillRule::Winding,
                SkTransform::identity(),
                None,
            );
        }
    };
    let mut lanes = false;
    for p in &ctx.graph.paths {
        if p.lane_type != LaneType::DRIVING {
            continue;
        }
        let inside = p
            .points
            .iter()
            .any(|q| q[0] >= x0 && q[0] <= x1 && q[1] >= y0 && q[1] <= y1);
        if inside {
            lanes = true;
            let lane_px = (p.width as f32 * scale).max(1.0);
            draw_line(
                &mut pm,
                &mut p.points.iter().map(|q| [q[0], q[1]]),
                LANE_RGB,
                lane_px,
            );
        }
    }
    let line_w = 2.0 * thick;
    draw_line(
        &mut pm,
        &mut route.points.iter().map(|p| {
            let l = p.location();
            [l.x, l.y]
        }),
        ROUTE_RGB,
        line_w,
    );
    draw_line(
        &mut pm,
        &mut run.trajectory.iter().copied(),
        DRIVEN_RGB,
        line_w,
    );
    let start_r = 4.0 * thick;
    if let Some(p) = route.points.first() {
        let l = p.location();
        let (px, py) = to_px(l.x, l.y);
        dot(&mut pm, px, py, start_r, START_RGB);
    }
    let marker_r = 6.0 * thick;
    // Markers for the events with a place, counted per kind.
    let mut drawn = [0usize; InfractionKind::ALL.len()];
    for inf in &run.infractions {
        let Some(l) = inf.location else { continue };
        let (px, py) = to_px(l.x, l.y);
        dot(&mut pm, px, py, marker_r, marker_rgb(inf.kind));
        if let Some(i) = InfractionKind::ALL.iter().position(|k| *k == inf.kind) {
            drawn[i] += 1;
        }
    }

    let mut legend = Vec::new();
    if lanes {
        legend.push(LegendEntry::new("driving lanes", LANE_RGB, Key::Box));
    }
    legend.push(LegendEntry::new("route", ROUTE_RGB, Key::Line(line_w)));
    legend.push(LegendEntry::new(
        "route start",
        START_RGB,
        Key::Dot(start_r),
    ));
    if !run.trajectory.is_empty() {
        legend.push(LegendEntry::new(
            "driven path",
            DRIVEN_RGB,
            Key::Line(line_w),
        ));
    }
    for (kind, n) in InfractionKind::ALL.into_iter().zip(drawn) {
        if n > 0 {
            legend.push(LegendEntry::new(
                format!("{} x{n}", kind_label(kind)),
                marker_rgb(kind),
                Key::Dot(marker_r),
            ));
        }
    }
    // The record's infractions that have no marker: those without a place (min speed,
    // outside route lanes) and those the referee adds when the route ends (the final
    // min-speed checks, route and scenario timeouts).
    let rec = &run.record;
    let unplaced: Vec<String> = InfractionKind::ALL
        .into_iter()
        .zip(drawn)
        .filter_map(|(kind, n)| {
            let left = rec.infractions.get(kind).len().saturating_sub(n);
            (left > 0).then(|| format!("{} x{left}", kind_label(kind)))
        })
        .collect();
    let note = if unplaced.is_empty() {
        String::new()
    } else {
        format!("not marked (no place): {}", unplaced.join(", "))
    };
    let labels = Labels {
        title: format!("{} - {}", rec.route_id, ctx.map.name()),
        subtitle: format!(
            "DS {:.1}  RC {:.1}  IP {:.3}  {}  {:.0} m",
            rec.scores.score_composed,
            rec.scores.score_route,
            rec.scores.score_penalty,
            rec.status,
            rec.meta.route_length,
        ),
        legend,
        note,
    };
    Ok(decorate(&pm, scale as f64, &labels)?.0)
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    paint.anti_alias = true;
    paint
}

/// The recorded BEV frames as a GIF (downscaled 4x, 2 frames per second of game time).
fn write_gif(path: &Path, run: &RouteRun) -> Result<(), String> {
    let first = &run.frames[0];
    let (w, h) = (first.width / 4, first.height / 4);
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])
        .map_err(|e| e.to_string())?;
    enc.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| e.to_string())?;
    let mut small = vec![0u8; w * h * 3];
    for img in &run.frames {
        for r in 0..h {
            for c in 0..w {
                let px = img.pixel(r * 4 + 2, c * 4 + 2);
                small[(r * w + c) * 3..(r * w + c) * 3 + 3].copy_from_slice(&px);
            }
        }
        let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, &small, 10);
        frame.delay = 50; // centiseconds: 10 ticks = 0.5 s of game time
        enc.write_frame(&frame).map_err(|e| e.to_string())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb(pm: &Pixmap, x: u32, y: u32) -> [u8; 3] {
        let p = pm.pixel(x, y).expect("pixel in the figure");
        [p.red(), p.green(), p.blue()]
    }

    /// Pixels of `want` in rows `rows`, all columns.
    fn count(pm: &Pixmap, want: [u8; 3], rows: std::ops::Range<u32>) -> usize {
        rows.flat_map(|y| (0..pm.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| rgb(pm, x, y) == want)
            .count()
    }

    fn labels(entries: Vec<LegendEntry>) -> Labels {
        Labels {
            title: "RouteScenario_7_rep0 - Town01".into(),
            subtitle: "DS 41.3  RC 82.0  IP 0.50  Failed - Agent deviated from the route".into(),
            legend: entries,
            note: "not marked (no place): min speed x2".into(),
        }
    }

    #[test]
    fn the_plot_gets_a_title_band_a_legend_and_a_true_scale_bar() {
        // A 300 x 200 px map area at 2.5 px/m, filled so it can be told from the bands.
        let mut area = Pixmap::new(300, 200).expect("area");
        area.fill(Color::from_rgba8(1, 2, 3, 255));
        let entries = vec![
            LegendEntry::new("route", ROUTE_RGB, Key::Line(2.0)),
            LegendEntry::new("driven path", DRIVEN_RGB, Key::Line(2.0)),
            LegendEntry::new(
                "collision: vehicle x1",
                marker_rgb(InfractionKind::CollisionVehicle),
                Key::Dot(6.0),
            ),
        ];
        let (pm, d) = decorate(&area, 2.5, &labels(entries.clone())).expect("decorate");
        // The area is copied whole, centred, between the bands.
        let (ax, ay) = d.area_at;
        assert_eq!(rgb(&pm, ax, ay), [1, 2, 3]);
        assert_eq!(rgb(&pm, ax + 299, ay + 199), [1, 2, 3]);
        assert_eq!(rgb(&pm, ax, ay - 2), [255, 255, 255]);
        let right = pm.width() - 300 - ax;
        assert!(
            right == ax || right == ax + 1,
            "not centred: {ax} | {right}"
        );
        assert!(d.title_bottom as u32 <= ay && d.legend_top as u32 > ay + 200);
        // Black title text above the area, the subtitle wide enough to widen the figure.
        assert!(count(&pm, [0, 0, 0], 0..ay) > 300, "no title");
        assert!(pm.width() as f32 >= text_width(&labels(vec![]).subtitle, 2.0));
        // Each legend key's colour below the area, where the layout put it.
        let below = ay + 200..pm.height();
        for (e, &(kx, ky)) in entries.iter().zip(&d.legend.keys) {
            assert!(count(&pm, e.rgb, below.clone()) > 10, "{} key", e.label);
            let (kw, kh) = d.legend.key_size;
            let c = (
                (kx + kw / 2.0) as u32,
                (d.legend_top + ky + kh / 2.0) as u32,
            );
            assert_eq!(rgb(&pm, c.0, c.1), e.rgb, "{} key", e.label);
        }
        // The scale bar: a 1-2-5 length whose bar is that many metres at 2.5 px/m.
        let sb = d.scale_bar.expect("scale bar");
        assert!(
            [10.0, 20.0, 50.0, 100.0, 200.0].contains(&sb.metres),
            "{sb:?}"
        );
        let y = (sb.bar.top() + sb.bar.height() / 2.0) as u32;
        let x0 = sb.bar.left() as u32;
        let run = (x0..pm.width())
            .take_while(|&x| rgb(&pm, x, y) == [0, 0, 0])
            .count();
        assert_eq!(run, (sb.metres * 2.5).round() as usize);
        assert!(sb.bar.top() > d.legend_top + d.legend.height);
        // The note, between the legend and the scale bar.
        let note_rows = (d.legend_top + d.legend.height) as u32..sb.bounds.top() as u32;
        assert!(count(&pm, [0, 0, 0], note_rows) > 100, "no note line");
        assert!(sb.bounds.bottom() <= pm.height() as f32);
    }

    #[test]
    fn every_infraction_kind_has_its_own_marker_colour_and_label() {
        let mut labels: Vec<&str> = InfractionKind::ALL.iter().map(|k| kind_label(*k)).collect();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), InfractionKind::ALL.len());
        // Distinct from each other and from everything else the plot draws.
        let mut colours: Vec<[u8; 3]> =
            InfractionKind::ALL.iter().map(|k| marker_rgb(*k)).collect();
        colours.extend([
            LANE_RGB,
            ROUTE_RGB,
            DRIVEN_RGB,
            START_RGB,
            FRAME_RGB,
            [255, 255, 255],
        ]);
        let n = colours.len();
        colours.sort();
        colours.dedup();
        assert_eq!(colours.len(), n);
    }
}
