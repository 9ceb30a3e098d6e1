//! `priboot demo`: the embedded default end to end, on a fresh machine with no CARLA files.

use super::{eval, map, routes};
use anyhow::Context;
use clap::{Args, Parser};
use priboot_scoring::{load_results, merge, report, ScoringRules};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs the embedded default end to end: generates the default town, renders it, generates
/// routes on it, drives them with the `autopilot` baseline in the closed-loop simulator under
/// the Leaderboard 2.0 criteria, prints the score table (DS, IRS, RC, IP, per-km infractions)
/// and writes a Markdown report with the pictures into the output folder.
///
/// Everything is seeded: the same options give the same town, routes and scores.
/// (The PRIBOOT network's part of the demo comes with the training issue.)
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
}

#[derive(clap::Parser)]
struct EvalCommand {
    #[command(flatten)]
    args: eval::EvalArgs,
}

fn step(n: usize, what: &str) {
    println!("\n[{n}/5] {what}");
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

    step(5, "writing the report");
    let report_path = out.join("report.md");
    std::fs::write(&report_path, report_markdown(&a, &results, &replay)?)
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

fn report_markdown(a: &DemoArgs, results: &Path, replay: &Path) -> anyhow::Result<String> {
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
        "Command: `priboot demo --size {} --seed {} --routes {} --route-length {}`\n",
        a.size, a.seed, a.routes, a.route_length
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
    Ok(md)
}
