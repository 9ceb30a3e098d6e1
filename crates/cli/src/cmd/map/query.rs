//! `priboot map info | waypoints | lane-samples | topology | project`: summaries and CSVs in
//! exactly the columns and number formatting of the CARLA reference files.

use anyhow::{bail, Context, Result};
use clap::Args;
use priboot_map::carla_csv::{f6, prefixed, waypoint_cells, EOL, WAYPOINT_FIELDS};
use priboot_map::{LaneType, Location, Map, SignalKind};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct InfoArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
}
#[derive(Args)]
pub struct WaypointsArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
    /// Spacing along each driving lane, metres (`generate_waypoints(distance)`).
    #[arg(long, default_value_t = 2.0)]
    pub distance: f64,
}
#[derive(Args)]
pub struct LaneSamplesArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
    /// Step in s within each lane section, metres.
    #[arg(long, default_value_t = 1.0)]
    pub step: f64,
}
#[derive(Args)]
pub struct TopologyArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
}
#[derive(Args)]
pub struct ProjectArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
    /// CSV with columns qx,qy,qz (CARLA frame), e.g. a `*_queries.csv` file.
    #[arg(long)]
    pub points: PathBuf,
}

fn load(path: &Path) -> Result<Map> {
    Ok(Map::from_file(path)?)
}

fn out() -> BufWriter<std::io::StdoutLock<'static>> {
    BufWriter::with_capacity(1 << 16, std::io::stdout().lock())
}

fn row(w: &mut impl Write, cells: &[String]) -> Result<()> {
    write!(w, "{}{EOL}", cells.join(","))?;
    Ok(())
}

pub fn info(a: InfoArgs) -> Result<()> {
    let map = load(&a.file)?;
    let odr = map.opendrive();
    let mut by_type: Vec<(&str, usize, f64)> = Vec::new();
    for l in map.lanes() {
        let name = l.lane_type.name();
        let len = l.s1 - l.s0;
        match by_type.iter_mut().find(|(n, _, _)| *n == name) {
            Some(e) => {
                e.1 += 1;
                e.2 += len;
            }
            None => by_type.push((name, 1, len)),
        }
    }
    by_type.sort_by(|x, y| y.2.total_cmp(&x.2));
    // Driving length measured along each lane's own centre (not the reference line).
    let mut driving_m = 0.0;
    for (k, l) in map.lanes().iter().enumerate() {
        if l.lane_type == LaneType::DRIVING {
            let (inner, outer) = map.lane_borders(k as u32, 1.0);
            driving_m += inner
                .windows(2)
                .zip(outer.windows(2))
                .map(|(i, o)| {
                    let c0 = Location::new((i[0].x + o[0].x) / 2.0, (i[0].y + o[0].y) / 2.0, 0.0);
                    let c1 = Location::new((i[1].x + o[1].x) / 2.0, (i[1].y + o[1].y) / 2.0, 0.0);
                    c0.distance_2d(&c1)
                })
                .sum::<f64>();
        }
    }
    let b = map.bounds();
    let count = |k: SignalKind| {
        map.signals()
            .iter()
            .filter(|s| s.kind == k && !s.is_reference)
            .count()
    };
    let junction_roads = odr.roads.iter().filter(|r| r.junction >= 0).count();
    println!("map: {} ({})", map.name(), a.file.display());
    println!(
        "roads: {} ({} in junctions), reference line {:.3} km",
        odr.roads.len(),
        junction_roads,
        odr.roads.iter().map(|r| r.length).sum::<f64>() / 1000.0
    );
    println!(
        "lane sections: {}, lanes: {}",
        odr.roads.iter().map(|r| r.sections.len()).sum::<usize>(),
        map.lanes().len()
    );
    for (n, c, len) in &by_type {
        println!(
            "  {n:<14} {c:>5} lanes {:>9.3} km (reference s)",
            len / 1000.0
        );
    }
    println!(
        "driving lanes: {:.3} km along lane centres",
        driving_m / 1000.0
    );
    println!("junctions: {}", odr.junctions.len());
    println!(
        "signals: {} ({} traffic lights, {} stop, {} yield, {} speed limits), {} signal references; objects: {}",
        odr.roads.iter().map(|r| r.signals.len()).sum::<usize>(),
        count(SignalKind::TrafficLight),
        count(SignalKind::Stop),
        count(SignalKind::Yield),
        count(SignalKind::SpeedLimit),
        odr.roads.iter().map(|r| r.signal_references.len()).sum::<usize>(),
        odr.roads.iter().map(|r| r.objects.len()).sum::<usize>()
    );
    println!(
        "bounds (CARLA frame): x [{:.2}, {:.2}] y [{:.2}, {:.2}] ({:.0} x {:.0} m)",
        b.min_x,
        b.max_x,
        b.min_y,
        b.max_y,
        b.max_x - b.min_x,
        b.max_y - b.min_y
    );
    println!("spatial index: {} chords", map.index_segments());
    for w in map.warnings() {
        println!("warning: {w}");
    }
    Ok(())
}

pub fn waypoints(a: WaypointsArgs) -> Result<()> {
    if a.distance.is_nan() || a.distance <= 0.0 {
        bail!("--distance must be positive, got {}", a.distance);
    }
    let map = load(&a.file)?;
    let mut w = out();
    let mut hdr = vec!["idx".to_string()];
    hdr.extend(WAYPOINT_FIELDS.iter().map(|s| s.to_string()));
    row(&mut w, &hdr)?;
    for (i, wp) in map.generate_waypoints(a.distance).iter().enumerate() {
        let mut cells = vec![i.to_string()];
        cells.extend(waypoint_cells(Some(wp)));
        row(&mut w, &cells)?;
    }
    Ok(w.flush()?)
}

pub fn lane_samples(a: LaneSamplesArgs) -> Result<()> {
    if a.step.is_nan() || a.step <= 0.0 {
        bail!("--step must be positive, got {}", a.step);
    }
    let map = load(&a.file)?;
    let mut w = out();
    let mut hdr: Vec<String> = ["q_road_id", "q_lane_id", "q_s"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    hdr.extend(WAYPOINT_FIELDS.iter().map(|s| s.to_string()));
    row(&mut w, &hdr)?;
    for road in &map.opendrive().roads {
        for sec in &road.sections {
            // s0, s0+step, ... (< s1) by repeated addition, then s1 - 0.001 (the reference
            // generator's sampling, reproduced to the last digit).
            let (s0, s1) = (sec.s, sec.s_end);
            let mut svals = Vec::new();
            let mut s = s0;
            while s < s1 - 1e-6 {
                svals.push(s);
                s += a.step;
            }
            svals.push(s0.max(s1 - 1e-3));
            for lane in sec.lanes.iter().filter(|l| l.id != 0) {
                for &s in &svals {
                    let wp = map.waypoint_xodr(road.id, lane.id, s);
                    let mut cells = vec![road.id.to_string(), lane.id.to_string(), f6(s)];
                    cells.extend(waypoint_cells(wp.as_ref()));
                    row(&mut w, &cells)?;
                }
            }
        }
    }
    Ok(w.flush()?)
}

pub fn topology(a: TopologyArgs) -> Result<()> {
    let map = load(&a.file)?;
    let mut w = out();
    let mut hdr = prefixed("entry_");
    hdr.extend(prefixed("exit_"));
    row(&mut w, &hdr)?;
    for (x, y) in map.topology() {
        let mut cells = waypoint_cells(Some(&x));
        cells.extend(waypoint_cells(Some(&y)));
        row(&mut w, &cells)?;
    }
    Ok(w.flush()?)
}

/// Reads qx, qy, qz from a CSV by header name (plain comma-separated, no quoting).
fn read_points(path: &Path) -> Result<Vec<Location>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .with_context(|| format!("{}: empty file", path.display()))?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("{}: no column `{name}` in the header", path.display()))
    };
    let (ix, iy, iz) = (col("qx")?, col("qy")?, col("qz")?);
    let mut pts = Vec::new();
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let get = |i: usize, name: &str| -> Result<f64> {
            let v = cells.get(i).map(|c| c.trim()).unwrap_or("");
            v.parse::<f64>().with_context(|| {
                format!(
                    "{}:{}: `{name}`=\"{v}\" is not a number",
                    path.display(),
                    n + 2
                )
            })
        };
        pts.push(Location::new(
            get(ix, "qx")?,
            get(iy, "qy")?,
            get(iz, "qz")?,
        ));
    }
    Ok(pts)
}

pub fn project(a: ProjectArgs) -> Result<()> {
    let map = load(&a.file)?;
    let pts = read_points(&a.points)?;
    let mut w = out();
    let mut hdr: Vec<String> = ["qx", "qy", "qz"].iter().map(|s| s.to_string()).collect();
    for p in ["drv_", "any_noproj_", "side_", "park_"] {
        hdr.extend(prefixed(p));
    }
    row(&mut w, &hdr)?;
    for q in pts {
        let mut cells = vec![f6(q.x), f6(q.y), f6(q.z)];
        for (project, lt) in [
            (true, LaneType::DRIVING),
            (false, LaneType::ANY),
            (true, LaneType::SIDEWALK),
            (true, LaneType::PARKING),
        ] {
            cells.extend(waypoint_cells(map.get_waypoint(q, project, lt).as_ref()));
        }
        row(&mut w, &cells)?;
    }
    Ok(w.flush()?)
}
