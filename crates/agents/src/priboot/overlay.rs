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

/// Draws the records on replay frames kept every `every` ticks from tick 0 (the runner's
/// `gif_every`): frame k shows the tick-`k·every` record. Frames without one are left as
/// they are.
pub fn draw_on_frames(frames: &mut [RgbImage], log: &[StepDebug], every: u64) {
    if every == 0 {
        return;
    }
    for (k, img) in frames.iter_mut().enumerate() {
        let tick = k as u64 * every;
        if let Some(rec) = log.iter().find(|r| r.tick == tick) {
            draw_step(img, rec);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::priboot::hazard::HazardDistances;
    use priboot_sim::Control;

    fn record(rule: Rule) -> StepDebug {
        let w = [[2.0, 0.0], [4.0, 0.0], [6.0, 1.0], [8.0, 2.0]];
        StepDebug {
            tick: 0,
            measurements: [0.0; 11],
            network_waypoints: w,
            network_speed: 0.0,
            waypoints: w,
            aim: [3.0, 0.0],
            desired_speed_mps: 5.0,
            speed_mps: 4.0,
            rule,
            hazards: HazardDistances::default(),
            slow_down_multiplier: 1.0,
            light: None,
            stuck_ticks: 0,
            creeping: false,
            control: Control::default(),
            policy_ms: 0.0,
            control_ms: 0.0,
        }
    }

    #[test]
    fn draws_aim_waypoints_and_the_rule_bar() {
        let mut img = RgbImage::new(FULL_COLS, FULL_ROWS);
        draw_step(&mut img, &record(Rule::Light(LightColor::Red)));
        // Aim 3 m ahead: row 700 − 30, col 400.
        assert_eq!(img.pixel(670, 400), [255, 255, 0]);
        // Waypoint 4 at (8, 2): row 620, col 420.
        assert_eq!(img.pixel(620, 420), [255, 255, 255]);
        // Bar: half the width at 5 m/s, red for the red-light rule.
        assert_eq!(img.pixel(0, 10), [255, 0, 0]);
        assert_eq!(img.pixel(0, 390), [255, 0, 0]);
        assert_eq!(img.pixel(0, 410), [0, 0, 0]);
        // Behind the ego nothing is drawn.
        assert_eq!(img.pixel(800, 400), [0, 0, 0]);
    }

    #[test]
    fn frames_get_the_record_of_their_tick() {
        let mut frames = vec![RgbImage::new(80, 100); 3];
        let log: Vec<StepDebug> = (0..25)
            .map(|t| StepDebug {
                tick: t,
                ..record(if t == 10 { Rule::Creep } else { Rule::Drive })
            })
            .collect();
        draw_on_frames(&mut frames, &log, 10);
        assert_eq!(frames[0].pixel(0, 0), rule_color(Rule::Drive));
        assert_eq!(frames[1].pixel(0, 0), rule_color(Rule::Creep));
        assert_eq!(frames[2].pixel(0, 0), rule_color(Rule::Drive));
    }
}
