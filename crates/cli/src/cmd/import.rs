//! `priboot import ...`: other tools' recordings into priboot's driving-log format.
//! `carla-log` converts a CARLA recorder file (see `priboot-drivelog`'s import module).
use anyhow::Context;
use clap::{Args, Subcommand};
use priboot_drivelog::import::{CarlaImport, ImportOptions, ImportReport};
use priboot_drivelog::lane_check::lane_agreement;
use priboot_drivelog::{DriveFrame, DriveLogReader, DriveLogWriter, LogHeader};
use priboot_map::Map;
use priboot_snapshot::Pose;
use std::io::Read;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct ImportArgs {
    #[command(subcommand)]
    command: ImportCommand,
}

#[derive(Subcommand)]
enum ImportCommand {
    /// A CARLA recorder file (.log) to a priboot driving log (.pdl) at 20 Hz.
    CarlaLog(CarlaLogArgs),
}

#[derive(Args)]
pub struct CarlaLogArgs {
    /// CARLA recorder file (.log), recorded with additional data for velocities and boxes
    pub file: PathBuf,
    /// OpenDRIVE map of the recording's town
    #[arg(long)]
    pub map: PathBuf,
    /// The Leaderboard human agent's log.json: take the ego controls from it, aligned to
    /// the recording by the ego's pose
    #[arg(long)]
    pub log_json: Option<PathBuf>,
    /// Output folder; the log is written as <folder>/<recording name>.pdl
    #[arg(short, long)]
    pub output: PathBuf,
    /// Keep static.prop actors the BEV does not draw (benches, plants, meshes)
    #[arg(long)]
    pub keep_static_props: bool,
    /// Name written as the log's agent
    #[arg(long, default_value = "")]
    pub agent: String,
}

pub fn run(args: ImportArgs) -> anyhow::Result<()> {
    match args.command {
        ImportCommand::CarlaLog(a) => carla_log(a),
    }
}

fn load_map(path: &Path) -> anyhow::Result<Map> {
    Map::from_file(path).with_context(|| format!("loading map {}", path.display()))
}

fn carla_log(a: CarlaLogArgs) -> anyhow::Result<()> {
    let map = load_map(&a.map)?;
    let opts = ImportOptions {
        keep_static_props: a.keep_static_props,
        log_json: a.log_json.clone(),
        agent: a.agent.clone(),
        ..ImportOptions::default()
    };
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("creating {}", a.output.display()))?;
    let stem = a
        .file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    let out = a.output.join(format!("{stem}.pdl"));
    let imp = CarlaImport::prepare(&a.file, &map, opts)?;
    let mut w = DriveLogWriter::create(&out, imp.header())?;
    let mut poses: Vec<Pose> = Vec::new();
    let report = imp.run(|f| {
        poses.push(f.snapshot.ego.pose);
        w.write(&f)
    })?;
    let bytes = w.finish()?;
    drop(bytes);
    let size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    let lanes = lane_agreement(&map, &poses);
    print_report(&a.file, &out, &report, size);
    println!(
        "hero on a driving lane (within half a lane width of its centre): {:.1} % of frames (max {:.2} m); heading within {} deg of the lane: {:.1} % (mean {:.1} deg)",
        100.0 * lanes.on_lane_fraction(),
        lanes.max_distance_m,
        priboot_drivelog::lane_check::HEADING_TOLERANCE_DEG,
        100.0 * lanes.heading_fraction(),
        lanes.mean_heading_error_deg
    );
    Ok(())
}

fn print_report(input: &Path, out: &Path, r: &ImportReport, size: u64) {
    println!("{} -> {}", input.display(), out.display());
    println!(
        "recorder frames: {} (steps {:.1}..{:.1} ms); written: {} frames at 20 Hz over {:.2} s, {} bytes ({:.0} bytes/frame)",
        r.recorder_frames,
        1000.0 * r.recorder_step_s.0,
        1000.0 * r.recorder_step_s.1,
        r.frames,
        r.duration_s,
        size,
        size as f64 / r.frames.max(1) as f64
    );
    println!(
        "hero: {} ({}); route: {} points (the driven path); controls from: {}",
        r.hero_id, r.hero_type, r.route_points, r.control_source
    );
    if let Some(al) = r.alignment {
        println!(
            "log.json: record i is frame i{:+} (median ego-pose error {:.2} m over {} records)",
            al.offset, al.median_error_m, al.overlap
        );
    }
    println!(
        "traffic lights: {} recorded, {} matched to map signals (poles up to {:.2} m apart); actors parked underground (left out): up to {} per frame; velocities derived from poses: {}",
        r.lights_seen, r.lights_matched, r.lights_max_match_m, r.underground_max, r.derived_velocities
    );
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
}

/// True when the file starts with the driving-log magic.
pub fn is_drive_log(path: &Path) -> anyhow::Result<bool> {
    let mut f =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut magic = [0u8; 8];
    let n = f
        .read(&mut magic)
        .with_context(|| format!("reading {}", path.display()))?;
    Ok(n == 8 && &magic == priboot_drivelog::format::MAGIC)
}

/// Every frame of a driving log, or of a CARLA recording imported on the fly, to
/// `on_frame` (which returns `false` to stop early). Returns the log's header.
pub fn for_each_frame(
    path: &Path,
    map: &Map,
    mut on_frame: impl FnMut(&DriveFrame) -> anyhow::Result<bool>,
) -> anyhow::Result<LogHeader> {
    if is_drive_log(path)? {
        let mut r = DriveLogReader::open(path)?;
        let header = r.header().clone();
        while let Some(f) = r.next_frame()? {
            if !on_frame(&f)? {
                break;
            }
        }
        return Ok(header);
    }
    let imp = CarlaImport::prepare(path, map, ImportOptions::default())?;
    let header = imp.header().clone();
    let mut failure: Option<anyhow::Error> = None;
    let mut stopped = false;
    let result = imp.run(|f| {
        if stopped {
            return Ok(());
        }
        match on_frame(&f) {
            Ok(true) => {}
            Ok(false) => stopped = true,
            Err(e) => {
                failure = Some(e);
                stopped = true;
            }
        }
        Ok(())
    });
    if let Some(e) = failure {
        return Err(e);
    }
    result?;
    Ok(header)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

    #[test]
    fn carla_log_import_writes_a_readable_20hz_log_and_its_bev_renders() {
        let dir = std::env::temp_dir().join(format!("priboot-cli-import-{}", std::process::id()));
        let args = CarlaLogArgs {
            file: format!("{DATA}/carla_logs/DistanceToLaneCenter_0.9.13.log").into(),
            map: format!("{DATA}/maps/Town01.xodr").into(),
            log_json: None,
            output: dir.clone(),
            keep_static_props: false,
            agent: "test".into(),
        };
        carla_log(args).unwrap();
        let out = dir.join("DistanceToLaneCenter_0.9.13.pdl");
        assert!(is_drive_log(&out).unwrap());
        let mut r = DriveLogReader::open(&out).unwrap();
        assert_eq!(r.header().agent, "test");
        assert_eq!(r.read_all().unwrap().len(), 250);
        // `log bev` on the written log: the ego is drawn at its pixel.
        let png = dir.join("bev.png");
        crate::cmd::log::run_bev_for_test(&out, &format!("{DATA}/maps/Town01.xodr"), 100, &png)
            .unwrap();
        let img = png_pixels(&png);
        assert_eq!((img.0, img.1), (800, 1000));
        let px = &img.2[(700 * 800 + 400) * 3..][..3];
        assert_ne!(px, &[0, 0, 0], "ego pixel is background");
        // A frame past the end is an error, not an empty picture.
        assert!(crate::cmd::log::run_bev_for_test(
            &out,
            &format!("{DATA}/maps/Town01.xodr"),
            250,
            &png
        )
        .is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    fn png_pixels(path: &Path) -> (usize, usize, Vec<u8>) {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        (info.width as usize, info.height as usize, buf)
    }
}
