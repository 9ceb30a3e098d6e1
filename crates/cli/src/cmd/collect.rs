//! `priboot collect`: drive route files with a demonstrator and keep a driving log of every
//! route (the training data), plus the routes' Leaderboard results.
use super::eval::{evaluate_and_report, EvalArgs};
use clap::Args;
use priboot_sim::WorldConfig;
use std::path::PathBuf;
use std::time::Instant;

/// Drives every route of a route file with an agent (default: the privileged `expert`) in the
/// simulator, scenarios acting, and writes one driving log per route (`<route_id>.pdl`, 20 Hz:
/// the world snapshot the BEV needs, ego control, measurements, infractions, scenario starts
/// and ends) into the output folder, beside `results.json` (the Leaderboard's layout).
#[derive(Args)]
pub struct CollectArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    #[arg(long)]
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for the routes' towns
    #[arg(long)]
    pub maps: PathBuf,
    /// Agent that drives (see `priboot eval --help` for the list)
    #[arg(long, default_value = "expert")]
    pub agent: String,
    /// Output folder: one .pdl per route and results.json
    #[arg(short, long)]
    pub output: PathBuf,
    /// Route ids to run, e.g. 0-9,12 (default: all)
    #[arg(long, value_name = "IDS")]
    pub routes_subset: Option<String>,
    /// Routes driven in parallel (default: the number of cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Base seed of the worlds
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Background vehicles kept around the ego
    #[arg(long, default_value_t = WorldConfig::default().vehicles)]
    pub vehicles: usize,
    /// Pedestrians kept around the ego
    #[arg(long, default_value_t = WorldConfig::default().walkers)]
    pub walkers: usize,
    /// Leave out routes whose town has no map in --maps (listed) instead of failing
    #[arg(long)]
    pub skip_missing_maps: bool,
    /// Keep the routes already in the output's results.json and drive only the rest
    #[arg(long)]
    pub resume: bool,
}

pub fn run(a: CollectArgs) -> anyhow::Result<()> {
    let started = Instant::now();
    let eval = EvalArgs {
        routes: a.routes,
        maps: a.maps,
        agent: a.agent,
        output: a.output.join("results.json"),
        resume: a.resume,
        routes_subset: a.routes_subset,
        repetitions: 1,
        jobs: a.jobs,
        seed: a.seed,
        vehicles: a.vehicles,
        walkers: a.walkers,
        criteria: "lb2.0".into(),
        skip_missing_maps: a.skip_missing_maps,
        replay: None,
        gif: false,
        log_dir: Some(a.output.clone()),
        scenario_table: None,
    };
    let out = evaluate_and_report(eval)?;
    let (mut frames, mut bytes, mut logs) = (0u64, 0u64, 0usize);
    let mut failed = Vec::new();
    let km: f64 = out
        .results
        .checkpoint
        .records
        .iter()
        .map(|r| r.meta.route_length / 1000.0 * r.scores.score_route / 100.0)
        .sum();
    for done in &out.logs {
        match done {
            Ok(l) => {
                logs += 1;
                frames += l.frames;
                bytes += l.bytes;
            }
            Err(e) => failed.push(e.clone()),
        }
    }
    for e in &failed {
        eprintln!("log not written: {e}");
    }
    let secs = started.elapsed().as_secs_f64();
    println!(
        "collected {logs} logs in {}: {frames} frames ({:.1} h of driving at 20 Hz), {km:.2} km driven, {:.1} MB ({:.0} bytes/frame), {secs:.0} s wall",
        a.output.display(),
        frames as f64 / 20.0 / 3600.0,
        bytes as f64 / 1e6,
        if frames > 0 { bytes as f64 / frames as f64 } else { 0.0 },
    );
    if !failed.is_empty() {
        anyhow::bail!("{} of the logs could not be written", failed.len());
    }
    Ok(())
}
