//! Per-route replay files: a top-down trajectory plot (PNG) with infractions marked, and a
//! GIF of the BEV when frames were recorded.

use crate::runner::RouteRun;
use crate::world::MapContext;
use priboot_map::LaneType;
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

/// Lanes (grey), route (blue), driven trajectory (green), infractions (red: collisions,
/// orange: lights and stops, magenta: the rest).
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
    // CARLA's frame is left-handed: with +y down the image, the map is not mirrored.
    let to_px = |x: f64, y: f64| (((x - x0) as f32) * scale, ((y - y0) as f32) * scale);
    let draw_line =
        |pm: &mut Pixmap, pts: &mut dyn Iterator<Item = [f64; 2]>, rgba: [u8; 4], width: f32| {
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
                let mut paint = Paint::default();
                paint.set_color_rgba8(rgba[0], rgba[1], rgba[2], rgba[3]);
                paint.anti_alias = true;
                let stroke = Stroke {
                    width,
                    ..Stroke::default()
                };
                pm.stroke_path(&path, &paint, &stroke, SkTransform::identity(), None);
            }
        };
    for p in &ctx.graph.paths {
        if p.lane_type != LaneType::DRIVING {
            continue;
        }
        let inside = p
            .points
            .iter()
            .any(|q| q[0] >= x0 && q[0] <= x1 && q[1] >= y0 && q[1] <= y1);
        if inside {
            let lane_px = (p.width as f32 * scale).max(1.0);
            draw_line(
                &mut pm,
                &mut p.points.iter().map(|q| [q[0], q[1]]),
                [215, 215, 215, 255],
                lane_px,
            );
        }
    }
    draw_line(
        &mut pm,
        &mut route.points.iter().map(|p| {
            let l = p.location();
            [l.x, l.y]
        }),
        [40, 90, 230, 255],
        2.0,
    );
    draw_line(
        &mut pm,
        &mut run.trajectory.iter().copied(),
        [20, 160, 60, 255],
        2.0,
    );
    for inf in &run.infractions {
        let Some(l) = inf.location else { continue };
        let rgba = match inf.kind {
            InfractionKind::CollisionPedestrian
            | InfractionKind::CollisionVehicle
            | InfractionKind::CollisionLayout => [220, 20, 20, 230],
            InfractionKind::RedLight | InfractionKind::StopSign => [240, 140, 0, 230],
            _ => [200, 0, 200, 230],
        };
        let (px, py) = to_px(l.x, l.y);
        if let Some(c) = PathBuilder::from_circle(px, py, 6.0) {
            let mut paint = Paint::default();
            paint.set_color_rgba8(rgba[0], rgba[1], rgba[2], rgba[3]);
            pm.fill_path(
                &c,
                &paint,
                tiny_skia::FillRule::Winding,
                SkTransform::identity(),
                None,
            );
        }
    }
    Ok(pm)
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
