//! PLACEHOLDER, owned by the town-generator work: `priboot map generate`.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct GenerateArgs {
    #[arg(long, default_value = "2km")]
    pub size: String,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(short, long)]
    pub output: PathBuf,
}
pub fn run(_a: GenerateArgs) -> anyhow::Result<()> {
    anyhow::bail!("map generate: not built yet")
}
