//! The report's PNG figures (drawn by `priboot-plot`: title, axis labels and legend in the
//! picture, so each PNG reads on its own; the report's Markdown gives the numbers beside it).

use anyhow::Context;
use priboot_plot::{bar_chart, line_plot, BarChart, Curve, LinePlot};
use std::path::Path;

pub use priboot_plot::COLORS;

/// DS (first colour) and IRS (second) per agent, left to right, on a 0–100 axis.
pub fn ds_irs(agents: &[(String, f64, f64)], path: &Path) -> anyhow::Result<()> {
    let names: Vec<String> = agents.iter().map(|a| a.0.clone()).collect();
    let values: Vec<Vec<f64>> = agents.iter().map(|a| vec![a.1, a.2]).collect();
    bar_chart(
        &BarChart {
            title: "DS and IRS per agent (held-out towns)",
            y_label: "score (0-100)",
            y_max: 100.0,
            categories: &names,
            series: &["DS (driving score)", "IRS (infraction rate score)"],
            values: &values,
        },
        path,
    )
    .context("drawing the DS/IRS figure")
}

/// Validation loss per epoch, one curve per (training variant, its points). Returns the
/// y range drawn.
pub fn val_loss(runs: &[(String, Vec<(f64, f64)>)], path: &Path) -> anyhow::Result<(f64, f64)> {
    let curves: Vec<Curve> = runs
        .iter()
        .map(|(name, points)| Curve {
            name: name.clone(),
            points: points.clone(),
        })
        .collect();
    line_plot(
        &LinePlot {
            title: "Validation loss per epoch",
            x_label: "epoch",
            y_label: "loss (L1, m + speed term)",
            curves: &curves,
            y_from_zero: true,
            integer_x: true,
            marker: None,
        },
        path,
    )
    .context("drawing the validation-loss figure")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_figures_are_written_or_fail_naming_the_file() {
        let dir = std::env::temp_dir().join(format!("priboot-fig-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bars = dir.join("ds_irs.png");
        ds_irs(
            &[
                ("autopilot".into(), 40.0, 30.0),
                ("expert".into(), 90.0, 85.0),
            ],
            &bars,
        )
        .unwrap();
        let size = std::fs::metadata(&bars).unwrap().len();
        assert!(size > 5_000, "{size} bytes");
        let curves = dir.join("val_loss.png");
        let (lo, hi) = val_loss(&[("b0".into(), vec![(1.0, 2.0), (2.0, 1.0)])], &curves).unwrap();
        assert_eq!((lo, hi), (0.0, 2.0));
        let err = ds_irs(&[], &dir.join("missing").join("x.png")).unwrap_err();
        let msg = format!("{err:#}");
        assert!(
            msg.contains("DS/IRS") && msg.contains("missing/x.png"),
            "{msg}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
