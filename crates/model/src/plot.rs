//! The training curves as a PNG (`curves.png`): train and validation loss per epoch, the
//! best epoch as a dashed line, with a title, axis labels and a legend (drawn by
//! `priboot-plot`, whose built-in font needs no font files).
use crate::error::{ModelError, Result};
use priboot_plot::{line_plot, Curve, LinePlot};
use std::path::Path;

/// One point per epoch: (epoch, train loss, validation loss).
pub fn write_curves_png(
    path: &Path,
    points: &[(u64, f64, f64)],
    best_epoch: Option<u64>,
) -> Result<()> {
    let curve = |name: &str, pick: fn(&(u64, f64, f64)) -> f64| Curve {
        name: name.into(),
        points: points.iter().map(|p| (p.0 as f64, pick(p))).collect(),
    };
    let curves = [curve("train", |p| p.1), curve("validation", |p| p.2)];
    let best = best_epoch.map(|e| (format!("best epoch ({e})"), e as f64));
    line_plot(
        &LinePlot {
            title: "Training and validation loss per epoch",
            x_label: "epoch",
            y_label: "loss (L1, m + speed term)",
            curves: &curves,
            y_from_zero: false,
            integer_x: true,
            marker: best.as_ref().map(|(n, e)| (n.as_str(), *e)),
        },
        path,
    )
    .map_err(|e| ModelError::Run {
        path: e.path,
        message: e.message,
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_png_is_written_or_fails_naming_the_file() {
        // Kept in the temp dir (overwritten each run) for looking at.
        let path = std::env::temp_dir().join("priboot-model-curves-test.png");
        let pts = [(1, 0.9, 1.1), (2, 0.6, 0.8), (3, 0.5, 0.85)];
        write_curves_png(&path, &pts, Some(2)).unwrap();
        let size = std::fs::metadata(&path).unwrap().len();
        assert!(size > 5_000, "{size} bytes");
        let bad = std::env::temp_dir()
            .join("priboot-no-such-dir")
            .join("curves.png");
        let err = write_curves_png(&bad, &pts, None).unwrap_err().to_string();
        assert!(err.contains("priboot-no-such-dir/curves.png"), "{err}");
    }
}
