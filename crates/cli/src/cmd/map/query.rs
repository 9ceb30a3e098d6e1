//! PLACEHOLDER, owned by the map-engine work: info, waypoints, lane-samples, topology, project.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct InfoArgs {
    /// OpenDRIVE file (.xodr)
    pub file: PathBuf,
}
#[derive(Args)]
pub struct WaypointsArgs {
    pub file: PathBuf,
    #[arg(long, default_value_t = 2.0)]
    pub distance: f64,
}
#[derive(Args)]
pub struct LaneSamplesArgs {
    pub file: PathBuf,
    #[arg(long, default_value_t = 1.0)]
    pub step: f64,
}
#[derive(Args)]
pub struct TopologyArgs {
    pub file: PathBuf,
}
#[derive(Args)]
pub struct ProjectArgs {
    pub file: PathBuf,
    #[arg(long)]
    pub points: PathBuf,
}
pub fn info(_a: InfoArgs) -> anyhow::Result<()> {
    anyhow::bail!("map info: not built yet")
}
pub fn waypoints(_a: WaypointsArgs) -> anyhow::Result<()> {
    anyhow::bail!("map waypoints: not built yet")
}
pub fn lane_samples(_a: LaneSamplesArgs) -> anyhow::Result<()> {
    anyhow::bail!("map lane-samples: not built yet")
}
pub fn topology(_a: TopologyArgs) -> anyhow::Result<()> {
    anyhow::bail!("map topology: not built yet")
}
pub fn project(_a: ProjectArgs) -> anyhow::Result<()> {
    anyhow::bail!("map project: not built yet")
}
