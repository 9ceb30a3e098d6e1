//! `priboot routes merge`: several route files as one (e.g. per-town generated routes into
//! one training file for `priboot collect`).

use anyhow::Context;
use clap::Args;
use priboot_routes::{read_route_file, write_route_file, RouteFile};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Writes the routes of every FILE, in order, into one Leaderboard 2.0 route file. Route ids
/// must be unique across the files (generate them with distinct --first-id).
#[derive(Args)]
pub struct MergeArgs {
    /// Route files to merge
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Route file to write
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: MergeArgs) -> anyhow::Result<()> {
    let mut merged = RouteFile { routes: Vec::new() };
    let mut seen: BTreeMap<String, PathBuf> = BTreeMap::new();
    for f in &a.files {
        let file = read_route_file(f).with_context(|| format!("reading {}", f.display()))?;
        for r in file.routes {
            if let Some(first) = seen.get(&r.id) {
                anyhow::bail!(
                    "route id {:?} is in both {} and {} (use distinct --first-id when generating)",
                    r.id,
                    first.display(),
                    f.display()
                );
            }
            seen.insert(r.id.clone(), f.clone());
            merged.routes.push(r);
        }
    }
    std::fs::write(&a.output, write_route_file(&merged))
        .with_context(|| format!("writing {}", a.output.display()))?;
    let scenarios: usize = merged.routes.iter().map(|r| r.scenarios.len()).sum();
    println!(
        "wrote {} routes ({scenarios} scenarios) from {} files to {}",
        merged.routes.len(),
        a.files.len(),
        a.output.display()
    );
    Ok(())
}
