//! `priboot demo`: the embedded default end to end, on a fresh machine with no CARLA files.

#[cfg(feature = "torch")]
#[path = "demo_priboot.rs"]
mod priboot;

use super::{eval, map, routes};
use anyhow::Context;
use clap::{Args, Parser};
#[cfg(feature = "torch")]
use priboot::PribootPart;
use priboot_scoring::{load_results, merge, report, ScoringRules};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs the embedded default end to end: generates the default town, renders it, generates
/// routes on it, drives them with the `autopilot` baseline in the closed-loop simulator under
/// the Leaderboard 2.0 criteria, prints the score table (DS, IRS, RC, IP, per-km infractions)
/// and writes a Markdown report with the pictures into the output folder.
///
/// Built with `--features torch` it then drives the first demo route(s) with the PRIBOOT
/// agent on the checkpoint shipped in `assets/demo-model` (EfficientNet-Lite0, trained by
/// `priboot experiment paper --scale small`; its README says how), adds its row to the
/// table and writes a replay GIF with the agent's debug overlay. With `--train` (or when
/// that checkpoint is missing) it instead collects expert demonstrations on short training
/// routes of the same town and trains a small model for a few epochs on the CPU first.
///
/// Everything is seeded: the same options give the same town, routes and scores.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct DemoArgs {
    /// Output folder (created)
    #[arg(short, long, default_value = "out/demo")]
    pub output: PathBuf,
    /// Side of the generated town
    #[arg(long, default_value = "2km")]
    pub size: String,
    /// Seed of the town, the routes and the traffic
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Number of routes to drive
    #[arg(long, default_value_t = 4)]
    pub routes: usize,
    /// Length of each route
    #[arg(long, default_value = "1km")]
    pub route_length: String,
    /// Routes driven in parallel (default: the number of cores)
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Skip the BEV replay GIFs (faster)
    #[arg(long)]
    pub no_gif: bool,
    /// Torch build: expert training routes (short: a training step costs ~0.15 s per
    /// sample on two cores)
    #[arg(long, default_value_t = 4)]
    pub train_routes: usize,
    /// Torch build: length of each training route
    #[arg(long, default_value = "100m")]
    pub train_route_length: String,
    /// Torch build: training epochs
    #[arg(long, default_value_t = 2)]
    pub train_epochs: u64,
    /// Torch build: demo routes PRIBOOT drives (the first ones)
    #[arg(long, default_value_t = 1)]
    pub priboot_routes: usize,
    /// Torch build: PRIBOOT's routes end after this many simulated seconds
    #[arg(long, default_value_t = 120.0)]
    pub priboot_max_s: f64,
    /// Torch build: Lite0 ImageNet weights (default: $PRIBOOT_LITE0_WEIGHTS, which
    /// `source <(scripts/setup_torch.sh --env)` sets); without them from scratch
    #[arg(long)]
    pub backbone_weights: Option<PathBuf>,
    /// Torch build: drive this PRIBOOT checkpoint (default: the shipped assets/demo-model)
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Torch build: collect demonstrations and train a small model here (tens of minutes on
    /// two cores) instead of driving the shipped checkpoint
    #[arg(long, conflicts_with = "checkpoint")]
    pub train: bool,
}

/// The torch-free build has no PRIBOOT part.
#[cfg(not(feature = "torch"))]
pub struct PribootPart;

#[derive(clap::Parser)]
struct EvalCommand {
    #[command(flatten)]
    args: eval::EvalArgs,
}

/// Steps of the demo: five, and one more for PRIBOOT in torch builds.
const STEPS: usize = if cfg!(feature = "torch") { 6 } else { 5 };

fn step(n: usize, what: &str) {
    println!("\n[{n}/{STEPS}] {what}");
}

pub fn run(a: DemoArgs) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let out = &a.output;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let town = out.join("town.xodr");
    let town_png = out.join("town.png");
    let route_file = out.join("routes.xml");
    let results = out.join("results_autopilot.json");
    let replay = out.join("replay");

    step(1, "generating the default town");
    map::generate::run(map::generate::GenerateArgs {
        size: a.size.clone(),
        seed: a.seed,
        output: town.clone(),
    })?;

    step(2, "rendering it");
    map::render::run(map::render::RenderArgs {
        file: town.clone(),
        output: town_png.clone(),
        size: 2048,
    })?;

    step(3, "generating routes on it");
    routes::generate::run(routes::generate::GenerateArgs {
        map: town.clone(),
        count: a.routes,
        length: a.route_length.clone(),
        seed: a.seed,
        spacing: 80.0,
        first_id: 0,
        scenarios: false,
        scenario_gap: "150-400".into(),
        scenario_types: None,
        output: route_file.clone(),
    })?;

    step(
        4,
        "driving them with the autopilot baseline (Leaderboard 2.0 criteria)",
    );
    let mut argv: Vec<String> = vec!["eval".into()];
    let mut push = |k: &str, v: &Path| {
        argv.push(k.into());
        argv.push(v.display().to_string());
    };
    push("--routes", &route_file);
    push("--maps", out);
    push("--output", &results);
    push("--replay", &replay);
    argv.extend(["--seed".into(), a.seed.to_string()]);
    if let Some(j) = a.jobs {
        argv.extend(["--jobs".into(), j.to_string()]);
    }
    if !a.no_gif {
        argv.push("--gif".into());
    }
    // Through clap, so the demo drives with exactly `priboot eval`'s defaults.
    let parsed = EvalCommand::try_parse_from(argv).context("building the eval arguments")?;
    eval::run(parsed.args)?;

    #[cfg(feature = "torch")]
    let pri = {
        step(
            5,
            "PRIBOOT: the agent on a trained Lite0 checkpoint, driving",
        );
        Some(priboot::run(&a, out, &town, &route_file)?)
    };
    #[cfg(not(feature = "torch"))]
    let pri: Option<PribootPart> = None;

    step(STEPS, "writing the report");
    let report_path = out.join("report.md");
    std::fs::write(
        &report_path,
        report_markdown(&a, &results, &replay, pri.as_ref())?,
    )
    .with_context(|| format!("writing {}", report_path.display()))?;
    println!(
        "\ndemo done in {:.0} s: {} (town {}, routes {}, results {}, replays {})",
        t0.elapsed().as_secs_f64(),
        report_path.display(),
        town_png.display(),
        route_file.display(),
        results.display(),
        replay.display()
    );
    Ok(())
}

fn report_markdown(
    a: &DemoArgs,
    results: &Path,
    replay: &Path,
    pri: Option<&PribootPart>,
) -> anyhow::Result<String> {
    let eval = merge(vec![load_results(results)?], false)?;
    let (routes, global) = eval.score(ScoringRules::default());
    let mut md = String::new();
    let _ = writeln!(md, "# priboot demo\n");
    let _ = writeln!(
        md,
        "Generated town: {} side, seed {} (`town.xodr`); {} routes of {} (`routes.xml`), driven by \
         `autopilot` (CARLA's BasicAgent at 30 km/h, the paper's baseline) in priboot's simulator \
         and judged with the Leaderboard 2.0 criteria and penalties.\n",
        a.size, a.seed, a.routes, a.route_length
    );
    let _ = writeln!(
        md,
        "Command: `priboot demo --size {} --seed {} --routes {} --route-length {}{}`{}\n",
        a.size,
        a.seed,
        a.routes,
        a.route_length,
        if a.no_gif { " --no-gif" } else { "" },
        if cfg!(feature = "torch") {
            format!(
                " (torch build; PRIBOOT options: `{}--train-routes {} --train-route-length {} \
                 --train-epochs {} --priboot-routes {} --priboot-max-s {}`{})",
                if a.train { "--train " } else { "" },
                a.train_routes,
                a.train_route_length,
                a.train_epochs,
                a.priboot_routes,
                a.priboot_max_s,
                a.backbone_weights
                    .as_ref()
                    .or(a.checkpoint.as_ref())
                    .map(|w| format!(", `{}`", w.display()))
                    .unwrap_or_default()
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(md, "![town](town.png)\n\n## Scores\n");
    md.push_str(&report::global_table("autopilot", &global).to_markdown());
    let _ = writeln!(
        md,
        "\nPer km driven ({:.3} km); O.R in km driven outside the route lanes. DS, RC in %, IRS with λ = 4.\n\n## Routes\n",
        global.km_driven
    );
    md.push_str(&report::per_route_table(&routes).to_markdown());
    let _ = writeln!(md, "\n## Replays\n");
    for r in &routes {
        let png = replay.join(format!("{}.png", r.route_id));
        if png.exists() {
            let _ = writeln!(md, "- {}: ![{0}](replay/{0}.png)", r.route_id);
        }
        let gif = replay.join(format!("{}.gif", r.route_id));
        if gif.exists() {
            let _ = writeln!(
                md,
                "  BEV replay: [replay/{0}.gif](replay/{0}.gif)",
                r.route_id
            );
        }
    }
    match pri {
        #[cfg(feature = "torch")]
        Some(p) => priboot_section(&mut md, a, &eval, p)?,
        _ => {
            let _ = writeln!(
                md,
                "\n## PRIBOOT\n\nNot in this build: the PRIBOOT part (demonstrations, a small model \
                 trained on the CPU, driving, replay with the agent's overlay) needs libtorch. Set \
                 it up once with `.ci/torch_tests.sh` (or `scripts/setup_torch.sh`), then run \
                 `source <(scripts/setup_torch.sh --env) && cargo run --release -p priboot-cli \
                 --features torch -- demo` (the env: `LIBTORCH_USE_PYTORCH=1`, the torch venv on \
                 `PATH` and its `torch/lib` on `LD_LIBRARY_PATH`)."
            );
        }
    }
    Ok(md)
}

/// Autopilot's records of the routes PRIBOOT drove, scored alone (same routes, same seeds).
#[cfg(feature = "torch")]
fn same_routes(eval: &priboot_scoring::Evaluation, ids: &[String]) -> priboot_scoring::Evaluation {
    let mut e = eval.clone();
    e.records.retain(|r| {
        ids.iter()
            .any(|id| r.route_id.starts_with(&format!("RouteScenario_{id}_")))
    });
    e.planned_routes = e.records.len() as u64;
    e
}

#[cfg(feature = "torch")]
fn priboot_section(
    md: &mut String,
    a: &DemoArgs,
    autopilot: &priboot_scoring::Evaluation,
    p: &PribootPart,
) -> anyhow::Result<()> {
    let pe = merge(vec![load_results(&p.results)?], false)?;
    let (routes, global) = pe.score(ScoringRules::default());
    let (_, ap) = same_routes(autopilot, &p.route_ids).score(ScoringRules::default());
    let mut table = report::global_table("autopilot (same routes, no time cap)", &ap);
    table
        .rows
        .extend(report::global_table("priboot", &global).rows);
    let _ = writeln!(md, "\n## PRIBOOT\n");
    if let Some(c) = &p.checkpoint_note {
        let _ = writeln!(
            md,
            "The PRIBOOT agent on {c} (no demonstrations or training in this run) drove demo \
             route(s) {}, each stopped after {:.0} simulated seconds.\n",
            p.route_ids.join(", "),
            a.priboot_max_s
        );
    } else {
        let _ = writeln!(
        md,
        "Expert demonstrations on {} training routes of {} in the same town (`train_routes.xml`, \
         `data/`; short, because a training step costs ~0.15 s per sample on two cores), {}; \
         EfficientNet-Lite0 PRIBOOT {} trained for {} epochs on the CPU (`train/`, config \
         `train_config.json`, curves `train/curves.png`); the agent (controllers, safety \
         heuristic, red-light override) on the best checkpoint drove demo route(s) {}, each \
         stopped after {:.0} simulated seconds.\n",
        a.train_routes,
        a.train_route_length,
        p.train_samples,
        match &p.weights {
            Some(w) => format!("from ImageNet weights ({})", w.display()),
            None => "from scratch (no Lite0 weights found: PRIBOOT_LITE0_WEIGHTS)".to_string(),
        },
        a.train_epochs,
        p.route_ids.join(", "),
        a.priboot_max_s
    );
    }
    let _ = writeln!(
        md,
        "**Read these numbers for what they are**: a network trained for minutes on the CPU \
         on a few kilometres of driving at most is not a good driver, and a route cut at {:.0} s cannot \
         reach a high route completion. This part shows the pipeline end to end (train, \
         drive, score, replay); the paper's comparison is `priboot experiment paper`.\n",
        a.priboot_max_s
    );
    md.push_str(&table.to_markdown());
    let _ = writeln!(md, "\n");
    md.push_str(&report::per_route_table(&routes).to_markdown());
    let _ = writeln!(md, "\nWall time per stage:\n");
    for (stage, s) in &p.seconds {
        let _ = writeln!(md, "- {stage}: {s:.0} s");
    }
    let _ = writeln!(md, "\nReplays:\n");
    for r in &routes {
        let png = format!("replay_priboot/{}.png", r.route_id);
        if a.output.join(&png).exists() {
            let _ = writeln!(md, "- {}: ![{0}]({png})", r.route_id);
        }
    }
    if let Some(g) = &p.gif {
        let rel = g.strip_prefix(&a.output).unwrap_or(g);
        let _ = writeln!(
            md,
            "- BEV replay with the agent's debug overlay: [{0}]({0}) (white: the network's \
             waypoints, cyan: the followed ones when creeping, yellow: the aim point; the bar \
             along the top is the desired speed, full width 10 m/s, coloured by the rule that \
             fired: green drive, blue PID brake, orange slow-down, magenta/pink/brown \
             emergency stop for a vehicle/pedestrian/construction, red/yellow light, cyan \
             creep, white policy error)",
            rel.display()
        );
    }
    Ok(())
}
