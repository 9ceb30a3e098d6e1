//! `priboot routes info`: one row per route with its dense length.

use super::plan::Maps;
use anyhow::Context;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use priboot_routes::{read_route_file, RoutePlanner};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Per route: id, town, scenario count, keypoints, dense points and dense length in metres
///
/// The dense route is planned as the Leaderboard does (CARLA's GlobalRoutePlanner at 1 m,
/// `interpolate_trajectory`), and the length is the one it records as `route_length`
/// (3 decimals, including its 0.5 m lift of the first point).
///
/// Towns without `<Town>.xodr` in --maps are not an error: their rows say "no map" (the
/// Leaderboard 2.0 files use Town12/Town13). The command fails (exit 2) when no route at all
/// could be planned, or when a route on an available map could not be planned; the table is
/// printed first either way.
#[derive(Args)]
#[command(verbatim_doc_comment)]
pub struct InfoArgs {
    /// Route file (Leaderboard 2.0 or Bench2Drive XML)
    pub routes: PathBuf,
    /// Folder holding <Town>.xodr for the towns the routes use
    #[arg(long)]
    pub maps: PathBuf,
    /// Output format
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Only these route ids (comma separated)
    #[arg(long, value_delimiter = ',', value_name = "IDS")]
    pub ids: Option<Vec<String>>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    Table,
    Csv,
}

struct Row {
    id: String,
    town: String,
    scenarios: usize,
    keypoints: usize,
    outcome: Outcome,
}

enum Outcome {
    Planned { points: usize, length_m: f64 },
    NoMap,
    Failed(String),
}

pub fn run(args: InfoArgs) -> anyhow::Result<()> {
    let file = read_route_file(&args.routes)?;
    let routes: Vec<_> = match &args.ids {
        None => file.routes.iter().collect(),
        Some(ids) => {
            for id in ids {
                if file.route(id).is_none() {
                    anyhow::bail!("{}: no route with id {id}", args.routes.display());
                }
            }
            file.routes.iter().filter(|r| ids.contains(&r.id)).collect()
        }
    };
    let mut maps = Maps::new(&args.maps)?;
    // Group by town so each map and planning graph is built once.
    let mut by_town: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, r) in routes.iter().enumerate() {
        by_town.entry(r.town.as_str()).or_default().push(i);
    }
    let bar = if routes.len() >= 10 {
        let b = ProgressBar::new(routes.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{spinner} {msg:10} [{bar:30}] {pos}/{len} routes")
                .context("progress bar template")?
                .progress_chars("=> "),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let mut outcomes: Vec<Option<Outcome>> = (0..routes.len()).map(|_| None).collect();
    for (town, idx) in &by_town {
        bar.set_message(town.to_string());
        maps.load(town)?;
        match maps.get(town) {
            None => {
                for &i in idx {
                    outcomes[i] = Some(Outcome::NoMap);
                }
            }
            Some(map) => {
                let planner = RoutePlanner::new(map);
                for &i in idx {
                    outcomes[i] = Some(match planner.plan(&routes[i].keypoints) {
                        Ok(d) => Outcome::Planned {
                            points: d.len(),
                            length_m: d.leaderboard_route_length_m(),
                        },
                        Err(e) => Outcome::Failed(e.to_string()),
                    });
                    bar.inc(1);
                }
            }
        }
        if maps.get(town).is_none() {
            bar.inc(idx.len() as u64);
        }
    }
    bar.finish_and_clear();
    let rows: Vec<Row> = routes
        .iter()
        .zip(outcomes)
        .map(|(r, o)| Row {
            id: r.id.clone(),
            town: r.town.clone(),
            scenarios: r.scenarios.len(),
            keypoints: r.keypoints.len(),
            outcome: o.unwrap_or(Outcome::NoMap),
        })
        .collect();
    match args.format {
        Format::Table => print_table(&rows),
        Format::Csv => print_csv(&rows),
    }
    let planned = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Planned { .. }))
        .count();
    let no_map: Vec<&str> = by_town
        .keys()
        .copied()
        .filter(|t| maps.get(t).is_none())
        .collect();
    if !no_map.is_empty() && planned > 0 {
        eprintln!(
            "note: no map in {} for {} (their routes are listed as \"no map\")",
            maps.dir().display(),
            no_map.join(", ")
        );
    }
    let failed: Vec<&Row> = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Failed(_)))
        .collect();
    if !failed.is_empty() {
        let ids: Vec<&str> = failed.iter().map(|r| r.id.as_str()).collect();
        anyhow::bail!(
            "{} route(s) could not be planned: {}",
            failed.len(),
            ids.join(", ")
        );
    }
    if planned == 0 && !rows.is_empty() {
        let missing: Vec<&str> = by_town.keys().copied().collect();
        anyhow::bail!(
            "no route could be planned: no map for {} in {} (expected <Town>.xodr files)",
            missing.join(", "),
            maps.dir().display()
        );
    }
    Ok(())
}

fn print_table(rows: &[Row]) {
    println!(
        "{:>8}  {:<10} {:>9} {:>9} {:>7} {:>11}  status",
        "route", "town", "scenarios", "keypoints", "points", "length_m"
    );
    let mut total = 0.0;
    for r in rows {
        let (points, length, status) = cells(r);
        if let Outcome::Planned { length_m, .. } = r.outcome {
            total += length_m;
        }
        println!(
            "{:>8}  {:<10} {:>9} {:>9} {:>7} {:>11}  {}",
            r.id, r.town, r.scenarios, r.keypoints, points, length, status
        );
    }
    let planned = rows
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Planned { .. }))
        .count();
    println!(
        "{planned} of {} routes planned, {total:.3} m in all",
        rows.len()
    );
}

fn cells(r: &Row) -> (String, String, String) {
    match &r.outcome {
        Outcome::Planned { points, length_m } => {
            (points.to_string(), format!("{length_m:.3}"), "ok".into())
        }
        Outcome::NoMap => (String::new(), String::new(), "no map".into()),
        Outcome::Failed(e) => (String::new(), String::new(), format!("error: {e}")),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn print_csv(rows: &[Row]) {
    println!("route_id,town,scenarios,keypoints,dense_points,route_length_m,status");
    for r in rows {
        let (points, length, status) = cells(r);
        println!(
            "{},{},{},{},{},{},{}",
            csv_field(&r.id),
            csv_field(&r.town),
            r.scenarios,
            r.keypoints,
            points,
            length,
            csv_field(&status)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::csv_field;

    #[test]
    fn csv_fields_are_quoted_only_when_needed() {
        assert_eq!(csv_field("Town01"), "Town01");
        assert_eq!(csv_field("error: a, b"), "\"error: a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
