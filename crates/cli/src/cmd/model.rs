//! `priboot model ...`: PLACEHOLDER, owned by the model work. Real work needs the `torch` feature.
use clap::{Args, Subcommand};
use std::path::PathBuf;

#[derive(Args)]
pub struct ModelArgs {
    #[command(subcommand)]
    command: ModelCommand,
}

#[derive(Subcommand)]
enum ModelCommand {
    /// Parameters and config of a checkpoint.
    Info {
        /// Checkpoint directory or file
        checkpoint: PathBuf,
    },
}

pub fn run(args: ModelArgs) -> anyhow::Result<()> {
    match args.command {
        ModelCommand::Info { .. } => anyhow::bail!("model info: not built yet"),
    }
}
