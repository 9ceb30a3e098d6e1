//! `priboot routes generate`: seeded random routes on a map, in the Leaderboard 2.0 layout.

use anyhow::Context;
use clap::Args;
use priboot_map::Map;
use priboot_routes::{generate_routes, write_route_file, RouteGenSpec, RoutePlanner};
use std::path::PathBuf;

/// Writes COUNT random routes of about LENGTH on MAP as a Leaderboard 2.0 route file
///
/// Each route is a random drive along the lane graph from a random driving lane, with a
/// keypoint every --spacing metres; every route is re-planned as the Leaderboard would
/// (CARLA's GlobalRoutePlanner) and kept only if it reaches 90 % of LENGTH. The `town`
/// attribute is the map file's name, so `priboot eval --maps <its folder>` finds it.
/// The same map, options and seed always give the same file. No scenarios are placed yet.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct GenerateArgs {
    /// OpenDRIVE map (.xodr), e.g. one written by `priboot map generate`
    #[arg(long)]
    pub map: PathBuf,
    /// Number of routes
    #[arg(long, default_value_t = 10)]
    pub count: usize,
    /// Length of each route, e.g. 2km or 800m
    #[arg(long, default_value = "2km")]
    pub length: String,
    /// Seed of every random choice
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Metres driven between keypoints
    #[arg(long, default_value_t = 80.0)]
    pub spacing: f64,
    /// Id of the first route
    #[arg(long, default_value_t = 0)]
    pub first_id: u64,
    /// Route file to write
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: GenerateArgs) -> anyhow::Result<()> {
    let length_m = priboot_towngen::parse_size(&a.length)
        .with_context(|| format!("--length {:?}", a.length))?;
    let map = Map::from_file(&a.map)?;
    let spec = RouteGenSpec {
        count: a.count,
        length_m,
        seed: a.seed,
        keypoint_spacing_m: a.spacing,
        first_id: a.first_id,
    };
    let file = generate_routes(&map, &spec).with_context(|| format!("{}", a.map.display()))?;
    std::fs::write(&a.output, write_route_file(&file))
        .with_context(|| format!("writing {}", a.output.display()))?;
    let planner = RoutePlanner::new(&map);
    let total_m: f64 = file
        .routes
        .iter()
        .filter_map(|r| planner.plan(&r.keypoints).ok())
        .map(|d| d.length_m())
        .sum();
    println!(
        "wrote {} routes on {} ({:.2} km of dense route in all) to {}",
        file.routes.len(),
        map.name(),
        total_m / 1000.0,
        a.output.display()
    );
    Ok(())
}
