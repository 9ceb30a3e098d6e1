//! `priboot dataset ...`: the training dataset made from driving logs. `info` summarises a
//! folder of logs (routes, frames, km, scenario types, commands); `show` draws one sample's
//! BEV with its waypoint targets and target point, before and after pose augmentation.
//! The samples themselves are computed by `priboot-dataset`.
use anyhow::Context;
use clap::{Args, Subcommand};
use priboot_bev::Preset;
use priboot_dataset::{
    view, Dataset, Loader, LoaderConfig, Maps, OpenOptions, PoseShift, RoadCommand, Sample,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct DatasetArgs {
    #[command(subcommand)]
    command: DatasetCommand,
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Routes, frames, samples, km, scenario types and the command histogram of driving logs.
    Info(InfoArgs),
    /// One sample's BEV with its target waypoints and target point; with --augment, the
    /// unshifted and the augmented sample side by side.
    Show(ShowArgs),
}

#[derive(Args)]
pub struct InfoArgs {
    /// Driving logs: .pdl files or folders of them
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// Use the intact frames of damaged logs (and list the damage) instead of failing
    #[arg(long)]
    pub keep_damaged: bool,
    /// One line per route
    #[arg(long)]
    pub per_route: bool,
}

#[derive(Args)]
pub struct ShowArgs {
    /// Driving logs: a .pdl file or a folder of them
    pub logs: PathBuf,
    /// Sample number (logs in file-name order, frames in order; see `dataset info`)
    #[arg(long, default_value_t = 0)]
    pub sample: usize,
    /// Also draw the sample as the training loader augments it (right half)
    #[arg(long)]
    pub augment: bool,
    /// Loader seed and epoch the augmentation is drawn for
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long, default_value_t = 0)]
    pub epoch: u64,
    /// Use this shift instead of the drawn one (parts not given are 0): metres right of the ego
    #[arg(long, allow_hyphen_values = true)]
    pub lateral: Option<f64>,
    /// ... metres forward
    #[arg(long, allow_hyphen_values = true)]
    pub longitudinal: Option<f64>,
    /// ... degrees of yaw (clockwise seen from above)
    #[arg(long, allow_hyphen_values = true)]
    pub yaw: Option<f64>,
    /// Folder with <Town>.xodr (default: maps/ beside the logs' folder)
    #[arg(long)]
    pub maps: Option<PathBuf>,
    /// BEV preset: faithful (PRIBOOT's drawing) or priboot
    #[arg(long, default_value = "faithful")]
    pub preset: String,
    /// Output PNG
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(args: DatasetArgs) -> anyhow::Result<()> {
    match args.command {
        DatasetCommand::Info(a) => info(a),
        DatasetCommand::Show(a) => show(a),
    }
}

fn percent(n: u64, total: u64) -> f64 {
    100.0 * n as f64 / total.max(1) as f64
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let opts = OpenOptions {
        keep_damaged: a.keep_damaged,
        ..OpenOptions::default()
    };
    let ds = Dataset::open_with(&a.logs, &opts)?;
    let s = ds.stats();
    let bytes: u64 = ds
        .logs()
        .iter()
        .map(|l| std::fs::metadata(&l.path).map_or(0, |m| m.len()))
        .sum();
    let towns: Vec<String> = s.towns.iter().map(|(t, n)| format!("{t} ×{n}")).collect();
    println!("Routes: {} ({})", s.routes, towns.join(", "));
    println!(
        "Frames: {}   Driving time: {:.1} min   Driven: {:.2} km   On disk: {:.1} MB ({:.0} bytes/frame)",
        s.frames,
        s.duration_s / 60.0,
        s.driven_km,
        bytes as f64 / 1e6,
        bytes as f64 / s.frames.max(1) as f64
    );
    let mut skipped = priboot_dataset::Skipped::default();
    for l in ds.logs() {
        skipped.no_future += l.skipped.no_future;
        skipped.no_speed_limit += l.skipped.no_speed_limit;
        skipped.no_target_point += l.skipped.no_target_point;
    }
    println!(
        "Samples: {} (not samples: {} in a route's last 2 s, {} without speed limit, {} without target point)",
        s.samples, skipped.no_future, skipped.no_speed_limit, skipped.no_target_point
    );
    println!("Commands (frames):");
    for c in RoadCommand::ALL {
        let n = s.commands.get(&c).copied().unwrap_or(0);
        println!(
            "  {:<16} {:>9} {:>6.1} %",
            c.name(),
            n,
            percent(n, s.frames)
        );
    }
    if s.scenarios.is_empty() {
        println!("Scenario types: none recorded in the headers");
    } else {
        println!("Scenario types (instances in the route headers):");
        for (t, n) in &s.scenarios {
            println!("  {t:<36} {n:>6}");
        }
    }
    // Scenarios that actually started, from the logs' scenario_start events (counted by
    // the index, which has read every frame once already).
    let mut started: BTreeMap<String, u64> = BTreeMap::new();
    if s.events.contains_key("scenario_start") {
        for l in ds.logs() {
            for (t, n) in &l.scenario_starts {
                *started.entry(t.clone()).or_insert(0) += n;
            }
        }
        println!("Scenarios started (scenario_start events):");
        for (t, n) in &started {
            println!("  {t:<36} {n:>6}");
        }
    }
    let events: Vec<String> = s
        .events
        .iter()
        .filter(|(k, _)| !k.starts_with("scenario_"))
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    println!(
        "Events: {}",
        if events.is_empty() {
            "none".to_string()
        } else {
            events.join(", ")
        }
    );
    if a.per_route {
        println!(
            "{:<28} {:<12} {:<10} {:<10} {:>8} {:>8} {:>8}",
            "file", "route", "town", "agent", "frames", "samples", "km"
        );
        for l in ds.logs() {
            let file = l
                .path
                .file_name()
                .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
            println!(
                "{:<28} {:<12} {:<10} {:<10} {:>8} {:>8} {:>8.2}",
                file,
                l.route_name(),
                l.header.town,
                l.header.agent,
                l.frames.len(),
                l.samples.len(),
                l.driven_m / 1000.0
            );
        }
    }
    for l in ds.logs() {
        if let Some(d) = &l.damage {
            eprintln!(
                "warning: damaged, {} intact frames used: {d}",
                l.frames.len()
            );
        }
    }
    Ok(())
}

fn default_maps(logs: &Path) -> Option<PathBuf> {
    let dir = if logs.is_dir() { logs } else { logs.parent()? };
    let d = dir.parent()?.join("maps");
    d.is_dir().then_some(d)
}

fn describe(label: &str, s: &Sample) {
    let t = &s.targets;
    let wps: Vec<String> = t
        .waypoints
        .iter()
        .map(|w| format!("({:.2}, {:.2})", w[0], w[1]))
        .collect();
    let tp = t.measurements.target_point_m;
    println!(
        "{label}: shift {:+.2} m forward, {:+.2} m right, {:+.1}°; waypoints {}; target point ({:.2}, {:.2}); speed {:.2} m/s; command {}",
        s.shift.longitudinal_m,
        s.shift.lateral_m,
        s.shift.yaw_deg,
        wps.join(" "),
        tp[0],
        tp[1],
        t.speed_mps,
        t.measurements.command.name()
    );
}

fn show(a: ShowArgs) -> anyhow::Result<()> {
    let preset = Preset::parse(&a.preset)
        .with_context(|| format!("--preset {:?}: use faithful or priboot", a.preset))?;
    let ds = Dataset::open(&a.logs)?;
    let id = ds.sample_id(a.sample).with_context(|| {
        format!(
            "--sample {}: {} has {} samples",
            a.sample,
            a.logs.display(),
            ds.len()
        )
    })?;
    let maps_dir = match a.maps.clone().or_else(|| default_maps(&a.logs)) {
        Some(d) => d,
        None => anyhow::bail!(
            "no maps folder beside {}: give --maps DIR",
            a.logs.display()
        ),
    };
    let mut maps = Maps::from_dir(&maps_dir);
    // Only this sample's log is drawn: build the BEV layers of its town alone.
    let log = std::sync::Arc::clone(&ds.logs()[id.log as usize]);
    let one = Dataset::from_logs(vec![log.clone()]);
    let mut cfg = LoaderConfig::new(1);
    cfg.seed = a.seed;
    cfg.preset = preset;
    let loader = Loader::new(&one, &mut maps, cfg)?;
    let local = priboot_dataset::SampleId {
        log: 0,
        frame: id.frame,
    };
    let plain = loader.sample(local, PoseShift::NONE)?;
    println!(
        "Sample {} = {} frame #{} (route {}, town {})",
        a.sample,
        log.name,
        id.frame,
        log.route_name(),
        log.header.town
    );
    describe("as logged", &plain);
    let mut renderer = loader.renderer();
    let mut images = vec![view::annotated_bev(&mut renderer, &log, &plain)];
    if a.augment || a.lateral.is_some() || a.longitudinal.is_some() || a.yaw.is_some() {
        let given = a.lateral.is_some() || a.longitudinal.is_some() || a.yaw.is_some();
        let shift = if given {
            PoseShift {
                longitudinal_m: a.longitudinal.unwrap_or(0.0),
                lateral_m: a.lateral.unwrap_or(0.0),
                yaw_deg: a.yaw.unwrap_or(0.0),
            }
        } else {
            loader.shift_of(a.epoch, local)
        };
        if shift.is_none() && !given {
            println!(
                "note: the draw for seed {} epoch {} shifts nothing (each part applies with probability 0.5); try another --epoch or give --lateral/--longitudinal/--yaw",
                a.seed, a.epoch
            );
        }
        let aug = loader.sample(local, shift)?;
        describe("augmented", &aug);
        images.push(view::annotated_bev(&mut renderer, &log, &aug));
    }
    let img = view::side_by_side(&images);
    img.save_png(&a.output)
        .with_context(|| format!("writing {}", a.output.display()))?;
    println!(
        "Wrote {} ({}x{}): {}; cyan squares = waypoint targets (0.5 s apart), pink cross = target point, white dots = the demonstrator's next 2 s, blue frame = what the network sees",
        a.output.display(),
        img.width,
        img.height,
        if images.len() == 2 { "left as logged, right augmented" } else { "as logged" }
    );
    Ok(())
}
