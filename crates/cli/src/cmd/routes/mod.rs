//! `priboot routes ...`: inspect route files and plan their dense routes.

mod dense;
pub mod generate;
mod info;
mod merge;
mod plan;

use clap::{Args, Subcommand};

#[derive(Args)]
pub struct RoutesArgs {
    #[command(subcommand)]
    command: RoutesCommand,
}

#[derive(Subcommand)]
enum RoutesCommand {
    Info(info::InfoArgs),
    Dense(dense::DenseArgs),
    /// Seeded random routes on a map, written as a Leaderboard 2.0 route file.
    Generate(generate::GenerateArgs),
    /// Several route files as one (route ids must be unique).
    Merge(merge::MergeArgs),
}

pub fn run(args: RoutesArgs) -> anyhow::Result<()> {
    match args.command {
        RoutesCommand::Info(a) => info::run(a),
        RoutesCommand::Dense(a) => dense::run(a),
        RoutesCommand::Generate(a) => generate::run(a),
        RoutesCommand::Merge(a) => merge::run(a),
    }
}
