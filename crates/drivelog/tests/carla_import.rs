//! Import of the four real CARLA recordings (Town01): 20 Hz frames, the hero on Town01's
//! driving lanes and facing along them, classes and lights filled in.

use priboot_drivelog::import::{CarlaImport, ImportOptions};
use priboot_drivelog::lane_check::lane_agreement;
use priboot_drivelog::{DriveFrame, DriveLogReader, DriveLogWriter};
use priboot_map::Map;
use std::sync::OnceLock;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");
const LOGS: [&str; 4] = [
    "DistanceToLaneCenter_0.9.10.log",
    "DistanceBetweenVehicles_0.9.10.log",
    "DistanceToLaneCenter_0.9.13.log",
    "DistanceBetweenVehicles_0.9.13.log",
];

fn town01() -> &'static Map {
    static MAP: OnceLock<Map> = OnceLock::new();
    MAP.get_or_init(|| Map::from_file(format!("{DATA}/maps/Town01.xodr")).expect("Town01 loads"))
}

fn import(
    name: &str,
) -> (
    priboot_drivelog::LogHeader,
    Vec<DriveFrame>,
    priboot_drivelog::import::ImportReport,
) {
    let imp = CarlaImport::prepare(
        format!("{DATA}/carla_logs/{name}"),
        town01(),
        ImportOptions::default(),
    )
    .unwrap();
    let header = imp.header().clone();
    let mut frames = Vec::new();
    let report = imp
        .run(|f| {
            frames.push(f);
            Ok(())
        })
        .unwrap();
    (header, frames, report)
}

#[test]
fn real_recordings_import_at_20hz_on_town01_lanes() {
    for name in LOGS {
        let (header, frames, report) = import(name);
        assert_eq!(header.town, "Town01", "{name}");
        assert_eq!(frames.len() as u64, report.frames, "{name}");
        // 20 Hz over the whole recording.
        let dur = frames.last().unwrap().snapshot.time_s - frames[0].snapshot.time_s;
        assert!(
            (dur * 20.0 - (frames.len() - 1) as f64).abs() < 1e-6,
            "{name}"
        );
        assert!(frames.len() as f64 > 19.0 * dur, "{name}");
        for w in frames.windows(2) {
            assert!((w[1].snapshot.time_s - w[0].snapshot.time_s - 0.05).abs() < 1e-9);
            assert_eq!(w[1].snapshot.frame, w[0].snapshot.frame + 1);
        }
        let agree = lane_agreement(town01(), frames.iter().map(|f| &f.snapshot.ego.pose));
        eprintln!(
            "{name}: {} frames, {report:?}\n  lanes {agree:?}",
            frames.len()
        );
        assert!(agree.on_lane_fraction() >= 0.99, "{name}: {agree:?}");
        assert!(agree.heading_fraction() >= 0.99, "{name}: {agree:?}");
        assert!(
            report.hero_type.starts_with("vehicle.lincoln.mkz"),
            "{name}"
        );
        // The route is the driven path and the snapshot route starts near the ego.
        let mid = &frames[frames.len() / 2].snapshot;
        let r0 = mid.route[0];
        assert!(
            (r0.x - mid.ego.pose.location.x).hypot(r0.y - mid.ego.pose.location.y) < 1.5,
            "{name}"
        );
        // Recorded light actors stand at their map signal's pole (within 0.32 m on these logs).
        assert!(report.lights_max_match_m < 1.0, "{name}: {report:?}");
        // Lights near the ego carry the map's stop lines.
        assert!(
            report.lights_matched > 0 && report.lights_matched * 10 >= report.lights_seen * 9,
            "{name}: {report:?}"
        );
    }
}

#[test]
fn underground_scenario_actors_are_left_out_and_round_trip_holds() {
    let (header, frames, report) = import("DistanceBetweenVehicles_0.9.13.log");
    // scenario_runner parks the other car at z ≈ −500 m until the scenario starts.
    assert!(report.underground_max >= 1, "{report:?}");
    for f in &frames {
        assert!(f.snapshot.actors.iter().all(|a| a.pose.location.z > -100.0));
    }
    // The scenario car is traffic once it is up.
    assert!(frames.iter().any(|f| f
        .snapshot
        .actors
        .iter()
        .any(|a| a.type_id.contains("nissan.patrol"))));
    let mut w = DriveLogWriter::new(Vec::new(), &header, "mem").unwrap();
    for f in &frames {
        w.write(f).unwrap();
    }
    let bytes = w.finish().unwrap();
    let got = DriveLogReader::new(&bytes[..], "mem", None)
        .unwrap()
        .read_all()
        .unwrap();
    assert_eq!(got, frames);
}

/// A synthetic Leaderboard log.json (no real one is available): the imported hero poses from
/// frame 23 on, rounded to 0.1 m as the human agent writes them, with a throttle that
/// numbers the records. The import must find the offset and put each record's control on
/// its frame.
#[test]
fn log_json_controls_are_aligned_by_ego_pose() {
    let name = "DistanceBetweenVehicles_0.9.10.log";
    let (_, frames, _) = import(name);
    let offset = 23usize;
    let round = |v: f64| (v * 10.0).round() / 10.0;
    let records: Vec<String> = frames[offset..frames.len() - 40]
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let p = f.snapshot.ego.pose;
            format!(
                r#"{{"control": {{"throttle": {}, "steer": 0.1, "brake": 0.0, "hand_brake": false, "reverse": false, "manual_gear_shift": false, "gear": 1}},
                "state": {{"transform": {{"x": {}, "y": {}, "z": {}, "roll": 0.0, "pitch": 0.0, "yaw": {}}}}}}}"#,
                (i % 1000) as f64 / 1000.0,
                round(p.location.x),
                round(p.location.y),
                round(p.location.z),
                round(p.yaw_deg)
            )
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("priboot-drivelog-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("log.json");
    std::fs::write(&json, format!(r#"{{"records": [{}]}}"#, records.join(","))).unwrap();
    let opts = ImportOptions {
        log_json: Some(json),
        ..ImportOptions::default()
    };
    let imp = CarlaImport::prepare(format!("{DATA}/carla_logs/{name}"), town01(), opts).unwrap();
    let mut got = Vec::new();
    let report = imp
        .run(|f| {
            got.push(f);
            Ok(())
        })
        .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let a = report.alignment.expect("aligned");
    assert_eq!(a.offset, offset as i64, "{a:?}");
    assert_eq!(report.control_source, "log.json");
    assert_eq!(got[offset].control.throttle, 0.0);
    assert_eq!(got[offset + 7].control.throttle, 0.007);
    assert_eq!(got[offset + 7].control.steer, 0.1);
    // Frames the records do not cover get the zero control.
    assert_eq!(got[0].control.steer, 0.0);
}

/// Velocities derived from the resampled poses agree with the ones CARLA recorded.
#[test]
fn derived_velocities_match_the_recorded_ones() {
    let name = "DistanceBetweenVehicles_0.9.13.log";
    let (_, recorded, _) = import(name);
    let opts = ImportOptions {
        use_recorded_velocities: false,
        ..ImportOptions::default()
    };
    let imp = CarlaImport::prepare(format!("{DATA}/carla_logs/{name}"), town01(), opts).unwrap();
    let mut derived = Vec::new();
    let report = imp
        .run(|f| {
            derived.push(f);
            Ok(())
        })
        .unwrap();
    assert!(
        report.derived_velocities as usize >= derived.len(),
        "{report:?}"
    );
    let (mut sum, mut worst, mut moving) = (0.0, 0.0f64, 0);
    for (a, b) in recorded.iter().zip(&derived) {
        let (va, vb) = (a.snapshot.ego.velocity, b.snapshot.ego.velocity);
        let d = (va.x - vb.x).hypot(va.y - vb.y);
        sum += d;
        worst = worst.max(d);
        moving += (va.norm_2d() > 1.0) as usize;
    }
    let mean = sum / recorded.len() as f64;
    eprintln!("hero velocity, derived vs recorded: mean {mean:.3} m/s, worst {worst:.3} m/s");
    assert!(moving > 100);
    assert!(mean < 0.1, "mean {mean}");
    assert!(worst < 0.6, "worst {worst}");
}
