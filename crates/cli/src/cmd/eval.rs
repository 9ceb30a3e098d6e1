//! `priboot eval`: drive route files in the closed-loop simulator and score them like the
//! Leaderboard 2.0 (results JSON with checkpoints, score table at the end).
use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use priboot_scoring::report;
use priboot_scoring::ScoringRules;
use priboot_sim::{evaluate, parse_subset, EvalOptions, RunConfig, WorldConfig};
use std::path::PathBuf;

/// Drives every route of a route file (× repetitions) with an agent in the simulator, judges
/// it with the Leaderboard 2.0 route criteria, and writes the Leaderboard's results JSON
/// (rewritten after every route, with `_checkpoint.progress`). The routes' scenario
/// instances act as in Leaderboard 2.0 (`priboot scenarios list`); any that cannot (type not
/// implemented, trigger off the route, setup impossible on the map) are listed by name, with why.
#[derive(Args)]
pub struct EvalArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    #[arg(long)]
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for the routes' towns
    #[arg(long)]
    pub maps: PathBuf,
    /// Agent to drive: autopilot (CARLA's BasicAgent at 30 km/h, the paper's baseline), expert
    /// (the privileged demonstrator) or standstill
    #[arg(long, default_value = "autopilot")]
    pub agent: String,
    /// Results JSON to write (Leaderboard layout)
    #[arg(short, long)]
    pub output: PathBuf,
    /// Keep the routes already in the output file and run only the rest
    #[arg(long)]
    pub resume: bool,
    /// Route ids to run, e.g. 0-9,12 (default: all)
    #[arg(long, value_name = "IDS")]
    pub routes_subset: Option<String>,
    /// Repetitions of each route (route_id RouteScenario_<id>_rep<k>)
    #[arg(long, default_value_t = 1)]
    pub repetitions: u32,
    /// Routes driven in parallel (default: the number of cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Base seed of the worlds (each route's seed derives from it and the route id)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Background vehicles kept around the ego
    #[arg(long, default_value_t = WorldConfig::default().vehicles)]
    pub vehicles: usize,
    /// Pedestrians kept around the ego
    #[arg(long, default_value_t = WorldConfig::default().walkers)]
    pub walkers: usize,
    /// Criteria preset: lb2.0, priboot (route deviation at 20 m) or bench2drive
    #[arg(long, default_value = "lb2.0")]
    pub criteria: String,
    /// Leave out routes whose town has no map in --maps (listed) instead of failing
    #[arg(long)]
    pub skip_missing_maps: bool,
    /// Write per-route replays here: <route_id>.png trajectory plot (and .gif with --gif)
    #[arg(long, value_name = "DIR")]
    pub replay: Option<PathBuf>,
    /// With --replay: also a GIF of the BEV (renders the BEV every 10 ticks)
    #[arg(long)]
    pub gif: bool,
    /// Also write one driving log (<route_id>.pdl) per route into this folder
    #[arg(long, value_name = "DIR")]
    pub log_dir: Option<PathBuf>,
    /// Write the per-scenario-type outcome table (Markdown) here
    #[arg(long, value_name = "FILE")]
    pub scenario_table: Option<PathBuf>,
}

pub fn run(a: EvalArgs) -> anyhow::Result<()> {
    evaluate_and_report(a).map(|_| ())
}

/// Runs the evaluation with a progress bar, prints what did not run and the score table.
pub fn evaluate_and_report(a: EvalArgs) -> anyhow::Result<priboot_sim::EvalOutput> {
    if priboot_agents::by_name(&a.agent).is_none() {
        anyhow::bail!(
            "unknown agent '{}' (available: {})",
            a.agent,
            priboot_agents::AGENT_NAMES.join(", ")
        );
    }
    let criteria = match a.criteria.as_str() {
        "lb2.0" => priboot_criteria::CriteriaConfig::LB20,
        "priboot" => priboot_criteria::CriteriaConfig::PRIBOOT,
        "bench2drive" => priboot_criteria::CriteriaConfig::BENCH2DRIVE,
        other => anyhow::bail!("unknown criteria preset '{other}' (lb2.0, priboot, bench2drive)"),
    };
    let file = priboot_routes::read_route_file(&a.routes)
        .with_context(|| format!("reading {}", a.routes.display()))?;
    let subset = a.routes_subset.as_deref().map(parse_subset).transpose()?;
    let jobs = a.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    let opts = EvalOptions {
        maps_dir: a.maps.clone(),
        jobs,
        repetitions: a.repetitions,
        subset,
        skip_missing_maps: a.skip_missing_maps,
        seed: a.seed,
        run: RunConfig {
            world: WorldConfig {
                vehicles: a.vehicles,
                walkers: a.walkers,
                ..WorldConfig::default()
            },
            criteria,
            ..RunConfig::default()
        },
        output: a.output.clone(),
        resume: a.resume,
        replay_dir: a.replay.clone(),
        replay_gif: a.gif,
        log_dir: a.log_dir.clone(),
    };
    if let Some(dir) = &a.log_dir {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating log folder {}", dir.display()))?;
    }
    let agent = a.agent.clone();
    let factory = move || priboot_agents::by_name(&agent).expect("checked above");
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} routes  {msg}  [{elapsed_precise}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (mut km, mut infractions) = (0.0, 0u64);
    let out = evaluate(&file, &opts, &factory, |done, finished, total| {
        km += done.km_driven;
        infractions += done.record.num_infractions;
        bar.set_length(total as u64);
        bar.set_position(finished as u64);
        bar.set_message(format!(
            "{km:.2} km, {infractions} infractions; last {}: {}",
            done.route_id, done.record.status
        ));
    })
    .with_context(|| format!("evaluating {}", a.routes.display()))?;
    bar.finish_and_clear();

    for (route, town) in &out.missing_maps {
        eprintln!(
            "left out {route}: no map for {town} in {}",
            a.maps.display()
        );
    }
    if out.resumed > 0 {
        eprintln!(
            "resumed: {} routes kept from {}",
            out.resumed,
            a.output.display()
        );
    }
    if !out.skipped_scenarios.is_empty() {
        eprintln!(
            "scenarios that did not act: {}",
            out.skipped_scenarios.len()
        );
        for (route, sk) in &out.skipped_scenarios {
            eprintln!(
                "  {route}: {} ({}): {}",
                sk.name, sk.scenario_type, sk.reason
            );
        }
    }
    if !out.scenarios.is_empty() {
        let table = priboot_sim::scenario_stats::table(out.scenarios.iter().map(|(_, r)| r));
        let (n, ok) = table
            .values()
            .fold((0, 0), |(n, ok), s| (n + s.triggered, ok + s.succeeded));
        eprintln!(
            "scenarios: {ok} of {n} triggered instances passed cleanly ({} types)",
            table.len()
        );
        if let Some(path) = &a.scenario_table {
            let source = format!("`{}`", a.routes.display());
            let md = priboot_sim::scenario_stats::markdown(&table, &a.agent, &source);
            std::fs::write(path, md).with_context(|| format!("writing {}", path.display()))?;
            eprintln!("scenario table written to {}", path.display());
        }
    }
    let (routes, global) = out.evaluation.score(ScoringRules::default());
    println!("{}", report::per_route_table(&routes).to_text());
    println!("{}", report::global_table(&a.agent, &global).to_text());
    println!("results written to {}", a.output.display());
    Ok(out)
}
