//! `priboot routes ...`: PLACEHOLDER, owned by the route-planning work.
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args)]
pub struct RoutesArgs {
    #[command(subcommand)]
    command: RoutesCommand,
}

#[derive(Subcommand)]
enum RoutesCommand {
    /// Per route: id, town, scenario count, dense length in metres.
    Info(InfoArgs),
}

#[derive(Args)]
pub struct InfoArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for every town the routes use
    #[arg(long)]
    pub maps: PathBuf,
}

pub fn run(args: RoutesArgs) -> anyhow::Result<()> {
    match args.command {
        RoutesCommand::Info(_) => anyhow::bail!("routes info: not built yet"),
    }
}
