//! The experiment's Markdown report: the paper's score tables per agent and town, the
//! DS/IRS figure, the validation-loss curves, the run-time table, and every step's command.

use super::figures;
use super::plan::Plan;
use super::steps::{Outcome, StepRecord};
use super::timing::Timing;
use anyhow::Context;
use priboot_scoring::report::{global_table, Table};
use priboot_scoring::{load_results, merge, ScoringRules};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One agent's evaluation: its results file per held-out town, or why there is none.
pub struct AgentResults {
    pub label: String,
    pub files: Vec<(String, PathBuf)>,
    pub missing: Option<String>,
}

/// DS / IRS of an agent over all held-out towns (for the bar chart).
pub struct Overall {
    pub label: String,
    pub ds: f64,
    pub irs: f64,
}

/// The paper's table with an agent and a town column; a row per (agent, town) and one per
/// agent over all its towns.
pub fn score_table(agents: &[AgentResults], out: &Path) -> anyhow::Result<(Table, Vec<Overall>)> {
    let mut table = Table::default();
    let mut overall = Vec::new();
    let rules = ScoringRules::default();
    for a in agents {
        if a.missing.is_some() {
            continue;
        }
        let mut loaded = Vec::new();
        for (town, file) in &a.files {
            let l = load_results(file).with_context(|| format!("scoring {}", file.display()))?;
            let (_, g) = merge(vec![l.clone()], false)?.score(rules);
            push_row(&mut table, &a.label, town, &global_table(&a.label, &g));
            loaded.push(l);
        }
        if loaded.is_empty() {
            continue;
        }
        let (_, g) = merge(loaded, false)
            .with_context(|| format!("merging the results of {}", a.label))?
            .score(rules);
        push_row(&mut table, &a.label, "all", &global_table(&a.label, &g));
        overall.push(Overall {
            label: a.label.clone(),
            ds: g.driving_score.mean,
            irs: g.infraction_rate_score.mean,
        });
    }
    let _ = out;
    Ok((table, overall))
}

fn push_row(table: &mut Table, agent: &str, town: &str, g: &Table) {
    if table.headers.is_empty() {
        table.headers = vec!["agent".into(), "town".into()];
        table.headers.extend(g.headers.iter().skip(1).cloned());
    }
    let mut row = vec![agent.to_string(), town.to_string()];
    row.extend(g.rows[0].iter().skip(1).cloned());
    table.rows.push(row);
}

/// `(epoch, val_loss)` of a training run's `curves.csv`.
pub fn read_val_curve(csv: &Path) -> anyhow::Result<Vec<(f64, f64)>> {
    let text =
        std::fs::read_to_string(csv).with_context(|| format!("reading {}", csv.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .with_context(|| format!("{}: no column {name}", csv.display()))
    };
    let (ie, iv) = (col("epoch")?, col("val_loss")?);
    let mut out = Vec::new();
    for (n, l) in lines.enumerate() {
        let cells: Vec<&str> = l.split(',').collect();
        let num = |i: usize| -> anyhow::Result<f64> {
            cells
                .get(i)
                .and_then(|c| c.trim().parse().ok())
                .with_context(|| {
                    format!(
                        "{}: line {}: not a number in column {i}",
                        csv.display(),
                        n + 2
                    )
                })
        };
        out.push((num(ie)?, num(iv)?));
    }
    Ok(out)
}

/// Everything the report is drawn from.
pub struct ReportInput<'a> {
    pub plan: &'a Plan,
    pub command: String,
    pub out: &'a Path,
    pub steps: &'a [StepRecord],
    /// Why the networks were not trained (a build without torch), if so.
    pub no_networks: Option<String>,
    pub agents: Vec<AgentResults>,
    /// (variant label, curves.csv) of the training runs that exist.
    pub curves: Vec<(String, PathBuf)>,
    pub timing: Option<Timing>,
    pub total_seconds: f64,
}

/// Writes `report.md` and its figures into `out` and returns the Markdown.
pub fn write(r: &ReportInput<'_>) -> anyhow::Result<String> {
    let fig_dir = r.out.join("figures");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let p = r.plan;
    let mut md = String::new();
    let _ = writeln!(md, "# PRIBOOT experiment ({} scale)\n", p.scale.name());
    let _ = writeln!(md, "Command: `{}`\n", r.command);
    let _ = writeln!(
        md,
        "Every number below comes from a results or curves file in this folder; the step that \
         wrote it and its command are listed under *Steps*. Rescore any results file with \
         `priboot score FILE`.\n"
    );
    if let Some(why) = &r.no_networks {
        let _ = writeln!(
            md,
            "**The networks were not trained and not evaluated:** {why}\n"
        );
    }
    let _ = writeln!(md, "## Setup\n");
    let names = |t: &[super::plan::Town]| {
        t.iter()
            .map(|t| match &t.generated {
                Some((size, seed)) => format!("{} (generated, {size}, seed {seed})", t.name),
                None => t.name.clone(),
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        md,
        "| | towns | routes per town | route length | scenarios |"
    );
    let _ = writeln!(md, "|---|---|---:|---:|---|");
    for (what, towns, spec) in [
        (
            "training (expert demonstrations)",
            &p.train_towns,
            &p.train_routes,
        ),
        ("validation (held-out towns)", &p.val_towns, &p.val_routes),
    ] {
        let _ = writeln!(
            md,
            "| {what} | {} | {} | {} | {} |",
            names(towns),
            spec.per_town,
            spec.length,
            if spec.scenarios {
                "LB2.0 types placed along the routes"
            } else {
                "none"
            }
        );
    }
    let t = &p.training;
    let _ = writeln!(
        md,
        "\nTraffic: {} background vehicles and {} pedestrians around the ego. Training: {}, \
         at most {} epoch(s) (patience {}), batch {}{}, {} of the training routes held out for the \
         validation loss, device {}; the rest of the original recipe (Adam 1e-4, weight decay \
         1e-7, clip 100, weighted L1 + 0.05 speed) as `priboot train`'s defaults.\n",
        p.vehicles,
        p.walkers,
        t.backbone,
        t.epochs,
        t.patience,
        t.batch_size,
        if t.micro_batch > 0 {
            format!(" (micro-batches of {})", t.micro_batch)
        } else {
            String::new()
        },
        t.val_fraction,
        t.device
    );

    let _ = writeln!(md, "## Driving scores on the validation routes\n");
    let (table, overall) = score_table(&r.agents, r.out)?;
    if table.rows.is_empty() {
        let _ = writeln!(md, "No agent was evaluated.\n");
    } else {
        md.push_str(&table.to_markdown());
        let _ = writeln!(
            md,
            "\nDS, RC in %, IRS with λ = 4, IP a factor; the infraction columns per km driven \
             (O.R in km driven outside the route lanes), as `priboot score` prints them. \
             `all` is the agent over every held-out town.\n"
        );
    }
    for a in &r.agents {
        if let Some(why) = &a.missing {
            let _ = writeln!(md, "- {}: not evaluated: {why}", a.label);
        } else {
            let files: Vec<String> = a
                .files
                .iter()
                .map(|(_, f)| format!("`{}`", rel(r.out, f)))
                .collect();
            let _ = writeln!(md, "- {}: {}", a.label, files.join(", "));
        }
    }
    if !overall.is_empty() {
        let bars: Vec<(String, f64, f64)> = overall
            .iter()
            .map(|o| (o.label.clone(), o.ds, o.irs))
            .collect();
        figures::ds_irs(&bars, &fig_dir.join("ds_irs.png"))?;
        let _ = writeln!(
            md,
            "\n![DS and IRS per agent](figures/ds_irs.png)\n\nDS ({}) and IRS ({}) over all held-out \
             towns, axis 0–100, agents left to right: {}.\n",
            figures::COLORS[0].0,
            figures::COLORS[1].0,
            overall
                .iter()
                .map(|o| format!("{} (DS {:.2}, IRS {:.2})", o.label, o.ds, o.irs))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }

    let _ = writeln!(md, "## Validation loss\n");
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    let mut legend = Vec::new();
    for (label, csv) in &r.curves {
        let c = read_val_curve(csv)?;
        let best = c
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|&(e, v)| format!("best {v:.5} at epoch {e}"))
            .unwrap_or_else(|| "no epoch".into());
        legend.push(format!(
            "{}: {label} ({} epochs, {best}; `{}`)",
            figures::COLORS[legend.len() % figures::COLORS.len()].0,
            c.len(),
            rel(r.out, csv)
        ));
        curves.push((label.clone(), c));
    }
    if curves.is_empty() {
        let _ = writeln!(md, "No training run: no curves.\n");
    } else {
        let (lo, hi) = figures::val_loss(&curves, &fig_dir.join("val_loss.png"))?;
        let _ = writeln!(
            md,
            "![validation loss per epoch](figures/val_loss.png)\n\nValidation loss per epoch, y from \
             {lo:.4} to {hi:.4}:\n"
        );
        for l in legend {
            let _ = writeln!(md, "- {l}");
        }
        md.push('\n');
    }

    let _ = writeln!(md, "## Run time per agent step\n");
    match &r.timing {
        Some(t) => md.push_str(&t.markdown()),
        None => {
            let _ = writeln!(md, "Not measured (no validation log to time on).\n");
        }
    }

    let _ = writeln!(md, "## Steps\n");
    let _ = writeln!(md, "| step | command | wall s | this run |");
    let _ = writeln!(md, "|---|---|---:|---|");
    for s in r.steps {
        let (secs, how) = match &s.outcome {
            Outcome::Ran => (s.seconds, "ran".to_string()),
            Outcome::Kept => (s.seconds, "kept from an earlier run".to_string()),
            Outcome::NotRun(why) => (None, format!("not run: {why}")),
        };
        let _ = writeln!(
            md,
            "| {} | `{}` | {} | {how} |",
            s.name,
            s.command.replace('|', "\\|"),
            secs.map(|v| format!("{v:.1}")).unwrap_or_default()
        );
    }
    let _ = writeln!(md, "\nThis run: {:.0} s wall.", r.total_seconds);
    let path = r.out.join("report.md");
    std::fs::write(&path, &md).with_context(|| format!("writing {}", path.display()))?;
    Ok(md)
}

fn rel(base: &Path, p: &Path) -> String {
    p.strip_prefix(base).unwrap_or(p).display().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn val_curves_are_read_by_column_name() {
        let dir = std::env::temp_dir().join(format!("priboot-curves-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("curves.csv");
        std::fs::write(
            &f,
            "epoch,step,train_loss,val_loss\n1,10,0.9,0.8\n2,20,0.7,0.6\n",
        )
        .unwrap();
        assert_eq!(read_val_curve(&f).unwrap(), vec![(1.0, 0.8), (2.0, 0.6)]);
        std::fs::write(&f, "epoch,val_loss\n1,x\n").unwrap();
        let e = read_val_curve(&f).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
