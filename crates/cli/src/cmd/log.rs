//! `priboot log ...`: CARLA recorder files and priboot driving logs. `info` prints a summary
//! (for recorder files like CARLA's `show_recorder_file_info`); `bev` renders the hero's
//! bird's-eye view of one frame (PNG) or of the whole log (GIF), to check an import by eye.
//! The reading itself is in `priboot-carla-log` and `priboot-drivelog`.
use anyhow::Context;
use clap::{Args, Subcommand};
use priboot_carla_log::{
    format_utc, packet_label, ActorKind, ActorRecord, Frame, LogSummary, PacketId,
};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

#[derive(Args)]
pub struct LogArgs {
    #[command(subcommand)]
    command: LogCommand,
}

#[derive(Subcommand)]
enum LogCommand {
    /// Summary of a CARLA recorder file, like CARLA's show_recorder_file_info, or of a
    /// priboot driving log (.pdl).
    Info(InfoArgs),
    /// The hero's bird's-eye view of a CARLA recording (imported on the fly) or a driving
    /// log: one frame as PNG, or the whole log as an animated GIF.
    Bev(BevArgs),
}

#[derive(Args)]
pub struct BevArgs {
    /// CARLA recorder file (.log) or priboot driving log (.pdl)
    pub file: PathBuf,
    /// OpenDRIVE map of the log's town
    #[arg(long)]
    pub map: PathBuf,
    /// Frame to render (20 Hz frame index, from 0)
    #[arg(long, default_value_t = 0, conflicts_with = "gif")]
    pub frame: u64,
    /// Render every frame into an animated GIF instead
    #[arg(long)]
    pub gif: bool,
    /// GIF: keep every n-th frame (2 = 10 frames a second)
    #[arg(long, default_value_t = 2)]
    pub every: u64,
    /// Shrink by this factor (GIF default 2: 400x500 pixels)
    #[arg(long)]
    pub scale: Option<usize>,
    /// BEV preset: faithful (PRIBOOT's drawing) or priboot
    #[arg(long, default_value = "faithful")]
    pub preset: String,
    /// Output .png (or .gif with --gif)
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct InfoArgs {
    /// CARLA recorder file (.log)
    pub file: PathBuf,
    /// Also print one line of packet counts per frame.
    #[arg(long, short)]
    pub verbose: bool,
    /// Read a damaged or truncated file up to the damage, print what was read and warn,
    /// instead of failing.
    #[arg(long)]
    pub allow_truncated: bool,
}

pub fn run(args: LogArgs) -> anyhow::Result<()> {
    match args.command {
        LogCommand::Info(a) => info(a),
        LogCommand::Bev(a) => bev(a),
    }
}

/// `log info` on a driving log: header, frames, size.
fn drive_log_info(path: &std::path::Path) -> anyhow::Result<()> {
    let mut r = priboot_drivelog::DriveLogReader::open(path)?;
    let h = r.header().clone();
    let (mut frames, mut actors, mut first, mut last) = (0u64, 0usize, None, 0.0);
    let mut damage = None;
    loop {
        match r.next_frame() {
            Ok(Some(f)) => {
                frames += 1;
                actors = actors.max(f.snapshot.actors.len());
                first.get_or_insert(f.snapshot.time_s);
                last = f.snapshot.time_s;
            }
            Ok(None) => break,
            Err(e) => {
                damage = Some(e);
                break;
            }
        }
    }
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    println!("File: {}", path.display());
    println!("Format: priboot driving log, version {}", r.version());
    println!(
        "Town: {}   Route id: {:?}   Source: {}   Agent: {:?}",
        h.town, h.route_id, h.source, h.agent
    );
    println!("FPS: {}   Route: {} points", h.fps, h.route.len());
    println!(
        "Frames: {frames}   Duration: {:.2} s   Most actors in a frame: {actors}",
        first.map(|f| last - f).unwrap_or(0.0)
    );
    println!(
        "Size: {size} bytes ({:.0} bytes/frame)",
        size as f64 / frames.max(1) as f64
    );
    for (k, v) in &h.extra {
        println!("  {k}: {v}");
    }
    if let Some(e) = damage {
        anyhow::bail!("{e} (the {frames} frames before it are complete)");
    }
    Ok(())
}

fn bev(a: BevArgs) -> anyhow::Result<()> {
    use priboot_bev::{BevConfig, BevRenderer, Preset, RgbImage};
    let preset = Preset::parse(&a.preset)
        .with_context(|| format!("--preset {:?}: use faithful or priboot", a.preset))?;
    let map = priboot_map::Map::from_file(&a.map)
        .with_context(|| format!("loading map {}", a.map.display()))?;
    let mut renderer = BevRenderer::new(&map, BevConfig::new(preset));
    let shrink = |img: RgbImage, k: usize| -> RgbImage {
        if k <= 1 {
            return img;
        }
        // Nearest pixel: the BEV is flat colours, so no averaging is needed.
        let (w, h) = (img.width / k, img.height / k);
        let mut out = RgbImage::new(w, h);
        for r in 0..h {
            for c in 0..w {
                let i = (r * w + c) * 3;
                out.data[i..i + 3].copy_from_slice(&img.pixel(r * k, c * k));
            }
        }
        out
    };
    if !a.gif {
        let mut found = None;
        crate::cmd::import::for_each_frame(&a.file, &map, |f| {
            if f.snapshot.frame == a.frame {
                found = Some(f.snapshot.clone());
                return Ok(false);
            }
            Ok(true)
        })?;
        let snap = found.with_context(|| {
            format!(
                "{}: no frame {} (frames are 20 Hz indices from 0)",
                a.file.display(),
                a.frame
            )
        })?;
        let img = shrink(renderer.render_rgb(&snap), a.scale.unwrap_or(1));
        img.save_png(&a.output)
            .with_context(|| format!("writing {}", a.output.display()))?;
        println!(
            "frame {} (t = {:.2} s): ego at ({:.2}, {:.2}) yaw {:.1}, {} actors, {} lights -> {}",
            snap.frame,
            snap.time_s,
            snap.ego.pose.location.x,
            snap.ego.pose.location.y,
            snap.ego.pose.yaw_deg,
            snap.actors.len(),
            snap.traffic_lights.len(),
            a.output.display()
        );
        return Ok(());
    }
    let k = a.scale.unwrap_or(2).max(1);
    let every = a.every.max(1);
    let file = std::fs::File::create(&a.output)
        .with_context(|| format!("creating {}", a.output.display()))?;
    let mut enc: Option<gif::Encoder<std::io::BufWriter<std::fs::File>>> = None;
    let mut file = Some(std::io::BufWriter::new(file));
    let mut written = 0u64;
    let delay_cs = (every * 5) as u16; // 20 Hz frames, GIF delays in 1/100 s
    crate::cmd::import::for_each_frame(&a.file, &map, |f| {
        if f.snapshot.frame % every != 0 {
            return Ok(true);
        }
        let img = shrink(renderer.render_rgb(&f.snapshot), k);
        if enc.is_none() {
            let mut e = gif::Encoder::new(
                file.take().expect("one encoder"),
                img.width as u16,
                img.height as u16,
                &[],
            )?;
            e.set_repeat(gif::Repeat::Infinite)?;
            enc = Some(e);
        }
        let mut frame = gif_frame(&img);
        frame.delay = delay_cs;
        enc.as_mut().expect("set above").write_frame(&frame)?;
        written += 1;
        Ok(true)
    })?;
    drop(enc);
    println!(
        "{written} frames ({} ms apart) -> {}",
        delay_cs as u64 * 10,
        a.output.display()
    );
    Ok(())
}

/// A GIF frame of a BEV image: its few flat colours as an exact palette, or quantised when
/// there are more than 256.
fn gif_frame(img: &priboot_bev::RgbImage) -> gif::Frame<'static> {
    let mut palette: Vec<[u8; 3]> = Vec::new();
    let mut index = Vec::with_capacity(img.width * img.height);
    for px in img.data.chunks_exact(3) {
        let c = [px[0], px[1], px[2]];
        let i = match palette.iter().position(|p| *p == c) {
            Some(i) => i,
            None if palette.len() < 256 => {
                palette.push(c);
                palette.len() - 1
            }
            None => {
                return gif::Frame::from_rgb_speed(
                    img.width as u16,
                    img.height as u16,
                    &img.data,
                    10,
                )
            }
        };
        index.push(i as u8);
    }
    let flat: Vec<u8> = palette.iter().flatten().copied().collect();
    gif::Frame::from_palette_pixels(img.width as u16, img.height as u16, index, flat, None)
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    if crate::cmd::import::is_drive_log(&a.file)? {
        return drive_log_info(&a.file);
    }
    // Locked stdout with write errors kept, so `| head` ends the output instead of panicking.
    let mut out = std::io::stdout().lock();
    let mut write_err: Option<std::io::Error> = None;
    let mut emit = |out: &mut std::io::StdoutLock<'_>, text: &str| {
        if write_err.is_none() {
            if let Err(e) = out.write_all(text.as_bytes()) {
                write_err = Some(e);
            }
        }
    };
    let verbose = a.verbose;
    if verbose {
        emit(&mut out, &format!("{}\n", frame_line_header()));
    }
    let (summary, damage) = LogSummary::read_file(&a.file, a.allow_truncated, |f| {
        if verbose {
            emit(&mut out, &format!("{}\n", frame_line(f)));
        }
    })
    .with_context(|| format!("reading {}", a.file.display()))?;
    if verbose {
        emit(&mut out, "\n");
    }
    emit(&mut out, &render(&a.file, &summary));
    if let Some(e) = damage {
        eprintln!(
            "warning: {}: stopped at damage, the summary covers the {} complete frames before it: {e}",
            a.file.display(),
            summary.frames
        );
    }
    match write_err {
        Some(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("writing to stdout")
        }
        _ => Ok(()),
    }
}

const COUNTED: [(PacketId, &str); 9] = [
    (PacketId::EventAdd, "add"),
    (PacketId::EventDel, "del"),
    (PacketId::Collision, "coll"),
    (PacketId::Position, "pos"),
    (PacketId::State, "tl"),
    (PacketId::AnimVehicle, "ctrl"),
    (PacketId::AnimWalker, "walk"),
    (PacketId::Kinematics, "kin"),
    (PacketId::BoundingBox, "bbox"),
];

fn frame_line_header() -> String {
    let mut s = format!("{:>7} {:>8} {:>9} {:>7}", "#", "frame", "time_s", "bytes");
    for (_, name) in COUNTED {
        let _ = write!(s, " {name:>5}");
    }
    s.push_str("  other packets");
    s
}

/// Record counts of one frame (records, not packets: a position packet holds many).
fn frame_line(f: &Frame) -> String {
    let counts = [
        f.actors_added.len(),
        f.actors_deleted.len(),
        f.collisions.len(),
        f.positions.len(),
        f.traffic_lights.len(),
        f.vehicle_controls.len(),
        f.walker_animations.len(),
        f.kinematics.len(),
        f.bounding_boxes.len(),
    ];
    let mut s = format!(
        "{:>7} {:>8} {:>9.3} {:>7}",
        f.index, f.id, f.elapsed_s, f.byte_len
    );
    for c in counts {
        let _ = write!(s, " {c:>5}");
    }
    let listed: Vec<u8> = COUNTED.iter().map(|(p, _)| *p as u8).collect();
    let others: Vec<String> = f
        .packet_counts
        .ids()
        .filter(|(id, _)| {
            !listed.contains(id)
                && *id != PacketId::FrameStart as u8
                && *id != PacketId::FrameEnd as u8
        })
        .map(|(id, n)| {
            if n == 1 {
                packet_label(id)
            } else {
                format!("{}×{n}", packet_label(id))
            }
        })
        .collect();
    if !others.is_empty() {
        let _ = write!(s, "  {}", others.join(", "));
    }
    s
}

fn render(path: &std::path::Path, s: &LogSummary) -> String {
    let mut o = String::new();
    let v = s.version();
    let _ = writeln!(
        o,
        "File:        {} ({} bytes read)",
        path.display(),
        s.bytes
    );
    let _ = writeln!(
        o,
        "Format:      CARLA_RECORDER, version field {}",
        s.header.format_version
    );
    let _ = writeln!(o, "Looks like:  CARLA {}", v.range());
    for r in &v.reasons {
        let _ = writeln!(o, "               - {r}");
    }
    let _ = writeln!(o, "Map:         {}", s.header.map);
    let _ = writeln!(o, "Date:        {} UTC", format_utc(s.header.date_unix_s));
    match (s.first_frame_id, s.last_frame_id) {
        (Some(a), Some(b)) => {
            let _ = writeln!(o, "Frames:      {} (CARLA frames {a}–{b})", s.frames);
        }
        _ => {
            let _ = writeln!(o, "Frames:      0");
        }
    }
    let step = if s.frames > 1 {
        format!(", mean step {:.4} s", s.duration_s / (s.frames - 1) as f64)
    } else {
        String::new()
    };
    let _ = writeln!(o, "Duration:    {:.3} s{step}", s.duration_s);
    let _ = writeln!(
        o,
        "Additional:  {}",
        if s.additional_data {
            "yes (velocities, bounding boxes)"
        } else {
            "no"
        }
    );

    // Hero first: it is what an importer needs.
    match s.hero() {
        Some(h) => {
            let _ = writeln!(o, "Hero:        {}", actor_line(h));
        }
        None => {
            let _ = writeln!(o, "Hero:        none (no actor with role_name=hero)");
        }
    }

    let _ = writeln!(o, "\nActors: {} spawned", s.actors.len());
    let mut by_kind: BTreeMap<ActorKind, Vec<&ActorRecord>> = BTreeMap::new();
    for a in &s.actors {
        by_kind.entry(a.kind).or_default().push(a);
    }
    for (kind, actors) in &by_kind {
        let _ = writeln!(o, "  {} ({}):", kind_plural(*kind), actors.len());
        if matches!(kind, ActorKind::Vehicle | ActorKind::Walker) {
            for a in actors {
                let _ = writeln!(o, "    {}", actor_line(a));
            }
        } else {
            // Many static actors: group by blueprint with their ids.
            let mut by_bp: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
            for a in actors {
                by_bp.entry(a.blueprint.as_str()).or_default().push(a.id);
            }
            for (bp, ids) in by_bp {
                let _ = writeln!(o, "    {bp} ×{}: ids {}", ids.len(), id_ranges(&ids));
            }
        }
    }

    let _ = writeln!(o, "\nCollisions: {}", s.collisions.len());
    for c in &s.collisions {
        let name = |id: u32, hero: bool| {
            let base = if id == u32::MAX {
                "a non-actor (static)".to_owned()
            } else {
                match s.actor(id) {
                    Some(a) => format!("{id} {}", a.blueprint),
                    None => format!("{id} (unknown)"),
                }
            };
            if hero {
                format!("{base} [hero]")
            } else {
                base
            }
        };
        let _ = writeln!(
            o,
            "  frame {:>6} {:>9.3} s: {} with {}",
            c.frame_id,
            c.elapsed_s,
            name(c.collision.actor1, c.collision.actor1_is_hero),
            name(c.collision.actor2, c.collision.actor2_is_hero)
        );
    }

    let _ = writeln!(o, "\nPackets:");
    for (id, n) in s.packet_counts.ids() {
        let _ = writeln!(o, "  {:<28} {n:>8}", packet_label(id));
    }
    if s.skipped_packets > 0 {
        let _ = writeln!(
            o,
            "  ({} packets passed over by size: unknown ids or contents not decoded)",
            s.skipped_packets
        );
    }
    o
}

fn kind_plural(k: ActorKind) -> String {
    match k {
        ActorKind::Other => "other".into(),
        ActorKind::Vehicle => "vehicles".into(),
        ActorKind::Walker => "walkers".into(),
        ActorKind::TrafficLight => "traffic lights".into(),
        ActorKind::TrafficSign => "traffic signs".into(),
        ActorKind::Sensor => "sensors".into(),
        ActorKind::Unknown(v) => format!("unknown type {v}"),
    }
}

fn actor_line(a: &ActorRecord) -> String {
    let role = a
        .role_name()
        .map(|r| format!(" role={r}"))
        .unwrap_or_default();
    let end = match a.destroyed {
        Some((f, t)) => format!("destroyed frame {f} ({t:.2} s)"),
        None => "alive at end".into(),
    };
    let teleports = match a.teleports {
        0 => String::new(),
        n => format!(" ({n} teleports left out)"),
    };
    let speed = a
        .max_speed_mps
        .map(|v| format!(", max {v:.1} m/s"))
        .unwrap_or_default();
    format!(
        "id {} {}{role}: spawned frame {} ({:.2} s), {end}; {} frames with pose, path {:.1} m{teleports}{speed}; \
         start ({:.1}, {:.1}) end ({:.1}, {:.1})",
        a.id,
        a.blueprint,
        a.spawn_frame,
        a.spawn_elapsed_s,
        a.frames_with_position,
        a.distance_m,
        a.first_location_m.x,
        a.first_location_m.y,
        a.last_location_m.x,
        a.last_location_m.y
    )
}

/// `1-3, 7, 9-12` from sorted-or-not ids.
fn id_ranges(ids: &[u32]) -> String {
    let mut v = ids.to_vec();
    v.sort_unstable();
    v.dedup();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let start = v[i];
        let mut end = start;
        while i + 1 < v.len() && v[i + 1] == end + 1 {
            i += 1;
            end = v[i];
        }
        parts.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_ranges_compress_runs() {
        assert_eq!(id_ranges(&[5, 1, 2, 3, 9, 10, 3]), "1-3, 5, 9-10");
        assert_eq!(id_ranges(&[]), "");
    }

    #[test]
    fn renders_a_real_log() {
        let path = std::path::PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../../shared/data/carla_logs/DistanceToLaneCenter_0.9.10.log"
        ));
        let (summary, damage) = LogSummary::read_file(&path, false, |_| {}).unwrap();
        assert!(damage.is_none());
        let text = render(&path, &summary);
        for needle in [
            "Looks like:  CARLA 0.9.10\n",
            "Map:         Town01\n",
            "Frames:      461 (CARLA frames 1–461)\n",
            "Duration:    15.881 s",
            "Hero:        id 259 vehicle.lincoln.mkz2017 role=hero",
            "traffic.traffic_light ×36",
            "Collisions: 0\n",
        ] {
            assert!(text.contains(needle), "missing {needle:?} in\n{text}");
        }
    }
}

#[cfg(test)]
mod bev_tests {
    use super::gif_frame;

    #[test]
    fn gif_frames_keep_the_bev_colours_exactly() {
        let mut img = priboot_bev::RgbImage::new(3, 2);
        img.data[..3].copy_from_slice(&[255, 0, 0]);
        img.data[15..18].copy_from_slice(&[1, 2, 3]);
        let f = gif_frame(&img);
        let pal = f.palette.clone().unwrap();
        assert_eq!(pal, vec![255, 0, 0, 0, 0, 0, 1, 2, 3]);
        assert_eq!(&f.buffer[..], &[0, 1, 1, 1, 1, 2]);
    }
}

/// `log bev --frame` for tests of other modules.
#[cfg(test)]
pub fn run_bev_for_test(
    file: &std::path::Path,
    map: &str,
    frame: u64,
    out: &std::path::Path,
) -> anyhow::Result<()> {
    bev(BevArgs {
        file: file.to_path_buf(),
        map: map.into(),
        frame,
        gif: false,
        every: 2,
        scale: None,
        preset: "faithful".into(),
        output: out.to_path_buf(),
    })
}
