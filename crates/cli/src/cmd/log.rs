//! `priboot log ...`: PLACEHOLDER, owned by the CARLA-recorder work.
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args)]
pub struct LogArgs {
    #[command(subcommand)]
    command: LogCommand,
}

#[derive(Subcommand)]
enum LogCommand {
    /// Summary of a CARLA recorder file, like CARLA's show_recorder_file_info.
    Info(InfoArgs),
}

#[derive(Args)]
pub struct InfoArgs {
    /// CARLA recorder file (.log)
    pub file: PathBuf,
}

pub fn run(args: LogArgs) -> anyhow::Result<()> {
    match args.command {
        LogCommand::Info(_) => anyhow::bail!("log info: not built yet"),
    }
}
