//! `priboot map ...`: one file per group of subcommands.

pub mod generate;
pub mod query;
pub mod render;

use clap::{Args, Subcommand};

#[derive(Args)]
pub struct MapArgs {
    #[command(subcommand)]
    command: MapCommand,
}

#[derive(Subcommand)]
enum MapCommand {
    /// Summary of a map: roads, lanes, km of driving lane, junctions, signals, bounds.
    Info(query::InfoArgs),
    /// CSV of `generate_waypoints(distance)`, in CARLA's order and columns.
    Waypoints(query::WaypointsArgs),
    /// CSV of `get_waypoint_xodr(road, lane, s)` sampled along every lane of every lane section.
    LaneSamples(query::LaneSamplesArgs),
    /// CSV of the lane topology: (entry, exit) waypoint pairs, like `get_topology()`.
    Topology(query::TopologyArgs),
    /// CSV of nearest-waypoint answers for query points (driving, any, sidewalk, parking).
    Project(query::ProjectArgs),
    /// Draw the whole town to a PNG: lanes, markings, junctions, signals.
    Render(render::RenderArgs),
    /// Write a procedurally generated OpenDRIVE town (the embedded default map).
    Generate(generate::GenerateArgs),
}

pub fn run(args: MapArgs) -> anyhow::Result<()> {
    match args.command {
        MapCommand::Info(a) => query::info(a),
        MapCommand::Waypoints(a) => query::waypoints(a),
        MapCommand::LaneSamples(a) => query::lane_samples(a),
        MapCommand::Topology(a) => query::topology(a),
        MapCommand::Project(a) => query::project(a),
        MapCommand::Render(a) => render::run(a),
        MapCommand::Generate(a) => generate::run(a),
    }
}
