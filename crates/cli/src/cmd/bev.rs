//! `priboot bev`: PLACEHOLDER, owned by the BEV work.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct BevArgs {
    /// OpenDRIVE map
    #[arg(long)]
    pub map: PathBuf,
    /// Ego pose: x,y,yaw (CARLA frame, metres, degrees)
    #[arg(long)]
    pub at: String,
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(_a: BevArgs) -> anyhow::Result<()> {
    anyhow::bail!("bev: not built yet")
}
