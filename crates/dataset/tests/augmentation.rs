//! Targets with and without pose shifts, and the BEV drawn at the shifted pose.
mod common;

use priboot_dataset::{
    BevInput, Dataset, Loader, LoaderConfig, PoseShift, SampleId, Targets, WAYPOINTS,
};
use priboot_drivelog::DriveLogReader;

const FRAMES: usize = 120;

fn dataset(name: &str) -> (Dataset, std::path::PathBuf) {
    let dir = common::temp_dir(name);
    let path = common::write_log(&dir, "7", FRAMES, 0.3);
    (Dataset::open(&dir).expect("open"), path)
}

/// Distance from a point to the demonstrator's path (its logged positions, a polyline).
fn to_path(path: &[(f64, f64)], x: f64, y: f64) -> f64 {
    path.windows(2)
        .map(|w| {
            let ((ax, ay), (bx, by)) = (w[0], w[1]);
            let (dx, dy) = (bx - ax, by - ay);
            let t = (((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (x - ax - t * dx).hypot(y - ay - t * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn without_shift_targets_are_the_logged_future_exactly() {
    let (ds, path) = dataset("exact");
    let frames = DriveLogReader::open(&path).unwrap().read_all().unwrap();
    let log = &ds.logs()[0];
    assert_eq!(log.step, 10);
    assert_eq!(
        log.samples.len(),
        FRAMES - 40,
        "the last 2 s have no future"
    );
    for &p in &log.samples {
        let p = p as usize;
        let t = Targets::of(log, p, &PoseShift::NONE);
        let ego = frames[p].snapshot.ego.pose;
        for k in 0..WAYPOINTS {
            let l = frames[p + 10 * (k + 1)].snapshot.ego.pose.location;
            let (x, y) = ego.to_local_2d(l.x, l.y);
            assert_eq!(t.waypoints[k], [x, y], "frame {p} waypoint {k}");
        }
        let m = &frames[p].measurements;
        assert_eq!(Some(t.measurements.target_point_m), m.target_point);
        assert_eq!(t.speed_mps, m.speed_mps);
        let v = t.measurements.to_vector();
        assert!((v[0] - (8.0 / (120.0 / 3.6)) as f32).abs() < 1e-7);
        assert!((v[1] - 0.25).abs() < 1e-7, "30 km/h / 120");
    }
    // The loader's rows carry the same values, as f32.
    let loader = Loader::new(&ds, &mut common::maps(), LoaderConfig::validation(16)).unwrap();
    let batch = loader.epoch(0).next().unwrap().unwrap();
    for (i, id) in batch.samples.iter().enumerate() {
        let t = Targets::of(log, id.frame as usize, &PoseShift::NONE);
        for k in 0..WAYPOINTS {
            assert_eq!(batch.waypoints[i * 8 + 2 * k], t.waypoints[k][0] as f32);
            assert_eq!(batch.waypoints[i * 8 + 2 * k + 1], t.waypoints[k][1] as f32);
        }
        assert_eq!(batch.speed[i], (8.0 / (120.0 / 3.6)) as f32);
        assert_eq!(
            batch.measurements[i * 11 + 3],
            t.measurements.target_point_m[0] as f32
        );
    }
}

#[test]
fn from_a_shifted_ego_the_targets_lead_back_to_the_path() {
    let (ds, _) = dataset("lead-back");
    let log = &ds.logs()[0];
    let path: Vec<(f64, f64)> = log
        .frames
        .iter()
        .map(|f| (f.pose.location.x, f.pose.location.y))
        .collect();
    let p = log.samples[20] as usize;
    let plain = Targets::of(log, p, &PoseShift::NONE);
    for shift in [
        PoseShift {
            lateral_m: 1.0,
            ..PoseShift::NONE
        },
        PoseShift {
            lateral_m: -0.8,
            ..PoseShift::NONE
        },
        PoseShift {
            yaw_deg: 10.0,
            ..PoseShift::NONE
        },
        PoseShift {
            yaw_deg: -7.0,
            lateral_m: 0.6,
            longitudinal_m: 0.0,
        },
        PoseShift {
            longitudinal_m: -4.0,
            lateral_m: -1.0,
            yaw_deg: 0.0,
        },
    ] {
        let ego = shift.apply(&log.frames[p].pose);
        let t = Targets::of(log, p, &shift);
        // The targets are still on the demonstrator's path ...
        for w in &t.waypoints {
            let (wx, wy) = ego.to_world_2d(w[0], w[1]);
            assert!(
                to_path(&path, wx, wy) < 1e-6,
                "{shift:?}: {w:?} off the path"
            );
        }
        // ... while the shifted ego is off it (or turned away from it) ...
        let off = to_path(&path, ego.location.x, ego.location.y);
        assert!(
            // (a move along the tangent leaves the circle by s²/2R)
            (off - shift.lateral_m.abs()).abs()
                < 0.05 + shift.longitudinal_m.powi(2) / (2.0 * common::RADIUS_M),
            "{shift:?}: ego {off} m off the path"
        );
        // ... so, seen from the ego, they lie towards the path: for a shift to the right
        // (or a turn to the right) further left than the unshifted targets, and the other
        // way round (checked where only one of the two is shifted).
        let side = match (shift.lateral_m != 0.0, shift.yaw_deg != 0.0) {
            (true, false) => shift.lateral_m,
            (false, true) => shift.yaw_deg,
            _ => 0.0,
        };
        for k in (0..WAYPOINTS).filter(|_| side != 0.0) {
            let dy = t.waypoints[k][1] - plain.waypoints[k][1];
            assert!(
                dy * side < 0.0,
                "{shift:?}: waypoint {k} moved {dy} sideways"
            );
        }
        if shift.yaw_deg == 0.0 {
            // A pure translation moves every target by exactly minus the shift.
            for k in 0..WAYPOINTS {
                assert!(
                    (t.waypoints[k][0] - (plain.waypoints[k][0] - shift.longitudinal_m)).abs()
                        < 1e-9
                );
                assert!(
                    (t.waypoints[k][1] - (plain.waypoints[k][1] - shift.lateral_m)).abs() < 1e-9
                );
            }
        }
        // The target point is the same world point, now in the shifted frame.
        let tp = t.measurements.target_point_m;
        let (wx, wy) = ego.to_world_2d(tp[0], tp[1]);
        let lp = plain.measurements.target_point_m;
        let (vx, vy) = log.frames[p].pose.to_world_2d(lp[0], lp[1]);
        assert!((wx - vx).abs() < 1e-9 && (wy - vy).abs() < 1e-9);
    }
}

#[test]
fn the_bev_is_drawn_at_the_shifted_pose() {
    let (ds, _) = dataset("bev");
    let mut cfg = LoaderConfig::validation(8);
    cfg.input = BevInput::Masks;
    let loader = Loader::new(&ds, &mut common::maps(), cfg).unwrap();
    let id = SampleId {
        log: 0,
        frame: ds.logs()[0].samples[10],
    };
    let plain = loader.sample(id, PoseShift::NONE).unwrap();
    let back = loader
        .sample(
            id,
            PoseShift {
                longitudinal_m: -5.0,
                ..PoseShift::NONE
            },
        )
        .unwrap();
    let n = 224 * 224;
    let at = |img: &[f32], layer: usize, row: usize, col: usize| img[layer * n + row * 224 + col];
    // Ego pixel of the 224 grid: row 163, col 112. The ego box (layer 6) is there in both.
    assert!(at(&plain.image, 6, 163, 112) > 0.9);
    assert!(at(&back.image, 6, 163, 112) > 0.9);
    // The route (layer 1) is cut again at the moved ego: it starts under the ego, not 5 m
    // ahead of it (2.56 px/m along).
    let ahead_2m = 163 - 5;
    assert!(
        at(&back.image, 1, ahead_2m, 112) > 0.9,
        "route gap in front of a moved ego"
    );
    assert!(at(&plain.image, 1, ahead_2m, 112) > 0.9);
    assert_ne!(plain.image, back.image);
    assert_eq!(
        back.snapshot.ego.pose.yaw_deg,
        plain.snapshot.ego.pose.yaw_deg
    );
    // Masks are coverage in [0, 1].
    assert!(back.image.iter().all(|v| (0.0..=1.0).contains(v)));
    assert_eq!(back.image.len(), 14 * n);
}
