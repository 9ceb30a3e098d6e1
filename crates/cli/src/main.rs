//! `priboot`: the command line. A thin layer: parse arguments, call the library crates, print.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// priboot: the PRIBOOT expert driver for CARLA Leaderboard 2.0, with its own map engine,
/// simulator and Leaderboard 2.0 scorer.
#[derive(Parser)]
#[command(name = "priboot", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job on the embedded default: generated town, routes, autopilot drive, scores.
    Demo(cmd::demo::DemoArgs),
    /// Score Leaderboard 2.0 results JSON files: DS, IRS, RC, IP and per-km infractions.
    Score(cmd::score::ScoreArgs),
    /// OpenDRIVE maps: inspect, render, generate, and CARLA-compatible query outputs.
    Map(cmd::map::MapArgs),
    /// Route files (Leaderboard 2.0 / Bench2Drive XML): inspect and plan dense routes.
    Routes(cmd::routes::RoutesArgs),
    /// CARLA recorder files (.log) and priboot driving logs (.pdl): inspect, render the BEV.
    Log(cmd::log::LogArgs),
    /// Convert other tools' recordings (CARLA recorder files) into priboot driving logs.
    Import(cmd::import::ImportArgs),
    /// Drive route files in the closed-loop simulator and score them like Leaderboard 2.0.
    Eval(cmd::eval::EvalArgs),
    /// Drive route files with a demonstrator and write one driving log (.pdl) per route.
    Collect(cmd::collect::CollectArgs),
    /// The Leaderboard 2.0 scenario library: list the types, show a clip of one instance.
    Scenarios(cmd::scenarios::ScenariosArgs),
    /// Training samples from driving logs: summary of a dataset, one sample drawn (augmented).
    Dataset(cmd::dataset::DatasetArgs),
    /// Render PRIBOOT's bird's-eye view at a pose on a map.
    Bev(cmd::bev::BevArgs),
    /// The PRIBOOT network: inspect checkpoints, predict waypoints (needs the `torch` build).
    Model(cmd::model::ModelArgs),
    /// Train the PRIBOOT network on driving logs: checkpoints, resume, curves (`torch` build).
    Train(cmd::train::TrainArgs),
    /// The paper's experiment end to end: demonstrations, training, evaluation, report.
    Experiment(cmd::experiment::ExperimentArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo(args) => cmd::demo::run(args),
        Command::Score(args) => cmd::score::run(args),
        Command::Map(args) => cmd::map::run(args),
        Command::Routes(args) => cmd::routes::run(args),
        Command::Log(args) => cmd::log::run(args),
        Command::Import(args) => cmd::import::run(args),
        Command::Bev(args) => cmd::bev::run(args),
        Command::Eval(args) => cmd::eval::run(args),
        Command::Collect(args) => cmd::collect::run(args),
        Command::Scenarios(args) => cmd::scenarios::run(args),
        Command::Dataset(args) => cmd::dataset::run(args),
        Command::Model(args) => cmd::model::run(args),
        Command::Train(args) => cmd::train::run(args),
        Command::Experiment(args) => cmd::experiment::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            // Bad input is the usual cause: one line, with the context chain, exit code 2.
            eprintln!("error: {err:#}");
            ExitCode::from(2)
        }
    }
}
