//! `priboot routes dense`: the dense route of one route, point by point, as CSV.

use super::plan::{map_path, Maps};
use clap::Args;
use priboot_routes::{read_route_file, RoutePlanner};
use std::io::Write;
use std::path::PathBuf;

/// The dense route of one route as CSV: x, y, z, yaw (CARLA frame), road/section/lane, s and
/// RoadOption per point, as CARLA's GlobalRoutePlanner + the Leaderboard make it.
#[derive(Args)]
pub struct DenseArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    pub routes: PathBuf,
    /// Route id
    #[arg(long)]
    pub id: String,
    /// Folder holding <Town>.xodr
    #[arg(long)]
    pub maps: PathBuf,
    /// Write here instead of standard output
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

pub fn run(args: DenseArgs) -> anyhow::Result<()> {
    let file = read_route_file(&args.routes)?;
    let route = file.route(&args.id).ok_or_else(|| {
        anyhow::anyhow!("{}: no route with id {}", args.routes.display(), args.id)
    })?;
    let mut maps = Maps::new(&args.maps)?;
    maps.load(&route.town)?;
    let Some(map) = maps.get(&route.town) else {
        anyhow::bail!(
            "route {} runs in {}, which has no map in {} (looked for {})",
            route.id,
            route.town,
            args.maps.display(),
            map_path(&args.maps, &route.town).display()
        );
    };
    let dense = RoutePlanner::new(map)
        .plan(&route.keypoints)
        .map_err(|e| anyhow::anyhow!("route {}: {e}", route.id))?;
    let mut text = String::from("x,y,z,yaw_deg,road_id,section_id,lane_id,s,road_option\n");
    for p in &dense.points {
        let w = &p.waypoint;
        let t = &w.transform;
        text.push_str(&format!(
            "{:.6},{:.6},{:.6},{:.6},{},{},{},{:.6},{}\n",
            t.location.x,
            t.location.y,
            t.location.z,
            t.rotation.yaw,
            w.road_id,
            w.section_id,
            w.lane_id,
            w.s,
            p.option.name()
        ));
    }
    match &args.output {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("{}: cannot write: {e}", path.display()))?,
        None => std::io::stdout().write_all(text.as_bytes())?,
    }
    Ok(())
}
