//! Pictures of samples for people (`priboot dataset show`): the full-size BEV with the
//! waypoint targets, the target point, the demonstrator's path and the network's field of
//! view drawn on it.

use crate::index::LogIndex;
use crate::sample::{Sample, SampleRenderer};
use priboot_bev::{RgbImage, EGO_COL, EGO_ROW, FULL_COLS, FULL_ROWS, PX_PER_M};

const WAYPOINT: [u8; 3] = [0, 255, 255];
const TARGET: [u8; 3] = [255, 0, 128];
const PATH: [u8; 3] = [255, 255, 255];
const OUTLINE: [u8; 3] = [0, 0, 0];
const FIELD: [u8; 3] = [90, 90, 160];

fn put(img: &mut RgbImage, row: i64, col: i64, c: [u8; 3]) {
    if row >= 0 && col >= 0 && (row as usize) < img.height && (col as usize) < img.width {
        let i = (row as usize * img.width + col as usize) * 3;
        img.data[i..i + 3].copy_from_slice(&c);
    }
}

/// Ego frame (x forward, y right, metres) to the full BEV's pixel (row, col).
fn pixel(x: f64, y: f64) -> (i64, i64) {
    (
        (EGO_ROW as f64 + 0.5 - PX_PER_M * x).floor() as i64,
        (EGO_COL as f64 + 0.5 + PX_PER_M * y).floor() as i64,
    )
}

fn square(img: &mut RgbImage, x: f64, y: f64, half: i64, c: [u8; 3]) {
    let (r, k) = pixel(x, y);
    for dr in -half - 1..=half + 1 {
        for dc in -half - 1..=half + 1 {
            let edge = dr.abs() == half + 1 || dc.abs() == half + 1;
            put(img, r + dr, k + dc, if edge { OUTLINE } else { c });
        }
    }
}

fn cross(img: &mut RgbImage, x: f64, y: f64, c: [u8; 3]) {
    let (r, k) = pixel(x, y);
    for d in -9i64..=9 {
        for w in -1i64..=1 {
            put(img, r + d + w, k + d, c);
            put(img, r - d + w, k + d, c);
        }
    }
}

/// The full 1000×800 BEV of `sample` (at its shifted pose) with: the demonstrator's path
/// over the next 2 s (white dots, every frame), the four waypoint targets (cyan squares),
/// the target point (pink cross), and the part the network sees (blue frame: 63.75 m
/// ahead, 23.75 m behind, ±35 m).
pub fn annotated_bev(renderer: &mut SampleRenderer, log: &LogIndex, sample: &Sample) -> RgbImage {
    let mut img = match renderer.renderer(&log.header.town) {
        Some(r) => r.render_rgb(&sample.snapshot),
        None => RgbImage::new(FULL_COLS, FULL_ROWS),
    };
    let pose = sample.snapshot.ego.pose;
    let (r0, c0) = pixel(63.75, -35.0);
    let (r1, c1) = pixel(-23.75, 35.0);
    for c in c0..=c1 {
        put(&mut img, r0, c, FIELD);
        put(&mut img, r1, c, FIELD);
    }
    for r in r0..=r1 {
        put(&mut img, r, c0, FIELD);
        put(&mut img, r, c1, FIELD);
    }
    let pos = sample.id.frame as usize;
    let last = (pos + crate::index::WAYPOINTS * log.step).min(log.frames.len() - 1);
    for f in &log.frames[pos..=last] {
        let l = f.pose.location;
        let (x, y) = pose.to_local_2d(l.x, l.y);
        let (r, k) = pixel(x, y);
        for (dr, dc) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            put(&mut img, r + dr, k + dc, PATH);
        }
    }
    for w in &sample.targets.waypoints {
        square(&mut img, w[0], w[1], 3, WAYPOINT);
    }
    let tp = sample.targets.measurements.target_point_m;
    cross(&mut img, tp[0], tp[1], TARGET);
    img
}

/// Images next to each other (tops aligned) with an 8-pixel grey gap.
pub fn side_by_side(images: &[RgbImage]) -> RgbImage {
    const GAP: usize = 8;
    let h = images.iter().map(|i| i.height).max().unwrap_or(0);
    let w = images.iter().map(|i| i.width).sum::<usize>() + GAP * images.len().saturating_sub(1);
    let mut out = RgbImage::new(w, h);
    out.data.fill(128);
    let mut x0 = 0;
    for im in images {
        for r in 0..im.height {
            let src = &im.data[r * im.width * 3..(r + 1) * im.width * 3];
            let at = (r * w + x0) * 3;
            out.data[at..at + src.len()].copy_from_slice(src);
        }
        x0 += im.width + GAP;
    }
    out
}
