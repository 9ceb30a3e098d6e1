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
/// The same map, options and seed always give the same file.
///
/// With --scenarios, Leaderboard 2.0 scenario instances are placed along every route, one
/// every --scenario-gap metres (drawn in that range), each type only where its setting
/// exists (two-way roads for the TwoWays obstacles, a same-direction lane for cut-ins and
/// lane-change obstacles, signalised / unsignalised junctions with the right turn for the
/// junction scenarios). Their parameters are the scenario defaults. The highway actor flows,
/// HighwayCutIn, CrossingBicycleFlow and ParkingExit are not placed (they name other places
/// or need a parking start).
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
    /// Place Leaderboard 2.0 scenarios along the routes
    #[arg(long)]
    pub scenarios: bool,
    /// With --scenarios: metres between consecutive scenario triggers, MIN-MAX
    #[arg(long, default_value = "150-400", value_name = "MIN-MAX")]
    pub scenario_gap: String,
    /// With --scenarios: only these types (comma-separated; default: every placeable type)
    #[arg(long, value_name = "TYPES")]
    pub scenario_types: Option<String>,
    /// Route file to write
    #[arg(short, long)]
    pub output: PathBuf,
}

fn parse_gap(s: &str) -> anyhow::Result<(f64, f64)> {
    let (a, b) = s.split_once('-').ok_or_else(|| {
        anyhow::anyhow!("--scenario-gap {s:?}: expected MIN-MAX metres, e.g. 150-400")
    })?;
    let (a, b): (f64, f64) = (a.trim().parse()?, b.trim().parse()?);
    if !(a.is_finite() && b.is_finite() && a >= 10.0 && b >= a) {
        anyhow::bail!("--scenario-gap {s:?}: need 10 <= MIN <= MAX");
    }
    Ok((a, b))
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
        scenarios: None,
    };
    let mut spec = spec;
    if a.scenarios {
        let types: Vec<String> = a
            .scenario_types
            .as_deref()
            .map(|t| t.split(',').map(|x| x.trim().to_string()).collect())
            .unwrap_or_default();
        let placeable = priboot_routes::placeable_types();
        if let Some(bad) = types.iter().find(|t| !placeable.contains(&t.as_str())) {
            anyhow::bail!(
                "--scenario-types: {bad:?} cannot be placed (placeable: {})",
                placeable.join(", ")
            );
        }
        spec.scenarios = Some(priboot_routes::PlacementSpec {
            seed: a.seed,
            gap_m: parse_gap(&a.scenario_gap)?,
            types,
        });
    }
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
    if a.scenarios {
        let mut by_type: std::collections::BTreeMap<&str, usize> = Default::default();
        for r in &file.routes {
            for s in &r.scenarios {
                *by_type.entry(s.scenario_type.as_str()).or_default() += 1;
            }
        }
        let n: usize = by_type.values().sum();
        println!(
            "{n} scenarios ({:.1} per km): {}",
            n as f64 / (total_m / 1000.0).max(1e-9),
            by_type
                .iter()
                .map(|(t, k)| format!("{t} {k}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}
