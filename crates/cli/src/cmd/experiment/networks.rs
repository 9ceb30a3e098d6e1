//! The trained networks in closed loop (torch builds only): a checkpoint as the PRIBOOT
//! agent (the learner's `TorchPolicy`), driven over route files like `priboot eval`.

use crate::cmd::learned::TorchPolicy;
use anyhow::{bail, Context};
use priboot_agents::priboot::PribootAgent;
use priboot_scoring::{report, ScoringRules};
use priboot_sim::{evaluate as sim_evaluate, Agent, EvalOptions, RunConfig, WorldConfig};
use std::path::Path;

/// Opens a checkpoint as a policy on `device` with `threads` libtorch threads.
pub fn load(checkpoint: &Path, device: &str, threads: i32) -> anyhow::Result<TorchPolicy> {
    priboot_model::set_threads(threads);
    let device = priboot_model::parse_device(device)?;
    TorchPolicy::load(checkpoint, device)
}

/// Drives `routes` with the PRIBOOT agent on `checkpoint` (one route at a time: the network
/// takes the cores), writes the Leaderboard results JSON to `output`, resuming it if present;
/// per-route trajectory plots into `replay` when given.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    checkpoint: &Path,
    device: &str,
    routes: &Path,
    maps: &Path,
    output: &Path,
    vehicles: usize,
    walkers: usize,
    seed: u64,
    replay: Option<&Path>,
) -> anyhow::Result<()> {
    let dev = priboot_model::parse_device(device)?;
    // Checked once here, so the factory below only fails on a file changed meanwhile.
    TorchPolicy::load(checkpoint, dev)?;
    let file = priboot_routes::read_route_file(routes)
        .with_context(|| format!("reading {}", routes.display()))?;
    let opts = EvalOptions {
        maps_dir: maps.to_path_buf(),
        jobs: 1,
        repetitions: 1,
        subset: None,
        skip_missing_maps: false,
        seed,
        run: RunConfig {
            world: WorldConfig {
                vehicles,
                walkers,
                ..WorldConfig::default()
            },
            criteria: priboot_criteria::CriteriaConfig::LB20,
            ..RunConfig::default()
        },
        output: output.to_path_buf(),
        resume: output.exists(),
        replay_dir: replay.map(Path::to_path_buf),
        replay_gif: false,
        log_dir: None,
    };
    let ckpt = checkpoint.to_path_buf();
    let factory = move || -> Box<dyn Agent> {
        let policy = TorchPolicy::load(&ckpt, dev).expect("the checkpoint loaded a moment ago");
        Box::new(PribootAgent::new(policy))
    };
    let out = sim_evaluate(&file, &opts, &factory, |done, finished, total| {
        eprintln!(
            "  {finished}/{total} {}: {} ({:.2} km)",
            done.route_id, done.record.status, done.km_driven
        );
    })
    .with_context(|| format!("evaluating {}", routes.display()))?;
    if !out.missing_maps.is_empty() {
        bail!("no map for {:?} in {}", out.missing_maps, maps.display());
    }
    let (_, global) = out.evaluation.score(ScoringRules::default());
    println!("{}", report::global_table("priboot", &global).to_text());
    Ok(())
}
