//! `priboot eval`: PLACEHOLDER, owned by the simulator work.
use clap::Args;
use std::path::PathBuf;

#[derive(Args)]
pub struct EvalArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    #[arg(long)]
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for the routes' towns
    #[arg(long)]
    pub maps: PathBuf,
    /// Agent to drive
    #[arg(long, default_value = "autopilot")]
    pub agent: String,
    /// Results JSON to write (Leaderboard layout)
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(_a: EvalArgs) -> anyhow::Result<()> {
    anyhow::bail!("eval: not built yet")
}
