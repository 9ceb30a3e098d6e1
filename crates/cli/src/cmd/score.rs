//! `priboot score`.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct ScoreArgs {
    /// Results JSON files
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}
pub fn run(_a: ScoreArgs) -> anyhow::Result<()> {
    anyhow::bail!("score: not built yet")
}
