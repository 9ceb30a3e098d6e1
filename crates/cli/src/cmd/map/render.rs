//! PLACEHOLDER, owned by the map-engine work: whole-town PNG render.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct RenderArgs {
    pub file: PathBuf,
    #[arg(short, long)]
    pub output: PathBuf,
}
pub fn run(_a: RenderArgs) -> anyhow::Result<()> {
    anyhow::bail!("map render: not built yet")
}
