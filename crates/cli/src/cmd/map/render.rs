//! `priboot map render FILE -o map.png`: the whole town from above (north up, CARLA frame:
//! x right, y down): lanes by type, junction areas, road markings, signals.

use anyhow::{bail, Context, Result};
use clap::Args;
use priboot_map::{LaneMarkingColor, LaneMarkingType, LaneType, Location, Map, SignalKind};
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
    /// Longest image side in pixels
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

fn paint(r: u8, g: u8, b: u8, a: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(r, g, b, a));
    p.anti_alias = true;
    p
}

fn lane_colour(t: LaneType, junction: bool) -> (u8, u8, u8) {
    match t {
        LaneType::DRIVING if junction => (78, 78, 92),
        LaneType::DRIVING | LaneType::BIDIRECTIONAL => (70, 70, 70),
        LaneType::SIDEWALK => (150, 150, 140),
        LaneType::SHOULDER => (95, 95, 85),
        LaneType::PARKING => (60, 80, 120),
        LaneType::BIKING => (130, 70, 70),
        LaneType::MEDIAN | LaneType::BORDER => (60, 90, 60),
        LaneType::RESTRICTED => (110, 90, 60),
        _ => (85, 85, 85),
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
    pm.fill(Color::from_rgba8(28, 32, 28, 255));
    let step = (1.0 / scale).clamp(0.25, 2.0);

    // 1. Lane surfaces.
    for (k, l) in map.lanes().iter().enumerate() {
        let (inner, outer) = map.lane_borders(k as u32, step);
        let ring: Vec<Location> = inner.iter().chain(outer.iter().rev()).copied().collect();
        if let Some(path) = polyline(&view, &ring) {
            let (r, g, bl) = lane_colour(l.lane_type, l.junction_id >= 0);
            pm.fill_path(
                &path,
                &paint(r, g, bl, 255),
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
                let col = match (m.kind, m.color) {
                    (LaneMarkingType::Curb, _) => paint(200, 200, 190, 255),
                    (_, LaneMarkingColor::Yellow) => paint(230, 190, 40, 255),
                    _ => paint(235, 235, 235, 255),
                };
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
        let col = match s.kind {
            SignalKind::TrafficLight => paint(40, 220, 60, 255),
            SignalKind::Stop => paint(230, 30, 30, 255),
            SignalKind::Yield => paint(240, 150, 30, 255),
            SignalKind::SpeedLimit => paint(60, 140, 240, 255),
            SignalKind::Other => continue,
        };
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
                pm.stroke_path(
                    &path,
                    &paint(230, 60, 60, 255),
                    &line,
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    pm.save_png(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    eprintln!(
        "wrote {} ({w_px}x{h_px} px, {:.3} px/m, {} lanes)",
        a.output.display(),
        scale,
        map.lanes().len()
    );
    Ok(())
}
