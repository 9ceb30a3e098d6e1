//! `priboot map render FILE -o map.png`: the whole town from above (north up, CARLA frame:
//! x right, y down): lanes by type, junction areas, road markings, signals; below it a band
//! with the town's name and size, a legend of what was drawn, a metres scale bar and the
//! north/axes hint.

use anyhow::{bail, Context, Result};
use clap::Args;
use priboot_map::{LaneMarkingColor, LaneMarkingType, LaneType, Location, Map, SignalKind};
use priboot_plot::overlay::{self, Key, LegendEntry, Style};
use priboot_plot::Anchor;
use std::path::PathBuf;
use tiny_skia::{
    Color, FillRule, LineCap, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform,
};

#[derive(Args)]
pub struct RenderArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
    /// Output PNG
    #[arg(short, long)]
    pub output: PathBuf,
    /// Longest side of the map in pixels (the legend band is added below it)
    #[arg(long, default_value_t = 4096)]
    pub size: u32,
}

struct View {
    min_x: f64,
    min_y: f64,
    scale: f64,
}

impl View {
    fn px(&self, p: &Location) -> (f32, f32) {
        (
            ((p.x - self.min_x) * self.scale) as f32,
            ((p.y - self.min_y) * self.scale) as f32,
        )
    }
}

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(rgb[0], rgb[1], rgb[2], 255));
    p.anti_alias = true;
    p
}

/// Off-road ground, and the legend band's paper.
const GROUND: [u8; 3] = [28, 32, 28];
/// Lane surfaces by type, in legend order: (legend label, colour).
const LANES: [(&str, [u8; 3]); 9] = [
    ("driving", [70, 70, 70]),
    ("driving, in junction", [78, 78, 92]),
    ("sidewalk", [150, 150, 140]),
    ("shoulder", [95, 95, 85]),
    ("parking", [60, 80, 120]),
    ("biking", [130, 70, 70]),
    ("median, border", [60, 90, 60]),
    ("restricted", [110, 90, 60]),
    ("other lane", [85, 85, 85]),
];
/// Road markings: white and yellow lines, curbs.
const MARKINGS: [(&str, [u8; 3]); 3] = [
    ("white marking", [235, 235, 235]),
    ("yellow marking", [230, 190, 40]),
    ("curb", [200, 200, 190]),
];
/// Signals where they stand.
const SIGNALS: [(&str, [u8; 3]); 4] = [
    ("traffic light", [40, 220, 60]),
    ("stop sign", [230, 30, 30]),
    ("yield sign", [240, 150, 30]),
    ("speed limit", [60, 140, 240]),
];
/// Outline of each signal's trigger area on its stop lanes.
const TRIGGER: [u8; 3] = [230, 60, 60];

/// The lane's row of [`LANES`].
fn lane_class(t: LaneType, junction: bool) -> usize {
    match t {
        LaneType::DRIVING if junction => 1,
        LaneType::DRIVING | LaneType::BIDIRECTIONAL => 0,
        LaneType::SIDEWALK => 2,
        LaneType::SHOULDER => 3,
        LaneType::PARKING => 4,
        LaneType::BIKING => 5,
        LaneType::MEDIAN | LaneType::BORDER => 6,
        LaneType::RESTRICTED => 7,
        _ => 8,
    }
}

fn polyline(view: &View, pts: &[Location]) -> Option<tiny_skia::Path> {
    let mut pb = PathBuilder::new();
    for (i, p) in pts.iter().enumerate() {
        let (x, y) = view.px(p);
        if i == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    pb.finish()
}

pub fn run(a: RenderArgs) -> Result<()> {
    let map = Map::from_file(&a.file)?;
    if a.size < 16 || a.size > 16384 {
        bail!("--size must be within 16..=16384, got {}", a.size);
    }
    let b = map.bounds();
    let margin = 5.0;
    let (w_m, h_m) = (
        b.max_x - b.min_x + 2.0 * margin,
        b.max_y - b.min_y + 2.0 * margin,
    );
    let scale = a.size as f64 / w_m.max(h_m);
    let view = View {
        min_x: b.min_x - margin,
        min_y: b.min_y - margin,
        scale,
    };
    let (w_px, h_px) = ((w_m * scale).ceil() as u32, (h_m * scale).ceil() as u32);
    let mut pm = Pixmap::new(w_px.max(1), h_px.max(1)).context("image too large")?;
    pm.fill(Color::from_rgba8(GROUND[0], GROUND[1], GROUND[2], 255));
    // What was drawn, for the legend: lane classes, markings, signals, trigger areas.
    let mut lanes_drawn = [false; LANES.len()];
    let mut marks_drawn = [false; MARKINGS.len()];
    let mut signals_drawn = [false; SIGNALS.len()];
    let mut triggers_drawn = false;
    let step = (1.0 / scale).clamp(0.25, 2.0);

    // 1. Lane surfaces.
    for (k, l) in map.lanes().iter().enumerate() {
        let (inner, outer) = map.lane_borders(k as u32, step);
        let ring: Vec<Location> = inner.iter().chain(outer.iter().rev()).copied().collect();
        if let Some(path) = polyline(&view, &ring) {
            let class = lane_class(l.lane_type, l.junction_id >= 0);
            lanes_drawn[class] = true;
            pm.fill_path(
                &path,
                &paint(LANES[class].1),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
    // 2. Markings outside junctions: each lane's own roadMark on its outer border, and the
    //    centre line's mark once per section (on lane -1's, else lane 1's, inner border).
    let odr = map.opendrive();
    for (k, l) in map.lanes().iter().enumerate() {
        if l.junction_id >= 0 {
            continue;
        }
        let road = &odr.roads[l.road_index as usize];
        let sec = &road.sections[l.section_index as usize];
        let lane = &sec.lanes[l.raw_index as usize];
        let has_right = sec.lanes.iter().any(|x| x.id < 0);
        let centre = (l.lane_id == -1 || (l.lane_id == 1 && !has_right))
            .then(|| sec.lanes.iter().find(|x| x.id == 0))
            .flatten();
        for (marks, outer_side) in [
            (Some(&lane.road_marks), true),
            (centre.map(|c| &c.road_marks), false),
        ] {
            let Some(marks) = marks else { continue };
            for (i, m) in marks.iter().enumerate() {
                let s_a = sec.s + m.s_offset;
                let s_b = marks
                    .get(i + 1)
                    .map(|n| sec.s + n.s_offset)
                    .unwrap_or(sec.s_end);
                let (dash, double) = match m.kind {
                    LaneMarkingType::None | LaneMarkingType::Grass | LaneMarkingType::Other => {
                        continue
                    }
                    LaneMarkingType::Curb => (false, false),
                    LaneMarkingType::Solid => (false, false),
                    LaneMarkingType::Broken | LaneMarkingType::BottsDots => (true, false),
                    _ => (false, true),
                };
                let (inner, outer) = map.lane_borders_between(k as u32, s_a, s_b, step);
                let Some(path) = polyline(&view, if outer_side { &outer } else { &inner }) else {
                    continue;
                };
                let mark = match (m.kind, m.color) {
                    (LaneMarkingType::Curb, _) => 2,
                    (_, LaneMarkingColor::Yellow) => 1,
                    _ => 0,
                };
                marks_drawn[mark] = true;
                let col = paint(MARKINGS[mark].1);
                let width_m = if m.width > 0.0 { m.width } else { 0.15 };
                let mut st = Stroke {
                    width: ((width_m * if double { 2.5 } else { 1.0 }) * scale).max(1.0) as f32,
                    line_cap: LineCap::Butt,
                    ..Stroke::default()
                };
                if dash {
                    st.dash =
                        StrokeDash::new(vec![(3.0 * scale) as f32, (6.0 * scale) as f32], 0.0);
                }
                pm.stroke_path(&path, &col, &st, Transform::identity(), None);
            }
        }
    }
    // 3. Signals: traffic lights and stop / yield signs where they stand.
    let r_px = (1.2 * scale).max(3.0) as f32;
    for s in map.signals().iter().filter(|s| !s.is_reference) {
        let kind = match s.kind {
            SignalKind::TrafficLight => 0,
            SignalKind::Stop => 1,
            SignalKind::Yield => 2,
            SignalKind::SpeedLimit => 3,
            SignalKind::Other => continue,
        };
        signals_drawn[kind] = true;
        let col = paint(SIGNALS[kind].1);
        let (x, y) = view.px(&s.transform.location);
        if let Some(c) = PathBuilder::from_circle(x, y, r_px) {
            pm.fill_path(&c, &col, FillRule::Winding, Transform::identity(), None);
        }
    }
    // Stop lines of governing references (and signals with real validity), red.
    let line = Stroke {
        width: (0.4 * scale).max(1.0) as f32,
        ..Stroke::default()
    };
    for s in map.signals() {
        if !matches!(
            s.kind,
            SignalKind::TrafficLight | SignalKind::Stop | SignalKind::Yield
        ) {
            continue;
        }
        for w in map.stop_waypoints(s) {
            let area = map.trigger_area(s, w.lane_id, 0.3);
            if let Some(path) = polyline(&view, &area) {
                triggers_drawn = true;
                pm.stroke_path(&path, &paint(TRIGGER), &line, Transform::identity(), None);
            }
        }
    }
    // 4. Below the map: its name and size, a legend of what was drawn, a scale bar and the
    //    north/axes hint.
    let mut legend = Vec::new();
    for (i, (label, rgb)) in LANES.iter().enumerate() {
        if lanes_drawn[i] {
            legend.push(LegendEntry::new(*label, *rgb, Key::Box));
        }
    }
    let style = Style::dark(Style::scale_for(w_px.max(h_px)), GROUND);
    let key_line = (2.0 * style.scale / 2.0).max(2.0);
    for (i, (label, rgb)) in MARKINGS.iter().enumerate() {
        if marks_drawn[i] {
            legend.push(LegendEntry::new(*label, *rgb, Key::Line(key_line)));
        }
    }
    for (i, (label, rgb)) in SIGNALS.iter().enumerate() {
        if signals_drawn[i] {
            legend.push(LegendEntry::new(*label, *rgb, Key::Dot(r_px)));
        }
    }
    if triggers_drawn {
        legend.push(LegendEntry::new(
            "signal trigger area",
            TRIGGER,
            Key::Line(key_line),
        ));
    }
    let title = format!(
        "{}  {:.0} x {:.0} m, north up",
        map.name(),
        b.max_x - b.min_x,
        b.max_y - b.min_y
    );
    let (pad, line_h) = (style.pad(), style.line_h());
    let w = w_px as f32;
    let layout = overlay::legend_layout(&legend, &style, w);
    let (hint_w, hint_h) = overlay::axes_hint_size(&style);
    let band = pad + line_h + layout.height + pad + line_h.max(hint_h) + 2.0 * pad;
    let mut pm = overlay::extend(&pm, 0, 0, 0, band.ceil() as u32, GROUND)
        .context("image too large for the legend")?;
    let top = h_px as f32;
    overlay::fill_rect(&mut pm, 0.0, top, w, style.scale.max(1.0), style.ink);
    overlay::text(
        &mut pm,
        &title,
        pad,
        top + 2.0 * pad,
        style.scale,
        style.ink,
        Anchor::Left,
    );
    let legend_top = top + 2.0 * pad + line_h;
    overlay::legend(&mut pm, &legend, 0.0, legend_top, w, &style);
    let row_y = legend_top + layout.height + pad;
    let max_bar = (w - hint_w - 6.0 * pad) * 0.4;
    let bar = overlay::scale_bar(&mut pm, pad, row_y, scale, max_bar, &style);
    overlay::axes_hint(&mut pm, w - pad - hint_w, row_y, &style);
    pm.save_png(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    let bar = bar
        .map(|b| format!(", scale bar {} m = {} px", b.metres, b.bar.width()))
        .unwrap_or_default();
    eprintln!(
        "wrote {} ({w_px}x{} px: map {w_px}x{h_px} + legend, {:.3} px/m, {} lanes{bar})",
        a.output.display(),
        pm.height(),
        scale,
        map.lanes().len()
    );
    Ok(())
}
