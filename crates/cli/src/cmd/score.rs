//! `priboot score`: the Leaderboard 2.0 scores, IRS and per-km infractions of results files.

use anyhow::Context;
use clap::Args;
use priboot_scoring::report::{self, OutputFormat};
use priboot_scoring::{load_results, merge, PenaltyPreset, ScoringRules};
use std::path::PathBuf;

/// Scores Leaderboard results JSON: DS, IRS, RC, IP, then infractions per km driven.
///
/// Every route's infraction penalty is recomputed from its infraction messages under the chosen
/// penalty rules, and aggregated exactly as the Leaderboard's statistics manager does (means over
/// the planned routes, sample standard deviations, per-km rates with km = Σ length × RC / 100;
/// O.R is the total km driven outside the route lanes, as the Leaderboard reports it).
///
/// IRS = RC · Π exp(−λ · (n_i / L) · (1 − p_i)) per route, with L the route length in km, one
/// factor per event with that event's own penalty; route-ending events have no factor; the
/// global IRS is the mean over planned routes.
///
/// Several files are shards of one evaluation: their records are merged and sorted by route id
/// like the Leaderboard's merge tool.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct ScoreArgs {
    /// Results JSON files written by the Leaderboard (or Bench2Drive, or `priboot eval`)
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,

    /// Output format
    #[arg(long, default_value = "table", value_parser = parse_format)]
    pub format: OutputFormat,

    /// Penalty rules: lb2.0, bench2drive (LB2.0 without the min-speed penalty), lb2.1, or
    /// auto (bench2drive for files in Bench2Drive's layout, else lb2.0)
    #[arg(long, default_value = "auto", value_name = "PRESET")]
    pub penalties: String,

    /// IRS weight λ
    #[arg(long, default_value_t = priboot_scoring::DEFAULT_LAMBDA)]
    pub lambda: f64,

    /// Also list every route
    #[arg(long)]
    pub per_route: bool,

    /// Keep the first record of a route id that appears in several files instead of failing
    #[arg(long)]
    pub dedupe: bool,

    /// Number of routes the evaluation planned (default: the files' `progress`, or the record
    /// count); unfinished routes count as zero in the means
    #[arg(long, value_name = "N")]
    pub planned: Option<u64>,

    /// Write the merged, rescored results in the Leaderboard's JSON layout to this file
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

fn parse_format(s: &str) -> Result<OutputFormat, String> {
    s.parse()
}

pub fn run(args: ScoreArgs) -> anyhow::Result<()> {
    if !args.lambda.is_finite() || args.lambda < 0.0 {
        anyhow::bail!("--lambda must be a finite number >= 0, got {}", args.lambda);
    }
    let loaded = args
        .files
        .iter()
        .map(|f| load_results(f))
        .collect::<Result<Vec<_>, _>>()?;
    let mut eval = merge(loaded, args.dedupe)?;
    if let Some(n) = args.planned {
        if n < eval.records.len() as u64 {
            anyhow::bail!(
                "--planned {n} is fewer than the {} records in the files",
                eval.records.len()
            );
        }
        eval.planned_routes = n;
    }
    let (preset, how) = match args.penalties.as_str() {
        "auto" => (eval.detected_preset(), " (auto)"),
        name => (
            name.parse::<PenaltyPreset>().map_err(anyhow::Error::msg)?,
            "",
        ),
    };
    let rules = ScoringRules {
        preset,
        lambda: args.lambda,
    };
    let (routes, global) = eval.score(rules);

    if let Some(out) = &args.output {
        priboot_scoring::write_results(out, &eval.to_results_file(rules))
            .with_context(|| format!("writing {}", out.display()))?;
    }

    let label = "all routes";
    match args.format {
        OutputFormat::Json => print!("{}", report::to_json(&global, &routes, args.per_route)),
        OutputFormat::Csv => {
            print!("{}", report::global_table(label, &global).to_csv());
            if args.per_route {
                println!();
                print!("{}", report::per_route_table(&routes).to_csv());
            }
        }
        OutputFormat::Table | OutputFormat::Markdown => {
            let md = args.format == OutputFormat::Markdown;
            let names: Vec<String> = eval
                .files
                .iter()
                .zip(&eval.layouts)
                .map(|(f, l)| format!("{} [{}]", f.display(), l.name()))
                .collect();
            println!(
                "{} routes scored ({} planned) from {}",
                routes.len(),
                global.planned_routes,
                names.join(", ")
            );
            println!(
                "penalties: {}{how}; IRS lambda = {}; {:.3} km driven; status {}",
                preset, args.lambda, global.km_driven, global.status
            );
            if eval.duplicates_dropped > 0 {
                println!(
                    "dropped {} duplicate route records (--dedupe)",
                    eval.duplicates_dropped
                );
            }
            println!();
            let table = report::global_table(label, &global);
            print!(
                "{}",
                if md {
                    table.to_markdown()
                } else {
                    table.to_text()
                }
            );
            println!("(per km driven; O.R in km driven outside the route lanes)");
            if args.per_route {
                println!();
                let t = report::per_route_table(&routes);
                print!("{}", if md { t.to_markdown() } else { t.to_text() });
            }
            if global.penalty_mismatches > 0 {
                println!(
                    "\nnote: {} of {} routes recorded an infraction penalty that the {} rules do not \
                     reproduce (the file was scored with other rules); their IP is recomputed.",
                    global.penalty_mismatches,
                    routes.len(),
                    preset
                );
            }
        }
    }
    Ok(())
}
